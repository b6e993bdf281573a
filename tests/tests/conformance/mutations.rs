//! Mutation tests of the per-pixel oracle: it can fail. Each mutation is a
//! deliberate mistake a student makes, written into the shipped GLSL (run
//! on GL) and WGSL (run on wgpu-Vulkan) through hot reload, and drawn on a
//! scene that shows it. The scene is first drawn by the shipped programs,
//! which must pass the oracle (the control); then by the mutated ones,
//! which must fail it: some interior pixel beyond the tolerance the scene
//! is held to in `scenes.rs`. The table is printed (`--nocapture`).
//!
//! The CPU reference is mutated the same way: a wrong CPU program, written
//! here (the Practice-5 formula, or the shipped vertex stage, with one
//! mistake in it), registered with the reference and given to every
//! material; the same program without a mistake passes first.
//!
//! The oracle traces the unmutated frame's recorded draws with its own
//! formula (`farol_conformance::probe`); the renderers under test do not
//! know they are checked. wgpu-GL runs the same WGSL as wgpu-Vulkan, and is
//! left out to keep the suite short. The reference's mistakes are those of
//! the lighting program's formula and vertex stage, and one in each other
//! built-in (unlit, depth-only, the sky box), each given as a user's
//! program: a custom program receives no shadow map, so the shadow and
//! cube-face mistakes are the GPUs' alone.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::path::{Path, PathBuf};

use farol_conformance::compare::{Difference, OracleImage};
use farol_conformance::probe::Oracle;
use farol_conformance::record;
use farol_core::glam::{Mat3, Mat4, Vec4};
use farol_core::program::{LIGHTING, ProgramInterface, SKINNED_LIGHTING};
use farol_core::uniforms::{UniformBlock, UniformId};
use farol_core::{ShaderHandle, World};
use farol_gl::{GlError, GlRenderer, HeadlessGl, OffscreenTarget, ShaderSource};
use farol_reference::ReferenceRenderer;
use farol_reference::programs::{
    CpuProgram, FragmentInput, Lighting, Resources, Varying, VertexInput,
};
use farol_wgpu::{BackendChoice, Gpu, WgpuError, WgpuRenderer};

