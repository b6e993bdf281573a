//! Geometry: vertices, their streams, and index buffers, as devices upload
//! them.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use bytemuck::{Pod, Zeroable};
use glam::{Vec2, Vec3, Vec4};

/// One vertex as the GPU receives it (`#[repr(C)]`, 32 bytes).
///
/// Attributes that only later practices use (tangents, bone influences) live
/// beside the vertices in [`Buffer`], so this layout stays what the lighting
/// shaders read.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, Pod, Zeroable)]
pub struct Vertex {
    /// Object-space position (`vpos`).
    pub position: Vec3,
    /// Texture coordinate (`vtex`).
    pub texcoord: Vec2,
    /// Object-space normal (`vnormal`); need not be unit length.
    pub normal: Vec3,
}

impl Vertex {
    /// A vertex from its three attributes.
    pub const fn new(position: Vec3, texcoord: Vec2, normal: Vec3) -> Self {
        Self {
            position,
            texcoord,
            normal,
        }
    }
}

/// Up to four bone influences of one vertex (`bone_indices` / `bone_weights`),
/// as the GPU receives them (`#[repr(C)]`, 32 bytes: `vboneIndices`, then
/// `vboneWeights`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, Pod, Zeroable)]
pub struct VertexSkin {
    /// Bone indices; −1 marks an unused slot.
    pub indices: [i32; 4],
    /// Weights of the bones in `indices`.
    pub weights: [f32; 4],
}

/// Why a [`Buffer`] could not be built.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum BufferError {
    /// The index count is not a multiple of 3.
    #[error("{count} indices is not a whole number of triangles")]
    NotTriangles {
        /// Number of indices.
        count: usize,
    },
    /// An index refers past the last vertex.
    #[error("index {value} at position {position} is out of range for {vertex_count} vertices")]
    IndexOutOfRange {
        /// Position in the index list.
        position: usize,
        /// The index.
        value: u32,
        /// Number of vertices.
        vertex_count: usize,
    },
    /// A per-vertex attribute has a different count than the vertices.
    #[error("{attribute} has {count} entries for {vertex_count} vertices")]
    AttributeCount {
        /// Which attribute.
        attribute: &'static str,
        /// Its count.
        count: usize,
        /// Number of vertices.
        vertex_count: usize,
    },
}

/// Identifies a [`Buffer`]'s contents; backends key their GPU copies by it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct BufferId(u64);

fn next_buffer_id() -> BufferId {
    static NEXT: AtomicU64 = AtomicU64::new(1);
    BufferId(NEXT.fetch_add(1, Ordering::Relaxed))
}

/// An indexed triangle list: vertices, `u32` indices (3 per triangle), and the
/// optional per-vertex tangents and bone influences.
///
/// Validated when built (every index is in range). A backend uploads it once
/// and keys the upload by [`Buffer::id`]; a clone is new contents as far as
/// backends know: it gets a fresh id.
///
/// A *streamed* buffer (a particle system's) is rewritten in place with
/// [`Buffer::rewrite`]: the id stays, the [`Buffer::generation`] moves on, and
/// devices rewrite their copy without reallocating while the new contents fit
/// in it. (Reach it through `Arc::get_mut`: devices hold no `Arc` of a buffer.)
#[derive(Debug)]
pub struct Buffer {
    id: BufferId,
    /// Bumped by every rewrite.
    generation: u64,
    /// The generation at which the indices last changed (a stream that
    /// keeps its triangles' pattern keeps them: devices skip their upload).
    index_generation: u64,
    /// Held only by this buffer: devices watch it (a `Weak`) to free their
    /// copy once the buffer is gone, without holding the buffer itself.
    alive: Arc<()>,
    /// Object-space bounds, computed once (the frame sorts transparent
    /// parts by their centre).
    bounds: Option<(Vec3, Vec3)>,
    /// [`Buffer::cover`]'s boxes, made on first use.
    cover: std::sync::OnceLock<Vec<[Vec3; 2]>>,
    vertices: Vec<Vertex>,
    indices: Vec<u32>,
    tangents: Option<Vec<Vec3>>,
    skin: Option<Vec<VertexSkin>>,
    /// Per-vertex RGBA colours; empty: none (kept as a `Vec`, not an
    /// `Option`, so a stream keeps its capacity).
    colors: Vec<Vec4>,
}

