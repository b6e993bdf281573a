//! The end-to-end oracle: the expected image of a scene file computed from
//! what the file states, sharing nothing with the engine's transform path.
//!
//! [`crate::probe::Oracle`] reads modelView, MVP and the eye-space lights from
//! the uniform block core wrote, so it proves shader = `shade(uniforms)`; this
//! one proves the uniforms right as well. From the scene file's own numbers —
//! each model's position, Euler angles and scale, the camera's position and
//! orientation (or its framing of the models), the lights in world space — it
//! builds every matrix in f64 here, puts the triangles and lights in eye
//! space, casts a ray through each pixel centre, and shades the nearest hit
//! with the independent f64 formula ([`crate::formula64`]). Only the mesh
//! files' contents (the loader's output) and the texture sampler are shared
//! with the engine.
//!
//! Scenes are taken at time 0 (orbits not advanced), with their one camera
//! over the whole image.

use std::path::Path;

use farol_core::glam::Vec2;
use farol_scene::{LightKindSection, SceneFile};

use crate::formula64::{Light64, V3, V4, rgba8, shade64};

type M4 = [[f64; 4]; 4]; // column-major: m[column][row]

fn mul(a: &M4, b: &M4) -> M4 {
    let mut m = [[0.0; 4]; 4];
    for (c, col) in m.iter_mut().enumerate() {
        for (r, v) in col.iter_mut().enumerate() {
            *v = (0..4).map(|k| a[k][r] * b[c][k]).sum();
        }
    }
    m
}

fn point(m: &M4, p: V3) -> V3 {
    std::array::from_fn(|r| m[0][r] * p[0] + m[1][r] * p[1] + m[2][r] * p[2] + m[3][r])
}

fn vector(m: &M4, v: V3) -> V3 {
    std::array::from_fn(|r| m[0][r] * v[0] + m[1][r] * v[1] + m[2][r] * v[2])
}

