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
//! draws the same shapes: a frame whose panel did not change composites
//! that texture (a few quads, with the lab's own programs) instead of the
//! panel's thousands of small blended triangles (on llvmpipe and lavapipe
//! the triangles cost 2–12 ms a frame at 800 × 600; BENCHMARKS.md). Drawn
//! again: a changed shape (an edit, the pointer over a widget, the
//! frame-time plot every [`crate::PLOT_REFRESH_MS`]), a new glyph, a new
//! window size. Only the pixels of the shapes that changed are drawn again
//! (their rectangle is cleared, and the shapes that touch it are
//! tessellated and drawn within it), so a number that changes every frame
//! costs its own few hundred pixels, not the panel's. The composite copies
//! the panel's inside (on GL from a side buffer of the window's own
//! format, one blit that llvmpipe does as a `memcpy`; on wgpu's Vulkan
//! with one texture copy; on wgpu's GL as quads, its plain background
//! filled with one colour: `tiles`) and blends the strips around it: none
//! for the lab's panel, whose background is a frame on whole pixels
//! holding all it paints (`exact_background`).
//!
//! egui itself runs only on a frame that may change the panel: an input
//! event, an animation egui asked for, a [`crate::Lab::stale`] panel (a
//! value it shows changed), a new window size or scale. A still panel's
//! frame costs the view's read and the composite.

use farol_core::World;
#[cfg(feature = "gl")]
use farol_gl::Buffer;
#[cfg(feature = "wgpu")]
use farol_wgpu::wgpu;
use winit::event::WindowEvent;
use winit::window::Window;

/// What paints egui's triangles, and the texture that keeps the panel's
/// image (`None` until the first paint, or after a resize).
enum Painter {
    #[cfg(feature = "gl")]
    Gl(
        egui_glow::Painter,
        Option<GlCache>,
        Option<farol_gl::SideBuffers>,
    ),
    #[cfg(feature = "wgpu")]
    Wgpu(Box<egui_wgpu::Renderer>, Option<WgpuCache>),
}

/// The panel's image on GL: a texture of the window's size, the
/// framebuffer that draws into it, and the composite's programs (as
/// [`COMPOSITE_WGSL`]: one `texelFetch` a pixel where the image is copied,
/// one a quad where it is filled) with the quads' vertex array and buffer;
/// and where the window has one, its inside again in a side buffer of the
/// window's own format ([`farol_gl::SideBuffer`]), which one blit copies
/// into the window (on llvmpipe a `memcpy`, where the quads are drawn).
#[cfg(feature = "gl")]
struct GlCache {
    size: [u32; 2],
    side: Option<farol_gl::SideBuffer>,
    texture: glow017::Texture,
    framebuffer: glow017::Framebuffer,
    copy: glow017::Program,
    fill: glow017::Program,
    vertices: glow017::VertexArray,
    quads: glow017::Buffer,
}

#[cfg(feature = "gl")]
impl GlCache {
    /// Deletes its objects.
    ///
    /// # Safety
    /// `gl`'s context, whose objects they are, must be current.
    unsafe fn delete(self, gl: &glow017::Context) {
        use glow017::HasContext as _;
        // SAFETY: the caller made the objects' context current.
        unsafe {
            gl.delete_framebuffer(self.framebuffer);
            gl.delete_texture(self.texture);
            gl.delete_program(self.copy);
            gl.delete_program(self.fill);
            gl.delete_vertex_array(self.vertices);
            gl.delete_buffer(self.quads);
        }
    }
}

/// The composite's GLSL, as [`COMPOSITE_WGSL`]: the quads' vertex shader
/// and the copy's fragment shader (each pixel the image's texel, GL's rows
/// being the image's); the fill's vertex and fragment shaders (each quad
/// the colour of the texel its corners name, their coordinates counting
/// rows from the top).
#[cfg(feature = "gl")]
const COMPOSITE_GLSL: [[&str; 2]; 2] = [
    [
        "#version 330 core
layout(location = 0) in vec2 at;
void main() {
    gl_Position = vec4(at, 0.0, 1.0);
}
",
        "#version 330 core
uniform sampler2D image;
out vec4 color;
void main() {
    color = texelFetch(image, ivec2(gl_FragCoord.xy), 0);
}
",
    ],
    [
        "#version 330 core
layout(location = 0) in vec2 at;
layout(location = 1) in vec2 uv;
uniform sampler2D image;
flat out vec4 fill;
void main() {
    ivec2 size = textureSize(image, 0);
    ivec2 t = ivec2(uv * vec2(size));
    fill = texelFetch(image, ivec2(t.x, size.y - 1 - t.y), 0);
    gl_Position = vec4(at, 0.0, 1.0);
}
",
        "#version 330 core
flat in vec4 fill;
out vec4 color;
void main() {
    color = fill;
}
",
    ],
];

/// The panel's image on wgpu: a texture of the window's size and format,
/// its view, and the composite's pipelines, binding and quads.
#[cfg(feature = "wgpu")]
struct WgpuCache {
    size: [u32; 2],
    format: wgpu::TextureFormat,
    view: wgpu::TextureView,
    /// The composite ([`COMPOSITE_WGSL`]): copies the image's opaque
    /// inside over the frame (or fills its plain background), and blends
    /// its strips as egui blends (its premultiplied alpha): one texel a
    /// pixel, no filtering and none of egui-wgpu's per-pixel branches,
    /// which llvmpipe runs on every pixel.
    copy: wgpu::RenderPipeline,
    fill: wgpu::RenderPipeline,
    over: wgpu::RenderPipeline,
    /// Clears the scissored pixels of the image to transparent (a redraw
    /// in part: a render pass clears only all of its target).
    clear: wgpu::RenderPipeline,
    group: wgpu::BindGroup,
    /// The quads' corners ([`corners`]), written when the image is drawn
    /// again.
    quads: wgpu::Buffer,
    /// On wgpu's GL backend, what copies the inside with one blit
    /// ([`farol_wgpu::GlBlit`]: Mesa's copy path, where the quads are
    /// rasterized), into the surface too, which wgpu cannot copy into.
    blit: Option<farol_wgpu::GlBlit>,
}

/// The composite's shader: the image's rectangles drawn as quads, each
/// pixel the image's texel at its centre (`vs`, `fs`), or each quad the
/// colour of the one texel its corners name (`fill_vs`, `fill_fs`: the
/// panel's plain background, [`tiles`]); and a triangle over the whole
/// target, the scissor keeping it to a rectangle, that clears it to
/// transparent (`cover`, `clear`).
#[cfg(feature = "wgpu")]
const COMPOSITE_WGSL: &str = "
@group(0) @binding(0) var image: texture_2d<f32>;
@group(0) @binding(1) var texel: sampler;

struct Corner {
    @builtin(position) at: vec4<f32>,
    @location(0) uv: vec2<f32>,
}

@vertex
fn vs(@location(0) at: vec2<f32>, @location(1) uv: vec2<f32>) -> Corner {
    return Corner(vec4<f32>(at, 0.0, 1.0), uv);
}

@fragment
fn fs(c: Corner) -> @location(0) vec4<f32> {
    return textureSample(image, texel, c.uv);
}

struct Filled {
    @builtin(position) at: vec4<f32>,
    @location(0) @interpolate(flat) color: vec4<f32>,
}

@vertex
fn fill_vs(@location(0) at: vec2<f32>, @location(1) uv: vec2<f32>) -> Filled {
    let t = vec2<i32>(uv * vec2<f32>(textureDimensions(image)));
    return Filled(vec4<f32>(at, 0.0, 1.0), textureLoad(image, t, 0));
}

@fragment
fn fill_fs(f: Filled) -> @location(0) vec4<f32> {
    return f.color;
}

@vertex
fn cover(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let p = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4<f32>(p * 2.0 - 1.0, 0.0, 1.0);
}

@fragment
fn clear() -> @location(0) vec4<f32> {
    return vec4<f32>(0.0);
}
";

