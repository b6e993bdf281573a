//! `cargo bench -p farol-bench`: criterion timings of the loader, the CPU cost
//! of a frame, the Practice-5 frame and the draw-bound scene through farol and
//! through the bare programs (interleaved), light scaling and time to first
//! frame, per backend; and 10,000 particles simulated and streamed against
//! a copy of the stream's bytes. The ratios (farol / bare, N lights / 1 light) are
//! printed by `farol bench`, which interleaves both sides frame by frame.

#![allow(missing_docs)] // criterion_group! generates undocumented items

use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use farol_bench::{Backend, FrameRunner, Headless, NullRenderer, bare, practice5};

fn loader(c: &mut Criterion) {
    // Before anything allocates: see farol_bench::steady_allocator.
    farol_bench::steady_allocator();
    let text = farol_mesh_xml::synthetic::course_bunny_sized();
    let mut g = c.benchmark_group("loader");
    g.throughput(Throughput::Bytes(text.len() as u64));
    g.bench_function("parse course-bunny-sized", |b| {
        b.iter(|| {
            farol_mesh_xml::parse_document(black_box(&text), Path::new("b.msh.xml"))
                .map(|d| d.buffers.len())
        })
    });
    g.finish();
}

fn cpu_frame(c: &mut Criterion) {
    c.bench_function("cpu/world_draw 1000 models 8 lights", |b| {
        let mut world = farol_bench::with_point_lights(800, 600, 8).expect("the demo scene loads");
        let (_, e) = world
            .entities()
            .find(|(_, e)| e.as_model().is_some())
            .expect("a model");
        let mesh = e.as_model().expect("a model").mesh.clone();
        for i in 1..1000 {
            world.add(farol_core::Entity::model(format!("{i}"), mesh.clone()));
        }
        let mut r = NullRenderer::default();
        b.iter(|| world.draw(&mut r).expect("the null renderer never fails"))
    });
}

/// farol and the bare program on the same backend, interleaved: each timed
/// frame of one side follows an untimed frame of the other, so both meet the
/// same drift of clocks, caches and neighbours (criterion times one function
/// at a time). A frame that fails stops the bench.
fn overhead(c: &mut Criterion, group: &str, make: &dyn Fn() -> farol_core::World, samples: usize) {
    let mut g = c.benchmark_group(group);
    g.sample_size(samples);
    for backend in Backend::GPUS {
        let mut world = make();
        let mut other = make();
        let cam = world
            .get(world.cameras()[0])
            .and_then(|e| e.as_camera())
            .map(|c| (c.viewport.width, c.viewport.height))
            .expect("the scene has a camera");
        let mut farol = Headless::new(backend, cam.0, cam.1).expect("the backend starts");
        let mut baseline = bare::for_backend(backend, &world).expect("the bare program starts");
        for side in ["farol", "bare"] {
            g.bench_function(format!("{}/{side}", backend.label()), |b| {
                b.iter_custom(|iters| {
                    let mut timed = Duration::ZERO;
                    for _ in 0..iters {
                        let (this, that): (&mut dyn FrameRunner, &mut dyn FrameRunner) =
                            if side == "farol" {
                                (&mut farol, baseline.as_mut())
                            } else {
                                (baseline.as_mut(), &mut farol)
                            };
                        that.frame(&mut other).expect("the other side draws");
                        let t = Instant::now();
                        this.frame(&mut world).expect("the frame draws");
                        timed += t.elapsed();
                    }
                    timed
                })
            });
        }
    }
    g.finish();
}

fn frames(c: &mut Criterion) {
    overhead(
        c,
        "frame 800x600 practice5",
        &|| practice5(800, 600).expect("the demo scene loads"),
        20,
    );
}

fn draw_bound(c: &mut Criterion) {
    overhead(
        c,
        "frame draw-bound 10000 models",
        &|| farol_bench::draw_bound(10_000),
        10,
    );
}

fn light_scaling(c: &mut Criterion) {
    let mut g = c.benchmark_group("frame 800x600 point lights");
    g.sample_size(10);
    for backend in Backend::GPUS {
        let mut farol = Headless::new(backend, 800, 600).expect("the backend starts");
        for n in [1, 2, 8, farol_core::MAX_LIGHTS, 64] {
            let mut world = farol_bench::with_point_lights(800, 600, n).expect("the scene builds");
            g.bench_function(format!("{}/{n}", backend.label()), |b| {
                b.iter(|| farol.frame(&mut world).expect("the frame draws"))
            });
        }
    }
    g.finish();
}

fn first_frame(c: &mut Criterion) {
    let mut g = c.benchmark_group("first frame 800x600");
    g.sample_size(10);
    for backend in Backend::GPUS {
        g.bench_function(backend.label(), |b| {
            b.iter(|| farol_bench::first_frame(backend, 800, 600).expect("the first frame draws"))
        });
    }
    g.finish();
}

/// 10,000 particles: one step of simulation and the stream written for a
/// camera, against the baseline of copying as many bytes as the stream
/// holds (the ratio is `farol bench --only particles`'s).
fn particles(c: &mut Criterion) {
    use farol_bench::particles::{STEP, steady_emitter, view};
    let mut g = c.benchmark_group("particles");
    let mut emitter = steady_emitter().expect("the scenario's ranges are valid");
    let view = view();
    let bytes = {
        let s = emitter.write_stream(0, &view).expect("particles");
        size_of_val(s.vertices()) + s.colors().map_or(0, size_of_val) + size_of_val(s.indices())
    };
    g.throughput(Throughput::Bytes(bytes as u64));
    g.bench_function("10000/simulate+write", |b| {
        b.iter(|| {
            emitter.update(STEP, farol_core::glam::Vec3::ZERO);
            emitter.write_stream(0, &view).map(|s| s.vertices().len())
        })
    });
    let source = vec![1u8; bytes];
    let mut sink = vec![0u8; bytes];
    g.bench_function("10000/baseline copy", |b| {
        b.iter(|| sink.copy_from_slice(black_box(&source)))
    });
    g.finish();
}

criterion_group!(
    benches,
    loader,
    particles,
    cpu_frame,
    frames,
    draw_bound,
    light_scaling,
    first_frame
);
criterion_main!(benches);
