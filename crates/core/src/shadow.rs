//! Practice 8's shadow map: where the depth camera stands, what it sees, and
//! the matrix that takes a surface point to the map.
//!
//! The course's rule, which [`crate::world::World::draw`] follows when shadows are on
//! ([`crate::world::World::set_shadows`]):
//!
//! 1. the first enabled directional light gives the direction `d`; the depth
//!    camera stands at `normalize(d) · far · 0.5`, looks at the origin, and
//!    projects with the ortho box ([`DepthOrtho`], `set_depth_ortho`);
//! 2. every shadow-casting model draws into a depth-only
//!    [`SHADOW_MAP_SIZE`]² target with [`crate::program::Builtin::DepthOnly`];
//! 3. `depthBias = B · P_light · V_light` ([`bias_matrix`] is `B`, the 0.5
//!    scale and offset from clip space to `[0, 1]`);
//! 4. the camera passes look each fragment up in the map
//!    ([`crate::lighting::shadow_visibility`]): in shadow when the stored
//!    depth is less than its own minus the bias. The shadowed light's diffuse
//!    and specular are dropped; ambient and the other lights remain.
//!
//! farol takes the map's matrix to eye space once a pass (`shadowMatrix =
//! depthBias · inverse(view)`, [`ShadowFrame`]) instead of the course's
//! `depthBias · M` per model: the same point, one matrix less per draw.
//!
//! Beyond the course, [`ShadowSettings::point_shadows`] gives the first
//! enabled point light a cube shadow map: six passes, one a face, each a 90°
//! perspective from the light along ±X, ±Y, ±Z with OpenGL's cube-map
//! orientations ([`CUBE_FACES`]), into the six squares of one depth target
//! laid side by side (+X, −X, +Y, −Y, +Z, −Z). A fragment looks up the face
//! of its direction from the light as a cube map does
//! ([`crate::lighting::point_shadow_visibility`]).

use glam::Mat4;

use crate::device::RenderTarget;

/// The shadow map's width and height by default (the course's 1024).
pub const SHADOW_MAP_SIZE: u32 = 1024;

/// The course's constant depth bias.
pub const COURSE_SHADOW_BIAS: f32 = 0.0009;

pub use farol_gpu::device::{MAX_TARGET_SIZE, target_size_ok};

/// What a shadow setting refuses.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ShadowError {
    /// `left = right`, `bottom = top`, `near ≥ far`, or a value not finite.
    #[error(
        "depth ortho box (left {left}, right {right}, bottom {bottom}, top {top}, near {near}, far {far}) is degenerate: it needs left ≠ right, bottom ≠ top and near < far, all finite"
    )]
    DegenerateOrtho {
        /// Left plane.
        left: f32,
        /// Right plane.
        right: f32,
        /// Bottom plane.
        bottom: f32,
        /// Top plane.
        top: f32,
        /// Near plane.
        near: f32,
        /// Far plane.
        far: f32,
    },
    /// A shadow map side of 0 or over [`MAX_TARGET_SIZE`] (a point light's
    /// six faces side by side included).
    #[error(
        "{what} size {width} × {height} is out of range: each side must be 1 to {MAX_TARGET_SIZE}"
    )]
    Size {
        /// What was sized (`"shadow map"`, or the point light's cube).
        what: &'static str,
        /// Width asked for.
        width: u32,
        /// Height asked for.
        height: u32,
    },
    /// A bias that is negative or not finite.
    #[error("shadow {what} {value} must be a finite number ≥ 0")]
    Bias {
        /// `"bias"`, `"slope bias"` or `"point bias"`.
        what: &'static str,
        /// The value.
        value: f32,
    },
    /// A point light's near and far planes that are not `0 < near < far`.
    #[error("point shadow range near {near}, far {far}: it needs 0 < near < far, both finite")]
    PointRange {
        /// Near plane.
        near: f32,
        /// Far plane.
        far: f32,
    },
    /// A PCF radius over [`MAX_PCF_RADIUS`].
    #[error("shadow PCF radius {0} is over {MAX_PCF_RADIUS} (a radius r takes (2r + 1)² taps)")]
    Pcf(u32),
}

/// The largest PCF radius: 3, 7 × 7 taps.
pub const MAX_PCF_RADIUS: u32 = 3;

/// The depth camera's orthographic box (the course's `setDepthOrtho`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DepthOrtho {
    left: f32,
    right: f32,
    bottom: f32,
    top: f32,
    near: f32,
    far: f32,
}

