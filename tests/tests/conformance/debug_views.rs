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
