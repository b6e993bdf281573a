//! The uniform layout: the one definition of every uniform the lighting shaders
//! read, its name, its type, and `MAX_LIGHTS`.
//!
//! Backends check their shader sources against this table (GLSL uniforms, WGSL
//! struct members) and resolve every entry to a location once, when a shader is
//! created; the per-draw path then addresses uniforms by [`UniformId`], never by
//! string.
//!
//! The uniforms other than the sampler also form a uniform *block* whose byte
//! layout follows the WGSL uniform address space (identical to GLSL std140 for
//! these types): see [`block_layout`].

use std::fmt;
use std::sync::LazyLock;

/// How many lights a shader can take at once.
///
/// 16 covers every course exercise (the demo uses 2) with room for light-scaling
/// experiments, and keeps the whole block under 1 KiB (736 bytes: 224 bytes of
/// globals and 32 per light). A probe on llvmpipe found a GLSL `lights[8]` array about
/// 40 % slower than 2, 16 or 66 entries, so 8 — the first candidate — was not taken.
/// The loop in the shaders is bounded by `numLights`, so unused entries cost
/// nothing per fragment.
pub const MAX_LIGHTS: usize = 16;

/// The GLSL/WGSL type of a uniform.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum UniformType {
    /// `int` / `i32`.
    Int,
    /// `float` / `f32`.
    Float,
    /// `vec3` / `vec3<f32>`.
    Vec3,
    /// `vec4` / `vec4<f32>`.
    Vec4,
    /// `mat3` / `mat3x3<f32>`.
    Mat3,
    /// `mat4` / `mat4x4<f32>`.
    Mat4,
    /// `sampler2D` in GLSL; a texture + sampler binding in WGSL (not in the block).
    Sampler2D,
}

impl UniformType {
    /// The GLSL spelling.
    pub fn glsl(self) -> &'static str {
        match self {
            Self::Int => "int",
            Self::Float => "float",
            Self::Vec3 => "vec3",
            Self::Vec4 => "vec4",
            Self::Mat3 => "mat3",
            Self::Mat4 => "mat4",
            Self::Sampler2D => "sampler2D",
        }
    }

    /// `(size, alignment)` in bytes in the WGSL uniform address space / std140;
    /// `None` for the sampler, which lives outside the block.
    pub fn block_size_align(self) -> Option<(usize, usize)> {
        match self {
            Self::Int | Self::Float => Some((4, 4)),
            Self::Vec3 => Some((12, 16)),
            Self::Vec4 => Some((16, 16)),
            Self::Mat3 => Some((48, 16)),
            Self::Mat4 => Some((64, 16)),
            Self::Sampler2D => None,
        }
    }
}

/// One uniform of the layout: its name in the shaders and its type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct UniformDecl {
    /// The name as written in GLSL and as a WGSL struct member.
    pub name: &'static str,
    /// Its type.
    pub ty: UniformType,
}

const fn decl(name: &'static str, ty: UniformType) -> UniformDecl {
    UniformDecl { name, ty }
}

/// The uniforms that are not per light, in block order.
pub const GLOBAL_UNIFORMS: [UniformDecl; 9] = [
    decl("mvp", UniformType::Mat4),
    decl("modelView", UniformType::Mat4),
    decl("normalMatrix", UniformType::Mat3),
    decl("ambient", UniformType::Vec3),
    decl("numLights", UniformType::Int),
    decl("materialColor", UniformType::Vec4),
    decl("shininess", UniformType::Float),
    decl("useTexture", UniformType::Int),
    decl("texSampler", UniformType::Sampler2D),
];

/// A vertex attribute of the lighting shaders: its name and its fixed location.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AttributeDecl {
    /// Name in the shaders.
    pub name: &'static str,
    /// Location (GL attribute index, WGSL `@location`).
    pub location: u32,
    /// Number of `f32` components.
    pub components: u32,
}

/// The vertex attributes, in [`crate::Vertex`] order: position, texcoord, normal.
pub const ATTRIBUTES: [AttributeDecl; 3] = [
    AttributeDecl {
        name: "vpos",
        location: 0,
        components: 3,
    },
    AttributeDecl {
        name: "vtex",
        location: 1,
        components: 2,
    },
    AttributeDecl {
        name: "vnormal",
        location: 2,
        components: 3,
    },
];

/// The name of the light array (`uniform Light lights[MAX_LIGHTS]`).
pub const LIGHT_ARRAY: &str = "lights";
/// The name of the light struct type.
pub const LIGHT_STRUCT: &str = "Light";

/// The fields of `struct Light`, in order.
pub const LIGHT_FIELDS: [UniformDecl; 3] = [
    decl("vector", UniformType::Vec4),
    decl("color", UniformType::Vec3),
    decl("linearAtt", UniformType::Float),
];

