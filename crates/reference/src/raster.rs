//! The rasterizer: a program's stages (a [`CpuProgram`]) between the
//! fixed-function parts of a GPU, on the CPU, as a draw's
//! [`DrawParameters`] set them.

use farol_formulas::lighting::to_rgba8;
use farol_gpu::glam::Vec3;
use farol_gpu::glam::{Vec2, Vec4};
use farol_gpu::{Blend, Buffer, Cull, DepthTest, DrawParameters, VertexSkin, Viewport};

use crate::programs::{CpuProgram, FragmentInput, Resources, Varying, VertexInput};

/// A vertex after the viewport transform.
#[derive(Debug, Clone, Copy)]
struct Screen {
    /// Window position, top-left origin, pixels.
    p: Vec2,
    /// Depth in [0, 1].
    z: f32,
    /// 1 / w, for perspective-correct interpolation.
    inv_w: f32,
    v: Varying,
}

/// Colour (RGBA8), depth and coverage of a render target.
#[derive(Debug, Clone)]
pub struct Framebuffer {
    width: u32,
    height: u32,
    color: Vec<[u8; 4]>,
    depth: Vec<f32>,
    covered: Vec<bool>,
    /// Which draw (since the last clear) last wrote each pixel; `u32::MAX` for none.
    draw_ids: Vec<u32>,
    draws: u32,
    /// The pixel whose last written fragment is kept ([`Framebuffer::probe`]).
    probe: Option<(u32, u32)>,
    probed: Option<Probed>,
}

/// The last fragment written at a probed pixel: what its fragment stage
/// read, as the formula's terms are computed from it.
#[derive(Debug, Clone)]
pub struct Probed {
    /// The fragment stage's input.
    pub input: FragmentInput,
    /// The program's uniforms.
    pub uniforms: farol_gpu::uniforms::UniformBlock,
    /// The lights it read.
    pub lights: Vec<farol_gpu::LightUniform>,
    /// The colour it wrote, before blending.
    pub color: Vec4,
}

/// `(b − a) × (p − a)` in window coordinates (y down).
fn edge(a: Vec2, b: Vec2, p: Vec2) -> f32 {
    (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x)
}

/// [`edge`] evaluated the same way for a → b and for b → a: from the
/// vertex that sorts first, negated for the other direction. Two triangles
/// sharing an edge then see exactly opposite values at every pixel centre, so
/// with the top-left rule each centre is inside exactly one of them (no crack,
/// no pixel drawn twice), whatever the rounding. Plain [`edge`] computes the
/// two directions from different origins, which can round both outside.
fn shared_edge(a: Vec2, b: Vec2, p: Vec2) -> f32 {
    if (a.x, a.y) <= (b.x, b.y) {
        edge(a, b, p)
    } else {
        -edge(b, a, p)
    }
}

/// With interior positive, whether edge a → b is a top or a left edge (the
/// top-left fill rule: pixel centres exactly on such an edge are inside).
fn is_top_left(a: Vec2, b: Vec2) -> bool {
    let d = b - a;
    (d.y == 0.0 && d.x > 0.0) || d.y < 0.0
}

struct DrawContext<'a> {
    program: &'a dyn CpuProgram,
    parameters: &'a DrawParameters,
    resources: &'a Resources<'a>,
}

impl Framebuffer {
    /// A black, far, uncovered target.
    pub fn new(width: u32, height: u32) -> Self {
        let n = (width * height) as usize;
        Self {
            width,
            height,
            color: vec![[0, 0, 0, 255]; n],
            depth: vec![1.0; n],
            covered: vec![false; n],
            draw_ids: vec![u32::MAX; n],
            draws: 0,
            probe: None,
            probed: None,
        }
    }

    /// Keeps, from now on, the last fragment written at pixel `(x, y)`
    /// (top-left origin); `None` keeps none.
    pub fn probe(&mut self, pixel: Option<(u32, u32)>) {
        self.probe = pixel;
        self.probed = None;
    }

    /// The last fragment written at the probed pixel.
    pub fn probed(&self) -> Option<&Probed> {
        self.probed.as_ref()
    }

    /// The depth buffer, top row first.
    pub fn depth(&self) -> &[f32] {
        &self.depth
    }

