//! # farol-bench
//!
//! The benchmark scenarios behind `cargo bench -p farol-bench` and
//! `farol bench`. Every figure that claims speed is a ratio against a baseline
//! measured in the same process, on the same adapter, interleaved round by
//! round; absolute times are printed too but mean little off a real GPU.
//!
//! - [`loader`]: `.msh.xml` throughput on course-shaped files.
//! - [`bare`]: the Practice-5 frame drawn by farol and by a bare program that
//!   uploads the same mesh and draws it with the same shader and uniforms
//!   written by hand, per backend.
//! - [`lights`]: frame time against the number of point lights.
//! - [`cpu_frame`]: `World::draw` of 1,000 models with 8 lights into a
//!   [`NullRenderer`].
//! - [`first_frame`]: context + compile + upload + first readback.

pub mod bare;
mod null;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::Result;
use farol_core::glam::Vec3;
use farol_core::{Entity, Light, World};

pub use null::{NullRenderer, NullShader};

/// The Practice-5 scene file.
pub fn practice5_scene() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/practice5.toml")
}

/// The Practice-5 world at `width × height`, static (animation not advanced).
pub fn practice5(width: u32, height: u32) -> Result<World> {
    let scene = practice5_scene();
    let mut file = farol_scene::SceneFile::load(&scene)?;
    file.render.size = [width, height];
    Ok(file.build(&scene, 0.0)?.world)
}

/// A backend the frame benchmarks run on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameBackend {
    /// farol-gl.
    Gl,
    /// farol-wgpu on Vulkan.
    WgpuVulkan,
    /// farol-wgpu on wgpu's GL backend.
    WgpuGl,
}

impl FrameBackend {
    /// All three.
    pub const ALL: [FrameBackend; 3] = [Self::Gl, Self::WgpuVulkan, Self::WgpuGl];
    /// The wgpu backend it runs on (GL for [`FrameBackend::Gl`] is farol-gl, not wgpu).
    pub fn wgpu_choice(self) -> farol_wgpu::BackendChoice {
        if self == Self::WgpuVulkan {
            farol_wgpu::BackendChoice::Vulkan
        } else {
            farol_wgpu::BackendChoice::Gl
        }
    }

    /// Its name in tables.
    pub fn name(self) -> &'static str {
        match self {
            Self::Gl => "gl",
            Self::WgpuVulkan => "wgpu-vulkan",
            Self::WgpuGl => "wgpu-gl",
        }
    }
}

/// Something that draws one frame and waits for it to finish.
pub trait FrameRunner {
    /// Draws one frame of `world` and waits until the GPU is done with it.
    fn frame(&mut self, world: &mut World) -> Result<()>;
}

/// farol's own renderer on a backend, with an offscreen target.
#[allow(clippy::large_enum_variant)] // a handful per benchmark run
pub enum FarolFrames {
    /// GL.
    Gl(
        farol_gl::HeadlessGl,
        farol_gl::GlRenderer,
        farol_gl::OffscreenTarget,
    ),
    /// wgpu.
    Wgpu(
        farol_wgpu::Gpu,
        farol_wgpu::WgpuRenderer,
        farol_wgpu::OffscreenTarget,
    ),
}

impl FarolFrames {
    /// A renderer and target of `width × height` on `backend`.
    pub fn new(backend: FrameBackend, width: u32, height: u32) -> Result<Self> {
        Ok(match backend {
            FrameBackend::Gl => {
                let ctx = farol_gl::HeadlessGl::new()?;
                let r = farol_gl::GlRenderer::new(ctx.gl.clone())?;
                let t = farol_gl::OffscreenTarget::new(ctx.gl.clone(), width, height)?;
                Self::Gl(ctx, r, t)
            }
            FrameBackend::WgpuVulkan | FrameBackend::WgpuGl => {
                let gpu = farol_wgpu::Gpu::headless(backend.wgpu_choice())?;
                let r = farol_wgpu::WgpuRenderer::new(&gpu)?;
                let t = farol_wgpu::OffscreenTarget::new(&gpu, width, height);
                Self::Wgpu(gpu, r, t)
            }
        })
    }
}

impl FrameRunner for FarolFrames {
    fn frame(&mut self, world: &mut World) -> Result<()> {
        use glow::HasContext;
        match self {
            Self::Gl(ctx, r, t) => {
                ctx.make_current()?;
                r.render(world, t)?;
                // SAFETY: waits for the current context's work.
                unsafe { ctx.gl.finish() };
            }
            Self::Wgpu(gpu, r, t) => {
                r.render(world, t)?;
                gpu.device.poll(wgpu::PollType::wait_indefinitely())?;
            }
        }
        Ok(())
    }
}

