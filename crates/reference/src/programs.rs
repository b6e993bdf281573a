//! The shipped programs on the CPU: Rust implementations of the same
//! interfaces ([`farol_gpu::program`]) the GLSL and WGSL sources implement.
//! They read their uniforms from the [`UniformBlock`] core's code wrote, as
//! the GPU programs read theirs; [`farol_formulas::lighting::shade`] stays the one
//! lighting formula.

use farol_formulas::lighting::{
    Fragment, LightUniform, environment, normal_mapped, point_shadow_visibility, reflect, refract,
    shade_shadowed, shade_some, shadow_visibility,
};
use farol_gpu::glam::{Vec2, Vec3, Vec4};
use farol_gpu::program::{
    CUBE_SAMPLER, DEPTH_ONLY, DEPTH_VIEW, LIGHTING, NORMAL_SAMPLER, POINT_SHADOW_SAMPLER,
    ProgramInterface, REFLECT_SAMPLER, REFRACT_SAMPLER, SHADOW_SAMPLER, SKINNED_LIGHTING,
    SKY_DEPTH, SKYBOX, UNLIT,
};
use farol_gpu::uniforms::{UniformBlock, UniformId};
use farol_gpu::{Builtin, MAX_TEXTURES, Vertex, VertexSkin};

use crate::texture::{CubeTexture, DepthTexture, Texture2D};

/// What a vertex stage outputs for one vertex: the clip position and the
/// varyings every shipped program passes on.
#[derive(Debug, Clone, Copy, Default)]
pub struct Varying {
    /// Clip-space position (OpenGL depth range).
    pub clip: Vec4,
    /// Eye-space position.
    pub eye: Vec3,
    /// Eye-space normal.
    pub normal: Vec3,
    /// Texture coordinates.
    pub uv: Vec2,
    /// Eye-space tangent (the lighting program's normal map).
    pub tangent: Vec3,
    /// Object-space position (a cube-map colour texture's lookup).
    pub object: Vec3,
    /// Any other value a program passes to its fragment stage (a
    /// skinning weight…), interpolated as the others.
    pub extra: Vec4,
    /// The vertex colour, passed on *flat*: every fragment of a triangle
    /// gets its first vertex's (the GPUs take one vertex's; farol's buffers
    /// give a triangle's three the same).
    pub color: Vec4,
}

impl Varying {
    pub(crate) fn lerp(a: &Self, b: &Self, t: f32) -> Self {
        Self {
            clip: a.clip.lerp(b.clip, t),
            eye: a.eye.lerp(b.eye, t),
            normal: a.normal.lerp(b.normal, t),
            uv: a.uv.lerp(b.uv, t),
            tangent: a.tangent.lerp(b.tangent, t),
            object: a.object.lerp(b.object, t),
            extra: a.extra.lerp(b.extra, t),
            color: a.color,
        }
    }
}

/// One vertex as a vertex stage reads it: its [`Vertex`], and its tangent
/// and bone influences (zeros where the buffer has none, as on the GPUs) and
/// colour (white where it has none).
#[derive(Debug, Clone, Copy, Default)]
pub struct VertexInput {
    /// Position, texcoord, normal.
    pub vertex: Vertex,
    /// `vtangent`.
    pub tangent: Vec3,
    /// `vboneIndices`, `vboneWeights`.
    pub skin: VertexSkin,
    /// `vcolor`.
    pub color: Vec4,
}

/// One fragment's interpolated varyings, and the texture coordinates one
/// pixel right and one pixel down (a GPU's derivatives, for the level of detail).
#[derive(Debug, Clone, Copy)]
pub struct FragmentInput {
    /// Interpolated eye-space position.
    pub eye: Vec3,
    /// Interpolated (not renormalised) eye-space normal.
    pub normal: Vec3,
    /// Interpolated texture coordinates.
    pub uv: Vec2,
    /// Their change one pixel to the right.
    pub uv_dx: Vec2,
    /// Their change one pixel down.
    pub uv_dy: Vec2,
    /// Interpolated (not normalised) eye-space tangent.
    pub tangent: Vec3,
    /// Interpolated object-space position.
    pub object: Vec3,
    /// The interpolated [`Varying::extra`].
    pub extra: Vec4,
    /// [`Varying::extra`] interpolated linearly on the screen (GLSL's
    /// `noperspective`, WGSL's `@interpolate(linear)`).
    pub extra_linear: Vec4,
    /// Its change across a pixel, `|d/dx| + |d/dy|` (GLSL's and WGSL's
    /// `fwidth`: exact for a value linear on the screen).
    pub extra_linear_width: Vec4,
    /// The triangle's flat [`Varying::color`].
    pub color: Vec4,
}

