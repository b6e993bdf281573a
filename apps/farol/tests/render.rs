//! `farol render` end to end on the scene files of `tests/scenes/`, every backend.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::path::{Path, PathBuf};
use std::process::Command;

fn scene(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/scenes")
        .join(name)
}

fn out_dir() -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("render");
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn renders_practice5_with_every_backend() {
    for backend in ["gl", "wgpu", "wgpu-gl", "reference"] {
        let out = out_dir().join(format!("practice5-{backend}.png"));
        let _ = std::fs::remove_file(&out);
        let run = Command::new(env!("CARGO_BIN_EXE_farol"))
            .args(["render"])
            .arg(scene("practice5.toml"))
            .args(["--backend", backend, "--out"])
            .arg(&out)
            .args(["--time", "1.5"])
            .env("NODEVICE_SELECT", "1")
            .output()
            .unwrap();
        assert!(
            run.status.success(),
            "{backend}: {}",
            String::from_utf8_lossy(&run.stderr)
        );
        let img = image::open(&out).unwrap().to_rgba8();
        assert_eq!(img.dimensions(), (128, 128), "{backend}");
        let clear = img.get_pixel(0, 0).0;
        assert!(
            img.pixels().filter(|p| p.0 != clear).count() > 1000,
            "{backend}: nearly blank"
        );
        // The red point light shows: some pixel's red well above its green.
        assert!(
            img.pixels().any(|p| p[0] > p[1].saturating_add(40)),
            "{backend}: no red light visible"
        );
    }
}

#[test]
fn bad_scene_exits_1_naming_the_file_and_key() {
    let bad = out_dir().join("bad.toml");
    std::fs::write(&bad, "[camera]\nposition = [0.0, 0.0, 1.0]\nzoom = 3\n").unwrap();
    let run = Command::new(env!("CARGO_BIN_EXE_farol"))
        .arg("render")
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(1));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("bad.toml") && err.contains("zoom"), "{err}");

    let missing_mesh = out_dir().join("missing-mesh.toml");
    std::fs::write(
        &missing_mesh,
        "[camera]\nposition = [0.0, 0.0, 1.0]\n[[model]]\nmesh = \"nowhere.msh.xml\"\n",
    )
    .unwrap();
    let run = Command::new(env!("CARGO_BIN_EXE_farol"))
        .arg("render")
        .arg(&missing_mesh)
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(1));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(
        err.contains("nowhere.msh.xml") && err.contains("model 0"),
        "{err}"
    );
}
