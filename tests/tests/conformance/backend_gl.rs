//! The GL backend against the formula, headless (EGL device, no X server):
//! every interior pixel of every scene within 2/255 of
//! `farol_core::lighting::shade` evaluated for that fragment.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::path::{Path, PathBuf};

use farol_conformance::compare::assert_matches_formula;
use farol_conformance::scenes::{self, CHECKER, Scene};
use farol_gl::{GlRenderer, HeadlessGl, OffscreenTarget};

fn texture_dir() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("gl-textures")
}

fn render(ctx: &HeadlessGl, scene: &mut Scene) -> image::RgbaImage {
    let mut renderer = GlRenderer::new(ctx.gl.clone()).unwrap();
    let target = OffscreenTarget::new(ctx.gl.clone(), scene.width, scene.height).unwrap();
    renderer.render(&mut scene.world, &target).unwrap();
    target.read()
}

/// Renders, compares with the oracle; returns the image.
fn check(scene: &mut Scene) -> image::RgbaImage {
    let ctx = HeadlessGl::new().unwrap();
    let actual = render(&ctx, scene);
    assert_matches_formula("gl", scene, &actual);
    assert!(
        ctx.debug.problems().is_empty(),
        "GL reported {:?}",
        ctx.debug.problems()
    );
    actual
}

#[test]
fn lit_sphere_matches_the_formula() {
    let img = check(&mut scenes::lit_sphere());
    // The red point light is visible: some pixel has red well above green.
    assert!(img.pixels().any(|p| p[0] > p[1].saturating_add(60)));
}

#[test]
fn non_uniformly_scaled_model_matches_the_formula() {
    check(&mut scenes::scaled_sphere());
}

#[test]
fn max_lights_match_the_formula() {
    check(&mut scenes::max_lights());
}

#[test]
fn textured_quad_lit_matches_the_formula() {
    check(&mut scenes::textured_quad(
        &scenes::checker_texture(&texture_dir()),
        true,
    ));
}

#[test]
fn textured_quad_unlit_is_material_color_times_texture_flipped_as_the_course() {
    let img = check(&mut scenes::textured_quad(
        &scenes::checker_texture(&texture_dir()),
        false,
    ));
    // The image's top-left quadrant shows at the quad's top-left on screen.
    let s = scenes::SIZE;
    let tint = [1.0, 0.8, 0.6, 1.0];
    for (quadrant, (x, y)) in [
        (0, (s / 3, s / 3)),
        (1, (2 * s / 3, s / 3)),
        (2, (s / 3, 2 * s / 3)),
        (3, (2 * s / 3, 2 * s / 3)),
    ] {
        let want = CHECKER[quadrant]
            .map(|c| c as f32)
            .iter()
            .zip(tint)
            .map(|(c, t)| (c * t).round() as i32)
            .collect::<Vec<_>>();
        let got = img.get_pixel(x, y).0;
        for ch in 0..4 {
            assert!(
                (i32::from(got[ch]) - want[ch]).abs() <= 2,
                "quadrant {quadrant}: {got:?} vs {want:?}"
            );
        }
    }
}

#[test]
fn zero_lights_give_the_material_color() {
    let img = check(&mut scenes::zero_lights());
    let centre = img.get_pixel(scenes::SIZE / 2, scenes::SIZE / 2).0;
    assert_eq!(
        centre,
        farol_core::lighting::to_rgba8(scenes::BUNNY_COLOR),
        "unlit material colour"
    );
}

#[test]
fn two_renders_are_bit_identical() {
    let ctx = HeadlessGl::new().unwrap();
    let a = render(&ctx, &mut scenes::lit_sphere());
    let b = render(&ctx, &mut scenes::lit_sphere());
    assert!(a.as_raw() == b.as_raw(), "renders differ");
    assert!(ctx.debug.problems().is_empty());
}

#[test]
fn textures_load_from_png_jpeg_and_tga_flipped() {
    let dir = texture_dir();
    let png = scenes::checker_texture(&dir);
    let img = image::open(&png).unwrap().to_rgba8();
    let tga = dir.join("checker.tga");
    let jpg = dir.join("checker.jpg");
    img.save(&tga).unwrap();
    image::DynamicImage::ImageRgba8(img.clone())
        .to_rgb8()
        .save(&jpg)
        .unwrap();
    let from_png = farol_gl::load_image(&png).unwrap();
    // Flipped: the first row uploaded is the file's bottom row.
    assert_eq!(from_png.get_pixel(0, 0).0, CHECKER[2]);
    assert_eq!(
        farol_gl::load_image(&tga).unwrap(),
        from_png,
        "TGA decodes to the same pixels"
    );
    assert_eq!(
        farol_wgpu::load_image(&tga).unwrap(),
        from_png,
        "both backends decode alike"
    );
    let from_jpg = farol_gl::load_image(&jpg).unwrap();
    assert_eq!(from_jpg.dimensions(), (8, 8));
    let ctx = HeadlessGl::new().unwrap();
    for path in [&png, &tga, &jpg] {
        let t =
            farol_gl::GlTexture::load(ctx.gl.clone(), farol_core::ImageRef::File(path)).unwrap();
        assert_eq!(t.size(), (8, 8), "{}", path.display());
    }
    assert!(ctx.debug.problems().is_empty());
}

/// The built-in programs a frame of `world` draws with.
fn builtins_drawn(world: &mut farol_core::World) -> std::collections::HashSet<farol_core::Builtin> {
    farol_conformance::record(world)
        .draws
        .iter()
        .filter_map(|d| match d.program {
            farol_core::ProgramRef::Builtin(b) => Some(b),
            farol_core::ProgramRef::Custom(_) => None,
        })
        .collect()
}

#[test]
fn a_frame_compiles_only_the_programs_it_draws_each_once() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    // Practice 5 draws with one or two of the 30 built-in programs, Practice
    // 7 with others besides (the skybox, the maps variant).
    let mut p5 = farol_scene::SceneFile::load(&root.join("scenes/practice5.toml")).unwrap();
    p5.render.size = [64, 48];
    let p5_file = root.join("scenes/practice5.toml");
    let mut p5 = p5.build(&p5_file, 0.0).unwrap().world;
    let p7_file = root.join("practices/p7/p7.toml");
    let mut p7 = farol_scene::SceneFile::load(&p7_file).unwrap();
    p7.render.size = [64, 48];
    let mut p7 = p7.build(&p7_file, 0.0).unwrap().world;
    let first = builtins_drawn(&mut p5);
    let mut both = builtins_drawn(&mut p7);
    both.extend(first.iter().copied());
    assert!(first.len() < both.len(), "{first:?} against {both:?}");
    assert!(both.len() < farol_core::Builtin::ALL.len(), "{both:?}");

    let mut gl = farol_gl::OffscreenRenderer::new(64, 48).unwrap();
    assert_eq!(gl.renderer.programs_created(), 0, "none before a frame");
    for _ in 0..2 {
        gl.render(&mut p5).unwrap();
        assert_eq!(
            gl.renderer.programs_created(),
            first.len() as u64,
            "{first:?}"
        );
    }
    for _ in 0..2 {
        gl.render(&mut p7).unwrap();
        gl.render(&mut p5).unwrap();
        assert_eq!(
            gl.renderer.programs_created(),
            both.len() as u64,
            "{both:?}"
        );
    }
}
