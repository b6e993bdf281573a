//! The device: headless on the backend of your choice.

use std::sync::{Arc, Mutex};

use crate::error::WgpuError;

/// Which wgpu backend to run on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BackendChoice {
    /// Vulkan (lavapipe on a machine without GPU).
    Vulkan,
    /// OpenGL / GLES over EGL (llvmpipe on a machine without GPU).
    Gl,
    /// `WGPU_BACKEND` if set, else any of the above.
    FromEnv,
}

impl BackendChoice {
    /// The wgpu backends this choice enables.
    pub fn backends(self) -> wgpu::Backends {
        match self {
            Self::Vulkan => wgpu::Backends::VULKAN,
            Self::Gl => wgpu::Backends::GL,
            Self::FromEnv => {
                wgpu::Backends::from_env().unwrap_or(wgpu::Backends::VULKAN | wgpu::Backends::GL)
            }
        }
    }

    /// Its name in messages.
    pub fn name(self) -> &'static str {
        match self {
            Self::Vulkan => "vulkan",
            Self::Gl => "gl",
            Self::FromEnv => "WGPU_BACKEND or any",
        }
    }
}

/// Set when wgpu reports the device lost (or destroyed), with the reason.
#[derive(Debug, Clone, Default)]
pub struct LostFlag(Arc<Mutex<Option<String>>>);

impl LostFlag {
    /// The reason, once the device is lost.
    pub fn reason(&self) -> Option<String> {
        self.0.lock().ok().and_then(|g| g.clone())
    }
}

/// Instance, adapter, device and queue, with wgpu's uncaptured errors collected.
pub struct Gpu {
    /// The instance.
    pub instance: wgpu::Instance,
    /// The adapter.
    pub adapter: wgpu::Adapter,
    /// The device.
    pub device: wgpu::Device,
    /// The queue.
    pub queue: wgpu::Queue,
    errors: Arc<Mutex<Vec<String>>>,
    lost: LostFlag,
}

impl std::fmt::Debug for Gpu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Gpu")
            .field("adapter", &self.adapter.get_info().name)
            .finish()
    }
}

impl Gpu {
    /// Waits until the device has finished every submission so far.
    pub fn finish(&self) -> Result<(), WgpuError> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| WgpuError::Device(e.to_string()))?;
        Ok(())
    }

    /// A headless device on `backend`.
    pub fn headless(backend: BackendChoice) -> Result<Self, WgpuError> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = backend.backends();
        let instance = wgpu::Instance::new(desc);
        Self::with_instance(instance, backend, None)
    }

    /// A device on `instance` able to present to `surface` (if given).
    pub fn with_instance(
        instance: wgpu::Instance,
        backend: BackendChoice,
        surface: Option<&wgpu::Surface<'_>>,
    ) -> Result<Self, WgpuError> {
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: surface,
            apply_limit_buckets: false,
        }))
        .map_err(|e| WgpuError::NoAdapter {
            backend: backend.name().into(),
            reason: e.to_string(),
        })?;
        // WebGL 2's limits, and the adapter's storage buffers (two, for the
        // clustered variants' light and cluster buffers) where it has them.
        let mut limits =
            wgpu::Limits::downlevel_webgl2_defaults().using_resolution(adapter.limits());
        let offered = adapter.limits();
        if adapter
            .get_downlevel_capabilities()
            .flags
            .contains(wgpu::DownlevelFlags::FRAGMENT_STORAGE)
            && offered.max_storage_buffers_per_shader_stage >= 2
        {
            limits.max_storage_buffers_per_shader_stage = 2;
            limits.max_storage_buffer_binding_size = offered.max_storage_buffer_binding_size;
        }
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("farol"),
            required_features: wgpu::Features::empty(),
            required_limits: limits,
            ..Default::default()
        }))
        .map_err(|e| WgpuError::Device(e.to_string()))?;
        seamless_cube_maps(&device);
        let errors = Arc::new(Mutex::new(Vec::new()));
        let sink = errors.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            log::error!("wgpu: {e}");
            if let Ok(mut v) = sink.lock() {
                v.push(e.to_string());
            }
        }));
        let lost = LostFlag::default();
        let flag = lost.0.clone();
        device.set_device_lost_callback(move |reason, message| {
            log::error!("wgpu device lost ({reason:?}): {message}");
            if let Ok(mut g) = flag.lock() {
                *g = Some(format!("{reason:?}: {message}"));
            }
        });
        log::info!("wgpu on {:?}", adapter.get_info());
        Ok(Self {
            lost,
            instance,
            adapter,
            device,
            queue,
            errors,
        })
    }

    /// The adapter's name and backend, e.g. "llvmpipe (LLVM 15.0.6, 256 bits) (Vulkan)".
    pub fn describe(&self) -> String {
        let info = self.adapter.get_info();
        format!("{} ({:?})", info.name, info.backend)
    }

    /// The flag a lost device sets (renderers check it before each frame).
    pub fn lost_flag(&self) -> LostFlag {
        self.lost.clone()
    }

    /// Validation and out-of-memory errors wgpu reported and nobody caught, drained.
    pub fn take_errors(&self) -> Vec<String> {
        self.errors
            .lock()
            .map(|mut v| std::mem::take(&mut *v))
            .unwrap_or_default()
    }

    /// Fails with the first uncaught error, if any.
    pub fn check(&self) -> Result<(), WgpuError> {
        if let Some(reason) = self.lost.reason() {
            return Err(WgpuError::DeviceLost(reason));
        }
        match self.take_errors().into_iter().next() {
            None => Ok(()),
            Some(e) => Err(WgpuError::Validation(e)),
        }
    }
}

/// Turns on seamless cube-map filtering on wgpu's GL backend, as farol's GL
/// backend does and Vulkan always filters (wgpu does not; llvmpipe's GLES
/// context then clamps each face). Nothing on another backend, or where the
/// context refuses (the error is cleared).
fn seamless_cube_maps(device: &wgpu::Device) {
    use glow::HasContext;
    const TEXTURE_CUBE_MAP_SEAMLESS: u32 = 0x884F;
    // SAFETY: wgpu's own GL context, current for the call; one enable,
    // which no state wgpu tracks depends on.
    on_context(device, |gl| unsafe {
        gl.enable(TEXTURE_CUBE_MAP_SEAMLESS);
        let error = gl.get_error();
        if error != 0 {
            log::debug!("wgpu-gl: no seamless cube maps (GL error {error:#x})");
        }
    });
}

/// Runs `f` on `device`'s GL context, locked (made current) for it: `None`
/// where the device is not on wgpu's GL backend.
fn on_context<R>(device: &wgpu::Device, f: impl FnOnce(&glow::Context) -> R) -> Option<R> {
    // SAFETY: the raw device is only used for its context, which the lock
    // makes current on this thread for `f` alone.
    let hal = unsafe { device.as_hal::<wgpu::hal::api::Gles>() }?;
    let gl = hal.context().lock();
    Some(f(&gl))
}
