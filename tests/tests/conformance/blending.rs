//! The course's blend modes on every renderer, against the blend equation
//! computed here on the CPU: `tests/scenes/blend-modes.toml` draws three
//! quads of alpha 0.5 over an opaque background, with no lights (each
//! fragment's colour is its material's), and every pixel inside each quad must be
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
    // Where each quad lands: its corners through its draw's mvp, from what
    // core records; pixels whose centres lie a pixel inside it are checked.
    let recorded = farol_conformance::record(&mut scene().world);
    assert_eq!(recorded.draws.len(), 1 + BLEND_QUADS.len());
    let to_pixel = |mvp: farol_core::glam::Mat4, p: Vec3| {
        let ndc = mvp.project_point3(p);
        (
            (ndc.x + 1.0) * 0.5 * w as f32,
            (1.0 - ndc.y) * 0.5 * h as f32,
        )
    };
    let rects: Vec<[f32; 4]> = BLEND_QUAD_X
        .iter()
        .enumerate()
        .map(|(i, [x0, x1])| {
            let mvp = recorded.draws[i + 1].uniforms.mat4(UniformId::MVP);
            let (ax, ay) = to_pixel(mvp, Vec3::new(*x0, 0.5, 0.0));
            let (bx, by) = to_pixel(mvp, Vec3::new(*x1, -0.5, 0.0));
            [ax + 1.0, ay + 1.0, bx - 1.0, by - 1.0]
        })
        .collect();
    let inside = |r: &[f32; 4], x: u32, y: u32| {
        let (cx, cy) = (x as f32 + 0.5, y as f32 + 0.5);
        cx > r[0] && cx < r[2] && cy > r[1] && cy < r[3]
    };
    let renders = farol_conformance::render_everywhere(|| scene().world, w, h);
    // The background as the target holds it: quantized to RGBA8.
    let background = to_rgba8(Vec4::from_array(BLEND_BACKGROUND));
    let dst = Vec4::from_array(background.map(|c| f32::from(c) / 255.0));
    for (renderer, img) in &renders {
        for ((mode, color), rect) in BLEND_QUADS.iter().zip(&rects) {
            let want = to_rgba8(blend(*mode, Vec4::from_array(*color), dst));
            let mut checked = 0;
            for (x, y, p) in img.enumerate_pixels() {
                if !inside(rect, x, y) {
                    continue;
                }
                checked += 1;
                assert!(
                    p.0.iter().zip(want).all(|(g, w)| g.abs_diff(w) <= 1),
                    "{renderer}: {mode:?} at ({x}, {y}) is {:?}, the equation gives {want:?}",
                    p.0
                );
            }
            println!("{renderer} {mode:?}: {checked} pixels, each {want:?} within 1/255");
            assert!(
                checked > 300,
                "{renderer}: {mode:?} covers {checked} pixels"
            );
        }
        // The add quad is not `(ONE, ONE)`: that would have been brighter by
        // half the source in every channel.
        let one_one = to_rgba8(Vec4::from_array(BLEND_QUADS[1].1) + dst);
        let r = &rects[1];
        let (x, y) = (((r[0] + r[2]) * 0.5) as u32, ((r[1] + r[3]) * 0.5) as u32);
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
