//! The debug views (`World::set_debug_view`, `farol render --view`) on all
//! four renderers: the normals in eye and in world space, the texture
//! coordinates, the linear depth, the shadow map's texels and the light
//! count of each pixel's cluster held per pixel to the end-to-end
//! oracle's own rays (`SceneOracle::expected_view`, which shares nothing
//! with the debug program); the tangents, the overdraw and a bone's weight,
//! which it does not compute, held to the reference's image. Each oracle view fails on
//! the wrong quantity (another view's image).

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::path::PathBuf;

use farol_conformance::compare::against_each;
use farol_conformance::scene_oracle::{ClusterData, SceneOracle};
use farol_core::DebugView;
use farol_core::clusters::ClusterSettings;
use farol_reference::ReferenceRenderer;

/// The scenes: the bunny (Practice 5), a non-uniformly scaled sphere (the
/// normal matrix), and Practice 7 (textures, tangents, a sky box), with
/// their times and sizes.
fn scenes() -> [(PathBuf, f32, Option<[u32; 2]>); 5] {
    let tests = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    [
        (tests.join("scenes/practice5.toml"), 0.0, None),
        (tests.join("scenes/scaled.toml"), 0.0, None),
        (tests.join("../practices/p7/p7.toml"), 1.0, Some([320, 240])),
        // Posed: the skinned debug program, and a bone's weights.
        (
            tests.join("../practices/p9/p9.toml"),
            27.5 / 16.0,
            Some([320, 240]),
        ),
        // A shadow map: its texels.
        (tests.join("scenes/shadow-pcf.toml"), 0.0, None),
    ]
}

fn load(file: &std::path::Path, time: f32, size: Option<[u32; 2]>) -> farol_scene::Scene {
    let mut f = farol_scene::SceneFile::load(file).unwrap();
    if let Some(s) = size {
        f.render.size = s;
    }
    f.build(file, time).unwrap()
}

#[test]
fn every_view_draws_on_every_renderer_as_the_oracle_or_the_reference_says() {
    for (file, time, size) in scenes() {
        let s = load(&file, time, size);
        let (w, h) = (s.width, s.height);
        let oracle = SceneOracle::at(&file, size, time).unwrap();
        let name = file.file_stem().unwrap().to_string_lossy().into_owned();
        // The silhouettes the oracle leaves out, for the views it does not
        // compute.
        let inside: Vec<bool> = oracle
            .expected_view("normals")
            .iter()
            .map(Option::is_some)
            .collect();
        for view in DebugView::ALL {
            let make = || {
                let mut s = load(&file, time, size);
                s.world.set_debug_view(Some(view));
                s.world.set_debug_bone(2);
                s.world
            };
            let mut by_oracle = oracle.expected_view(view.name());
            let oracle_computes = by_oracle.iter().any(Option::is_some);
            if !oracle_computes {
                let reference = ReferenceRenderer::new(w, h).render(&mut make()).unwrap();
                by_oracle = reference
                    .pixels()
                    .zip(&inside)
                    .map(|(p, &i)| i.then_some(p.0))
                    .collect();
            }
            // The wireframe lies over the shaded frame, which keeps the
            // scene's own bar (Practice 7's normal-mapped bricks: 12, as
            // conformance/scenes.rs holds them).
            let bar = if view == DebugView::Wireframe && name == "p7" {
                12
            } else {
                2
            };
            let expected: Vec<Option<([u8; 4], u8)>> =
                by_oracle.iter().map(|p| p.map(|c| (c, bar))).collect();
            let compared = expected.iter().flatten().count();
            assert!(compared > 1000, "{name} {}: {compared} pixels", view.name());
            let images = farol_conformance::render_everywhere(make, w, h);
            if view == DebugView::BoneWeight && name == "p9" {
                // The tentacle's third bone weighs on part of it, not all.
                let grey: Vec<u8> = images[3].1.pixels().map(|p| p.0[0]).collect();
                let (some, full) = (
                    grey.iter().filter(|&&g| g > 25).count(),
                    grey.iter().filter(|&&g| g > 230).count(),
                );
                assert!(
                    some > 300 && full < some,
                    "bone 2: {some} weighted, {full} full"
                );
            }
            for (renderer, img) in images {
                let (d, want) = against_each(&img, &expected);
                let label = format!("debug-{name}-{}-{renderer}", view.name());
                if d.beyond > 0 {
                    farol_conformance::compare::save_evidence(&label, &img, &want);
                }
                assert_eq!(d.beyond, 0, "{label}: {d}");
            }
        }
    }
}

