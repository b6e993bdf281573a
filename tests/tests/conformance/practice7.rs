//! Practice 7 on every device (GL, wgpu-Vulkan, wgpu-GL, the reference), with
//! the shipped programs: the skybox shows each axis's face whatever the far
//! plane and wherever the camera is; a mirror sphere shows, at its centre,
//! the face behind the camera; per pixel, the direction the CPU computes in
//! world space with `reflect` / `refract` (the course's formula, with the
//! proper normal) picks the face whose colour the device shows; a flat
//! normal map renders as no normal map, and a tilted one as the CPU formula;
//! each of the sky's four vertical edges blends its two faces along its
//! length (seamless filtering: 14 pixels down each, the faces' mean within
//! 1/255).

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::path::PathBuf;
use std::sync::Arc;

use farol_conformance::devices::Devices;
use farol_core::glam::{Quat, Vec2, Vec3, Vec4};
use farol_core::lighting::{Fragment, LightUniform, normal_mapped, reflect, refract, shade};
use farol_core::{
    Buffer, Camera, Entity, Light, Material, Mesh, TextureSource, Vertex, Viewport, World,
};

/// Six solid colours, in the course's order (left, right, front, back, top, bottom).
const COLOURS: [[u8; 4]; 6] = [
    [255, 0, 0, 255],
    [0, 255, 0, 255],
    [0, 0, 255, 255],
    [255, 255, 0, 255],
    [255, 0, 255, 255],
    [0, 255, 255, 255],
];

fn dir(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("practice7")
        .join(name);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The six faces, written into a folder of `test`'s own (tests run at once:
/// one rewriting a file another reads would race).
fn faces(test: &str) -> TextureSource {
    let faces =
        farol_conformance::fixtures::solid_cube_faces(&dir(&format!("faces-{test}")), &COLOURS);
    TextureSource::CubeMap(Box::new(faces))
}

/// The course's skybox: a ±1 cube wound inward, the six faces its texture,
/// no depth writes.
fn skybox(test: &str) -> Arc<Mesh> {
    let mut vertices = Vec::new();
    let mut indices = Vec::new();
    for axis in 0..3 {
        for sign in [-1.0_f32, 1.0] {
            let base = vertices.len() as u32;
            let n = Vec3::from_array(std::array::from_fn(|k| if k == axis { -sign } else { 0.0 }));
            for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                let mut p = [0.0; 3];
                p[axis] = sign;
                p[(axis + 1) % 3] = a;
                p[(axis + 2) % 3] = b;
                vertices.push(Vertex::new(Vec3::from_array(p), Vec2::ZERO, n));
            }
            // Inward: counter-clockwise seen from the centre.
            let quad = if sign > 0.0 {
                [0, 2, 1, 0, 3, 2]
            } else {
                [0, 1, 2, 0, 2, 3]
            };
            indices.extend(quad.map(|i| base + i));
        }
    }
    let mut material = Material::new();
    material.set_depth_write(false);
    material.set_texture(Some(faces(test)));
    let mut mesh = Mesh::new();
    mesh.add_buffer(Arc::new(Buffer::new(vertices, indices).unwrap()), material);
    Arc::new(mesh)
}

/// A UV sphere of radius 1 about the origin, counter-clockwise outward.
fn sphere(material: Material) -> Arc<Mesh> {
    let (slices, stacks) = (96u32, 48u32);
    let mut vertices = Vec::new();
    for j in 0..=stacks {
        let (sp, cp) = (std::f32::consts::PI * j as f32 / stacks as f32).sin_cos();
        for i in 0..=slices {
            let (st, ct) = (std::f32::consts::TAU * i as f32 / slices as f32).sin_cos();
            let n = Vec3::new(sp * st, -cp, sp * ct);
            vertices.push(Vertex::new(n, Vec2::ZERO, n));
        }
    }
    let mut indices = Vec::new();
    let w = slices + 1;
    for j in 0..stacks {
        for i in 0..slices {
            let a = j * w + i;
            indices.extend([a, a + 1, a + w + 1, a, a + w + 1, a + w]);
        }
    }
    let mut mesh = Mesh::new();
    mesh.add_buffer(Arc::new(Buffer::new(vertices, indices).unwrap()), material);
    Arc::new(mesh)
}

fn camera(size: u32, far: f32, position: Vec3, forward: Vec3) -> Entity {
    let forward = forward.normalize();
    let up = if forward.normalize().y.abs() > 0.9 {
        Vec3::Z
    } else {
        Vec3::Y
    };
    let rotation: Quat = farol_core::glam::camera::rh::view::look_to_quat(forward, up).inverse();
    let mut cam = Entity::camera(
        "cam",
        Camera::perspective(90.0, 0.1, far, Viewport::full(size, size)),
    );
    cam.transform.position = position;
    cam.transform.rotation = rotation;
    cam
}

