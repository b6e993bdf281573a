//! Practice 8, shadow maps: a scene under a sun that turns about it, each
//! model casting into the sun's depth map. `cargo run --example p8_shadows`.

use std::sync::Arc;

use farol_core::entity::orbit;
use farol_core::glam::Vec3;
use farol_core::transform::Transform;
use farol_core::{Camera, Entity, Light, Viewport, World};

fn main() -> anyhow::Result<()> {
    let mut world = World::new();
    world.set_ambient(Vec3::splat(0.2));
    // The course's depth camera (an orthographic box of ±10, near 1, far
    // 100) and bias 0.0009 are the defaults.
    world.set_shadows(true);

    let scene = farol_mesh_xml::load(&farol::data("scene.msh.xml"))?;
    world.add(Entity::model("scene", Arc::new(scene)));

    // The sun 30° up, turning 32° a second about the vertical.
    world.add(
        Entity::light(
            "sun",
            Light::directional(Vec3::new(0.0, 0.5, 0.866), Vec3::ONE),
        )
        .with_update(orbit(Vec3::ZERO, Vec3::Y, 32.0)),
    );

    let mut camera = Camera::perspective(60.0, 0.1, 100.0, Viewport::full(800, 600));
    camera.clear_color = Vec3::new(0.2, 0.4, 0.8); // the course's sky blue
    let eye = Transform {
        position: Vec3::new(0.0, 8.0, -12.0),
        rotation: Transform::rotation_from_euler(Vec3::new(-30.0, 180.0, 0.0)),
        ..Transform::IDENTITY
    };
    world.add(Entity::camera("eye", camera).with_transform(eye));

    farol::show(world, "Practice 8: shadows")
}