/// One mistake: where it is written in each language, and the scene that
/// shows it.
struct Mutation {
    /// What a student got wrong.
    name: &'static str,
    /// The scene file, from the `tests/` folder.
    scene: &'static str,
    /// Its time (seconds).
    time: f32,
    /// Its size, where not the file's.
    size: Option<[u32; 2]>,
    /// The tolerance `scenes.rs` holds the scene to (/255).
    tolerance: u8,
    /// A change the scene's world needs to show the mistake.
    tweak: fn(&mut World),
    /// The GLSL file (its name's end), the text replaced and its replacement.
    glsl: (&'static str, &'static str, &'static str),
    /// The WGSL (`lighting.wgsl`): the text replaced and its replacement.
    wgsl: (&'static str, &'static str),
}

fn nothing(_: &mut World) {}

/// Every light a linear attenuation of 0.5 (the formula ignores it on a
/// directional light).
fn attenuated(world: &mut World) {
    let ids: Vec<_> = world
        .entities()
        .filter(|(_, e)| e.as_light().is_some())
        .map(|(id, _)| id)
        .collect();
    for id in ids {
        world
            .get_mut(id)
            .unwrap()
            .as_light_mut()
            .unwrap()
            .linear_attenuation = 0.5;
    }
}

/// The unlit sphere of `unlit.toml` given the checker (the scene's unlit
/// program then samples a texture).
fn textured_unlit(world: &mut World) {
    let checker = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/meshes/checker.png");
    let ids: Vec<_> = world.entities().map(|(id, _)| id).collect();
    for id in ids {
        let Some(model) = world.get_mut(id).and_then(|e| e.as_model_mut()) else {
            continue;
        };
        let mesh = std::sync::Arc::make_mut(&mut model.mesh);
        for part in &mut mesh.parts {
            if !part.material.lighting() {
                part.material
                    .set_texture(Some(farol_core::TextureSource::Image(checker.clone())));
            }
        }
    }
}

const MUTATIONS: &[Mutation] = &[
    Mutation {
        name: "Phong instead of Blinn-Phong",
        scene: "scenes/camera-moved.toml",
        time: 0.0,
        size: None,
        tolerance: 2,
        tweak: nothing,
        glsl: (
            "lighting.frag",
            "vec3 H = normalize(L - V);\n        specular += pow(max(dot(N, H), 0.0), shininess) * att;",
            "vec3 R = reflect(L, N);\n        specular += pow(max(dot(R, V), 0.0), shininess) * att;",
        ),
        wgsl: (
            "let H = normalize(L - V);\n        *specular += pow(max(dot(N, H), 0.0), u.shininess) * att;",
            "let R = reflect(L, N);\n        *specular += pow(max(dot(R, V), 0.0), u.shininess) * att;",
        ),
    },
    Mutation {
        name: "the light vector not normalized",
        scene: "scenes/point-distance.toml",
        time: 0.0,
        size: None,
        tolerance: 2,
        tweak: nothing,
        glsl: ("lighting.frag", "    L = normalize(L);\n", "\n"),
        wgsl: ("    L = normalize(L);\n", "\n"),
    },
    Mutation {
        name: "a world-space view vector",
        scene: "scenes/camera-moved.toml",
        time: 0.0,
        size: None,
        tolerance: 2,
        tweak: nothing,
        glsl: (
            "lighting.frag",
            "vec3 V = normalize(fpos);",
            "vec3 V = normalize(eyeToWorld * fpos);",
        ),
        wgsl: (
            "let V = normalize(in.fpos);",
            "let V = normalize(u.eyeToWorld * in.fpos);",
        ),
    },
    Mutation {
        name: "attenuation on a directional light",
        scene: "scenes/directional.toml",
        time: 0.0,
        size: None,
        tolerance: 2,
        tweak: attenuated,
        glsl: (
            "lighting.frag",
            "    float att = 1.0;\n",
            "    float att = 1.0 / (1.0 + light.linearAtt * length(L));\n",
        ),
        wgsl: (
            "    var att = 1.0;\n",
            "    var att = 1.0 / (1.0 + light.linearAtt * length(L));\n",
        ),
    },
    Mutation {
        name: "the normal matrix left out (the course's P7)",
        scene: "scenes/scaled.toml",
        time: 0.0,
        size: None,
        tolerance: 2,
        tweak: nothing,
        glsl: (
            "lighting.vert",
            "fnormal = normalize(normalMatrix * n);",
            "fnormal = normalize(mat3(modelView) * n);",
        ),
        wgsl: (
            "out.fnormal = normalize(u.normalMatrix * n);",
            "out.fnormal = normalize(mat3x3<f32>(u.modelView[0].xyz, u.modelView[1].xyz, u.modelView[2].xyz) * n);",
        ),
    },
    Mutation {
        name: "skinning from the identity (the course's)",
        scene: "../practices/p9/p9.toml",
        time: 27.5 / 16.0,
        size: Some([320, 240]),
        tolerance: 2,
        tweak: nothing,
        glsl: (
            "skinning.glsl",
            "mat4 skin = mat4(0.0);",
            "mat4 skin = mat4(1.0);",
        ),
        wgsl: (
            "var skin = mat4x4<f32>(vec4<f32>(0.0), vec4<f32>(0.0), vec4<f32>(0.0), vec4<f32>(0.0));",
            "var skin = mat4x4<f32>(vec4<f32>(1.0, 0.0, 0.0, 0.0), vec4<f32>(0.0, 1.0, 0.0, 0.0), vec4<f32>(0.0, 0.0, 1.0, 0.0), vec4<f32>(0.0, 0.0, 0.0, 1.0));",
        ),
    },
    Mutation {
        name: "a transposed tangent frame",
        scene: "../practices/p7/p7.toml",
        time: 1.0,
        size: Some([320, 240]),
        tolerance: 12,
        tweak: nothing,
        glsl: (
            "lighting.frag",
            "N = normalize(n.x * T + n.y * B + n.z * N);",
            "N = normalize(vec3(dot(n, T), dot(n, B), dot(n, N)));",
        ),
        wgsl: (
            "N = normalize(n.x * T + n.y * B + n.z * N);",
            "N = normalize(vec3<f32>(dot(n, T), dot(n, B), dot(n, N)));",
        ),
    },
    Mutation {
        name: "two cube faces swapped (+X and -X, the point light's shadow)",
        scene: "scenes/shadow-point.toml",
        time: 0.0,
        size: None,
        tolerance: 4,
        tweak: nothing,
        glsl: (
            "shadow.glsl",
            "{ face = 0; sc = -d.z; tc = -d.y; } else { face = 1; sc = d.z; tc = -d.y; }",
            "{ face = 1; sc = -d.z; tc = -d.y; } else { face = 0; sc = d.z; tc = -d.y; }",
        ),
        wgsl: (
            "{ face = 0; sc = -d.z; tc = -d.y; } else { face = 1; sc = d.z; tc = -d.y; }",
            "{ face = 1; sc = -d.z; tc = -d.y; } else { face = 0; sc = d.z; tc = -d.y; }",
        ),
    },
    Mutation {
        name: "the shadow compare reversed",
        scene: "scenes/shadow-pcf.toml",
        time: 0.0,
        size: None,
        tolerance: 4,
        tweak: nothing,
        glsl: (
            "shadow.glsl",
            "texelFetch(shadowSampler, tap, 0).r >= c.z - b",
            "texelFetch(shadowSampler, tap, 0).r < c.z - b",
        ),
        wgsl: (
            "textureLoad(shadowImage, tap, 0).r >= c.z - b",
            "textureLoad(shadowImage, tap, 0).r < c.z - b",
        ),
    },
    Mutation {
        name: "no shadow bias",
        scene: "scenes/shadow-pcf.toml",
        time: 0.0,
        size: None,
        tolerance: 4,
        tweak: nothing,
        glsl: (
            "shadow.glsl",
            "float b = shadowBias + shadowSlopeBias *",
            "float b = 0.0 * shadowBias + 0.0 * shadowSlopeBias *",
        ),
        wgsl: (
            "let b = u.shadowBias + u.shadowSlopeBias *",
            "let b = 0.0 * u.shadowBias + 0.0 * u.shadowSlopeBias *",
        ),
    },
    // The other built-in programs, one mistake each.
    Mutation {
        name: "unlit: the texture left out",
        scene: "scenes/unlit.toml",
        time: 0.0,
        size: None,
        tolerance: 2,
        tweak: textured_unlit,
        glsl: (
            "unlit.frag",
            "base *= texture(texSampler, ftex);",
            "base *= vec4(1.0);",
        ),
        wgsl: ("base = base * texel;", "base = base * vec4<f32>(1.0);"),
    },
    Mutation {
        name: "depth-only: the occluder pushed to the far plane",
        scene: "scenes/depth-only.toml",
        time: 0.0,
        size: None,
        tolerance: 2,
        tweak: nothing,
        glsl: (
            "depth.vert",
            "    gl_Position = mvp * vec4(vpos, 1.0);",
            "    gl_Position = mvp * vec4(vpos, 1.0);\n    gl_Position.z = gl_Position.w;",
        ),
        wgsl: (
            "let clip = u.mvp * vec4<f32>(vpos, 1.0);",
            "var clip = u.mvp * vec4<f32>(vpos, 1.0);\n    clip.z = clip.w;",
        ),
    },
    Mutation {
        name: "sky box: looked up mirrored (-direction)",
        scene: "../practices/p7/p7.toml",
        time: 1.0,
        size: Some([320, 240]),
        // The scene's widest bar (its minified bricks'): the sky is far
        // from them.
        tolerance: 12,
        tweak: nothing,
        glsl: ("skybox.vert", "fobject = vpos;", "fobject = -vpos;"),
        wgsl: ("out.fobject = vpos;", "out.fobject = -vpos;"),
    },
];

/// A mutation's scene, built and tweaked.
fn world_of(m: &Mutation) -> (World, u32, u32) {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join(m.scene);
    let mut f = farol_scene::SceneFile::load(&file).unwrap_or_else(|e| panic!("{e}"));
    if let Some(size) = m.size {
        f.render.size = size;
    }
    let s = f.build(&file, m.time).unwrap_or_else(|e| panic!("{e}"));
    let mut world = s.world;
    (m.tweak)(&mut world);
    (world, s.width, s.height)
}

/// The oracle's claims on a mutation's (unmutated) frame.
fn claims_of(m: &Mutation) -> OracleImage {
    let (mut world, w, h) = world_of(m);
    let recorded = record(&mut world);
    let clear = recorded
        .passes
        .iter()
        .find(|p| p.target == farol_core::Target::Screen)
        .and_then(|p| p.clear_color)
        .unwrap_or_default()
        .truncate();
    OracleImage::new(&Oracle::with_clear(&recorded.draws, w, h, clear), w, h)
}

/// The shipped GLSL with `m`'s mistake (or none) written in.
fn glsl_loader(m: Option<&Mutation>) -> impl FnMut(&ShaderSource) -> Result<ShaderSource, GlError> {
    move |s: &ShaderSource| {
        Ok(match m {
            Some(m) if s.file.ends_with(m.glsl.0) => {
                assert!(s.text.contains(m.glsl.1), "{}: {:?}", m.name, m.glsl.1);
                ShaderSource::owned(s.file.to_string(), s.text.replace(m.glsl.1, m.glsl.2))
            }
            _ => s.clone(),
        })
    }
}

/// The shipped WGSL with `m`'s mistake (or none) written in.
fn wgsl_loader(
    m: Option<&Mutation>,
) -> impl FnMut(&'static str, &'static str) -> Result<(String, String), WgpuError> {
    move |file: &'static str, text: &'static str| {
        // The file that holds the line (lighting.wgsl, or the skinning it
        // includes); a mistake written nowhere would pass the oracle, and
        // the test would say so.
        Ok(match m {
            Some(m) if text.contains(m.wgsl.0) => (file.into(), text.replace(m.wgsl.0, m.wgsl.1)),
            _ => (file.into(), text.into()),
        })
    }
}

/// Renders `m`'s scene on GL and on wgpu-Vulkan with the programs as they
/// are loaded now.
fn render(
    m: &Mutation,
    gl: (&HeadlessGl, &mut GlRenderer),
    vk: (&Gpu, &mut WgpuRenderer),
) -> [(&'static str, image::RgbaImage); 2] {
    let (mut world, w, h) = world_of(m);
    gl.0.make_current().unwrap();
    let target = OffscreenTarget::new(gl.0.gl.clone(), w, h).unwrap();
    gl.1.render(&mut world, &target).unwrap();
    let gl_img = target.read();
    let (mut world, _, _) = world_of(m);
    let t = farol_wgpu::OffscreenTarget::new(vk.0, w, h);
    vk.1.render(&mut world, &t).unwrap();
    let vk_img = t.read(vk.0).unwrap();
    assert_eq!(vk.0.take_errors(), Vec::<String>::new());
    [("gl (GLSL)", gl_img), ("wgpu-vulkan (WGSL)", vk_img)]
}

#[test]
fn every_mistake_fails_the_per_pixel_oracle_and_the_shipped_programs_pass_it() {
    let gl = HeadlessGl::new().unwrap();
    let mut gl_renderer = GlRenderer::new(gl.gl.clone()).unwrap();
    let vk = Gpu::headless(BackendChoice::Vulkan).unwrap();
    let mut vk_renderer = WgpuRenderer::new(&vk).unwrap();
    let mut table = vec![format!(
        "{:<62} {:<28} {:<19} {:>9} {:>8}",
        "mistake", "scene", "renderer", "beyond", "max"
    )];
    let mut missed = Vec::new();
    let mut scenes_checked: Vec<&str> = Vec::new();
    for m in MUTATIONS {
        let claims = claims_of(m);
        let verdict = |d: &Difference| d.beyond > 0 || d.compared < 500;
        // The control, once a scene: the shipped programs pass.
        if !scenes_checked.contains(&m.scene) {
            scenes_checked.push(m.scene);
            gl.make_current().unwrap();
            gl_renderer.reload_builtins(&mut glsl_loader(None)).unwrap();
            vk_renderer
                .reload_builtins(&vk, &mut wgsl_loader(None))
                .unwrap();
            for (renderer, img) in render(m, (&gl, &mut gl_renderer), (&vk, &mut vk_renderer)) {
                let (d, _) = claims.against(&img, m.tolerance, 0);
                assert!(
                    !verdict(&d),
                    "{}: the shipped programs on {renderer} fail the oracle: {d}",
                    m.scene
                );
            }
        }
        gl.make_current().unwrap();
        gl_renderer
            .reload_builtins(&mut glsl_loader(Some(m)))
            .unwrap_or_else(|e| panic!("{}: the mutated GLSL: {e}", m.name));
        vk_renderer
            .reload_builtins(&vk, &mut wgsl_loader(Some(m)))
            .unwrap_or_else(|e| panic!("{}: the mutated WGSL: {e}", m.name));
        for (renderer, img) in render(m, (&gl, &mut gl_renderer), (&vk, &mut vk_renderer)) {
            let (d, _) = claims.against(&img, m.tolerance, 0);
            let caught = verdict(&d);
            table.push(format!(
                "{:<62} {:<28} {:<19} {:>9} {:>5}/255 {}",
                m.name,
                PathBuf::from(m.scene)
                    .file_name()
                    .unwrap()
                    .to_string_lossy(),
                renderer,
                format!("{}/{}", d.beyond, d.compared),
                d.max,
                if caught { "caught" } else { "MISSED" }
            ));
            if !caught {
                missed.push(format!("{} on {renderer}: {d}", m.name));
            }
        }
    }
    println!("{}", table.join("\n"));
    assert!(
        missed.is_empty(),
        "mistakes the oracle did not catch:\n{}",
        missed.join("\n")
    );
}

/// A mistake in a CPU program for the reference.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum CpuMistake {
    /// None: the formula as the brief states it (the control).
    None,
    Phong,
    UnnormalizedLight,
    WorldSpaceView,
    DirectionalAttenuation,
    /// The normal by `modelView`, not its inverse transpose (the course's
    /// Practice-7 students).
    NoNormalMatrix,
    /// `mat4(1) + Σ wᵢ·Mᵢ` (the course's Practice-9 students).
    IdentitySkin,
}

/// The lighting program's interface with one mistake: the vertex stage the
/// shipped one (or the mistaken one), the fragment the Practice-5 formula
/// written here, in eye space, for untextured materials and lights without
/// a range or a cone (the scenes it draws).
/// `skinned`: the skinned interface, the vertex skinned from zero (from the
/// identity with [`CpuMistake::IdentitySkin`]).
#[derive(Debug)]
pub(crate) struct Mutant {
    pub(crate) mistake: CpuMistake,
    pub(crate) skinned: bool,
}

impl CpuProgram for Mutant {
    fn interface(&self) -> &'static ProgramInterface {
        if self.skinned {
            &SKINNED_LIGHTING
        } else {
            &LIGHTING
        }
    }
    fn vertex(&self, u: &UniformBlock, input: &VertexInput) -> Varying {
        match self.mistake {
            CpuMistake::NoNormalMatrix => Varying {
                normal: (Mat3::from_mat4(u.mat4(UniformId::MODEL_VIEW)) * input.vertex.normal)
                    .normalize(),
                ..Lighting.vertex(u, input)
            },
            _ if self.skinned => {
                let from_identity = self.mistake == CpuMistake::IdentitySkin;
                let mut m = if from_identity {
                    Mat4::IDENTITY
                } else {
                    Mat4::ZERO
                };
                let mut bound = false;
                for (&i, &w) in input.skin.indices.iter().zip(&input.skin.weights) {
                    if i >= 0 {
                        m += u.mat4(UniformId::anim_matrix(i as usize)) * w;
                        bound = true;
                    }
                }
                if !bound {
                    m = Mat4::IDENTITY;
                }
                let mut posed = *input;
                posed.vertex.position = (m * input.vertex.position.extend(1.0)).truncate();
                posed.vertex.normal =
                    Mat3::from_mat4(m).inverse().transpose() * input.vertex.normal;
                Lighting.vertex(u, &posed)
            }
            _ => Lighting.vertex(u, input),
        }
    }
    fn fragment(&self, r: &Resources<'_>, input: &FragmentInput) -> Vec4 {
        let u = r.uniforms;
        let base = u.vec4(UniformId::MATERIAL_COLOR) * input.color;
        if r.lights.is_empty() {
            return base;
        }
        let n = input.normal.normalize();
        let p = input.eye;
        let v = if self.mistake == CpuMistake::WorldSpaceView {
            (u.mat3(UniformId::EYE_TO_WORLD) * p).normalize()
        } else {
            p.normalize()
        };
        let shininess = u.float(UniformId::SHININESS);
        let mut diffuse = u.vec3(UniformId::AMBIENT);
        let mut specular = 0.0;
        for light in r.lights {
            let mut l = light.vector.truncate();
            let mut att = 1.0;
            if light.vector.w == 1.0 {
                l -= p;
                att = 1.0 / (1.0 + light.linear_attenuation * l.length());
            } else if self.mistake == CpuMistake::DirectionalAttenuation {
                att = 1.0 / (1.0 + light.linear_attenuation * l.length());
            }
            if self.mistake != CpuMistake::UnnormalizedLight {
                l = l.normalize();
            }
            let n_dot_l = n.dot(l).max(0.0);
            diffuse += n_dot_l * light.color * att;
            if shininess > 0.0 && n_dot_l > 0.0 {
                let s = if self.mistake == CpuMistake::Phong {
                    let reflected = l - 2.0 * n.dot(l) * n;
                    reflected.dot(v).max(0.0)
                } else {
                    n.dot((l - v).normalize()).max(0.0)
                };
                specular += s.powf(shininess) * att;
            }
        }
        base * diffuse.extend(1.0) + Vec4::new(specular, specular, specular, 0.0)
    }
}

