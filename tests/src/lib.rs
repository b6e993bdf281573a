//! Helpers for farol's workspace-level conformance tests:
//!
//! - [`RecordingRenderer`] records what every draw would send to a GPU;
//! - [`probe`] ray-casts pixel centres against those draws and evaluates
//!   `farol_core::lighting::shade` there — the per-pixel oracle;
//! - [`scene_oracle`] computes a scene file's image from the file alone, in
//!   f64 (the end-to-end oracle);
//! - [`scenes`] builds the test scenes every backend renders;
//! - [`formula64`] is the formula again, in f64, independent of core's;
//! - [`compare`] measures two images against each other and saves evidence;
//! - [`devices`] puts the four devices side by side, with a user's program;
//! - [`display`] gives the window tests a display (Xvfb where there is none).

pub mod compare;
pub mod devices;
pub mod display;
pub mod fixtures;
pub mod formula64;
pub mod probe;
pub mod scene_oracle;
pub mod scenes;
pub mod texture64;

use farol_core::uniforms::UniformBlock;
use farol_core::{
    Device, Draw, DrawParameters, FrameError, Material, MeshPart, Pass, ProgramRef, TextureBinding,
    TextureSource, UniformId,
};

/// One recorded draw: the part drawn, its states and program, and the
/// uniform block its groups wrote. A draw carries data, not its scene's
/// material: the part's material is rebuilt from what the draw carries
/// ([`material_of`]), so whatever the oracle reads of it came through the
/// draw.
#[derive(Debug, Clone)]
pub struct RecordedDraw {
    /// What was drawn.
    pub part: MeshPart,
    /// Its fixed-function states.
    pub parameters: DrawParameters,
    /// Its program.
    pub program: ProgramRef,
    /// The uniforms of the draw, its three groups written into the whole
    /// vocabulary's block, whatever the program.
    pub uniforms: UniformBlock,
    /// Where its pass drew.
    pub target: farol_core::Target,
    /// The shadow map it reads (its unit 5 holds a target's depth).
    pub shadow_map: Option<farol_core::RenderTarget>,
    /// The point light's cube shadow map it reads (unit 6).
    pub point_shadow_map: Option<farol_core::RenderTarget>,
    /// Its model's bone matrices (Practice 9; empty without a skeleton).
    pub bones: Vec<farol_core::glam::Mat4>,
    /// The pass's whole light buffer, for a draw of a clustered variant
    /// (`farol_core::clusters`); empty otherwise.
    pub light_buffer: Vec<farol_core::LightUniform>,
}

/// A device that draws nothing and records every pass and draw.
#[derive(Debug, Default)]
pub struct RecordingRenderer {
    /// Passes begun, in order.
    pub passes: Vec<Pass>,
    /// Draws, in order.
    pub draws: Vec<RecordedDraw>,
}

impl RecordingRenderer {
    /// The draws of the passes into the screen (the camera's image).
    pub fn screen_draws(&self) -> Vec<RecordedDraw> {
        self.draws
            .iter()
            .filter(|d| d.target == farol_core::Target::Screen)
            .cloned()
            .collect()
    }

    /// Whether the frame drew a shadow map that a screen draw reads.
    pub fn has_shadows(&self) -> bool {
        self.draws
            .iter()
            .any(|d| d.shadow_map.is_some() || d.point_shadow_map.is_some())
    }
}

impl Device for RecordingRenderer {
    type Error = FrameError;

    fn begin_pass(&mut self, pass: &Pass) -> Result<(), FrameError> {
        self.passes.push(*pass);
        Ok(())
    }

    fn program_interface(
        &self,
        _: farol_core::ShaderHandle,
    ) -> Option<&'static farol_core::ProgramInterface> {
        None
    }

    fn draw(&mut self, draw: &Draw<'_>) -> Result<(), FrameError> {
        let mut uniforms = UniformBlock::new();
        draw.uniforms.write_all(&mut uniforms);
        self.draws.push(RecordedDraw {
            part: MeshPart {
                buffer: draw.geometry.clone(),
                material: material_of(draw, &uniforms),
            },
            parameters: draw.parameters,
            program: draw.program,
            bones: draw.uniforms.draw.bones().collect(),
            uniforms,
            light_buffer: match (draw.program, &draw.lights) {
                (ProgramRef::Builtin(b), Some(buffers)) if b.clustered() == Some(true) => {
                    buffers.lights.to_vec()
                }
                _ => Vec::new(),
            },
            target: self
                .passes
                .last()
                .map_or(farol_core::Target::Screen, |p| p.target),
            shadow_map: match draw.textures[farol_core::program::SHADOW_SAMPLER.unit as usize] {
                farol_core::TextureBinding::TargetDepth(t) => Some(t),
                _ => None,
            },
            point_shadow_map: match draw.textures
                [farol_core::program::POINT_SHADOW_SAMPLER.unit as usize]
            {
                farol_core::TextureBinding::TargetDepth(t) => Some(t),
                _ => None,
            },
        });
        Ok(())
    }
}