impl Clone for Buffer {
    /// A new buffer (its own id) with the same contents.
    fn clone(&self) -> Self {
        Self {
            cover: self.cover.clone(),
            tangents: self.tangents.clone(),
            skin: self.skin.clone(),
            colors: self.colors.clone(),
            ..Self::fresh(self.vertices.clone(), self.indices.clone(), self.bounds)
        }
    }
}

impl Default for Buffer {
    /// An empty buffer (a stream before its first write).
    fn default() -> Self {
        Self::fresh(Vec::new(), Vec::new(), None)
    }
}

impl Buffer {
    /// A new buffer, its own id at generation 0, of `vertices` and
    /// `indices` (already checked) within `bounds`, and no other attribute.
    fn fresh(vertices: Vec<Vertex>, indices: Vec<u32>, bounds: Option<(Vec3, Vec3)>) -> Self {
        Self {
            id: next_buffer_id(),
            generation: 0,
            index_generation: 0,
            alive: Arc::new(()),
            bounds,
            cover: std::sync::OnceLock::new(),
            vertices,
            indices,
            tangents: None,
            skin: None,
            colors: Vec::new(),
        }
    }

    /// Builds a buffer, checking that the indices form whole triangles and stay
    /// in range.
    pub fn new(vertices: Vec<Vertex>, indices: Vec<u32>) -> Result<Self, BufferError> {
        check_indices(&indices, vertices.len())?;
        let bounds = bounds(vertices.iter().map(|v| v.position));
        Ok(Self::fresh(vertices, indices, bounds))
    }

    /// Adds per-vertex tangents.
    pub fn with_tangents(mut self, tangents: Vec<Vec3>) -> Result<Self, BufferError> {
        self.check_count("tangents", tangents.len())?;
        self.tangents = Some(tangents);
        Ok(self)
    }

