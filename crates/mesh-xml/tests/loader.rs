//! The loader on a fixture for each feature of the format, and on every bad input.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::path::{Path, PathBuf};

use farol_core::glam::{Vec2, Vec3, Vec4};
use farol_core::{BlendMode, TextureSource};
use farol_mesh_xml::{
    ErrorKind, Layout, LoadError, NumberStyle, load, load_document, parse_document, write_document,
};

fn parse(text: &str) -> Result<farol_mesh_xml::MeshDocument, LoadError> {
    parse_document(text, Path::new("fixture.msh.xml"))
}

fn parse_err(text: &str) -> LoadError {
    parse(text).expect_err("this input must be rejected")
}

/// A quad in the current layout with every material field, tangents and skin.
const FULL: &str = "<mesh>
\t<buffers>
\t\t<buffer>
\t\t\t<material>
\t\t\t\t<blend>add</blend>
\t\t\t\t<color>1,0.7,0.4,0.5</color>
\t\t\t\t<texture>textures\\bricks.png</texture>
\t\t\t\t<normal_texture>bricks_normal.jpg</normal_texture>
\t\t\t\t<reflect_texture>l.png,r.png,f.png,b.png,t.png,d.png</reflect_texture>
\t\t\t\t<refract_texture>l.png,r.png,f.png,b.png,t.png,d.png</refract_texture>
\t\t\t\t<refract_coef>0.66</refract_coef>
\t\t\t\t<shininess>255</shininess>
\t\t\t\t<culling>false</culling>
\t\t\t\t<depthwrite>false</depthwrite>
\t\t\t</material>
\t\t\t<indices>0,1,2,0,2,3</indices>
\t\t\t<coords>-1.000000,-1.000000,0.000000,1.000000,-1.000000,0.000000,1.000000,1.000000,0.000000,-1.000000,1.000000,-0.000000</coords>
\t\t\t<normals>0,0,1,0,0,1,0,0,1,0,0,1</normals>
\t\t\t<tangents>1,0,0,1,0,0,1,0,0,1,0,0</tangents>
\t\t\t<texcoords>0,0,1,0,1,1,0,1</texcoords>
\t\t\t<bone_indices>0,-1,-1,-1,0,1,-1,-1,1,-1,-1,-1,1,-1,-1,-1</bone_indices>
\t\t\t<bone_weights>1,0,0,0,0.5,0.5,0,0,1,0,0,0,1,0,0,0</bone_weights>
\t\t</buffer>
\t</buffers>
\t<last_frame>30</last_frame>
\t<bones>
\t\t<bone>
\t\t\t<name>root</name>
\t\t\t<inv_pose>1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1</inv_pose>
\t\t\t<positions>0,0,0,0,30,0,1,0</positions>
\t\t\t<rotations>0,1,0,0,0</rotations>
\t\t\t<scales>0,1,1,1</scales>
\t\t</bone>
\t\t<bone>
\t\t\t<name>arm</name>
\t\t\t<parent>root</parent>
\t\t\t<inv_pose>1,0,0,0,0,1,0,0,0,0,1,0,0,-1,0,1</inv_pose>
\t\t\t<positions></positions>
\t\t\t<rotations>10,0.7071068,0,0.7071068,0</rotations>
\t\t\t<scales></scales>
\t\t</bone>
\t</bones>
</mesh>
";

