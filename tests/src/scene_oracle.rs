//! The end-to-end oracle: the expected image of a scene file computed from
//! what the file states, sharing nothing with the engine's transform path.
//!
//! [`crate::probe::Oracle`] reads modelView, MVP and the eye-space lights from
//! the uniform block core wrote, so it proves shader = `shade(uniforms)`; this
//! one proves the uniforms right as well. From the scene file's own numbers —
//! each model's position, Euler angles and scale, the camera's position and
//! orientation (or its framing of the models), the lights in world space — it
//! builds every matrix in f64 here, puts the triangles and lights in eye
//! space and casts a ray through each pixel centre. Every surface the ray
//! meets is then drawn as a GPU draws it: the parts in the frame's order
//! (the opaque ones in the file's order, then the transparent ones, by the
//! course's rule, far to near by their centres), each triangle in index
//! order, with the depth test, the part's depth writes, its colour writes
//! and its blend mode, into an RGBA8 pixel cleared to the file's colour and
//! rounded to 8 bits after each layer. Each fragment is shaded with the
//! independent f64 formula ([`crate::formula64`]) and textured by the
//! oracle's own sampler ([`crate::texture64`]). Only the files' contents
//! are shared with the engine: the scene and mesh loaders' output (with
//! the tangents the mesh loader generates), the model's material keys
//! applied by the scene loader, and the images' decoding.
//!
//! Scenes are taken at time 0 (orbits not advanced), with their one camera
//! over the whole image. A skeleton is posed from the mesh file's keys by
//! the oracle's own key rule, slerp and hierarchy, and skinned from zero.
//! Practice 8's directional shadow map is rasterized by the oracle from the
//! casters and looked up as the course does (`ShadowMap64`), and the
//! point light's cube cast by rays from the light (`ShadowCube64`).
//! Practice 7's sky box, cube maps (reflection, refraction) and normal
//! maps are sampled by the oracle's own samplers; the normal map's frame
//! takes the loader's MikkTSpace tangents. Practice 6's emitters: each
//! particle's position, size, colour and spin are taken from the engine's
//! simulation (seeded, advanced to the time by the scene loader); the
//! oracle builds the camera-facing quads, orders them far to near and
//! blends them itself. [`SceneOracle::at`] refuses, naming it, what it does
//! not model (billboards, render targets).

use std::path::Path;

use farol_core::glam::Vec2;
use farol_scene::{LightKindSection, SceneFile};

use crate::formula64::{Light64, V3, V4, rgba8, shade64};
use crate::texture64::{Cube64, Texture64};

/// A 4 × 4 matrix in f64, column-major: `m[column][row]`.
pub type M4 = [[f64; 4]; 4];

