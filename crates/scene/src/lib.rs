#![doc = include_str!("../../../docs/scene-files.md")]

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use farol_core::entity::orbit;
use farol_core::glam::Vec3;
use farol_core::{BlendMode, Buffer, Camera, Entity, Light, Mesh, Transform, Viewport, World};
use serde::{Deserialize, Serialize};

/// Why a scene could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The scene file could not be read.
    ///
    /// The cause is part of the message and not also a `source()`, so that a
    /// chain printer (`anyhow`'s `{:#}`) says it once.
    #[error("{}: cannot read the file: {cause}", file.display())]
    Io {
        /// The scene file.
        file: PathBuf,
        /// Why.
        cause: std::io::Error,
    },
    /// The TOML is malformed, has an unknown key, or a value of the wrong type.
    #[error("{}{}: {message}", file.display(), position.map_or_else(String::new, |(l, c)| format!(":{l}:{c}")))]
    Toml {
        /// The scene file.
        file: PathBuf,
        /// Line and column (from 1) where toml found the problem, if it says.
        position: Option<(usize, usize)>,
        /// toml's message (it names the key).
        message: String,
    },
    /// A value is out of its range.
    #[error("{}: {key}: {problem}", file.display())]
    Invalid {
        /// The scene file.
        file: PathBuf,
        /// The key at fault.
        key: String,
        /// What is wrong.
        problem: String,
    },
    /// The scene could not be written as TOML.
    #[error("{}: cannot write the scene: {message}", file.display())]
    Write {
        /// The scene file.
        file: PathBuf,
        /// Why.
        message: String,
    },
    /// A mesh did not load. (The loader's error is part of the message, not
    /// a `source()`: see [`SceneError::Io`].)
    #[error("{}: model {index}: {cause}", file.display())]
    Mesh {
        /// The scene file.
        file: PathBuf,
        /// Which `[[model]]`, from 0.
        index: usize,
        /// The loader's error.
        cause: farol_mesh_xml::LoadError,
    },
    /// A glTF mesh did not load.
    #[error("{}: model {index}: {cause}", file.display())]
    Gltf {
        /// The scene file.
        file: PathBuf,
        /// Which `[[model]]`, from 0.
        index: usize,
        /// The importer's error (boxed: it is large).
        cause: Box<farol_gltf::GltfError>,
    },
}

fn default_size() -> [u32; 2] {
    [800, 600]
}
fn default_fov() -> f32 {
    60.0
}
fn default_near() -> f32 {
    0.01
}
fn default_far() -> f32 {
    100.0
}
fn one3() -> [f32; 3] {
    [1.0; 3]
}

/// `[render]`: image size and clear colour.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RenderSection {
    /// Width and height in pixels.
    #[serde(default = "default_size")]
    pub size: [u32; 2],
    /// Clear colour (RGB).
    #[serde(default)]
    pub clear: [f32; 3],
}

impl Default for RenderSection {
    fn default() -> Self {
        Self {
            size: default_size(),
            clear: [0.0; 3],
        }
    }
}

/// `[camera]`: where it is and how it looks.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSection {
    /// Position.
    #[serde(default)]
    pub position: [f32; 3],
    /// Orientation, degrees, X then Y then Z (glm's `quat(vec3)`).
    pub euler: Option<[f32; 3]>,
    /// A point to look at (up is +Y); instead of `euler`.
    pub look_at: Option<[f32; 3]>,
    /// Frame the models: the camera keeps its orientation and backs away from
    /// the centre of the models' bounds until their bounding sphere fits the
    /// view (with a 10 % margin); `position` is then not given.
    #[serde(default)]
    pub fit: bool,
    /// Vertical field of view in degrees.
    #[serde(default = "default_fov")]
    pub fov_y: f32,
    /// Near plane.
    #[serde(default = "default_near")]
    pub near: f32,
    /// Far plane.
    #[serde(default = "default_far")]
    pub far: f32,
    /// An orbit the camera makes, turning with it (it keeps looking at the
    /// same point of the axis).
    pub orbit: Option<OrbitSection>,
}

/// A scene without `[camera]` gets this one: looking down −Z from wherever
/// frames the models (`fit = true`), 60°, near 0.01, far 100.
impl Default for CameraSection {
    fn default() -> Self {
        Self {
            position: [0.0; 3],
            euler: None,
            look_at: None,
            fit: true,
            fov_y: default_fov(),
            near: default_near(),
            far: default_far(),
            orbit: None,
        }
    }
}

/// `[world]`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct WorldSection {
    /// Ambient colour.
    #[serde(default)]
    pub ambient: [f32; 3],
    /// The emitters' seed: emitter `i` draws from `seed + i` unless it
    /// gives its own (`farol render --seed` replaces it).
    #[serde(default)]
    pub seed: u64,
    /// Fixed simulation steps a second.
    #[serde(default = "default_step_rate")]
    pub step_rate: u32,
    /// Practice 8: the shadow map from the first directional light.
    #[serde(default)]
    pub shadows: bool,
    /// The depth camera's box: `[left, right, bottom, top, near, far]`
    /// (default the course's `[-10, 10, -10, 10, 1, 100]`).
    pub depth_ortho: Option<[f32; 6]>,
    /// The constant depth bias (default the course's 0.0009).
    pub shadow_bias: Option<f32>,
    /// The slope-scaled bias, per unit of `tan θ` (default 0).
    pub shadow_slope_bias: Option<f32>,
    /// The PCF radius in texels (default 0: one tap; 1: 3 × 3).
    pub shadow_pcf: Option<u32>,
    /// The shadow map's side (default 1024), and each cube face's.
    pub shadow_map_size: Option<u32>,
    /// Beyond the course: the first point light casts shadows too, through
    /// a cube of six depth faces.
    #[serde(default)]
    pub point_shadows: bool,
    /// The cube's `[near, far]` (default `[0.1, 50]`).
    pub point_shadow_range: Option<[f32; 2]>,
    /// The point light's bias, world units (default 0.05).
    pub point_shadow_bias: Option<f32>,
    /// Beyond the course: when the light buffer is used ("auto", the
    /// default: past `MAX_LIGHTS` lights; "always"; "never").
    pub clustering: Option<ClusteringSection>,
    /// The cluster grid's `[tiles across, tiles up, slices]` (default
    /// `[48, 28, 64]`; each 1 to 64).
    pub cluster_grid: Option<[u32; 3]>,
}

/// `[world] clustering`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ClusteringSection {
    /// Past `MAX_LIGHTS` lights.
    Auto,
    /// Always.
    Always,
    /// Never: the course's lights[] only.
    Never,
}

impl Default for WorldSection {
    fn default() -> Self {
        Self {
            ambient: [0.0; 3],
            seed: 0,
            step_rate: default_step_rate(),
            shadows: false,
            depth_ortho: None,
            shadow_bias: None,
            shadow_slope_bias: None,
            shadow_pcf: None,
            shadow_map_size: None,
            point_shadows: false,
            point_shadow_range: None,
            point_shadow_bias: None,
            clustering: None,
            cluster_grid: None,
        }
    }
}

impl WorldSection {
    /// The shadow settings it gives, the course's where it is silent.
    pub fn shadow_settings(&self) -> farol_core::ShadowSettings {
        let d = farol_core::ShadowSettings::default();
        let [point_near, point_far] = self
            .point_shadow_range
            .unwrap_or([d.point_near, d.point_far]);
        farol_core::ShadowSettings {
            bias: self.shadow_bias.unwrap_or(d.bias),
            slope_bias: self.shadow_slope_bias.unwrap_or(d.slope_bias),
            pcf: self.shadow_pcf.unwrap_or(d.pcf),
            size: self.shadow_map_size.unwrap_or(d.size),
            point_shadows: self.point_shadows,
            point_near,
            point_far,
            point_bias: self.point_shadow_bias.unwrap_or(d.point_bias),
        }
    }

    /// Its depth box, checked ([`farol_core::DepthOrtho::new`]).
    pub fn depth_ortho(&self) -> Result<farol_core::DepthOrtho, farol_core::ShadowError> {
        match self.depth_ortho {
            Some([l, r, b, t, n, f]) => farol_core::DepthOrtho::new(l, r, b, t, n, f),
            None => Ok(farol_core::DepthOrtho::default()),
        }
    }
}

fn default_step_rate() -> u32 {
    farol_core::world::DEFAULT_STEP_RATE
}

/// The `material` of a `[[billboard]]` or an `[[emitter]]`: the course's
/// material and its states, every key optional (the defaults are
/// [`farol_core::Material::new`]'s).
#[derive(Debug, Clone, PartialEq, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSection {
    /// The colour image, relative to the scene file.
    pub texture: Option<PathBuf>,
    /// Colour (RGBA).
    pub color: Option<[f32; 4]>,
    /// Shininess, 0..255.
    pub shininess: Option<u16>,
    /// Blend mode.
    pub blend: Option<BlendSection>,
    /// Back-face culling.
    pub culling: Option<bool>,
    /// Depth writes.
    pub depth_write: Option<bool>,
    /// Lighting (false: colour × texture).
    pub lighting: Option<bool>,
}