/// The corners that draw `rects` of a `size` image over the same pixels of
/// the target: clip-space position and texture coordinate (top row 0), two
/// triangles a rectangle; or, `texel` given, every corner's texture
/// coordinate that texel's centre (a quad filled with its colour).
#[cfg(any(feature = "gl", feature = "wgpu"))]
fn corners(rects: &[PixelRect], size: [u32; 2], texel: Option<[u32; 2]>) -> Vec<[f32; 4]> {
    let (w, h) = (size[0] as f32, size[1] as f32);
    rects
        .iter()
        .flat_map(|r| {
            let [x0, y0] = [r[0] as f32, r[1] as f32];
            let [x1, y1] = [x0 + r[2] as f32, y0 + r[3] as f32];
            let at = |x: f32, y: f32| {
                let [u, v] = match texel {
                    Some([tx, ty]) => [(tx as f32 + 0.5) / w, (ty as f32 + 0.5) / h],
                    None => [x / w, y / h],
                };
                [2.0 * x / w - 1.0, 1.0 - 2.0 * y / h, u, v]
            };
            [
                at(x0, y0),
                at(x0, y1),
                at(x1, y1),
                at(x0, y0),
                at(x1, y1),
                at(x1, y0),
            ]
        })
        .collect()
}

/// The side of the tiles the panel's inside is cut into ([`tiles`]).
const TILE: u32 = 16;

/// The panel's inside cut into tiles of [`TILE`] pixels: those that a
/// shape in `content` touches, copied from the image, and the others, the
/// panel's plain background, filled with its colour (one texel read a
/// quad instead of one a pixel; on the lab's panel about half its tiles).
/// Runs of tiles of one kind are merged along rows, and rows of the same
/// runs down the inside. Returns `(copied, filled)`.
fn tiles(inside: PixelRect, content: &[PixelRect]) -> (Vec<PixelRect>, Vec<PixelRect>) {
    let [x0, y0, w, h] = inside;
    if w == 0 || h == 0 {
        return (Vec::new(), Vec::new());
    }
    let (cols, rows) = (w.div_ceil(TILE), h.div_ceil(TILE));
    let mut touched = vec![false; (cols * rows) as usize];
    for r in content {
        let (rx0, ry0) = (r[0].max(x0), r[1].max(y0));
        let (rx1, ry1) = ((r[0] + r[2]).min(x0 + w), (r[1] + r[3]).min(y0 + h));
        if rx1 <= rx0 || ry1 <= ry0 {
            continue;
        }
        for row in (ry0 - y0) / TILE..=(ry1 - 1 - y0) / TILE {
            for col in (rx0 - x0) / TILE..=(rx1 - 1 - x0) / TILE {
                touched[(row * cols + col) as usize] = true;
            }
        }
    }
    let (mut copied, mut filled): (Vec<PixelRect>, Vec<PixelRect>) = (Vec::new(), Vec::new());
    for row in 0..rows {
        let (y, th) = (y0 + row * TILE, TILE.min(h - row * TILE));
        let mut col = 0;
        while col < cols {
            let kind = touched[(row * cols + col) as usize];
            let start = col;
            while col < cols && touched[(row * cols + col) as usize] == kind {
                col += 1;
            }
            let x = x0 + start * TILE;
            let run = [x, y, (x0 + col * TILE).min(x0 + w) - x, th];
            let list = if kind { &mut copied } else { &mut filled };
            // The same run in the row above: one taller rectangle.
            match list
                .iter_mut()
                .find(|r| r[0] == run[0] && r[2] == run[2] && r[1] + r[3] == y)
            {
                Some(above) => above[3] += th,
                None => list.push(run),
            }
        }
    }
    (copied, filled)
}

/// The pixels of the shapes that paint over the panel's background in
/// `shapes` (a `size` window): `None` when no shape is that background (a
/// rectangle of `fill`, unstroked, holding `inside`), and then all of the
/// inside is copied.
fn background(
    shapes: &[egui::epaint::ClippedShape],
    fill: egui::Color32,
    inside: PixelRect,
    size: [u32; 2],
    pixels_per_point: f32,
) -> Option<Vec<PixelRect>> {
    let [x, y, w, h] = inside.map(|v| v as f32 / pixels_per_point);
    let within = egui::Rect::from_min_size(egui::pos2(x, y), egui::vec2(w, h));
    let behind = shapes.iter().position(|s| match &s.shape {
        egui::Shape::Rect(r) => {
            plain(r, fill) && r.rect.contains_rect(within) && s.clip_rect.contains_rect(within)
        }
        _ => false,
    })?;
    // What lies under an opaque background does not show.
    Some(
        shapes[behind + 1..]
            .iter()
            .map(|s| shown_pixels(s, size, pixels_per_point))
            .filter(|r| area(*r) > 0)
            .collect(),
    )
}

/// Whether `r` paints `fill` alone over its rectangle: unstroked, unblurred,
/// unrotated, one colour.
fn plain(r: &egui::epaint::RectShape, fill: egui::Color32) -> bool {
    r.fill == fill
        && r.stroke.is_empty()
        && r.blur_width == 0.0
        && r.angle == 0.0
        && r.brush.is_none()
}

/// The panel's pixels, when its background is exactly where it paints: a
/// rectangle of opaque `fill` (unstroked, square-cornered, on whole
/// pixels at `pixels_per_point`, unclipped), the first of `shapes`, holding
/// the [`shown_pixels`] of all the others. egui feathers its edges by
/// `feathering` pixels (at most one), half in and half out, so every pixel
/// centre within it reads the fill and every centre outside it nothing:
/// the image is opaque there and see-through everywhere else, and the
/// composite copies that rectangle and blends no strips. `None` otherwise.
fn exact_background(
    shapes: &[egui::epaint::ClippedShape],
    fill: egui::Color32,
    feathering: f32,
    size: [u32; 2],
    pixels_per_point: f32,
) -> Option<PixelRect> {
    // (Shapes that paint nothing first: egui's placeholders.)
    let blank = |s: &egui::epaint::ClippedShape| area(shown_pixels(s, size, pixels_per_point)) == 0;
    let (first, rest) = shapes[shapes.iter().take_while(|s| blank(s)).count()..].split_first()?;
    let egui::Shape::Rect(r) = &first.shape else {
        return None;
    };
    let whole = |v: f32| (v * pixels_per_point - (v * pixels_per_point).round()).abs() < 1e-3;
    let exact = feathering <= 1.0
        && fill.is_opaque()
        && plain(r, fill)
        && r.corner_radius == egui::CornerRadius::ZERO
        && first.clip_rect.contains_rect(r.rect)
        && [r.rect.min.x, r.rect.min.y, r.rect.max.x, r.rect.max.y]
            .into_iter()
            .all(whole);
    if !exact {
        return None;
    }
    let inside = pixels(r.rect, 0.0, size, pixels_per_point);
    // (A rectangle that adds nothing to `inside` lies within it.)
    let holds = |p: PixelRect| area(p) == 0 || union(inside, p) == inside;
    rest.iter()
        .all(|s| holds(shown_pixels(s, size, pixels_per_point)))
        .then_some(inside)
}

/// The pixels shape `s` may paint in a `size` window: its visual bounds
/// within its clip rectangle, grown by [`FEATHER_MARGIN`].
fn shown_pixels(
    s: &egui::epaint::ClippedShape,
    size: [u32; 2],
    pixels_per_point: f32,
) -> PixelRect {
    let at = s.shape.visual_bounding_rect().intersect(s.clip_rect);
    pixels(at, FEATHER_MARGIN, size, pixels_per_point)
}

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
    pixels(all, 0.0, size, pixels_per_point)
}

/// The pixels `rect` (points) touches, grown by `margin` pixels each side,
/// within `size`; empty for an empty `rect`.
fn pixels(rect: egui::Rect, margin: f32, size: [u32; 2], pixels_per_point: f32) -> PixelRect {
    if !rect.is_positive() {
        return [0; 4];
    }
    let px = |v: f32, grow: f32, max: u32| (v * pixels_per_point + grow).clamp(0.0, max as f32);
    let (x0, y0) = (
        px(rect.min.x, -margin, size[0]).floor(),
        px(rect.min.y, -margin, size[1]).floor(),
    );
    let (x1, y1) = (
        px(rect.max.x, margin, size[0]).ceil(),
        px(rect.max.y, margin, size[1]).ceil(),
    );
    [x0 as u32, y0 as u32, (x1 - x0) as u32, (y1 - y0) as u32]
}

