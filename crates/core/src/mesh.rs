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
    fn parts(&self) -> impl Iterator<Item = (&Arc<Buffer>, Option<&std::path::Path>)> {
        self.parts.iter().map(|p| (&p.buffer, p.material.image()))
    }
}

#[cfg(test)]
mod tests {
    use glam::Vec2;

    use super::*;

    fn v(x: f32, y: f32, z: f32) -> Vertex {
        Vertex::new(Vec3::new(x, y, z), Vec2::ZERO, Vec3::Z)
    }

    #[test]
    fn the_cover_holds_every_triangle_in_fewer_boxes_than_the_bounds() {
        // A sphere of 40 × 20 quads: a surface, its box mostly empty.
        let (mut vertices, mut indices) = (Vec::new(), Vec::new());
        for j in 0..=20 {
            for i in 0..=40 {
                let (a, b) = (
                    i as f32 / 40.0 * std::f32::consts::TAU,
                    j as f32 / 20.0 * std::f32::consts::PI,
                );
                let p = Vec3::new(b.sin() * a.cos(), b.cos(), b.sin() * a.sin()) * 2.0 + Vec3::X;
                vertices.push(Vertex::new(p, Vec2::ZERO, p.normalize()));
            }
        }
        for j in 0..20 {
            for i in 0..40 {
                let v = j * 41 + i;
                indices.extend([v, v + 41, v + 1, v + 1, v + 41, v + 42]);
            }
        }
        let buffer = Buffer::new(vertices, indices).unwrap();
        let boxes = buffer.cover().expect("a cover for 1,600 triangles");
        let inside = |p: Vec3| {
            boxes
                .iter()
                .any(|&[lo, hi]| p.cmpge(lo).all() && p.cmple(hi).all())
        };
        for t in buffer.indices().chunks_exact(3) {
            let [a, b, c] = [t[0], t[1], t[2]].map(|i| buffer.vertices()[i as usize].position);
            for p in [
                a,
                b,
                c,
                (a + b + c) / 3.0,
                (a + b) / 2.0,
                0.1 * a + 0.1 * b + 0.8 * c,
            ] {
                assert!(inside(p), "{p} outside the cover");
            }
        }
        // The centre of the sphere is in none: the cover is tighter than the box.
        assert!(!inside(Vec3::X));
        let volume: f32 = boxes
            .iter()
            .map(|[lo, hi]| (*hi - *lo).x * (*hi - *lo).y * (*hi - *lo).z)
            .sum();
        assert!(volume < 0.8 * 64.0, "{volume}");
        // A stream's cover is its bounds.
        let mut stream = buffer.clone();
        let (v, i) = (stream.vertices().to_vec(), stream.indices().to_vec());
        stream.rewrite(&v, &i).unwrap();
        assert!(stream.cover().is_none());
    }

    #[test]
    fn a_stream_that_keeps_its_indices_keeps_their_generation_and_is_still_checked() {
        let mut b = Buffer::default();
        let tri = [v(0.0, 0.0, 0.0), v(1.0, 0.0, 0.0), v(0.0, 1.0, 0.0)];
        b.rewrite_with(|vertices, _, indices| {
            vertices.extend_from_slice(&tri);
            indices.get_mut().extend_from_slice(&[0, 1, 2]);
            None
        })
        .unwrap();
        assert_eq!((b.generation(), b.index_generation()), (1, 1));
        // The vectors come back as they were: overwrite in place, keep the indices.
        b.rewrite_with(|vertices, _, indices| {
            assert_eq!((vertices.len(), indices.get()), (3, &[0, 1, 2][..]));
            vertices[1].position.x = 2.0;
            None
        })
        .unwrap();
        assert_eq!((b.generation(), b.index_generation()), (2, 1));
        assert_eq!(b.bounds().unwrap().1.x, 2.0);
        // Kept indices over fewer vertices are checked again: an error empties it.
        let err = b.rewrite_with(|vertices, _, _| {
            vertices.truncate(2);
            None
        });
        assert_eq!(
            err.unwrap_err(),
            BufferError::IndexOutOfRange {
                position: 2,
                value: 2,
                vertex_count: 2
            }
        );
        assert!(b.indices().is_empty() && b.vertices().is_empty());
        assert_eq!(b.index_generation(), 3);
        // A box given by the writer stands (it may be wider than the tight one).
        b.rewrite_with(|vertices, _, indices| {
            vertices.extend_from_slice(&tri);
            indices.get_mut().extend_from_slice(&[0, 1, 2]);
            Some((Vec3::splat(-1.0), Vec3::splat(1.0)))
        })
        .unwrap();
        assert_eq!(b.bounds(), Some((Vec3::splat(-1.0), Vec3::splat(1.0))));
    }

    #[test]
    fn buffer_validates_indices() {
        let verts = vec![v(0.0, 0.0, 0.0), v(1.0, 0.0, 0.0), v(0.0, 1.0, 0.0)];
        assert!(Buffer::new(verts.clone(), vec![0, 1, 2]).is_ok());
        assert_eq!(
            Buffer::new(verts.clone(), vec![0, 1]).unwrap_err(),
            BufferError::NotTriangles { count: 2 }
        );
        assert_eq!(
            Buffer::new(verts.clone(), vec![0, 1, 3]).unwrap_err(),
            BufferError::IndexOutOfRange {
                position: 2,
                value: 3,
                vertex_count: 3
            }
        );
        let b = Buffer::new(verts, vec![0, 1, 2]).unwrap();
        assert!(b.clone().with_tangents(vec![Vec3::X; 2]).is_err());
        // A quad in the XY plane, u along +X and v along +Y: MikkTSpace's
        // tangent is +X at every vertex.
        let quad = Buffer::new(
            vec![
                Vertex::new(Vec3::new(0.0, 0.0, 0.0), Vec2::new(0.0, 0.0), Vec3::Z),
                Vertex::new(Vec3::new(2.0, 0.0, 0.0), Vec2::new(1.0, 0.0), Vec3::Z),
                Vertex::new(Vec3::new(2.0, 2.0, 0.0), Vec2::new(1.0, 1.0), Vec3::Z),
                Vertex::new(Vec3::new(0.0, 2.0, 0.0), Vec2::new(0.0, 1.0), Vec3::Z),
            ],
            vec![0, 1, 2, 0, 2, 3],
        )
        .unwrap()
        .with_computed_tangents();
        for t in quad.tangents().unwrap() {
            assert!(t.abs_diff_eq(Vec3::X, 1e-6), "{t}");
        }
        assert_ne!(b.clone().id(), b.id());
    }

    #[test]
    fn smooth_normals_weight_by_area() {
        // Two triangles sharing vertex 0: one in the XY plane (normal +Z, area 2),
        // one in the XZ plane (wound to +Y, area 0.5).
        let p = [
            Vec3::ZERO,
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(0.0, 2.0, 0.0),
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::new(1.0, 0.0, 0.0),
        ];
        let n = smooth_normals(&p, &[0, 1, 2, 0, 4, 3]);
        assert!((n[2] - Vec3::Z).length() < 1e-6);
        let expected = (Vec3::new(0.0, 0.0, 4.0) + Vec3::new(0.0, 1.0, 0.0)).normalize();
        assert!((n[0] - expected).length() < 1e-6, "{}", n[0]);
        // A degenerate triangle leaves +Z.
        let n = smooth_normals(&[Vec3::ZERO; 3], &[0, 1, 2]);
        assert_eq!(n, vec![Vec3::Z; 3]);
    }
}
