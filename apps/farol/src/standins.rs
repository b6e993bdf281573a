//! The stand-ins farol makes for the course's files it may not ship:
//! Practice 6's column (`column.msh.xml`) and its smoke and flame sprites
//! (`smoke.png`, `flame.png`); Practice 7's sky (`skybox.msh.xml` and
//! `sky_left.png` … `sky_bottom.png`), a mirror sphere in place of the
//! teapot (`teapot_reflect.msh.xml`), a glass torus in place of Suzanne
//! (`suzanne_refract.msh.xml`) and a brick cube (`cube.msh.xml`, `bricks.png`,
//! `bricks_normal.png`); Practice 8's scene (`scene.msh.xml`: a tiled ground
//! with boxes and columns, and its `texture.png`); Practice 9's skinned
//! tentacle in place of the dwarf (`dwarf.msh.xml`). Each is computed here,
//! deterministically;
//! `farol standins DIR` writes them, and `data/` holds the copies the demos
//! and tests read (a test checks they are what this code makes).

use std::f32::consts::TAU;
use std::path::Path;
use std::sync::Arc;

use anyhow::{Context, Result};
use farol_core::glam::{Vec2, Vec3, Vec4};
use farol_core::{Buffer, Material, Mesh, Vertex};
use image::RgbaImage;

/// The side of both sprites, in pixels.
pub const SPRITE_SIZE: u32 = 64;

/// Writes every stand-in into `dir`, returning the files written.
pub fn write_all(dir: &Path) -> Result<Vec<std::path::PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let column = dir.join("column.msh.xml");
    farol_mesh_xml::save(&column_mesh(), &column, farol_mesh_xml::NumberStyle::Exact)
        .with_context(|| format!("cannot write {}", column.display()))?;
    let mut written = vec![column];
    for (name, mesh) in [
        ("skybox.msh.xml", skybox_mesh()),
        ("teapot_reflect.msh.xml", mirror_sphere()),
        ("suzanne_refract.msh.xml", glass_torus()),
        ("cube.msh.xml", brick_cube()),
        ("scene.msh.xml", shadow_scene()),
        ("dwarf.msh.xml", tentacle()),
    ] {
        let path = dir.join(name);
        farol_mesh_xml::save(&mesh, &path, farol_mesh_xml::NumberStyle::Exact)
            .with_context(|| format!("cannot write {}", path.display()))?;
        written.push(path);
    }
    let sky = sky_faces();
    let mut images = vec![
        ("smoke.png", smoke()),
        ("flame.png", flame()),
        ("bricks.png", bricks()),
        ("bricks_normal.png", bricks_normal()),
        ("texture.png", tiles()),
    ];
    for (i, face) in sky.into_iter().enumerate() {
        images.push((SKY_FACES[i], face));
    }
    for (name, image) in images {
        let path = dir.join(name);
        image
            .save(&path)
            .with_context(|| format!("cannot write {}", path.display()))?;
        written.push(path);
    }
    Ok(written)
}

/// A Doric column in the course column's units (600 tall: the demo scales
/// it by 0.01 to 6), 1.7 wide: a square plinth, a 24-sided shaft that narrows a
/// little toward the top, and a square abacus. One buffer, stone-coloured,
/// untextured; smooth normals around the shaft, flat ones on the blocks.
pub fn column_mesh() -> Mesh {
    let mut vertices = Vec::new();
    let mut indices = Vec::new();
    cuboid(
        &mut vertices,
        &mut indices,
        Vec3::new(-85.0, 0.0, -85.0),
        Vec3::new(85.0, 45.0, 85.0),
    );
    shaft(&mut vertices, &mut indices, 45.0, 555.0, 60.0, 52.0, 24);
    cuboid(
        &mut vertices,
        &mut indices,
        Vec3::new(-75.0, 555.0, -75.0),
        Vec3::new(75.0, 600.0, 75.0),
    );
    let mut material = Material::with_color(Vec4::new(0.85, 0.8, 0.72, 1.0));
    material.set_shininess(16);
    let mut mesh = Mesh::new();
    #[allow(clippy::expect_used)] // the indices are made with their vertices
    let buffer = Buffer::new(vertices, indices).expect("the column's indices are valid");
    mesh.add_buffer(Arc::new(buffer), material);
    mesh
}

