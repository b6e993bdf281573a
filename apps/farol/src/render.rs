//! `farol render`: one frame of a scene file, headless, to a PNG.

use std::path::Path;

use anyhow::{Context, Result};

use crate::backend::{self, Backend};

/// Renders `scene` at `time` seconds with `backend` and writes `out`; `seed`
/// replaces the scene's emitter seed.
pub fn run(scene: &Path, backend: Backend, out: &Path, time: f32, seed: Option<u64>) -> Result<()> {
    let mut file = farol_scene::SceneFile::load(scene)?;
    if let Some(seed) = seed {
        file.world.seed = seed;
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
