//! Programs declared once: each program's interface — its uniforms grouped by
//! how often they change, its samplers by kind, its vertex attributes — as one
//! Rust value, [`ProgramInterface`].
//!
//! From that one definition the GL backend resolves its default-block
//! locations (`lights[i].field` included), farol-wgpu lays out its uniform
//! block and bind groups, the reference reads the same values, and the tests
//! check every shipped GLSL and WGSL source. A user's program is checked
//! against the interface it names when it is created.
//!
//! farol ships these programs ([`Builtin`]): the [`LIGHTING`] program
//! (Practice 5, with Practice 7's maps and Practice 8's shadow map), [`UNLIT`]
//! (texture × colour), [`DEPTH_ONLY`], [`SKYBOX`] and [`DEPTH_VIEW`].

use std::sync::OnceLock;

use crate::uniforms::{
    BlockLayout, Frequency, LIGHT_FIELDS, LightField, MAX_LIGHTS, UniformId, block_layout_of,
};

/// The kind of texture a sampler reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SamplerKind {
    /// A 2D RGBA8 texture (`sampler2D`, `texture_2d<f32>`).
    Texture2D,
    /// A cube map (`samplerCube`, `texture_cube<f32>`).
    Cube,
    /// A depth texture (`sampler2D` read as depth, `texture_depth_2d`).
    Depth,
}

impl SamplerKind {
    /// The GLSL type of the sampler.
    pub fn glsl(self) -> &'static str {
        match self {
            Self::Texture2D | Self::Depth => "sampler2D",
            Self::Cube => "samplerCube",
        }
    }

    /// The WGSL type of its texture (a depth map is read as a float
    /// texture, texel by texel).
    pub fn wgsl(self) -> &'static str {
        match self {
            Self::Texture2D | Self::Depth => "texture_2d<f32>",
            Self::Cube => "texture_cube<f32>",
        }
    }
}

/// One sampler of a program: its name, kind and texture unit.
///
/// GL: `uniform sampler2D name;` on unit `unit`. WGSL: in group 1, a
/// `sampler` named `name` at binding `2·unit` and its texture at `2·unit + 1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SamplerDecl {
    /// Name of the sampler in the sources.
    pub name: &'static str,
    /// What it samples.
    pub kind: SamplerKind,
    /// Texture unit (GL) and binding pair (WGSL); the draw's texture slot.
    pub unit: u32,
}

impl SamplerDecl {
    /// The name of its texture in WGSL: `NAMEImage` for `NAMESampler`
    /// (`texSampler` → `texImage`), else the name and `Image`.
    pub fn wgsl_image_name(&self) -> String {
        let stem = self.name.strip_suffix("Sampler").unwrap_or(self.name);
        format!("{stem}Image")
    }
}

/// Where a vertex attribute comes from: [`crate::geometry::Buffer`] keeps its
/// vertices, tangents, bone influences and colours apart, and devices upload
/// each as a stream of its own.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VertexStream {
    /// [`crate::geometry::Vertex`]: position, texcoord, normal (32 bytes a vertex).
    Vertex,
    /// [`crate::geometry::Buffer::tangents`]: one `vec3` a vertex (12 bytes).
    Tangent,
    /// [`crate::geometry::Buffer::skin`]: [`crate::geometry::VertexSkin`] (32 bytes a vertex).
    Skin,
    /// [`crate::geometry::Buffer::colors`]: one RGBA `vec4` a vertex (16 bytes; a
    /// particle's colour and fade).
    Color,
}

impl VertexStream {
    /// Every stream, in vertex-buffer slot order.
    pub const ALL: [VertexStream; 4] = [Self::Vertex, Self::Tangent, Self::Skin, Self::Color];

    /// Bytes from one vertex to the next.
    pub fn stride(self) -> usize {
        match self {
            Self::Vertex => size_of::<crate::geometry::Vertex>(),
            Self::Tangent => size_of::<glam::Vec3>(),
            Self::Skin => size_of::<crate::geometry::VertexSkin>(),
            Self::Color => size_of::<glam::Vec4>(),
        }
    }

    /// Its vertex-buffer slot on wgpu.
    pub fn slot(self) -> u32 {
        self as u32
    }
}

/// A vertex attribute a program may read, with its fixed location.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Attribute {
    /// `vec3 vpos`, location 0.
    Position,
    /// `vec2 vtex`, location 1.
    Texcoord,
    /// `vec3 vnormal`, location 2.
    Normal,
    /// `vec3 vtangent`, location 3 (normal maps).
    Tangent,
    /// `ivec4 vboneIndices`, location 4 (skinning; −1 marks an unused slot).
    BoneIndices,
    /// `vec4 vboneWeights`, location 5 (skinning).
    BoneWeights,
    /// `vec4 vcolor`, location 6: multiplied into the material's colour,
    /// white where the buffer has no colours. Passed on *flat*, one colour a
    /// triangle: a buffer's colours must be the same on a triangle's three
    /// vertices (devices differ in the vertex they take; farol writes one
    /// colour a particle).
    Color,
}

impl Attribute {
    /// Every attribute, in location order.
    pub const ALL: [Attribute; 7] = [
        Self::Position,
        Self::Texcoord,
        Self::Normal,
        Self::Tangent,
        Self::BoneIndices,
        Self::BoneWeights,
        Self::Color,
    ];

    /// Name in the shaders.
    pub fn name(self) -> &'static str {
        match self {
            Self::Position => "vpos",
            Self::Texcoord => "vtex",
            Self::Normal => "vnormal",
            Self::Tangent => "vtangent",
            Self::BoneIndices => "vboneIndices",
            Self::BoneWeights => "vboneWeights",
            Self::Color => "vcolor",
        }
    }
    /// GL attribute index and WGSL `@location`.
    pub fn location(self) -> u32 {
        self as u32
    }
    /// Number of components.
    pub fn components(self) -> u32 {
        match self {
            Self::Texcoord => 2,
            Self::Position | Self::Normal | Self::Tangent => 3,
            Self::BoneIndices | Self::BoneWeights | Self::Color => 4,
        }
    }
    /// Its GLSL type (`vec3`, `ivec4`, …).
    pub fn glsl(self) -> &'static str {
        match (self.is_integer(), self.components()) {
            (true, _) => "ivec4",
            (false, 2) => "vec2",
            (false, 3) => "vec3",
            _ => "vec4",
        }
    }

    /// Whether its components are `i32` (else `f32`).
    pub fn is_integer(self) -> bool {
        self == Self::BoneIndices
    }
    /// The stream it is read from.
    pub fn stream(self) -> VertexStream {
        match self {
            Self::Position | Self::Texcoord | Self::Normal => VertexStream::Vertex,
            Self::Tangent => VertexStream::Tangent,
            Self::BoneIndices | Self::BoneWeights => VertexStream::Skin,
            Self::Color => VertexStream::Color,
        }
    }
    /// Byte offset in its stream's vertex.
    pub fn offset(self) -> usize {
        match self {
            Self::Position => std::mem::offset_of!(crate::geometry::Vertex, position),
            Self::Texcoord => std::mem::offset_of!(crate::geometry::Vertex, texcoord),
            Self::Normal => std::mem::offset_of!(crate::geometry::Vertex, normal),
            Self::Tangent | Self::Color => 0,
            Self::BoneIndices => std::mem::offset_of!(crate::geometry::VertexSkin, indices),
            Self::BoneWeights => std::mem::offset_of!(crate::geometry::VertexSkin, weights),
        }
    }
}

/// The interface of one program: everything a device, the frame and the
/// tests need to know about it, declared once.
#[derive(Debug)]
pub struct ProgramInterface {
    /// A short name for errors and logs (`"lighting"`).
    pub name: &'static str,
    /// The uniforms of core's vocabulary ([`crate::uniforms::GLOBAL_UNIFORMS`]) the program
    /// declares, in the order its uniform block lays them out.
    pub uniforms: &'static [UniformId],
    /// Whether it declares `uniform Light lights[MAX_LIGHTS]` (last in the block).
    pub lights: bool,
    /// Its samplers, by unit.
    pub samplers: &'static [SamplerDecl],
    /// The vertex attributes it reads.
    pub attributes: &'static [Attribute],
    /// Whether it writes colour (`false`: depth only; the frame then masks
    /// colour writes).
    pub writes_color: bool,
    layout: OnceLock<BlockLayout>,
}

impl ProgramInterface {
    /// An interface; see the fields.
    pub const fn new(
        name: &'static str,
        uniforms: &'static [UniformId],
        lights: bool,
        samplers: &'static [SamplerDecl],
        attributes: &'static [Attribute],
        writes_color: bool,
    ) -> Self {
        Self {
            name,
            uniforms,
            lights,
            samplers,
            attributes,
            writes_color,
            layout: OnceLock::new(),
        }
    }

    /// The byte layout of its uniform block (WGSL uniform address space /
    /// std140), computed once.
    pub fn block_layout(&self) -> &BlockLayout {
        self.layout
            .get_or_init(|| block_layout_of(self.uniforms, self.lights))
    }

