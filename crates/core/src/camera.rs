//! Cameras: projection, viewport and clear colour.

use glam::{Mat4, Vec3};

pub use farol_gpu::Viewport;

/// How a camera projects eye space to clip space (OpenGL clip depth `[-w, w]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Projection {
    /// Perspective with a vertical field of view; the aspect follows the viewport.
    Perspective {
        /// Vertical field of view in degrees.
        fov_y_degrees: f32,
        /// Near plane distance (> 0).
        near: f32,
        /// Far plane distance (> near).
        far: f32,
    },
    /// Any matrix, used as given.
    Matrix(Mat4),
}

/// A camera entity's lens: projection, viewport and clear colour. Its view matrix
/// is the inverse of its entity's transform (it looks down its local −Z).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Projection.
    pub projection: Projection,
    /// Target rectangle.
    pub viewport: Viewport,
    /// Colour the viewport is cleared to before drawing.
    pub clear_color: Vec3,
    /// Where it draws: `None` the screen (the window, the offscreen image);
    /// a [`crate::device::RenderTarget`] makes its pass run before every screen pass,
    /// so that screen passes may sample what it drew.
    pub target: Option<crate::device::RenderTarget>,
}

impl Camera {
    /// A perspective camera (`fov_y_degrees` vertical) over `viewport`, cleared to black.
    pub fn perspective(fov_y_degrees: f32, near: f32, far: f32, viewport: Viewport) -> Self {
        Self {
            projection: Projection::Perspective {
                fov_y_degrees,
                near,
                far,
            },
            viewport,
            clear_color: Vec3::ZERO,
            target: None,
        }
    }

    /// Where a camera with this lens and orientation `rotation` must stand to
    /// frame the box `bounds` (min, max): on the box centre's line of sight, far
    /// enough that the box's bounding sphere fits the narrower field of view,
    /// with a 10 % margin. Perspective projections only (else: 2 radii back).
    pub fn framing_position(&self, rotation: glam::Quat, bounds: (Vec3, Vec3)) -> Vec3 {
        let (lo, hi) = bounds;
        let centre = 0.5 * (lo + hi);
        let radius = (0.5 * (hi - lo).length()).max(1e-6);
        let distance = match self.projection {
            Projection::Perspective { fov_y_degrees, .. } => {
                let half_v = (0.5 * fov_y_degrees).to_radians();
                let half_h = (half_v.tan() * self.viewport.aspect()).atan();
                1.1 * radius / half_v.min(half_h).sin()
            }
            Projection::Matrix(_) => 2.0 * radius,
        };
        centre + rotation * Vec3::new(0.0, 0.0, distance)
    }

    /// Draws into `framebuffer` instead of the screen (the course's
    /// `setFramebuffer`; `None`: the screen again). Its pass runs before
    /// every screen pass and clears its own viewport, so set the viewport
    /// to the framebuffer's size too.
    pub fn set_framebuffer(&mut self, framebuffer: Option<crate::device::RenderTarget>) {
        self.target = framebuffer;
        if let Some(f) = framebuffer {
            self.viewport = Viewport::full(f.width, f.height);
        }
    }

    /// The projection matrix for the current viewport.
    pub fn projection_matrix(&self) -> Mat4 {
        match self.projection {
            Projection::Perspective {
                fov_y_degrees,
                near,
                far,
            } => glam::camera::rh::proj::opengl::perspective(
                fov_y_degrees.to_radians(),
                self.viewport.aspect(),
                near,
                far,
            ),
            Projection::Matrix(m) => m,
        }
    }
}

#[cfg(test)]
mod tests {
    use glam::Vec4;

    use super::*;

    #[test]
    fn perspective_maps_near_and_far_to_gl_depth() {
        let cam = Camera::perspective(60.0, 0.5, 10.0, Viewport::full(800, 600));
        let p = cam.projection_matrix();
        let ndc = |z: f32| {
            let c = p * Vec4::new(0.0, 0.0, z, 1.0);
            c.z / c.w
        };
        assert!((ndc(-0.5) + 1.0).abs() < 1e-5);
        assert!((ndc(-10.0) - 1.0).abs() < 1e-4);
        // The top of the frustum at distance 1 is tan(30°).
        let c = p * Vec4::new(0.0, 30f32.to_radians().tan(), -1.0, 1.0);
        assert!((c.y / c.w - 1.0).abs() < 1e-5);
        assert_eq!(Viewport::full(0, 0).aspect(), 1.0);
    }

    #[test]
    fn framing_puts_the_bounding_sphere_inside_the_view() {
        let cam = Camera::perspective(60.0, 0.1, 100.0, Viewport::full(400, 300));
        let bounds = (Vec3::new(-1.0, -1.0, -1.0), Vec3::new(3.0, 1.0, 1.0));
        let rotation = glam::Quat::from_rotation_y(0.5);
        let p = cam.framing_position(rotation, bounds);
        let centre = Vec3::new(1.0, 0.0, 0.0);
        // On the line of sight through the centre.
        let forward = rotation * Vec3::NEG_Z;
        assert!(((centre - p).normalize() - forward).length() < 1e-5);
        // The sphere's angular radius is within the vertical half-angle (the narrower).
        let radius = 0.5 * (bounds.1 - bounds.0).length();
        let angular = (radius / (centre - p).length()).asin();
        assert!(
            angular < 30f32.to_radians() && angular > 25f32.to_radians(),
            "{angular}"
        );
    }
}
