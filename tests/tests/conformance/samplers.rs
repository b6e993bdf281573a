//! A program with samplers of two kinds on two units, on every device: the
//! colour texture on unit 0 (2D) and the reflection texture on unit 2 (a
//! cube map), the course's material slots (`Material::textures`). A user's
//! program mixes the two half and half over a full-screen quad; every
//! device must show the mix of the image and the cube's back face.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::path::PathBuf;
use std::sync::Arc;

use farol_conformance::devices::{Devices, UserProgram};
use farol_conformance::scenes::{ortho_camera, quad};
use farol_core::glam::{Vec2, Vec3, Vec4};
use farol_core::program::{ProgramInterface, SamplerDecl};
use farol_core::uniforms::{UniformBlock, UniformId};
use farol_core::{
    Attribute, Entity, Material, Mesh, SamplerKind, ShaderHandle, TextureSource, World,
};
use farol_reference::programs::{CpuProgram, FragmentInput, Resources, Varying, VertexInput};

static MIX: ProgramInterface = ProgramInterface::new(
    "mix",
    &[UniformId::MVP],
    false,
    &[
        SamplerDecl {
            name: "colorSampler",
            kind: SamplerKind::Texture2D,
            unit: 0,
        },
        SamplerDecl {
            name: "reflectSampler",
            kind: SamplerKind::Cube,
            unit: 2,
        },
    ],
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
uniform sampler2D colorSampler;
uniform samplerCube reflectSampler;
in vec2 uv;
out vec4 fragColor;
void main() {
    fragColor = 0.5 * texture(colorSampler, uv) + 0.5 * texture(reflectSampler, vec3(0.0, 0.0, -1.0));
}
";

const WGSL: &str = "
struct Uniforms {
    mvp: mat4x4<f32>,
}
@group(0) @binding(0) var<uniform> u: Uniforms;
@group(1) @binding(0) var colorSampler: sampler;
@group(1) @binding(1) var colorImage: texture_2d<f32>;
@group(1) @binding(4) var reflectSampler: sampler;
@group(1) @binding(5) var reflectImage: texture_cube<f32>;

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
    return 0.5 * textureSample(colorImage, colorSampler, in.uv)
        + 0.5 * textureSample(reflectImage, reflectSampler, vec3<f32>(0.0, 0.0, -1.0));
}
";

/// The program in its three forms.
const PROGRAM: UserProgram = UserProgram {
    interface: &MIX,
    vert: ("mix.vert", VERT),
    frag: ("mix.frag", FRAG),
    wgsl: ("mix.wgsl", WGSL),
    cpu: || -> Box<dyn CpuProgram> { Box::new(Mix) },
};

#[derive(Debug)]
struct Mix;

impl CpuProgram for Mix {
    fn interface(&self) -> &'static ProgramInterface {
        &MIX
    }
    fn vertex(&self, u: &UniformBlock, input: &VertexInput) -> Varying {
        Varying {
            clip: u.mat4(UniformId::MVP) * input.vertex.position.extend(1.0),
            uv: input.vertex.texcoord,
            ..Varying::default()
        }
    }
    fn fragment(&self, resources: &Resources<'_>, input: &FragmentInput) -> Vec4 {
        0.5 * resources.sample(0, input) + 0.5 * resources.sample_cube(2, Vec3::NEG_Z)
    }
}

const SIZE: u32 = 16;
const IMAGE: [u8; 4] = [200, 0, 0, 255];
/// The cube's faces: left, right, front, back, top, bottom; the back (−Z)
/// one is the one looked at.
const FACES: [[u8; 4]; 6] = [
    [0, 0, 0, 255],
    [0, 0, 0, 255],
    [0, 0, 0, 255],
    [0, 100, 250, 255],
    [0, 0, 0, 255],
    [0, 0, 0, 255],
];

fn files() -> (PathBuf, [PathBuf; 6]) {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("samplers");
    std::fs::create_dir_all(&dir).unwrap();
    let image = dir.join("color.png");
    image::RgbaImage::from_pixel(8, 8, image::Rgba(IMAGE))
        .save(&image)
        .unwrap();
    let faces = farol_conformance::fixtures::solid_cube_faces(&dir, &FACES);
    (image, faces)
}

fn world() -> World {
    world_with(&|_, _| {})
}

/// [`world`], its quad's material then edited by `edit` (given the image).
fn world_with(edit: &dyn Fn(&mut Material, PathBuf)) -> World {
    let (image, faces) = files();
    let mut w = World::new();
    w.add(Entity::camera("cam", ortho_camera(SIZE, SIZE)).with_position(Vec3::new(0.0, 0.0, 5.0)));
    let mut m = Material::new();
    m.set_shader(Some(ShaderHandle(0)));
    m.set_texture(Some(TextureSource::Image(image.clone())));
    m.set_reflect_texture(Some(TextureSource::CubeMap(Box::new(faces))));
    edit(&mut m, image);
    let mut mesh = Mesh::new();
    mesh.add_buffer(Arc::new(quad(Vec2::splat(-1.0), Vec2::splat(1.0), 0.0)), m);
    w.add(Entity::model("quad", Arc::new(mesh)));
    w
}

