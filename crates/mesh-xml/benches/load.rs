//! Loader throughput on course-shaped files (MB/s), against the cost of reading
//! the same bytes with quick-xml alone (the floor any quick-xml loader pays).

#![allow(missing_docs)] // criterion_group! generates undocumented items

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use farol_mesh_xml::{parse_document, synthetic};
use quick_xml::Reader;
use quick_xml::events::Event;

fn scan_only(text: &str) -> usize {
    let mut r = Reader::from_str(text);
    let mut n = 0;
    loop {
        match r.read_event() {
            Ok(Event::Eof) | Err(_) => break n,
            Ok(Event::Text(t)) => n += t.len(),
            Ok(_) => n += 1,
        }
    }
}

fn bench(c: &mut Criterion) {
    let small = synthetic::course_bunny_sized();
    let large = farol_mesh_xml::write_document(
        &synthetic::uv_sphere(475, 756),
        farol_mesh_xml::NumberStyle::Fixed6,
    );
    for (name, text) in [("bunny-sized", &small), ("10x", &large)] {
        let mut g = c.benchmark_group(format!("load/{name}"));
        g.throughput(Throughput::Bytes(text.len() as u64));
        g.sample_size(20);
        g.bench_function("quick-xml scan only", |b| {
            b.iter(|| scan_only(black_box(text)))
        });
        g.bench_function("parse_document", |b| {
            b.iter(|| {
                parse_document(black_box(text), Path::new("bench.msh.xml")).map(|d| d.buffers.len())
            })
        });
        let doc = parse_document(text, Path::new("bench.msh.xml")).expect("generated file loads");
        g.bench_function("to_mesh", |b| {
            b.iter(|| black_box(&doc).to_mesh(Path::new("")).parts.len())
        });
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