/// A field of `struct Light`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LightField {
    /// Eye-space vector: `(direction, 0)` for directional, `(position, 1)` for point.
    Vector = 0,
    /// Colour (RGB).
    Color = 1,
    /// Linear attenuation factor (constant is 1, quadratic 0).
    LinearAtt = 2,
}

impl LightField {
    /// Every field, in [`LIGHT_FIELDS`] order.
    pub const ALL: [LightField; 3] = [LightField::Vector, LightField::Color, LightField::LinearAtt];
}

/// Identifies one uniform of the layout: a global or a field of `lights[i]`.
///
/// Ids are dense, `0..UniformId::COUNT`, so a backend can keep its resolved
/// locations in a plain array indexed by [`UniformId::index`].
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct UniformId(u16);

impl UniformId {
    /// `mat4 mvp`: projection · view · model.
    pub const MVP: Self = Self(0);
    /// `mat4 modelView`: view · model.
    pub const MODEL_VIEW: Self = Self(1);
    /// `mat3 normalMatrix`: transpose(inverse(modelView)).
    pub const NORMAL_MATRIX: Self = Self(2);
    /// `vec3 ambient`: the world's ambient colour.
    pub const AMBIENT: Self = Self(3);
    /// `int numLights`: active lights, `0..=MAX_LIGHTS`.
    pub const NUM_LIGHTS: Self = Self(4);
    /// `vec4 materialColor`.
    pub const MATERIAL_COLOR: Self = Self(5);
    /// `float shininess`: 0..255, 0 disables specular.
    pub const SHININESS: Self = Self(6);
    /// `int useTexture`: 1 when the material has a texture.
    pub const USE_TEXTURE: Self = Self(7);
    /// `sampler2D texSampler`: the texture unit.
    pub const TEX_SAMPLER: Self = Self(8);

    /// Number of ids: every global plus every field of every light.
    pub const COUNT: usize = GLOBAL_UNIFORMS.len() + MAX_LIGHTS * LIGHT_FIELDS.len();

    /// The id of `lights[index].field`. Panics if `index >= MAX_LIGHTS`.
    pub const fn light(index: usize, field: LightField) -> Self {
        assert!(index < MAX_LIGHTS, "light index out of range");
        Self((GLOBAL_UNIFORMS.len() + index * LIGHT_FIELDS.len() + field as usize) as u16)
    }

    /// Position in `0..COUNT`.
    pub const fn index(self) -> usize {
        self.0 as usize
    }

    /// Every id, in layout order.
    pub fn all() -> impl ExactSizeIterator<Item = Self> {
        (0..Self::COUNT as u16).map(Self)
    }

    /// `Some((light index, field))` for a light field, `None` for a global.
    pub fn as_light(self) -> Option<(usize, LightField)> {
        let i = self.index().checked_sub(GLOBAL_UNIFORMS.len())?;
        Some((
            i / LIGHT_FIELDS.len(),
            LightField::ALL[i % LIGHT_FIELDS.len()],
        ))
    }

    /// Its declaration (for a light field, the field's).
    pub fn decl(self) -> UniformDecl {
        match self.as_light() {
            None => GLOBAL_UNIFORMS[self.index()],
            Some((_, field)) => LIGHT_FIELDS[field as usize],
        }
    }

    /// Its type.
    pub fn ty(self) -> UniformType {
        self.decl().ty
    }

    /// Its full name as GL reflection spells it: `"mvp"`, `"lights[3].color"`.
    /// Built once per id (and cached), so calling it is cheap and allocation-free.
    pub fn name(self) -> &'static str {
        static NAMES: LazyLock<Vec<String>> = LazyLock::new(|| {
            UniformId::all()
                .map(|id| match id.as_light() {
                    None => id.decl().name.to_owned(),
                    Some((i, field)) => {
                        format!("{LIGHT_ARRAY}[{i}].{}", LIGHT_FIELDS[field as usize].name)
                    }
                })
                .collect()
        });
        &NAMES[self.index()]
    }

    /// Parses a full name (`"numLights"`, `"lights[2].vector"`); `None` if the
    /// layout has no such uniform.
    pub fn from_name(name: &str) -> Option<Self> {
        if let Some(i) = GLOBAL_UNIFORMS.iter().position(|d| d.name == name) {
            return Some(Self(i as u16));
        }
        let rest = name.strip_prefix(LIGHT_ARRAY)?.strip_prefix('[')?;
        let (index, rest) = rest.split_once(']')?;
        let field = rest.strip_prefix('.')?;
        if index.is_empty() || !index.bytes().all(|b| b.is_ascii_digit()) {
            return None;
        }
        let index: usize = index.parse().ok()?;
        let field = LightField::ALL[LIGHT_FIELDS.iter().position(|d| d.name == field)?];
        (index < MAX_LIGHTS).then(|| Self::light(index, field))
    }
}

