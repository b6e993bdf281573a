//! Every shipped program, in both shader languages, against its interface
//! (`farol_core::program`), by naga's front ends: the GLSL (glsl-in) and the
//! WGSL (wgsl-in) of each built-in program declare exactly its uniforms and
//! samplers — the same names, the same types, the same MAX_LIGHTS — and read
//! exactly its vertex attributes.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::collections::BTreeMap;

use farol_core::uniforms::{LIGHT_ARRAY, LIGHT_FIELDS, MAX_LIGHTS};
use farol_core::{Builtin, ProgramInterface};
use naga::{ArraySize, ScalarKind, TypeInner, VectorSize};

/// A type as a short, comparable name: "mat4", "vec3", "int", "sampler2D", "Light[16]".
fn type_name(module: &naga::Module, ty: naga::Handle<naga::Type>) -> String {
    match &module.types[ty].inner {
        TypeInner::Scalar(s) if s.kind == ScalarKind::Sint => "int".into(),
        TypeInner::Scalar(s) if s.kind == ScalarKind::Float => "float".into(),
        TypeInner::Vector {
            size: VectorSize::Bi,
            ..
        } => "vec2".into(),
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
        TypeInner::Image {
            dim: naga::ImageDimension::Cube,
            ..
        } => "samplerCube".into(),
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

/// What the interface says, in the same words: uniforms and samplers.
fn expected(interface: &ProgramInterface) -> BTreeMap<String, String> {
    let mut m: BTreeMap<String, String> = interface
        .uniforms
        .iter()
        .map(|id| {
            let d = id.decl();
            let ty = if d.len > 1 {
                format!("{}[{}]", d.ty.glsl(), d.len)
            } else {
                d.ty.glsl().to_owned()
            };
            (d.name.to_owned(), ty)
        })
        .chain(
            interface
                .samplers
                .iter()
                .map(|s| (s.name.to_owned(), s.kind.glsl().to_owned())),
        )
        .collect();
    if interface.lights {
        let light: Vec<String> = LIGHT_FIELDS
            .iter()
            .map(|d| format!("{} {}", d.ty.glsl(), d.name))
            .collect();
        m.insert(
            LIGHT_ARRAY.into(),
            format!("{{{}}}[{MAX_LIGHTS}]", light.join("; ")),
        );
    }
    m
}

/// The interface's vertex attributes as `(location, name, type)`.
fn expected_attributes(interface: &ProgramInterface) -> Vec<(u32, String)> {
    let mut v: Vec<_> = interface
        .attributes
        .iter()
        .map(|a| (a.location(), format!("vec{}", a.components())))
        .collect();
    v.sort();
    v
}

/// naga's GLSL front end reads Vulkan-flavoured GLSL: give it the version it
/// knows, a binding for each plain uniform (it wants one), core's MAX_LIGHTS
/// and MAX_BONES and the program's own `#define`s (as the GL backend does), and — since it does not implement combined
/// samplers — `sampler2D x` as a `texture2D x` plus a separate sampler (and
/// `samplerCube x` as a `textureCube x`).
/// Nothing else of the source changes.
fn parse_glsl(stage: naga::ShaderStage, source: &str, defines: &str) -> naga::Module {
    let mut binding = 0;
    let mut text = source.replacen(
        "#version 330 core",
        &format!(
            "#version 450 core\n#define MAX_LIGHTS {MAX_LIGHTS}\n#define MAX_BONES {}\n{defines}",
            farol_core::uniforms::MAX_BONES
        ),
        1,
    );
    // Nor buffer textures: the clustered variants' light buffers become
    // storage blocks read through a function of the same shape.
    for (ty, name, element, read) in [
        (
            "samplerBuffer",
            farol_core::program::LIGHT_BUFFER,
            "vec4",
            "vec4",
        ),
        (
            "usamplerBuffer",
            farol_core::program::CLUSTER_BUFFER,
            "uint",
            "uvec4",
        ),
    ] {
        text = text.replace(
            &format!("uniform {ty} {name};"),
            &format!(
                "layout(std430, set = 1, binding = {}) readonly buffer {name}Block {{ {element} {name}Data[]; }};\n{read} {name}Fetch(int i) {{ return {read}({name}Data[i]); }}",
                if element == "vec4" { 0 } else { 1 }
            ),
        );
        text = text.replace(&format!("texelFetch({name}, "), &format!("{name}Fetch("));
    }
    for line in text.clone().lines() {
        for (sampler, texture) in [("sampler2D", "texture2D"), ("samplerCube", "textureCube")] {
            if let Some(name) = line
                .strip_prefix(&format!("uniform {sampler} "))
                .and_then(|r| r.strip_suffix(';'))
            {
                text = text.replace(
                    line,
                    &format!("uniform {texture} {name};\nuniform sampler naga_separate_sampler;"),
                );
                for call in ["texture", "textureLod", "texelFetch", "textureSize"] {
                    text = text.replace(
                        &format!("{call}({name},"),
                        &format!("{call}({sampler}({name}, naga_separate_sampler),"),
                    );
                }
            }
        }
    }
    let text: String = text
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
    frontend
        .parse(&naga::front::glsl::Options::from(stage), &text)
        .unwrap_or_else(|e| panic!("{stage:?}: {}", e.emit_to_string(&text)))
}

/// The uniforms and samplers a GLSL module declares.
fn glsl_declarations(module: &naga::Module, found: &mut BTreeMap<String, String>) {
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
                        found.insert(m.name.clone().unwrap_or_default(), type_name(module, m.ty));
                    }
                }
                _ if var.name.as_deref() == Some("naga_separate_sampler") => {}
                _ => {
                    found.insert(
                        var.name.clone().unwrap_or_default(),
                        type_name(module, var.ty),
                    );
                }
            }
        }
    }
}

