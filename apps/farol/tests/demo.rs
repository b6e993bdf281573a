//! The demo and the tools users touch, end to end: `farol render` on the
//! Practice-5 scene for every backend, `farol demo --headless`, the same frame
//! from both, `farol view`, `farol convert`, and window smoke tests under Xvfb.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn out(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("demo");
    std::fs::create_dir_all(&d).unwrap();
    let p = d.join(name);
    let _ = std::fs::remove_file(&p);
    p
}

fn farol(args: &[&str]) -> Output {
    let o = Command::new(env!("CARGO_BIN_EXE_farol"))
        .args(args)
        .env("NODEVICE_SELECT", "1")
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "farol {args:?}: {}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// `farol demo PRACTICE --headless --frames FRAMES --size 160x120`'s last
/// frame, written to `name`.
fn headless_frame(practice: &str, frames: &str, name: &str) -> image::RgbaImage {
    let png = out(name);
    farol(&[
        "demo",
        practice,
        "--headless",
        "--frames",
        frames,
        "--size",
        "160x120",
        "--out",
        png.to_str().unwrap(),
    ]);
    image::open(&png).unwrap().to_rgba8()
}

/// The lit bunny is there, and lit red: some pixel's red exceeds 1.6 × its green,
/// which the white light alone cannot do on the (1, 0.7, 0.4) material.
fn assert_lit_bunny(img: &image::RgbaImage, what: &str) {
    let clear = img.get_pixel(0, 0).0;
    let covered = img.pixels().filter(|p| p.0 != clear).count();
    assert!(
        covered * 20 > (img.width() * img.height()) as usize,
        "{what}: nearly blank ({covered} pixels)"
    );
    assert!(
        img.pixels()
            .any(|p| f32::from(p[0]) > 1.6 * f32::from(p[1]) && p[0] > 60),
        "{what}: the red light does not show"
    );
}

#[test]
fn render_practice5_with_every_backend() {
    let scene = repo().join("scenes/practice5.toml");
    for backend in ["gl", "wgpu", "wgpu-gl", "reference"] {
        let png = out(&format!("p5-{backend}.png"));
        farol(&[
            "render",
            scene.to_str().unwrap(),
            "--backend",
            backend,
            "--out",
            png.to_str().unwrap(),
        ]);
        let img = image::open(&png).unwrap().to_rgba8();
        assert_eq!(img.dimensions(), (800, 600), "{backend}");
        assert_lit_bunny(&img, backend);
    }
}

#[test]
fn demo_headless_writes_a_gif_and_a_png() {
    let gif = out("demo.gif");
    farol(&[
        "demo",
        "--headless",
        "--frames",
        "3",
        "--size",
        "200x150",
        "--out",
        gif.to_str().unwrap(),
    ]);
    let decoder = image::codecs::gif::GifDecoder::new(std::io::BufReader::new(
        std::fs::File::open(&gif).unwrap(),
    ))
    .unwrap();
    let frames = image::AnimationDecoder::into_frames(decoder)
        .collect_frames()
        .unwrap();
    assert_eq!(frames.len(), 3);
    for f in &frames {
        assert_eq!(f.buffer().dimensions(), (200, 150));
    }
    let png = out("demo.png");
    farol(&[
        "demo",
        "--headless",
        "--frames",
        "3",
        "--size",
        "200x150",
        "--out",
        png.to_str().unwrap(),
        "--backend",
        "wgpu",
    ]);
    let img = image::open(&png).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (200, 150));
    assert_lit_bunny(&img, "demo");
}

#[test]
fn demo_mesh_swaps_the_model() {
    let bunny = out("bunny.png");
    let sphere = out("sphere.png");
    farol(&[
        "demo",
        "--headless",
        "--frames",
        "1",
        "--size",
        "120x90",
        "--out",
        bunny.to_str().unwrap(),
    ]);
    let mesh = repo().join("tests/scenes/meshes/sphere.msh.xml");
    farol(&[
        "demo",
        "--headless",
        "--frames",
        "1",
        "--size",
        "120x90",
        "--mesh",
        mesh.to_str().unwrap(),
        "--out",
        sphere.to_str().unwrap(),
    ]);
    let (a, b) = (
        image::open(&bunny).unwrap().to_rgba8(),
        image::open(&sphere).unwrap().to_rgba8(),
    );
    assert_ne!(a.as_raw(), b.as_raw(), "--mesh changed nothing");
    // The sphere (1 unit across, the bunny 0.15) is framed from its own bounds:
    // neither overflowing the view as the bunny's camera would make it, nor tiny.
    let lit = b.pixels().filter(|p| p.0 != b.get_pixel(0, 0).0).count();
    let all = (120 * 90) as usize;
    assert!(lit > all / 20 && lit < all / 2, "{lit} of {all} pixels");
}