    /// Whether the program declares this uniform (a light field counts when
    /// it declares the light array).
    pub fn uses(&self, id: UniformId) -> bool {
        match id.as_light() {
            Some(_) => self.lights,
            None => self.uniforms.contains(&id.array_element().0),
        }
    }

    /// Whether the program skins: it declares `animMatrices` and reads the
    /// bone indices (Practice 9; the weights too, unless it moves each
    /// vertex by one bone). A posed skinned mesh is drawn only by such a
    /// program ([`crate::device::FrameError::CannotSkin`]).
    pub fn skins(&self) -> bool {
        self.uses(UniformId::ANIM_MATRICES) && self.attributes.contains(&Attribute::BoneIndices)
    }

    /// Whether its clustered variants may read the light buffers
    /// ([`LIGHT_BUFFER`], [`CLUSTER_BUFFER`]): it declares where the pass's
    /// part of the cluster buffer starts (`clusterCellBase`).
    pub fn reads_clusters(&self) -> bool {
        self.uses(UniformId::CLUSTER_CELL_BASE)
    }

    /// Every uniform id it declares, every element of an array and light
    /// fields included, in block order.
    pub fn uniform_ids(&self) -> impl Iterator<Item = UniformId> + '_ {
        let lights = UniformId::all()
            .filter(|id| id.as_light().is_some())
            .take(if self.lights {
                MAX_LIGHTS * LIGHT_FIELDS.len()
            } else {
                0
            });
        let elements = self
            .uniforms
            .iter()
            .flat_map(|&id| UniformId::all().skip(id.index()).take(id.decl().len));
        elements.chain(lights)
    }

    /// The uniforms it declares that change at `frequency`.
    pub fn group(&self, frequency: Frequency) -> impl Iterator<Item = UniformId> + '_ {
        self.uniform_ids()
            .filter(move |id| id.frequency() == frequency)
    }

    /// Whether it reads any attribute of `stream`.
    pub fn reads(&self, stream: VertexStream) -> bool {
        self.attributes.iter().any(|a| a.stream() == stream)
    }

    /// The sampler on `unit`, if any.
    pub fn sampler(&self, unit: u32) -> Option<&SamplerDecl> {
        self.samplers.iter().find(|s| s.unit == unit)
    }

    /// The GLSL declarations of its uniforms, samplers and light record
    /// (`struct Light`, then `uniform Light lights[MAX_LIGHTS]` last): what
    /// farol-gl puts into a built-in program's two stages at load, after
    /// the `#version` line and the `MAX_LIGHTS` / `MAX_BONES` defines (the
    /// shipped files do not declare them: this is their one definition).
    pub fn glsl_declarations(&self) -> String {
        let mut s = String::new();
        if self.lights {
            s += &format!("struct {} {{\n", crate::uniforms::LIGHT_STRUCT);
            for d in LIGHT_FIELDS {
                s += &format!("    {} {};\n", d.ty.glsl(), d.name);
            }
            s += "};\n";
        }
        for id in self.uniforms {
            let d = id.decl();
            if d.len > 1 {
                s += &format!("uniform {} {}[{}];\n", d.ty.glsl(), d.name, d.len);
            } else {
                s += &format!("uniform {} {};\n", d.ty.glsl(), d.name);
            }
        }
        for sampler in self.samplers {
            s += &format!("uniform {} {};\n", sampler.kind.glsl(), sampler.name);
        }
        if self.lights {
            s += &format!(
                "uniform {} {}[MAX_LIGHTS];\n",
                crate::uniforms::LIGHT_STRUCT,
                crate::uniforms::LIGHT_ARRAY
            );
        }
        s
    }

    /// The GLSL vertex stage's inputs: `in TYPE NAME;` for each attribute
    /// it reads (farol-gl binds each to its [`Attribute::location`]).
    pub fn glsl_attributes(&self) -> String {
        self.attributes
            .iter()
            .map(|a| format!("in {} {};\n", a.glsl(), a.name()))
            .collect()
    }

    /// The WGSL declarations of its uniform block, light record and
    /// samplers: `struct Light`, `struct Uniforms` in the block's order
    /// (the layout [`ProgramInterface::block_layout`] computes), `var<uniform>
    /// u` on group 0, binding 0, and each sampler on group 1 as a
    /// `sampler` at binding `2 · unit` and its texture (`NAMEImage` for
    /// `NAMESampler`) at `2 · unit + 1`. farol-wgpu appends them to a
    /// built-in program's module at load (WGSL declares in any order, so
    /// the file's lines stay its own).
    pub fn wgsl_declarations(&self) -> String {
        let mut s = String::new();
        if self.lights {
            s += &format!("struct {} {{\n", crate::uniforms::LIGHT_STRUCT);
            for d in LIGHT_FIELDS {
                s += &format!("    {}: {},\n", d.name, d.ty.wgsl());
            }
            s += "}\n";
        }
        s += "struct Uniforms {\n";
        for id in self.uniforms {
            let d = id.decl();
            if d.len > 1 {
                s += &format!("    {}: array<{}, {}>,\n", d.name, d.ty.wgsl(), d.len);
            } else {
                s += &format!("    {}: {},\n", d.name, d.ty.wgsl());
            }
        }
        if self.lights {
            s += &format!(
                "    {}: array<{}, MAX_LIGHTS>,\n",
                crate::uniforms::LIGHT_ARRAY,
                crate::uniforms::LIGHT_STRUCT
            );
        }
        s += "}\n@group(0) @binding(0) var<uniform> u: Uniforms;\n";
        for sampler in self.samplers {
            let image = sampler.wgsl_image_name();
            s += &format!(
                "@group(1) @binding({}) var {}: sampler;\n@group(1) @binding({}) var {image}: {};\n",
                2 * sampler.unit,
                sampler.name,
                2 * sampler.unit + 1,
                sampler.kind.wgsl()
            );
        }
        s
    }
}

/// The colour texture's sampler: unit 0, 2D.
pub const COLOR_SAMPLER: SamplerDecl = SamplerDecl {
    name: "texSampler",
    kind: SamplerKind::Texture2D,
    unit: 0,
};

/// The normal map's sampler: unit 1, 2D.
pub const NORMAL_SAMPLER: SamplerDecl = SamplerDecl {
    name: "normalSampler",
    kind: SamplerKind::Texture2D,
    unit: 1,
};

/// The reflection cube map's sampler: unit 2.
pub const REFLECT_SAMPLER: SamplerDecl = SamplerDecl {
    name: "reflectSampler",
    kind: SamplerKind::Cube,
    unit: 2,
};

/// The refraction cube map's sampler: unit 3.
pub const REFRACT_SAMPLER: SamplerDecl = SamplerDecl {
    name: "refractSampler",
    kind: SamplerKind::Cube,
    unit: 3,
};

/// The colour texture's sampler when that texture is a cube map: unit 4
/// (`Material::textures` puts a cube-map colour texture there).
pub const CUBE_SAMPLER: SamplerDecl = SamplerDecl {
    name: "cubeSampler",
    kind: SamplerKind::Cube,
    unit: 4,
};

/// The shadow map's sampler: unit 5, depth (Practice 8; read texel by
/// texel, `texelFetch` / `textureLoad`).
pub const SHADOW_SAMPLER: SamplerDecl = SamplerDecl {
    name: "shadowSampler",
    kind: SamplerKind::Depth,
    unit: 5,
};

/// The point light's cube shadow map: unit 6, depth, its six faces side by
/// side (Practice 8, beyond the course; `shadow`).
pub const POINT_SHADOW_SAMPLER: SamplerDecl = SamplerDecl {
    name: "pointShadowSampler",
    kind: SamplerKind::Depth,
    unit: 6,
};

/// The lighting program: per-fragment Blinn-Phong in eye space,
/// `lighting::shade`, over the base colour `materialColor · vcolor
/// (· texture)` (Practice 5), with the normal from a normal map
/// (`lighting::normal_mapped`) and the colour mixed with a
/// reflection and a refraction (`lighting::environment`;
/// Practice 7), and one light's share dropped where the shadow map says the
/// fragment is in its shadow (`lighting::shadow_visibility`;
/// Practice 8). Shipped as `shaders/{glsl,wgsl}/lighting.*`.
pub static LIGHTING: ProgramInterface = ProgramInterface::new(
    "lighting",
    &LIGHTING_UNIFORMS,
    true,
    &LIGHTING_SAMPLERS,
    &[
        Attribute::Position,
        Attribute::Texcoord,
        Attribute::Normal,
        Attribute::Tangent,
        Attribute::Color,
    ],
    true,
);