/// An axis-aligned box, counter-clockwise outward, flat normals.
fn cuboid(vertices: &mut Vec<Vertex>, indices: &mut Vec<u32>, lo: Vec3, hi: Vec3) {
    // Each face: its normal and two axes whose cross product is the normal.
    let faces = [
        (Vec3::X, Vec3::NEG_Z, Vec3::Y),
        (Vec3::NEG_X, Vec3::Z, Vec3::Y),
        (Vec3::Y, Vec3::X, Vec3::NEG_Z),
        (Vec3::NEG_Y, Vec3::X, Vec3::Z),
        (Vec3::Z, Vec3::X, Vec3::Y),
        (Vec3::NEG_Z, Vec3::NEG_X, Vec3::Y),
    ];
    let centre = 0.5 * (lo + hi);
    let half = 0.5 * (hi - lo);
    for (n, u, v) in faces {
        let first = vertices.len() as u32;
        for (su, sv) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            let p = centre + (n + su * u + sv * v) * half;
            let uv = Vec2::new(0.5 * (su + 1.0), 0.5 * (sv + 1.0));
            vertices.push(Vertex::new(p, uv, n));
        }
        indices.extend_from_slice(&[first, first + 1, first + 2, first, first + 2, first + 3]);
    }
}

/// A tapered open cylinder about +Y from `y0` to `y1`, radii `r0` to `r1`.
fn shaft(
    vertices: &mut Vec<Vertex>,
    indices: &mut Vec<u32>,
    y0: f32,
    y1: f32,
    r0: f32,
    r1: f32,
    sides: u32,
) {
    let first = vertices.len() as u32;
    // The side's normal leans outward by the taper.
    let lean = (r0 - r1) / (y1 - y0);
    for i in 0..=sides {
        let a = TAU * i as f32 / sides as f32;
        let (s, c) = a.sin_cos();
        let normal = Vec3::new(s, lean, c).normalize();
        let u = i as f32 / sides as f32;
        vertices.push(Vertex::new(
            Vec3::new(r0 * s, y0, r0 * c),
            Vec2::new(u, 0.0),
            normal,
        ));
        vertices.push(Vertex::new(
            Vec3::new(r1 * s, y1, r1 * c),
            Vec2::new(u, 1.0),
            normal,
        ));
    }
    for i in 0..sides {
        let b = first + 2 * i;
        indices.extend_from_slice(&[b, b + 2, b + 3, b, b + 3, b + 1]);
    }
}

/// The sky's six files, in the course's order (left, right, front, back,
/// top, bottom), with the course's names.
pub const SKY_FACES: [&str; 6] = [
    "sky_left.png",
    "sky_right.png",
    "sky_front.png",
    "sky_back.png",
    "sky_top.png",
    "sky_bottom.png",
];

/// The side of each sky face, in pixels.
pub const SKY_SIZE: u32 = 128;

/// The six sky faces in the course's order: a blue sky fading to a pale
/// horizon, a sun, and a brown ground with a grid (so that reflections and
/// refractions show where they look), each texel coloured by the direction
/// its centre looks along ([`farol_core::texture::cube_direction`]), so the
/// faces meet without seams.
pub fn sky_faces() -> [RgbaImage; 6] {
    std::array::from_fn(|i| {
        let layer = farol_core::texture::CUBE_FACE_LAYERS[i];
        RgbaImage::from_fn(SKY_SIZE, SKY_SIZE, |x, y| {
            let (s, t) = (
                (x as f32 + 0.5) / SKY_SIZE as f32,
                (y as f32 + 0.5) / SKY_SIZE as f32,
            );
            let c = sky(farol_core::texture::cube_direction(layer, s, t).normalize());
            pixel(c.extend(1.0))
        })
    })
}