fn translation(t: V3) -> M4 {
    [
        [1.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [t[0], t[1], t[2], 1.0],
    ]
}

fn scale(s: V3) -> M4 {
    [
        [s[0], 0.0, 0.0, 0.0],
        [0.0, s[1], 0.0, 0.0],
        [0.0, 0.0, s[2], 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

/// Rotation of `degrees` about axis 0 (X), 1 (Y) or 2 (Z), right-handed.
fn rotation(axis: usize, degrees: f64) -> M4 {
    let (s, c) = degrees.to_radians().sin_cos();
    let (i, j) = ((axis + 1) % 3, (axis + 2) % 3);
    let mut m = scale([1.0; 3]);
    m[i][i] = c;
    m[i][j] = s;
    m[j][i] = -s;
    m[j][j] = c;
    m
}

/// Euler angles in degrees applied X first, then Y, then Z: `Rz · Ry · Rx`
/// (glm's `quat(vec3)`, the course's convention).
fn euler(e: [f32; 3]) -> M4 {
    let e = e.map(f64::from);
    mul(
        &rotation(2, e[2]),
        &mul(&rotation(1, e[1]), &rotation(0, e[0])),
    )
}

fn d3(v: [f32; 3]) -> V3 {
    v.map(f64::from)
}

fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn normalize(a: V3) -> V3 {
    let l = dot(a, a).sqrt();
    a.map(|v| v / l)
}

/// The inverse of a rigid transform `[R | t]`: `[Rᵀ | −Rᵀ t]`.
fn rigid_inverse(m: &M4) -> M4 {
    let mut inv = scale([1.0; 3]);
    for c in 0..3 {
        for r in 0..3 {
            inv[c][r] = m[r][c];
        }
    }
    let t = [m[3][0], m[3][1], m[3][2]];
    let back = vector(&inv, t);
    inv[3] = [-back[0], -back[1], -back[2], 1.0];
    inv
}

/// The normal matrix of `m`: the transpose of the inverse of its upper 3 × 3,
/// by cofactors (any scale up to a constant factor; normals are renormalized).
fn normal_matrix(m: &M4) -> [V3; 3] {
    let a = |c: usize, r: usize| m[c][r];
    // Columns of the cofactor matrix of the upper 3 × 3 (= det · inverseᵀ).
    let col = |c: usize| {
        let (c1, c2) = ((c + 1) % 3, (c + 2) % 3);
        std::array::from_fn(|r| {
            let (r1, r2) = ((r + 1) % 3, (r + 2) % 3);
            a(c1, r1) * a(c2, r2) - a(c1, r2) * a(c2, r1)
        })
    };
    [col(0), col(1), col(2)]
}

struct Triangle {
    eye: [V3; 3],
    normals: [V3; 3],
    uv: [Vec2; 3],
    draw: usize,
}

struct Draw {
    culling: bool,
    lighting: bool,
    color: V4,
    shininess: f64,
    texture: Option<farol_reference::Texture2D>,
}

/// A scene file's expected image, computed from the file alone.
pub struct SceneOracle {
    triangles: Vec<Triangle>,
    draws: Vec<Draw>,
    lights: Vec<Light64>,
    ambient: V3,
    /// tan(fov/2) · aspect and tan(fov/2).
    half_extent: (f64, f64),
    near: f64,
    far: f64,
    width: u32,
    height: u32,
}

impl SceneOracle {
    /// Reads `file` and computes everything from its statements (orbits at
    /// time 0, where they have not moved anything yet).
    pub fn new(file: &Path) -> Result<Self, String> {
        let scene = SceneFile::load(file).map_err(|e| e.to_string())?;
        let base = file.parent().unwrap_or(Path::new(""));
        let [width, height] = scene.render.size;
        let aspect = f64::from(width) / f64::from(height);
        let c = &scene.camera;
        let half_v = (f64::from(c.fov_y) / 2.0).to_radians();
        let half_extent = (half_v.tan() * aspect, half_v.tan());

        // Models: the file's meshes, their transforms built here.
        let mut models = Vec::new();
        for m in &scene.model {
            let mesh = farol_mesh_xml::load(&base.join(&m.mesh)).map_err(|e| e.to_string())?;
            let model = mul(
                &translation(d3(m.position)),
                &mul(&euler(m.euler), &scale(d3(m.scale))),
            );
            let mut mesh = mesh;
            for part in &mut mesh.parts {
                // The file's material states (colour and shininess are read
                // from the model's own keys below).
                if let Some(c) = m.culling {
                    part.material.set_culling(c);
                }
                if let Some(l) = m.lighting {
                    part.material.set_lighting(l);
                }
            }
            models.push((mesh, model, m.color, m.shininess));
        }

        // The camera: its rotation from the file, its position from the file
        // or from framing the models' bounds.
        let mut position = d3(c.position);
        let rotation = match (c.euler, c.look_at) {
            (_, Some(target)) => {
                let forward = normalize(sub(d3(target), position));
                let up = if cross(forward, [0.0, 1.0, 0.0]) == [0.0; 3] {
                    [0.0, 0.0, 1.0]
                } else {
                    [0.0, 1.0, 0.0]
                };
                // The camera looks down its −Z: z = −forward.
                let z = forward.map(|v| -v);
                let x = normalize(cross(up, z));
                let y = cross(z, x);
                let mut r = scale([1.0; 3]);
                r[0][..3].copy_from_slice(&x);
                r[1][..3].copy_from_slice(&y);
                r[2][..3].copy_from_slice(&z);
                r
            }
            (Some(e), None) => euler(e),
            (None, None) => scale([1.0; 3]),
        };
        if c.fit {
            let (mut lo, mut hi) = ([f64::MAX; 3], [f64::MIN; 3]);
            for (mesh, model, ..) in &models {
                let Some((mlo, mhi)) = mesh.bounds() else {
                    continue;
                };
                for corner in 0..8 {
                    let pick = |bit: usize, a: f32, b: f32| {
                        f64::from(if corner & bit == 0 { a } else { b })
                    };
                    let p = point(
                        model,
                        [
                            pick(1, mlo.x, mhi.x),
                            pick(2, mlo.y, mhi.y),
                            pick(4, mlo.z, mhi.z),
                        ],
                    );
                    for k in 0..3 {
                        lo[k] = lo[k].min(p[k]);
                        hi[k] = hi[k].max(p[k]);
                    }
                }
            }
            if lo[0] <= hi[0] {
                let centre: V3 = std::array::from_fn(|k| 0.5 * (lo[k] + hi[k]));
                let radius = (0.5 * dot(sub(hi, lo), sub(hi, lo)).sqrt()).max(1e-6);
                // The bounding sphere fits the narrower half-angle, 10 % margin.
                let half_h = half_extent.0.atan();
                let distance = 1.1 * radius / half_v.min(half_h).sin();
                let back = vector(&rotation, [0.0, 0.0, distance]);
                position = std::array::from_fn(|k| centre[k] + back[k]);
            }
        }
        let view = rigid_inverse(&mul(&translation(position), &rotation));

        let mut draws = Vec::new();
        let mut triangles = Vec::new();
        for (mesh, model, color, shininess) in &models {
            let model_view = mul(&view, model);
            let nm = normal_matrix(&model_view);
            for part in &mesh.parts {
                let m = &part.material;
                let draw = draws.len();
                let texture = match m.image() {
                    Some(p) => {
                        Some(farol_reference::Texture2D::load(p).map_err(|e| e.to_string())?)
                    }
                    None => None,
                };
                draws.push(Draw {
                    culling: m.culling(),
                    lighting: m.lighting(),
                    color: color
                        .map_or_else(|| m.color().to_array(), |c| c)
                        .map(f64::from),
                    shininess: f64::from(shininess.map_or(m.shininess(), |s| s as u8)),
                    texture,
                });
                let v = part.buffer.vertices();
                for tri in part.buffer.indices().chunks_exact(3) {
                    let at = |k: usize| &v[tri[k] as usize];
                    triangles.push(Triangle {
                        eye: std::array::from_fn(|k| {
                            point(&model_view, d3(at(k).position.to_array()))
                        }),
                        normals: std::array::from_fn(|k| {
                            let n = d3(at(k).normal.to_array());
                            normalize(std::array::from_fn(|r| {
                                nm[0][r] * n[0] + nm[1][r] * n[1] + nm[2][r] * n[2]
                            }))
                        }),
                        uv: std::array::from_fn(|k| at(k).texcoord),
                        draw,
                    });
                }
            }
        }
        let mut lights = Vec::new();
        for l in &scene.light {
            let direction = d3(l.direction.unwrap_or([0.0, 0.0, 1.0]));
            let (v, w) = match l.kind {
                LightKindSection::Directional => (vector(&view, direction), 0.0),
                LightKindSection::Point | LightKindSection::Spot => {
                    (point(&view, d3(l.position.unwrap_or_default())), 1.0)
                }
            };
            let mut light = Light64::new(
                [v[0], v[1], v[2], w],
                d3(l.color),
                f64::from(l.linear_attenuation),
            );
            if l.kind != LightKindSection::Directional {
                light.range = l.range.map(f64::from);
            }
            if l.kind == LightKindSection::Spot {
                let a = vector(&view, direction);
                let len = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
                let cos = |deg: f32| f64::from(deg).to_radians().cos().max(0.0);
                light.spot = Some((
                    [a[0] / len, a[1] / len, a[2] / len],
                    cos(l.outer_angle.unwrap_or(30.0)),
                    cos(l.inner_angle.unwrap_or(15.0)),
                ));
            }
            lights.push(light);
        }
        Ok(Self {
            triangles,
            draws,
            lights,
            ambient: d3(scene.world.ambient),
            half_extent,
            near: f64::from(c.near),
            far: f64::from(c.far),
            width,
            height,
        })
    }

    /// `(draw, eye-space depth, colour)` of the nearest surface along the ray
    /// through `(px, py)` (pixel units, top-left origin).
    /// The eye-space direction through `(px, py)`, scaled so that its depth
    /// along −Z is 1 (the ray parameter is then the depth).
    fn direction(&self, px: f64, py: f64) -> V3 {
        let x = (2.0 * px / f64::from(self.width) - 1.0) * self.half_extent.0;
        let y = (1.0 - 2.0 * py / f64::from(self.height)) * self.half_extent.1;
        [x, y, -1.0]
    }

    fn trace(&self, px: f64, py: f64) -> Option<(usize, f64, V4)> {
        let dir = self.direction(px, py);
        let mut best: Option<(f64, &Triangle, f64, f64)> = None;
        for t in &self.triangles {
            let [a, b, c] = t.eye;
            let n = cross(sub(b, a), sub(c, a));
            if self.draws[t.draw].culling && dot(n, a) >= 0.0 {
                continue; // a back face, seen from the eye at the origin
            }
            // Möller–Trumbore from the origin.
            let (e1, e2) = (sub(b, a), sub(c, a));
            let p = cross(dir, e2);
            let det = dot(e1, p);
            if det.abs() < 1e-15 {
                continue;
            }
            let s = a.map(|v| -v);
            let u = dot(s, p) / det;
            let q = cross(s, e1);
            let v = dot(dir, q) / det;
            if !(0.0..=1.0).contains(&u) || v < 0.0 || u + v > 1.0 {
                continue;
            }
            let depth = dot(e2, q) / det;
            if depth < self.near || depth > self.far {
                continue;
            }
            if best.is_none_or(|(d, ..)| depth < d) {
                best = Some((depth, t, u, v));
            }
        }
        let (depth, t, u, v) = best?;
        let w = 1.0 - u - v;
        let lerp =
            |a: [V3; 3]| -> V3 { std::array::from_fn(|k| a[0][k] * w + a[1][k] * u + a[2][k] * v) };
        let draw = &self.draws[t.draw];
        let uv_of = |u: f64, v: f64| {
            t.uv[0] * (1.0 - u - v) as f32 + t.uv[1] * u as f32 + t.uv[2] * v as f32
        };
        let uv = uv_of(u, v);
        let mut base = draw.color;
        if let Some(tex) = &draw.texture {
            // The level of detail: where the rays one pixel right and one
            // pixel down meet this triangle's plane.
            let on_plane = |px: f64, py: f64| {
                let dir = self.direction(px, py);
                let (e1, e2) = (sub(t.eye[1], t.eye[0]), sub(t.eye[2], t.eye[0]));
                let p = cross(dir, e2);
                let det = dot(e1, p);
                let s = t.eye[0].map(|x| -x);
                let q = cross(s, e1);
                (det.abs() > 1e-15).then(|| uv_of(dot(s, p) / det, dot(dir, q) / det))
            };
            let lod = match (on_plane(px + 1.0, py), on_plane(px, py + 1.0)) {
                (Some(r), Some(d)) => tex.lod(r - uv, d - uv),
                _ => 0.0,
            };
            let texel = tex.sample_lod(uv, lod).to_array();
            for k in 0..4 {
                base[k] *= f64::from(texel[k]);
            }
        }
        // Unlit: the formula without lights, the base colour.
        let lights = if draw.lighting { &self.lights[..] } else { &[] };
        let color = shade64(
            lerp(t.eye),
            lerp(t.normals),
            base,
            draw.shininess,
            self.ambient,
            lights,
        );
        Some((t.draw, depth, color))
    }

    /// The expected image, row by row: `Some(rgba8)` for a pixel that and
    /// whose eight neighbours (their centres one pixel away) see the same
    /// draw at similar depths — away from silhouettes, where rasterization
    /// coverage and a ray agree — `None` elsewhere.
    pub fn expected(&self) -> Vec<Option<[u8; 4]>> {
        let (w, h) = (self.width as i64, self.height as i64);
        // One ray per pixel centre, with a border of one pixel around.
        let grid: Vec<Option<(usize, f64, V4)>> = (-1..=h)
            .flat_map(|y| (-1..=w).map(move |x| (x, y)))
            .map(|(x, y)| self.trace(x as f64 + 0.5, y as f64 + 0.5))
            .collect();
        let at = |x: i64, y: i64| grid[((y + 1) * (w + 2) + x + 1) as usize];
        (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .map(|(x, y)| {
                let (draw, depth, color) = at(x, y)?;
                for dy in -1..=1 {
                    for dx in -1..=1 {
                        let (d, z, _) = at(x + dx, y + dy)?;
                        if d != draw || (z - depth).abs() > 0.1 * depth {
                            return None;
                        }
                    }
                }
                Some(rgba8(color))
            })
            .collect()
    }
}