#[test]
fn each_oracle_view_fails_on_another_quantity() {
    // A camera turned: world and eye normals differ.
    let file = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes/camera-moved.toml");
    let (time, size) = (0.0, None);
    let s = load(&file, time, size);
    let oracle = SceneOracle::at(&file, size, time).unwrap();
    let views = ["normals", "world-normals", "uvs", "depth"];
    for (i, asked) in views.iter().enumerate() {
        let wrong = DebugView::from_name(views[(i + 1) % views.len()]).unwrap();
        let mut world = load(&file, time, size).world;
        world.set_debug_view(Some(wrong));
        let img = ReferenceRenderer::new(s.width, s.height)
            .render(&mut world)
            .unwrap();
        let expected: Vec<Option<([u8; 4], u8)>> = oracle
            .expected_view(asked)
            .into_iter()
            .map(|p| p.map(|c| (c, 2)))
            .collect();
        let off = against_each(&img, &expected).0.beyond;
        assert!(
            off > 500,
            "{asked} against {}: {off} pixels off",
            wrong.name()
        );
    }
}

/// The cluster grid of the frame `world` drew last, as data for the oracle.
fn grid_of(world: &farol_core::World) -> ClusterData {
    let g = &world.state().grid;
    let (grid, depth) = (g.grid_uniform(), g.depth_uniform());
    ClusterData {
        tiles: [grid.x as u32, grid.y as u32, grid.z as u32],
        depth: [f64::from(depth.x), f64::from(depth.y)],
        cells: g.cells().to_vec(),
    }
}

#[test]
fn the_light_count_view_shows_each_pixels_cluster_on_every_renderer_as_the_oracle_says() {
    let tests = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    // 96 ranged lights and a directional one (the grid the frame uses
    // anyway); Practice 5's few unranged lights (a grid the view builds for
    // itself: every lit cluster lists them all); no light at all (black).
    for (scene, least_counts) in [("many-lights", 6), ("practice5", 1), ("no-lights", 1)] {
        let file = tests.join(format!("scenes/{scene}.toml"));
        let s = load(&file, 0.0, None);
        let (w, h) = (s.width, s.height);
        let make = |grid: ClusterSettings| {
            let file = &file;
            move || {
                let mut s = load(file, 0.0, None);
                s.world.set_debug_view(Some(DebugView::LightCount));
                s.world.set_cluster_settings(grid);
                s.world
            }
        };
        let mut world = make(ClusterSettings::default())();
        let reference = ReferenceRenderer::new(w, h).render(&mut world).unwrap();
        let oracle = SceneOracle::at(&file, None, 0.0).unwrap();
        let expected: Vec<Option<([u8; 4], u8)>> = oracle
            .expected_light_count(&grid_of(&world))
            .unwrap()
            .into_iter()
            .map(|p| p.map(|c| (c, 2)))
            .collect();
        let compared = expected.iter().flatten().count();
        let mut colours: Vec<[u8; 4]> = expected.iter().flatten().map(|&(c, _)| c).collect();
        colours.sort_unstable();
        colours.dedup();
        println!(
            "{scene}: {compared} pixels compared, {} counts shown",
            colours.len()
        );
        assert!(compared > 1500, "{scene}: {compared} pixels");
        assert!(
            colours.len() >= least_counts,
            "{scene}: {} counts",
            colours.len()
        );
        let mut images = Vec::from(farol_conformance::render_everywhere(
            make(ClusterSettings::default()),
            w,
            h,
        ));
        // The frame the grid was read from is the reference's too.
        images.push(("reference, the grid's frame", reference));
        for (renderer, img) in images {
            let (d, want) = against_each(&img, &expected);
            let label = format!("debug-{scene}-light-count-{renderer}");
            if d.beyond > 0 {
                farol_conformance::compare::save_evidence(&label, &img, &want);
            }
            assert_eq!(d.beyond, 0, "{label}: {d}");
        }
        // The mistake: one cluster listing every light (the brute-force
        // loop) shown where the default grid was asked for.
        if scene == "many-lights" {
            let mut wrong = make(ClusterSettings::BRUTE_FORCE)();
            let img = ReferenceRenderer::new(w, h).render(&mut wrong).unwrap();
            let off = against_each(&img, &expected).0.beyond;
            assert!(off > 5000, "the brute-force grid: {off} pixels off");
        }
    }
}

