//! Helpers for farol's workspace-level conformance tests:
//!
//! - [`RecordingRenderer`] records what every draw would send to a GPU;
//! - [`probe`] ray-casts pixel centres against those draws and evaluates
//!   `farol_core::lighting::shade` there — the per-pixel oracle;
//! - [`scenes`] builds the test scenes every backend renders;
//! - [`compare`] measures two images against each other and saves evidence;
//! - [`display`] gives the window tests a display (Xvfb where there is none).

pub mod compare;
pub mod display;
pub mod fixtures;
pub mod probe;
pub mod scenes;

use std::convert::Infallible;

use farol_core::uniforms::UniformBlock;
use farol_core::{Camera, MeshPart, Renderer, State};

/// One recorded draw: the part drawn and the uniform block its material wrote.
#[derive(Debug, Clone)]
pub struct RecordedDraw {
    /// What was drawn.
    pub part: MeshPart,
    /// The uniforms of the draw, as [`farol_core::Material::prepare`] wrote them.
    pub uniforms: UniformBlock,
}

/// A renderer that draws nothing and records every draw.
#[derive(Debug, Default)]
pub struct RecordingRenderer {
    /// Cameras begun, in order.
    pub cameras: Vec<Camera>,
    /// Draws, in order.
    pub draws: Vec<RecordedDraw>,
}

impl Renderer for RecordingRenderer {
    type Error = Infallible;

    fn begin_camera(&mut self, camera: &Camera, _state: &State) -> Result<(), Infallible> {
        self.cameras.push(*camera);
        Ok(())
    }

    fn draw(&mut self, part: &MeshPart, state: &State) -> Result<(), Infallible> {
        let mut uniforms = UniformBlock::new();
        part.material.prepare(state, &mut uniforms);
        self.draws.push(RecordedDraw {
            part: part.clone(),
            uniforms,
        });
        Ok(())
    }
}

/// Records one `World::draw`.
pub fn record(world: &mut farol_core::World) -> RecordingRenderer {
    let mut r = RecordingRenderer::default();
    match world.draw(&mut r) {
        Ok(()) => r,
        Err(never) => match never {},
    }
}
