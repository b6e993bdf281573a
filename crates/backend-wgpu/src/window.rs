//! A winit window surface for the wgpu backend.

use std::sync::Arc;

use winit::window::Window;

use crate::device::{BackendChoice, Gpu};
use crate::error::WgpuError;
use crate::renderer::WgpuRenderer;
use crate::target::depth_view;

/// A window, its surface and the device that presents to it.
///
/// The surface format is a non-sRGB one where the adapter offers it (then the
/// window shows exactly the values an offscreen target holds). Where only sRGB
/// formats exist, the window's colours are the formula's values passed through
/// the sRGB encoding (brighter mid-tones); offscreen renders are unaffected.
pub struct WgpuWindow {
    /// The device.
    pub gpu: Gpu,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    depth: wgpu::TextureView,
    /// The window.
    pub window: Arc<Window>,
}

impl std::fmt::Debug for WgpuWindow {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WgpuWindow")
            .field("format", &self.config.format)
            .finish()
    }
}

impl WgpuWindow {
    /// Makes a surface on `window` and a device that can present to it.
    pub fn new(window: Arc<Window>, backend: BackendChoice) -> Result<Self, WgpuError> {
        // wgpu's GL backend needs the display connection to make EGL surfaces.
        let mut desc = wgpu::InstanceDescriptor::new_with_display_handle(Box::new(window.clone()));
        desc.backends = backend.backends();
        let instance = wgpu::Instance::new(desc);
        let surface = instance
            .create_surface(window.clone())
            .map_err(|e| WgpuError::Surface(e.to_string()))?;
        let gpu = Gpu::with_instance(instance, backend, Some(&surface))?;
        let caps = surface.get_capabilities(&gpu.adapter);
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| !f.is_srgb())
            .or_else(|| caps.formats.first().copied())
            .ok_or_else(|| WgpuError::Surface("the surface offers no format".into()))?;
        if format.is_srgb() {
            log::warn!(
                "only sRGB surface formats exist here: the window shows sRGB-encoded values"
            );
        }
        let size = window.inner_size();
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format,
            width: size.width.max(1),
            height: size.height.max(1),
            present_mode: wgpu::PresentMode::AutoVsync,
            desired_maximum_frame_latency: 2,
            alpha_mode: caps
                .alpha_modes
                .first()
                .copied()
                .unwrap_or(wgpu::CompositeAlphaMode::Auto),
            view_formats: vec![],
            color_space: wgpu::SurfaceColorSpace::Auto,
        };
        surface.configure(&gpu.device, &config);
        let depth = depth_view(&gpu.device, config.width, config.height);
        Ok(Self {
            gpu,
            surface,
            config,
            depth,
            window,
        })
    }

    /// The surface format in use.
    pub fn format(&self) -> wgpu::TextureFormat {
        self.config.format
    }

    /// Follows a resize; a 0 × 0 (minimized) size is ignored.
    pub fn resize(&mut self, width: u32, height: u32) {
        if width == 0 || height == 0 {
            return;
        }
        self.config.width = width;
        self.config.height = height;
        self.surface.configure(&self.gpu.device, &self.config);
        self.depth = depth_view(&self.gpu.device, width, height);
    }

    /// Renders one frame of `world` and presents it. Nothing is drawn while the
    /// window is 0 × 0 or its surface is temporarily unavailable.
    pub fn render(
        &mut self,
        renderer: &mut WgpuRenderer,
        world: &mut farol_core::World,
    ) -> Result<(), WgpuError> {
        let size = self.window.inner_size();
        if size.width == 0 || size.height == 0 {
            return Ok(());
        }
        let frame = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(f)
            | wgpu::CurrentSurfaceTexture::Suboptimal(f) => f,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.surface.configure(&self.gpu.device, &self.config);
                return Ok(());
            }
            other => return Err(WgpuError::Surface(format!("{other:?}"))),
        };
        let view = frame.texture.create_view(&Default::default());
        renderer.render_to_view(world, &view, &self.depth, self.config.format)?;
        self.window.pre_present_notify();
        self.gpu.queue.present(frame);
        self.gpu.check()
    }
}
