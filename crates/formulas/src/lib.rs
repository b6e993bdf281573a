//! # farol-formulas
//!
//! The formulas farol draws by, as pure functions of plain values: no GPU
//! type and no scene type. They are what the CPU reference evaluates and
//! what the shaders are held to.
//!
//! - [`lighting`]: the Practice-5 formula ([`lighting::shade`]), spots and
//!   ranges, normal mapping, reflect, refract, the environment, the shadow
//!   lookups and the cube faces;
//! - [`shadow`]: the shadow map's geometry;
//! - [`animation`]: keys, slerp, the frame's advance, skinning;
//! - [`clusters`]: the light grid over eye-space light records;
//! - [`transform`]: position, rotation and scale; [`random`]: the seeded
//!   generator particles draw from.
//!
//! ```
//! use farol_formulas::lighting::{Fragment, shade};
//! use farol_gpu::LightUniform;
//! use glam::{Vec3, Vec4};
//!
//! // One white light straight ahead of a surface facing the eye: full
//! // diffuse over the ambient, specular on top of the base colour.
//! let fragment = Fragment {
//!     position: Vec3::new(0.0, 0.0, -2.0),
//!     normal: Vec3::Z,
//!     base_color: Vec4::new(0.5, 0.5, 0.5, 1.0),
//! };
//! let light = LightUniform::new(Vec4::new(0.0, 0.0, 1.0, 0.0), Vec3::ONE, 0.0);
//! let c = shade(&fragment, 0.0, Vec3::ZERO, &[light]);
//! assert!((c.x - 0.5).abs() < 1e-6);
//! ```

pub mod animation;
pub mod clusters;
pub mod lighting;
pub mod random;
pub mod shadow;
pub mod transform;
