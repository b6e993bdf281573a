//! Practice 5, lighting: the bunny under ambient 0.2, a white directional
//! light and a red point light orbiting it (the course's `main`, on
//! farol's library). `cargo run --example p5_lighting`.

use std::sync::Arc;

use farol_core::entity::orbit;
use farol_core::glam::Vec3;
use farol_core::transform::Transform;
use farol_core::{Camera, Entity, Light, Viewport, World};

fn main() -> anyhow::Result<()> {
    let mut world = World::new();
    world.set_ambient(Vec3::splat(0.2));

    let bunny = farol_mesh_xml::load(&farol::data("bunny.msh.xml"))?;
    let bounds = bunny.bounds();
    world.add(Entity::model("bunny", Arc::new(bunny)));

    // The course's two lights: a directional one toward (1, 1, 1), and a
    // point light 5 units away with linear attenuation 0.2, turning at
    // 30° a second about the Y axis.
    world.add(Entity::light(
        "sun",
        Light::directional(Vec3::new(1.0, 1.0, 1.0), Vec3::ONE),
    ));
    world.add(
        Entity::light("red", Light::point(Vec3::new(1.0, 0.0, 0.0), 0.2))
            .with_position(Vec3::new(0.0, 0.0, 5.0))
            .with_update(orbit(Vec3::ZERO, Vec3::Y, 30.0)),
    );

    // The camera looks 20° down, backed away until the bunny fills the view.
    let camera = Camera::perspective(60.0, 0.01, 100.0, Viewport::full(800, 600));
    let rotation = Transform::rotation_from_euler(Vec3::new(-20.0, 0.0, 0.0));
    let position = bounds.map_or(Vec3::new(0.0, 0.0, 5.0), |b| {
        camera.framing_position(rotation, b)
    });
    let eye = Transform {
        position,
        rotation,
        ..Transform::IDENTITY
    };
    world.add(Entity::camera("eye", camera).with_transform(eye));

    farol::show(world, "Practice 5: lighting")
}