impl DepthOrtho {
    /// A box; refused when degenerate (`left = right`, `bottom = top`, `near ≥
    /// far`) or not finite.
    pub fn new(
        left: f32,
        right: f32,
        bottom: f32,
        top: f32,
        near: f32,
        far: f32,
    ) -> Result<Self, ShadowError> {
        let finite = [left, right, bottom, top, near, far]
            .iter()
            .all(|v| v.is_finite());
        if !finite || left == right || bottom == top || near >= far {
            return Err(ShadowError::DegenerateOrtho {
                left,
                right,
                bottom,
                top,
                near,
                far,
            });
        }
        Ok(Self {
            left,
            right,
            bottom,
            top,
            near,
            far,
        })
    }

    /// The far plane (the depth camera stands at half of it from the origin).
    pub fn far(&self) -> f32 {
        self.far
    }

    /// Its projection, OpenGL clip depth (`glm::ortho`).
    pub fn matrix(&self) -> Mat4 {
        glam::camera::rh::proj::opengl::orthographic(
            self.left,
            self.right,
            self.bottom,
            self.top,
            self.near,
            self.far,
        )
    }

    /// `(left, right, bottom, top, near, far)`.
    pub fn planes(&self) -> [f32; 6] {
        [
            self.left,
            self.right,
            self.bottom,
            self.top,
            self.near,
            self.far,
        ]
    }
}

impl Default for DepthOrtho {
    /// The course's demo box: (−10, 10, −10, 10, 1, 100).
    fn default() -> Self {
        Self {
            left: -10.0,
            right: 10.0,
            bottom: -10.0,
            top: 10.0,
            near: 1.0,
            far: 100.0,
        }
    }
}

/// How the map is drawn and read: the course's values by default, and
/// farol's options beyond them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShadowSettings {
    /// The constant depth bias ([`COURSE_SHADOW_BIAS`]).
    pub bias: f32,
    /// The bias per unit of `tan θ` (θ between the normal and the light),
    /// added to `bias` and capped at ten times this value: slope-scaled
    /// bias. 0 (the course): none.
    pub slope_bias: f32,
    /// Percentage-closer filtering: the radius of a square of `(2r + 1)²`
    /// texel taps averaged (1: 3 × 3). 0 (the course): one tap, hard edges.
    pub pcf: u32,
    /// The map's side in texels ([`SHADOW_MAP_SIZE`]); each face of the
    /// point light's cube too.
    pub size: u32,
    /// Beyond the course: the first enabled point light casts shadows too,
    /// through a cube of six depth faces (off by default).
    pub point_shadows: bool,
    /// The cube's near plane (0.1).
    pub point_near: f32,
    /// The cube's far plane (50): farther fragments are lit.
    pub point_far: f32,
    /// The point light's bias, in world units of distance (0.05).
    pub point_bias: f32,
}

impl Default for ShadowSettings {
    fn default() -> Self {
        Self {
            bias: COURSE_SHADOW_BIAS,
            slope_bias: 0.0,
            pcf: 0,
            size: SHADOW_MAP_SIZE,
            point_shadows: false,
            point_near: 0.1,
            point_far: 50.0,
            point_bias: 0.05,
        }
    }
}

impl ShadowSettings {
    /// Checks every value: biases finite and ≥ 0, the radius at most
    /// [`MAX_PCF_RADIUS`], the size 1 to [`MAX_TARGET_SIZE`].
    pub fn check(&self) -> Result<(), ShadowError> {
        for (what, value) in [("bias", self.bias), ("slope bias", self.slope_bias)] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(ShadowError::Bias { what, value });
            }
        }
        if self.pcf > MAX_PCF_RADIUS {
            return Err(ShadowError::Pcf(self.pcf));
        }
        if !(self.point_bias.is_finite() && self.point_bias >= 0.0) {
            return Err(ShadowError::Bias {
                what: "point bias",
                value: self.point_bias,
            });
        }
        let (n, f) = (self.point_near, self.point_far);
        if !(n.is_finite() && f.is_finite() && n > 0.0 && f > n) {
            return Err(ShadowError::PointRange { near: n, far: f });
        }
        check_size("shadow map", self.size, self.size)?;
        if self.point_shadows {
            check_size(
                "point shadow cube (six faces side by side)",
                6 * self.size,
                self.size,
            )?;
        }
        Ok(())
    }
}

