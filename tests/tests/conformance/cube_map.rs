//! Cube maps on every device: a user's program with a cube sampler
//! (`samplerCube` / `texture_cube<f32>`), made at run time on GL and wgpu and
//! given to the reference as a CPU program, looks from the centre of a cube
//! whose six faces are six solid colours. Looking along each axis must show
//! that axis's face, in the course's order (left, right, front, back, top,
//! bottom going to −X, +X, +Z, −Z, +Y, −Y), on all four devices.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::path::PathBuf;
use std::sync::Arc;

use farol_conformance::devices::{Devices, UserProgram};
use farol_core::glam::{Quat, Vec2, Vec3, Vec4};
use farol_core::program::{ProgramInterface, SamplerDecl};
use farol_core::uniforms::{UniformBlock, UniformId};
use farol_core::{
    Attribute, Buffer, Camera, Entity, Material, Mesh, SamplerKind, ShaderHandle, TextureSource,
    Vertex, Viewport, World,
};
use farol_reference::programs::{CpuProgram, FragmentInput, Resources, Varying, VertexInput};

static SKY: ProgramInterface = ProgramInterface::new(
    "sky",
    &[UniformId::MVP],
    false,
    &[SamplerDecl {
        name: "cubeSampler",
        kind: SamplerKind::Cube,
        unit: 0,
    }],
    &[Attribute::Position],
    true,
);

const VERT: &str = "#version 330 core
uniform mat4 mvp;
in vec3 vpos;
out vec3 dir;
void main() {
    dir = vpos;
    gl_Position = mvp * vec4(vpos, 1.0);
}
";

const FRAG: &str = "#version 330 core
uniform samplerCube cubeSampler;
in vec3 dir;
out vec4 fragColor;
void main() {
    fragColor = texture(cubeSampler, dir);
}
";

const WGSL: &str = "
struct Uniforms {
    mvp: mat4x4<f32>,
}
@group(0) @binding(0) var<uniform> u: Uniforms;
@group(1) @binding(0) var cubeSampler: sampler;
@group(1) @binding(1) var cubeImage: texture_cube<f32>;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) dir: vec3<f32>,
}

@vertex
fn vs_main(@location(0) vpos: vec3<f32>) -> VertexOut {
    var out: VertexOut;
    out.dir = vpos;
    let clip = u.mvp * vec4<f32>(vpos, 1.0);
    out.clip = vec4<f32>(clip.xy, 0.5 * (clip.z + clip.w), clip.w);
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    return textureSample(cubeImage, cubeSampler, in.dir);
}
";

/// The program in its three forms.
const PROGRAM: UserProgram = UserProgram {
    interface: &SKY,
    vert: ("sky.vert", VERT),
    frag: ("sky.frag", FRAG),
    wgsl: ("sky.wgsl", WGSL),
    cpu: || -> Box<dyn CpuProgram> { Box::new(Sky) },
};

#[derive(Debug)]
struct Sky;

impl CpuProgram for Sky {
    fn interface(&self) -> &'static ProgramInterface {
        &SKY
    }
    fn vertex(&self, u: &UniformBlock, input: &VertexInput) -> Varying {
        let p = input.vertex.position;
        Varying {
            clip: u.mat4(UniformId::MVP) * p.extend(1.0),
            extra: p.extend(0.0),
            ..Varying::default()
        }
    }
    fn fragment(&self, resources: &Resources<'_>, input: &FragmentInput) -> Vec4 {
        resources.sample_cube(0, input.extra.truncate())
    }
}

/// The faces' colours in the course's order: left, right, front, back, top, bottom.
const COLOURS: [[u8; 4]; 6] = [
    [255, 0, 0, 255],
    [0, 255, 0, 255],
    [0, 0, 255, 255],
    [255, 255, 0, 255],
    [0, 255, 255, 255],
    [255, 0, 255, 255],
];

/// The faces, written into a folder of `test`'s own (tests run in parallel).
fn faces(test: &str) -> [PathBuf; 6] {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("cube-map")
        .join(test);
    farol_conformance::fixtures::solid_cube_faces(&dir, &COLOURS)
}

