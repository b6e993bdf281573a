//! Practice 9's skinning on every device (GL, wgpu-Vulkan, wgpu-GL and the
//! CPU reference):
//!
//! - **frame 0**: with inverse poses that undo the bind pose, the skinned
//!   tentacle at frame 0 is the same mesh drawn unskinned, exactly (every
//!   channel of every pixel);
//! - **it moves**: at frame 27.5 it does not, and every device agrees with
//!   the reference;
//! - **the bones** drawn as lines (the demo's `b`) show on every device;
//! - **unlit, posed**: with `lighting = false` the tentacle is drawn by the
//!   unlit program's skinned variant, covering at frame 27.5 the pixels the
//!   lit one covers (not the bind pose's), in the material's colour; a
//!   program that cannot skin, built in or a user's, is refused with an
//!   error naming the model and the program, and a user's that skins draws
//!   the model posed;
//! - the CPU oracle (the mesh skinned by `farol_core::animation`, ray-cast
//!   per pixel) holds every device to the formula at frames 10 and 27.5 in
//!   `scenes.rs` (`practices/p9/`); the course's identity-start blend, and
//!   what it shows, is `farol_core::animation`'s test.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::path::Path;
use std::sync::Arc;

use farol_conformance::{compare, render_everywhere};
use farol_core::World;

const W: u32 = 160;
const H: u32 = 120;

/// The p9 scene at `frame`, its tentacle skinned, or (`skinned` false) its
/// mesh without the skeleton: the bind pose, drawn by the plain program.
fn p9(frame: f32, skinned: bool) -> World {
    p9_at(frame, skinned, W, H)
}

/// [`p9`] with every part of the tentacle unlit (`lighting = false`) or
/// drawn by the built-in `program`.
fn p9_with(frame: f32, skinned: bool, program: Option<farol_core::Builtin>) -> World {
    p9_materials(frame, skinned, |m| {
        m.set_lighting(false);
        m.set_builtin_program(program);
    })
}

/// [`p9`] with `edit` applied to every part's material of the tentacle.
fn p9_materials(frame: f32, skinned: bool, edit: impl Fn(&mut farol_core::Material)) -> World {
    let mut world = p9(frame, skinned);
    let id = world
        .entities()
        .find(|(_, e)| e.as_model().is_some())
        .unwrap()
        .0;
    let model = world.get_mut(id).unwrap().as_model_mut().unwrap();
    let mut mesh = farol_core::Mesh::clone(&model.mesh);
    for part in &mut mesh.parts {
        edit(&mut part.material);
    }
    model.mesh = Arc::new(mesh);
    world
}

/// [`p9`] at `width × height`.
fn p9_at(frame: f32, skinned: bool, width: u32, height: u32) -> World {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../practices/p9/p9.toml");
    let mut f = farol_scene::SceneFile::load(&file).unwrap();
    f.render.size = [width, height];
    f.model[0].animate = false;
    let mut world = f.build(&file, 0.0).unwrap().world;
    let id = world
        .entities()
        .find(|(_, e)| e.as_model().is_some())
        .unwrap()
        .0;
    let model = world.get_mut(id).unwrap().as_model_mut().unwrap();
    model.frame = frame;
    if !skinned {
        let mut mesh = farol_core::Mesh::clone(&model.mesh);
        mesh.skeleton = None;
        model.mesh = Arc::new(mesh);
    }
    world
}

