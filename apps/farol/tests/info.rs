//! `farol info` end to end, on course-format files of both layouts made here.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn fixture(name: &str, text: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("info");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn farol_info(files: &[&Path]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_farol"))
        .arg("info")
        .args(files)
        .output()
        .unwrap()
}

#[test]
fn describes_both_layouts() {
    let current = fixture(
        "quad.msh.xml",
        "<mesh>\r\n\t<buffers>\r\n\t\t<buffer>\r\n\t\t\t<material>\r\n\t\t\t\t<color>1,0.7,0.4,1</color>\r\n\
         \t\t\t\t<texture>tex\\present.png</texture>\r\n\t\t\t\t<shininess>255</shininess>\r\n\t\t\t</material>\r\n\
         \t\t\t<indices>0,1,2,0,2,3</indices>\r\n\
         \t\t\t<coords>0.000000,0.000000,0.000000,1.000000,0.000000,0.000000,1.000000,1.000000,0.000000,0.000000,1.000000,0.000000</coords>\r\n\
         \t\t\t<normals>0,0,1,0,0,1,0,0,1,0,0,1</normals>\r\n\t\t</buffer>\r\n\t</buffers>\r\n</mesh>\r\n",
    );
    std::fs::create_dir_all(current.parent().unwrap().join("tex")).unwrap();
    std::fs::write(
        current.parent().unwrap().join("tex/present.png"),
        b"not checked here",
    )
    .unwrap();
    let older = fixture(
        "faces.msh.xml",
        "<mesh><submeshes>\
         <submesh><texture>Happy.png</texture><indices>0,2,3,3,1,2</indices>\
         <coords>-0.5,0.5,0,-1.5,-0.5,0,-0.5,-0.5,0,-1.5,0.5,0</coords>\
         <texcoords>1.0,1.0,0.0,0.0,1.0,0.0,0.0,1.0</texcoords></submesh>\
         <submesh><texture>Sad.png</texture><indices>0,2,3,3,1,2</indices>\
         <coords>1.5,0.5,0,0.5,-0.5,0,1.5,-0.5,0,0.5,0.5,0</coords>\
         <texcoords>1.0,1.0,0.0,0.0,1.0,0.0,0.0,1.0</texcoords></submesh>\
         </submeshes></mesh>",
    );
    let out = farol_info(&[&current, &older]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stdout}\n{stderr}");

    let (first, second) = stdout.split_once("faces.msh.xml").unwrap();
    assert!(first.contains("mesh/buffers/buffer"), "{first}");
    assert!(
        first.contains("1 buffer(s), 4 vertices, 2 triangles"),
        "{first}"
    );
    assert!(
        first.contains("attributes coords, normals, texcoords (zero: the file has none)"),
        "{first}"
    );
    assert!(first.contains("color          1, 0.7, 0.4, 1\n"), "{first}");
    assert!(first.contains("shininess      255\n"), "{first}");
    assert!(first.contains("blend          alpha (default)"), "{first}");
    let resolved = current.parent().unwrap().join("tex/present.png");
    assert!(
        first.contains(&format!("texture        {}\n", resolved.display())),
        "{first}"
    );

    assert!(second.contains("older layout"), "{second}");
    assert!(
        second.contains("2 buffer(s), 8 vertices, 4 triangles"),
        "{second}"
    );
    assert!(
        second.contains("normals (computed: the file has none)"),
        "{second}"
    );
    assert!(second.contains("Sad.png (missing)"), "{second}");
    assert!(stderr.contains("buffer 1 has no <normals>"), "{stderr}");
}

#[test]
fn bad_input_exits_1_with_the_loader_message() {
    let bad = fixture(
        "bad.msh.xml",
        "<mesh>\n<buffers>\n<buffer>\n<coords>0,0,0,1,0,0,0,1,0</coords>\n<indices>0,1,7</indices>\n</buffer>\n</buffers>\n</mesh>\n",
    );
    let out = farol_info(&[&bad]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains(
            "bad.msh.xml:5:1: buffer 0: <indices>: index #2 is 7, but there are only 3 vertices"
        ),
        "{stderr}"
    );

    let missing = Path::new(env!("CARGO_TARGET_TMPDIR")).join("nope.msh.xml");
    let out = farol_info(&[&missing]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("nope.msh.xml: cannot read the file"));
}

#[test]
fn shows_named_materials_resolved_and_the_elements_it_ignores() {
    let quad = "<indices>0,1,2</indices><coords>0,0,0,1,0,0,0,1,0</coords><normals>0,0,1,0,0,1,0,0,1</normals>";
    let file = fixture(
        "named.msh.xml",
        &format!(
            "<mesh>\n<submeshes><submesh><material>sky</material>{quad}</submesh></submeshes>\n\
             <materials><material><name>sky</name><depthwrite>false</depthwrite><diffuse>1,0.5,0.25,1</diffuse></material></materials>\n\
             <sparkles>3</sparkles>\n</mesh>\n"
        ),
    );
    let out = farol_info(&[&file]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}");
    assert!(
        stdout.contains("material   \"sky\" (from <materials>, resolved)"),
        "{stdout}"
    );
    assert!(
        stdout.contains("color          1, 0.5, 0.25, 1\n"),
        "{stdout}"
    );
    assert!(stdout.contains("depthwrite     false\n"), "{stdout}");
    assert!(
        stdout.contains("ignored    <mesh/sparkles> at line 4, column 1"),
        "{stdout}"
    );
    // The loader warns about it too, once.
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(stderr.matches("<mesh/sparkles>").count(), 1, "{stderr}");
}

#[test]
fn marks_tangents_computed_for_a_normal_map_and_shows_a_cube_map() {
    let cube = fixture(
        "bricks.msh.xml",
        "<mesh><buffers><buffer><material>\
         <texture>l.png,r.png,f.png,b.png,t.png,d.png</texture>\
         <normal_texture>n.png</normal_texture></material>\
         <indices>0,1,2,0,2,3</indices>\
         <coords>0,0,0,1,0,0,1,1,0,0,1,0</coords>\
         <normals>0,0,1,0,0,1,0,0,1,0,0,1</normals>\
         <texcoords>0,0,1,0,1,1,0,1</texcoords></buffer></buffers></mesh>",
    );
    let out = farol_info(&[&cube]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}");
    assert!(
        stdout.contains("tangents (computed: MikkTSpace, for the normal map)"),
        "{stdout}"
    );
    assert!(
        stdout.contains("l.png") && stdout.contains("d.png"),
        "{stdout}"
    );
}

/// A skinned file's skeleton: its bones, roots and last frame.
#[test]
fn names_the_skeleton() {
    let dwarf = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/dwarf.msh.xml");
    let o = farol_info(&[&dwarf]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("skeleton   5 bone(s) (1 root(s)), last frame 55"),
        "{text}"
    );
    assert!(text.contains("bone_indices/bone_weights"), "{text}");
}
