//! Course-shaped files made on the spot, for benchmarks and tests: a UV sphere
//! written the way the course's exporter writes (`%f` numbers, one list per
//! element, normals and texcoords).

use std::f32::consts::PI;

use crate::document::{BufferElement, MaterialElement, MeshDocument};
use crate::write::{NumberStyle, write_document};

/// A UV sphere of `rings × segments` quads (`(rings + 1) · (segments + 1)`
/// vertices, `2 · rings · segments` triangles) with normals and texcoords, and
/// the course bunny's material (colour 1,0.7,0.4,1, shininess 255).
pub fn uv_sphere(rings: u32, segments: u32) -> MeshDocument {
    let mut b = BufferElement {
        material: MaterialElement {
            color: Some([1.0, 0.7, 0.4, 1.0]),
            shininess: Some(255),
            ..Default::default()
        },
        texcoords: Some(Vec::new()),
        normals: Some(Vec::new()),
        ..Default::default()
    };
    for r in 0..=rings {
        let v = r as f32 / rings as f32;
        let (sin_t, cos_t) = (v * PI).sin_cos();
        for s in 0..=segments {
            let u = s as f32 / segments as f32;
            let (sin_p, cos_p) = (u * 2.0 * PI).sin_cos();
            let n = [sin_t * cos_p, cos_t, -sin_t * sin_p];
            b.coords.extend(n.map(|c| c * 0.5));
            b.normals.as_mut().expect("set above").extend(n);
            b.texcoords
                .as_mut()
                .expect("set above")
                .extend([u, 1.0 - v]);
        }
    }
    let row = segments + 1;
    for r in 0..rings {
        for s in 0..segments {
            let a = r * row + s;
            let (b_, c, d) = (a + row, a + row + 1, a + 1);
            b.indices.extend([a, b_, c, a, c, d]);
        }
    }
    MeshDocument {
        buffers: vec![b],
        ..Default::default()
    }
}

/// [`uv_sphere`] sized like the course's bunny file (about 36k vertices with
/// normals, 72k triangles), as `%f` text: about 3.5 MB.
pub fn course_bunny_sized() -> String {
    write_document(&uv_sphere(150, 239), NumberStyle::Fixed6)
}
