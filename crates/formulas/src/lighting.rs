//! The lighting formula on the CPU: the contract every backend's shader obeys,
//! written once in plain f32 arithmetic so tests can evaluate it per fragment.
//!
//! Per-fragment Blinn-Phong in eye space (the camera sits at the origin, looking
//! down −Z). With lights:
//!
//! ```text
//! diffuse = ambient, specular = 0
//! for each light:
//!     L = light.vector.xyz, att = 1
//!     if light.vector.w == 1:  L -= P;  att = 1 / (1 + linearAtt · |L|)
//!         (farol's, beyond the course; neither changes a light without them:)
//!         with a range r > 0:     att ·= range_window(|L|, r)
//!         a spot (cosOuter ≠ NO_CONE): att ·= spot_factor(dot(−normalize(L), axis), cosOuter, cosInner)
//!     L = normalize(L);  NdotL = max(N·L, 0)
//!     diffuse += NdotL · light.color · att
//!     if shininess > 0 and NdotL > 0:
//!         H = normalize(L − normalize(P));  specular += max(N·H, 0)^shininess · att
//! color = base · vec4(diffuse, 1) + vec4(specular, 0)     (base without lights)
//! ```
//!
//! Practice 7 adds, in the same program:
//!
//! ```text
//! normal map:  T = normalize(normalMatrix · tangent), B = cross(N, T),
//!              n = (2 · rgb − 1) · (s, s, 1),  N = normalize(n.x·T + n.y·B + n.z·N)
//!              (s: normalScale, glTF's normalTexture.scale; 1 for the course's maps)
//! base:        materialColor · vcolor · (texture(uv) or cube(object position))
//! environment: I = normalize(P) (eye space: the eye is the origin)
//!              c = mix(color, reflection.rgb, reflection.a)   reflection = cube(eyeToWorld · reflect(I, N))
//!              c = mix(c, refraction.rgb, refraction.a)       refraction = cube(eyeToWorld · refract(I, N, η))
//! ```
//!
//! The course computes `I = normalize(world position − eye)` and `n_w =
//! mat3(model) · n`; farol uses the proper normal matrix and normalises, and
//! looks up the same directions by turning the eye-space ones to world space
//! (a rotation commutes with `reflect` and `refract`; the tests compare it
//! with the world-space computation).

use glam::{Vec3, Vec4};

pub use farol_gpu::lights::{LightUniform, NO_CONE};

/// The smooth window a ranged light's attenuation is multiplied by: 1 at
/// the light, 0 from `range` on, with zero slope there:
///
/// ```text
/// window(d, r) = clamp(1 − (d / r)⁴, 0, 1)²
/// ```
///
/// It is the windowing function of Karis, *Real Shading in Unreal Engine
/// 4* (SIGGRAPH 2013), also Lagarde and de Rousiers, *Moving Frostbite to
/// Physically Based Rendering* (2014), eq. 26 (`smoothDistanceAtt`); farol
/// applies it to the course's `1 / (1 + k·d)` rather than to an inverse
/// square, which it leaves alone. The shaders write it the same way.
pub fn range_window(distance: f32, range: f32) -> f32 {
    let q = distance / range;
    let q2 = q * q;
    let w = (1.0 - q2 * q2).clamp(0.0, 1.0);
    w * w
}

