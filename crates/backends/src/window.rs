//! A window and the renderer that draws into it, on GL or wgpu.

use farol_gpu::Frame;
use winit::event_loop::ActiveEventLoop;
use winit::window::{Window, WindowAttributes};

use crate::{Backend, BackendError};

/// What a presented frame reads back.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Capture {
    /// Nothing.
    No,
    /// The frame as farol drew it, without what was painted over it (a
    /// screenshot).
    Frame,
    /// What the window shows: the frame with what was painted over it.
    Shown,
}

/// Where something painted over a frame (the lab's panel) paints: the
/// backend's own target.
#[derive(Debug)]
pub enum Paint<'a> {
    /// The bound GL framebuffer, of this size in pixels.
    #[cfg(feature = "gl")]
    Gl([u32; 2]),
    /// A wgpu view of this size, on this device (the painter submits its
    /// own commands).
    #[cfg(feature = "wgpu")]
    Wgpu(
        &'a farol_wgpu::Gpu,
        &'a farol_wgpu::wgpu::TextureView,
        [u32; 2],
    ),
    /// Never made: it keeps the lifetime used in every build.
    #[doc(hidden)]
    _Unused(std::marker::PhantomData<&'a ()>),
}

/// What hot reload reads a shipped shader file from: given its file name
/// and shipped text, the name its errors report and the text to build, or
/// why it cannot be read.
pub type ShaderReader<'a> = dyn FnMut(&str, &str) -> Result<(String, String), String> + 'a;

/// A window, its context (GL) or surface (wgpu), and its renderer.
#[allow(clippy::large_enum_variant)] // one per window: boxing would buy nothing
pub enum WindowRenderer {
    /// farol-gl in a glutin context.
    #[cfg(feature = "gl")]
    Gl(farol_gl::GlWindowContext, farol_gl::GlRenderer),
    /// farol-wgpu on a surface ([`WindowRenderer::backend`] says which API).
    #[cfg(feature = "wgpu")]
    Wgpu(
        farol_wgpu::window::WgpuWindow,
        farol_wgpu::WgpuRenderer,
        Backend,
    ),
}

impl std::fmt::Debug for WindowRenderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WindowRenderer")
            .field("backend", &self.backend())
            .finish()
    }
}

impl WindowRenderer {
    /// Opens a window of `attributes` drawn by `backend` (GL watching its
    /// context for resets).
    pub fn open(
        backend: Backend,
        event_loop: &ActiveEventLoop,
        attributes: WindowAttributes,
    ) -> Result<Self, BackendError> {
        match backend {
            #[cfg(feature = "gl")]
            Backend::Gl => {
                let ctx = farol_gl::GlWindowContext::new(event_loop, attributes)?;
                let mut renderer = farol_gl::GlRenderer::new(ctx.gl.clone())?;
                renderer.watch_resets(ctx.reset_watch());
                Ok(Self::Gl(ctx, renderer))
            }
            #[cfg(feature = "wgpu")]
            Backend::Wgpu | Backend::WgpuGl => {
                let choice = backend
                    .wgpu_choice()
                    .unwrap_or(farol_wgpu::BackendChoice::Vulkan);
                let window = std::sync::Arc::new(event_loop.create_window(attributes)?);
                let surface = farol_wgpu::window::WgpuWindow::new(window, choice)?;
                let renderer = farol_wgpu::WgpuRenderer::new(&surface.gpu)?;
                Ok(Self::Wgpu(surface, renderer, backend))
            }
            Backend::Reference => Err(BackendError::NoWindow(backend.name())),
            #[allow(unreachable_patterns)]
            other => Err(BackendError::NotBuilt(other.name())),
        }
    }

    /// The backend it draws with.
    pub fn backend(&self) -> Backend {
        match self {
            #[cfg(feature = "gl")]
            Self::Gl(..) => Backend::Gl,
            #[cfg(feature = "wgpu")]
            Self::Wgpu(_, _, b) => *b,
        }
    }

    /// The window.
    pub fn window(&self) -> &Window {
        match self {
            #[cfg(feature = "gl")]
            Self::Gl(c, _) => &c.window,
            #[cfg(feature = "wgpu")]
            Self::Wgpu(w, ..) => &w.window,
        }
    }