#[test]
fn current_layout_every_element() {
    let doc = parse(FULL).unwrap();
    assert_eq!(doc.layout, Layout::Buffers);
    assert_eq!(doc.buffers.len(), 1);
    let b = &doc.buffers[0];
    assert_eq!(b.vertex_count(), 4);
    assert_eq!(b.indices, [0, 1, 2, 0, 2, 3]);
    assert_eq!(b.coords[11].to_bits(), (-0.0f32).to_bits());
    let m = &b.material;
    assert_eq!(m.blend, Some(BlendMode::Add));
    assert_eq!(m.color, Some([1.0, 0.7, 0.4, 0.5]));
    assert_eq!(m.shininess, Some(255));
    assert_eq!(m.culling, Some(false));
    assert_eq!(m.depth_write, Some(false));
    assert_eq!(m.refract_coef, Some(0.66));
    assert_eq!(m.reflect_texture.as_ref().map(Vec::len), Some(6));
    assert_eq!(doc.last_frame, Some(30));
    assert_eq!(doc.bones.len(), 2);
    assert_eq!(doc.bones[1].parent.as_deref(), Some("root"));
    assert_eq!(doc.bones[0].parent, None);

    let mesh = doc.to_mesh(Path::new("/assets"));
    let part = &mesh.parts[0];
    let mat = &part.material;
    assert_eq!(mat.color(), Vec4::new(1.0, 0.7, 0.4, 0.5));
    assert_eq!(
        mat.texture(),
        Some(&TextureSource::Image(PathBuf::from(
            "/assets/textures/bricks.png"
        ))),
        "backslashes become slashes, relative to the file's folder"
    );
    assert_eq!(
        mat.normal_texture(),
        Some(&PathBuf::from("/assets/bricks_normal.jpg").into())
    );
    assert!(
        matches!(mat.reflect_texture(), Some(TextureSource::CubeMap(f)) if f[5] == Path::new("/assets/d.png"))
    );
    let buf = &part.buffer;
    assert_eq!(buf.vertices()[2].position, Vec3::new(1.0, 1.0, 0.0));
    assert_eq!(buf.vertices()[2].texcoord, Vec2::new(1.0, 1.0));
    assert_eq!(buf.vertices()[2].normal, Vec3::Z);
    assert_eq!(buf.tangents().unwrap()[3], Vec3::X);
    assert_eq!(buf.skin().unwrap()[1].indices, [0, 1, -1, -1]);
    assert_eq!(buf.skin().unwrap()[1].weights, [0.5, 0.5, 0.0, 0.0]);
    let skel = mesh.skeleton.as_ref().unwrap();
    assert_eq!(skel.last_frame, 30);
    assert_eq!(skel.bones[0].positions[1].frame, 30.0);
    assert_eq!(skel.bones[0].positions[1].value, Vec3::Y);
    let r = skel.bones[1].rotations[0];
    assert_eq!(r.frame, 10.0);
    let half = std::f32::consts::FRAC_1_SQRT_2;
    assert!((r.value.w - half).abs() < 1e-7 && (r.value.y - half).abs() < 1e-7);
    assert_eq!(
        skel.bones[1].inverse_pose.w_axis,
        Vec4::new(0.0, -1.0, 0.0, 1.0)
    );
}

#[test]
fn older_submesh_layout_with_texture_inside() {
    let text = "<mesh><submeshes>
        <submesh><texture>Happy.png</texture><indices>0,2,3,3,1,2</indices>
            <coords>-0.5,0.5,0,-1.5,-0.5,0,-0.5,-0.5,0,-1.5,0.5,0</coords>
            <texcoords>1.0,1.0,0.0,0.0,1.0,0.0,0.0,1.0</texcoords></submesh>
        <submesh><texture>Sad.png</texture><indices>0,1,2</indices><coords>0,0,0,1,0,0,0,1,0</coords></submesh>
    </submeshes></mesh>";
    let doc = parse(text).unwrap();
    assert_eq!(doc.layout, Layout::Submeshes);
    assert_eq!(doc.buffers.len(), 2);
    assert_eq!(
        doc.buffers[1].material.texture,
        Some(vec!["Sad.png".to_owned()])
    );
    let mesh = doc.to_mesh(Path::new("dir"));
    assert_eq!(
        mesh.parts[0].material.texture(),
        Some(&TextureSource::Image(PathBuf::from("dir/Happy.png")))
    );
    // Defaults where the file says nothing.
    let m = &mesh.parts[1].material;
    assert_eq!(
        (m.color(), m.shininess(), m.blend()),
        (Vec4::ONE, 0, BlendMode::Alpha)
    );
    assert!(m.culling() && m.depth_write());
    // No texcoords → zeros; no normals → smooth normals (+Z for this triangle).
    let v = mesh.parts[1].buffer.vertices();
    assert!(
        v.iter()
            .all(|v| v.texcoord == Vec2::ZERO && (v.normal - Vec3::Z).length() < 1e-6)
    );
}