/// A spot light's falloff across its cone's edge: 0 outside the outer
/// cone, 1 inside the inner one, a smoothstep between their cosines:
///
/// ```text
/// t = clamp((cosθ − cosOuter) / max(cosInner − cosOuter, 1e-4), 0, 1)
/// spot = t² · (3 − 2t)
/// ```
///
/// `cos_theta` is `dot(−normalize(L), axis)`, the cosine of the angle
/// between the axis and the way to the fragment. (GLSL's `smoothstep` is
/// undefined for equal edges, so the shaders write it out, as here: equal
/// angles give a hard edge.)
pub fn spot_factor(cos_theta: f32, cos_outer: f32, cos_inner: f32) -> f32 {
    let t = ((cos_theta - cos_outer) / (cos_inner - cos_outer).max(1e-4)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// What a fragment shader knows about one fragment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fragment {
    /// Eye-space position `P`.
    pub position: Vec3,
    /// Interpolated eye-space normal; normalized here, as the shader does.
    pub normal: Vec3,
    /// `materialColor × texture(uv)` (the material colour alone without texture).
    pub base_color: Vec4,
}

/// Shades one fragment by the formula above. `lights` is `lights[0..numLights]`;
/// an empty slice gives the base colour unlit. The result is not clamped: the
/// UNORM target clamps it (see [`to_rgba8`]).
pub fn shade(fragment: &Fragment, shininess: f32, ambient: Vec3, lights: &[LightUniform]) -> Vec4 {
    shade_shadowed(fragment, shininess, ambient, lights, &[])
}

/// [`shade`] with Practice 8's shadows: each `(i, visibility)` of `shadows`
/// multiplies light `i`'s attenuation by `visibility` ([`shadow_visibility`],
/// [`point_shadow_visibility`]: 0 in shadow, 1 lit, a fraction under PCF),
/// which drops its diffuse and specular in shadow and keeps the ambient and
/// every other light. (One of the course's students multiplies the whole
/// colour by the ambient instead; farol follows the others.)
pub fn shade_shadowed(
    fragment: &Fragment,
    shininess: f32,
    ambient: Vec3,
    lights: &[LightUniform],
    shadows: &[(usize, f32)],
) -> Vec4 {
    if lights.is_empty() {
        return fragment.base_color;
    }
    shade_some(
        fragment,
        shininess,
        ambient,
        lights.iter().enumerate(),
        shadows,
    )
}

/// [`shade_shadowed`] over some of a light set: `(index, light)` pairs in
/// ascending index order (what a cluster of [`crate::clusters::LightGrid`]
/// lists), the shadows naming indices of the whole set. With every light
/// of the set it is [`shade_shadowed`]; a light left out must be one that
/// adds nothing (a ranged light farther than its range), so the sum is
/// the same, term for term. At least one light is assumed: the base colour
/// is lit by the ambient even if the iterator is empty.
pub fn shade_some<'a>(
    fragment: &Fragment,
    shininess: f32,
    ambient: Vec3,
    lights: impl Iterator<Item = (usize, &'a LightUniform)>,
    shadows: &[(usize, f32)],
) -> Vec4 {
    let n = fragment.normal.normalize();
    let mut diffuse = ambient;
    let mut specular = 0.0f32;
    for (i, light) in lights {
        let visibility = shadows
            .iter()
            .filter(|&&(shadowed, _)| shadowed == i)
            .map(|&(_, v)| v)
            .product::<f32>();
        let t = light_terms(fragment.position, n, shininess, light, visibility);
        diffuse += t.diffuse;
        specular += t.specular;
    }
    fragment.base_color * diffuse.extend(1.0) + Vec4::new(specular, specular, specular, 0.0)
}

/// What one light adds to a fragment: its diffuse (`NdotL · color · att`)
/// and its specular (`max(N·H, 0)^shininess · att`, 0 without a highlight),
/// and the attenuation `att` they share (the distance's, the range's, the
/// spot's and `visibility`, the shadow's). `n` is the unit normal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LightTerms {
    /// `max(N · normalize(L), 0)`.
    pub n_dot_l: f32,
    /// The attenuation.
    pub att: f32,
    /// Added to the diffuse sum.
    pub diffuse: Vec3,
    /// Added to the specular sum.
    pub specular: f32,
}

