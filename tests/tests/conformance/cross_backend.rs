//! The backends against each other: every scene rendered by GL, by wgpu on
//! Vulkan and by wgpu on GL, compared over the whole image (silhouettes
//! included). Bars for each pair: at most 0.1 % of pixels with a channel
//! beyond 2/255, no pixel beyond 8/255 anywhere, and none beyond 2/255 off
//! the edge mask (from the reference's draw ids, see `compare::edge_mask`).

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::path::Path;

use farol_backends::{Backend, Headless};
use farol_conformance::compare::{edge_mask, images, max_off_edges, save_evidence};
use farol_conformance::scenes::{self, Scene};

fn render(backend: Backend, scene: &mut Scene) -> image::RgbaImage {
    Headless::new(backend, scene.width, scene.height)
        .unwrap()
        .render(&mut scene.world)
        .unwrap()
}

#[test]
fn gl_and_wgpu_render_matching_images() {
    let texture =
        scenes::checker_texture(&Path::new(env!("CARGO_TARGET_TMPDIR")).join("cross-textures"));
    let makers: Vec<Box<dyn Fn() -> Scene>> = vec![
        Box::new(scenes::lit_sphere),
        Box::new(scenes::scaled_sphere),
        Box::new(scenes::max_lights),
        Box::new(|| scenes::textured_quad(&texture, true)),
        Box::new(|| scenes::textured_quad(&texture, false)),
        Box::new(scenes::zero_lights),
    ];
    for make in makers {
        let name = make().name;
        let probe = make();
        let mut reference = farol_reference::ReferenceRenderer::new(probe.width, probe.height);
        reference.render(&mut make().world).unwrap();
        let edges = edge_mask(reference.draw_ids(), probe.width, probe.height);
        let renders = Backend::GPUS.map(|b| (b.label(), render(b, &mut make())));
        for i in 0..renders.len() {
            for j in i + 1..renders.len() {
                let ((a_name, a), (b_name, b)) = (&renders[i], &renders[j]);
                let d = images(a, b, 2);
                let off = max_off_edges(a, b, &edges);
                println!("{name}: {a_name} vs {b_name}: {d}, max off edges {off}/255");
                if d.beyond * 1000 > d.compared || d.max > 8 || off > 2 {
                    let dir = save_evidence(&format!("{name}-{a_name}-vs-{b_name}"), a, b);
                    panic!(
                        "{name}: {a_name} vs {b_name}: {d}; images in {}",
                        dir.display()
                    );
                }
            }
        }
    }
}

#[test]
fn each_camera_clears_its_own_viewport_on_every_backend() {
    let make = scenes::two_cameras;
    let s = make();

    let reference = farol_reference::ReferenceRenderer::new(s.width, s.height)
        .render(&mut make().world)
        .unwrap();
    let renders = Backend::GPUS.map(|b| (b.label(), render(b, &mut make())));
    let rgba = |c: farol_core::glam::Vec3| {
        let q = |v: f32| (v * 255.0).round() as u8;
        [q(c.x), q(c.y), q(c.z), 255]
    };
    // Background corners: the left camera's alone, then the overlap and the
    // right camera's alone, both the right camera's.
    let corners = [
        ((1, 1), scenes::LEFT_CLEAR),
        ((50, 1), scenes::RIGHT_CLEAR),
        ((94, 94), scenes::RIGHT_CLEAR),
    ];
    for (name, img) in renders.iter().chain([&("reference", reference.clone())]) {
        for ((x, y), clear) in corners {
            let want = rgba(clear);
            let got = img.get_pixel(x, y).0;
            assert!(
                got.iter().zip(want).all(|(g, w)| g.abs_diff(w) <= 1),
                "{name}: pixel ({x}, {y}) is {got:?}, its camera clears to {want:?}"
            );
        }
    }
    // The sphere is seen by both cameras: lit pixels left of the overlap and right of it.
    let lit = |cols: std::ops::Range<u32>| {
        cols.flat_map(|x| (0..s.height).map(move |y| (x, y)))
            .filter(|&(x, y)| reference.get_pixel(x, y).0[1] > 80)
            .count()
    };
    let (left, right) = (lit(0..48), lit(64..96));
    assert!(
        left > 200 && right > 200,
        "sphere pixels: {left} left, {right} right"
    );
    for (name, img) in &renders {
        let d = images(img, &reference, 2);
        println!("two-cameras: {name} vs reference: {d}");
        // The reference's bar elsewhere: 0.5 % of pixels beyond 2/255 (edges).
        if d.beyond * 200 > d.compared {
            let dir = save_evidence(&format!("two-cameras-{name}-vs-reference"), img, &reference);
            panic!(
                "two-cameras: {name} vs reference: {d}; images in {}",
                dir.display()
            );
        }
    }
}
