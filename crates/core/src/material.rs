//! How a surface looks: colour, shininess, textures and render states.

use std::path::PathBuf;
use std::sync::Arc;

pub use farol_gpu::texture::{Filter, Image2D, ImageRef, Pixels, Sampler, Wrap};

use glam::{Mat3, Vec4};

use crate::camera::Viewport;
use crate::device::{Cull, DrawParameters, MAX_TEXTURES, ProgramRef, RenderTarget, TextureBinding};
use crate::program::{Builtin, COLOR_SAMPLER};
use crate::shader::{Shader, ShaderHandle};
use crate::state::State;
use crate::uniforms::UniformId;

/// The texture unit the shipped programs sample the colour texture from.
pub const COLOR_TEXTURE_UNIT: i32 = COLOR_SAMPLER.unit as i32;

/// An image a material samples: a file named by path, pixels in memory, a
/// cube map's files or a render target (backends load and cache it).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum TextureSource {
    /// A 2D image file.
    Image(PathBuf),
    /// A 2D image already decoded in memory (a glTF file's embedded one).
    Pixels(Arc<Pixels>),
    /// A cube map: left, right, front, back, top, bottom (the course's order).
    CubeMap(Box<[PathBuf; 6]>),
    /// The colour a pass rendered into a [`RenderTarget`] (the course's
    /// Framebuffer's texture).
    Target(RenderTarget),
    /// The depth a pass rendered into a [`RenderTarget`] (a shadow map).
    TargetDepth(RenderTarget),
}

/// How a material's colour is combined with what is already drawn: the
/// course's `glBlendFunc` factors, applied alike to colour and alpha, on every
/// backend and in the reference.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum BlendMode {
    /// `(SRC_ALPHA, ONE_MINUS_SRC_ALPHA)`: `src·α + dst·(1 − α)` (the default).
    #[default]
    Alpha,
    /// `(SRC_ALPHA, ONE)`: `src·α + dst`.
    Add,
    /// `(ZERO, SRC_COLOR)`: `dst·src`.
    Mul,
}

impl From<BlendMode> for crate::device::Blend {
    fn from(mode: BlendMode) -> Self {
        match mode {
            BlendMode::Alpha => Self::Alpha,
            BlendMode::Add => Self::Add,
            BlendMode::Mul => Self::Multiply,
        }
    }
}

/// A material: colour, shininess, textures and render states, and optionally
/// a shader of its own.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    color: Vec4,
    shininess: u8,
    texture: Option<TextureSource>,
    /// Whether the colour texture's file has an alpha channel (read from its
    /// header when the texture is set).
    texture_alpha: bool,
    normal_texture: Option<Image2D>,
    sampler: Sampler,
    normal_sampler: Sampler,
    normal_scale: f32,
    reflect_texture: Option<TextureSource>,
    refract_texture: Option<TextureSource>,
    refract_coef: f32,
    alpha_cutoff: Option<f32>,
    blend: BlendMode,
    culling: bool,
    depth_write: bool,
    lighting: bool,
    program: Option<Builtin>,
    shader: Option<ShaderHandle>,
}

impl Default for Material {
    fn default() -> Self {
        Self {
            color: Vec4::ONE,
            shininess: 0,
            texture: None,
            texture_alpha: false,
            normal_texture: None,
            sampler: Sampler::COURSE,
            normal_sampler: Sampler::COURSE,
            normal_scale: 1.0,
            reflect_texture: None,
            refract_texture: None,
            refract_coef: 1.0,
            alpha_cutoff: None,
            blend: BlendMode::Alpha,
            culling: true,
            depth_write: true,
            lighting: true,
            program: None,
            shader: None,
        }
    }
}

impl Material {
    /// White, shininess 0, untextured, alpha blending, culling, depth writes
    /// and lighting on.
    pub fn new() -> Self {
        Self::default()
    }

    /// A material of a given colour (RGBA), otherwise default.
    pub fn with_color(color: Vec4) -> Self {
        Self {
            color,
            ..Self::default()
        }
    }