impl MaterialSection {
    /// The material, its texture resolved against `base_dir`: the fields
    /// set as a mesh file's `<material>` sets them
    /// ([`farol_mesh_xml::MaterialElement::apply_to`]).
    pub fn material(&self, base_dir: &Path) -> farol_core::Material {
        let mut m = farol_mesh_xml::MaterialElement {
            color: self.color,
            // Validated to 0..=255 when the file is parsed.
            shininess: self.shininess.map(|s| s as u8),
            blend: self.blend.map(BlendMode::from),
            culling: self.culling,
            depth_write: self.depth_write,
            lighting: self.lighting,
            ..Default::default()
        }
        .to_material(base_dir);
        if let Some(t) = &self.texture {
            m.set_texture(Some(farol_core::TextureSource::Image(base_dir.join(t))));
        }
        m
    }
}

/// One `[[billboard]]`: the course's Billboard.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BillboardSection {
    /// Position.
    #[serde(default)]
    pub position: [f32; 3],
    /// Size in world units (default: the texture's size in pixels, or 1 × 1).
    pub size: Option<[f32; 2]>,
    /// Degrees about the view axis.
    #[serde(default)]
    pub spin: f32,
    /// Scale (x and y times the size).
    #[serde(default = "one3")]
    pub scale: [f32; 3],
    /// Its material.
    #[serde(default)]
    pub material: MaterialSection,
}

/// One `[[emitter]]`: the course's Emitter. Each range is `[min, max]`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct EmitterSection {
    /// Where particles start.
    #[serde(default)]
    pub position: [f32; 3],
    /// The particles' material.
    #[serde(default)]
    pub material: MaterialSection,
    /// Particles fade with the life they have left.
    #[serde(default = "yes")]
    pub autofade: bool,
    /// Emitting from the start.
    #[serde(default = "yes")]
    pub emitting: bool,
    /// Particles a second.
    pub rate: Option<[f32; 2]>,
    /// Initial velocity, per component.
    pub velocity: Option<[[f32; 3]; 2]>,
    /// Degrees a second.
    pub spin_velocity: Option<[f32; 2]>,
    /// Times the texture's size in pixels.
    pub scale: Option<[f32; 2]>,
    /// Seconds.
    pub lifetime: Option<[f32; 2]>,
    /// Colour (RGBA), per component.
    pub color: Option<[[f32; 4]; 2]>,
    /// This emitter's own seed (default: the world's seed + its index).
    pub seed: Option<u64>,
}

fn yes() -> bool {
    true
}

impl EmitterSection {
    /// The emitter its keys describe (seeded by the caller).
    pub fn emitter(
        &self,
        base_dir: &Path,
    ) -> Result<farol_core::Emitter, (String, farol_core::EmitterError)> {
        use farol_core::glam::{Vec3, Vec4};
        let mut e = farol_core::Emitter::new(self.material.material(base_dir), self.autofade);
        e.emit(self.emitting);
        fn key(
            k: &'static str,
        ) -> impl Fn(farol_core::EmitterError) -> (String, farol_core::EmitterError) {
            move |err| (k.to_owned(), err)
        }
        if let Some([lo, hi]) = self.rate {
            e.set_rate(lo, hi).map_err(key("rate"))?;
        }
        if let Some([lo, hi]) = self.velocity {
            e.set_velocity(Vec3::from_array(lo), Vec3::from_array(hi))
                .map_err(key("velocity"))?;
        }
        if let Some([lo, hi]) = self.spin_velocity {
            e.set_spin_velocity(lo, hi).map_err(key("spin_velocity"))?;
        }
        if let Some([lo, hi]) = self.scale {
            e.set_scale(lo, hi).map_err(key("scale"))?;
        }
        if let Some([lo, hi]) = self.lifetime {
            e.set_lifetime(lo, hi).map_err(key("lifetime"))?;
        }
        if let Some([lo, hi]) = self.color {
            e.set_color(Vec4::from_array(lo), Vec4::from_array(hi))
                .map_err(key("color"))?;
        }
        Ok(e)
    }
}

/// One `[[model]]`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSection {
    /// The mesh file, relative to the scene file: the course's `.msh.xml`,
    /// or glTF (`.gltf`, `.glb`).
    pub mesh: PathBuf,
    /// For a glTF mesh, the file's scene or node to draw: a name, or
    /// `scenes[i]` / `nodes[i]` (default: the file's default scene).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub part: Option<String>,
    /// For a glTF mesh, the animation its skeleton plays: a name, or its
    /// index (default: the file's first).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub animation: Option<String>,
    /// Position.
    #[serde(default)]
    pub position: [f32; 3],
    /// Orientation, degrees, X then Y then Z.
    #[serde(default)]
    pub euler: [f32; 3],
    /// Scale.
    #[serde(default = "one3")]
    pub scale: [f32; 3],
    /// Overrides every buffer's material colour.
    pub color: Option<[f32; 4]>,
    /// Overrides every buffer's shininess (0..255).
    pub shininess: Option<u16>,
    /// Overrides every buffer's blend mode.
    pub blend: Option<BlendSection>,
    /// Overrides every buffer's back-face culling.
    pub culling: Option<bool>,
    /// Overrides every buffer's depth writes.
    pub depth_write: Option<bool>,
    /// Overrides every buffer's lighting (false: colour × texture, unlit).
    pub lighting: Option<bool>,
    /// Draws every buffer with this built-in program (default: lighting, or
    /// unlit where lighting is off).
    pub program: Option<ProgramSection>,
    /// Overrides every buffer's colour texture: one image, or six for a
    /// cube map (left, right, front, back, top, bottom), relative to the
    /// scene file.
    pub texture: Option<TextureKey>,
    /// Overrides every buffer's normal map (Practice 7); tangents are
    /// computed (MikkTSpace) where the mesh has none.
    pub normal_texture: Option<PathBuf>,
    /// Overrides every buffer's reflection cube map: six images.
    pub reflect_texture: Option<TextureKey>,
    /// Overrides every buffer's refraction cube map: six images.
    pub refract_texture: Option<TextureKey>,
    /// Overrides every buffer's refraction coefficient η (> 0).
    pub refract_coef: Option<f32>,
    /// Draws the model as the sky ([`farol_core::EntityKind::Skybox`]):
    /// first, centred on the camera, unlit, at the far plane.
    #[serde(default)]
    pub skybox: bool,
    /// Whether it draws into the shadow map (Practice 8; default true).
    #[serde(default = "yes")]
    pub cast_shadows: bool,
    /// Practice 9: whether its skeleton's animation plays (default false).
    #[serde(default)]
    pub animate: bool,
    /// Frames a second while it plays (default: the mesh's own rate, a
    /// glTF's in real time, else the course's 16).
    pub fps: Option<f32>,
    /// The animation frame it starts at (default 0).
    pub frame: Option<f32>,
}

/// A texture key: one image, or a list (six for a cube map).
#[derive(Debug, Clone, PartialEq, Eq, Hash, Deserialize, Serialize)]
#[serde(untagged)]
pub enum TextureKey {
    /// One 2D image.
    One(PathBuf),
    /// Several images: six make a cube map.
    List(Vec<PathBuf>),
}

impl TextureKey {
    /// The names as a mesh file's element would list them.
    fn names(&self) -> Vec<String> {
        match self {
            Self::One(p) => vec![p.display().to_string()],
            Self::List(l) => l.iter().map(|p| p.display().to_string()).collect(),
        }
    }
    /// How many images it names.
    fn len(&self) -> usize {
        match self {
            Self::One(_) => 1,
            Self::List(l) => l.len(),
        }
    }
}

/// A `program` key: the programs farol ships.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ProgramSection {
    /// Practice 5's lighting.
    Lighting,
    /// Colour × texture.
    Unlit,
    /// Depth only: writes depth, no colour (an invisible occluder).
    DepthOnly,
}

impl From<ProgramSection> for farol_core::Builtin {
    fn from(p: ProgramSection) -> Self {
        match p {
            ProgramSection::Lighting => Self::Lighting,
            ProgramSection::Unlit => Self::Unlit,
            ProgramSection::DepthOnly => Self::DepthOnly,
        }
    }
}

/// A `blend` key: the course's blend modes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum BlendSection {
    /// `(SRC_ALPHA, ONE_MINUS_SRC_ALPHA)`.
    Alpha,
    /// `(SRC_ALPHA, ONE)`.
    Add,
    /// `(ZERO, SRC_COLOR)`.
    Mul,
}

impl From<BlendSection> for BlendMode {
    fn from(b: BlendSection) -> Self {
        match b {
            BlendSection::Alpha => BlendMode::Alpha,
            BlendSection::Add => BlendMode::Add,
            BlendSection::Mul => BlendMode::Mul,
        }
    }
}

impl From<BlendMode> for BlendSection {
    fn from(b: BlendMode) -> Self {
        match b {
            BlendMode::Alpha => BlendSection::Alpha,
            BlendMode::Add => BlendSection::Add,
            BlendMode::Mul => BlendSection::Mul,
        }
    }
}