    /// Adds per-vertex tangents computed by MikkTSpace (the
    /// `bevy_mikktspace` crate, a port checked against the reference C
    /// implementation) from the positions, normals and texture coordinates.
    /// MikkTSpace gives a tangent per triangle corner; a vertex the index
    /// list shares between corners takes their normalized sum (the same
    /// tangent where MikkTSpace welds them), and a vertex it leaves without
    /// one (a degenerate triangle) takes a tangent perpendicular to its
    /// normal. The bitangent sign is dropped: the course's shaders take
    /// `B = cross(N, T)`.
    pub fn with_computed_tangents(mut self) -> Self {
        struct Corners<'a> {
            vertices: &'a [Vertex],
            indices: &'a [u32],
            sums: Vec<Vec3>,
        }
        impl Corners<'_> {
            fn vertex(&self, face: usize, vert: usize) -> &Vertex {
                &self.vertices[self.indices[3 * face + vert] as usize]
            }
        }
        impl bevy_mikktspace::Geometry for Corners<'_> {
            fn num_faces(&self) -> usize {
                self.indices.len() / 3
            }
            fn num_vertices_of_face(&self, _: usize) -> usize {
                3
            }
            fn position(&self, face: usize, vert: usize) -> [f32; 3] {
                self.vertex(face, vert).position.to_array()
            }
            fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
                self.vertex(face, vert).normal.to_array()
            }
            fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
                self.vertex(face, vert).texcoord.to_array()
            }
            fn set_tangent(
                &mut self,
                space: Option<bevy_mikktspace::TangentSpace>,
                face: usize,
                vert: usize,
            ) {
                if let Some(space) = space {
                    let i = self.indices[3 * face + vert] as usize;
                    self.sums[i] += Vec3::from_array(space.tangent());
                }
            }
        }
        let mut corners = Corners {
            vertices: &self.vertices,
            indices: &self.indices,
            sums: vec![Vec3::ZERO; self.vertices.len()],
        };
        // An error leaves the sums it wrote (none): the fallback below.
        let _ = bevy_mikktspace::generate_tangents(&mut corners);
        let tangents = corners
            .sums
            .iter()
            .zip(&self.vertices)
            .map(|(sum, v)| {
                sum.try_normalize().unwrap_or_else(|| {
                    v.normal
                        .try_normalize()
                        .unwrap_or(Vec3::Z)
                        .any_orthonormal_vector()
                })
            })
            .collect();
        self.tangents = Some(tangents);
        self
    }

    /// Adds per-vertex bone influences.
    pub fn with_skin(mut self, skin: Vec<VertexSkin>) -> Result<Self, BufferError> {
        self.check_count("bone influences", skin.len())?;
        self.skin = Some(skin);
        Ok(self)
    }

    /// Adds per-vertex colours ([`crate::program::Attribute::Color`]), one a
    /// triangle: programs take them flat, and devices differ in which of
    /// a triangle's vertices they read.
    pub fn with_colors(mut self, colors: Vec<Vec4>) -> Result<Self, BufferError> {
        self.check_count("colours", colors.len())?;
        self.colors = colors;
        Ok(self)
    }

    /// The wireframe view's copy of this buffer ([`crate::program::WIRE`]):
    /// a vertex per triangle corner, with the corner's position and bone
    /// influences, and as its colour the corner's barycentric weights
    /// (`(1, 0, 0)`, `(0, 1, 0)`, `(0, 0, 1)`, alpha 1), from which the wire
    /// program finds each fragment's distance to the triangle's edges.
    pub fn wireframe(&self) -> Self {
        let corners = self.indices.len();
        let mut vertices = Vec::with_capacity(corners);
        let mut colors = Vec::with_capacity(corners);
        let mut skin = self.skin.as_ref().map(|_| Vec::with_capacity(corners));
        const WEIGHTS: [Vec4; 3] = [
            Vec4::new(1.0, 0.0, 0.0, 1.0),
            Vec4::new(0.0, 1.0, 0.0, 1.0),
            Vec4::new(0.0, 0.0, 1.0, 1.0),
        ];
        for (k, &i) in self.indices.iter().enumerate() {
            // In range: Buffer::new and rewrite check every index.
            let i = i as usize;
            vertices.push(self.vertices[i]);
            colors.push(WEIGHTS[k % 3]);
            if let (Some(out), Some(from)) = (skin.as_mut(), self.skin.as_ref()) {
                out.push(from[i]);
            }
        }
        Self {
            skin,
            colors,
            ..Self::fresh(vertices, (0..corners as u32).collect(), self.bounds)
        }
    }

    fn check_count(&self, attribute: &'static str, count: usize) -> Result<(), BufferError> {
        if count == self.vertices.len() {
            Ok(())
        } else {
            Err(BufferError::AttributeCount {
                attribute,
                count,
                vertex_count: self.vertices.len(),
            })
        }
    }

    /// Replaces the vertices and indices in place (the vectors keep their
    /// capacity: a steady stream allocates nothing), checked as
    /// [`Buffer::new`] checks them; the id stays and the generation moves
    /// on. Tangents and bone influences, which would no longer match, are
    /// dropped. On an error the buffer is unchanged.
    pub fn rewrite(&mut self, vertices: &[Vertex], indices: &[u32]) -> Result<(), BufferError> {
        check_indices(indices, vertices.len())?;
        self.vertices.clear();
        self.vertices.extend_from_slice(vertices);
        self.indices.clear();
        self.indices.extend_from_slice(indices);
        self.tangents = None;
        self.skin = None;
        self.colors.clear();
        self.bounds = bounds(vertices.iter().map(|v| v.position));
        self.generation += 1;
        self.index_generation = self.generation;
        Ok(())
    }

    /// Rewrites the buffer in place through `fill`, which gets the vertex,
    /// colour and index vectors as they were, their capacity kept (a steady
    /// stream allocates nothing, and a writer that overwrites them in place
    /// pays no clearing), and leaves them holding the new contents; no
    /// colours means none. `fill` returns a box that holds every vertex it
    /// wrote when it knows one (a writer that makes the corners knows their
    /// box for less than a pass over them; it may be larger than the tight
    /// box by rounding), or `None` to have it computed.
    /// Checked as [`Buffer::new`] and
    /// [`Buffer::with_colors`] check; on an error the buffer is left empty.
    /// Tangents and bone influences are dropped; the id stays and the
    /// generation moves on.
    pub fn rewrite_with(
        &mut self,
        fill: impl FnOnce(
            &mut Vec<Vertex>,
            &mut Vec<Vec4>,
            &mut StreamIndices<'_>,
        ) -> Option<(Vec3, Vec3)>,
    ) -> Result<(), BufferError> {
        self.tangents = None;
        self.skin = None;
        self.generation += 1;
        let vertex_count = self.vertices.len();
        let mut indices = StreamIndices {
            indices: &mut self.indices,
            changed: false,
        };
        let known = fill(&mut self.vertices, &mut self.colors, &mut indices);
        let changed = indices.changed;
        if changed {
            self.index_generation = self.generation;
        }
        // Indices kept over as many vertices were checked when written.
        let checked = if changed || self.vertices.len() != vertex_count {
            check_indices(&self.indices, self.vertices.len())
        } else {
            Ok(())
        };
        let checked = checked.and_then(|()| {
            if self.colors.is_empty() {
                Ok(())
            } else {
                self.check_count("colours", self.colors.len())
            }
        });
        if let Err(e) = checked {
            self.vertices.clear();
            self.colors.clear();
            self.indices.clear();
            self.index_generation = self.generation;
            self.bounds = None;
            return Err(e);
        }
        self.bounds = match known {
            Some(b) if !self.vertices.is_empty() => {
                debug_assert!(
                    self.vertices
                        .iter()
                        .all(|v| v.position.cmpge(b.0).all() && v.position.cmple(b.1).all()),
                    "the box given holds every vertex"
                );
                Some(b)
            }
            _ => bounds(self.vertices.iter().map(|v| v.position)),
        };
        Ok(())
    }

    /// Vertices the buffer holds room for (a stream reserves ahead; devices
    /// size their copy by it, so a stream that grows within it reallocates
    /// nothing on the GPU either).
    pub fn vertex_capacity(&self) -> usize {
        self.vertices.capacity()
    }
    /// Indices the buffer holds room for.
    pub fn index_capacity(&self) -> usize {
        self.indices.capacity()
    }
    /// Colours the buffer holds room for.
    pub fn color_capacity(&self) -> usize {
        self.colors.capacity()
    }

    /// Identity of these contents, for backends' upload caches.
    pub fn id(&self) -> BufferId {
        self.id
    }
    /// How many times the buffer has been rewritten ([`Buffer::rewrite`]).
    pub fn generation(&self) -> u64 {
        self.generation
    }
    /// The [`Buffer::generation`] at which the indices last changed: a
    /// device whose copy of the indices is of this generation or later
    /// need not upload them again.
    pub fn index_generation(&self) -> u64 {
        self.index_generation
    }
    /// Lives exactly as long as the buffer: what devices watch to free their copy.
    pub fn liveness(&self) -> std::sync::Weak<()> {
        Arc::downgrade(&self.alive)
    }
    /// The vertices.
    pub fn vertices(&self) -> &[Vertex] {
        &self.vertices
    }
    /// The indices, three per triangle.
    pub fn indices(&self) -> &[u32] {
        &self.indices
    }
    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }
    /// Per-vertex tangents, if the buffer has them.
    pub fn tangents(&self) -> Option<&[Vec3]> {
        self.tangents.as_deref()
    }
    /// Per-vertex bone influences, if the buffer has them.
    pub fn skin(&self) -> Option<&[VertexSkin]> {
        self.skin.as_deref()
    }
    /// Per-vertex colours, if the buffer has them.
    pub fn colors(&self) -> Option<&[Vec4]> {
        (!self.colors.is_empty()).then_some(self.colors.as_slice())
    }

    /// Object-space bounds `(min, max)`; `None` without vertices.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        self.bounds
    }

    /// The centre of the object-space bounds (the origin without vertices).
    pub fn centre(&self) -> Vec3 {
        self.bounds.map_or(Vec3::ZERO, |(lo, hi)| 0.5 * (lo + hi))
    }

    /// Object-space boxes (`[min, max]`) that together hold every
    /// triangle, tighter than [`Buffer::bounds`] for a surface: the bounds
    /// cut into 8 × 8 × 8 cells, the cells each triangle's box touches kept,
    /// runs of them along x merged. Made once, on first use; `None` for a
    /// stream (rewritten: its bounds serve) and for a buffer of few
    /// triangles (its bounds are as good). What the frame's light grid
    /// lists lights for (`LightGrid::build_within`).
    pub fn cover(&self) -> Option<&[[Vec3; 2]]> {
        const CELLS: usize = 8;
        if self.generation > 0 || self.indices.len() < 3 * 64 {
            return None;
        }
        let (lo, hi) = self.bounds?;
        let boxes = self.cover.get_or_init(|| {
            let size = ((hi - lo) / CELLS as f32).max(Vec3::splat(f32::MIN_POSITIVE));
            let cell = |p: Vec3| {
                ((p - lo) / size)
                    .floor()
                    .clamp(Vec3::ZERO, Vec3::splat((CELLS - 1) as f32))
                    .as_uvec3()
            };
            let mut marked = [false; CELLS * CELLS * CELLS];
            for t in self.indices.chunks_exact(3) {
                let [a, b, c] = [t[0], t[1], t[2]].map(|i| self.vertices[i as usize].position);
                let (c0, c1) = (cell(a.min(b).min(c)), cell(a.max(b).max(c)));
                for z in c0.z..=c1.z {
                    for y in c0.y..=c1.y {
                        let row = (z as usize * CELLS + y as usize) * CELLS;
                        marked[row + c0.x as usize..=row + c1.x as usize].fill(true);
                    }
                }
            }
            // Each run a box, a thousandth of the bounds larger for rounding.
            let margin = (hi - lo) * 1e-3;
            let mut boxes = Vec::new();
            for z in 0..CELLS {
                for y in 0..CELLS {
                    let row = (z * CELLS + y) * CELLS;
                    let mut x = 0;
                    while x < CELLS {
                        if !marked[row + x] {
                            x += 1;
                            continue;
                        }
                        let start = x;
                        while x < CELLS && marked[row + x] {
                            x += 1;
                        }
                        let at = |x: usize, y: usize, z: usize| {
                            lo + Vec3::new(x as f32, y as f32, z as f32) * (hi - lo) / CELLS as f32
                        };
                        boxes.push([at(start, y, z) - margin, at(x, y + 1, z + 1) + margin]);
                    }
                }
            }
            boxes
        });
        Some(boxes)
    }
}

