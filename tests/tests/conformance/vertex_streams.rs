//! Vertex attributes beyond the Practice-5 three, on every device: a user's
//! program, declared with an interface of its own (`mvp`; `vpos`, `vtangent`,
//! `vboneIndices`, `vboneWeights`), made at run time on GL and wgpu (each
//! checked against the interface when made) and given as a CPU program to
//! the reference, draws each buffer's tangents and bone influences as
//! colours. A buffer without them reads zeros. The four images must show
//! the values the buffers hold, and agree.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::sync::Arc;

use farol_conformance::devices::{Devices, UserProgram};
use farol_conformance::scenes;
use farol_core::glam::{Vec2, Vec3, Vec4};
use farol_core::program::ProgramInterface;
use farol_core::uniforms::{UniformBlock, UniformId};
use farol_core::{
    Attribute, Buffer, Camera, Entity, Material, Mesh, ShaderHandle, VertexSkin, Viewport, World,
};
use farol_reference::programs::{CpuProgram, FragmentInput, Resources, Varying, VertexInput};

/// The test program's interface.
static STREAMS: ProgramInterface = ProgramInterface::new(
    "vertex-streams",
    &[UniformId::MVP],
    false,
    &[],
    &[
        Attribute::Position,
        Attribute::Tangent,
        Attribute::BoneIndices,
        Attribute::BoneWeights,
    ],
    true,
);

const VERT: &str = "#version 330 core
uniform mat4 mvp;
in vec3 vpos;
in vec3 vtangent;
in ivec4 vboneIndices;
in vec4 vboneWeights;
out vec3 shade;
void main() {
    shade = vec3(vtangent.x * 0.5 + 0.5, vboneWeights.y, float(vboneIndices.z) / 4.0);
    gl_Position = mvp * vec4(vpos, 1.0);
}
";

const FRAG: &str = "#version 330 core
in vec3 shade;
out vec4 fragColor;
void main() {
    fragColor = vec4(shade, 1.0);
}
";

const WGSL: &str = "
struct Uniforms {
    mvp: mat4x4<f32>,
}
@group(0) @binding(0) var<uniform> u: Uniforms;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) shade: vec3<f32>,
}

@vertex
fn vs_main(
    @location(0) vpos: vec3<f32>,
    @location(3) vtangent: vec3<f32>,
    @location(4) vboneIndices: vec4<i32>,
    @location(5) vboneWeights: vec4<f32>,
) -> VertexOut {
    var out: VertexOut;
    out.shade = vec3<f32>(vtangent.x * 0.5 + 0.5, vboneWeights.y, f32(vboneIndices.z) / 4.0);
    let clip = u.mvp * vec4<f32>(vpos, 1.0);
    out.clip = vec4<f32>(clip.xy, 0.5 * (clip.z + clip.w), clip.w);
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    return vec4<f32>(in.shade, 1.0);
}
";

/// The program in its three forms.
const PROGRAM: UserProgram = UserProgram {
    interface: &STREAMS,
    vert: ("streams.vert", VERT),
    frag: ("streams.frag", FRAG),
    wgsl: ("streams.wgsl", WGSL),
    cpu: || -> Box<dyn CpuProgram> { Box::new(Streams) },
};

/// The same program on the CPU.
#[derive(Debug)]
struct Streams;

impl CpuProgram for Streams {
    fn interface(&self) -> &'static ProgramInterface {
        &STREAMS
    }
    fn vertex(&self, u: &UniformBlock, input: &VertexInput) -> Varying {
        let t = input.tangent;
        let s = input.skin;
        Varying {
            clip: u.mat4(UniformId::MVP) * input.vertex.position.extend(1.0),
            extra: Vec4::new(
                t.x * 0.5 + 0.5,
                s.weights[1],
                s.indices[2] as f32 / 4.0,
                1.0,
            ),
            ..Varying::default()
        }
    }
    fn fragment(&self, _: &Resources<'_>, input: &FragmentInput) -> Vec4 {
        input.extra
    }
}

const W: u32 = 96;
const H: u32 = 32;

