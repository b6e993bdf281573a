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
    /// The default `--backend`: GL where it is built, else wgpu, else the reference.
    pub const DEFAULT: Self = if cfg!(feature = "gl") {
        Self::Gl
    } else if cfg!(feature = "wgpu") {
        Self::Wgpu
    } else {
        Self::Reference
    };

    /// The wgpu backend for `wgpu` (Vulkan) and `wgpu-gl` (GL).
    #[cfg(feature = "wgpu")]
    pub fn wgpu_choice(self) -> farol_wgpu::BackendChoice {
        if self == Self::WgpuGl {
            farol_wgpu::BackendChoice::Gl
        } else {
            farol_wgpu::BackendChoice::Vulkan
        }
    }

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

/// A headless renderer and its target, kept across frames.
#[allow(clippy::large_enum_variant)] // one per process: boxing would buy nothing
pub enum Headless {
    /// The OpenGL backend.
    #[cfg(feature = "gl")]
    Gl(
        farol_gl::HeadlessGl,
        farol_gl::GlRenderer,
        farol_gl::OffscreenTarget,
    ),
    /// The wgpu backend.
    #[cfg(feature = "wgpu")]
    Wgpu(
        farol_wgpu::Gpu,
        farol_wgpu::WgpuRenderer,
        farol_wgpu::OffscreenTarget,
    ),
    /// The CPU reference.
    Reference(farol_reference::ReferenceRenderer),
}

impl Headless {
    /// A `width × height` headless renderer on `backend`.
    pub fn new(backend: Backend, width: u32, height: u32) -> Result<Self> {
        match backend {
            Backend::Reference => Ok(Self::Reference(farol_reference::ReferenceRenderer::new(
                width, height,
            ))),
            #[cfg(feature = "gl")]
            Backend::Gl => {
                let ctx = farol_gl::HeadlessGl::new()?;
                let mut renderer = farol_gl::GlRenderer::new(ctx.gl.clone())?;
                renderer.watch_resets(ctx.reset_watch());
                let target = farol_gl::OffscreenTarget::new(ctx.gl.clone(), width, height)?;
                Ok(Self::Gl(ctx, renderer, target))
            }
            #[cfg(feature = "wgpu")]
            Backend::Wgpu | Backend::WgpuGl => {
                let gpu = farol_wgpu::Gpu::headless(backend.wgpu_choice())?;
                let renderer = farol_wgpu::WgpuRenderer::new(&gpu)?;
                let target = farol_wgpu::OffscreenTarget::new(&gpu, width, height);
                Ok(Self::Wgpu(gpu, renderer, target))
            }
            #[allow(unreachable_patterns)]
            other => anyhow::bail!(
                "this farol was built without the `{}` backend (cargo feature)",
                other.name()
            ),
        }
    }

    /// Draws `world` and reads the image back.
    pub fn frame(&mut self, world: &mut World) -> Result<image::RgbaImage> {
        match self {
            Self::Reference(r) => Ok(r.render(world)?),
            #[cfg(feature = "gl")]
            Self::Gl(ctx, renderer, target) => {
                // Another GL user on this thread (wgpu's GL backend) may have taken it.
                ctx.make_current()?;
                renderer.render(world, target)?;
                Ok(target.read())
            }
            #[cfg(feature = "wgpu")]
            Self::Wgpu(gpu, renderer, target) => {
                renderer.render(world, target)?;
                let img = target.read(gpu)?;
                gpu.check()?;
                Ok(img)
            }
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
    Headless::new(backend, width, height)?.frame(world)
}