#[test]
fn missing_normals_are_computed_smooth() {
    // A tetrahedron-like fan: the shared apex normal is the normalized sum.
    let text = "<mesh><buffers><buffer>
        <indices>0,1,2,0,2,3</indices>
        <coords>0,0,0, 1,0,0, 0,1,0, 0,0,-1</coords>
    </buffer></buffers></mesh>";
    let mesh = parse(text).unwrap().to_mesh(Path::new(""));
    let n = mesh.parts[0].buffer.vertices()[0].normal;
    // Face 0,1,2 has normal +Z (area ½); face 0,2,3 has normal −X... (0,1,0)×(0,0,−1) = (−1,0,0), area ½.
    assert!(
        (n - Vec3::new(-1.0, 0.0, 1.0).normalize()).length() < 1e-6,
        "{n}"
    );
    assert!(n.is_normalized());
}

#[test]
fn crlf_whitespace_scientific_declaration_and_comments() {
    let text = "\u{feff}<?xml version=\"1.0\"?>\r\n<!-- exported -->\r\n<mesh>\r\n<buffers>\r\n<buffer>\r\n\
        <material><color> 1 , 1e0 ,\r\n 0.5E+0 , 1 </color><shininess> 16 </shininess></material>\r\n\
        <indices>\r\n 0 , 1 , 2 \r\n</indices>\r\n\
        <coords>0,0,0,\r\n1.5e-1,0,0,\r\n0,2.5E-1,0,</coords>\r\n</buffer>\r\n</buffers>\r\n</mesh>\r\n";
    let doc = parse(text).unwrap();
    let b = &doc.buffers[0];
    assert_eq!(b.coords, [0.0, 0.0, 0.0, 0.15, 0.0, 0.0, 0.0, 0.25, 0.0]);
    assert_eq!(b.material.color, Some([1.0, 1.0, 0.5, 1.0]));
    assert_eq!(b.material.shininess, Some(16));
}

#[test]
fn unknown_elements_are_skipped_and_indices_default_to_the_vertex_order() {
    let text = "<mesh><extra><deep>x</deep></extra><buffers><buffer><future>1,2</future>
        <coords>0,0,0,1,0,0,0,1,0</coords></buffer></buffers></mesh>";
    let doc = parse(text).unwrap();
    assert_eq!(doc.buffers[0].indices, [0, 1, 2]);
}

fn check_error(
    text: &str,
    element: Option<&str>,
    buffer: Option<usize>,
    kind: impl Fn(&ErrorKind) -> bool,
) -> LoadError {
    let e = parse_err(text);
    assert!(kind(&e.kind), "unexpected kind: {e}");
    assert_eq!(e.element.as_deref(), element, "{e}");
    assert_eq!(e.buffer, buffer, "{e}");
    let shown = e.to_string();
    assert!(shown.starts_with("fixture.msh.xml"), "{shown}");
    if let Some(el) = element {
        assert!(shown.contains(&format!("<{el}>")), "{shown}");
    }
    e
}

fn one_buffer(inner: &str) -> String {
    format!("<mesh><buffers><buffer>{inner}</buffer></buffers></mesh>")
}

const TRI: &str = "<coords>0,0,0,1,0,0,0,1,0</coords>";

#[test]
fn malformed_xml_reports_line_and_column() {
    let e = parse_err("<mesh>\n  <buffers>\n    <buffer></buffers>\n</mesh>");
    assert!(matches!(e.kind, ErrorKind::Xml(_)), "{e}");
    assert_eq!(e.position.map(|p| p.line), Some(3), "{e}");
    let e = parse_err("<mesh><buffers>");
    assert!(matches!(e.kind, ErrorKind::Xml(_)), "{e}");
    let e = parse_err("<mesh></mesh><mesh></mesh>");
    assert!(matches!(e.kind, ErrorKind::Xml(_)), "{e}");
    let e = parse_err("<scene></scene>");
    assert!(
        matches!(&e.kind, ErrorKind::NotAMesh(n) if n == "scene"),
        "{e}"
    );
    let e = parse_err("<mesh><buffers><buffer><coords>1&bogus;</coords></buffer></buffers></mesh>");
    assert!(matches!(e.kind, ErrorKind::Xml(_)), "{e}");
}

