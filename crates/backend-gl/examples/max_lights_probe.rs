//! Probe: frame time of the lighting shader on this machine's GL for several
//! light-array sizes, with the demo's two lights active. Ratios against the
//! size farol uses (`MAX_LIGHTS`), measured interleaved in one process.
//!
//! `cargo run --release -p farol-gl --example max_lights_probe`

use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

use farol_core::glam::Vec3;
use farol_core::{Camera, Entity, Light, MAX_LIGHTS, Viewport, World};
use farol_gl::{GlProgram, GlRenderer, HeadlessGl, OffscreenTarget, ShaderSource};
use glow::HasContext;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let ctx = HeadlessGl::new()?;
    println!("renderer: {}", ctx.renderer());
    let text = farol_mesh_xml::write_document(
        &farol_mesh_xml::synthetic::uv_sphere(150, 239),
        farol_mesh_xml::NumberStyle::Fixed6,
    );
    let mut mesh =
        farol_mesh_xml::parse_document(&text, Path::new("sphere"))?.to_mesh(Path::new(""));
    mesh.parts[0].material.set_shininess(255);
    let (w, h) = (800, 600);
    let mut world = World::new();
    world.set_ambient(Vec3::splat(0.2));
    world.add(
        Entity::camera(
            "cam",
            Camera::perspective(60.0, 0.1, 10.0, Viewport::full(w, h)),
        )
        .with_position(Vec3::new(0.0, 0.0, 1.2)),
    );
    world.add(Entity::light(
        "sun",
        Light::directional(Vec3::ONE, Vec3::ONE),
    ));
    world.add(
        Entity::light("red", Light::point(Vec3::X, 0.2)).with_position(Vec3::new(0.0, 0.0, 5.0)),
    );
    world.add(Entity::model("sphere", Arc::new(mesh)));
    let target = OffscreenTarget::new(ctx.gl.clone(), w, h)?;
    let sizes = [2usize, 8, 16, 32, 66];
    let mut renderers = Vec::new();
    for &n in &sizes {
        let frag = farol_gl::with_declarations(
            farol_core::Builtin::Lighting,
            false,
            &farol_gl::LIGHTING_FRAG,
        )?
        .text
        .replace(
            "uniform Light lights[MAX_LIGHTS];",
            &format!("uniform Light lights[{n}];"),
        );
        let frag: &'static str = Box::leak(frag.into_boxed_str());
        let program = GlProgram::new(
            ctx.gl.clone(),
            &farol_core::program::LIGHTING,
            &farol_gl::with_declarations(
                farol_core::Builtin::Lighting,
                true,
                &farol_gl::LIGHTING_VERT,
            )?,
            &ShaderSource::new("probe.frag", frag),
        )?;
        let mut r = GlRenderer::new(ctx.gl.clone())?;
        let handle = r.add_program(program);
        renderers.push((n, r, handle));
    }
    let mut totals = vec![0f64; sizes.len()];
    let rounds = 5;
    let frames = 10;
    for _ in 0..rounds {
        for (i, (_, r, handle)) in renderers.iter_mut().enumerate() {
            world.set_default_shader(Some(*handle));
            r.render(&mut world, &target)?; // warm
            unsafe { ctx.gl.finish() };
            let t = Instant::now();
            for _ in 0..frames {
                r.render(&mut world, &target)?;
                unsafe { ctx.gl.finish() };
            }
            totals[i] += t.elapsed().as_secs_f64();
        }
    }
    let base = sizes
        .iter()
        .position(|&n| n == MAX_LIGHTS)
        .map(|i| totals[i]);
    println!("lights[N]  ms/frame  ratio to lights[{MAX_LIGHTS}]");
    for (i, n) in sizes.iter().enumerate() {
        let ms = totals[i] * 1000.0 / f64::from(rounds * frames);
        println!(
            "{n:>9}  {ms:>8.2}  {:>5.2}",
            base.map_or(f64::NAN, |b| totals[i] / b)
        );
    }
    Ok(())
}
