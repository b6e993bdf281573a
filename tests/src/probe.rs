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

use farol_core::animation::{skin_by, skin_matrix};
use farol_core::glam::{Mat3, Mat4, Vec2, Vec3, Vec4};
use farol_core::lighting::{
    Fragment, LightUniform, environment, normal_mapped, point_shadow_visibility, reflect, refract,
    shade_shadowed, shadow_visibility, to_rgba8,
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
    /// Whether a fragment's shadow test is ill-conditioned: its map
    /// coordinates 1/20 texel away, or 2·10⁻⁶ away in depth, or the map
    /// with its triangles' edges 1/64 texel out or in, give another answer. A shadow's edge in the map is where a GPU's
    /// rasterizer (vertices snapped to 1/256 texel) and this oracle's may
    /// cover a texel differently, and where float rounding picks the texel;
    /// such pixels are not interior ([`Oracle::interior_hit`]).
    pub ambiguous: bool,
    /// The geometric (face) normal of the last written fragment's
    /// triangle, eye space: a crease within one draw (a box's edge) is an
    /// edge too.
    pub face: Vec3,
}

/// The scene as the oracle sees it: every draw's triangles in eye space.
#[derive(Debug)]
pub struct Oracle {
    draws: Vec<OracleDraw>,
    projection_inverse: Mat4,
    clear: [u8; 4],
    width: u32,
    height: u32,
    /// The shadow map the frame's shadow pass drew, rasterized here from
    /// its recorded draws: exactly, and with the edges 1/64 texel out and
    /// in (a GPU snaps vertices to 1/256 texel and may cover the texels an
    /// edge grazes otherwise).
    shadow_map: Option<[ShadowMap; 3]>,
    /// The point light's cube, likewise (its six faces side by side).
    point_map: Option<[ShadowMap; 3]>,
}

/// How far the loose and tight shadow maps move each edge, in texels.
const COVERAGE_SLACK: f32 = 1.0 / 64.0;

/// A depth map as the shadow pass leaves it: each texel the least window
/// depth `(z/w + 1)/2` of the triangles covering its centre (front faces
/// where the draw culls), 1 where none; row 0 the bottom.
#[derive(Debug)]
pub struct ShadowMap {
    width: u32,
    height: u32,
    depth: Vec<f32>,
}

impl ShadowMap {
    /// Rasterizes `draws` (each's `mvp` from its uniforms) into a
    /// `width × height` map; `grow` moves every triangle's edges outward by
    /// that many texels (negative: inward), to bound how another
    /// rasterizer may cover the texels an edge passes near.
    pub fn rasterize(draws: &[&RecordedDraw], width: u32, height: u32, grow: f32) -> Self {
        let mut depth = vec![1.0f32; (width * height) as usize];
        for d in draws {
            let mvp = d.uniforms.mat4(UniformId::MVP);
            // The draw's viewport, y from the bottom (rows as stored).
            let vp = d.parameters.viewport;
            let (vx, vy) = (vp.x as f32, (height - vp.y - vp.height) as f32);
            let (vw, vh) = (vp.width as f32, vp.height as f32);
            let rect = (
                vp.x,
                height - vp.y - vp.height,
                vp.x + vp.width,
                height - vp.y,
            );
            // A skinned caster's vertices through its bones first.
            let skinned = matches!(d.program, ProgramRef::Builtin(p) if p.skinned() == Some(true));
            let skin = d.part.buffer.skin().filter(|_| skinned);
            let clip: Vec<Vec4> = d
                .part
                .buffer
                .vertices()
                .iter()
                .enumerate()
                .map(|(i, v)| {
                    let p = skin.map_or(v.position, |s| {
                        skin_matrix(&s[i], &d.bones).transform_point3(v.position)
                    });
                    mvp * p.extend(1.0)
                })
                .collect();
            let window = |c: Vec4| {
                let n = c.truncate() / c.w;
                Vec3::new(
                    vx + (n.x + 1.0) * 0.5 * vw,
                    vy + (n.y + 1.0) * 0.5 * vh,
                    (n.z + 1.0) * 0.5,
                )
            };
            for tri in d.part.buffer.indices().chunks_exact(3) {
                // Clipped by the near plane (z ≥ −w) in clip space, then a fan.
                let polygon = clip_near([0, 1, 2].map(|k| clip[tri[k] as usize]));
                for k in 1..polygon.len().saturating_sub(1) {
                    let [a, b, c] = [polygon[0], polygon[k], polygon[k + 1]].map(window);
                    raster_triangle(
                        &mut depth,
                        (width, height),
                        rect,
                        [a, b, c],
                        d.parameters.cull,
                        grow,
                    );
                }
            }
        }
        Self {
            width,
            height,
            depth,
        }
    }