/// A quad from `x0` to `x1` across the height.
fn quad(x0: f32, x1: f32) -> Buffer {
    scenes::quad(Vec2::new(x0, -1.0), Vec2::new(x1, 1.0), 0.0)
}

fn skin(indices: [i32; 4], weights: [f32; 4]) -> Vec<VertexSkin> {
    vec![VertexSkin { indices, weights }; 4]
}

/// Three quads: one with tangents (1, 0, 0) and bone influences, one with
/// tangents (−1, 0, 0) and others, one with neither.
fn world() -> World {
    let mut w = World::new();
    let mut camera = Camera::perspective(60.0, 0.1, 10.0, Viewport::full(W, H));
    camera.projection = farol_core::Projection::Matrix(
        farol_core::glam::camera::rh::proj::opengl::orthographic(-1.5, 1.5, -1.0, 1.0, 0.1, 10.0),
    );
    w.add(Entity::camera("cam", camera).with_position(Vec3::new(0.0, 0.0, 5.0)));
    let mut material = Material::new();
    material.set_shader(Some(ShaderHandle(0)));
    let mut mesh = Mesh::new();
    let a = quad(-1.5, -0.5)
        .with_tangents(vec![Vec3::X; 4])
        .unwrap()
        .with_skin(skin([0, 1, 2, -1], [0.5, 0.25, 0.25, 0.0]))
        .unwrap();
    let b = quad(-0.5, 0.5)
        .with_tangents(vec![-Vec3::X; 4])
        .unwrap()
        .with_skin(skin([3, 0, 4, 1], [0.0, 1.0, 0.0, 0.0]))
        .unwrap();
    for buffer in [a, b, quad(0.5, 1.5)] {
        mesh.add_buffer(Arc::new(buffer), material.clone());
    }
    w.add(Entity::model("quads", Arc::new(mesh)));
    w
}

#[test]
fn tangents_and_bone_influences_reach_a_users_program_on_every_device() {
    let images = Devices::with_program(W, H, &PROGRAM).render(world);

    let rgba = |c: [f32; 3]| farol_core::lighting::to_rgba8(Vec3::from_array(c).extend(1.0));
    let expected = [
        (W / 6, rgba([1.0, 0.25, 0.5])),
        (W / 2, rgba([0.0, 1.0, 1.0])),
        // No tangents, no bone influences: zeros.
        (5 * W / 6, rgba([0.5, 0.0, 0.0])),
    ];
    for (name, img) in &images {
        for (x, want) in expected {
            assert_eq!(img.get_pixel(x, H / 2).0, want, "{name}: column {x}");
        }
        let d = farol_conformance::compare::images(img, &images[3].1, 1);
        assert_eq!(d.beyond, 0, "{name} against the reference: {d:?}");
    }
}

#[test]
fn a_program_reading_an_attribute_its_interface_lacks_is_refused_naming_it() {
    // The WGSL reads vtangent; an interface without it refuses the source.
    static NO_TANGENT: ProgramInterface = ProgramInterface::new(
        "no-tangent",
        &[UniformId::MVP],
        false,
        &[],
        &[
            Attribute::Position,
            Attribute::BoneIndices,
            Attribute::BoneWeights,
        ],
        true,
    );
    let err = farol_wgpu::check_interface(&NO_TANGENT, "streams.wgsl", WGSL)
        .unwrap_err()
        .to_string();
    assert!(err.contains("vtangent"), "{err}");
    // Bone indices read as floats are refused too.
    let floats = WGSL.replace("vboneIndices: vec4<i32>", "vboneIndices: vec4<f32>");
    let err = farol_wgpu::check_interface(&STREAMS, "streams.wgsl", &floats)
        .unwrap_err()
        .to_string();
    assert!(err.contains("vboneIndices"), "{err}");
    // And on GL, by what the driver reports active.
    let ctx = farol_gl::HeadlessGl::new().unwrap();
    let err = farol_gl::GlProgram::new(
        ctx.gl.clone(),
        &NO_TANGENT,
        &farol_gl::ShaderSource::new("streams.vert", VERT),
        &farol_gl::ShaderSource::new("streams.frag", FRAG),
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("vtangent"), "{err}");
}
