//! Lights: directional and point, with linear attenuation.

use glam::{Mat4, Vec3, Vec4};

use crate::lighting::LightUniform;
use crate::shader::Shader;
use crate::state::State;
use crate::uniforms::{LightField, UniformId};

/// What kind of light this is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LightKind {
    /// Infinitely far away: only its direction matters (the sun).
    Directional,
    /// At its entity's position, attenuated with distance (a bulb).
    Point,
}

/// A light source. As an entity ([`crate::EntityKind::Light`]) its position is the
/// entity's; a directional light uses [`Light::direction`] instead.
///
/// Attenuation is `1 / (constant + linear · d + quadratic · d²)` with constant fixed
/// at 1 and quadratic at 0, as in the course.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Light {
    /// Directional or point.
    pub kind: LightKind,
    /// RGB colour (intensity may exceed 1).
    pub color: Vec3,
    /// Linear attenuation factor (point lights only).
    pub linear_attenuation: f32,
    /// World-space vector *toward* the light (directional lights only), e.g. (1, 1, 1).
    pub direction: Vec3,
    /// Disabled lights are left out of the frame's active lights.
    pub enabled: bool,
}

impl Light {
    /// A directional light shining from `direction` (the vector toward the light).
    pub fn directional(direction: Vec3, color: Vec3) -> Self {
        Self {
            kind: LightKind::Directional,
            color,
            linear_attenuation: 0.0,
            direction,
            enabled: true,
        }
    }

    /// A point light with linear attenuation `linear_attenuation`.
    pub fn point(color: Vec3, linear_attenuation: f32) -> Self {
        Self {
            kind: LightKind::Point,
            color,
            linear_attenuation,
            direction: Vec3::Z,
            enabled: true,
        }
    }

    /// The light as the shader sees it: `(view · (direction, 0))` for a directional
    /// light, `(view · (position, 1))` for a point light, with colour and attenuation.
    /// `position` is the light entity's world position.
    pub fn eye_space(&self, position: Vec3, view: &Mat4) -> LightUniform {
        let vector = match self.kind {
            LightKind::Directional => *view * self.direction.extend(0.0),
            LightKind::Point => *view * position.extend(1.0),
        };
        // w comes out exactly 0 or 1 from an affine view matrix; pin it so the
        // shader's `w == 1` test never sees rounding noise.
        let w = match self.kind {
            LightKind::Directional => 0.0,
            LightKind::Point => 1.0,
        };
        LightUniform {
            vector: Vec4::new(vector.x, vector.y, vector.z, w),
            color: self.color,
            linear_attenuation: self.linear_attenuation,
        }
    }

    /// Writes `lights[index]` (eye-space vector, colour, linear attenuation) for the
    /// state's view. `position` is the light entity's world position.
    pub fn prepare<S: Shader + ?Sized>(
        &self,
        index: usize,
        position: Vec3,
        state: &State,
        shader: &mut S,
    ) {
        let u = self.eye_space(position, &state.view);
        shader.write_vec4(UniformId::light(index, LightField::Vector), u.vector);
        shader.write_vec3(UniformId::light(index, LightField::Color), u.color);
        shader.write_float(
            UniformId::light(index, LightField::LinearAtt),
            u.linear_attenuation,
        );
    }
}

#[cfg(test)]
mod tests {
    use glam::Quat;

    use super::*;
    use crate::transform::Transform;

    fn close(a: Vec4, b: Vec4) {
        assert!((a - b).abs().max_element() < 1e-5, "{a} != {b}");
    }

    /// A camera at (3, 2, 0) turned +90° about Y, so it looks down world −X.
    fn view() -> Mat4 {
        let camera = Transform {
            position: Vec3::new(3.0, 2.0, 0.0),
            rotation: Quat::from_rotation_y(std::f32::consts::FRAC_PI_2),
            scale: Vec3::ONE,
        };
        camera.matrix().inverse()
    }

    #[test]
    fn directional_vector_is_rotated_not_translated() {
        let l = Light::directional(Vec3::new(-1.0, 0.0, 0.0), Vec3::ONE);
        // World −X is where the camera looks: eye −Z. Translation must not leak in.
        close(
            l.eye_space(Vec3::new(100.0, 5.0, 7.0), &view()).vector,
            Vec4::new(0.0, 0.0, -1.0, 0.0),
        );
        let l = Light::directional(Vec3::new(0.0, 1.0, 0.0), Vec3::ONE);
        close(
            l.eye_space(Vec3::ZERO, &view()).vector,
            Vec4::new(0.0, 1.0, 0.0, 0.0),
        );
    }

    #[test]
    fn point_vector_is_the_eye_space_position() {
        let l = Light::point(Vec3::ONE, 0.2);
        // World origin: 3 units in front of the camera (along its −Z) and 2 below.
        let u = l.eye_space(Vec3::ZERO, &view());
        close(u.vector, Vec4::new(0.0, -2.0, -3.0, 1.0));
        assert_eq!(u.linear_attenuation, 0.2);
        // The light's own direction field is ignored for point lights.
        let mut l2 = l;
        l2.direction = Vec3::X;
        assert_eq!(l2.eye_space(Vec3::ZERO, &view()), u);
    }

    #[test]
    fn prepare_writes_the_light_slot() {
        let mut block = crate::uniforms::UniformBlock::new();
        let state = State {
            view: view(),
            ..State::default()
        };
        let l = Light::point(Vec3::new(1.0, 0.0, 0.0), 0.2);
        l.prepare(2, Vec3::new(3.0, 2.0, -5.0), &state, &mut block);
        close(
            block.vec4(UniformId::light(2, LightField::Vector)),
            Vec4::new(5.0, 0.0, 0.0, 1.0),
        );
        assert_eq!(block.vec3(UniformId::light(2, LightField::Color)), Vec3::X);
        assert_eq!(block.float(UniformId::light(2, LightField::LinearAtt)), 0.2);
        assert_eq!(
            block.vec4(UniformId::light(1, LightField::Vector)),
            Vec4::ZERO
        );
    }
}