    /// The depth at texel `(x, y)`.
    pub fn texel(&self, x: u32, y: u32) -> f32 {
        self.depth[(y.min(self.height - 1) * self.width + x.min(self.width - 1)) as usize]
    }

    /// Width and height in texels.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }
}

/// A clip-space triangle clipped by the near plane (`z ≥ −w`): a polygon
/// of 0, 3 or 4 vertices, in order.
fn clip_near(tri: [Vec4; 3]) -> Vec<Vec4> {
    let inside = |v: Vec4| v.z + v.w;
    let mut out = Vec::with_capacity(4);
    for i in 0..3 {
        let (a, b) = (tri[i], tri[(i + 1) % 3]);
        let (da, db) = (inside(a), inside(b));
        if da >= 0.0 {
            out.push(a);
        }
        if (da >= 0.0) != (db >= 0.0) {
            out.push(a + (b - a) * (da / (da - db)));
        }
    }
    out
}

/// Rasterizes one window-space triangle (x, y in texels from the bottom
/// left, z the window depth) into `depth`, within `rect` (x0, y0, x1, y1,
/// exclusive ends), keeping the least depth; `grow` as
/// [`ShadowMap::rasterize`] says.
fn raster_triangle(
    depth: &mut [f32],
    (width, _height): (u32, u32),
    rect: (u32, u32, u32, u32),
    [a, b, c]: [Vec3; 3],
    cull: Cull,
    grow: f32,
) {
    let area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    // Counter-clockwise (y up) is front-facing.
    let culled = match cull {
        Cull::Back => area <= 0.0,
        Cull::Front => area >= 0.0,
        Cull::None => area == 0.0,
    };
    if culled || !area.is_finite() {
        return;
    }
    let lo = a.min(b).min(c);
    let hi = a.max(b).max(c);
    let g = grow.max(0.0) * 4.0;
    let x0 = ((lo.x - g - 0.5).ceil() as i64).max(i64::from(rect.0));
    let y0 = ((lo.y - g - 0.5).ceil() as i64).max(i64::from(rect.1));
    let x1 = ((hi.x + g - 0.5).floor() as i64).min(i64::from(rect.2) - 1);
    let y1 = ((hi.y + g - 0.5).floor() as i64).min(i64::from(rect.3) - 1);
    for y in y0..=y1 {
        for x in x0..=x1 {
            let (px, py) = (x as f32 + 0.5, y as f32 + 0.5);
            let edge = |p: Vec3, q: Vec3| (q.x - p.x) * (py - p.y) - (q.y - p.y) * (px - p.x);
            let (w0, w1, w2) = (edge(b, c), edge(c, a), edge(a, b));
            // Each edge function over its edge's length is the distance to
            // it, in texels.
            let sign = area.signum();
            let inside = [(w0, b, c), (w1, c, a), (w2, a, b)]
                .iter()
                .all(|&(w, p, q)| sign * w >= -grow * (q - p).truncate().length());
            if !inside {
                continue;
            }
            // Window depth (z / w) is affine in window x, y.
            let z = (w0 * a.z + w1 * b.z + w2 * c.z) / area;
            if !(0.0..=1.0).contains(&z) {
                continue; // beyond the far plane (the near one clipped above)
            }
            let at = (y as u32 * width + x as u32) as usize;
            if z < depth[at] {
                depth[at] = z;
            }
        }
    }
}

/// A draw's view of the shadow map: `shadowMatrix` and the rest of its uniforms.
#[derive(Debug, Clone, Copy)]
struct DrawShadow {
    matrix: Mat4,
    light: usize,
    bias: f32,
    slope_bias: f32,
    pcf: i32,
}

