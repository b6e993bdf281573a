//! The lab's panel in farol's windows: egui, fed by winit's events through
//! `egui-winit`, painted over the frame by `egui_glow` (GL) or `egui-wgpu`.
//!
//! On GL the panel paints through a second function table on the window's
//! own context: `egui_glow` 0.37 is built on glow 0.17 and farol on glow
//! 0.18, and the two tables load the same functions from the same display.
//! farol's renderer forgets what it had bound at the start of every frame,
//! so the state egui leaves behind is set again before farol draws.
//!
//! The panel's image is kept in a texture of the window's size while egui
//! draws the same shapes: a frame whose panel did not change paints that
//! texture, one quad, instead of the panel's thousands of small blended
//! triangles (on llvmpipe and lavapipe the triangles cost 2–12 ms a frame
//! at 800 × 600; BENCHMARKS.md). Drawn again: a changed shape (an edit, the
//! pointer over a widget, the frame-time plot every
//! [`crate::PLOT_REFRESH_MS`]), a new glyph, a new window size.

use farol_core::World;
#[cfg(feature = "wgpu")]
use farol_wgpu::wgpu;
use winit::event::WindowEvent;
use winit::window::Window;

/// What paints egui's triangles, and the texture that keeps the panel's
/// image (`None` until the first paint, or after a resize).
enum Painter {
    #[cfg(feature = "gl")]
    Gl(egui_glow::Painter, Option<GlCache>),
    #[cfg(feature = "wgpu")]
    Wgpu(Box<egui_wgpu::Renderer>, Option<WgpuCache>),
}

/// The panel's image on GL: a texture of the window's size (handed to
/// egui, which deletes it, as `id`) and the framebuffer that draws into it.
#[cfg(feature = "gl")]
struct GlCache {
    size: [u32; 2],
    framebuffer: glow017::Framebuffer,
    id: egui::TextureId,
}

/// The panel's image on wgpu: a texture of the window's size and format,
/// known to egui as `id`.
#[cfg(feature = "wgpu")]
struct WgpuCache {
    size: [u32; 2],
    format: wgpu::TextureFormat,
    view: wgpu::TextureView,
    /// Copies the image over the frame, blended as egui blends (its
    /// premultiplied alpha): one `textureLoad` a pixel, no filtering and
    /// none of egui-wgpu's per-pixel branches, which llvmpipe runs on every
    /// pixel.
    pipeline: wgpu::RenderPipeline,
    group: wgpu::BindGroup,
}

/// The composite's shader: a triangle over the whole target (the scissor
/// keeps it to the panel's bounds), each pixel the image's.
#[cfg(feature = "wgpu")]
const COMPOSITE_WGSL: &str = "
@group(0) @binding(0) var image: texture_2d<f32>;

@vertex
fn vs(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let p = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4<f32>(p * 2.0 - 1.0, 0.0, 1.0);
}

@fragment
fn fs(@builtin(position) at: vec4<f32>) -> @location(0) vec4<f32> {
    return textureLoad(image, vec2<i32>(at.xy), 0);
}
";

/// The pixels the panel's triangles may touch (`x, y, width, height`, top
/// row 0): the union of their meshes' bounds, each within its clip
/// rectangle, within `size`.
fn bounds(
    primitives: &[egui::ClippedPrimitive],
    size: [u32; 2],
    pixels_per_point: f32,
) -> [u32; 4] {
    let all = primitives
        .iter()
        .filter_map(|p| match &p.primitive {
            egui::epaint::Primitive::Mesh(m) if !m.indices.is_empty() => {
                Some(m.calc_bounds().intersect(p.clip_rect))
            }
            egui::epaint::Primitive::Mesh(_) => None,
            egui::epaint::Primitive::Callback(c) => Some(c.rect.intersect(p.clip_rect)),
        })
        .filter(|r| r.is_positive())
        .fold(egui::Rect::NOTHING, |r, b| r.union(b));
    if !all.is_positive() {
        return [0; 4];
    }
    let px = |v: f32, max: u32| (v * pixels_per_point).clamp(0.0, max as f32);
    let (x0, y0) = (
        px(all.min.x, size[0]).floor(),
        px(all.min.y, size[1]).floor(),
    );
    let (x1, y1) = (px(all.max.x, size[0]).ceil(), px(all.max.y, size[1]).ceil());
    [x0 as u32, y0 as u32, (x1 - x0) as u32, (y1 - y0) as u32]
}