/// `a · b`.
pub fn mul(a: &M4, b: &M4) -> M4 {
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

fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// An orbit's turn after `time` seconds: `degrees_per_second · time` about
/// its axis (unit length; +Y if it has none), right-handed (Rodrigues).
fn orbit_turn(o: &farol_scene::OrbitSection, time: f64) -> M4 {
    let axis = d3(o.axis);
    let len = dot(axis, axis).sqrt();
    let a = if len > 0.0 {
        axis.map(|v| v / len)
    } else {
        [0.0, 1.0, 0.0]
    };
    let (s, c) = (f64::from(o.degrees_per_second) * time)
        .to_radians()
        .sin_cos();
    let mut m = scale([1.0; 3]);
    for col in 0..3 {
        for row in 0..3 {
            // c·I + s·[a]× + (1 − c)·a aᵀ, entry (row, col).
            let cross = match (row, col) {
                (1, 0) => a[2],
                (2, 0) => -a[1],
                (0, 1) => -a[2],
                (2, 1) => a[0],
                (0, 2) => a[1],
                (1, 2) => -a[0],
                _ => 0.0,
            };
            let identity = if row == col { c } else { 0.0 };
            m[col][row] = identity + s * cross + (1.0 - c) * a[row] * a[col];
        }
    }
    m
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

/// A quaternion in f64: x, y, z, w.
pub type Quat64 = [f64; 4];

/// The course's key rule on one track: the first key at or after `frame`;
/// exactly it when on it or when it is the first; else the mix of the key
/// before and it by the fraction of the way; past the last key, the last;
/// no keys, `none`.
fn key_at<T: Copy>(keys: &[(f64, T)], frame: f64, none: T, mix: impl Fn(T, T, f64) -> T) -> T {
    let Some(at) = keys.iter().position(|k| k.0 >= frame) else {
        return keys.last().map_or(none, |k| k.1);
    };
    if keys[at].0 == frame || at == 0 {
        return keys[at].1;
    }
    let (a, b) = (keys[at - 1], keys[at]);
    mix(a.1, b.1, (frame - a.0) / (b.0 - a.0))
}

fn lerp3(a: V3, b: V3, t: f64) -> V3 {
    std::array::from_fn(|k| a[k] + (b[k] - a[k]) * t)
}

/// The short-arc spherical interpolation, unit quaternions in and out.
pub fn slerp(a: Quat64, b: Quat64, t: f64) -> Quat64 {
    let mut d: f64 = (0..4).map(|k| a[k] * b[k]).sum();
    let b = if d < 0.0 {
        d = -d;
        b.map(|v| -v)
    } else {
        b
    };
    let (wa, wb) = if d > 1.0 - 1e-12 {
        (1.0 - t, t)
    } else {
        let theta = d.acos();
        let s = theta.sin();
        (((1.0 - t) * theta).sin() / s, (t * theta).sin() / s)
    };
    let q: Quat64 = std::array::from_fn(|k| wa * a[k] + wb * b[k]);
    let len = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    q.map(|v| v / len)
}

/// `T · R · S` for a bone's translation, rotation and scale.
pub fn trs(t: V3, q: Quat64, s: V3) -> M4 {
    let [x, y, z, w] = q;
    let r = [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y + w * z),
            2.0 * (x * z - w * y),
        ],
        [
            2.0 * (x * y - w * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z + w * x),
        ],
        [
            2.0 * (x * z + w * y),
            2.0 * (y * z - w * x),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ];
    let mut m = translation(t);
    for c in 0..3 {
        for row in 0..3 {
            m[c][row] = r[c][row] * s[c];
        }
    }
    m
}

/// Each bone's final matrix at `frame`, from the mesh file's keys:
/// `global = global_parent · T·R·S`, `final = global · inverse_pose`.
fn posed(skeleton: &farol_core::Skeleton, frame: f64) -> Vec<M4> {
    let m4 = |m: &farol_core::glam::Mat4| -> M4 { m.to_cols_array_2d().map(|c| c.map(f64::from)) };
    let mut globals: Vec<M4> = Vec::with_capacity(skeleton.bones.len());
    for bone in &skeleton.bones {
        let keys3 = |keys: &[farol_core::Keyframe<farol_core::glam::Vec3>]| -> Vec<(f64, V3)> {
            keys.iter()
                .map(|k| (f64::from(k.frame), d3(k.value.to_array())))
                .collect()
        };
        let rotations: Vec<(f64, Quat64)> = bone
            .rotations
            .iter()
            .map(|k| (f64::from(k.frame), k.value.to_array().map(f64::from)))
            .collect();
        let t = key_at(&keys3(&bone.positions), frame, [0.0; 3], lerp3);
        let q = key_at(&rotations, frame, [0.0, 0.0, 0.0, 1.0], slerp);
        let s = key_at(&keys3(&bone.scales), frame, [1.0; 3], lerp3);
        let local = trs(t, q, s);
        let parent = bone
            .parent
            .as_ref()
            .and_then(|name| skeleton.bones.iter().position(|b| &b.name == name))
            .and_then(|p| globals.get(p));
        let global = match parent {
            Some(g) => mul(g, &local),
            None => local,
        };
        globals.push(global);
    }
    globals
        .iter()
        .zip(&skeleton.bones)
        .map(|(g, b)| mul(g, &m4(&b.inverse_pose)))
        .collect()
}

/// Linear blend skinning from zero: `S = Σ wᵢ · finalᵢ` over the vertex's
/// bones (none: the identity), the position `S · p`, the normal by the
/// inverse transpose of `S`'s upper 3 × 3.
/// The tangent by `S`'s upper 3 × 3, as the vertex stage turns it.
fn skin_vertex(bones: &[M4], skin: &farol_core::VertexSkin, p: V3, n: V3, t: V3) -> (V3, V3, V3) {
    let mut s = [[0.0; 4]; 4];
    let mut bound = false;
    for (&index, &weight) in skin.indices.iter().zip(&skin.weights) {
        let Some(b) = usize::try_from(index).ok().and_then(|i| bones.get(i)) else {
            continue;
        };
        bound = true;
        for c in 0..4 {
            for r in 0..4 {
                s[c][r] += f64::from(weight) * b[c][r];
            }
        }
    }
    if !bound {
        return (p, n, t);
    }
    let cof = normal_matrix(&s);
    let det = dot([s[0][0], s[0][1], s[0][2]], cof[0]);
    let n = std::array::from_fn(|r| (cof[0][r] * n[0] + cof[1][r] * n[1] + cof[2][r] * n[2]) / det);
    (point(&s, p), n, vector(&s, t))
}

/// Practice 8's shadow map of the first directional light, the oracle's
/// own: the course's depth camera (at `normalize(direction) · far / 2`,
/// looking at the origin, Y up, or Z up when the light is straight above or
/// below; `glm::ortho` of the file's box), every shadow-casting part's
/// triangles rasterized into it at texel centres, nearest depth kept.
struct ShadowMap64 {
    size: usize,
    /// Window depths, row 0 at the bottom; 1 where nothing was drawn.
    depth: Vec<f64>,
    /// World space to the map's `(s, t, depth)`: `bias · ortho · view`.
    world_to_map: M4,
    /// The light's index among the file's lights.
    light: usize,
    bias: f64,
    slope_bias: f64,
    pcf: i64,
}

/// A shadow caster's triangle in world space, with its part's culling and,
/// for a part with an alpha mask, what cuts it.
struct Caster {
    tri: [V3; 3],
    culls: bool,
    mask: Option<CasterMask>,
}

/// A masked caster's cut: its texture coordinates, the alpha of its
/// colour (the material's times the vertex's), its cut-off and its draw
/// (whose texture it reads).
struct CasterMask {
    uv: [[f64; 2]; 3],
    alpha: f64,
    cutoff: f64,
    draw: usize,
}

impl CasterMask {
    /// Whether the point at barycentrics `w` is cut: its alpha, the
    /// colour's times the texture's there (at the level of detail of the
    /// steps to the barycentrics `next` of the next texels right and up),
    /// below the cut-off, as the masked depth-only program cuts.
    fn cuts(&self, draws: &[Draw], w: [f64; 3], next: Option<([f64; 3], [f64; 3])>) -> bool {
        let uv_at = |w: [f64; 3]| -> [f64; 2] {
            [0, 1].map(|k| w[0] * self.uv[0][k] + w[1] * self.uv[1][k] + w[2] * self.uv[2][k])
        };
        let uv = uv_at(w);
        let mut alpha = self.alpha;
        if let Some(tex) = &draws[self.draw].texture {
            let lod = next.map_or(0.0, |(a, b)| {
                let (ua, ub) = (uv_at(a), uv_at(b));
                tex.lod(
                    [ua[0] - uv[0], ua[1] - uv[1]],
                    [ub[0] - uv[0], ub[1] - uv[1]],
                )
            });
            alpha *= tex.sample(uv, lod)[3];
        }
        alpha < self.cutoff
    }
}

/// A depth jump between neighbouring texels bigger than this marks a
/// caster's silhouette in the map, where rasterizers' coverage differs.
const SILHOUETTE: f64 = 2e-3;

impl ShadowMap64 {
    /// The depth camera's view for a light toward `direction`.
    fn light_view(direction: V3, far: f64) -> M4 {
        let d = normalize(direction);
        let eye = d.map(|v| v * far * 0.5);
        let up = if d[1].abs() > 0.999 {
            [0.0, 0.0, 1.0]
        } else {
            [0.0, 1.0, 0.0]
        };
        // look_at: forward f toward the origin, side s, up u; rows s, u, −f.
        let f = normalize(eye.map(|v| -v));
        let side = normalize(cross(f, up));
        let u = cross(side, f);
        let mut m = scale([1.0; 3]);
        for c in 0..3 {
            m[c][0] = side[c];
            m[c][1] = u[c];
            m[c][2] = -f[c];
        }
        m[3] = [-dot(side, eye), -dot(u, eye), dot(f, eye), 1.0];
        m
    }

    /// `glm::ortho(l, r, b, t, n, f)`, then `x, y, z ↦ (x + 1) / 2` (the
    /// course's bias matrix).
    fn biased_ortho([l, r, b, t, n, f]: [f64; 6]) -> M4 {
        let mut m = scale([
            0.5 * 2.0 / (r - l),
            0.5 * 2.0 / (t - b),
            0.5 * -2.0 / (f - n),
        ]);
        m[3] = [
            0.5 * -(r + l) / (r - l) + 0.5,
            0.5 * -(t + b) / (t - b) + 0.5,
            0.5 * -(f + n) / (f - n) + 0.5,
            1.0,
        ];
        m
    }

    /// Rasterizes `casters` (world-space triangles, each with its part's
    /// culling) at the texel centres: a texel takes the nearest depth in
    /// `[0, 1]` of the front faces (counter-clockwise in the map) and of
    /// the back faces of parts that do not cull, a masked part's where its
    /// mask does not cut.
    fn rasterize(&mut self, casters: &[Caster], draws: &[Draw]) {
        let n = self.size as f64;
        for Caster { tri, culls, mask } in casters {
            let m = tri.map(|p| point(&self.world_to_map, p));
            let [a, b, c] = m.map(|p| [p[0] * n, p[1] * n, p[2]]);
            let area = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]);
            if area == 0.0 || (*culls && area < 0.0) {
                continue;
            }
            let lo = |k: usize| a[k].min(b[k]).min(c[k]);
            let hi = |k: usize| a[k].max(b[k]).max(c[k]);
            let range = |k: usize| {
                let first = ((lo(k) - 0.5).ceil().max(0.0)) as usize;
                let last = ((hi(k) - 0.5).floor().min(n - 1.0)).max(-1.0);
                first..(last + 1.0).max(0.0) as usize
            };
            for j in range(1) {
                for i in range(0) {
                    let (x, y) = (i as f64 + 0.5, j as f64 + 0.5);
                    let edge =
                        |p: V3, q: V3| (q[0] - p[0]) * (y - p[1]) - (x - p[0]) * (q[1] - p[1]);
                    let (wa, wb, wc) = (edge(b, c) / area, edge(c, a) / area, edge(a, b) / area);
                    if wa < 0.0 || wb < 0.0 || wc < 0.0 {
                        continue;
                    }
                    let z = wa * a[2] + wb * b[2] + wc * c[2];
                    let at = j * self.size + i;
                    if !((0.0..=1.0).contains(&z) && z < self.depth[at]) {
                        continue;
                    }
                    if let Some(mask) = mask {
                        // Barycentrics are affine in the map: one texel on.
                        let step = |dx: f64, dy: f64| {
                            let (x, y) = (x + dx, y + dy);
                            let e = |p: V3, q: V3| {
                                (q[0] - p[0]) * (y - p[1]) - (x - p[0]) * (q[1] - p[1])
                            };
                            [e(b, c) / area, e(c, a) / area, e(a, b) / area]
                        };
                        if mask.cuts(draws, [wa, wb, wc], Some((step(1.0, 0.0), step(0.0, 1.0)))) {
                            continue;
                        }
                    }
                    self.depth[at] = z;
                }
            }
        }
    }

    /// The share of the taps around world point `world` that see the
    /// light, with the course's bias plus the slope bias for `n_dot_l`,
    /// and whether a tap is too close to call: its texel ambiguous (the
    /// point near a texel's border), its depth a hair from the compare, or
    /// on a caster's silhouette.
    fn visibility(&self, world: V3, n_dot_l: f64) -> (f64, bool) {
        let c = point(&self.world_to_map, world);
        if !((0.0..=1.0).contains(&c[0]) && (0.0..=1.0).contains(&c[1]) && c[2] <= 1.0) {
            return (1.0, false); // outside the map: lit
        }
        let b = self.bias
            + self.slope_bias * ((1.0 - n_dot_l * n_dot_l).max(0.0).sqrt() / n_dot_l.max(0.1));
        let n = self.size as i64;
        let (sx, sy) = (c[0] * n as f64, c[1] * n as f64);
        let near_border = |v: f64| (v - v.round()).abs() < 0.02;
        let mut uncertain = near_border(sx) || near_border(sy);
        let (tx, ty) = (sx.floor() as i64, sy.floor() as i64);
        let depth =
            |i: i64, j: i64| self.depth[(j.clamp(0, n - 1) * n + i.clamp(0, n - 1)) as usize];
        let mut lit = 0.0;
        for j in -self.pcf..=self.pcf {
            for i in -self.pcf..=self.pcf {
                let (x, y) = ((tx + i).clamp(0, n - 1), (ty + j).clamp(0, n - 1));
                let stored = depth(x, y);
                if stored >= c[2] - b {
                    lit += 1.0;
                }
                uncertain |= (stored - (c[2] - b)).abs() < 1e-4;
                for (dx, dy) in [(-1, 0), (1, 0), (0, -1), (0, 1)] {
                    uncertain |= (depth(x + dx, y + dy) - stored).abs() > SILHOUETTE;
                }
            }
        }
        let taps = (2 * self.pcf + 1) as f64;
        (lit / (taps * taps), uncertain)
    }
}