    /// Diffuse colour (RGBA).
    pub fn color(&self) -> Vec4 {
        self.color
    }
    /// Sets the diffuse colour.
    pub fn set_color(&mut self, color: Vec4) {
        self.color = color;
    }
    /// Specular exponent 0..255; 0 disables the highlight.
    pub fn shininess(&self) -> u8 {
        self.shininess
    }
    /// Sets the specular exponent.
    pub fn set_shininess(&mut self, shininess: u8) {
        self.shininess = shininess;
    }
    /// The colour texture, multiplied with the colour.
    pub fn texture(&self) -> Option<&TextureSource> {
        self.texture.as_ref()
    }
    /// The 2D image the colour texture is, if it is one (not a cube map or
    /// a render target).
    pub fn image(&self) -> Option<ImageRef<'_>> {
        match &self.texture {
            Some(TextureSource::Image(path)) => Some(ImageRef::File(path)),
            Some(TextureSource::Pixels(p)) => Some(ImageRef::Pixels(p)),
            _ => None,
        }
    }
    /// Sets or clears the colour texture. A 2D image's header is read to
    /// learn whether it has an alpha channel ([`Material::is_transparent`]).
    pub fn set_texture(&mut self, texture: Option<TextureSource>) {
        self.texture = texture;
        self.texture_alpha = self.image().is_some_and(ImageRef::has_alpha);
    }

    /// Whether parts with this material are drawn after the opaque ones,
    /// back to front: because of what they draw — a colour with alpha below
    /// 1, a texture with an alpha channel, or no depth writes — and not
    /// because of the blend mode alone (every material blends, alpha by
    /// default, as in the course).
    /// A depth-only material draws no colour, so it is never transparent.
    #[inline]
    pub fn is_transparent(&self) -> bool {
        self.program != Some(Builtin::DepthOnly)
            && (self.alpha_cutoff.is_none() && (self.color.w < 1.0 || self.texture_alpha)
                || !self.depth_write)
    }
    /// The normal map: a 2D image whose texels `rgb` are tangent-space
    /// normals `2·rgb − 1` (Practice 7; see [`crate::lighting::normal_mapped`]).
    pub fn normal_texture(&self) -> Option<&Image2D> {
        self.normal_texture.as_ref()
    }
    /// Sets or clears the normal map: a file (`Some(path.into())`) or pixels.
    pub fn set_normal_texture(&mut self, image: Option<Image2D>) {
        self.normal_texture = image;
    }
    /// How the colour texture is sampled when it is a 2D image (wrap modes
    /// and filters; [`Sampler::COURSE`] by default). Render targets and
    /// cube maps keep their own.
    pub fn sampler(&self) -> Sampler {
        self.sampler
    }
    /// Sets how the colour texture is sampled.
    pub fn set_sampler(&mut self, sampler: Sampler) {
        self.sampler = sampler;
    }
    /// How far the normal map bends the normal: its `x` and `y` times this
    /// (glTF's `normalTexture.scale`; 1, the course's maps, by default).
    pub fn normal_scale(&self) -> f32 {
        self.normal_scale
    }
    /// Sets the normal map's scale.
    pub fn set_normal_scale(&mut self, scale: f32) {
        self.normal_scale = scale;
    }
    /// How the normal map is sampled ([`Sampler::COURSE`] by default).
    pub fn normal_sampler(&self) -> Sampler {
        self.normal_sampler
    }
    /// Sets how the normal map is sampled.
    pub fn set_normal_sampler(&mut self, sampler: Sampler) {
        self.normal_sampler = sampler;
    }
    /// The reflection cube map (Practice 7), looked up by the reflected
    /// view direction in world space.
    pub fn reflect_texture(&self) -> Option<&TextureSource> {
        self.reflect_texture.as_ref()
    }
    /// Sets or clears the reflection cube map.
    pub fn set_reflect_texture(&mut self, texture: Option<TextureSource>) {
        self.reflect_texture = texture;
    }
    /// The refraction cube map (Practice 7), looked up by the refracted
    /// view direction in world space.
    pub fn refract_texture(&self) -> Option<&TextureSource> {
        self.refract_texture.as_ref()
    }
    /// Sets or clears the refraction cube map.
    pub fn set_refract_texture(&mut self, texture: Option<TextureSource>) {
        self.refract_texture = texture;
    }
    /// Refraction coefficient (ratio of indices of refraction; default 1).
    pub fn refract_coef(&self) -> f32 {
        self.refract_coef
    }
    /// Sets the refraction coefficient.
    pub fn set_refract_coef(&mut self, coef: f32) {
        self.refract_coef = coef;
    }
    /// glTF's alpha mask: fragments whose base alpha (colour × texture) is
    /// below it are discarded, the rest drawn opaque. `None` (the course's
    /// materials): no mask.
    pub fn alpha_cutoff(&self) -> Option<f32> {
        self.alpha_cutoff
    }
    /// Sets or clears the alpha mask ([`Material::alpha_cutoff`]). A
    /// masked material is opaque: drawn with the opaque parts.
    pub fn set_alpha_cutoff(&mut self, cutoff: Option<f32>) {
        self.alpha_cutoff = cutoff.filter(|c| c.is_finite());
    }
    /// Blend mode.
    pub fn blend(&self) -> BlendMode {
        self.blend
    }
    /// Sets the blend mode.
    pub fn set_blend(&mut self, blend: BlendMode) {
        self.blend = blend;
    }
    /// Whether back faces are culled.
    pub fn culling(&self) -> bool {
        self.culling
    }
    /// Enables or disables back-face culling.
    pub fn set_culling(&mut self, culling: bool) {
        self.culling = culling;
    }
    /// Whether the material writes depth.
    pub fn depth_write(&self) -> bool {
        self.depth_write
    }
    /// Enables or disables depth writes.
    pub fn set_depth_write(&mut self, depth_write: bool) {
        self.depth_write = depth_write;
    }
    /// Whether the material is lit (the default). Unlit, it shows its colour
    /// times its texture, as the formula without lights gives.
    pub fn lighting(&self) -> bool {
        self.lighting
    }
    /// Turns lighting on or off.
    pub fn set_lighting(&mut self, lighting: bool) {
        self.lighting = lighting;
    }
    /// The built-in program chosen for this material, if one was
    /// ([`Material::program`]).
    pub fn builtin_program(&self) -> Option<Builtin> {
        self.program
    }
    /// Chooses a built-in program (`None`: lighting or unlit, by
    /// [`Material::lighting`]).
    pub fn set_builtin_program(&mut self, program: Option<Builtin>) {
        self.program = program;
    }
    /// The program this material draws with, decided here for every device:
    /// its own shader, else the state's default shader, else the built-in
    /// program it chose, else [`Builtin::Lighting`] when lit and
    /// [`Builtin::Unlit`] when not.
    ///
    /// The lighting program is [`Builtin::LightingMaps`] for a material with
    /// a normal map, a reflection or refraction cube map or a cube-map colour
    /// texture ([`Material::uses_maps`]), [`Builtin::Lighting`] otherwise,
    /// each with the course's loop ([`Builtin::LightingCourse`], …) when no
    /// light of the frame has a range or a cone ([`State::shaped_lights`]);
    /// in a frame with a shadow map ([`State::shadow`], [`State::point_shadow`]) the variant with it
    /// ([`Builtin::LightingShadows`], [`Builtin::LightingMapsShadows`]); in a
    /// pass with the light buffer ([`State::grid`]), the clustered variant
    /// ([`Builtin::LightingClustered`] with the shadow maps,
    /// [`Builtin::LightingClusteredNoShadows`] without, …).
    pub fn program(&self, state: &State) -> ProgramRef {
        let shadows = state.shadow.is_some() || state.point_shadow.is_some();
        // The range window and the cone only where a light needs them (the
        // light buffer's variants always have them: Builtin::of_variant).
        let mut lighting = Builtin::lighting(self.uses_maps(), shadows, state.shaped_lights());
        if state.grid.active() {
            lighting = lighting.clustered_variant();
        }
        match (self.shader_or_default(state), self.program) {
            (Some(handle), _) => ProgramRef::Custom(handle),
            (None, Some(b)) if b.maps().is_some() => ProgramRef::Builtin(lighting),
            (None, Some(builtin)) => ProgramRef::Builtin(builtin),
            (None, None) if self.lighting => ProgramRef::Builtin(lighting),
            (None, None) => ProgramRef::Builtin(Builtin::Unlit),
        }
    }

    /// Whether the material uses Practice 7's maps: a normal map, a
    /// reflection or refraction cube map, or a cube-map colour texture.
    pub fn uses_maps(&self) -> bool {
        self.normal_texture.is_some()
            || self.reflect_texture.is_some()
            || self.refract_texture.is_some()
            || matches!(self.texture, Some(TextureSource::CubeMap(_)))
    }
    /// The states this material draws with over `viewport`: `LESS` depth
    /// test, its depth writes, its culling (back faces), its blend mode, and
    /// colour writes unless its program is depth only.
    pub fn draw_parameters(&self, viewport: Viewport, program: ProgramRef) -> DrawParameters {
        DrawParameters {
            depth_write: self.depth_write,
            cull: if self.culling { Cull::Back } else { Cull::None },
            blend: self.blend.into(),
            // The program's interface says whether it writes colour; a
            // user's program's is the device's, which the frame reads
            // (`World::draw`).
            color_write: match program {
                ProgramRef::Builtin(b) => b.interface().writes_color,
                ProgramRef::Custom(_) => true,
            },
            ..DrawParameters::new(viewport)
        }
    }
    /// What each texture unit reads, the course's material slots: unit 0
    /// the colour texture (a 2D image, a render target's colour or depth, or
    /// a cube map), 1 the normal map, 2 the reflection texture, 3 the
    /// refraction texture, and 4 the colour texture again when it is a cube
    /// map (the shipped programs sample a cube-map colour there, as a unit
    /// has one sampler type; a user's program may read it on unit 0); units
    /// 5 and 6 are the frame's shadow maps, left empty here. A program reads the units
    /// it has samplers on.
    pub fn textures(&self) -> [TextureBinding<'_>; MAX_TEXTURES] {
        fn binding(t: Option<&TextureSource>, sampler: Sampler) -> TextureBinding<'_> {
            match t {
                Some(TextureSource::Image(path)) => {
                    TextureBinding::Image(ImageRef::File(path), sampler)
                }
                Some(TextureSource::Pixels(p)) => {
                    TextureBinding::Image(ImageRef::Pixels(p), sampler)
                }
                Some(TextureSource::Target(target)) => TextureBinding::Target(*target),
                Some(TextureSource::TargetDepth(target)) => TextureBinding::TargetDepth(*target),
                Some(TextureSource::CubeMap(faces)) => TextureBinding::Cube(faces),
                None => TextureBinding::None,
            }
        }
        [
            binding(self.texture.as_ref(), self.sampler),
            self.normal_texture
                .as_ref()
                .map_or(TextureBinding::None, |n| {
                    TextureBinding::Image(n.as_ref(), self.normal_sampler)
                }),
            binding(self.reflect_texture.as_ref(), Sampler::COURSE),
            binding(self.refract_texture.as_ref(), Sampler::COURSE),
            match &self.texture {
                Some(TextureSource::CubeMap(faces)) => TextureBinding::Cube(faces),
                _ => TextureBinding::None,
            },
            // The shadow maps' units: the frame's, not the material's
            // (`World::draw` binds them for the lighting program's shadow variants).
            TextureBinding::None,
            TextureBinding::None,
        ]
    }
    /// The material's own shader, if any.
    pub fn shader(&self) -> Option<ShaderHandle> {
        self.shader
    }
    /// Sets or clears the material's own shader.
    pub fn set_shader(&mut self, shader: Option<ShaderHandle>) {
        self.shader = shader;
    }
    /// The shader to draw with: the material's own, else the state's default
    /// (`None`: the backend's built-in lighting shader).
    pub fn shader_or_default(&self, state: &State) -> Option<ShaderHandle> {
        self.shader.or(state.default_shader)
    }

    /// Writes every uniform of the lighting contract for one draw: the
    /// state's frame uniforms ([`State::prepare_frame`]: `ambient`, each
    /// light), this material's ([`Material::prepare_material`], `numLights`
    /// among them) and the draw's matrices ([`Material::prepare_draw`]).
    pub fn prepare<S: Shader + ?Sized>(&self, state: &State, shader: &mut S) {
        state.prepare_frame(shader);
        self.prepare_material(state, shader);
        Self::prepare_draw(state, shader);
    }

    /// Writes the uniforms this material decides: `numLights` (the state's
    /// light count, 0 for an unlit material: the formula then gives the base
    /// colour), `materialColor`, `shininess`, `useTexture` (1 for a 2D
    /// image or a render target's colour, 2 for a cube map),
    /// `useNormalTexture`, `useReflectTexture`, `useRefractTexture` (1 for
    /// a normal map, a reflection or a refraction cube map) and
    /// `refractCoef`. (Sampler units are the program interface's, set by the
    /// device when it makes the program.)
    pub fn prepare_material<S: Shader + ?Sized>(&self, state: &State, shader: &mut S) {
        let lights = if self.lighting {
            state.lights.len().min(crate::uniforms::MAX_LIGHTS)
        } else {
            0
        };
        let textured = match self.texture {
            Some(TextureSource::Image(_) | TextureSource::Pixels(_) | TextureSource::Target(_)) => {
                1
            }
            Some(TextureSource::CubeMap(_)) => 2,
            _ => 0,
        };
        let cube =
            |t: &Option<TextureSource>| i32::from(matches!(t, Some(TextureSource::CubeMap(_))));
        shader.write_int(UniformId::NUM_LIGHTS, lights as i32);
        shader.write_vec4(UniformId::MATERIAL_COLOR, self.color);
        shader.write_float(UniformId::SHININESS, f32::from(self.shininess));
        shader.write_int(UniformId::USE_TEXTURE, textured);
        shader.write_int(
            UniformId::USE_NORMAL_TEXTURE,
            i32::from(self.normal_texture.is_some()),
        );
        shader.write_int(UniformId::USE_REFLECT_TEXTURE, cube(&self.reflect_texture));
        shader.write_int(UniformId::USE_REFRACT_TEXTURE, cube(&self.refract_texture));
        shader.write_float(UniformId::REFRACT_COEF, self.refract_coef);
        shader.write_float(UniformId::ALPHA_CUTOFF, self.alpha_cutoff.unwrap_or(-1.0));
        shader.write_float(UniformId::NORMAL_SCALE, self.normal_scale);
    }

    /// Writes the uniforms that change with every draw: `mvp`, `modelView`,
    /// `normalMatrix` (transpose of the inverse of modelView), and
    /// `animMatrices[i]` for each of the state's bone matrices.
    #[inline]
    pub fn prepare_draw<S: Shader + ?Sized>(state: &State, shader: &mut S) {
        let model_view = state.view * state.model;
        let mvp = state.projection * model_view;
        shader.write_draw_matrices(&mvp, &model_view, &normal_matrix(&model_view));
        for (bone, m) in state
            .bone_matrices
            .iter()
            .take(crate::uniforms::MAX_BONES)
            .enumerate()
        {
            shader.write_mat4(UniformId::anim_matrix(bone), m);
        }
    }
}

