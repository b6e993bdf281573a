//! A pass that renders only depth into a texture (a depth-only target, the
//! depth-only program: Practice 8's shadow pass), then a pass that samples
//! that depth with a depth sampler, on every device. The texture pass sees a
//! quad on its left half turned about Y, so its depth runs across it; the
//! screen pass shows the depth as grey. Every device must show the far plane
//! (white) on the right, a left half nearer than it, darker to one side, the
//! right way up, and agree with the reference within 1/255.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::sync::Arc;

use farol_conformance::devices::{Devices, UserProgram};
use farol_conformance::scenes::{ortho_camera, quad as scene_quad};
use farol_core::glam::{Quat, Vec2, Vec3, Vec4};
use farol_core::program::{ProgramInterface, SamplerDecl};
use farol_core::uniforms::{UniformBlock, UniformId};
use farol_core::{
    Attribute, Buffer, Builtin, Entity, Material, Mesh, RenderTarget, SamplerKind, ShaderHandle,
    TextureSource, World,
};
use farol_reference::programs::{CpuProgram, FragmentInput, Resources, Varying, VertexInput};

static SHOW_DEPTH: ProgramInterface = ProgramInterface::new(
    "show-depth",
    &[UniformId::MVP],
    false,
    &[SamplerDecl {
        name: "depthSampler",
        kind: SamplerKind::Depth,
        unit: 0,
    }],
    &[Attribute::Position, Attribute::Texcoord],
    true,
);

const VERT: &str = "#version 330 core
uniform mat4 mvp;
in vec3 vpos;
in vec2 vtex;
out vec2 uv;
void main() {
    uv = vtex;
    gl_Position = mvp * vec4(vpos, 1.0);
}
";

const FRAG: &str = "#version 330 core
uniform sampler2D depthSampler;
in vec2 uv;
out vec4 fragColor;
void main() {
    float d = texture(depthSampler, uv).r;
    fragColor = vec4(d, d, d, 1.0);
}
";

const WGSL: &str = "
struct Uniforms {
    mvp: mat4x4<f32>,
}
@group(0) @binding(0) var<uniform> u: Uniforms;
@group(1) @binding(0) var depthSampler: sampler;
@group(1) @binding(1) var depthImage: texture_2d<f32>;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
}

@vertex
fn vs_main(@location(0) vpos: vec3<f32>, @location(1) vtex: vec2<f32>) -> VertexOut {
    var out: VertexOut;
    out.uv = vtex;
    let clip = u.mvp * vec4<f32>(vpos, 1.0);
    out.clip = vec4<f32>(clip.xy, 0.5 * (clip.z + clip.w), clip.w);
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    let d = textureSample(depthImage, depthSampler, in.uv).r;
    return vec4<f32>(d, d, d, 1.0);
}
";

/// The program in its three forms.
const PROGRAM: UserProgram = UserProgram {
    interface: &SHOW_DEPTH,
    vert: ("show-depth.vert", VERT),
    frag: ("show-depth.frag", FRAG),
    wgsl: ("show-depth.wgsl", WGSL),
    cpu: || -> Box<dyn CpuProgram> { Box::new(ShowDepth) },
};

#[derive(Debug)]
struct ShowDepth;

impl CpuProgram for ShowDepth {
    fn interface(&self) -> &'static ProgramInterface {
        &SHOW_DEPTH
    }
    fn vertex(&self, u: &UniformBlock, input: &VertexInput) -> Varying {
        Varying {
            clip: u.mat4(UniformId::MVP) * input.vertex.position.extend(1.0),
            uv: input.vertex.texcoord,
            ..Varying::default()
        }
    }
    fn fragment(&self, resources: &Resources<'_>, input: &FragmentInput) -> Vec4 {
        let d = resources.sample_depth(0, input.uv);
        Vec4::new(d, d, d, 1.0)
    }
}

const SIZE: u32 = 64;

fn quad(lo: Vec2, hi: Vec2) -> Arc<Buffer> {
    Arc::new(scene_quad(lo, hi, 0.0))
}

fn ortho(size: u32) -> farol_core::Camera {
    ortho_camera(size, size)
}