/// What a fragment stage reads besides its input: the block, the block's
/// lights (collected once per draw) and the textures by unit.
#[derive(Debug, Clone, Copy)]
pub struct Resources<'a> {
    /// The program's uniforms.
    pub uniforms: &'a UniformBlock,
    /// `lights[0..numLights]`, when the program declares them; the whole
    /// light buffer for a clustered draw.
    pub lights: &'a [LightUniform],
    /// The light buffer and the cluster grid, for a draw of a clustered
    /// variant ([`farol_gpu::Builtin::LightingClustered`]) in a pass with
    /// them; `None` otherwise.
    pub grid: Option<farol_gpu::LightBuffers<'a>>,
    /// Textures by unit (`None`: white).
    pub textures: [Option<Sampled<'a>>; MAX_TEXTURES],
}

/// What a texture unit holds.
#[derive(Debug, Clone, Copy)]
pub enum Sampled<'a> {
    /// A 2D texture, and the sampler that reads it.
    Flat(&'a Texture2D, farol_gpu::texture::Sampler),
    /// A cube map.
    Cube(&'a CubeTexture),
    /// A render target's depth.
    Depth(&'a DepthTexture),
}

impl Resources<'_> {
    /// Samples unit `unit` at the fragment's coordinates as a GPU's sampler
    /// does, through the unit's [`farol_gpu::texture::Sampler`]; white for
    /// an empty unit.
    pub fn sample(&self, unit: usize, input: &FragmentInput) -> Vec4 {
        match self.textures[unit] {
            Some(Sampled::Flat(t, sampler)) => {
                t.sample_with(input.uv, t.lod(input.uv_dx, input.uv_dy), sampler)
            }
            _ => Vec4::ONE,
        }
    }

    /// The depth on unit `unit` at `uv` (nearest); 1, the far plane, for
    /// an empty unit.
    pub fn sample_depth(&self, unit: usize, uv: Vec2) -> f32 {
        match self.textures[unit] {
            Some(Sampled::Depth(d)) => d.sample(uv),
            _ => 1.0,
        }
    }

    /// The depth texture on unit `unit`: its size and its texel `(x, y)`
    /// (row 0 the bottom); `None` for a unit without one.
    pub fn depth_texture(&self, unit: usize) -> Option<&DepthTexture> {
        match self.textures[unit] {
            Some(Sampled::Depth(d)) => Some(d),
            _ => None,
        }
    }

    /// Samples the cube map on unit `unit` in direction `r`; white for an
    /// empty unit.
    pub fn sample_cube(&self, unit: usize, r: Vec3) -> Vec4 {
        match self.textures[unit] {
            Some(Sampled::Cube(c)) => c.sample(r),
            _ => Vec4::ONE,
        }
    }
}

/// A program on the CPU: its interface, its vertex stage and its fragment stage.
pub trait CpuProgram: std::fmt::Debug {
    /// The interface it implements (the one its GPU versions are checked against).
    fn interface(&self) -> &'static ProgramInterface;
    /// The vertex stage.
    fn vertex(&self, uniforms: &UniformBlock, input: &VertexInput) -> Varying;
    /// The fragment stage: the colour, before blending.
    fn fragment(&self, resources: &Resources<'_>, input: &FragmentInput) -> Vec4;
    /// The fragment stage of a program that may discard (GLSL's and WGSL's
    /// `discard`): `None` writes neither colour nor depth. By default
    /// [`CpuProgram::fragment`], never discarding.
    fn fragment_or_discard(
        &self,
        resources: &Resources<'_>,
        input: &FragmentInput,
    ) -> Option<Vec4> {
        Some(self.fragment(resources, input))
    }
}

/// glTF's alpha mask on a base colour, as the shipped programs apply it:
/// with `alphaCutoff ≥ 0`, below it discarded (`None`), the rest opaque.
fn masked(resources: &Resources<'_>, base: Vec4) -> Option<Vec4> {
    let cutoff = resources.uniforms.float(UniformId::ALPHA_CUTOFF);
    match cutoff >= 0.0 {
        false => Some(base),
        true if base.w < cutoff => None,
        true => Some(base.truncate().extend(1.0)),
    }
}

/// `shaders/*/lighting.*`: per-fragment Blinn-Phong in eye space, its
/// variants without the shadow map ([`farol_gpu::Builtin::Lighting`],
/// [`farol_gpu::Builtin::LightingMaps`]).
#[derive(Debug, Default, Clone, Copy)]
pub struct Lighting;

/// The lighting program's variants with the shadow map
/// ([`farol_gpu::Builtin::LightingShadows`],
/// [`farol_gpu::Builtin::LightingMapsShadows`]).
#[derive(Debug, Default, Clone, Copy)]
pub struct LightingShadows;

/// `base = materialColor · vcolor`, times texture unit 0 when `useTexture` is
/// 1, and (`cube`: the lighting program) times the cube map on unit 4 at the
/// object-space position when it is 2.
fn base_color(resources: &Resources<'_>, input: &FragmentInput, cube: bool) -> Vec4 {
    let u = resources.uniforms;
    let base = u.vec4(UniformId::MATERIAL_COLOR) * input.color;
    match u.int(UniformId::USE_TEXTURE) {
        1 => base * resources.sample(0, input),
        2 if cube => base * resources.sample_cube(CUBE_SAMPLER.unit as usize, input.object),
        _ => base,
    }
}

impl CpuProgram for LightingShadows {
    fn interface(&self) -> &'static ProgramInterface {
        &LIGHTING
    }
    fn vertex(&self, u: &UniformBlock, input: &VertexInput) -> Varying {
        Lighting.vertex(u, input)
    }
    fn fragment(&self, resources: &Resources<'_>, input: &FragmentInput) -> Vec4 {
        self.fragment_or_discard(resources, input)
            .unwrap_or(Vec4::ZERO)
    }
    fn fragment_or_discard(
        &self,
        resources: &Resources<'_>,
        input: &FragmentInput,
    ) -> Option<Vec4> {
        lighting_fragment(resources, input, true)
    }
}

/// `shadowLight` and its visibility ([`shadow_visibility`]) at this
/// fragment with shading normal `normal`, when the map is on unit 5.
fn shadow_of(
    resources: &Resources<'_>,
    input: &FragmentInput,
    normal: Vec3,
) -> Option<(usize, f32)> {
    let u = resources.uniforms;
    let light = usize::try_from(u.int(UniformId::SHADOW_LIGHT)).ok()?;
    let l = resources.lights.get(light)?;
    let map = resources.depth_texture(SHADOW_SAMPLER.unit as usize)?;
    let n_dot_l = normal
        .normalize()
        .dot(l.vector.truncate().normalize())
        .max(0.0);
    let visibility = shadow_visibility(
        u.mat4(UniformId::SHADOW_MATRIX) * input.eye.extend(1.0),
        n_dot_l,
        u.float(UniformId::SHADOW_BIAS),
        u.float(UniformId::SHADOW_SLOPE_BIAS),
        u.int(UniformId::SHADOW_PCF),
        map.size(),
        |x, y| map.texel(x, y),
    );
    Some((light, visibility))
}

/// A vertex's skinning matrix from the block's `animMatrices`, reading only
/// the bones it names ([`farol_formulas::animation::skin_matrix_by`]).
fn skin_matrix(u: &UniformBlock, input: &VertexInput) -> farol_gpu::glam::Mat4 {
    farol_formulas::animation::skin_matrix_by(&input.skin, |i| {
        (i < farol_gpu::uniforms::MAX_BONES).then(|| u.mat4(UniformId::anim_matrix(i)))
    })
}

/// The lighting program's skinned variants (Practice 9): the vertex's
/// position, normal and tangent through its bones' matrices
/// ([`farol_formulas::animation::skin`], from zero), then [`Lighting`]'s
/// vertex stage; `shadows`: the variants with the shadow maps.
#[derive(Debug, Default, Clone, Copy)]
pub struct Skinned {
    /// With the shadow maps.
    pub shadows: bool,
}

impl CpuProgram for Skinned {
    fn interface(&self) -> &'static ProgramInterface {
        &SKINNED_LIGHTING
    }
    fn vertex(&self, u: &UniformBlock, input: &VertexInput) -> Varying {
        let m = skin_matrix(u, input);
        let (position, normal) =
            farol_formulas::animation::skin_by(&m, input.vertex.position, input.vertex.normal);
        let skinned = VertexInput {
            vertex: Vertex {
                position,
                normal,
                ..input.vertex
            },
            tangent: farol_gpu::glam::Mat3::from_mat4(m) * input.tangent,
            ..*input
        };
        Lighting.vertex(u, &skinned)
    }
    fn fragment(&self, resources: &Resources<'_>, input: &FragmentInput) -> Vec4 {
        self.fragment_or_discard(resources, input)
            .unwrap_or(Vec4::ZERO)
    }
    fn fragment_or_discard(
        &self,
        resources: &Resources<'_>,
        input: &FragmentInput,
    ) -> Option<Vec4> {
        lighting_fragment(resources, input, self.shadows)
    }
}

