//! The Khronos glTF samples in `../shared/gltf-samples/` (their licences in
//! that folder's README; never copied here), each in a scene of its own,
//! on all four renderers against the end-to-end oracle
//! ([`SceneOracle`]: its own f64 raster of the loaded mesh). When the
//! folder is absent, as on a newcomer's machine, the test says SKIPPED
//! and `cargo xtask test` counts it.

use std::path::PathBuf;

use farol_backends::{Backend, Headless};
use farol_conformance::compare::against_each;
use farol_conformance::scene_oracle::SceneOracle;
use farol_reference::ReferenceRenderer;

/// The six samples, by folder and file, each with its bar in 1/255.
///
/// The two textured ones are minified (BoxTextured's 211 × 211 image on a
/// box some 150 pixels wide): each GPU picks the mip level per 2 × 2 quad
/// with its own approximations of the derivatives, the oracle by the exact
/// ones, and the texels differ by up to 11/255 there (measured: 0.1–0.65 %
/// of the pixels beyond 2/255, every GPU; the reference, which takes the
/// oracle's level, is at 0). That is Practice 7's bar for its minified
/// bricks (tests/tests/conformance/scenes.rs); the rest are held at 2/255.
const SAMPLES: [(&str, u8); 6] = [
    ("Box", 2),
    ("BoxTextured", 12),
    ("BoxAnimated", 2),
    ("SimpleSkin", 2),
    ("RiggedSimple", 2),
    ("TextureCoordinateTest", 12),
];

fn samples_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/gltf-samples")
}

/// A scene of the sample: framed by the camera from the front and a little
/// above, ambient 0.2, a white directional light and a red point light.
fn scene_text(gltf: &std::path::Path) -> String {
    format!(
        "[render]\nsize = [320, 240]\nclear = [0.1, 0.1, 0.15]\n\n\
         [camera]\neuler = [-20.0, 30.0, 0.0]\nfit = true\nfov_y = 60.0\nnear = 0.01\nfar = 1000.0\n\n\
         [world]\nambient = [0.2, 0.2, 0.2]\n\n\
         [[model]]\nmesh = {gltf:?}\n\n\
         [[light]]\nkind = \"directional\"\ndirection = [1.0, 1.0, 1.0]\ncolor = [1.0, 1.0, 1.0]\n\n\
         [[light]]\nkind = \"point\"\nposition = [1.0, 2.0, 3.0]\ncolor = [1.0, 0.4, 0.4]\nlinear_attenuation = 0.2\n"
    )
}

#[test]
fn the_khronos_samples_draw_on_every_renderer_as_the_oracle_says() {
    let dir = samples_dir();
    if !dir.is_dir() {
        farol_conformance::skipped(
            "gltf-samples",
            "the Khronos glTF samples: ../shared/gltf-samples/ is absent",
        );
        return;
    }
    let scenes = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("gltf-scenes");
    std::fs::create_dir_all(&scenes).unwrap();
    let mut renderers = Backend::GPUS.map(|b| Headless::new(b, 1, 1).unwrap());
    let mut failures = Vec::new();
    for (name, bar) in SAMPLES {
        let gltf = std::path::absolute(dir.join(name).join(format!("{name}.gltf"))).unwrap();
        let file = scenes.join(format!("{name}.toml"));
        std::fs::write(&file, scene_text(&gltf)).unwrap();
        let load = || farol_scene::load(&file, 0.0).unwrap_or_else(|e| panic!("{name}: {e}"));
        let s = load();
        let (w, h) = (s.width, s.height);
        let oracle = SceneOracle::at(&file, None, 0.0).unwrap_or_else(|e| panic!("{name}: {e}"));
        let expected: Vec<Option<([u8; 4], u8)>> = oracle
            .expected_marked()
            .into_iter()
            .map(|p| p.map(|m| (m.color, m.bar(bar, bar, false))))
            .collect();
        let mut images: Vec<(&str, image::RgbaImage)> = renderers
            .iter_mut()
            .map(|r| {
                r.set_size(w, h).unwrap();
                let img = r
                    .render(&mut load().world)
                    .unwrap_or_else(|e| panic!("{name}: {}: {e}", r.backend().label()));
                (r.backend().label(), img)
            })
            .collect();
        images.push((
            "reference",
            ReferenceRenderer::new(w, h)
                .render(&mut load().world)
                .unwrap(),
        ));
        for (renderer, img) in &images {
            let (d, want) = against_each(img, &expected);
            eprintln!("{name}: {renderer} vs the oracle: {d}");
            // The reference samples the oracle's level: 2/255 for it.
            let (d, want) = if *renderer == "reference" {
                let strict: Vec<_> = expected.iter().map(|e| e.map(|(c, _)| (c, 2))).collect();
                against_each(img, &strict)
            } else {
                (d, want)
            };
            if d.beyond > 0 || d.compared < 20_000 {
                farol_conformance::compare::save_evidence(
                    &format!("gltf-{name}-{renderer}-vs-scene-oracle"),
                    img,
                    &want,
                );
                failures.push(format!("{name}: {renderer}: {d}"));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
