//! Uniform arrays beyond the lights, on every device: `animMatrices[64]`,
//! the skinning matrices Practice 9 writes from its bones
//! (`State::bone_matrices`), declared once in core's vocabulary. A user's
//! program moves each vertex by the matrix of its first bone; three quads at
//! the origin, bound to bones 0, 1 and 63 (the array's last element), must
//! land where those matrices put them, on all four devices.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::sync::Arc;

use farol_conformance::devices::{Devices, HandFrame, UserProgram};
use farol_core::glam::{Mat4, Vec2, Vec3, Vec4};
use farol_core::program::ProgramInterface;
use farol_core::uniforms::{MAX_BONES, UniformBlock, UniformId};
use farol_core::{
    Attribute, Blend, Buffer, Device, Draw, DrawGroups, DrawParameters, MAX_TEXTURES, Material,
    Pass, ProgramRef, ShaderHandle, State, Target, TextureBinding, Vertex, VertexSkin, Viewport,
};
use farol_reference::programs::{CpuProgram, FragmentInput, Resources, Varying, VertexInput};

static SKIN: ProgramInterface = ProgramInterface::new(
    "skin",
    &[UniformId::MVP, UniformId::ANIM_MATRICES],
    false,
    &[],
    &[Attribute::Position, Attribute::BoneIndices],
    true,
);

const VERT: &str = "#version 330 core
uniform mat4 mvp;
uniform mat4 animMatrices[64];
in vec3 vpos;
in ivec4 vboneIndices;
void main() {
    gl_Position = mvp * animMatrices[vboneIndices.x] * vec4(vpos, 1.0);
}
";

const FRAG: &str = "#version 330 core
out vec4 fragColor;
void main() {
    fragColor = vec4(1.0);
}
";

const WGSL: &str = "
struct Uniforms {
    mvp: mat4x4<f32>,
    animMatrices: array<mat4x4<f32>, 64>,
}
@group(0) @binding(0) var<uniform> u: Uniforms;

@vertex
fn vs_main(@location(0) vpos: vec3<f32>, @location(4) vboneIndices: vec4<i32>) -> @builtin(position) vec4<f32> {
    let clip = u.mvp * u.animMatrices[vboneIndices.x] * vec4<f32>(vpos, 1.0);
    return vec4<f32>(clip.xy, 0.5 * (clip.z + clip.w), clip.w);
}

@fragment
fn fs_main() -> @location(0) vec4<f32> {
    return vec4<f32>(1.0);
}
";

/// The program in its three forms.
pub(crate) const PROGRAM: UserProgram = UserProgram {
    interface: &SKIN,
    vert: ("skin.vert", VERT),
    frag: ("skin.frag", FRAG),
    wgsl: ("skin.wgsl", WGSL),
    cpu: || -> Box<dyn CpuProgram> { Box::new(Skin) },
};

#[derive(Debug)]
struct Skin;

impl CpuProgram for Skin {
    fn interface(&self) -> &'static ProgramInterface {
        &SKIN
    }
    fn vertex(&self, u: &UniformBlock, input: &VertexInput) -> Varying {
        let bone = input.skin.indices[0].clamp(0, MAX_BONES as i32 - 1) as usize;
        let m = u.mat4(UniformId::anim_matrix(bone));
        Varying {
            clip: u.mat4(UniformId::MVP) * m * input.vertex.position.extend(1.0),
            ..Varying::default()
        }
    }
    fn fragment(&self, _: &Resources<'_>, _: &FragmentInput) -> Vec4 {
        Vec4::ONE
    }
}

const W: u32 = 64;
const H: u32 = 64;

/// Three quads of half-side 0.15 at the origin, bound to bones 0, 1 and 63.
fn quads() -> Arc<Buffer> {
    let mut vertices = Vec::new();
    let mut indices = Vec::new();
    let mut skin = Vec::new();
    for bone in [0, 1, MAX_BONES as i32 - 1] {
        let base = vertices.len() as u32;
        for (x, y) in [(-0.15, -0.15), (0.15, -0.15), (0.15, 0.15), (-0.15, 0.15)] {
            vertices.push(Vertex::new(Vec3::new(x, y, 0.0), Vec2::ZERO, Vec3::Z));
            skin.push(VertexSkin {
                indices: [bone, -1, -1, -1],
                weights: [1.0, 0.0, 0.0, 0.0],
            });
        }
        indices.extend([0, 1, 2, 0, 2, 3].map(|i| base + i));
    }
    Arc::new(
        Buffer::new(vertices, indices)
            .unwrap()
            .with_skin(skin)
            .unwrap(),
    )
}