#[test]
fn demo_and_render_give_the_same_frame() {
    let scene = repo().join("scenes/practice5.toml");
    let demo = out("same-demo.png");
    let render = out("same-render.png");
    // The demo's 31st frame is at t = 30/30 s; render the scene file at t = 1 s.
    farol(&[
        "demo",
        "--headless",
        "--frames",
        "31",
        "--out",
        demo.to_str().unwrap(),
    ]);
    farol(&[
        "render",
        scene.to_str().unwrap(),
        "--time",
        "1",
        "--out",
        render.to_str().unwrap(),
    ]);
    let (a, b) = (
        image::open(&demo).unwrap().to_rgba8(),
        image::open(&render).unwrap().to_rgba8(),
    );
    assert_eq!(a.dimensions(), b.dimensions());
    // Thirty small orbit steps against one step of a second: equal up to rounding.
    let beyond = a
        .pixels()
        .zip(b.pixels())
        .filter(|(p, q)| (0..4).any(|i| p[i].abs_diff(q[i]) > 2))
        .count();
    assert!(
        beyond * 1000 <= (a.width() * a.height()) as usize,
        "{beyond} pixels differ"
    );
    assert_lit_bunny(&a, "demo frame");
}

#[test]
fn view_shows_msh_xml_and_obj_files() {
    let obj = out("tetra.obj");
    std::fs::write(
        &obj,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
    )
    .unwrap();
    for file in [repo().join("tests/scenes/meshes/sphere.msh.xml"), obj] {
        let png = out("view.png");
        farol(&[
            "view",
            file.to_str().unwrap(),
            "--headless",
            "--frames",
            "1",
            "--size",
            "96x96",
            "--out",
            png.to_str().unwrap(),
        ]);
        let img = image::open(&png).unwrap().to_rgba8();
        let lit = img.pixels().filter(|p| p[0] > 40).count();
        assert!(lit > 300, "{}: {lit} lit pixels", file.display());
    }
}

#[test]
fn convert_round_trips_an_obj() {
    let obj = out("quad.obj");
    let mtl = out("quad.mtl");
    std::fs::write(
        &mtl,
        "newmtl paint\nKd 0.25 0.5 1\nNs 64\nmap_Kd paint.png\n",
    )
    .unwrap();
    std::fs::write(
        &obj,
        "mtllib quad.mtl\nusemtl paint\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n",
    )
    .unwrap();
    let xml = out("quad.msh.xml");
    farol(&["convert", obj.to_str().unwrap(), xml.to_str().unwrap()]);
    let text = std::fs::read_to_string(&xml).unwrap();
    assert!(!text.contains('='), "no attributes");
    assert!(
        text.contains("<coords>-1.000000,-1.000000,0.000000,"),
        "%f style: {text}"
    );
    let mesh = farol_mesh_xml::load(&xml).unwrap();
    assert_eq!(mesh.parts.len(), 1);
    let b = &mesh.parts[0].buffer;
    assert_eq!(
        (b.vertices().len(), b.triangle_count()),
        (4, 2),
        "the quad is triangulated"
    );
    assert!(
        b.vertices()
            .iter()
            .all(|v| (v.normal - farol_core::glam::Vec3::Z).length() < 1e-6),
        "smooth normals computed"
    );
    assert_eq!(
        b.vertices()[2].texcoord,
        farol_core::glam::Vec2::new(1.0, 1.0)
    );
    let m = &mesh.parts[0].material;
    assert_eq!(m.color(), farol_core::glam::Vec4::new(0.25, 0.5, 1.0, 1.0));
    assert_eq!(m.shininess(), 64);
    assert!(
        matches!(m.texture(), Some(farol_core::TextureSource::Image(p)) if p.ends_with("paint.png"))
    );
}

#[test]
fn demo_window_runs_30_frames_on_both_backends_under_xvfb() {
    for backend in ["gl", "wgpu"] {
        let o = Command::new("xvfb-run")
            .args([
                "-a",
                env!("CARGO_BIN_EXE_farol"),
                "demo",
                "--frames",
                "30",
                "--size",
                "160x120",
                "--backend",
                backend,
            ])
            .env("NODEVICE_SELECT", "1")
            .output()
            .expect("xvfb-run is installed (cargo xtask packages)");
        assert!(
            o.status.success(),
            "{backend}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(
            !stdout.contains("no display"),
            "{backend}: did not open a window"
        );
        // The viewer reports the frames it drew and presented.
        assert!(
            stdout.contains(&format!(
                "farol: 30 frame(s) drawn in the window with {backend}"
            )),
            "{backend}: {stdout}"
        );
    }
}

