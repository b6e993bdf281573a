//! Windowed OpenGL: a winit window with a glutin context (vsync on).

use std::ffi::CString;
use std::num::NonZeroU32;
use std::sync::Arc;

use glutin::config::{ConfigTemplateBuilder, GlConfig};
use glutin::context::{
    ContextApi, ContextAttributesBuilder, GlProfile, PossiblyCurrentContext, Version,
};
use glutin::display::GetGlDisplay;
use glutin::prelude::*;
use glutin::surface::{Surface, SwapInterval, WindowSurface};
use glutin_winit::{DisplayBuilder, GlWindow};
use raw_window_handle::HasWindowHandle;
use winit::event_loop::ActiveEventLoop;
use winit::window::{Window, WindowAttributes};

use crate::context::{DebugLog, create_context, non_zero};
use crate::error::GlError;
use crate::reset::ResetWatch;

/// A window with a current GL 3.3 core context and its surface.
pub struct GlWindowContext {
    /// The GL function table.
    pub gl: Arc<glow::Context>,
    /// The driver's debug messages.
    pub debug: DebugLog,
    surface: Surface<WindowSurface>,
    reset: ResetWatch,
    context: PossiblyCurrentContext,
    /// The window (dropped last).
    pub window: Window,
}

impl std::fmt::Debug for GlWindowContext {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GlWindowContext")
            .field("size", &self.window.inner_size())
            .finish()
    }
}

impl GlWindowContext {
    /// Opens a window and makes a GL context current on it.
    pub fn new(
        event_loop: &ActiveEventLoop,
        attributes: WindowAttributes,
    ) -> Result<Self, GlError> {
        let err = |what: &str, e: &dyn std::fmt::Display| GlError::Context(format!("{what}: {e}"));
        let template = ConfigTemplateBuilder::new().with_depth_size(24);
        let (window, config) = DisplayBuilder::new()
            .with_window_attributes(Some(attributes))
            .build(event_loop, template, |configs| {
                configs
                    .max_by_key(|c| (c.depth_size() >= 24, c.num_samples() == 0, c.alpha_size()))
                    .expect("the display offers at least one config")
            })
            .map_err(|e| err("cannot create the window", &e))?;
        let window = window.ok_or_else(|| GlError::Context("no window was created".into()))?;
        let handle = window
            .window_handle()
            .map_err(|e| err("no window handle", &e))?
            .as_raw();
        let display = config.display();
        let attributes = |robustness| {
            ContextAttributesBuilder::new()
                .with_context_api(ContextApi::OpenGl(Some(Version::new(3, 3))))
                .with_profile(GlProfile::Core)
                .with_robustness(robustness)
                .build(Some(handle))
        };
        // SAFETY: the config and handle come from this display and window.
        let (context, reset) = unsafe { create_context(&display, &config, attributes) }
            .map_err(|e| err("cannot create the context", &e))?;
        let surface_attributes = window
            .build_surface_attributes(Default::default())
            .map_err(|e| err("no surface attributes", &e))?;
        // SAFETY: as above.
        let surface = unsafe { display.create_window_surface(&config, &surface_attributes) }
            .map_err(|e| err("cannot create the surface", &e))?;
        let context = context
            .make_current(&surface)
            .map_err(|e| err("cannot make the context current", &e))?;
        if let Err(e) = surface.set_swap_interval(&context, SwapInterval::Wait(NonZeroU32::MIN)) {
            log::warn!("vsync is not available: {e}");
        }
        // SAFETY: the context is current; symbols come from its display.
        let mut gl = unsafe {
            glow::Context::from_loader_function(|s| {
                CString::new(s).map_or(std::ptr::null(), |s| display.get_proc_address(&s).cast())
            })
        };
        let (debug, _) = DebugLog::install(&mut gl);
        // SAFETY: the context is current.
        unsafe { crate::context::set_defaults(&gl) };
        Ok(Self {
            gl: Arc::new(gl),
            debug,
            surface,
            reset,
            context,
            window,
        })
    }

    /// The context's reset watch, for [`crate::renderer::GlRenderer::watch_resets`]
    /// ([`ResetWatch::NONE`] where the driver gave no robust context).
    pub fn reset_watch(&self) -> ResetWatch {
        self.reset
    }

    /// Follows a window resize; a 0 × 0 (minimized) size is ignored.
    pub fn resize(&self, width: u32, height: u32) {
        if width > 0 && height > 0 {
            self.surface
                .resize(&self.context, non_zero(width), non_zero(height));
        }
    }

    /// Binds the window's framebuffer for drawing.
    pub fn bind(&self) {
        use glow::HasContext;
        // SAFETY: the default framebuffer of the current context.
        unsafe { self.gl.bind_framebuffer(glow::FRAMEBUFFER, None) };
    }

    /// Reads the window's colour back, top row first (a screenshot).
    pub fn screenshot(&self) -> image::RgbaImage {
        use glow::HasContext;
        let size = self.window.inner_size();
        // SAFETY: the default framebuffer of the current context.
        unsafe { self.gl.bind_framebuffer(glow::READ_FRAMEBUFFER, None) };
        crate::target::read_bound_framebuffer(&self.gl, size.width.max(1), size.height.max(1))
    }

    /// Presents the frame.
    pub fn swap_buffers(&self) -> Result<(), GlError> {
        self.surface
            .swap_buffers(&self.context)
            .map_err(|e| GlError::Context(format!("cannot present: {e}")))
    }
}
