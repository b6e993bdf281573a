//! A WGSL source against its program's interface, by naga's reflection: the
//! `Uniforms` struct member by member, the samplers and textures, the vertex
//! attributes.

use farol_gpu::uniforms::{
    LIGHT_ARRAY, LIGHT_FIELDS, LightField, MAX_LIGHTS, UniformId, UniformType,
};
use farol_gpu::{ProgramInterface, SamplerKind};
use naga::{ArraySize, ImageClass, ImageDimension, ScalarKind, TypeInner, VectorSize};

use crate::error::WgpuError;

fn type_matches(module: &naga::Module, ty: naga::Handle<naga::Type>, want: UniformType) -> bool {
    let scalar = |kind: ScalarKind| naga::Scalar { kind, width: 4 };
    match (&module.types[ty].inner, want) {
        (TypeInner::Scalar(s), UniformType::Int) => *s == scalar(ScalarKind::Sint),
        (TypeInner::Scalar(s), UniformType::Float) => *s == scalar(ScalarKind::Float),
        (
            TypeInner::Vector {
                size: VectorSize::Bi,
                scalar: s,
            },
            UniformType::Vec2,
        )
        | (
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

/// Parses `source` (with core's `MAX_LIGHTS` prepended) and checks it
/// against the lighting program's interface ([`check_interface`]).
pub fn check_uniform_layout(file: &str, source: &str) -> Result<naga::Module, WgpuError> {
    check_interface(&farol_gpu::program::LIGHTING, file, source)
}

/// Parses `source` (with core's `MAX_LIGHTS` prepended) and checks it against
/// `interface`:
///
/// - its one `var<uniform>` (group 0, binding 0) is a struct declaring exactly
///   the interface's uniforms, in order, with their names, types and byte
///   offsets, then `lights: array<Light, MAX_LIGHTS>` if the interface has
///   lights, whose fields match too (no `var<uniform>` for an interface
///   without uniforms);
/// - each sampler of the interface is a `sampler` of its name at group 1,
///   binding `2·unit`, with a texture of its kind at `2·unit + 1`, and group
///   1 holds nothing else;
/// - `vs_main` reads only the interface's attributes, at their locations,
///   with their component counts.
///
/// A mismatch is an error naming the member.
pub fn check_interface(
    interface: &ProgramInterface,
    file: &str,
    source: &str,
) -> Result<naga::Module, WgpuError> {
    let full = crate::with_defines(source);
    let module = naga::front::wgsl::parse_str(&full).map_err(|e| WgpuError::Shader {
        file: file.into(),
        // `file:line:column` and the line, the source's own numbering (an
        // appended include's lines its own: relabel_includes).
        message: crate::relabel_includes(&e.emit_to_string_with_path(&full, file), &full, file),
    })?;
    let err = |member: &str, problem: String| WgpuError::Layout {
        file: file.into(),
        member: member.into(),
        problem,
    };
    check_handles(&module, interface, &err)?;
    check_attributes(&module, interface, &err)?;
    let block = Some(naga::ResourceBinding {
        group: 0,
        binding: 0,
    });
    let uniforms: Vec<_> = module
        .global_variables
        .iter()
        .map(|(_, v)| v)
        .filter(|v| v.space == naga::AddressSpace::Uniform)
        .collect();
    // One var<uniform>, the block: another is no member of the interface.
    if uniforms.len() > 1
        && let Some(stray) = uniforms.iter().find(|v| v.binding != block)
    {
        return Err(err(
            stray.name.as_deref().unwrap_or("var<uniform>"),
            "a var<uniform> the interface does not declare (its uniforms are the block's, at @group(0) @binding(0))".into(),
        ));
    }
    let uniform = uniforms.first().copied();
    let Some(uniform) = uniform else {
        if interface.uniforms.is_empty() && !interface.lights {
            return Ok(module);
        }
        return Err(err("Uniforms", "no var<uniform> in the shader".into()));
    };
    if uniform.binding
        != Some(naga::ResourceBinding {
            group: 0,
            binding: 0,
        })
    {
        return Err(err(
            "Uniforms",
            "the var<uniform> must be @group(0) @binding(0)".into(),
        ));
    }
    let TypeInner::Struct { members, .. } = &module.types[uniform.ty].inner else {
        return Err(err("Uniforms", "the uniform is not a struct".into()));
    };
    let layout = interface.block_layout();
    let expected = interface.uniforms.len() + usize::from(interface.lights);
    if members.len() != expected {
        let names: Vec<_> = members
            .iter()
            .map(|m| m.name.clone().unwrap_or_default())
            .collect();
        // Name the first member the interface declares and the block lacks
        // (or the first the block has that the interface does not).
        let declared: Vec<&str> = interface
            .uniforms
            .iter()
            .map(|id| id.decl().name)
            .chain(interface.lights.then_some("lights"))
            .collect();
        if let Some(missing) = declared.iter().find(|d| !names.iter().any(|n| n == *d)) {
            return Err(err(
                missing,
                format!(
                    "is a member of the `{}` interface that the block does not declare",
                    interface.name
                ),
            ));
        }
        if let Some(extra) = names.iter().find(|n| !declared.contains(&n.as_str())) {
            return Err(err(
                extra,
                format!("is not a member of the `{}` interface", interface.name),
            ));
        }
        return Err(err(
            "Uniforms",
            format!(
                "has {} members ({}), the `{}` interface has {expected}",
                members.len(),
                names.join(", "),
                interface.name
            ),
        ));
    }
    for (id, member) in interface.uniforms.iter().zip(members) {
        let decl = id.decl();
        let name = member.name.as_deref().unwrap_or("");
        if name != decl.name {
            return Err(err(name, format!("expected `{}` here", decl.name)));
        }
        let matches = if decl.len > 1 {
            // An array: of the element type, of the length, at a stride
            // rounded up to 16.
            match module.types[member.ty].inner {
                TypeInner::Array {
                    base,
                    size: ArraySize::Constant(n),
                    stride,
                } => {
                    let size = decl.ty.block_size_align().0;
                    n.get() as usize == decl.len
                        && stride as usize == size.div_ceil(16) * 16
                        && type_matches(&module, base, decl.ty)
                }
                _ => false,
            }
        } else {
            type_matches(&module, member.ty, decl.ty)
        };
        if !matches {
            return Err(err(
                name,
                format!(
                    "has type {:?}, core says {:?} × {}",
                    module.types[member.ty].inner, decl.ty, decl.len
                ),
            ));
        }
        let want = layout.offsets[id.index()].unwrap_or(usize::MAX);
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
    if !interface.lights {
        return Ok(module);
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

/// The WGSL image a sampler kind reads.
fn image_matches(kind: SamplerKind, dim: ImageDimension, class: ImageClass) -> bool {
    match (kind, class) {
        (SamplerKind::Texture2D, ImageClass::Sampled { kind, multi: false }) => {
            dim == ImageDimension::D2 && kind == ScalarKind::Float
        }
        (SamplerKind::Cube, ImageClass::Sampled { kind, multi: false }) => {
            dim == ImageDimension::Cube && kind == ScalarKind::Float
        }
        // A depth texture is read as floats (`.r`): wgpu's GL backend cannot
        // sample a `texture_depth_2d` without a comparison.
        (SamplerKind::Depth, ImageClass::Sampled { kind, multi: false }) => {
            dim == ImageDimension::D2 && kind == ScalarKind::Float
        }
        _ => false,
    }
}

/// Group 1: each sampler of the interface and its texture, nothing else;
/// group 2, for an interface that reads the cluster grid
/// ([`ProgramInterface::reads_clusters`]), the light buffers.
fn check_handles(
    module: &naga::Module,
    interface: &ProgramInterface,
    err: &dyn Fn(&str, String) -> WgpuError,
) -> Result<(), WgpuError> {
    for (_, var) in module.global_variables.iter() {
        if let naga::AddressSpace::Storage { .. } = var.space {
            // The clustered variants' light buffers (farol_gpu::clusters).
            let name = var.name.as_deref().unwrap_or("");
            let want = match name {
                farol_gpu::program::LIGHT_BUFFER => 0,
                farol_gpu::program::CLUSTER_BUFFER => 1,
                _ => u32::MAX,
            };
            if !interface.reads_clusters()
                || var.binding
                    != Some(naga::ResourceBinding {
                        group: 2,
                        binding: want,
                    })
            {
                return Err(err(
                    name,
                    format!(
                        "a storage buffer of the `{}` interface must be `{}` at @group(2) @binding(0) or `{}` at @group(2) @binding(1)",
                        interface.name,
                        farol_gpu::program::LIGHT_BUFFER,
                        farol_gpu::program::CLUSTER_BUFFER
                    ),
                ));
            }
            continue;
        }
        if var.space != naga::AddressSpace::Handle {
            continue;
        }
        let name = var.name.as_deref().unwrap_or("");
        let Some(binding) = var.binding else {
            return Err(err(name, "has no binding".into()));
        };
        let unit = binding.binding / 2;
        let decl = interface
            .sampler(unit)
            .filter(|_| binding.group == 1)
            .ok_or_else(|| {
                err(
                    name,
                    format!(
                        "is at @group({}) @binding({}), where the `{}` interface has no sampler",
                        binding.group, binding.binding, interface.name
                    ),
                )
            })?;
        match (&module.types[var.ty].inner, binding.binding % 2) {
            (TypeInner::Sampler { .. }, 0) => {
                if name != decl.name {
                    return Err(err(name, format!("expected the sampler `{}`", decl.name)));
                }
            }
            (TypeInner::Image { dim, class, .. }, 1) => {
                if !image_matches(decl.kind, *dim, *class) {
                    return Err(err(
                        name,
                        format!(
                            "is {dim:?} {class:?}, the sampler `{}` reads {:?}",
                            decl.name, decl.kind
                        ),
                    ));
                }
            }
            _ => {
                return Err(err(
                    name,
                    format!(
                        "binding {}: a sampler goes at 2·unit, its texture at 2·unit + 1",
                        binding.binding
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// `vs_main`'s inputs against the interface's attributes.
fn check_attributes(
    module: &naga::Module,
    interface: &ProgramInterface,
    err: &dyn Fn(&str, String) -> WgpuError,
) -> Result<(), WgpuError> {
    let Some(entry) = module
        .entry_points
        .iter()
        .find(|e| e.name == "vs_main" && e.stage == naga::ShaderStage::Vertex)
    else {
        return Err(err("vs_main", "no vertex entry point `vs_main`".into()));
    };
    for arg in &entry.function.arguments {
        let name = arg.name.as_deref().unwrap_or("");
        let Some(naga::Binding::Location { location, .. }) = arg.binding else {
            continue;
        };
        let Some(a) = interface
            .attributes
            .iter()
            .find(|a| a.location() == location)
        else {
            return Err(err(
                name,
                format!(
                    "reads @location({location}), not an attribute of the `{}` interface",
                    interface.name
                ),
            ));
        };
        let (components, kind) = match module.types[arg.ty].inner {
            TypeInner::Vector { size, scalar } => (size as u32, Some(scalar.kind)),
            TypeInner::Scalar(scalar) => (1, Some(scalar.kind)),
            _ => (0, None),
        };
        let want = if a.is_integer() {
            ScalarKind::Sint
        } else {
            ScalarKind::Float
        };
        if kind != Some(want) {
            return Err(err(
                name,
                format!("has {kind:?} components, `{}` has {want:?}", a.name()),
            ));
        }
        if components != a.components() {
            return Err(err(
                name,
                format!(
                    "has {components} components, `{}` has {}",
                    a.name(),
                    a.components()
                ),
            ));
        }
    }
    Ok(())
}