/// `world` with every model's parts drawn by `shader`.
fn drawn_by(world: &mut World, shader: ShaderHandle) {
    let ids: Vec<_> = world
        .entities()
        .filter(|(_, e)| e.as_model().is_some())
        .map(|(id, _)| id)
        .collect();
    for id in ids {
        let model = world.get_mut(id).unwrap().as_model_mut().unwrap();
        let mut mesh = farol_core::Mesh::clone(&model.mesh);
        for part in &mut mesh.parts {
            part.material.set_shader(Some(shader));
        }
        model.mesh = std::sync::Arc::new(mesh);
    }
}

/// The scene a CPU mistake shows on (from [`MUTATIONS`]'s, by name).
const CPU_MUTATIONS: &[(CpuMistake, &str)] = &[
    (CpuMistake::Phong, "Phong instead of Blinn-Phong"),
    (
        CpuMistake::UnnormalizedLight,
        "the light vector not normalized",
    ),
    (CpuMistake::WorldSpaceView, "a world-space view vector"),
    (
        CpuMistake::DirectionalAttenuation,
        "attenuation on a directional light",
    ),
    (
        CpuMistake::IdentitySkin,
        "skinning from the identity (the course's)",
    ),
    (
        CpuMistake::NoNormalMatrix,
        "the normal matrix left out (the course's P7)",
    ),
];