/// `farol render --time T --seed S` gives the same particles on every run,
/// and other particles with another seed; `farol demo p6` draws them too.
#[test]
fn practice6_renders_the_same_particles_every_run() {
    let scene = repo().join("practices/p6/p6.toml");
    let render = |name: &str, seed: &str| {
        let png = out(name);
        farol(&[
            "render",
            scene.to_str().unwrap(),
            "--time",
            "2.5",
            "--seed",
            seed,
            "--out",
            png.to_str().unwrap(),
        ]);
        image::open(&png).unwrap().to_rgba8()
    };
    let a = render("p6-a.png", "7");
    let b = render("p6-b.png", "7");
    let c = render("p6-c.png", "8");
    assert!(a == b, "two runs with one seed differ");
    assert!(a != c, "another seed gives the same particles");
    // Smoke: grey-white pixels above the column's top, in the upper half.
    let smoky = a
        .enumerate_pixels()
        .filter(|(_, y, p)| *y < a.height() / 2 && p[0] > 100 && p[0].abs_diff(p[2]) < 12)
        .count();
    assert!(smoky > 2000, "only {smoky} smoke pixels");

    let png = out("p6-demo.png");
    farol(&[
        "demo",
        "p6",
        "--headless",
        "--frames",
        "31",
        "--size",
        "320x240",
        "--out",
        png.to_str().unwrap(),
    ]);
    let img = image::open(&png).unwrap().to_rgba8();
    assert!(
        img.pixels().filter(|p| p[0] > 100).count() > 300,
        "p6 demo: no particles"
    );
}

/// `farol demo p7 --headless` draws the sky over the whole frame (no pixel is
/// left at the clear colour), the mirror and the bricks; the orbit turns it.
#[test]
fn practice7_demo_draws_the_sky_everywhere_and_turns() {
    let frame = |name: &str, frames: &str| headless_frame("p7", frames, name);
    let first = frame("p7-demo-1.png", "1");
    // The clear colour (0.2, 0.4, 0.8) shows nowhere: the sky covers it.
    let clear = [51u8, 102, 204];
    assert!(
        first.pixels().all(|p| p.0[..3] != clear),
        "the sky leaves the clear colour showing"
    );
    // Brick red: the normal-mapped cube is in view.
    let bricks = first
        .pixels()
        .filter(|p| p[0] > 100 && p[0] > p[2].saturating_add(40))
        .count();
    assert!(bricks > 30, "only {bricks} brick pixels");
    let later = frame("p7-demo-60.png", "60");
    assert!(first != later, "the camera does not orbit");
}

/// `farol demo p8 --headless` casts shadows (ground pixels far darker than
/// the lit ground beside them) that move as the sun turns, and `farol render
/// --depth-map` writes the shadow map, one pixel a texel; a scene without
/// shadows is refused, naming the key.
#[test]
fn practice8_demo_casts_shadows_that_turn_and_render_writes_the_depth_map() {
    let frame = |name: &str, frames: &str| headless_frame("p8", frames, name);
    let first = frame("p8-demo-1.png", "1");
    // The ground's tiles are warm greys: in shadow, ambient 0.2 of them.
    let grey = |p: &image::Rgba<u8>| p[0] >= p[2] && p[0] < p[2].saturating_add(30);
    let dark = first.pixels().filter(|p| grey(p) && p[0] < 50).count();
    let bright = first.pixels().filter(|p| grey(p) && p[0] > 120).count();
    assert!(
        dark > 100 && bright > 300,
        "{dark} shadowed, {bright} lit pixels"
    );
    let later = frame("p8-demo-90.png", "90");
    assert!(first != later, "the sun does not turn");

    let scene = repo().join("practices/p8/p8.toml");
    let map = out("p8-depth.png");
    farol(&[
        "render",
        scene.to_str().unwrap(),
        "--time",
        "2",
        "--out",
        out("p8-render.png").to_str().unwrap(),
        "--depth-map",
        map.to_str().unwrap(),
    ]);
    let map = image::open(&map).unwrap().to_rgba8();
    assert_eq!(map.dimensions(), (1024, 1024));
    // Cleared to 1 where nothing stands; the ground and objects nearer.
    assert_eq!(map.get_pixel(0, 0).0, [255, 255, 255, 255]);
    let centre = map.get_pixel(512, 512).0;
    assert!(centre[0] < 200 && centre[0] == centre[2], "{centre:?}");

    let o = Command::new(env!("CARGO_BIN_EXE_farol"))
        .args(["render"])
        .arg(repo().join("practices/p7/p7.toml"))
        .args([
            "--out",
            out("p7-no-map.png").to_str().unwrap(),
            "--depth-map",
        ])
        .arg(out("p7-map.png"))
        .env("NODEVICE_SELECT", "1")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("world.shadows"), "{err}");
}

/// `farol demo p9 --headless` draws the tentacle and plays it: frames 1
/// and 31 (at 16 fps, about 16 animation frames apart) differ.
#[test]
fn practice9_demo_plays_the_skeleton() {
    let frame = |name: &str, frames: &str| headless_frame("p9", frames, name);
    let first = frame("p9-demo-1.png", "1");
    let green = |img: &image::RgbaImage| {
        img.pixels()
            .filter(|p| p[1] > p[0].saturating_add(20) && p[1] > p[2])
            .count()
    };
    assert!(
        green(&first) > 200,
        "only {} tentacle pixels",
        green(&first)
    );
    let later = frame("p9-demo-31.png", "31");
    assert!(green(&later) > 200);
    assert!(first != later, "the tentacle does not move");
}
