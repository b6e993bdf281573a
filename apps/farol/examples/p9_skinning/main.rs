//! Practice 9, skeletal animation: the tentacle's bones played from the
//! mesh file's keys at 16 frames a second, its vertices skinned by them.
//! `cargo run --example p9_skinning`.

use std::sync::Arc;

use farol_core::glam::Vec3;
use farol_core::transform::Transform;
use farol_core::{Camera, Entity, Light, Viewport, World};

fn main() -> anyhow::Result<()> {
    let mut world = World::new();
    world.set_ambient(Vec3::splat(0.2));

    // The mesh file holds the bones, their keys and each vertex's weights.
    let tentacle = farol_mesh_xml::load(&farol::data("dwarf.msh.xml"))?;
    let mut model = Entity::model("tentacle", Arc::new(tentacle)).with_transform(Transform {
        scale: Vec3::splat(0.1),
        ..Transform::IDENTITY
    });
    if let Some(m) = model.as_model_mut() {
        m.animate = true; // World::update plays it, wrapping past the last frame
        m.fps = 16.0;
    }
    world.add(model);

    world.add(Entity::light(
        "sun",
        Light::directional(Vec3::new(1.0, 1.0, 1.0), Vec3::ONE),
    ));
    let mut camera = Camera::perspective(60.0, 0.1, 100.0, Viewport::full(800, 600));
    camera.clear_color = Vec3::new(0.2, 0.4, 0.8); // the course's sky blue
    let eye = Transform {
        position: Vec3::new(0.0, 8.0, 15.0),
        rotation: Transform::rotation_from_euler(Vec3::new(-15.0, 0.0, 0.0)),
        ..Transform::IDENTITY
    };
    world.add(Entity::camera("eye", camera).with_transform(eye));

    farol::show(world, "Practice 9: skinning")
}