/// A rectangle of pixels, `x, y, width, height` (top row 0).
type PixelRect = [u32; 4];

/// `bounds` cut into `opaque` (within it: the panel's inside, which the
/// image covers with opaque pixels, so it is copied) and up to four strips
/// around it (blended); an empty `opaque` leaves `bounds` one strip.
fn split(bounds: PixelRect, opaque: PixelRect) -> (PixelRect, Vec<PixelRect>) {
    let [bx, by, bw, bh] = bounds;
    let (bx1, by1) = (bx + bw, by + bh);
    let [ox, oy, ow, oh] = opaque;
    let (x0, y0) = (ox.clamp(bx, bx1), oy.clamp(by, by1));
    let (x1, y1) = ((ox + ow).clamp(x0, bx1), (oy + oh).clamp(y0, by1));
    if x1 == x0 || y1 == y0 {
        return ([0; 4], vec![bounds]);
    }
    let strips = [
        [bx, by, bw, y0 - by],
        [bx, y1, bw, by1 - y1],
        [bx, y0, x0 - bx, y1 - y0],
        [x1, y0, bx1 - x1, y1 - y0],
    ];
    let strips = strips
        .into_iter()
        .filter(|r| r[2] > 0 && r[3] > 0)
        .collect();
    ([x0, y0, x1 - x0, y1 - y0], strips)
}

/// The panel's inside in pixels, where its image is opaque: the panel's
/// rectangle `rect` (points) less a pixel of its anti-aliased edges, when
/// egui fills panels with an opaque colour; empty otherwise.
fn opaque_inside(rect: Option<egui::Rect>, fill_opaque: bool, pixels_per_point: f32) -> PixelRect {
    let Some(r) = rect.filter(|_| fill_opaque) else {
        return [0; 4];
    };
    let x0 = (r.min.x * pixels_per_point).max(0.0).ceil() + 1.0;
    let y0 = (r.min.y * pixels_per_point).max(0.0).ceil() + 1.0;
    let x1 = (r.max.x * pixels_per_point).floor() - 1.0;
    let y1 = (r.max.y * pixels_per_point).floor() - 1.0;
    if x1 <= x0 || y1 <= y0 {
        return [0; 4];
    }
    [x0 as u32, y0 as u32, (x1 - x0) as u32, (y1 - y0) as u32]
}

/// What the image of `primitives` in a `size` window covers: the panel's
/// opaque inside (`panel`: its rectangle and whether egui fills it
/// opaque), copied, and the strips around it, blended ([`split`]).
fn cover(
    primitives: &[egui::ClippedPrimitive],
    panel: (Option<egui::Rect>, bool),
    size: [u32; 2],
    pixels_per_point: f32,
) -> (PixelRect, Vec<PixelRect>) {
    let inside = opaque_inside(panel.0, panel.1, pixels_per_point);
    split(bounds(primitives, size, pixels_per_point), inside)
}