/// The material a draw's data describes: its colour, shininess and
/// refraction coefficient from the material group (`uniforms`), its
/// textures from the draw's units (0 a 2D colour texture, 1 the normal map,
/// 2 and 3 the reflection and refraction cube maps, 4 a cube-map colour
/// texture).
pub fn material_of(draw: &Draw<'_>, uniforms: &UniformBlock) -> Material {
    let source = |b: &TextureBinding<'_>| match *b {
        TextureBinding::None => None,
        TextureBinding::Image(farol_core::ImageRef::File(path), _) => {
            Some(TextureSource::Image(path.to_path_buf()))
        }
        TextureBinding::Image(farol_core::ImageRef::Pixels(p), _) => {
            Some(TextureSource::Pixels(std::sync::Arc::new(p.clone())))
        }
        TextureBinding::Target(t) => Some(TextureSource::Target(t)),
        TextureBinding::TargetDepth(t) => Some(TextureSource::TargetDepth(t)),
        TextureBinding::Cube(faces) => Some(TextureSource::CubeMap(Box::new(faces.clone()))),
    };
    let t = &draw.textures;
    let mut m = Material::with_color(uniforms.vec4(UniformId::MATERIAL_COLOR));
    m.set_shininess(uniforms.float(UniformId::SHININESS) as u8);
    m.set_texture(match t[4] {
        TextureBinding::Cube(_) => source(&t[4]),
        _ => source(&t[0]),
    });
    let sampler = |b: &TextureBinding<'_>| match *b {
        TextureBinding::Image(_, s) => s,
        _ => farol_core::Sampler::COURSE,
    };
    m.set_sampler(sampler(&t[0]));
    m.set_normal_sampler(sampler(&t[1]));
    m.set_normal_texture(match t[1] {
        TextureBinding::Image(farol_core::ImageRef::File(path), _) => Some(path.into()),
        TextureBinding::Image(farol_core::ImageRef::Pixels(p), _) => {
            Some(std::sync::Arc::new(p.clone()).into())
        }
        _ => None,
    });
    m.set_reflect_texture(source(&t[2]));
    m.set_refract_texture(source(&t[3]));
    m.set_refract_coef(uniforms.float(UniformId::REFRACT_COEF));
    m
}

/// The four renderers' images of the world `make` builds (a fresh world for
/// each), `width × height`, in the order GL, wgpu-Vulkan, wgpu-GL, reference,
/// each with its name. Panics when a renderer cannot start or draw.
pub fn render_everywhere(
    make: impl Fn() -> farol_core::World,
    width: u32,
    height: u32,
) -> [(&'static str, image::RgbaImage); 4] {
    let images = devices::Devices::new(width, height).render(make);
    match images.try_into() {
        Ok(four) => four,
        Err(images) => panic!("{} renderers, not 4", images.len()),
    }
}

/// Whether this run rewrites the goldens and fixtures: `FAROL_BLESS=1`.
///
/// Refused (a panic) when `CI` is set too: a CI run that blessed would make
/// every golden check pass by rewriting what it compares with.
pub fn bless() -> bool {
    match bless_requested(std::env::var_os("CI"), std::env::var_os("FAROL_BLESS")) {
        Ok(b) => b,
        Err(e) => panic!("{e}"),
    }
}

/// [`bless`]'s rule, on the values of `CI` and `FAROL_BLESS`.
pub fn bless_requested(
    ci: Option<std::ffi::OsString>,
    bless: Option<std::ffi::OsString>,
) -> Result<bool, &'static str> {
    let asked = bless.is_some_and(|v| v == "1");
    let under_ci = ci.is_some_and(|v| !v.is_empty() && v != "0" && v != "false");
    if asked && under_ci {
        Err(
            "FAROL_BLESS=1 is refused when CI is set: blessing would make the golden checks pass by rewriting them",
        )
    } else {
        Ok(asked)
    }
}

/// Records one `World::draw`. Panics where the frame refuses a draw
/// ([`FrameError`]): the tests' worlds are drawable.
pub fn record(world: &mut farol_core::World) -> RecordingRenderer {
    let mut r = RecordingRenderer::default();
    if let Err(e) = world.draw(&mut r) {
        panic!("the frame refused a draw: {e}");
    }
    r
}

/// Where tests record what they skipped: `farol-skipped/` in the build's
/// target folder (`CARGO_TARGET_DIR`, else the workspace's `target/`).
/// `cargo xtask test` empties it before the suite and counts it after.
pub fn skipped_dir() -> std::path::PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR").map_or_else(
        || std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../target"),
        std::path::PathBuf::from,
    );
    target.join("farol-skipped")
}

/// Says that a test skipped `what` and why: one `SKIPPED:` line, and a
/// file in [`skipped_dir`] named `name` that `cargo xtask test` counts in
/// its summary.
pub fn skipped(name: &str, what: &str) {
    eprintln!("SKIPPED: {what}");
    let dir = skipped_dir();
    let _ = std::fs::create_dir_all(&dir);
    let _ = std::fs::write(dir.join(format!("{name}.txt")), what);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blessing_is_refused_under_ci() {
        let v = |s: &str| Some(std::ffi::OsString::from(s));
        assert_eq!(bless_requested(None, None), Ok(false));
        assert_eq!(bless_requested(None, v("1")), Ok(true));
        assert_eq!(bless_requested(v("true"), None), Ok(false));
        assert!(bless_requested(v("true"), v("1")).is_err());
        assert!(bless_requested(v("1"), v("1")).is_err());
        assert_eq!(bless_requested(v("false"), v("1")), Ok(true));
    }
}
