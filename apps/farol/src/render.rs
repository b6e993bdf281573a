//! `farol render`: one frame of a scene file, headless, to a PNG.

use std::path::Path;

use anyhow::{Context, Result};

use crate::backend::{self, Backend};

/// How `farol render` draws its frame.
#[derive(Debug, Clone, Copy, Default)]
pub struct Options<'a> {
    /// Animations advanced to this time, in seconds.
    pub time: f32,
    /// Replaces the scene's emitter seed.
    pub seed: Option<u64>,
    /// Also writes the frame's shadow map there, its depth as grey, one
    /// pixel a texel.
    pub depth_map: Option<&'a Path>,
    /// Draws this debug view instead of the shading.
    pub view: Option<farol_core::DebugView>,
    /// The bone the bone-weight view shows.
    pub bone: u32,
}

/// Renders `scene` with `backend` as `options` say and writes `out`.
pub fn run(scene: &Path, backend: Backend, out: &Path, options: Options<'_>) -> Result<()> {
    let Options {
        time,
        seed,
        depth_map,
        view,
        bone,
    } = options;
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
    s.world.set_debug_view(view);
    s.world.set_debug_bone(bone);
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