/// The smallest rectangle holding `a` and `b` (an empty one holds nothing).
fn union(a: PixelRect, b: PixelRect) -> PixelRect {
    let empty = |r: &PixelRect| r[2] == 0 || r[3] == 0;
    if empty(&a) {
        return b;
    }
    if empty(&b) {
        return a;
    }
    let (x0, y0) = (a[0].min(b[0]), a[1].min(b[1]));
    let (x1, y1) = (
        (a[0] + a[2]).max(b[0] + b[2]),
        (a[1] + a[3]).max(b[1] + b[3]),
    );
    [x0, y0, x1 - x0, y1 - y0]
}

/// `r` (top row 0) as GL counts a `size` target's rows, from the bottom.
#[cfg(feature = "gl")]
fn from_bottom(r: PixelRect, size: [u32; 2]) -> [i32; 4] {
    let [x, y, w, h] = r.map(|v| v as i32);
    [x, size[1] as i32 - y - h, w, h]
}

/// The pixels `a` and `b` both hold (an empty rectangle where none).
#[cfg(feature = "gl")]
fn intersection(a: PixelRect, b: PixelRect) -> PixelRect {
    let (x0, y0) = (a[0].max(b[0]), a[1].max(b[1]));
    let (x1, y1) = (
        (a[0] + a[2]).min(b[0] + b[2]),
        (a[1] + a[3]).min(b[1] + b[3]),
    );
    if x1 <= x0 || y1 <= y0 {
        return [0; 4];
    }
    [x0, y0, x1 - x0, y1 - y0]
}

/// [`blit`] with the window's context drawing `draw` and reading `read`
/// as its default framebuffer (`from`: the framebuffer read, `None` the
/// default one), then made current as the window made it, with the
/// framebuffer bound before bound again.
///
/// # Safety
/// The window's context must be current and its window alive.
#[cfg(feature = "gl")]
unsafe fn side_blit(
    gl: &glow017::Context,
    side: &farol_gl::SideBuffer,
    [draw, read]: [Buffer; 2],
    from: Option<glow017::Framebuffer>,
    rect: [i32; 4],
) -> Result<(), farol_gl::GlError> {
    use glow017::HasContext as _;
    // SAFETY: as the caller promised.
    unsafe {
        let bound = gl.get_parameter_framebuffer(glow017::FRAMEBUFFER_BINDING);
        let done = side.bind(draw, read).and_then(|()| {
            blit(gl, from, None, rect);
            side.bind(Buffer::Window, Buffer::Window)
        });
        gl.bind_framebuffer(glow017::FRAMEBUFFER, bound);
        done
    }
}

/// Copies `rect` (GL's rows, from the bottom) of framebuffer `from`'s
/// colour into the same pixels of `to` (`None`: the default framebuffer's
/// read or draw buffer), as they are: no scissor, no sRGB conversion.
///
/// # Safety
/// `gl`'s context must be current and hold both framebuffers.
#[cfg(feature = "gl")]
unsafe fn blit(
    gl: &glow017::Context,
    from: Option<glow017::Framebuffer>,
    to: Option<glow017::Framebuffer>,
    rect: [i32; 4],
) {
    use glow017::HasContext as _;
    let [x, y, w, h] = rect;
    // SAFETY: the caller made the context current.
    unsafe {
        gl.bind_framebuffer(glow017::READ_FRAMEBUFFER, from);
        gl.bind_framebuffer(glow017::DRAW_FRAMEBUFFER, to);
        gl.disable(glow017::SCISSOR_TEST);
        gl.disable(glow017::FRAMEBUFFER_SRGB);
        gl.blit_framebuffer(
            x,
            y,
            x + w,
            y + h,
            x,
            y,
            x + w,
            y + h,
            glow017::COLOR_BUFFER_BIT,
            glow017::NEAREST,
        );
    }
}

/// How many pixels `r` holds.
fn area(r: PixelRect) -> u64 {
    u64::from(r[2]) * u64::from(r[3])
}

/// The pixels around a shape that egui's anti-aliasing may touch beyond
/// its visual bounds (its feathering is one pixel wide, half outside).
const FEATHER_MARGIN: f32 = 2.0;

/// Where `new` paints differently from `old` (the panel's shapes in paint
/// order, one frame apart), within `size`; `None` when they are equal.
/// Lists of one length are compared shape by shape (a number that changed,
/// a scroll bar's fading); otherwise what lies between their common start
/// and common end (a line put in or taken out) is changed. A changed
/// shape's pixels, before and after, are its [`shown_pixels`].
fn damage(
    old: &[egui::epaint::ClippedShape],
    new: &[egui::epaint::ClippedShape],
    size: [u32; 2],
    pixels_per_point: f32,
) -> Option<PixelRect> {
    let at = |s| shown_pixels(s, size, pixels_per_point);
    if old.len() == new.len() {
        let changed = old.iter().zip(new).filter(|(a, b)| a != b);
        return changed.fold(None, |r, (a, b)| {
            Some(union(union(r.unwrap_or([0; 4]), at(a)), at(b)))
        });
    }
    let start = old.iter().zip(new).take_while(|(a, b)| a == b).count();
    let (old, new) = (&old[start..], &new[start..]);
    let end = old
        .iter()
        .rev()
        .zip(new.iter().rev())
        .take_while(|(a, b)| a == b)
        .count();
    let changed = old[..old.len() - end].iter().chain(&new[..new.len() - end]);
    Some(changed.fold([0; 4], |r, s| union(r, at(s))))
}

/// What the panel's cached image needs before it is painted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Redraw {
    /// Nothing: it holds the panel's shapes.
    No,
    /// All of it, from all the shapes' triangles.
    All,
    /// The pixels of this rectangle, from the triangles of the shapes that
    /// touch it.
    Part(PixelRect),
}

impl Redraw {
    /// Both redraws: what one redraw must do when `self` was not painted
    /// before `then` came.
    fn and(self, then: Redraw) -> Redraw {
        match (self, then) {
            (Redraw::No, r) | (r, Redraw::No) => r,
            (Redraw::Part(a), Redraw::Part(b)) => Redraw::Part(union(a, b)),
            _ => Redraw::All,
        }
    }
}