fn close(a: [u8; 4], b: [u8; 4], by: u8) -> bool {
    a.iter().zip(b).all(|(x, y)| x.abs_diff(y) <= by)
}

#[test]
fn the_skybox_shows_each_axis_face_whatever_the_far_plane_and_follows_the_camera() {
    const SIZE: u32 = 32;
    let mut devices = Devices::new(SIZE, SIZE);
    let views = [
        (Vec3::X, 1),
        (Vec3::NEG_X, 0),
        (Vec3::Y, 4),
        (Vec3::NEG_Y, 5),
        (Vec3::Z, 2),
        (Vec3::NEG_Z, 3),
    ];
    for (forward, face) in views {
        // Far plane 0.5, inside the ±1 cube; the camera far from the sky's origin.
        let images = devices.render(|| {
            let mut w = World::new();
            w.add(camera(SIZE, 0.5, Vec3::new(30.0, -4.0, 7.0), forward));
            w.add(Entity::skybox("sky", skybox("axes")));
            w
        });
        for (name, img) in &images {
            for y in SIZE / 8..SIZE - SIZE / 8 {
                for x in SIZE / 8..SIZE - SIZE / 8 {
                    assert!(
                        close(img.get_pixel(x, y).0, COLOURS[face], 1),
                        "{name}: looking along {forward}, ({x}, {y}) is {:?}, not the {} face",
                        img.get_pixel(x, y).0,
                        farol_core::texture::CUBE_FACE_NAMES[face]
                    );
                }
            }
        }
    }
}

fn mirror() -> Material {
    let mut m = Material::new();
    m.set_reflect_texture(Some(faces("mirror")));
    m
}

#[test]
fn a_mirror_sphere_shows_at_its_centre_the_face_behind_the_camera() {
    const SIZE: u32 = 33;
    let mut devices = Devices::new(SIZE, SIZE);
    // Looking down −Z: behind the camera is +Z, the front face.
    let images = devices.render(|| {
        let mut w = World::new();
        w.add(camera(SIZE, 100.0, Vec3::new(0.0, 0.0, 4.0), Vec3::NEG_Z));
        w.add(Entity::model("mirror", sphere(mirror())));
        w
    });
    for (name, img) in &images {
        let c = img.get_pixel(SIZE / 2, SIZE / 2).0;
        assert!(close(c, COLOURS[2], 1), "{name}: the centre is {c:?}");
    }
}

/// For each pixel whose ray hits the sphere away from its silhouette, the
/// face the world-space direction `look(I, n)` points at (`None`: too near a
/// face edge to tell).
fn expected_faces(
    size: u32,
    eye: Vec3,
    forward: Vec3,
    look: impl Fn(Vec3, Vec3) -> Vec3,
) -> Vec<(u32, u32, usize)> {
    let cam = camera(size, 100.0, eye, forward);
    let projection = cam.as_camera().unwrap().projection_matrix();
    let inverse = (projection * cam.transform.matrix().inverse()).inverse();
    let mut out = Vec::new();
    for y in 0..size {
        for x in 0..size {
            let ndc = Vec2::new(
                2.0 * (x as f32 + 0.5) / size as f32 - 1.0,
                1.0 - 2.0 * (y as f32 + 0.5) / size as f32,
            );
            let far = inverse.project_point3(ndc.extend(1.0));
            let d = (far - eye).normalize();
            // The unit sphere: |eye + t d| = 1.
            let b = eye.dot(d);
            let disc = b * b - (eye.length_squared() - 1.0);
            if disc < 0.4 {
                continue; // misses, or grazes the silhouette
            }
            let p = eye + (-b - disc.sqrt()) * d;
            let i = (p - eye).normalize(); // I = normalize(world position − eye)
            let r = look(i, p.normalize());
            let a = r.abs();
            let (major, axis) = [(a.x, 0), (a.y, 1), (a.z, 2)]
                .into_iter()
                .max_by(|u, v| u.0.total_cmp(&v.0))
                .unwrap();
            let second = [a.x, a.y, a.z]
                .into_iter()
                .filter(|&v| v != major)
                .fold(0.0, f32::max);
            if second > 0.6 * major {
                continue; // near a face edge
            }
            let positive = r[axis] > 0.0;
            // +X right (1), −X left (0), +Y top (4), −Y bottom (5), +Z front (2), −Z back (3).
            let face = match (axis, positive) {
                (0, true) => 1,
                (0, false) => 0,
                (1, true) => 4,
                (1, false) => 5,
                (2, true) => 2,
                _ => 3,
            };
            out.push((x, y, face));
        }
    }
    out
}

