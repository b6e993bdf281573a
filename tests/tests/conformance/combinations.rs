//! Every combination a scene file can write is drawn right or refused
//! (the combination matrix): each program a model can be drawn with (the
//! lighting program, with a normal map, past eight lights through the
//! cluster grid; unlit; depth-only; the sky box; a user's program, a
//! student's Practice 5 written from the brief) crossed with each kind of
//! vertex data (a static box with texture coordinates, the same without
//! them, the skinned tentacle posed at frame 27.5) and each pass (the
//! camera's alone; with the directional light's shadow map, the model a
//! caster; with the point light's cube too), and particles (an emitter's
//! stream, lit and unlit) in each pass; and each model cell once more with
//! its camera drawing into a texture (render to texture), shown 1:1 on the
//! screen by a quad. Every cell is either drawn by all four renderers within
//! its bars of the end-to-end oracle (`farol_conformance::scene_oracle`,
//! from the scene file alone: a texture shown 1:1 is the image the scene
//! draws), or refused by all four with an error naming the model and the
//! reason.
//!
//! The user's program is given to the model through the API (a scene file
//! names only the built-ins), and the oracle draws it by the formula alone
//! (`SceneOracle::with_course_program`). Crossed elsewhere: users' programs
//! that skin (`practice9.rs`, `uniform_arrays.rs`), read tangents and
//! colour streams (`vertex_streams.rs`), cube maps and depth textures
//! (`cube_map.rs`, `depth_texture.rs`); a normal map on a buffer without
//! tangents, which only the library's API can make (below).
//! Particles are not drawn into a texture here: their blends leave alpha
//! below 1 in it, which the quad showing it would blend again.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use farol_conformance::compare::against_each;
use farol_conformance::devices::Devices;
use farol_conformance::scene_oracle::SceneOracle;
use farol_mesh_xml::{BufferElement, MaterialElement, MeshDocument, NumberStyle, write_document};

const W: u32 = 64;
const H: u32 = 48;

/// How a cell's model is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Program {
    Lighting,
    /// The lighting program's maps variant: a colour texture and a normal map.
    NormalMapped,
    /// The lighting program past eight lights: the light buffer and grid.
    Clustered,
    Unlit,
    DepthOnly,
    SkyBox,
    /// A user's program: a student's Practice 5 ([`student`]), the course's
    /// formula with no texture or shadow.
    Users,
}

/// A cell's vertex data.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Data {
    /// A box with texture coordinates.
    Static,
    /// The same box without them (they read zero).
    NoTexcoords,
    /// The tentacle of Practice 9, posed at frame 27.5.
    Skinned,
    /// An emitter's particles, streamed each frame.
    Streamed,
}

/// A cell's passes besides the camera's.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Passes {
    Camera,
    Shadow,
    ShadowAndCube,
}

fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../data")
}

/// A box of side 2 about the origin, each face its own four vertices.
fn unit_box(texcoords: bool) -> BufferElement {
    let mut coords = Vec::new();
    let mut normals = Vec::new();
    let mut uvs = Vec::new();
    let mut indices = Vec::new();
    for axis in 0..3 {
        for sign in [1.0f32, -1.0] {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let first = (coords.len() / 3) as u32;
            for (a, b) in [(-1.0f32, -1.0f32), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                let mut p = [0.0; 3];
                p[axis] = sign;
                // Counter-clockwise seen from outside.
                p[u] = a * sign;
                p[v] = b;
                coords.extend_from_slice(&p);
                let mut n = [0.0; 3];
                n[axis] = sign;
                normals.extend_from_slice(&n);
                uvs.extend_from_slice(&[(a + 1.0) / 2.0, (b + 1.0) / 2.0]);
            }
            indices.extend_from_slice(&[first, first + 1, first + 2, first, first + 2, first + 3]);
        }
    }
    BufferElement {
        material: MaterialElement {
            color: Some([0.9, 0.6, 0.3, 1.0]),
            shininess: Some(32),
            ..Default::default()
        },
        indices,
        coords,
        texcoords: texcoords.then_some(uvs),
        normals: Some(normals),
        ..Default::default()
    }
}

