//! Practice 6 on every renderer: billboards face the camera at their size,
//! and an emitter is one draw of all its particles.
//!
//! (The emitters' simulation is tested in `farol-core`; the p6 scene at two
//! times, against the formula and its goldens, in `scenes.rs`.)

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use farol_core::glam::{Quat, Vec2, Vec3, Vec4};
use farol_core::{Billboard, Camera, Emitter, Entity, Material, Transform, Viewport, World};

const W: u32 = 96;
const H: u32 = 96;
const FOV: f32 = 60.0;

/// An unlit green billboard of `size` and `spin` at the origin, seen from
/// `distance` along `rotation`'s +Z (the camera turned by `rotation`).
fn billboard_world(rotation: Quat, distance: f32, size: Vec2, spin: f32) -> World {
    let mut w = World::new();
    let camera = Camera::perspective(FOV, 0.1, 100.0, Viewport::full(W, H));
    w.add(Entity::camera("camera", camera).with_transform(Transform {
        position: rotation * Vec3::new(0.0, 0.0, distance),
        rotation,
        scale: Vec3::ONE,
    }));
    let mut material = Material::with_color(Vec4::new(0.0, 1.0, 0.0, 1.0));
    material.set_lighting(false);
    let mut b = Billboard::new(material);
    b.size = size;
    b.spin = spin;
    w.add(Entity::billboard("b", b));
    w
}

/// The bounding box `(x0, y0, x1, y1)` (inclusive) of the green pixels, and
/// their count.
fn green_box(img: &image::RgbaImage) -> ((u32, u32, u32, u32), u32) {
    let (mut lo, mut hi, mut n) = ((u32::MAX, u32::MAX), (0, 0), 0);
    for (x, y, p) in img.enumerate_pixels() {
        if p.0[1] > 128 {
            n += 1;
            lo = (lo.0.min(x), lo.1.min(y));
            hi = (hi.0.max(x), hi.1.max(y));
        }
    }
    ((lo.0, lo.1, hi.0, hi.1), n)
}

#[test]
fn a_billboard_stays_screen_aligned_at_its_size_from_every_side() {
    let distance = 5.0;
    // Pixels a world unit spans at `distance`.
    let per_unit = H as f32 / (2.0 * distance * (FOV.to_radians() * 0.5).tan());
    let size = Vec2::new(1.5, 0.75);
    for (rotation, spin) in [
        (Quat::IDENTITY, 0.0),
        (Quat::from_rotation_y(1.1), 0.0),
        (
            Quat::from_euler(farol_core::glam::EulerRot::YXZ, -2.0, 0.6, 0.3),
            0.0,
        ),
        (Quat::from_rotation_x(-1.3), 0.0),
        // A quarter turn swaps its width and height on screen.
        (Quat::from_rotation_y(0.4), 90.0),
    ] {
        let renders = farol_conformance::render_everywhere(
            || billboard_world(rotation, distance, size, spin),
            W,
            H,
        );
        let (sx, sy) = if spin == 0.0 {
            (size.x, size.y)
        } else {
            (size.y, size.x)
        };
        let (want_w, want_h) = (sx * per_unit, sy * per_unit);
        for (renderer, img) in &renders {
            let ((x0, y0, x1, y1), n) = green_box(img);
            let (bw, bh) = ((x1 + 1 - x0) as f32, (y1 + 1 - y0) as f32);
            println!(
                "{renderer} {rotation:?} spin {spin}: {bw}×{bh} px, {n} px, want {want_w:.1}×{want_h:.1}"
            );
            // The projected size, within a pixel each way.
            assert!(
                (bw - want_w).abs() <= 1.0 && (bh - want_h).abs() <= 1.0,
                "{renderer}"
            );
            // Screen-aligned: the box is full (a tilted quad would leave its
            // box's corners empty).
            assert!(
                n as f32 >= bw * bh - (bw + bh),
                "{renderer}: {n} of {bw}×{bh}"
            );
            // Centred: the billboard's centre is the screen's.
            let (cx, cy) = ((x0 + x1 + 1) as f32 * 0.5, (y0 + y1 + 1) as f32 * 0.5);
            assert!((cx - W as f32 * 0.5).abs() <= 1.0 && (cy - H as f32 * 0.5).abs() <= 1.0);
        }
    }
}

