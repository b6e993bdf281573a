//! Streamed geometry on every device: a buffer rewritten between frames
//! (`Buffer::rewrite`, what a particle system does every frame) is drawn as
//! rewritten, by the same GPU copy while it fits, and by a larger one when it
//! grows — never as a second upload beside the first.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::sync::Arc;

use farol_core::glam::{Vec2, Vec3, Vec4};
use farol_core::{Buffer, Entity, EntityId, Material, Mesh, Vertex, World};

const W: u32 = 64;
const H: u32 = 32;

/// Quads in the z = 0 plane, each from `x0` to `x1` across the full height.
fn quads(spans: &[(f32, f32)]) -> (Vec<Vertex>, Vec<u32>) {
    let mut vertices = Vec::new();
    let mut indices = Vec::new();
    for &(x0, x1) in spans {
        let base = vertices.len() as u32;
        for (x, y) in [(x0, -1.0), (x1, -1.0), (x1, 1.0), (x0, 1.0)] {
            vertices.push(Vertex::new(Vec3::new(x, y, 0.0), Vec2::ZERO, Vec3::Z));
        }
        indices.extend([0, 1, 2, 0, 2, 3].map(|i| base + i));
    }
    (vertices, indices)
}

/// The three frames: the left half, then the right half (same size), then
/// both outer quarters and the middle (more vertices than the copy holds).
const FRAMES: [&[(f32, f32)]; 3] = [
    &[(-1.0, 0.0)],
    &[(0.0, 1.0)],
    &[(-1.0, -0.5), (-0.25, 0.25), (0.5, 1.0)],
];

fn world() -> (World, EntityId) {
    let mut w = World::new();
    let camera = farol_conformance::scenes::ortho_camera(W, H);
    w.add(Entity::camera("cam", camera).with_position(Vec3::new(0.0, 0.0, 5.0)));
    let (v, i) = quads(FRAMES[0]);
    let mut mesh = Mesh::new();
    let mut m = Material::with_color(Vec4::new(1.0, 0.0, 0.0, 1.0));
    m.set_lighting(false);
    mesh.add_buffer(Arc::new(Buffer::new(v, i).unwrap()), m);
    let id = w.add(Entity::model("stream", Arc::new(mesh)));
    (w, id)
}

/// Rewrites the model's buffer in place for `frame`.
fn stream(world: &mut World, id: EntityId, frame: usize) {
    let model = world.get_mut(id).unwrap().as_model_mut().unwrap();
    let mesh = Arc::get_mut(&mut model.mesh).expect("the world holds the only Arc");
    let buffer = Arc::get_mut(&mut mesh.parts[0].buffer).expect("devices hold no Arc");
    let (v, i) = quads(FRAMES[frame]);
    buffer.rewrite(&v, &i).unwrap();
    assert_eq!(buffer.generation(), frame as u64);
}

/// Whether pixel column `x`'s centre lies in one of `spans` (NDC).
fn covered(x: u32, spans: &[(f32, f32)]) -> bool {
    let ndc = (x as f32 + 0.5) / W as f32 * 2.0 - 1.0;
    spans.iter().any(|&(a, b)| ndc > a && ndc < b)
}

#[test]
fn a_rewritten_buffer_draws_as_rewritten_on_every_device() {
    let devices = farol_backends::Backend::ALL.map(|backend| {
        let mut r = farol_backends::Headless::new(backend, W, H).unwrap();
        let frame = move |w: &mut World| {
            let img = r.render(w).unwrap();
            // The reference keeps no GPU copies: `None`.
            (img, r.gpu_buffer_count())
        };
        (backend.label(), frame)
    });
    for (name, mut frame) in devices {
        let (mut world, id) = world();
        for (f, spans) in FRAMES.iter().enumerate() {
            if f > 0 {
                stream(&mut world, id, f);
            }
            let (img, copies) = frame(&mut world);
            if let Some(copies) = copies {
                assert_eq!(copies, 1, "{name}, frame {f}: one GPU copy, rewritten");
            }
            for x in 0..W {
                let want = if covered(x, spans) {
                    [255, 0, 0, 255]
                } else {
                    [0, 0, 0, 255]
                };
                assert_eq!(
                    img.get_pixel(x, H / 2).0,
                    want,
                    "{name}, frame {f}: column {x}"
                );
            }
        }
    }
}