/// The quads that paint the cached image `id` over `rects` (pixels) of a
/// `size` window, texel for pixel.
#[cfg(feature = "gl")]
fn quads(
    id: egui::TextureId,
    rects: &[PixelRect],
    size: [u32; 2],
    pixels_per_point: f32,
) -> Vec<egui::ClippedPrimitive> {
    rects
        .iter()
        .map(|r| {
            let [x, y, w, h] = r.map(|v| v as f32);
            let uv = egui::Rect::from_min_max(
                egui::pos2(x / size[0] as f32, y / size[1] as f32),
                egui::pos2((x + w) / size[0] as f32, (y + h) / size[1] as f32),
            );
            let points =
                egui::Rect::from_min_size(egui::pos2(x, y), egui::vec2(w, h)) / pixels_per_point;
            let mut mesh = egui::Mesh::with_texture(id);
            mesh.add_rect_with_uv(points, uv, egui::Color32::WHITE);
            egui::ClippedPrimitive {
                clip_rect: points,
                primitive: egui::epaint::Primitive::Mesh(mesh),
            }
        })
        .collect()
}

/// The panel of one window: the lab, egui's context and input state, the
/// painter, and the last run's output waiting to be painted.
pub struct Overlay {
    /// The panel's state and edits.
    pub lab: crate::Lab,
    ctx: egui::Context,
    state: egui_winit::State,
    painter: Painter,
    /// The shapes of the last run that showed the panel.
    shapes: Vec<egui::epaint::ClippedShape>,
    /// Their triangles, tessellated when they changed.
    primitives: Vec<egui::ClippedPrimitive>,
    /// Whether the cached image must be drawn again from `primitives`.
    redraw: bool,
    /// How many times it was.
    redraws: u64,
    /// Whether this frame shows the panel (the last run found it visible).
    shown: bool,
    /// Where the panel showed, in points, and whether egui fills it opaque.
    panel: (Option<egui::Rect>, bool),
    /// The pixels of the cached image that are copied (opaque), and the
    /// strips around them that are blended: all the panel may cover.
    opaque: PixelRect,
    strips: Vec<PixelRect>,
    /// The quads that blend the strips on GL.
    #[cfg(feature = "gl")]
    quads: Vec<egui::ClippedPrimitive>,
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
            shapes: Vec::new(),
            primitives: Vec::new(),
            redraw: true,
            redraws: 0,
            shown: false,
            panel: (None, false),
            opaque: [0; 4],
            strips: Vec::new(),
            #[cfg(feature = "gl")]
            quads: Vec::new(),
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
        Ok(Self::with_painter(&ctx.window, Painter::Gl(painter, None)))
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
        Self::with_painter(&surface.window, Painter::Wgpu(Box::new(renderer), None))
    }

    /// How many times the panel's cached image was drawn again from egui's
    /// triangles (the other frames that showed it painted the image).
    pub fn redraws(&self) -> u64 {
        self.redraws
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
    /// [`Overlay::paint_wgpu`]: its triangles only when its shapes changed.
    /// Hidden, it does nothing at all.
    pub fn run(&mut self, window: &Window, world: &mut World, frame_ms: f32) {
        self.lab.record_frame(frame_ms);
        self.shown = self.lab.visible();
        if !self.shown {
            return;
        }
        let input = self.state.take_egui_input(window);
        let lab = &mut self.lab;
        let output = self.ctx.run_ui(input, |ui| {
            lab.ui(ui, world);
        });
        self.state
            .handle_platform_output(window, output.platform_output);
        let ppp = output.pixels_per_point;
        if output.shapes != self.shapes
            || ppp != self.pixels_per_point
            || self.primitives.is_empty()
        {
            self.primitives = self.ctx.tessellate(output.shapes.clone(), ppp);
            self.shapes = output.shapes;
            self.redraw = true;
        }
        self.pixels_per_point = ppp;
        self.panel = (
            self.lab.panel_rect(),
            self.ctx.global_style().visuals.panel_fill.is_opaque(),
        );
        if !output.textures_delta.is_empty() {
            self.redraw = true;
        }
        self.textures.append(output.textures_delta);
    }

    /// Paints the panel into the bound (window) framebuffer of `size`
    /// pixels: its cached image, drawn again first if it changed.
    #[cfg(feature = "gl")]
    pub fn paint_gl(&mut self, size: [u32; 2]) {
        use glow017::HasContext as _;
        #[allow(irrefutable_let_patterns)]
        let Painter::Gl(painter, cache) = &mut self.painter else {
            return;
        };
        if !self.shown || size[0] == 0 || size[1] == 0 {
            return;
        }
        for (id, deltas) in &self.textures.set {
            for delta in deltas {
                painter.set_texture(*id, delta);
            }
        }
        let gl = std::sync::Arc::clone(painter.gl());
        if cache.as_ref().is_some_and(|c| c.size != size)
            && let Some(old) = cache.take()
        {
            // SAFETY: an object of this context, no longer used.
            unsafe { gl.delete_framebuffer(old.framebuffer) };
            // (egui deletes the texture it was given.)
            painter.free_texture(old.id);
        }
        if cache.is_none() {
            // SAFETY: plain object creation on the current context.
            match unsafe { gl_cache(&gl, size) } {
                Ok((texture, framebuffer)) => {
                    let id = painter.register_native_texture(texture);
                    *cache = Some(GlCache {
                        size,
                        framebuffer,
                        id,
                    });
                    self.redraw = true;
                }
                Err(e) => {
                    // No cache: paint the triangles straight, every frame.
                    log::warn!("the lab's panel paints uncached: {e}");
                    painter.paint_primitives(size, self.pixels_per_point, &self.primitives);
                    return self.free_textures_gl();
                }
            }
        }
        let Some(c) = cache.as_ref() else { return };
        let id = c.id;
        if self.redraw {
            // SAFETY: objects of this context; the window's framebuffer is
            // bound again after.
            unsafe {
                let window = gl.get_parameter_framebuffer(glow017::FRAMEBUFFER_BINDING);
                gl.bind_framebuffer(glow017::FRAMEBUFFER, Some(c.framebuffer));
                gl.disable(glow017::SCISSOR_TEST);
                gl.viewport(0, 0, size[0] as i32, size[1] as i32);
                gl.clear_color(0.0, 0.0, 0.0, 0.0);
                gl.color_mask(true, true, true, true);
                gl.clear(glow017::COLOR_BUFFER_BIT);
                painter.paint_primitives(size, self.pixels_per_point, &self.primitives);
                gl.bind_framebuffer(glow017::FRAMEBUFFER, window);
            }
            self.redraw = false;
            self.redraws += 1;
            (self.opaque, self.strips) =
                cover(&self.primitives, self.panel, size, self.pixels_per_point);
            self.quads = quads(id, &self.strips, size, self.pixels_per_point);
        }
        let [x, y, w, h] = self.opaque.map(|v| v as i32);
        if w > 0 && h > 0 {
            // The inside, copied (GL counts rows from the bottom).
            let bottom = size[1] as i32 - y - h;
            // SAFETY: objects of this context; the window's framebuffer is
            // bound again after.
            unsafe {
                let window = gl.get_parameter_framebuffer(glow017::FRAMEBUFFER_BINDING);
                gl.disable(glow017::SCISSOR_TEST);
                gl.bind_framebuffer(glow017::READ_FRAMEBUFFER, Some(c.framebuffer));
                gl.bind_framebuffer(glow017::DRAW_FRAMEBUFFER, window);
                gl.blit_framebuffer(
                    x,
                    bottom,
                    x + w,
                    bottom + h,
                    x,
                    bottom,
                    x + w,
                    bottom + h,
                    glow017::COLOR_BUFFER_BIT,
                    glow017::NEAREST,
                );
                gl.bind_framebuffer(glow017::FRAMEBUFFER, window);
            }
        }
        if !self.quads.is_empty() {
            painter.paint_primitives(size, self.pixels_per_point, &self.quads);
        }
        self.free_textures_gl();
    }

    /// Frees the textures egui let go of, and forgets the applied changes.
    #[cfg(feature = "gl")]
    fn free_textures_gl(&mut self) {
        #[allow(irrefutable_let_patterns)]
        if let Painter::Gl(painter, _) = &mut self.painter {
            for id in &self.textures.free {
                painter.free_texture(*id);
            }
        }
        self.textures.clear();
    }

    /// Paints the panel over `view`, `size` pixels, submitting its commands:
    /// its cached image, drawn again first if it changed.
    #[cfg(feature = "wgpu")]
    pub fn paint_wgpu(&mut self, gpu: &farol_wgpu::Gpu, view: &wgpu::TextureView, size: [u32; 2]) {
        #[allow(irrefutable_let_patterns)]
        let Painter::Wgpu(renderer, cache) = &mut self.painter else {
            return;
        };
        if !self.shown || size[0] == 0 || size[1] == 0 {
            return;
        }
        for (id, deltas) in &self.textures.set {
            for delta in deltas {
                renderer.update_texture(&gpu.device, &gpu.queue, *id, delta);
            }
        }
        let format = view.texture().format();
        if cache
            .as_ref()
            .is_none_or(|c| c.size != size || c.format != format)
        {
            let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("farol lab panel image"),
                size: wgpu::Extent3d {
                    width: size[0],
                    height: size[1],
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::TEXTURE_BINDING
                    | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            });
            let view = texture.create_view(&Default::default());
            let (pipeline, group) = composite(gpu, format, &view);
            *cache = Some(WgpuCache {
                size,
                format,
                view,
                pipeline,
                group,
            });
            self.redraw = true;
        }
        let Some(c) = cache.as_ref() else { return };
        if self.redraw {
            let screen = egui_wgpu::ScreenDescriptor {
                size_in_pixels: size,
                pixels_per_point: self.pixels_per_point,
            };
            wgpu_pass(renderer, gpu, &c.view, &screen, &self.primitives);
            self.redraw = false;
            self.redraws += 1;
            (self.opaque, self.strips) =
                cover(&self.primitives, self.panel, size, self.pixels_per_point);
        }
        let target = view.texture();
        let copies = target.usage().contains(wgpu::TextureUsages::COPY_DST);
        let [x, y, w, h] = self.opaque;
        let inside = (w > 0 && h > 0).then_some(self.opaque);
        if inside.is_some() || !self.strips.is_empty() {
            let mut encoder = gpu
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("farol lab panel image"),
                });
            {
                let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("farol lab panel image"),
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
                pass.set_pipeline(&c.pipeline);
                pass.set_bind_group(0, &c.group, &[]);
                // The strips blended; the inside too where it cannot be copied.
                let drawn = inside.filter(|_| !copies);
                for &[x, y, w, h] in self.strips.iter().chain(drawn.iter()) {
                    pass.set_scissor_rect(x, y, w, h);
                    pass.draw(0..3, 0..1);
                }
            }
            if copies && inside.is_some() {
                // The inside, opaque: copied.
                encoder.copy_texture_to_texture(
                    wgpu::TexelCopyTextureInfo {
                        texture: c.view.texture(),
                        mip_level: 0,
                        origin: wgpu::Origin3d { x, y, z: 0 },
                        aspect: wgpu::TextureAspect::All,
                    },
                    wgpu::TexelCopyTextureInfo {
                        texture: target,
                        mip_level: 0,
                        origin: wgpu::Origin3d { x, y, z: 0 },
                        aspect: wgpu::TextureAspect::All,
                    },
                    wgpu::Extent3d {
                        width: w,
                        height: h,
                        depth_or_array_layers: 1,
                    },
                );
            }
            gpu.queue.submit(std::iter::once(encoder.finish()));
        }
        for id in &self.textures.free {
            renderer.free_texture(id);
        }
        self.textures.clear();
    }
}