/// The vertex entry point's `(location, type)` inputs.
fn vertex_inputs(module: &naga::Module, entry: &str) -> Vec<(u32, String)> {
    let mut v = Vec::new();
    if let Some(e) = module.entry_points.iter().find(|e| e.name == entry) {
        for arg in &e.function.arguments {
            if let Some(naga::Binding::Location { location, .. }) = arg.binding {
                v.push((location, type_name(module, arg.ty)));
            }
        }
    }
    v.sort();
    v
}

#[test]
fn glsl_declares_exactly_each_interface() {
    for program in Builtin::ALL {
        let interface = program.interface();
        // What farol-gl compiles: the shipped stages, their `#include`s
        // resolved, with the variant's defines and the declarations farol
        // generates from the interface (the files declare none of their own
        // but the light buffers).
        let (vertex, fragment) = farol_gl::builtin_sources(program);
        let shipped = &mut |s: &farol_gl::ShaderSource| Ok(s.clone());
        let vertex = farol_gl::resolve_includes(&vertex, shipped).unwrap();
        let fragment = farol_gl::resolve_includes(&fragment, shipped).unwrap();
        let mut found = BTreeMap::new();
        let defines = farol_gl::builtin_defines(program);
        let vs = parse_glsl(
            naga::ShaderStage::Vertex,
            &vertex.text,
            &format!("{defines}{}", farol_gl::builtin_declarations(program, true)),
        );
        glsl_declarations(&vs, &mut found);
        glsl_declarations(
            &parse_glsl(
                naga::ShaderStage::Fragment,
                &fragment.text,
                &format!(
                    "{defines}{}",
                    farol_gl::builtin_declarations(program, false)
                ),
            ),
            &mut found,
        );
        assert_eq!(found, expected(interface), "{}", vertex.file);
        let mut inputs = Vec::new();
        for (_, var) in vs.global_variables.iter() {
            let Some(name) = var.name.as_deref() else {
                continue;
            };
            if let Some(a) = farol_core::Attribute::ALL.iter().find(|a| a.name() == name) {
                inputs.push((a.location(), type_name(&vs, var.ty)));
            } else if name.starts_with('v') && var.space == naga::AddressSpace::Private {
                panic!(
                    "{}: `{name}` is not an attribute of {}",
                    vertex.file, interface.name
                );
            }
        }
        inputs.sort();
        assert_eq!(inputs, expected_attributes(interface), "{}", vertex.file);
    }
}