    /// Width and height.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// Clears a viewport's colour (then uncovered) and depth, each if given.
    pub fn clear(&mut self, viewport: Viewport, color: Option<Vec4>, depth: Option<f32>) {
        let c = color.map(to_rgba8);
        for y in viewport.y..(viewport.y + viewport.height).min(self.height) {
            for x in viewport.x..(viewport.x + viewport.width).min(self.width) {
                let i = (y * self.width + x) as usize;
                if let Some(c) = c {
                    self.color[i] = c;
                    self.covered[i] = false;
                    self.draw_ids[i] = u32::MAX;
                }
                if let Some(d) = depth {
                    self.depth[i] = d;
                }
            }
        }
    }

    /// Per pixel, which draw last wrote it (`u32::MAX`: none). Silhouettes and
    /// the boundaries between draws are where neighbouring ids differ.
    pub fn draw_ids(&self) -> &[u32] {
        &self.draw_ids
    }

    /// The colour, top row first.
    pub fn to_image(&self) -> image::RgbaImage {
        image::RgbaImage::from_fn(self.width, self.height, |x, y| {
            image::Rgba(self.color[(y * self.width + x) as usize])
        })
    }

    /// Per pixel, whether any fragment was written since the last clear.
    pub fn coverage(&self) -> &[bool] {
        &self.covered
    }