/// Refuses a shadow map side of 0 or over [`MAX_TARGET_SIZE`]; `what`
/// names it.
fn check_size(what: &'static str, width: u32, height: u32) -> Result<(), ShadowError> {
    if target_size_ok(width, height) {
        Ok(())
    } else {
        Err(ShadowError::Size {
            what,
            width,
            height,
        })
    }
}

pub use farol_formulas::shadow::{
    CUBE_FACES, bias_matrix, cube_face_projection, cube_face_view, light_view,
};

/// One frame's point-light cube shadow map, as the camera passes read it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointShadowFrame {
    /// The depth-only target, `6 · size × size`: the faces side by side.
    pub map: RenderTarget,
    /// The shadowed point light's index in [`crate::state::State::lights`].
    pub light: usize,
    /// The settings it was drawn and is read with.
    pub settings: ShadowSettings,
}

/// One frame's shadow map, as the camera passes read it (in [`crate::state::State`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShadowFrame {
    /// The depth-only target the shadow pass drew.
    pub map: RenderTarget,
    /// `depthBias = B · P_light · V_light`: world space to the map's `(u, v, depth)`.
    pub world_to_map: Mat4,
    /// The shadowed light's index in [`crate::state::State::lights`].
    pub light: usize,
    /// The settings it was drawn and is read with.
    pub settings: ShadowSettings,
}

#[cfg(test)]
mod tests {
    use glam::{Vec3, Vec4};

    use super::*;

    #[test]
    fn the_depth_camera_stands_on_the_light_and_sees_the_origin() {
        let ortho = DepthOrtho::default();
        let d = Vec3::new(0.866, 0.5, 0.0);
        let view = light_view(d, ortho.far()).unwrap();
        let eye = view.inverse().w_axis.truncate();
        assert!((eye - d.normalize() * 50.0).length() < 1e-4, "{eye}");
        // The origin is at the centre of the map, halfway in depth.
        let m = bias_matrix() * ortho.matrix() * view;
        let o = m * Vec4::W;
        assert!((o.truncate() - Vec3::new(0.5, 0.5, (50.0 - 1.0) / 99.0)).length() < 1e-5);
        // Each cube face looks down its axis: a point one unit along it is
        // at the face's centre.
        let p = Vec3::new(1.0, 2.0, 3.0);
        let proj = cube_face_projection(0.1, 10.0);
        for (face, (forward, _)) in CUBE_FACES.iter().enumerate() {
            let c = proj * cube_face_view(p, face) * (p + *forward).extend(1.0);
            assert!(
                (c.truncate() / c.w).truncate().length() < 1e-5,
                "face {face}"
            );
        }
        // Straight above: still a view.
        assert!(light_view(Vec3::Y, 100.0).unwrap().is_finite());
        assert!(light_view(Vec3::ZERO, 100.0).is_none());
    }

    #[test]
    fn bad_settings_are_refused() {
        assert!(DepthOrtho::new(-1.0, -1.0, -1.0, 1.0, 1.0, 2.0).is_err());
        assert!(DepthOrtho::new(-1.0, 1.0, 1.0, 1.0, 1.0, 2.0).is_err());
        let e = DepthOrtho::new(-1.0, 1.0, -1.0, 1.0, 2.0, 2.0).unwrap_err();
        assert!(e.to_string().contains("near 2, far 2"), "{e}");
        assert!(DepthOrtho::new(-1.0, 1.0, -1.0, 1.0, 1.0, f32::NAN).is_err());
        assert!(
            DepthOrtho::new(1.0, -1.0, -1.0, 1.0, 0.5, 2.0).is_ok(),
            "mirrored is fine"
        );
        let bad = |f: fn(&mut ShadowSettings)| {
            let mut s = ShadowSettings::default();
            f(&mut s);
            s.check().unwrap_err().to_string()
        };
        assert!(bad(|s| s.size = 0).contains("0 × 0"));
        assert!(bad(|s| s.size = MAX_TARGET_SIZE + 1).contains("out of range"));
        assert!(bad(|s| s.bias = -1.0).contains("bias -1"));
        assert!(bad(|s| s.slope_bias = f32::INFINITY).contains("slope bias"));
        assert!(bad(|s| s.pcf = 9).contains("radius 9"));
        assert!(bad(|s| s.point_near = 0.0).contains("near 0"));
        assert!(bad(|s| s.point_bias = -1.0).contains("point bias"));
        assert!(
            bad(|s| {
                s.point_shadows = true;
                s.size = 2048;
            })
            .contains("six faces")
        );
        assert!(ShadowSettings::default().check().is_ok());
    }
}
