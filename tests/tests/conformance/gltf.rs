//! The Khronos glTF samples in `../shared/gltf-samples/` (their licences in
//! that folder's README; never copied here), each in a scene of its own,
//! on all four renderers against the end-to-end oracle
//! ([`SceneOracle`]: its own f64 raster of the loaded mesh). When the
//! folder is absent, as on a newcomer's machine, the test says SKIPPED
//! and `cargo xtask test` counts it.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::path::PathBuf;
use std::sync::Arc;

use farol_backends::{Backend, Headless};
use farol_conformance::compare::against_each;
use farol_conformance::scene_oracle::SceneOracle;
use farol_reference::ReferenceRenderer;

/// The six samples, by folder and file, each with its bar in 1/255.
///
/// TextureCoordinateTest is minified through the course's trilinear
/// filter: each GPU picks the mip level per 2 × 2 quad with its own
/// approximations of the derivatives, the oracle by the exact ones, and
/// the texels differ by up to 11/255 there (the reference, which takes the
/// oracle's level, is at 0). That is Practice 7's bar for its minified
/// bricks (tests/tests/conformance/scenes.rs). BoxTextured's sampler is
/// `NEAREST_MIPMAP_LINEAR`: the oracle leaves uncompared the pixels too
/// close to call (a nearest texel's boundary; a blend of two levels' texels
/// that λ ± 0.1 moves by over 8/255; `Texture64::too_close_to_call`),
/// 1.5 % of them, and the rest are within 5/255 on every GPU (measured).
/// The others are held at 2/255.
const SAMPLES: [(&str, u8); 6] = [
    ("Box", 2),
    ("BoxTextured", 6),
    ("BoxAnimated", 2),
    ("SimpleSkin", 2),
    ("RiggedSimple", 2),
    ("TextureCoordinateTest", 12),
];

/// `../shared/gltf-samples/`, or `None` where it is absent, after saying
/// that test `name` skipped `what` ([`farol_conformance::skipped`]).
fn samples_dir(name: &str, what: &str) -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/gltf-samples");
    if !dir.is_dir() {
        farol_conformance::skipped(name, &format!("{what}: ../shared/gltf-samples/ is absent"));
        return None;
    }
    Some(dir)
}

/// A scene of the sample, playing its first animation: framed by the
/// camera from the front and a little above, ambient 0.2, a white
/// directional light and a red point light.
fn scene_text(gltf: &std::path::Path) -> String {
    format!(
        "[render]\nsize = [320, 240]\nclear = [0.1, 0.1, 0.15]\n\n\
         [camera]\neuler = [-20.0, 30.0, 0.0]\nfit = true\nfov_y = 60.0\nnear = 0.01\nfar = 1000.0\n\n\
         [world]\nambient = [0.2, 0.2, 0.2]\n\n\
         [[model]]\nmesh = {gltf:?}\nanimate = true\n\n\
         [[light]]\nkind = \"directional\"\ndirection = [1.0, 1.0, 1.0]\ncolor = [1.0, 1.0, 1.0]\n\n\
         [[light]]\nkind = \"point\"\nposition = [1.0, 2.0, 3.0]\ncolor = [1.0, 0.4, 0.4]\nlinear_attenuation = 0.2\n"
    )
}

