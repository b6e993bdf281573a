//! The per-pixel oracle: cast a ray through a pixel centre against the
//! recorded draws, in the order the frame drew them, and do at each hit what
//! the pipeline does with a fragment there: cull back faces (where the
//! material culls), test depth (`LESS`, against the depths the earlier
//! fragments wrote, where their materials write depth), interpolate what the
//! vertex shader outputs (eye-space position, normalized eye-space normal,
//! texcoord; the vertex colour, flat), evaluate `farol_core::lighting::shade`, and blend the clamped
//! result into the RGBA8 target by the material's factors.
//!
//! Perspective-correct interpolation on the GPU equals barycentric
//! interpolation at the 3D hit point, so for interior pixels this is what the
//! fragment shader sees, up to float rounding. For opaque scenes it is the
//! nearest surface, shaded; with blending and depth writes off it is the
//! composite the frame's order makes.

use std::collections::HashMap;
use std::path::PathBuf;

use farol_core::glam::{Mat3, Mat4, Vec2, Vec3, Vec4};
use farol_core::lighting::{
    Fragment, LightUniform, environment, normal_mapped, reflect, refract, shade, to_rgba8,
};
use farol_core::uniforms::UniformId;
use farol_core::{Blend, Builtin, Cull, ProgramRef, TextureSource};
use farol_reference::{CubeTexture, Texture2D};

use crate::RecordedDraw;

/// What the ray through one pixel centre found.
#[derive(Debug, Clone, PartialEq)]
pub struct Hit {
    /// Index of the last draw that wrote the pixel.
    pub draw: usize,
    /// Eye-space distance of that draw's fragment along the ray.
    pub distance: f32,
    /// The pixel as the target holds it at the end: the formula's colour,
    /// blended over what was there, quantized to RGBA8 after each write.
    pub color: [u8; 4],
    /// Every draw that wrote the pixel, in order (a pixel is interior when
    /// its neighbours were written by the same draws).
    pub writers: Vec<usize>,
    /// Fragments blended into the pixel, each a write to the 8-bit target
    /// (several a draw where a draw's triangles overlap: particles).
    pub layers: u32,
}

/// The scene as the oracle sees it: every draw's triangles in eye space.
#[derive(Debug)]
pub struct Oracle {
    draws: Vec<OracleDraw>,
    projection_inverse: Mat4,
    clear: [u8; 4],
    width: u32,
    height: u32,
}

#[derive(Debug)]
struct OracleDraw {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    texcoords: Vec<Vec2>,
    /// Per-vertex colours (white without), taken flat from a triangle's
    /// first vertex.
    colors: Vec<Vec4>,
    indices: Vec<u32>,
    cull: Cull,
    depth_write: bool,
    blend: Blend,
    color_write: bool,
    base: Vec4,
    texture: Option<Texture2D>,
    shininess: f32,
    ambient: Vec3,
    lights: Vec<LightUniform>,
    /// Practice 7: object-space positions and eye-space tangents (zero
    /// without), the colour cube map, the normal map, the reflection and
    /// refraction cube maps, η, and the eye-to-world rotation.
    object: Vec<Vec3>,
    tangents: Vec<Vec3>,
    cube: Option<CubeTexture>,
    normal_map: Option<Texture2D>,
    reflection: Option<CubeTexture>,
    refraction: Option<CubeTexture>,
    eta: f32,
    eye_to_world: Mat3,
    /// Drawn with the skybox program: colour × cube, unlit.
    sky: bool,
    /// The eye-space bounding sphere of its positions (rays that miss it
    /// skip the draw's triangles).
    centre: Vec3,
    radius: f32,
}

impl Oracle {
    /// Builds the oracle for draws recorded from one camera whose viewport is
    /// the whole `width × height` target, cleared to black.
    pub fn new(draws: &[RecordedDraw], width: u32, height: u32) -> Self {
        Self::with_clear(draws, width, height, Vec3::ZERO)
    }

