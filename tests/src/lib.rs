//! Helpers for farol's workspace-level conformance tests: a [`Renderer`] that
//! records what every draw would send to a GPU, so tests can evaluate the
//! lighting formula per vertex exactly as a shader would see it.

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
