//! The device contract's draw states, on every device: passes and draws
//! issued by hand through `farol_core::Device` (no world), each draw with
//! explicit `DrawParameters`: opaque, additive blending, the depth tests
//! `LESS`, `EQUAL`, `GREATER` and `ALWAYS`, depth writes off, colour writes
//! off, a scissor, front-face culling, an index range and instances. Every
//! device must draw what the states say at points whose colour follows from
//! them alone, and agree with the reference.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::sync::Arc;

use farol_conformance::devices::{Devices, HandFrame};
use farol_conformance::scenes;
use farol_core::glam::{Mat4, Vec2, Vec3, Vec4};
use farol_core::{
    Blend, Buffer, Builtin, Cull, DepthTest, Device, Draw, DrawGroups, DrawParameters,
    MAX_TEXTURES, Material, Pass, ProgramRef, ShaderHandle, State, Target, TextureBinding,
    Viewport,
};

const W: u32 = 64;
const H: u32 = 32;

/// A quad in NDC from (x0, y0) to (x1, y1), counter-clockwise (front-facing).
fn quad(x0: f32, y0: f32, x1: f32, y1: f32) -> Arc<Buffer> {
    Arc::new(scenes::quad(Vec2::new(x0, y0), Vec2::new(x1, y1), 0.0))
}

/// One draw of the frame: geometry, colour, NDC depth, states, indices, instances.
struct Step {
    geometry: Arc<Buffer>,
    color: Vec4,
    z: f32,
    parameters: DrawParameters,
    indices: std::ops::Range<u32>,
    instances: u32,
}

fn steps() -> Vec<Step> {
    let full = quad(-1.0, -1.0, 1.0, 1.0);
    let base = DrawParameters {
        blend: Blend::Opaque,
        ..DrawParameters::new(Viewport::full(W, H))
    };
    let step = |geometry: &Arc<Buffer>, color: [f32; 3], z: f32, parameters: DrawParameters| Step {
        geometry: Arc::clone(geometry),
        color: Vec3::from_array(color).extend(1.0),
        z,
        parameters,
        indices: 0..6,
        instances: 1,
    };
    vec![
        // Red everywhere at depth 0.75 (NDC 0.5), written.
        step(&full, [1.0, 0.0, 0.0], 0.5, base),
        // Green where the depth equals it: everywhere; no depth write.
        step(
            &full,
            [0.0, 1.0, 0.0],
            0.5,
            DrawParameters {
                depth_test: DepthTest::Equal,
                depth_write: false,
                ..base
            },
        ),
        // Blue where farther than what is stored, in the left half only.
        step(
            &full,
            [0.0, 0.0, 1.0],
            0.8,
            DrawParameters {
                depth_test: DepthTest::Greater,
                depth_write: false,
                scissor: Some(Viewport {
                    x: 0,
                    y: 0,
                    width: W / 2,
                    height: H,
                }),
                ..base
            },
        ),
        // Depth 0.25 in the bottom half, no colour.
        step(
            &quad(-1.0, -1.0, 1.0, 0.0),
            [1.0, 1.0, 0.0],
            -0.5,
            DrawParameters {
                color_write: false,
                ..base
            },
        ),
        // White at depth 0.5: only in the top half, nearer than 0.75 there.
        step(&full, [1.0, 1.0, 1.0], 0.0, base),
        // Front faces culled: a front-facing quad that would pass everywhere
        // draws nothing.
        step(
            &full,
            [1.0, 1.0, 0.0],
            -0.9,
            DrawParameters {
                depth_test: DepthTest::Always,
                cull: Cull::Front,
                ..base
            },
        ),
        // The first triangle only (below the diagonal y = x), twice, added.
        Step {
            indices: 0..3,
            instances: 2,
            ..step(
                &full,
                [0.25, 0.0, 0.25],
                -0.9,
                DrawParameters {
                    depth_test: DepthTest::Always,
                    depth_write: false,
                    blend: Blend::Add,
                    ..base
                },
            )
        },
    ]
}

/// The frame of [`steps`], issued by hand.
struct Steps;

impl HandFrame for Steps {
    fn run<D: Device>(&self, device: &mut D, _: ShaderHandle) -> Result<(), D::Error> {
        frame(device)
    }
}

/// The frame, on any device.
fn frame<D: Device>(device: &mut D) -> Result<(), D::Error> {
    let mut state = State::default();
    let mut groups = DrawGroups::default();
    let pass = Pass {
        target: Target::Screen,
        viewport: Viewport::full(W, H),
        clear_color: Some(Vec4::new(0.0, 0.0, 0.0, 1.0)),
        clear_depth: Some(1.0),
    };
    device.begin_pass(&pass)?;
    for s in steps() {
        let mut material = Material::with_color(s.color);
        material.set_lighting(false);
        state.model = Mat4::from_translation(Vec3::new(0.0, 0.0, s.z));
        let (uniforms, lights) = groups.record(&state, &material);
        device.draw(&Draw {
            parameters: s.parameters,
            program: ProgramRef::Builtin(Builtin::Unlit),
            uniforms,
            lights,
            textures: [TextureBinding::None; MAX_TEXTURES],
            geometry: &s.geometry,
            indices: s.indices,
            instances: s.instances,
            run: 0,
        })?;
    }
    device.end_pass(&pass)
}

#[test]
fn every_draw_state_does_what_it_says_on_every_device() {
    let images = Devices::new(W, H).run(&Steps);

    // (x, y, colour): what the states give, away from every edge. Added
    // twice, 0.25 of 255 is 127.5: within one either way.
    let added = |c: [i32; 3]| [(c[0] + 128).min(255), c[1], (c[2] + 128).min(255)];
    let expected = [
        (8, 4, [255, 255, 255]),      // top left: white, above the diagonal
        (20, 20, [0, 0, 255]),        // bottom left, above the diagonal: blue
        (8, 28, added([0, 0, 255])),  // bottom left, below it: blue + the added
        (44, 20, added([0, 255, 0])), // bottom right, below it: green + the added
        (56, 4, [255, 255, 255]),     // top right: white (and the added, saturated)
    ];
    for (name, img) in &images {
        for (x, y, want) in expected {
            let got = img.get_pixel(x, y).0;
            for c in 0..3 {
                assert!(
                    (i32::from(got[c]) - want[c]).abs() <= 1,
                    "{name}: pixel ({x}, {y}) is {got:?}, the states say {want:?}"
                );
            }
        }
        let d = farol_conformance::compare::images(img, &images[3].1, 1);
        assert!(
            d.beyond * 50 <= d.compared,
            "{name} against the reference: {d:?}"
        );
    }
}
