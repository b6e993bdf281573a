//! The smallest farol program: one cube, one light, one camera.
//! `cargo run --example first` (a window; `-- --headless` for a PNG).

use std::sync::Arc;

use farol_core::glam::Vec3;
use farol_core::{Camera, Entity, Light, Viewport, World};

fn main() -> anyhow::Result<()> {
    let mut world = World::new();
    world.set_ambient(Vec3::splat(0.2));

    // A mesh from the course's format: its buffers and their materials.
    let cube = farol_mesh_xml::load(&farol::data("cube.msh.xml"))?;
    world.add(Entity::model("cube", Arc::new(cube)));

    // A white light from the upper right, and the eye in front.
    world.add(Entity::light(
        "sun",
        Light::directional(Vec3::new(1.0, 1.0, 1.0), Vec3::ONE),
    ));
    let camera = Camera::perspective(60.0, 0.1, 100.0, Viewport::full(800, 600));
    world.add(Entity::camera("eye", camera).with_position(Vec3::new(1.5, 1.5, 4.0)));

    farol::show(world, "first")
}