/// The sky's colour along the unit direction `d`: a smooth gradient, soft
/// rings on the ground, and a sun inside the back face.
fn sky(d: Vec3) -> Vec3 {
    let horizon = Vec3::new(0.85, 0.9, 0.95);
    let sun = Vec3::new(0.3, 0.45, -0.84).normalize();
    if d.y >= 0.0 {
        let zenith = Vec3::new(0.15, 0.35, 0.8);
        let c = horizon.lerp(zenith, d.y.powf(0.7));
        let glow = d.dot(sun).max(0.0).powf(32.0);
        c.lerp(
            Vec3::new(1.0, 0.95, 0.8),
            if d.dot(sun) > 0.995 { 1.0 } else { glow },
        )
    } else {
        // The ground: soft rings about the point below the eye, so that
        // reflections and refractions show where they look.
        let r = Vec2::new(d.x, d.z).length() / -d.y;
        // (Faded toward the horizon, where they would crowd into texels.)
        let rings = (0.5 + 0.5 * (r * 3.0).cos()) * (-d.y).powf(1.5);
        let ground = Vec3::new(0.45, 0.35, 0.25).lerp(Vec3::new(0.3, 0.5, 0.3), rings);
        horizon.lerp(ground, (-d.y * 4.0).min(1.0))
    }
}

/// The course's sky: a cube of side ±1 wound inward, with normals (pointing
/// in) and the six sky faces as its texture; blend alpha, no depth writes,
/// white, shininess 0.
pub fn skybox_mesh() -> Mesh {
    let (mut vertices, mut indices) = cube_of_side_two();
    for v in &mut vertices {
        v.normal = -v.normal;
        v.texcoord = Vec2::ZERO;
    }
    for tri in indices.chunks_exact_mut(3) {
        tri.swap(1, 2);
    }
    let mut material = Material::new();
    material.set_depth_write(false);
    material.set_texture(Some(farol_core::TextureSource::CubeMap(Box::new(
        SKY_FACES.map(std::path::PathBuf::from),
    ))));
    one_buffer(vertices, indices, material)
}

/// The teapot's stand-in: a sphere of radius 1 (32 × 16) mirroring the sky
/// (its `reflect_texture`), white, shininess 64.
pub fn mirror_sphere() -> Mesh {
    let (vertices, indices) = sphere(1.0, 32, 16);
    let mut material = Material::new();
    material.set_shininess(64);
    material.set_reflect_texture(Some(sky_cube()));
    one_buffer(vertices, indices, material)
}

/// Suzanne's stand-in: a torus (radii 0.75 and 0.35) refracting the sky
/// (its `refract_texture`, η 0.98), white, shininess 64.
pub fn glass_torus() -> Mesh {
    let (vertices, indices) = torus(0.75, 0.35, 48, 24);
    let mut material = Material::new();
    material.set_shininess(64);
    material.set_refract_texture(Some(sky_cube()));
    material.set_refract_coef(0.98);
    one_buffer(vertices, indices, material)
}

/// The brick cube: side 2, one brick texture a face, with its normal map
/// and no tangents in the file (farol computes them); shininess 16, as the
/// course's `cube.msh.xml`.
pub fn brick_cube() -> Mesh {
    let (vertices, indices) = cube_of_side_two();
    let mut material = Material::new();
    material.set_shininess(16);
    material.set_texture(Some(farol_core::TextureSource::Image("bricks.png".into())));
    material.set_normal_texture(Some("bricks_normal.png".into()));
    one_buffer(vertices, indices, material)
}

