//! The small meshes and the texture the scene files in `tests/scenes/` use,
//! made by code so they can be re-made and checked: `tests/tests/scenes.rs`
//! fails if the committed files differ from what this writes (`FAROL_BLESS=1`
//! writes them).

use std::path::{Path, PathBuf};

use farol_mesh_xml::{
    BufferElement, MaterialElement, MeshDocument, NumberStyle, synthetic, write_document,
};

/// The folder of the scene files.
pub fn scenes_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes")
}

fn quad(x0: f32, x1: f32, material: MaterialElement) -> BufferElement {
    BufferElement {
        material,
        indices: vec![0, 1, 2, 0, 2, 3],
        coords: vec![x0, -1.0, 0.0, x1, -1.0, 0.0, x1, 1.0, 0.0, x0, 1.0, 0.0],
        texcoords: Some(vec![0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0]),
        normals: Some([0.0, 0.0, 1.0].repeat(4)),
        ..Default::default()
    }
}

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
    vec![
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
