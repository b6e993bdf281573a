//! `farol check --shaders DIR`: the shipped shaders pass every scene on GL,
//! wgpu-Vulkan and wgpu-GL; each of the course's known mistakes in
//! `tests/mistakes/` fails, and is named by its hint, on both; a broken
//! shader is an error naming the student's file and line, not a panic.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::path::PathBuf;
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Runs `farol check` with `args`: its exit code and its output, both streams.
fn check(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_farol"))
        .arg("check")
        .args(args)
        .output()
        .unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!text.contains("panicked"), "{text}");
    (out.status.code().unwrap_or(-1), text)
}

fn tmp(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The known mistakes' folders, with the name each one's hint gives.
const MISTAKES: [(&str, &str); 8] = [
    ("world-space-view", "the view vector in world space"),
    ("light-not-normalized", "the light vector L not normalized"),
    ("phong", "Phong (reflect(L, N)·V) instead of Blinn-Phong"),
    (
        "directional-attenuation",
        "attenuation on a directional light",
    ),
    ("no-normal-matrix", "not the normal matrix"),
    ("transposed-tangent-frame", "the tangent frame transposed"),
    (
        "skinning-from-identity",
        "skinning started from the identity",
    ),
    ("shadow-compare-reversed", "the shadow compare reversed"),
];

#[test]
fn the_shipped_shaders_pass_every_scene() {
    for backend in ["gl", "wgpu", "wgpu-gl"] {
        let out = tmp(&format!("check-shipped-{backend}"));
        let shaders = root().join("shaders");
        let (code, text) = check(&[
            "--shaders",
            shaders.to_str().unwrap(),
            "--backend",
            backend,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{text}");
        assert!(text.contains("9 of 9 scenes pass"), "{text}");
        // The pages and the three images of each scene.
        assert!(out.join("index.html").is_file());
        for scene in ["practice5", "p7", "p9", "shadow-pcf"] {
            for file in ["frame.png", "reference.png", "heat.png", "index.html"] {
                assert!(out.join(scene).join(file).is_file(), "{scene}/{file}");
            }
        }
        // Within the bar, the heat map is the reference dimmed: nothing
        // of its yellow-to-red.
        let heat = image::open(out.join("practice5/heat.png"))
            .unwrap()
            .to_rgba8();
        let hot = heat
            .pixels()
            .filter(|p| p.0[0] == 255 && p.0[2] == 0)
            .count();
        assert_eq!(hot, 0, "{backend}");
    }
}

#[test]
fn every_known_mistake_fails_and_its_hint_names_it() {
    for backend in ["gl", "wgpu"] {
        for (slug, name) in MISTAKES {
            let out = tmp(&format!("check-{slug}-{backend}"));
            let dir = root().join("tests/mistakes").join(slug);
            let (code, text) = check(&[
                "--shaders",
                dir.to_str().unwrap(),
                "--backend",
                backend,
                "--out",
                out.to_str().unwrap(),
            ]);
            assert_eq!(code, 1, "{slug} on {backend}: {text}");
            let hints: Vec<&str> = text.lines().filter(|l| l.contains("hint:")).collect();
            assert!(!hints.is_empty(), "{slug} on {backend}: no hint\n{text}");
            assert!(
                hints.iter().all(|h| h.contains(name)),
                "{slug} on {backend}: {hints:#?}"
            );
            // The worst pixel comes with the formula's terms there.
            assert!(
                text.contains("the formula there: P (")
                    || text.contains("the formula there: no surface"),
                "{text}"
            );
            // Its heat map lights up.
            let failing = text
                .lines()
                .find(|l| l.contains(" FAIL "))
                .and_then(|l| l.split_whitespace().next())
                .and_then(|f| f.strip_suffix(".toml"))
                .unwrap();
            let heat = image::open(out.join(failing).join("heat.png"))
                .unwrap()
                .to_rgba8();
            let hot = heat
                .pixels()
                .filter(|p| p.0[0] == 255 && p.0[2] == 0)
                .count();
            assert!(
                hot > 50,
                "{slug} on {backend}: {hot} hot pixels in {failing}"
            );
        }
    }
}

#[test]
fn a_broken_shader_is_an_error_naming_the_file_and_line() {
    let dir = tmp("check-broken");
    std::fs::create_dir_all(dir.join("glsl")).unwrap();
    let shipped = std::fs::read_to_string(root().join("shaders/glsl/lighting.frag")).unwrap();
    let line = shipped
        .lines()
        .position(|l| l.contains("vec3 V = normalize(fpos);"))
        .unwrap()
        + 1;
    let file = dir.join("glsl/lighting.frag");
    std::fs::write(
        &file,
        shipped.replace("vec3 V = normalize(fpos);", "vec3 V = normalize(fpos) +;"),
    )
    .unwrap();
    let (code, text) = check(&[
        "--shaders",
        dir.to_str().unwrap(),
        "--out",
        dir.join("out").to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{text}");
    let at = format!("{}:{line}:", file.display());
    assert!(text.contains(&at), "{at} in {text}");
    // A folder with no shaders, and one that is not there, are errors too.
    let (code, text) = check(&["--shaders", dir.join("out").to_str().unwrap()]);
    assert!(code == 1 && text.contains("shader files"), "{text}");
    let (code, text) = check(&["--shaders", "/no/such/folder"]);
    assert!(code == 1 && text.contains("no such folder"), "{text}");
}

/// Each known mistake is the shipped file with a line or two changed: a
/// shipped shader that moves on without its mistakes shows here.
#[test]
fn each_known_mistake_is_the_shipped_shader_with_one_change() {
    for (slug, _) in MISTAKES {
        for lang in ["glsl", "wgsl"] {
            let dir = root().join("tests/mistakes").join(slug).join(lang);
            let files: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
            assert_eq!(files.len(), 1, "{}", dir.display());
            let path = files[0].as_ref().unwrap().path();
            let name = path.file_name().unwrap();
            let mistake = std::fs::read_to_string(&path).unwrap();
            let shipped =
                std::fs::read_to_string(root().join("shaders").join(lang).join(name)).unwrap();
            let changed = changed_lines(&shipped, &mistake);
            assert!(
                (1..=3).contains(&changed),
                "{}: {changed} lines differ from the shipped file",
                path.display()
            );
        }
    }
}

/// How many lines of `a` and `b` differ, after their common head and tail.
fn changed_lines(a: &str, b: &str) -> usize {
    let (a, b): (Vec<_>, Vec<_>) = (a.lines().collect(), b.lines().collect());
    let head = a.iter().zip(&b).take_while(|(x, y)| x == y).count();
    let tail = a[head..]
        .iter()
        .rev()
        .zip(b[head..].iter().rev())
        .take_while(|(x, y)| x == y)
        .count();
    (a.len() - head - tail).max(b.len() - head - tail)
}