impl ModelSection {
    /// The material fields the model overrides, as the mesh file would give
    /// them: applied with [`farol_mesh_xml::MaterialElement::apply_to`].
    pub fn overrides(&self) -> farol_mesh_xml::MaterialElement {
        farol_mesh_xml::MaterialElement {
            color: self.color,
            // Validated to 0..=255 when the file is parsed.
            shininess: self.shininess.map(|s| s as u8),
            blend: self.blend.map(BlendMode::from),
            culling: self.culling,
            depth_write: self.depth_write,
            lighting: self.lighting,
            texture: self.texture.as_ref().map(TextureKey::names),
            normal_texture: self
                .normal_texture
                .as_ref()
                .map(|p| p.display().to_string()),
            reflect_texture: self.reflect_texture.as_ref().map(TextureKey::names),
            refract_texture: self.refract_texture.as_ref().map(TextureKey::names),
            refract_coef: self.refract_coef,
        }
    }
}

/// The kind of a `[[light]]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LightKindSection {
    /// A directional light (`direction` toward the light).
    Directional,
    /// A point light (`position`, `linear_attenuation`).
    Point,
    /// Beyond the course: a spot light (`position`, `direction` it shines
    /// along, `inner_angle`, `outer_angle`, `linear_attenuation`).
    Spot,
}

/// An orbit animation: about `axis` through `center`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct OrbitSection {
    /// A point on the axis.
    #[serde(default)]
    pub center: [f32; 3],
    /// The axis direction.
    pub axis: [f32; 3],
    /// Angular speed (right-hand rule).
    pub degrees_per_second: f32,
}

/// One `[[light]]`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LightSection {
    /// Directional, point or spot.
    pub kind: LightKindSection,
    /// Toward the light (directional); the way it shines (spot).
    pub direction: Option<[f32; 3]>,
    /// Position (point, spot).
    pub position: Option<[f32; 3]>,
    /// Colour.
    #[serde(default = "one3")]
    pub color: [f32; 3],
    /// Linear attenuation (point, spot).
    #[serde(default)]
    pub linear_attenuation: f32,
    /// Beyond the course: the distance where a point or spot light reaches
    /// 0 (`farol_core::lighting::range_window`; default none).
    pub range: Option<f32>,
    /// A spot's inner half-angle, degrees (default 15).
    pub inner_angle: Option<f32>,
    /// A spot's outer half-angle, degrees (default 30).
    pub outer_angle: Option<f32>,
    /// Optional orbit.
    pub orbit: Option<OrbitSection>,
}

impl LightSection {
    /// The light it describes and where it stands, checked
    /// ([`Light::check`]): the key and the problem when it fails.
    pub fn light(&self) -> Result<(Light, Vec3), (&'static str, String)> {
        let color = Vec3::from_array(self.color);
        let direction = Vec3::from_array(self.direction.unwrap_or([0.0, 0.0, 1.0]));
        let at = Vec3::from_array(self.position.unwrap_or_default());
        let mut light = match self.kind {
            // Kept, as the course's Light keeps it; the formula ignores it
            // on a directional light.
            LightKindSection::Directional => Light {
                linear_attenuation: self.linear_attenuation,
                ..Light::directional(direction, color)
            },
            LightKindSection::Point => Light::point(color, self.linear_attenuation),
            LightKindSection::Spot => Light {
                kind: farol_core::LightKind::Spot,
                direction,
                inner_angle: self.inner_angle.unwrap_or(15.0),
                outer_angle: self.outer_angle.unwrap_or(30.0),
                ..Light::point(color, self.linear_attenuation)
            },
        };
        light.range = self.range;
        light.check().map_err(|e| {
            let key = match e {
                farol_core::LightError::Range(_) => "range",
                farol_core::LightError::Angle(a) if Some(a) == self.inner_angle => "inner_angle",
                farol_core::LightError::Angle(_) | farol_core::LightError::Cone { .. } => {
                    "outer_angle"
                }
                farol_core::LightError::Direction(_) => "direction",
            };
            (key, e.to_string())
        })?;
        Ok((
            light,
            if self.kind == LightKindSection::Directional {
                Vec3::ZERO
            } else {
                at
            },
        ))
    }
}

/// A whole scene file.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// `[render]`.
    #[serde(default)]
    pub render: RenderSection,
    /// `[camera]`; without one, the camera frames the models ([`CameraSection::default`]).
    #[serde(default)]
    pub camera: CameraSection,
    /// `[world]`.
    #[serde(default)]
    pub world: WorldSection,
    /// `[[model]]`s.
    #[serde(default)]
    pub model: Vec<ModelSection>,
    /// `[[light]]`s.
    #[serde(default)]
    pub light: Vec<LightSection>,
    /// `[[billboard]]`s.
    #[serde(default)]
    pub billboard: Vec<BillboardSection>,
    /// `[[emitter]]`s.
    #[serde(default)]
    pub emitter: Vec<EmitterSection>,
}

/// The many-lights scene (`farol demo lights`, `farol bench --only
/// lights`) as scene-file text: a floor (the unit cube `cube`, flattened to
/// 8 × 8) with a 5 × 5 grid of bunnies (`bunny`; both paths as the file
/// would name them), `count` coloured point lights with ranges wandering
/// over it (each circling a centre of its own), a dim sun and ambient 0.05.
/// The ranges shrink as the count grows (`r = 6 / √count`, 0.6 to 2.5), so
/// that a point of the floor is reached by about the same number of lights
/// whatever the count; the colours dim as the overlap grows.
pub fn many_lights_text(count: usize, bunny: &str, cube: &str) -> String {
    use std::fmt::Write as _;
    let mut t = String::new();
    let _ = write!(
        t,
        "# {count} ranged lights over a floor of bunnies (farol_scene::many_lights_text).\n\
         [render]\nsize = [800, 600]\nclear = [0.02, 0.02, 0.04]\n\
         [camera]\nposition = [0.0, 5.5, 7.5]\nlook_at = [0.0, 0.0, 0.3]\nfov_y = 55.0\nnear = 0.1\nfar = 60.0\n\
         [world]\nambient = [0.05, 0.05, 0.05]\n\
         [[model]]\nmesh = \"{cube}\"\nposition = [0.0, -0.05, 0.0]\nscale = [4.0, 0.05, 4.0]\ncolor = [0.8, 0.8, 0.8, 1.0]\nshininess = 16\n"
    );
    for i in 0..25 {
        let (x, z) = ((i % 5) as f32 * 1.6 - 3.2, (i / 5) as f32 * 1.6 - 3.2);
        let _ = write!(
            t,
            "[[model]]\nmesh = \"{bunny}\"\nposition = [{x:.3}, 0.43, {z:.3}]\neuler = [0.0, {:.1}, 0.0]\nscale = [6.0, 6.0, 6.0]\n",
            (i * 47 % 360) as f32
        );
    }
    let range = (6.0 / (count.max(1) as f32).sqrt()).clamp(0.6, 2.5);
    let overlap = count as f32 * std::f32::consts::PI * range * range / 64.0;
    let brightness = (2.5 / overlap.max(1.0)).min(0.9);
    for i in 0..count {
        // A golden-angle spiral over the floor, at heights 0.2 to 1.2.
        let f = (i as f32 + 0.5) / count.max(1) as f32;
        let a = i as f32 * 2.399_963;
        let (x, z) = (3.9 * f.sqrt() * a.cos(), 3.9 * f.sqrt() * a.sin());
        let y = 0.2 + (i * 37 % 11) as f32 / 10.0;
        let hue = i as f32 * 0.618_034 * std::f32::consts::TAU;
        let c = [0.0f32, 2.1, 4.2].map(|o| brightness * (0.5 + 0.5 * (hue + o).cos()));
        let speed = 20.0 + (i * 13 % 40) as f32;
        let _ = write!(
            t,
            "[[light]]\nkind = \"point\"\nposition = [{x:.3}, {y:.3}, {z:.3}]\ncolor = [{:.3}, {:.3}, {:.3}]\nlinear_attenuation = 0.3\nrange = {range:.3}\n\
             orbit = {{ center = [{:.3}, {y:.3}, {:.3}], axis = [0.0, 1.0, 0.0], degrees_per_second = {speed:.1} }}\n",
            c[0],
            c[1],
            c[2],
            x + 0.4 * a.sin(),
            z - 0.4 * a.cos(),
        );
    }
    t += "[[light]]\nkind = \"directional\"\ndirection = [0.3, 1.0, 0.5]\ncolor = [0.12, 0.12, 0.14]\n";
    t
}

/// A scene ready to draw.
#[derive(Debug)]
pub struct Scene {
    /// The world: one camera over the whole image, the models, the lights.
    pub world: World,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
}

impl SceneFile {
    /// Parses scene text; `file` names it in errors.
    pub fn parse(text: &str, file: &Path) -> Result<Self, SceneError> {
        let scene: Self = toml::from_str(text).map_err(|e| SceneError::Toml {
            file: file.to_path_buf(),
            position: e.span().map(|span| line_column(text, span.start)),
            message: e.message().trim_end().to_owned(),
        })?;
        scene.validate(file)?;
        Ok(scene)
    }