/// The point light's shadow cube, the oracle's own: six square faces in
/// OpenGL's cube-map orientations, each texel holding the distance along
/// its face's axis to the nearest caster the ray from the light through
/// the texel's centre meets (within the cube's near and far; front faces,
/// seen from the light, unless the part does not cull).
struct ShadowCube64 {
    size: usize,
    /// Per face, row 0 at the bottom: the depth along the face's axis,
    /// `f64::INFINITY` where nothing is.
    depth: Vec<f64>,
    position: V3,
    /// The light's index among the file's lights.
    light: usize,
    near: f64,
    far: f64,
    bias: f64,
    pcf: i64,
}

/// The cube faces in layer order (+X, −X, +Y, −Y, +Z, −Z): each face's
/// axis (forward) and up, OpenGL's, so that its texel `(s, t)` in `[−1, 1]`
/// looks along `forward + s · (forward × up) + t · up`.
const CUBE: [(V3, V3); 6] = [
    ([1.0, 0.0, 0.0], [0.0, -1.0, 0.0]),
    ([-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]),
    ([0.0, 1.0, 0.0], [0.0, 0.0, 1.0]),
    ([0.0, -1.0, 0.0], [0.0, 0.0, -1.0]),
    ([0.0, 0.0, 1.0], [0.0, -1.0, 0.0]),
    ([0.0, 0.0, -1.0], [0.0, -1.0, 0.0]),
];

impl ShadowCube64 {
    fn cast(&mut self, casters: &[Caster], draws: &[Draw]) {
        let n = self.size;
        for (face, &(forward, up)) in CUBE.iter().enumerate() {
            let right = cross(forward, up);
            for Caster { tri, culls, mask } in casters {
                let rel = tri.map(|p| sub(p, self.position));
                let e = cross(sub(rel[1], rel[0]), sub(rel[2], rel[0]));
                if *culls && dot(e, rel[0]) >= 0.0 {
                    continue; // a back face, seen from the light
                }
                // The texels the triangle may cover: its vertices' (s, t)
                // when all lie in front of the light, else the whole face.
                let mut range = (0..n, 0..n);
                if rel.iter().all(|p| dot(*p, forward) > 1e-9) {
                    let st = rel.map(|p| {
                        let z = dot(p, forward);
                        [dot(p, right) / z, dot(p, up) / z]
                    });
                    let span = |k: usize| {
                        let lo = st.iter().map(|v| v[k]).fold(f64::MAX, f64::min);
                        let hi = st.iter().map(|v| v[k]).fold(f64::MIN, f64::max);
                        let texel =
                            |v: f64| ((v + 1.0) * 0.5 * n as f64 - 0.5).clamp(-1.0, n as f64);
                        let first = texel(lo).ceil().max(0.0) as usize;
                        let last = (texel(hi).floor() + 1.0).clamp(0.0, n as f64) as usize;
                        first..last.max(first)
                    };
                    range = (span(0), span(1));
                }
                for y in range.1.clone() {
                    for x in range.0.clone() {
                        let s = (x as f64 + 0.5) / n as f64 * 2.0 - 1.0;
                        let t = (y as f64 + 0.5) / n as f64 * 2.0 - 1.0;
                        let dir: V3 =
                            std::array::from_fn(|k| forward[k] + s * right[k] + t * up[k]);
                        // Möller–Trumbore from the light; the ray parameter
                        // is the depth along the face's axis.
                        let (e1, e2) = (sub(rel[1], rel[0]), sub(rel[2], rel[0]));
                        let p = cross(dir, e2);
                        let det = dot(e1, p);
                        if det.abs() < 1e-15 {
                            continue;
                        }
                        let o = rel[0].map(|v| -v);
                        let u = dot(o, p) / det;
                        let q = cross(o, e1);
                        let v = dot(dir, q) / det;
                        if !(0.0..=1.0).contains(&u) || v < 0.0 || u + v > 1.0 {
                            continue;
                        }
                        let depth = dot(e2, q) / det;
                        let at = (face * n + y) * n + x;
                        if !(depth >= self.near && depth <= self.far && depth < self.depth[at]) {
                            continue;
                        }
                        if let Some(mask) = mask {
                            // The barycentrics of the rays one texel on.
                            let bary = |s: f64, t: f64| {
                                let d: V3 =
                                    std::array::from_fn(|k| forward[k] + s * right[k] + t * up[k]);
                                let p = cross(d, e2);
                                let det = dot(e1, p);
                                let (u, v) = (dot(o, p) / det, dot(d, q) / det);
                                [1.0 - u - v, u, v]
                            };
                            let texel = 2.0 / n as f64;
                            let next = (bary(s + texel, t), bary(s, t + texel));
                            if mask.cuts(draws, [1.0 - u - v, u, v], Some(next)) {
                                continue;
                            }
                        }
                        self.depth[at] = depth;
                    }
                }
            }
        }
    }

    /// The share of the taps that see the light from world point `world`
    /// (the course's lookup: the face of the major axis, `(s, t)` on it,
    /// the stored depth against the point's minus the bias), and whether a
    /// tap is too close to call.
    fn visibility(&self, world: V3) -> (f64, bool) {
        let d = sub(world, self.position);
        let a = d.map(f64::abs);
        let (face, sc, tc, ma) = crate::texture64::cube_face(d);
        if !(ma > self.near && ma < self.far) {
            return (1.0, false); // outside the cube's range: lit
        }
        let mut sorted = a;
        sorted.sort_by(f64::total_cmp);
        // Two axes nearly equal: the face is a rasterizer's call.
        let mut uncertain = sorted[2] - sorted[1] < 1e-3 * ma;
        let n = self.size as i64;
        let (fx, fy) = (
            (sc / ma + 1.0) * 0.5 * n as f64,
            (tc / ma + 1.0) * 0.5 * n as f64,
        );
        uncertain |= (fx - fx.round()).abs() < 0.02 || (fy - fy.round()).abs() < 0.02;
        let (x, y) = (fx.floor() as i64, fy.floor() as i64);
        let depth = |i: i64, j: i64| {
            self.depth[((face as i64 * n + j.clamp(0, n - 1)) * n + i.clamp(0, n - 1)) as usize]
        };
        let mut lit = 0.0;
        for j in -self.pcf..=self.pcf {
            for i in -self.pcf..=self.pcf {
                let (tx, ty) = ((x + i).clamp(0, n - 1), (y + j).clamp(0, n - 1));
                let stored = depth(tx, ty);
                if stored >= ma - self.bias {
                    lit += 1.0;
                }
                uncertain |= (stored - (ma - self.bias)).abs() < 1e-3;
                for (dx, dy) in [(-1, 0), (1, 0), (0, -1), (0, 1)] {
                    let other = depth(tx + dx, ty + dy);
                    uncertain |= other.is_finite() != stored.is_finite()
                        || (other - stored).abs() > 0.02 * stored;
                }
            }
        }
        let taps = (2 * self.pcf + 1) as f64;
        (lit / (taps * taps), uncertain)
    }
}

struct Triangle {
    eye: [V3; 3],
    normals: [V3; 3],
    /// Eye-space tangents (the normal matrix's), for a normal map.
    tangents: [V3; 3],
    /// Object-space positions: a sky box's lookup direction.
    object: [V3; 3],
    uv: [Vec2; 3],
    /// The vertex colour (one a triangle): a particle's, or white.
    color: V4,
    draw: usize,
}

/// How a part's fragment meets the pixel under it (the course's three
/// modes, colour and alpha alike).
#[derive(Clone, Copy, PartialEq)]
enum Blend {
    /// `src·α + dst·(1 − α)`.
    Alpha,
    /// `src·α + dst`.
    Add,
    /// `dst·src`.
    Mul,
}

struct Draw {
    culling: bool,
    lighting: bool,
    color: V4,
    shininess: f64,
    texture: Option<Texture64>,
    /// Practice 7: the normal map, the reflected and the refracted cube
    /// maps, and the refraction's η.
    normal_map: Option<Texture64>,
    /// The normal map's `x` and `y` scale (glTF's `normalTexture.scale`).
    normal_scale: f64,
    reflect: Option<Cube64>,
    refract: Option<Cube64>,
    refract_coef: f64,
    /// A sky box's cube map: the part is drawn first, with no depth test
    /// or write and past the far plane, its colour times the cube along
    /// the direction from its centre.
    sky: Option<Cube64>,
    /// Drawn by a program of the course's formula alone
    /// ([`SceneOracle::with_course_program`]): its colour, lit, with no
    /// texture, map or shadow.
    course_only: bool,
    blend: Blend,
    depth_write: bool,
    color_write: bool,
    /// glTF's alpha mask: a fragment whose alpha (the base's: lighting
    /// keeps it) is below it is discarded, depth and colour; the rest drawn
    /// opaque.
    alpha_cutoff: Option<f64>,
}