#[test]
fn every_mistake_in_a_cpu_program_fails_the_per_pixel_oracle_on_the_reference() {
    let cases = CPU_MUTATIONS.iter().map(|&(mistake, name)| {
        let m = MUTATIONS.iter().find(|m| m.name == name).unwrap();
        (mistake, m)
    });
    let mut table = Vec::new();
    let mut missed = Vec::new();
    for (mistake, m) in cases {
        let claims = claims_of(m);
        let skinned = mistake == CpuMistake::IdentitySkin;
        let draw = |mistake: CpuMistake| {
            let (mut world, w, h) = world_of(m);
            let mut reference = ReferenceRenderer::new(w, h);
            let shader = reference.add_program(Box::new(Mutant { mistake, skinned }));
            drawn_by(&mut world, shader);
            let img = reference.render(&mut world).unwrap();
            claims.against(&img, m.tolerance, 0).0
        };
        // The control: the program written here, without its mistake.
        let d = draw(CpuMistake::None);
        assert!(
            d.beyond == 0 && d.compared >= 500,
            "{}: the CPU program without a mistake fails the oracle: {d}",
            m.scene
        );
        let d = draw(mistake);
        let caught = d.beyond > 0 || d.compared < 500;
        table.push(format!(
            "{:<62} {:<28} {:<19} {:>9} {:>5}/255 {}",
            m.name,
            PathBuf::from(m.scene)
                .file_name()
                .unwrap()
                .to_string_lossy(),
            "reference (CPU)",
            format!("{}/{}", d.beyond, d.compared),
            d.max,
            if caught { "caught" } else { "MISSED" }
        ));
        if !caught {
            missed.push(format!("{mistake:?}: {d}"));
        }
    }
    println!("{}", table.join("\n"));
    assert!(
        missed.is_empty(),
        "CPU mistakes the oracle did not catch:\n{}",
        missed.join("\n")
    );
}

