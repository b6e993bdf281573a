//! Runs the draw-bound scene's frames on one side alone, for a profiler:
//! `cargo run --release -p farol-bench --example draw_bound_probe -- farol|bare [gl|wgpu-vulkan|wgpu-gl] [frames]`.
//! Prints the median frame; asserts nothing.

use farol_bench::{Backend, DRAW_BOUND_SIZE, FrameRunner, Headless, bare, draw_bound};

fn main() -> anyhow::Result<()> {
    farol_bench::steady_allocator();
    let args: Vec<String> = std::env::args().skip(1).collect();
    let side = args.first().map_or("farol", String::as_str);
    let backend = args
        .get(1)
        .and_then(|name| Backend::from_name(name))
        .unwrap_or(Backend::Gl);
    let frames: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(300);
    let mut world = draw_bound(10_000);
    let (w, h) = DRAW_BOUND_SIZE;
    let mut runner: Box<dyn FrameRunner> = if side == "bare" {
        bare::for_backend(backend, &world)?
    } else {
        Box::new(Headless::new(backend, w, h)?)
    };
    for _ in 0..10 {
        runner.frame(&mut world)?;
    }
    let mut times = Vec::with_capacity(frames);
    for _ in 0..frames {
        let t = std::time::Instant::now();
        runner.frame(&mut world)?;
        times.push(t.elapsed().as_secs_f64() * 1000.0);
    }
    times.sort_by(f64::total_cmp);
    println!(
        "{side} {}: median {:.3} ms",
        backend.label(),
        times[times.len() / 2]
    );
    Ok(())
}
