//! The debug views (`World::set_debug_view`, `farol render --view`) on all
//! four renderers: the normals in eye and in world space, the texture
//! coordinates, the linear depth and the shadow map's texels held per pixel
//! to the end-to-end
//! oracle's own rays (`SceneOracle::expected_view`, which shares nothing
//! with the debug program); the tangents, the overdraw and a bone's weight,
//! which it does not compute, held to the reference's image. Each oracle view fails on
//! the wrong quantity (another view's image).

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::path::PathBuf;

use farol_conformance::compare::against_each;
use farol_conformance::scene_oracle::SceneOracle;
use farol_core::DebugView;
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
            let expected: Vec<Option<([u8; 4], u8)>> =
                by_oracle.iter().map(|p| p.map(|c| (c, 2))).collect();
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
