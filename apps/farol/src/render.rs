//! `farol render`: one frame of a scene file, headless, to a PNG.

use std::path::Path;

use anyhow::{Context, Result};

use crate::backend::{self, Backend};

/// Renders `scene` at `time` seconds with `backend` and writes `out`.
pub fn run(scene: &Path, backend: Backend, out: &Path, time: f32) -> Result<()> {
    let mut s = farol_scene::load(scene, time)?;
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