/// `pointShadowLight` and its visibility ([`point_shadow_visibility`]) at
/// this fragment, when the cube is on unit 6.
fn point_shadow_of(resources: &Resources<'_>, input: &FragmentInput) -> Option<(usize, f32)> {
    let u = resources.uniforms;
    let light = usize::try_from(u.int(UniformId::POINT_SHADOW_LIGHT)).ok()?;
    let l = resources.lights.get(light)?;
    let map = resources.depth_texture(POINT_SHADOW_SAMPLER.unit as usize)?;
    let d = u.mat3(UniformId::EYE_TO_WORLD) * (input.eye - l.vector.truncate());
    let visibility = point_shadow_visibility(
        d,
        u.float(UniformId::POINT_SHADOW_NEAR),
        u.float(UniformId::POINT_SHADOW_FAR),
        u.float(UniformId::POINT_SHADOW_BIAS),
        u.int(UniformId::SHADOW_PCF),
        map.size().1,
        |x, y| map.texel(x, y),
    );
    Some((light, visibility))
}

impl CpuProgram for Lighting {
    fn interface(&self) -> &'static ProgramInterface {
        &LIGHTING
    }
    fn vertex(&self, u: &UniformBlock, input: &VertexInput) -> Varying {
        let v = &input.vertex;
        Varying {
            clip: u.mat4(UniformId::MVP) * v.position.extend(1.0),
            eye: u.mat4(UniformId::MODEL_VIEW).transform_point3(v.position),
            normal: (u.mat3(UniformId::NORMAL_MATRIX) * v.normal).normalize(),
            uv: v.texcoord,
            tangent: u.mat3(UniformId::NORMAL_MATRIX) * input.tangent,
            object: v.position,
            extra: Vec4::ZERO,
            color: input.color,
        }
    }
    fn fragment(&self, resources: &Resources<'_>, input: &FragmentInput) -> Vec4 {
        self.fragment_or_discard(resources, input)
            .unwrap_or(Vec4::ZERO)
    }
    fn fragment_or_discard(
        &self,
        resources: &Resources<'_>,
        input: &FragmentInput,
    ) -> Option<Vec4> {
        lighting_fragment(resources, input, false)
    }
}