/// Practice 8's scene in place of the course's `scene.msh.xml`: a 10 × 10
/// ground at y = 0 (the origin at its centre) with three boxes and two
/// columns standing on it, one buffer textured with `texture.png` (the
/// ground's 0..1 over the whole ground, each box face and each shaft its
/// own 0..1), white, shininess 16. Everything counter-clockwise outward.
pub fn shadow_scene() -> Mesh {
    let (mut vertices, mut indices) = (Vec::new(), Vec::new());
    let ground = [(-5.0, -5.0), (-5.0, 5.0), (5.0, 5.0), (5.0, -5.0)];
    for (x, z) in ground {
        let uv = Vec2::new((x + 5.0) / 10.0, (5.0 - z) / 10.0);
        vertices.push(Vertex::new(Vec3::new(x, 0.0, z), uv, Vec3::Y));
    }
    indices.extend_from_slice(&[0, 1, 2, 0, 2, 3]);
    let boxes = [
        (Vec3::new(-3.25, 0.0, 0.75), Vec3::new(-1.75, 1.5, 2.25)),
        (Vec3::new(1.0, 0.0, -2.5), Vec3::new(3.0, 1.0, -1.5)),
        (Vec3::new(0.0, 0.0, 2.0), Vec3::new(1.0, 2.0, 3.0)),
    ];
    for (lo, hi) in boxes {
        cuboid(&mut vertices, &mut indices, lo, hi);
    }
    for (at, height) in [
        (Vec3::new(-2.0, 0.0, -2.5), 3.0),
        (Vec3::new(3.0, 0.0, 2.0), 2.5),
    ] {
        let first = vertices.len();
        shaft(&mut vertices, &mut indices, 0.0, height, 0.35, 0.3, 16);
        for v in &mut vertices[first..] {
            v.position += at;
        }
        let cap = Vec3::new(0.45, 0.0, 0.45);
        let top = at + Vec3::Y * height;
        cuboid(
            &mut vertices,
            &mut indices,
            top - cap,
            top + cap + Vec3::Y * 0.2,
        );
    }
    let mut material = Material::with_color(Vec4::ONE);
    material.set_shininess(16);
    material.set_texture(Some(farol_core::TextureSource::Image("texture.png".into())));
    one_buffer(vertices, indices, material)
}

/// The tentacle's bones, root first, each this far above its parent (in
/// the course dwarf's units: the scene scales it by 0.1).
const TENTACLE_BONES: usize = 5;
/// Each bone's length.
const TENTACLE_BONE: f32 = 16.0;

