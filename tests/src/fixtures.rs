//! The small meshes and the texture the scene files in `tests/scenes/` use,
//! made by code so they can be re-made and checked: `tests/tests/conformance/scenes.rs`
//! fails if the committed files differ from what this writes (`FAROL_BLESS=1`
//! writes them).

use std::path::{Path, PathBuf};

use farol_core::BlendMode;
use farol_mesh_xml::{
    BufferElement, MaterialElement, MeshDocument, NumberStyle, synthetic, write_document,
};

/// The folder of the scene files.
pub fn scenes_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes")
}

fn quad(x0: f32, x1: f32, material: MaterialElement) -> BufferElement {
    rect([x0, -1.0], [x1, 1.0], 0.0, material)
}

/// A rectangle from `lo` to `hi` in the plane `z`, facing +Z, uv (0,0)–(1,1).
fn rect(lo: [f32; 2], hi: [f32; 2], z: f32, material: MaterialElement) -> BufferElement {
    let ([x0, y0], [x1, y1]) = (lo, hi);
    BufferElement {
        material,
        indices: vec![0, 1, 2, 0, 2, 3],
        coords: vec![x0, y0, z, x1, y0, z, x1, y1, z, x0, y1, z],
        texcoords: Some(vec![0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0]),
        normals: Some([0.0, 0.0, 1.0].repeat(4)),
        ..Default::default()
    }
}

/// One quad of [`ORDER_QUADS`]: lower-left, upper-right, z, colour.
pub type OrderQuad = ([f32; 2], [f32; 2], f32, [f32; 4]);

/// The buffers of `transparent-order.msh.xml`, in file order: (lower-left,
/// upper-right, z, colour). A near red quad and a far blue one, both of alpha
/// 0.5, overlapping in x −0.3..0.3, then the opaque grey background behind.
pub const ORDER_QUADS: [OrderQuad; 3] = [
    ([-1.0, -0.5], [0.3, 0.5], 0.3, [1.0, 0.1, 0.1, 0.5]),
    ([-0.3, -0.6], [1.0, 0.6], -0.3, [0.1, 0.2, 1.0, 0.5]),
    ([-1.4, -1.0], [1.4, 1.0], -0.8, [0.5, 0.5, 0.5, 1.0]),
];

/// The two texel colours of `fine-checker.png`; their mean (120, 120, 100)
/// is exact, so every mip level but the first holds only it.
pub const FINE_CHECKER: [[u8; 4]; 2] = [[200, 40, 120, 255], [40, 200, 80, 255]];

/// The colours of `blend-quads.msh.xml`: the opaque background, then the
/// quads drawn over it with alpha, add and mul blending (alpha 0.5).
pub const BLEND_BACKGROUND: [f32; 4] = [0.2, 0.6, 0.8, 1.0];
/// See [`BLEND_BACKGROUND`]: the alpha, add and mul quads' colours, in order.
pub const BLEND_QUADS: [(BlendMode, [f32; 4]); 3] = [
    (BlendMode::Alpha, [1.0, 0.2, 0.2, 0.5]),
    (BlendMode::Add, [0.6, 0.6, 0.2, 0.5]),
    (BlendMode::Mul, [0.5, 1.0, 0.5, 0.5]),
];
/// The x range of each of the [`BLEND_QUADS`] (y from −0.5 to 0.5, z = 0).
pub const BLEND_QUAD_X: [[f32; 2]; 3] = [[-1.2, -0.45], [-0.35, 0.35], [0.45, 1.2]];