#[test]
fn bad_numbers_name_the_value_and_its_place() {
    let text = "<mesh><buffers>\n<buffer>\n<coords>0,0,0,\n1,0,zero,0,1,0</coords></buffer></buffers></mesh>";
    let e = check_error(
        text,
        Some("coords"),
        Some(0),
        |k| matches!(k, ErrorKind::BadNumber { index: 5, text, .. } if text == "zero"),
    );
    let p = e.position.unwrap();
    assert_eq!((p.line, p.column), (4, 5), "{e}");
    for bad in ["nan", "inf", "-inf", "1e40"] {
        check_error(
            &one_buffer(&format!("<coords>0,0,0,1,0,0,0,1,{bad}</coords>")),
            Some("coords"),
            Some(0),
            |k| matches!(k, ErrorKind::NotFinite { index: 8, .. }),
        );
    }
    check_error(
        &one_buffer(&format!("{TRI}<indices>0,1,-2</indices>")),
        Some("indices"),
        Some(0),
        |k| matches!(k, ErrorKind::BadNumber { index: 2, .. }),
    );
    check_error(
        &one_buffer(&format!("{TRI}<normals>0,0,1,0,0,1,0,0,1.0.0</normals>")),
        Some("normals"),
        Some(0),
        |k| matches!(k, ErrorKind::BadNumber { index: 8, .. }),
    );
}

#[test]
fn counts_that_do_not_agree() {
    check_error(
        &one_buffer("<coords>0,0,0,1,0</coords>"),
        Some("coords"),
        Some(0),
        |k| matches!(k, ErrorKind::NotMultiple { count: 5, per: 3 }),
    );
    check_error(
        &one_buffer(&format!("{TRI}<normals>0,0,1,0,0,1</normals>")),
        Some("normals"),
        Some(0),
        |k| {
            matches!(
                k,
                ErrorKind::CountMismatch {
                    count: 6,
                    vertices: 3,
                    expected: 9
                }
            )
        },
    );
    check_error(
        &one_buffer(&format!("{TRI}<texcoords>0,0,1,0,1</texcoords>")),
        Some("texcoords"),
        Some(0),
        |k| {
            matches!(
                k,
                ErrorKind::CountMismatch {
                    count: 5,
                    vertices: 3,
                    expected: 6
                }
            )
        },
    );
    check_error(
        &one_buffer(&format!("{TRI}<tangents>1,0,0</tangents>")),
        Some("tangents"),
        Some(0),
        |k| matches!(k, ErrorKind::CountMismatch { .. }),
    );
    check_error(
        &one_buffer(&format!("{TRI}<bone_weights>1,0,0,0</bone_weights>")),
        Some("bone_weights"),
        Some(0),
        |k| matches!(k, ErrorKind::CountMismatch { .. }),
    );
    check_error(
        &one_buffer(&format!("{TRI}<indices>0,1,2,0</indices>")),
        Some("indices"),
        Some(0),
        |k| matches!(k, ErrorKind::NotMultiple { count: 4, per: 3 }),
    );
    // The second buffer is the one at fault.
    let text = format!(
        "<mesh><buffers><buffer>{TRI}</buffer><buffer>{TRI}<indices>0,1,3</indices></buffer></buffers></mesh>"
    );
    check_error(&text, Some("indices"), Some(1), |k| {
        matches!(
            k,
            ErrorKind::IndexOutOfRange {
                position: 2,
                value: 3,
                vertices: 3
            }
        )
    });
}

#[test]
fn shininess_outside_0_to_255() {
    for bad in ["256", "-1", "1000"] {
        check_error(
            &one_buffer(&format!(
                "<material><shininess>{bad}</shininess></material>{TRI}"
            )),
            Some("material/shininess"),
            Some(0),
            |k| matches!(k, ErrorKind::ShininessOutOfRange(v) if v == bad),
        );
    }
    check_error(
        &one_buffer(&format!(
            "<material><shininess>shiny</shininess></material>{TRI}"
        )),
        Some("material/shininess"),
        Some(0),
        |k| matches!(k, ErrorKind::BadNumber { .. }),
    );
    let doc = parse(&one_buffer(&format!(
        "<material><shininess>32.0</shininess></material>{TRI}"
    )))
    .unwrap();
    assert_eq!(doc.buffers[0].material.shininess, Some(32));
}