/// The ground the cells stand on and cast onto: a square of side 8 at y = −1.
fn ground() -> BufferElement {
    BufferElement {
        material: MaterialElement {
            color: Some([0.7, 0.75, 0.8, 1.0]),
            ..Default::default()
        },
        indices: vec![0, 1, 2, 0, 2, 3],
        coords: vec![
            -4.0, -1.0, 4.0, 4.0, -1.0, 4.0, 4.0, -1.0, -4.0, -4.0, -1.0, -4.0,
        ],
        texcoords: Some(vec![0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0]),
        normals: Some([0.0, 1.0, 0.0].repeat(4)),
        ..Default::default()
    }
}

fn write_mesh(dir: &Path, name: &str, buffer: BufferElement) -> PathBuf {
    let doc = MeshDocument {
        buffers: vec![buffer],
        ..Default::default()
    };
    let path = dir.join(name);
    std::fs::write(&path, write_document(&doc, NumberStyle::Exact)).unwrap();
    path
}

/// The scene file of one cell: the cell's model or emitter, the ground,
/// a sun and a bulb (and twelve ranged lights more for the grid).
fn scene_text(dir: &Path, program: Program, data: Data, passes: Passes) -> String {
    let d = data_dir();
    let sky: Vec<String> = ["left", "right", "front", "back", "top", "bottom"]
        .map(|f| format!("{:?}", d.join(format!("sky_{f}.png"))))
        .to_vec();
    let mut s = format!(
        "[render]\nsize = [{W}, {H}]\nclear = [0.1, 0.1, 0.15]\n\
         [camera]\nposition = [0.0, 2.0, 5.0]\nlook_at = [0.0, 0.0, 0.0]\nfov_y = 60.0\nnear = 0.1\nfar = 50.0\n\
         [world]\nambient = [0.2, 0.2, 0.2]\nshadows = {}\npoint_shadows = {}\nshadow_map_size = 256\n\
         point_shadow_range = [0.1, 30.0]\n",
        passes != Passes::Camera,
        passes == Passes::ShadowAndCube,
    );
    if data == Data::Streamed {
        let lighting = program == Program::Lighting;
        let _ = write!(
            s,
            "[[emitter]]\nposition = [0.0, 0.0, 0.0]\n\
             material = {{ texture = {:?}, blend = \"alpha\", culling = false, depth_write = false, lighting = {lighting} }}\n\
             rate = [20.0, 20.0]\nlifetime = [2.0, 2.0]\nvelocity = [[-0.5, 0.5, -0.5], [0.5, 1.0, 0.5]]\n\
             spin_velocity = [30.0, 60.0]\nscale = [0.4, 0.6]\ncolor = [[1.0, 0.8, 0.6, 1.0], [1.0, 1.0, 1.0, 1.0]]\n",
            d.join("smoke.png")
        );
    } else {
        let mesh = match data {
            Data::Static => dir.join("box.msh.xml"),
            Data::NoTexcoords => dir.join("bare-box.msh.xml"),
            _ => d.join("dwarf.msh.xml"),
        };
        let _ = writeln!(s, "[[model]]\nmesh = {mesh:?}");
        if data == Data::Skinned {
            s.push_str("position = [0.0, -1.0, 0.0]\nscale = [0.08, 0.08, 0.08]\nframe = 27.5\n");
        } else {
            s.push_str("scale = [0.7, 0.7, 0.7]\neuler = [0.0, 30.0, 0.0]\n");
        }
        match program {
            Program::NormalMapped => {
                let _ = writeln!(
                    s,
                    "texture = {:?}\nnormal_texture = {:?}",
                    d.join("bricks.png"),
                    d.join("bricks_normal.png")
                );
            }
            Program::Unlit => s.push_str("program = \"unlit\"\n"),
            Program::DepthOnly => s.push_str("program = \"depth-only\"\n"),
            Program::SkyBox => {
                // Seen from inside: its faces are the box's backs.
                let _ = writeln!(
                    s,
                    "skybox = true\nculling = false\ntexture = [{}]",
                    sky.join(", ")
                );
            }
            Program::Lighting | Program::Clustered | Program::Users => {}
        }
    }
    // The ground after the cell's model, so that a depth-only model hides
    // it.
    let _ = writeln!(s, "[[model]]\nmesh = {:?}", dir.join("ground.msh.xml"));
    s.push_str(
        "[[light]]\nkind = \"directional\"\ndirection = [0.4, 1.0, 0.6]\ncolor = [0.7, 0.7, 0.7]\n\
         [[light]]\nkind = \"point\"\nposition = [1.5, 2.5, 1.5]\ncolor = [0.5, 0.5, 0.4]\nlinear_attenuation = 0.1\n",
    );
    if program == Program::Clustered {
        for i in 0..12 {
            let a = f64::from(i) * std::f64::consts::TAU / 12.0;
            let _ = write!(
                s,
                "[[light]]\nkind = \"point\"\nposition = [{:.4}, 0.5, {:.4}]\ncolor = [0.2, 0.1, 0.3]\n\
                 linear_attenuation = 0.2\nrange = 3.0\n",
                3.0 * a.cos(),
                3.0 * a.sin()
            );
        }
    }
    s
}

