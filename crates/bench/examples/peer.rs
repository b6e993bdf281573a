//! One side of `cargo xtask bench-peers`, in a process of its own (so that
//! its first frame is a cold one): `peer farol|seed|seed-16 N [WIDTH HEIGHT]` draws
//! the peers' scene ([`farol_bench::peers_scene`]: the bunny under N point
//! lights without a range) with farol's GL renderer or with the seed's
//! program ([`farol_bench::seed::SeedGl`]; `seed-16`: with farol's
//! `lights[16]`, [`farol_bench::seed::SeedGl::with_array`]) and prints one line, `first
//! MS median MS`: from nothing (context, compile, upload, draw, read back)
//! to the first frame, then the median of 30 frames after 5, each drawn
//! and waited for. Asserts nothing.

use std::time::{Duration, Instant};

use farol_bench::{Backend, FrameRunner, Headless, peers_scene, seed::SeedGl};

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: peer farol|seed|seed-16 N [WIDTH HEIGHT]";
    let side = args.first().map(String::as_str).unwrap_or("");
    let n: usize = args
        .get(1)
        .and_then(|a| a.parse().ok())
        .ok_or_else(|| anyhow::anyhow!(usage))?;
    let size = |i: usize, d: u32| args.get(i).and_then(|a| a.parse().ok()).unwrap_or(d);
    let (w, h) = (size(2, 800), size(3, 600));
    let mut world = peers_scene(w, h, n)?;
    let t = Instant::now();
    let mut runner: Box<dyn FrameRunner> = match side {
        "farol" => Box::new(Headless::new(Backend::Gl, w, h)?),
        "seed" => Box::new(SeedGl::new(&world)?),
        // The seed compiled with farol's lights[16] (the first 16 drawn).
        "seed-16" => Box::new(SeedGl::with_array(&world, farol_core::MAX_LIGHTS)?),
        _ => anyhow::bail!(usage),
    };
    runner.frame(&mut world)?;
    std::hint::black_box(runner.read()?);
    let first = t.elapsed();
    for _ in 0..5 {
        runner.frame(&mut world)?;
    }
    let mut times: Vec<Duration> = (0..30)
        .map(|_| {
            let t = Instant::now();
            runner.frame(&mut world).map(|()| t.elapsed())
        })
        .collect::<anyhow::Result<_>>()?;
    times.sort();
    println!(
        "first {:.1} median {:.3}",
        first.as_secs_f64() * 1e3,
        times[15].as_secs_f64() * 1e3
    );
    Ok(())
}
