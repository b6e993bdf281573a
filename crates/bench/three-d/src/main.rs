//! three-d 0.19 drawing farol's many-lights benchmark scene
//! (`farol_bench::with_ranged_lights`): the Practice-5 bunny with N coloured
//! point lights on a shell around it, at 800 × 600, in a window (run it under
//! `xvfb-run -a` without a display).
//!
//! `farol-three-d-lights N BUNNY.msh.xml` prints one line: the first frame
//! (three-d builds its program for the light set there) and the median of 30
//! frames after 5, each drawn and waited for (`glFinish`), in milliseconds.
//!
//! What differs from farol's frame, as three-d has it: three-d's point
//! lights have no range (every light lights every fragment), and its
//! material is physically based (Cook-Torrance), not the course's
//! Blinn-Phong. The light positions, colours and linear attenuation, the
//! bunny and the camera are farol's.

use std::time::{Duration, Instant};

use three_d::*;

/// The `.msh.xml` file's first buffer: positions, normals, indices (the
/// three lists the bunny has, comma-separated inside their elements).
fn load_msh(path: &str) -> (Vec<Vec3>, Vec<Vec3>, Vec<u32>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let list = |tag: &str| -> Vec<f32> {
        let open = format!("<{tag}>");
        let start = text
            .find(&open)
            .unwrap_or_else(|| panic!("{path}: no <{tag}>"))
            + open.len();
        let end = start + text[start..].find('<').unwrap_or(0);
        text[start..end]
            .split(',')
            .filter_map(|v| v.trim().parse().ok())
            .collect()
    };
    let vec3s = |v: Vec<f32>| v.chunks_exact(3).map(|c| vec3(c[0], c[1], c[2])).collect();
    let indices = list("indices").into_iter().map(|i| i as u32).collect();
    (vec3s(list("coords")), vec3s(list("normals")), indices)
}

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args
        .next()
        .and_then(|a| a.parse().ok())
        .expect("usage: N BUNNY.msh.xml");
    let bunny = args.next().expect("usage: N BUNNY.msh.xml");
    let (positions, normals, indices) = load_msh(&bunny);
    let (mut lo, mut hi) = (
        vec3(f32::MAX, f32::MAX, f32::MAX),
        vec3(f32::MIN, f32::MIN, f32::MIN),
    );
    for p in &positions {
        lo = vec3(lo.x.min(p.x), lo.y.min(p.y), lo.z.min(p.z));
        hi = vec3(hi.x.max(p.x), hi.y.max(p.y), hi.z.max(p.z));
    }
    let centre = (lo + hi) * 0.5;
    let radius = (hi - lo).magnitude() * 0.5;

    let window = Window::new(WindowSettings {
        title: format!("three-d: {n} lights"),
        min_size: (800, 600),
        max_size: Some((800, 600)),
        ..Default::default()
    })
    .expect("a window (xvfb-run -a without a display)");
    let context = window.gl();
    let mesh = CpuMesh {
        positions: Positions::F32(positions),
        normals: Some(normals),
        indices: Indices::U32(indices),
        ..Default::default()
    };
    let model = Gm::new(
        Mesh::new(&context, &mesh),
        PhysicalMaterial::new_opaque(
            &context,
            &CpuMaterial {
                albedo: Srgba::new(255, 178, 102, 255),
                roughness: 0.3,
                ..Default::default()
            },
        ),
    );
    // farol_bench::with_ranged_lights: a Fibonacci sphere of 1.3 radii.
    let mut lights = Vec::with_capacity(n);
    for i in 0..n {
        let y = 1.0 - 2.0 * (i as f32 + 0.5) / n as f32;
        let a = i as f32 * 2.399_963;
        let r = (1.0 - y * y).max(0.0).sqrt();
        let position = centre + vec3(r * a.cos(), y, r * a.sin()) * (1.3 * radius);
        let hue = i as f32 * 0.618_034 * std::f32::consts::TAU;
        let c = [0.0f32, 2.1, 4.2].map(|o| (127.5 * (0.5 + 0.5 * (hue + o).cos())) as u8);
        lights.push(PointLight::new(
            &context,
            1.0,
            Srgba::new(c[0], c[1], c[2], 255),
            position,
            Attenuation {
                constant: 1.0,
                linear: 0.2,
                quadratic: 0.0,
            },
        ));
    }
    let ambient = AmbientLight::new(&context, 0.2, Srgba::WHITE);
    // The bunny framed as the Practice-5 camera frames it, from 20° above.
    let eye = centre + vec3(0.0, 0.342, 0.940) * (radius / (30f32.to_radians().tan()) * 1.1);
    let mut frame = 0;
    let mut first = Duration::ZERO;
    let mut times = Vec::new();
    window.render_loop(move |input| {
        let camera = Camera::new_perspective(
            input.viewport,
            eye,
            centre,
            vec3(0.0, 1.0, 0.0),
            degrees(60.0),
            0.01,
            100.0,
        );
        let start = Instant::now();
        let mut all: Vec<&dyn Light> = lights.iter().map(|l| l as &dyn Light).collect();
        all.push(&ambient);
        input
            .screen()
            .clear(ClearState::color_and_depth(0.0, 0.0, 0.0, 1.0, 1.0))
            .render(&camera, &model, &all);
        // SAFETY: a plain GL call on the current context.
        unsafe { context.finish() };
        let t = start.elapsed();
        if frame == 0 {
            first = t;
        } else if frame > 5 {
            times.push(t);
        }
        frame += 1;
        let done = times.len() == 30;
        if done {
            times.sort_unstable();
            println!(
                "three-d 0.19, {n} lights: first frame {:.1} ms, median {:.2} ms",
                first.as_secs_f64() * 1e3,
                times[15].as_secs_f64() * 1e3
            );
        }
        FrameOutput {
            exit: done,
            swap_buffers: true,
            ..Default::default()
        }
    });
}
