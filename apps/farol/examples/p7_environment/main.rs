//! Practice 7, cube maps and normal maps: a sky box, a teapot reflecting
//! it, a monkey refracting it and a brick cube with a normal map, seen from
//! a camera turning about them with a light. `cargo run --example
//! p7_environment`.

use std::sync::Arc;

use farol_core::entity::{orbit, orbit_turning};
use farol_core::glam::Vec3;
use farol_core::transform::Transform;
use farol_core::{Camera, Entity, Light, Viewport, World};

fn main() -> anyhow::Result<()> {
    let mut world = World::new();
    world.set_ambient(Vec3::splat(0.1));
    let load = |name: &str| farol_mesh_xml::load(&farol::data(name)).map(Arc::new);

    // The sky: drawn first, around the eye, from its six faces.
    world.add(Entity::skybox("sky", load("skybox.msh.xml")?));
    // Each mesh file names its material's cube maps, η and normal map.
    let models = [
        ("teapot_reflect.msh.xml", Vec3::new(2.0, 0.0, 2.0)),
        ("suzanne_refract.msh.xml", Vec3::new(-2.0, 0.0, 2.0)),
        ("cube.msh.xml", Vec3::new(-2.0, 0.0, -2.0)),
    ];
    for (file, at) in models {
        world.add(Entity::model(file, load(file)?).with_position(at));
    }

    // The camera and a light at it, both turning at 25° a second.
    let start = Vec3::new(0.0, 3.4202015, 9.396926);
    let camera = Camera::perspective(60.0, 0.1, 1000.0, Viewport::full(800, 600));
    let eye = Transform {
        position: start,
        rotation: Transform::rotation_from_euler(Vec3::new(-20.0, 0.0, 0.0)),
        ..Transform::IDENTITY
    };
    world.add(
        Entity::camera("eye", camera)
            .with_transform(eye)
            .with_update(orbit_turning(Vec3::ZERO, Vec3::Y, 25.0)),
    );
    world.add(
        Entity::light("headlight", Light::point(Vec3::ONE, 0.0))
            .with_position(start)
            .with_update(orbit(Vec3::ZERO, Vec3::Y, 25.0)),
    );

    farol::show(world, "Practice 7: environment")
}