impl fmt::Debug for UniformId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "UniformId({})", self.name())
    }
}

/// Byte layout of the uniform block (WGSL uniform address space / std140).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BlockLayout {
    /// Byte offset of each uniform, indexed by [`UniformId::index`]; `None` for the
    /// sampler.
    pub offsets: Vec<Option<usize>>,
    /// Offset of `lights[0]`.
    pub lights_offset: usize,
    /// Bytes from `lights[i]` to `lights[i + 1]`.
    pub light_stride: usize,
    /// Total size, rounded up to 16.
    pub size: usize,
}

/// The uniform block's layout, computed once from [`GLOBAL_UNIFORMS`] and
/// [`LIGHT_FIELDS`] by the WGSL/std140 rules (vec3 aligned to 16, mat3 as three
/// 16-byte columns, struct and array stride rounded to 16).
pub fn block_layout() -> &'static BlockLayout {
    static LAYOUT: LazyLock<BlockLayout> = LazyLock::new(|| {
        let align = |x: usize, a: usize| x.div_ceil(a) * a;
        let mut offsets = vec![None; UniformId::COUNT];
        let mut cursor = 0;
        for (i, d) in GLOBAL_UNIFORMS.iter().enumerate() {
            if let Some((size, a)) = d.ty.block_size_align() {
                cursor = align(cursor, a);
                offsets[i] = Some(cursor);
                cursor += size;
            }
        }
        let mut field_offsets = [0; LIGHT_FIELDS.len()];
        let mut light_size = 0;
        for (f, d) in LIGHT_FIELDS.iter().enumerate() {
            let (size, a) =
                d.ty.block_size_align()
                    .expect("light fields are in the block");
            light_size = align(light_size, a);
            field_offsets[f] = light_size;
            light_size += size;
        }
        let light_stride = align(light_size, 16);
        let lights_offset = align(cursor, 16);
        for l in 0..MAX_LIGHTS {
            for (f, off) in field_offsets.iter().enumerate() {
                offsets[GLOBAL_UNIFORMS.len() + l * LIGHT_FIELDS.len() + f] =
                    Some(lights_offset + l * light_stride + off);
            }
        }
        BlockLayout {
            offsets,
            lights_offset,
            light_stride,
            size: align(lights_offset + MAX_LIGHTS * light_stride, 16),
        }
    });
    &LAYOUT
}

/// The GLSL declarations of the layout, as the GL backend's shaders must contain
/// them (used by tests to check shader sources, and handy for custom shaders).
pub fn glsl_declarations() -> String {
    let mut s = format!("#define MAX_LIGHTS {MAX_LIGHTS}\nstruct {LIGHT_STRUCT} {{\n");
    for d in LIGHT_FIELDS {
        s += &format!("    {} {};\n", d.ty.glsl(), d.name);
    }
    s += "};\n";
    for d in GLOBAL_UNIFORMS {
        s += &format!("uniform {} {};\n", d.ty.glsl(), d.name);
    }
    s += &format!("uniform {LIGHT_STRUCT} {LIGHT_ARRAY}[MAX_LIGHTS];\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for id in UniformId::all() {
            assert_eq!(UniformId::from_name(id.name()), Some(id), "{}", id.name());
        }
        assert_eq!(UniformId::COUNT, 9 + MAX_LIGHTS * 3);
        assert_eq!(
            UniformId::light(3, LightField::Color).name(),
            "lights[3].color"
        );
        for bad in [
            "lights[16].color",
            "lights[].color",
            "lights[1].colour",
            "lights[+1].color",
            "lights[1]color",
            "nope",
            "",
        ] {
            assert_eq!(UniformId::from_name(bad), None, "{bad}");
        }
    }

    #[test]
    fn block_follows_wgsl_rules() {
        let l = block_layout();
        let at = |id: UniformId| l.offsets[id.index()];
        assert_eq!(at(UniformId::MVP), Some(0));
        assert_eq!(at(UniformId::MODEL_VIEW), Some(64));
        assert_eq!(at(UniformId::NORMAL_MATRIX), Some(128));
        assert_eq!(at(UniformId::AMBIENT), Some(176));
        assert_eq!(at(UniformId::NUM_LIGHTS), Some(188)); // packs into vec3's tail
        assert_eq!(at(UniformId::MATERIAL_COLOR), Some(192));
        assert_eq!(at(UniformId::SHININESS), Some(208));
        assert_eq!(at(UniformId::USE_TEXTURE), Some(212));
        assert_eq!(at(UniformId::TEX_SAMPLER), None);
        assert_eq!(l.lights_offset, 224);
        assert_eq!(l.light_stride, 32);
        assert_eq!(
            at(UniformId::light(1, LightField::Color)),
            Some(224 + 32 + 16)
        );
        assert_eq!(
            at(UniformId::light(1, LightField::LinearAtt)),
            Some(224 + 32 + 28)
        );
        assert_eq!(l.size, 224 + 32 * MAX_LIGHTS);
    }

    #[test]
    fn glsl_declarations_name_every_uniform() {
        let g = glsl_declarations();
        for d in GLOBAL_UNIFORMS.iter().chain(LIGHT_FIELDS.iter()) {
            assert!(g.contains(&format!("{} {};", d.ty.glsl(), d.name)), "{g}");
        }
    }
}

