//! How many lights a fragment's cluster lists against how many reach it.
use farol_bench::{NullRenderer, with_ranged_lights};
use farol_core::glam::Vec3;

fn main() -> anyhow::Result<()> {
    for n in [16usize, 64, 256, 1024] {
        let mut world = with_ranged_lights(800, 600, n)?;
        world.set_clustering(farol_core::Clustering::Always);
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
            "{n:5} lights: pairs {pairs:7}, per cluster {:.1}; at a vertex listed {:.1}, reaching {:.1}; occupied clusters {}",
            pairs as f64 / clusters as f64,
            listed as f64 / verts as f64,
            reach as f64 / verts as f64,
            occupied.len()
        );
    }
    Ok(())
}