    /// Draws indexed triangles with `program`, whose uniforms (in `resources`)
    /// core's code wrote, in the states `parameters` gives.
    pub fn draw(
        &mut self,
        buffer: &Buffer,
        indices: &[u32],
        program: &dyn CpuProgram,
        parameters: &DrawParameters,
        resources: &Resources<'_>,
    ) {
        let ctx = DrawContext {
            program,
            parameters,
            resources,
        };
        // The vertex stage.
        let (tangents, skin, colors) = (buffer.tangents(), buffer.skin(), buffer.colors());
        let varyings: Vec<Varying> = buffer
            .vertices()
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let input = VertexInput {
                    vertex: *v,
                    tangent: tangents.map_or(Vec3::ZERO, |t| t[i]),
                    skin: skin.map_or(VertexSkin::default(), |s| s[i]),
                    color: colors.map_or(Vec4::ONE, |c| c[i]),
                };
                program.vertex(resources.uniforms, &input)
            })
            .collect();
        self.draws += 1;
        for tri in indices.chunks_exact(3) {
            let vs = [0, 1, 2].map(|k| varyings[tri[k] as usize]);
            let mut poly = clip_near(&vs);
            // Flat: the first vertex's colour, wherever clipping cut.
            for v in &mut poly {
                v.color = vs[0].color;
            }
            for i in 1..poly.len().saturating_sub(1) {
                self.triangle(&ctx, [poly[0], poly[i], poly[i + 1]]);
            }
        }
    }

    fn to_screen(&self, v: Varying, vp: Viewport) -> Screen {
        let inv_w = 1.0 / v.clip.w;
        let ndc = v.clip.truncate() * inv_w;
        Screen {
            p: Vec2::new(
                vp.x as f32 + (ndc.x + 1.0) * 0.5 * vp.width as f32,
                vp.y as f32 + (1.0 - ndc.y) * 0.5 * vp.height as f32,
            ),
            z: (ndc.z + 1.0) * 0.5,
            inv_w,
            v,
        }
    }

    fn triangle(&mut self, ctx: &DrawContext<'_>, tri: [Varying; 3]) {
        let params = ctx.parameters;
        let [a, mut b, mut c] = tri.map(|v| self.to_screen(v, params.viewport));
        let area = edge(a.p, b.p, c.p);
        if area == 0.0 || !area.is_finite() {
            return;
        }
        // Counter-clockwise in GL's y-up window space is negative here (y down).
        let front = area < 0.0;
        match params.cull {
            Cull::Back if !front => return,
            Cull::Front if front => return,
            _ => {}
        }
        if area < 0.0 {
            std::mem::swap(&mut b, &mut c);
        }
        let area = edge(a.p, b.p, c.p);
        // The viewport, within the scissor rectangle if there is one.
        let vp = match params.scissor {
            None => params.viewport,
            Some(s) => {
                let v = params.viewport;
                let (x0, y0) = (v.x.max(s.x), v.y.max(s.y));
                let x1 = (v.x + v.width).min(s.x + s.width).max(x0);
                let y1 = (v.y + v.height).min(s.y + s.height).max(y0);
                Viewport {
                    x: x0,
                    y: y0,
                    width: x1 - x0,
                    height: y1 - y0,
                }
            }
        };
        let x_lo =
            vp.x.max(a.p.x.min(b.p.x).min(c.p.x).floor().max(0.0) as u32);
        let y_lo =
            vp.y.max(a.p.y.min(b.p.y).min(c.p.y).floor().max(0.0) as u32);
        let x_hi = (vp.x + vp.width)
            .min(self.width)
            .min((a.p.x.max(b.p.x).max(c.p.x).ceil().max(0.0) as u32).saturating_add(1));
        let y_hi = (vp.y + vp.height)
            .min(self.height)
            .min((a.p.y.max(b.p.y).max(c.p.y).ceil().max(0.0) as u32).saturating_add(1));
        let edges = [(b.p, c.p), (c.p, a.p), (a.p, b.p)];
        let top_left = edges.map(|(p, q)| is_top_left(p, q));
        for y in y_lo..y_hi {
            for x in x_lo..x_hi {
                let p = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                // Coverage from the direction-independent edge values; the
                // weights from the plain ones.
                let inside = edges.map(|(e0, e1)| shared_edge(e0, e1, p));
                if !(0..3).all(|i| inside[i] > 0.0 || (inside[i] == 0.0 && top_left[i])) {
                    continue;
                }
                let w = edges.map(|(e0, e1)| edge(e0, e1, p));
                let l = [w[0] / area, w[1] / area, w[2] / area];
                let z = l[0] * a.z + l[1] * b.z + l[2] * c.z;
                if !(0.0..=1.0).contains(&z) {
                    continue; // beyond the far (or near) plane
                }
                let i = (y * self.width + x) as usize;
                let stored = self.depth[i];
                let passes = match params.depth_test {
                    DepthTest::Always => true,
                    DepthTest::Less => z < stored,
                    DepthTest::LessEqual => z <= stored,
                    DepthTest::Equal => z == stored,
                    DepthTest::Greater => z > stored,
                };
                if !passes {
                    continue;
                }
                // Without colour, a fragment stage runs only where it can
                // discard: a program that samples (the masked depth-only
                // program's cut), as on the GPUs.
                let samples = !ctx.program.interface().samplers.is_empty();
                if !params.color_write && !samples {
                    if params.depth_write {
                        self.depth[i] = z;
                    }
                    continue;
                }
                // Perspective-correct weights.
                let q = [l[0] * a.inv_w, l[1] * b.inv_w, l[2] * c.inv_w];
                let s = q[0] + q[1] + q[2];
                let q = q.map(|v| v / s);
                let uv = a.v.uv * q[0] + b.v.uv * q[1] + c.v.uv * q[2];
                // The texture coordinates one pixel to the right and one
                // below, on the triangle's plane: the derivatives a GPU takes
                // across its 2 × 2 quads, for the level of detail.
                let uv_at = |p: Vec2| {
                    let w = edges.map(|(e0, e1)| edge(e0, e1, p));
                    let q = [w[0] * a.inv_w, w[1] * b.inv_w, w[2] * c.inv_w];
                    let s = q[0] + q[1] + q[2];
                    (a.v.uv * q[0] + b.v.uv * q[1] + c.v.uv * q[2]) / s
                };
                // `extra` linear on the screen, and at the pixels right
                // and below.
                let linear_at = |p: Vec2| {
                    let w = edges.map(|(e0, e1)| edge(e0, e1, p));
                    (a.v.extra * w[0] + b.v.extra * w[1] + c.v.extra * w[2]) / area
                };
                let extra_linear = a.v.extra * l[0] + b.v.extra * l[1] + c.v.extra * l[2];
                let input = FragmentInput {
                    eye: a.v.eye * q[0] + b.v.eye * q[1] + c.v.eye * q[2],
                    normal: a.v.normal * q[0] + b.v.normal * q[1] + c.v.normal * q[2],
                    uv,
                    uv_dx: uv_at(p + Vec2::X) - uv,
                    uv_dy: uv_at(p + Vec2::Y) - uv,
                    tangent: a.v.tangent * q[0] + b.v.tangent * q[1] + c.v.tangent * q[2],
                    object: a.v.object * q[0] + b.v.object * q[1] + c.v.object * q[2],
                    extra: a.v.extra * q[0] + b.v.extra * q[1] + c.v.extra * q[2],
                    extra_linear,
                    extra_linear_width: (linear_at(p + Vec2::X) - extra_linear).abs()
                        + (linear_at(p + Vec2::Y) - extra_linear).abs(),
                    color: a.v.color,
                };
                // A discarded fragment writes neither depth nor colour.
                let Some(src) = ctx.program.fragment_or_discard(ctx.resources, &input) else {
                    continue;
                };
                if params.depth_write {
                    self.depth[i] = z;
                }
                if !params.color_write {
                    continue;
                }
                let src = src.clamp(Vec4::ZERO, Vec4::ONE);
                let dst = Vec4::from_array(self.color[i].map(|c| f32::from(c) / 255.0));
                // glBlendFunc's factors, the same for colour and alpha.
                let out = match params.blend {
                    Blend::Opaque => src,
                    Blend::Alpha => src * src.w + dst * (1.0 - src.w),
                    Blend::Add => src * src.w + dst,
                    Blend::Multiply => dst * src,
                };
                self.color[i] = to_rgba8(out);
                self.covered[i] = true;
                self.draw_ids[i] = self.draws;
                if self.probe == Some((x, y)) {
                    self.probed = Some(Probed {
                        input,
                        uniforms: ctx.resources.uniforms.clone(),
                        lights: ctx.resources.lights.to_vec(),
                        color: src,
                    });
                }
            }
        }
    }
}