    /// [`Oracle::new`] for a camera that clears to `clear`.
    pub fn with_clear(draws: &[RecordedDraw], width: u32, height: u32, clear: Vec3) -> Self {
        let mut textures: HashMap<PathBuf, Texture2D> = HashMap::new();
        let mut flat = |p: &PathBuf| {
            textures
                .entry(p.clone())
                .or_insert_with(|| Texture2D::load(p).expect("test textures load"))
                .clone()
        };
        let mut cubes: HashMap<[PathBuf; 6], CubeTexture> = HashMap::new();
        let mut cube = |t: Option<&TextureSource>| match t {
            Some(TextureSource::CubeMap(faces)) => Some(
                cubes
                    .entry((**faces).clone())
                    .or_insert_with(|| CubeTexture::load(faces).expect("test cube maps load"))
                    .clone(),
            ),
            _ => None,
        };
        let mut projection_inverse = Mat4::IDENTITY;
        let draws = draws
            .iter()
            .map(|d| {
                let u = &d.uniforms;
                let model_view = u.mat4(UniformId::MODEL_VIEW);
                // The projection, recovered from what the GPU gets: mvp · modelView⁻¹.
                projection_inverse = (u.mat4(UniformId::MVP) * model_view.inverse()).inverse();
                // Computed here, not read from the uniforms, to check core's normalMatrix too.
                let normal_matrix = Mat3::from_mat4(model_view).inverse().transpose();
                let b = &d.part.buffer;
                let m = &d.part.material;
                let texture = match m.texture() {
                    Some(TextureSource::Image(p)) => Some(flat(p)),
                    _ => None,
                };
                let normal_map = m.normal_texture().map(&mut flat);
                let positions: Vec<Vec3> = b
                    .vertices()
                    .iter()
                    .map(|v| model_view.transform_point3(v.position))
                    .collect();
                let centre =
                    positions.iter().copied().sum::<Vec3>() / positions.len().max(1) as f32;
                let radius = positions
                    .iter()
                    .map(|p| p.distance(centre))
                    .fold(0.0f32, f32::max)
                    * 1.001
                    + 1e-6;
                OracleDraw {
                    centre,
                    radius,
                    object: b.vertices().iter().map(|v| v.position).collect(),
                    tangents: b.tangents().map_or_else(
                        || vec![Vec3::ZERO; b.vertices().len()],
                        |t| t.iter().map(|t| normal_matrix * *t).collect(),
                    ),
                    cube: cube(m.texture()),
                    normal_map,
                    reflection: cube(m.reflect_texture()),
                    refraction: cube(m.refract_texture()),
                    eta: m.refract_coef(),
                    eye_to_world: u.mat3(UniformId::EYE_TO_WORLD),
                    sky: d.program == ProgramRef::Builtin(Builtin::Skybox),
                    positions,
                    normals: b
                        .vertices()
                        .iter()
                        .map(|v| (normal_matrix * v.normal).normalize())
                        .collect(),
                    texcoords: b.vertices().iter().map(|v| v.texcoord).collect(),
                    colors: b
                        .colors()
                        .map_or_else(|| vec![Vec4::ONE; b.vertices().len()], <[Vec4]>::to_vec),
                    indices: b.indices().to_vec(),
                    cull: d.parameters.cull,
                    depth_write: d.parameters.depth_write,
                    blend: d.parameters.blend,
                    color_write: d.parameters.color_write,
                    base: m.color(),
                    texture,
                    shininess: f32::from(m.shininess()),
                    ambient: u.vec3(UniformId::AMBIENT),
                    lights: u.lights().collect(),
                }
            })
            .collect();
        Self {
            draws,
            projection_inverse,
            clear: to_rgba8(clear.extend(1.0)),
            width,
            height,
        }
    }

