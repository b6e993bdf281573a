//! The GL program contract: core's layout as GL reflects it, typed errors.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::collections::BTreeSet;

use farol_core::uniforms::{UniformId, UniformType};
use farol_core::{Builtin, SamplerKind};
use farol_gl::{GlError, GlProgram, GlRenderer, GlTexture, HeadlessGl, ShaderSource};

fn gl_type(t: UniformType) -> u32 {
    match t {
        UniformType::Int => glow::INT,
        UniformType::Float => glow::FLOAT,
        UniformType::Vec2 => glow::FLOAT_VEC2,
        UniformType::Vec3 => glow::FLOAT_VEC3,
        UniformType::Vec4 => glow::FLOAT_VEC4,
        UniformType::Mat3 => glow::FLOAT_MAT3,
        UniformType::Mat4 => glow::FLOAT_MAT4,
    }
}

/// The lighting program's members only its maps variant reads.
const PRACTICE7_ONLY: [&str; 10] = [
    "useNormalTexture",
    "normalScale",
    "useReflectTexture",
    "useRefractTexture",
    "refractCoef",
    "eyeToWorld",
    "normalSampler",
    "reflectSampler",
    "refractSampler",
    "cubeSampler",
];

/// The lighting program's members only its shadow variants read.
const PRACTICE8_ONLY: [&str; 11] = [
    "shadowMatrix",
    "shadowLight",
    "shadowBias",
    "shadowSlopeBias",
    "shadowPcf",
    "shadowSampler",
    "pointShadowLight",
    "pointShadowNear",
    "pointShadowFar",
    "pointShadowBias",
    "pointShadowSampler",
];

/// The light buffer's uniforms, which only the clustered variants read.
const CLUSTERED_ONLY: [&str; 6] = [
    "clusterProjection",
    "clusterGrid",
    "clusterDepth",
    "clusterLights",
    "clusterLightBase",
    "clusterCellBase",
];

/// Whether `builtin` leaves `name` unused: a member of a part it does not compile in.
fn compiled_out(builtin: Builtin, name: &str) -> bool {
    // The point light's cube looks up by world direction: eyeToWorld.
    let shared = name == "eyeToWorld" && builtin.shadows() == Some(true);
    (builtin.maps() == Some(false) && PRACTICE7_ONLY.contains(&name) && !shared)
        || (builtin.shadows() == Some(false) && PRACTICE8_ONLY.contains(&name))
        || (builtin.clustered() == Some(false) && CLUSTERED_ONLY.contains(&name))
}

#[test]
fn each_builtin_program_declares_exactly_its_interface() {
    let ctx = HeadlessGl::new().unwrap();
    for builtin in Builtin::ALL {
        let interface = builtin.interface();
        let program = GlProgram::builtin(ctx.gl.clone(), builtin).unwrap();
        // GL reports struct-array members one by one: lights[0].vector, ...
        // An array is reported once, as `name[0]` with its size: each
        // element counts (the skinned variants' animMatrices[64]).
        let active: BTreeSet<(String, u32)> = program
            .active_uniforms()
            .into_iter()
            .flat_map(|(name, ty, size)| {
                let base = name.strip_suffix("[0]").filter(|_| size > 1);
                match base {
                    Some(base) => (0..size)
                        .map(|i| (format!("{base}[{i}]"), ty))
                        .collect::<Vec<_>>(),
                    None => {
                        assert_eq!(size, 1, "{name}");
                        vec![(name, ty)]
                    }
                }
            })
            .collect();
        let expected: BTreeSet<(String, u32)> = interface
            .uniform_ids()
            .map(|id| (id.name().to_owned(), gl_type(id.ty())))
            .chain(interface.samplers.iter().map(|s| {
                let ty = match s.kind {
                    SamplerKind::Cube => glow::SAMPLER_CUBE,
                    SamplerKind::Texture2D | SamplerKind::Depth => glow::SAMPLER_2D,
                };
                (s.name.to_owned(), ty)
            }))
            // The clustered variants' two buffer textures (the debug
            // program's light count, the cluster buffer alone).
            .chain(
                (builtin.clustered() == Some(true))
                    .then(|| {
                        [
                            (
                                farol_core::program::LIGHT_BUFFER.to_owned(),
                                glow::SAMPLER_BUFFER,
                            ),
                            (
                                farol_core::program::CLUSTER_BUFFER.to_owned(),
                                glow::UNSIGNED_INT_SAMPLER_BUFFER,
                            ),
                        ]
                    })
                    .into_iter()
                    .flatten()
                    .filter(|(name, _)| {
                        interface.lights || name != farol_core::program::LIGHT_BUFFER
                    }),
            )
            // The lighting program without maps does not use Practice 7's
            // members, without the shadow map Practice 8's, without the
            // light buffer its uniforms: GL reports them inactive.
            .filter(|(name, _)| !compiled_out(builtin, name))
            .collect();
        assert_eq!(active, expected, "{}", builtin.name());
        use farol_core::Shader;
        for id in UniformId::all() {
            let unused = compiled_out(builtin, id.name());
            assert_eq!(
                program.uniform_location(id).is_some(),
                interface.uses(id) && !unused,
                "{}: {id:?}",
                interface.name
            );
        }
        assert!(program.location("noSuchUniform").is_none());
    }
    assert!(
        ctx.debug.problems().is_empty(),
        "{:?}",
        ctx.debug.problems()
    );
}