/// The lighting program's fragment stage; `shadows`: the variant with the
/// shadow map.
fn lighting_fragment(
    resources: &Resources<'_>,
    input: &FragmentInput,
    shadows: bool,
) -> Option<Vec4> {
    let u = resources.uniforms;
    // Normalised by `shade` (and by `normal_mapped`), as the shaders do once.
    let mut normal = input.normal;
    if u.int(UniformId::USE_NORMAL_TEXTURE) == 1 {
        let texel = resources.sample(NORMAL_SAMPLER.unit as usize, input);
        let scale = u.float(UniformId::NORMAL_SCALE);
        normal = normal_mapped(normal, input.tangent, texel.truncate(), scale);
    }
    let fragment = Fragment {
        position: input.eye,
        normal,
        base_color: masked(resources, base_color(resources, input, true))?,
    };
    let none = (usize::MAX, 1.0);
    let mut shadowed = [none; 2];
    if shadows && !resources.lights.is_empty() {
        shadowed = [
            shadow_of(resources, input, normal).unwrap_or(none),
            point_shadow_of(resources, input).unwrap_or(none),
        ];
    }
    let (shininess, ambient) = (u.float(UniformId::SHININESS), u.vec3(UniformId::AMBIENT));
    let lit = match resources.grid {
        // The fragment's cluster's lights only (farol_gpu::clusters).
        Some(grid) => shade_some(
            &fragment,
            shininess,
            ambient,
            grid.cluster_lights(farol_gpu::lights::cluster_at(
                &u.mat4(UniformId::CLUSTER_PROJECTION),
                u.vec4(UniformId::CLUSTER_GRID),
                u.vec4(UniformId::CLUSTER_DEPTH),
                input.eye,
            )),
            &shadowed,
        ),
        None => shade_shadowed(&fragment, shininess, ambient, resources.lights, &shadowed),
    };
    let (v, normal) = (input.eye.normalize(), normal.normalize());
    let to_world = u.mat3(UniformId::EYE_TO_WORLD);
    let reflection = (u.int(UniformId::USE_REFLECT_TEXTURE) == 1).then(|| {
        resources.sample_cube(REFLECT_SAMPLER.unit as usize, to_world * reflect(v, normal))
    });
    let refraction = (u.int(UniformId::USE_REFRACT_TEXTURE) == 1)
        .then(|| refract(v, normal, u.float(UniformId::REFRACT_COEF)))
        .filter(|d| *d != Vec3::ZERO) // total internal reflection: nothing refracts
        .map(|d| resources.sample_cube(REFRACT_SAMPLER.unit as usize, to_world * d));
    Some(environment(lit, reflection, refraction))
}

