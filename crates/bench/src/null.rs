//! A renderer that prepares every draw into a shader that keeps nothing: the
//! CPU cost of a frame without a GPU.

use farol_core::glam::{Mat3, Mat4, Vec3, Vec4};
use farol_core::uniforms::UniformId;
use farol_core::{Device, Draw, Location, Pass, Shader};

/// A shader that takes every uniform of core's layout and drops it.
#[derive(Debug, Default)]
pub struct NullShader;

impl Shader for NullShader {
    fn location(&self, name: &str) -> Option<Location> {
        UniformId::from_name(name).and_then(|id| self.uniform_location(id))
    }
    fn uniform_location(&self, id: UniformId) -> Option<Location> {
        Some(Location(id.index() as u32))
    }
    fn set_int(&mut self, _: Location, v: i32) {
        std::hint::black_box(v);
    }
    fn set_float(&mut self, _: Location, v: f32) {
        std::hint::black_box(v);
    }
    fn set_vec3(&mut self, _: Location, v: Vec3) {
        std::hint::black_box(v);
    }
    fn set_vec4(&mut self, _: Location, v: Vec4) {
        std::hint::black_box(v);
    }
    fn set_mat3(&mut self, _: Location, v: &Mat3) {
        std::hint::black_box(v);
    }
    fn set_mat4(&mut self, _: Location, v: &Mat4) {
        std::hint::black_box(v);
    }
}

/// A device that writes every draw's uniform groups, all three, into a
/// [`NullShader`].
#[derive(Debug, Default)]
pub struct NullRenderer {
    shader: NullShader,
    /// Draws seen.
    pub draws: usize,
}

impl Device for NullRenderer {
    type Error = farol_core::FrameError;
    fn begin_pass(&mut self, _: &Pass) -> Result<(), Self::Error> {
        Ok(())
    }
    fn program_interface(
        &self,
        _: farol_core::ShaderHandle,
    ) -> Option<&'static farol_core::ProgramInterface> {
        None
    }

    fn draw(&mut self, draw: &Draw<'_>) -> Result<(), Self::Error> {
        draw.uniforms.write_all(&mut self.shader);
        self.draws += 1;
        Ok(())
    }
}
