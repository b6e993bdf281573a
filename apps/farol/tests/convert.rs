//! `farol convert` both ways: the course's files to `.glb` (checked by the
//! Khronos glTF-Validator, run on node) and back, which gives the same mesh.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::path::{Path, PathBuf};
use std::process::Command;

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data")
}

/// Says SKIPPED, and leaves the file `cargo xtask test` counts
/// (farol_conformance::skipped's rule: `farol-skipped/` in the target folder).
fn skipped(name: &str, what: &str) {
    eprintln!("SKIPPED: {what}");
    let target = std::env::var_os("CARGO_TARGET_DIR").map_or_else(
        || Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target"),
        PathBuf::from,
    );
    let _ = std::fs::create_dir_all(target.join("farol-skipped"));
    let _ = std::fs::write(target.join(format!("farol-skipped/{name}.txt")), what);
}

fn convert(input: &Path, output: &Path) {
    let out = Command::new(env!("CARGO_BIN_EXE_farol"))
        .arg("convert")
        .arg(input)
        .arg(output)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "farol convert {} {}: {}",
        input.display(),
        output.display(),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The glTF-Validator's verdict on `file`: `None` where node or the
/// validator is not installed (`cargo xtask test` installs it).
fn validate(file: &Path) -> Option<serde_json::Value> {
    let modules = std::env::var_os("FAROL_GLTF_VALIDATOR").map_or_else(
        || Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/gltf-validator/node_modules"),
        PathBuf::from,
    );
    if !modules.join("gltf-validator").is_dir() {
        return None;
    }
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/node/validate.js");
    let out = Command::new("node")
        .arg(script)
        .arg(file)
        .env("NODE_PATH", &modules)
        .output()
        .ok()?;
    Some(serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "the validator said {:?} ({e})",
            String::from_utf8_lossy(&out.stdout)
        )
    }))
}

fn close(a: &[f32], b: &[f32], what: &str, name: &str) {
    assert_eq!(a.len(), b.len(), "{name}: {what}");
    for (x, y) in a.iter().zip(b) {
        assert!(
            (x - y).abs() <= 1e-5 * x.abs().max(1.0),
            "{name}: {what}: {x} against {y}"
        );
    }
}