/// Two quads, the nearer over part of the farther, and their edges: each
/// model's position, rotation (degrees, Euler) and half size.
const QUADS: [([f32; 3], [f32; 3], f32); 2] = [
    ([-0.2, 0.0, 0.0], [0.0, 30.0, 0.0], 0.5),
    ([0.25, 0.1, 0.4], [-20.0, 0.0, 0.0], 0.3),
];

fn quads_world(size: u32) -> farol_core::World {
    use farol_core::glam::{Vec2, Vec3};
    use farol_core::{Camera, Entity, Light, Mesh, Transform, Viewport};
    let mut w = farol_core::World::new();
    w.set_ambient(Vec3::splat(0.3));
    w.add(
        Entity::camera(
            "eye",
            Camera::perspective(60.0, 0.1, 50.0, Viewport::full(size, size)),
        )
        .with_position(Vec3::new(0.0, 0.0, 2.0)),
    );
    w.add(Entity::light(
        "sun",
        Light::directional(Vec3::new(0.3, 0.5, 1.0), Vec3::splat(0.6)),
    ));
    for (i, (position, euler, half)) in QUADS.into_iter().enumerate() {
        let quad = farol_conformance::scenes::quad(Vec2::splat(-half), Vec2::splat(half), 0.0);
        let mut material =
            farol_core::Material::with_color(farol_core::glam::Vec4::new(0.8, 0.5, 0.3, 1.0));
        material.set_culling(false);
        let mut mesh = Mesh::new();
        mesh.add_buffer(std::sync::Arc::new(quad), material);
        let mut e = Entity::model(
            if i == 0 { "far" } else { "near" },
            std::sync::Arc::new(mesh),
        );
        e.transform = Transform {
            position: Vec3::from(position),
            rotation: Transform::rotation_from_euler(Vec3::from(euler)),
            scale: Vec3::ONE,
        };
        w.add(e);
    }
    w
}

/// Each quad's five edges (four sides and the diagonal its two triangles
/// share) in window pixels, top row 0, computed here from the camera's
/// placement and a perspective of our own (60°, square), the quads turned
/// by `turn` degrees more about Y (the mistake).
fn quad_edges(size: u32, turn: f32) -> Vec<[[f64; 2]; 2]> {
    use farol_core::glam::{EulerRot, Quat, Vec3};
    let mut edges = Vec::new();
    for (position, euler, half) in QUADS {
        let r = Quat::from_euler(
            EulerRot::XYZ,
            euler[0].to_radians(),
            (euler[1] + turn).to_radians(),
            euler[2].to_radians(),
        );
        let corner = |x: f32, y: f32| {
            let p = Vec3::from(position) + r * Vec3::new(x * half, y * half, 0.0);
            // The camera at z = 2 looking down −Z, tan(30°) to the edge.
            let (ex, ey, ez) = (f64::from(p.x), f64::from(p.y), f64::from(p.z) - 2.0);
            let t = (30f64).to_radians().tan();
            let (nx, ny) = (ex / (-ez * t), ey / (-ez * t));
            let n = f64::from(size);
            [(nx * 0.5 + 0.5) * n, (0.5 - ny * 0.5) * n]
        };
        let c = [
            corner(-1.0, -1.0),
            corner(1.0, -1.0),
            corner(1.0, 1.0),
            corner(-1.0, 1.0),
        ];
        for (a, b) in [(0, 1), (1, 2), (2, 3), (3, 0), (0, 2)] {
            edges.push([c[a], c[b]]);
        }
    }
    edges
}

