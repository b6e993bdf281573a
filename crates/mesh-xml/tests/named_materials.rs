//! The older layout's Practice-7 files: a `<materials>` block of named
//! materials (`<name>`, `<diffuse>` for the colour, cube-map and reflection
//! textures), submeshes that name one, and elements farol does not read —
//! never dropped in silence.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::path::Path;

use farol_core::glam::Vec4;
use farol_core::{BlendMode, Mesh, TextureSource};
use farol_mesh_xml::{ErrorKind, Layout, MeshDocument, parse_document};

const QUAD: &str = "<indices>0,1,2,0,2,3</indices>\
    <coords>-1,-1,0,1,-1,0,1,1,0,-1,1,0</coords>\
    <texcoords>0,0,1,0,1,1,0,1</texcoords>\
    <normals>0,0,1,0,0,1,0,0,1,0,0,1</normals>";

fn parse(text: &str) -> MeshDocument {
    parse_document(text, Path::new("p7.msh.xml")).unwrap_or_else(|e| panic!("{e}"))
}

/// A skybox-like material and a reflective one, named, used by two submeshes
/// (the second with its own texture over the material's), defined after them.
fn older() -> String {
    format!(
        "<mesh><submeshes>\
         <submesh><material>sky</material>{QUAD}</submesh>\
         <submesh><material> glass </material><texture>own.png</texture>{QUAD}</submesh>\
         </submeshes>\
         <materials>\
         <material><name>sky</name><blend>alpha</blend><depthwrite>false</depthwrite>\
         <diffuse>1,1,1,1</diffuse><shininess>0</shininess>\
         <texture>l.png,r.png,f.png,b.png,t.png,d.png</texture></material>\
         <material><name>glass</name><diffuse>0.5,0.6,0.7,1</diffuse><shininess>96</shininess>\
         <texture>glass.png</texture>\
         <reflect_texture>l.png,r.png,f.png,b.png,t.png,d.png</reflect_texture>\
         <refract_texture>l.png,r.png,f.png,b.png,t.png,d.png</refract_texture>\
         <refract_coef>0.98</refract_coef></material>\
         </materials></mesh>"
    )
}

/// The same content in the current layout.
fn current() -> String {
    let cube = "<texture>l.png,r.png,f.png,b.png,t.png,d.png</texture>";
    format!(
        "<mesh><buffers>\
         <buffer><material><blend>alpha</blend><depthwrite>false</depthwrite>\
         <color>1,1,1,1</color><shininess>0</shininess>{cube}</material>{QUAD}</buffer>\
         <buffer><material><color>0.5,0.6,0.7,1</color><shininess>96</shininess>\
         <texture>own.png</texture>\
         <reflect_texture>l.png,r.png,f.png,b.png,t.png,d.png</reflect_texture>\
         <refract_texture>l.png,r.png,f.png,b.png,t.png,d.png</refract_texture>\
         <refract_coef>0.98</refract_coef></material>{QUAD}</buffer>\
         </buffers></mesh>"
    )
}

fn same_mesh(a: &Mesh, b: &Mesh, what: &str) {
    assert_eq!(a.parts.len(), b.parts.len(), "{what}");
    for (i, (p, q)) in a.parts.iter().zip(&b.parts).enumerate() {
        assert_eq!(p.material, q.material, "{what}: buffer {i}'s material");
        assert_eq!(
            p.buffer.vertices(),
            q.buffer.vertices(),
            "{what}: buffer {i}"
        );
        assert_eq!(p.buffer.indices(), q.buffer.indices(), "{what}: buffer {i}");
    }
}

#[test]
fn submeshes_take_their_named_material_and_keep_their_own_texture() {
    let doc = parse(&older());
    assert_eq!(doc.layout, Layout::Submeshes);
    assert_eq!(doc.materials.len(), 2);
    let sky = &doc.buffers[0];
    assert_eq!(sky.material_name.as_deref(), Some("sky"));
    assert_eq!(sky.material.depth_write, Some(false));
    assert_eq!(sky.material.blend, Some(BlendMode::Alpha));
    assert_eq!(
        sky.material.texture.as_ref().map(Vec::len),
        Some(6),
        "a cube map"
    );
    let glass = &doc.buffers[1];
    assert_eq!(glass.material_name.as_deref(), Some("glass"), "trimmed");
    assert_eq!(
        glass.material.color,
        Some([0.5, 0.6, 0.7, 1.0]),
        "<diffuse> is the colour"
    );
    assert_eq!(glass.material.shininess, Some(96));
    assert_eq!(glass.material.refract_coef, Some(0.98));
    assert_eq!(
        glass.material.texture,
        Some(vec!["own.png".to_owned()]),
        "the submesh's own texture over the material's"
    );
    let mesh = doc.to_mesh(Path::new(""));
    let m = &mesh.parts[1].material;
    assert!(matches!(
        m.reflect_texture(),
        Some(TextureSource::CubeMap(_))
    ));
    assert_eq!(m.color(), Vec4::new(0.5, 0.6, 0.7, 1.0));
    assert!(!mesh.parts[0].material.depth_write());
}

