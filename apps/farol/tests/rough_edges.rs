//! What a new user meets first, on the command line: error lines that say
//! each cause once, the smallest scene file, hostile numbers, the Mesa
//! warning on machines without `XDG_RUNTIME_DIR`, and a still view drawn once.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn dir() -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("rough-edges");
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(name: &str, text: &str) -> PathBuf {
    let p = dir().join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn sphere() -> PathBuf {
    std::path::absolute(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/scenes/meshes/sphere.msh.xml"),
    )
    .unwrap()
}

fn farol(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_farol"))
        .args(args)
        .output()
        .unwrap()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// The `farol: error: …` line of a failed run.
fn error_line(out: &Output) -> String {
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    let stderr = text(&out.stderr);
    stderr
        .lines()
        .find_map(|l| l.strip_prefix("farol: error: "))
        .unwrap_or_else(|| panic!("no `farol: error:` line in {stderr:?}"))
        .to_owned()
}

#[test]
fn no_error_line_repeats_a_clause() {
    let missing = dir().join("nonexistent.msh.xml");
    let a_dir = dir().join("a-folder.msh.xml");
    std::fs::create_dir_all(&a_dir).unwrap();
    let dir_scene = write(
        "mesh-is-a-folder.toml",
        &format!("[[model]]\nmesh = {:?}\n", a_dir.display().to_string()),
    );
    let missing_scene = dir().join("no-such-scene.toml");
    let bad_xml = write("bad.msh.xml", "<mesh><buffers><buffer><coords>1,2</coords>");
    let unwritable = dir().join("no-such-folder/out.png");
    let cases: Vec<(&str, Vec<String>)> = vec![
        (
            "info of a missing file",
            vec!["info".into(), missing.display().to_string()],
        ),
        (
            "info of a folder",
            vec!["info".into(), a_dir.display().to_string()],
        ),
        (
            "info of broken XML",
            vec!["info".into(), bad_xml.display().to_string()],
        ),
        (
            "a scene whose mesh is a folder",
            vec![
                "render".into(),
                dir_scene.display().to_string(),
                "--backend".into(),
                "reference".into(),
            ],
        ),
        (
            "a missing scene",
            vec!["render".into(), missing_scene.display().to_string()],
        ),
        (
            "view of a missing file",
            vec![
                "view".into(),
                missing.display().to_string(),
                "--headless".into(),
            ],
        ),
        (
            "convert of a missing file",
            vec![
                "convert".into(),
                dir().join("none.obj").display().to_string(),
                dir().join("x.msh.xml").display().to_string(),
            ],
        ),
        (
            "an image that cannot be written",
            vec![
                "view".into(),
                sphere().display().to_string(),
                "--headless".into(),
                "--backend".into(),
                "reference".into(),
                "--size".into(),
                "32x32".into(),
                "--out".into(),
                unwritable.display().to_string(),
            ],
        ),
    ];
    for (what, args) in cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let line = error_line(&farol(&args));
        let clauses: Vec<&str> = line.split(": ").map(str::trim).collect();
        for (i, c) in clauses.iter().enumerate() {
            assert!(
                !clauses[i + 1..].contains(c),
                "{what}: the clause {c:?} is said twice in {line:?}"
            );
        }
        // And the OS's words appear at most once in the whole line.
        for os in ["No such file or directory", "Is a directory"] {
            assert!(line.matches(os).count() <= 1, "{what}: {line:?}");
        }
        println!("{what}: farol: error: {line}");
    }
}

#[test]
fn the_smallest_scene_is_one_model_table() {
    let scene = write(
        "one-model.toml",
        &format!("[[model]]\nmesh = {:?}\n", sphere().display().to_string()),
    );
    let png = dir().join("one-model.png");
    let out = farol(&[
        "render",
        scene.to_str().unwrap(),
        "--backend",
        "reference",
        "--out",
        png.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let img = image::open(&png).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (800, 600));
    // The default camera frames the model: it covers a good part of the image
    // and does not touch the borders.
    let covered = img.pixels().filter(|p| p.0 != [0, 0, 0, 255]).count();
    assert!(covered > 800 * 600 / 10, "{covered} pixels covered");
    for x in 0..800 {
        assert_eq!(img.get_pixel(x, 0).0, [0, 0, 0, 255]);
        assert_eq!(img.get_pixel(x, 599).0, [0, 0, 0, 255]);
    }
}

#[test]
fn a_malformed_scene_says_file_line_and_column() {
    let scene = write(
        "typo.toml",
        "[world]\nambient = [0.2, 0.2, 0.2]\n[[model]]\nmesh = 3\n",
    );
    let line = error_line(&farol(&["render", scene.to_str().unwrap()]));
    let at = format!("{}:4:8: ", scene.display());
    assert!(line.starts_with(&at), "{line:?} should start with {at:?}");
}

#[test]
fn non_finite_numbers_are_refused_naming_the_key() {
    for (key, scene) in [
        (
            "model[0].position",
            format!("[[model]]\nmesh = {:?}\nposition = [inf, 0.0, 0.0]\n", sphere().display().to_string()),
        ),
        ("camera.fov_y", "[camera]\nfov_y = nan\n".to_owned()),
        (
            "light[0].orbit.degrees_per_second",
            "[[light]]\nkind = \"point\"\nposition = [0.0, 0.0, 1.0]\norbit = { axis = [0.0, 1.0, 0.0], degrees_per_second = -inf }\n".to_owned(),
        ),
        ("world.ambient", "[world]\nambient = [0.2, nan, 0.2]\n".to_owned()),
    ] {
        let file = write("non-finite.toml", &scene);
        let line = error_line(&farol(&["render", file.to_str().unwrap(), "--backend", "reference"]));
        assert!(
            line.contains(key) && line.contains("not a finite number"),
            "{key}: {line:?}"
        );
    }
}

#[test]
fn the_mesa_device_select_warning_is_silenced() {
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/scenes/directional.toml");
    let png = dir().join("mesa.png");
    let out = Command::new(env!("CARGO_BIN_EXE_farol"))
        .args([
            "render",
            scene.to_str().unwrap(),
            "--backend",
            "wgpu",
            "--out",
            png.to_str().unwrap(),
        ])
        .env_remove("NODEVICE_SELECT")
        .env_remove("XDG_RUNTIME_DIR")
        .output()
        .unwrap();
    let stderr = text(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(!stderr.contains("XDG_RUNTIME_DIR"), "{stderr}");
}

#[test]
fn a_still_view_draws_one_frame_for_a_png() {
    let png = dir().join("view.png");
    let out = farol(&[
        "view",
        sphere().to_str().unwrap(),
        "--headless",
        "--backend",
        "reference",
        "--size",
        "64x48",
        "--out",
        png.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stdout).contains("1 frame(s) at 64×48"),
        "{}",
        text(&out.stdout)
    );
    // --frames still asks for more.
    let out = farol(&[
        "view",
        sphere().to_str().unwrap(),
        "--headless",
        "--backend",
        "reference",
        "--size",
        "64x48",
        "--frames",
        "3",
        "--out",
        png.to_str().unwrap(),
    ]);
    assert!(
        text(&out.stdout).contains("3 frame(s)"),
        "{}",
        text(&out.stdout)
    );
}

/// A time that would run the particle simulation for ages, or is not a
/// number, is refused before anything is loaded.
#[test]
fn render_refuses_a_time_it_cannot_reach() {
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../practices/p6/p6.toml");
    for bad in ["1e9", "-1", "nan", "soon"] {
        let time = format!("--time={bad}");
        let out = farol(&["render", scene.to_str().unwrap(), &time]);
        assert!(!out.status.success(), "--time {bad} was taken");
        let err = text(&out.stderr);
        assert!(err.contains("--time"), "--time {bad}: {err}");
    }
}