/// Which of the reference's other built-in programs a mutant stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Other {
    Unlit,
    DepthOnly,
    Sky,
}

/// The reference's other built-in programs, each shipped CPU program with
/// one mistake written over it (`mistaken`) or as shipped (the control):
/// the unlit texture left out, the depth-only occluder pushed to the far
/// plane, the sky looked up mirrored.
#[derive(Debug)]
struct OtherMutant {
    program: Other,
    mistaken: bool,
}

impl CpuProgram for OtherMutant {
    fn interface(&self) -> &'static ProgramInterface {
        match self.program {
            Other::Unlit => &farol_core::program::UNLIT,
            Other::DepthOnly => &farol_core::program::DEPTH_ONLY,
            Other::Sky => &farol_core::program::SKYBOX,
        }
    }
    fn vertex(&self, u: &UniformBlock, input: &VertexInput) -> Varying {
        use farol_reference::programs::{DepthOnly, Skybox, Unlit};
        match (self.program, self.mistaken) {
            (Other::Unlit, _) => Unlit.vertex(u, input),
            (Other::DepthOnly, false) => DepthOnly.vertex(u, input),
            (Other::DepthOnly, true) => {
                let shipped = DepthOnly.vertex(u, input);
                let c = shipped.clip;
                Varying {
                    clip: Vec4::new(c.x, c.y, c.w, c.w),
                    ..shipped
                }
            }
            (Other::Sky, false) => Skybox.vertex(u, input),
            (Other::Sky, true) => {
                let shipped = Skybox.vertex(u, input);
                Varying {
                    object: -shipped.object,
                    ..shipped
                }
            }
        }
    }
    fn fragment(&self, r: &Resources<'_>, input: &FragmentInput) -> Vec4 {
        use farol_reference::programs::{DepthOnly, Skybox, Unlit};
        match (self.program, self.mistaken) {
            (Other::Unlit, true) => r.uniforms.vec4(UniformId::MATERIAL_COLOR) * input.color,
            (Other::Unlit, false) => Unlit.fragment(r, input),
            (Other::DepthOnly, _) => DepthOnly.fragment(r, input),
            (Other::Sky, _) => Skybox.fragment(r, input),
        }
    }
}