fn world() -> World {
    let target = RenderTarget::with_attachments(SIZE, SIZE, false, true);
    let mut w = World::new();
    // The texture pass: a quad over the left half, turned about Y so its
    // depth runs across it, far from everything the screen camera sees.
    let mut depth_only = Material::new();
    depth_only.set_builtin_program(Some(Builtin::DepthOnly));
    depth_only.set_culling(false);
    let mut occluder = Mesh::new();
    occluder.add_buffer(
        quad(Vec2::new(-0.9, -0.6), Vec2::new(-0.1, 0.9)),
        depth_only,
    );
    let mut e =
        Entity::model("occluder", Arc::new(occluder)).with_position(Vec3::new(0.0, 0.0, -100.0));
    e.transform.rotation = Quat::from_rotation_y(0.5);
    w.add(e);
    let mut texture_camera = ortho(SIZE);
    texture_camera.target = Some(target);
    w.add(Entity::camera("depth", texture_camera).with_position(Vec3::new(0.0, 0.0, -95.0)));
    // The screen pass: a full-screen quad showing the target's depth.
    let mut shows = Material::new();
    shows.set_shader(Some(ShaderHandle(0)));
    shows.set_texture(Some(TextureSource::TargetDepth(target)));
    let mut screen = Mesh::new();
    screen.add_buffer(quad(Vec2::splat(-1.0), Vec2::splat(1.0)), shows);
    w.add(Entity::model("screen", Arc::new(screen)));
    w.add(Entity::camera("screen", ortho(SIZE)).with_position(Vec3::new(0.0, 0.0, 5.0)));
    w
}

#[test]
fn a_depth_only_pass_is_sampled_as_depth_in_the_next_on_every_device() {
    let images = Devices::with_program(SIZE, SIZE, &PROGRAM).render(world);

    let grey = |img: &image::RgbaImage, x: u32, y: u32| img.get_pixel(x, y).0[0];
    for (name, img) in &images {
        // The far plane on the right half and above the quad.
        assert_eq!(grey(img, 3 * SIZE / 4, SIZE / 2), 255, "{name}: right half");
        // The quad spans y −0.6 to 0.9: the right way up, the row at 0.75
        // shows it and the row at −0.75 the far plane (flipped, the reverse).
        assert_eq!(
            grey(img, SIZE / 4, 7 * SIZE / 8),
            255,
            "{name}: below the quad"
        );
        assert!(
            grey(img, SIZE / 4, SIZE / 8) < 255,
            "{name}: the quad's top, upside down?"
        );
        // Nearer on the left, and its depth runs across the turned quad.
        let (left, right) = (
            grey(img, SIZE / 8 + 2, SIZE / 2),
            grey(img, 3 * SIZE / 8, SIZE / 2),
        );
        assert!(
            left < 255 && right < 255,
            "{name}: the quad's depth {left}, {right}"
        );
        assert!(
            left.abs_diff(right) >= 3,
            "{name}: a turned quad's depth varies: {left}, {right}"
        );
        let d = farol_conformance::compare::images(img, &images[3].1, 1);
        if d.beyond > 0 {
            farol_conformance::compare::save_evidence(
                &format!("depth-texture-{name}"),
                img,
                &images[3].1,
            );
        }
        assert_eq!(d.beyond, 0, "{name} against the reference: {d:?}");
    }
}

/// The same depth pass over the left half of its target only (a camera's
/// own viewport): every device clears that half to the far plane before
/// drawing (wgpu once cleared a target without colour only when the
/// viewport was the whole of it, so its half stayed at wgpu's zeroed depth
/// and nothing drew). Only the viewport is compared: the rest of the target
/// is never written.
#[test]
fn a_depth_only_pass_over_part_of_its_target_clears_that_part() {
    let half = || {
        let mut w = world();
        let cams = w.cameras().to_vec();
        for id in cams {
            if let Some(c) = w.get_mut(id).and_then(|e| e.as_camera_mut())
                && c.target.is_some()
            {
                c.viewport = farol_core::Viewport {
                    x: 0,
                    y: 0,
                    width: SIZE / 2,
                    height: SIZE,
                };
            }
        }
        w
    };
    let images = Devices::with_program(SIZE, SIZE, &PROGRAM).render(half);
    let grey = |img: &image::RgbaImage, x: u32, y: u32| img.get_pixel(x, y).0[0];
    for (name, img) in &images {
        // The quad (x −0.9..−0.1 of the half viewport) sits in the target's
        // first quarter; the rest of the half is cleared to the far plane.
        assert!(
            grey(img, SIZE / 8, SIZE / 2) < 255,
            "{name}: the quad's depth"
        );
        assert_eq!(
            grey(img, 3 * SIZE / 8, SIZE / 2),
            255,
            "{name}: the cleared half"
        );
        for y in 0..SIZE {
            for x in 0..SIZE / 2 {
                let (a, b) = (img.get_pixel(x, y).0, images[3].1.get_pixel(x, y).0);
                assert!(
                    a.iter().zip(b).all(|(p, q)| p.abs_diff(q) <= 1),
                    "{name} at ({x}, {y}): {a:?}, the reference {b:?}"
                );
            }
        }
    }
}