/// One pass of egui's triangles into `view`, cleared to transparent
/// first, submitted.
#[cfg(feature = "wgpu")]
fn wgpu_pass(
    renderer: &mut egui_wgpu::Renderer,
    gpu: &farol_wgpu::Gpu,
    view: &wgpu::TextureView,
    screen: &egui_wgpu::ScreenDescriptor,
    primitives: &[egui::ClippedPrimitive],
) {
    let mut encoder = gpu
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("farol lab panel"),
        });
    let extra = renderer.update_buffers(&gpu.device, &gpu.queue, &mut encoder, primitives, screen);
    {
        let pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("farol lab panel"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        renderer.render(&mut pass.forget_lifetime(), primitives, screen);
    }
    gpu.queue
        .submit(extra.into_iter().chain(std::iter::once(encoder.finish())));
}

/// The composite's pipeline into `format` and its binding of `image`.
#[cfg(feature = "wgpu")]
fn composite(
    gpu: &farol_wgpu::Gpu,
    format: wgpu::TextureFormat,
    image: &wgpu::TextureView,
) -> (wgpu::RenderPipeline, wgpu::BindGroup) {
    let d = &gpu.device;
    let module = d.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("farol lab panel image"),
        source: wgpu::ShaderSource::Wgsl(COMPOSITE_WGSL.into()),
    });
    let layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("farol lab panel image"),
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: false },
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            },
            count: None,
        }],
    });
    let group = d.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("farol lab panel image"),
        layout: &layout,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: wgpu::BindingResource::TextureView(image),
        }],
    });
    let pipeline_layout = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("farol lab panel image"),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let pipeline = d.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("farol lab panel image"),
        layout: Some(&pipeline_layout),
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fs"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format,
                // egui's own blending: premultiplied colour, and alpha
                // as it composes.
                blend: Some(wgpu::BlendState {
                    color: wgpu::BlendComponent {
                        src_factor: wgpu::BlendFactor::One,
                        dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
                        operation: wgpu::BlendOperation::Add,
                    },
                    alpha: wgpu::BlendComponent {
                        src_factor: wgpu::BlendFactor::OneMinusDstAlpha,
                        dst_factor: wgpu::BlendFactor::One,
                        operation: wgpu::BlendOperation::Add,
                    },
                }),
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: None,
        multisample: wgpu::MultisampleState::default(),
        multiview_mask: None,
        cache: None,
    });
    (pipeline, group)
}