    /// This scene with what a running `world` built from it now holds,
    /// where the panel edits it: the ambient, the shadows' switch, biases
    /// and filter, the camera's field of view and planes, each light's
    /// colour, attenuation, range, position or direction, and each model's
    /// material (its first part's colour, shininess, blend mode, culling,
    /// depth writes and lighting) and animation. Entities are matched to
    /// sections in the order [`SceneFile::build`] adds them, a glTF file's
    /// node entities as one section by their root (its first model speaks
    /// for them).
    pub fn with_world(&self, world: &World) -> SceneFile {
        let mut out = self.clone();
        out.world.ambient = world.ambient().to_array();
        out.world.shadows = world.shadows();
        let s = world.shadow_settings();
        out.world.shadow_bias = Some(s.bias);
        out.world.shadow_slope_bias = Some(s.slope_bias);
        out.world.shadow_pcf = Some(s.pcf);
        // Each section's entity: a model (or sky box), or the root of a
        // glTF file's node entities, whose first model stands for it.
        let first_model = |id: farol_core::EntityId| -> Option<&farol_core::Model> {
            let mut stack = vec![id];
            while let Some(at) = stack.pop() {
                if let Some(m) = world.get(at).and_then(|e| e.as_model()) {
                    return Some(m);
                }
                let children: Vec<_> = world.children(at).collect();
                stack.extend(children.into_iter().rev());
            }
            None
        };
        let models = world.entities().filter_map(|(id, e)| {
            if e.parent().is_some() {
                return None;
            }
            match e.kind() {
                farol_core::EntityKind::Empty => first_model(id),
                _ => e.as_model().or_else(|| e.as_skybox()),
            }
        });
        for (section, model) in out.model.iter_mut().zip(models) {
            if let Some(part) = model.mesh.parts.first() {
                let m = &part.material;
                section.color = Some(m.color().to_array());
                section.shininess = Some(u16::from(m.shininess()));
                section.blend = Some(m.blend().into());
                section.culling = Some(m.culling());
                section.depth_write = Some(m.depth_write());
                section.lighting = Some(m.lighting());
            }
            if model.mesh.skeleton.is_some() {
                section.animate = model.animate;
                section.frame = Some(model.frame);
            }
        }
        if let Some(camera) = world
            .cameras()
            .first()
            .and_then(|&id| world.get(id))
            .and_then(|e| e.as_camera())
            && let farol_core::Projection::Perspective {
                fov_y_degrees,
                near,
                far,
            } = camera.projection
        {
            (out.camera.fov_y, out.camera.near, out.camera.far) = (fov_y_degrees, near, far);
        }
        let lights = world.lights().iter().filter_map(|&id| world.get(id));
        for (section, entity) in out.light.iter_mut().zip(lights) {
            let Some(l) = entity.as_light() else {
                continue;
            };
            if let Some(o) = &mut section.orbit {
                o.degrees_per_second *= entity.speed();
            }
            section.color = l.color.to_array();
            section.range = l.range;
            // A directional light has a direction and no attenuation (the
            // course attenuates point lights only, and a scene file gives a
            // sun none); a point light a position; a spot light both.
            if l.kind != farol_core::LightKind::Point {
                section.direction = Some(l.direction.to_array());
            }
            if l.kind != farol_core::LightKind::Directional {
                section.linear_attenuation = l.linear_attenuation;
                section.position = Some(entity.transform.position.to_array());
            }
        }
        out
    }

    /// The scene as TOML, read back by [`SceneFile::parse`] to the same
    /// scene; `file` names it in the error.
    pub fn to_toml(&self, file: &Path) -> Result<String, SceneError> {
        toml::to_string(self).map_err(|e| SceneError::Write {
            file: file.to_path_buf(),
            message: e.to_string(),
        })
    }

    /// Reads and parses a scene file.
    pub fn load(file: &Path) -> Result<Self, SceneError> {
        let text = std::fs::read_to_string(file).map_err(|cause| SceneError::Io {
            file: file.to_path_buf(),
            cause,
        })?;
        Self::parse(&text, file)
    }

    fn validate(&self, file: &Path) -> Result<(), SceneError> {
        let bad = |key: &str, problem: &str| {
            Err(SceneError::Invalid {
                file: file.to_path_buf(),
                key: key.into(),
                problem: problem.into(),
            })
        };
        if let Some((key, value)) = self.first_non_finite() {
            return bad(&key, &format!("{value} is not a finite number"));
        }
        let [w, h] = self.render.size;
        if w == 0 || h == 0 || w > 16384 || h > 16384 {
            return bad("render.size", "each side must be 1..=16384");
        }
        let c = &self.camera;
        if c.euler.is_some() && c.look_at.is_some() {
            return bad("camera", "give euler or look_at, not both");
        }
        if !(c.fov_y > 0.0 && c.fov_y < 180.0) {
            return bad("camera.fov_y", "must be in (0, 180) degrees");
        }
        if !(c.near > 0.0 && c.far > c.near) {
            return bad("camera.near/far", "need 0 < near < far");
        }
        if c.fit && (c.look_at.is_some() || c.position != [0.0; 3]) {
            return bad(
                "camera.fit",
                "frames the models itself: give euler, not position or look_at",
            );
        }
        if let Some(t) = c.look_at
            && Vec3::from_array(t) == Vec3::from_array(c.position)
        {
            return bad("camera.look_at", "is the camera's own position");
        }
        for (i, m) in self.model.iter().enumerate() {
            if m.shininess.is_some_and(|s| s > 255) {
                return bad(&format!("model[{i}].shininess"), "must be 0..255");
            }
            let lists = [
                ("texture", &m.texture, "1 image, or 6 for a cube map"),
                (
                    "reflect_texture",
                    &m.reflect_texture,
                    "6 images (a cube map)",
                ),
                (
                    "refract_texture",
                    &m.refract_texture,
                    "6 images (a cube map)",
                ),
            ];
            for (key, list, wanted) in lists {
                let Some(list) = list else { continue };
                let n = list.len();
                if !(n == 6 || (n == 1 && key == "texture")) {
                    return bad(
                        &format!("model[{i}].{key}"),
                        &format!("names {n} images; give {wanted}"),
                    );
                }
            }
            if m.frame.is_some_and(|f| f < 0.0) {
                return bad(&format!("model[{i}].frame"), "must not be negative");
            }
            if m.fps.is_some_and(|f| !(0.0..=1000.0).contains(&f)) {
                return bad(
                    &format!("model[{i}].fps"),
                    "must be 0 to 1000 frames a second",
                );
            }
            if m.refract_coef.is_some_and(|c| c <= 0.0) {
                return bad(
                    &format!("model[{i}].refract_coef"),
                    "must be greater than 0",
                );
            }
        }
        if self.world.step_rate == 0 || self.world.step_rate > 10_000 {
            return bad("world.step_rate", "must be 1..=10000 steps a second");
        }
        if let Err(e) = self.world.depth_ortho() {
            return bad("world.depth_ortho", &e.to_string());
        }
        if let Err(e) = self.world.shadow_settings().check() {
            let key = match e {
                farol_core::ShadowError::Bias { what: "bias", .. } => "world.shadow_bias",
                farol_core::ShadowError::Bias {
                    what: "point bias", ..
                } => "world.point_shadow_bias",
                farol_core::ShadowError::Bias { .. } => "world.shadow_slope_bias",
                farol_core::ShadowError::Pcf(_) => "world.shadow_pcf",
                farol_core::ShadowError::PointRange { .. } => "world.point_shadow_range",
                _ => "world.shadow_map_size",
            };
            return bad(key, &e.to_string());
        }
        let materials = self
            .billboard
            .iter()
            .enumerate()
            .map(|(i, b)| (format!("billboard[{i}]"), &b.material))
            .chain(
                self.emitter
                    .iter()
                    .enumerate()
                    .map(|(i, e)| (format!("emitter[{i}]"), &e.material)),
            );
        for (at, m) in materials {
            if m.shininess.is_some_and(|s| s > 255) {
                return bad(&format!("{at}.material.shininess"), "must be 0..255");
            }
        }
        for (i, b) in self.billboard.iter().enumerate() {
            if b.size.is_some_and(|s| s.iter().any(|&v| v < 0.0)) {
                return bad(&format!("billboard[{i}].size"), "must not be negative");
            }
        }
        for (i, e) in self.emitter.iter().enumerate() {
            // The ranges' checks are the emitter's own.
            if let Err((key, problem)) = e.emitter(Path::new("")) {
                return bad(&format!("emitter[{i}].{key}"), &problem.to_string());
            }
        }
        for (i, l) in self.light.iter().enumerate() {
            match l.kind {
                LightKindSection::Directional if l.direction.is_none() => {
                    return bad(
                        &format!("light[{i}].direction"),
                        "a directional light needs a direction",
                    );
                }
                LightKindSection::Point if l.position.is_none() => {
                    return bad(
                        &format!("light[{i}].position"),
                        "a point light needs a position",
                    );
                }
                LightKindSection::Spot if l.position.is_none() => {
                    return bad(
                        &format!("light[{i}].position"),
                        "a spot light needs a position",
                    );
                }
                LightKindSection::Spot if l.direction.is_none() => {
                    return bad(
                        &format!("light[{i}].direction"),
                        "a spot light needs the direction it shines along",
                    );
                }
                _ => {}
            }
            if let Err((key, problem)) = l.light() {
                return bad(&format!("light[{i}].{key}"), &problem);
            }
        }
        if let Some(g) = &self.world.cluster_grid
            && g.iter().any(|&n| !(1..=64).contains(&n))
        {
            return bad("world.cluster_grid", "each of the three must be 1 to 64");
        }
        Ok(())
    }