/// How far outside the viewport, in viewport sizes, the side planes clip
/// (a guard band): triangles within it are drawn whole; a triangle that
/// reaches past it (one that passes by the eye, as a skybox's do) is cut
/// there, so that its screen coordinates stay small enough for exact edge
/// functions. Cutting outside the viewport changes no pixel's coverage.
const GUARD_BAND: f32 = 16.0;

/// Clips a triangle against the near plane (`z ≥ −w` in GL clip space) and
/// the guard band's four side planes (`|x|, |y| ≤ GUARD_BAND · w`); returns
/// the polygon (0 or 3 and more vertices).
fn clip_near(tri: &[Varying; 3]) -> Vec<Varying> {
    let planes: [fn(&Varying) -> f32; 5] = [
        |v| v.clip.z + v.clip.w,
        |v| GUARD_BAND * v.clip.w - v.clip.x,
        |v| GUARD_BAND * v.clip.w + v.clip.x,
        |v| GUARD_BAND * v.clip.w - v.clip.y,
        |v| GUARD_BAND * v.clip.w + v.clip.y,
    ];
    let mut poly = tri.to_vec();
    for d in planes {
        if poly.iter().all(|v| d(v) >= 0.0) {
            continue;
        }
        let mut out = Vec::with_capacity(poly.len() + 1);
        for i in 0..poly.len() {
            let (cur, next) = (&poly[i], &poly[(i + 1) % poly.len()]);
            let (dc, dn) = (d(cur), d(next));
            if dc >= 0.0 {
                out.push(*cur);
            }
            if (dc >= 0.0) != (dn >= 0.0) {
                // From the same end whichever way round the edge is walked,
                // so that the two triangles sharing it cut it at the same
                // point (no crack between them).
                let key = |v: &Varying| v.clip.to_array().map(f32::to_bits);
                let (p, q, dp, dq) = if key(cur) <= key(next) {
                    (cur, next, dc, dn)
                } else {
                    (next, cur, dn, dc)
                };
                out.push(Varying::lerp(p, q, dp / (dp - dq)));
            }
        }
        poly = out;
    }
    poly
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use farol_core::glam::Mat4;
    use farol_core::uniforms::UniformBlock;
    use farol_core::{BlendMode, Material, Mesh, State, Vertex};

    use super::*;
    use crate::programs::Lighting;

    /// Draws `buffer` with the lighting program as `World::draw` would.
    fn draw_with(
        fb: &mut Framebuffer,
        buffer: &Buffer,
        material: &Material,
        state: &State,
        viewport: Viewport,
    ) {
        let mut block = UniformBlock::new();
        material.prepare(state, &mut block);
        let lights: Vec<_> = block.lights().collect();
        let resources = Resources {
            uniforms: &block,
            lights: &lights,
            grid: None,
            textures: [None; farol_core::MAX_TEXTURES],
        };
        let parameters = material.draw_parameters(viewport, material.program(state));
        fb.draw(buffer, buffer.indices(), &Lighting, &parameters, &resources);
    }

    fn quad_buffer() -> Buffer {
        let v = |x, y| Vertex::new(Vec3::new(x, y, 0.0), Vec2::ZERO, Vec3::Z);
        Buffer::new(
            vec![v(-1.0, -1.0), v(1.0, -1.0), v(1.0, 1.0), v(-1.0, 1.0)],
            vec![0, 1, 2, 0, 2, 3],
        )
        .unwrap()
    }

    fn draw(model: Mat4, material: &Material) -> Framebuffer {
        let mut fb = Framebuffer::new(8, 8);
        let state = State {
            model,
            ..State::default()
        };
        draw_with(
            &mut fb,
            &quad_buffer(),
            material,
            &state,
            Viewport::full(8, 8),
        );
        fb
    }

    #[test]
    fn a_full_screen_quad_covers_every_pixel_exactly_once() {
        let m = Material::with_color(Vec4::new(0.5, 0.25, 1.0, 1.0));
        let fb = draw(Mat4::IDENTITY, &m);
        assert!(fb.coverage().iter().all(|&c| c));
        assert!(fb.color.iter().all(|&c| c == [128, 64, 255, 255]));
        // Additive blending shows any pixel drawn twice along the shared diagonal.
        let mut add = Material::with_color(Vec4::new(0.25, 0.0, 0.0, 1.0));
        add.set_blend(BlendMode::Add);
        let fb = draw(Mat4::IDENTITY, &add);
        assert!(
            fb.color.iter().all(|&c| c[0] == 64),
            "top-left rule: no pixel twice"
        );
    }

    #[test]
    fn a_shared_edge_leaves_no_crack_and_draws_no_pixel_twice() {
        // Quads whose shared diagonal runs through pixel centres, from
        // vertices that are not on the pixel grid, drawn with additive
        // blending over black: every centre on the diagonal is covered once.
        // (Plain edge functions, evaluated from different origins for the
        // two triangles, rounded some of those centres outside both: a
        // blend-mode scene showed the clear colour through its background.)
        let mut add = Material::with_color(Vec4::new(0.25, 0.0, 0.0, 1.0));
        add.set_blend(BlendMode::Add);
        add.set_culling(false);
        let size = 64;
        let ndc = |x: f32, y: f32| Vec3::new(x / 32.0 - 1.0, 1.0 - y / 32.0, 0.0);
        let mut on_the_line = 0;
        for run in 0..40 {
            let slope = 1.0 / (2.0 + 0.173 * run as f32);
            let start = -0.3 - 0.011 * run as f32;
            let at = |k: f32| (0.5 + k, 0.5 + 7.0 + k * slope);
            let (ax, ay) = at(start);
            let (cx, cy) = at(63.7);
            let v = |x: f32, y: f32| Vertex::new(ndc(x, y), Vec2::ZERO, Vec3::Z);
            let buffer = Buffer::new(
                vec![v(ax, ay), v(ax, 63.9), v(cx, cy), v(cx, 0.1)],
                vec![0, 1, 2, 0, 2, 3],
            )
            .unwrap();
            let mut fb = Framebuffer::new(size, size);
            draw_with(
                &mut fb,
                &buffer,
                &add,
                &State::default(),
                Viewport::full(size, size),
            );
            for px in 0..size {
                let k = px as f32;
                let (x, y) = at(k);
                if y.fract() != 0.5 || y >= size as f32 {
                    continue; // the line misses this column's centres
                }
                on_the_line += 1;
                let c = fb.color[(y as u32 * size + x as u32) as usize][0];
                assert_eq!(c, 64, "run {run}: centre ({x}, {y}) on the diagonal is {c}");
            }
            assert!(
                fb.color.iter().all(|c| c[0] == 0 || c[0] == 64),
                "run {run}"
            );
        }
        assert!(on_the_line > 40, "{on_the_line} centres on the diagonals");
    }

    #[test]
    fn back_faces_are_culled_unless_culling_is_off() {
        let flipped = Mat4::from_rotation_y(std::f32::consts::PI);
        let mut m = Material::new();
        assert!(draw(flipped, &m).coverage().iter().all(|&c| !c));
        m.set_culling(false);
        assert!(draw(flipped, &m).coverage().iter().all(|&c| c));
    }

    #[test]
    fn half_the_quad_behind_the_near_plane_is_clipped() {
        // Perspective camera looking down −Z; the quad tilted so its top passes
        // behind the eye.
        let mut fb = Framebuffer::new(16, 16);
        let state = State {
            projection: farol_core::glam::camera::rh::proj::opengl::perspective(
                1.2, 1.0, 0.5, 10.0,
            ),
            model: Mat4::from_translation(Vec3::new(0.0, 0.0, -1.0))
                * Mat4::from_rotation_x(-1.2)
                * Mat4::from_scale(Vec3::splat(3.0)),
            ..State::default()
        };
        let m = Material::new();
        let mut mesh = Mesh::new();
        mesh.add_buffer(Arc::new(quad_buffer()), m.clone());
        draw_with(
            &mut fb,
            &mesh.parts[0].buffer,
            &m,
            &state,
            Viewport::full(16, 16),
        );
        let covered = fb.coverage().iter().filter(|&&c| c).count();
        assert!(covered > 0 && covered < 256, "{covered}");
        assert!(fb.depth.iter().all(|&z| (0.0..=1.0).contains(&z)));
    }
}