/// A redraw in part over more than one `PART_SHARE`-th of the panel's
/// pixels draws all of it (one clear and all the triangles, none sorted
/// out).
const PART_SHARE: u64 = 3;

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
    /// The triangles the next redraw draws: all the shapes', or those of
    /// the shapes that touch its rectangle, clipped to it.
    primitives: Vec<egui::ClippedPrimitive>,
    /// What the cached image must have drawn again.
    redraw: Redraw,
    /// How many times it was, and the pixels drawn the last time.
    redraws: u64,
    redrawn: PixelRect,
    /// `false`: no cached image, egui's triangles painted over the frame
    /// every frame ([`Overlay::set_cached`]).
    cached: bool,
    /// Whether this frame shows the panel (the last run found it visible).
    shown: bool,
    /// Where the panel showed, in points.
    panel: Option<egui::Rect>,
    /// The pixels the cached image may cover: its triangles' bounds
    /// (grown by each redraw in part).
    bounds: PixelRect,
    /// Of those, the pixels that are copied (opaque), and the strips
    /// around them that are blended.
    opaque: PixelRect,
    strips: Vec<PixelRect>,
    /// The panel's background colour (opaque: its inside is copied or
    /// filled, not blended).
    fill: egui::Color32,
    /// The composite's quads ([`corners`]): the inside's copied tiles,
    /// its filled tiles ([`tiles`]), then the strips; how many corners each
    /// kind has.
    quads: Vec<[f32; 4]>,
    runs: [u32; 3],
    /// The window's size at the last run, in pixels.
    size: [u32; 2],
    textures: egui::TexturesDelta,
    pixels_per_point: f32,
    /// The window's scale factor at the last run.
    scale: f64,
    /// The window's size and scale factor as its events told them (asking
    /// the window is a round trip to the X server, 0.05–0.1 ms here).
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
            redraw: Redraw::All,
            redraws: 0,
            redrawn: [0; 4],
            cached: true,
            shown: false,
            panel: None,
            bounds: [0; 4],
            opaque: [0; 4],
            fill: egui::Color32::TRANSPARENT,
            quads: Vec::new(),
            runs: [0; 3],
            strips: Vec::new(),
            size: [window.inner_size().width, window.inner_size().height],
            textures: egui::TexturesDelta::default(),
            pixels_per_point: window.scale_factor() as f32,
            scale: window.scale_factor(),
            window: (
                [window.inner_size().width, window.inner_size().height],
                window.scale_factor(),
            ),
            due: None,
            rerun: std::cell::Cell::new(false),
            egui_runs: 0,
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
        let sides = ctx
            .side_buffers()
            .map_err(|e| log::info!("the lab's panel composites with quads: {e}"))
            .ok();
        Ok(Self::with_painter(
            &ctx.window,
            Painter::Gl(painter, None, sides),
        ))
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
    /// triangles, all of it or in part (the other frames that showed it
    /// painted the image).
    pub fn redraws(&self) -> u64 {
        self.redraws
    }

    /// The pixels (`x, y, width, height`, top row 0) the last redraw drew
    /// again: a rectangle around the shapes that changed, or all the
    /// panel's.
    pub fn redrawn(&self) -> [u32; 4] {
        self.redrawn
    }

    /// How many rectangles of the panel's inside (runs of 16-pixel tiles)
    /// the composite copies from its image, and how many it fills with the
    /// background's colour (where the whole inside is one copy, on wgpu's
    /// Vulkan and on GL with a side buffer, these are not drawn).
    pub fn tiles(&self) -> [u32; 2] {
        [self.runs[0] / 6, self.runs[1] / 6]
    }

    /// Whether the composite copies the panel's inside with one blit,
    /// where the quads would be rasterized: on GL from a side buffer of
    /// the window's format ([`farol_gl::SideBuffer`]), on wgpu's GL
    /// backend from the panel's image ([`farol_wgpu::GlBlit`]). wgpu's
    /// Vulkan copies it with a copy command, and tells `false`.
    pub fn blits(&self) -> bool {
        match &self.painter {
            #[cfg(feature = "gl")]
            Painter::Gl(_, Some(c), _) => c.side.is_some(),
            #[cfg(feature = "wgpu")]
            Painter::Wgpu(_, Some(c)) => c.blit.is_some(),
            _ => false,
        }
    }

    /// The panel's inside that the composite copies or fills (`x, y,
    /// width, height` in pixels, top row 0), and how many strips around it
    /// it blends: none when the panel's background is exactly where it
    /// paints, as the lab's opaque panel's is.
    pub fn inside(&self) -> ([u32; 4], usize) {
        (self.opaque, self.strips.len())
    }

    /// `false` paints egui's triangles over every frame, as egui's own
    /// painters do, with no cached image (a check of the cache, and a way
    /// round it); `true`, the default, paints the cached image.
    pub fn set_cached(&mut self, cached: bool) {
        if cached != self.cached {
            self.cached = cached;
            self.redraw = Redraw::All;
            self.tessellate();
        }
    }

    /// How many of the runs that showed the panel ran egui; the others
    /// found nothing new (no input, no animation due, the panel not
    /// [`crate::Lab::stale`]) and kept the last run's shapes.
    pub fn egui_runs(&self) -> u64 {
        self.egui_runs
    }

    /// egui's context: its style and fonts, for the panel's looks. The next
    /// run runs egui, and a change shows when it changes the panel's shapes.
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
    /// keeps what it draws for [`Overlay::paint_gl`] or
    /// [`Overlay::paint_wgpu`]: the triangles of what changed, only when
    /// its shapes did. Hidden, it does nothing at all. Shown, it runs
    /// egui only when something may have changed the panel: an input event,
    /// an animation or delay egui asked for, a panel
    /// [`crate::Lab::stale`], the window's size or scale, egui's context
    /// handed out; otherwise the last run's shapes stand (as eframe does
    /// not run an application that has nothing new to show).
    pub fn run(&mut self, window: &Window, world: &mut World, frame_ms: f32) {
        self.lab.record_frame(frame_ms);
        self.shown = self.lab.visible();
        if !self.shown {
            return;
        }
        let now = std::time::Instant::now();
        let input = self.state.egui_input();
        let quiet = input.events.is_empty()
            && input.hovered_files.is_empty()
            && input.dropped_files.is_empty();
        let idle = quiet
            && !self.lab.stale(world)
            && !self.rerun.get()
            && self.cached
            && !self.shapes.is_empty()
            && self.window == (self.size, self.scale)
            && self.due.is_none_or(|t| now < t);
        if idle {
            return;
        }
        let input = self.state.take_egui_input(window);
        let size = [window.inner_size().width, window.inner_size().height];
        self.window = (size, window.scale_factor());
        let lab = &mut self.lab;
        let output = self.ctx.run_ui(input, |ui| {
            lab.ui(ui, world);
        });
        self.egui_runs += 1;
        self.rerun.set(false);
        self.scale = self.window.1;
        self.due = output
            .viewport_output
            .get(&egui::ViewportId::ROOT)
            .and_then(|v| now.checked_add(v.repaint_delay));
        self.state
            .handle_platform_output(window, output.platform_output);
        let ppp = output.pixels_per_point;
        let (panel, fill) = (
            self.lab.panel_rect(),
            self.ctx.global_style().visuals.panel_fill,
        );
        // All of it again: a first run, another scale, size, panel
        // rectangle or background, new glyphs (or a new atlas), no cache to
        // keep.
        let all = self.shapes.is_empty()
            || ppp != self.pixels_per_point
            || size != self.size
            || (panel, fill) != (self.panel, self.fill)
            || !output.textures_delta.is_empty()
            || !self.cached;
        let redraw = if all {
            Redraw::All
        } else {
            match damage(&self.shapes, &output.shapes, size, ppp) {
                // (Shapes that changed where they show nothing.)
                None | Some([_, _, 0, _] | [_, _, _, 0]) => Redraw::No,
                Some(r) if area(r) * PART_SHARE > area(self.bounds) => Redraw::All,
                Some(r) => Redraw::Part(r),
            }
        };
        self.shapes = output.shapes;
        (self.pixels_per_point, self.size) = (ppp, size);
        (self.panel, self.fill) = (panel, fill);
        self.textures.append(output.textures_delta);
        if redraw != Redraw::No {
            self.redraw = self.redraw.and(redraw);
            self.tessellate();
        }
    }

    /// Tessellates the shapes the pending redraw draws.
    fn tessellate(&mut self) {
        let ppp = self.pixels_per_point;
        self.primitives = match self.redraw {
            Redraw::Part(r) => {
                let [x, y, w, h] = r.map(|v| v as f32 / ppp);
                let within = egui::Rect::from_min_size(egui::pos2(x, y), egui::vec2(w, h));
                let touching = self
                    .shapes
                    .iter()
                    .filter_map(|s| {
                        let clip = s.clip_rect.intersect(within);
                        let at = s.shape.visual_bounding_rect().expand(FEATHER_MARGIN / ppp);
                        (clip.is_positive() && at.intersects(clip)).then(|| {
                            let mut s = s.clone();
                            s.clip_rect = clip;
                            s
                        })
                    })
                    .collect();
                self.ctx.tessellate(touching, ppp)
            }
            _ => self.ctx.tessellate(self.shapes.clone(), ppp),
        };
    }

    /// The cached image's redraw done: what it covers, and the counters.
    fn redrawn_now(&mut self, size: [u32; 2]) {
        let drawn = match self.redraw {
            Redraw::Part(r) => r,
            _ => {
                self.bounds = bounds(&self.primitives, size, self.pixels_per_point);
                self.bounds
            }
        };
        self.bounds = union(self.bounds, drawn);
        let ppp = self.pixels_per_point;
        let feathering = self.ctx.tessellation_options(|o| {
            if o.feathering {
                o.feathering_size_in_pixels
            } else {
                0.0
            }
        });
        (self.opaque, self.strips) =
            match exact_background(&self.shapes, self.fill, feathering, size, ppp) {
                Some(inside) => (inside, Vec::new()),
                None => {
                    let inside = opaque_inside(self.panel, self.fill.is_opaque(), ppp);
                    split(self.bounds, inside)
                }
            };
        let (copied, filled) = match background(&self.shapes, self.fill, self.opaque, size, ppp) {
            Some(content) => tiles(self.opaque, &content),
            None => (
                Some(self.opaque)
                    .filter(|r| area(*r) > 0)
                    .into_iter()
                    .collect(),
                Vec::new(),
            ),
        };
        let texel = filled.first().map(|r| [r[0] + r[2] / 2, r[1] + r[3] / 2]);
        self.quads = corners(&copied, size, None);
        self.quads.extend(corners(&filled, size, texel));
        self.quads.extend(corners(&self.strips, size, None));
        self.runs = [copied.len(), filled.len(), self.strips.len()].map(|n| 6 * n as u32);
        self.redraw = Redraw::No;
        self.redraws += 1;
        self.redrawn = drawn;
    }

    /// Draws again what changed of the panel's cached image, for a window
    /// of `size` pixels, making the cache first; `false` when the panel
    /// paints nothing this frame.
    #[cfg(feature = "gl")]
    fn redraw_gl(&mut self, size: [u32; 2]) -> bool {
        use glow017::HasContext as _;
        #[allow(irrefutable_let_patterns)]
        let Painter::Gl(painter, cache, sides) = &mut self.painter else {
            return false;
        };
        if !self.shown || size[0] == 0 || size[1] == 0 {
            return false;
        }
        for (id, deltas) in &self.textures.set {
            for delta in deltas {
                painter.set_texture(*id, delta);
            }
        }
        let gl = std::sync::Arc::clone(painter.gl());
        if cache
            .as_ref()
            .is_some_and(|c| c.size != size || !self.cached)
            && let Some(old) = cache.take()
        {
            // SAFETY: objects of this context, no longer used.
            unsafe { old.delete(&gl) };
        }
        if cache.is_none() && self.cached {
            // SAFETY: plain object creation on the current context.
            match unsafe { gl_cache(&gl, size) } {
                Ok(mut c) => {
                    c.side = sides.as_ref().and_then(|s| {
                        s.make(size[0], size[1])
                            .map_err(|e| log::warn!("the lab's panel composites with quads: {e}"))
                            .ok()
                    });
                    *cache = Some(c);
                    if self.redraw != Redraw::All {
                        self.redraw = Redraw::All;
                        self.tessellate();
                    }
                }
                Err(e) => {
                    // No cache: paint the triangles straight, every frame.
                    log::warn!("the lab's panel paints uncached: {e}");
                    self.set_cached(false);
                    return true;
                }
            }
        }
        #[allow(irrefutable_let_patterns)]
        let Painter::Gl(painter, Some(c), _) = &mut self.painter else {
            return true;
        };
        if self.redraw != Redraw::No {
            // SAFETY: objects of this context; the window's framebuffer is
            // bound again after.
            unsafe {
                let window = gl.get_parameter_framebuffer(glow017::FRAMEBUFFER_BINDING);
                gl.bind_framebuffer(glow017::FRAMEBUFFER, Some(c.framebuffer));
                gl.viewport(0, 0, size[0] as i32, size[1] as i32);
                gl.clear_color(0.0, 0.0, 0.0, 0.0);
                gl.color_mask(true, true, true, true);
                if let Redraw::Part(r) = self.redraw {
                    gl.enable(glow017::SCISSOR_TEST);
                    let [x, y, w, h] = from_bottom(r, size);
                    gl.scissor(x, y, w, h);
                } else {
                    gl.disable(glow017::SCISSOR_TEST);
                }
                gl.clear(glow017::COLOR_BUFFER_BIT);
                painter.paint_primitives(size, self.pixels_per_point, &self.primitives);
                gl.bind_framebuffer(glow017::FRAMEBUFFER, window);
            }
            let (quads, framebuffer) = (c.quads, c.framebuffer);
            let part = match self.redraw {
                Redraw::Part(r) => Some(r),
                _ => None,
            };
            self.redrawn_now(size);
            // What changed of the inside, into the side buffer.
            let inside = self.opaque;
            let copied = part.map_or(inside, |r| intersection(r, inside));
            #[allow(irrefutable_let_patterns)]
            if let Painter::Gl(_, Some(c), _) = &mut self.painter
                && let Some(side) = &c.side
                && area(copied) > 0
            {
                let to_side = [Buffer::Side, Buffer::Window];
                let rect = from_bottom(copied, size);
                // SAFETY: the window's context is current, its window alive
                // (it paints).
                let done = unsafe { side_blit(&gl, side, to_side, Some(framebuffer), rect) };
                if let Err(e) = done {
                    log::warn!("the lab's panel composites with quads: {e}");
                    c.side = None;
                }
            }
            // SAFETY: an object of this context.
            unsafe {
                gl.bind_buffer(glow017::ARRAY_BUFFER, Some(quads));
                let bytes: &[u8] = bytemuck::cast_slice(&self.quads);
                gl.buffer_data_u8_slice(glow017::ARRAY_BUFFER, bytes, glow017::STATIC_DRAW);
                gl.bind_buffer(glow017::ARRAY_BUFFER, None);
            }
        }
        true
    }

    /// Paints the panel into the bound (window) framebuffer of `size`
    /// pixels: its cached image, what changed drawn again first.
    #[cfg(feature = "gl")]
    pub fn paint_gl(&mut self, size: [u32; 2]) {
        use glow017::HasContext as _;
        self.rerun.set(self.rerun.get() || size != self.size);
        if !self.redraw_gl(size) {
            return;
        }
        #[allow(irrefutable_let_patterns)]
        let Painter::Gl(painter, cache, _) = &mut self.painter else {
            return;
        };
        let Some(c) = cache.as_mut() else {
            painter.paint_primitives(size, self.pixels_per_point, &self.primitives);
            return self.free_textures_gl();
        };
        let gl = painter.gl();
        // The inside from the side buffer, one blit.
        let mut sided = false;
        if let Some(side) = &c.side
            && area(self.opaque) > 0
        {
            let rect = from_bottom(self.opaque, size);
            // SAFETY: the window's context is current and its window alive
            // (it paints).
            let done = unsafe { side_blit(gl, side, [Buffer::Window, Buffer::Side], None, rect) };
            match done {
                Ok(()) => sided = true,
                Err(e) => {
                    log::warn!("the lab's panel composites with quads: {e}");
                    c.side = None;
                }
            }
        }
        // SAFETY: objects of this context; what farol draws next sets the
        // state it needs again.
        unsafe {
            gl.bind_vertex_array(Some(c.vertices));
            gl.active_texture(glow017::TEXTURE0);
            gl.bind_texture(glow017::TEXTURE_2D, Some(c.texture));
            gl.viewport(0, 0, size[0] as i32, size[1] as i32);
            gl.disable(glow017::DEPTH_TEST);
            gl.disable(glow017::CULL_FACE);
            gl.disable(glow017::SCISSOR_TEST);
            gl.disable(glow017::FRAMEBUFFER_SRGB);
            gl.color_mask(true, true, true, true);
            // The inside, opaque: its tiles copied, or filled with the
            // background's colour. The strips: blended as egui blends
            // (premultiplied colour; alpha as it composes).
            gl.disable(glow017::BLEND);
            let [copied, filled, strips] = self.runs.map(|n| n as i32);
            let drawn = |n: i32| if sided { 0 } else { n };
            for (program, first, count, blend) in [
                (c.copy, 0, drawn(copied), false),
                (c.fill, copied, drawn(filled), false),
                (c.copy, copied + filled, strips, true),
            ] {
                if count == 0 {
                    continue;
                }
                if blend {
                    gl.enable(glow017::BLEND);
                    gl.blend_equation(glow017::FUNC_ADD);
                    gl.blend_func_separate(
                        glow017::ONE,
                        glow017::ONE_MINUS_SRC_ALPHA,
                        glow017::ONE_MINUS_DST_ALPHA,
                        glow017::ONE,
                    );
                }
                gl.use_program(Some(program));
                gl.draw_arrays(glow017::TRIANGLES, first, count);
            }
            gl.disable(glow017::BLEND);
            gl.bind_vertex_array(None);
            gl.use_program(None);
        }
        self.free_textures_gl();
    }

    /// Frees the textures egui let go of, and forgets the applied changes.
    #[cfg(feature = "gl")]
    fn free_textures_gl(&mut self) {
        #[allow(irrefutable_let_patterns)]
        if let Painter::Gl(painter, _, _) = &mut self.painter {
            for id in &self.textures.free {
                painter.free_texture(*id);
            }
        }
        self.textures.clear();
    }

    /// Paints the panel over `view`, `size` pixels, submitting its commands:
    /// its cached image, what changed drawn again first.
    #[cfg(feature = "wgpu")]
    pub fn paint_wgpu(&mut self, gpu: &farol_wgpu::Gpu, view: &wgpu::TextureView, size: [u32; 2]) {
        self.rerun.set(self.rerun.get() || size != self.size);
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
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: size,
            pixels_per_point: self.pixels_per_point,
        };
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("farol lab panel"),
            });
        if !self.cached {
            *cache = None;
            let target = (view, &screen);
            let extra = wgpu_pass(
                renderer,
                gpu,
                &mut encoder,
                target,
                &self.primitives,
                Clear::No,
            );
            return self.submit_wgpu(gpu, Some(encoder), extra);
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
            *cache = Some(composite(gpu, size, format, view));
            if self.redraw != Redraw::All {
                self.redraw = Redraw::All;
                self.tessellate();
            }
        }
        #[allow(irrefutable_let_patterns)]
        let Painter::Wgpu(renderer, Some(c)) = &mut self.painter else {
            return;
        };
        // The redraw and the composite: one submission.
        let (mut redrawn, mut extra) = (false, Vec::new());
        let mut encoded = false;
        if self.redraw != Redraw::No {
            let clear = match self.redraw {
                Redraw::Part(r) => Clear::Rect(r, &c.clear),
                _ => Clear::All,
            };
            let target = (&c.view, &screen);
            extra = wgpu_pass(renderer, gpu, &mut encoder, target, &self.primitives, clear);
            self.redrawn_now(size);
            (redrawn, encoded) = (true, true);
        }
        #[allow(irrefutable_let_patterns)]
        let Painter::Wgpu(_, Some(c)) = &mut self.painter else {
            return;
        };
        if redrawn {
            let bytes: &[u8] = bytemuck::cast_slice(&self.quads);
            if c.quads.size() < bytes.len() as u64 {
                c.quads = quads_buffer(gpu, self.quads.len());
            }
            gpu.queue.write_buffer(&c.quads, 0, bytes);
        }
        let target = view.texture();
        // The inside: blitted after the submission (wgpu's GL), copied by
        // a command where the target takes copies, else drawn as tiles.
        let blits = c.blit.is_some();
        let commands = !blits && target.usage().contains(wgpu::TextureUsages::COPY_DST);
        let [x, y, w, h] = self.opaque;
        let inside = w > 0 && h > 0;
        {
            // The strips blended. No pass without a draw.
            let tiles = !blits && !commands;
            let drew = composite_pass(c, &mut encoder, view, self.runs, [tiles, tiles, true]);
            let copied = commands && inside;
            encoded |= drew || copied;
            if copied {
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
        }
        // Nothing encoded (a still panel blitted): no submission, which
        // costs wgpu's GL backend 0.2–0.7 ms (BENCHMARKS.md).
        let encoded = encoded || !self.textures.is_empty();
        self.submit_wgpu(gpu, encoded.then_some(encoder), extra);
        #[allow(irrefutable_let_patterns)]
        let Painter::Wgpu(_, Some(c)) = &mut self.painter else {
            return;
        };
        if let Some(blit) = c.blit.as_ref().filter(|_| inside) {
            // The inside, opaque: one blit, after what drew the image and
            // the frame, before the frame is presented.
            if let Err(e) = blit.copy(c.view.texture(), target, self.opaque) {
                log::warn!("the lab's panel composites with quads (no blit: {e})");
                c.blit = None;
                let mut encoder = gpu.device.create_command_encoder(&Default::default());
                let _ = composite_pass(c, &mut encoder, view, self.runs, [true, true, false]);
                gpu.queue.submit(std::iter::once(encoder.finish()));
            }
        }
    }

    /// Submits the panel's commands (after `extra`, egui's callbacks'), if
    /// there are any, and frees the textures egui let go of.
    #[cfg(feature = "wgpu")]
    fn submit_wgpu(
        &mut self,
        gpu: &farol_wgpu::Gpu,
        encoder: Option<wgpu::CommandEncoder>,
        extra: Vec<wgpu::CommandBuffer>,
    ) {
        if encoder.is_some() || !extra.is_empty() {
            let last = encoder.map(wgpu::CommandEncoder::finish);
            gpu.queue.submit(extra.into_iter().chain(last));
        }
        #[allow(irrefutable_let_patterns)]
        if let Painter::Wgpu(renderer, _) = &mut self.painter {
            for id in &self.textures.free {
                renderer.free_texture(id);
            }
        }
        self.textures.clear();
    }
}