    /// Every number of the file with its key, in file order.
    fn numbers(&self) -> Vec<(String, &[f32])> {
        let mut v: Vec<(String, &[f32])> = vec![("render.clear".into(), &self.render.clear)];
        let c = &self.camera;
        v.push(("camera.position".into(), &c.position));
        if let Some(e) = &c.euler {
            v.push(("camera.euler".into(), e));
        }
        if let Some(t) = &c.look_at {
            v.push(("camera.look_at".into(), t));
        }
        v.push(("camera.fov_y".into(), std::slice::from_ref(&c.fov_y)));
        v.push(("camera.near".into(), std::slice::from_ref(&c.near)));
        v.push(("camera.far".into(), std::slice::from_ref(&c.far)));
        if let Some(o) = &c.orbit {
            v.push(("camera.orbit.center".into(), &o.center));
            v.push(("camera.orbit.axis".into(), &o.axis));
            v.push((
                "camera.orbit.degrees_per_second".into(),
                std::slice::from_ref(&o.degrees_per_second),
            ));
        }
        v.push(("world.ambient".into(), &self.world.ambient));
        if let Some(o) = &self.world.depth_ortho {
            v.push(("world.depth_ortho".into(), o));
        }
        if let Some(b) = &self.world.shadow_bias {
            v.push(("world.shadow_bias".into(), std::slice::from_ref(b)));
        }
        if let Some(b) = &self.world.shadow_slope_bias {
            v.push(("world.shadow_slope_bias".into(), std::slice::from_ref(b)));
        }
        if let Some(r) = &self.world.point_shadow_range {
            v.push(("world.point_shadow_range".into(), r));
        }
        if let Some(b) = &self.world.point_shadow_bias {
            v.push(("world.point_shadow_bias".into(), std::slice::from_ref(b)));
        }
        for (i, m) in self.model.iter().enumerate() {
            v.push((format!("model[{i}].position"), &m.position));
            v.push((format!("model[{i}].euler"), &m.euler));
            v.push((format!("model[{i}].scale"), &m.scale));
            if let Some(color) = &m.color {
                v.push((format!("model[{i}].color"), color));
            }
            if let Some(c) = &m.refract_coef {
                v.push((format!("model[{i}].refract_coef"), std::slice::from_ref(c)));
            }
            if let Some(f) = &m.fps {
                v.push((format!("model[{i}].fps"), std::slice::from_ref(f)));
            }
            if let Some(f) = &m.frame {
                v.push((format!("model[{i}].frame"), std::slice::from_ref(f)));
            }
        }
        for (i, b) in self.billboard.iter().enumerate() {
            v.push((format!("billboard[{i}].position"), &b.position));
            if let Some(size) = &b.size {
                v.push((format!("billboard[{i}].size"), size));
            }
            v.push((
                format!("billboard[{i}].spin"),
                std::slice::from_ref(&b.spin),
            ));
            v.push((format!("billboard[{i}].scale"), &b.scale));
            if let Some(c) = &b.material.color {
                v.push((format!("billboard[{i}].material.color"), c));
            }
        }
        for (i, e) in self.emitter.iter().enumerate() {
            v.push((format!("emitter[{i}].position"), &e.position));
            if let Some(c) = &e.material.color {
                v.push((format!("emitter[{i}].material.color"), c));
            }
        }
        for (i, l) in self.light.iter().enumerate() {
            if let Some(d) = &l.direction {
                v.push((format!("light[{i}].direction"), d));
            }
            if let Some(p) = &l.position {
                v.push((format!("light[{i}].position"), p));
            }
            v.push((format!("light[{i}].color"), &l.color));
            v.push((
                format!("light[{i}].linear_attenuation"),
                std::slice::from_ref(&l.linear_attenuation),
            ));
            for (key, value) in [
                ("range", &l.range),
                ("inner_angle", &l.inner_angle),
                ("outer_angle", &l.outer_angle),
            ] {
                if let Some(x) = value {
                    v.push((format!("light[{i}].{key}"), std::slice::from_ref(x)));
                }
            }
            if let Some(o) = &l.orbit {
                v.push((format!("light[{i}].orbit.center"), &o.center));
                v.push((format!("light[{i}].orbit.axis"), &o.axis));
                v.push((
                    format!("light[{i}].orbit.degrees_per_second"),
                    std::slice::from_ref(&o.degrees_per_second),
                ));
            }
        }
        v
    }

    /// The first number that is NaN or infinite, with its key.
    fn first_non_finite(&self) -> Option<(String, f32)> {
        self.numbers()
            .into_iter()
            .find_map(|(key, values)| values.iter().find(|x| !x.is_finite()).map(|&x| (key, x)))
    }

