//! Lights: the course's directional and point lights with linear
//! attenuation, and farol's spot lights and light ranges.

use glam::{Mat4, Vec3, Vec4};

use crate::lighting::LightUniform;
use crate::shader::Shader;

/// What kind of light this is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LightKind {
    /// Infinitely far away: only its direction matters (the sun).
    Directional,
    /// At its entity's position, attenuated with distance (a bulb).
    Point,
    /// At its entity's position, shining along [`Light::direction`] inside
    /// a cone (farol's, beyond the course): attenuated as a point light and
    /// by [`crate::lighting::spot_factor`] across the cone's edge.
    Spot,
}

/// A light's parameter out of range ([`Light::check`], [`Light::spot`],
/// [`Light::with_range`]).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum LightError {
    /// A range that is negative, zero, infinite or NaN.
    #[error("light range {0} is not a positive finite number")]
    Range(f32),
    /// A cone angle outside 0–90°.
    #[error("spot cone angle {0}° is outside 0–90°")]
    Angle(f32),
    /// An outer cone angle smaller than the inner one.
    #[error("spot outer angle {outer}° is smaller than its inner angle {inner}°")]
    Cone {
        /// The inner angle, degrees.
        inner: f32,
        /// The outer angle, degrees.
        outer: f32,
    },
    /// A direction of length 0 (or not finite).
    #[error("light direction {0} has no length")]
    Direction(Vec3),
}

/// A light source. As an entity ([`crate::entity::EntityKind::Light`]) its position is the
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
    /// World-space vector *toward* the light for a directional light, e.g.
    /// (1, 1, 1); the axis the cone shines along for a spot light. Point
    /// lights ignore it.
    pub direction: Vec3,
    /// Disabled lights are left out of the frame's active lights.
    pub enabled: bool,
    /// A spot light's inner cone half-angle, degrees: full light inside it.
    pub inner_angle: f32,
    /// A spot light's outer cone half-angle, degrees: no light outside it.
    pub outer_angle: f32,
    /// Point and spot lights: the distance at which the light reaches 0
    /// ([`crate::lighting::range_window`]); `None`, the course's unbounded
    /// light, exactly as before. Directional lights ignore it.
    pub range: Option<f32>,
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
            inner_angle: 0.0,
            outer_angle: 0.0,
            range: None,
        }
    }

    /// A spot light shining along `direction` (world space), full inside
    /// `inner_angle` and dark outside `outer_angle` (half-angles, degrees,
    /// `0 ≤ inner ≤ outer ≤ 90`), attenuated as a point light.
    pub fn spot(
        direction: Vec3,
        color: Vec3,
        linear_attenuation: f32,
        inner_angle: f32,
        outer_angle: f32,
    ) -> Result<Self, LightError> {
        let light = Self {
            kind: LightKind::Spot,
            direction,
            inner_angle,
            outer_angle,
            ..Self::point(color, linear_attenuation)
        };
        light.check()?;
        Ok(light)
    }

    /// This light with a range ([`Light::range`]), checked.
    pub fn with_range(self, range: f32) -> Result<Self, LightError> {
        let light = Self {
            range: Some(range),
            ..self
        };
        light.check()?;
        Ok(light)
    }

    /// Whether the light's parameters make sense: a positive finite range;
    /// for a spot, angles within 0–90° with the outer one not smaller than
    /// the inner one; for a spot or a directional light, a direction with
    /// a length. (The fields are public: [`crate::world::World::draw`] leaves a
    /// light that fails out of the frame, with one warning; a scene file's
    /// is refused with its key.)
    pub fn check(&self) -> Result<(), LightError> {
        if let Some(r) = self.range
            && !(r.is_finite() && r > 0.0)
        {
            return Err(LightError::Range(r));
        }
        if self.kind != LightKind::Point {
            let length = self.direction.length();
            if !(length.is_finite() && length > 0.0) {
                return Err(LightError::Direction(self.direction));
            }
        }
        if self.kind == LightKind::Spot {
            for a in [self.inner_angle, self.outer_angle] {
                if !(0.0..=90.0).contains(&a) {
                    return Err(LightError::Angle(a));
                }
            }
            if self.outer_angle < self.inner_angle {
                return Err(LightError::Cone {
                    inner: self.inner_angle,
                    outer: self.outer_angle,
                });
            }
        }
        Ok(())
    }

    /// A point light with linear attenuation `linear_attenuation`.
    pub fn point(color: Vec3, linear_attenuation: f32) -> Self {
        Self {
            kind: LightKind::Point,
            color,
            linear_attenuation,
            direction: Vec3::Z,
            enabled: true,
            inner_angle: 0.0,
            outer_angle: 0.0,
            range: None,
        }
    }

    /// The light as the shader sees it: `(view · (direction, 0))` for a directional
    /// light, `(view · (position, 1))` for a point or spot light, with colour and
    /// attenuation; a spot's axis in eye space with its cone's cosines, and the
    /// range (0: none). `position` is the light entity's world position.
    pub fn eye_space(&self, position: Vec3, view: &Mat4) -> LightUniform {
        // w comes out exactly 0 or 1 from an affine view matrix; it is
        // pinned so the shader's `w == 1` test never sees rounding noise.
        let at = |v: Vec4, w: f32| (*view * v).truncate().extend(w);
        let course = LightUniform::new(
            match self.kind {
                LightKind::Directional => at(self.direction.extend(0.0), 0.0),
                LightKind::Point | LightKind::Spot => at(position.extend(1.0), 1.0),
            },
            self.color,
            self.linear_attenuation,
        );
        match self.kind {
            LightKind::Directional => course,
            LightKind::Point => LightUniform {
                range: self.range.unwrap_or(0.0),
                ..course
            },
            LightKind::Spot => LightUniform {
                range: self.range.unwrap_or(0.0),
                spot_direction: at(self.direction.extend(0.0), 0.0)
                    .truncate()
                    .normalize_or_zero(),
                cos_outer: cone_cos(self.outer_angle),
                cos_inner: cone_cos(self.inner_angle),
                ..course
            },
        }
    }

    /// Whether it has a range or a cone: [`LightUniform::shaped`] of its
    /// [`Light::eye_space`] in any view (a spot's cone cosine is never below
    /// 0; a directional light's range is dropped), asked without building
    /// one, since every lit draw asks.
    pub fn shaped(&self) -> bool {
        match self.kind {
            LightKind::Directional => false,
            LightKind::Point => self.range.is_some_and(|r| r > 0.0),
            LightKind::Spot => true,
        }
    }

    /// Writes `lights[index]`, its [`Light::eye_space`] record, for the
    /// camera's `view`. `position` is the light entity's world position.
    pub fn prepare<S: Shader + ?Sized>(
        &self,
        index: usize,
        position: Vec3,
        view: &Mat4,
        shader: &mut S,
    ) {
        shader.write_light(index, &self.eye_space(position, view));
    }
}