    /// The eye-space ray through a point of the target (pixel units, top-left origin).
    fn ray(&self, px: f32, py: f32) -> (Vec3, Vec3) {
        let x = 2.0 * px / self.width as f32 - 1.0;
        let y = 1.0 - 2.0 * py / self.height as f32;
        let near = self
            .projection_inverse
            .project_point3(Vec3::new(x, y, -1.0));
        let far = self.projection_inverse.project_point3(Vec3::new(x, y, 1.0));
        (near, (far - near).normalize())
    }

    /// What the ray through the centre of pixel `(x, y)` hits, shaded.
    pub fn pixel(&self, x: u32, y: u32) -> Option<Hit> {
        self.trace(x as f32 + 0.5, y as f32 + 0.5)
    }

    fn trace(&self, px: f32, py: f32) -> Option<Hit> {
        let (origin, dir) = self.ray(px, py);
        let mut depth = f32::INFINITY;
        let mut color = self.clear;
        let mut last: Option<(usize, f32)> = None;
        let mut writers = Vec::new();
        let mut layers = 0;
        for (di, d) in self.draws.iter().enumerate() {
            // The ray's closest approach to the draw's bounding sphere.
            let to_centre = d.centre - origin;
            let along = to_centre.dot(dir).max(0.0);
            if (to_centre - along * dir).length() > d.radius && to_centre.length() > d.radius {
                continue;
            }
            for tri in d.indices.chunks_exact(3) {
                let [a, b, c] = [0, 1, 2].map(|k| d.positions[tri[k] as usize]);
                let n = (b - a).cross(c - a);
                // Counter-clockwise seen from the eye is front-facing.
                let front = n.dot(a) < 0.0;
                match d.cull {
                    Cull::Back if !front => continue,
                    Cull::Front if front => continue,
                    _ => {}
                }
                let Some((t, u, v)) = intersect(origin, dir, a, b, c) else {
                    continue;
                };
                if t >= depth {
                    continue; // the depth test (LESS) fails
                }
                if !d.color_write {
                    if d.depth_write {
                        depth = t;
                    }
                    continue;
                }
                let src = self
                    .shade(d, tri, px, py, u, v)
                    .clamp(Vec4::ZERO, Vec4::ONE);
                let dst = Vec4::from_array(color.map(|c| f32::from(c) / 255.0));
                // glBlendFunc's factors, the same for colour and alpha.
                let out = match d.blend {
                    Blend::Opaque => src,
                    Blend::Alpha => src * src.w + dst * (1.0 - src.w),
                    Blend::Add => src * src.w + dst,
                    Blend::Multiply => dst * src,
                };
                color = to_rgba8(out);
                if d.depth_write {
                    depth = t;
                }
                last = Some((di, t));
                layers += 1;
                if writers.last() != Some(&di) {
                    writers.push(di);
                }
            }
        }
        let (draw, distance) = last?;
        Some(Hit {
            draw,
            distance,
            color,
            writers,
            layers,
        })
    }

