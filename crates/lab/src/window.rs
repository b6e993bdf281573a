//! The lab's panel in farol's windows: egui, fed by winit's events through
//! `egui-winit`, painted over the frame by `egui_glow` (GL) or `egui-wgpu`.
//!
//! On GL the panel paints through a second function table on the window's
//! own context: `egui_glow` 0.37 is built on glow 0.17 and farol on glow
//! 0.18, and the two tables load the same functions from the same display.
//! farol's renderer forgets what it had bound at the start of every frame,
//! so the state egui leaves behind is set again before farol draws.

use farol_core::World;
#[cfg(feature = "wgpu")]
use farol_wgpu::wgpu;
use winit::event::WindowEvent;
use winit::window::Window;

/// What paints egui's triangles.
enum Painter {
    #[cfg(feature = "gl")]
    Gl(egui_glow::Painter),
    #[cfg(feature = "wgpu")]
    Wgpu(Box<egui_wgpu::Renderer>),
}

/// The panel of one window: the lab, egui's context and input state, the
/// painter, and the last run's output waiting to be painted.
pub struct Overlay {
    /// The panel's state and edits.
    pub lab: crate::Lab,
    ctx: egui::Context,
    state: egui_winit::State,
    painter: Painter,
    primitives: Vec<egui::ClippedPrimitive>,
    textures: egui::TexturesDelta,
    pixels_per_point: f32,
}

impl Overlay {
    fn with_painter(window: &Window, painter: Painter) -> Self {
        let ctx = egui::Context::default();
        let state = egui_winit::State::new(
            ctx.clone(),
            egui::ViewportId::ROOT,
            window,
            Some(window.scale_factor() as f32),
            None,
            None,
        );
        Self {
            lab: crate::Lab::new(),
            ctx,
            state,
            painter,
            primitives: Vec::new(),
            textures: egui::TexturesDelta::default(),
            pixels_per_point: window.scale_factor() as f32,
        }
    }

    /// The panel of a GL window: `egui_glow` on a second function table
    /// loaded from the window's context (which must be current).
    #[cfg(feature = "gl")]
    pub fn gl(ctx: &farol_gl::GlWindowContext) -> anyhow::Result<Self> {
        // SAFETY: the window's context is current; every function is
        // loaded from its own display.
        let gl = unsafe {
            glow017::Context::from_loader_function_cstr(|name| ctx.get_proc_address(name))
        };
        let painter = egui_glow::Painter::new(std::sync::Arc::new(gl), "", None, false)
            .map_err(|e| anyhow::anyhow!("the lab's panel cannot paint on this GL: {e}"))?;
        Ok(Self::with_painter(&ctx.window, Painter::Gl(painter)))
    }

    /// The panel of a wgpu window, painting into its surface's format.
    #[cfg(feature = "wgpu")]
    pub fn wgpu(surface: &farol_wgpu::window::WgpuWindow) -> Self {
        let options = egui_wgpu::RendererOptions {
            // The surface is not sRGB: egui's dither assumes it is.
            dithering: false,
            ..Default::default()
        };
        let renderer = egui_wgpu::Renderer::new(&surface.gpu.device, surface.format(), options);
        Self::with_painter(&surface.window, Painter::Wgpu(Box::new(renderer)))
    }

    /// Feeds a window event to the panel while it shows; `true` when the
    /// panel took it (the camera controls then leave it alone).
    pub fn on_event(&mut self, window: &Window, event: &WindowEvent) -> bool {
        if !self.lab.visible() {
            return false;
        }
        self.state.on_window_event(window, event).consumed
    }

    /// Runs the panel for this frame, applying its edits to `world`, and
    /// keeps what it draws for [`Overlay::paint_gl`] or
    /// [`Overlay::paint_wgpu`]. Hidden, it does nothing at all.
    pub fn run(&mut self, window: &Window, world: &mut World, frame_ms: f32) {
        self.lab.record_frame(frame_ms);
        self.primitives.clear();
        if !self.lab.visible() {
            return;
        }
        let input = self.state.take_egui_input(window);
        let lab = &mut self.lab;
        let output = self.ctx.run_ui(input, |ui| {
            lab.ui(ui, world);
        });
        self.state
            .handle_platform_output(window, output.platform_output);
        self.pixels_per_point = output.pixels_per_point;
        self.primitives = self.ctx.tessellate(output.shapes, output.pixels_per_point);
        self.textures.append(output.textures_delta);
    }

    /// Paints the panel into the bound (window) framebuffer of `size` pixels.
    #[cfg(feature = "gl")]
    pub fn paint_gl(&mut self, size: [u32; 2]) {
        #[allow(irrefutable_let_patterns)]
        let Painter::Gl(painter) = &mut self.painter else {
            return;
        };
        if self.primitives.is_empty() && self.textures.is_empty() {
            return;
        }
        painter.paint_and_update_textures(
            size,
            self.pixels_per_point,
            &self.primitives,
            &mut self.textures,
        );
        self.textures.clear();
    }

    /// Paints the panel over `view`, `size` pixels, submitting its commands.
    #[cfg(feature = "wgpu")]
    pub fn paint_wgpu(&mut self, gpu: &farol_wgpu::Gpu, view: &wgpu::TextureView, size: [u32; 2]) {
        #[allow(irrefutable_let_patterns)]
        let Painter::Wgpu(renderer) = &mut self.painter else {
            return;
        };
        if self.primitives.is_empty() && self.textures.is_empty() {
            return;
        }
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: size,
            pixels_per_point: self.pixels_per_point,
        };
        for (id, deltas) in &self.textures.set {
            for delta in deltas {
                renderer.update_texture(&gpu.device, &gpu.queue, *id, delta);
            }
        }
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("farol lab panel"),
            });
        let extra = renderer.update_buffers(
            &gpu.device,
            &gpu.queue,
            &mut encoder,
            &self.primitives,
            &screen,
        );
        {
            let pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("farol lab panel"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Load,
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            renderer.render(&mut pass.forget_lifetime(), &self.primitives, &screen);
        }
        gpu.queue
            .submit(extra.into_iter().chain(std::iter::once(encoder.finish())));
        for id in &self.textures.free {
            renderer.free_texture(id);
        }
        self.textures.clear();
    }
}

impl Drop for Overlay {
    fn drop(&mut self) {
        // Texture changes a frame never painted (a 0 × 0 window) die with it.
        self.textures.clear();
        #[cfg(feature = "gl")]
        #[allow(irrefutable_let_patterns)] // GL alone: the only painter
        if let Painter::Gl(p) = &mut self.painter {
            p.destroy();
        }
    }
}