#[test]
fn other_bad_material_values() {
    check_error(
        &one_buffer(&format!("<material><blend>screen</blend></material>{TRI}")),
        Some("material/blend"),
        Some(0),
        |k| matches!(k, ErrorKind::BadWord { .. }),
    );
    check_error(
        &one_buffer(&format!("<material><culling>yes</culling></material>{TRI}")),
        Some("material/culling"),
        Some(0),
        |k| matches!(k, ErrorKind::BadWord { .. }),
    );
    check_error(
        &one_buffer(&format!("<material><color>1,1</color></material>{TRI}")),
        Some("material/color"),
        Some(0),
        |k| matches!(k, ErrorKind::ValueCount { count: 2, .. }),
    );
    check_error(
        &one_buffer(&format!(
            "<material><texture>a.png,b.png</texture></material>{TRI}"
        )),
        Some("material/texture"),
        Some(0),
        |k| matches!(k, ErrorKind::ValueCount { count: 2, .. }),
    );
    check_error(
        &one_buffer(&format!(
            "<material><color>1,1,1,1</color><color>1,1,1,1</color></material>{TRI}"
        )),
        Some("material/color"),
        Some(0),
        |k| matches!(k, ErrorKind::Duplicate),
    );
    check_error(
        &one_buffer(&format!("{TRI}{TRI}")),
        Some("coords"),
        Some(0),
        |k| matches!(k, ErrorKind::Duplicate),
    );
}

#[test]
fn bad_bones() {
    let bone = |inner: &str| {
        format!(
            "<mesh><buffers><buffer>{TRI}</buffer></buffers><bones><bone><name>b</name>{inner}</bone></bones></mesh>"
        )
    };
    let e = parse_err(&bone("<inv_pose>1,0,0</inv_pose>"));
    assert!(
        matches!(e.kind, ErrorKind::ValueCount { count: 3, .. }),
        "{e}"
    );
    let e = parse_err(&bone(
        "<inv_pose>1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1</inv_pose><positions>0,1,2</positions>",
    ));
    assert!(
        matches!(e.kind, ErrorKind::NotMultiple { count: 3, per: 4 }),
        "{e}"
    );
    let e = parse_err(&bone(
        "<inv_pose>1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1</inv_pose><scales>1.5,1,1,1</scales>",
    ));
    assert!(matches!(e.kind, ErrorKind::BadFrame(_)), "{e}");
}

#[test]
fn missing_coords_empty_file_missing_file() {
    check_error(
        &one_buffer("<indices>0,1,2</indices>"),
        Some("coords"),
        Some(0),
        |k| matches!(k, ErrorKind::Missing),
    );
    for empty in ["", "  \r\n\t"] {
        let e = parse_err(empty);
        assert!(matches!(e.kind, ErrorKind::Empty), "{e}");
    }
    let missing = Path::new(env!("CARGO_TARGET_TMPDIR")).join("does-not-exist.msh.xml");
    let e = load(&missing).unwrap_err();
    assert!(
        matches!(&e.kind, ErrorKind::Io(io) if io.kind() == std::io::ErrorKind::NotFound),
        "{e}"
    );
    assert!(e.to_string().contains("does-not-exist.msh.xml"));
    let binary = Path::new(env!("CARGO_TARGET_TMPDIR")).join("binary.msh.xml");
    std::fs::write(&binary, [0xff, 0xfe, 0x00, 0x3c]).unwrap();
    assert!(matches!(
        load_document(&binary).unwrap_err().kind,
        ErrorKind::NotText
    ));
}

#[test]
fn writer_round_trips_exactly() {
    let doc = parse(FULL).unwrap();
    let text = write_document(&doc, NumberStyle::Exact);
    assert!(!text.contains('='), "no attributes: {text}");
    assert!(!text.starts_with("<?xml"));
    assert_eq!(parse(&text).unwrap(), doc);

    // Awkward floats survive exactly.
    let mut doc = parse(&one_buffer(TRI)).unwrap();
    doc.buffers[0].coords = vec![
        0.1,
        -0.0,
        1e-7,
        123456.79,
        f32::MIN_POSITIVE,
        3.4e38,
        1.0 / 3.0,
        -2.5,
        7.0,
    ];
    let back = parse(&write_document(&doc, NumberStyle::Exact)).unwrap();
    let bits = |v: &[f32]| v.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&back.buffers[0].coords), bits(&doc.buffers[0].coords));

    // %f style: six decimals, as course exporters write.
    let fixed = write_document(&doc, NumberStyle::Fixed6);
    assert!(
        fixed.contains("<coords>0.100000,-0.000000,0.000000,"),
        "{fixed}"
    );
}