/// The lighting program's uniforms, in its block's order.
const LIGHTING_UNIFORMS: [UniformId; 30] = [
    UniformId::MVP,
    UniformId::MODEL_VIEW,
    UniformId::NORMAL_MATRIX,
    UniformId::AMBIENT,
    UniformId::NUM_LIGHTS,
    UniformId::MATERIAL_COLOR,
    UniformId::SHININESS,
    UniformId::USE_TEXTURE,
    UniformId::USE_NORMAL_TEXTURE,
    UniformId::USE_REFLECT_TEXTURE,
    UniformId::USE_REFRACT_TEXTURE,
    UniformId::REFRACT_COEF,
    UniformId::EYE_TO_WORLD,
    UniformId::SHADOW_MATRIX,
    UniformId::SHADOW_LIGHT,
    UniformId::SHADOW_BIAS,
    UniformId::SHADOW_SLOPE_BIAS,
    UniformId::SHADOW_PCF,
    UniformId::POINT_SHADOW_LIGHT,
    UniformId::POINT_SHADOW_NEAR,
    UniformId::POINT_SHADOW_FAR,
    UniformId::POINT_SHADOW_BIAS,
    UniformId::CLUSTER_PROJECTION,
    UniformId::CLUSTER_GRID,
    UniformId::CLUSTER_DEPTH,
    UniformId::CLUSTER_LIGHTS,
    UniformId::CLUSTER_LIGHT_BASE,
    UniformId::CLUSTER_CELL_BASE,
    UniformId::ALPHA_CUTOFF,
    UniformId::NORMAL_SCALE,
];

/// The lighting program's samplers.
const LIGHTING_SAMPLERS: [SamplerDecl; 7] = [
    COLOR_SAMPLER,
    NORMAL_SAMPLER,
    REFLECT_SAMPLER,
    REFRACT_SAMPLER,
    CUBE_SAMPLER,
    SHADOW_SAMPLER,
    POINT_SHADOW_SAMPLER,
];

/// A program's uniforms, `uniforms`, and last `animMatrices`: its skinned
/// variant's (Practice 9), whose block keeps every other member's offset.
/// `N` is `uniforms.len() + 1` (checked when the constant is made).
const fn and_anim_matrices<const N: usize>(uniforms: &[UniformId]) -> [UniformId; N] {
    assert!(
        N == uniforms.len() + 1,
        "N must be one more than the uniforms"
    );
    let mut u = [UniformId::ANIM_MATRICES; N];
    let mut i = 0;
    while i < uniforms.len() {
        u[i] = uniforms[i];
        i += 1;
    }
    u
}

/// The lighting program's uniforms and, last, `animMatrices` (Practice 9).
const SKINNED_UNIFORMS: [UniformId; LIGHTING_UNIFORMS.len() + 1] =
    and_anim_matrices(&LIGHTING_UNIFORMS);

/// The lighting program skinned (Practice 9): [`LIGHTING`] with
/// `animMatrices[MAX_BONES]` and the bone influences, each vertex's
/// position and normal blended from zero by its bones' matrices
/// (`animation::skin`). The same sources as [`LIGHTING`], with
/// `FAROL_SKINNING` on.
pub static SKINNED_LIGHTING: ProgramInterface = ProgramInterface::new(
    "lighting-skinned",
    &SKINNED_UNIFORMS,
    true,
    &LIGHTING_SAMPLERS,
    &[
        Attribute::Position,
        Attribute::Texcoord,
        Attribute::Normal,
        Attribute::Tangent,
        Attribute::BoneIndices,
        Attribute::BoneWeights,
        Attribute::Color,
    ],
    true,
);

/// The light buffer of the lighting program's clustered variants
/// (`clusters`): GLSL `uniform samplerBuffer lightBuffer` (four
/// RGBA32F texels a light) on texture unit [`LIGHT_BUFFER_UNIT`]; WGSL
/// `var<storage, read> lightBuffer: array<Light>` at `@group(2) @binding(0)`.
pub const LIGHT_BUFFER: &str = "lightBuffer";
/// The cluster buffer of the clustered variants: GLSL `uniform
/// usamplerBuffer clusterBuffer` (R32UI) on texture unit
/// [`CLUSTER_BUFFER_UNIT`]; WGSL `var<storage, read> clusterBuffer:
/// array<u32>` at `@group(2) @binding(1)`.
pub const CLUSTER_BUFFER: &str = "clusterBuffer";
/// The most textures one draw binds.
pub const MAX_TEXTURES: usize = 7;

/// The file an `#include "NAME"` line names (the line alone, spaces
/// around it allowed): the one `#include` syntax farol-gl and farol-wgpu
/// resolve in the shipped shaders.
pub fn include_name(line: &str) -> Option<&str> {
    line.trim()
        .strip_prefix("#include \"")
        .and_then(|r| r.strip_suffix('"'))
}

/// Where each field of the light record ([`LIGHT_FIELDS`]) starts in
/// [`crate::lights::LightUniform`], in `f32`s: the record laid out as the
/// block lays out `struct Light` (std140: a `vec3` then a `float` share a
/// texel).
fn light_record_floats() -> Vec<usize> {
    let layout = block_layout_of(&[], true);
    LightField::ALL
        .iter()
        .map(|&f| {
            (layout.offsets[UniformId::light(0, f).index()].unwrap_or(0) - layout.lights_offset) / 4
        })
        .collect()
}

/// The light buffer's record, four texels (`vec4`s) a light: for each
/// component of each field, `(field, its component, texel, lane)`. It is
/// the block's own layout of `struct Light` (std140, [`LIGHT_FIELDS`]) with
/// one swap: the range takes `vector.w`'s lane, beside the position in
/// texel 0, and `vector.w` the range's, so that the clustered shaders'
/// first read of a record, `(position, range)`, tells whether a fragment is
/// past the light's reach before the rest is read. A new field takes its
/// block place here with no edit. The CPU's packing ([`pack_light`]) and
/// the shaders' readers ([`glsl_light_buffers`], [`wgsl_light_buffers`])
/// are generated from it.
pub fn light_buffer_record() -> &'static [(LightField, usize, usize, usize)] {
    static RECORD: OnceLock<Vec<(LightField, usize, usize, usize)>> = OnceLock::new();
    RECORD.get_or_init(|| {
        let starts = light_record_starts();
        let place = |f: LightField, c: usize| {
            let at = starts[f as usize] + c;
            (at / 4, at % 4)
        };
        let (range, w) = (place(LightField::Range, 0), place(LightField::Vector, 3));
        LightField::ALL
            .iter()
            .zip(LIGHT_FIELDS)
            .flat_map(|(&f, d)| {
                let n = d.ty.block_size_align().0 / 4;
                (0..n).map(move |c| (f, c))
            })
            .map(|(f, c)| {
                let (t, lane) = match place(f, c) {
                    p if p == range => w,
                    p if p == w => range,
                    p => p,
                };
                (f, c, t, lane)
            })
            .collect()
    })
}

/// One light's record in the light buffer ([`light_buffer_record`]);
/// lanes no field takes are 0, and so is the range of a light without a
/// position (`vector.w` 0).
pub fn pack_light(light: &crate::lights::LightUniform) -> [glam::Vec4; 4] {
    let from: [f32; 16] = bytemuck::cast(*light);
    let starts = light_record_starts();
    let mut texels = [[0.0f32; 4]; 4];
    for &(field, component, texel, lane) in light_buffer_record() {
        // The reach test goes from a position: a light without one (w 0,
        // directional) has no range there.
        let none = field == LightField::Range && light.vector.w != 1.0;
        texels[texel][lane] = if none {
            0.0
        } else {
            from[starts[field as usize] + component]
        };
    }
    texels.map(glam::Vec4::from_array)
}

/// [`light_record_floats`], computed once.
fn light_record_starts() -> &'static [usize] {
    static STARTS: OnceLock<Vec<usize>> = OnceLock::new();
    STARTS.get_or_init(light_record_floats)
}

/// Each field of the light record read from the buffer's texels `t0`…`t3`,
/// as a GLSL (`wgsl` false) or WGSL expression of the field's type.
fn light_field_reads(wgsl: bool) -> Vec<String> {
    use crate::uniforms::UniformType;
    const XYZW: [&str; 4] = ["x", "y", "z", "w"];
    LightField::ALL
        .iter()
        .zip(LIGHT_FIELDS)
        .map(|(&f, d)| {
            let parts: Vec<String> = light_buffer_record()
                .iter()
                .filter(|e| e.0 == f)
                .map(|&(_, _, t, lane)| format!("t{t}.{}", XYZW[lane]))
                .collect();
            match (d.ty, wgsl) {
                (UniformType::Float | UniformType::Int, _) => parts.join(""),
                (ty, false) => format!("{}({})", ty.glsl(), parts.join(", ")),
                (ty, true) => format!("{}({})", ty.wgsl(), parts.join(", ")),
            }
        })
        .collect()
}

