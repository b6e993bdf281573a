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
    Gl(farol_gl::OffscreenRenderer),
    /// The wgpu backend.
    #[cfg(feature = "wgpu")]
    Wgpu(farol_wgpu::OffscreenRenderer),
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
            Backend::Gl => Ok(Self::Gl(farol_gl::OffscreenRenderer::new(width, height)?)),
            #[cfg(feature = "wgpu")]
            Backend::Wgpu | Backend::WgpuGl => Ok(Self::Wgpu(farol_wgpu::OffscreenRenderer::new(
                backend.wgpu_choice(),
                width,
                height,
            )?)),
            #[allow(unreachable_patterns)]
            other => anyhow::bail!(
                "this farol was built without the `{}` backend (cargo feature)",
                other.name()
            ),
        }
    }

    /// Draws `world` and reads the image back.
    pub fn frame(&mut self, world: &mut World) -> Result<image::RgbaImage> {
        Ok(match self {
            Self::Reference(r) => r.render(world)?,
            #[cfg(feature = "gl")]
            Self::Gl(r) => r.render(world)?,
            #[cfg(feature = "wgpu")]
            Self::Wgpu(r) => r.render(world)?,
        })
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