/// `shaders/*/unlit.*`: texture × colour.
#[derive(Debug, Default, Clone, Copy)]
pub struct Unlit;

impl CpuProgram for Unlit {
    fn interface(&self) -> &'static ProgramInterface {
        &UNLIT
    }
    fn vertex(&self, u: &UniformBlock, input: &VertexInput) -> Varying {
        let v = &input.vertex;
        Varying {
            clip: u.mat4(UniformId::MVP) * v.position.extend(1.0),
            uv: v.texcoord,
            color: input.color,
            ..Varying::default()
        }
    }
    fn fragment(&self, resources: &Resources<'_>, input: &FragmentInput) -> Vec4 {
        self.fragment_or_discard(resources, input)
            .unwrap_or(Vec4::ZERO)
    }
    fn fragment_or_discard(
        &self,
        resources: &Resources<'_>,
        input: &FragmentInput,
    ) -> Option<Vec4> {
        masked(resources, base_color(resources, input, false))
    }
}

/// `shaders/*/unlit.*` skinned: the position through the vertex's bones'
/// matrices ([`farol_formulas::animation::skin`], from zero), then [`Unlit`].
#[derive(Debug, Default, Clone, Copy)]
pub struct UnlitSkinned;

impl CpuProgram for UnlitSkinned {
    fn interface(&self) -> &'static ProgramInterface {
        &farol_gpu::program::UNLIT_SKINNED
    }
    fn vertex(&self, u: &UniformBlock, input: &VertexInput) -> Varying {
        let m = skin_matrix(u, input);
        Varying {
            clip: u.mat4(UniformId::MVP) * (m * input.vertex.position.extend(1.0)),
            ..Unlit.vertex(u, input)
        }
    }
    fn fragment(&self, resources: &Resources<'_>, input: &FragmentInput) -> Vec4 {
        Unlit.fragment(resources, input)
    }
    fn fragment_or_discard(
        &self,
        resources: &Resources<'_>,
        input: &FragmentInput,
    ) -> Option<Vec4> {
        Unlit.fragment_or_discard(resources, input)
    }
}