/// The cells: every program with each static or skinned kind of data,
/// particles lit and unlit, each in the three sets of passes.
fn cells() -> Vec<(Program, Data, Passes, bool)> {
    let mut cells = Vec::new();
    for passes in [Passes::Camera, Passes::Shadow, Passes::ShadowAndCube] {
        for program in [
            Program::Lighting,
            Program::NormalMapped,
            Program::Clustered,
            Program::Unlit,
            Program::DepthOnly,
            Program::SkyBox,
            Program::Users,
        ] {
            for data in [Data::Static, Data::NoTexcoords, Data::Skinned] {
                for into_texture in [false, true] {
                    cells.push((program, data, passes, into_texture));
                }
            }
        }
        for program in [Program::Lighting, Program::Unlit] {
            cells.push((program, Data::Streamed, passes, false));
        }
    }
    cells
}

/// The refusals among them, and what each error must say: a normal map on
/// a mesh without texture coordinates, refused when the scene loads (the
/// key and the reason); a sky box's mesh skinned, refused by the frame on
/// every device (a sky is drawn unposed around the camera).
fn refusal(program: Program, data: Data) -> Option<[&'static str; 2]> {
    match (program, data) {
        (Program::NormalMapped, Data::NoTexcoords) => Some([
            "model[0].normal_texture",
            "has no texture coordinates to read a normal map",
        ]),
        (Program::SkyBox, Data::Skinned) => Some(["sky box `", "drawn unposed around the camera"]),
        (Program::Users, Data::Skinned) => Some(["model `", "program `student` cannot skin"]),
        _ => None,
    }
}