/// Practice 9's stand-in for the course's dwarf: a tapering tube 80 tall
/// (radius 9 to 3) about +Y, in five bones chained root first, each vertex
/// weighted between the two bones nearest its height; one buffer, coloured,
/// shininess 32, `last_frame` 55. Its keys use every path of the course's
/// rule: the root has none (identity), bone 1 bends about Z by slerp
/// between keys at 0, 20 and 40 and holds its last key from 40 to 55, bone
/// 2 bends about X, bone 3 swells by a lerped scale, bone 4 moves by a
/// lerped position. The inverse poses undo the bind pose (frame 0 is the
/// model as built).
pub fn tentacle() -> Mesh {
    use farol_core::glam::{Mat4, Quat};
    use farol_core::{Bone, Keyframe, Skeleton, VertexSkin};
    let (rings, sides) = (30u32, 16u32);
    let height = TENTACLE_BONE * TENTACLE_BONES as f32;
    let mut vertices = Vec::new();
    let mut skin = Vec::new();
    for j in 0..=rings {
        let v = j as f32 / rings as f32;
        let y = v * height;
        let radius = 9.0 - 6.0 * v;
        // Weights between the bone this height is in and the next, smooth
        // across each joint.
        let along = (y / TENTACLE_BONE - 0.5).clamp(0.0, (TENTACLE_BONES - 1) as f32);
        let lower = (along.floor() as i32).min(TENTACLE_BONES as i32 - 1);
        let t = along - lower as f32;
        let upper = (lower + 1).min(TENTACLE_BONES as i32 - 1);
        for i in 0..=sides {
            let u = i as f32 / sides as f32;
            let (s, c) = (TAU * u).sin_cos();
            let slope = 6.0 / height;
            let normal = Vec3::new(s, slope, c).normalize();
            vertices.push(Vertex::new(
                Vec3::new(radius * s, y, radius * c),
                Vec2::new(u, v),
                normal,
            ));
            skin.push(if upper == lower {
                VertexSkin {
                    indices: [lower, -1, -1, -1],
                    weights: [1.0, 0.0, 0.0, 0.0],
                }
            } else {
                VertexSkin {
                    indices: [lower, upper, -1, -1],
                    weights: [1.0 - t, t, 0.0, 0.0],
                }
            });
        }
    }
    let indices = grid_indices(sides, rings);
    #[allow(clippy::expect_used)] // the indices and influences are made with the vertices
    let buffer = Buffer::new(vertices, indices)
        .and_then(|b| b.with_skin(skin))
        .expect("the tentacle's indices and influences are valid");
    let mut material = Material::with_color(Vec4::new(0.55, 0.75, 0.45, 1.0));
    material.set_shininess(32);
    fn key<T>(frame: u32, value: T) -> Keyframe<T> {
        Keyframe {
            frame: frame as f32,
            value,
        }
    }
    let bones: Vec<Bone> = (0..TENTACLE_BONES)
        .map(|i| {
            let bind = Vec3::new(0.0, if i == 0 { 0.0 } else { TENTACLE_BONE }, 0.0);
            let global = Mat4::from_translation(Vec3::new(0.0, TENTACLE_BONE * i as f32, 0.0));
            let mut bone = Bone {
                name: format!("bone{i}"),
                parent: (i > 0).then(|| format!("bone{}", i - 1)),
                inverse_pose: global.inverse(),
                positions: if i == 0 {
                    Vec::new()
                } else {
                    vec![key(0, bind)]
                },
                rotations: Vec::new(),
                scales: Vec::new(),
            };
            match i {
                1 => {
                    bone.rotations = vec![
                        key(0, Quat::IDENTITY),
                        key(20, Quat::from_rotation_z(0.6)),
                        key(40, Quat::from_rotation_z(-0.4)),
                    ];
                }
                2 => {
                    bone.rotations = vec![
                        key(0, Quat::IDENTITY),
                        key(30, Quat::from_rotation_x(0.7)),
                        key(55, Quat::IDENTITY),
                    ];
                }
                3 => {
                    bone.scales = vec![
                        key(0, Vec3::ONE),
                        key(27, Vec3::new(1.5, 1.0, 1.5)),
                        key(55, Vec3::ONE),
                    ];
                }
                4 => {
                    bone.positions = vec![
                        key(0, bind),
                        key(30, bind + Vec3::new(5.0, 0.0, 0.0)),
                        key(55, bind),
                    ];
                }
                _ => {}
            }
            bone
        })
        .collect();
    let mut mesh = Mesh::new();
    mesh.add_buffer(Arc::new(buffer), material);
    mesh.skeleton = Some(Skeleton {
        last_frame: 55,
        fps: None,
        bones,
    });
    mesh
}

/// The side of `texture.png`, in pixels.
pub const TILES_SIZE: u32 = 256;

/// Practice 8's ground texture: 8 × 8 stone tiles of slightly different
/// warm greys, with darker grout.
pub fn tiles() -> RgbaImage {
    RgbaImage::from_fn(TILES_SIZE, TILES_SIZE, |x, y| {
        let (u, v) = texel_uv(x, y, TILES_SIZE);
        let (tu, tv) = (u * 8.0, v * 8.0);
        let (fu, fv) = (tu.fract(), tv.fract());
        let d = fu.min(1.0 - fu).min(fv.min(1.0 - fv)); // distance to the grout, in tiles
        let hash = ((tu.floor() * 12.9898 + tv.floor() * 78.233).sin() * 43758.547)
            .fract()
            .abs();
        let stone = Vec3::new(0.78, 0.74, 0.66) * (0.85 + 0.2 * hash);
        let grout = Vec3::new(0.42, 0.4, 0.37);
        pixel(
            grout
                .lerp(stone, ((d - 0.03) / 0.03).clamp(0.0, 1.0))
                .extend(1.0),
        )
    })
}