#[test]
fn the_course_layouts_give_the_same_mesh_as_the_current_one() {
    let base = Path::new("");
    let want = parse(&current()).to_mesh(base);
    same_mesh(&parse(&older()).to_mesh(base), &want, "named materials");
    // The older layout with the texture inside each submesh (test.msh.xml's).
    let inline = format!(
        "<mesh><submeshes><submesh><texture>own.png</texture>{QUAD}</submesh></submeshes></mesh>"
    );
    let inline_current = format!(
        "<mesh><buffers><buffer><material><texture>own.png</texture></material>{QUAD}</buffer></buffers></mesh>"
    );
    same_mesh(
        &parse(&inline).to_mesh(base),
        &parse(&inline_current).to_mesh(base),
        "texture inside the submesh",
    );
    // Written back, every variant is the current layout, and loads the same.
    for text in [older(), inline] {
        let doc = parse(&text);
        let written = farol_mesh_xml::write_document(&doc, farol_mesh_xml::NumberStyle::Exact);
        let back = parse(&written);
        assert_eq!(back, doc.as_current_layout());
        same_mesh(&back.to_mesh(base), &doc.to_mesh(base), "written back");
    }
}

#[test]
fn a_submesh_naming_no_defined_material_is_an_error_naming_both() {
    let text = format!(
        "<mesh><submeshes><submesh>{QUAD}</submesh><submesh><material>glas</material>{QUAD}</submesh></submeshes>\
         <materials><material><name>glass</name></material></materials></mesh>"
    );
    let e = parse_document(&text, Path::new("p7.msh.xml")).unwrap_err();
    assert_eq!(e.buffer, Some(1));
    assert!(matches!(&e.kind, ErrorKind::UnknownMaterial { name, .. } if name == "glas"));
    let msg = e.to_string();
    assert!(
        msg.contains("buffer 1") && msg.contains("\"glas\"") && msg.contains("only \"glass\""),
        "{msg}"
    );
    // Without any <materials>.
    let text = format!(
        "<mesh><submeshes><submesh><material>x</material>{QUAD}</submesh></submeshes></mesh>"
    );
    let msg = parse_document(&text, Path::new("p7.msh.xml"))
        .unwrap_err()
        .to_string();
    assert!(msg.contains("no named material"), "{msg}");
}

#[test]
fn named_materials_need_one_name_each() {
    for (text, what) in [
        (
            "<mesh><materials><material><diffuse>1,1,1,1</diffuse></material></materials></mesh>",
            "missing",
        ),
        (
            "<mesh><materials><material><name>a</name></material><material><name>a</name></material></materials></mesh>",
            "twice",
        ),
        (
            "<mesh><materials><material><name>a</name><diffuse>1,1,1</diffuse><color>1,1,1</color></material></materials></mesh>",
            "colour twice",
        ),
    ] {
        let e = parse_document(text, Path::new("p7.msh.xml")).unwrap_err();
        assert!(
            matches!(e.kind, ErrorKind::Missing | ErrorKind::Duplicate),
            "{what}: {e}"
        );
        assert!(e.to_string().contains("materials/material/"), "{what}: {e}");
    }
}

#[test]
fn elements_farol_does_not_read_are_named_with_their_line() {
    let text = format!(
        "<mesh>\n<buffers>\n<buffer>\n<colours>1,2,3</colours>\n{QUAD}\n<material><glow>1</glow></material>\n</buffer>\n\
         <buffer><colours>4</colours>{QUAD}</buffer>\n</buffers>\n<lod><level/></lod>\n</mesh>"
    );
    let doc = parse(&text);
    let seen: Vec<(&str, usize)> = doc
        .ignored
        .iter()
        .map(|i| (i.path.as_str(), i.line))
        .collect();
    assert_eq!(
        seen,
        [
            ("buffer/colours", 4),
            ("material/glow", 6),
            ("mesh/lod", 10)
        ],
        "each once, where it first appears; what they hold is not listed"
    );
    assert!(parse(&current()).ignored.is_empty());
}

#[test]
fn a_refraction_coefficient_must_be_positive_and_a_normal_map_needs_texcoords() {
    for coef in ["0", "-0.5", "nan", "inf", "x"] {
        let text = format!(
            "<mesh><buffers><buffer><material><refract_coef>{coef}</refract_coef></material>{QUAD}</buffer></buffers></mesh>"
        );
        let e = parse_document(&text, Path::new("p7.msh.xml")).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.starts_with("p7.msh.xml:") && msg.contains("<material/refract_coef>"),
            "{coef}: {msg}"
        );
    }
    let untextured = "<indices>0,1,2</indices><coords>0,0,0,1,0,0,0,1,0</coords>";
    let text = format!(
        "<mesh><buffers><buffer>{QUAD}</buffer><buffer><material><normal_texture>n.png</normal_texture></material>{untextured}</buffer></buffers></mesh>"
    );
    let e = parse_document(&text, Path::new("p7.msh.xml")).unwrap_err();
    assert_eq!(e.buffer, Some(1));
    assert!(
        matches!(e.kind, ErrorKind::NormalMapWithoutTexcoords),
        "{e}"
    );
    assert!(e.to_string().contains("<material/normal_texture>"), "{e}");
    // Through a named material too.
    let text = format!(
        "<mesh><submeshes><submesh><material>bricks</material>{untextured}</submesh></submeshes>\
         <materials><material><name>bricks</name><normal_texture>n.png</normal_texture></material></materials></mesh>"
    );
    let e = parse_document(&text, Path::new("p7.msh.xml")).unwrap_err();
    assert!(
        matches!(e.kind, ErrorKind::NormalMapWithoutTexcoords),
        "{e}"
    );
}