/// `shaders/*/depth.*`: positions only; the colour it returns is never written.
#[derive(Debug, Default, Clone, Copy)]
pub struct DepthOnly;

impl CpuProgram for DepthOnly {
    fn interface(&self) -> &'static ProgramInterface {
        &DEPTH_ONLY
    }
    fn vertex(&self, u: &UniformBlock, input: &VertexInput) -> Varying {
        let v = &input.vertex;
        Varying {
            clip: u.mat4(UniformId::MVP) * v.position.extend(1.0),
            ..Varying::default()
        }
    }
    fn fragment(&self, _: &Resources<'_>, _: &FragmentInput) -> Vec4 {
        Vec4::ZERO
    }
}

/// `shaders/*/depth.*` skinned: the position through the vertex's bones'
/// matrices ([`farol_formulas::animation::skin`], from zero), then [`DepthOnly`].
#[derive(Debug, Default, Clone, Copy)]
pub struct DepthOnlySkinned;

impl CpuProgram for DepthOnlySkinned {
    fn interface(&self) -> &'static ProgramInterface {
        &farol_gpu::program::DEPTH_ONLY_SKINNED
    }
    fn vertex(&self, u: &UniformBlock, input: &VertexInput) -> Varying {
        let m = skin_matrix(u, input);
        Varying {
            clip: u.mat4(UniformId::MVP) * (m * input.vertex.position.extend(1.0)),
            ..Varying::default()
        }
    }
    fn fragment(&self, _: &Resources<'_>, _: &FragmentInput) -> Vec4 {
        Vec4::ZERO
    }
}

/// `shaders/*/depth.*` with `FAROL_MASK`: positions, texture coordinates and
/// the vertex colour through, then the base colour's alpha cut by the
/// material's cut-off, as the lighting program cuts it; its colour is never written. `skinned`:
/// the position through the vertex's bones first.
#[derive(Debug, Default, Clone, Copy)]
pub struct DepthOnlyMasked {
    /// [`farol_gpu::Builtin::DepthOnlyMaskedSkinned`].
    pub skinned: bool,
}

impl CpuProgram for DepthOnlyMasked {
    fn interface(&self) -> &'static ProgramInterface {
        if self.skinned {
            &farol_gpu::program::DEPTH_ONLY_MASKED_SKINNED
        } else {
            &farol_gpu::program::DEPTH_ONLY_MASKED
        }
    }
    fn vertex(&self, u: &UniformBlock, input: &VertexInput) -> Varying {
        let v = &input.vertex;
        let p = if self.skinned {
            skin_matrix(u, input) * v.position.extend(1.0)
        } else {
            v.position.extend(1.0)
        };
        Varying {
            clip: u.mat4(UniformId::MVP) * p,
            uv: v.texcoord,
            color: input.color,
            ..Varying::default()
        }
    }
    fn fragment(&self, _: &Resources<'_>, _: &FragmentInput) -> Vec4 {
        Vec4::ZERO
    }
    fn fragment_or_discard(
        &self,
        resources: &Resources<'_>,
        input: &FragmentInput,
    ) -> Option<Vec4> {
        masked(resources, base_color(resources, input, false)).map(|_| Vec4::ZERO)
    }
}

/// `shaders/*/debug.*`: the lighting program's vertex stage, then by
/// `debugView` ([`farol_gpu::DebugView`]) the eye-space normal, the
/// world-space normal, the tangent (each `v·½ + ½`, grey for a zero one),
/// the texture coordinates, the linear depth, one tenth of white, the
/// weight of bone `debugDepth.z`, the shadow map's texels, or the light
/// count of the fragment's cluster as a heat map.
/// `skinned`: posed first, as the lighting program poses.
#[derive(Debug, Default, Clone, Copy)]
pub struct Debug {
    /// [`farol_gpu::Builtin::DebugSkinned`].
    pub skinned: bool,
}

