//! `farol render`: one frame of a scene file, headless, to a PNG.

use std::path::Path;

use anyhow::{Context, Result};

use crate::backend::{self, Backend};

/// Renders `scene` at `time` seconds with `backend` and writes `out`; `seed`
/// replaces the scene's emitter seed. With `depth_map`, also writes the
/// frame's shadow map there, its depth as grey, one pixel a texel.
pub fn run(
    scene: &Path,
    backend: Backend,
    out: &Path,
    time: f32,
    seed: Option<u64>,
    depth_map: Option<&Path>,
) -> Result<()> {
    let mut file = farol_scene::SceneFile::load(scene)?;
    if let Some(seed) = seed {
        file.world.seed = seed;
    }
    if let Some(path) = depth_map {
        if !file.world.shadows {
            anyhow::bail!(
                "--depth-map {}: {} has no shadow map (set world.shadows = true)",
                path.display(),
                scene.display()
            );
        }
        // The map's size, so that each pixel shows one texel.
        let side = file.world.shadow_settings().size;
        let mut f = file.clone();
        f.render.size = [side, side];
        let mut s = f.build(scene, time)?;
        s.world.set_show_depth_map(true);
        let img = backend::render(backend, &mut s.world, side, side)?;
        if s.world.shadow_map().is_none() {
            anyhow::bail!(
                "--depth-map {}: {} casts no shadow (it needs an enabled directional light)",
                path.display(),
                scene.display()
            );
        }
        img.save(path)
            .with_context(|| format!("cannot write {}", path.display()))?;
        println!(
            "{}: shadow map {side}×{side} → {}",
            scene.display(),
            path.display()
        );
    }
    let mut s = file.build(scene, time)?;
    let img = backend::render(backend, &mut s.world, s.width, s.height)?;
    img.save(out)
        .with_context(|| format!("cannot write {}", out.display()))?;
    println!(
        "{}: {}×{} with {} → {}",
        scene.display(),
        s.width,
        s.height,
        backend.name(),
        out.display()
    );
    Ok(())
}