#[test]
fn frame_0_is_the_unskinned_mesh_and_later_frames_move_on_every_device() {
    let bind = render_everywhere(|| p9(0.0, false), W, H);
    let frame0 = render_everywhere(|| p9(0.0, true), W, H);
    let moved = render_everywhere(|| p9(27.5, true), W, H);
    let covered = |img: &image::RgbaImage| {
        let clear = img.get_pixel(0, 0).0;
        img.pixels().filter(|p| p.0 != clear).count()
    };
    for i in 0..4 {
        let name = bind[i].0;
        assert!(
            covered(&bind[i].1) > 200,
            "{name}: the tentacle is not in view"
        );
        let d = compare::images(&frame0[i].1, &bind[i].1, 0);
        if d.beyond > 0 {
            compare::save_evidence(&format!("p9-frame0-{name}"), &frame0[i].1, &bind[i].1);
        }
        println!("{name}: frame 0 skinned against unskinned: {d}");
        assert_eq!(
            d.beyond, 0,
            "{name}: frame 0 differs from the bind pose: {d}"
        );
        let d = compare::images(&moved[i].1, &bind[i].1, 1);
        assert!(
            d.beyond > 100,
            "{name}: frame 27.5 looks like the bind pose: {d}"
        );
        let d = compare::images(&moved[i].1, &moved[3].1, 2);
        assert!(
            d.beyond * 200 <= d.compared,
            "{name} against the reference at 27.5: {d}"
        );
    }
}

/// The bones key: every device draws the skeleton's lines over the model,
/// yellow, where the reference does.
#[test]
fn the_bones_show_as_lines_on_every_device() {
    let renders = render_everywhere(
        || {
            let mut w = p9_at(27.5, true, 2 * W, 2 * H);
            w.set_show_bones(true);
            w
        },
        2 * W,
        2 * H,
    );
    let yellow = |img: &image::RgbaImage| {
        img.pixels()
            .filter(|p| p[0] > 200 && p[1] > 170 && p[2] < 80)
            .count()
    };
    let reference = &renders[3].1;
    assert!(yellow(reference) > 20, "{} bone pixels", yellow(reference));
    for (name, img) in &renders {
        assert!(yellow(img) > 20, "{name}: {} bone pixels", yellow(img));
        let d = compare::images(img, reference, 2);
        // Lines a pixel or two wide: coverage may differ along them.
        assert!(
            d.beyond * 50 <= d.compared,
            "{name} against the reference: {d}"
        );
    }
}

/// The unlit tentacle is posed: its pixels at frame 27.5 are those the lit
/// tentacle covers there, not the bind pose's, on every device; each is
/// the material's colour, unshaded (the first cell of the combination
/// matrix: the unlit program had no skinned variant and drew the bind pose).
#[test]
fn an_unlit_skinned_model_is_posed_on_every_device() {
    let lit = render_everywhere(|| p9(27.5, true), W, H);
    let unlit = render_everywhere(|| p9_with(27.5, true, None), W, H);
    let unlit_bind = render_everywhere(|| p9_with(27.5, false, None), W, H);
    let coverage = |img: &image::RgbaImage| -> Vec<bool> {
        let clear = img.get_pixel(0, 0).0;
        img.pixels().map(|p| p.0 != clear).collect()
    };
    let apart = |a: &[bool], b: &[bool]| a.iter().zip(b).filter(|(x, y)| x != y).count();
    for i in 0..4 {
        let name = unlit[i].0;
        let (posed, shaded, bind) = (
            coverage(&unlit[i].1),
            coverage(&lit[i].1),
            coverage(&unlit_bind[i].1),
        );
        let covered = posed.iter().filter(|&&c| c).count();
        assert!(covered > 200, "{name}: the tentacle is not in view");
        // Rasterized from the same skinned triangles: the same pixels,
        // bar a rounding on a silhouette.
        let off = apart(&posed, &shaded);
        println!(
            "{name}: unlit posed against lit posed: {off} of {covered} pixels apart; against the bind pose: {}",
            apart(&posed, &bind)
        );
        assert!(
            off * 100 <= covered,
            "{name}: the unlit tentacle covers other pixels than the lit one ({off} of {covered})"
        );
        assert!(
            apart(&posed, &bind) > 100,
            "{name}: the unlit tentacle is in its bind pose"
        );
        // Unlit: one colour where the lit one is shaded.
        let colors: std::collections::HashSet<[u8; 4]> = unlit[i]
            .1
            .pixels()
            .zip(&posed)
            .filter(|&(_, &c)| c)
            .map(|(p, _)| p.0)
            .collect();
        assert!(
            colors.len() <= 4,
            "{name}: {} colours on an unlit tentacle",
            colors.len()
        );
    }
}

