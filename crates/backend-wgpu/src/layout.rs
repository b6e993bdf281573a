//! The WGSL `Uniforms` struct against core's uniform layout, by naga's reflection.

use farol_core::uniforms::{
    GLOBAL_UNIFORMS, LIGHT_ARRAY, LIGHT_FIELDS, LightField, MAX_LIGHTS, UniformId, UniformType,
    block_layout,
};
use naga::{ArraySize, ScalarKind, TypeInner, VectorSize};

use crate::error::WgpuError;

fn type_matches(module: &naga::Module, ty: naga::Handle<naga::Type>, want: UniformType) -> bool {
    let scalar = |kind: ScalarKind| naga::Scalar { kind, width: 4 };
    match (&module.types[ty].inner, want) {
        (TypeInner::Scalar(s), UniformType::Int) => *s == scalar(ScalarKind::Sint),
        (TypeInner::Scalar(s), UniformType::Float) => *s == scalar(ScalarKind::Float),
        (
            TypeInner::Vector {
                size: VectorSize::Tri,
                scalar: s,
            },
            UniformType::Vec3,
        )
        | (
            TypeInner::Vector {
                size: VectorSize::Quad,
                scalar: s,
            },
            UniformType::Vec4,
        ) => *s == scalar(ScalarKind::Float),
        (
            TypeInner::Matrix {
                columns: VectorSize::Tri,
                rows: VectorSize::Tri,
                scalar: s,
            },
            UniformType::Mat3,
        )
        | (
            TypeInner::Matrix {
                columns: VectorSize::Quad,
                rows: VectorSize::Quad,
                scalar: s,
            },
            UniformType::Mat4,
        ) => *s == scalar(ScalarKind::Float),
        _ => false,
    }
}

/// Parses `source` (with core's `MAX_LIGHTS` prepended) and checks that its one
/// `var<uniform>` struct declares exactly core's layout: the globals in order
/// with their names, types and byte offsets, then `lights: array<Light,
/// MAX_LIGHTS>` whose fields match too. A mismatch is an error naming the member.
pub fn check_uniform_layout(file: &str, source: &str) -> Result<naga::Module, WgpuError> {
    let module = naga::front::wgsl::parse_str(&crate::with_defines(source)).map_err(|e| {
        WgpuError::Shader {
            file: file.into(),
            message: e.emit_to_string(source),
        }
    })?;
    let err = |member: &str, problem: String| WgpuError::Layout {
        file: file.into(),
        member: member.into(),
        problem,
    };
    let uniform = module
        .global_variables
        .iter()
        .map(|(_, v)| v)
        .find(|v| v.space == naga::AddressSpace::Uniform)
        .ok_or_else(|| err("Uniforms", "no var<uniform> in the shader".into()))?;
    let TypeInner::Struct { members, .. } = &module.types[uniform.ty].inner else {
        return Err(err("Uniforms", "the uniform is not a struct".into()));
    };
    let layout = block_layout();
    let in_block: Vec<_> = GLOBAL_UNIFORMS
        .iter()
        .enumerate()
        .filter(|(_, d)| d.ty != UniformType::Sampler2D)
        .collect();
    if members.len() != in_block.len() + 1 {
        let names: Vec<_> = members
            .iter()
            .map(|m| m.name.clone().unwrap_or_default())
            .collect();
        return Err(err(
            "Uniforms",
            format!(
                "has {} members ({}), core's layout has {}",
                members.len(),
                names.join(", "),
                in_block.len() + 1
            ),
        ));
    }
    for ((index, decl), member) in in_block.iter().zip(members) {
        let name = member.name.as_deref().unwrap_or("");
        if name != decl.name {
            return Err(err(name, format!("expected `{}` here", decl.name)));
        }
        if !type_matches(&module, member.ty, decl.ty) {
            return Err(err(
                name,
                format!(
                    "has type {:?}, core says {:?}",
                    module.types[member.ty].inner, decl.ty
                ),
            ));
        }
        let want = layout.offsets[*index].unwrap_or(usize::MAX);
        if member.offset as usize != want {
            return Err(err(
                name,
                format!(
                    "is at byte {}, core's layout puts it at {want}",
                    member.offset
                ),
            ));
        }
    }
    let lights = members
        .last()
        .ok_or_else(|| err(LIGHT_ARRAY, "missing".into()))?;
    if lights.name.as_deref() != Some(LIGHT_ARRAY) {
        return Err(err(
            lights.name.as_deref().unwrap_or(""),
            format!("expected `{LIGHT_ARRAY}` last"),
        ));
    }
    if lights.offset as usize != layout.lights_offset {
        return Err(err(
            LIGHT_ARRAY,
            format!(
                "is at byte {}, core says {}",
                lights.offset, layout.lights_offset
            ),
        ));
    }
    let TypeInner::Array { base, size, stride } = module.types[lights.ty].inner else {
        return Err(err(LIGHT_ARRAY, "is not an array".into()));
    };
    match size {
        ArraySize::Constant(n) if n.get() as usize == MAX_LIGHTS => {}
        other => {
            return Err(err(
                LIGHT_ARRAY,
                format!("has size {other:?}, core's MAX_LIGHTS is {MAX_LIGHTS}"),
            ));
        }
    }
    let TypeInner::Struct {
        members: fields, ..
    } = &module.types[base].inner
    else {
        return Err(err(LIGHT_ARRAY, "elements are not a struct".into()));
    };
    if fields.len() != LIGHT_FIELDS.len() {
        return Err(err(
            LIGHT_ARRAY,
            format!(
                "Light has {} fields, core says {}",
                fields.len(),
                LIGHT_FIELDS.len()
            ),
        ));
    }
    let light0 = layout.lights_offset;
    for (f, (decl, field)) in LIGHT_FIELDS.iter().zip(fields).enumerate() {
        let name = format!("{LIGHT_ARRAY}[].{}", field.name.as_deref().unwrap_or(""));
        if field.name.as_deref() != Some(decl.name) {
            return Err(err(&name, format!("expected `{}`", decl.name)));
        }
        if !type_matches(&module, field.ty, decl.ty) {
            return Err(err(
                &name,
                format!("has the wrong type, core says {:?}", decl.ty),
            ));
        }
        let field_id = UniformId::light(0, LightField::ALL[f]);
        let want = layout.offsets[field_id.index()].unwrap_or(usize::MAX) - light0;
        if field.offset as usize != want {
            return Err(err(
                &name,
                format!("is at byte {} of Light, core says {want}", field.offset),
            ));
        }
    }
    // Checked after the fields, so that a field of the wrong type is named as such.
    if stride as usize != layout.light_stride {
        return Err(err(
            LIGHT_ARRAY,
            format!("has stride {stride}, core says {}", layout.light_stride),
        ));
    }
    Ok(module)
}
