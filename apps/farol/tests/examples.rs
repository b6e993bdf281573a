//! The course's programs as examples (`apps/farol/examples/`): each is at
//! most 80 lines, and each runs headless for three frames on GL and writes
//! a picture that is not blank. `cargo test` builds the examples before it
//! runs this.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::path::PathBuf;
use std::process::Command;

const EXAMPLES: [&str; 7] = [
    "first",
    "p5_lighting",
    "p6_particles",
    "p7_environment",
    "p8_shadows",
    "p9_skinning",
    "my_practice",
];

/// The folder cargo puts the examples' binaries in (beside `deps/`, where
/// this test runs from).
fn examples_dir() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    exe.parent().unwrap().parent().unwrap().join("examples")
}

#[test]
fn every_example_is_short_and_draws_headless() {
    let dir = std::env::temp_dir().join(format!("farol-examples-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let sources = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples");
    for name in EXAMPLES {
        let source = std::fs::read_to_string(sources.join(name).join("main.rs")).unwrap();
        let lines = source.lines().count();
        assert!(lines <= 80, "{name}: {lines} lines, more than 80");
        let out = dir.join(format!("{name}.png"));
        let binary = examples_dir().join(name);
        let run = Command::new(&binary)
            .args([
                "--headless",
                "--frames",
                "3",
                "--size",
                "320x240",
                "--backend",
                "gl",
            ])
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap_or_else(|e| panic!("{name}: {} does not run: {e}", binary.display()));
        assert!(
            run.status.success(),
            "{name}: {}\n{}",
            run.status,
            String::from_utf8_lossy(&run.stderr)
        );
        let img = image::open(&out).unwrap().to_rgba8();
        assert_eq!(img.dimensions(), (320, 240), "{name}");
        let first = img.get_pixel(0, 0).0;
        let other = img.pixels().filter(|p| p.0 != first).count();
        println!("{name}: {lines} lines, {other} of 76800 pixels not the corner's colour");
        assert!(
            other > 500,
            "{name}: the picture is nearly blank ({other} pixels)"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// An argument `farol::show` does not know is an error naming it, not
/// ignored.
#[test]
fn an_unknown_argument_is_refused_naming_it() {
    let run = Command::new(examples_dir().join("first"))
        .args(["--headles"])
        .output()
        .unwrap();
    assert!(!run.status.success());
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("--headles: not an argument"), "{err}");
}