impl CpuProgram for Debug {
    fn interface(&self) -> &'static ProgramInterface {
        if self.skinned {
            &farol_gpu::program::DEBUG_SKINNED
        } else {
            &farol_gpu::program::DEBUG
        }
    }
    fn vertex(&self, u: &UniformBlock, input: &VertexInput) -> Varying {
        if self.skinned {
            // `extra.x`: the weight of bone `debugDepth.z`.
            let bone = u.vec4(UniformId::DEBUG_DEPTH).z as i32;
            let weight: f32 = (0..4)
                .filter(|&k| input.skin.indices[k] == bone)
                .map(|k| input.skin.weights[k])
                .sum();
            Varying {
                extra: Vec4::new(weight, 0.0, 0.0, 0.0),
                ..Skinned { shadows: false }.vertex(u, input)
            }
        } else {
            Lighting.vertex(u, input)
        }
    }
    fn fragment(&self, resources: &Resources<'_>, input: &FragmentInput) -> Vec4 {
        let u = resources.uniforms;
        let shown = |v: Vec3| {
            if v.length() > 0.0 {
                v.normalize() * 0.5 + Vec3::splat(0.5)
            } else {
                Vec3::splat(0.5)
            }
        };
        let n = input.normal.normalize();
        let c = match u.int(UniformId::DEBUG_VIEW) {
            1 => shown(n),
            2 => shown(u.mat3(UniformId::EYE_TO_WORLD) * n),
            3 => shown(input.tangent),
            4 => input.uv.extend(0.0),
            5 => {
                let d = u.vec4(UniformId::DEBUG_DEPTH);
                Vec3::splat(((-input.eye.z - d.x) / (d.y - d.x)).clamp(0.0, 1.0))
            }
            7 => Vec3::splat(input.extra.x),
            8 => {
                let m = u.mat4(UniformId::SHADOW_MATRIX) * input.eye.extend(1.0);
                let st = m.truncate().truncate() / m.w;
                let inside = u.int(UniformId::SHADOW_LIGHT) >= 0
                    && st.cmpge(farol_gpu::glam::Vec2::ZERO).all()
                    && st.cmplt(farol_gpu::glam::Vec2::ONE).all();
                if inside {
                    let t = (st * u.vec4(UniformId::DEBUG_DEPTH).w).floor();
                    if (t.x as i64 + t.y as i64) % 2 == 0 {
                        Vec3::splat(0.85)
                    } else {
                        Vec3::splat(0.35)
                    }
                } else {
                    Vec3::new(0.4, 0.05, 0.05)
                }
            }
            // The light count of the fragment's cluster, read from the grid
            // the draw hands over (none: the views' grey, as a device
            // without the light buffers draws it).
            9 => match resources.grid {
                Some(grid) => {
                    let cluster = farol_gpu::lights::cluster_at(
                        &u.mat4(UniformId::CLUSTER_PROJECTION),
                        u.vec4(UniformId::CLUSTER_GRID),
                        u.vec4(UniformId::CLUSTER_DEPTH),
                        input.eye,
                    );
                    Vec3::from(farol_gpu::program::light_count_heat(
                        grid.cluster_lights(cluster).count() as u32,
                    ))
                }
                None => Vec3::splat(0.1),
            },
            _ => Vec3::splat(0.1),
        };
        c.extend(1.0)
    }
}

/// `shaders/*/wire.*`: a triangle's edges, from its corners' barycentric
/// weights (the vertex colour of `Buffer::wireframe`'s copy) linear on the
/// screen: within one pixel of an edge (a weight below its `fwidth`) the
/// material's colour, elsewhere discarded; the clip depth pulled toward the
/// eye by [`farol_gpu::program::WIRE_DEPTH_BIAS`]` · w`. `skinned`: posed first.
#[derive(Debug, Default, Clone, Copy)]
pub struct Wire {
    /// [`farol_gpu::Builtin::WireSkinned`].
    pub skinned: bool,
}

