//! The overhead ratios mean something only if the bare programs do the same
//! work as farol: same mesh, shader, uniforms and pipeline state. They must
//! therefore draw the same pixels — on the Practice-5 frame and on the
//! draw-bound scene — and, since an opaque untextured model shows no
//! difference of blending, sampling or binding, leave the same GL state and
//! make their wgpu pipelines and samplers with the same descriptors.

use farol_bench::bare::{BareGl, BareWgpu, GlState};
use farol_bench::{Backend, FrameRunner, Headless, bare, draw_bound, practice5};
use farol_core::World;

const SIZE: (u32, u32) = (160, 120);

fn same_pixels(what: &str, ours: &image::RgbaImage, theirs: &image::RgbaImage) {
    let lit = ours.pixels().filter(|p| p.0[..3] != [0, 0, 0]).count();
    assert!(
        lit > 1000,
        "{what}: only {lit} lit pixels; the scene is not in view"
    );
    let mut differing = 0;
    let mut worst = 0;
    for (a, b) in ours.pixels().zip(theirs.pixels()) {
        let d =
            a.0.iter()
                .zip(b.0)
                .map(|(x, y)| x.abs_diff(y))
                .max()
                .unwrap_or(0);
        differing += usize::from(d > 0);
        worst = worst.max(d);
    }
    assert!(
        worst <= 1 && differing * 1000 <= lit,
        "{what}: farol and the bare program differ in {differing} of {lit} lit pixels (worst {worst}/255)"
    );
}

/// A scene by name, and how to make its world.
type Scene = (&'static str, fn() -> World);

fn worlds() -> Vec<Scene> {
    vec![
        ("practice5", || {
            practice5(SIZE.0, SIZE.1).expect("the Practice-5 scene loads")
        }),
        ("draw-bound", || draw_bound(400)),
    ]
}

#[test]
fn bare_programs_draw_farols_frame() {
    for backend in Backend::GPUS {
        for (name, make) in worlds() {
            let mut world = make();
            let cam = world
                .get(world.cameras()[0])
                .and_then(|e| e.as_camera())
                .copied();
            let (w, h) = cam.map_or(SIZE, |c| (c.viewport.width, c.viewport.height));
            let mut farol = Headless::new(backend, w, h).expect("farol starts");
            farol.frame(&mut world).expect("farol draws");
            let ours = farol.read().expect("farol reads back");
            let mut baseline = bare::for_backend(backend, &world).expect("the bare program starts");
            baseline.frame(&mut world).expect("the bare program draws");
            let theirs = baseline.read().expect("the bare program reads back");
            same_pixels(&format!("{} {name}", backend.label()), &ours, &theirs);
        }
    }
}

#[test]
fn bare_gl_leaves_farols_gl_state() {
    for (name, make) in worlds() {
        let mut world = make();
        let mut farol = farol_gl::OffscreenRenderer::new(SIZE.0, SIZE.1).expect("farol starts");
        farol.draw(&mut world).expect("farol draws");
        farol.context.make_current().expect("current");
        let ours = GlState::query(&farol.context.gl);
        let mut baseline = BareGl::new(&world).expect("the bare program starts");
        baseline.frame(&mut world).expect("the bare program draws");
        let theirs = baseline.state().expect("the state reads");
        assert!(
            ours.blend && ours.depth.0 && ours.cull.0,
            "{name}: {ours:?}"
        );
        assert_eq!(
            ours, theirs,
            "{name}: farol's GL state, then the bare program's"
        );
    }
}

#[test]
fn bare_wgpu_makes_farols_pipeline_and_sampler() {
    for choice in [
        farol_wgpu::BackendChoice::Vulkan,
        farol_wgpu::BackendChoice::Gl,
    ] {
        let mut world = practice5(SIZE.0, SIZE.1).expect("the Practice-5 scene loads");
        let mut farol =
            farol_wgpu::OffscreenRenderer::new(choice, SIZE.0, SIZE.1).expect("farol starts");
        farol.draw(&mut world).expect("farol draws");
        let baseline = BareWgpu::new(&world, choice).expect("the bare program starts");
        let ours = farol.renderer.pipeline_states();
        assert_eq!(
            ours.len(),
            1,
            "{choice:?}: one pipeline for the bunny's material"
        );
        assert_eq!(&ours[0], baseline.pipeline_states(), "{choice:?}");
        assert_eq!(
            &farol_wgpu::WgpuRenderer::sampler_descriptor(),
            baseline.sampler_descriptor(),
            "{choice:?}"
        );
    }
}

#[test]
fn the_seeds_program_draws_farols_frame_of_the_peers_scene() {
    // The seed's loop is the course's: farol's frame of the same lights is
    // the same image, on the course's path (8 lights) and past it (40, the
    // light buffer).
    for n in [8, 40] {
        let (w, h) = SIZE;
        let mut world = farol_bench::peers_scene(w, h, n).expect("the peers' scene");
        let mut farol = Headless::new(Backend::Gl, w, h).expect("farol starts");
        farol.frame(&mut world).expect("a farol frame");
        let ours = farol.read().expect("farol's pixels");
        let mut seed = farol_bench::seed::SeedGl::new(&world).expect("the seed's program");
        seed.frame(&mut world).expect("a seed frame");
        let theirs = seed.read().expect("the seed's pixels");
        same_pixels(&format!("{n} lights"), &ours, &theirs);
    }
}
