//! The course's blend modes on every renderer, against the blend equation
//! computed here on the CPU: `tests/scenes/blend-modes.toml` draws three
//! quads of alpha 0.5 over an opaque background, with no lights (each
//! fragment's colour is its material's), and each quad's centre must be
//!
//! - alpha, `(SRC_ALPHA, ONE_MINUS_SRC_ALPHA)`: `src·α + dst·(1 − α)`;
//! - add, `(SRC_ALPHA, ONE)`: `src·α + dst` (farol once used `(ONE, ONE)`,
//!   `src + dst`, which this test tells apart);
//! - mul, `(ZERO, SRC_COLOR)`: `dst·src`;
//!
//! the same factors for colour and alpha, within 1/255.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::path::Path;

use farol_conformance::fixtures::{BLEND_BACKGROUND, BLEND_QUAD_X, BLEND_QUADS};
use farol_core::BlendMode;
use farol_core::glam::{Vec3, Vec4};
use farol_core::lighting::to_rgba8;
use farol_core::uniforms::UniformId;

fn scene() -> farol_scene::Scene {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/blend-modes.toml");
    farol_scene::load(&file, 0.0).unwrap()
}

/// The blend equation of `mode`, on colours in 0..1.
fn blend(mode: BlendMode, src: Vec4, dst: Vec4) -> Vec4 {
    match mode {
        BlendMode::Alpha => src * src.w + dst * (1.0 - src.w),
        BlendMode::Add => src * src.w + dst,
        BlendMode::Mul => dst * src,
    }
}

#[test]
fn every_renderer_blends_by_the_courses_equations() {
    let s = scene();
    let (w, h) = (s.width, s.height);
    // Where each quad's centre lands: its draw's mvp, from what core records.
    let recorded = farol_conformance::record(&mut scene().world);
    assert_eq!(recorded.draws.len(), 1 + BLEND_QUADS.len());
    let centres: Vec<(u32, u32)> = BLEND_QUAD_X
        .iter()
        .enumerate()
        .map(|(i, [x0, x1])| {
            let mvp = recorded.draws[i + 1].uniforms.mat4(UniformId::MVP);
            let ndc = mvp.project_point3(Vec3::new(0.5 * (x0 + x1), 0.0, 0.0));
            (
                ((ndc.x + 1.0) * 0.5 * w as f32) as u32,
                ((1.0 - ndc.y) * 0.5 * h as f32) as u32,
            )
        })
        .collect();
    let renders = farol_conformance::render_everywhere(|| scene().world, w, h);
    // The background as the target holds it: quantized to RGBA8.
    let dst = Vec4::from_array(
        to_rgba8(Vec4::from_array(BLEND_BACKGROUND)).map(|c| f32::from(c) / 255.0),
    );
    for (renderer, img) in &renders {
        for ((mode, color), &(x, y)) in BLEND_QUADS.iter().zip(&centres) {
            let src = Vec4::from_array(*color);
            let want = to_rgba8(blend(*mode, src, dst));
            let got = img.get_pixel(x, y).0;
            println!("{renderer} {mode:?} at ({x}, {y}): {got:?}, the equation gives {want:?}");
            assert!(
                got.iter().zip(want).all(|(g, w)| g.abs_diff(w) <= 1),
                "{renderer}: {mode:?} at ({x}, {y}) is {got:?}, the equation gives {want:?}"
            );
        }
        // The add quad is not `(ONE, ONE)`: that would have been brighter by
        // half the source in every channel.
        let one_one = to_rgba8(Vec4::from_array(BLEND_QUADS[1].1) + dst);
        let (x, y) = centres[1];
        assert_ne!(
            img.get_pixel(x, y).0,
            one_one,
            "{renderer}: add is (ONE, ONE)"
        );
    }
}

/// The frame draws the opaque parts first and the transparent ones back to
/// front, whatever the file's order (`tests/scenes/transparent-order.toml`
/// lists the near red quad first, the far blue one next and the opaque
/// background last). Where the two quads overlap every renderer must show
/// red over (blue over the background); in the file's order it would be blue
/// over red.
#[test]
fn every_renderer_draws_transparent_parts_back_to_front() {
    use farol_conformance::fixtures::ORDER_QUADS;
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/transparent-order.toml");
    let load = || farol_scene::load(&file, 0.0).unwrap();
    let s = load();
    let (w, h) = (s.width, s.height);
    let recorded = farol_conformance::record(&mut load().world);
    // Core's order: background, blue, red.
    let colors: Vec<[f32; 4]> = recorded
        .draws
        .iter()
        .map(|d| d.part.material.color().to_array())
        .collect();
    assert_eq!(
        colors,
        [ORDER_QUADS[2].3, ORDER_QUADS[1].3, ORDER_QUADS[0].3]
    );
    let mvp = recorded.draws[0].uniforms.mat4(UniformId::MVP);
    let at = |x: f32, y: f32, z: f32| {
        let ndc = mvp.project_point3(Vec3::new(x, y, z));
        (
            ((ndc.x + 1.0) * 0.5 * w as f32) as u32,
            ((1.0 - ndc.y) * 0.5 * h as f32) as u32,
        )
    };
    let q = |c: [u8; 4]| Vec4::from_array(c.map(|v| f32::from(v) / 255.0));
    let alpha = |src: [f32; 4], dst: Vec4| {
        q(to_rgba8(blend(
            BlendMode::Alpha,
            Vec4::from_array(src),
            dst,
        )))
    };
    let background = q(to_rgba8(Vec4::from_array(ORDER_QUADS[2].3)));
    // Each blend lands in the 8-bit target before the next reads it.
    let sorted = to_rgba8(alpha(ORDER_QUADS[0].3, alpha(ORDER_QUADS[1].3, background)));
    let in_file_order = to_rgba8(alpha(ORDER_QUADS[1].3, alpha(ORDER_QUADS[0].3, background)));
    let (x, y) = at(0.0, 0.0, 0.0);
    let renders = farol_conformance::render_everywhere(|| load().world, w, h);
    for (renderer, img) in &renders {
        let got = img.get_pixel(x, y).0;
        println!(
            "{renderer}: overlap at ({x}, {y}) is {got:?}; sorted {sorted:?}, file order {in_file_order:?}"
        );
        assert!(
            got.iter().zip(sorted).all(|(g, s)| g.abs_diff(s) <= 1),
            "{renderer}: the overlap is {got:?}, back to front gives {sorted:?} (the file's order {in_file_order:?})"
        );
    }
}
