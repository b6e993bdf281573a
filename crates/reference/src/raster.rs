//! The rasterizer: the lighting shader's stages and the fixed-function parts
//! of a GPU, on the CPU.

use farol_core::glam::{Vec2, Vec3, Vec4};
use farol_core::lighting::{Fragment, LightUniform, shade, to_rgba8};
use farol_core::uniforms::{UniformBlock, UniformId};
use farol_core::{BlendMode, Buffer, Material, Viewport};

use crate::texture::Texture2D;

/// What the vertex stage outputs for one vertex.
#[derive(Debug, Clone, Copy)]
struct Varying {
    clip: Vec4,
    eye: Vec3,
    normal: Vec3,
    uv: Vec2,
}

impl Varying {
    fn lerp(a: &Self, b: &Self, t: f32) -> Self {
        Self {
            clip: a.clip.lerp(b.clip, t),
            eye: a.eye.lerp(b.eye, t),
            normal: a.normal.lerp(b.normal, t),
            uv: a.uv.lerp(b.uv, t),
        }
    }
}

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
    material: &'a Material,
    texture: Option<&'a Texture2D>,
    base: Vec4,
    use_texture: bool,
    shininess: f32,
    ambient: Vec3,
    lights: &'a [LightUniform],
    viewport: Viewport,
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
        }
    }

    /// Clears a viewport to a colour (alpha 1), depth 1, uncovered.
    pub fn clear(&mut self, viewport: Viewport, color: Vec3) {
        let c = to_rgba8(color.extend(1.0));
        for y in viewport.y..(viewport.y + viewport.height).min(self.height) {
            for x in viewport.x..(viewport.x + viewport.width).min(self.width) {
                let i = (y * self.width + x) as usize;
                self.color[i] = c;
                self.depth[i] = 1.0;
                self.covered[i] = false;
                self.draw_ids[i] = u32::MAX;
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

    /// Draws one buffer with the uniforms `Material::prepare` wrote.
    pub fn draw(
        &mut self,
        buffer: &Buffer,
        material: &Material,
        u: &UniformBlock,
        texture: Option<&Texture2D>,
        viewport: Viewport,
    ) {
        let mvp = u.mat4(UniformId::MVP);
        let model_view = u.mat4(UniformId::MODEL_VIEW);
        let normal_matrix = u.mat3(UniformId::NORMAL_MATRIX);
        let lights: Vec<LightUniform> = u.lights().collect();
        let ctx = DrawContext {
            material,
            texture,
            base: u.vec4(UniformId::MATERIAL_COLOR),
            use_texture: u.int(UniformId::USE_TEXTURE) == 1,
            shininess: u.float(UniformId::SHININESS),
            ambient: u.vec3(UniformId::AMBIENT),
            lights: &lights,
            viewport,
        };
        // The vertex stage.
        let varyings: Vec<Varying> = buffer
            .vertices()
            .iter()
            .map(|v| Varying {
                clip: mvp * v.position.extend(1.0),
                eye: model_view.transform_point3(v.position),
                normal: (normal_matrix * v.normal).normalize(),
                uv: v.texcoord,
            })
            .collect();
        self.draws += 1;
        for tri in buffer.indices().chunks_exact(3) {
            let vs = [0, 1, 2].map(|k| varyings[tri[k] as usize]);
            let poly = clip_near(&vs);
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
        let [a, mut b, mut c] = tri.map(|v| self.to_screen(v, ctx.viewport));
        let area = edge(a.p, b.p, c.p);
        if area == 0.0 || !area.is_finite() {
            return;
        }
        // Counter-clockwise in GL's y-up window space is negative here (y down).
        let front = area < 0.0;
        if ctx.material.culling() && !front {
            return;
        }
        if area < 0.0 {
            std::mem::swap(&mut b, &mut c);
        }
        let area = edge(a.p, b.p, c.p);
        let vp = ctx.viewport;
        let x_lo =
            vp.x.max(a.p.x.min(b.p.x).min(c.p.x).floor().max(0.0) as u32);
        let y_lo =
            vp.y.max(a.p.y.min(b.p.y).min(c.p.y).floor().max(0.0) as u32);
        let x_hi = (vp.x + vp.width)
            .min(self.width)
            .min(a.p.x.max(b.p.x).max(c.p.x).ceil().max(0.0) as u32 + 1);
        let y_hi = (vp.y + vp.height)
            .min(self.height)
            .min(a.p.y.max(b.p.y).max(c.p.y).ceil().max(0.0) as u32 + 1);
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
                if z >= self.depth[i] {
                    continue;
                }
                // Perspective-correct weights.
                let q = [l[0] * a.inv_w, l[1] * b.inv_w, l[2] * c.inv_w];
                let s = q[0] + q[1] + q[2];
                let q = q.map(|v| v / s);
                let eye = a.v.eye * q[0] + b.v.eye * q[1] + c.v.eye * q[2];
                let normal = a.v.normal * q[0] + b.v.normal * q[1] + c.v.normal * q[2];
                let uv = a.v.uv * q[0] + b.v.uv * q[1] + c.v.uv * q[2];
                let base = match (ctx.use_texture, ctx.texture) {
                    (true, Some(t)) => {
                        // The texture coordinates one pixel to the right and
                        // one below, on the triangle's plane: the derivatives
                        // a GPU takes across its 2 × 2 quads, for the level of
                        // detail.
                        let uv_at = |p: Vec2| {
                            let w = edges.map(|(e0, e1)| edge(e0, e1, p));
                            let q = [w[0] * a.inv_w, w[1] * b.inv_w, w[2] * c.inv_w];
                            let s = q[0] + q[1] + q[2];
                            (a.v.uv * q[0] + b.v.uv * q[1] + c.v.uv * q[2]) / s
                        };
                        let lod = t.lod(uv_at(p + Vec2::X) - uv, uv_at(p + Vec2::Y) - uv);
                        ctx.base * t.sample_lod(uv, lod)
                    }
                    _ => ctx.base,
                };
                let fragment = Fragment {
                    position: eye,
                    normal,
                    base_color: base,
                };
                let src = shade(&fragment, ctx.shininess, ctx.ambient, ctx.lights)
                    .clamp(Vec4::ZERO, Vec4::ONE);
                let dst = Vec4::from_array(self.color[i].map(|c| f32::from(c) / 255.0));
                // glBlendFunc's factors, the same for colour and alpha.
                let out = match ctx.material.blend() {
                    BlendMode::Alpha => src * src.w + dst * (1.0 - src.w),
                    BlendMode::Add => src * src.w + dst,
                    BlendMode::Mul => dst * src,
                };
                self.color[i] = to_rgba8(out);
                self.covered[i] = true;
                self.draw_ids[i] = self.draws;
                if ctx.material.depth_write() {
                    self.depth[i] = z;
                }
            }
        }
    }
}

/// Clips a triangle against the near plane (`z ≥ −w` in GL clip space);
/// returns the polygon (0, 3 or 4 vertices).
fn clip_near(tri: &[Varying; 3]) -> Vec<Varying> {
    let d = |v: &Varying| v.clip.z + v.clip.w;
    let mut out = Vec::with_capacity(4);
    for i in 0..3 {
        let (cur, next) = (&tri[i], &tri[(i + 1) % 3]);
        let (dc, dn) = (d(cur), d(next));
        if dc >= 0.0 {
            out.push(*cur);
        }
        if (dc >= 0.0) != (dn >= 0.0) {
            out.push(Varying::lerp(cur, next, dc / (dc - dn)));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use farol_core::glam::Mat4;
    use farol_core::{Mesh, State, Vertex};

    use super::*;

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
        let mut block = UniformBlock::new();
        let state = State {
            model,
            ..State::default()
        };
        material.prepare(&state, &mut block);
        fb.draw(&quad_buffer(), material, &block, None, Viewport::full(8, 8));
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
            let mut block = UniformBlock::new();
            add.prepare(&State::default(), &mut block);
            fb.draw(&buffer, &add, &block, None, Viewport::full(size, size));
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
        let mut block = UniformBlock::new();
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
        m.prepare(&state, &mut block);
        let mut mesh = Mesh::new();
        mesh.add_buffer(Arc::new(quad_buffer()), m.clone());
        fb.draw(
            &mesh.parts[0].buffer,
            &m,
            &block,
            None,
            Viewport::full(16, 16),
        );
        let covered = fb.coverage().iter().filter(|&&c| c).count();
        assert!(covered > 0 && covered < 256, "{covered}");
        assert!(fb.depth.iter().all(|&z| (0.0..=1.0).contains(&z)));
    }
}