#[test]
fn mesh_save_and_load_round_trip() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("roundtrip");
    std::fs::create_dir_all(&dir).unwrap();
    let mesh = parse(FULL).unwrap().to_mesh(&dir);
    let path = dir.join("full.msh.xml");
    farol_mesh_xml::save(&mesh, &path, NumberStyle::Exact).unwrap();
    let back = load(&path).unwrap();
    assert_eq!(back.parts.len(), 1);
    let (a, b) = (&mesh.parts[0], &back.parts[0]);
    assert_eq!(a.buffer.vertices(), b.buffer.vertices());
    assert_eq!(a.buffer.indices(), b.buffer.indices());
    assert_eq!(a.buffer.tangents(), b.buffer.tangents());
    assert_eq!(a.buffer.skin(), b.buffer.skin());
    assert_eq!(a.material, b.material);
    assert_eq!(mesh.skeleton, back.skeleton);
}

/// A skeleton core refuses, and influences past it, name the file, the
/// element, the bone (or the buffer and vertex) and the value.
#[test]
fn bad_skeletons_and_influences_name_the_bone_and_the_value() {
    const I: &str = "<inv_pose>1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1</inv_pose>";
    let doc = |skin: &str, bones: &str| {
        format!(
            "<mesh><buffers><buffer>{TRI}{skin}</buffer></buffers><last_frame>10</last_frame><bones>{bones}</bones></mesh>"
        )
    };
    let bone = |name: &str, parent: Option<&str>, extra: &str| {
        let parent = parent.map_or(String::new(), |p| format!("<parent>{p}</parent>"));
        format!("<bone><name>{name}</name>{parent}{I}{extra}</bone>")
    };
    let cases = [
        (
            doc("", &bone("arm", Some("nobody"), "")),
            "bones",
            "bone \"arm\": parent \"nobody\" names no bone",
        ),
        (
            doc(
                "",
                &(bone("arm", Some("root"), "") + &bone("root", None, "")),
            ),
            "bones",
            "parent \"root\" is listed after it",
        ),
        (
            doc("", &(bone("a", Some("b"), "") + &bone("b", Some("a"), ""))),
            "bones",
            "a → b → a",
        ),
        (
            doc(
                "",
                &bone("root", None, "<positions>5,0,0,0,3,0,0,0</positions>"),
            ),
            "bones",
            "<positions>: frame 3 follows frame 5",
        ),
        (
            doc(
                "<bone_indices>0,-1,-1,-1,1,-1,-1,-1,0,-1,-1,-1</bone_indices><bone_weights>1,0,0,0,1,0,0,0,1,0,0,0</bone_weights>",
                &bone("root", None, ""),
            ),
            "bone_indices",
            "vertex 1: bone index 1, but the skeleton has 1 bones",
        ),
        (
            doc(
                "<bone_indices>0,-1,-1,-1,0,-1,-1,-1,0,-1,-1,-1</bone_indices><bone_weights>1,0,0,0,-1,0,0,0,1,0,0,0</bone_weights>",
                &bone("root", None, ""),
            ),
            "bone_weights",
            "vertex 1: bone weights [-1.0, 0.0, 0.0, 0.0] must each be finite and ≥ 0",
        ),
        (
            doc(
                "<bone_indices>0,-1,-1,-1,0,-1,-1,-1,0,-1,-1,-1</bone_indices><bone_weights>1,0,0,0,1,0,0,0,0,1,0,0</bone_weights>",
                &bone("root", None, ""),
            ),
            "bone_weights",
            "vertex 2: bone weights [0.0, 1.0, 0.0, 0.0] sum to 0",
        ),
    ];
    for (text, element, says) in cases {
        let e = parse_err(&text);
        let message = e.to_string();
        assert!(matches!(e.kind, ErrorKind::Skeleton(_)), "{message}");
        assert_eq!(e.element.as_deref(), Some(element), "{message}");
        assert!(
            message.starts_with("fixture.msh.xml: <") && message.contains(says),
            "{message} should say {says}"
        );
    }
    // The full fixture's skeleton passes.
    parse(FULL).unwrap().check_skeleton().unwrap();
}
