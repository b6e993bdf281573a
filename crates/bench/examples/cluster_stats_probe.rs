//! How many lights a fragment's cluster lists against how many reach it.
use farol_bench::{NullRenderer, with_ranged_lights};
use farol_core::glam::Vec3;

fn main() -> anyhow::Result<()> {
    for n in [16usize, 64, 256, 1024] {
        let mut world = with_ranged_lights(800, 600, n)?;
        world.set_clustering(farol_core::Clustering::Always);
        if let Ok(v) = std::env::var("FAROL_CLUSTERS") {
            let n: Vec<u32> = v.split(',').filter_map(|x| x.parse().ok()).collect();
            if let [x, y, s] = n[..] {
                world.set_cluster_settings(farol_core::ClusterSettings {
                    tiles_x: x,
                    tiles_y: y,
                    slices: s,
                });
            }
        }
        let build = farol_bench::grid_build_time(&world, 50)?;
        let mut null = NullRenderer::default();
        world.draw(&mut null)?;
        let state = world.state();
        let grid = &state.grid;
        let clusters = grid.settings().clusters();
        let pairs = grid.cells().len() - 2 * clusters;
        let (mut listed, mut reach, mut verts) = (0usize, 0usize, 0usize);
        let mut occupied = std::collections::HashSet::new();
        for (_, e) in world.entities() {
            let Some(model) = e.as_model() else { continue };
            let mv = state.view * e.transform.matrix();
            for part in &model.mesh.parts {
                for v in part.buffer.vertices() {
                    let p: Vec3 = mv.transform_point3(v.position);
                    let c = grid.cluster_of(p);
                    occupied.insert(c);
                    for (_, l) in grid.cluster_lights(c) {
                        listed += 1;
                        let d = l.vector.truncate() - p;
                        if l.range == 0.0 || d.length_squared() < l.range * l.range {
                            reach += 1;
                        }
                    }
                    verts += 1;
                }
            }
        }
        println!(
            "{n:5} lights: pairs {pairs:7}, per cluster {:.1}; at a vertex listed {:.1}, reaching {:.1}; occupied clusters {}, build {:?}",
            pairs as f64 / clusters as f64,
            listed as f64 / verts as f64,
            reach as f64 / verts as f64,
            occupied.len(),
            build
        );
    }
    demo_frames()
}

/// The CPU cost of a frame of `farol demo lights` (wandering lights: the
/// slices, and so the clusters' boxes, move every frame) into a null device.
fn demo_frames() -> anyhow::Result<()> {
    let mut world = farol_bench::many_lights(1024, 800, 600, 0.0, "")?;
    let mut null = NullRenderer::default();
    let mut times = Vec::new();
    for i in 0..40 {
        world.update(1.0 / 60.0);
        let t = std::time::Instant::now();
        world.draw(&mut null)?;
        if i >= 5 {
            times.push(t.elapsed());
        }
    }
    times.sort_unstable();
    println!(
        "demo lights 1024, World::draw into a null device: median {:?}",
        times[times.len() / 2]
    );
    Ok(())
}
