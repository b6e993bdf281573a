//! Cross-backend conformance on the scene files of `tests/scenes/` and the
//! practices' scenes ([`SCENE_COUNT`] in all): each is rendered by the GL
//! backend, by wgpu on Vulkan and on GL, and by the CPU reference
//! rasterizer, and compared (the bars are [`cases`]' and the constants'):
//!
//! - with the formula, pixel by pixel: every interior pixel of every
//!   renderer, the reference included, against `probe::Oracle` (the
//!   fragments under it from the uniforms core wrote, in the frame's order
//!   with its depth test, depth writes and blending), within 2/255; 4/255
//!   in the shadow scenes and p8; in p7, 12/255 on pixels a normal-mapped
//!   draw wrote last (the minified bricks) and 2/255 on the rest; in the
//!   particle scenes 2/255 plus 1/255 a blended layer after the first;
//! - end to end, on every scene, within the scene's bars of the
//!   independent f64 formula evaluated from the scene file's own numbers:
//!   every matrix, orbit, light and bone built, Practice 6's particles'
//!   quads built (their positions, sizes, colours and spins taken from the
//!   engine's seeded simulation), the draws ordered and blended, the
//!   textures, normal maps, sky box and cube maps sampled, reflection and
//!   refraction traced, and the shadow maps (the directional light's, the
//!   point light's cube) made and looked up in f64 by the test
//!   (`scene_oracle`, `texture64`);
//! - GPU backends with each other: at most 0.1 % of pixels with a channel
//!   more than 2/255 apart; off the edge mask none more than half the
//!   scene's widest bar apart (1/255; 2/255 in the shadow scenes, 6/255 in
//!   p7, 4/255 in the particle scenes); anywhere none more than the larger
//!   of 8/255 and that bar (12/255 in the particle scenes), but in the
//!   shadow scenes at most one pixel in [`SHADOW_PAIR_OUTLIERS`];
//! - each GPU backend with the reference: at most 0.5 % beyond 2/255, and no
//!   pixel more than the larger of 8/255 and the scene's widest bar away off
//!   edges. The edge mask comes from the reference: a pixel is an edge pixel
//!   when its 3 × 3 neighbourhood holds more than one draw id (a silhouette
//!   against the background, or one draw against another), where
//!   rasterizers legitimately disagree on coverage;
//! - the reference with its committed golden: identical. The golden pins
//!   the reference from one commit to the next; the GPUs are compared with
//!   the reference, which equals it, and not again with the golden.
//!
//! A missing golden is an error; `FAROL_BLESS=1` writes it (and the fixtures),
//! and is refused when `CI` is set. Failures leave actual/expected/diff PNGs in
//! `target/conformance/`.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::path::{Path, PathBuf};

use farol_backends::{Backend, Headless};
use farol_conformance::compare::{
    Difference, OracleImage, against_each, against_expected, edge_mask, images, max_off_edges,
    save_evidence,
};
use farol_conformance::probe::Oracle;
use farol_conformance::scene_oracle::SceneOracle;
use farol_conformance::{bless, fixtures, record};
use farol_reference::ReferenceRenderer;

#[test]
fn fixtures_are_up_to_date() {
    for (rel, bytes) in fixtures::files() {
        let path = fixtures::scenes_dir().join(rel);
        if bless() {
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(&path, &bytes).unwrap();
        }
        let committed = std::fs::read(&path)
            .unwrap_or_else(|e| panic!("{}: {e} (FAROL_BLESS=1 writes it)", path.display()));
        assert!(
            committed == bytes,
            "{} differs from what tests/src/fixtures.rs makes (FAROL_BLESS=1 rewrites it)",
            path.display()
        );
    }
}