#[test]
fn the_course_s_files_go_to_glb_valid_and_come_back_the_same() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("convert");
    std::fs::create_dir_all(&dir).unwrap();
    let mut validated = 0;
    let mut files: Vec<PathBuf> = std::fs::read_dir(data())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().ends_with(".msh.xml"))
        .collect();
    files.sort();
    assert!(files.len() >= 8, "the stand-ins in data/");
    for original in &files {
        let name = original
            .file_name()
            .unwrap()
            .to_string_lossy()
            .replace(".msh.xml", "");
        let glb = dir.join(format!("{name}.glb"));
        let back = dir.join(format!("{name}.msh.xml"));
        convert(original, &glb);
        if let Some(report) = validate(&glb) {
            assert_eq!(
                (report["errors"].as_i64(), report["warnings"].as_i64()),
                (Some(0), Some(0)),
                "{name}.glb: {}",
                report["messages"]
            );
            validated += 1;
        }
        convert(&glb, &back);
        let (a, b) = (
            farol_mesh_xml::load(original).unwrap(),
            farol_mesh_xml::load(&back).unwrap(),
        );
        assert_eq!(a.parts.len(), b.parts.len(), "{name}: parts");
        for (pa, pb) in a.parts.iter().zip(&b.parts) {
            let (va, vb) = (pa.buffer.vertices(), pb.buffer.vertices());
            let flat = |v: &[farol_core::Vertex],
                        f: fn(&farol_core::Vertex) -> Vec<f32>|
             -> Vec<f32> { v.iter().flat_map(f).collect() };
            close(
                &flat(va, |v| v.position.to_array().to_vec()),
                &flat(vb, |v| v.position.to_array().to_vec()),
                "positions",
                &name,
            );
            close(
                &flat(va, |v| v.normal.normalize_or_zero().to_array().to_vec()),
                &flat(vb, |v| v.normal.to_array().to_vec()),
                "normals",
                &name,
            );
            close(
                &flat(va, |v| v.texcoord.to_array().to_vec()),
                &flat(vb, |v| v.texcoord.to_array().to_vec()),
                "texcoords",
                &name,
            );
            assert_eq!(pa.buffer.indices(), pb.buffer.indices(), "{name}: indices");
            assert_eq!(
                pa.buffer.skin().map(<[_]>::len),
                pb.buffer.skin().map(<[_]>::len),
                "{name}: skin"
            );
            if let (Some(sa), Some(sb)) = (pa.buffer.skin(), pb.buffer.skin()) {
                for (x, y) in sa.iter().zip(sb) {
                    for k in 0..4 {
                        // A slot of no weight may name another bone.
                        if x.weights[k] > 0.0 {
                            assert_eq!(x.indices[k], y.indices[k], "{name}: bone indices");
                        }
                        assert!(
                            (x.weights[k] - y.weights[k]).abs() < 1e-6,
                            "{name}: weights"
                        );
                    }
                }
            }
            let (ma, mb) = (&pa.material, &pb.material);
            close(
                &ma.color().to_array(),
                &mb.color().to_array(),
                "colour",
                &name,
            );
            assert_eq!(
                (ma.shininess(), ma.culling(), ma.lighting()),
                (mb.shininess(), mb.culling(), mb.lighting()),
                "{name}: material"
            );
            // The image comes back as a PNG of the same pixels.
            if let (Some(ia), Some(ib)) = (ma.image(), mb.image()) {
                assert_eq!(
                    ia.load().unwrap(),
                    ib.load().unwrap(),
                    "{name}: the texture's pixels"
                );
            } else {
                assert_eq!(
                    ma.image().is_some(),
                    mb.image().is_some(),
                    "{name}: a texture"
                );
            }
        }
        assert_eq!(
            a.skeleton.is_some(),
            b.skeleton.is_some(),
            "{name}: skeleton"
        );
        if let (Some(sa), Some(sb)) = (&a.skeleton, &b.skeleton) {
            assert_eq!(sa.last_frame, sb.last_frame, "{name}: last frame");
            assert_eq!(sa.bones.len(), sb.bones.len(), "{name}: bones");
            for (x, y) in sa.bones.iter().zip(&sb.bones) {
                assert_eq!((&x.name, &x.parent), (&y.name, &y.parent), "{name}: bone");
                close(
                    &x.inverse_pose.to_cols_array(),
                    &y.inverse_pose.to_cols_array(),
                    "inverse pose",
                    &name,
                );
                let frames = |k: &[farol_core::Keyframe<farol_core::glam::Quat>]| {
                    k.iter().map(|k| k.frame).collect::<Vec<_>>()
                };
                assert_eq!(
                    frames(&x.rotations),
                    frames(&y.rotations),
                    "{name}: {}'s rotation frames",
                    x.name
                );
                for (p, q) in x.rotations.iter().zip(&y.rotations) {
                    // q and −q are one rotation.
                    let d = p.value.normalize().dot(q.value).abs();
                    assert!(d > 1.0 - 1e-5, "{name}: {}'s rotation", x.name);
                }
                let v3 = |k: &[farol_core::Keyframe<farol_core::glam::Vec3>]| {
                    k.iter()
                        .flat_map(|k| [k.frame, k.value.x, k.value.y, k.value.z])
                        .collect::<Vec<_>>()
                };
                close(&v3(&x.positions), &v3(&y.positions), "position keys", &name);
                close(&v3(&x.scales), &v3(&y.scales), "scale keys", &name);
            }
        }
    }
    // The validator fails on a deliberate mistake: POSITION written
    // without its bounds (which the spec requires).
    if validated > 0 {
        let glb = std::fs::read(dir.join("cube.glb")).unwrap();
        let json_len = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
        let mut doc: serde_json::Value = serde_json::from_slice(&glb[20..20 + json_len]).unwrap();
        let position = doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"]
            .as_u64()
            .unwrap() as usize;
        doc["accessors"][position]
            .as_object_mut()
            .unwrap()
            .remove("min");
        let mut json = serde_json::to_vec(&doc).unwrap();
        while !json.len().is_multiple_of(4) {
            json.push(b' ');
        }
        let bin = &glb[20 + json_len..];
        let mut broken = Vec::new();
        broken.extend(&glb[..8]);
        broken.extend(((20 + json.len() + bin.len()) as u32).to_le_bytes());
        broken.extend((json.len() as u32).to_le_bytes());
        broken.extend(&glb[16..20]);
        broken.extend(&json);
        broken.extend(bin);
        let path = dir.join("cube-without-bounds.glb");
        std::fs::write(&path, broken).unwrap();
        let report = validate(&path).unwrap();
        assert!(
            report["errors"].as_i64().unwrap() > 0,
            "the validator sees the missing bounds: {report}"
        );
    }
    if validated == 0 {
        skipped(
            "gltf-validator",
            "the glTF-Validator on farol's .glb: node and target/gltf-validator/ are needed (cargo xtask test installs them)",
        );
    } else {
        assert_eq!(validated, files.len());
    }
}

/// The Khronos samples to the course's format: the same vertices, the
/// images saved beside as PNGs, the bones kept (keys at the course's
/// whole frames).
#[test]
fn gltf_samples_become_course_files_with_their_bones_and_images() {
    let samples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/gltf-samples");
    if !samples.is_dir() {
        skipped(
            "gltf-to-course",
            "glTF to .msh.xml on the Khronos samples: ../shared/gltf-samples/ is absent",
        );
        return;
    }
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("convert-samples");
    std::fs::create_dir_all(&dir).unwrap();
    for name in ["BoxTextured", "RiggedSimple", "SimpleSkin"] {
        let input = samples.join(name).join(format!("{name}.gltf"));
        let output = dir.join(format!("{name}.msh.xml"));
        convert(&input, &output);
        let (gltf, course) = (
            farol_gltf::load(&input, None).unwrap().mesh,
            farol_mesh_xml::load(&output).unwrap(),
        );
        assert_eq!(gltf.vertex_count(), course.vertex_count(), "{name}");
        assert_eq!(gltf.triangle_count(), course.triangle_count(), "{name}");
        assert_eq!(
            gltf.skeleton.as_ref().map(|s| s.bones.len()),
            course.skeleton.as_ref().map(|s| s.bones.len()),
            "{name}: bones"
        );
        if let Some(s) = &course.skeleton {
            assert!(
                s.bones
                    .iter()
                    .flat_map(|b| b.rotations.iter().map(|k| k.frame))
                    .all(|f| f.fract() == 0.0),
                "{name}: whole frames"
            );
        }
        if name == "BoxTextured" {
            let image = course.parts[0]
                .material
                .image()
                .and_then(farol_core::ImageRef::path)
                .unwrap();
            assert!(
                image.starts_with(&dir) && image.extension().unwrap() == "png",
                "{}",
                image.display()
            );
        }
    }
}