/// The index vector [`Buffer::rewrite_with`] hands its writer: reading it
/// costs nothing, and changing it ([`StreamIndices::get_mut`]) marks the
/// indices rewritten, so they are checked again and devices upload them.
#[derive(Debug)]
pub struct StreamIndices<'a> {
    indices: &'a mut Vec<u32>,
    changed: bool,
}

impl StreamIndices<'_> {
    /// The indices as they are (the last write's, until changed).
    pub fn get(&self) -> &[u32] {
        self.indices
    }
    /// The indices to change (with their capacity): marks them rewritten.
    pub fn get_mut(&mut self) -> &mut Vec<u32> {
        self.changed = true;
        self.indices
    }
}

/// Whole triangles, every index below `vertex_count`.
fn check_indices(indices: &[u32], vertex_count: usize) -> Result<(), BufferError> {
    if !indices.len().is_multiple_of(3) {
        return Err(BufferError::NotTriangles {
            count: indices.len(),
        });
    }
    // The largest index first (a reduction that vectorizes): a stream of
    // 60,000 indices is checked every frame.
    let largest = indices.iter().copied().max().map_or(0, |i| i as usize);
    if largest < vertex_count || indices.is_empty() {
        return Ok(());
    }
    if let Some((position, &value)) = indices
        .iter()
        .enumerate()
        .find(|&(_, &i)| i as usize >= vertex_count)
    {
        return Err(BufferError::IndexOutOfRange {
            position,
            value,
            vertex_count,
        });
    }
    Ok(())
}