/// A texture of `size` (RGBA8, nearest) and a framebuffer drawing into it.
///
/// # Safety
/// `gl`'s context must be current.
#[cfg(feature = "gl")]
unsafe fn gl_cache(
    gl: &glow017::Context,
    size: [u32; 2],
) -> Result<(glow017::Texture, glow017::Framebuffer), String> {
    use glow017::HasContext as _;
    // SAFETY: the caller made the context current.
    unsafe {
        let texture = gl.create_texture()?;
        gl.bind_texture(glow017::TEXTURE_2D, Some(texture));
        gl.tex_image_2d(
            glow017::TEXTURE_2D,
            0,
            glow017::RGBA8 as i32,
            size[0] as i32,
            size[1] as i32,
            0,
            glow017::RGBA,
            glow017::UNSIGNED_BYTE,
            glow017::PixelUnpackData::Slice(None),
        );
        for (p, v) in [
            (glow017::TEXTURE_MIN_FILTER, glow017::NEAREST),
            (glow017::TEXTURE_MAG_FILTER, glow017::NEAREST),
            (glow017::TEXTURE_WRAP_S, glow017::CLAMP_TO_EDGE),
            (glow017::TEXTURE_WRAP_T, glow017::CLAMP_TO_EDGE),
        ] {
            gl.tex_parameter_i32(glow017::TEXTURE_2D, p, v as i32);
        }
        gl.bind_texture(glow017::TEXTURE_2D, None);
        let window = gl.get_parameter_framebuffer(glow017::FRAMEBUFFER_BINDING);
        let framebuffer = gl.create_framebuffer()?;
        gl.bind_framebuffer(glow017::FRAMEBUFFER, Some(framebuffer));
        gl.framebuffer_texture_2d(
            glow017::FRAMEBUFFER,
            glow017::COLOR_ATTACHMENT0,
            glow017::TEXTURE_2D,
            Some(texture),
            0,
        );
        let status = gl.check_framebuffer_status(glow017::FRAMEBUFFER);
        gl.bind_framebuffer(glow017::FRAMEBUFFER, window);
        if status != glow017::FRAMEBUFFER_COMPLETE {
            gl.delete_framebuffer(framebuffer);
            gl.delete_texture(texture);
            return Err(format!(
                "its {}×{} framebuffer is incomplete (0x{status:x})",
                size[0], size[1]
            ));
        }
        Ok((texture, framebuffer))
    }
}

