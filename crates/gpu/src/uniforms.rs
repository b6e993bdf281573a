//! The uniform vocabulary: the one definition of every uniform a shipped
//! program may declare — its name, its type, how often it changes — and
//! `MAX_LIGHTS`.
//!
//! A program's interface ([`crate::program::ProgramInterface`]) names the
//! uniforms it declares from this table; backends check their sources against
//! it and resolve every entry to a location once, when a program is created,
//! so the per-draw path addresses uniforms by [`UniformId`], never by string.
//!
//! A program's uniforms also form a uniform *block* whose byte layout follows
//! the WGSL uniform address space (identical to GLSL std140 for these types):
//! see [`block_layout_of`].

use std::fmt;
use std::sync::LazyLock;

use glam::{Mat3, Mat4, Vec3, Vec4};

/// How many lights a shader can take at once.
///
/// 16 covers every course exercise (the demo uses 2) with room for light-scaling
/// experiments, and keeps the whole block at 1.5 KiB (1,520 bytes: 496 bytes of
/// globals and 64 per light). A probe on llvmpipe found a GLSL `lights[8]` array
/// slower than 16 entries (BENCHMARKS.md, "MAX_LIGHTS"), so 8, the first
/// candidate, was not taken.
/// The loop in the shaders is bounded by `numLights`, so unused entries cost
/// nothing per fragment. More lights than this go through the light buffer
/// (`clusters`), with no program built per count.
pub const MAX_LIGHTS: usize = 16;

/// The GLSL/WGSL type of a uniform.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum UniformType {
    /// `int` / `i32`.
    Int,
    /// `float` / `f32`.
    Float,
    /// `vec2` / `vec2<f32>`.
    Vec2,
    /// `vec3` / `vec3<f32>`.
    Vec3,
    /// `vec4` / `vec4<f32>`.
    Vec4,
    /// `mat3` / `mat3x3<f32>`.
    Mat3,
    /// `mat4` / `mat4x4<f32>`.
    Mat4,
}

/// How often a uniform changes: the groups a program's uniforms fall in, so
/// that a device may write each group once per frame, per pass, per material
/// or per draw.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Frequency {
    /// Once per frame: the lights (in eye space of the pass's camera, so in
    /// fact once per camera pass) and the ambient colour.
    Frame,
    /// Once per camera pass: projection and view (none of the shipped
    /// programs declares a camera-only uniform yet).
    Camera,
    /// Once per material: colour, shininess, texture use, the light count.
    Material,
    /// Every draw: the model's matrices.
    Draw,
}

impl UniformType {
    /// The GLSL spelling.
    pub fn glsl(self) -> &'static str {
        match self {
            Self::Int => "int",
            Self::Float => "float",
            Self::Vec2 => "vec2",
            Self::Vec3 => "vec3",
            Self::Vec4 => "vec4",
            Self::Mat3 => "mat3",
            Self::Mat4 => "mat4",
        }
    }

    /// The WGSL spelling.
    pub fn wgsl(self) -> &'static str {
        match self {
            Self::Int => "i32",
            Self::Float => "f32",
            Self::Vec2 => "vec2<f32>",
            Self::Vec3 => "vec3<f32>",
            Self::Vec4 => "vec4<f32>",
            Self::Mat3 => "mat3x3<f32>",
            Self::Mat4 => "mat4x4<f32>",
        }
    }

    /// `(size, alignment)` in bytes in the WGSL uniform address space / std140.
    pub fn block_size_align(self) -> (usize, usize) {
        match self {
            Self::Int | Self::Float => (4, 4),
            Self::Vec2 => (8, 8),
            Self::Vec3 => (12, 16),
            Self::Vec4 => (16, 16),
            Self::Mat3 => (48, 16),
            Self::Mat4 => (64, 16),
        }
    }
}

