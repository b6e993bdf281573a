//! Windowed OpenGL: a winit window with a glutin context (vsync on).

use std::ffi::CString;
use std::num::NonZeroU32;
use std::rc::Rc;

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
    pub gl: Rc<glow::Context>,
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
            gl: Rc::new(gl),
            debug,
            surface,
            reset,
            context,
            window,
        })
    }

    /// The context's reset watch, for [`crate::GlRenderer::watch_resets`]
    /// ([`ResetWatch::NONE`] where the driver gave no robust context).
    pub fn reset_watch(&self) -> ResetWatch {
        self.reset
    }

    /// The address of GL function `name` in this context's display: the
    /// loader for a second function table on the same context (the lab's
    /// panel paints through `egui_glow`, which is on another glow version).
    pub fn get_proc_address(&self, name: &std::ffi::CStr) -> *const std::ffi::c_void {
        self.context.display().get_proc_address(name)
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

/// `eglMakeCurrent` (display, draw surface, read surface, context) or
/// `glXMakeContextCurrent` (display, draw drawable, read drawable,
/// context), with the window's display, context and surface.
#[derive(Clone, Copy)]
enum MakeCurrent {
    Egl(EglMakeCurrent, [Ptr; 3]),
    Glx(GlxMakeContextCurrent, [Ptr; 2], u64),
}

type EglMakeCurrent = unsafe extern "system" fn(Ptr, Ptr, Ptr, Ptr) -> u32;
type GlxMakeContextCurrent = unsafe extern "C" fn(Ptr, u64, u64, Ptr) -> i32;
type Ptr = *const std::ffi::c_void;

/// What makes [`SideBuffer`]s for one window: its display, config,
/// context and surface, and the platform's call that makes a context
/// current with one surface drawn and another read (glutin binds a context
/// to one kind of surface at a time, a window's or a pbuffer's).
pub struct SideBuffers {
    display: glutin::display::Display,
    config: glutin::config::Config,
    make_current: MakeCurrent,
}

/// Which colour buffer of a window and its [`SideBuffer`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Buffer {
    /// The window's back buffer.
    Window,
    /// The side buffer.
    Side,
}

/// A colour buffer of a window's own format beside it: a pbuffer of the
/// window's config. A blit from it into the window (both the default
/// framebuffer, one read and one drawn: [`SideBuffer::bind`]) copies pixels
/// as they are, which llvmpipe does as a `memcpy`; a blit or a draw from a
/// texture into the window is a draw through its rasterizer there (the
/// window's buffer is a BGRA one Mesa types sRGB, which no texture
/// matches, and its rows run the other way).
pub struct SideBuffer {
    surface: Surface<glutin::surface::PbufferSurface>,
    size: [u32; 2],
    make_current: MakeCurrent,
}

impl GlWindowContext {
    /// What makes side buffers of this window ([`SideBuffer`]): an error
    /// where its config makes no pbuffers or its platform is neither EGL
    /// nor GLX.
    pub fn side_buffers(&self) -> Result<SideBuffers, GlError> {
        use glutin::config::{ConfigSurfaceTypes, GetGlConfig};
        use glutin::context::{AsRawContext, RawContext};
        use glutin::display::{AsRawDisplay, RawDisplay};
        use glutin::surface::{AsRawSurface, RawSurface};
        let no = |why: &str| GlError::Context(format!("no side buffer: {why}"));
        let config = self.context.config();
        if !config
            .config_surface_types()
            .contains(ConfigSurfaceTypes::PBUFFER)
        {
            return Err(no("the window's config makes no pbuffers"));
        }
        let display = self.context.display();
        let address = |name: &std::ffi::CStr| {
            let f = self.get_proc_address(name);
            if f.is_null() {
                Err(no(&format!(
                    "the platform has no {}",
                    name.to_string_lossy()
                )))
            } else {
                Ok(f)
            }
        };
        let make_current = match (
            display.raw_display(),
            self.context.raw_context(),
            self.surface.raw_surface(),
        ) {
            (RawDisplay::Egl(d), RawContext::Egl(c), RawSurface::Egl(s)) => {
                let f = address(c"eglMakeCurrent")?;
                // SAFETY: eglMakeCurrent's address, of its signature.
                MakeCurrent::Egl(
                    unsafe { std::mem::transmute::<Ptr, EglMakeCurrent>(f) },
                    [d, c, s],
                )
            }
            (RawDisplay::Glx(d), RawContext::Glx(c), RawSurface::Glx(s)) => {
                let f = address(c"glXMakeContextCurrent")?;
                // SAFETY: glXMakeContextCurrent's address, of its signature.
                MakeCurrent::Glx(
                    unsafe { std::mem::transmute::<Ptr, GlxMakeContextCurrent>(f) },
                    [d, c],
                    s,
                )
            }
            #[allow(unreachable_patterns)]
            _ => return Err(no("the window's platform is neither EGL nor GLX")),
        };
        Ok(SideBuffers {
            display,
            config,
            make_current,
        })
    }
}

impl SideBuffers {
    /// A side buffer of `width` × `height` pixels.
    pub fn make(&self, width: u32, height: u32) -> Result<SideBuffer, GlError> {
        let attributes =
            glutin::surface::SurfaceAttributesBuilder::<glutin::surface::PbufferSurface>::new()
                .build(non_zero(width), non_zero(height));
        // SAFETY: the config is of this display.
        let surface = unsafe {
            self.display
                .create_pbuffer_surface(&self.config, &attributes)
        }
        .map_err(|e| {
            GlError::Context(format!("no {width}×{height} side buffer (a pbuffer): {e}"))
        })?;
        Ok(SideBuffer {
            surface,
            size: [width, height],
            make_current: self.make_current,
        })
    }
}

impl SideBuffer {
    /// Its size in pixels.
    pub fn size(&self) -> [u32; 2] {
        self.size
    }

    /// Makes the window's context current with `draw` as its default
    /// framebuffer's draw buffer and `read` as its read buffer;
    /// `bind(Window, Window)` makes it as the window made it.
    ///
    /// # Safety
    /// The window's context must be current on this thread, and the
    /// [`GlWindowContext`] this came from alive.
    pub unsafe fn bind(&self, draw: Buffer, read: Buffer) -> Result<(), GlError> {
        use glutin::surface::{AsRawSurface, RawSurface};
        let made = match (self.make_current, self.surface.raw_surface()) {
            (MakeCurrent::Egl(f, [display, context, window]), RawSurface::Egl(side)) => {
                let surface = |b| match b {
                    Buffer::Window => window,
                    Buffer::Side => side,
                };
                // SAFETY: handles of one live display; the caller keeps
                // the window.
                unsafe { f(display, surface(draw), surface(read), context) != 0 }
            }
            (MakeCurrent::Glx(f, [display, context], window), RawSurface::Glx(side)) => {
                let drawable = |b| match b {
                    Buffer::Window => window,
                    Buffer::Side => side,
                };
                // SAFETY: as above.
                unsafe { f(display, drawable(draw), drawable(read), context) != 0 }
            }
            #[allow(unreachable_patterns)]
            _ => false,
        };
        if made {
            Ok(())
        } else {
            Err(GlError::Context(format!(
                "the side buffer could not be bound (drawing the {draw:?}, reading the {read:?})"
            )))
        }
    }
}