/// A light that takes part in this frame, with its entity's world position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActiveLight {
    /// The light's parameters.
    pub light: Light,
    /// Its entity's world position (used by point lights).
    pub position: Vec3,
}

/// The cosine of a cone half-angle in degrees, computed in f64 and never
/// below 0 (f32's `cos 90°` is −4·10⁻⁸).
fn cone_cos(degrees: f32) -> f32 {
    (f64::from(degrees).to_radians().cos().max(0.0)) as f32
}

#[cfg(test)]
mod tests {
    use glam::Quat;

    use crate::uniforms::{LightField, UniformId};

    use super::*;
    use crate::state::State;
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
    fn a_spot_light_is_its_position_with_its_axis_and_cone_in_eye_space() {
        let l = Light::spot(Vec3::new(-1.0, 0.0, 0.0), Vec3::ONE, 0.1, 20.0, 30.0)
            .unwrap()
            .with_range(6.0)
            .unwrap();
        let u = l.eye_space(Vec3::ZERO, &view());
        close(u.vector, Vec4::new(0.0, -2.0, -3.0, 1.0));
        // World −X is the camera's −Z: the axis turned, not moved.
        assert!((u.spot_direction - Vec3::new(0.0, 0.0, -1.0)).length() < 1e-6);
        assert!((u.cos_outer - 30f32.to_radians().cos()).abs() < 1e-7);
        assert!((u.cos_inner - 20f32.to_radians().cos()).abs() < 1e-7);
        assert_eq!(u.range, 6.0);
        // A right angle's cosine is not below 0 (f32's is −4·10⁻⁸).
        let wide = Light::spot(Vec3::Y, Vec3::ONE, 0.0, 90.0, 90.0).unwrap();
        let c = wide.eye_space(Vec3::ZERO, &view()).cos_outer;
        assert!((0.0..1e-16).contains(&c), "{c}");
        // The course's lights: no cone, no range, bit for bit as before.
        let p = Light::point(Vec3::ONE, 0.2).eye_space(Vec3::ZERO, &view());
        assert_eq!((p.cos_outer, p.range), (crate::lighting::NO_CONE, 0.0));
        // A directional light ignores a range.
        let mut d = Light::directional(Vec3::Y, Vec3::ONE);
        d.range = Some(3.0);
        assert_eq!(d.eye_space(Vec3::ZERO, &view()).range, 0.0);
    }