#[test]
fn reflection_and_refraction_pick_the_face_the_cpu_direction_points_at() {
    const SIZE: u32 = 64;
    let (eye, forward) = (Vec3::new(0.8, 0.6, 2.0), Vec3::new(-0.8, -0.6, -2.0));
    let mut devices = Devices::new(SIZE, SIZE);
    for (what, eta) in [("reflection", None), ("refraction", Some(0.9f32))] {
        let images = devices.render(|| {
            let mut m = Material::new();
            match eta {
                None => m.set_reflect_texture(Some(faces("reflection"))),
                Some(eta) => {
                    m.set_refract_texture(Some(faces("refraction")));
                    m.set_refract_coef(eta);
                }
            }
            let mut w = World::new();
            w.add(camera(SIZE, 100.0, eye, forward));
            w.add(Entity::model("sphere", sphere(m)));
            w
        });
        let expected = expected_faces(SIZE, eye, forward, |i, n| match eta {
            None => reflect(i, n),
            Some(eta) => refract(i, n, eta),
        });
        assert!(expected.len() > 200, "{} pixels checked", expected.len());
        let faces_seen: std::collections::BTreeSet<_> = expected.iter().map(|e| e.2).collect();
        // A mirror shows most of the sky; η 0.9 bends the view little.
        let least = if eta.is_some() { 1 } else { 3 };
        assert!(faces_seen.len() >= least, "{what}: faces {faces_seen:?}");
        for (name, img) in &images {
            for &(x, y, face) in &expected {
                let c = img.get_pixel(x, y).0;
                assert!(
                    close(c, COLOURS[face], 1),
                    "{name}: {what} at ({x}, {y}) shows {c:?}, the CPU's direction the {} face",
                    farol_core::texture::CUBE_FACE_NAMES[face]
                );
            }
        }
    }
}

/// A 2 × 2 quad facing +Z with tangents +X, lit by a directional light, with
/// the normal map `texel` (or none).
fn lit_quad(texel: Option<[u8; 3]>, shininess: u8) -> World {
    let vertices = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
        .map(|(x, y)| {
            Vertex::new(
                Vec3::new(x, y, 0.0),
                Vec2::new(0.5 * (x + 1.0), 0.5 * (y + 1.0)),
                Vec3::Z,
            )
        })
        .to_vec();
    let buffer = Buffer::new(vertices, vec![0, 1, 2, 0, 2, 3])
        .unwrap()
        .with_tangents(vec![Vec3::X; 4])
        .unwrap();
    let mut m = Material::with_color(Vec4::new(0.9, 0.7, 0.5, 1.0));
    m.set_shininess(shininess);
    if let Some(t) = texel {
        let path = dir("normal-maps").join(format!("{}-{}-{}.png", t[0], t[1], t[2]));
        image::RgbaImage::from_pixel(4, 4, image::Rgba([t[0], t[1], t[2], 255]))
            .save(&path)
            .unwrap();
        m.set_normal_texture(Some(path.into()));
    }
    let mut mesh = Mesh::new();
    mesh.add_buffer(Arc::new(buffer), m);
    let mut w = World::new();
    w.set_ambient(Vec3::splat(0.1));
    w.add(camera(32, 100.0, Vec3::new(0.0, 0.0, 2.0), Vec3::NEG_Z));
    w.add(Entity::light(
        "sun",
        Light::directional(Vec3::new(0.3, 0.5, 1.0), Vec3::ONE),
    ));
    w.add(
        Entity::light("lamp", Light::point(Vec3::new(0.5, 0.4, 0.3), 0.1))
            .with_position(Vec3::new(-0.5, 0.8, 1.5)),
    );
    // Turned 40° about the view axis, so that the tangent frame is not the
    // eye's axes (where the transpose would be the same matrix).
    let mut quad = Entity::model("quad", Arc::new(mesh));
    quad.transform.rotation = Quat::from_rotation_z(40f32.to_radians());
    w.add(quad);
    w
}

