//! The file's own data model: what a .msh.xml says, element by element, before
//! it becomes a [`farol_core::Mesh`].

use farol_core::BlendMode;

/// Which of the two layouts found in the wild a file used.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Layout {
    /// `mesh/buffers/buffer/material` (the current one).
    #[default]
    Buffers,
    /// `mesh/submeshes/submesh` with `texture` directly inside (the older one).
    Submeshes,
}

/// A whole .msh.xml file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MeshDocument {
    /// The layout the file used (the writer always writes [`Layout::Buffers`]).
    pub layout: Layout,
    /// One entry per `buffer` (or `submesh`), in order.
    pub buffers: Vec<BufferElement>,
    /// `last_frame`, if present.
    pub last_frame: Option<u32>,
    /// `bones/bone*`.
    pub bones: Vec<BoneElement>,
    /// `materials/material*`: the named materials of the older layout's
    /// Practice-7 files, as written. The buffers that name one already hold
    /// it, resolved ([`BufferElement::material`]).
    pub materials: Vec<NamedMaterialElement>,
    /// The elements the loader does not read, each named with where it first
    /// appears (they are skipped with their contents, and warned about once).
    pub ignored: Vec<IgnoredElement>,
}

impl MeshDocument {
    /// The document as the writer writes it, the current layout: the named
    /// materials and the buffers' references to them dropped (each buffer
    /// holds its resolved material), nothing ignored. Loading a file of either
    /// layout and then this gives the same mesh as the file.
    pub fn as_current_layout(&self) -> Self {
        let mut doc = self.clone();
        doc.layout = Layout::Buffers;
        doc.materials.clear();
        doc.ignored.clear();
        for b in &mut doc.buffers {
            b.material_name = None;
        }
        doc
    }
}

/// One named material of the older layout's `<materials>` block:
/// `<material><name>default</name><diffuse>…</diffuse>…</material>`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct NamedMaterialElement {
    /// `name`: what a submesh's `<material>` refers to.
    pub name: String,
    /// The fields (`diffuse` is that layout's word for `color`).
    pub material: MaterialElement,
}

/// An element the loader does not read, first seen at `line`:`column`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct IgnoredElement {
    /// Its path from the root, e.g. `mesh/buffers/buffer/colours`.
    pub path: String,
    /// Line (from 1).
    pub line: usize,
    /// Column (from 1).
    pub column: usize,
}

/// One `buffer` (or `submesh`): its material and its vertex data as flat lists.
/// The loader guarantees the counts agree (see [`crate::load`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BufferElement {
    /// The `material` block (or the submesh's `texture`); for a submesh that
    /// names a material, that material with the submesh's own fields (its
    /// `<texture>`) over it.
    pub material: MaterialElement,
    /// The name a submesh's `<material>` gives (older layout), if any.
    pub material_name: Option<String>,
    /// Three per triangle, each below the vertex count.
    pub indices: Vec<u32>,
    /// xyz per vertex.
    pub coords: Vec<f32>,
    /// uv per vertex.
    pub texcoords: Option<Vec<f32>>,
    /// xyz per vertex.
    pub normals: Option<Vec<f32>>,
    /// xyz per vertex.
    pub tangents: Option<Vec<f32>>,
    /// Four per vertex, −1 = unused.
    pub bone_indices: Option<Vec<i32>>,
    /// Four per vertex.
    pub bone_weights: Option<Vec<f32>>,
}

impl BufferElement {
    /// Number of vertices (`coords.len() / 3`).
    pub fn vertex_count(&self) -> usize {
        self.coords.len() / 3
    }
}

/// The `material` block; `None` where the file leaves a field out.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MaterialElement {
    /// `texture`: one name, or six for a cube map (left, right, front, back, top, bottom).
    pub texture: Option<Vec<String>>,
    /// `color`: r, g, b, a.
    pub color: Option<[f32; 4]>,
    /// `shininess`: 0..255.
    pub shininess: Option<u8>,
    /// `normal_texture`.
    pub normal_texture: Option<String>,
    /// `reflect_texture`: six names.
    pub reflect_texture: Option<Vec<String>>,
    /// `refract_texture`: six names.
    pub refract_texture: Option<Vec<String>>,
    /// `refract_coef`.
    pub refract_coef: Option<f32>,
    /// `blend`: alpha, add or mul.
    pub blend: Option<BlendMode>,
    /// `culling`.
    pub culling: Option<bool>,
    /// `depthwrite`.
    pub depth_write: Option<bool>,
    /// `lighting` (no course file has it; the course's materials have the
    /// state).
    pub lighting: Option<bool>,
}

/// One `bone`: flat lists as the file writes them.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BoneElement {
    /// `name`.
    pub name: String,
    /// `parent` (absent on the root).
    pub parent: Option<String>,
    /// `inv_pose`: 16 floats, column-major.
    pub inv_pose: Vec<f32>,
    /// `positions`: (frame, x, y, z)*.
    pub positions: Vec<f32>,
    /// `rotations`: (frame, w, x, y, z)*.
    pub rotations: Vec<f32>,
    /// `scales`: (frame, x, y, z)*.
    pub scales: Vec<f32>,
}