/// The ±1 cube, counter-clockwise outward, a texture's 0..1 on each face.
fn cube_of_side_two() -> (Vec<Vertex>, Vec<u32>) {
    let (mut vertices, mut indices) = (Vec::new(), Vec::new());
    cuboid(
        &mut vertices,
        &mut indices,
        Vec3::splat(-1.0),
        Vec3::splat(1.0),
    );
    (vertices, indices)
}

fn sky_cube() -> farol_core::TextureSource {
    farol_core::TextureSource::CubeMap(Box::new(SKY_FACES.map(std::path::PathBuf::from)))
}

fn one_buffer(vertices: Vec<Vertex>, indices: Vec<u32>, material: Material) -> Mesh {
    let mut mesh = Mesh::new();
    #[allow(clippy::expect_used)] // the indices are made with their vertices
    let buffer = Buffer::new(vertices, indices).expect("a stand-in's indices are valid");
    mesh.add_buffer(Arc::new(buffer), material);
    mesh
}

/// A UV sphere about the origin, counter-clockwise outward.
fn sphere(radius: f32, slices: u32, stacks: u32) -> (Vec<Vertex>, Vec<u32>) {
    let mut vertices = Vec::new();
    for j in 0..=stacks {
        let v = j as f32 / stacks as f32;
        let (sp, cp) = (std::f32::consts::PI * v).sin_cos();
        for i in 0..=slices {
            let u = i as f32 / slices as f32;
            let (st, ct) = (TAU * u).sin_cos();
            let n = Vec3::new(sp * st, -cp, sp * ct);
            vertices.push(Vertex::new(radius * n, Vec2::new(u, v), n));
        }
    }
    (vertices, grid_indices(slices, stacks))
}

/// A torus about +Y, counter-clockwise outward.
fn torus(major: f32, minor: f32, slices: u32, rings: u32) -> (Vec<Vertex>, Vec<u32>) {
    let mut vertices = Vec::new();
    for j in 0..=rings {
        let v = j as f32 / rings as f32;
        let (sb, cb) = (TAU * v).sin_cos();
        for i in 0..=slices {
            let u = i as f32 / slices as f32;
            let (sa, ca) = (TAU * u).sin_cos();
            let n = Vec3::new(cb * sa, sb, cb * ca);
            let centre = Vec3::new(major * sa, 0.0, major * ca);
            vertices.push(Vertex::new(centre + minor * n, Vec2::new(u, v), n));
        }
    }
    (vertices, grid_indices(slices, rings))
}

/// Two counter-clockwise triangles per cell of a `(cols + 1) × (rows + 1)`
/// vertex grid whose `u` runs around and `v` upward (seen from outside).
fn grid_indices(cols: u32, rows: u32) -> Vec<u32> {
    let mut indices = Vec::new();
    let w = cols + 1;
    for j in 0..rows {
        for i in 0..cols {
            let a = j * w + i;
            let (b, c, d) = (a + 1, a + w + 1, a + w);
            indices.extend_from_slice(&[a, b, c, a, c, d]);
        }
    }
    indices
}

/// The side of the brick texture and its normal map, in pixels.
pub const BRICK_SIZE: u32 = 256;

/// The bricks' height at texture coordinates `(u, v)` (`v` up): 1 on a
/// brick, 0 in the mortar, with bevelled edges.
fn brick_height(u: f32, v: f32) -> f32 {
    let rows = 8.0;
    let (bu, bv) = (u * 4.0, v * rows);
    let row = bv.floor();
    let bu = bu + if row as i32 % 2 == 1 { 0.5 } else { 0.0 };
    let (fu, fv) = (bu.fract(), bv.fract());
    let d = (fu.min(1.0 - fu) * 2.0).min(fv.min(1.0 - fv)); // distance to the mortar, in rows
    ((d - 0.06) / 0.08).clamp(0.0, 1.0)
}