/// A draw's view of the point light's cube.
#[derive(Debug, Clone, Copy)]
struct DrawPointShadow {
    light: usize,
    near: f32,
    far: f32,
    bias: f32,
    pcf: i32,
    eye_to_world: Mat3,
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
    /// The normal map's scale (glTF's `normalTexture.scale`).
    normal_scale: f32,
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
    /// Practice 8: drawn with a shadow variant that reads the map, and the
    /// point light's cube.
    shadow: Option<DrawShadow>,
    point_shadow: Option<DrawPointShadow>,
}

impl Oracle {
    /// Builds the oracle for draws recorded from one camera whose viewport is
    /// the whole `width × height` target, cleared to black.
    pub fn new(draws: &[RecordedDraw], width: u32, height: u32) -> Self {
        Self::with_clear(draws, width, height, Vec3::ZERO)
    }

    /// [`Oracle::new`] for a camera that clears to `clear`.
    pub fn with_clear(draws: &[RecordedDraw], width: u32, height: u32, clear: Vec3) -> Self {
        // By identity: every draw's material outlives the oracle's build.
        let mut textures: HashMap<(u8, u64), Texture2D> = HashMap::new();
        let mut flat = |p: farol_core::ImageRef<'_>| {
            textures
                .entry(p.identity())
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
        // The shadow map the screen's draws read, from the draws into it.
        let maps_of = |map: farol_core::RenderTarget| {
            let into: Vec<&RecordedDraw> = draws
                .iter()
                .filter(|d| d.target == farol_core::Target::Texture(map))
                .collect();
            [0.0, COVERAGE_SLACK, -COVERAGE_SLACK]
                .map(|grow| ShadowMap::rasterize(&into, map.width, map.height, grow))
        };
        let point_map = draws.iter().find_map(|d| d.point_shadow_map).map(maps_of);
        let shadow_map = draws.iter().find_map(|d| d.shadow_map).map(maps_of);
        let draws =
            draws
                .iter()
                .filter(|d| d.target == farol_core::Target::Screen)
                .map(|d| {
                    let u = &d.uniforms;
                    let model_view = u.mat4(UniformId::MODEL_VIEW);
                    // The projection, recovered from what the GPU gets: mvp · modelView⁻¹.
                    projection_inverse = (u.mat4(UniformId::MVP) * model_view.inverse()).inverse();
                    // Computed here, not read from the uniforms, to check core's normalMatrix too.
                    let normal_matrix = Mat3::from_mat4(model_view).inverse().transpose();
                    let b = &d.part.buffer;
                    let m = &d.part.material;
                    let texture = m.image().map(&mut flat);
                    let normal_map = m.normal_texture().map(|n| flat(n.as_ref()));
                    // Practice 9: a skinned draw's vertices through its
                    // bones first (core's skinning, from zero).
                    let skinned =
                        matches!(d.program, ProgramRef::Builtin(p) if p.skinned() == Some(true));
                    let vertices: Vec<(Vec3, Vec3, Vec3)> = b
                        .vertices()
                        .iter()
                        .enumerate()
                        .map(|(i, v)| {
                            let tangent = b.tangents().map_or(Vec3::ZERO, |t| t[i]);
                            match b.skin().filter(|_| skinned) {
                                Some(skin) => {
                                    let m = skin_matrix(&skin[i], &d.bones);
                                    let (p, n) = skin_by(&m, v.position, v.normal);
                                    (p, n, Mat3::from_mat4(m) * tangent)
                                }
                                None => (v.position, v.normal, tangent),
                            }
                        })
                        .collect();
                    let positions: Vec<Vec3> = vertices
                        .iter()
                        .map(|v| model_view.transform_point3(v.0))
                        .collect();
                    let centre =
                        positions.iter().copied().sum::<Vec3>() / positions.len().max(1) as f32;
                    let radius = positions
                        .iter()
                        .map(|p| p.distance(centre))
                        .fold(0.0f32, f32::max)
                        * 1.001
                        + 1e-6;
                    let shadow = (d.shadow_map.is_some() && u.int(UniformId::SHADOW_LIGHT) >= 0)
                        .then(|| DrawShadow {
                            matrix: u.mat4(UniformId::SHADOW_MATRIX),
                            light: u.int(UniformId::SHADOW_LIGHT) as usize,
                            bias: u.float(UniformId::SHADOW_BIAS),
                            slope_bias: u.float(UniformId::SHADOW_SLOPE_BIAS),
                            pcf: u.int(UniformId::SHADOW_PCF),
                        });
                    let point_shadow = (d.point_shadow_map.is_some()
                        && u.int(UniformId::POINT_SHADOW_LIGHT) >= 0)
                        .then(|| DrawPointShadow {
                            light: u.int(UniformId::POINT_SHADOW_LIGHT) as usize,
                            near: u.float(UniformId::POINT_SHADOW_NEAR),
                            far: u.float(UniformId::POINT_SHADOW_FAR),
                            bias: u.float(UniformId::POINT_SHADOW_BIAS),
                            pcf: u.int(UniformId::SHADOW_PCF),
                            eye_to_world: u.mat3(UniformId::EYE_TO_WORLD),
                        });
                    OracleDraw {
                        shadow,
                        point_shadow,
                        centre,
                        radius,
                        object: vertices.iter().map(|v| v.0).collect(),
                        tangents: vertices.iter().map(|v| normal_matrix * v.2).collect(),
                        cube: cube(m.texture()),
                        normal_map,
                        normal_scale: m.normal_scale(),
                        reflection: cube(m.reflect_texture()),
                        refraction: cube(m.refract_texture()),
                        eta: m.refract_coef(),
                        eye_to_world: u.mat3(UniformId::EYE_TO_WORLD),
                        sky: d.program == ProgramRef::Builtin(Builtin::Skybox),
                        positions,
                        normals: vertices
                            .iter()
                            .map(|v| (normal_matrix * v.1).normalize())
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
                        // A clustered draw's whole light buffer: the
                        // oracle sums every light, brute force.
                        lights: if d.light_buffer.is_empty() {
                            u.lights().collect()
                        } else {
                            d.light_buffer.clone()
                        },
                    }
                })
                .collect();
        Self {
            draws,
            projection_inverse,
            clear: to_rgba8(clear.extend(1.0)),
            width,
            height,
            shadow_map,
            point_map,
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
        // A depth-only draw that hid what came after it: the pixel keeps
        // the clear colour, and is claimed (an occluder that does not
        // occlude is a mistake too).
        let mut occluder: Option<(usize, f32, Vec3)> = None;
        let mut writers = Vec::new();
        let mut layers = 0;
        let mut ambiguous = false;
        let mut face = Vec3::ZERO;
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
                        occluder = Some((di, t, n.normalize_or_zero()));
                    }
                    continue;
                }
                let (src, unsure) = self.shade(d, tri, px, py, u, v);
                let src = src.clamp(Vec4::ZERO, Vec4::ONE);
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
                ambiguous = unsure;
                face = n.normalize_or_zero();
                layers += 1;
                if writers.last() != Some(&di) {
                    writers.push(di);
                }
            }
        }
        // No colour written but depth: the clear colour, under the occluder.
        let (draw, distance) = match (last, occluder) {
            (Some(l), _) => l,
            (None, Some((o, t, n))) => {
                face = n;
                (o, t)
            }
            (None, None) => return None,
        };
        Some(Hit {
            draw,
            distance,
            color,
            writers,
            layers,
            ambiguous,
            face,
        })
    }

    /// The formula's colour of draw `d`'s triangle `tri` at barycentric
    /// `(u, v)`, seen through pixel point `(px, py)`, and whether its shadow
    /// test is ambiguous ([`Hit::ambiguous`]).
    fn shade(&self, d: &OracleDraw, tri: &[u32], px: f32, py: f32, u: f32, v: f32) -> (Vec4, bool) {
        let w = 1.0 - u - v;
        let lerp3 = |attr: &[Vec3]| {
            attr[tri[0] as usize] * w + attr[tri[1] as usize] * u + attr[tri[2] as usize] * v
        };
        let uv = d.texcoords[tri[0] as usize] * w
            + d.texcoords[tri[1] as usize] * u
            + d.texcoords[tri[2] as usize] * v;
        let object = lerp3(&d.object);
        if d.sky {
            return (
                d.base * d.cube.as_ref().map_or(Vec4::ONE, |c| c.sample(object)),
                false,
            );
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
            let texel = sample(map).truncate();
            normal = normal_mapped(normal, lerp3(&d.tangents), texel, d.normal_scale);
        }
        let position = lerp3(&d.positions);
        let fragment = Fragment {
            position,
            normal,
            base_color: base,
        };
        let mut ambiguous = false;
        let shadow = match (d.shadow, &self.shadow_map) {
            (Some(s), Some(maps)) if !d.lights.is_empty() && s.light < d.lights.len() => {
                let l = d.lights[s.light].vector.truncate().normalize();
                let n_dot_l = normal.normalize().dot(l).max(0.0);
                let at = s.matrix * position.extend(1.0);
                let visibility_in = |map: &ShadowMap, m: Vec4| {
                    shadow_visibility(
                        m,
                        n_dot_l,
                        s.bias,
                        s.slope_bias,
                        s.pcf,
                        map.size(),
                        |x, y| map.texel(x, y),
                    )
                };
                let map = &maps[0];
                let visibility = |m: Vec4| visibility_in(map, m);
                let seen = visibility(at);
                let coverage = maps[1..]
                    .iter()
                    .any(|other| visibility_in(other, at) != seen);
                let (w, h) = map.size();
                let (ex, ey) = (0.05 * at.w / w as f32, 0.05 * at.w / h as f32);
                let ez = 2e-6 * at.w;
                ambiguous = [
                    Vec4::new(ex, 0.0, 0.0, 0.0),
                    Vec4::new(-ex, 0.0, 0.0, 0.0),
                    Vec4::new(0.0, ey, 0.0, 0.0),
                    Vec4::new(0.0, -ey, 0.0, 0.0),
                    Vec4::new(0.0, 0.0, ez, 0.0),
                    Vec4::new(0.0, 0.0, -ez, 0.0),
                ]
                .iter()
                .any(|e| visibility(at + *e) != seen)
                    || coverage;
                Some((s.light, seen))
            }
            _ => None,
        };
        let point = match (d.point_shadow, &self.point_map) {
            (Some(s), Some(maps)) if s.light < d.lights.len() => {
                let to = s.eye_to_world * (position - d.lights[s.light].vector.truncate());
                let visibility_in = |map: &ShadowMap, d: Vec3| {
                    point_shadow_visibility(
                        d,
                        s.near,
                        s.far,
                        s.bias,
                        s.pcf,
                        map.size().1,
                        |x, y| map.texel(x, y),
                    )
                };
                let seen = visibility_in(&maps[0], to);
                // 1/20 texel across the face, and 2·10⁻⁶ of the distance.
                let e = 0.1 * to.abs().max_element() / maps[0].size().1 as f32;
                let moved = [Vec3::X, Vec3::Y, Vec3::Z]
                    .iter()
                    .flat_map(|axis| [*axis * e, -*axis * e])
                    .chain([to * 2e-6, -to * 2e-6])
                    .any(|step| visibility_in(&maps[0], to + step) != seen);
                ambiguous |= moved || maps[1..].iter().any(|m| visibility_in(m, to) != seen);
                Some((s.light, seen))
            }
            _ => None,
        };
        let shadows: Vec<(usize, f32)> = shadow.into_iter().chain(point).collect();
        let lit = shade_shadowed(&fragment, d.shininess, d.ambient, &d.lights, &shadows);
        let (i, n) = (position.normalize(), normal.normalize());
        let reflection = d
            .reflection
            .as_ref()
            .map(|c| c.sample(d.eye_to_world * reflect(i, n)));
        let refraction = d.refraction.as_ref().and_then(|c| {
            let r = refract(i, n, d.eta);
            (r != Vec3::ZERO).then(|| c.sample(d.eye_to_world * r))
        });
        (environment(lit, reflection, refraction), ambiguous)
    }

    /// The hit at pixel `(x, y)` when it and its eight neighbours one pixel
    /// away were written by the same draws, the last at a similar distance
    /// and on faces within 30° of its own: away from silhouettes and
    /// creases, where rasterization coverage and the oracle agree, and its
    /// shadow test is not ambiguous. `None` elsewhere.
    pub fn interior_hit(&self, x: u32, y: u32) -> Option<Hit> {
        let centre = self.pixel(x, y).filter(|h| !h.ambiguous)?;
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
            // A crease of more than 30° within a draw is an edge.
            if n.writers != centre.writers
                || (n.distance - centre.distance).abs() > 0.1 * centre.distance
                || n.face.dot(centre.face) < 0.866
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
