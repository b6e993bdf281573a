//! The Practice-5 formula a second time, in plain f64 arithmetic on arrays,
//! written straight from its statement and sharing no code with
//! `farol_core::lighting::shade`: the independent check of that function
//! (`tests/tests/conformance/formula.rs`) and the shading of the end-to-end oracle
//! (`crate::scene_oracle`).
//!
//! ```text
//! diffuse = ambient, specular = 0
//! for each light: L = light.vector.xyz, att = 1
//!     if w == 1: L -= P, att = 1 / (1 + linearAtt·|L|)
//!     att *= visibility (Practice 8: the share of the shadow map's taps lit)
//!     NdotL = max(N · normalize(L), 0);  diffuse += NdotL · color · att
//!     if shininess > 0 and NdotL > 0:
//!         H = normalize(normalize(L) − normalize(P));  specular += max(N·H, 0)^shininess · att
//! out = base · (diffuse, 1) + (specular, specular, specular, 0); base without lights
//! ```

/// A three-vector.
pub type V3 = [f64; 3];
/// A four-vector.
pub type V4 = [f64; 4];

/// One light in eye space: `(direction toward it, 0)` or `(position, 1)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Light64 {
    /// The eye-space vector.
    pub vector: V4,
    /// RGB colour.
    pub color: V3,
    /// Linear attenuation.
    pub linear_attenuation: f64,
    /// farol's range (`None`: the course's unbounded light).
    pub range: Option<f64>,
    /// farol's spot cone: the eye-space axis (unit) and the cosines of the
    /// outer and inner half-angles.
    pub spot: Option<(V3, f64, f64)>,
    /// Practice 8: the share of the shadow map's taps that see this light
    /// (1: lit); its diffuse and specular are scaled by it.
    pub visibility: f64,
}

impl Light64 {
    /// The course's light: no range, no cone.
    pub fn new(vector: V4, color: V3, linear_attenuation: f64) -> Self {
        Self {
            vector,
            color,
            linear_attenuation,
            range: None,
            spot: None,
            visibility: 1.0,
        }
    }
}

fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn length(a: V3) -> f64 {
    dot(a, a).sqrt()
}

fn normalize(a: V3) -> V3 {
    let l = length(a);
    [a[0] / l, a[1] / l, a[2] / l]
}

/// The formula at eye-space position `p` with (unnormalized) normal `n` and
/// base colour `base` (material colour × texel).
pub fn shade64(p: V3, n: V3, base: V4, shininess: f64, ambient: V3, lights: &[Light64]) -> V4 {
    if lights.is_empty() {
        return base;
    }
    let n = normalize(n);
    let mut diffuse = ambient;
    let mut specular = 0.0;
    for light in lights {
        let mut l = [light.vector[0], light.vector[1], light.vector[2]];
        let mut att = 1.0;
        if light.vector[3] == 1.0 {
            l = sub(l, p);
            let d = length(l);
            att = 1.0 / (1.0 + light.linear_attenuation * d);
            // Karis 2013's window, written out again here in f64.
            if let Some(r) = light.range {
                let w = (1.0 - (d / r).powi(4)).clamp(0.0, 1.0);
                att *= w * w;
            }
            if let Some((axis, cos_outer, cos_inner)) = light.spot {
                let to_fragment = normalize([-l[0], -l[1], -l[2]]);
                let t = ((dot(to_fragment, axis) - cos_outer) / (cos_inner - cos_outer).max(1e-4))
                    .clamp(0.0, 1.0);
                att *= t * t * (3.0 - 2.0 * t);
            }
        }
        att *= light.visibility;
        let l = normalize(l);
        let n_dot_l = dot(n, l).max(0.0);
        for (d, c) in diffuse.iter_mut().zip(light.color) {
            *d += n_dot_l * c * att;
        }
        if shininess > 0.0 && n_dot_l > 0.0 {
            let h = normalize(sub(l, normalize(p)));
            specular += dot(n, h).max(0.0).powf(shininess) * att;
        }
    }
    [
        base[0] * diffuse[0] + specular,
        base[1] * diffuse[1] + specular,
        base[2] * diffuse[2] + specular,
        base[3],
    ]
}

/// An RGBA colour as a UNORM target stores it: clamped, × 255, rounded.
pub fn rgba8(c: V4) -> [u8; 4] {
    c.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8)
}
