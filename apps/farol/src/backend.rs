//! The backends `farol` can draw with, chosen at run time among those built
//! (cargo features `gl` and `wgpu`; the CPU reference is always there).

use anyhow::Result;
use farol_core::World;

/// A backend to render with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Backend {
    /// OpenGL 3.3 core (glow + glutin), headless through EGL.
    Gl,
    /// wgpu on Vulkan (lavapipe without a GPU).
    Wgpu,
    /// wgpu on its GL backend (EGL).
    WgpuGl,
    /// The CPU reference rasterizer.
    Reference,
}

impl Backend {
    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Gl => "gl",
            Self::Wgpu => "wgpu",
            Self::WgpuGl => "wgpu-gl",
            Self::Reference => "reference",
        }
    }
}

/// Renders `world` once, headless, into a `width × height` RGBA8 image.
pub fn render(
    backend: Backend,
    world: &mut World,
    width: u32,
    height: u32,
) -> Result<image::RgbaImage> {
    match backend {
        Backend::Reference => {
            Ok(farol_reference::ReferenceRenderer::new(width, height).render(world)?)
        }
        Backend::Gl => render_gl(world, width, height),
        Backend::Wgpu => render_wgpu(farol_wgpu_choice(false), world, width, height),
        Backend::WgpuGl => render_wgpu(farol_wgpu_choice(true), world, width, height),
    }
}

#[cfg(feature = "gl")]
fn render_gl(world: &mut World, width: u32, height: u32) -> Result<image::RgbaImage> {
    let ctx = farol_gl::HeadlessGl::new()?;
    let mut renderer = farol_gl::GlRenderer::new(ctx.gl.clone())?;
    let target = farol_gl::OffscreenTarget::new(ctx.gl.clone(), width, height)?;
    renderer.render(world, &target)?;
    Ok(target.read())
}

#[cfg(not(feature = "gl"))]
fn render_gl(_: &mut World, _: u32, _: u32) -> Result<image::RgbaImage> {
    anyhow::bail!("this farol was built without the `gl` feature")
}

#[cfg(feature = "wgpu")]
fn farol_wgpu_choice(gl: bool) -> farol_wgpu::BackendChoice {
    if gl {
        farol_wgpu::BackendChoice::Gl
    } else {
        farol_wgpu::BackendChoice::Vulkan
    }
}

#[cfg(not(feature = "wgpu"))]
fn farol_wgpu_choice(gl: bool) -> bool {
    gl
}

#[cfg(feature = "wgpu")]
fn render_wgpu(
    choice: farol_wgpu::BackendChoice,
    world: &mut World,
    width: u32,
    height: u32,
) -> Result<image::RgbaImage> {
    let gpu = farol_wgpu::Gpu::headless(choice)?;
    let mut renderer = farol_wgpu::WgpuRenderer::new(&gpu)?;
    let target = farol_wgpu::OffscreenTarget::new(&gpu, width, height);
    renderer.render(world, &target)?;
    let img = target.read(&gpu)?;
    anyhow::Context::context(gpu.check(), "wgpu reported an error")?;
    Ok(img)
}

#[cfg(not(feature = "wgpu"))]
fn render_wgpu(_: bool, _: &mut World, _: u32, _: u32) -> Result<image::RgbaImage> {
    anyhow::bail!("this farol was built without the `wgpu` feature")
}