/// The GLSL of the clustered variants' light buffers: `uniform samplerBuffer
/// lightBuffer` (the pass's records, [`light_buffer_record`]), `uniform
/// usamplerBuffer clusterBuffer` (per cluster `(first, count)`, then the
/// lists) and, for a program with the light record (`reader`, the lighting
/// program's; the debug program counts lights and reads only the cluster
/// buffer), the light buffer and `Light
/// lightAt(int i)`, light `i` of the pass read from the buffer, each field
/// from its lanes. Generated, as `struct Light` is.
pub fn glsl_light_buffers(reader: bool) -> String {
    let cells = format!("uniform usamplerBuffer {CLUSTER_BUFFER};\n");
    if !reader {
        return cells;
    }
    let buffers = format!("uniform samplerBuffer {LIGHT_BUFFER};\n{cells}");
    let fields = light_field_reads(false);
    format!(
        "{buffers}{light} lightAt(int i) {{\n    int t = 4 * (clusterLightBase + i);\n\
         \x20   vec4 t0 = texelFetch({LIGHT_BUFFER}, t);\n\
         \x20   vec4 t1 = texelFetch({LIGHT_BUFFER}, t + 1);\n\
         \x20   vec4 t2 = texelFetch({LIGHT_BUFFER}, t + 2);\n\
         \x20   vec4 t3 = texelFetch({LIGHT_BUFFER}, t + 3);\n\
         \x20   return {light}({});\n}}\n",
        fields.join(", "),
        light = crate::uniforms::LIGHT_STRUCT,
    )
}

/// The WGSL of the clustered variants' light buffers: `clusterBuffer`,
/// read-only storage on group 2, binding 1, and for a program with the
/// light record (`reader`) `lightBuffer` (binding 0) and `fn buffered_light(j:
/// i32) -> Light`, record `j` of the buffer (see [`glsl_light_buffers`]).
pub fn wgsl_light_buffers(reader: bool) -> String {
    let cells = format!("@group(2) @binding(1) var<storage, read> {CLUSTER_BUFFER}: array<u32>;\n");
    if !reader {
        return cells;
    }
    let buffers = format!(
        "@group(2) @binding(0) var<storage, read> {LIGHT_BUFFER}: array<vec4<f32>>;\n{cells}"
    );
    let fields = light_field_reads(true);
    format!(
        "{buffers}fn buffered_light(j: i32) -> {light} {{\n\
         \x20   let t0 = {LIGHT_BUFFER}[4 * j];\n\
         \x20   let t1 = {LIGHT_BUFFER}[4 * j + 1];\n\
         \x20   let t2 = {LIGHT_BUFFER}[4 * j + 2];\n\
         \x20   let t3 = {LIGHT_BUFFER}[4 * j + 3];\n\
         \x20   return {light}({});\n}}\n",
        fields.join(", "),
        light = crate::uniforms::LIGHT_STRUCT,
    )
}

/// The GL texture unit of [`LIGHT_BUFFER`]: the first after a draw's
/// [`crate::device::MAX_TEXTURES`].
pub const LIGHT_BUFFER_UNIT: u32 = MAX_TEXTURES as u32;
/// The GL texture unit of [`CLUSTER_BUFFER`].
pub const CLUSTER_BUFFER_UNIT: u32 = LIGHT_BUFFER_UNIT + 1;

/// The skybox's clip depth as a fraction of `w`: just inside the far plane
/// (`z = w` exactly can land a rounding past it and be clipped). Written as
/// `0.9999` in `shaders/{glsl,wgsl}/skybox.*` (the tests check).
pub const SKY_DEPTH: f32 = 0.999_9;

/// The skybox (Practice 7): `materialColor` times the colour cube map
/// (unit 4) looked up by the fragment's object-space position, drawn at the
/// far plane (`gl_Position = (mvp · p).xyww`) so that it never hides or
/// clips the scene, whatever the camera's far plane. Shipped as
/// `shaders/{glsl,wgsl}/skybox.*`.
pub static SKYBOX: ProgramInterface = ProgramInterface::new(
    "skybox",
    &[UniformId::MVP, UniformId::MATERIAL_COLOR],
    false,
    &[CUBE_SAMPLER],
    &[Attribute::Position],
    true,
);

/// The course's material with `lighting = false`: `materialColor` times the
/// vertex colour (`vcolor`, white without one), times the colour texture
/// when `useTexture` is 1. Shipped as `shaders/{glsl,wgsl}/unlit.*`.
pub static UNLIT: ProgramInterface = ProgramInterface::new(
    "unlit",
    &[
        UniformId::MVP,
        UniformId::MATERIAL_COLOR,
        UniformId::USE_TEXTURE,
        UniformId::ALPHA_CUTOFF,
    ],
    false,
    &[COLOR_SAMPLER],
    &[Attribute::Position, Attribute::Texcoord, Attribute::Color],
    true,
);

/// [`UNLIT`] skinned (Practice 9): a posed model's skinned buffer with
/// `lighting = false`, its position blended from zero by its bones'
/// matrices, as the lighting program's skinned variant does. The same
/// sources as [`UNLIT`], with `FAROL_SKINNING` on.
pub static UNLIT_SKINNED: ProgramInterface = ProgramInterface::new(
    "unlit-skinned",
    &[
        UniformId::MVP,
        UniformId::MATERIAL_COLOR,
        UniformId::USE_TEXTURE,
        UniformId::ALPHA_CUTOFF,
        UniformId::ANIM_MATRICES,
    ],
    false,
    &[COLOR_SAMPLER],
    &[
        Attribute::Position,
        Attribute::Texcoord,
        Attribute::BoneIndices,
        Attribute::BoneWeights,
        Attribute::Color,
    ],
    true,
);

/// The wireframe debug view's program ([`DebugView::Wireframe`]): each
/// part's triangles drawn again over the shaded frame from a copy of its
/// buffer with a vertex per corner (`Buffer::wireframe`), whose colour is
/// the corner's barycentric weights, `(1, 0, 0)`, `(0, 1, 0)`, `(0, 0, 1)`.
/// The weights travel to the fragment stage linear on the screen
/// (`noperspective`); a fragment less than one pixel from an edge (a
/// weight below its change over a pixel, `fwidth`) is `materialColor`,
/// the rest discarded. The clip position is pulled toward the eye by
/// [`WIRE_DEPTH_BIAS`]` · w`, so that the edges pass the depth test
/// (`LEQUAL`) over their own triangles and not behind others. Shipped as
/// `shaders/{glsl,wgsl}/wire.*`.
pub static WIRE: ProgramInterface = ProgramInterface::new(
    "wire",
    &[UniformId::MVP, UniformId::MATERIAL_COLOR],
    false,
    &[],
    &[Attribute::Position, Attribute::Color],
    true,
);

/// [`WIRE`] skinned (`FAROL_SKINNING`): a posed model's edges posed.
pub static WIRE_SKINNED: ProgramInterface = ProgramInterface::new(
    "wire-skinned",
    &[
        UniformId::MVP,
        UniformId::MATERIAL_COLOR,
        UniformId::ANIM_MATRICES,
    ],
    false,
    &[],
    &[
        Attribute::Position,
        Attribute::BoneIndices,
        Attribute::BoneWeights,
        Attribute::Color,
    ],
    true,
);

/// How far the wire program ([`WIRE`]) pulls its clip depth toward the eye,
/// as a fraction of `w` (`clip.z −= WIRE_DEPTH_BIAS · clip.w`). Written as
/// `2e-5` in `shaders/{glsl,wgsl}/wire.*` (the tests check).
pub const WIRE_DEPTH_BIAS: f32 = 2e-5;

/// Depth only: positions through `mvp`, no colour (a shadow map's pass, a
/// depth pre-pass, an invisible occluder). Shipped as `shaders/{glsl,wgsl}/depth.*`.
pub static DEPTH_ONLY: ProgramInterface = ProgramInterface::new(
    "depth-only",
    &[UniformId::MVP],
    false,
    &[],
    &[Attribute::Position],
    false,
);

/// The shadow map's viewer: the depth on unit 0 (a depth sampler, nearest)
/// as grey, `(d, d, d, 1)`, over a quad (the demo's depth-map key, `farol
/// render --depth-map`). Shipped as `shaders/{glsl,wgsl}/depth_view.*`.
pub static DEPTH_VIEW: ProgramInterface = ProgramInterface::new(
    "depth-view",
    &[UniformId::MVP],
    false,
    &[SamplerDecl {
        name: "depthSampler",
        kind: SamplerKind::Depth,
        unit: 0,
    }],
    &[Attribute::Position, Attribute::Texcoord],
    true,
);

/// [`DEPTH_ONLY`] skinned (Practice 9): a posed model's skinned buffer in a
/// shadow pass, its position blended from zero by its bones' matrices. The
/// same sources as [`DEPTH_ONLY`], with `FAROL_SKINNING` on.
pub static DEPTH_ONLY_SKINNED: ProgramInterface = ProgramInterface::new(
    "depth-only-skinned",
    &[UniformId::MVP, UniformId::ANIM_MATRICES],
    false,
    &[],
    &[
        Attribute::Position,
        Attribute::BoneIndices,
        Attribute::BoneWeights,
    ],
    false,
);

/// [`DEPTH_ONLY`] for a part with glTF's alpha mask (`Material::alpha_cutoff`):
/// its base colour's alpha (`materialColor · vcolor`, times unit 0's texture
/// when `useTexture` is 1) is cut as the lighting and unlit programs cut it,
/// so a masked part casts a masked shadow. The same sources as
/// [`DEPTH_ONLY`], with `FAROL_MASK` on.
pub static DEPTH_ONLY_MASKED: ProgramInterface = ProgramInterface::new(
    "depth-only-masked",
    &[
        UniformId::MVP,
        UniformId::MATERIAL_COLOR,
        UniformId::USE_TEXTURE,
        UniformId::ALPHA_CUTOFF,
    ],
    false,
    &[COLOR_SAMPLER],
    &[Attribute::Position, Attribute::Texcoord, Attribute::Color],
    false,
);

