//! Position, rotation and scale of an entity.

use glam::{EulerRot, Mat4, Quat, Vec3};

/// Where an entity is: translation, rotation and scale, composed as `T · R · S`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    /// World-space position.
    pub position: Vec3,
    /// Orientation as a unit quaternion.
    pub rotation: Quat,
    /// Per-axis scale.
    pub scale: Vec3,
}

/// The near and far distances of an OpenGL projection matrix (clip depth
/// `[−w, w]`): for a perspective one (`m[2][3] = −1`) `near = m[3][2] /
/// (m[2][2] − 1)`, `far = m[3][2] / (m[2][2] + 1)`; for an orthographic one
/// `near = (m[3][2] + 1) / m[2][2]`, `far = (m[3][2] − 1) / m[2][2]`.
pub fn near_far(projection: &Mat4) -> (f32, f32) {
    let (a, b) = (projection.z_axis.z, projection.w_axis.z);
    if projection.z_axis.w != 0.0 {
        (b / (a - 1.0), b / (a + 1.0))
    } else {
        ((b + 1.0) / a, (b - 1.0) / a)
    }
}

impl Default for Transform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Transform {
    /// No translation, no rotation, unit scale.
    pub const IDENTITY: Self = Self {
        position: Vec3::ZERO,
        rotation: Quat::IDENTITY,
        scale: Vec3::ONE,
    };

    /// A transform at `position`, unrotated and unscaled.
    pub fn from_position(position: Vec3) -> Self {
        Self {
            position,
            ..Self::IDENTITY
        }
    }

    /// The rotation of Euler angles in degrees, `[x, y, z]`, applied X first, then Y,
    /// then Z: the convention of glm's `quat(vec3)`, i.e. `Qz · Qy · Qx`.
    pub fn rotation_from_euler(degrees: Vec3) -> Quat {
        let r = degrees * (std::f32::consts::PI / 180.0);
        Quat::from_euler(EulerRot::ZYX, r.z, r.y, r.x)
    }

    /// Sets the rotation from Euler angles in degrees (see [`Self::rotation_from_euler`]).
    pub fn set_euler(&mut self, degrees: Vec3) {
        self.rotation = Self::rotation_from_euler(degrees);
    }

    /// The rotation as Euler angles in degrees, `[x, y, z]`, in the convention of
    /// [`Self::rotation_from_euler`].
    pub fn euler(&self) -> Vec3 {
        let (z, y, x) = self.rotation.to_euler(EulerRot::ZYX);
        Vec3::new(x, y, z) * (180.0 / std::f32::consts::PI)
    }

    /// Moves in the entity's own frame: `position += rotation · offset`.
    pub fn move_by(&mut self, offset: Vec3) {
        self.position += self.rotation * offset;
    }

    /// The model matrix `T · R · S`.
    pub fn matrix(&self) -> Mat4 {
        Mat4::from_scale_rotation_translation(self.scale, self.rotation, self.position)
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn near_and_far_come_back_from_either_projection() {
        let p = glam::camera::rh::proj::opengl::perspective(1.0, 1.5, 0.25, 40.0);
        let (n, f) = super::near_far(&p);
        assert!(
            (n - 0.25).abs() < 1e-5 && (f - 40.0).abs() < 1e-2,
            "{n} {f}"
        );
        let o = glam::camera::rh::proj::opengl::orthographic(-1.0, 1.0, -1.0, 1.0, 0.5, 9.0);
        let (n, f) = super::near_far(&o);
        assert!((n - 0.5).abs() < 1e-5 && (f - 9.0).abs() < 1e-4, "{n} {f}");
    }

    use super::*;

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).abs().max_element() < 1e-5
    }

    #[test]
    fn euler_applies_x_then_y_then_z() {
        let q = Transform::rotation_from_euler(Vec3::new(30.0, 45.0, 60.0));
        let qx = Quat::from_rotation_x(30f32.to_radians());
        let qy = Quat::from_rotation_y(45f32.to_radians());
        let qz = Quat::from_rotation_z(60f32.to_radians());
        let expected = qz * qy * qx;
        assert!(q.abs_diff_eq(expected, 1e-6) || q.abs_diff_eq(-expected, 1e-6));
        // 90° about X takes +Y to +Z.
        let rx = Transform::rotation_from_euler(Vec3::new(90.0, 0.0, 0.0));
        assert!(close(rx * Vec3::Y, Vec3::Z));
    }

    #[test]
    fn euler_round_trips() {
        let mut t = Transform::default();
        t.set_euler(Vec3::new(-20.0, 35.0, 10.0));
        assert!(close(t.euler(), Vec3::new(-20.0, 35.0, 10.0)));
    }

    #[test]
    fn move_by_follows_rotation() {
        let mut t = Transform::from_position(Vec3::new(1.0, 0.0, 0.0));
        t.set_euler(Vec3::new(0.0, 90.0, 0.0));
        t.move_by(Vec3::new(0.0, 0.0, -1.0)); // forward, turned left by 90° about Y
        assert!(close(t.position, Vec3::new(0.0, 0.0, 0.0)));
    }

    #[test]
    fn matrix_is_translation_rotation_scale() {
        let t = Transform {
            position: Vec3::new(1.0, 2.0, 3.0),
            rotation: Quat::from_rotation_z(std::f32::consts::FRAC_PI_2),
            scale: Vec3::new(2.0, 1.0, 1.0),
        };
        // (1,0,0) scaled to (2,0,0), rotated to (0,2,0), translated to (1,4,3).
        assert!(close(
            t.matrix().transform_point3(Vec3::X),
            Vec3::new(1.0, 4.0, 3.0)
        ));
    }
}