/// [`LightTerms`] of `light` at eye-space point `p` with unit normal `n`
/// (the loop body of [`shade_some`]: the formula's one copy).
pub fn light_terms(
    p: Vec3,
    n: Vec3,
    shininess: f32,
    light: &LightUniform,
    visibility: f32,
) -> LightTerms {
    let mut l = light.vector.truncate();
    let mut att = 1.0;
    if light.vector.w == 1.0 {
        l -= p;
        let distance = l.length();
        att = 1.0 / (1.0 + light.linear_attenuation * distance);
        if light.range > 0.0 {
            att *= range_window(distance, light.range);
        }
        if light.cos_outer > NO_CONE {
            let cos_theta = (-l.normalize()).dot(light.spot_direction);
            att *= spot_factor(cos_theta, light.cos_outer, light.cos_inner);
        }
    }
    att *= visibility;
    let l = l.normalize();
    let n_dot_l = n.dot(l).max(0.0);
    let specular = if shininess > 0.0 && n_dot_l > 0.0 {
        let h = (l - p.normalize()).normalize();
        n.dot(h).max(0.0).powf(shininess) * att
    } else {
        0.0
    };
    LightTerms {
        n_dot_l,
        att,
        diffuse: n_dot_l * light.color * att,
        specular,
    }
}

/// Practice 8: how much of the shadowed light reaches a fragment, from the
/// shadow map. `map` is `shadowMatrix · (P, 1)` (the map's `(u, v, depth,
/// w)`), `n_dot_l` the fragment's `max(N · normalize(L), 0)` for that light,
/// `size` the map's texels and `depth(x, y)` its stored depth at texel
/// `(x, y)` (row 0 the bottom, as `v = 0`).
///
/// ```text
/// c = map.xyz / map.w
/// outside the map (u or v outside [0, 1], or depth past 1): 1, lit
/// b = bias + slopeBias · sqrt(1 − NdotL²) / max(NdotL, 0.1)    (tan θ, at most 10)
/// (x, y) = floor(c.xy · size)
/// for each tap (x + i, y + j), |i|, |j| ≤ pcf, clamped to the map:
///     lit += depth(tap) < c.z − b ? 0 : 1
/// visibility = lit / (2·pcf + 1)²
/// ```
///
/// With the course's values (`pcf` 0, no slope bias) that is its one test:
/// in shadow when the map's depth is less than `c.z − 0.0009`.
pub fn shadow_visibility(
    map: Vec4,
    n_dot_l: f32,
    bias: f32,
    slope_bias: f32,
    pcf: i32,
    size: (u32, u32),
    depth: impl Fn(u32, u32) -> f32,
) -> f32 {
    let c = map.truncate() / map.w;
    if !(c.x >= 0.0 && c.x <= 1.0 && c.y >= 0.0 && c.y <= 1.0 && c.z <= 1.0) {
        return 1.0;
    }
    let tan = (1.0 - n_dot_l * n_dot_l).max(0.0).sqrt() / n_dot_l.max(0.1);
    let b = bias + slope_bias * tan;
    let (w, h) = (size.0.max(1) as i32, size.1.max(1) as i32);
    let x = (c.x * w as f32).floor() as i32;
    let y = (c.y * h as f32).floor() as i32;
    percentage_closer(pcf, |i, j| {
        let tx = (x + i).clamp(0, w - 1) as u32;
        let ty = (y + j).clamp(0, h - 1) as u32;
        depth(tx, ty) >= c.z - b
    })
}

/// The share of the `(2r + 1)²` taps `(i, j)`, `|i|, |j| ≤ r` (`r = pcf`,
/// at least 0), that see the light, `lit(i, j)`: the shadow maps' PCF, in
/// the shaders' order.
fn percentage_closer(pcf: i32, lit: impl Fn(i32, i32) -> bool) -> f32 {
    let r = pcf.max(0);
    let mut seen = 0.0f32;
    for j in -r..=r {
        for i in -r..=r {
            if lit(i, j) {
                seen += 1.0;
            }
        }
    }
    let n = (2 * r + 1) as f32;
    seen / (n * n)
}

