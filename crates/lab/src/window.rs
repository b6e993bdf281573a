//! The lab's panel in farol's windows: egui, fed by winit's events through
//! `egui-winit`, painted over the frame by `egui_glow` (GL) or `egui-wgpu`,
//! as their own docs and examples paint: egui's triangles, every frame that
//! shows the panel.
//!
//! On GL the painter shares farol-gl's function table (one glow for the
//! workspace). farol's renderer sets again, at the start of every frame,
//! the state it needs, so what egui leaves bound does not leak into the
//! next frame.
//!
//! egui itself runs only on a frame that may change the panel: an input
//! event, an animation egui asked for, a [`crate::Lab::stale`] panel (a
//! value it shows changed), a new window size or scale, egui's context
//! handed out. Otherwise the last run's triangles are painted again.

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
/// painter, and the last run's triangles, painted on every frame that
/// shows the panel.
pub struct Overlay {
    /// The panel's state and edits.
    pub lab: crate::Lab,
    ctx: egui::Context,
    state: egui_winit::State,
    painter: Painter,
    /// The last run's triangles.
    primitives: Vec<egui::ClippedPrimitive>,
    /// egui's texture changes not yet painted.
    textures: egui::TexturesDelta,
    /// Whether this frame shows the panel (the last run found it visible).
    shown: bool,
    /// The scale the triangles are laid out at.
    pixels_per_point: f32,
    /// The window's size and scale factor at the last egui run.
    laid_out: ([u32; 2], f64),
    /// The window's size and scale factor as its events told them (asking
    /// the window is a round trip to the X server).
    window: ([u32; 2], f64),
    /// When egui asked to run again by (an animation, a tooltip's delay);
    /// `None`: not until something changes.
    due: Option<std::time::Instant>,
    /// Whether the next run must run egui, whatever its input: egui's
    /// context was handed out (its style or fonts may have changed), or a
    /// paint was at a size the last run did not lay out for.
    rerun: std::cell::Cell<bool>,
    /// How many runs ran egui.
    egui_runs: u64,
    /// The comparison's heat map as egui's texture, and which heat map
    /// ([`crate::compare::LiveCompare::made`]) it holds.
    heat: Option<(u64, egui::TextureHandle)>,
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
        let size = window.inner_size();
        let window = ([size.width, size.height], window.scale_factor());
        Self {
            lab: crate::Lab::new(),
            ctx,
            state,
            painter,
            primitives: Vec::new(),
            textures: egui::TexturesDelta::default(),
            shown: false,
            pixels_per_point: window.1 as f32,
            laid_out: window,
            window,
            due: None,
            rerun: std::cell::Cell::new(true),
            egui_runs: 0,
            heat: None,
        }
    }

    /// The panel of a GL window: `egui_glow` on the window's own function
    /// table (its context must be current).
    #[cfg(feature = "gl")]
    pub fn gl(ctx: &farol_gl::GlWindowContext) -> anyhow::Result<Self> {
        let painter = egui_glow::Painter::new(ctx.gl.clone(), "", None, false)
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

    /// The panel of the window `window` draws into.
    pub fn for_window(window: &farol_backends::WindowRenderer) -> anyhow::Result<Self> {
        match window {
            #[cfg(feature = "gl")]
            farol_backends::WindowRenderer::Gl(ctx, _) => Self::gl(ctx),
            #[cfg(feature = "wgpu")]
            farol_backends::WindowRenderer::Wgpu(surface, ..) => Ok(Self::wgpu(surface)),
        }
    }

    /// Paints the panel where `target` says ([`farol_backends::WindowRenderer::present`]
    /// hands it over).
    pub fn paint(&mut self, target: farol_backends::Paint<'_>) {
        match target {
            #[cfg(feature = "gl")]
            farol_backends::Paint::Gl(size) => self.paint_gl(size),
            #[cfg(feature = "wgpu")]
            farol_backends::Paint::Wgpu(gpu, view, size) => self.paint_wgpu(gpu, view, size),
            farol_backends::Paint::_Unused(_) => {}
        }
    }

    /// How many of the runs that showed the panel ran egui; the others
    /// found nothing new (no input, no animation due, the panel not
    /// [`crate::Lab::stale`]) and kept the last run's triangles.
    pub fn egui_runs(&self) -> u64 {
        self.egui_runs
    }

    /// egui's context: its style and fonts, for the panel's looks. The next
    /// run runs egui.
    pub fn context(&self) -> &egui::Context {
        self.rerun.set(true);
        &self.ctx
    }

    /// Feeds a window event to the panel while it shows; `true` when the
    /// panel took it (the camera controls then leave it alone). The window's
    /// every event should come here, shown or hidden: its size and scale
    /// are read from them.
    pub fn on_event(&mut self, window: &Window, event: &WindowEvent) -> bool {
        match event {
            WindowEvent::Resized(size) => self.window.0 = [size.width, size.height],
            WindowEvent::ScaleFactorChanged { scale_factor, .. } => self.window.1 = *scale_factor,
            _ => {}
        }
        if !self.lab.visible() {
            return false;
        }
        self.state.on_window_event(window, event).consumed
    }

    /// Runs the panel for this frame, applying its edits to `world`, and
    /// keeps its triangles for [`Overlay::paint_gl`] or
    /// [`Overlay::paint_wgpu`]. Hidden, it does nothing at all. Shown, it
    /// runs egui only when something may have changed the panel (see the
    /// module's doc); otherwise the last run's triangles stand, as eframe
    /// does not run an application that has nothing new to show.
    pub fn run(&mut self, window: &Window, world: &mut World, frame_ms: f32) {
        self.lab.record_frame(frame_ms);
        let comparing = self.lab.compare().heat().is_some();
        self.shown = self.lab.visible() || comparing;
        if !self.shown {
            self.heat = None;
            return;
        }
        let now = std::time::Instant::now();
        let input = self.state.egui_input();
        let quiet = input.events.is_empty()
            && input.hovered_files.is_empty()
            && input.dropped_files.is_empty();
        let idle = quiet
            && !self.rerun.get()
            && self.window == self.laid_out
            && self.due.is_none_or(|t| now < t)
            && !self.lab.stale(world);
        if idle {
            return;
        }
        let input = self.state.take_egui_input(window);
        let size = window.inner_size();
        self.laid_out = ([size.width, size.height], window.scale_factor());
        self.window = self.laid_out;
        // The heat map, uploaded when a new one was made.
        let compare = self.lab.compare();
        match compare.heat() {
            Some(h)
                if self
                    .heat
                    .as_ref()
                    .is_none_or(|(made, _)| *made != compare.made()) =>
            {
                let image = egui::ColorImage::from_rgba_unmultiplied(
                    [h.image.width() as usize, h.image.height() as usize],
                    h.image.as_raw(),
                );
                let options = egui::TextureOptions::NEAREST;
                match &mut self.heat {
                    Some((made, texture)) => {
                        texture.set(image, options);
                        *made = compare.made();
                    }
                    None => {
                        let texture = self.ctx.load_texture("farol heat map", image, options);
                        self.heat = Some((compare.made(), texture));
                    }
                }
            }
            Some(_) => {}
            None => self.heat = None,
        }
        let lab = &mut self.lab;
        let heat = self.heat.as_ref().map(|(_, t)| t.id());
        let output = self.ctx.run_ui(input, |ui| {
            // Under the panel, the whole window: the frame's place.
            if let Some(id) = heat {
                let uv = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
                ui.ctx().layer_painter(egui::LayerId::background()).image(
                    id,
                    ui.ctx().content_rect(),
                    uv,
                    egui::Color32::WHITE,
                );
            }
            lab.ui(ui, world);
        });
        self.egui_runs += 1;
        self.rerun.set(false);
        self.due = output
            .viewport_output
            .get(&egui::ViewportId::ROOT)
            .and_then(|v| now.checked_add(v.repaint_delay));
        self.state
            .handle_platform_output(window, output.platform_output);
        self.pixels_per_point = output.pixels_per_point;
        self.textures.append(output.textures_delta);
        self.primitives = self.ctx.tessellate(output.shapes, self.pixels_per_point);
    }

    /// Whether a frame of `size` pixels paints the panel; a size the last
    /// run did not lay out for has egui run on the next one.
    fn paints(&self, size: [u32; 2]) -> bool {
        if size != self.laid_out.0 {
            self.rerun.set(true);
        }
        self.shown && size[0] > 0 && size[1] > 0
    }

    /// Paints the panel into the bound (window) framebuffer of `size`
    /// pixels.
    #[cfg(feature = "gl")]
    pub fn paint_gl(&mut self, size: [u32; 2]) {
        if !self.paints(size) {
            return;
        }
        #[allow(irrefutable_let_patterns)] // GL alone: the only painter
        let Painter::Gl(painter) = &mut self.painter else {
            return;
        };
        let ppp = self.pixels_per_point;
        painter.paint_and_update_textures(size, ppp, &self.primitives, &mut self.textures);
    }

    /// Paints the panel over `view`, `size` pixels, and submits its
    /// commands.
    #[cfg(feature = "wgpu")]
    pub fn paint_wgpu(&mut self, gpu: &farol_wgpu::Gpu, view: &wgpu::TextureView, size: [u32; 2]) {
        if !self.paints(size) {
            return;
        }
        #[allow(irrefutable_let_patterns)] // wgpu alone: the only painter
        let Painter::Wgpu(renderer) = &mut self.painter else {
            return;
        };
        for (id, deltas) in &self.textures.set {
            for delta in deltas {
                renderer.update_texture(&gpu.device, &gpu.queue, *id, delta);
            }
        }
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: size,
            pixels_per_point: self.pixels_per_point,
        };
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("farol lab panel"),
            });
        let callbacks = renderer.update_buffers(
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
            .submit(callbacks.into_iter().chain([encoder.finish()]));
        for id in &self.textures.free {
            renderer.free_texture(id);
        }
        self.textures.clear();
    }
}

impl Drop for Overlay {
    fn drop(&mut self) {
        #[cfg(feature = "gl")]
        #[allow(irrefutable_let_patterns)] // GL alone: the only painter
        if let Painter::Gl(p) = &mut self.painter {
            p.destroy();
        }
    }
}