/// A shipped stage as a user's program is written: its declarations
/// (generated from the interface for the built-ins) written out.
fn declared(program: Builtin, vertex: bool, source: &ShaderSource) -> ShaderSource {
    farol_gl::with_declarations(program, vertex, source).unwrap()
}

#[test]
fn a_program_that_does_not_match_its_interface_is_refused_naming_the_member() {
    let ctx = HeadlessGl::new().unwrap();
    // The lighting sources are not an unlit program: normalMatrix (and the
    // rest of the lighting block) is not the unlit interface's.
    let err = GlProgram::new(
        ctx.gl.clone(),
        &farol_core::program::UNLIT,
        &declared(Builtin::Lighting, true, &farol_gl::LIGHTING_VERT),
        &declared(Builtin::Lighting, false, &farol_gl::LIGHTING_FRAG),
    )
    .unwrap_err();
    match &err {
        GlError::Interface {
            program, member, ..
        } => {
            assert_eq!(*program, "unlit");
            assert!(UniformId::from_name(member).is_some(), "{member}");
            assert!(!farol_core::program::UNLIT.uses(UniformId::from_name(member).unwrap()));
        }
        other => panic!("expected an interface error, got {other}"),
    }
    assert!(err.to_string().contains("lighting.vert"), "{err}");
    // A uniform of the right name and the wrong type.
    let wrong = ShaderSource::new(
        "wrong.frag",
        "#version 330 core\nuniform vec3 materialColor;\nout vec4 c;\nvoid main() { c = vec4(materialColor, 1.0); }\n",
    );
    let err = GlProgram::new(
        ctx.gl.clone(),
        &farol_core::program::UNLIT,
        &declared(Builtin::Unlit, true, &farol_gl::UNLIT_VERT),
        &wrong,
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("materialColor") && err.contains("vec4"),
        "{err}"
    );
    // The depth-only sources are a program of every interface that has mvp
    // and a position: GL cannot tell an unused declared uniform from an
    // absent one.
    GlProgram::new(
        ctx.gl.clone(),
        &farol_core::program::UNLIT,
        &declared(Builtin::DepthOnly, true, &farol_gl::DEPTH_VERT),
        &declared(Builtin::DepthOnly, false, &farol_gl::DEPTH_FRAG),
    )
    .unwrap();
}