/// The distance from `p` to segment `e`, in pixels.
fn to_segment(p: [f64; 2], e: [[f64; 2]; 2]) -> f64 {
    let [a, b] = e;
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let t = (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
    let (x, y) = (a[0] + t * dx - p[0], a[1] + t * dy - p[1]);
    (x * x + y * y).sqrt()
}

/// Whether a pixel is the wire material's green, (0.2, 1, 0.4).
fn is_wire(p: &image::Rgba<u8>) -> bool {
    [51u8, 255, 102]
        .iter()
        .zip(p.0)
        .all(|(&w, c)| w.abs_diff(c) <= 3)
}

/// The wire pixels of `img` (the wire material's green) farther than 1.5
/// pixels from every edge of `edges`, and how many wire pixels there are.
fn off_the_edges(img: &image::RgbaImage, edges: &[[[f64; 2]; 2]]) -> (usize, usize) {
    let (mut all, mut off) = (0, 0);
    for (x, y, p) in img.enumerate_pixels() {
        if !is_wire(p) {
            continue;
        }
        all += 1;
        let centre = [f64::from(x) + 0.5, f64::from(y) + 0.5];
        if edges.iter().all(|&e| to_segment(centre, e) > 1.5) {
            off += 1;
        }
    }
    (off, all)
}

#[test]
fn the_wireframe_lies_on_the_triangle_edges_and_hides_behind_nearer_parts_on_every_renderer() {
    let size = 128;
    let make = || {
        let mut w = quads_world(size);
        w.set_debug_view(Some(DebugView::Wireframe));
        w
    };
    let edges = quad_edges(size, 0.0);
    let wrong = quad_edges(size, 12.0);
    for (renderer, img) in farol_conformance::render_everywhere(make, size, size) {
        let (off, all) = off_the_edges(&img, &edges);
        println!("{renderer}: {all} wire pixels, {off} more than 1.5 px off an edge");
        if off > 0 {
            farol_conformance::compare::save_evidence(
                &format!("wireframe-quads-{renderer}"),
                &img,
                &img,
            );
        }
        assert!(all > 300, "{renderer}: {all} wire pixels");
        assert_eq!(
            off, 0,
            "{renderer}: {off} of {all} wire pixels off the edges"
        );
        // Hidden: the far quad's diagonal, where the near quad covers it
        // (more than 2 px inside the near one's outline), is not drawn.
        let [a, b] = edges[4];
        let near = &edges[5..9];
        let inside = |p: [f64; 2]| {
            // The near quad's outline is convex: inside, every side's
            // cross product has one sign.
            let sides: Vec<f64> = near
                .iter()
                .map(|[s, t]| (t[0] - s[0]) * (p[1] - s[1]) - (t[1] - s[1]) * (p[0] - s[0]))
                .collect();
            (sides.iter().all(|&c| c > 0.0) || sides.iter().all(|&c| c < 0.0))
                && near.iter().all(|&e| to_segment(p, e) > 2.0)
        };
        let mut hidden = 0;
        for k in 0..=200 {
            let t = f64::from(k) / 200.0;
            let p = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
            if !inside(p) {
                continue;
            }
            hidden += 1;
            let px = img.get_pixel(p[0] as u32, p[1] as u32);
            let others = edges.iter().filter(|&&e| to_segment(p, e) <= 2.5).count();
            // (Where another edge passes near, its own line may be there.)
            if others <= 1 {
                assert!(
                    !is_wire(px),
                    "{renderer}: the far diagonal shows through the near quad at {p:?}"
                );
            }
        }
        assert!(
            hidden > 20,
            "{hidden} samples of the far diagonal under the near quad"
        );
        // The mistake: the quads turned 12° more than drawn.
        let (off, _) = off_the_edges(&img, &wrong);
        assert!(
            off > 50,
            "{renderer}: turned 12°, only {off} wire pixels off the edges"
        );
    }
}

#[test]
fn the_wire_depth_bias_is_written_once_in_the_contract_and_read_by_both_shaders() {
    let bias = format!("{:e}", farol_core::program::WIRE_DEPTH_BIAS);
    let statement = format!("clip.z -= {bias} * clip.w;");
    assert!(farol_gl::WIRE_VERT.text.contains(&statement), "{statement}");
    assert!(farol_wgpu::WIRE_WGSL.contains(&statement), "{statement}");
}

#[test]
fn the_light_count_ramp_is_the_contract_s_in_both_shaders() {
    // The shaders write LIGHT_COUNT_RED as a literal: held to the constant.
    let red = format!(
        "log2(1.0 + {:.1})",
        farol_core::program::LIGHT_COUNT_RED as f32
    );
    assert!(farol_gl::DEBUG_FRAG.text.contains(&red), "{red}");
    assert!(farol_wgpu::DEBUG_WGSL.contains(&red), "{red}");
    // The ramp's ends and middle, as the heat map shows them.
    use farol_core::program::light_count_heat;
    assert_eq!(light_count_heat(0), [0.0; 3]);
    assert_eq!(light_count_heat(64), [0.5, 0.0, 0.0]);
    let [r, g, b] = light_count_heat(7);
    assert!(g == 1.0 && r < 0.6 && b < 0.6, "{r} {g} {b}");
}