    /// Follows the window's new size.
    pub fn resize(&mut self, width: u32, height: u32) {
        match self {
            #[cfg(feature = "gl")]
            Self::Gl(c, _) => c.resize(width, height),
            #[cfg(feature = "wgpu")]
            Self::Wgpu(w, ..) => w.resize(width, height),
        }
    }

    /// Draws `frame` into the window, lets `paint` paint over it, and
    /// presents it: `Ok(None)` when nothing could be drawn (a window of
    /// size 0), else what `capture` asked for (`None` for [`Capture::No`]).
    pub fn present(
        &mut self,
        frame: &mut impl Frame,
        capture: Capture,
        paint: &mut dyn FnMut(Paint<'_>),
    ) -> Result<Option<Option<image::RgbaImage>>, BackendError> {
        match self {
            #[cfg(feature = "gl")]
            Self::Gl(ctx, renderer) => {
                let size = ctx.window.inner_size();
                if size.width == 0 || size.height == 0 {
                    return Ok(None);
                }
                ctx.bind();
                renderer.render_bound(frame, size.height)?;
                let mut shot = (capture == Capture::Frame).then(|| ctx.screenshot());
                paint(Paint::Gl([size.width, size.height]));
                if capture == Capture::Shown {
                    shot = Some(ctx.screenshot());
                }
                ctx.swap_buffers()?;
                Ok(Some(shot))
            }
            #[cfg(feature = "wgpu")]
            Self::Wgpu(surface, renderer, _) => {
                let wanted = match capture {
                    Capture::No => farol_wgpu::window::Capture::No,
                    Capture::Frame => farol_wgpu::window::Capture::Frame,
                    Capture::Shown => farol_wgpu::window::Capture::Shown,
                };
                let drawn =
                    surface.render_overlaid(renderer, frame, wanted, &mut |gpu, view, size| {
                        paint(Paint::Wgpu(gpu, view, size));
                    })?;
                Ok(drawn.map(|image| (capture != Capture::No).then_some(image)))
            }
        }
    }

    /// Waits until the GPU has finished every frame presented so far.
    pub fn finish(&self) -> Result<(), BackendError> {
        match self {
            #[cfg(feature = "gl")]
            Self::Gl(_, renderer) => renderer.finish(),
            #[cfg(feature = "wgpu")]
            Self::Wgpu(surface, ..) => surface.gpu.finish()?,
        }
        Ok(())
    }

    /// Rebuilds the built-in programs from other sources (hot reload):
    /// `read(file, shipped)` gives, for each shipped shader file, the name
    /// its errors report and the text to build; `Err` is its reason. On
    /// success the next frame uses the new programs (their count is
    /// returned); on failure the old ones draw on and the error names the
    /// file and line.
    pub fn reload_builtins(&mut self, read: &mut ShaderReader<'_>) -> Result<usize, String> {
        match self {
            #[cfg(feature = "gl")]
            Self::Gl(_, renderer) => reload_gl(renderer, read),
            #[cfg(feature = "wgpu")]
            Self::Wgpu(surface, renderer, _) => reload_wgpu(renderer, &surface.gpu, read),
        }
    }
}

/// GL's built-in programs rebuilt from what `read` gives (the one adapter
/// from a [`ShaderReader`] to farol-gl's loader, for windows and headless
/// renderers alike).
#[cfg(feature = "gl")]
pub(crate) fn reload_gl(
    renderer: &mut farol_gl::GlRenderer,
    read: &mut ShaderReader<'_>,
) -> Result<usize, String> {
    renderer
        .reload_builtins(&mut |s: &farol_gl::ShaderSource| {
            read(&s.file, &s.text)
                .map(|(file, text)| farol_gl::ShaderSource::owned(file, text))
                .map_err(farol_gl::GlError::Gl)
        })
        .map_err(|e| e.to_string())
}

/// wgpu's built-in programs rebuilt from what `read` gives (see
/// [`reload_gl`]).
#[cfg(feature = "wgpu")]
pub(crate) fn reload_wgpu(
    renderer: &mut farol_wgpu::WgpuRenderer,
    gpu: &farol_wgpu::Gpu,
    read: &mut ShaderReader<'_>,
) -> Result<usize, String> {
    renderer
        .reload_builtins(gpu, &mut |file, text| {
            read(file, text).map_err(|message| farol_wgpu::WgpuError::Shader {
                file: file.into(),
                message,
            })
        })
        .map_err(|e| e.to_string())
}
