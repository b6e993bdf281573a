//! `farol_core::lighting::shade` (f32, the function every backend and the
//! reference are checked against) against an independent f64 implementation
//! of the same formula (`farol_conformance::formula64`), over a seeded random
//! sweep: 1 to MAX_LIGHTS lights of both kinds (a third of the point lights
//! with a range, a third spots), linear attenuation 0 to 1,
//! shininess 0, 1 and 255 (and values between), lights behind the surface,
//! textured and untextured bases.
//!
//! Tolerance: every channel within 1e-4 + 1e-5·|value| (the f32 rounding of
//! a sum of up to 16 terms, each with a power up to 255), and the RGBA8 value
//! a UNORM target stores within 1/255 (a rounding boundary can fall between
//! the two). The figures measured are printed.

use farol_conformance::formula64::{Light64, rgba8, shade64};
use farol_core::MAX_LIGHTS;
use farol_core::glam::{Vec3, Vec4};
use farol_core::lighting::{Fragment, LightUniform, shade, to_rgba8};

/// SplitMix64: small, seeded, the same sequence on every machine.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi), rounded to f32 (the values both sides use).
    fn f(&mut self, lo: f32, hi: f32) -> f32 {
        let unit = (self.next() >> 11) as f64 / (1u64 << 53) as f64;
        (f64::from(lo) + unit * f64::from(hi - lo)) as f32
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
    fn v3(&mut self, lo: f32, hi: f32) -> Vec3 {
        Vec3::new(self.f(lo, hi), self.f(lo, hi), self.f(lo, hi))
    }
}

fn d3(v: Vec3) -> [f64; 3] {
    v.to_array().map(f64::from)
}

fn d4(v: Vec4) -> [f64; 4] {
    v.to_array().map(f64::from)
}

