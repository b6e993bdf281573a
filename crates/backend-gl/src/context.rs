//! Headless OpenGL: EGL's device platform, a surfaceless 3.3 core context.

use std::ffi::CString;
use std::num::NonZeroU32;
use std::sync::{Arc, Mutex};

use glow::HasContext;
use glutin::api::egl::context::PossiblyCurrentContext;
use glutin::api::egl::device::Device;
use glutin::api::egl::display::Display;
use glutin::config::{Api, ConfigSurfaceTypes, ConfigTemplateBuilder, GlConfig};
use glutin::context::{
    ContextApi, ContextAttributes, ContextAttributesBuilder, GlProfile, Robustness, Version,
};
use glutin::prelude::*;

use crate::error::GlError;
use crate::reset::ResetWatch;

/// One message from the driver's debug output (KHR_debug).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GlMessage {
    /// `GL_DEBUG_TYPE_*`.
    pub kind: u32,
    /// `GL_DEBUG_SEVERITY_*`.
    pub severity: u32,
    /// The text.
    pub text: String,
}

impl GlMessage {
    /// Whether this is an error or a high/medium-severity warning (not a notification).
    pub fn is_problem(&self) -> bool {
        self.kind == glow::DEBUG_TYPE_ERROR
            || matches!(
                self.severity,
                glow::DEBUG_SEVERITY_HIGH | glow::DEBUG_SEVERITY_MEDIUM
            )
    }
}

/// The driver's debug messages, collected (and logged) as they arrive.
#[derive(Debug, Clone, Default)]
pub struct DebugLog(Arc<Mutex<Vec<GlMessage>>>);

impl DebugLog {
    /// Routes `gl`'s debug output here and to `log`. Returns `false` where the
    /// context has no KHR_debug (then errors are only caught by `glGetError`).
    pub fn install(gl: &mut glow::Context) -> (Self, bool) {
        let log = Self::default();
        if !gl.supported_extensions().contains("GL_KHR_debug") {
            return (log, false);
        }
        let sink = log.0.clone();
        // SAFETY: the context is current on this thread; the callback only
        // touches its own Arc.
        unsafe {
            gl.enable(glow::DEBUG_OUTPUT_SYNCHRONOUS);
            gl.debug_message_callback(move |_source, kind, _id, severity, text| {
                let m = GlMessage {
                    kind,
                    severity,
                    text: text.to_owned(),
                };
                if m.is_problem() {
                    log::warn!("GL: {text}");
                } else {
                    log::debug!("GL: {text}");
                }
                if let Ok(mut v) = sink.lock() {
                    v.push(m);
                }
            });
        }
        (log, true)
    }

    /// The problems (errors, high/medium warnings) received so far.
    pub fn problems(&self) -> Vec<GlMessage> {
        self.0
            .lock()
            .map(|v| v.iter().filter(|m| m.is_problem()).cloned().collect())
            .unwrap_or_default()
    }
}

/// A current OpenGL 3.3 core context with no window: EGL's device platform
/// (`EGL_EXT_platform_device`), no surface, rendering into FBOs.
pub struct HeadlessGl {
    /// The GL function table.
    pub gl: Arc<glow::Context>,
    /// The driver's debug messages.
    pub debug: DebugLog,
    renderer: String,
    reset: ResetWatch,
    context_: PossiblyCurrentContext,
    _display: Display,
}

impl std::fmt::Debug for HeadlessGl {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("HeadlessGl")
            .field("renderer", &self.renderer)
            .finish()
    }
}

impl HeadlessGl {
    /// Makes a context on the first EGL device that gives one (llvmpipe on a
    /// machine without GPU). Fails with every device's reason when none does.
    pub fn new() -> Result<Self, GlError> {
        let devices: Vec<Device> = Device::query_devices()
            .map_err(|e| GlError::Context(format!("EGL devices cannot be listed ({e}); is libEGL (libegl1, libegl-mesa0) installed?")))?
            .collect();
        if devices.is_empty() {
            return Err(GlError::Context(
                "EGL lists no device (install libegl-mesa0 for llvmpipe)".into(),
            ));
        }
        let mut reasons = Vec::new();
        for device in &devices {
            match Self::on_device(device) {
                Ok(ctx) => return Ok(ctx),
                Err(e) => reasons.push(format!(
                    "{:?}: {e}",
                    device.name().unwrap_or("unnamed device")
                )),
            }
        }
        Err(GlError::Context(reasons.join("; ")))
    }

