//! Both shader languages against core's uniform layout, by naga's front ends:
//! the GLSL (glsl-in) and the WGSL (wgsl-in) declare exactly core's uniforms —
//! the same names, the same types, the same MAX_LIGHTS.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::collections::BTreeMap;

use farol_core::uniforms::{GLOBAL_UNIFORMS, LIGHT_ARRAY, LIGHT_FIELDS, MAX_LIGHTS, UniformType};
use naga::{ArraySize, ScalarKind, TypeInner, VectorSize};

/// A type as a short, comparable name: "mat4", "vec3", "int", "sampler2D", "Light[16]".
fn type_name(module: &naga::Module, ty: naga::Handle<naga::Type>) -> String {
    match &module.types[ty].inner {
        TypeInner::Scalar(s) if s.kind == ScalarKind::Sint => "int".into(),
        TypeInner::Scalar(s) if s.kind == ScalarKind::Float => "float".into(),
        TypeInner::Vector {
            size: VectorSize::Tri,
            ..
        } => "vec3".into(),
        TypeInner::Vector {
            size: VectorSize::Quad,
            ..
        } => "vec4".into(),
        TypeInner::Matrix {
            columns: VectorSize::Tri,
            ..
        } => "mat3".into(),
        TypeInner::Matrix {
            columns: VectorSize::Quad,
            ..
        } => "mat4".into(),
        TypeInner::Image { .. } | TypeInner::Sampler { .. } => "sampler2D".into(),
        TypeInner::Array {
            base,
            size: ArraySize::Constant(n),
            ..
        } => format!("{}[{n}]", type_name(module, *base)),
        TypeInner::Struct { members, .. } => {
            let fields: Vec<String> = members
                .iter()
                .map(|m| {
                    format!(
                        "{} {}",
                        type_name(module, m.ty),
                        m.name.as_deref().unwrap_or("")
                    )
                })
                .collect();
            format!("{{{}}}", fields.join("; "))
        }
        other => format!("{other:?}"),
    }
}

/// What core's layout says, in the same words.
fn expected() -> BTreeMap<String, String> {
    let mut m: BTreeMap<String, String> = GLOBAL_UNIFORMS
        .iter()
        .map(|d| (d.name.to_owned(), d.ty.glsl().to_owned()))
        .collect();
    let light: Vec<String> = LIGHT_FIELDS
        .iter()
        .map(|d| format!("{} {}", d.ty.glsl(), d.name))
        .collect();
    m.insert(
        LIGHT_ARRAY.into(),
        format!("{{{}}}[{MAX_LIGHTS}]", light.join("; ")),
    );
    m
}

#[test]
fn glsl_declares_exactly_cores_layout() {
    let mut found = BTreeMap::new();
    for (stage, source) in [
        (naga::ShaderStage::Vertex, farol_gl::LIGHTING_VERT.text),
        (naga::ShaderStage::Fragment, farol_gl::LIGHTING_FRAG.text),
    ] {
        // naga's GLSL front end reads Vulkan-flavoured GLSL: give it the version it
        // knows, a binding for each plain uniform (it wants one), core's
        // MAX_LIGHTS (as the GL backend does), and — since it does not implement
        // combined samplers — `sampler2D x` as a `texture2D x` plus a separate
        // sampler. Nothing else of the source changes.
        let mut binding = 0;
        let text: String = source
            .replacen(
                "#version 330 core",
                &format!("#version 450 core\n#define MAX_LIGHTS {MAX_LIGHTS}"),
                1,
            )
            .replace(
                "uniform sampler2D texSampler;",
                "uniform texture2D texSampler;\nuniform sampler naga_separate_sampler;",
            )
            .replace(
                "texture(texSampler,",
                "texture(sampler2D(texSampler, naga_separate_sampler),",
            )
            .lines()
            .map(|line| match line.strip_prefix("uniform ") {
                Some(rest) => {
                    binding += 1;
                    format!("layout(set = 0, binding = {binding}) uniform {rest}\n")
                }
                None => format!("{line}\n"),
            })
            .collect();
        let mut frontend = naga::front::glsl::Frontend::default();
        let module = frontend
            .parse(&naga::front::glsl::Options::from(stage), &text)
            .unwrap_or_else(|e| panic!("{stage:?}: {}", e.emit_to_string(&text)));
        for (_, var) in module.global_variables.iter() {
            if matches!(
                var.space,
                naga::AddressSpace::Uniform | naga::AddressSpace::Handle
            ) {
                // Plain uniforms come wrapped in naga's default uniform block.
                match &module.types[var.ty].inner {
                    TypeInner::Struct { members, .. }
                        if var.name.is_none() || var.name.as_deref() == Some("") =>
                    {
                        for m in members {
                            found.insert(
                                m.name.clone().unwrap_or_default(),
                                type_name(&module, m.ty),
                            );
                        }
                    }
                    _ if var.name.as_deref() == Some("naga_separate_sampler") => {}
                    _ => {
                        found.insert(
                            var.name.clone().unwrap_or_default(),
                            type_name(&module, var.ty),
                        );
                    }
                }
            }
        }
    }
    assert_eq!(found, expected());
}

#[test]
fn wgsl_declares_exactly_cores_layout() {
    let text = farol_wgpu::with_defines(farol_wgpu::LIGHTING_WGSL);
    let module = naga::front::wgsl::parse_str(&text).unwrap();
    let mut found = BTreeMap::new();
    for (_, var) in module.global_variables.iter() {
        match var.space {
            naga::AddressSpace::Uniform => {
                let TypeInner::Struct { members, .. } = &module.types[var.ty].inner else {
                    panic!("the uniform is not a struct")
                };
                for m in members {
                    found.insert(m.name.clone().unwrap_or_default(), type_name(&module, m.ty));
                }
            }
            naga::AddressSpace::Handle if var.name.as_deref() == Some("texSampler") => {
                found.insert("texSampler".into(), "sampler2D".into());
            }
            _ => {}
        }
    }
    assert_eq!(found, expected());
    // The sampler is the one declaration outside the block.
    assert!(
        GLOBAL_UNIFORMS
            .iter()
            .filter(|d| d.ty == UniformType::Sampler2D)
            .count()
            == 1
    );
}