impl CpuProgram for Wire {
    fn interface(&self) -> &'static ProgramInterface {
        if self.skinned {
            &farol_gpu::program::WIRE_SKINNED
        } else {
            &farol_gpu::program::WIRE
        }
    }
    fn vertex(&self, u: &UniformBlock, input: &VertexInput) -> Varying {
        let p = input.vertex.position.extend(1.0);
        let p = if self.skinned {
            skin_matrix(u, input) * p
        } else {
            p
        };
        let mut clip = u.mat4(UniformId::MVP) * p;
        clip.z -= farol_gpu::program::WIRE_DEPTH_BIAS * clip.w;
        Varying {
            clip,
            extra: input.color,
            ..Varying::default()
        }
    }
    fn fragment(&self, resources: &Resources<'_>, _: &FragmentInput) -> Vec4 {
        resources.uniforms.vec4(UniformId::MATERIAL_COLOR)
    }
    fn fragment_or_discard(
        &self,
        resources: &Resources<'_>,
        input: &FragmentInput,
    ) -> Option<Vec4> {
        let d = input.extra_linear.truncate() / input.extra_linear_width.truncate();
        (d.min_element() < 1.0).then(|| self.fragment(resources, input))
    }
}

/// `shaders/*/skybox.*`: the colour times the cube map on unit 4 at the
/// object-space position, at the far plane.
#[derive(Debug, Default, Clone, Copy)]
pub struct Skybox;

impl CpuProgram for Skybox {
    fn interface(&self) -> &'static ProgramInterface {
        &SKYBOX
    }
    fn vertex(&self, u: &UniformBlock, input: &VertexInput) -> Varying {
        let p = input.vertex.position;
        let clip = u.mat4(UniformId::MVP) * p.extend(1.0);
        Varying {
            clip: Vec4::new(clip.x, clip.y, clip.w * SKY_DEPTH, clip.w),
            object: p,
            ..Varying::default()
        }
    }
    fn fragment(&self, resources: &Resources<'_>, input: &FragmentInput) -> Vec4 {
        let u = resources.uniforms;
        u.vec4(UniformId::MATERIAL_COLOR)
            * resources.sample_cube(CUBE_SAMPLER.unit as usize, input.object)
    }
}

/// `shaders/*/depth_view.*`: the depth on unit 0 as grey.
#[derive(Debug, Default, Clone, Copy)]
pub struct DepthView;

impl CpuProgram for DepthView {
    fn interface(&self) -> &'static ProgramInterface {
        &DEPTH_VIEW
    }
    fn vertex(&self, u: &UniformBlock, input: &VertexInput) -> Varying {
        Varying {
            clip: u.mat4(UniformId::MVP) * input.vertex.position.extend(1.0),
            uv: input.vertex.texcoord,
            ..Varying::default()
        }
    }
    fn fragment(&self, resources: &Resources<'_>, input: &FragmentInput) -> Vec4 {
        let d = resources.sample_depth(0, input.uv);
        Vec4::new(d, d, d, 1.0)
    }
}

/// The CPU version of a built-in program.
pub fn builtin(program: Builtin) -> &'static dyn CpuProgram {
    match program {
        Builtin::Unlit => &Unlit,
        Builtin::UnlitSkinned => &UnlitSkinned,
        Builtin::DepthView => &DepthView,
        Builtin::DepthOnly => &DepthOnly,
        Builtin::DepthOnlySkinned => &DepthOnlySkinned,
        Builtin::DepthOnlyMasked => &DepthOnlyMasked { skinned: false },
        Builtin::DepthOnlyMaskedSkinned => &DepthOnlyMasked { skinned: true },
        Builtin::Debug | Builtin::DebugClustered => &Debug { skinned: false },
        Builtin::DebugSkinned | Builtin::DebugSkinnedClustered => &Debug { skinned: true },
        Builtin::Wire => &Wire { skinned: false },
        Builtin::WireSkinned => &Wire { skinned: true },
        Builtin::Skybox => &Skybox,
        // The lighting variants by their switches (the maps are branches on
        // uniforms here; the clustered ones read
        // the grid when the draw hands it over: Resources::grid).
        _ => {
            let v = program.variant().unwrap_or_default();
            debug_assert!(program.is_lighting(), "{program:?}");
            match (v.skinned, v.shadows) {
                (false, false) => &Lighting,
                (false, true) => &LightingShadows,
                (true, false) => &Skinned { shadows: false },
                (true, true) => &Skinned { shadows: true },
            }
        }
    }
}