#[test]
fn wgsl_declares_exactly_each_interface() {
    for program in Builtin::ALL {
        let interface = program.interface();
        // What farol-wgpu compiles: the shipped file, its `#include`s and
        // the declarations farol generates from the interface (the file
        // declares none of its own but the light buffers).
        let (file, shipped) = farol_wgpu::builtin_file(program);
        let source = farol_wgpu::builtin_text(program, interface, file, shipped, &mut |f, t| {
            Ok((f.to_owned(), t.to_owned()))
        })
        .unwrap_or_else(|e| panic!("{file}: {e}"));
        assert_eq!(
            farol_wgpu::builtin_source(program).unwrap().1,
            source,
            "{file}"
        );
        let text = farol_wgpu::with_defines(&source);
        let module = naga::front::wgsl::parse_str(&text).unwrap();
        let mut found = BTreeMap::new();
        for (_, var) in module.global_variables.iter() {
            match var.space {
                naga::AddressSpace::Uniform => {
                    let TypeInner::Struct { members, .. } = &module.types[var.ty].inner else {
                        panic!("{file}: the uniform is not a struct")
                    };
                    for m in members {
                        found.insert(m.name.clone().unwrap_or_default(), type_name(&module, m.ty));
                    }
                }
                naga::AddressSpace::Handle => {
                    if let TypeInner::Sampler { .. } = module.types[var.ty].inner {
                        let name = var.name.clone().unwrap_or_default();
                        let kind = interface
                            .samplers
                            .iter()
                            .find(|s| s.name == name)
                            .map_or("unknown sampler", |s| s.kind.glsl());
                        found.insert(name, kind.into());
                    }
                }
                _ => {}
            }
        }
        assert_eq!(found, expected(interface), "{file}");
        assert_eq!(
            vertex_inputs(&module, "vs_main"),
            expected_attributes(interface),
            "{file}"
        );
        // And the backend's own check, the one run when a program is made.
        farol_wgpu::check_interface(interface, file, &source).unwrap();
    }
}

#[test]
fn a_program_checked_against_another_interface_is_refused_naming_the_member() {
    // The unlit source is not a lighting program: its block lacks modelView.
    let err = farol_wgpu::check_interface(
        &farol_core::program::LIGHTING,
        farol_wgpu::UNLIT_WGSL_FILE,
        &farol_wgpu::builtin_source(Builtin::Unlit).unwrap().1,
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("unlit.wgsl") && err.contains("`modelView`"),
        "{err}"
    );
    // The lighting source reads a normal the unlit interface does not have.
    let err = farol_wgpu::check_interface(
        &farol_core::program::UNLIT,
        farol_wgpu::LIGHTING_WGSL_FILE,
        &farol_wgpu::builtin_source(Builtin::Lighting).unwrap().1,
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("lighting.wgsl"), "{err}");
    // Depth-only has no sampler: the unlit source's texture is refused by name.
    let no_block = farol_wgpu::builtin_source(Builtin::Unlit).unwrap()
        .1
        .replace("    materialColor: vec4<f32>,\n    useTexture: i32,\n", "")
        .replace("var base = u.materialColor * in.fcolor;", "var base = vec4<f32>(1.0);")
        .replace("if (u.useTexture == 1)", "if (true)")
        .replace(
            "fn vs_main(@location(0) vpos: vec3<f32>, @location(1) vtex: vec2<f32>, @location(6) vcolor: vec4<f32>)",
            "fn vs_main(@location(0) vpos: vec3<f32>)",
        )
        .replace("out.ftex = vtex;", "out.ftex = vec2<f32>(0.0);")
        .replace("out.fcolor = vcolor;", "out.fcolor = vec4<f32>(1.0);");
    let err = farol_wgpu::check_interface(&farol_core::program::DEPTH_ONLY, "x.wgsl", &no_block)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("texSampler") || err.contains("texImage"),
        "{err}"
    );
}