#[test]
fn a_2d_and_a_cube_sampler_on_two_units_are_read_on_every_device() {
    let images = Devices::with_program(SIZE, SIZE, &PROGRAM).render(world);
    let mix = |a: u8, b: u8| (0.5 * f32::from(a) + 0.5 * f32::from(b)).round() as i32;
    let want: Vec<i32> = (0..3).map(|c| mix(IMAGE[c], FACES[3][c])).collect();
    for (name, img) in &images {
        for (x, y) in [(2, 2), (SIZE / 2, SIZE / 2), (SIZE - 3, SIZE - 3)] {
            let got = img.get_pixel(x, y).0;
            for c in 0..3 {
                assert!(
                    (i32::from(got[c]) - want[c]).abs() <= 1,
                    "{name}: pixel ({x}, {y}) is {got:?}, the mix is {want:?}"
                );
            }
        }
    }
}

/// The contract's fallback table (`farol_gpu::sampler_reads`), on every
/// device, for a user's program (which may sample any slot it declares): an
/// empty 2D slot reads white, and a cube sampler given a 2D image reads a
/// white cube. (GL once left an empty slot unbound, which reads black.)
#[test]
fn an_empty_slot_and_a_binding_of_another_kind_read_white_on_every_device() {
    let images = Devices::with_program(SIZE, SIZE, &PROGRAM).render(|| {
        world_with(&|m, image| {
            m.set_texture(None);
            m.set_reflect_texture(Some(TextureSource::Image(image)));
        })
    });
    for (name, img) in &images {
        for (x, y) in [(2, 2), (SIZE / 2, SIZE / 2), (SIZE - 3, SIZE - 3)] {
            let got = img.get_pixel(x, y).0;
            assert_eq!(
                &got[..3],
                &[255, 255, 255],
                "{name}: pixel ({x}, {y}) is {got:?}: white (both samplers read white) was expected"
            );
        }
    }
}

/// A texture decoded into memory (as a glTF file's embedded image is) draws
/// as the same image read from a file, on every device: the same rows the
/// right way up (a checker of four colours, so a flip shows), the same
/// mip chain, and alpha that makes the material transparent.
#[test]
fn pixels_in_memory_draw_as_their_file_does_on_every_device() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("pixels");
    std::fs::create_dir_all(&dir).unwrap();
    let top_down = image::RgbaImage::from_fn(8, 8, |x, y| match (x < 4, y < 4) {
        (true, true) => image::Rgba([250, 20, 20, 255]),
        (false, true) => image::Rgba([20, 250, 20, 255]),
        (true, false) => image::Rgba([20, 20, 250, 128]),
        (false, false) => image::Rgba([250, 250, 20, 255]),
    });
    let file = dir.join("checker.png");
    top_down.save(&file).unwrap();
    let pixels =
        Arc::new(farol_core::Pixels::from_top_down("checker in memory", top_down).unwrap());
    assert!(pixels.has_alpha());
    let make = |texture: TextureSource| {
        move || {
            let mut w = World::new();
            w.add(
                Entity::camera("cam", ortho_camera(SIZE, SIZE))
                    .with_position(Vec3::new(0.0, 0.0, 5.0)),
            );
            let mut m = Material::new();
            m.set_texture(Some(texture.clone()));
            assert!(m.is_transparent(), "the checker has alpha below 1");
            let mut mesh = Mesh::new();
            mesh.add_buffer(Arc::new(quad(Vec2::splat(-1.0), Vec2::splat(1.0), 0.0)), m);
            w.add(Entity::model("quad", Arc::new(mesh)));
            w
        }
    };
    let from_file =
        farol_conformance::render_everywhere(make(TextureSource::Image(file)), SIZE, SIZE);
    let from_memory =
        farol_conformance::render_everywhere(make(TextureSource::Pixels(pixels)), SIZE, SIZE);
    for ((name, a), (_, b)) in from_file.iter().zip(&from_memory) {
        assert_eq!(
            a.as_raw(),
            b.as_raw(),
            "{name}: pixels in memory draw as their file"
        );
        // The top-left quarter is the image's top-left: red.
        let p = b.get_pixel(2, 2).0;
        assert!(
            p[0] > 200 && p[1] < 60,
            "{name}: the top-left is red, not {p:?}"
        );
        let p = b.get_pixel(2, SIZE - 3).0;
        assert!(
            p[2] > 100 && p[0] < 60,
            "{name}: the bottom-left is the half-clear blue, not {p:?}"
        );
    }
}