#[test]
fn the_khronos_samples_draw_on_every_renderer_as_the_oracle_says() {
    let Some(dir) = samples_dir("gltf-samples", "the Khronos glTF samples") else {
        return;
    };
    let scenes = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("gltf-scenes");
    std::fs::create_dir_all(&scenes).unwrap();
    let mut renderers = Backend::GPUS.map(|b| Headless::new(b, 1, 1).unwrap());
    let mut failures = Vec::new();
    for (name, bar) in SAMPLES {
        let gltf = std::path::absolute(dir.join(name).join(format!("{name}.gltf"))).unwrap();
        let file = scenes.join(format!("{name}.toml"));
        std::fs::write(&file, scene_text(&gltf)).unwrap();
        // 1.1 s into the first animation, where a file has one.
        let time = 1.1;
        let load = || farol_scene::load(&file, time).unwrap_or_else(|e| panic!("{name}: {e}"));
        let s = load();
        let (w, h) = (s.width, s.height);
        // A file without a rig comes as entities, one a node, parented as
        // the file says under the model's root (the oracle draws the baked
        // mesh: the hierarchy is held to it); one with a rig as one model.
        let parented = s
            .world
            .entities()
            .filter(|(_, e)| e.parent().is_some())
            .count();
        let rigged = matches!(name, "SimpleSkin" | "BoxAnimated" | "RiggedSimple");
        eprintln!("{name}: {parented} parented entities");
        assert!(
            if rigged { parented == 0 } else { parented >= 2 },
            "{name}: {parented} parented entities"
        );
        let oracle = SceneOracle::at(&file, None, time).unwrap_or_else(|e| panic!("{name}: {e}"));
        let expected: Vec<Option<([u8; 4], u8)>> = oracle
            .expected_marked()
            .into_iter()
            .map(|p| p.map(|m| (m.color, m.bar(bar, bar, false))))
            .collect();
        let mut images: Vec<(&str, image::RgbaImage)> = renderers
            .iter_mut()
            .map(|r| {
                r.set_size(w, h).unwrap();
                let img = r
                    .render(&mut load().world)
                    .unwrap_or_else(|e| panic!("{name}: {}: {e}", r.backend().label()));
                (r.backend().label(), img)
            })
            .collect();
        images.push((
            "reference",
            ReferenceRenderer::new(w, h)
                .render(&mut load().world)
                .unwrap(),
        ));
        for (renderer, img) in &images {
            let (d, want) = against_each(img, &expected);
            eprintln!("{name}: {renderer} vs the oracle: {d}");
            // The reference samples the oracle's level: 2/255 for it.
            let (d, want) = if *renderer == "reference" {
                let strict: Vec<_> = expected.iter().map(|e| e.map(|(c, _)| (c, 2))).collect();
                against_each(img, &strict)
            } else {
                (d, want)
            };
            if d.beyond > 0 || d.compared < 20_000 {
                farol_conformance::compare::save_evidence(
                    &format!("gltf-{name}-{renderer}-vs-scene-oracle"),
                    img,
                    &want,
                );
                failures.push(format!("{name}: {renderer}: {d}"));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The glTF spec's skinning, written here from the spec, sharing nothing
/// with farol's importer or core's animation code: its own JSON and buffer
/// reading, LINEAR keys, the node hierarchy, `jointMatrix = global(joint) ·
/// inverseBindMatrix`, `Σ wᵢ · jointMatrixᵢ · p`, in f64 with the
/// end-to-end oracle's matrix product, TRS and slerp; for the samples' one
/// skin and first animation.
mod spec {
    use base64::Engine;
    use serde_json::Value;

    // The f64 matrix product, TRS and slerp of the end-to-end oracle:
    // independent of core's animation code, as this check must be.
    use farol_conformance::scene_oracle::{M4 as M, mul, slerp, trs};

    pub struct File {
        json: Value,
        buffers: Vec<Vec<u8>>,
    }

    impl File {
        pub fn open(path: &std::path::Path) -> Self {
            let json: Value = serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap();
            let buffers = json["buffers"]
                .as_array()
                .unwrap()
                .iter()
                .map(|b| {
                    let uri = b["uri"].as_str().unwrap();
                    let (_, data) = uri
                        .split_once(";base64,")
                        .expect("the samples embed their buffers");
                    base64::engine::general_purpose::STANDARD
                        .decode(data)
                        .unwrap()
                })
                .collect();
            Self { json, buffers }
        }

        /// Accessor `i` as rows of f64 (floats, or unsigned bytes and shorts).
        pub fn accessor(&self, i: usize) -> Vec<Vec<f64>> {
            let a = &self.json["accessors"][i];
            let view = &self.json["bufferViews"][a["bufferView"].as_u64().unwrap() as usize];
            let n = match a["type"].as_str().unwrap() {
                "SCALAR" => 1,
                "VEC2" => 2,
                "VEC3" => 3,
                "VEC4" => 4,
                "MAT4" => 16,
                t => panic!("{t}"),
            };
            let (size, read): (usize, fn(&[u8]) -> f64) = match a["componentType"].as_u64().unwrap()
            {
                5126 => (4, |b| {
                    f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
                }),
                5123 => (2, |b| f64::from(u16::from_le_bytes([b[0], b[1]]))),
                5121 => (1, |b| f64::from(b[0])),
                c => panic!("component type {c}"),
            };
            let data = &self.buffers[view["buffer"].as_u64().unwrap() as usize];
            let start = view["byteOffset"].as_u64().unwrap_or(0) as usize
                + a["byteOffset"].as_u64().unwrap_or(0) as usize;
            let stride = view["byteStride"].as_u64().map_or(size * n, |s| s as usize);
            (0..a["count"].as_u64().unwrap() as usize)
                .map(|e| {
                    (0..n)
                        .map(|k| read(&data[start + e * stride + k * size..]))
                        .collect()
                })
                .collect()
        }

        fn node_trs(&self, i: usize, t: f64) -> M {
            let node = &self.json["nodes"][i];
            if let Some(m) = node["matrix"].as_array() {
                let f: Vec<f64> = m.iter().map(|v| v.as_f64().unwrap()).collect();
                return std::array::from_fn(|c| std::array::from_fn(|r| f[4 * c + r]));
            }
            let get = |k: &str, d: &[f64]| -> Vec<f64> {
                node[k].as_array().map_or(d.to_vec(), |a| {
                    a.iter().map(|v| v.as_f64().unwrap()).collect()
                })
            };
            let (mut tr, mut rot, mut sc) = (
                get("translation", &[0.0; 3]),
                get("rotation", &[0.0, 0.0, 0.0, 1.0]),
                get("scale", &[1.0; 3]),
            );
            let anim = &self.json["animations"][0];
            for c in anim["channels"].as_array().unwrap() {
                if c["target"]["node"].as_u64() != Some(i as u64) {
                    continue;
                }
                let s = &anim["samplers"][c["sampler"].as_u64().unwrap() as usize];
                assert_eq!(s["interpolation"].as_str().unwrap_or("LINEAR"), "LINEAR");
                let times: Vec<f64> = self
                    .accessor(s["input"].as_u64().unwrap() as usize)
                    .into_iter()
                    .map(|r| r[0])
                    .collect();
                let values = self.accessor(s["output"].as_u64().unwrap() as usize);
                // The keys around t (clamped at both ends), and the fraction.
                let k = times.partition_point(|&k| k <= t);
                let (a, b, f) = if k == 0 {
                    (0, 0, 0.0)
                } else if k == times.len() {
                    (k - 1, k - 1, 0.0)
                } else {
                    (k - 1, k, (t - times[k - 1]) / (times[k] - times[k - 1]))
                };
                let lerp = |x: &[f64], y: &[f64]| -> Vec<f64> {
                    x.iter().zip(y).map(|(x, y)| x + (y - x) * f).collect()
                };
                match c["target"]["path"].as_str().unwrap() {
                    "translation" => tr = lerp(&values[a], &values[b]),
                    "scale" => sc = lerp(&values[a], &values[b]),
                    "rotation" => {
                        let q = |v: &[f64]| [v[0], v[1], v[2], v[3]];
                        rot = slerp(q(&values[a]), q(&values[b]), f).to_vec();
                    }
                    p => panic!("{p}"),
                }
            }
            trs(
                [tr[0], tr[1], tr[2]],
                [rot[0], rot[1], rot[2], rot[3]],
                [sc[0], sc[1], sc[2]],
            )
        }

        fn global(&self, i: usize, t: f64) -> M {
            let nodes = self.json["nodes"].as_array().unwrap();
            let parent = nodes.iter().position(|n| {
                n["children"]
                    .as_array()
                    .is_some_and(|c| c.iter().any(|c| c.as_u64() == Some(i as u64)))
            });
            let local = self.node_trs(i, t);
            match parent {
                Some(p) => mul(&self.global(p, t), &local),
                None => local,
            }
        }

        /// The first skinned node's mesh's index list.
        pub fn indices(&self) -> Vec<usize> {
            let nodes = self.json["nodes"].as_array().unwrap();
            let node = nodes.iter().find(|n| n["skin"].is_u64()).unwrap();
            let p = &self.json["meshes"][node["mesh"].as_u64().unwrap() as usize]["primitives"][0];
            self.accessor(p["indices"].as_u64().unwrap() as usize)
                .into_iter()
                .map(|r| r[0] as usize)
                .collect()
        }

        /// The skinned positions of the first skinned node's mesh at `t`
        /// seconds, vertex by vertex of its POSITION accessor.
        pub fn skinned(&self, t: f64) -> Vec<[f64; 3]> {
            let nodes = self.json["nodes"].as_array().unwrap();
            let node = nodes.iter().find(|n| n["skin"].is_u64()).unwrap();
            let skin = &self.json["skins"][node["skin"].as_u64().unwrap() as usize];
            let ibm = self.accessor(skin["inverseBindMatrices"].as_u64().unwrap() as usize);
            let joints: Vec<M> = skin["joints"]
                .as_array()
                .unwrap()
                .iter()
                .zip(&ibm)
                .map(|(j, m)| {
                    let m: M = std::array::from_fn(|c| std::array::from_fn(|r| m[4 * c + r]));
                    mul(&self.global(j.as_u64().unwrap() as usize, t), &m)
                })
                .collect();
            let attributes = &self.json["meshes"][node["mesh"].as_u64().unwrap() as usize]["primitives"]
                [0]["attributes"];
            let at = |k: &str| self.accessor(attributes[k].as_u64().unwrap() as usize);
            let (p, j, w) = (at("POSITION"), at("JOINTS_0"), at("WEIGHTS_0"));
            (0..p.len())
                .map(|v| {
                    let mut out = [0.0; 3];
                    for k in 0..4 {
                        let m = &joints[j[v][k] as usize];
                        for r in 0..3 {
                            out[r] += w[v][k]
                                * (m[0][r] * p[v][0]
                                    + m[1][r] * p[v][1]
                                    + m[2][r] * p[v][2]
                                    + m[3][r]);
                        }
                    }
                    out
                })
                .collect()
        }
    }
}

/// SimpleSkin and RiggedSimple at three times: farol's pose (its skeleton
/// from the importer, posed by core's key rule and skinned from zero, as
/// every renderer draws it) against the spec's, computed above.
#[test]
fn skinned_samples_pose_as_the_spec_computes_at_three_times() {
    let Some(dir) = samples_dir("gltf-skins", "the glTF skinning check") else {
        return;
    };
    for name in ["SimpleSkin", "RiggedSimple"] {
        let path = dir.join(name).join(format!("{name}.gltf"));
        let spec = spec::File::open(&path);
        let mesh = farol_gltf::load(&path, None).unwrap().mesh;
        let skeleton = mesh.skeleton.as_ref().expect("a skeleton");
        let buffer = &mesh.parts[0].buffer;
        let skin = buffer.skin().expect("skinned vertices");
        // A mesh without normals is unwelded (flat normals, the spec's rule):
        // farol's vertex k is then the index list's k-th.
        let indices = spec.indices();
        let source = |k: usize| {
            if buffer.vertices().len() == indices.len() {
                indices[k]
            } else {
                k
            }
        };
        // The worst vertex of `skeleton`'s pose at `t` against the spec's.
        let worst_at = |skeleton: &farol_core::Skeleton, t: f64| {
            let want = spec.skinned(t);
            let pose = skeleton.pose((t * f64::from(farol_gltf::FPS)) as f32);
            let mut worst = 0.0f64;
            for (v, (vertex, s)) in buffer.vertices().iter().zip(skin).enumerate() {
                let (got, _) =
                    farol_core::animation::skin(s, &pose, vertex.position, vertex.normal);
                let d = (0..3)
                    .map(|k| (f64::from(got[k]) - want[source(v)][k]).abs())
                    .fold(0.0, f64::max);
                worst = worst.max(d);
            }
            worst
        };
        // The check fails on a deliberate mistake: the inverse bind
        // matrices dropped (as the course's students' skinning from the
        // identity does, in effect).
        let mut wrong = skeleton.clone();
        for b in &mut wrong.bones {
            b.inverse_pose = farol_core::glam::Mat4::IDENTITY;
        }
        assert!(
            worst_at(&wrong, 1.1) > 0.1,
            "{name}: the check sees dropped bind matrices"
        );
        for t in [0.3f64, 1.1, 2.45] {
            let want = spec.skinned(t);
            assert!(
                buffer.vertices().len() == want.len() || buffer.vertices().len() == indices.len(),
                "{name}: vertex for vertex"
            );
            let pose = skeleton.pose((t * f64::from(farol_gltf::FPS)) as f32);
            let mut worst = 0.0f64;
            for (v, (vertex, s)) in buffer.vertices().iter().zip(skin).enumerate() {
                let (got, _) =
                    farol_core::animation::skin(s, &pose, vertex.position, vertex.normal);
                let d = (0..3)
                    .map(|k| (f64::from(got[k]) - want[source(v)][k]).abs())
                    .fold(0.0, f64::max);
                worst = worst.max(d);
            }
            assert!(
                worst < 1e-4,
                "{name} at {t} s: a vertex {worst} off the spec's"
            );
            eprintln!("{name} at {t} s: every vertex within {worst:.2e} of the spec's");
        }
    }
}

/// TextureCoordinateTest's four quads, seen square-on: at points inside
/// each, every renderer draws the base colour × the texel the glTF spec
/// says (UV origin at the image's top left), found here from the file's
/// own positions and UVs and its image decoded here, unflipped. The same
/// probes with `v` read bottom-up (the course's convention, the mistake an
/// importer that forgets glTF's origin makes) do not match.
#[test]
fn texture_coordinates_keep_gltf_s_top_left_origin_on_every_renderer() {
    use base64::Engine;
    let Some(dir) = samples_dir("gltf-uv", "the glTF UV orientation probes") else {
        return;
    };
    let path = dir.join("TextureCoordinateTest/TextureCoordinateTest.gltf");
    let file = spec::File::open(&path);
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    let uri = json["images"][0]["uri"].as_str().unwrap();
    let (_, data) = uri.split_once(";base64,").unwrap();
    let image = image::load_from_memory(
        &base64::engine::general_purpose::STANDARD
            .decode(data)
            .unwrap(),
    )
    .unwrap()
    .to_rgba8();
    const SIZE: u32 = 480;
    const HALF: f64 = 1.5;
    let mesh = Arc::new(farol_gltf::load(&path, None).unwrap().mesh);
    let world = || {
        let mut w = farol_core::World::new();
        let mut camera = farol_conformance::scenes::ortho_camera(SIZE, SIZE);
        camera.projection = farol_core::Projection::Matrix(
            farol_core::glam::camera::rh::proj::opengl::orthographic(
                -1.5, 1.5, -1.5, 1.5, 0.1, 10.0,
            ),
        );
        w.add(
            farol_core::Entity::camera("cam", camera)
                .with_position(farol_core::glam::Vec3::new(0.0, 0.0, 5.0)),
        );
        // No light: each pixel is the base colour × the texel.
        w.add(farol_core::Entity::model("test", Arc::clone(&mesh)));
        w
    };
    let images = farol_conformance::render_everywhere(world, SIZE, SIZE);
    let mut checked = 0;
    let mut flipped_off = 0;
    for m in json["meshes"].as_array().unwrap() {
        let p = &m["primitives"][0];
        let Some(uv) = p["attributes"]["TEXCOORD_0"].as_u64() else {
            continue;
        };
        let positions = file.accessor(p["attributes"]["POSITION"].as_u64().unwrap() as usize);
        let uvs = file.accessor(uv as usize);
        let factor = &json["materials"][p["material"].as_u64().unwrap() as usize]["pbrMetallicRoughness"]
            ["baseColorFactor"];
        let factor: Vec<f64> = factor
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        // An axis-aligned quad: u and v each linear in x and y, fitted
        // from its corners (least squares on four points, exact here).
        let fit = |k: usize| {
            let n = positions.len() as f64;
            let mean = |f: &dyn Fn(usize) -> f64| (0..positions.len()).map(f).sum::<f64>() / n;
            let (mx, my, mt) = (
                mean(&|i| positions[i][0]),
                mean(&|i| positions[i][1]),
                mean(&|i| uvs[i][k]),
            );
            let cov = |a: &dyn Fn(usize) -> f64, b: &dyn Fn(usize) -> f64| {
                (0..positions.len()).map(|i| a(i) * b(i)).sum::<f64>()
            };
            let dx = |i: usize| positions[i][0] - mx;
            let dy = |i: usize| positions[i][1] - my;
            let dt = |i: usize| uvs[i][k] - mt;
            let (sxx, syy, sxy, sxt, syt) = (
                cov(&dx, &dx),
                cov(&dy, &dy),
                cov(&dx, &dy),
                cov(&dx, &dt),
                cov(&dy, &dt),
            );
            let det = sxx * syy - sxy * sxy;
            let (a, b) = ((sxt * syy - syt * sxy) / det, (syt * sxx - sxt * sxy) / det);
            move |x: f64, y: f64| mt + a * (x - mx) + b * (y - my)
        };
        let (u_at, v_at) = (fit(0), fit(1));
        let (x0, x1) = (
            positions.iter().map(|p| p[0]).fold(f64::MAX, f64::min),
            positions.iter().map(|p| p[0]).fold(f64::MIN, f64::max),
        );
        let (y0, y1) = (
            positions.iter().map(|p| p[1]).fold(f64::MAX, f64::min),
            positions.iter().map(|p| p[1]).fold(f64::MIN, f64::max),
        );
        let (w, h) = (image.width() as i64, image.height() as i64);
        // Texels a pixel spans: the neighbourhood that must be one colour.
        let pixels_across = (x1 - x0) / (2.0 * HALF) * f64::from(SIZE);
        let texels_across = (u_at(x1, y0) - u_at(x0, y0)).abs() * w as f64;
        let reach = (2.0 * texels_across / pixels_across).ceil() as i64 + 2;
        for i in 1..40 {
            for j in 1..40 {
                let x = x0 + (x1 - x0) * (f64::from(i) / 40.0);
                let y = y0 + (y1 - y0) * (f64::from(j) / 40.0);
                // The pixel whose centre is nearest.
                let px = ((x + HALF) / (2.0 * HALF) * f64::from(SIZE)).floor() as u32;
                let py = ((HALF - y) / (2.0 * HALF) * f64::from(SIZE)).floor() as u32;
                let (cx, cy) = (
                    (f64::from(px) + 0.5) / f64::from(SIZE) * 2.0 * HALF - HALF,
                    HALF - (f64::from(py) + 0.5) / f64::from(SIZE) * 2.0 * HALF,
                );
                let texel_of = |v: f64| {
                    let (tx, ty) = (
                        (u_at(cx, cy) * w as f64).floor() as i64,
                        (v * h as f64).floor() as i64,
                    );
                    // Only where the texel's neighbourhood is one colour
                    // (no filtering between colours to model).
                    let at = |dx: i64, dy: i64| {
                        image
                            .get_pixel(
                                (tx + dx).clamp(0, w - 1) as u32,
                                (ty + dy).clamp(0, h - 1) as u32,
                            )
                            .0
                    };
                    let c = at(0, 0);
                    let uniform =
                        (-reach..=reach).all(|dy| (-reach..=reach).all(|dx| at(dx, dy) == c));
                    uniform.then_some(c)
                };
                let expect = |texel: [u8; 4]| -> [i32; 3] {
                    std::array::from_fn(|k| {
                        (factor[k] * f64::from(texel[k]) / 255.0 * 255.0).round() as i32
                    })
                };
                let v = v_at(cx, cy);
                if let Some(texel) = texel_of(v) {
                    let want = expect(texel);
                    for (name, img) in &images {
                        let got = img.get_pixel(px, py).0;
                        let off = (0..3)
                            .map(|k| (i32::from(got[k]) - want[k]).abs())
                            .max()
                            .unwrap_or(0);
                        assert!(
                            off <= 3,
                            "{name}: ({px}, {py}) is {got:?}, the spec's texel gives {want:?}"
                        );
                    }
                    checked += 1;
                }
                // The mistake: v read from the bottom of the image.
                if let Some(texel) = texel_of(1.0 - v) {
                    let want = expect(texel);
                    let got = images[3].1.get_pixel(px, py).0;
                    if (0..3).any(|k| (i32::from(got[k]) - want[k]).abs() > 3) {
                        flipped_off += 1;
                    }
                }
            }
        }
    }
    assert!(checked >= 2000, "{checked} probes on uniform texels");
    assert!(
        flipped_off >= 20,
        "the flipped reading differs at {flipped_off} probes"
    );
    eprintln!(
        "{checked} probes match the spec's texel on every renderer; read flipped, {flipped_off} would not"
    );
}

/// glTF's alphaMode MASK, on all four renderers against the end-to-end
/// oracle: a quad whose texture's alpha is a checker of 0.2 and 0.9, cut
/// at 0.5, in front of a red one. Where the alpha is below the cut-off the
/// fragment is discarded, depth and colour (the red quad shows through);
/// elsewhere it is drawn opaque. The file is one farol writes
/// (`farol_gltf::to_glb`), so the test needs no sample; drawn without its
/// mask, the reference fails the oracle.
/// `mesh` written by farol's exporter to `NAME.glb` in the test's own
/// folder, and a scene file `NAME.toml` there of `scene`'s text, `{mesh}`
/// standing for the .glb's path: what the next tests draw (through the
/// importer, as a user's file is).
fn glb_scene(name: &str, mesh: &farol_core::Mesh, scene: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("gltf-{name}"));
    std::fs::create_dir_all(&dir).unwrap();
    let glb = dir.join(format!("{name}.glb"));
    farol_gltf::write_glb(mesh, &glb).unwrap();
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(&file, scene.replace("{mesh}", &format!("{glb:?}"))).unwrap();
    file
}

/// An oracle's expected pixels, each held to `bar`.
fn marks(oracle: SceneOracle, bar: u8) -> Vec<Option<([u8; 4], u8)>> {
    oracle
        .expected_marked()
        .into_iter()
        .map(|p| p.map(|m| (m.color, bar)))
        .collect()
}

/// `file` drawn on all four renderers, each within `expected` on every
/// pixel compared and comparing at least `min` (else the evidence is
/// saved, as `gltf-LABEL-RENDERER`); the images, by renderer.
fn everywhere_as_expected(
    file: &std::path::Path,
    expected: &[Option<([u8; 4], u8)>],
    min: usize,
    label: &str,
) -> [(&'static str, image::RgbaImage); 4] {
    let s = farol_scene::load(file, 0.0).unwrap();
    let images = farol_conformance::render_everywhere(
        || farol_scene::load(file, 0.0).unwrap().world,
        s.width,
        s.height,
    );
    for (name, img) in &images {
        let (d, want) = against_each(img, expected);
        if d.beyond > 0 || d.compared < min {
            farol_conformance::compare::save_evidence(&format!("gltf-{label}-{name}"), img, &want);
        }
        assert!(d.beyond == 0 && d.compared >= min, "{label}: {name}: {d}");
    }
    images
}

/// `file` drawn by the reference with `edit` applied to every part's
/// material of every model: a deliberate mistake.
fn reference_with(
    file: &std::path::Path,
    edit: impl Fn(usize, &mut farol_core::Material),
) -> image::RgbaImage {
    let mut s = farol_scene::load(file, 0.0).unwrap();
    let ids: Vec<_> = s.world.entities().map(|(id, _)| id).collect();
    for id in ids {
        if let Some(model) = s.world.get_mut(id).and_then(|e| e.as_model_mut()) {
            let mut m = farol_core::Mesh::clone(&model.mesh);
            for (i, part) in m.parts.iter_mut().enumerate() {
                edit(i, &mut part.material);
            }
            model.mesh = Arc::new(m);
        }
    }
    ReferenceRenderer::new(s.width, s.height)
        .render(&mut s.world)
        .unwrap()
}

#[test]
fn an_alpha_mask_cuts_on_every_renderer_as_the_oracle_says() {
    use farol_core::glam::{Vec2, Vec4};
    use farol_core::{Material, Mesh, TextureSource};
    // Four cells of 16 × 16 texels: bilinear filtering mixes alphas only
    // along their edges.
    let checker = image::RgbaImage::from_fn(32, 32, |x, y| {
        let a = if (x / 16 + y / 16) % 2 == 0 { 51 } else { 230 };
        image::Rgba([40, 200, 240, a])
    });
    let pixels = farol_core::Pixels::from_top_down("checker", checker).unwrap();
    let mut mesh = Mesh::new();
    let back = farol_conformance::scenes::quad(Vec2::splat(-1.0), Vec2::splat(1.0), -0.5);
    mesh.add_buffer(
        Arc::new(back),
        Material::with_color(Vec4::new(1.0, 0.0, 0.0, 1.0)),
    );
    let mut masked = Material::new();
    masked.set_texture(Some(TextureSource::Pixels(Arc::new(pixels))));
    masked.set_alpha_cutoff(Some(0.5));
    let front = farol_conformance::scenes::quad(Vec2::splat(-0.8), Vec2::splat(0.8), 0.0);
    mesh.add_buffer(Arc::new(front), masked);
    let file = glb_scene(
        "mask",
        &mesh,
        "[render]\nsize = [96, 96]\nclear = [0.0, 0.0, 0.0]\n\n[camera]\nposition = [0.0, 0.0, 3.0]\nfov_y = 60.0\nnear = 0.1\nfar = 10.0\n\n\
         [world]\nambient = [1.0, 1.0, 1.0]\n\n[[model]]\nmesh = {mesh}\nculling = false\n",
    );
    let expected = marks(SceneOracle::at(&file, None, 0.0).unwrap(), 2);
    // The oracle itself: red through the cut texels, the texture's colour
    // (opaque) on the others.
    let red = expected
        .iter()
        .flatten()
        .filter(|(c, _)| c[0] > 200 && c[2] < 50)
        .count();
    let cyan = expected
        .iter()
        .flatten()
        .filter(|(c, _)| c[2] > 200 && c[0] < 80)
        .count();
    assert!(
        red > 600 && cyan > 600,
        "the oracle sees {red} red and {cyan} cyan pixels"
    );
    everywhere_as_expected(&file, &expected, 4000, "mask");
    // Without its mask the front quad blends its alpha: the oracle sees it.
    let wrong = reference_with(&file, |_, m| m.set_alpha_cutoff(None));
    assert!(
        against_each(&wrong, &expected).0.beyond > 1000,
        "the oracle sees a missing mask"
    );
}

/// A quad from `(x0, y0)` to `(x1, y1)` at `z = 0`, facing +Z, its texture
/// coordinates from `uv0` to `uv1`.
fn uv_quad(lo: [f32; 2], hi: [f32; 2], uv0: f32, uv1: f32) -> farol_core::Buffer {
    use farol_core::glam::{Vec2, Vec3};
    let v = |x: f32, y: f32, u: f32, t: f32| {
        farol_core::Vertex::new(Vec3::new(x, y, 0.0), Vec2::new(u, t), Vec3::Z)
    };
    farol_core::Buffer::new(
        vec![
            v(lo[0], lo[1], uv0, uv0),
            v(hi[0], lo[1], uv1, uv0),
            v(hi[0], hi[1], uv1, uv1),
            v(lo[0], hi[1], uv0, uv1),
        ],
        vec![0, 1, 2, 0, 2, 3],
    )
    .unwrap()
}

#[test]
fn samplers_wrap_and_filter_on_every_renderer_as_the_oracle_says() {
    use farol_core::{Filter, Material, Mesh, Sampler, TextureSource, Wrap};
    // The camera sees [−1, 1]² at z = 0 over 96 × 96 pixels: 48 pixels a
    // unit, so every quad's edges and texel boundaries below lie on pixel
    // edges, never through a pixel's centre.
    let px = |p: f32| p / 48.0;
    // A 4 × 4 image of 16 colours, magnified 4 pixels a texel: UVs from
    // −0.5 to 2 over 40 pixels show each wrap mode past both edges.
    let colours = image::RgbaImage::from_fn(4, 4, |x, y| {
        image::Rgba([(40 + 60 * x) as u8, (40 + 60 * y) as u8, 140, 255])
    });
    // A 60 × 60 checker of single texels over 40 pixels (λ = log2 1.5):
    // minified, pixel centres a quarter texel from every boundary.
    let checker = image::RgbaImage::from_fn(60, 60, |x, y| {
        if (x + y) % 2 == 0 {
            image::Rgba([250, 250, 250, 255])
        } else {
            image::Rgba([10, 10, 10, 255])
        }
    });
    let pixels = |name: &str, img: &image::RgbaImage| {
        Some(TextureSource::Pixels(Arc::new(
            farol_core::Pixels::from_top_down(name, img.clone()).unwrap(),
        )))
    };
    let sampler = |wrap_u, wrap_v, mag, min, mipmap| Sampler {
        wrap_u,
        wrap_v,
        mag,
        min,
        mipmap,
    };
    use Filter::{Linear, Nearest};
    let cases = [
        // Top left: clamped along u, mirrored along v, nearest.
        (
            [-44.0, 4.0],
            -0.5,
            2.0,
            &colours,
            sampler(
                Wrap::ClampToEdge,
                Wrap::MirroredRepeat,
                Nearest,
                Nearest,
                None,
            ),
        ),
        // Top right: mirrored along u, clamped along v, bilinear.
        (
            [4.0, 4.0],
            -0.5,
            2.0,
            &colours,
            sampler(
                Wrap::MirroredRepeat,
                Wrap::ClampToEdge,
                Linear,
                Linear,
                None,
            ),
        ),
        // Bottom left: minified, level 0 alone, nearest (the checker kept).
        (
            [-44.0, -44.0],
            0.0,
            1.0,
            &checker,
            sampler(Wrap::Repeat, Wrap::Repeat, Linear, Nearest, None),
        ),
        // Bottom right: minified, the nearest level (1), bilinear.
        (
            [4.0, -44.0],
            0.0,
            1.0,
            &checker,
            sampler(Wrap::Repeat, Wrap::Repeat, Linear, Linear, Some(Nearest)),
        ),
    ];
    let mut mesh = Mesh::new();
    for (i, (at, uv0, uv1, img, s)) in cases.iter().enumerate() {
        let mut m = Material::new();
        m.set_texture(pixels(&format!("case {i}"), img));
        m.set_sampler(*s);
        let quad = uv_quad(
            [px(at[0]), px(at[1])],
            [px(at[0] + 40.0), px(at[1] + 40.0)],
            *uv0,
            *uv1,
        );
        mesh.add_buffer(Arc::new(quad), m);
    }
    // tan(fov / 2) = 1 / 3: the camera at z = 3 sees [−1, 1]².
    let fov = 2.0 * (1.0f64 / 3.0).atan().to_degrees();
    let file = glb_scene(
        "samplers",
        &mesh,
        &format!(
            "[render]\nsize = [96, 96]\nclear = [0.0, 0.0, 0.0]\n\n[camera]\nposition = [0.0, 0.0, 3.0]\nfov_y = {fov}\nnear = 0.1\nfar = 10.0\n\n\
             [world]\nambient = [1.0, 1.0, 1.0]\n\n[[model]]\nmesh = {{mesh}}\nculling = false\n"
        ),
    );
    let expected = marks(SceneOracle::at(&file, None, 0.0).unwrap(), 2);
    everywhere_as_expected(&file, &expected, 4 * 1500, "samplers");
    // Each quad drawn through the course's sampler instead is far off the
    // oracle: it sees every sampler.
    for case in 0..cases.len() {
        let img = reference_with(&file, |i, m| {
            if i == case {
                m.set_sampler(Sampler::COURSE);
            }
        });
        let off = against_each(&img, &expected).0.beyond;
        assert!(
            off > 150,
            "case {case} through the course's sampler: {off} pixels off"
        );
    }
}

#[test]
fn a_normal_map_s_scale_bends_the_normal_on_every_renderer_as_the_oracle_says() {
    use farol_core::{Material, Mesh};
    // An 8 × 8 map of normals tilted along x and y by the texel's place.
    let map = image::RgbaImage::from_fn(8, 8, |x, y| {
        image::Rgba([(40 + 25 * x) as u8, (215 - 25 * y) as u8, 200, 255])
    });
    let mut m = Material::with_color(farol_core::glam::Vec4::new(0.9, 0.8, 0.7, 1.0));
    m.set_shininess(20);
    m.set_normal_texture(Some(
        Arc::new(farol_core::Pixels::from_top_down("tilted", map).unwrap()).into(),
    ));
    m.set_normal_scale(0.35);
    let mut mesh = Mesh::new();
    mesh.add_buffer(Arc::new(uv_quad([-0.9, -0.9], [0.9, 0.9], 0.0, 1.0)), m);
    let file = glb_scene(
        "normal-scale",
        &mesh,
        "[render]\nsize = [96, 96]\nclear = [0.0, 0.0, 0.0]\n\n[camera]\nposition = [0.0, 0.0, 3.0]\nfov_y = 45.0\nnear = 0.1\nfar = 10.0\n\n\
         [world]\nambient = [0.1, 0.1, 0.1]\n\n[[model]]\nmesh = {mesh}\n\n\
         [[light]]\nkind = \"directional\"\ndirection = [0.6, 0.3, 1.0]\ncolor = [1.0, 1.0, 1.0]\n",
    );
    let s = farol_scene::load(&file, 0.0).unwrap();
    assert_eq!(
        s.world
            .entities()
            .find_map(|(_, e)| e.as_model())
            .unwrap()
            .mesh
            .parts[0]
            .material
            .normal_scale(),
        0.35,
        "the scale comes through the .glb"
    );
    // Magnified, bilinear: the normal-mapped bar is the plain one here.
    let expected = marks(SceneOracle::at(&file, None, 0.0).unwrap(), 2);
    everywhere_as_expected(&file, &expected, 3000, "normal-scale");
    // Drawn at scale 1 instead, the map is off the oracle: it sees the scale.
    let wrong = reference_with(&file, |_, m| m.set_normal_scale(1.0));
    let off = against_each(&wrong, &expected).0.beyond;
    assert!(off > 1000, "the map at scale 1: {off} pixels off");
}

#[test]
fn a_masked_part_casts_a_masked_shadow_on_every_renderer_as_the_oracle_says() {
    use farol_core::glam::{Vec2, Vec4};
    use farol_core::{Material, Mesh, TextureSource};
    // A 4 × 4 grid of holes: alpha 0.1 and 0.9 cells, magnified.
    let grid = image::RgbaImage::from_fn(32, 32, |x, y| {
        let a = if (x / 8 + y / 8) % 2 == 0 { 25 } else { 230 };
        image::Rgba([240, 200, 60, a])
    });
    let mut mesh = Mesh::new();
    // The floor, z = −1 (the camera looks down at it along −z).
    let floor = farol_conformance::scenes::quad(Vec2::splat(-2.0), Vec2::splat(2.0), -1.0);
    mesh.add_buffer(
        Arc::new(floor),
        Material::with_color(Vec4::new(0.8, 0.8, 0.8, 1.0)),
    );
    // The masked screen above it, small in the frame, its shadow beside it.
    let mut masked = Material::new();
    masked.set_texture(Some(TextureSource::Pixels(Arc::new(
        farol_core::Pixels::from_top_down("holes", grid).unwrap(),
    ))));
    masked.set_alpha_cutoff(Some(0.5));
    masked.set_culling(false);
    let screen = farol_conformance::scenes::quad(Vec2::new(-1.2, -0.6), Vec2::new(-0.2, 0.4), 0.0);
    mesh.add_buffer(Arc::new(screen), masked);
    // A directional light's map, then a point light's cube.
    let lights = [
        (
            "directional",
            "depth_ortho = [-3.0, 3.0, -3.0, 3.0, 0.1, 20.0]\n",
            "kind = \"directional\"\ndirection = [-1.0, 0.0, 1.0]",
        ),
        (
            "point",
            "point_shadows = true\n",
            "kind = \"point\"\nposition = [1.5, 0.0, 1.5]",
        ),
    ];
    for (kind, world, light) in lights {
        let file = glb_scene(
            &format!("mask-shadow-{kind}"),
            &mesh,
            &format!(
                "[render]\nsize = [128, 128]\nclear = [0.0, 0.0, 0.0]\n\n[camera]\nposition = [0.0, 0.0, 4.0]\nfov_y = 60.0\nnear = 0.1\nfar = 20.0\n\n\
                 [world]\nambient = [0.2, 0.2, 0.2]\nshadows = true\nshadow_map_size = 512\n{world}\n\
                 [[model]]\nmesh = {{mesh}}\n\n[[light]]\n{light}\ncolor = [1.0, 1.0, 1.0]\n"
            ),
        );
        let expected = marks(SceneOracle::at(&file, None, 0.0).unwrap(), 2);
        let whole = marks(
            SceneOracle::with_whole_shadows(&file, None, 0.0).unwrap(),
            2,
        );
        let label = format!("mask-shadow-{kind}");
        for (name, img) in &everywhere_as_expected(&file, &expected, 8000, &label) {
            // A whole shadow, the mask ignored in the depth pass, is not
            // what any renderer draws: the oracle sees the holes in it.
            let off = against_each(img, &whole).0.beyond;
            assert!(
                off > 150,
                "{kind}: {name} against whole shadows: {off} pixels off"
            );
        }
    }
}

#[test]
fn a_saved_scene_matches_a_gltf_model_s_node_entities_to_its_one_section() {
    use farol_core::glam::{Vec2, Vec4};
    use farol_core::{Material, Mesh};
    let mut mesh = Mesh::new();
    let quad = farol_conformance::scenes::quad(Vec2::splat(-0.5), Vec2::splat(0.5), 0.0);
    mesh.add_buffer(
        Arc::new(quad),
        Material::with_color(Vec4::new(0.2, 0.4, 0.8, 1.0)),
    );
    let quad_xml = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes/meshes/quad.msh.xml");
    let file = glb_scene(
        "saved",
        &mesh,
        &format!(
            "[render]\nsize = [32, 32]\n\n[camera]\nposition = [0.0, 0.0, 3.0]\n\n[[model]]\nmesh = {{mesh}}\n\n[[model]]\nmesh = {quad_xml:?}\nposition = [1.0, 0.0, 0.0]\n"
        ),
    );
    // The .glb given a second node of the same mesh, one up.
    let glb = file.with_extension("glb");
    let bytes = std::fs::read(&glb).unwrap();
    let json_len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let mut doc: serde_json::Value = serde_json::from_slice(&bytes[20..20 + json_len]).unwrap();
    doc["nodes"] = serde_json::json!([{"mesh": 0}, {"mesh": 0, "translation": [0.0, 1.0, 0.0]}]);
    doc["scenes"] = serde_json::json!([{"nodes": [0, 1]}]);
    let mut json = serde_json::to_vec(&doc).unwrap();
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let bin = &bytes[20 + json_len..];
    let mut out = Vec::new();
    out.extend_from_slice(&bytes[..8]);
    out.extend(((12 + 8 + json.len() + bin.len()) as u32).to_le_bytes());
    out.extend((json.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(&json);
    out.extend(bin);
    std::fs::write(&glb, out).unwrap();
    let scene = farol_scene::SceneFile::load(&file).unwrap();
    let mut world = scene.build(&file, 0.0).unwrap().world;
    // The .glb's two nodes: a root and two model entities; then the quad.
    let models: Vec<_> = world
        .entities()
        .filter(|(_, e)| e.as_model().is_some())
        .map(|(id, e)| (id, e.parent().is_some()))
        .collect();
    assert_eq!(
        models.iter().map(|m| m.1).collect::<Vec<_>>(),
        [true, true, false]
    );
    // The quad's colour edited: the second section takes it, the first
    // keeps the .glb's.
    let red = Vec4::new(1.0, 0.0, 0.0, 1.0);
    let quad_id = models[2].0;
    let model = world.get_mut(quad_id).unwrap().as_model_mut().unwrap();
    let mut edited = (*model.mesh).clone();
    edited.parts[0].material.set_color(red);
    model.mesh = Arc::new(edited);
    let saved = scene.with_world(&world);
    assert_eq!(saved.model[1].color, Some(red.to_array()));
    assert_eq!(saved.model[0].color, Some([0.2, 0.4, 0.8, 1.0]));
}