    #[test]
    fn a_light_is_shaped_by_a_range_or_a_cone_only() {
        let point = Light::point(Vec3::ONE, 0.2);
        let spot = Light::spot(Vec3::Y, Vec3::ONE, 0.0, 20.0, 30.0).unwrap();
        let mut directional = Light::directional(Vec3::Y, Vec3::ONE);
        assert!(!point.shaped());
        assert!(!directional.shaped());
        assert!(point.with_range(4.0).unwrap().shaped());
        assert!(spot.shaped());
        // A range a directional light ignores shapes nothing.
        directional.range = Some(3.0);
        assert!(!directional.shaped());
        // The rule is the uniform's: the shaders' two tests.
        let wide = Light::spot(Vec3::Y, Vec3::ONE, 0.0, 90.0, 90.0).unwrap();
        let mut zero = point;
        zero.range = Some(0.0);
        for light in [
            point,
            spot,
            directional,
            point.with_range(1.0).unwrap(),
            wide,
            zero,
        ] {
            let u = light.eye_space(Vec3::new(1.0, 2.0, 3.0), &view());
            assert_eq!(
                light.shaped(),
                u.vector.w == 1.0 && (u.range > 0.0 || u.cos_outer > crate::lighting::NO_CONE)
            );
        }
    }

    #[test]
    fn bad_light_parameters_are_errors_that_name_the_value() {
        let spot = |inner, outer| Light::spot(Vec3::Y, Vec3::ONE, 0.0, inner, outer);
        assert_eq!(spot(-1.0, 20.0), Err(LightError::Angle(-1.0)));
        assert_eq!(spot(10.0, 91.0), Err(LightError::Angle(91.0)));
        assert!(matches!(spot(f32::NAN, 20.0), Err(LightError::Angle(a)) if a.is_nan()));
        assert_eq!(
            spot(30.0, 20.0),
            Err(LightError::Cone {
                inner: 30.0,
                outer: 20.0
            })
        );
        assert!(spot(20.0, 20.0).is_ok(), "equal angles: a hard edge");
        assert_eq!(
            Light::spot(Vec3::ZERO, Vec3::ONE, 0.0, 10.0, 20.0),
            Err(LightError::Direction(Vec3::ZERO))
        );
        let point = Light::point(Vec3::ONE, 0.0);
        assert_eq!(point.with_range(-2.0), Err(LightError::Range(-2.0)));
        assert_eq!(point.with_range(0.0), Err(LightError::Range(0.0)));
        assert!(matches!(point.with_range(f32::NAN), Err(LightError::Range(r)) if r.is_nan()));
        assert!(point.with_range(f32::INFINITY).is_err());
        let message = spot(30.0, 20.0).unwrap_err().to_string();
        assert!(
            message.contains("20") && message.contains("30"),
            "{message}"
        );
        assert!(
            LightError::Range(-2.0).to_string().contains("-2"),
            "{}",
            LightError::Range(-2.0)
        );
        // A point light's direction is not looked at.
        let mut p = point;
        p.direction = Vec3::ZERO;
        assert!(p.check().is_ok());
    }

    #[test]
    fn prepare_writes_the_light_slot() {
        let mut block = crate::uniforms::UniformBlock::new();
        let state = State {
            view: view(),
            ..State::default()
        };
        let l = Light::point(Vec3::new(1.0, 0.0, 0.0), 0.2);
        l.prepare(2, Vec3::new(3.0, 2.0, -5.0), &state.view, &mut block);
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

    #[test]
    fn prepare_writes_every_field_a_spot_has_by_the_shaders_names() {
        let mut block = crate::uniforms::UniformBlock::new();
        let view = view();
        let mut l = Light::spot(
            Vec3::new(0.0, -1.0, 0.0),
            Vec3::new(0.5, 0.25, 1.0),
            0.1,
            20.0,
            30.0,
        )
        .unwrap();
        l.range = Some(7.5);
        l.prepare(3, Vec3::new(1.0, 4.0, 0.0), &view, &mut block);
        // Read back by the names `struct Light` has in GLSL and WGSL, not
        // through the record's generated list.
        let at = |field: &str| UniformId::from_name(&format!("lights[3].{field}")).unwrap();
        let axis = (view * Vec4::new(0.0, -1.0, 0.0, 0.0))
            .truncate()
            .normalize();
        close(
            block.vec4(at("vector")),
            (view * Vec4::new(1.0, 4.0, 0.0, 1.0))
                .truncate()
                .extend(1.0),
        );
        assert_eq!(block.vec3(at("color")), Vec3::new(0.5, 0.25, 1.0));
        assert_eq!(block.float(at("linearAtt")), 0.1);
        assert!((block.vec3(at("spotDirection")) - axis).length() < 1e-6);
        assert_eq!(block.float(at("range")), 7.5);
        assert!((block.float(at("cosOuter")) - 30f32.to_radians().cos()).abs() < 1e-6);
        assert!((block.float(at("cosInner")) - 20f32.to_radians().cos()).abs() < 1e-6);
    }
}