/// The uniform block as bytes on the CPU, laid out by [`block_layout`]: what a
/// uniform-buffer backend uploads once per draw, and what a CPU renderer reads.
/// It implements [`crate::Shader`], so [`crate::Material::prepare`] fills it directly.
#[derive(Clone, PartialEq, Eq)]
pub struct UniformBlock {
    words: Vec<u32>,
}

impl Default for UniformBlock {
    fn default() -> Self {
        Self::new()
    }
}

impl fmt::Debug for UniformBlock {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("UniformBlock")
            .field("bytes", &self.bytes().len())
            .finish()
    }
}

impl UniformBlock {
    /// A zeroed block.
    pub fn new() -> Self {
        Self {
            words: vec![0; block_layout().size / 4],
        }
    }

    /// Byte offset of a uniform in the block; `None` for the sampler.
    pub fn offset(id: UniformId) -> Option<usize> {
        block_layout().offsets[id.index()]
    }

    /// The block's bytes, ready to upload.
    pub fn bytes(&self) -> &[u8] {
        bytemuck::cast_slice(&self.words)
    }

    pub(crate) fn put(&mut self, byte_offset: usize, words: &[u32]) {
        debug_assert_eq!(byte_offset % 4, 0);
        let start = byte_offset / 4;
        if let Some(dst) = self.words.get_mut(start..start + words.len()) {
            dst.copy_from_slice(words);
        }
    }

    fn words_at(&self, id: UniformId, n: usize) -> &[u32] {
        match Self::offset(id) {
            Some(o) => &self.words[o / 4..o / 4 + n],
            None => &[],
        }
    }

    /// Reads an `int` back (0 for the sampler, which is not stored).
    pub fn int(&self, id: UniformId) -> i32 {
        self.words_at(id, 1).first().map_or(0, |w| w.cast_signed())
    }
    /// Reads a `float` back.
    pub fn float(&self, id: UniformId) -> f32 {
        self.words_at(id, 1)
            .first()
            .map_or(0.0, |w| f32::from_bits(*w))
    }
    /// Reads a `vec3` back.
    pub fn vec3(&self, id: UniformId) -> glam::Vec3 {
        let w = self.words_at(id, 3);
        glam::Vec3::from_array(std::array::from_fn(|i| f32::from_bits(w[i])))
    }
    /// Reads a `vec4` back.
    pub fn vec4(&self, id: UniformId) -> glam::Vec4 {
        let w = self.words_at(id, 4);
        glam::Vec4::from_array(std::array::from_fn(|i| f32::from_bits(w[i])))
    }
    /// Reads a `mat3` back.
    pub fn mat3(&self, id: UniformId) -> glam::Mat3 {
        let w = self.words_at(id, 12);
        let col = |c: usize| {
            glam::Vec3::from_array(std::array::from_fn(|i| f32::from_bits(w[4 * c + i])))
        };
        glam::Mat3::from_cols(col(0), col(1), col(2))
    }
    /// Reads a `mat4` back.
    pub fn mat4(&self, id: UniformId) -> glam::Mat4 {
        let w = self.words_at(id, 16);
        glam::Mat4::from_cols_array(&std::array::from_fn(|i| f32::from_bits(w[i])))
    }
    /// The eye-space lights the block holds: `lights[0..numLights]`.
    pub fn lights(&self) -> impl Iterator<Item = crate::LightUniform> + '_ {
        let n = self.int(UniformId::NUM_LIGHTS).clamp(0, MAX_LIGHTS as i32) as usize;
        (0..n).map(|i| crate::LightUniform {
            vector: self.vec4(UniformId::light(i, LightField::Vector)),
            color: self.vec3(UniformId::light(i, LightField::Color)),
            linear_attenuation: self.float(UniformId::light(i, LightField::LinearAtt)),
        })
    }
}