/// The cube-map face a direction `d` looks at, and its `(sc, tc, ma)`, by
/// the OpenGL specification's table (§8.13): the face of the largest
/// component (ties: X over Y over Z), `ma` its magnitude. Faces in layer
/// order: +X, −X, +Y, −Y, +Z, −Z.
pub fn cube_face(d: Vec3) -> (usize, f32, f32, f32) {
    let a = d.abs();
    if a.x >= a.y && a.x >= a.z {
        if d.x >= 0.0 {
            (0, -d.z, -d.y, a.x)
        } else {
            (1, d.z, -d.y, a.x)
        }
    } else if a.y >= a.z {
        if d.y >= 0.0 {
            (2, d.x, d.z, a.y)
        } else {
            (3, d.x, -d.z, a.y)
        }
    } else if d.z >= 0.0 {
        (4, d.x, -d.y, a.z)
    } else {
        (5, -d.x, -d.y, a.z)
    }
}

/// Beyond the course: how much of a point light reaches a fragment, from
/// its cube shadow map. `d` is the world-space vector from the light to the
/// fragment, `size` a face's side in texels, `depth(x, y)` the map's stored
/// depth at texel `(x, y)` of the six faces side by side (+X, −X, +Y, −Y,
/// +Z, −Z; row 0 the bottom).
///
/// ```text
/// (face, sc, tc, ma) = cube_face(d)          ma: the distance along the face's axis
/// outside (near, far): 1, lit
/// (x, y) = floor(((sc, tc)/ma + 1)/2 · size)
/// for each tap (x + i, y + j), |i|, |j| ≤ pcf, clamped to the face:
///     stored = the face's window depth there, back to a distance along the axis:
///              2·far·near / (far + near − (2·depth − 1)·(far − near))
///     lit += stored < ma − bias ? 0 : 1
/// visibility = lit / (2·pcf + 1)²
/// ```
///
/// The bias is in world units: a cube face's depth is not linear in
/// distance, so a constant depth bias would mean centimetres near the light
/// and metres far from it.
pub fn point_shadow_visibility(
    d: Vec3,
    near: f32,
    far: f32,
    bias: f32,
    pcf: i32,
    size: u32,
    depth: impl Fn(u32, u32) -> f32,
) -> f32 {
    let (face, sc, tc, ma) = cube_face(d);
    if !(ma > near && ma < far) {
        return 1.0;
    }
    let n = size.max(1) as i32;
    let x = (((sc / ma + 1.0) * 0.5) * n as f32).floor() as i32;
    let y = (((tc / ma + 1.0) * 0.5) * n as f32).floor() as i32;
    percentage_closer(pcf, |i, j| {
        let tx = (x + i).clamp(0, n - 1) + face as i32 * n;
        let ty = (y + j).clamp(0, n - 1);
        let z = 2.0 * depth(tx as u32, ty as u32) - 1.0;
        let stored = 2.0 * far * near / (far + near - z * (far - near));
        stored >= ma - bias
    })
}

/// The normal a normal map gives: `normalize(n.x·T + n.y·B + n.z·N)` with
/// `n = (2·texel − 1) · (scale, scale, 1)` (glTF's `normalTexture.scale`;
/// the course's maps are at 1), `N` the normalized `normal`, `T` the
/// normalized `tangent` and `B = cross(N, T)`. (Some of the course's
/// students multiply by the transpose of `(T, B, N)`, which turns the map
/// the wrong way.)
pub fn normal_mapped(normal: Vec3, tangent: Vec3, texel: Vec3, scale: f32) -> Vec3 {
    let n = normal.normalize();
    let t = tangent.normalize();
    let b = n.cross(t);
    let m = (2.0 * texel - Vec3::ONE) * Vec3::new(scale, scale, 1.0);
    (m.x * t + m.y * b + m.z * n).normalize()
}

/// GLSL's `reflect(i, n)`: `i − 2·dot(n, i)·n` (`n` normalized).
pub fn reflect(i: Vec3, n: Vec3) -> Vec3 {
    i - 2.0 * n.dot(i) * n
}

/// GLSL's `refract(i, n, eta)`: the refracted direction for incident `i`
/// and normal `n` (both normalized), or zero on total internal reflection.
pub fn refract(i: Vec3, n: Vec3, eta: f32) -> Vec3 {
    let d = n.dot(i);
    let k = 1.0 - eta * eta * (1.0 - d * d);
    if k < 0.0 {
        Vec3::ZERO
    } else {
        eta * i - (eta * d + k.sqrt()) * n
    }
}