/// [`DEPTH_ONLY_MASKED`] skinned: `FAROL_MASK` and `FAROL_SKINNING` on.
pub static DEPTH_ONLY_MASKED_SKINNED: ProgramInterface = ProgramInterface::new(
    "depth-only-masked-skinned",
    &[
        UniformId::MVP,
        UniformId::MATERIAL_COLOR,
        UniformId::USE_TEXTURE,
        UniformId::ALPHA_CUTOFF,
        UniformId::ANIM_MATRICES,
    ],
    false,
    &[COLOR_SAMPLER],
    &[
        Attribute::Position,
        Attribute::Texcoord,
        Attribute::BoneIndices,
        Attribute::BoneWeights,
        Attribute::Color,
    ],
    false,
);

/// A debug view: what the debug program ([`DEBUG`]) shows of every part
/// instead of its shading. Its `debugView` number is its place in
/// [`DebugView::ALL`] plus one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DebugView {
    /// The eye-space normal, `N·½ + ½`.
    Normals,
    /// The world-space normal, `(eyeToWorld · N)·½ + ½`.
    WorldNormals,
    /// The eye-space tangent, `T·½ + ½` (grey without tangents).
    Tangents,
    /// The texture coordinates, `(u, v, 0)`.
    Uvs,
    /// The linear depth, `(−P.z − near)/(far − near)`, as grey.
    Depth,
    /// How many fragments each pixel gets: one tenth of white each, added,
    /// with no depth test.
    Overdraw,
    /// The weight of one bone (`World::set_debug_bone`) in each skinned
    /// vertex, as grey (black where a part is not posed).
    BoneWeight,
    /// The shadow map's texel each pixel reads (Practice 8), as a checker
    /// of light and dark texels; dark red outside the map or without one.
    ShadowTexels,
    /// How many lights the pixel's cluster lists (the lights its fragment
    /// loops over, [`crate::LightBuffers::cluster_lights`]), as a heat map
    /// ([`light_count_heat`]): black for none, then from blue through
    /// green, yellow and red to dark red at [`LIGHT_COUNT_RED`] or more. Drawn through the cluster grid
    /// ([`Builtin::DebugClustered`]) whatever the frame's lights.
    LightCount,
    /// The shaded frame with every part's triangle edges drawn over it
    /// ([`WIRE`]).
    Wireframe,
}

/// The light count from which the light-count view
/// ([`DebugView::LightCount`]) shows the ramp's end, dark red (0.5, 0, 0).
pub const LIGHT_COUNT_RED: u32 = 64;

/// The light-count view's colour for `count` lights: black for 0, else the
/// ramp `r = clamp(1.5 − |4t − 3|), g = clamp(1.5 − |4t − 2|), b =
/// clamp(1.5 − |4t − 1|)` at `t = clamp(log2(1 + count) / log2(1 +
/// LIGHT_COUNT_RED))`, a scale on which 1, 8 and 64 lights are far apart.
/// Written as `heat` in `shaders/{glsl,wgsl}/debug.*`.
pub fn light_count_heat(count: u32) -> [f32; 3] {
    if count == 0 {
        return [0.0; 3];
    }
    let t = ((1.0 + count as f32).log2() / (1.0 + LIGHT_COUNT_RED as f32).log2()).clamp(0.0, 1.0);
    let band = |c: f32| (1.5 - (4.0 * t - c).abs()).clamp(0.0, 1.0);
    [band(3.0), band(2.0), band(1.0)]
}

impl DebugView {
    /// Every view, in `debugView`'s order.
    pub const ALL: [Self; 10] = [
        Self::Normals,
        Self::WorldNormals,
        Self::Tangents,
        Self::Uvs,
        Self::Depth,
        Self::Overdraw,
        Self::BoneWeight,
        Self::ShadowTexels,
        Self::LightCount,
        Self::Wireframe,
    ];

    /// Its name on the command line (`farol render --view`) and in the lab.
    pub fn name(self) -> &'static str {
        match self {
            Self::Normals => "normals",
            Self::WorldNormals => "world-normals",
            Self::Tangents => "tangents",
            Self::Uvs => "uvs",
            Self::Depth => "depth",
            Self::Overdraw => "overdraw",
            Self::BoneWeight => "bone-weight",
            Self::ShadowTexels => "shadow-texels",
            Self::LightCount => "light-count",
            Self::Wireframe => "wireframe",
        }
    }

    /// The view of a name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|v| v.name() == name)
    }

    /// Its `debugView` number (1…).
    pub fn number(self) -> i32 {
        Self::ALL
            .iter()
            .position(|&v| v == self)
            .map_or(0, |i| i as i32 + 1)
    }
}

/// What the debug views draw every part with (`World::set_debug_view`):
/// by `debugView`, the eye-space normal `N·½ + ½` (the lighting program's
/// `normalize(normalMatrix · n)`, renormalised), the world-space normal
/// (`eyeToWorld · N`), the eye-space tangent, the texture coordinates
/// `(u, v, 0)`, the linear depth `(−P.z − near)/(far − near)` as grey
/// (`debugDepth` = near, far), or one tenth of white a fragment (overdraw,
/// drawn added with no depth test). Shipped as
/// `shaders/{glsl,wgsl}/debug.*`.
pub static DEBUG: ProgramInterface = ProgramInterface::new(
    "debug",
    &DEBUG_UNIFORMS,
    false,
    &[],
    &[
        Attribute::Position,
        Attribute::Normal,
        Attribute::Texcoord,
        Attribute::Tangent,
    ],
    true,
);

/// The debug program's uniforms: the lighting program's matrices, the
/// views' own, the shadow map's (its texels) and the cluster grid's (the
/// light count).
const DEBUG_UNIFORMS: [UniformId; 13] = [
    UniformId::MVP,
    UniformId::MODEL_VIEW,
    UniformId::NORMAL_MATRIX,
    UniformId::EYE_TO_WORLD,
    UniformId::DEBUG_VIEW,
    UniformId::DEBUG_DEPTH,
    UniformId::SHADOW_MATRIX,
    UniformId::SHADOW_LIGHT,
    UniformId::CLUSTER_PROJECTION,
    UniformId::CLUSTER_GRID,
    UniformId::CLUSTER_DEPTH,
    UniformId::CLUSTER_LIGHTS,
    UniformId::CLUSTER_CELL_BASE,
];

/// [`DEBUG_UNIFORMS`] and, last, `animMatrices`.
const DEBUG_SKINNED_UNIFORMS: [UniformId; DEBUG_UNIFORMS.len() + 1] =
    and_anim_matrices(&DEBUG_UNIFORMS);

/// [`DEBUG`] skinned (`FAROL_SKINNING`): a posed model's views posed.
pub static DEBUG_SKINNED: ProgramInterface = ProgramInterface::new(
    "debug-skinned",
    &DEBUG_SKINNED_UNIFORMS,
    false,
    &[],
    &[
        Attribute::Position,
        Attribute::Normal,
        Attribute::Texcoord,
        Attribute::Tangent,
        Attribute::BoneIndices,
        Attribute::BoneWeights,
    ],
    true,
);