/// The frame: the three quads drawn once with the program, by hand.
struct Skinned;

impl HandFrame for Skinned {
    fn run<D: Device>(&self, device: &mut D, program: ShaderHandle) -> Result<(), D::Error> {
        frame(device, program)
    }
}

fn frame<D: Device>(device: &mut D, handle: ShaderHandle) -> Result<(), D::Error> {
    let mut state = State {
        bone_matrices: vec![Mat4::IDENTITY; MAX_BONES],
        ..State::default()
    };
    state.bone_matrices[0] = Mat4::from_translation(Vec3::new(-0.5, 0.0, 0.0));
    state.bone_matrices[1] = Mat4::from_translation(Vec3::new(0.5, 0.0, 0.0));
    state.bone_matrices[MAX_BONES - 1] = Mat4::from_translation(Vec3::new(0.0, 0.6, 0.0));
    let pass = Pass {
        target: Target::Screen,
        viewport: Viewport::full(W, H),
        clear_color: Some(Vec4::new(0.0, 0.0, 0.0, 1.0)),
        clear_depth: Some(1.0),
    };
    device.begin_pass(&pass)?;
    let geometry = quads();
    let mut groups = DrawGroups::default();
    let material = Material::new();
    let (uniforms, lights) = groups.record(&state, &material);
    device.draw(&Draw {
        parameters: DrawParameters {
            blend: Blend::Opaque,
            ..DrawParameters::new(Viewport::full(W, H))
        },
        program: ProgramRef::Custom(handle),
        uniforms,
        lights,
        textures: [TextureBinding::None; MAX_TEXTURES],
        geometry: &geometry,
        indices: 0..18,
        instances: 1,
        run: 0,
    })?;
    device.end_pass(&pass)
}

/// The pixel at NDC `(x, y)`.
fn at(img: &image::RgbaImage, x: f32, y: f32) -> u8 {
    let px = ((x + 1.0) * 0.5 * W as f32) as u32;
    let py = ((1.0 - y) * 0.5 * H as f32) as u32;
    img.get_pixel(px, py).0[0]
}

#[test]
fn each_vertex_moves_by_its_bones_matrix_on_every_device() {
    let images = Devices::with_program(W, H, &PROGRAM).run(&Skinned);
    for (name, img) in &images {
        assert_eq!(at(img, -0.5, 0.0), 255, "{name}: bone 0's quad");
        assert_eq!(at(img, 0.5, 0.0), 255, "{name}: bone 1's quad");
        assert_eq!(at(img, 0.0, 0.6), 255, "{name}: bone 63's quad");
        assert_eq!(at(img, 0.0, 0.0), 0, "{name}: nothing stays at the origin");
        let d = farol_conformance::compare::images(img, &images[3].1, 1);
        assert_eq!(d.beyond, 0, "{name} against the reference: {d:?}");
    }
}

#[test]
fn an_array_of_another_length_is_refused_naming_it() {
    let short = WGSL.replace("array<mat4x4<f32>, 64>", "array<mat4x4<f32>, 32>");
    let err = farol_wgpu::check_interface(&SKIN, "skin.wgsl", &short)
        .unwrap_err()
        .to_string();
    assert!(err.contains("animMatrices"), "{err}");
    let ctx = farol_gl::HeadlessGl::new().unwrap();
    let short: &'static str = Box::leak(
        VERT.replace("animMatrices[64]", "animMatrices[32]")
            .into_boxed_str(),
    );
    let err = farol_gl::GlProgram::new(
        ctx.gl.clone(),
        &SKIN,
        &farol_gl::ShaderSource::new("skin.vert", short),
        &farol_gl::ShaderSource::new("skin.frag", FRAG),
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("animMatrices") && err.contains("64"), "{err}");
}