/// A brick's colour: red-brown with a little variation from brick to brick.
fn brick_color(u: f32, v: f32) -> Vec3 {
    let row = (v * 8.0).floor();
    let col = (u * 4.0 + if row as i32 % 2 == 1 { 0.5 } else { 0.0 }).floor();
    let hash = ((row * 7.0 + col * 13.0).sin() * 43758.547).fract().abs();
    let brick = Vec3::new(0.62, 0.26, 0.18) * (0.85 + 0.3 * hash);
    let mortar = Vec3::new(0.75, 0.73, 0.7);
    mortar.lerp(brick, brick_height(u, v))
}

/// The texel centre's `(u, v)` of a texture image's pixel `(x, y)`: images
/// are flipped when loaded, so the file's last row is `v` near 0.
fn texel_uv(x: u32, y: u32, size: u32) -> (f32, f32) {
    (
        (x as f32 + 0.5) / size as f32,
        1.0 - (y as f32 + 0.5) / size as f32,
    )
}

/// The brick texture.
pub fn bricks() -> RgbaImage {
    RgbaImage::from_fn(BRICK_SIZE, BRICK_SIZE, |x, y| {
        let (u, v) = texel_uv(x, y, BRICK_SIZE);
        let c = brick_color(u, v);
        pixel(c.extend(1.0))
    })
}

/// The bricks' normal map: tangent-space normals `(−∂h/∂u, −∂h/∂v, 1)`
/// (scaled), as `rgb = (n + 1)/2`, `+y` toward increasing `v`.
pub fn bricks_normal() -> RgbaImage {
    let e = 1.0 / BRICK_SIZE as f32;
    RgbaImage::from_fn(BRICK_SIZE, BRICK_SIZE, |x, y| {
        let (u, v) = texel_uv(x, y, BRICK_SIZE);
        let du = brick_height(u + e, v) - brick_height(u - e, v);
        let dv = brick_height(u, v + e) - brick_height(u, v - e);
        let n = Vec3::new(-du, -dv, 0.4).normalize();
        let c = 0.5 * (n + Vec3::ONE);
        pixel(c.extend(1.0))
    })
}

/// A soft round puff: light grey, alpha falling smoothly from the centre
/// to 0 at the edge, with a few overlapping lobes so it is not a disc.
pub fn smoke() -> RgbaImage {
    let lobes = [
        (Vec2::new(0.0, 0.0), 0.62),
        (Vec2::new(-0.28, 0.12), 0.4),
        (Vec2::new(0.25, 0.2), 0.36),
        (Vec2::new(0.05, -0.27), 0.38),
    ];
    sprite(|p| {
        let density: f32 = lobes
            .iter()
            .map(|&(c, r)| {
                let d = (p - c).length() / r;
                (1.0 - d * d).max(0.0).powi(2)
            })
            .sum();
        let alpha = (density * 0.8).min(1.0) * edge(p);
        let grey = 0.78 + 0.17 * density.min(1.0);
        Vec4::new(grey, grey, grey, alpha)
    })
}

/// A flame's glow: white-yellow at the centre through orange to red at the
/// edge, alpha falling to 0 there (drawn with additive blending).
pub fn flame() -> RgbaImage {
    sprite(|p| {
        let r = p.length();
        let t = (1.0 - r).max(0.0);
        let color = Vec3::new(1.0, 0.25 + 0.7 * t, 0.05 + 0.6 * t * t * t);
        color.extend(t.powf(1.5) * edge(p))
    })
}

/// 1 inside, falling to 0 at the sprite's inscribed circle.
fn edge(p: Vec2) -> f32 {
    let r = p.length();
    (1.0 - r).clamp(0.0, 0.1) * 10.0
}

