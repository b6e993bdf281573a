//! A pass that renders into a texture, then a pass that samples it, on every
//! device: the ground Practice 8's shadow maps (and later reflection cubes)
//! stand on.
//!
//! The texture pass draws four unlit quadrants — red top-left, green
//! top-right, blue bottom-left, white bottom-right — and, in front of them,
//! a small yellow square drawn *before* a grey square behind it: the target's
//! depth test must keep the yellow. The screen pass draws one full-screen
//! quad textured with the target. Each device's image must show the
//! quadrants where they were drawn (the right way up, not culled, not
//! mirrored), the yellow centre, and match the reference.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::sync::Arc;

use farol_conformance::scenes;
use farol_core::glam::{Vec2, Vec3, Vec4};
use farol_core::{Buffer, Camera, Entity, Material, Mesh, RenderTarget, TextureSource, World};

const SCREEN: u32 = 96;
const TARGET: u32 = 64;

/// A quad in the z = `z` plane from `lo` to `hi`, facing +Z, texcoords 0..1
/// with v = 0 at the bottom (as the course's meshes have them).
fn quad(lo: Vec2, hi: Vec2, z: f32) -> Arc<Buffer> {
    Arc::new(scenes::quad(lo, hi, z))
}

fn unlit(color: Vec4) -> Material {
    let mut m = Material::with_color(color);
    m.set_lighting(false);
    m
}

/// An orthographic camera over `[-1, 1]²`.
fn ortho(size: u32) -> Camera {
    scenes::ortho_camera(size, size)
}

const RED: Vec4 = Vec4::new(1.0, 0.0, 0.0, 1.0);
const GREEN: Vec4 = Vec4::new(0.0, 1.0, 0.0, 1.0);
const BLUE: Vec4 = Vec4::new(0.0, 0.0, 1.0, 1.0);
const WHITE: Vec4 = Vec4::ONE;
const YELLOW: Vec4 = Vec4::new(1.0, 1.0, 0.0, 1.0);

fn world() -> World {
    let target = RenderTarget::new(TARGET, TARGET);
    let mut w = World::new();
    let mut picture = Mesh::new();
    for (lo, hi, color) in [
        (Vec2::new(-1.0, 0.0), Vec2::new(0.0, 1.0), RED),
        (Vec2::new(0.0, 0.0), Vec2::new(1.0, 1.0), GREEN),
        (Vec2::new(-1.0, -1.0), Vec2::new(0.0, 0.0), BLUE),
        (Vec2::new(0.0, -1.0), Vec2::new(1.0, 0.0), WHITE),
    ] {
        picture.add_buffer(quad(lo, hi, 0.0), unlit(color));
    }
    // Nearer (z = 1) and drawn first; the grey square behind it (z = 0.5)
    // is drawn after and must lose the depth test.
    picture.add_buffer(
        quad(Vec2::splat(-0.25), Vec2::splat(0.25), 1.0),
        unlit(YELLOW),
    );
    picture.add_buffer(
        quad(Vec2::splat(-0.3), Vec2::splat(0.3), 0.5),
        unlit(Vec4::new(0.5, 0.5, 0.5, 1.0)),
    );
    // The screen quad sits far from the picture, where only the screen
    // camera sees it; the picture is where only the texture camera sees it.
    w.add(Entity::model("picture", Arc::new(picture)).with_position(Vec3::new(0.0, 0.0, -100.0)));
    let mut texture_camera = ortho(TARGET);
    texture_camera.target = Some(target);
    texture_camera.clear_color = Vec3::new(0.0, 0.0, 0.0);
    w.add(Entity::camera("to texture", texture_camera).with_position(Vec3::new(0.0, 0.0, -95.0)));

    let mut screen = Mesh::new();
    let mut shows = unlit(Vec4::ONE);
    shows.set_texture(Some(TextureSource::Target(target)));
    screen.add_buffer(quad(Vec2::splat(-1.0), Vec2::splat(1.0), 0.0), shows);
    w.add(Entity::model("screen", Arc::new(screen)));
    let mut screen_camera = ortho(SCREEN);
    screen_camera.clear_color = Vec3::new(1.0, 0.0, 1.0);
    // Added before the texture camera would be too: texture passes run first.
    w.add(Entity::camera("screen", screen_camera).with_position(Vec3::new(0.0, 0.0, 5.0)));
    w
}

#[test]
fn a_texture_drawn_in_one_pass_is_sampled_in_the_next_on_every_device() {
    let renders = farol_conformance::render_everywhere(world, SCREEN, SCREEN);
    let rgba = |c: Vec4| farol_core::lighting::to_rgba8(c);
    let q = SCREEN / 4;
    let expect = [
        ((q, q), RED),
        ((3 * q, q), GREEN),
        ((q, 3 * q), BLUE),
        ((3 * q, 3 * q), WHITE),
        ((SCREEN / 2, SCREEN / 2), YELLOW),
    ];
    let reference = &renders[3].1;
    for (name, img) in &renders {
        for ((x, y), color) in expect {
            assert_eq!(
                img.get_pixel(x, y).0,
                rgba(color),
                "{name}: pixel ({x}, {y}) should show {color} from the texture pass"
            );
        }
        let d = farol_conformance::compare::images(img, reference, 1);
        if d.beyond > 0 {
            farol_conformance::compare::save_evidence(
                &format!("render-to-texture-{name}"),
                img,
                reference,
            );
        }
        // Bilinear sampling across the quadrants' borders may round apart.
        assert!(
            d.max <= 2 && d.beyond * 50 <= d.compared,
            "{name} against the reference: {d:?}"
        );
    }
}

#[test]
fn texture_passes_run_before_screen_passes_whatever_the_order_of_the_cameras() {
    let r = farol_conformance::record(&mut world());
    assert_eq!(r.passes.len(), 2);
    assert!(matches!(r.passes[0].target, farol_core::Target::Texture(_)));
    assert_eq!(r.passes[1].target, farol_core::Target::Screen);
}
