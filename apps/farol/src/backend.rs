//! The backends `farol` can draw with: farol-backends's, the one place
//! farol chooses a backend (cargo features `gl` and `wgpu`; the CPU
//! reference is always there).

use anyhow::Result;
pub use farol_backends::{Backend, Headless};
use farol_core::World;

/// Renders `world` once, headless, into a `width × height` RGBA8 image.
pub fn render(
    backend: Backend,
    world: &mut World,
    width: u32,
    height: u32,
) -> Result<image::RgbaImage> {
    Ok(Headless::new(backend, width, height)?.render(world)?)
}