/// Practice 7's mix: `c = mix(lit, reflection.rgb, reflection.a)`, then
/// `c = mix(c, refraction.rgb, refraction.a)`; alpha stays the lit colour's.
pub fn environment(lit: Vec4, reflection: Option<Vec4>, refraction: Option<Vec4>) -> Vec4 {
    let mut rgb = lit.truncate();
    for sample in [reflection, refraction].into_iter().flatten() {
        rgb = rgb.lerp(sample.truncate(), sample.w);
    }
    rgb.extend(lit.w)
}

/// Converts a colour to RGBA8 as a UNORM render target stores it: clamped to
/// `[0, 1]`, scaled by 255, rounded to nearest. No sRGB conversion. The scaling
/// is done in f64 so that, e.g., `0.7f32` (0.69999999) gives 178, not the 179
/// that f32 rounding of `178.4999…` to `178.5` would give.
pub fn to_rgba8(color: Vec4) -> [u8; 4] {
    color
        .clamp(Vec4::ZERO, Vec4::ONE)
        .to_array()
        .map(|c| (f64::from(c) * 255.0).round() as u8)
}

#[cfg(test)]
mod tests {

    #[test]
    fn the_range_window_and_the_spot_factor_at_known_points() {
        assert_eq!(range_window(0.0, 2.0), 1.0);
        // d = r/2: (1 − 1/16)² = (15/16)².
        assert!((range_window(1.0, 2.0) - (15.0f32 / 16.0).powi(2)).abs() < 1e-7);
        assert_eq!(range_window(2.0, 2.0), 0.0);
        assert_eq!(range_window(5.0, 2.0), 0.0);
        let (outer, inner) = (30f32.to_radians().cos(), 20f32.to_radians().cos());
        assert_eq!(spot_factor(1.0, outer, inner), 1.0);
        assert_eq!(spot_factor(inner, outer, inner), 1.0);
        assert_eq!(spot_factor(outer, outer, inner), 0.0);
        assert_eq!(spot_factor(0.0, outer, inner), 0.0);
        // Halfway between the cosines: smoothstep's 1/2.
        assert!((spot_factor(0.5 * (outer + inner), outer, inner) - 0.5).abs() < 1e-5);
        // Equal angles: a hard edge, no division by zero.
        assert_eq!(spot_factor(inner + 1e-3, inner, inner), 1.0);
        assert_eq!(spot_factor(inner - 1e-3, inner, inner), 0.0);
    }

    #[test]
    fn a_light_without_a_cone_or_a_range_shades_as_the_course_formula() {
        // The course's formula written out again, against shade, bit for bit.
        let light = LightUniform::new(
            Vec4::new(0.5, 1.0, -1.0, 1.0),
            Vec3::new(1.0, 0.8, 0.6),
            0.3,
        );
        let f = Fragment {
            position: Vec3::new(0.2, -0.1, -3.0),
            normal: Vec3::new(0.1, 0.9, 0.4),
            base_color: Vec4::new(0.9, 0.7, 0.5, 1.0),
        };
        let n = f.normal.normalize();
        let mut l = light.vector.truncate() - f.position;
        let att = 1.0 / (1.0 + light.linear_attenuation * l.length());
        l = l.normalize();
        let n_dot_l = n.dot(l).max(0.0);
        let diffuse = Vec3::splat(0.1) + n_dot_l * light.color * att;
        let h = (l - f.position.normalize()).normalize();
        let specular = n.dot(h).max(0.0).powf(16.0) * att;
        let want =
            f.base_color * diffuse.extend(1.0) + Vec4::new(specular, specular, specular, 0.0);
        assert_eq!(shade(&f, 16.0, Vec3::splat(0.1), &[light]), want);
        // A range it never reaches changes nothing visible; past it, the light is gone.
        let far = LightUniform {
            range: 1000.0,
            ..light
        };
        assert!(
            (shade(&f, 16.0, Vec3::splat(0.1), &[far]) - want)
                .abs()
                .max_element()
                < 1e-6
        );
        let near = LightUniform {
            range: 0.5,
            ..light
        };
        assert_eq!(
            shade(&f, 16.0, Vec3::splat(0.1), &[near]),
            f.base_color * Vec4::new(0.1, 0.1, 0.1, 1.0)
        );
    }