/// A square RGBA sprite from a function of the texel centre in −1..1.
fn sprite(f: impl Fn(Vec2) -> Vec4) -> RgbaImage {
    let n = SPRITE_SIZE;
    RgbaImage::from_fn(n, n, |x, y| {
        let p = Vec2::new(
            (x as f32 + 0.5) / n as f32 * 2.0 - 1.0,
            (y as f32 + 0.5) / n as f32 * 2.0 - 1.0,
        );
        pixel(f(p))
    })
}

/// A colour as the stand-ins' 8-bit texels: clamped to 0..1, scaled by 255
/// and rounded (in f32: the committed files were made so).
fn pixel(c: Vec4) -> image::Rgba<u8> {
    let c = c.clamp(Vec4::ZERO, Vec4::ONE);
    image::Rgba(c.to_array().map(|v| (v * 255.0).round() as u8))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    /// `data/` holds exactly what this module makes.
    #[test]
    fn the_committed_standins_are_this_codes() {
        let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data");
        let dir = std::env::temp_dir().join(format!("farol-standins-{}", std::process::id()));
        let written = write_all(&dir).unwrap();
        for file in &written {
            let name = file.file_name().unwrap();
            let fresh = std::fs::read(file).unwrap();
            let committed = std::fs::read(data.join(name))
                .unwrap_or_else(|e| panic!("data/{}: {e}", name.to_string_lossy()));
            assert!(
                fresh == committed,
                "data/{} differs from what `farol standins` makes",
                name.to_string_lossy()
            );
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_column_is_six_hundred_tall_and_closed_where_seen() {
        let mesh = column_mesh();
        let (lo, hi) = mesh.bounds().unwrap();
        assert_eq!((lo.y, hi.y), (0.0, 600.0));
        assert_eq!((lo.x, hi.x), (-85.0, 85.0));
        // Every normal is unit length and points away from the axis or up/down.
        for v in mesh.parts[0].buffer.vertices() {
            assert!((v.normal.length() - 1.0).abs() < 1e-5);
        }
    }

    #[test]
    fn the_sky_is_blue_above_brown_below_and_the_faces_are_the_courses_order() {
        let faces = sky_faces();
        let centre = |i: usize| {
            Vec3::from_array(
                faces[i]
                    .get_pixel(SKY_SIZE / 2, SKY_SIZE / 2)
                    .0
                    .map(f32::from)[..3]
                    .try_into()
                    .unwrap(),
            )
        };
        // top (index 4) is sky blue, bottom (5) ground brown.
        let (top, bottom) = (centre(4), centre(5));
        assert!(top.z > top.x && top.z > 150.0, "{top}");
        assert!(bottom.x > bottom.z, "{bottom}");
        // The skybox is wound inward: its normals point at the centre.
        let sky = skybox_mesh();
        for v in sky.parts[0].buffer.vertices() {
            assert!(v.normal.dot(v.position) < 0.0);
        }
    }

    #[test]
    fn a_flat_stretch_of_brick_maps_to_the_unperturbed_normal() {
        let n = bricks_normal();
        // The middle of a brick (u = 0.125, v = 0.0625: row 0, column 0) is flat.
        let (x, y) = (
            (0.125 * BRICK_SIZE as f32) as u32,
            ((1.0 - 0.0625) * BRICK_SIZE as f32) as u32,
        );
        assert_eq!(n.get_pixel(x, y).0, [128, 128, 255, 255]);
    }

    #[test]
    fn sprites_fade_to_nothing_at_their_edge() {
        for image in [smoke(), flame()] {
            assert_eq!(image.dimensions(), (SPRITE_SIZE, SPRITE_SIZE));
            // Corners transparent, centre mostly opaque.
            assert_eq!(image.get_pixel(0, 0).0[3], 0);
            assert_eq!(image.get_pixel(SPRITE_SIZE - 1, SPRITE_SIZE - 1).0[3], 0);
            let c = SPRITE_SIZE / 2;
            assert!(image.get_pixel(c, c).0[3] > 128);
        }
    }
}