/// `m` without its translation.
fn rotation_of(m: &M4) -> M4 {
    let mut r = *m;
    r[3] = [0.0, 0.0, 0.0, 1.0];
    r
}

/// `src` over `dst` by `blend` (the same factors for colour and alpha).
fn blended(blend: Blend, src: V4, dst: V4) -> V4 {
    let a = src[3];
    std::array::from_fn(|k| match blend {
        Blend::Alpha => src[k] * a + dst[k] * (1.0 - a),
        Blend::Add => src[k] * a + dst[k],
        Blend::Mul => dst[k] * src[k],
    })
}

fn blend_of(b: farol_core::BlendMode) -> Blend {
    match b {
        farol_core::BlendMode::Alpha => Blend::Alpha,
        farol_core::BlendMode::Add => Blend::Add,
        farol_core::BlendMode::Mul => Blend::Mul,
    }
}

/// One surface a ray meets: its part, triangle, depth and barycentrics.
#[derive(Clone, Copy)]
struct Hit {
    /// The part's place in the frame's order.
    rank: usize,
    triangle: usize,
    depth: f64,
    u: f64,
    v: f64,
}

/// What a ray leaves in its pixel: the colour, the parts whose fragments
/// changed it (in order), and the nearest depth written.
struct Pixel {
    color: [u8; 4],
    wrote: Vec<usize>,
    depth: f64,
    /// A shadow tap too close to call (see [`ShadowMap64::visibility`]).
    uncertain: bool,
    /// The last part to write its colour is normal-mapped.
    normal_mapped: bool,
}

/// One expected pixel: its colour, whether a normal-mapped part wrote it
/// last, and how many fragments blended into it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mark {
    /// The RGBA8 colour.
    pub color: [u8; 4],
    /// A normal-mapped part wrote its colour last.
    pub normal_mapped: bool,
    /// How many fragments wrote its colour.
    pub layers: usize,
}

impl Mark {
    /// Its bar (/255): `bar`, but `normal_mapped` on a pixel a
    /// normal-mapped part wrote last, and, where `layered`, 1/255 more for
    /// each fragment blended in after the first.
    pub fn bar(&self, bar: u8, normal_mapped: u8, layered: bool) -> u8 {
        if self.normal_mapped {
            normal_mapped
        } else if layered {
            bar.saturating_add(self.layers.saturating_sub(1).min(255) as u8)
        } else {
            bar
        }
    }
}

/// A frame's cluster grid as data, for [`SceneOracle::expected_light_count`]:
/// what the frame gave the shaders, read back after it
/// (`farol_core::clusters::LightGrid`).
#[derive(Debug, Clone)]
pub struct ClusterData {
    /// Tiles across, tiles up, depth slices (`clusterGrid`).
    pub tiles: [u32; 3],
    /// `ln(d₀)` and `slices / ln(d₁/d₀)`, the slices' span (`clusterDepth`).
    pub depth: [f64; 2],
    /// Per cluster `(first, count)`, then the lists of light indices.
    pub cells: Vec<u32>,
}

