//! `cargo bench -p farol-bench`: criterion timings of the loader, the CPU cost
//! of a frame, the Practice-5 frame through farol and through the bare
//! programs, light scaling and time to first frame, per backend. The ratios
//! (farol / bare, N lights / 1 light) are printed by `farol bench`, which
//! interleaves both sides in one process.

#![allow(missing_docs)] // criterion_group! generates undocumented items

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use farol_bench::{FarolFrames, FrameBackend, FrameRunner, NullRenderer, bare, practice5};

fn loader(c: &mut Criterion) {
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
        b.iter(|| world.draw(&mut r))
    });
}

fn frames(c: &mut Criterion) {
    let mut g = c.benchmark_group("frame 800x600 practice5");
    g.sample_size(20);
    for backend in FrameBackend::ALL {
        let mut world = practice5(800, 600).expect("the demo scene loads");
        let mut farol = FarolFrames::new(backend, 800, 600).expect("the backend starts");
        g.bench_function(format!("{}/farol", backend.name()), |b| {
            b.iter(|| farol.frame(&mut world))
        });
        let mut baseline = bare::for_backend(backend, &world).expect("the bare program starts");
        g.bench_function(format!("{}/bare", backend.name()), |b| {
            b.iter(|| baseline.frame(&mut world))
        });
    }
    g.finish();
}

fn light_scaling(c: &mut Criterion) {
    let mut g = c.benchmark_group("frame 800x600 point lights");
    g.sample_size(10);
    for backend in FrameBackend::ALL {
        let mut farol = FarolFrames::new(backend, 800, 600).expect("the backend starts");
        for n in [1, 2, 8, farol_core::MAX_LIGHTS, 64] {
            let mut world = farol_bench::with_point_lights(800, 600, n).expect("the scene builds");
            g.bench_function(format!("{}/{n}", backend.name()), |b| {
                b.iter(|| farol.frame(&mut world))
            });
        }
    }
    g.finish();
}

fn first_frame(c: &mut Criterion) {
    let mut g = c.benchmark_group("first frame 800x600");
    g.sample_size(10);
    for backend in FrameBackend::ALL {
        g.bench_function(backend.name(), |b| {
            b.iter(|| farol_bench::first_frame(backend, 800, 600))
        });
    }
    g.finish();
}

criterion_group!(
    benches,
    loader,
    cpu_frame,
    frames,
    light_scaling,
    first_frame
);
criterion_main!(benches);
