//! Practice 6, blending and particles: a column with smoke and a flame
//! rising from it, the camera turning about it. `cargo run --example
//! p6_particles`.

use std::sync::Arc;

use farol_core::entity::orbit_turning;
use farol_core::glam::{Vec3, Vec4};
use farol_core::transform::Transform;
use farol_core::{BlendMode, Camera, Emitter, Entity, Light, Material, TextureSource};
use farol_core::{Viewport, World};

/// A particle's material: a texture, blended, unlit, writing no depth.
fn sprite(image: &str, blend: BlendMode) -> Material {
    let mut m = Material::with_color(Vec4::ONE);
    m.set_texture(Some(TextureSource::Image(farol::data(image))));
    m.set_blend(blend);
    m.set_culling(false);
    m.set_depth_write(false);
    m.set_lighting(false);
    m
}

fn main() -> anyhow::Result<()> {
    let mut world = World::new();
    world.set_ambient(Vec3::splat(0.1));

    let column = farol_mesh_xml::load(&farol::data("column.msh.xml"))?;
    let scale = Transform {
        scale: Vec3::splat(0.01), // 600 units tall in the file: 6 here
        ..Transform::IDENTITY
    };
    world.add(Entity::model("column", Arc::new(column)).with_transform(scale));
    world.add(
        Entity::light("lamp", Light::point(Vec3::ONE, 0.2))
            .with_position(Vec3::new(0.0, 7.0, -1.0)),
    );

    // The course's two emitters: rate, lifetime, velocity, spin and scale
    // as ranges each particle draws from.
    let mut smoke = Emitter::new(sprite("smoke.png", BlendMode::Alpha), true);
    smoke.set_rate(5.0, 10.0)?;
    smoke.set_lifetime(1.0, 5.0)?;
    smoke.set_velocity(Vec3::new(-0.1, 1.0, -0.1), Vec3::new(0.1, 4.0, 0.1))?;
    smoke.set_spin_velocity(30.0, 60.0)?;
    smoke.set_scale(0.05, 0.1)?;
    world.add(Entity::emitter("smoke", smoke).with_position(Vec3::new(0.0, 7.0, 0.0)));
    let mut flame = Emitter::new(sprite("flame.png", BlendMode::Add), true);
    flame.set_rate(10.0, 25.0)?;
    flame.set_lifetime(0.5, 0.5)?;
    flame.set_velocity(Vec3::new(-1.0, 5.0, -1.0), Vec3::new(1.0, 10.0, 1.0))?;
    flame.set_scale(0.025, 0.1)?;
    world.add(Entity::emitter("flame", flame).with_position(Vec3::new(0.0, 6.5, 0.0)));

    // Looking 30° down at the column, turning about it at 25° a second.
    let camera = Camera::perspective(60.0, 0.1, 1000.0, Viewport::full(800, 600));
    let eye = Transform {
        position: Vec3::new(0.0, 17.5, 21.650635),
        rotation: Transform::rotation_from_euler(Vec3::new(-30.0, 0.0, 0.0)),
        ..Transform::IDENTITY
    };
    let turning = orbit_turning(Vec3::new(0.0, 5.0, 0.0), Vec3::Y, 25.0);
    world.add(
        Entity::camera("eye", camera)
            .with_transform(eye)
            .with_update(turning),
    );

    farol::show(world, "Practice 6: particles")
}