#[test]
fn a_flat_normal_map_renders_as_none_and_a_tilted_one_as_the_formula() {
    const SIZE: u32 = 32;
    let mut devices = Devices::new(SIZE, SIZE);
    // (128, 128, 255): the course's flat map; some students' transpose
    // turns a tilted map the wrong way, which the second half catches.
    // Diffuse light. (128 is 0.502: the flat map tilts the normal by 0.3°,
    // which under a highlight moves the specular by more than a rounding:
    // measured 4/255 at shininess 8, 2/255 at 32 where the highlight is
    // narrower. The formula is the formula: farol does not special-case 128.)
    for shininess in [0] {
        let plain = devices.render(|| lit_quad(None, shininess));
        let flat = devices.render(|| lit_quad(Some([128, 128, 255]), shininess));
        for ((name, a), (_, b)) in plain.iter().zip(&flat) {
            for (p, q) in a.pixels().zip(b.pixels()) {
                assert!(
                    close(p.0, q.0, 1),
                    "{name}: flat map {:?} vs none {:?}",
                    q.0,
                    p.0
                );
            }
        }
    }
    // Tilted toward +T and +B: the whole quad is lit as the mapped normal,
    // a directional light only, no specular: one colour.
    let texel = [200u8, 160, 200];
    let tilted = devices.render(|| {
        let mut w = lit_quad(Some(texel), 0);
        let lamp = w.lights()[1];
        w.remove(lamp);
        w
    });
    // Eye space is world space here but for the camera's translation.
    let t = Vec3::from_array(texel.map(|c| f32::from(c) / 255.0));
    let turn = Quat::from_rotation_z(40f32.to_radians());
    let tangent = turn * Vec3::X;
    let sun = LightUniform {
        vector: Vec3::new(0.3, 0.5, 1.0).extend(0.0),
        color: Vec3::ONE,
        linear_attenuation: 0.0,
        ..LightUniform::default()
    };
    let lit = |normal: Vec3| {
        farol_core::lighting::to_rgba8(shade(
            &Fragment {
                position: Vec3::new(0.0, 0.0, -2.0),
                normal,
                base_color: Vec4::new(0.9, 0.7, 0.5, 1.0),
            },
            0.0,
            Vec3::splat(0.1),
            &[sun],
        ))
    };
    let expected = lit(normal_mapped(Vec3::Z, tangent, t, 1.0));
    // The transposed (wrong) frame: (T·m, B·m, N·m).
    let (b, m) = (Vec3::Z.cross(tangent), 2.0 * t - Vec3::ONE);
    let wrong = lit(Vec3::new(tangent.dot(m), b.dot(m), Vec3::Z.dot(m)).normalize());
    assert!(
        !close(wrong, expected, 4),
        "the test tells the transpose apart"
    );
    for (name, img) in &tilted {
        let c = img.get_pixel(SIZE / 2, SIZE / 2).0;
        assert!(
            close(c, expected, 2),
            "{name}: {c:?}, the formula {expected:?}"
        );
    }
}

#[test]
fn the_sky_depth_is_written_once_in_core_and_read_by_both_shaders() {
    let depth = format!("{}", farol_core::program::SKY_DEPTH);
    assert!(
        farol_gl::SKYBOX_VERT
            .text
            .contains(&format!("clip.w * {depth}"))
    );
    assert!(farol_wgpu::SKYBOX_WGSL.contains(&format!("clip.w * {depth}")));
}

#[test]
fn a_face_edge_blends_the_two_faces_seamlessly() {
    const SIZE: u32 = 33;
    let mut devices = Devices::new(SIZE, SIZE);
    // Looking along a horizontal diagonal, the centre column lies on the
    // edge between two side faces wherever the ray's |y| is below its |x|
    // (= |z|): rows whose y/|x| is under 0.6 of the 90° view's half-height
    // (tan 45° · √2 = 1.41). The four vertical edges, the faces in the
    // course's order (left −X, right +X, front +Z, back −Z).
    for (forward, a, b) in [
        (Vec3::new(1.0, 0.0, 1.0), 1, 2),
        (Vec3::new(-1.0, 0.0, 1.0), 2, 0),
        (Vec3::new(-1.0, 0.0, -1.0), 0, 3),
        (Vec3::new(1.0, 0.0, -1.0), 3, 1),
    ] {
        let images = devices.render(|| {
            let mut w = World::new();
            w.add(camera(SIZE, 100.0, Vec3::ZERO, forward));
            w.add(Entity::skybox("sky", skybox("edge")));
            w
        });
        let mean: [u8; 4] = std::array::from_fn(|k| {
            (u16::from(COLOURS[a][k]) + u16::from(COLOURS[b][k])).div_ceil(2) as u8
        });
        let on_edge = (0..SIZE).filter(|&y| {
            let v = 1.0 - 2.0 * (y as f32 + 0.5) / SIZE as f32;
            v.abs() * std::f32::consts::SQRT_2 < 0.6
        });
        // Clamped to each face, a device would show one face's colour here
        // (wgpu's GL backend did, until farol-wgpu turned seamless filtering on).
        for (name, img) in &images {
            let mut rows = 0;
            for y in on_edge.clone() {
                let c = img.get_pixel(SIZE / 2, y).0;
                assert!(
                    close(c, mean, 1),
                    "{name}: looking along {forward}, row {y}: {c:?} on the edge, not the faces' mean {mean:?}"
                );
                rows += 1;
            }
            assert!(rows >= 10, "{rows} rows on the edge");
        }
    }
}