/// The cube of side ±1 around the origin, both faces drawn.
fn cube() -> Buffer {
    let mut vertices = Vec::new();
    let mut indices = Vec::new();
    for axis in 0..3 {
        for sign in [-1.0_f32, 1.0] {
            let base = vertices.len() as u32;
            for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                let mut p = [0.0; 3];
                p[axis] = sign;
                p[(axis + 1) % 3] = a;
                p[(axis + 2) % 3] = b;
                vertices.push(Vertex::new(Vec3::from_array(p), Vec2::ZERO, Vec3::ZERO));
            }
            indices.extend([0, 1, 2, 0, 2, 3].map(|i| base + i));
        }
    }
    Buffer::new(vertices, indices).unwrap()
}

const SIZE: u32 = 32;

/// The directions looked along, and the face (in the course's order) each shows.
const VIEWS: [(Vec3, usize); 6] = [
    (Vec3::X, 1),
    (Vec3::NEG_X, 0),
    (Vec3::Y, 4),
    (Vec3::NEG_Y, 5),
    (Vec3::Z, 2),
    (Vec3::NEG_Z, 3),
];

fn world(forward: Vec3) -> World {
    let mut w = World::new();
    let camera = Camera::perspective(90.0, 0.1, 10.0, Viewport::full(SIZE, SIZE));
    let up = if forward.y.abs() > 0.5 {
        Vec3::Z
    } else {
        Vec3::Y
    };
    let rotation: Quat = farol_core::glam::camera::rh::view::look_to_quat(forward, up).inverse();
    let mut cam = Entity::camera("cam", camera);
    cam.transform.rotation = rotation;
    w.add(cam);
    let mut material = Material::new();
    material.set_shader(Some(ShaderHandle(0)));
    material.set_culling(false);
    material.set_texture(Some(TextureSource::CubeMap(Box::new(faces("axes")))));
    let mut mesh = Mesh::new();
    mesh.add_buffer(Arc::new(cube()), material);
    w.add(Entity::model("sky", Arc::new(mesh)));
    w
}

#[test]
fn looking_along_each_axis_shows_that_axis_face_on_every_device() {
    let mut devices = Devices::with_program(SIZE, SIZE, &PROGRAM);
    for (forward, face) in VIEWS {
        let images = devices.render(|| world(forward));
        for (name, img) in &images {
            // Inside the face, away from its edges (where GPUs filter across
            // faces and the reference clamps), every pixel is the face's colour.
            for y in SIZE / 8..SIZE - SIZE / 8 {
                for x in SIZE / 8..SIZE - SIZE / 8 {
                    assert_eq!(
                        img.get_pixel(x, y).0,
                        COLOURS[face],
                        "{name}: looking along {forward}, pixel ({x}, {y}) should show the {} face",
                        farol_core::texture::CUBE_FACE_NAMES[face]
                    );
                }
            }
        }
    }
}

#[test]
fn a_cube_map_whose_faces_differ_in_size_is_refused_naming_the_face() {
    let mut faces = self::faces("sizes");
    let odd = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cube-map/sizes/odd-top.png");
    image::RgbaImage::from_pixel(8, 4, image::Rgba([0; 4]))
        .save(&odd)
        .unwrap();
    faces[4] = odd.clone();
    let err = farol_core::texture::load_cube(&faces).unwrap_err();
    assert_eq!(err.path, odd);
    assert!(
        err.reason.contains("top") && err.reason.contains("square"),
        "{err}"
    );
    let big = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cube-map/sizes/big-back.png");
    image::RgbaImage::from_pixel(16, 16, image::Rgba([0; 4]))
        .save(&big)
        .unwrap();
    let mut faces = self::faces("sizes");
    faces[3] = big.clone();
    let err = farol_core::texture::load_cube(&faces).unwrap_err();
    assert_eq!(err.path, big);
    assert!(err.reason.contains("back"), "{err}");
}