#[test]
fn shade_agrees_with_an_independent_f64_formula() {
    let mut rng = Rng(0x5EED_F0A0_2026_1215);
    let cases = 40_000;
    let (mut worst, mut worst_rgba, mut behind, mut textured) = (0.0f64, 0u8, 0, 0);
    let (mut ranged, mut spots) = (0usize, 0usize);
    let mut kinds = [0usize; 2];
    let mut by_shininess = [0usize; 4];
    for case in 0..cases {
        // A fragment in front of the camera (eye space looks down −Z).
        let position = Vec3::new(rng.f(-2.0, 2.0), rng.f(-2.0, 2.0), rng.f(-8.0, -0.5));
        let normal = rng.v3(-1.0, 1.0) * rng.f(0.2, 3.0); // not unit: shade normalizes
        let material = Vec4::new(
            rng.f(0.0, 1.0),
            rng.f(0.0, 1.0),
            rng.f(0.0, 1.0),
            rng.f(0.2, 1.0),
        );
        let base = if rng.below(2) == 0 {
            textured += 1;
            material
                * Vec4::new(
                    rng.f(0.0, 1.0),
                    rng.f(0.0, 1.0),
                    rng.f(0.0, 1.0),
                    rng.f(0.0, 1.0),
                )
        } else {
            material
        };
        let shininess = match rng.below(4) {
            0 => 0.0,
            1 => 1.0,
            2 => 255.0,
            _ => rng.f(1.0, 255.0).round(),
        };
        by_shininess[match shininess {
            0.0 => 0,
            1.0 => 1,
            255.0 => 2,
            _ => 3,
        }] += 1;
        let ambient = rng.v3(0.0, 0.4);
        let count = 1 + rng.below(MAX_LIGHTS as u64) as usize;
        let unit_normal = normal.normalize();
        let lights: Vec<LightUniform> = (0..count)
            .map(|_| {
                let point = rng.below(2) == 0;
                kinds[usize::from(point)] += 1;
                let mut vector = if point {
                    (position + rng.v3(-5.0, 5.0)).extend(1.0)
                } else {
                    rng.v3(-1.0, 1.0).extend(0.0)
                };
                // A quarter of the lights are put behind the surface.
                if rng.below(4) == 0 {
                    let toward = if point {
                        vector.truncate() - position
                    } else {
                        vector.truncate()
                    };
                    if toward.dot(unit_normal) > 0.0 {
                        let flipped = toward - 2.0 * toward.dot(unit_normal) * unit_normal;
                        let v = if point { position + flipped } else { flipped };
                        vector = v.extend(vector.w);
                    }
                    behind += 1;
                }
                let mut light = LightUniform {
                    vector,
                    color: rng.v3(0.0, 1.0),
                    linear_attenuation: rng.f(0.0, 1.0),
                    ..LightUniform::default()
                };
                // farol's: a third of the point lights ranged, a third spots
                // (some both), aimed near the fragment so the cone's edge is hit.
                if point && rng.below(3) == 0 {
                    light.range = rng.f(1.0, 9.0);
                    ranged += 1;
                }
                if point && rng.below(3) == 0 {
                    let to_fragment = position - vector.truncate();
                    let axis = (to_fragment.normalize() + rng.v3(-0.5, 0.5)).normalize();
                    let outer = rng.f(5.0, 90.0);
                    let inner = rng.f(0.0, outer);
                    let cos = |deg: f32| (f64::from(deg).to_radians().cos().max(0.0)) as f32;
                    light.spot_direction = axis;
                    light.cos_outer = cos(outer);
                    light.cos_inner = cos(inner);
                    spots += 1;
                }
                light
            })
            .collect();
        let ours = shade(
            &Fragment {
                position,
                normal,
                base_color: base,
            },
            shininess,
            ambient,
            &lights,
        );
        let lights64: Vec<Light64> = lights
            .iter()
            .map(|l| Light64 {
                vector: d4(l.vector),
                color: d3(l.color),
                linear_attenuation: f64::from(l.linear_attenuation),
                range: (l.range > 0.0).then_some(f64::from(l.range)),
                visibility: 1.0,
                spot: (l.cos_outer > farol_core::lighting::NO_CONE).then(|| {
                    (
                        d3(l.spot_direction),
                        f64::from(l.cos_outer),
                        f64::from(l.cos_inner),
                    )
                }),
            })
            .collect();
        let theirs = shade64(
            d3(position),
            d3(normal),
            d4(base),
            f64::from(shininess),
            d3(ambient),
            &lights64,
        );
        for c in 0..4 {
            let (a, b) = (f64::from(ours[c]), theirs[c]);
            let error = (a - b).abs();
            worst = worst.max(error / (1.0 + b.abs()));
            assert!(
                error <= 1e-4 + 1e-5 * b.abs(),
                "case {case}, channel {c}: shade gives {a}, the f64 formula {b} \
                 ({count} lights, shininess {shininess})"
            );
        }
        let (q, r) = (to_rgba8(ours), rgba8(theirs));
        let off = (0..4).map(|c| q[c].abs_diff(r[c])).max().unwrap_or(0);
        worst_rgba = worst_rgba.max(off);
        assert!(off <= 1, "case {case}: RGBA8 {q:?} against {r:?}");
    }
    println!(
        "{cases} cases ({textured} textured; {} directional and {} point lights, {behind} put behind \
         the surface; shininess 0/1/255/other: {by_shininess:?}): worst difference {worst:.2e} \
         (relative to 1 + |value|), worst RGBA8 difference {worst_rgba}/255",
        kinds[0], kinds[1]
    );
    assert!(behind > cases / 4 && kinds.iter().all(|&k| k > cases));
    println!("{ranged} ranged lights, {spots} spot lights");
    assert!(ranged > cases / 2 && spots > cases / 2);
    assert!(by_shininess.iter().all(|&n| n > cases / 8));
}

#[test]
fn the_f64_formula_is_the_formula_on_known_values() {
    // A point light 4 units in front: N·L = 1, att = 1/(1 + 0.25·4) = 0.5,
    // H = N so the highlight is att whatever the exponent.
    let light = Light64::new([0.0, 0.0, -2.0, 1.0], [1.0, 1.0, 1.0], 0.25);
    let base = [1.0, 0.7, 0.4, 1.0];
    let c = shade64(
        [0.0, 0.0, -6.0],
        [0.0, 0.0, 2.0],
        base,
        10.0,
        [0.1; 3],
        &[light],
    );
    for (got, want) in c.iter().zip([0.6 + 0.5, 0.42 + 0.5, 0.24 + 0.5, 1.0]) {
        assert!((got - want).abs() < 1e-12, "{c:?}");
    }
    // Behind the surface: ambient only, no highlight.
    let behind = Light64 {
        vector: [0.0, 0.0, -1.0, 0.0],
        ..light
    };
    assert_eq!(
        shade64(
            [0.0, 0.0, -2.0],
            [0.0, 0.0, 1.0],
            base,
            255.0,
            [0.0; 3],
            &[behind]
        ),
        [0.0, 0.0, 0.0, 1.0]
    );
    // No lights: the base colour.
    assert_eq!(
        shade64([0.0; 3], [0.0, 0.0, 1.0], base, 8.0, [0.2; 3], &[]),
        base
    );
}