/// A posed skinned model given a program with no skinned variant is
/// refused, the error naming the model and the program, on the reference
/// and the recorder alike (the frame refuses it, not a device).
#[test]
fn a_skinned_model_under_a_program_that_cannot_skin_is_refused() {
    let mut world = p9_with(27.5, true, Some(farol_core::Builtin::DepthView));
    let name = world
        .entities()
        .find(|(_, e)| e.as_model().is_some())
        .unwrap()
        .1
        .name
        .clone();
    let mut reference = farol_reference::ReferenceRenderer::new(W, H);
    let e = world.draw(&mut reference).unwrap_err().to_string();
    println!("{e}");
    assert!(e.contains(&format!("model `{name}`")), "{e}");
    assert!(e.contains("program `depth-view` cannot skin"), "{e}");
    // Unposed (frame kept, skeleton gone) it draws.
    let mut world = p9_with(27.5, false, Some(farol_core::Builtin::DepthView));
    world.draw(&mut reference).unwrap();
}

/// A user's program that does not skin: every vertex where its position
/// puts it, white.
static FLAT: farol_core::ProgramInterface = farol_core::ProgramInterface::new(
    "flat",
    &[farol_core::uniforms::UniformId::MVP],
    false,
    &[],
    &[farol_core::Attribute::Position],
    true,
);

/// The program in its three forms: white.
fn flat_program() -> farol_conformance::devices::UserProgram {
    farol_conformance::devices::flat_program(&FLAT, [1.0; 4], || {
        Box::new(farol_conformance::devices::Flat {
            interface: &FLAT,
            color: farol_core::glam::Vec4::ONE,
        })
    })
}

/// [`p9`] with every part of the tentacle drawn by the user's program
/// registered as `handle`.
fn p9_shaded(frame: f32, skinned: bool, handle: farol_core::ShaderHandle) -> World {
    p9_materials(frame, skinned, |m| m.set_shader(Some(handle)))
}

/// A posed skinned model given a user's program that does not skin is
/// refused on every device, the error naming the model and the program
/// (the frame asks the device for the program's interface); unposed it
/// draws, and a user's program that skins draws it posed.
#[test]
fn a_skinned_model_under_a_users_program_that_cannot_skin_is_refused_everywhere() {
    let name = p9(0.0, true)
        .entities()
        .find(|(_, e)| e.as_model().is_some())
        .unwrap()
        .1
        .name
        .clone();
    let mut devices = farol_conformance::devices::Devices::with_program(W, H, &flat_program());
    let handle = devices.handle();
    for (device, e) in devices.refusals(|| p9_shaded(27.5, true, handle)) {
        assert!(e.contains(&format!("model `{name}`")), "{device}: {e}");
        assert!(e.contains("program `flat` cannot skin"), "{device}: {e}");
    }
    // Unposed (the skeleton gone) it draws, white where the tentacle is.
    for (device, img) in devices.render(|| p9_shaded(27.5, false, handle)) {
        let white = img.pixels().filter(|p| p.0 == [255; 4]).count();
        assert!(white > 100, "{device}: {white} white pixels");
    }
    // A user's program that skins (each vertex by its first bone's matrix)
    // draws it posed: at frame 27.5 not where it is at frame 0, the bind
    // pose.
    let mut devices =
        farol_conformance::devices::Devices::with_program(W, H, &crate::uniform_arrays::PROGRAM);
    let handle = devices.handle();
    let posed = devices.render(|| p9_shaded(27.5, true, handle));
    let bind = devices.render(|| p9_shaded(0.0, true, handle));
    let white = |i: &image::RgbaImage| i.pixels().filter(|p| p.0 == [255; 4]).count();
    for ((device, a), (_, b)) in posed.iter().zip(&bind) {
        assert!(
            white(a) > 100 && white(b) > 100,
            "{device}: {} and {} white",
            white(a),
            white(b)
        );
        let apart = a.pixels().zip(b.pixels()).filter(|(x, y)| x != y).count();
        assert!(
            apart > 100,
            "{device}: {apart} pixels apart from the bind pose"
        );
    }
}