    /// The formula's colour of draw `d`'s triangle `tri` at barycentric
    /// `(u, v)`, seen through pixel point `(px, py)`.
    fn shade(&self, d: &OracleDraw, tri: &[u32], px: f32, py: f32, u: f32, v: f32) -> Vec4 {
        let w = 1.0 - u - v;
        let lerp3 = |attr: &[Vec3]| {
            attr[tri[0] as usize] * w + attr[tri[1] as usize] * u + attr[tri[2] as usize] * v
        };
        let uv = d.texcoords[tri[0] as usize] * w
            + d.texcoords[tri[1] as usize] * u
            + d.texcoords[tri[2] as usize] * v;
        let object = lerp3(&d.object);
        if d.sky {
            return d.base * d.cube.as_ref().map_or(Vec4::ONE, |c| c.sample(object));
        }
        // The texture coordinates where the rays one pixel right and one
        // pixel down meet this triangle's plane (a GPU's derivatives across
        // its quads), for the 2D textures' level of detail; found once.
        let steps = (d.texture.is_some() || d.normal_map.is_some()).then(|| {
            let corners = [0, 1, 2].map(|k| d.positions[tri[k] as usize]);
            let uvs = [0, 1, 2].map(|k| d.texcoords[tri[k] as usize]);
            let uv_at = |px: f32, py: f32| {
                let (o, dir) = self.ray(px, py);
                plane_weights(o, dir, corners)
                    .map(|(u, v)| uvs[0] * (1.0 - u - v) + uvs[1] * u + uvs[2] * v)
            };
            (uv_at(px + 1.0, py), uv_at(px, py + 1.0))
        });
        let sample = |tex: &Texture2D| {
            let lod = match steps {
                Some((Some(right), Some(down))) => tex.lod(right - uv, down - uv),
                _ => 0.0,
            };
            tex.sample_lod(uv, lod)
        };
        let mut base = d.base * d.colors[tri[0] as usize];
        if let Some(tex) = &d.texture {
            base *= sample(tex);
        } else if let Some(cube) = &d.cube {
            base *= cube.sample(object);
        }
        let mut normal = lerp3(&d.normals);
        if let Some(map) = &d.normal_map {
            normal = normal_mapped(normal, lerp3(&d.tangents), sample(map).truncate());
        }
        let position = lerp3(&d.positions);
        let fragment = Fragment {
            position,
            normal,
            base_color: base,
        };
        let lit = shade(&fragment, d.shininess, d.ambient, &d.lights);
        let (i, n) = (position.normalize(), normal.normalize());
        let reflection = d
            .reflection
            .as_ref()
            .map(|c| c.sample(d.eye_to_world * reflect(i, n)));
        let refraction = d.refraction.as_ref().and_then(|c| {
            let r = refract(i, n, d.eta);
            (r != Vec3::ZERO).then(|| c.sample(d.eye_to_world * r))
        });
        environment(lit, reflection, refraction)
    }

    /// The hit at pixel `(x, y)` when it and its eight neighbours one pixel
    /// away were written by the same draws, the last at a similar distance:
    /// away from silhouettes, where rasterization coverage and the oracle
    /// agree. `None` elsewhere.
    pub fn interior_hit(&self, x: u32, y: u32) -> Option<Hit> {
        let centre = self.pixel(x, y)?;
        for (dx, dy) in [
            (-1.0, -1.0),
            (0.0, -1.0),
            (1.0, -1.0),
            (-1.0, 0.0),
            (1.0, 0.0),
            (-1.0, 1.0),
            (0.0, 1.0),
            (1.0, 1.0),
        ] {
            let n = self.trace(x as f32 + 0.5 + dx, y as f32 + 0.5 + dy)?;
            if n.writers != centre.writers
                || (n.distance - centre.distance).abs() > 0.1 * centre.distance
            {
                return None;
            }
        }
        Some(centre)
    }
}

/// Where a ray meets the plane of triangle `[a, b, c]`, as `(u, v)` with the
/// point at `a + u (b − a) + v (c − a)` (inside the triangle or not).
fn plane_weights(origin: Vec3, dir: Vec3, [a, b, c]: [Vec3; 3]) -> Option<(f32, f32)> {
    let (e1, e2) = (b - a, c - a);
    let p = dir.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-12 {
        return None;
    }
    let s = origin - a;
    let q = s.cross(e1);
    Some((s.dot(p) / det, dir.dot(q) / det))
}

/// Möller–Trumbore: `(t, u, v)` with the hit at `a + u (b − a) + v (c − a)`.
fn intersect(origin: Vec3, dir: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Option<(f32, f32, f32)> {
    let e1 = b - a;
    let e2 = c - a;
    let p = dir.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-12 {
        return None;
    }
    let inv = 1.0 / det;
    let s = origin - a;
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = dir.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = e2.dot(q) * inv;
    (t > 0.0).then_some((t, u, v))
}