    /// Builds the world: meshes loaded relative to `base_dir`, overrides
    /// applied, animations advanced to `time` seconds.
    pub fn build(&self, file: &Path, time: f32) -> Result<Scene, SceneError> {
        let base_dir = file.parent().unwrap_or(Path::new(""));
        let [width, height] = self.render.size;
        let mut world = World::new();
        world.set_ambient(Vec3::from_array(self.world.ambient));
        world.set_step_rate(self.world.step_rate);
        world.set_shadows(self.world.shadows);
        world.set_clustering(match self.world.clustering {
            None | Some(ClusteringSection::Auto) => farol_core::Clustering::Auto,
            Some(ClusteringSection::Always) => farol_core::Clustering::Always,
            Some(ClusteringSection::Never) => farol_core::Clustering::Never,
        });
        if let Some([tiles_x, tiles_y, slices]) = self.world.cluster_grid {
            world.set_cluster_settings(farol_core::ClusterSettings {
                tiles_x,
                tiles_y,
                slices,
            });
        }
        let invalid = |key: &str, e: farol_core::ShadowError| SceneError::Invalid {
            file: file.to_path_buf(),
            key: key.into(),
            problem: e.to_string(),
        };
        let [l, r, b, t, n, f] = self
            .world
            .depth_ortho()
            .map_err(|e| invalid("world.depth_ortho", e))?
            .planes();
        world
            .set_depth_ortho(l, r, b, t, n, f)
            .map_err(|e| invalid("world.depth_ortho", e))?;
        world
            .set_shadow_settings(self.world.shadow_settings())
            .map_err(|e| invalid("world", e))?;
        // Each distinct file is loaded once, and each distinct set of
        // overrides of it is made once: models that agree share one `Mesh`
        // (and every model of a file shares its buffers, so the GPU uploads
        // them once too).
        let mut loaded: HashMap<PathBuf, Arc<Mesh>> = HashMap::new();
        // (file, the overrides and program as text) → the mesh.
        let mut variants: HashMap<(PathBuf, String), Arc<Mesh>> = HashMap::new();
        for (index, m) in self.model.iter().enumerate() {
            let path = base_dir.join(&m.mesh);
            let transform = Transform {
                position: Vec3::from_array(m.position),
                rotation: Transform::rotation_from_euler(Vec3::from_array(m.euler)),
                scale: Vec3::from_array(m.scale),
            };
            // A glTF file's nodes as entities, where it allows
            // (farol_gltf::Imported::nodes): each node's mesh made as a
            // model's, under a root the model's transform places.
            if farol_gltf::is_gltf(&path) && !m.skybox {
                let options = farol_gltf::Options {
                    part: m.part.clone(),
                    animation: m.animation.clone(),
                    nodes: true,
                };
                let mut imported =
                    farol_gltf::load_with(&path, &options).map_err(|cause| SceneError::Gltf {
                        file: file.to_path_buf(),
                        index,
                        cause: Box::new(cause),
                    })?;
                if !imported.nodes.is_empty() {
                    let overrides = m.overrides();
                    for mesh in imported.nodes.iter_mut().filter_map(|n| n.mesh.as_mut()) {
                        override_parts(mesh, &overrides, m.program, base_dir);
                        check_variant(mesh, m, index, &path, file)?;
                    }
                    let name = m.mesh.display().to_string();
                    let (_, models) = imported.spawn(&mut world, &name, transform);
                    for id in models {
                        if let Some(model) = world.get_mut(id).and_then(|e| e.as_model_mut()) {
                            model.cast_shadows = m.cast_shadows;
                            model.animate = m.animate;
                            if let Some(fps) = m.fps {
                                model.fps = fps;
                            }
                            model.frame = m.frame.unwrap_or(0.0);
                        }
                    }
                    continue;
                }
            }
            let mut key = std::fs::canonicalize(&path).unwrap_or_else(|_| path.clone());
            if m.part.is_some() || m.animation.is_some() {
                // One glTF file's parts and animations are different meshes.
                key.as_mut_os_string()
                    .push(format!("#{:?}#{:?}", m.part, m.animation));
            }
            let base = match loaded.get(&key) {
                Some(mesh) => Arc::clone(mesh),
                None => {
                    let mesh = if farol_gltf::is_gltf(&path) {
                        let options = farol_gltf::Options {
                            part: m.part.clone(),
                            animation: m.animation.clone(),
                            nodes: false,
                        };
                        farol_gltf::load_with(&path, &options)
                            .map_err(|cause| SceneError::Gltf {
                                file: file.to_path_buf(),
                                index,
                                cause: Box::new(cause),
                            })?
                            .mesh
                    } else if let Some((key, value)) =
                        [("part", &m.part), ("animation", &m.animation)]
                            .into_iter()
                            .find_map(|(k, v)| v.as_ref().map(|v| (k, v)))
                    {
                        return Err(SceneError::Invalid {
                            file: file.to_path_buf(),
                            key: format!("model[{index}].{key}"),
                            problem: format!(
                                "{value:?}: only a glTF file has a {key} to choose, and {} is not one",
                                m.mesh.display()
                            ),
                        });
                    } else {
                        farol_mesh_xml::load(&path).map_err(|cause| SceneError::Mesh {
                            file: file.to_path_buf(),
                            index,
                            cause,
                        })?
                    };
                    let mesh = Arc::new(mesh);
                    loaded.insert(key.clone(), Arc::clone(&mesh));
                    mesh
                }
            };
            let overrides = m.overrides();
            let variant = (key, format!("{overrides:?} {:?}", m.program));
            // Made and checked once per distinct variant.
            let mesh = match variants.get(&variant) {
                Some(mesh) => Arc::clone(mesh),
                None => {
                    let mesh = if overrides == farol_mesh_xml::MaterialElement::default()
                        && m.program.is_none()
                    {
                        base
                    } else {
                        let mut mesh = Mesh::clone(&base);
                        override_parts(&mut mesh, &overrides, m.program, base_dir);
                        Arc::new(mesh)
                    };
                    check_variant(&mesh, m, index, &path, file)?;
                    variants.insert(variant, Arc::clone(&mesh));
                    mesh
                }
            };
            let name = m.mesh.display().to_string();
            let mut entity = if m.skybox {
                Entity::skybox(name, mesh)
            } else {
                Entity::model(name, mesh)
            };
            if let Some(model) = entity.as_model_mut() {
                model.cast_shadows = m.cast_shadows;
                model.animate = m.animate;
                // Unset: the skeleton's own rate (glTF's), else the course's.
                if let Some(fps) = m.fps {
                    model.fps = fps;
                }
                model.frame = m.frame.unwrap_or(0.0);
            }
            world.add(entity.with_transform(transform));
        }
        let c = &self.camera;
        let mut camera = Camera::perspective(c.fov_y, c.near, c.far, Viewport::full(width, height));
        camera.clear_color = Vec3::from_array(self.render.clear);
        let mut position = Vec3::from_array(c.position);
        let rotation = match (c.euler, c.look_at) {
            (_, Some(target)) => {
                let forward = (Vec3::from_array(target) - position).normalize();
                let up = if forward.cross(Vec3::Y).length_squared() < 1e-8 {
                    Vec3::Z
                } else {
                    Vec3::Y
                };
                farol_core::glam::camera::rh::view::look_to_quat(forward, up).inverse()
            }
            (Some(e), None) => Transform::rotation_from_euler(Vec3::from_array(e)),
            (None, None) => farol_core::glam::Quat::IDENTITY,
        };
        if c.fit
            && let Some(b) = world.model_bounds()
        {
            position = camera.framing_position(rotation, b);
        }
        let mut camera = Entity::camera("camera", camera).with_transform(Transform {
            position,
            rotation,
            scale: Vec3::ONE,
        });
        if let Some(o) = &c.orbit {
            camera = camera.with_update(farol_core::entity::orbit_turning(
                Vec3::from_array(o.center),
                Vec3::from_array(o.axis),
                o.degrees_per_second,
            ));
        }
        world.add(camera);
        for (i, l) in self.light.iter().enumerate() {
            // Checked by `validate` before.
            let Ok((light, at)) = l.light() else {
                continue;
            };
            let mut entity = Entity::light(format!("light {i}"), light).with_position(at);
            if let Some(o) = &l.orbit {
                entity = entity.with_update(orbit(
                    Vec3::from_array(o.center),
                    Vec3::from_array(o.axis),
                    o.degrees_per_second,
                ));
            }
            world.add(entity);
        }
        for (i, b) in self.billboard.iter().enumerate() {
            let mut billboard = farol_core::Billboard::new(b.material.material(base_dir));
            if let Some(size) = b.size {
                billboard.size = farol_core::glam::Vec2::from_array(size);
            }
            billboard.spin = b.spin;
            let transform = Transform {
                position: Vec3::from_array(b.position),
                scale: Vec3::from_array(b.scale),
                ..Transform::IDENTITY
            };
            world.add(
                Entity::billboard(format!("billboard {i}"), billboard).with_transform(transform),
            );
        }
        for (i, e) in self.emitter.iter().enumerate() {
            let mut emitter =
                e.emitter(base_dir)
                    .map_err(|(key, problem)| SceneError::Invalid {
                        file: file.to_path_buf(),
                        key: format!("emitter[{i}].{key}"),
                        problem: problem.to_string(),
                    })?;
            emitter.set_seed(e.seed.unwrap_or(self.world.seed.wrapping_add(i as u64)));
            world.add(
                Entity::emitter(format!("emitter {i}"), emitter)
                    .with_position(Vec3::from_array(e.position)),
            );
        }
        if time != 0.0 {
            // Orbits turn at a constant rate: one step of `time` is exact;
            // emitters advance in the world's fixed steps.
            world.update(time);
        }
        Ok(Scene {
            world,
            width,
            height,
        })
    }
}

/// What a model's mesh must satisfy beyond what its loader checked: a cube
/// map's faces square and one size (from their headers, naming the model,
/// its mesh, the element and the face), and a normal map the scene gives
/// read through texture coordinates the mesh has.
/// A `[[model]]`'s material overrides and program on every part of `mesh`
/// (a normal map given here computes the tangents the file may lack).
fn override_parts(
    mesh: &mut Mesh,
    overrides: &farol_mesh_xml::MaterialElement,
    program: Option<ProgramSection>,
    base_dir: &Path,
) {
    for part in &mut mesh.parts {
        overrides.apply_to(&mut part.material, base_dir);
        if let Some(p) = program {
            part.material.set_builtin_program(Some(p.into()));
        }
        if part.material.normal_texture().is_some() && part.buffer.tangents().is_none() {
            let with = Buffer::clone(&part.buffer).with_computed_tangents();
            part.buffer = Arc::new(with);
        }
    }
}

fn check_variant(
    mesh: &Mesh,
    m: &ModelSection,
    index: usize,
    path: &Path,
    file: &Path,
) -> Result<(), SceneError> {
    let invalid = |key: String, problem: String| SceneError::Invalid {
        file: file.to_path_buf(),
        key,
        problem,
    };
    for part in &mesh.parts {
        let material = &part.material;
        let cubes = [
            ("texture", material.texture()),
            ("reflect_texture", material.reflect_texture()),
            ("refract_texture", material.refract_texture()),
        ];
        for (element, t) in cubes {
            if let Some(farol_core::TextureSource::CubeMap(faces)) = t
                && let Err(e) = farol_core::texture::check_cube(faces)
            {
                let key = format!("model[{index}] ({}) <{element}>", path.display());
                return Err(invalid(key, e.to_string()));
            }
        }
    }
    // The loader refuses a file's own normal map without texture coordinates.
    if m.normal_texture.is_some()
        && mesh.parts.iter().any(|p| {
            p.buffer
                .vertices()
                .iter()
                .all(|v| v.texcoord == farol_core::glam::Vec2::ZERO)
        })
    {
        return Err(invalid(
            format!("model[{index}].normal_texture"),
            format!(
                "{} has no texture coordinates to read a normal map with",
                m.mesh.display()
            ),
        ));
    }
    Ok(())
}

/// Line and column (from 1, columns in characters) of a byte offset in `text`.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut end = offset.min(text.len());
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    let before = &text[..end];
    let line_start = before.rfind('\n').map_or(0, |p| p + 1);
    (
        before.matches('\n').count() + 1,
        before[line_start..].chars().count() + 1,
    )
}

/// Loads and builds a scene file at `time` seconds.
pub fn load(file: &Path, time: f32) -> Result<Scene, SceneError> {
    SceneFile::load(file)?.build(file, time)
}

#[cfg(test)]
mod tests {
    use farol_core::glam::Vec4;

    use super::*;

    const MINIMAL: &str = "[camera]\nposition = [0.0, 0.0, 3.0]\n";