/// One uniform of the vocabulary: its name in the shaders, its type, how
/// often it changes, and its length if it is an array.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct UniformDecl {
    /// The name as written in GLSL and as a WGSL struct member.
    pub name: &'static str,
    /// Its type (an array's element type).
    pub ty: UniformType,
    /// How often it changes.
    pub frequency: Frequency,
    /// 1, or an array's length (`uniform mat4 animMatrices[64]`).
    pub len: usize,
}

const fn decl(name: &'static str, ty: UniformType, frequency: Frequency) -> UniformDecl {
    UniformDecl {
        name,
        ty,
        frequency,
        len: 1,
    }
}

/// The most bones a skinned draw takes: the length of `animMatrices`.
pub const MAX_BONES: usize = 64;

/// The uniforms that are not per light, in [`UniformId`] order (the
/// lighting program's block order), arrays last.
pub const GLOBAL_UNIFORMS: [UniformDecl; 33] = [
    decl("mvp", UniformType::Mat4, Frequency::Draw),
    decl("modelView", UniformType::Mat4, Frequency::Draw),
    decl("normalMatrix", UniformType::Mat3, Frequency::Draw),
    decl("ambient", UniformType::Vec3, Frequency::Frame),
    decl("numLights", UniformType::Int, Frequency::Material),
    decl("materialColor", UniformType::Vec4, Frequency::Material),
    decl("shininess", UniformType::Float, Frequency::Material),
    decl("useTexture", UniformType::Int, Frequency::Material),
    decl("useNormalTexture", UniformType::Int, Frequency::Material),
    decl("useReflectTexture", UniformType::Int, Frequency::Material),
    decl("useRefractTexture", UniformType::Int, Frequency::Material),
    decl("refractCoef", UniformType::Float, Frequency::Material),
    decl("eyeToWorld", UniformType::Mat3, Frequency::Camera),
    decl("shadowMatrix", UniformType::Mat4, Frequency::Camera),
    decl("shadowLight", UniformType::Int, Frequency::Frame),
    decl("shadowBias", UniformType::Float, Frequency::Frame),
    decl("shadowSlopeBias", UniformType::Float, Frequency::Frame),
    decl("shadowPcf", UniformType::Int, Frequency::Frame),
    decl("pointShadowLight", UniformType::Int, Frequency::Frame),
    decl("pointShadowNear", UniformType::Float, Frequency::Frame),
    decl("pointShadowFar", UniformType::Float, Frequency::Frame),
    decl("pointShadowBias", UniformType::Float, Frequency::Frame),
    decl("clusterProjection", UniformType::Mat4, Frequency::Camera),
    decl("clusterGrid", UniformType::Vec4, Frequency::Camera),
    decl("clusterDepth", UniformType::Vec4, Frequency::Camera),
    decl("clusterLights", UniformType::Int, Frequency::Frame),
    decl("clusterLightBase", UniformType::Int, Frequency::Frame),
    decl("clusterCellBase", UniformType::Int, Frequency::Frame),
    decl("alphaCutoff", UniformType::Float, Frequency::Material),
    decl("normalScale", UniformType::Float, Frequency::Material),
    decl("debugView", UniformType::Int, Frequency::Frame),
    decl("debugDepth", UniformType::Vec4, Frequency::Camera),
    UniformDecl {
        len: MAX_BONES,
        ..decl("animMatrices", UniformType::Mat4, Frequency::Draw)
    },
];

/// How many ids the globals take: one each, `len` for an array.
const GLOBAL_IDS: usize = {
    let mut n = 0;
    let mut i = 0;
    while i < GLOBAL_UNIFORMS.len() {
        n += GLOBAL_UNIFORMS[i].len;
        i += 1;
    }
    n
};

/// The global a global id belongs to, and its element.
fn global_of(index: usize) -> Option<(usize, usize)> {
    let mut first = 0;
    for (g, d) in GLOBAL_UNIFORMS.iter().enumerate() {
        if index < first + d.len {
            return Some((g, index - first));
        }
        first += d.len;
    }
    None
}

/// The name of the light array (`uniform Light lights[MAX_LIGHTS]`).
pub const LIGHT_ARRAY: &str = "lights";
/// The name of the light struct type.
pub const LIGHT_STRUCT: &str = "Light";