/// One scene to check: a file drawn at a time, at its own size or another,
/// against its golden.
struct Case {
    name: String,
    file: PathBuf,
    time: f32,
    size: Option<[u32; 2]>,
    golden: PathBuf,
    /// Compared with the formula allowing 1/255 a blended layer.
    layered: bool,
    /// Interior pixels may differ from the formula and the reference by
    /// this much (/255), and GPUs from each other by half of it off edges:
    /// 2, 4 in the shadow scenes (see `cases`).
    tolerance: u8,
    /// The bar for pixels last written by a normal-mapped draw: p7's
    /// minified bricks (see `cases`); `tolerance` elsewhere.
    normal_mapped: u8,
}

impl Case {
    fn load(&self) -> farol_scene::Scene {
        let mut f = farol_scene::SceneFile::load(&self.file).unwrap_or_else(|e| panic!("{e}"));
        if let Some(size) = self.size {
            f.render.size = size;
        }
        f.build(&self.file, self.time)
            .unwrap_or_else(|e| panic!("{e}"))
    }
}

/// Every scene of `tests/scenes/` at time 0 (goldens in `tests/golden/`),
/// then the practices' scenes at the times their folders name (goldens
/// beside them).
fn cases() -> Vec<Case> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(fixtures::scenes_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    let golden_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("golden");
    let mut cases: Vec<Case> = files
        .into_iter()
        .map(|file| {
            let name = file.file_stem().unwrap().to_string_lossy().into_owned();
            let shadows = name.starts_with("shadow-");
            Case {
                golden: golden_dir.join(format!("{name}.png")),
                name,
                file,
                time: 0.0,
                size: None,
                layered: false,
                // The shadow scenes' tiled ground is minified at a grazing
                // angle, as p8's (see below).
                tolerance: if shadows { 4 } else { 2 },
                normal_mapped: if shadows { 4 } else { 2 },
            }
        })
        .collect();
    let practices = Path::new(env!("CARGO_MANIFEST_DIR")).join("../practices");
    // Practice 6: smoke and flame early (few, young particles) and late
    // (the smoke's column grown, particles fading), at 320 × 240.
    for time in [1.0f32, 4.0] {
        let name = format!("p6-t{time}");
        cases.push(Case {
            golden: practices.join(format!("p6/golden/{name}.png")),
            name,
            file: practices.join("p6/p6.toml"),
            time,
            size: Some([320, 240]),
            layered: true,
            tolerance: 2,
            normal_mapped: 2,
        });
    }
    // Practice 7: the orbit a quarter turn apart (the sky, reflection,
    // refraction and normal map from two sides), at 320 × 240. The brick
    // cube is minified about 5× with its sharp-bevelled normal map: each
    // GPU picks the two textures' mip levels per 2 × 2 quad with its own
    // approximations, and the lit bricks differ from the exact level by up
    // to 12/255 there (measured: 0.07–0.36 % of pixels beyond 2/255). The
    // normal-map formula itself is checked within 1/255 on every device by
    // tests/tests/conformance/practice7.rs, unminified. Those pixels (the
    // last draw that wrote them normal-mapped) get that bar; the rest of
    // p7 is held at 2/255.
    for time in [1.0f32, 4.6] {
        let name = format!("p7-t{time}");
        cases.push(Case {
            golden: practices.join(format!("p7/golden/{name}.png")),
            name,
            file: practices.join("p7/p7.toml"),
            time,
            size: Some([320, 240]),
            layered: false,
            tolerance: 2,
            normal_mapped: 12,
        });
    }
    // Practice 8: the sun at two angles (θ = 32°·t: 64° and 160°), the
    // shadow map from each, at 320 × 240. The tiled ground seen at a
    // grazing angle is minified: GPUs differ by 2/255 off edges there.
    for time in [2.0f32, 5.0] {
        let name = format!("p8-t{time}");
        cases.push(Case {
            golden: practices.join(format!("p8/golden/{name}.png")),
            name,
            file: practices.join("p8/p8.toml"),
            time,
            size: Some([320, 240]),
            layered: false,
            tolerance: 4,
            normal_mapped: 4,
        });
    }
    // Practice 9: the tentacle at frames 10 and 27.5 (16 fps), its bones'
    // matrices from core and the mesh skinned on the CPU by the oracle.
    for frame in [10.0f32, 27.5] {
        let name = format!("p9-f{frame}");
        cases.push(Case {
            golden: practices.join(format!("p9/golden/{name}.png")),
            name,
            file: practices.join("p9/p9.toml"),
            time: frame / 16.0,
            size: Some([320, 240]),
            layered: false,
            tolerance: 2,
            normal_mapped: 2,
        });
    }
    cases
}