/// A world of one emitter of 10,000 live particles, one model, one camera.
fn crowded(seed: u64) -> World {
    let mut w = World::new();
    let camera = Camera::perspective(FOV, 0.1, 100.0, Viewport::full(W, H));
    w.add(Entity::camera("camera", camera).with_position(Vec3::new(0.0, 0.0, 30.0)));
    let mut material = Material::new();
    material.set_lighting(false);
    material.set_depth_write(false);
    let mut e = Emitter::new(material, true);
    e.set_rate(600_000.0, 600_000.0).unwrap();
    e.set_lifetime(10.0, 10.0).unwrap();
    e.set_velocity(Vec3::splat(-5.0), Vec3::splat(5.0)).unwrap();
    e.set_scale(0.1, 0.2).unwrap();
    e.set_seed(seed);
    w.add(Entity::emitter("e", e));
    let quad = farol_conformance::scenes::quad_mesh(None, Vec4::ONE);
    w.add(Entity::model("m", std::sync::Arc::new(quad)).with_position(Vec3::new(0.0, 0.0, -10.0)));
    w
}

#[test]
fn an_emitter_is_one_draw_of_all_its_particles() {
    let mut w = crowded(1);
    w.update(1.0 / 60.0);
    let live = w
        .entities()
        .find_map(|(_, e)| e.as_emitter())
        .unwrap()
        .particles()
        .len();
    assert_eq!(live, 10_000);
    let recorded = farol_conformance::record(&mut w);
    // The model, then the emitter (transparent, after the opaque parts).
    assert_eq!(recorded.draws.len(), 2);
    let stream = &recorded.draws[1].part.buffer;
    assert_eq!(stream.vertices().len(), 4 * live);
    assert_eq!(stream.indices().len(), 6 * live);
    assert_eq!(stream.colors().map(<[Vec4]>::len), Some(4 * live));
}

/// The course's rule: depth writes are switched back on before a camera
/// clears. Camera 1's pass ends with a draw that writes no depth; camera 2
/// (drawn after it, over the same target, from farther away) must still
/// find its depth cleared, or its farther fragments would fail the depth
/// test against camera 1's and the quad would vanish from the picture.
#[test]
fn depth_writes_are_back_on_before_each_camera_clears() {
    let make = || {
        let mut w = World::new();
        for (z, clear) in [
            (3.0, Vec3::new(0.0, 0.0, 1.0)),
            (6.0, Vec3::new(1.0, 0.0, 0.0)),
        ] {
            let mut camera = Camera::perspective(FOV, 0.1, 100.0, Viewport::full(W, H));
            camera.clear_color = clear;
            w.add(Entity::camera("camera", camera).with_position(Vec3::new(0.0, 0.0, z)));
        }
        let mut green = Material::with_color(Vec4::new(0.0, 1.0, 0.0, 1.0));
        green.set_lighting(false);
        let quad = farol_conformance::scenes::quad(Vec2::splat(-0.5), Vec2::splat(0.5), 0.0);
        let mut mesh = farol_core::Mesh::new();
        mesh.add_buffer(std::sync::Arc::new(quad), green);
        w.add(Entity::model("opaque", std::sync::Arc::new(mesh)));
        // The last draw of each pass: no depth writes.
        let mut glass = Material::with_color(Vec4::new(1.0, 1.0, 1.0, 0.2));
        glass.set_lighting(false);
        glass.set_depth_write(false);
        let mut b = Billboard::new(glass);
        b.size = Vec2::splat(0.2);
        w.add(Entity::billboard("glass", b).with_position(Vec3::new(0.0, 0.0, 1.0)));
        w
    };
    for (renderer, img) in &farol_conformance::render_everywhere(make, W, H) {
        // Camera 2's picture: its red clear around a green quad at the
        // centre (under the faint glass).
        let corner = img.get_pixel(1, 1).0;
        assert_eq!(corner, [255, 0, 0, 255], "{renderer}: camera 2's clear");
        let ((x0, _, x1, _), n) = green_box(img);
        assert!(
            n > 100,
            "{renderer}: camera 2 lost the quad ({n} green pixels)"
        );
        // At distance 6 the unit quad spans H / (12 tan 30°) ≈ 13.9 px.
        assert!(
            ((x1 + 1 - x0) as f32 - 13.9).abs() <= 1.5,
            "{renderer}: {}",
            x1 + 1 - x0
        );
    }
}
