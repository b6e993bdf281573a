//! Geometry: vertices, index buffers, meshes and the skeletal data later
//! practices animate.

use std::sync::Arc;

use glam::{Mat4, Quat, Vec3};

use crate::material::Material;

pub use farol_gpu::geometry::*;

pub use farol_formulas::animation::Keyframe;

/// One bone of a skeleton, with its animation tracks.
#[derive(Debug, Clone, PartialEq)]
pub struct Bone {
    /// Unique name.
    pub name: String,
    /// Parent bone's name; `None` for the root.
    pub parent: Option<String>,
    /// Inverse bind pose.
    pub inverse_pose: Mat4,
    /// Translation keys.
    pub positions: Vec<Keyframe<Vec3>>,
    /// Rotation keys.
    pub rotations: Vec<Keyframe<Quat>>,
    /// Scale keys.
    pub scales: Vec<Keyframe<Vec3>>,
}

/// The bones of an animated mesh.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Skeleton {
    /// Last frame of the animation.
    pub last_frame: u32,
    /// The frames a second its keys are written at, when the file says
    /// (glTF's keys are in seconds: farol writes them in milliseconds,
    /// 1000); `None`, the course's files, which leave it to the model
    /// ([`crate::DEFAULT_FPS`] unless set).
    pub fps: Option<f32>,
    /// Bones, parents before children as the file lists them.
    pub bones: Vec<Bone>,
}

/// One draw of a mesh: a buffer and the material it is drawn with.
#[derive(Debug, Clone)]
pub struct MeshPart {
    /// Geometry (shared: several meshes may draw the same buffer).
    pub buffer: Arc<Buffer>,
    /// How it looks.
    pub material: Material,
}

/// An ordered list of (buffer, material) draws, plus an optional skeleton.
#[derive(Debug, Clone, Default)]
pub struct Mesh {
    /// The draws, in order.
    pub parts: Vec<MeshPart>,
    /// Bones and animation, for the practices that skin.
    pub skeleton: Option<Skeleton>,
}

impl Mesh {
    /// An empty mesh.
    pub fn new() -> Self {
        Self::default()
    }

    /// Appends a draw.
    pub fn add_buffer(&mut self, buffer: Arc<Buffer>, material: Material) {
        self.parts.push(MeshPart { buffer, material });
    }

    /// Object-space bounds over every buffer.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        bounds(
            self.parts
                .iter()
                .flat_map(|p| p.buffer.vertices().iter().map(|v| v.position)),
        )
    }

    /// Number of vertices over every buffer.
    pub fn vertex_count(&self) -> usize {
        self.parts.iter().map(|p| p.buffer.vertices().len()).sum()
    }

    /// Number of triangles over every buffer.
    pub fn triangle_count(&self) -> usize {
        self.parts.iter().map(|p| p.buffer.triangle_count()).sum()
    }
}

impl farol_gpu::Upload for Mesh {
    fn parts(
        &self,
    ) -> impl Iterator<Item = (&Arc<Buffer>, Option<farol_gpu::texture::ImageRef<'_>>)> {
        self.parts.iter().map(|p| (&p.buffer, p.material.image()))
    }
}