/// The composite's pass into `view`, if it draws: the runs of quads
/// `drawn` says of the inside's copied tiles, its filled tiles and the
/// strips, `runs` counting each one's corners ([`Overlay::quads`]' order).
/// Whether it drew.
#[cfg(feature = "wgpu")]
fn composite_pass(
    c: &WgpuCache,
    encoder: &mut wgpu::CommandEncoder,
    view: &wgpu::TextureView,
    runs: [u32; 3],
    drawn: [bool; 3],
) -> bool {
    if !runs.iter().zip(drawn).any(|(&n, d)| d && n > 0) {
        return false;
    }
    let label = "farol lab panel image";
    let mut pass = color_pass(encoder, view, wgpu::LoadOp::Load, label);
    pass.set_bind_group(0, &c.group, &[]);
    pass.set_vertex_buffer(0, c.quads.slice(..));
    let mut first = 0;
    for ((pipeline, count), d) in [&c.copy, &c.fill, &c.over].into_iter().zip(runs).zip(drawn) {
        if d && count > 0 {
            pass.set_pipeline(pipeline);
            pass.draw(first..first + count, 0..1);
        }
        first += count;
    }
    true
}

/// A render pass into `view` alone (no depth), `load` saying what it
/// starts from.
#[cfg(feature = "wgpu")]
fn color_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    view: &wgpu::TextureView,
    load: wgpu::LoadOp<wgpu::Color>,
    label: &str,
) -> wgpu::RenderPass<'e> {
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load,
                store: wgpu::StoreOp::Store,
            },
        })],
        depth_stencil_attachment: None,
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}