    #[test]
    fn spot_lights_and_ranges_load_and_bad_ones_are_named() {
        let spot = "[[light]]\nkind = \"spot\"\nposition = [0.0, 2.0, 0.0]\ndirection = [0.0, -1.0, 0.0]\n";
        let ok = SceneFile::parse(
            &format!("{MINIMAL}{spot}inner_angle = 10.0\nouter_angle = 20.0\nrange = 4.0\n"),
            Path::new("s.toml"),
        )
        .unwrap();
        let (light, at) = ok.light[0].light().unwrap();
        assert_eq!(light.kind, farol_core::LightKind::Spot);
        assert_eq!(
            (light.inner_angle, light.outer_angle, light.range),
            (10.0, 20.0, Some(4.0))
        );
        assert_eq!(at, Vec3::new(0.0, 2.0, 0.0));
        let world = ok.build(Path::new("s.toml"), 0.0).unwrap().world;
        assert_eq!(world.lights().len(), 1);
        for (extra, key, value) in [
            ("range = -1.0\n", "light[0].range", "-1"),
            ("range = 0.0\n", "light[0].range", "0"),
            ("range = nan\n", "light[0].range", "NaN"),
            ("inner_angle = -5.0\n", "light[0].inner_angle", "-5"),
            ("outer_angle = 95.0\n", "light[0].outer_angle", "95"),
            (
                "inner_angle = 30.0\nouter_angle = 20.0\n",
                "light[0].outer_angle",
                "20",
            ),
        ] {
            let e = SceneFile::parse(&format!("{MINIMAL}{spot}{extra}"), Path::new("b.toml"))
                .unwrap_err()
                .to_string();
            assert!(e.contains(key) && e.contains(value), "{extra}: {e}");
        }
        let e = SceneFile::parse(
            &format!(
                "{MINIMAL}[[light]]\nkind = \"spot\"\nposition = [0.0, 2.0, 0.0]\ndirection = [0.0, 0.0, 0.0]\n"
            ),
            Path::new("z.toml"),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("light[0].direction") && e.contains("no length"),
            "{e}"
        );
        let e = SceneFile::parse(
            &format!("{MINIMAL}[[light]]\nkind = \"spot\"\nposition = [0.0, 2.0, 0.0]\n"),
            Path::new("d.toml"),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("light[0].direction"), "{e}");
        let e = SceneFile::parse(
            &format!("{MINIMAL}[world]\ncluster_grid = [0, 9, 24]\n"),
            Path::new("g.toml"),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("world.cluster_grid"), "{e}");
        let grid = SceneFile::parse(
            &format!("{MINIMAL}[world]\nclustering = \"always\"\ncluster_grid = [8, 4, 16]\n"),
            Path::new("g.toml"),
        )
        .unwrap()
        .build(Path::new("g.toml"), 0.0)
        .unwrap()
        .world;
        assert_eq!(grid.clustering(), farol_core::Clustering::Always);
        assert_eq!(grid.cluster_settings().clusters(), 8 * 4 * 16);
    }

    /// Writes `mesh` into `dir` as `name`.
    fn write_mesh(dir: &Path, name: &str, mesh: &farol_mesh_xml::MeshDocument) {
        let text = farol_mesh_xml::write_document(mesh, farol_mesh_xml::NumberStyle::Fixed6);
        std::fs::write(dir.join(name), text).unwrap();
    }

    #[test]
    fn defaults_and_unknown_keys() {
        let s = SceneFile::parse(MINIMAL, Path::new("s.toml")).unwrap();
        assert_eq!(s.render.size, [800, 600]);
        assert_eq!(s.camera.fov_y, 60.0);
        let e = SceneFile::parse(
            "[camera]\nposition = [0.0, 0.0, 3.0]\nzoom = 2.0\n",
            Path::new("bad.toml"),
        )
        .unwrap_err();
        let msg = e.to_string();
        // FILE:LINE:COL: as every other error of farol, then toml's message.
        assert!(
            msg.starts_with("bad.toml:3:1: ") && msg.contains("zoom"),
            "{msg}"
        );
        let e = SceneFile::parse(
            &format!("{MINIMAL}[[light]]\nkind = \"spot\"\n"),
            Path::new("k.toml"),
        )
        .unwrap_err();
        assert!(e.to_string().contains("spot"), "{e}");
        let e = SceneFile::parse(
            &format!("{MINIMAL}[[light]]\nkind = \"point\"\n"),
            Path::new("p.toml"),
        )
        .unwrap_err();
        assert!(e.to_string().contains("light[0].position"), "{e}");
        let e = SceneFile::parse(
            &format!("{MINIMAL}[[model]]\nmesh = \"a.msh.xml\"\nshininess = 300\n"),
            Path::new("m.toml"),
        )
        .unwrap_err();
        assert!(e.to_string().contains("model[0].shininess"), "{e}");
        let e = SceneFile::parse(
            &format!("{MINIMAL}[[model]]\nmesh = \"a.msh.xml\"\nprogram = \"toon\"\n"),
            Path::new("g.toml"),
        )
        .unwrap_err();
        assert!(
            e.to_string().starts_with("g.toml:5:") && e.to_string().contains("toon"),
            "{e}"
        );
        let s = SceneFile::parse(
            &format!("{MINIMAL}[[model]]\nmesh = \"a.msh.xml\"\nprogram = \"depth-only\"\n"),
            Path::new("g.toml"),
        )
        .unwrap();
        assert_eq!(s.model[0].program, Some(ProgramSection::DepthOnly));
    }

    #[test]
    fn look_at_points_the_camera_at_the_target() {
        let text = "[camera]\nposition = [3.0, 0.0, 0.0]\nlook_at = [0.0, 0.0, 0.0]\n";
        let scene = SceneFile::parse(text, Path::new("s.toml"))
            .unwrap()
            .build(Path::new("s.toml"), 0.0)
            .unwrap();
        let (_, cam) = scene.world.entities().next().unwrap();
        let forward = cam.transform.rotation * Vec3::NEG_Z;
        assert!((forward - Vec3::NEG_X).length() < 1e-6, "{forward}");
    }

    #[test]
    fn orbit_is_advanced_to_the_time() {
        let text = format!(
            "{MINIMAL}[[light]]\nkind = \"point\"\nposition = [0.0, 0.0, 5.0]\norbit = {{ axis = [0.0, 1.0, 0.0], degrees_per_second = 30.0 }}\n"
        );
        let scene = SceneFile::parse(&text, Path::new("s.toml"))
            .unwrap()
            .build(Path::new("s.toml"), 3.0)
            .unwrap();
        let id = scene.world.lights()[0];
        let p = scene.world.get(id).unwrap().transform.position;
        assert!((p - Vec3::new(5.0, 0.0, 0.0)).length() < 1e-4, "{p}");
    }

    #[test]
    fn a_scene_needs_no_camera_section() {
        let s =
            SceneFile::parse("[world]\nambient = [0.2, 0.2, 0.2]\n", Path::new("s.toml")).unwrap();
        assert!(s.camera.fit, "the default camera frames the models");
        assert_eq!(s.camera, CameraSection::default());
        // An explicit [camera] keeps fit off unless it says so.
        let s = SceneFile::parse(MINIMAL, Path::new("s.toml")).unwrap();
        assert!(!s.camera.fit);
    }

    #[test]
    fn a_type_error_names_the_file_line_and_column() {
        let e = SceneFile::parse(
            "[world]\nambient = [0.2, 0.2, 0.2]\n\n[[model]]\nmesh = 3\n",
            Path::new("t.toml"),
        )
        .unwrap_err();
        let msg = e.to_string();
        assert!(msg.starts_with("t.toml:5:8: "), "{msg}");
        assert!(!msg.contains('\n'), "one line: {msg}");
    }

    #[test]
    fn every_non_finite_number_is_an_error_naming_its_key() {
        let full = "[render]\nclear = [0.0, 0.0, 0.0]\n\
                    [camera]\nposition = [0.0, 0.0, 3.0]\neuler = [0.0, 0.0, 0.0]\nfov_y = 60.0\nnear = 0.1\nfar = 10.0\n\
                    [world]\nambient = [0.2, 0.2, 0.2]\n\
                    [[model]]\nmesh = \"m.msh.xml\"\nposition = [0.0, 0.0, 0.0]\neuler = [0.0, 0.0, 0.0]\nscale = [1.0, 1.0, 1.0]\ncolor = [1.0, 1.0, 1.0, 1.0]\n\
                    [[light]]\nkind = \"directional\"\ndirection = [1.0, 1.0, 1.0]\ncolor = [1.0, 1.0, 1.0]\n\
                    [[light]]\nkind = \"point\"\nposition = [0.0, 0.0, 5.0]\ncolor = [1.0, 0.0, 0.0]\nlinear_attenuation = 0.2\n\
                    orbit = { center = [0.0, 0.0, 0.0], axis = [0.0, 1.0, 0.0], degrees_per_second = 30.0 }\n";
        let parsed = SceneFile::parse(full, Path::new("f.toml")).unwrap();
        let keys: Vec<String> = parsed.numbers().into_iter().map(|(k, _)| k).collect();
        assert!(keys.len() >= 20, "{keys:?}");
        // Poison each number in turn: the error names that number's key.
        let mut poisoned = 0;
        for (at, _) in full.match_indices(|c: char| c.is_ascii_digit()) {
            // Only the first digit of each number.
            let prev = full[..at].chars().next_back().unwrap_or(' ');
            if prev.is_ascii_digit() || prev == '.' {
                continue;
            }
            let end = at
                + full[at..]
                    .find(|c: char| !(c.is_ascii_digit() || c == '.'))
                    .unwrap();
            for bad in ["inf", "-inf", "nan"] {
                let text = format!("{}{bad}{}", &full[..at], &full[end..]);
                let Err(e) = SceneFile::parse(&text, Path::new("f.toml")) else {
                    // render.size and shininess are integers: inf is a type error there.
                    panic!("{bad} at {at} accepted");
                };
                let msg = e.to_string();
                let line = full[..at].lines().last().unwrap_or("");
                let key = line.split([' ', '=']).next().unwrap_or("");
                assert!(msg.contains(key), "{bad} in {line:?}: {msg}");
                if msg.contains("not a finite number") {
                    poisoned += 1;
                }
            }
        }
        assert!(
            poisoned >= 3 * 20,
            "{poisoned} poisonings refused as non-finite"
        );
    }