struct Row {
    scene: String,
    pair: String,
    diff: Difference,
    max_off_edges: Option<u8>,
}

/// The twelve Practice-5 scenes, and those for blending, transparent order,
/// lighting off, culling off, depth writes off, depth only, texture
/// minification, the real bunny, the shadow map's PCF, slope-scaled bias and
/// point light, and a skinned model's shadow; then Practices 6, 7, 8 and 9
/// at two times each.
const SCENE_COUNT: usize = 35;

/// In the shadow scenes, at most one pixel in this many may differ by more
/// than 8/255 between two GPUs (measured: one pixel of 76,800).
const SHADOW_PAIR_OUTLIERS: usize = 25_000;

#[test]
fn every_scene_matches_across_backends_the_reference_and_its_golden() {
    let files = cases();
    assert_eq!(
        files.len(),
        SCENE_COUNT,
        "expected {SCENE_COUNT} scenes, found {}",
        files.len()
    );
    // One renderer a GPU backend, kept across the cases (its target
    // resized to each scene's).
    let mut renderers = Backend::GPUS.map(|b| Headless::new(b, 1, 1).unwrap());
    let mut rows = Vec::new();
    let mut failures = Vec::new();
    let mut with_file_oracle = 0;
    let mut unmodelled = Vec::new();
    for case in &files {
        let (name, file) = (case.name.clone(), &case.file);
        let load = || case.load();
        let s = load();
        let (w, h) = (s.width, s.height);
        // Each draws its own copy of the scene; a wgpu error, or GL's
        // context lost, fails the read.
        let [gl_img, vk_img, wgl_img] = renderers.each_mut().map(|r| {
            r.set_size(w, h).unwrap();
            r.render(&mut load().world)
                .unwrap_or_else(|e| panic!("{name}: {}: {e}", r.backend().label()))
        });
        let mut reference = ReferenceRenderer::new(w, h);
        let ref_img = reference.render(&mut load().world).unwrap();
        let edges = edge_mask(reference.draw_ids(), w, h);
        let gpus = [
            ("gl", &gl_img),
            ("wgpu-vulkan", &vk_img),
            ("wgpu-gl", &wgl_img),
        ];

        // The formula, per pixel, on every renderer, in the frame's order
        // with its blending and depth writes.
        let recorded = record(&mut load().world);
        let clear = recorded
            .passes
            .iter()
            .find(|p| p.target == farol_core::Target::Screen)
            .and_then(|p| p.clear_color)
            .unwrap_or_default()
            .truncate();
        let oracle = Oracle::with_clear(&recorded.draws, w, h, clear);
        // Traced once, compared with each renderer's image.
        let claims = OracleImage::new(&oracle, w, h);
        // Where blended layers stack, an edge may lie under the last draw
        // (the column's silhouette behind smoke): every pixel that is not
        // interior for the oracle (its neighbours written by other draws)
        // counts as an edge too.
        // So too in the shadow scenes, where one draw holds the whole scene
        // (its creases are edges) and a shadow's edge in the map is
        // rasterizer-dependent ([`farol_conformance::probe::Hit::ambiguous`]).
        let edges: Vec<bool> = if case.layered || recorded.has_shadows() {
            edges
                .iter()
                .enumerate()
                .map(|(i, &e)| e || !claims.is_interior(i as u32 % w, i as u32 / w))
                .collect()
        } else {
            edges
        };
        // Each pixel's bar by the last draw that wrote it.
        let bar = |draw: usize| {
            let mapped = recorded.draws[draw]
                .part
                .material
                .normal_texture()
                .is_some();
            if mapped {
                case.normal_mapped
            } else {
                case.tolerance
            }
        };
        for (renderer, img) in gpus.iter().copied().chain([("reference", &ref_img)]) {
            // Particles blend many layers into each pixel: each may round
            // apart on a GPU ([`farol_conformance::compare::against_oracle_layered`]).
            let (d, expected) = if case.layered {
                claims.against(img, 2, 1)
            } else {
                claims.against_by(img, bar, 0)
            };
            if d.beyond > 0 || d.compared < 500 {
                save_evidence(&format!("{name}-{renderer}-vs-formula"), img, &expected);
                failures.push(format!("{name}: {renderer} vs formula: {d}"));
            }
            rows.push(Row {
                scene: name.clone(),
                pair: format!("{renderer} vs formula"),
                diff: d,
                max_off_edges: None,
            });
        }
        // End to end: the expected image from the file's own numbers, in
        // f64, independent of core's matrices, uniforms, draw order and
        // samplers, where the oracle models what the scene draws (it names
        // what it does not: `unmodelled`).
        let oracle = SceneOracle::at(file, case.size, case.time);
        if let Err(why) = &oracle {
            unmodelled.push(why.clone());
        }
        if let Ok(oracle) = oracle {
            with_file_oracle += 1;
            // The scene's bar; on the pixels a normal-mapped part wrote
            // last its own (p7's minified bricks); under blended particles
            // 1/255 more a layer after the first, as against the formula.
            let expected: Vec<Option<([u8; 4], u8)>> = oracle
                .expected_marked()
                .into_iter()
                .map(|p| {
                    p.map(|m| {
                        let bar = m.bar(case.tolerance, case.normal_mapped, case.layered);
                        (m.color, bar)
                    })
                })
                .collect();
            for (renderer, img) in gpus.iter().copied().chain([("reference", &ref_img)]) {
                let (d, image) = against_each(img, &expected);
                if d.beyond > 0 || d.compared < 500 {
                    save_evidence(&format!("{name}-{renderer}-vs-scene-oracle"), img, &image);
                    failures.push(format!("{name}: {renderer} vs the file's own numbers: {d}"));
                }
                rows.push(Row {
                    scene: name.clone(),
                    pair: format!("{renderer} vs file (f64)"),
                    diff: d,
                    max_off_edges: None,
                });
            }
        }

        let golden_path = &case.golden;
        let golden_pixels = image::open(golden_path).ok().map(|g| g.to_rgba8());
        if bless() && golden_pixels.as_ref() != Some(&ref_img) {
            // Only what changed is written: a golden whose pixels hold stays
            // byte for byte as committed.
            std::fs::create_dir_all(golden_path.parent().unwrap()).unwrap();
            ref_img.save(&golden_path).unwrap();
        }
        let golden = match image::open(golden_path) {
            Ok(g) => g.to_rgba8(),
            Err(e) => {
                failures.push(format!(
                    "{name}: golden {} missing or unreadable ({e}); FAROL_BLESS=1 writes it",
                    golden_path.display()
                ));
                continue;
            }
        };
        // The scene's widest bar (p7's: its bricks').
        let whole = case.tolerance.max(case.normal_mapped);
        for i in 0..gpus.len() {
            for j in i + 1..gpus.len() {
                let d = images(gpus[i].1, gpus[j].1, 2);
                let off = max_off_edges(gpus[i].1, gpus[j].1, &edges);
                // Under stacked layers GL (its own GLSL) and wgpu (naga's
                // translation) round apart by up to 4/255 off edges
                // (measured on p6: 14 pixels of 76,800).
                // Anywhere, 8/255; in the particle scenes 12/255, on edge
                // pixels only: a silhouette under smoke, covered by one
                // rasterizer and not the other (measured: one pixel, 9/255).
                let off_limit = if case.layered { 4 } else { whole / 2 };
                // With a shadow map, a texel an edge grazes may be covered by
                // one rasterizer and not another, and that flips a light
                // (a PCF tap: measured one pixel of 76,800, up to 71/255,
                // on wgpu-GL against the others): in the shadow scenes at
                // most one pixel in SHADOW_PAIR_OUTLIERS may pass 8/255
                // (edges only: off them the bar above holds).
                let max_limit = if case.layered { 12 } else { 8.max(whole) };
                let outliers = if recorded.has_shadows() {
                    images(gpus[i].1, gpus[j].1, max_limit).beyond
                } else {
                    0
                };
                let shadow_cap = outliers * SHADOW_PAIR_OUTLIERS > d.compared;
                let max_limit = if recorded.has_shadows() {
                    u8::MAX
                } else {
                    max_limit
                };
                if d.beyond * 1000 > d.compared
                    || d.max > max_limit
                    || shadow_cap
                    || off > off_limit
                {
                    save_evidence(
                        &format!("{name}-{}-vs-{}", gpus[i].0, gpus[j].0),
                        gpus[i].1,
                        gpus[j].1,
                    );
                    failures.push(format!(
                        "{name}: {} vs {}: {d}, max off edges {off}/255",
                        gpus[i].0, gpus[j].0
                    ));
                }
                rows.push(Row {
                    scene: name.clone(),
                    pair: format!("{} vs {}", gpus[i].0, gpus[j].0),
                    diff: d,
                    max_off_edges: Some(off),
                });
            }
        }
        for (gpu, img) in gpus {
            let d = images(img, &ref_img, 2);
            let off = max_off_edges(img, &ref_img, &edges);
            if d.beyond * 200 > d.compared || off > 8.max(whole) {
                save_evidence(&format!("{name}-{gpu}-vs-reference"), img, &ref_img);
                failures.push(format!(
                    "{name}: {gpu} vs reference: {d}, max off edges {off}/255"
                ));
            }
            rows.push(Row {
                scene: name.clone(),
                pair: format!("{gpu} vs reference"),
                diff: d,
                max_off_edges: Some(off),
            });
        }
        let d = images(&ref_img, &golden, 0);
        if d.beyond > 0 {
            save_evidence(&format!("{name}-reference-vs-golden"), &ref_img, &golden);
            failures.push(format!(
                "{name}: the reference renderer no longer reproduces its golden: {d}"
            ));
        }
    }
    println!(
        "{:<16} {:<26} {:>8} {:>6} {:>6} {:>9}",
        "scene", "pair", ">2/255", "max", "mean", "max-edge"
    );
    for r in &rows {
        println!(
            "{:<16} {:<26} {:>7.3}% {:>6} {:>6.3} {:>9}",
            r.scene,
            r.pair,
            100.0 * r.diff.beyond as f64 / r.diff.compared.max(1) as f64,
            r.diff.max,
            r.diff.mean,
            r.max_off_edges.map_or("-".into(), |m| m.to_string())
        );
    }
    println!(
        "the per-pixel oracle ran on all {} scenes, the end-to-end oracle on {with_file_oracle}; not on:\n  {}",
        files.len(),
        unmodelled.join("\n  ")
    );
    assert!(
        renderers[0].problems().is_empty(),
        "GL reported {:?}",
        renderers[0].problems()
    );
    assert_eq!(
        with_file_oracle, SCENE_COUNT,
        "the end-to-end oracle applies to every scene: {unmodelled:?}"
    );
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// The end-to-end oracle can fail: the reference's image of a scene file
/// edited by one deliberate mistake does not pass against the oracle of
/// the file as written. Each mistake is one the oracle models (see
/// `mistakes` for the list and what each must catch).
#[test]
fn the_file_oracle_fails_on_every_mistake_in_the_file() {
    type Edit = fn(&mut farol_scene::SceneFile);
    /// A scene file, the mistake made in it, and the least share of the
    /// compared pixels (per 100,000) it must put beyond the bar.
    struct Mistake {
        scene: PathBuf,
        size: Option<[u32; 2]>,
        time: f32,
        what: &'static str,
        edit: Edit,
        /// The time the mistaken world is drawn at.
        drawn_at: f32,
        least: usize,
    }
    let practice = |p: &str| {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../practices")
            .join(p)
    };
    let at = |scene: &str, what, edit, least| Mistake {
        scene: fixtures::scenes_dir().join(scene),
        size: None,
        time: 0.0,
        what,
        edit,
        drawn_at: 0.0,
        least,
    };
    let p8 = |what, edit, least| Mistake {
        scene: practice("p8/p8.toml"),
        size: Some([320, 240]),
        time: 2.0,
        what,
        edit,
        drawn_at: 2.0,
        least,
    };
    let mistakes = [
        at(
            "scaled.toml",
            "a model turned 3° more",
            |s| s.model[0].euler[2] += 3.0,
            5000,
        ),
        at(
            "camera-moved.toml",
            "the camera looking 2 % off",
            |s| {
                if let Some(t) = &mut s.camera.look_at {
                    t[0] *= 1.02;
                }
            },
            5000,
        ),
        Mistake {
            time: 2.0,
            ..at(
                "practice5.toml",
                "the light's orbit not advanced",
                |_| {},
                2000,
            )
        },
        at(
            "blend-modes.toml",
            "alpha blending only",
            |s| s.model[0].blend = Some(farol_scene::BlendSection::Alpha),
            2000,
        ),
        at(
            "culling-off.toml",
            "back faces culled",
            |s| s.model[0].culling = Some(true),
            2000,
        ),
        at(
            "depth-only.toml",
            "the occluder drawn in colour",
            |s| s.model[0].program = Some(farol_scene::ProgramSection::Lighting),
            2000,
        ),
        at(
            "textured-lit.toml",
            "another image",
            |s| {
                s.model[0].texture = Some(farol_scene::TextureKey::One(
                    "meshes/fine-checker.png".into(),
                ));
            },
            5000,
        ),
        Mistake {
            scene: practice("p9/p9.toml"),
            size: Some([320, 240]),
            time: 27.5 / 16.0,
            what: "the skeleton held at frame 0, not played to 27.5",
            edit: |s| s.model[0].animate = false,
            drawn_at: 27.5 / 16.0,
            least: 500,
        },
        Mistake {
            scene: practice("p7/p7.toml"),
            size: Some([320, 240]),
            time: 1.0,
            what: "the sky's front and back faces swapped",
            edit: |s| {
                let faces = ["left", "right", "back", "front", "top", "bottom"];
                s.model[0].texture = Some(farol_scene::TextureKey::List(
                    faces
                        .map(|f| format!("../../data/sky_{f}.png").into())
                        .to_vec(),
                ));
            },
            drawn_at: 1.0,
            least: 500,
        },
        Mistake {
            scene: practice("p7/p7.toml"),
            size: Some([320, 240]),
            time: 1.0,
            what: "refraction's η 1, not 0.98",
            edit: |s| s.model[2].refract_coef = Some(1.0),
            drawn_at: 1.0,
            least: 200,
        },
        Mistake {
            scene: practice("p6/p6.toml"),
            size: Some([320, 240]),
            time: 1.0,
            what: "the flame blended by alpha, not added",
            edit: |s| s.emitter[1].material.blend = Some(farol_scene::BlendSection::Alpha),
            drawn_at: 1.0,
            least: 200,
        },
        p8("no shadow map", |s| s.world.shadows = false, 2000),
        p8("no bias (acne)", |s| s.world.shadow_bias = Some(0.0), 2000),
        at(
            "shadow-pcf.toml",
            "one tap, not 3 × 3",
            |s| s.world.shadow_pcf = Some(0),
            200,
        ),
        at(
            "shadow-point.toml",
            "no shadow cube for the point light",
            |s| s.world.point_shadows = false,
            500,
        ),
        at(
            "shadow-slope-bias.toml",
            "no slope bias (acne at a grazing sun)",
            |s| s.world.shadow_slope_bias = Some(0.0),
            5,
        ),
    ];
    for m in &mistakes {
        let expected = SceneOracle::at(&m.scene, m.size, m.time)
            .unwrap()
            .expected();
        let render = |edit: Edit, time: f32| {
            let mut s = farol_scene::SceneFile::load(&m.scene).unwrap();
            if let Some(size) = m.size {
                s.render.size = size;
            }
            edit(&mut s);
            let mut scene = s.build(&m.scene, time).unwrap();
            ReferenceRenderer::new(scene.width, scene.height)
                .render(&mut scene.world)
                .unwrap()
        };
        let name = m.scene.file_name().unwrap().to_string_lossy();
        let (right, _) = against_expected(&render(|_| {}, m.time), &expected, 2);
        assert_eq!(right.beyond, 0, "{name} as written: {right}");
        let (wrong, _) = against_expected(&render(m.edit, m.drawn_at), &expected, 2);
        println!("{name}, {}: {wrong}", m.what);
        assert!(
            wrong.beyond * 100_000 > m.least * wrong.compared,
            "{}: only {wrong}",
            m.what
        );
    }
}

/// The minified checker shows as its texels' mean, flat, on every renderer:
/// the mip chain is sampled. (Level 0 alone, four texels to a pixel, would
/// alias into a pattern of the two texel colours.)
#[test]
fn minification_samples_the_mip_chain_on_every_renderer() {
    let file = fixtures::scenes_dir().join("minified-texture.toml");
    let load = || farol_scene::load(&file, 0.0).unwrap();
    let s = load();
    let (w, h) = (s.width, s.height);
    let renders = farol_conformance::render_everywhere(|| load().world, w, h);
    for (name, img) in &renders {
        // The middle 24 × 24 pixels of the quad (about 54 pixels across).
        let (cx, cy) = (w / 2, h / 2);
        let pixels: Vec<[u8; 4]> = (cy - 12..cy + 12)
            .flat_map(|y| (cx - 12..cx + 12).map(move |x| (x, y)))
            .map(|(x, y)| img.get_pixel(x, y).0)
            .collect();
        let centre = img.get_pixel(cx, cy).0;
        let spread = pixels
            .iter()
            .map(|p| (0..3).map(|c| p[c].abs_diff(centre[c])).max().unwrap_or(0))
            .max()
            .unwrap_or(0);
        // Green over red: the mean (120, 120, 100) lit by white light keeps
        // red and green equal; a level-0 texel would not.
        assert!(
            spread <= 1 && centre[0].abs_diff(centre[1]) <= 1,
            "{name}: centre {centre:?}, spread {spread}/255 over the quad's middle"
        );
    }
}

/// An unlit model (`lighting = false`) shows its colour alone on every
/// renderer: the right sphere of `unlit.toml` is flat, while the lit one
/// beside it is shaded.
#[test]
fn unlit_models_show_their_colour_on_every_renderer() {
    let file = fixtures::scenes_dir().join("unlit.toml");
    let load = || farol_scene::load(&file, 0.0).unwrap();
    let s = load();
    let (w, h) = (s.width, s.height);
    let want = farol_core::lighting::to_rgba8(farol_core::glam::Vec4::new(0.9, 0.6, 0.3, 1.0));
    for (name, img) in farol_conformance::render_everywhere(|| load().world, w, h) {
        // Around the right sphere's centre (x ≈ 0.78 w), and the left one's.
        let flat = (84..96).flat_map(|x| (42..54).map(move |y| (x, y)));
        // Within 1/255: 0.9 × 255 is 229.5 in f32 arithmetic, a rounding
        // boundary GPUs may round up.
        for (x, y) in flat {
            let got = img.get_pixel(x, y).0;
            assert!(
                got.iter().zip(want).all(|(g, w)| g.abs_diff(w) <= 1),
                "{name}: unlit pixel ({x}, {y}) is {got:?}, its colour {want:?}"
            );
        }
        let lit: Vec<[u8; 4]> = (26..38).map(|x| img.get_pixel(x, 48).0).collect();
        assert!(
            lit.iter().any(|p| *p != want) && lit.windows(2).any(|p| p[0] != p[1]),
            "{name}: the lit sphere is shaded: {lit:?}"
        );
    }
}
