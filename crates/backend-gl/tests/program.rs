//! The GL program contract: core's layout as GL reflects it, typed errors.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::collections::BTreeSet;

use farol_core::uniforms::{GLOBAL_UNIFORMS, LIGHT_FIELDS, MAX_LIGHTS, UniformId, UniformType};
use farol_gl::{GlError, GlProgram, GlRenderer, GlTexture, HeadlessGl, ShaderSource};

fn gl_type(t: UniformType) -> u32 {
    match t {
        UniformType::Int => glow::INT,
        UniformType::Float => glow::FLOAT,
        UniformType::Vec3 => glow::FLOAT_VEC3,
        UniformType::Vec4 => glow::FLOAT_VEC4,
        UniformType::Mat3 => glow::FLOAT_MAT3,
        UniformType::Mat4 => glow::FLOAT_MAT4,
        UniformType::Sampler2D => glow::SAMPLER_2D,
    }
}

#[test]
fn lighting_program_declares_exactly_cores_layout() {
    let ctx = HeadlessGl::new().unwrap();
    let program = GlProgram::lighting(ctx.gl.clone()).unwrap();
    // GL reports struct-array members one by one: lights[0].vector, ...
    let active: BTreeSet<(String, u32)> = program
        .active_uniforms()
        .into_iter()
        .map(|(name, ty, size)| {
            assert_eq!(size, 1, "{name}");
            (name, ty)
        })
        .collect();
    let expected: BTreeSet<(String, u32)> = UniformId::all()
        .map(|id| (id.name().to_owned(), gl_type(id.ty())))
        .collect();
    assert_eq!(active, expected);
    assert_eq!(
        expected.len(),
        GLOBAL_UNIFORMS.len() + MAX_LIGHTS * LIGHT_FIELDS.len()
    );
    use farol_core::Shader;
    for id in UniformId::all() {
        assert!(program.uniform_location(id).is_some(), "{id:?}");
    }
    assert!(program.location("noSuchUniform").is_none());
    assert!(
        ctx.debug.problems().is_empty(),
        "{:?}",
        ctx.debug.problems()
    );
}

#[test]
fn syntax_error_is_a_typed_error_with_the_log_and_the_file() {
    let ctx = HeadlessGl::new().unwrap();
    let broken = ShaderSource::new(
        "broken.frag",
        "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1.0) }\n",
    );
    let err = GlProgram::new(ctx.gl.clone(), &farol_gl::LIGHTING_VERT, &broken).unwrap_err();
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
    let err = GlProgram::new(ctx.gl.clone(), &farol_gl::LIGHTING_VERT, &lonely).unwrap_err();
    assert!(matches!(err, GlError::Link { .. }), "{err}");
}

#[test]
fn missing_or_unreadable_texture_is_a_typed_error_naming_the_path() {
    let ctx = HeadlessGl::new().unwrap();
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"));
    let missing = dir.join("no-such-texture.png");
    let err = GlTexture::load(ctx.gl.clone(), &missing).unwrap_err();
    assert!(
        matches!(&err, GlError::Texture { path, .. } if path == &missing),
        "{err}"
    );
    assert!(err.to_string().contains("no-such-texture.png"));
    let garbage = dir.join("garbage.png");
    std::fs::write(&garbage, b"this is not an image").unwrap();
    let err = GlTexture::load(ctx.gl.clone(), &garbage).unwrap_err();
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
        renderer.prepare(&mesh),
        Err(GlError::Texture { .. })
    ));
}