    #[test]
    fn models_of_one_file_share_one_mesh() {
        let dir = std::env::temp_dir().join(format!("farol-scene-share-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        write_mesh(
            &dir,
            "s.msh.xml",
            &farol_mesh_xml::synthetic::uv_sphere(4, 6),
        );
        let mut text = String::new();
        for i in 0..300 {
            text += &format!("[[model]]\nmesh = \"s.msh.xml\"\nposition = [{i}.0, 0.0, 0.0]\n");
        }
        // Another spelling of the same file, and one model with its own colour.
        text += "[[model]]\nmesh = \"./s.msh.xml\"\n";
        text += "[[model]]\nmesh = \"s.msh.xml\"\ncolor = [1.0, 0.0, 0.0, 1.0]\n";
        let file = dir.join("many.toml");
        std::fs::write(&file, &text).unwrap();
        let scene = load(&file, 0.0).unwrap();
        let meshes: Vec<&Arc<Mesh>> = scene
            .world
            .entities()
            .filter_map(|(_, e)| e.as_model().map(|m| &m.mesh))
            .collect();
        assert_eq!(meshes.len(), 302);
        assert!(meshes[..301].iter().all(|m| Arc::ptr_eq(m, meshes[0])));
        let red = meshes[301];
        assert!(!Arc::ptr_eq(red, meshes[0]));
        assert_eq!(red.parts[0].material.color(), Vec4::new(1.0, 0.0, 0.0, 1.0));
        let file_color = farol_mesh_xml::load(&dir.join("s.msh.xml")).unwrap().parts[0]
            .material
            .color();
        assert_eq!(
            meshes[0].parts[0].material.color(),
            file_color,
            "left as the file says"
        );
        // The recoloured mesh still draws the same buffer.
        assert!(Arc::ptr_eq(
            &red.parts[0].buffer,
            &meshes[0].parts[0].buffer
        ));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn practice_7_keys_make_skies_cube_maps_and_normal_maps_and_refuse_bad_lists() {
        let dir = std::env::temp_dir().join(format!("farol-scene-p7-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let sphere = farol_mesh_xml::synthetic::uv_sphere(4, 6);
        write_mesh(&dir, "s.msh.xml", &sphere);
        let six = r#"["l.png", "r.png", "f.png", "b.png", "t.png", "d.png"]"#;
        let text = format!(
            "{MINIMAL}[[model]]\nmesh = \"s.msh.xml\"\nskybox = true\ntexture = {six}\n\
             [[model]]\nmesh = \"s.msh.xml\"\nreflect_texture = {six}\n\
             [[model]]\nmesh = \"s.msh.xml\"\nrefract_texture = {six}\nrefract_coef = 0.98\n\
             [[model]]\nmesh = \"s.msh.xml\"\ntexture = \"b.png\"\nnormal_texture = \"n.png\"\n\
             [[model]]\nmesh = \"s.msh.xml\"\n"
        );
        let file = dir.join("p7.toml");
        std::fs::write(&file, &text).unwrap();
        let scene = load(&file, 0.0).unwrap();
        let w = &scene.world;
        let sky = w.entities().find_map(|(_, e)| e.as_skybox()).unwrap();
        let cube = |t: Option<&farol_core::TextureSource>| match t {
            Some(farol_core::TextureSource::CubeMap(f)) => f[0].clone(),
            _ => PathBuf::new(),
        };
        assert_eq!(
            cube(sky.mesh.parts[0].material.texture()),
            dir.join("l.png")
        );
        let models: Vec<_> = w.entities().filter_map(|(_, e)| e.as_model()).collect();
        assert_eq!(models.len(), 4, "the sky is not a model");
        let m = |i: usize| &models[i].mesh.parts[0];
        assert_eq!(cube(m(0).material.reflect_texture()), dir.join("l.png"));
        assert_eq!(cube(m(1).material.refract_texture()), dir.join("l.png"));
        assert_eq!(m(1).material.refract_coef(), 0.98);
        assert_eq!(
            m(2).material.normal_texture(),
            Some(&dir.join("n.png").into())
        );
        // Tangents computed for the normal-mapped one only.
        assert!(m(2).buffer.tangents().is_some());
        assert!(m(3).buffer.tangents().is_none());

        for (bad, key) in [
            (
                r#"texture = ["a.png", "b.png", "c.png"]"#,
                "model[0].texture",
            ),
            (r#"reflect_texture = "a.png""#, "model[0].reflect_texture"),
            (
                r#"refract_texture = ["1", "2", "3", "4", "5", "6", "7"]"#,
                "model[0].refract_texture",
            ),
            ("refract_coef = 0.0", "model[0].refract_coef"),
            ("refract_coef = -1.0", "model[0].refract_coef"),
            ("refract_coef = nan", "model[0].refract_coef"),
        ] {
            let e = SceneFile::parse(
                &format!("{MINIMAL}[[model]]\nmesh = \"s.msh.xml\"\n{bad}\n"),
                Path::new("bad.toml"),
            )
            .unwrap_err();
            assert!(e.to_string().contains(key), "{bad}: {e}");
        }
        // Faces of two sizes: an error naming the model, the element and the face.
        for (name, side) in [("l", 4), ("r", 4), ("f", 4), ("b", 4), ("t", 8), ("d", 4)] {
            image::RgbaImage::new(side, side)
                .save(dir.join(format!("{name}.png")))
                .unwrap();
        }
        let e = load(&file, 0.0).unwrap_err().to_string();
        assert!(
            e.contains("model[0]") && e.contains("<texture>") && e.contains("t.png"),
            "{e}"
        );
        assert!(e.contains("the top face is 8×8, the first face 4×4"), "{e}");
        // A normal map on a mesh without texture coordinates.
        let mut bare = sphere.clone();
        for b in &mut bare.buffers {
            b.texcoords = None;
        }
        write_mesh(&dir, "bare.msh.xml", &bare);
        std::fs::write(
            &file,
            format!("{MINIMAL}[[model]]\nmesh = \"bare.msh.xml\"\nnormal_texture = \"n.png\"\n"),
        )
        .unwrap();
        let e = load(&file, 0.0).unwrap_err().to_string();
        assert!(
            e.contains("model[0].normal_texture") && e.contains("no texture coordinates"),
            "{e}"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn billboards_and_emitters_take_every_key_and_refuse_bad_ranges() {
        let text = format!(
            "{MINIMAL}[world]\nseed = 9\nstep_rate = 30\n\
             [[billboard]]\nposition = [1.0, 2.0, 3.0]\nsize = [2.0, 1.0]\nspin = 45.0\n\
             material = {{ color = [1.0, 0.0, 0.0, 0.5], blend = \"add\", lighting = false }}\n\
             [[emitter]]\nposition = [0.0, 7.0, 0.0]\nrate = [5.0, 10.0]\n\
             velocity = [[-0.1, 1.0, -0.1], [0.1, 4.0, 0.1]]\nspin_velocity = [30.0, 60.0]\n\
             scale = [0.05, 0.1]\nlifetime = [1.0, 5.0]\n\
             color = [[1.0, 1.0, 1.0, 1.0], [1.0, 1.0, 1.0, 1.0]]\nautofade = false\n\
             material = {{ culling = false, depth_write = false }}\n"
        );
        let f = SceneFile::parse(&text, Path::new("p6.toml")).unwrap();
        let scene = f.build(Path::new("p6.toml"), 0.5).unwrap();
        let w = &scene.world;
        assert_eq!(w.step_rate(), 30);
        let b = w.entities().find_map(|(_, e)| e.as_billboard()).unwrap();
        assert_eq!(
            (b.size, b.spin),
            (farol_core::glam::Vec2::new(2.0, 1.0), 45.0)
        );
        assert_eq!(b.material.blend(), BlendMode::Add);
        assert!(!b.material.lighting());
        let e = w.entities().find_map(|(_, e)| e.as_emitter()).unwrap();
        assert_eq!(e.rate(), farol_core::Span::new(5.0, 10.0));
        assert!(!e.autofade() && !e.material.culling() && !e.material.depth_write());
        // Half a second at 30 steps a second: 15 steps of 5–10 a second.
        assert!(
            (2..=5).contains(&e.particles().len()),
            "{}",
            e.particles().len()
        );

        for (bad, key) in [
            ("rate = [10.0, 5.0]", "emitter[0].rate"),
            ("rate = [-1.0, 5.0]", "emitter[0].rate"),
            ("lifetime = [-1.0, 1.0]", "emitter[0].lifetime"),
            ("rate = [0.0, 1e9]", "emitter[0].rate"),
            (
                "velocity = [[0.0, 2.0, 0.0], [1.0, 1.0, 1.0]]",
                "velocity.y",
            ),
            ("spin = 3.0", "spin"),
        ] {
            let e = SceneFile::parse(
                &format!("{MINIMAL}[[emitter]]\n{bad}\n"),
                Path::new("e.toml"),
            )
            .unwrap_err();
            assert!(e.to_string().contains(key), "{bad}: {e}");
        }
        let e = SceneFile::parse(
            &format!("{MINIMAL}[[billboard]]\nsize = [-1.0, 1.0]\n"),
            Path::new("b.toml"),
        )
        .unwrap_err();
        assert!(e.to_string().contains("billboard[0].size"), "{e}");
    }
}