/// The axis-aligned box `(min, max)` around some points; `None` for none.
pub fn bounds(mut points: impl Iterator<Item = Vec3>) -> Option<(Vec3, Vec3)> {
    let first = points.next()?;
    // Comparisons the compiler can turn into vector min/max (`Vec3::min`
    // keeps NaN rules that stop it); a NaN position never widens the box.
    let (mut lo, mut hi) = (first.to_array(), first.to_array());
    for p in points {
        let p = p.to_array();
        for k in 0..3 {
            lo[k] = if p[k] < lo[k] { p[k] } else { lo[k] };
            hi[k] = if p[k] > hi[k] { p[k] } else { hi[k] };
        }
    }
    Some((Vec3::from_array(lo), Vec3::from_array(hi)))
}

/// Smooth per-vertex normals of a triangle list: each vertex gets the normalized
/// sum of its triangles' area-weighted face normals (counter-clockwise front
/// faces). A vertex touched by no triangle of non-zero area gets `+Z`.
pub fn smooth_normals(positions: &[Vec3], indices: &[u32]) -> Vec<Vec3> {
    let mut normals = vec![Vec3::ZERO; positions.len()];
    for tri in indices.chunks_exact(3) {
        let [a, b, c] = [tri[0], tri[1], tri[2]].map(|i| i as usize);
        let (Some(&pa), Some(&pb), Some(&pc)) =
            (positions.get(a), positions.get(b), positions.get(c))
        else {
            continue;
        };
        // The cross product's length is twice the area: area weighting for free.
        let face = (pb - pa).cross(pc - pa);
        for i in [a, b, c] {
            normals[i] += face;
        }
    }
    for n in &mut normals {
        *n = n.try_normalize().unwrap_or(Vec3::Z);
    }
    normals
}

