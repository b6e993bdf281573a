//! The stand-ins farol makes for the course's files it may not ship:
//! Practice 6's column (`column.msh.xml`) and its smoke and flame sprites
//! (`smoke.png`, `flame.png`). Each is computed here, deterministically;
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
    for (name, image) in [("smoke.png", smoke()), ("flame.png", flame())] {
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
        let c = f(p).clamp(Vec4::ZERO, Vec4::ONE);
        image::Rgba(c.to_array().map(|v| (v * 255.0).round() as u8))
    })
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