/// The programs farol ships, which every device implements.
///
/// The lighting program comes in variants of one source, by which parts
/// are compiled in ([`LIGHTING_VARIANTS`]): Practice 7's maps
/// (`FAROL_MAPS`), Practice 8's shadow map (`FAROL_SHADOWS`) and farol's
/// range window and spot cone (`FAROL_SHAPED`), skinning
/// (`FAROL_SKINNING`) and the light buffer (`FAROL_CLUSTERED`), each an
/// `#if` block of the shipped sources in both languages
/// ([`Builtin::switches`]). A draw pays only for what it uses: on llvmpipe a branch not
/// taken still costs (measured: 30 % of the Practice-5 frame for the maps,
/// about 14 % for the range and cone).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Builtin {
    /// [`LIGHTING`] with neither the maps nor the shadow map.
    Lighting,
    /// [`LIGHTING`] with the maps. `Material::program` picks it
    /// for a material that uses them.
    LightingMaps,
    /// [`LIGHTING`] with the shadow maps (the directional light's, the point
    /// light's cube): what a lit material draws with in a frame with shadows
    /// (`World::set_shadows`).
    LightingShadows,
    /// [`LIGHTING`] with both.
    LightingMapsShadows,
    /// [`SKINNED_LIGHTING`]: a skinned buffer of a model with a skeleton,
    /// neither the maps nor the shadow maps.
    Skinned,
    /// [`SKINNED_LIGHTING`] with the maps.
    SkinnedMaps,
    /// [`SKINNED_LIGHTING`] with the shadow maps.
    SkinnedShadows,
    /// [`SKINNED_LIGHTING`] with both.
    SkinnedMapsShadows,
    /// [`LIGHTING`] with the light buffer (`FAROL_CLUSTERED`) and the
    /// shadow maps, without the maps: what a lit material draws with in a
    /// frame with more than [`MAX_LIGHTS`] lights (`clusters`).
    LightingClustered,
    /// [`LIGHTING`] with the light buffer, the shadow maps and the maps.
    LightingMapsClustered,
    /// [`SKINNED_LIGHTING`] with the light buffer and the shadow maps.
    SkinnedClustered,
    /// [`SKINNED_LIGHTING`] with the light buffer, the shadow maps and the
    /// maps.
    SkinnedMapsClustered,
    /// [`Builtin::LightingClustered`] without the shadow maps: a frame with
    /// more than [`MAX_LIGHTS`] lights and no shadow map.
    LightingClusteredNoShadows,
    /// [`Builtin::LightingMapsClustered`] without the shadow maps.
    LightingMapsClusteredNoShadows,
    /// [`Builtin::SkinnedClustered`] without the shadow maps.
    SkinnedClusteredNoShadows,
    /// [`Builtin::SkinnedMapsClustered`] without the shadow maps.
    SkinnedMapsClusteredNoShadows,
    /// [`Builtin::Lighting`] with the course's loop: no range window, no
    /// spot cone (`FAROL_SHAPED` 0), for a frame none of whose lights has
    /// either ([`crate::lights::LightUniform::shaped`]). The variants above have them.
    LightingCourse,
    /// [`Builtin::LightingMaps`] with the course's loop.
    LightingMapsCourse,
    /// [`Builtin::LightingShadows`] with the course's loop.
    LightingShadowsCourse,
    /// [`Builtin::LightingMapsShadows`] with the course's loop.
    LightingMapsShadowsCourse,
    /// [`Builtin::Skinned`] with the course's loop.
    SkinnedCourse,
    /// [`Builtin::SkinnedMaps`] with the course's loop.
    SkinnedMapsCourse,
    /// [`Builtin::SkinnedShadows`] with the course's loop.
    SkinnedShadowsCourse,
    /// [`Builtin::SkinnedMapsShadows`] with the course's loop.
    SkinnedMapsShadowsCourse,
    /// [`UNLIT`].
    Unlit,
    /// [`UNLIT_SKINNED`].
    UnlitSkinned,
    /// [`DEPTH_ONLY`].
    DepthOnly,
    /// [`DEPTH_ONLY_SKINNED`].
    DepthOnlySkinned,
    /// [`DEPTH_ONLY_MASKED`].
    DepthOnlyMasked,
    /// [`DEPTH_ONLY_MASKED_SKINNED`].
    DepthOnlyMaskedSkinned,
    /// [`DEBUG`].
    Debug,
    /// [`DEBUG_SKINNED`].
    DebugSkinned,
    /// [`DEBUG`] with the light buffer and cluster grid (`FAROL_CLUSTERED`):
    /// the light-count view ([`DebugView::LightCount`]).
    DebugClustered,
    /// [`DEBUG_SKINNED`] with the light buffer and cluster grid.
    DebugSkinnedClustered,
    /// [`WIRE`].
    Wire,
    /// [`WIRE_SKINNED`].
    WireSkinned,
    /// [`SKYBOX`].
    Skybox,
    /// [`DEPTH_VIEW`].
    DepthView,
}

/// The switches a lighting variant is compiled with (each a `FAROL_…`
/// define of the shipped `lighting` sources).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct LightingVariant {
    /// Practice 9's skinning (`FAROL_SKINNING`, [`SKINNED_LIGHTING`]).
    pub skinned: bool,
    /// Practice 7's maps (`FAROL_MAPS`).
    pub maps: bool,
    /// Practice 8's shadow maps (`FAROL_SHADOWS`).
    pub shadows: bool,
    /// The light buffer and cluster grid (`FAROL_CLUSTERED`).
    pub clustered: bool,
    /// farol's range window and spot cone (`FAROL_SHAPED`); off, the
    /// course's loop, which a frame whose lights have neither draws with
    /// (on llvmpipe the two tests cost even when they fail). Every clustered
    /// variant has them.
    pub shaped: bool,
}

/// Every lighting variant, its switches and its name, in [`Builtin::ALL`]
/// order (the first twenty-four builtins): the one table the variants' queries
/// read ([`Builtin::variant`], [`Builtin::of_variant`], [`Builtin::name`]).
pub const LIGHTING_VARIANTS: [(Builtin, LightingVariant, &str); 24] = {
    const fn v(
        skinned: bool,
        maps: bool,
        shadows: bool,
        clustered: bool,
        shaped: bool,
    ) -> LightingVariant {
        LightingVariant {
            skinned,
            maps,
            shadows,
            clustered,
            shaped,
        }
    }
    [
        (
            Builtin::Lighting,
            v(false, false, false, false, true),
            "lighting",
        ),
        (
            Builtin::LightingMaps,
            v(false, true, false, false, true),
            "lighting-maps",
        ),
        (
            Builtin::LightingShadows,
            v(false, false, true, false, true),
            "lighting-shadows",
        ),
        (
            Builtin::LightingMapsShadows,
            v(false, true, true, false, true),
            "lighting-maps-shadows",
        ),
        (
            Builtin::Skinned,
            v(true, false, false, false, true),
            "lighting-skinned",
        ),
        (
            Builtin::SkinnedMaps,
            v(true, true, false, false, true),
            "lighting-skinned-maps",
        ),
        (
            Builtin::SkinnedShadows,
            v(true, false, true, false, true),
            "lighting-skinned-shadows",
        ),
        (
            Builtin::SkinnedMapsShadows,
            v(true, true, true, false, true),
            "lighting-skinned-maps-shadows",
        ),
        (
            Builtin::LightingClustered,
            v(false, false, true, true, true),
            "lighting-clustered",
        ),
        (
            Builtin::LightingMapsClustered,
            v(false, true, true, true, true),
            "lighting-maps-clustered",
        ),
        (
            Builtin::SkinnedClustered,
            v(true, false, true, true, true),
            "lighting-skinned-clustered",
        ),
        (
            Builtin::SkinnedMapsClustered,
            v(true, true, true, true, true),
            "lighting-skinned-maps-clustered",
        ),
        (
            Builtin::LightingClusteredNoShadows,
            v(false, false, false, true, true),
            "lighting-clustered-noshadows",
        ),
        (
            Builtin::LightingMapsClusteredNoShadows,
            v(false, true, false, true, true),
            "lighting-maps-clustered-noshadows",
        ),
        (
            Builtin::SkinnedClusteredNoShadows,
            v(true, false, false, true, true),
            "lighting-skinned-clustered-noshadows",
        ),
        (
            Builtin::SkinnedMapsClusteredNoShadows,
            v(true, true, false, true, true),
            "lighting-skinned-maps-clustered-noshadows",
        ),
        (
            Builtin::LightingCourse,
            v(false, false, false, false, false),
            "lighting-course",
        ),
        (
            Builtin::LightingMapsCourse,
            v(false, true, false, false, false),
            "lighting-maps-course",
        ),
        (
            Builtin::LightingShadowsCourse,
            v(false, false, true, false, false),
            "lighting-shadows-course",
        ),
        (
            Builtin::LightingMapsShadowsCourse,
            v(false, true, true, false, false),
            "lighting-maps-shadows-course",
        ),
        (
            Builtin::SkinnedCourse,
            v(true, false, false, false, false),
            "lighting-skinned-course",
        ),
        (
            Builtin::SkinnedMapsCourse,
            v(true, true, false, false, false),
            "lighting-skinned-maps-course",
        ),
        (
            Builtin::SkinnedShadowsCourse,
            v(true, false, true, false, false),
            "lighting-skinned-shadows-course",
        ),
        (
            Builtin::SkinnedMapsShadowsCourse,
            v(true, true, true, false, false),
            "lighting-skinned-maps-shadows-course",
        ),
    ]
};

impl Builtin {
    /// Every built-in program.
    pub const ALL: [Builtin; 38] = [
        Self::Lighting,
        Self::LightingMaps,
        Self::LightingShadows,
        Self::LightingMapsShadows,
        Self::Skinned,
        Self::SkinnedMaps,
        Self::SkinnedShadows,
        Self::SkinnedMapsShadows,
        Self::LightingClustered,
        Self::LightingMapsClustered,
        Self::SkinnedClustered,
        Self::SkinnedMapsClustered,
        Self::LightingClusteredNoShadows,
        Self::LightingMapsClusteredNoShadows,
        Self::SkinnedClusteredNoShadows,
        Self::SkinnedMapsClusteredNoShadows,
        Self::LightingCourse,
        Self::LightingMapsCourse,
        Self::LightingShadowsCourse,
        Self::LightingMapsShadowsCourse,
        Self::SkinnedCourse,
        Self::SkinnedMapsCourse,
        Self::SkinnedShadowsCourse,
        Self::SkinnedMapsShadowsCourse,
        Self::Unlit,
        Self::UnlitSkinned,
        Self::DepthOnly,
        Self::DepthOnlySkinned,
        Self::DepthOnlyMasked,
        Self::DepthOnlyMaskedSkinned,
        Self::Debug,
        Self::DebugSkinned,
        Self::DebugClustered,
        Self::DebugSkinnedClustered,
        Self::Wire,
        Self::WireSkinned,
        Self::Skybox,
        Self::DepthView,
    ];

