//! The shadow map's geometry: the bias matrix, the directional light's
//! view and the point light's six cube faces.

use glam::{Mat4, Vec3};

/// `B`: clip space's `[-1, 1]` to the map's `[0, 1]` (scale by 0.5, offset by 0.5).
pub fn bias_matrix() -> Mat4 {
    Mat4::from_translation(Vec3::splat(0.5)) * Mat4::from_scale(Vec3::splat(0.5))
}

/// The depth camera's view for a directional light toward `direction`: at
/// `normalize(direction) · far · 0.5`, looking at the origin, Y up (Z up
/// when the light is straight above or below). `None` for a zero or
/// non-finite direction.
pub fn light_view(direction: Vec3, far: f32) -> Option<Mat4> {
    let d = direction.try_normalize()?;
    let eye = d * far * 0.5;
    let up = if d.y.abs() > 0.999 { Vec3::Z } else { Vec3::Y };
    Some(glam::camera::rh::view::look_at_mat4(eye, Vec3::ZERO, up))
}

/// The six faces of a point light's cube, in layer order (+X, −X, +Y, −Y,
/// +Z, −Z): each face camera's forward and up, OpenGL's cube-map
/// orientations, so that a face's window `(x, y)` is the cube lookup's
/// `(sc, tc)` ([`crate::lighting::cube_face`]).
pub const CUBE_FACES: [(Vec3, Vec3); 6] = [
    (Vec3::X, Vec3::NEG_Y),
    (Vec3::NEG_X, Vec3::NEG_Y),
    (Vec3::Y, Vec3::Z),
    (Vec3::NEG_Y, Vec3::NEG_Z),
    (Vec3::Z, Vec3::NEG_Y),
    (Vec3::NEG_Z, Vec3::NEG_Y),
];

/// Face `face`'s view from a point light at `position`.
pub fn cube_face_view(position: Vec3, face: usize) -> Mat4 {
    let (forward, up) = CUBE_FACES[face % 6];
    glam::camera::rh::view::look_at_mat4(position, position + forward, up)
}

/// Every face's projection: 90°, square, OpenGL clip depth.
pub fn cube_face_projection(near: f32, far: f32) -> Mat4 {
    glam::camera::rh::proj::opengl::perspective(std::f32::consts::FRAC_PI_2, 1.0, near, far)
}