/// Times `frames` frames of `runner`, after one warm-up frame.
pub fn time_frames(
    runner: &mut dyn FrameRunner,
    world: &mut World,
    frames: u32,
) -> Result<Duration> {
    runner.frame(world)?;
    let t = Instant::now();
    for _ in 0..frames {
        runner.frame(world)?;
    }
    Ok(t.elapsed())
}

/// Interleaves `rounds` rounds of `frames` frames of each runner; returns the
/// mean time per frame of each, in the order given.
pub fn compare(
    runners: &mut [(&mut dyn FrameRunner, &mut World)],
    rounds: u32,
    frames: u32,
) -> Result<Vec<Duration>> {
    let mut totals = vec![Duration::ZERO; runners.len()];
    for _ in 0..rounds {
        for (i, (runner, world)) in runners.iter_mut().enumerate() {
            totals[i] += time_frames(*runner, world, frames)?;
        }
    }
    Ok(totals.into_iter().map(|t| t / (rounds * frames)).collect())
}

/// Loader throughput on a generated file: `(bytes, mean time per load)`.
pub fn loader(text: &str, runs: u32) -> Result<(usize, Duration)> {
    farol_mesh_xml::parse_document(text, Path::new("bench.msh.xml"))?;
    let t = Instant::now();
    for _ in 0..runs {
        std::hint::black_box(farol_mesh_xml::parse_document(
            std::hint::black_box(text),
            Path::new("bench.msh.xml"),
        )?);
    }
    Ok((text.len(), t.elapsed() / runs))
}

/// The Practice-5 bunny with `n` coloured point lights around it instead of its
/// own (the first `MAX_LIGHTS` are used).
pub fn with_point_lights(width: u32, height: u32, n: usize) -> Result<World> {
    let mut world = practice5(width, height)?;
    for id in world.lights().to_vec() {
        world.remove(id);
    }
    for i in 0..n {
        let a = i as f32 / n.max(1) as f32 * std::f32::consts::TAU;
        let position = Vec3::new(5.0 * a.cos(), 1.0, 5.0 * a.sin());
        let color = Vec3::new(
            0.5 + 0.5 * a.cos(),
            0.5 + 0.5 * (a + 2.1).cos(),
            0.5 + 0.5 * (a + 4.2).cos(),
        );
        world.add(
            Entity::light(
                format!("light {i}"),
                Light::point(color / n as f32 * 2.0, 0.2),
            )
            .with_position(position),
        );
    }
    Ok(world)
}

/// `World::draw` of `models` bunnies with `lights` point lights into a
/// [`NullRenderer`]: mean time per frame.
pub fn cpu_frame(models: usize, lights: usize, frames: u32) -> Result<Duration> {
    let mut world = with_point_lights(800, 600, lights)?;
    let (_, bunny) = world
        .entities()
        .find(|(_, e)| e.as_model().is_some())
        .ok_or_else(|| anyhow::anyhow!("no model"))?;
    let mesh = Arc::clone(
        &bunny
            .as_model()
            .ok_or_else(|| anyhow::anyhow!("no model"))?
            .mesh,
    );
    for i in 1..models {
        world.add(
            Entity::model(format!("bunny {i}"), Arc::clone(&mesh)).with_position(Vec3::new(
                i as f32 * 0.2,
                0.0,
                0.0,
            )),
        );
    }
    let mut r = NullRenderer::default();
    world.draw(&mut r)?;
    let t = Instant::now();
    for _ in 0..frames {
        world.draw(&mut r)?;
    }
    Ok(t.elapsed() / frames)
}

/// From nothing to the first frame read back: context or device, program
/// compile, mesh upload, draw, readback.
pub fn first_frame(backend: FrameBackend, width: u32, height: u32) -> Result<Duration> {
    let mut world = practice5(width, height)?;
    let t = Instant::now();
    match backend {
        FrameBackend::Gl => {
            let ctx = farol_gl::HeadlessGl::new()?;
            let mut r = farol_gl::GlRenderer::new(ctx.gl.clone())?;
            let target = farol_gl::OffscreenTarget::new(ctx.gl.clone(), width, height)?;
            r.render(&mut world, &target)?;
            std::hint::black_box(target.read());
        }
        FrameBackend::WgpuVulkan | FrameBackend::WgpuGl => {
            let gpu = farol_wgpu::Gpu::headless(backend.wgpu_choice())?;
            let mut r = farol_wgpu::WgpuRenderer::new(&gpu)?;
            let target = farol_wgpu::OffscreenTarget::new(&gpu, width, height);
            r.render(&mut world, &target)?;
            std::hint::black_box(target.read(&gpu)?);
        }
    }
    Ok(t.elapsed())
}