    use super::*;

    const BASE: Vec4 = Vec4::new(1.0, 0.7, 0.4, 1.0);

    fn frag(position: Vec3, normal: Vec3) -> Fragment {
        Fragment {
            position,
            normal,
            base_color: BASE,
        }
    }

    fn close(a: Vec4, b: Vec4) {
        assert!((a - b).abs().max_element() < 1e-5, "{a} != {b}");
    }

    #[test]
    fn no_lights_is_base_color() {
        let f = frag(Vec3::new(0.0, 0.0, -3.0), Vec3::Z);
        assert_eq!(shade(&f, 64.0, Vec3::splat(0.2), &[]), BASE);
    }

    #[test]
    fn directional_is_ambient_plus_cosine() {
        // Normal +Z; light toward (0, 1, 1): cos = 1/√2. Unnormalized normal on purpose.
        let f = frag(Vec3::new(0.0, 0.0, -3.0), Vec3::new(0.0, 0.0, 5.0));
        let light = LightUniform {
            vector: Vec4::new(0.0, 1.0, 1.0, 0.0),
            color: Vec3::new(1.0, 0.5, 0.0),
            linear_attenuation: 7.0, // ignored for directional lights
            ..LightUniform::default()
        };
        let c = 1.0 / 2f32.sqrt();
        let diffuse = Vec3::splat(0.2) + c * light.color;
        close(
            shade(&f, 0.0, Vec3::splat(0.2), &[light]),
            BASE * diffuse.extend(1.0),
        );
    }

    #[test]
    fn point_light_attenuates_with_distance() {
        // Light 4 units straight in front of the surface: N·L = 1, att = 1/(1 + 0.25·4) = 0.5.
        let f = frag(Vec3::new(0.0, 0.0, -6.0), Vec3::Z);
        let light = LightUniform {
            vector: Vec4::new(0.0, 0.0, -2.0, 1.0),
            color: Vec3::ONE,
            linear_attenuation: 0.25,
            ..LightUniform::default()
        };
        let expected = BASE * (Vec3::splat(0.1) + Vec3::splat(0.5)).extend(1.0);
        close(shade(&f, 0.0, Vec3::splat(0.1), &[light]), expected);
        // Shininess 10: H = normalize(L - normalize(P)) = normalize((0,0,1)+(0,0,1)) = N, so spec = att.
        close(
            shade(&f, 10.0, Vec3::splat(0.1), &[light]),
            expected + Vec4::new(0.5, 0.5, 0.5, 0.0),
        );
    }

    #[test]
    fn specular_needs_shininess_and_a_lit_side() {
        let f = frag(Vec3::new(0.0, 0.0, -2.0), Vec3::Z);
        let front = LightUniform {
            vector: Vec4::new(0.0, 0.0, 1.0, 0.0),
            color: Vec3::ONE,
            linear_attenuation: 0.0,
            ..LightUniform::default()
        };
        // Shininess 0: no specular even facing the light.
        close(shade(&f, 0.0, Vec3::ZERO, &[front]), BASE);
        // Facing: H = N so the highlight is full (1) whatever the exponent.
        close(
            shade(&f, 255.0, Vec3::ZERO, &[front]),
            BASE + Vec4::new(1.0, 1.0, 1.0, 0.0),
        );
        // Light behind the surface: N·L = 0, no diffuse and no specular.
        let behind = LightUniform {
            vector: Vec4::new(0.0, 0.0, -1.0, 0.0),
            ..front
        };
        close(
            shade(&f, 255.0, Vec3::ZERO, &[behind]),
            Vec4::new(0.0, 0.0, 0.0, 1.0),
        );
        // Oblique light at 60° from N: H halfway between L and V=(0,0,1), N·H = cos 30°.
        let oblique = LightUniform {
            vector: Vec4::new(3f32.sqrt() / 2.0, 0.0, 0.5, 0.0),
            ..front
        };
        let spec = (30f32.to_radians().cos()).powf(8.0);
        close(
            shade(&f, 8.0, Vec3::ZERO, &[oblique]),
            BASE * Vec4::new(0.5, 0.5, 0.5, 1.0) + Vec4::new(spec, spec, spec, 0.0),
        );
    }