    /// The lighting variant with the maps and the shadow map compiled in or
    /// not, and the range window and spot cone (`shaped`) or the course's loop.
    pub fn lighting(maps: bool, shadows: bool, shaped: bool) -> Self {
        Self::of_variant(LightingVariant {
            maps,
            shadows,
            shaped,
            ..LightingVariant::default()
        })
    }

    /// The switches of a lighting variant ([`LIGHTING_VARIANTS`]); `None`
    /// for the other programs.
    pub fn variant(self) -> Option<LightingVariant> {
        LIGHTING_VARIANTS.get(self.index()).map(|&(_, v, _)| v)
    }

    /// The lighting variant with these switches (a clustered variant always
    /// has the range window and cone: they are compiled into each).
    pub fn of_variant(v: LightingVariant) -> Self {
        let v = LightingVariant {
            shaped: v.shaped || v.clustered,
            ..v
        };
        LIGHTING_VARIANTS
            .iter()
            .find(|&&(_, row, _)| row == v)
            .map_or(Self::Lighting, |&(b, _, _)| b)
    }

    /// This lighting, unlit or depth-only variant skinned (Practice 9);
    /// `None` for a program that cannot skin (the skybox, the depth viewer),
    /// which a skinned buffer of a posed model must not be drawn with.
    pub fn skinned_variant(self) -> Option<Self> {
        match self.variant() {
            Some(v) => Some(Self::of_variant(LightingVariant { skinned: true, ..v })),
            None => match self {
                Self::Unlit | Self::UnlitSkinned => Some(Self::UnlitSkinned),
                Self::DepthOnly | Self::DepthOnlySkinned => Some(Self::DepthOnlySkinned),
                Self::DepthOnlyMasked | Self::DepthOnlyMaskedSkinned => {
                    Some(Self::DepthOnlyMaskedSkinned)
                }
                Self::Debug | Self::DebugSkinned => Some(Self::DebugSkinned),
                Self::DebugClustered | Self::DebugSkinnedClustered => {
                    Some(Self::DebugSkinnedClustered)
                }
                Self::Wire | Self::WireSkinned => Some(Self::WireSkinned),
                _ => None,
            },
        }
    }

    /// For the lighting, unlit and depth-only programs, whether this variant
    /// skins (`FAROL_SKINNING`); `None` for the others.
    pub fn skinned(self) -> Option<bool> {
        match self {
            Self::Unlit
            | Self::DepthOnly
            | Self::DepthOnlyMasked
            | Self::Debug
            | Self::DebugClustered
            | Self::Wire => Some(false),
            Self::UnlitSkinned
            | Self::DepthOnlySkinned
            | Self::DepthOnlyMaskedSkinned
            | Self::DebugSkinned
            | Self::DebugSkinnedClustered
            | Self::WireSkinned => Some(true),
            _ => self.variant().map(|v| v.skinned),
        }
    }

    /// For the depth-only programs, whether this variant cuts by the
    /// alpha mask (`FAROL_MASK`); `None` for the others.
    pub fn masked(self) -> Option<bool> {
        match self {
            Self::DepthOnly | Self::DepthOnlySkinned => Some(false),
            Self::DepthOnlyMasked | Self::DepthOnlyMaskedSkinned => Some(true),
            _ => None,
        }
    }

    /// The depth-only program a part casts its shadow with: masked when
    /// its material has an alpha cut-off, skinned when its buffer is posed.
    pub fn depth_only(masked: bool, skinned: bool) -> Self {
        match (masked, skinned) {
            (false, false) => Self::DepthOnly,
            (false, true) => Self::DepthOnlySkinned,
            (true, false) => Self::DepthOnlyMasked,
            (true, true) => Self::DepthOnlyMaskedSkinned,
        }
    }

    /// This lighting variant with the light buffer (`FAROL_CLUSTERED`), its
    /// maps, shadow maps and skinning kept (and the range window and cone,
    /// compiled into every clustered variant): [`Builtin::LightingClustered`]
    /// and its kin; the others as they are.
    pub fn clustered_variant(self) -> Self {
        match self.variant() {
            Some(v) => Self::of_variant(LightingVariant {
                clustered: true,
                ..v
            }),
            None => match self {
                Self::Debug => Self::DebugClustered,
                Self::DebugSkinned => Self::DebugSkinnedClustered,
                _ => self,
            },
        }
    }

    /// Whether this is one of the lighting program's variants ([`LIGHTING`]
    /// or [`SKINNED_LIGHTING`]): the shipped `lighting` sources.
    pub fn is_lighting(self) -> bool {
        self.variant().is_some()
    }

    /// For the lighting program, whether this variant reads its lights from
    /// the light buffer and the cluster grid (`FAROL_CLUSTERED`, a `#define`
    /// in GLSL, a `#if` farol-wgpu resolves: it adds bindings); `None` for
    /// the others.
    pub fn clustered(self) -> Option<bool> {
        match self {
            Self::Debug | Self::DebugSkinned => Some(false),
            Self::DebugClustered | Self::DebugSkinnedClustered => Some(true),
            _ => self.variant().map(|v| v.clustered),
        }
    }

    /// Whether this is the debug program ([`DEBUG`]), in any variant.
    pub fn is_debug(self) -> bool {
        matches!(
            self,
            Self::Debug | Self::DebugSkinned | Self::DebugClustered | Self::DebugSkinnedClustered
        )
    }

    /// Its interface.
    pub fn interface(self) -> &'static ProgramInterface {
        match self {
            Self::Unlit => &UNLIT,
            Self::UnlitSkinned => &UNLIT_SKINNED,
            Self::DepthOnly => &DEPTH_ONLY,
            Self::DepthOnlySkinned => &DEPTH_ONLY_SKINNED,
            Self::DepthOnlyMasked => &DEPTH_ONLY_MASKED,
            Self::DepthOnlyMaskedSkinned => &DEPTH_ONLY_MASKED_SKINNED,
            Self::Debug | Self::DebugClustered => &DEBUG,
            Self::DebugSkinned | Self::DebugSkinnedClustered => &DEBUG_SKINNED,
            Self::Wire => &WIRE,
            Self::WireSkinned => &WIRE_SKINNED,
            Self::Skybox => &SKYBOX,
            Self::DepthView => &DEPTH_VIEW,
            _ if self.skinned() == Some(true) => &SKINNED_LIGHTING,
            _ => &LIGHTING,
        }
    }

    /// Its index in [`Builtin::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// Its name: a lighting variant's from [`LIGHTING_VARIANTS`]
    /// (`lighting`, `lighting-maps`, …), the others' their interface's
    /// (`unlit`, `depth-only`, `skybox`, `depth-view`, …).
    pub fn name(self) -> &'static str {
        match self {
            Self::DebugClustered => "debug-clustered",
            Self::DebugSkinnedClustered => "debug-skinned-clustered",
            _ => LIGHTING_VARIANTS
                .get(self.index())
                .map_or(self.interface().name, |&(_, _, name)| name),
        }
    }

    /// For the lighting program, whether this variant compiles Practice 7's
    /// maps in (`FAROL_MAPS`); `None` for the others.
    pub fn maps(self) -> Option<bool> {
        self.variant().map(|v| v.maps)
    }

    /// For the lighting program, whether this variant compiles Practice 8's
    /// shadow map in (`FAROL_SHADOWS`); `None` for the others.
    pub fn shadows(self) -> Option<bool> {
        self.variant().map(|v| v.shadows)
    }

    /// For the lighting program, whether this variant compiles the range
    /// window and the spot cone in (`FAROL_SHAPED`); `None` for the others.
    pub fn shaped(self) -> Option<bool> {
        self.variant().map(|v| v.shaped)
    }

    /// This lighting variant with or without the range window and the spot
    /// cone (a clustered one keeps them); the others as they are.
    pub fn shaped_variant(self, shaped: bool) -> Self {
        match self.variant() {
            Some(v) => Self::of_variant(LightingVariant { shaped, ..v }),
            None => self,
        }
    }

    /// Every switch this variant is built with, `(name, on)`: the one
    /// variant table both languages read, and one mechanism, `#if NAME`
    /// blocks in the shipped source. GLSL takes each switch as `#define NAME
    /// 0|1` and its driver resolves them; farol-wgpu resolves WGSL's
    /// (`farol_wgpu::preprocess`). Empty for the programs without variants.
    pub fn switches(self) -> impl Iterator<Item = (&'static str, bool)> {
        let lighting = self.variant().into_iter().flat_map(|v| {
            [
                ("FAROL_MAPS", v.maps),
                ("FAROL_SHADOWS", v.shadows),
                ("FAROL_SHAPED", v.shaped),
            ]
        });
        let skinning = self.skinned().map(|on| ("FAROL_SKINNING", on));
        let clustered = self.clustered().map(|on| ("FAROL_CLUSTERED", on));
        let masked = self.masked().map(|on| ("FAROL_MASK", on));
        lighting.chain(skinning).chain(clustered).chain(masked)
    }

    /// The program named `name` ([`Builtin::name`]).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|b| b.name() == name)
    }
}