#[test]
fn syntax_error_is_a_typed_error_with_the_log_and_the_file() {
    let ctx = HeadlessGl::new().unwrap();
    let broken = ShaderSource::new(
        "broken.frag",
        "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1.0) }\n",
    );
    let err = GlProgram::new(
        ctx.gl.clone(),
        &farol_core::program::LIGHTING,
        &declared(Builtin::Lighting, true, &farol_gl::LIGHTING_VERT),
        &broken,
    )
    .unwrap_err();
    match &err {
        GlError::Compile { file, stage, log } => {
            assert_eq!(file, "broken.frag");
            assert_eq!(*stage, "fragment");
            assert!(!log.trim().is_empty());
            // The log's line numbers are the file's: the injected define does not shift them.
            assert!(log.contains(":3") || log.contains("(3)"), "{log}");
        }
        other => panic!("expected a compile error, got {other}"),
    }
    assert!(
        err.to_string()
            .starts_with("broken.frag: the fragment shader does not compile")
    );
    // A link error: a function declared but defined nowhere.
    let lonely = ShaderSource::new(
        "lonely.frag",
        "#version 330 core\nvec4 elsewhere();\nout vec4 c;\nvoid main() { c = elsewhere(); }\n",
    );
    let err = GlProgram::new(
        ctx.gl.clone(),
        &farol_core::program::LIGHTING,
        &declared(Builtin::Lighting, true, &farol_gl::LIGHTING_VERT),
        &lonely,
    )
    .unwrap_err();
    assert!(matches!(err, GlError::Link { .. }), "{err}");
}

#[test]
fn missing_or_unreadable_texture_is_a_typed_error_naming_the_path() {
    let ctx = HeadlessGl::new().unwrap();
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"));
    let missing = dir.join("no-such-texture.png");
    let err =
        GlTexture::load(ctx.gl.clone(), farol_gpu::texture::ImageRef::File(&missing)).unwrap_err();
    assert!(
        matches!(&err, GlError::Texture { path, .. } if path == &missing),
        "{err}"
    );
    assert!(err.to_string().contains("no-such-texture.png"));
    let garbage = dir.join("garbage.png");
    std::fs::write(&garbage, b"this is not an image").unwrap();
    let err =
        GlTexture::load(ctx.gl.clone(), farol_gpu::texture::ImageRef::File(&garbage)).unwrap_err();
    assert!(
        matches!(&err, GlError::Texture { path, .. } if path == &garbage),
        "{err}"
    );
    // The renderer surfaces it when a model is prepared.
    let mut renderer = GlRenderer::new(ctx.gl.clone()).unwrap();
    let mut material = farol_core::Material::new();
    material.set_texture(Some(farol_core::TextureSource::Image(missing.clone())));
    let mut mesh = farol_core::Mesh::new();
    let v = farol_core::Vertex::default();
    mesh.add_buffer(
        std::sync::Arc::new(farol_core::Buffer::new(vec![v; 3], vec![0, 1, 2]).unwrap()),
        material,
    );
    assert!(matches!(
        renderer.upload(&mesh),
        Err(GlError::Texture { .. })
    ));
}

#[test]
fn an_include_inside_an_if_block_is_refused_naming_the_file_and_line() {
    // The driver would skip the `#line`s around it with the block: errors
    // past it would name the wrong lines.
    let text = "#version 330 core\n#if FAROL_SKINNING\n#include \"skinning.glsl\"\n#endif\nvoid main() {}\n";
    let source = ShaderSource::owned("mine.vert".to_owned(), text.to_owned());
    let err = farol_gl::resolve_includes(&source, &mut |s| Ok(s.clone())).unwrap_err();
    let message = err.to_string();
    assert!(
        message.contains("mine.vert:3:") && message.contains("#if"),
        "{message}"
    );
    // Outside the block it is resolved.
    let text = "#version 330 core\n#include \"skinning.glsl\"\nvoid main() {}\n";
    let source = ShaderSource::owned("mine.vert".to_owned(), text.to_owned());
    let resolved = farol_gl::resolve_includes(&source, &mut |s| Ok(s.clone())).unwrap();
    assert!(
        resolved
            .text
            .contains("// farol: shaders/glsl/skinning.glsl")
    );
}