impl Drop for Overlay {
    fn drop(&mut self) {
        // Texture changes a frame never painted (a 0 × 0 window) die with it.
        self.textures.clear();
        #[cfg(feature = "gl")]
        #[allow(irrefutable_let_patterns)] // GL alone: the only painter
        if let Painter::Gl(p, cache) = &mut self.painter {
            use glow017::HasContext as _;
            if let Some(c) = cache.take() {
                // SAFETY: an object of the painter's context, used no more
                // (its texture is egui's, deleted by `destroy`).
                unsafe { p.gl().delete_framebuffer(c.framebuffer) };
            }
            p.destroy();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_panels_inside_is_copied_and_the_strips_around_it_blended() {
        // The panel's 300 × 600 at the left, its edge's pixels blended.
        let inside = opaque_inside(
            Some(egui::Rect::from_min_max(
                egui::pos2(0.0, 0.0),
                egui::pos2(300.0, 600.0),
            )),
            true,
            1.0,
        );
        assert_eq!(inside, [1, 1, 298, 598]);
        let (copied, strips) = split([0, 0, 301, 600], inside);
        assert_eq!(copied, inside);
        let area = |r: &PixelRect| u64::from(r[2]) * u64::from(r[3]);
        // Every pixel of the bounds once: copied or in one strip.
        assert_eq!(
            area(&copied) + strips.iter().map(area).sum::<u64>(),
            301 * 600
        );
        for s in &strips {
            let apart = s[0] + s[2] <= copied[0]
                || copied[0] + copied[2] <= s[0]
                || s[1] + s[3] <= copied[1]
                || copied[1] + copied[3] <= s[1];
            assert!(apart, "strip {s:?} overlaps the copied {copied:?}");
        }
    }

    #[test]
    fn a_see_through_panel_is_all_blended() {
        let rect = Some(egui::Rect::from_min_max(
            egui::pos2(0.0, 0.0),
            egui::pos2(300.0, 600.0),
        ));
        assert_eq!(opaque_inside(rect, false, 1.0), [0; 4]);
        assert_eq!(opaque_inside(None, true, 1.0), [0; 4]);
        let (copied, strips) = split([0, 0, 300, 600], [0; 4]);
        assert_eq!((copied, strips), ([0; 4], vec![[0, 0, 300, 600]]));
    }

    #[test]
    fn the_bounds_are_the_meshes_within_their_clips_not_the_clips() {
        let mut mesh = egui::Mesh::default();
        mesh.add_colored_rect(
            egui::Rect::from_min_max(egui::pos2(10.0, 20.0), egui::pos2(110.0, 70.0)),
            egui::Color32::WHITE,
        );
        let whole_screen = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(800.0, 600.0));
        let primitives = [egui::ClippedPrimitive {
            clip_rect: whole_screen,
            primitive: egui::epaint::Primitive::Mesh(mesh),
        }];
        assert_eq!(bounds(&primitives, [800, 600], 1.0), [10, 20, 100, 50]);
        // At 2 pixels a point, clamped to the window.
        assert_eq!(bounds(&primitives, [150, 100], 2.0), [20, 40, 130, 60]);
        assert_eq!(bounds(&[], [800, 600], 1.0), [0; 4]);
    }
}