#[cfg(test)]
mod tests {
    use glam::Vec2;

    use super::*;

    fn v(x: f32, y: f32, z: f32) -> Vertex {
        Vertex::new(Vec3::new(x, y, z), Vec2::ZERO, Vec3::Z)
    }

    #[test]
    fn the_wireframe_copy_has_a_vertex_per_corner_weighted_by_its_corner() {
        let b = Buffer::new(
            vec![
                v(0.0, 0.0, 0.0),
                v(1.0, 0.0, 0.0),
                v(1.0, 1.0, 0.0),
                v(0.0, 1.0, 0.0),
            ],
            vec![0, 1, 2, 0, 2, 3],
        )
        .unwrap()
        .with_skin(vec![
            VertexSkin {
                indices: [1, -1, -1, -1],
                weights: [1.0, 0.0, 0.0, 0.0]
            };
            4
        ])
        .unwrap();
        let w = b.wireframe();
        assert_ne!(w.id(), b.id());
        assert_eq!(w.indices(), [0, 1, 2, 3, 4, 5]);
        let corners: Vec<Vec3> = w.vertices().iter().map(|v| v.position).collect();
        let expected: Vec<Vec3> = [0, 1, 2, 0, 2, 3]
            .iter()
            .map(|&i| b.vertices()[i].position)
            .collect();
        assert_eq!(corners, expected);
        let weights = w.colors().unwrap();
        for (k, c) in weights.iter().enumerate() {
            let mut e = Vec4::new(0.0, 0.0, 0.0, 1.0);
            e[k % 3] = 1.0;
            assert_eq!(*c, e);
        }
        assert_eq!(w.skin().map(<[VertexSkin]>::len), Some(6));
        assert_eq!(w.bounds(), b.bounds());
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