    fn on_device(device: &Device) -> Result<Self, String> {
        // SAFETY: no native display handle is passed.
        let display = unsafe { Display::with_device(device, None) }.map_err(|e| e.to_string())?;
        let template = ConfigTemplateBuilder::new()
            .with_surface_type(ConfigSurfaceTypes::PBUFFER)
            .with_api(Api::OPENGL)
            .build();
        // SAFETY: the template is valid for this display.
        let config = unsafe { display.find_configs(template) }
            .map_err(|e| e.to_string())?
            .max_by_key(|c| (c.depth_size(), c.alpha_size()))
            .ok_or("no PBUFFER config with OpenGL")?;
        let attributes = |robustness| {
            ContextAttributesBuilder::new()
                .with_context_api(ContextApi::OpenGl(Some(Version::new(3, 3))))
                .with_profile(GlProfile::Core)
                .with_debug(cfg!(debug_assertions))
                .with_robustness(robustness)
                .build(None)
        };
        // SAFETY: the config comes from this display.
        let (context, reset) =
            unsafe { create_context(&display, &config, attributes) }.map_err(|e| e.to_string())?;
        let context = context
            .make_current_surfaceless()
            .map_err(|e| e.to_string())?;
        // SAFETY: the context is current; symbols come from this display.
        let mut gl = unsafe {
            glow::Context::from_loader_function(|s| {
                CString::new(s).map_or(std::ptr::null(), |s| display.get_proc_address(&s).cast())
            })
        };
        let (debug, _) = DebugLog::install(&mut gl);
        // SAFETY: the context is current.
        unsafe { set_defaults(&gl) };
        // SAFETY: plain queries on the current context.
        let renderer = unsafe { gl.get_parameter_string(glow::RENDERER) };
        log::info!("headless OpenGL on {renderer}");
        Ok(Self {
            gl: Arc::new(gl),
            debug,
            renderer,
            reset,
            context_: context,
            _display: display,
        })
    }

    /// Makes this context current on the calling thread again — needed after
    /// something else (another GL context, wgpu's GL backend) took the thread.
    pub fn make_current(&self) -> Result<(), GlError> {
        self.context_
            .make_current_surfaceless()
            .map_err(|e| GlError::Context(format!("cannot make the context current again: {e}")))
    }

    /// The context's reset watch, for [`crate::renderer::GlRenderer::watch_resets`]
    /// ([`ResetWatch::NONE`] where the driver gave no robust context).
    pub fn reset_watch(&self) -> ResetWatch {
        self.reset
    }

    /// The driver's renderer string (e.g. "llvmpipe (LLVM 15.0.6, 256 bits)").
    pub fn renderer(&self) -> &str {
        &self.renderer
    }
}

/// Creates a context with `LOSE_CONTEXT_ON_RESET` robustness where the driver
/// offers it (so that a GPU reset is seen), else a plain one; returns it with
/// its reset watch ([`ResetWatch::NONE`] for a plain one).
///
/// # Safety
/// `config` must come from `display`, and the attributes' window handle (if
/// any) must be a live window of that display.
pub(crate) unsafe fn create_context<D: GlDisplay>(
    display: &D,
    config: &D::Config,
    attributes: impl Fn(Robustness) -> ContextAttributes,
) -> glutin::error::Result<(D::NotCurrentContext, ResetWatch)> {
    // SAFETY: the caller's contract.
    match unsafe {
        display.create_context(config, &attributes(Robustness::RobustLoseContextOnReset))
    } {
        Ok(context) => {
            // SAFETY: symbols of this display, used while the context is current.
            let reset = unsafe { ResetWatch::load(|name| display.get_proc_address(name)) };
            Ok((context, reset))
        }
        Err(e) => {
            log::info!("no robust OpenGL context ({e}); a GPU reset will not be detected");
            // SAFETY: the caller's contract.
            let context =
                unsafe { display.create_context(config, &attributes(Robustness::NotRobust)) }?;
            Ok((context, ResetWatch::NONE))
        }
    }
}

/// `NonZeroU32` from a size, at least 1.
pub(crate) fn non_zero(v: u32) -> NonZeroU32 {
    NonZeroU32::new(v.max(1)).unwrap_or(NonZeroU32::MIN)
}

/// Sets the context state farol's programs rely on, once, when a context is
/// made: `vcolor` reads white where a buffer has no colours (a disabled
/// attribute reads the context's generic value, which nothing else changes).
///
/// # Safety
/// The context must be current.
pub(crate) unsafe fn set_defaults(gl: &glow::Context) {
    let c = farol_gpu::Attribute::Color.location();
    // SAFETY: the current context; location 6 is below GL's minimum of 16 attributes.
    unsafe { gl.vertex_attrib_4_f32(c, 1.0, 1.0, 1.0, 1.0) };
}