#[test]
fn every_mistake_in_another_cpu_program_fails_the_per_pixel_oracle_on_the_reference() {
    let cases = [
        (Other::Unlit, "unlit: the texture left out"),
        (
            Other::DepthOnly,
            "depth-only: the occluder pushed to the far plane",
        ),
        (Other::Sky, "sky box: looked up mirrored (-direction)"),
    ];
    let mut missed = Vec::new();
    for (program, name) in cases {
        let m = MUTATIONS.iter().find(|m| m.name == name).unwrap();
        let claims = claims_of(m);
        let draw = |mistaken: bool| {
            let (mut world, w, h) = world_of(m);
            let mut reference = ReferenceRenderer::new(w, h);
            let shader = reference.add_program(Box::new(OtherMutant { program, mistaken }));
            // Given to the parts it stands for, a user's program in their
            // place: the sky's, the unlit ones, the depth-only ones.
            let ids: Vec<_> = world.entities().map(|(id, _)| id).collect();
            for id in ids {
                let e = world.get_mut(id).unwrap();
                let model = if program == Other::Sky {
                    e.as_skybox_mut()
                } else {
                    e.as_model_mut()
                };
                let Some(model) = model else { continue };
                let mut mesh = farol_core::Mesh::clone(&model.mesh);
                for part in &mut mesh.parts {
                    let stands_for = match program {
                        Other::Sky => true,
                        Other::Unlit => !part.material.lighting(),
                        Other::DepthOnly => {
                            part.material.builtin_program() == Some(farol_core::Builtin::DepthOnly)
                        }
                    };
                    if stands_for {
                        part.material.set_shader(Some(shader));
                    }
                }
                model.mesh = std::sync::Arc::new(mesh);
            }
            let img = reference.render(&mut world).unwrap();
            claims.against(&img, m.tolerance, 0).0
        };
        let d = draw(false);
        assert!(
            d.beyond == 0 && d.compared >= 500,
            "{name}: the shipped CPU program, given as a user's, fails the oracle: {d}"
        );
        let d = draw(true);
        let caught = d.beyond > 0 || d.compared < 500;
        println!(
            "{name:<62} reference (CPU) {}/{} {:>5}/255 {}",
            d.beyond,
            d.compared,
            d.max,
            if caught { "caught" } else { "MISSED" }
        );
        if !caught {
            missed.push(format!("{name}: {d}"));
        }
    }
    assert!(missed.is_empty(), "{}", missed.join("\n"));
}
