//! A template for a practice of your own: copy this folder, rename it in
//! `apps/farol/Cargo.toml`'s `[[example]]`s, and fill in the steps.
//! `cargo run --example my_practice`.
//!
//! It draws a cube into a Framebuffer (the course's render target) from a
//! camera of its own, and shows that texture on a second cube.

use std::sync::Arc;

use farol_core::glam::{Vec3, Vec4};
use farol_core::{Camera, Entity, Framebuffer, Light, Material, Mesh, TextureSource};
use farol_core::{Viewport, World};

fn main() -> anyhow::Result<()> {
    let mut world = World::new();
    world.set_ambient(Vec3::splat(0.2));

    // 1. Your meshes: a course file (`farol_mesh_xml::load`), or buffers
    //    you build (`farol_core::Buffer::new`) with a `Material` each.
    let cube = Arc::new(farol_mesh_xml::load(&farol::data("cube.msh.xml"))?);
    world.add(Entity::model("cube", Arc::clone(&cube)));

    // 2. Your lights: directional (a direction toward it) or point (a
    //    position, a linear attenuation).
    world.add(Entity::light(
        "sun",
        Light::directional(Vec3::new(1.0, 1.0, 1.0), Vec3::ONE),
    ));

    // 3. A pass into a texture: a camera whose target is a Framebuffer.
    let framebuffer = Framebuffer::new(256, 256);
    let mut lens = Camera::perspective(60.0, 0.1, 100.0, Viewport::full(256, 256));
    lens.set_framebuffer(Some(framebuffer));
    world.add(Entity::camera("lens", lens).with_position(Vec3::new(0.0, 0.0, 4.0)));

    // 4. Something that shows it: the cube's buffers with a material that
    //    samples the framebuffer's colour.
    let mut screen = Mesh::new();
    for part in &cube.parts {
        let mut m = Material::with_color(Vec4::ONE);
        m.set_texture(Some(TextureSource::Target(framebuffer)));
        screen.add_buffer(Arc::clone(&part.buffer), m);
    }
    world.add(Entity::model("screen", Arc::new(screen)).with_position(Vec3::new(3.0, 0.0, 0.0)));

    // 5. The camera the window shows.
    let camera = Camera::perspective(60.0, 0.1, 100.0, Viewport::full(800, 600));
    world.add(Entity::camera("eye", camera).with_position(Vec3::new(1.5, 0.0, 8.0)));

    // 6. Your own updates: `.with_update(|entity, dt| …)` on any entity.
    farol::show(world, "my practice")
}