/// A scene file's expected image, computed from the file alone.
pub struct SceneOracle {
    triangles: Vec<Triangle>,
    draws: Vec<Draw>,
    /// Each draw's place in the frame's order.
    rank: Vec<usize>,
    lights: Vec<Light64>,
    ambient: V3,
    clear: [u8; 4],
    shadow: Option<ShadowMap64>,
    point_shadow: Option<ShadowCube64>,
    /// Each `[[model]]`'s draws.
    model_draws: Vec<std::ops::Range<usize>>,
    /// Eye space to world space (the camera's placement).
    eye_to_world: M4,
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
        Self::at(file, None, 0.0)
    }

    /// [`SceneOracle::new`], at `size` instead of the file's where given,
    /// and `time` seconds in: each orbit turned by its rate times `time`
    /// about its axis (a point or spot light's position, a directional
    /// light's direction, the camera's position and its rotation with it).
    pub fn at(file: &Path, size: Option<[u32; 2]>, time: f32) -> Result<Self, String> {
        Self::build(file, size, time, true)
    }

    /// [`SceneOracle::at`] with masked parts casting whole shadows: the
    /// mistake a depth-only program that ignores the mask makes (a test
    /// shows its oracle failing with it).
    pub fn with_whole_shadows(
        file: &Path,
        size: Option<[u32; 2]>,
        time: f32,
    ) -> Result<Self, String> {
        Self::build(file, size, time, false)
    }

    fn build(
        file: &Path,
        size: Option<[u32; 2]>,
        time: f32,
        shadow_masks: bool,
    ) -> Result<Self, String> {
        let time = f64::from(time);
        let scene = SceneFile::load(file).map_err(|e| e.to_string())?;
        let base = file.parent().unwrap_or(Path::new(""));
        let [width, height] = size.unwrap_or(scene.render.size);
        let aspect = f64::from(width) / f64::from(height);
        let c = &scene.camera;
        let half_v = (f64::from(c.fov_y) / 2.0).to_radians();
        let half_extent = (half_v.tan() * aspect, half_v.tan());

        // What the oracle does not model is refused, by name.
        let w = &scene.world;
        let unmodelled = [(!scene.billboard.is_empty(), "billboards")];
        if let Some((_, what)) = unmodelled.iter().find(|(on, _)| *on) {
            return Err(format!(
                "{}: the end-to-end oracle does not model {what}",
                file.display()
            ));
        }

        // Models: the file's meshes with the model's material keys (the
        // scene loader's), their transforms built here.
        let mut models = Vec::new();
        for m in &scene.model {
            let path = base.join(&m.mesh);
            // (A glTF mesh: the importer's output, shared as the .msh.xml
            // loader's is; its node transforms are baked into it.)
            let mut mesh = if farol_gltf::is_gltf(&path) {
                farol_gltf::load(&path, m.part.as_deref())
                    .map_err(|e| e.to_string())?
                    .mesh
            } else {
                farol_mesh_xml::load(&path).map_err(|e| e.to_string())?
            };
            let model = mul(
                &translation(d3(m.position)),
                &mul(&euler(m.euler), &scale(d3(m.scale))),
            );
            let overrides = m.overrides();
            for part in &mut mesh.parts {
                overrides.apply_to(&mut part.material, base);
                // The scene loader's rule: a normal map given by the scene
                // needs the tangents its file may lack (MikkTSpace's, as the
                // loader computes them).
                if part.material.normal_texture().is_some() && part.buffer.tangents().is_none() {
                    let with = farol_core::Buffer::clone(&part.buffer).with_computed_tangents();
                    part.buffer = std::sync::Arc::new(with);
                }
                let mat = &part.material;
                let cube = |t: Option<&farol_core::TextureSource>| {
                    t.is_some() && !matches!(t, Some(farol_core::TextureSource::CubeMap(_)))
                };
                let unmodelled = [
                    (
                        !m.skybox && mat.texture().is_some() && mat.image().is_none(),
                        "a cube map or a render target as a colour texture",
                    ),
                    (
                        m.skybox && cube(mat.texture()),
                        "a sky box without a cube map",
                    ),
                    (cube(mat.reflect_texture()), "a render target reflected"),
                    (cube(mat.refract_texture()), "a render target refracted"),
                ];
                if let Some((_, what)) = unmodelled.iter().find(|(on, _)| *on) {
                    return Err(format!(
                        "{}: the end-to-end oracle does not model {what}",
                        file.display()
                    ));
                }
            }
            let color_write = m.program != Some(farol_scene::ProgramSection::DepthOnly);
            let lit = m.program != Some(farol_scene::ProgramSection::Unlit);
            // Practice 9: the skeleton posed at the model's frame, `fps`
            // frames a second (the file's, else the skeleton's own rate, a
            // glTF's, else the course's 16) from `frame` when it plays,
            // wrapped past the last frame.
            let bones = mesh.skeleton.as_ref().map(|sk| {
                let last = f64::from(sk.last_frame);
                let mut frame = f64::from(m.frame.unwrap_or(0.0));
                if m.animate {
                    frame += f64::from(m.fps.or(sk.fps).unwrap_or(16.0)) * time;
                }
                if m.animate && last > 0.0 {
                    frame = frame.rem_euclid(last);
                }
                posed(sk, frame)
            });
            models.push((
                mesh,
                model,
                color_write,
                lit,
                bones,
                m.cast_shadows,
                m.skybox,
            ));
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
        let (mut position, mut rotation) = (position, rotation);
        if let Some(o) = &c.orbit {
            let turn = orbit_turn(o, time);
            let centre = d3(o.center);
            position = add(centre, vector(&turn, sub(position, centre)));
            rotation = mul(&turn, &rotation);
        }
        let view = rigid_inverse(&mul(&translation(position), &rotation));

        let mut draws = Vec::new();
        let mut triangles = Vec::new();
        // (0 sky, 1 opaque, 2 transparent; centre's eye z; draw): the
        // frame's order is sorted from it.
        let mut order = Vec::new();
        // Shadow casters' triangles in world space, with their parts'
        // culling and masks.
        let mut casters: Vec<Caster> = Vec::new();
        let cube_of = |t: Option<&farol_core::TextureSource>| match t {
            Some(farol_core::TextureSource::CubeMap(faces)) => Cube64::load(&faces[..]).map(Some),
            _ => Ok(None),
        };
        // Each model's draws, for [`SceneOracle::with_course_program`].
        let mut model_draws = Vec::new();
        for (mesh, model, color_write, lit, bones, casts, skybox) in &models {
            let first = draws.len();
            let model_view = mul(&view, model);
            let nm = normal_matrix(&model_view);
            if *skybox {
                // Its rotation and scale, its position the eye's: in eye
                // space the view's rotation alone.
                let mut around_eye = *model;
                around_eye[3] = [0.0, 0.0, 0.0, 1.0];
                let to_eye = mul(&rotation_of(&view), &around_eye);
                for part in &mesh.parts {
                    let m = &part.material;
                    let Some(cube) = cube_of(m.texture())? else {
                        continue;
                    };
                    let draw = draws.len();
                    order.push((0, 0.0, draw));
                    draws.push(Draw {
                        culling: m.culling(),
                        lighting: false,
                        color: m.color().to_array().map(f64::from),
                        shininess: 0.0,
                        texture: None,
                        normal_map: None,
                        normal_scale: 1.0,
                        reflect: None,
                        refract: None,
                        refract_coef: 1.0,
                        sky: Some(cube),
                        course_only: false,
                        alpha_cutoff: None,
                        blend: blend_of(m.blend()),
                        depth_write: false,
                        color_write: true,
                    });
                    let v = part.buffer.vertices();
                    for tri in part.buffer.indices().chunks_exact(3) {
                        let object = [0, 1, 2].map(|k| d3(v[tri[k] as usize].position.to_array()));
                        triangles.push(Triangle {
                            eye: object.map(|p| point(&to_eye, p)),
                            normals: [[0.0, 0.0, 1.0]; 3],
                            tangents: [[0.0; 3]; 3],
                            object,
                            uv: [Vec2::ZERO; 3],
                            color: [1.0; 4],
                            draw,
                        });
                    }
                }
                model_draws.push(first..draws.len());
                continue;
            }
            for part in &mesh.parts {
                let m = &part.material;
                let draw = draws.len();
                let texture = match m.image() {
                    Some(p) => Some(Texture64::of(p)?.with_sampler(m.sampler())),
                    None => None,
                };
                let color = m.color().to_array().map(f64::from);
                // The course's rule: a part is drawn after the opaque ones,
                // far to near, when its colour has alpha below 1, its
                // texture an alpha channel, or it writes no depth; never a
                // depth-only part.
                // (A masked part's alpha cuts, it does not blend: opaque.)
                let transparent = *color_write
                    && (m.alpha_cutoff().is_none()
                        && (color[3] < 1.0 || texture.as_ref().is_some_and(|t| t.has_alpha))
                        || !m.depth_write());
                let v = part.buffer.vertices();
                // The centre of its bounds, in eye space.
                let (mut lo, mut hi) = ([f64::MAX; 3], [f64::MIN; 3]);
                for vertex in v {
                    let p = d3(vertex.position.to_array());
                    for k in 0..3 {
                        lo[k] = lo[k].min(p[k]);
                        hi[k] = hi[k].max(p[k]);
                    }
                }
                let centre = point(&model_view, std::array::from_fn(|k| 0.5 * (lo[k] + hi[k])));
                order.push((1 + u8::from(transparent), centre[2], draw));
                draws.push(Draw {
                    culling: m.culling(),
                    lighting: m.lighting() && *lit,
                    color,
                    shininess: f64::from(m.shininess()),
                    texture,
                    normal_map: match m.normal_texture() {
                        Some(p) => {
                            Some(Texture64::of(p.as_ref())?.with_sampler(m.normal_sampler()))
                        }
                        None => None,
                    },
                    normal_scale: f64::from(m.normal_scale()),
                    reflect: cube_of(m.reflect_texture())?,
                    refract: cube_of(m.refract_texture())?,
                    refract_coef: f64::from(m.refract_coef()),
                    sky: None,
                    course_only: false,
                    alpha_cutoff: m.alpha_cutoff().map(f64::from),
                    blend: blend_of(m.blend()),
                    depth_write: m.depth_write(),
                    color_write: *color_write,
                });
                // Object-space positions and normals, skinned where the
                // buffer has bone influences and the mesh a skeleton.
                let tangents = part.buffer.tangents();
                let skinned: Vec<(V3, V3, V3)> = v
                    .iter()
                    .enumerate()
                    .map(|(i, vertex)| {
                        let (p, n) = (d3(vertex.position.to_array()), d3(vertex.normal.to_array()));
                        let t = tangents.map_or([0.0; 3], |t| d3(t[i].to_array()));
                        match (bones.as_deref(), part.buffer.skin()) {
                            (Some(bones), Some(skin)) => skin_vertex(bones, &skin[i], p, n, t),
                            _ => (p, n, t),
                        }
                    })
                    .collect();
                for tri in part.buffer.indices().chunks_exact(3) {
                    let at = |k: usize| skinned[tri[k] as usize];
                    if *casts {
                        // A masked part's shadow is cut as it is drawn.
                        let mask =
                            m.alpha_cutoff()
                                .filter(|_| shadow_masks)
                                .map(|cutoff| CasterMask {
                                    uv: std::array::from_fn(|k| {
                                        let t = v[tri[k] as usize].texcoord;
                                        [f64::from(t.x), f64::from(t.y)]
                                    }),
                                    alpha: color[3]
                                        * part
                                            .buffer
                                            .colors()
                                            .map_or(1.0, |c| f64::from(c[tri[0] as usize].w)),
                                    cutoff: f64::from(cutoff),
                                    draw,
                                });
                        casters.push(Caster {
                            tri: [0, 1, 2].map(|k| point(model, at(k).0)),
                            culls: m.culling(),
                            mask,
                        });
                    }
                    triangles.push(Triangle {
                        eye: std::array::from_fn(|k| point(&model_view, at(k).0)),
                        normals: std::array::from_fn(|k| {
                            let n = at(k).1;
                            normalize(std::array::from_fn(|r| {
                                nm[0][r] * n[0] + nm[1][r] * n[1] + nm[2][r] * n[2]
                            }))
                        }),
                        object: std::array::from_fn(|k| at(k).0),
                        uv: std::array::from_fn(|k| v[tri[k] as usize].texcoord),
                        color: part
                            .buffer
                            .colors()
                            .map_or([1.0; 4], |c| c[tri[0] as usize].to_array().map(f64::from)),
                        // The loader's tangents (MikkTSpace), by the normal
                        // matrix as the vertex stage turns them.
                        tangents: std::array::from_fn(|k| {
                            let t = at(k).2;
                            std::array::from_fn(|r| {
                                nm[0][r] * t[0] + nm[1][r] * t[1] + nm[2][r] * t[2]
                            })
                        }),
                        draw,
                    });
                }
            }
            model_draws.push(first..draws.len());
        }
        let mut lights = Vec::new();
        // The first directional light: its index and world direction.
        let mut sun: Option<(usize, V3)> = None;
        // The first point light: its index and world position.
        let mut bulb: Option<(usize, V3)> = None;
        for l in &scene.light {
            let mut direction = d3(l.direction.unwrap_or([0.0, 0.0, 1.0]));
            let mut position = d3(l.position.unwrap_or_default());
            if let Some(o) = &l.orbit {
                let turn = orbit_turn(o, time);
                let centre = d3(o.center);
                position = add(centre, vector(&turn, sub(position, centre)));
                if l.kind == LightKindSection::Directional {
                    direction = vector(&turn, direction);
                }
            }
            if l.kind == LightKindSection::Directional && sun.is_none() {
                sun = Some((lights.len(), direction));
            }
            if l.kind == LightKindSection::Point && bulb.is_none() {
                bulb = Some((lights.len(), position));
            }
            let (v, w) = match l.kind {
                LightKindSection::Directional => (vector(&view, direction), 0.0),
                LightKindSection::Point | LightKindSection::Spot => (point(&view, position), 1.0),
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
        // Practice 6: each emitter one part, its particles' quads built here
        // facing the camera, far to near by their centres. What is taken
        // from the engine's simulation (seeded, advanced to `time`): each
        // particle's position, size, colour (its faded alpha) and spin.
        if !scene.emitter.is_empty() {
            let built = scene.build(file, time as f32).map_err(|e| e.to_string())?;
            let (right, up) = (
                [rotation[0][0], rotation[0][1], rotation[0][2]],
                [rotation[1][0], rotation[1][1], rotation[1][2]],
            );
            // Every quad faces the camera: its normal is the view axis.
            let normal = vector(&view, normalize(cross(right, up)));
            for (_, e) in built.world.entities() {
                let Some(emitter) = e.as_emitter() else {
                    continue;
                };
                let m = &emitter.material;
                let draw = draws.len();
                let texture = match m.image() {
                    Some(p) => Some(Texture64::of(p)?.with_sampler(m.sampler())),
                    None => None,
                };
                // Far first: by the eye-space depth of each centre, ties in
                // the order the particles were made.
                let mut particles: Vec<(f64, usize)> = emitter
                    .particles()
                    .iter()
                    .enumerate()
                    .map(|(i, p)| (point(&view, d3(p.position.to_array()))[2], i))
                    .collect();
                particles.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                let (mut lo, mut hi) = ([f64::MAX; 3], [f64::MIN; 3]);
                for &(_, i) in &particles {
                    let p = &emitter.particles()[i];
                    let (s, c) = f64::from(p.spin).to_radians().sin_cos();
                    let size = [f64::from(p.size.x), f64::from(p.size.y)];
                    let x: V3 = std::array::from_fn(|k| (right[k] * c + up[k] * s) * size[0]);
                    let y: V3 = std::array::from_fn(|k| (up[k] * c - right[k] * s) * size[1]);
                    let centre = d3(p.position.to_array());
                    // The unit quad's corners (±0.5) and their texture
                    // coordinates, counter-clockwise from the bottom left.
                    let corners = [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)].map(
                        |(cx, cy): (f64, f64)| -> V3 {
                            std::array::from_fn(|k| centre[k] + x[k] * cx + y[k] * cy)
                        },
                    );
                    for c in &corners {
                        for k in 0..3 {
                            lo[k] = lo[k].min(c[k]);
                            hi[k] = hi[k].max(c[k]);
                        }
                    }
                    let uvs = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
                    for tri in [[0, 1, 2], [0, 2, 3]] {
                        triangles.push(Triangle {
                            eye: tri.map(|k| point(&view, corners[k])),
                            normals: [normal; 3],
                            tangents: [[0.0; 3]; 3],
                            object: tri.map(|k| corners[k]),
                            uv: tri.map(|k| Vec2::new(uvs[k][0], uvs[k][1])),
                            color: p.color.to_array().map(f64::from),
                            draw,
                        });
                    }
                }
                if particles.is_empty() {
                    continue;
                }
                let centre = point(&view, std::array::from_fn(|k| 0.5 * (lo[k] + hi[k])));
                let color = m.color().to_array().map(f64::from);
                let transparent = m.alpha_cutoff().is_none()
                    && (color[3] < 1.0 || texture.as_ref().is_some_and(|t| t.has_alpha))
                    || !m.depth_write();
                order.push((1 + u8::from(transparent), centre[2], draw));
                draws.push(Draw {
                    culling: m.culling(),
                    lighting: m.lighting(),
                    color,
                    shininess: f64::from(m.shininess()),
                    texture,
                    normal_map: None,
                    normal_scale: 1.0,
                    reflect: None,
                    refract: None,
                    refract_coef: 1.0,
                    sky: None,
                    course_only: false,
                    alpha_cutoff: m.alpha_cutoff().map(f64::from),
                    blend: blend_of(m.blend()),
                    depth_write: m.depth_write(),
                    color_write: true,
                });
            }
        }
        // The opaque parts in the file's order, then the transparent ones
        // far first (eye space looks down −Z), ties in the file's order.
        order.sort_by(|a, b| {
            a.0.cmp(&b.0).then(if a.0 == 2 {
                a.1.total_cmp(&b.1).then(a.2.cmp(&b.2))
            } else {
                a.2.cmp(&b.2)
            })
        });
        let mut rank = vec![0; draws.len()];
        for (place, &(_, _, draw)) in order.iter().enumerate() {
            rank[draw] = place;
        }
        // Practice 8: the first directional light's map, the course's
        // defaults where the file names none.
        let shadow = match sun {
            Some((light, direction)) if w.shadows => {
                let planes = w
                    .depth_ortho
                    .unwrap_or([-10.0, 10.0, -10.0, 10.0, 1.0, 100.0]);
                let planes = planes.map(f64::from);
                let size = w.shadow_map_size.unwrap_or(1024) as usize;
                let mut map = ShadowMap64 {
                    size,
                    depth: vec![1.0; size * size],
                    world_to_map: mul(
                        &ShadowMap64::biased_ortho(planes),
                        &ShadowMap64::light_view(direction, planes[5]),
                    ),
                    light,
                    bias: f64::from(w.shadow_bias.unwrap_or(0.0009)),
                    slope_bias: f64::from(w.shadow_slope_bias.unwrap_or(0.0)),
                    pcf: i64::from(w.shadow_pcf.unwrap_or(0)),
                };
                map.rasterize(&casters, &draws);
                Some(map)
            }
            _ => None,
        };
        let point_shadow = match bulb {
            Some((light, position)) if w.shadows && w.point_shadows => {
                let [near, far] = w.point_shadow_range.unwrap_or([0.1, 50.0]).map(f64::from);
                let size = w.shadow_map_size.unwrap_or(1024) as usize;
                let mut cube = ShadowCube64 {
                    size,
                    depth: vec![f64::INFINITY; 6 * size * size],
                    position,
                    light,
                    near,
                    far,
                    bias: f64::from(w.point_shadow_bias.unwrap_or(0.05)),
                    pcf: i64::from(w.shadow_pcf.unwrap_or(0)),
                };
                cube.cast(&casters, &draws);
                Some(cube)
            }
            _ => None,
        };
        let [r, g, b] = scene.render.clear;
        Ok(Self {
            model_draws,
            shadow,
            point_shadow,
            eye_to_world: mul(&translation(position), &rotation),
            triangles,
            draws,
            rank,
            lights,
            ambient: d3(scene.world.ambient),
            clear: rgba8([f64::from(r), f64::from(g), f64::from(b), 1.0]),
            half_extent,
            near: f64::from(c.near),
            far: f64::from(c.far),
            width,
            height,
        })
    }

    /// The same scene with `[[model]]` number `model` drawn by a program of
    /// the course's Practice-5 formula alone (a student's): its parts'
    /// colour lit by every light, no texture, map or shadow read. Panics
    /// for a model the file does not have.
    pub fn with_course_program(mut self, model: usize) -> Self {
        for draw in self.model_draws[model].clone() {
            self.draws[draw].course_only = true;
        }
        self
    }

    /// The eye-space direction through `(px, py)` (pixel units, top-left
    /// origin), scaled so that its depth along −Z is 1 (the ray parameter
    /// is then the depth).
    fn direction(&self, px: f64, py: f64) -> V3 {
        let x = (2.0 * px / f64::from(self.width) - 1.0) * self.half_extent.0;
        let y = (1.0 - 2.0 * py / f64::from(self.height)) * self.half_extent.1;
        [x, y, -1.0]
    }

    /// Every surface the ray through `(px, py)` meets between the near and
    /// far planes, its back faces culled where its part culls them.
    fn hits(&self, px: f64, py: f64) -> Vec<Hit> {
        let dir = self.direction(px, py);
        let mut hits = Vec::new();
        for (index, t) in self.triangles.iter().enumerate() {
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
            // A sky is drawn at the far plane whatever its size.
            let past_far = depth > self.far && self.draws[t.draw].sky.is_none();
            if depth < self.near || past_far {
                continue;
            }
            hits.push(Hit {
                rank: self.rank[t.draw],
                triangle: index,
                depth,
                u,
                v,
            });
        }
        // The frame's order: part by part, each triangle in index order.
        hits.sort_by_key(|h| (h.rank, h.triangle));
        // Two triangles of one part meeting on the ray (an edge through the
        // pixel centre) make one fragment, as rasterization covers it once.
        hits.dedup_by(|b, a| a.rank == b.rank && (a.depth - b.depth).abs() <= 1e-9 * a.depth);
        hits
    }

    /// The fragment's colour at `hit`: the formula at the interpolated
    /// eye-space position and normal, its base the part's colour times its
    /// texture at the pixel's level of detail.
    fn shade(&self, hit: &Hit, px: f64, py: f64) -> (V4, bool) {
        let t = &self.triangles[hit.triangle];
        let (u, v) = (hit.u, hit.v);
        let w = 1.0 - u - v;
        let lerp =
            |a: [V3; 3]| -> V3 { std::array::from_fn(|k| a[0][k] * w + a[1][k] * u + a[2][k] * v) };
        let draw = &self.draws[t.draw];
        if let Some(cube) = &draw.sky {
            let texel = cube.sample(lerp(t.object));
            return (std::array::from_fn(|k| draw.color[k] * texel[k]), false);
        }
        let uv_of = |u: f64, v: f64| -> [f64; 2] {
            std::array::from_fn(|k| {
                f64::from(t.uv[0][k]) * (1.0 - u - v)
                    + f64::from(t.uv[1][k]) * u
                    + f64::from(t.uv[2][k]) * v
            })
        };
        if draw.course_only {
            let base = std::array::from_fn(|k| draw.color[k] * t.color[k]);
            let (p, n) = (lerp(t.eye), lerp(t.normals));
            // The program lights whatever the material's `lighting` says.
            return (
                shade64(p, n, base, draw.shininess, self.ambient, &self.lights),
                false,
            );
        }
        let uv = uv_of(u, v);
        // The steps of the texture coordinates to the next pixel right and
        // down: where their rays meet this triangle's plane.
        let on_plane = |px: f64, py: f64| {
            let dir = self.direction(px, py);
            let (e1, e2) = (sub(t.eye[1], t.eye[0]), sub(t.eye[2], t.eye[0]));
            let p = cross(dir, e2);
            let det = dot(e1, p);
            let s = t.eye[0].map(|x| -x);
            let q = cross(s, e1);
            (det.abs() > 1e-15).then(|| uv_of(dot(s, p) / det, dot(dir, q) / det))
        };
        let step = |to: [f64; 2]| [to[0] - uv[0], to[1] - uv[1]];
        let steps = on_plane(px + 1.0, py).zip(on_plane(px, py + 1.0));
        // Each texture's level of detail, from its own size; a sample too
        // close to call (a nearest filter's boundary) leaves the pixel
        // uncompared.
        let close_call = std::cell::Cell::new(false);
        let sampled = |tex: &Texture64| {
            let lod = steps.map_or(0.0, |(r, d)| tex.lod(step(r), step(d)));
            close_call.set(close_call.get() | tex.too_close_to_call(uv, lod));
            tex.sample(uv, lod)
        };
        let mut base: V4 = std::array::from_fn(|k| draw.color[k] * t.color[k]);
        if let Some(tex) = &draw.texture {
            let texel = sampled(tex);
            for k in 0..4 {
                base[k] *= texel[k];
            }
        }
        let (p, mut n) = (lerp(t.eye), normalize(lerp(t.normals)));
        // Practice 7's normal map: the texel's tangent-space normal
        // `2·rgb − 1` (glTF's scale on x and y) in the frame (T, B = N × T, N).
        if let Some(map) = &draw.normal_map {
            let tangent = normalize(lerp(t.tangents));
            let bitangent = cross(n, tangent);
            let texel = sampled(map);
            // `2·rgb − 1`, its x and y times the material's scale.
            let s = [draw.normal_scale, draw.normal_scale, 1.0];
            let m = [0, 1, 2].map(|k| (2.0 * texel[k] - 1.0) * s[k]);
            n = normalize(std::array::from_fn(|k| {
                m[0] * tangent[k] + m[1] * bitangent[k] + m[2] * n[k]
            }));
        }
        // Unlit: the formula without lights, the base colour.
        let mut lights = if draw.lighting {
            self.lights.clone()
        } else {
            Vec::new()
        };
        let mut uncertain = close_call.get();
        if let Some(map) = &self.shadow
            && let Some(light) = lights.get_mut(map.light)
        {
            let l = normalize([light.vector[0], light.vector[1], light.vector[2]]);
            let n_dot_l = dot(n, l).max(0.0);
            let (v, close) = map.visibility(point(&self.eye_to_world, p), n_dot_l);
            light.visibility = v;
            uncertain = close;
        }
        if let Some(cube) = &self.point_shadow
            && let Some(light) = lights.get_mut(cube.light)
        {
            let (v, close) = cube.visibility(point(&self.eye_to_world, p));
            light.visibility *= v;
            uncertain |= close;
        }
        let mut color = shade64(p, n, base, draw.shininess, self.ambient, &lights);
        // Practice 7's environment: the view vector reflected and refracted
        // (GLSL's reflect and refract, written out), turned to world space,
        // each cube's colour mixed in by its alpha.
        let view = normalize(p);
        let n_dot_v = dot(n, view);
        let mut mix_in = |cube: &Cube64, d: V3| {
            let r = cube.sample(vector(&self.eye_to_world, d));
            for k in 0..3 {
                color[k] += (r[k] - color[k]) * r[3];
            }
        };
        if let Some(cube) = &draw.reflect {
            mix_in(
                cube,
                std::array::from_fn(|k| view[k] - 2.0 * n_dot_v * n[k]),
            );
        }
        if let Some(cube) = &draw.refract {
            let eta = draw.refract_coef;
            let k = 1.0 - eta * eta * (1.0 - n_dot_v * n_dot_v);
            // Total internal reflection: nothing refracts.
            if k >= 0.0 {
                let d: V3 =
                    std::array::from_fn(|c| eta * view[c] - (eta * n_dot_v + k.sqrt()) * n[c]);
                if d != [0.0; 3] {
                    mix_in(cube, d);
                }
            }
        }
        (color, uncertain)
    }

    /// What the ray through `(px, py)` leaves in its pixel: each surface it
    /// meets drawn in the frame's order, with the depth test (less), the
    /// part's depth and colour writes and its blend, the pixel stored in
    /// 8 bits after each layer.
    fn trace(&self, px: f64, py: f64) -> Pixel {
        let unorm = |c: [u8; 4]| c.map(|v| f64::from(v) / 255.0);
        let mut color = self.clear;
        let mut depth = f64::INFINITY;
        let mut pixel = Pixel {
            color,
            wrote: Vec::new(),
            depth,
            uncertain: false,
            normal_mapped: false,
        };
        for hit in self.hits(px, py) {
            let draw = &self.draws[self.triangles[hit.triangle].draw];
            // A sky's test is `Always`.
            if draw.sky.is_none() && hit.depth >= depth {
                continue;
            }
            if !draw.color_write {
                if draw.depth_write {
                    depth = hit.depth;
                }
                continue;
            }
            let (mut src, uncertain) = self.shade(&hit, px, py);
            if let Some(cutoff) = draw.alpha_cutoff {
                // Below the cut-off: discarded, depth and colour.
                if src[3] < cutoff {
                    continue;
                }
                src[3] = 1.0;
            }
            if draw.depth_write {
                depth = hit.depth;
            }
            let src = src.map(|c| c.clamp(0.0, 1.0));
            pixel.uncertain |= uncertain;
            color = rgba8(blended(draw.blend, src, unorm(color)));
            pixel.normal_mapped = draw.normal_map.is_some();
            pixel.wrote.push(self.triangles[hit.triangle].draw);
            pixel.depth = pixel.depth.min(hit.depth);
        }
        pixel.color = color;
        pixel
    }

    /// The expected image, row by row: `Some(rgba8)` for a pixel whose
    /// eight neighbours (their centres one pixel away) saw the same parts
    /// write colour, the nearest at a similar depth — away from
    /// silhouettes, where rasterization coverage and a ray agree — `None`
    /// elsewhere.
    pub fn expected(&self) -> Vec<Option<[u8; 4]>> {
        self.expected_marked()
            .into_iter()
            .map(|p| p.map(|m| m.color))
            .collect()
    }

    /// A debug view of the frame (`World::set_debug_view`), computed from
    /// the oracle's own rays: at each pixel the nearest surface but a sky
    /// box's, every part drawn opaque with the depth test, shown as
    /// `view` says: `"normals"` its interpolated eye-space normal, `"world-
    /// normals"` that normal turned to world space by the camera's
    /// placement, each `n·½ + ½`; `"uvs"` its texture coordinates `(u, v,
    /// 0)`; `"depth"` `(−P.z − near)/(far − near)` as grey;
    /// `"shadow-texels"` the directional light's map texel the point reads,
    /// a checker of 0.85 and 0.35 (0.4, 0.05, 0.05 outside the map or
    /// without one). `None` near a silhouette (a neighbour sees another
    /// part, or a depth far off), at a texel's edge, and for a view it does
    /// not compute.
    pub fn expected_view(&self, view: &str) -> Vec<Option<[u8; 4]>> {
        self.view_of(view, None).unwrap_or_default()
    }

    /// The light-count view (`DebugView::LightCount`) of the frame whose
    /// cluster grid `grid` holds, from the oracle's own rays: each pixel's
    /// nearest surface point `P` (eye space), its cluster by the formula of
    /// `farol_core::clusters`'s text written here again (the tile from
    /// `P`'s place on the oracle's own screen, the slice from `ln(−P.z)`),
    /// the number of lights `grid.cells` lists there, as the view's heat
    /// colour written here again. `None` where the view does not say:
    /// within 1/50 of a cluster's side of its edge, and at silhouettes.
    ///
    /// And the grid is held to what it promises: an `Err` names the first
    /// pixel whose cluster leaves out a light that reaches its point (one
    /// without a range, or within its range).
    pub fn expected_light_count(&self, grid: &ClusterData) -> Result<Vec<Option<[u8; 4]>>, String> {
        self.view_of("light-count", Some(grid))
    }

    fn view_of(
        &self,
        view: &str,
        clusters: Option<&ClusterData>,
    ) -> Result<Vec<Option<[u8; 4]>>, String> {
        let (w, h) = (self.width as i64, self.height as i64);
        let broken: std::cell::RefCell<Option<String>> = std::cell::RefCell::new(None);
        // The nearest non-sky hit through each pixel centre, a border of one.
        let nearest = |px: f64, py: f64| -> Option<Hit> {
            self.hits(px, py)
                .into_iter()
                .filter(|hit| self.draws[self.triangles[hit.triangle].draw].sky.is_none())
                .min_by(|a, b| a.depth.total_cmp(&b.depth))
        };
        let grid: Vec<Option<Hit>> = (-1..=h)
            .flat_map(|y| (-1..=w).map(move |x| (x, y)))
            .map(|(x, y)| nearest(x as f64 + 0.5, y as f64 + 0.5))
            .collect();
        let at = |x: i64, y: i64| grid[((y + 1) * (w + 2) + x + 1) as usize].as_ref();
        let shown = |v: V3| {
            let n = normalize(v);
            [n[0] * 0.5 + 0.5, n[1] * 0.5 + 0.5, n[2] * 0.5 + 0.5, 1.0]
        };
        // The view's value through each pixel centre, the border included.
        let value = |x: i64, y: i64| -> Option<[u8; 4]> {
            let hit = at(x, y)?;
            let t = &self.triangles[hit.triangle];
            let (u, v) = (hit.u, hit.v);
            let wt = 1.0 - u - v;
            let lerp = |a: [V3; 3]| -> V3 {
                std::array::from_fn(|k| a[0][k] * wt + a[1][k] * u + a[2][k] * v)
            };
            let c: V4 = match view {
                "normals" => shown(lerp(t.normals)),
                "world-normals" => shown(vector(&self.eye_to_world, normalize(lerp(t.normals)))),
                "uvs" => {
                    let uv = [0, 1].map(|k| {
                        f64::from(t.uv[0][k]) * wt
                            + f64::from(t.uv[1][k]) * u
                            + f64::from(t.uv[2][k]) * v
                    });
                    [uv[0], uv[1], 0.0, 1.0]
                }
                "depth" => {
                    let z = -lerp(t.eye)[2];
                    let d = ((z - self.near) / (self.far - self.near)).clamp(0.0, 1.0);
                    [d, d, d, 1.0]
                }
                // The map's texel the point reads, a checker; too close
                // to a texel's edge to call: left out.
                "shadow-texels" => match &self.shadow {
                    Some(map) => {
                        let world = point(&self.eye_to_world, lerp(t.eye));
                        let m = point(&map.world_to_map, world);
                        let n = map.size as f64;
                        let (x, y) = (m[0] * n, m[1] * n);
                        let inside = (0.0..1.0).contains(&m[0]) && (0.0..1.0).contains(&m[1]);
                        if !inside {
                            [0.4, 0.05, 0.05, 1.0]
                        } else if (x - x.round()).abs() < 0.02 || (y - y.round()).abs() < 0.02 {
                            return None;
                        } else if (x.floor() as i64 + y.floor() as i64) % 2 == 0 {
                            [0.85, 0.85, 0.85, 1.0]
                        } else {
                            [0.35, 0.35, 0.35, 1.0]
                        }
                    }
                    None => [0.4, 0.05, 0.05, 1.0],
                },
                "light-count" => {
                    let grid = clusters?;
                    let p = lerp(t.eye);
                    let depth = -p[2];
                    // The tile: P's place across the screen, 0 to 1.
                    let sx = (p[0] / (depth * self.half_extent.0)) * 0.5 + 0.5;
                    let sy = (p[1] / (depth * self.half_extent.1)) * 0.5 + 0.5;
                    let [tx, ty, slices] = grid.tiles.map(f64::from);
                    let slice = (depth.ln() - grid.depth[0]) * grid.depth[1];
                    let (fx, fy) = (sx * tx, sy * ty);
                    let edge = |f: f64, n: f64| {
                        let f = f.clamp(0.0, n);
                        (f - f.round()).abs() < 0.02 && f > 0.02 && f < n - 0.02
                    };
                    if edge(fx, tx) || edge(fy, ty) || edge(slice, slices) {
                        return None;
                    }
                    let cell = |f: f64, n: f64| (f.floor().max(0.0) as usize).min(n as usize - 1);
                    let (x, y, s) = (cell(fx, tx), cell(fy, ty), cell(slice, slices));
                    let c = (s * ty as usize + y) * tx as usize + x;
                    let (first, count) =
                        (grid.cells[2 * c] as usize, grid.cells[2 * c + 1] as usize);
                    let listed = &grid.cells[first..first + count];
                    for (i, light) in self.lights.iter().enumerate() {
                        let reaches = light.vector[3] == 0.0
                            || light.range.is_none_or(|r| {
                                let d = sub(p, [light.vector[0], light.vector[1], light.vector[2]]);
                                (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() < r
                            });
                        if reaches && self.draws[t.draw].lighting && !listed.contains(&(i as u32)) {
                            broken.borrow_mut().get_or_insert_with(|| {
                                format!("cluster {c} (of the point {p:?}) leaves out light {i}, which reaches it")
                            });
                        }
                    }
                    if count == 0 {
                        [0.0, 0.0, 0.0, 1.0]
                    } else {
                        // log2(1 + n) / log2(1 + 64) on the ramp of bands at 3, 2, 1.
                        let t = ((1.0 + count as f64).log2() / 65f64.log2()).clamp(0.0, 1.0);
                        let band = |b: f64| (1.5 - (4.0 * t - b).abs()).clamp(0.0, 1.0);
                        [band(3.0), band(2.0), band(1.0), 1.0]
                    }
                }
                _ => return None,
            };
            Some(rgba8(c.map(|k| k.clamp(0.0, 1.0))))
        };
        let values: Vec<Option<[u8; 4]>> = (-1..=h)
            .flat_map(|y| (-1..=w).map(move |x| (x, y)))
            .map(|(x, y)| value(x, y))
            .collect();
        let value_at = |x: i64, y: i64| values[((y + 1) * (w + 2) + x + 1) as usize];
        let out = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .map(|(x, y)| {
                let hit = at(x, y)?;
                let centre = value_at(x, y)?;
                let draw = self.triangles[hit.triangle].draw;
                for dy in -1..=1 {
                    for dx in -1..=1 {
                        let other = at(x + dx, y + dy)?;
                        let same = self.triangles[other.triangle].draw == draw;
                        if !same || (other.depth - hit.depth).abs() > 0.1 * hit.depth {
                            return None;
                        }
                        // A crease (a box's edge): where the rasterizer's
                        // coverage and the ray may pick either face.
                        // (The shadow texels' checker has its own edge rule.)
                        let near = value_at(x + dx, y + dy)?;
                        if !matches!(view, "shadow-texels" | "light-count")
                            && (0..4).any(|k| near[k].abs_diff(centre[k]) > 48)
                        {
                            return None;
                        }
                    }
                }
                Some(centre)
            })
            .collect();
        match broken.into_inner() {
            Some(e) => Err(e),
            None => Ok(out),
        }
    }

    /// [`SceneOracle::expected`], each pixel marked when a normal-mapped
    /// part wrote its colour last (Practice 7's bricks, whose minified
    /// normal map the GPUs filter with their own approximations).
    pub fn expected_marked(&self) -> Vec<Option<Mark>> {
        let (w, h) = (self.width as i64, self.height as i64);
        // One ray per pixel centre, with a border of one pixel around.
        let grid: Vec<Pixel> = (-1..=h)
            .flat_map(|y| (-1..=w).map(move |x| (x, y)))
            .map(|(x, y)| self.trace(x as f64 + 0.5, y as f64 + 0.5))
            .collect();
        let at = |x: i64, y: i64| &grid[((y + 1) * (w + 2) + x + 1) as usize];
        (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .map(|(x, y)| {
                let centre = at(x, y);
                if centre.uncertain {
                    return None;
                }
                for dy in -1..=1 {
                    for dx in -1..=1 {
                        let p = at(x + dx, y + dy);
                        let far = centre.depth.is_finite()
                            && (p.depth - centre.depth).abs() > 0.1 * centre.depth;
                        if p.wrote != centre.wrote || far {
                            return None;
                        }
                    }
                }
                Some(Mark {
                    color: centre.color,
                    normal_mapped: centre.normal_mapped,
                    layers: centre.wrote.len(),
                })
            })
            .collect()
    }
}