/// Declares the light record once, field by field: `Variant field: type =
/// default, "glslName";`, after the padding's length in `f32`s. From the one list come
/// [`LightUniform`] (the record, 64 bytes), [`LightField`] and its
/// [`LightField::ALL`], [`LIGHT_FIELDS`] (`struct Light` in both shading
/// languages, the `lights[i]` uniforms and the light buffer's record are
/// generated from it), [`LightUniform::UNSHAPED`], the writes of
/// `lights[i]` ([`LightUniform::fields`]) and the read back
/// ([`UniformBlock::lights`]). A field's type is `f32`, `Vec3` or `Vec4`
/// ([`LightValue`]).
macro_rules! light_record {
    (padding: $pad:literal; $(
        $(#[doc = $doc:literal])*
        $variant:ident $field:ident: $rust:ty = $default:expr, $glsl:literal;
    )*) => {
        /// One light as the shader receives it: already in eye space. Its
        /// fields, their order and their names in the shaders are declared
        /// once, in `light_record!` (`crates/gpu/src/uniforms.rs`).
        #[repr(C)]
        #[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
        pub struct LightUniform {
            $( $(#[doc = $doc])* pub $field: $rust, )*
            /// Padding to the GPU struct's 64 bytes (the light buffer's record).
            pub pad: [f32; $pad],
        }

        /// A field of `struct Light`, in the record's order.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub enum LightField {
            $( $(#[doc = $doc])* $variant, )*
        }

        impl LightField {
            /// Every field, in [`LIGHT_FIELDS`] order.
            pub const ALL: [LightField; [$(stringify!($variant)),*].len()] =
                [$(LightField::$variant),*];
        }

        /// The fields of `struct Light`, in order.
        pub const LIGHT_FIELDS: [UniformDecl; LightField::ALL.len()] = [
            $( decl($glsl, <$rust as LightValue>::TYPE, Frequency::Frame), )*
        ];

        impl LightUniform {
            /// Every field at its default: the course's black directional
            /// light along +Z, without a cone or a range.
            pub const UNSHAPED: Self = Self {
                $( $field: $default, )*
                pad: [0.0; $pad],
            };

            /// Each field's value, in [`LIGHT_FIELDS`] order: what
            /// `lights[i]` is written from ([`crate::shader::Shader::write_light`]).
            pub fn fields(&self) -> [(LightField, Value); LightField::ALL.len()] {
                [$( (LightField::$variant, LightValue::of(self.$field)), )*]
            }
        }

        impl UniformBlock {
            /// Light `index` as the block holds it (`lights[index]`).
            pub fn light(&self, index: usize) -> LightUniform {
                LightUniform {
                    $( $field: LightValue::read(self, UniformId::light(index, LightField::$variant)), )*
                    pad: [0.0; $pad],
                }
            }
        }
    };
}

/// A type a field of the light record may have: its uniform type, its
/// value as the writes take it, and its read from a [`UniformBlock`].
pub trait LightValue: Copy {
    /// The field's GLSL/WGSL type.
    const TYPE: UniformType;
    /// The value, tagged with its type.
    fn of(self) -> Value;
    /// The value the block holds at `id`.
    fn read(block: &UniformBlock, id: UniformId) -> Self;
}

/// One uniform's value, tagged with its type: what a [`crate::groups::UniformGroup`]
/// records and [`crate::shader::Shader::write_value`] writes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    /// An `int`.
    Int(i32),
    /// A `float`.
    Float(f32),
    /// A `vec3`.
    Vec3(Vec3),
    /// A `vec4`.
    Vec4(Vec4),
    /// A `mat3`.
    Mat3(Mat3),
    /// A `mat4`.
    Mat4(Mat4),
}

impl LightValue for f32 {
    const TYPE: UniformType = UniformType::Float;
    fn of(self) -> Value {
        Value::Float(self)
    }
    fn read(block: &UniformBlock, id: UniformId) -> Self {
        block.float(id)
    }
}

impl LightValue for Vec3 {
    const TYPE: UniformType = UniformType::Vec3;
    fn of(self) -> Value {
        Value::Vec3(self)
    }
    fn read(block: &UniformBlock, id: UniformId) -> Self {
        block.vec3(id)
    }
}

impl LightValue for Vec4 {
    const TYPE: UniformType = UniformType::Vec4;
    fn of(self) -> Value {
        Value::Vec4(self)
    }
    fn read(block: &UniformBlock, id: UniformId) -> Self {
        block.vec4(id)
    }
}

/// [`LightUniform::cos_outer`] of a light without a cone (point,
/// directional): below every cosine, so no shader mistakes it for a spot.
pub const NO_CONE: f32 = -2.0;

// The light record: to add a field, add its line here (and take it from
// the padding: the record stays 64 bytes, and a test holds its offsets to the block's),
// then use it in the formula (`farol_formulas::lighting::shade_some`, the
// shaders' `addLight` / `add_light`) and give it the scene's value
// (`Light::eye_space`). See ARCHITECTURE.md, "Add a light kind or a light field".
light_record! {
    padding: 2;
    /// `(direction toward the light, 0)` for directional lights, `(position, 1)`
    /// for point lights; both in eye space.
    Vector vector: Vec4 = Vec4::Z, "vector";
    /// RGB colour.
    Color color: Vec3 = Vec3::ZERO, "color";
    /// Linear attenuation `k` in `1 / (1 + k · d)` (constant 1, quadratic 0).
    LinearAtt linear_attenuation: f32 = 0.0, "linearAtt";
    /// A spot light's axis (the way it shines), eye space, unit length;
    /// zero for the others.
    SpotDirection spot_direction: Vec3 = Vec3::ZERO, "spotDirection";
    /// The range, 0 for none (`range_window`).
    Range range: f32 = 0.0, "range";
    /// `cos` of a spot's outer half-angle; [`NO_CONE`] for a light without
    /// a cone.
    CosOuter cos_outer: f32 = NO_CONE, "cosOuter";
    /// `cos` of a spot's inner half-angle.
    CosInner cos_inner: f32 = NO_CONE, "cosInner";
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
    /// `int useTexture`: 0 untextured, 1 a 2D colour texture (unit 0), 2 a
    /// cube-map colour texture (unit 4).
    pub const USE_TEXTURE: Self = Self(7);
    /// `int useNormalTexture`: 1 when the material has a normal map (unit 1).
    pub const USE_NORMAL_TEXTURE: Self = Self(8);
    /// `int useReflectTexture`: 1 when the material has a reflection cube
    /// map (unit 2).
    pub const USE_REFLECT_TEXTURE: Self = Self(9);
    /// `int useRefractTexture`: 1 when the material has a refraction cube
    /// map (unit 3).
    pub const USE_REFRACT_TEXTURE: Self = Self(10);
    /// `float refractCoef`: η, the ratio of indices of refraction.
    pub const REFRACT_COEF: Self = Self(11);
    /// `mat3 eyeToWorld`: turns eye-space directions into world space
    /// (`mat3(inverse(view))`, the camera's rotation), for cube-map lookups.
    pub const EYE_TO_WORLD: Self = Self(12);
    /// `mat4 shadowMatrix`: eye space to the shadow map's `(u, v, depth)`
    /// (`B · P_light · V_light · inverse(view)`, `shadow`;
    /// Practice 8).
    pub const SHADOW_MATRIX: Self = Self(13);
    /// `int shadowLight`: the index in `lights` of the light the shadow map
    /// is drawn from, −1 without shadows.
    pub const SHADOW_LIGHT: Self = Self(14);
    /// `float shadowBias`: the constant depth bias (the course's 0.0009).
    pub const SHADOW_BIAS: Self = Self(15);
    /// `float shadowSlopeBias`: the bias added per unit of `tan θ`, θ the
    /// angle between the normal and the light (0: the course's constant bias).
    pub const SHADOW_SLOPE_BIAS: Self = Self(16);
    /// `int shadowPcf`: the percentage-closer filter's radius in texels (0:
    /// the course's one tap; 1: 3 × 3 taps).
    pub const SHADOW_PCF: Self = Self(17);
    /// `int pointShadowLight`: the index in `lights` of the point light
    /// whose cube shadow map the frame drew, −1 without one.
    pub const POINT_SHADOW_LIGHT: Self = Self(18);
    /// `float pointShadowNear`: the cube map's near plane.
    pub const POINT_SHADOW_NEAR: Self = Self(19);
    /// `float pointShadowFar`: the cube map's far plane.
    pub const POINT_SHADOW_FAR: Self = Self(20);
    /// `float pointShadowBias`: the point light's bias, in world units of
    /// distance from the light.
    pub const POINT_SHADOW_BIAS: Self = Self(21);
    /// `mat4 clusterProjection`: the camera's projection, which places a
    /// fragment in its tile of the light grid (`clusters`).
    pub const CLUSTER_PROJECTION: Self = Self(22);
    /// `vec4 clusterGrid`: the grid's tiles across, tiles up and depth
    /// slices (as floats), and 0.
    pub const CLUSTER_GRID: Self = Self(23);
    /// `vec4 clusterDepth`: `ln(d₀)` and `slices / ln(d₁ / d₀)` (d₀, d₁: the depths the slices span, `clusters`), which
    /// give a fragment's slice from its depth; then 0, 0.
    pub const CLUSTER_DEPTH: Self = Self(24);
    /// `int clusterLights`: how many lights the pass's light buffer holds
    /// (0: the course's `lights[]` array is used instead).
    pub const CLUSTER_LIGHTS: Self = Self(25);
    /// `int clusterLightBase`: the pass's first record in the light buffer.
    pub const CLUSTER_LIGHT_BASE: Self = Self(26);
    /// `int clusterCellBase`: the pass's first word in the cluster buffer.
    pub const CLUSTER_CELL_BASE: Self = Self(27);
    /// `float alphaCutoff`: glTF's alpha mask; a fragment whose base alpha
    /// is below it is discarded, and the rest drawn opaque (alpha 1). −1:
    /// no mask, the course's materials.
    pub const ALPHA_CUTOFF: Self = Self(28);
    /// `float normalScale`: glTF's `normalTexture.scale`, multiplying the
    /// normal map's `x` and `y` (`n = (2·texel − 1) · (s, s, 1)`); 1, the
    /// course's maps.
    pub const NORMAL_SCALE: Self = Self(29);
    /// `int debugView`: what the debug program shows
    /// ([`crate::program::DebugView::number`]: 1 eye-space normals, 2
    /// world-space normals, 3 tangents, 4 texture coordinates, 5 linear
    /// depth, 6 overdraw, 7 a bone's weight, 8 the shadow map's texels, 9 the light count; 10, the wireframe, draws shaded and through [`crate::program::WIRE`]).
    pub const DEBUG_VIEW: Self = Self(30);
    /// `vec4 debugDepth`: the camera's near and far distances, the bone the
    /// bone-weight view shows, and the shadow map's side in texels; near
    /// and far the
    /// depth view maps to black and white.
    pub const DEBUG_DEPTH: Self = Self(31);
    /// `mat4 animMatrices[MAX_BONES]`: each bone's skinning matrix (its
    /// first element; a program lists this id to declare the whole array).
    pub const ANIM_MATRICES: Self = Self(32);

    /// Number of ids: every global (every element of an array) plus every
    /// field of every light.
    pub const COUNT: usize = GLOBAL_IDS + MAX_LIGHTS * LIGHT_FIELDS.len();

    /// The id of `lights[index].field`. Panics if `index >= MAX_LIGHTS`.
    pub const fn light(index: usize, field: LightField) -> Self {
        assert!(index < MAX_LIGHTS, "light index out of range");
        Self((GLOBAL_IDS + index * LIGHT_FIELDS.len() + field as usize) as u16)
    }

    /// The id of `animMatrices[bone]`. Panics if `bone >= MAX_BONES`.
    pub const fn anim_matrix(bone: usize) -> Self {
        assert!(bone < MAX_BONES, "bone index out of range");
        Self(Self::ANIM_MATRICES.0 + bone as u16)
    }

    /// For an element of an array global, the array's first id and the
    /// element's index; for any other id, itself and 0.
    pub fn array_element(self) -> (Self, usize) {
        match global_of(self.index()) {
            Some((g, element)) if GLOBAL_UNIFORMS[g].len > 1 => {
                (Self((self.index() - element) as u16), element)
            }
            _ => (self, 0),
        }
    }

    /// The id at `index` (`0..COUNT`; panics past it: a location a
    /// recorder gave out is always in range).
    pub const fn from_index(index: usize) -> Self {
        assert!(index < Self::COUNT, "a uniform id out of the vocabulary");
        Self(index as u16)
    }

    /// Its index in `0..UniformId::COUNT`.
    pub const fn index(self) -> usize {
        self.0 as usize
    }

    /// Every id, in layout order.
    pub fn all() -> impl ExactSizeIterator<Item = Self> {
        (0..Self::COUNT as u16).map(Self)
    }

    /// `Some((light index, field))` for a light field, `None` for a global.
    pub fn as_light(self) -> Option<(usize, LightField)> {
        let i = self.index().checked_sub(GLOBAL_IDS)?;
        Some((
            i / LIGHT_FIELDS.len(),
            LightField::ALL[i % LIGHT_FIELDS.len()],
        ))
    }

    /// Its declaration (for a light field, the field's).
    pub fn decl(self) -> UniformDecl {
        match self.as_light() {
            None => global_of(self.index()).map_or(GLOBAL_UNIFORMS[0], |(g, _)| GLOBAL_UNIFORMS[g]),
            Some((_, field)) => LIGHT_FIELDS[field as usize],
        }
    }

    /// Its type.
    pub fn ty(self) -> UniformType {
        self.decl().ty
    }

    /// How often it changes.
    pub fn frequency(self) -> Frequency {
        self.decl().frequency
    }

    /// Its full name as GL reflection spells it: `"mvp"`, `"lights[3].color"`.
    /// Built once per id (and cached), so calling it is cheap and allocation-free.
    pub fn name(self) -> &'static str {
        static NAMES: LazyLock<Vec<String>> = LazyLock::new(|| {
            UniformId::all()
                .map(|id| match id.as_light() {
                    None if id.decl().len > 1 => {
                        format!("{}[{}]", id.decl().name, id.array_element().1)
                    }
                    None => id.decl().name.to_owned(),
                    Some((i, field)) => {
                        format!("{LIGHT_ARRAY}[{i}].{}", LIGHT_FIELDS[field as usize].name)
                    }
                })
                .collect()
        });
        &NAMES[self.index()]
    }

    /// Parses a full name (`"numLights"`, `"lights[2].vector"`,
    /// `"animMatrices[3]"`; an array's bare name is its first element);
    /// `None` if the layout has no such uniform.
    pub fn from_name(name: &str) -> Option<Self> {
        let (base, element) = match name.split_once('[') {
            Some((base, rest)) if !name.contains('.') => {
                let index = rest.strip_suffix(']')?;
                if index.is_empty() || !index.bytes().all(|b| b.is_ascii_digit()) {
                    return None;
                }
                (base, Some(index.parse::<usize>().ok()?))
            }
            _ => (name, None),
        };
        let mut first = 0;
        for d in &GLOBAL_UNIFORMS {
            if d.name == base {
                return match element {
                    None => Some(Self(first as u16)),
                    Some(e) if d.len > 1 && e < d.len => Some(Self((first + e) as u16)),
                    Some(_) => None,
                };
            }
            first += d.len;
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

/// Byte layout of a program's uniform block (WGSL uniform address space / std140).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BlockLayout {
    /// Byte offset of each uniform, indexed by [`UniformId::index`]; `None`
    /// for one the program does not declare.
    pub offsets: Vec<Option<usize>>,
    /// Offset of `lights[0]` (the block's end when it has no lights).
    pub lights_offset: usize,
    /// Bytes from `lights[i]` to `lights[i + 1]`.
    pub light_stride: usize,
    /// Total size, rounded up to 16.
    pub size: usize,
}

/// The layout of a block declaring `uniforms` in that order, then the light
/// array if `lights`, by the WGSL/std140 rules (vec3 aligned to 16, mat3 as
/// three 16-byte columns, struct and array stride rounded to 16).
pub fn block_layout_of(uniforms: &[UniformId], lights: bool) -> BlockLayout {
    let align = |x: usize, a: usize| x.div_ceil(a) * a;
    let mut offsets = vec![None; UniformId::COUNT];
    let mut cursor = 0;
    for id in uniforms {
        let (size, a) = id.ty().block_size_align();
        let len = id.decl().len;
        if len > 1 {
            // An array: each element at a stride rounded up to 16.
            let stride = align(size, 16);
            cursor = align(cursor, 16);
            for e in 0..len {
                offsets[id.index() + e] = Some(cursor + e * stride);
            }
            cursor += len * stride;
            continue;
        }
        cursor = align(cursor, a);
        offsets[id.index()] = Some(cursor);
        cursor += size;
    }
    let mut field_offsets = [0; LIGHT_FIELDS.len()];
    let mut light_size = 0;
    for (f, d) in LIGHT_FIELDS.iter().enumerate() {
        let (size, a) = d.ty.block_size_align();
        light_size = align(light_size, a);
        field_offsets[f] = light_size;
        light_size += size;
    }
    let light_stride = align(light_size, 16);
    let lights_offset = align(cursor, 16);
    let count = if lights { MAX_LIGHTS } else { 0 };
    for l in 0..count {
        for (f, off) in field_offsets.iter().enumerate() {
            offsets[GLOBAL_IDS + l * LIGHT_FIELDS.len() + f] =
                Some(lights_offset + l * light_stride + off);
        }
    }
    BlockLayout {
        offsets,
        lights_offset,
        light_stride,
        size: align(lights_offset + count * light_stride, 16).max(16),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::program::{block_layout, glsl_declarations};

    #[test]
    fn names_round_trip() {
        for id in UniformId::all() {
            assert_eq!(UniformId::from_name(id.name()), Some(id), "{}", id.name());
        }
        assert_eq!(UniformId::COUNT, 32 + MAX_BONES + MAX_LIGHTS * 7);
        assert_eq!(UniformId::anim_matrix(3).name(), "animMatrices[3]");
        assert_eq!(
            UniformId::from_name("animMatrices"),
            Some(UniformId::ANIM_MATRICES)
        );
        assert_eq!(
            UniformId::anim_matrix(5).array_element(),
            (UniformId::ANIM_MATRICES, 5)
        );
        for bad in ["animMatrices[64]", "mvp[0]", "animMatrices[x]"] {
            assert_eq!(UniformId::from_name(bad), None, "{bad}");
        }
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
        assert_eq!(at(UniformId::USE_NORMAL_TEXTURE), Some(216));
        assert_eq!(at(UniformId::USE_REFLECT_TEXTURE), Some(220));
        assert_eq!(at(UniformId::USE_REFRACT_TEXTURE), Some(224));
        assert_eq!(at(UniformId::REFRACT_COEF), Some(228));
        assert_eq!(at(UniformId::EYE_TO_WORLD), Some(240)); // mat3: 3 × vec4
        assert_eq!(at(UniformId::SHADOW_MATRIX), Some(288));
        assert_eq!(at(UniformId::SHADOW_LIGHT), Some(352));
        assert_eq!(at(UniformId::SHADOW_PCF), Some(364));
        assert_eq!(at(UniformId::POINT_SHADOW_LIGHT), Some(368));
        assert_eq!(at(UniformId::POINT_SHADOW_BIAS), Some(380));
        assert_eq!(at(UniformId::CLUSTER_PROJECTION), Some(384));
        assert_eq!(at(UniformId::CLUSTER_GRID), Some(448));
        assert_eq!(at(UniformId::CLUSTER_DEPTH), Some(464));
        assert_eq!(at(UniformId::CLUSTER_LIGHTS), Some(480));
        assert_eq!(at(UniformId::CLUSTER_CELL_BASE), Some(488));
        assert_eq!(at(UniformId::ALPHA_CUTOFF), Some(492));
        assert_eq!(at(UniformId::NORMAL_SCALE), Some(496));
        assert_eq!(l.lights_offset, 512); // a struct array: 16-aligned
        // The light buffer's record: LightUniform, 64 bytes.
        assert_eq!(l.light_stride, 64);
        assert_eq!(l.light_stride, std::mem::size_of::<LightUniform>());
        let light1 = |field| at(UniformId::light(1, field)).map(|o| o - 512 - 64);
        assert_eq!(light1(LightField::Color), Some(16));
        assert_eq!(light1(LightField::LinearAtt), Some(28));
        assert_eq!(light1(LightField::SpotDirection), Some(32));
        assert_eq!(light1(LightField::Range), Some(44));
        assert_eq!(light1(LightField::CosOuter), Some(48));
        assert_eq!(light1(LightField::CosInner), Some(52));
        assert_eq!(l.size, 512 + 64 * MAX_LIGHTS);
    }

    #[test]
    fn glsl_declarations_name_every_uniform() {
        let g = glsl_declarations();
        let lighting = crate::program::LIGHTING.uniforms.iter().map(|id| id.decl());
        for d in lighting.chain(LIGHT_FIELDS) {
            assert!(g.contains(&format!("{} {};", d.ty.glsl(), d.name)), "{g}");
        }
    }

    #[test]
    fn a_block_without_lights_packs_only_its_members() {
        let l = block_layout_of(&[UniformId::MVP, UniformId::MATERIAL_COLOR], false);
        assert_eq!(l.offsets[UniformId::MATERIAL_COLOR.index()], Some(64));
        assert_eq!(l.offsets[UniformId::MODEL_VIEW.index()], None);
        assert_eq!(l.size, 80);
        assert!(
            UniformId::all()
                .filter(|id| id.as_light().is_some())
                .all(|id| l.offsets[id.index()].is_none())
        );
    }
}

/// A program's uniform block as bytes on the CPU, laid out by its
/// interface's [`BlockLayout`]: what a uniform-buffer backend uploads, and
/// what a CPU program reads. It implements [`crate::shader::Shader`], so a
/// draw's uniform groups are written into it ([`crate::groups`]); uniforms
/// the program does not declare are dropped, as GL drops them.
#[derive(Clone, PartialEq, Eq)]
pub struct UniformBlock {
    words: Vec<u32>,
    layout: &'static BlockLayout,
}

impl fmt::Debug for UniformBlock {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("UniformBlock")
            .field("bytes", &self.bytes().len())
            .finish()
    }
}

impl UniformBlock {
    /// A zeroed block of `layout` (a program's: `UniformBlock::of`).
    pub fn with_layout(layout: &'static BlockLayout) -> Self {
        Self {
            words: vec![0; layout.size / 4],
            layout,
        }
    }

    /// Byte offset of a uniform in the block; `None` if the program does not
    /// declare it.
    pub fn offset(&self, id: UniformId) -> Option<usize> {
        self.layout.offsets[id.index()]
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
        match self.offset(id) {
            Some(o) => &self.words[o / 4..o / 4 + n],
            None => &[0; 16][..n],
        }
    }

    /// Reads an `int` back (0 for one the program does not declare, as for
    /// every reader below).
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
    pub fn lights(&self) -> impl Iterator<Item = LightUniform> + '_ {
        let n = self.int(UniformId::NUM_LIGHTS).clamp(0, MAX_LIGHTS as i32) as usize;
        (0..n).map(|i| self.light(i))
    }
}