/// What [`wgpu_pass`] clears to transparent before it draws.
#[cfg(feature = "wgpu")]
enum Clear<'a> {
    /// Nothing: the triangles are drawn over what the target holds.
    No,
    /// The whole target.
    All,
    /// The pixels of a rectangle, by the composite's clearing pipeline.
    Rect(PixelRect, &'a wgpu::RenderPipeline),
}

/// One pass of egui's triangles into `view`, encoded: over what it holds,
/// or cleared to transparent first (all of it, or a rectangle). Returns
/// the command buffers egui's own callbacks made, to be submitted first.
#[cfg(feature = "wgpu")]
fn wgpu_pass(
    renderer: &mut egui_wgpu::Renderer,
    gpu: &farol_wgpu::Gpu,
    encoder: &mut wgpu::CommandEncoder,
    (view, screen): (&wgpu::TextureView, &egui_wgpu::ScreenDescriptor),
    primitives: &[egui::ClippedPrimitive],
    clear: Clear<'_>,
) -> Vec<wgpu::CommandBuffer> {
    let extra = renderer.update_buffers(&gpu.device, &gpu.queue, encoder, primitives, screen);
    {
        let load = match clear {
            Clear::All => wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
            _ => wgpu::LoadOp::Load,
        };
        let mut pass = color_pass(encoder, view, load, "farol lab panel");
        if let Clear::Rect([x, y, w, h], pipeline) = clear {
            pass.set_pipeline(pipeline);
            pass.set_scissor_rect(x, y, w, h);
            pass.draw(0..3, 0..1);
        }
        renderer.render(&mut pass.forget_lifetime(), primitives, screen);
    }
    extra
}