/// Every fixture file: its path relative to [`scenes_dir`] and its bytes.
pub fn files() -> Vec<(&'static str, Vec<u8>)> {
    let sphere = write_document(&synthetic::uv_sphere(24, 36), NumberStyle::Fixed6);
    let textured = MeshDocument {
        buffers: vec![quad(
            -1.0,
            1.0,
            MaterialElement {
                texture: Some(vec!["checker.png".into()]),
                ..Default::default()
            },
        )],
        ..Default::default()
    };
    let material = |color: [f32; 4], shininess: u8| MaterialElement {
        color: Some(color),
        shininess: Some(shininess),
        ..Default::default()
    };
    let three = MeshDocument {
        buffers: vec![
            quad(-1.2, -0.45, material([1.0, 0.3, 0.3, 1.0], 0)),
            quad(-0.35, 0.35, material([0.3, 1.0, 0.3, 1.0], 32)),
            quad(0.45, 1.2, material([0.3, 0.3, 1.0, 1.0], 128)),
        ],
        ..Default::default()
    };
    let mut png = Vec::new();
    let img = image::RgbaImage::from_fn(8, 8, |x, y| {
        image::Rgba(crate::scenes::CHECKER[usize::from(y >= 4) * 2 + usize::from(x >= 4)])
    });
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .expect("a PNG can be encoded in memory");
    // Blending: an opaque background behind three half-transparent quads.
    let mut blend = vec![rect(
        [-1.4, -1.0],
        [1.4, 1.0],
        -0.5,
        MaterialElement {
            color: Some(BLEND_BACKGROUND),
            ..Default::default()
        },
    )];
    for ((mode, color), [x0, x1]) in BLEND_QUADS.into_iter().zip(BLEND_QUAD_X) {
        blend.push(rect(
            [x0, -0.5],
            [x1, 0.5],
            0.0,
            MaterialElement {
                color: Some(color),
                blend: Some(mode),
                ..Default::default()
            },
        ));
    }
    let blend = MeshDocument {
        buffers: blend,
        ..Default::default()
    };
    // Culling: two quads the scene turns away from the camera; only the one
    // with culling off is drawn (its back face, lit as its front: the normal
    // is not flipped, as in the course).
    let culling = |flag: bool, color: [f32; 4]| MaterialElement {
        color: Some(color),
        shininess: Some(24),
        culling: Some(flag),
        ..Default::default()
    };
    let backs = MeshDocument {
        buffers: vec![
            quad(-1.2, -0.1, culling(false, [0.9, 0.5, 0.3, 1.0])),
            quad(0.1, 1.2, culling(true, [0.3, 0.5, 0.9, 1.0])),
        ],
        ..Default::default()
    };
    // Depth writes: a near quad that writes no depth, listed first, then a
    // far opaque quad; the frame draws the opaque one first.
    let depth = MeshDocument {
        buffers: vec![
            rect(
                [-1.0, -0.6],
                [0.4, 0.6],
                0.4,
                MaterialElement {
                    color: Some([0.9, 0.3, 0.3, 1.0]),
                    depth_write: Some(false),
                    ..Default::default()
                },
            ),
            rect(
                [-0.4, -0.8],
                [1.0, 0.8],
                -0.4,
                MaterialElement {
                    color: Some([0.3, 0.4, 0.9, 1.0]),
                    ..Default::default()
                },
            ),
        ],
        ..Default::default()
    };
    // Minification: a 256 × 256 checker of single texels, whose 2 × 2 means
    // are exact (so every mip level past 0 is its one mean colour on every
    // backend), on a quad the scene shows at about 54 pixels across.
    let mut fine = Vec::new();
    image::RgbaImage::from_fn(256, 256, |x, y| {
        image::Rgba(FINE_CHECKER[((x + y) % 2) as usize])
    })
    .write_to(
        &mut std::io::Cursor::new(&mut fine),
        image::ImageFormat::Png,
    )
    .expect("a PNG can be encoded in memory");
    let minified = MeshDocument {
        buffers: vec![quad(
            -1.0,
            1.0,
            MaterialElement {
                texture: Some(vec!["fine-checker.png".into()]),
                ..Default::default()
            },
        )],
        ..Default::default()
    };
    // Transparent order: a near red and a far blue quad of alpha 0.5, in
    // that order, overlapping, then the opaque background they are over.
    let order = MeshDocument {
        buffers: ORDER_QUADS
            .iter()
            .map(|&(lo, hi, z, color)| {
                rect(
                    lo,
                    hi,
                    z,
                    MaterialElement {
                        color: Some(color),
                        ..Default::default()
                    },
                )
            })
            .collect(),
        ..Default::default()
    };
    vec![
        (
            "meshes/transparent-order.msh.xml",
            write_document(&order, NumberStyle::Fixed6).into_bytes(),
        ),
        ("meshes/fine-checker.png", fine),
        (
            "meshes/fine-checker-quad.msh.xml",
            write_document(&minified, NumberStyle::Fixed6).into_bytes(),
        ),
        (
            "meshes/blend-quads.msh.xml",
            write_document(&blend, NumberStyle::Fixed6).into_bytes(),
        ),
        (
            "meshes/back-faces.msh.xml",
            write_document(&backs, NumberStyle::Fixed6).into_bytes(),
        ),
        (
            "meshes/depth-write.msh.xml",
            write_document(&depth, NumberStyle::Fixed6).into_bytes(),
        ),
        ("meshes/sphere.msh.xml", sphere.into_bytes()),
        (
            "meshes/quad.msh.xml",
            write_document(&textured, NumberStyle::Fixed6).into_bytes(),
        ),
        ("meshes/checker.png", png),
        (
            "meshes/three-buffers.msh.xml",
            write_document(&three, NumberStyle::Fixed6).into_bytes(),
        ),
    ]
}

/// Writes a cube map of six solid 8 × 8 faces into `dir` (made if need be),
/// `colours` in the course's order (left, right, front, back, top, bottom),
/// each face named for its place; returns their paths in that order. A test
/// gives a folder of its own: tests run at once, and one rewriting a face
/// another reads would race.
pub fn solid_cube_faces(dir: &Path, colours: &[[u8; 4]; 6]) -> [PathBuf; 6] {
    #[allow(clippy::unwrap_used)] // a fixture that cannot be written fails its test
    std::fs::create_dir_all(dir).unwrap();
    std::array::from_fn(|i| {
        let path = dir.join(format!("{}.png", farol_core::texture::CUBE_FACE_NAMES[i]));
        #[allow(clippy::unwrap_used)]
        image::RgbaImage::from_pixel(8, 8, image::Rgba(colours[i]))
            .save(&path)
            .unwrap();
        path
    })
}
