//! Lights at scale (`farol_core::clusters`): past `MAX_LIGHTS`, the frame reads
//! its lights from the light buffer through the cluster grid, with one program
//! for every count.
//!
//! - On every renderer (GL, wgpu on Vulkan and on GL, the reference), the
//!   clustered loop and the brute-force loop (one cluster listing every
//!   light, `ClusterSettings::BRUTE_FORCE`) give images within 1/255 of each
//!   other, over 200 ranged point lights, two spot lights and a sun on a floor
//!   of bunnies (in fact identical, as measured); the GPU images are within
//!   2/255 of the reference's but on at most 2 % of pixels (the silhouettes:
//!   no edge mask here), with a mean under 0.2/255.
//! - Changing the light count builds no program: the GL context's live
//!   program objects and each wgpu renderer's pipelines are counted before
//!   and after frames of 5 to 1,024 lights.
//! - Every frame past `MAX_LIGHTS` draws with the clustered variant and hands
//!   every light to the device; at `MAX_LIGHTS` or fewer, the course's path.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use farol_conformance::compare::images;
use farol_conformance::{record, render_everywhere};
use farol_core::{Builtin, ClusterSettings, MAX_LIGHTS, ProgramRef, World};

/// The many-lights scene (`farol demo lights`) with `count` lights, `size`,
/// and `extra` scene-file text appended (more lights).
fn world(count: usize, size: [u32; 2], extra: &str) -> World {
    farol_bench::many_lights(count, size[0], size[1], 0.7, extra).unwrap()
}

const SPOTS: &str = "[[light]]\nkind = \"spot\"\nposition = [-1.5, 2.5, 1.0]\ndirection = [0.4, -1.0, -0.3]\n\
                     inner_angle = 10.0\nouter_angle = 25.0\ncolor = [1.0, 0.9, 0.7]\nlinear_attenuation = 0.1\n\
                     [[light]]\nkind = \"spot\"\nposition = [2.0, 1.5, -1.0]\ndirection = [-0.7, -0.8, 0.2]\n\
                     inner_angle = 20.0\nouter_angle = 30.0\ncolor = [0.3, 0.5, 1.0]\nlinear_attenuation = 0.2\nrange = 5.0\n";

#[test]
fn clustered_and_brute_force_agree_on_every_renderer() {
    let (w, h) = (200, 150);
    let make = |grid: ClusterSettings| {
        move || {
            let mut world = world(200, [w, h], SPOTS);
            world.set_cluster_settings(grid);
            world
        }
    };
    let clustered = render_everywhere(make(ClusterSettings::default()), w, h);
    let brute = render_everywhere(make(ClusterSettings::BRUTE_FORCE), w, h);
    // The frame is lit: not the clear colour alone.
    let (_, reference) = &clustered[3];
    let lit = reference
        .pixels()
        .filter(|p| p.0[..3].iter().any(|&c| c > 60))
        .count();
    assert!(lit > (w * h / 10) as usize, "{lit} lit pixels");
    for ((name, c), (_, b)) in clustered.iter().zip(&brute) {
        let d = images(c, b, 1);
        println!("{name}: clustered against brute force: {d}");
        assert_eq!(d.beyond, 0, "{name}: clustered and brute force differ: {d}");
    }
    // Without an edge mask: 25 bunnies' silhouettes at 200 × 150, where
    // rasterizers disagree on coverage (the edge-masked, oracle-checked
    // comparison of a clustered frame is tests/scenes/many-lights.toml's).
    for (name, image) in &clustered[..3] {
        let d = images(image, reference, 2);
        println!("{name}: clustered against the reference's: {d}");
        assert!(
            d.beyond as f64 <= 0.02 * d.compared as f64 && d.mean < 0.2,
            "{name} against the reference: {d}"
        );
    }
}

#[test]
fn past_max_lights_every_light_reaches_the_device_through_the_clustered_variant() {
    for count in [MAX_LIGHTS - 1, MAX_LIGHTS + 1, 300] {
        // The sun makes one more.
        let lights = count + 1;
        let frame = record(&mut world(count, [64, 48], ""));
        let lit: Vec<_> = frame
            .screen_draws()
            .into_iter()
            .filter(|d| matches!(d.program, ProgramRef::Builtin(b) if b.is_lighting()))
            .collect();
        assert_eq!(lit.len(), 26, "the floor and the bunnies");
        for d in &lit {
            if lights > MAX_LIGHTS {
                assert!(
                    matches!(d.program, ProgramRef::Builtin(b) if b.clustered() == Some(true)),
                    "{:?}",
                    d.program
                );
                assert_eq!(d.light_buffer.len(), lights);
            } else {
                assert!(
                    matches!(d.program, ProgramRef::Builtin(b) if b.clustered() == Some(false)),
                    "{:?}",
                    d.program
                );
                assert!(d.light_buffer.is_empty());
                assert_eq!(d.uniforms.lights().count(), lights);
            }
        }
    }
}

#[test]
fn changing_the_light_count_builds_no_program() {
    let (w, h) = (96, 72);
    // The first frames at 16 lights and past them make each path's
    // pipelines and programs (each made on a variant's first draw).
    let warm = [MAX_LIGHTS - 1, MAX_LIGHTS + 1];
    let counts = [64, 256, 1024, 5, 300, 17, 700];
    let mut gl = farol_gl::OffscreenRenderer::new(w, h).unwrap();
    for n in warm {
        gl.render(&mut world(n, [w, h], "")).unwrap();
    }
    // Creations, not live objects: a program deleted and built again shows.
    // (GL compiles each program on its first draw: the warm frames made
    // those of both paths.)
    let before = gl.renderer.programs_created();
    assert!(
        before > 0 && before <= Builtin::ALL.len() as u64,
        "{before} program objects for {} built-in ones",
        Builtin::ALL.len()
    );
    for n in counts {
        gl.render(&mut world(n, [w, h], "")).unwrap();
    }
    assert_eq!(gl.renderer.programs_created(), before, "GL programs");
    println!("GL: {before} program objects created before and after {counts:?} lights");
    for backend in [
        farol_wgpu::BackendChoice::Vulkan,
        farol_wgpu::BackendChoice::Gl,
    ] {
        let mut r = farol_wgpu::OffscreenRenderer::new(backend, w, h).unwrap();
        for n in warm {
            r.render(&mut world(n, [w, h], "")).unwrap();
        }
        let before = r.renderer.pipelines_created();
        assert!(before > 0, "{backend:?}: the warm frames made no pipeline");
        for n in counts {
            r.render(&mut world(n, [w, h], "")).unwrap();
        }
        assert_eq!(
            r.renderer.pipelines_created(),
            before,
            "{backend:?}: pipelines created"
        );
        println!("wgpu ({backend:?}): {before} pipelines created before and after");
    }
}