/// A vertex buffer for `corners` corners (one quad at least).
#[cfg(feature = "wgpu")]
fn quads_buffer(gpu: &farol_wgpu::Gpu, corners: usize) -> wgpu::Buffer {
    gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("farol lab panel image quads"),
        size: (corners.max(6) * 16) as u64,
        usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// The panel's image of `size` and `format` (`image` its view) on wgpu,
/// with the composite's pipelines into `format` and their binding.
#[cfg(feature = "wgpu")]
fn composite(
    gpu: &farol_wgpu::Gpu,
    size: [u32; 2],
    format: wgpu::TextureFormat,
    image: wgpu::TextureView,
) -> WgpuCache {
    let d = &gpu.device;
    let module = d.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("farol lab panel image"),
        source: wgpu::ShaderSource::Wgsl(COMPOSITE_WGSL.into()),
    });
    let layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("farol lab panel image"),
        entries: &[
            wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: true },
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                count: None,
            },
            wgpu::BindGroupLayoutEntry {
                binding: 1,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                count: None,
            },
        ],
    });
    // Nearest: each pixel's centre samples its own texel.
    let texel = d.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("farol lab panel image"),
        ..Default::default()
    });
    let group = d.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("farol lab panel image"),
        layout: &layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(&image),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: wgpu::BindingResource::Sampler(&texel),
            },
        ],
    });
    let sampled = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("farol lab panel image"),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let empty = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("farol lab panel image clear"),
        bind_group_layouts: &[],
        immediate_size: 0,
    });
    // egui's own blending: premultiplied colour, and alpha as it composes.
    let over = wgpu::BlendState {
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
    };
    let corner = [Some(wgpu::VertexBufferLayout {
        array_stride: 16,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32x2],
    })];
    let pipeline = |layout, (vs, fs): (&str, &str), buffers, blend| {
        d.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("farol lab panel image"),
            layout: Some(layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some(vs),
                compilation_options: Default::default(),
                buffers,
            },
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some(fs),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            multiview_mask: None,
            cache: None,
        })
    };
    WgpuCache {
        size,
        format,
        copy: pipeline(&sampled, ("vs", "fs"), &corner[..], None),
        fill: pipeline(&sampled, ("fill_vs", "fill_fs"), &corner[..], None),
        over: pipeline(&sampled, ("vs", "fs"), &corner[..], Some(over)),
        clear: pipeline(&empty, ("cover", "clear"), &[], None),
        group,
        quads: quads_buffer(gpu, 0),
        view: image,
        blit: farol_wgpu::GlBlit::new(d),
    }
}

/// The panel's image of `size` on GL (RGBA8, nearest), the framebuffer
/// drawing into it, and the composite's programs, vertex array and quads.
///
/// # Safety
/// `gl`'s context must be current.
#[cfg(feature = "gl")]
unsafe fn gl_cache(gl: &glow017::Context, size: [u32; 2]) -> Result<GlCache, String> {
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
        let made = (
            composite_gl(gl, COMPOSITE_GLSL[0]),
            composite_gl(gl, COMPOSITE_GLSL[1]),
            gl.create_vertex_array(),
            gl.create_buffer(),
        );
        let complete = if status == glow017::FRAMEBUFFER_COMPLETE {
            Ok(())
        } else {
            Err(format!(
                "its {}×{} framebuffer is incomplete (0x{status:x})",
                size[0], size[1]
            ))
        };
        match (complete, made) {
            (Ok(()), (Ok(copy), Ok(fill), Ok(vertices), Ok(quads))) => {
                // The quads' corners: position, then texture coordinate.
                gl.bind_vertex_array(Some(vertices));
                gl.bind_buffer(glow017::ARRAY_BUFFER, Some(quads));
                for (at, offset) in [(0, 0), (1, 8)] {
                    gl.enable_vertex_attrib_array(at);
                    gl.vertex_attrib_pointer_f32(at, 2, glow017::FLOAT, false, 16, offset);
                }
                gl.bind_vertex_array(None);
                gl.bind_buffer(glow017::ARRAY_BUFFER, None);
                Ok(GlCache {
                    size,
                    side: None,
                    texture,
                    framebuffer,
                    copy,
                    fill,
                    vertices,
                    quads,
                })
            }
            (complete, (copy, fill, vertices, quads)) => {
                gl.delete_framebuffer(framebuffer);
                gl.delete_texture(texture);
                let mut why = complete.err();
                for program in [copy, fill] {
                    match program {
                        Ok(p) => gl.delete_program(p),
                        Err(e) => why = why.or(Some(e)),
                    }
                }
                match vertices {
                    Ok(v) => gl.delete_vertex_array(v),
                    Err(e) => why = why.or(Some(e)),
                }
                match quads {
                    Ok(b) => gl.delete_buffer(b),
                    Err(e) => why = why.or(Some(e)),
                }
                Err(why.unwrap_or_default())
            }
        }
    }
}

/// One of the composite's GL programs, from its vertex and fragment
/// shaders, its image on texture unit 0.
///
/// # Safety
/// `gl`'s context must be current.
#[cfg(feature = "gl")]
unsafe fn composite_gl(
    gl: &glow017::Context,
    sources: [&str; 2],
) -> Result<glow017::Program, String> {
    use glow017::HasContext as _;
    // SAFETY: the caller made the context current.
    unsafe {
        let program = gl.create_program()?;
        let mut shaders = Vec::new();
        for (kind, source) in [glow017::VERTEX_SHADER, glow017::FRAGMENT_SHADER]
            .into_iter()
            .zip(sources)
        {
            let shader = gl.create_shader(kind)?;
            gl.shader_source(shader, source);
            gl.compile_shader(shader);
            gl.attach_shader(program, shader);
            shaders.push(shader);
        }
        gl.link_program(program);
        let linked = gl.get_program_link_status(program);
        let log = gl.get_program_info_log(program);
        for shader in shaders {
            gl.detach_shader(program, shader);
            gl.delete_shader(shader);
        }
        if !linked {
            gl.delete_program(program);
            return Err(format!("its composite program does not link: {log}"));
        }
        gl.use_program(Some(program));
        if let Some(at) = gl.get_uniform_location(program, "image") {
            gl.uniform_1_i32(Some(&at), 0);
        }
        gl.use_program(None);
        Ok(program)
    }
}