/// The lighting program's block layout ([`LIGHTING`]).
pub fn block_layout() -> &'static BlockLayout {
    LIGHTING.block_layout()
}

/// The GLSL declarations of the lighting program's uniforms
/// ([`ProgramInterface::glsl_declarations`]).
pub fn glsl_declarations() -> String {
    LIGHTING.glsl_declarations()
}

/// A program's uniform block is made from its interface.
impl crate::uniforms::UniformBlock {
    /// A zeroed block of the lighting program.
    pub fn new() -> Self {
        Self::of(&LIGHTING)
    }

    /// A zeroed block of `program`.
    pub fn of(program: &'static ProgramInterface) -> Self {
        Self::with_layout(program.block_layout())
    }
}

impl Default for crate::uniforms::UniformBlock {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::uniforms::GLOBAL_UNIFORMS;

    #[test]
    fn the_shipped_programs_cover_the_vocabulary_and_group_it() {
        // Every uniform of the vocabulary but `animMatrices` (Practice 9's
        // skinning program declares it; `tests/tests/conformance/uniform_arrays.rs`
        // draws with it) is declared by a shipped program.
        for d in GLOBAL_UNIFORMS.iter().filter(|d| d.name != "animMatrices") {
            let id = UniformId::from_name(d.name).unwrap_or(UniformId::MVP);
            assert!(
                Builtin::ALL.iter().any(|b| b.interface().uses(id)),
                "{} unused",
                d.name
            );
        }
        let frame: Vec<_> = LIGHTING.group(Frequency::Frame).collect();
        // ambient, the four shadow values, the four point-shadow ones, the
        // three light-buffer ones, the lights.
        assert_eq!(frame.len(), 12 + MAX_LIGHTS * LIGHT_FIELDS.len());
        assert_eq!(
            LIGHTING.group(Frequency::Draw).collect::<Vec<_>>(),
            [
                UniformId::MVP,
                UniformId::MODEL_VIEW,
                UniformId::NORMAL_MATRIX
            ]
        );
        assert_eq!(UNLIT.block_layout().size, 96);
        assert_eq!(DEPTH_ONLY.block_layout().size, 64);
        assert!(!DEPTH_ONLY.uses(UniformId::light(0, crate::uniforms::LightField::Color)));
        for b in Builtin::ALL {
            assert_eq!(Builtin::from_name(b.name()), Some(b));
        }
    }

    #[test]
    fn the_variant_table_is_in_builtin_order_and_round_trips() {
        for (i, &(b, v, _)) in LIGHTING_VARIANTS.iter().enumerate() {
            assert_eq!(b.index(), i, "{b:?}");
            assert_eq!(b.variant(), Some(v));
            assert_eq!(Builtin::of_variant(v), b);
            assert!(!v.clustered || v.shaped, "{b:?}: clustered without shapes");
        }
        for b in &Builtin::ALL[LIGHTING_VARIANTS.len()..] {
            assert_eq!(b.variant(), None, "{b:?}");
        }
        assert_eq!(Builtin::Lighting.skinned_variant(), Some(Builtin::Skinned));
        assert_eq!(
            Builtin::DepthOnly.skinned_variant(),
            Some(Builtin::DepthOnlySkinned)
        );
        assert_eq!(
            Builtin::Unlit.skinned_variant(),
            Some(Builtin::UnlitSkinned)
        );
        assert_eq!(Builtin::Skybox.skinned_variant(), None);
        assert_eq!(Builtin::DepthView.skinned_variant(), None);
        // Every variant that skins declares the bones it is posed by.
        for b in Builtin::ALL {
            assert_eq!(b.skinned() == Some(true), b.interface().skins(), "{b:?}");
            assert_eq!(
                b.skinned() == Some(true),
                b.interface().attributes.contains(&Attribute::BoneWeights),
                "{b:?}"
            );
        }
        assert_eq!(
            Builtin::LightingMaps.clustered_variant(),
            Builtin::LightingMapsClusteredNoShadows
        );
        assert_eq!(
            Builtin::LightingMapsShadows.clustered_variant(),
            Builtin::LightingMapsClustered
        );
        assert_eq!(
            Builtin::LightingCourse.clustered_variant(),
            Builtin::LightingClusteredNoShadows
        );
        assert_eq!(
            Builtin::SkinnedShadows.clustered_variant(),
            Builtin::SkinnedClustered
        );
        assert_eq!(
            Builtin::Skinned.clustered_variant(),
            Builtin::SkinnedClusteredNoShadows
        );
        assert_eq!(
            Builtin::lighting(true, true, true),
            Builtin::LightingMapsShadows
        );
        assert_eq!(
            Builtin::lighting(true, true, false),
            Builtin::LightingMapsShadowsCourse
        );
        // The course's loop and its shaped kin differ in that switch alone;
        // a clustered variant is always shaped.
        for &(b, v, _) in &LIGHTING_VARIANTS {
            let course = b.shaped_variant(false);
            assert_eq!(course.shaped(), Some(v.clustered));
            assert_eq!(course.shaped_variant(true), b.shaped_variant(true));
            assert_eq!(
                course
                    .variant()
                    .map(|c| (c.skinned, c.maps, c.shadows, c.clustered)),
                Some((v.skinned, v.maps, v.shadows, v.clustered))
            );
            let on: Vec<_> = b.switches().filter(|c| c.1).map(|c| c.0).collect();
            assert_eq!(on.contains(&"FAROL_SHAPED"), v.shaped, "{b:?}");
            assert_eq!(on.contains(&"FAROL_MAPS"), v.maps, "{b:?}");
            assert_eq!(on.contains(&"FAROL_SHADOWS"), v.shadows, "{b:?}");
        }
        assert_eq!(Builtin::Skinned.interface().name, "lighting-skinned");
        assert_eq!(Builtin::DepthOnlySkinned.skinned(), Some(true));
        assert_eq!(Builtin::Skybox.switches().count(), 0);
        assert_eq!(
            Builtin::SkinnedMapsClustered.switches().collect::<Vec<_>>(),
            [
                ("FAROL_MAPS", true),
                ("FAROL_SHADOWS", true),
                ("FAROL_SHAPED", true),
                ("FAROL_SKINNING", true),
                ("FAROL_CLUSTERED", true)
            ]
        );
    }

    #[test]
    fn the_light_buffer_packs_and_reads_back_every_field() {
        use std::mem::offset_of;
        type R = crate::lights::LightUniform;
        // The fields where the record struct keeps them, in f32s.
        let floats = [
            offset_of!(R, vector),
            offset_of!(R, color),
            offset_of!(R, linear_attenuation),
            offset_of!(R, spot_direction),
            offset_of!(R, range),
            offset_of!(R, cos_outer),
            offset_of!(R, cos_inner),
        ]
        .map(|b| b / 4);
        assert_eq!(light_record_floats(), floats);
        // Every component of every field has one lane, and no two share one.
        let mut lanes = std::collections::BTreeSet::new();
        for &(f, c, t, lane) in light_buffer_record() {
            assert!(c < LIGHT_FIELDS[f as usize].ty.block_size_align().0 / 4);
            assert!(lanes.insert((t, lane)), "{f:?}");
        }
        let components: usize = LIGHT_FIELDS
            .iter()
            .map(|d| d.ty.block_size_align().0 / 4)
            .sum();
        assert_eq!(lanes.len(), components);
        // Texel 0 is what the clustered shaders read first: (position, range).
        let l = R {
            range: 7.0,
            cos_outer: 0.5,
            cos_inner: 0.75,
            spot_direction: glam::Vec3::new(0.0, -1.0, 0.0),
            ..R::new(
                glam::Vec4::new(1.0, 2.0, 3.0, 1.0),
                glam::Vec3::new(0.1, 0.2, 0.3),
                0.4,
            )
        };
        let p = pack_light(&l);
        assert_eq!(p[0], glam::Vec4::new(1.0, 2.0, 3.0, 7.0));
        assert_eq!(p[2].w, 1.0);
        assert_eq!(
            glsl_light_buffers(true).matches("return Light(vec4(t0.x, t0.y, t0.z, t2.w), vec3(t1.x, t1.y, t1.z), t1.w, vec3(t2.x, t2.y, t2.z), t0.w, t3.x, t3.y);").count(),
            1
        );
        assert!(wgsl_light_buffers(true).contains("vec4<f32>(t0.x, t0.y, t0.z, t2.w)"));
    }

    #[test]
    fn glsl_declarations_name_every_member() {
        let g = LIGHTING.glsl_declarations();
        for id in LIGHTING.uniforms {
            assert!(g.contains(&format!("{} {};", id.ty().glsl(), id.decl().name)));
        }
        assert!(g.contains("uniform sampler2D texSampler;"));
        assert!(g.contains("uniform Light lights[MAX_LIGHTS];"));
        assert!(!DEPTH_ONLY.glsl_declarations().contains("Light"));
    }
}