#[test]
fn every_combination_a_scene_can_write_is_drawn_right_or_refused() {
    let dir = std::env::temp_dir().join(format!("farol-combinations-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    write_mesh(&dir, "ground.msh.xml", ground());
    write_mesh(&dir, "box.msh.xml", unit_box(true));
    write_mesh(&dir, "bare-box.msh.xml", unit_box(false));
    let mut devices = Devices::with_program(W, H, &student());
    let handle = devices.handle();
    let time = 1.0;
    let mut table = String::new();
    let (mut drawn, mut refusals) = (0, 0);
    let mut failures = Vec::new();
    for (program, data, passes, into_texture) in cells() {
        let cell = format!(
            "{program:?} × {data:?} × {passes:?}{}",
            if into_texture {
                " × into a texture"
            } else {
                ""
            }
        );
        let file = dir.join("cell.toml");
        std::fs::write(&file, scene_text(&dir, program, data, passes)).unwrap();
        let scene = farol_scene::SceneFile::load(&file).unwrap();
        // The cell's world: the scene, its model drawn by the user's
        // program where the cell says, drawn into a texture where it says.
        let build = || {
            let mut world = scene.build(&file, time).unwrap().world;
            if program == Program::Users {
                drawn_by(&mut world, handle);
            }
            if into_texture {
                shown_from_a_texture(world)
            } else {
                world
            }
        };
        if let Some(says) = refusal(program, data) {
            let errors = match scene.build(&file, time) {
                Err(e) => vec![("the scene loader", e.to_string())],
                Ok(_) => devices.refusals(build),
            };
            for (by, e) in &errors {
                if !says.iter().all(|s| e.contains(s)) {
                    failures.push(format!("{cell}: {by}'s refusal does not say {says:?}: {e}"));
                }
            }
            let _ = writeln!(
                table,
                "{cell:<44} refused by {}: {}",
                errors[0].0, errors[0].1
            );
            refusals += 1;
            continue;
        }
        let mut oracle =
            SceneOracle::at(&file, None, time).unwrap_or_else(|e| panic!("{cell}: {e}"));
        if program == Program::Users {
            oracle = oracle.with_course_program(0);
        }
        let expected: Vec<Option<([u8; 4], u8)>> = oracle
            .expected_marked()
            .into_iter()
            .map(|p| {
                // The minified bricks' bar (scenes.rs, p7), 1/255 a particle layer.
                p.map(|m| (m.color, m.bar(2, 12, data == Data::Streamed)))
            })
            .collect();
        let mut worst = Vec::new();
        for (device, img) in devices.render(build) {
            let (d, _) = against_each(&img, &expected);
            if d.beyond > 0 || d.compared < 500 {
                failures.push(format!("{cell}: {device} against the oracle: {d}"));
            }
            worst.push(format!("{device} {}", d.max));
        }
        // The cell's model shows: its scene without it differs.
        let without = {
            let mut s = farol_scene::SceneFile::load(&file).unwrap();
            if s.emitter.is_empty() {
                s.model.remove(0);
            }
            s.emitter.clear();
            let mut world = s.build(&file, time).unwrap().world;
            farol_reference::ReferenceRenderer::new(W, H)
                .render(&mut world)
                .unwrap()
        };
        let with = farol_reference::ReferenceRenderer::new(W, H)
            .render(&mut scene.build(&file, time).unwrap().world)
            .unwrap();
        let shows = with
            .pixels()
            .zip(without.pixels())
            .filter(|(a, b)| a != b)
            .count();
        if shows < 30 {
            failures.push(format!("{cell}: the model changes only {shows} pixels"));
        }
        let _ = writeln!(
            table,
            "{cell:<44} drawn, max {} ({shows} pixels its own)",
            worst.join(", ")
        );
        drawn += 1;
    }
    let _ = std::fs::remove_dir_all(&dir);
    println!("{table}");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert_eq!((drawn, refusals), (114, 18), "the matrix's cells");
}

static STUDENT: farol_core::ProgramInterface = farol_core::ProgramInterface::new(
    "student",
    &[
        farol_core::uniforms::UniformId::MVP,
        farol_core::uniforms::UniformId::MODEL_VIEW,
        farol_core::uniforms::UniformId::NORMAL_MATRIX,
        farol_core::uniforms::UniformId::AMBIENT,
        farol_core::uniforms::UniformId::NUM_LIGHTS,
        farol_core::uniforms::UniformId::MATERIAL_COLOR,
        farol_core::uniforms::UniformId::SHININESS,
    ],
    true,
    &[],
    &[
        farol_core::Attribute::Position,
        farol_core::Attribute::Normal,
    ],
    true,
);

const STUDENT_VERT: &str = "
out vec3 fpos;
out vec3 fnormal;
void main() {
    fpos = (modelView * vec4(vpos, 1.0)).xyz;
    fnormal = normalize(normalMatrix * vnormal);
    gl_Position = mvp * vec4(vpos, 1.0);
}
";

const STUDENT_FRAG: &str = "
in vec3 fpos;
in vec3 fnormal;
out vec4 fragColor;
void main() {
    vec3 N = normalize(fnormal);
    vec3 diffuse = ambient;
    float specular = 0.0;
    for (int i = 0; i < numLights; ++i) {
        vec3 L = lights[i].vector.xyz;
        float att = 1.0;
        if (lights[i].vector.w == 1.0) {
            L -= fpos;
            att = 1.0 / (1.0 + lights[i].linearAtt * length(L));
        }
        L = normalize(L);
        float NdotL = max(dot(N, L), 0.0);
        diffuse += NdotL * lights[i].color * att;
        if (shininess > 0.0 && NdotL > 0.0) {
            vec3 H = normalize(L - normalize(fpos));
            specular += pow(max(dot(N, H), 0.0), shininess) * att;
        }
    }
    fragColor = numLights > 0
        ? materialColor * vec4(diffuse, 1.0) + vec4(vec3(specular), 0.0)
        : materialColor;
}
";

const STUDENT_WGSL: &str = "
override flip_y: f32 = 1.0;
struct Out {
    @builtin(position) clip: vec4<f32>,
    @location(0) fpos: vec3<f32>,
    @location(1) fnormal: vec3<f32>,
}
@vertex
fn vs_main(@location(0) vpos: vec3<f32>, @location(2) vnormal: vec3<f32>) -> Out {
    var out: Out;
    out.fpos = (u.modelView * vec4<f32>(vpos, 1.0)).xyz;
    out.fnormal = normalize(u.normalMatrix * vnormal);
    let clip = u.mvp * vec4<f32>(vpos, 1.0);
    out.clip = vec4<f32>(clip.x, clip.y * flip_y, 0.5 * (clip.z + clip.w), clip.w);
    return out;
}
@fragment
fn fs_main(in: Out) -> @location(0) vec4<f32> {
    if (u.numLights == 0) {
        return u.materialColor;
    }
    let N = normalize(in.fnormal);
    var diffuse = u.ambient;
    var specular = 0.0;
    for (var i = 0; i < u.numLights; i++) {
        var L = u.lights[i].vector.xyz;
        var att = 1.0;
        if (u.lights[i].vector.w == 1.0) {
            L = L - in.fpos;
            att = 1.0 / (1.0 + u.lights[i].linearAtt * length(L));
        }
        L = normalize(L);
        let NdotL = max(dot(N, L), 0.0);
        diffuse += NdotL * u.lights[i].color * att;
        if (u.shininess > 0.0 && NdotL > 0.0) {
            let H = normalize(L - normalize(in.fpos));
            specular += pow(max(dot(N, H), 0.0), u.shininess) * att;
        }
    }
    return u.materialColor * vec4<f32>(diffuse, 1.0) + vec4<f32>(vec3<f32>(specular), 0.0);
}
";

/// A student's Practice 5 written from the brief's statement, as a user's
/// program in its three forms: its declarations are its interface's
/// (after `#version` in GLSL), the bodies the student's.
fn student() -> farol_conformance::devices::UserProgram {
    let leak = |s: String| -> &'static str { Box::leak(s.into_boxed_str()) };
    farol_conformance::devices::UserProgram {
        interface: &STUDENT,
        vert: (
            "student.vert",
            leak(format!(
                "#version 330 core\n{}{}{STUDENT_VERT}",
                STUDENT.glsl_declarations(),
                STUDENT.glsl_attributes()
            )),
        ),
        frag: (
            "student.frag",
            leak(format!(
                "#version 330 core\n{}{STUDENT_FRAG}",
                STUDENT.glsl_declarations()
            )),
        ),
        wgsl: (
            "student.wgsl",
            leak(format!("{}{STUDENT_WGSL}", STUDENT.wgsl_declarations())),
        ),
        cpu: || -> Box<dyn farol_reference::programs::CpuProgram> { Box::new(Student) },
    }
}

/// The student's program on the CPU: its vertex stage, and the formula the
/// mutation tests' control writes.
#[derive(Debug)]
struct Student;

impl farol_reference::programs::CpuProgram for Student {
    fn interface(&self) -> &'static farol_core::ProgramInterface {
        &STUDENT
    }
    fn vertex(
        &self,
        u: &farol_core::uniforms::UniformBlock,
        input: &farol_reference::programs::VertexInput,
    ) -> farol_reference::programs::Varying {
        use farol_core::uniforms::UniformId;
        let p = input.vertex.position.extend(1.0);
        farol_reference::programs::Varying {
            clip: u.mat4(UniformId::MVP) * p,
            eye: (u.mat4(UniformId::MODEL_VIEW) * p).truncate(),
            normal: (u.mat3(UniformId::NORMAL_MATRIX) * input.vertex.normal).normalize(),
            color: input.color,
            ..Default::default()
        }
    }
    fn fragment(
        &self,
        r: &farol_reference::programs::Resources<'_>,
        input: &farol_reference::programs::FragmentInput,
    ) -> farol_core::glam::Vec4 {
        // The Practice-5 formula as the mutation tests write it, with no
        // mistake (their control).
        let formula = crate::mutations::Mutant {
            mistake: crate::mutations::CpuMistake::None,
            skinned: false,
        };
        formula.fragment(r, input)
    }
}

/// `world`'s first model drawn by the user's program `handle`.
fn drawn_by(world: &mut farol_core::World, handle: farol_core::ShaderHandle) {
    let id = world
        .entities()
        .find(|(_, e)| e.as_model().is_some())
        .map(|(id, _)| id)
        .unwrap();
    let model = world.get_mut(id).unwrap().as_model_mut().unwrap();
    let mut mesh = farol_core::Mesh::clone(&model.mesh);
    for part in &mut mesh.parts {
        part.material.set_shader(Some(handle));
    }
    model.mesh = std::sync::Arc::new(mesh);
}

/// `world` with its camera drawing into a texture of the screen's size, and
/// a screen camera showing that texture 1:1 on an unlit quad (both far
/// from the scene, out of its lights' and shadow maps' reach).
fn shown_from_a_texture(mut world: farol_core::World) -> farol_core::World {
    use farol_core::glam::{Vec2, Vec3, Vec4};
    use farol_core::{Entity, Material, Mesh, RenderTarget, TextureSource};
    let target = RenderTarget::new(W, H);
    let camera = world
        .entities()
        .find(|(_, e)| e.as_camera().is_some())
        .map(|(id, _)| id)
        .unwrap();
    world
        .get_mut(camera)
        .unwrap()
        .as_camera_mut()
        .unwrap()
        .target = Some(target);
    let far = Vec3::new(1000.0, 0.0, 0.0);
    let mut screen = Entity::camera("screen", farol_conformance::scenes::ortho_camera(W, H));
    screen.transform.position = far + Vec3::new(0.0, 0.0, 1.0);
    world.add(screen);
    let mut shows = Material::with_color(Vec4::ONE);
    shows.set_lighting(false);
    shows.set_texture(Some(TextureSource::Target(target)));
    let mut mesh = Mesh::new();
    mesh.add_buffer(
        std::sync::Arc::new(farol_conformance::scenes::quad(
            Vec2::splat(-1.0),
            Vec2::splat(1.0),
            0.0,
        )),
        shows,
    );
    let mut quad = Entity::model("the texture", std::sync::Arc::new(mesh));
    quad.transform.position = far;
    quad.as_model_mut().unwrap().cast_shadows = false;
    world.add(quad);
    world
}

/// The world of one box drawn with a normal map, its buffer with or
/// without tangents (the library lets a program build either).
fn normal_mapped_box(tangents: bool) -> farol_core::World {
    use farol_core::glam::Vec3;
    use farol_core::{Camera, Entity, Light, Mesh, Viewport, World};
    let buffer = unit_box(true).to_buffer();
    let buffer = if tangents {
        buffer.with_computed_tangents()
    } else {
        buffer
    };
    let mut material = farol_core::Material::with_color(farol_core::glam::Vec4::ONE);
    material.set_normal_texture(Some(data_dir().join("bricks_normal.png").into()));
    let mut mesh = Mesh::new();
    mesh.add_buffer(std::sync::Arc::new(buffer), material);
    let mut world = World::new();
    world.add(
        Entity::camera(
            "camera",
            Camera::perspective(60.0, 0.1, 20.0, Viewport::full(W, H)),
        )
        .with_position(Vec3::new(0.0, 0.0, 5.0)),
    );
    world.add(Entity::light(
        "sun",
        Light::directional(Vec3::new(0.3, 0.5, 1.0), Vec3::ONE),
    ));
    world.add(Entity::model("bricks", std::sync::Arc::new(mesh)));
    world
}

/// A normal map on a buffer without tangents (which only the library's API
/// can make: the loaders compute them) is refused on every device, the
/// error naming the model and the reason; with tangents it draws.
#[test]
fn a_normal_map_without_tangents_is_refused_everywhere() {
    let mut devices = Devices::new(W, H);
    for (device, e) in devices.refusals(|| normal_mapped_box(false)) {
        println!("{device}: {e}");
        assert!(e.contains("model `bricks`"), "{device}: {e}");
        assert!(e.contains("has no tangents"), "{device}: {e}");
    }
    for (device, img) in devices.render(|| normal_mapped_box(true)) {
        let lit = img.pixels().filter(|p| p.0[0] > 40).count();
        assert!(lit > 100, "{device}: {lit} lit pixels");
    }
}

static OCCLUDER: farol_core::ProgramInterface = farol_core::ProgramInterface::new(
    "occluder",
    &[farol_core::uniforms::UniformId::MVP],
    false,
    &[],
    &[farol_core::Attribute::Position],
    false,
);

/// A user's depth-only program (its interface writes no colour) whose
/// fragment stage would write red.
fn occluder() -> farol_conformance::devices::UserProgram {
    farol_conformance::devices::flat_program(&OCCLUDER, [1.0, 0.0, 0.0, 1.0], || {
        Box::new(farol_conformance::devices::Flat {
            interface: &OCCLUDER,
            color: farol_core::glam::Vec4::new(1.0, 0.0, 0.0, 1.0),
        })
    })
}

/// A user's program whose interface writes no colour is drawn as the
/// built-in depth-only one is, on every device: its depth hides what is
/// drawn after it, and its colour (red) is masked.
#[test]
fn a_users_depth_only_program_writes_depth_and_no_colour_everywhere() {
    use farol_core::glam::{Vec3, Vec4};
    use farol_core::{Camera, Entity, Light, Material, Mesh, Viewport, World};
    let mut devices = Devices::with_program(W, H, &occluder());
    let handle = devices.handle();
    let world = || {
        let mut world = World::new();
        let camera = Camera::perspective(60.0, 0.1, 20.0, Viewport::full(W, H));
        world.add(Entity::camera("eye", camera).with_position(Vec3::new(0.0, 0.0, 4.0)));
        world.add(Entity::light("sun", Light::directional(Vec3::Z, Vec3::ONE)));
        // The occluder first, in front; the lit box behind it after.
        let mut hides = Material::with_color(Vec4::ONE);
        hides.set_shader(Some(handle));
        let mut mesh = Mesh::new();
        mesh.add_buffer(std::sync::Arc::new(unit_box(true).to_buffer()), hides);
        let front = farol_core::transform::Transform {
            position: Vec3::new(0.0, 0.0, 1.5),
            scale: Vec3::splat(0.3),
            ..farol_core::transform::Transform::IDENTITY
        };
        world.add(Entity::model("occluder", std::sync::Arc::new(mesh)).with_transform(front));
        let box_mesh = farol_mesh_xml::load(&data_dir().join("cube.msh.xml")).unwrap();
        world.add(Entity::model("box", std::sync::Arc::new(box_mesh)));
        world
    };
    for (device, img) in devices.render(world) {
        let centre = img.get_pixel(W / 2, H / 2).0;
        let red = img.pixels().filter(|p| p.0 == [255, 0, 0, 255]).count();
        assert_eq!(red, 0, "{device}: the occluder wrote its colour");
        assert_eq!(
            centre,
            [0, 0, 0, 255],
            "{device}: the box shows through the occluder"
        );
        let lit = img.pixels().filter(|p| p.0 != [0, 0, 0, 255]).count();
        assert!(
            lit > 200,
            "{device}: the box is not drawn around it ({lit} pixels)"
        );
    }
}