impl Drop for Overlay {
    fn drop(&mut self) {
        // Texture changes a frame never painted (a 0 × 0 window) die with it.
        self.textures.clear();
        #[cfg(feature = "gl")]
        #[allow(irrefutable_let_patterns)] // GL alone: the only painter
        if let Painter::Gl(p, cache, _) = &mut self.painter {
            if let Some(c) = cache.take() {
                // SAFETY: objects of the painter's context, used no more.
                unsafe { c.delete(p.gl()) };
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

    fn shape(rect: [f32; 4], color: egui::Color32) -> egui::epaint::ClippedShape {
        let r =
            egui::Rect::from_min_max(egui::pos2(rect[0], rect[1]), egui::pos2(rect[2], rect[3]));
        egui::epaint::ClippedShape {
            clip_rect: egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(800.0, 600.0)),
            shape: egui::Shape::rect_filled(r, 0.0, color),
            transform_after_tessellation: Default::default(),
        }
    }

    #[test]
    fn a_background_on_whole_pixels_holding_all_it_paints_is_copied_with_no_strips() {
        let (fill, white) = (egui::Color32::from_gray(27), egui::Color32::WHITE);
        let shapes = vec![
            shape([0.0, 0.0, 300.0, 445.0], fill),
            shape([10.0, 40.0, 110.0, 56.0], white),
        ];
        let exact = |shapes: &[egui::epaint::ClippedShape], feathering, size, ppp| {
            exact_background(shapes, fill, feathering, size, ppp)
        };
        assert_eq!(exact(&shapes, 1.0, [800, 600], 1.0), Some([0, 0, 300, 445]));
        assert_eq!(exact(&shapes, 0.0, [800, 600], 1.0), Some([0, 0, 300, 445]));
        assert_eq!(
            exact(&shapes, 1.0, [1600, 1200], 2.0),
            Some([0, 0, 600, 890])
        );
        // Its bottom edge between pixels (445 points at 1.25 pixels a point).
        assert_eq!(exact(&shapes, 1.0, [1000, 750], 1.25), None);
        // Feathered across two pixels: its edges' pixels are blended.
        assert_eq!(exact(&shapes, 2.0, [800, 600], 1.0), None);
        // A shape whose anti-aliasing may reach past it.
        let mut past = shapes.clone();
        past.push(shape([10.0, 430.0, 110.0, 444.0], white));
        assert_eq!(exact(&past, 1.0, [800, 600], 1.0), None);
        // Rounded corners, a see-through background, a background that is
        // not the first shape: see-through pixels inside.
        let mut rounded = shapes.clone();
        if let egui::Shape::Rect(r) = &mut rounded[0].shape {
            r.corner_radius = egui::CornerRadius::same(4);
        }
        assert_eq!(exact(&rounded, 1.0, [800, 600], 1.0), None);
        let see_through = fill.gamma_multiply(0.6);
        let faded = vec![shape([0.0, 0.0, 300.0, 445.0], see_through)];
        assert_eq!(
            exact_background(&faded, see_through, 1.0, [800, 600], 1.0),
            None
        );
        let under = vec![shapes[1].clone(), shapes[0].clone()];
        assert_eq!(exact(&under, 1.0, [800, 600], 1.0), None);
    }

    #[test]
    fn only_what_changed_is_drawn_again() {
        let white = egui::Color32::WHITE;
        let old = vec![
            shape([0.0, 0.0, 300.0, 600.0], egui::Color32::DARK_GRAY),
            shape([10.0, 40.0, 110.0, 56.0], white),
            shape([10.0, 80.0, 110.0, 96.0], white),
        ];
        assert_eq!(damage(&old, &old, [800, 600], 1.0), None);
        // A number's new width: its shape before and after, grown by the
        // anti-aliasing's margin; the shapes after it are not drawn again.
        let mut new = old.clone();
        new[1] = shape([10.0, 40.0, 130.0, 56.0], white);
        assert_eq!(damage(&old, &new, [800, 600], 1.0), Some([8, 38, 124, 20]));
        // At 2 pixels a point, in pixels.
        assert_eq!(
            damage(&old, &new, [1600, 1200], 2.0),
            Some([18, 78, 244, 36])
        );
        // A line put in: what lies between the common start and end.
        let mut longer = old.clone();
        longer.insert(2, shape([10.0, 60.0, 50.0, 76.0], white));
        assert_eq!(
            damage(&old, &longer, [800, 600], 1.0),
            Some([8, 58, 44, 20])
        );
        // A shape that shows nothing changed: no pixels.
        let mut hidden = old.clone();
        hidden.push(shape([0.0, 0.0, 10.0, 10.0], egui::Color32::TRANSPARENT));
        let mut faded = old.clone();
        faded.push(shape([0.0, 0.0, 12.0, 10.0], egui::Color32::TRANSPARENT));
        assert_eq!(damage(&hidden, &faded, [800, 600], 1.0), Some([0; 4]));
    }

    #[test]
    fn redraws_not_yet_painted_add_up() {
        let (a, b) = ([10, 10, 20, 20], [40, 5, 10, 10]);
        assert_eq!(Redraw::No.and(Redraw::Part(a)), Redraw::Part(a));
        assert_eq!(Redraw::Part(a).and(Redraw::No), Redraw::Part(a));
        assert_eq!(
            Redraw::Part(a).and(Redraw::Part(b)),
            Redraw::Part([10, 5, 40, 25])
        );
        assert_eq!(Redraw::Part(a).and(Redraw::All), Redraw::All);
        assert_eq!(Redraw::All.and(Redraw::No), Redraw::All);
        assert_eq!(union([0; 4], b), b);
        assert_eq!(area(a), 400);
    }

    #[cfg(feature = "gl")]
    #[test]
    fn gl_counts_rows_from_the_bottom() {
        assert_eq!(from_bottom([10, 0, 20, 30], [800, 600]), [10, 570, 20, 30]);
        assert_eq!(from_bottom([0, 570, 5, 30], [800, 600]), [0, 0, 5, 30]);
    }

    #[test]
    fn a_quad_covers_its_rectangle_texel_for_pixel() {
        let c = corners(&[[200, 150, 400, 300]], [800, 600], None);
        assert_eq!(c.len(), 6);
        // Its corners in clip space (y up) and the image's (row 0 at the top).
        assert_eq!(c[0], [-0.5, 0.5, 0.25, 0.25]);
        assert_eq!(c[2], [0.5, -0.5, 0.75, 0.75]);
        // Two triangles over the same four corners.
        let mut seen: Vec<[f32; 4]> = c.clone();
        seen.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
        seen.dedup();
        assert_eq!(seen.len(), 4);
        // A filled quad: every corner names the one texel's centre.
        let f = corners(&[[0, 0, 8, 8]], [800, 600], Some([399, 299]));
        assert!(
            f.iter()
                .all(|c| c[2] == 399.5 / 800.0 && c[3] == 299.5 / 600.0)
        );
    }

    #[test]
    fn the_plain_background_is_filled_and_the_rest_copied() {
        // A 64 × 48 inside at (10, 20), a widget over its top-left tile and
        // a line across its bottom row of tiles.
        let inside = [10, 20, 64, 48];
        let content = [[12, 22, 5, 5], [10, 60, 64, 2]];
        let (copied, filled) = tiles(inside, &content);
        assert_eq!(copied, vec![[10, 20, 16, 16], [10, 52, 64, 16]]);
        // The rest of the top row, and the middle row joined below it
        // where the runs match.
        assert_eq!(filled, vec![[26, 20, 48, 16], [10, 36, 64, 16]]);
        let area = |v: &[PixelRect]| v.iter().map(|r| area(*r)).sum::<u64>();
        assert_eq!(area(&copied) + area(&filled), 64 * 48);
        // A ragged edge: the last tiles are cut to the inside (and joined).
        let (copied, filled) = tiles([0, 0, 20, 18], &[[0, 17, 1, 1]]);
        assert_eq!(copied, vec![[0, 16, 16, 2]]);
        assert_eq!(filled, vec![[0, 0, 20, 16], [16, 16, 4, 2]]);
        assert_eq!(tiles([0, 0, 0, 5], &[]), (vec![], vec![]));
    }

    #[test]
    fn the_background_is_the_unstroked_rectangle_of_the_panels_fill() {
        let fill = egui::Color32::from_gray(27);
        let panel = shape([0.0, 0.0, 300.0, 600.0], fill);
        let label = shape([10.0, 40.0, 110.0, 56.0], egui::Color32::WHITE);
        let under = shape([0.0, 0.0, 50.0, 50.0], egui::Color32::RED);
        let inside = [1, 1, 298, 598];
        let shapes = [under.clone(), panel.clone(), label];
        // What is under the background does not count; what is over it
        // does, grown by the anti-aliasing's margin.
        assert_eq!(
            background(&shapes, fill, inside, [800, 600], 1.0),
            Some(vec![[8, 38, 104, 20]])
        );
        // Another colour, or a stroke: no background, all copied.
        assert_eq!(
            background(&shapes, egui::Color32::BLACK, inside, [800, 600], 1.0),
            None
        );
        let mut stroked = panel;
        if let egui::Shape::Rect(r) = &mut stroked.shape {
            r.stroke = egui::Stroke::new(1.0, egui::Color32::WHITE);
        }
        assert_eq!(background(&[stroked], fill, inside, [800, 600], 1.0), None);
    }
}
