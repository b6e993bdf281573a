//! A winit window surface for the wgpu backend.

use std::sync::Arc;

use winit::window::Window;

use crate::device::{BackendChoice, Gpu};
use crate::error::WgpuError;
use crate::renderer::WgpuRenderer;
use crate::target::depth_view;

/// What draws over a frame before it is presented: it gets the device,
/// the frame's view and its size in pixels, and submits its own commands.
pub type OverlayFn<'a> = dyn FnMut(&Gpu, &wgpu::TextureView, [u32; 2]) + 'a;

/// What a frame drawn with an overlay reads back.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Capture {
    /// Nothing.
    No,
    /// The frame as farol drew it, without the overlay (a screenshot).
    Frame,
    /// What the window shows: the frame with the overlay over it.
    Shown,
}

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
        // Copying out of the surface (screenshots) where it allows it.
        let usage =
            wgpu::TextureUsages::RENDER_ATTACHMENT | (caps.usages & wgpu::TextureUsages::COPY_SRC);
        let config = wgpu::SurfaceConfiguration {
            usage,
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

    /// Renders one frame of `world` and presents it; `Ok(false)` when nothing
    /// was drawn: the window is 0 × 0 or its surface temporarily unavailable.
    pub fn render(
        &mut self,
        renderer: &mut WgpuRenderer,
        world: &mut impl farol_gpu::Frame,
    ) -> Result<bool, WgpuError> {
        Ok(self
            .render_frame(renderer, world, Capture::No, None)?
            .is_some())
    }

    /// Renders one frame of `world`, then lets `overlay` draw over it (the
    /// lab's panel: it gets the device, the frame's view and its size in
    /// pixels, and submits its own commands), and presents it; `capture`
    /// says what comes back (an empty image for [`Capture::No`]). `Ok(None)`
    /// when nothing was drawn (as [`WgpuWindow::render`]).
    pub fn render_overlaid(
        &mut self,
        renderer: &mut WgpuRenderer,
        world: &mut impl farol_gpu::Frame,
        capture: Capture,
        overlay: &mut OverlayFn<'_>,
    ) -> Result<Option<image::RgbaImage>, WgpuError> {
        if capture != Capture::No && !self.config.usage.contains(wgpu::TextureUsages::COPY_SRC) {
            let shot = if capture == Capture::Shown {
                self.capture_offscreen(renderer, world, Some(&mut *overlay))?
            } else {
                self.capture_offscreen(renderer, world, None)?
            };
            return Ok(self
                .render_frame(renderer, world, Capture::No, Some(overlay))?
                .map(|_| shot));
        }
        self.render_frame(renderer, world, capture, Some(overlay))
    }

    /// Renders one frame like [`WgpuWindow::render`] and returns what it
    /// shows (RGBA, top row first; `None` when no frame could be drawn): read
    /// back from the surface texture before it is presented where the surface
    /// can be copied from (Vulkan). Where it cannot (wgpu's GL backend offers
    /// no `COPY_SRC` on surfaces), the same frame is first drawn into a
    /// texture of the surface's format and size, with the same renderer, and
    /// that texture is read: renders are deterministic, so it holds the
    /// pixels the window then presents.
    pub fn render_and_capture(
        &mut self,
        renderer: &mut WgpuRenderer,
        world: &mut impl farol_gpu::Frame,
    ) -> Result<Option<image::RgbaImage>, WgpuError> {
        if self.config.usage.contains(wgpu::TextureUsages::COPY_SRC) {
            return self.render_frame(renderer, world, Capture::Frame, None);
        }
        let shot = self.capture_offscreen(renderer, world, None)?;
        Ok(self
            .render_frame(renderer, world, Capture::No, None)?
            .map(|_| shot))
    }

    /// The frame drawn into a texture of the surface's format and size, the
    /// overlay over it if given, and read back (for surfaces that cannot be
    /// copied from).
    fn capture_offscreen(
        &mut self,
        renderer: &mut WgpuRenderer,
        world: &mut impl farol_gpu::Frame,
        overlay: Option<&mut OverlayFn<'_>>,
    ) -> Result<image::RgbaImage, WgpuError> {
        let (w, h) = (self.config.width, self.config.height);
        let texture = self.gpu.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("farol window capture"),
            size: wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: self.config.format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::COPY_SRC
                | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        let view = texture.create_view(&Default::default());
        renderer.render_to_view(world, &view, &self.depth, self.config.format)?;
        if let Some(overlay) = overlay {
            overlay(&self.gpu, &view, [w, h]);
        }
        self.read(&texture)
    }

    /// A colour texture of the surface's format, as RGBA.
    fn read(&self, texture: &wgpu::Texture) -> Result<image::RgbaImage, WgpuError> {
        let mut img =
            crate::target::read_texture(&self.gpu, texture, texture.width(), texture.height())?;
        if matches!(
            self.config.format,
            wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
        ) {
            for p in img.pixels_mut() {
                p.0.swap(0, 2);
            }
        }
        Ok(img)
    }

    /// Renders and presents one frame, `overlay` drawn over it before it is
    /// presented: `None` when none could be drawn, else what `capture` asks
    /// for (an empty image for [`Capture::No`]).
    fn render_frame(
        &mut self,
        renderer: &mut WgpuRenderer,
        world: &mut impl farol_gpu::Frame,
        capture: Capture,
        overlay: Option<&mut OverlayFn<'_>>,
    ) -> Result<Option<image::RgbaImage>, WgpuError> {
        let size = self.window.inner_size();
        if size.width == 0 || size.height == 0 {
            return Ok(None);
        }
        let frame = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(f)
            | wgpu::CurrentSurfaceTexture::Suboptimal(f) => f,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.surface.configure(&self.gpu.device, &self.config);
                return Ok(None);
            }
            other => return Err(WgpuError::Surface(format!("{other:?}"))),
        };
        let view = frame.texture.create_view(&Default::default());
        renderer.render_to_view(world, &view, &self.depth, self.config.format)?;
        let mut shot = if capture == Capture::Frame {
            self.read(&frame.texture)?
        } else {
            image::RgbaImage::new(0, 0)
        };
        if let Some(overlay) = overlay {
            overlay(&self.gpu, &view, [self.config.width, self.config.height]);
        }
        if capture == Capture::Shown {
            shot = self.read(&frame.texture)?;
        }
        self.window.pre_present_notify();
        self.gpu.queue.present(frame);
        self.gpu.check()?;
        Ok(Some(shot))
    }
}