    #[test]
    fn a_flat_normal_map_keeps_the_normal_and_a_tilted_one_turns_toward_the_tangent() {
        let (n, t) = (Vec3::new(0.0, 0.0, 2.0), Vec3::new(3.0, 0.0, 0.0));
        assert!(normal_mapped(n, t, Vec3::new(0.5, 0.5, 1.0), 1.0).abs_diff_eq(Vec3::Z, 1e-6));
        // (1, 0.5, 0.5) is +T; (0.5, 1, 0.5) is +B = cross(N, T) = +Y.
        assert!(normal_mapped(n, t, Vec3::new(1.0, 0.5, 0.5), 1.0).abs_diff_eq(Vec3::X, 1e-6));
        assert!(normal_mapped(n, t, Vec3::new(0.5, 1.0, 0.5), 1.0).abs_diff_eq(Vec3::Y, 1e-6));
        // The scale bends x and y only: (1, 0, 1) · (s, s, 1).
        let bent = Vec3::new(1.0, 0.5, 1.0);
        assert!(
            normal_mapped(n, t, bent, 1.0).abs_diff_eq(Vec3::new(1.0, 0.0, 1.0).normalize(), 1e-6)
        );
        assert!(normal_mapped(n, t, bent, 0.0).abs_diff_eq(Vec3::Z, 1e-6));
        assert!(
            normal_mapped(n, t, bent, 2.0).abs_diff_eq(Vec3::new(2.0, 0.0, 1.0).normalize(), 1e-6)
        );
    }

    #[test]
    fn reflect_and_refract_follow_glsl() {
        let i = Vec3::new(1.0, -1.0, 0.0).normalize();
        assert!(reflect(i, Vec3::Y).abs_diff_eq(Vec3::new(1.0, 1.0, 0.0).normalize(), 1e-6));
        // η = 1 goes straight on; Snell's law for η = 0.5: sin θt = η sin θi.
        assert!(refract(i, Vec3::Y, 1.0).abs_diff_eq(i, 1e-6));
        let r = refract(i, Vec3::Y, 0.5);
        assert!((r.length() - 1.0).abs() < 1e-6);
        assert!((r.x - 0.5 * i.x).abs() < 1e-6);
        // Total internal reflection: zero.
        assert_eq!(refract(i, Vec3::Y, 2.0), Vec3::ZERO);
    }

    #[test]
    fn environment_mixes_reflection_then_refraction_by_their_alpha() {
        let lit = Vec4::new(1.0, 0.0, 0.0, 0.5);
        assert_eq!(environment(lit, None, None), lit);
        let half_green = Vec4::new(0.0, 1.0, 0.0, 0.5);
        let blue = Vec4::new(0.0, 0.0, 1.0, 1.0);
        close(
            environment(lit, Some(half_green), None),
            Vec4::new(0.5, 0.5, 0.0, 0.5),
        );
        close(
            environment(lit, Some(half_green), Some(blue)),
            Vec4::new(0.0, 0.0, 1.0, 0.5),
        );
    }

    #[test]
    fn rgba8_clamps_and_rounds() {
        assert_eq!(to_rgba8(Vec4::new(-1.0, 0.5, 2.0, 1.0)), [0, 128, 255, 255]);
        assert_eq!(
            to_rgba8(Vec4::new(0.2, 0.0, 1.0 / 255.0, 0.0)),
            [51, 0, 1, 0]
        );
    }
}