/// `transpose(inverse(modelView))`, as the 3×3 that transforms normals.
#[inline]
pub fn normal_matrix(model_view: &glam::Mat4) -> Mat3 {
    Mat3::from_mat4(*model_view).inverse().transpose()
}

#[cfg(test)]
mod tests {
    use glam::{Mat4, Quat, Vec3};

    use super::*;

    #[test]
    fn the_program_and_states_are_the_materials_to_decide() {
        let state = State::default();
        let mut m = Material::with_color(Vec4::new(1.0, 1.0, 1.0, 0.5));
        // The course's lights (none here): the course's loop.
        assert_eq!(
            m.program(&state),
            ProgramRef::Builtin(Builtin::LightingCourse)
        );
        // A spot light, or a ranged one, among them: the shaped variant.
        let spot = crate::state::ActiveLight {
            light: crate::light::Light::spot(Vec3::Y, Vec3::ONE, 0.0, 10.0, 20.0).unwrap(),
            position: Vec3::ZERO,
        };
        let point = crate::state::ActiveLight {
            light: crate::light::Light::point(Vec3::ONE, 0.1),
            position: Vec3::ONE,
        };
        let mut shaped = State {
            lights: vec![point, spot],
            ..State::default()
        };
        assert_eq!(m.program(&shaped), ProgramRef::Builtin(Builtin::Lighting));
        shaped.lights.truncate(1);
        assert_eq!(
            m.program(&shaped),
            ProgramRef::Builtin(Builtin::LightingCourse)
        );
        shaped.lights[0].light = point.light.with_range(3.0).unwrap();
        m.set_normal_texture(Some("n.png".into()));
        assert_eq!(
            m.program(&shaped),
            ProgramRef::Builtin(Builtin::LightingMaps)
        );
        assert_eq!(
            m.program(&state),
            ProgramRef::Builtin(Builtin::LightingMapsCourse)
        );
        let shadowed = State {
            shadow: Some(crate::shadow::ShadowFrame {
                map: crate::device::RenderTarget::with_attachments(8, 8, false, true),
                world_to_map: Mat4::IDENTITY,
                light: 0,
                settings: crate::shadow::ShadowSettings::default(),
            }),
            ..State::default()
        };
        assert_eq!(
            m.program(&shadowed),
            ProgramRef::Builtin(Builtin::LightingMapsShadowsCourse)
        );
        m.set_normal_texture(None);
        assert_eq!(
            m.program(&shadowed),
            ProgramRef::Builtin(Builtin::LightingShadowsCourse)
        );
        m.set_lighting(false);
        assert_eq!(m.program(&shadowed), ProgramRef::Builtin(Builtin::Unlit));
        assert_eq!(m.program(&state), ProgramRef::Builtin(Builtin::Unlit));
        assert!(m.is_transparent());
        m.set_builtin_program(Some(Builtin::DepthOnly));
        assert_eq!(m.program(&state), ProgramRef::Builtin(Builtin::DepthOnly));
        // Depth only draws no colour: never among the transparent parts.
        assert!(!m.is_transparent());
        let p = m.draw_parameters(Viewport::full(4, 4), m.program(&state));
        assert!(!p.color_write && p.depth_write);
        m.set_shader(Some(ShaderHandle(3)));
        assert_eq!(m.program(&state), ProgramRef::Custom(ShaderHandle(3)));
        m.set_culling(false);
        m.set_blend(crate::material::BlendMode::Add);
        let p = m.draw_parameters(Viewport::full(4, 4), m.program(&state));
        assert_eq!(
            (p.cull, p.blend, p.color_write),
            (Cull::None, crate::device::Blend::Add, true)
        );
        assert_eq!(p.depth_test, crate::device::DepthTest::Less);
    }

    #[test]
    fn normal_matrix_keeps_normals_perpendicular_under_non_uniform_scale() {
        let model = Mat4::from_scale_rotation_translation(
            Vec3::new(4.0, 1.0, 0.5),
            Quat::from_rotation_y(0.7),
            Vec3::new(1.0, 2.0, 3.0),
        );
        let view = Mat4::from_rotation_x(-0.3) * Mat4::from_translation(Vec3::new(0.0, 0.0, -5.0));
        let mv = view * model;
        let nm = normal_matrix(&mv);
        // A plane through the origin with normal n contains tangents t with t·n = 0.
        let n = Vec3::new(1.0, 1.0, 0.0).normalize();
        for t in [Vec3::new(1.0, -1.0, 0.0), Vec3::Z] {
            let t_eye = mv.transform_vector3(t);
            assert!((nm * n).dot(t_eye).abs() < 1e-5);
            // The naive modelView upper 3×3 does not keep it perpendicular.
            if t.z == 0.0 {
                assert!((Mat3::from_mat4(mv) * n).dot(t_eye).abs() > 0.1);
            }
        }
    }
}
