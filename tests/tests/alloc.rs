//! A steady-state frame of the demo scene performs zero heap allocations in
//! core (`World::update` + `World::draw` + `Material::prepare`) and in each
//! backend's draw path: the GL renderer's whole frame, and the wgpu renderer's
//! recording of the frame (its submission, inside wgpu, is measured and
//! printed, not asserted: those allocations are wgpu-core's own). Every
//! path is measured with a streamed buffer rewritten every frame too, and
//! on Practice 6's scene, whose two emitters stream their particles, and on
//! Practice 8's, whose frames begin with a shadow pass, and Practice 9's,
//! whose model is posed every frame.
//!
//! Counted by a global allocator that counts only on the measuring thread.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::Path;

use farol_core::World;

struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator; the counters are plain thread-locals.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(Cell::get) {
            COUNT.with(|c| c.set(c.get() + 1));
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.with(Cell::get) {
            COUNT.with(|c| c.set(c.get() + 1));
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Allocations made by `f` on this thread.
fn allocations(f: impl FnOnce()) -> usize {
    COUNT.with(|c| c.set(0));
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    COUNT.with(Cell::get)
}

fn demo_world() -> World {
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes/practice5.toml");
    let mut file = farol_scene::SceneFile::load(&scene).unwrap();
    file.render.size = [160, 120];
    file.build(&scene, 0.0).unwrap().world
}

/// The demo scene and a streamed quad.
fn demo_world_with_stream() -> World {
    let mut world = demo_world();
    world.add(streamed_quad());
    world
}

/// A quad whose update hook rewrites its buffer in place every frame,
/// moving it: streamed geometry.
fn streamed_quad() -> farol_core::Entity {
    use farol_core::glam::{Vec2, Vec3};
    use farol_core::{Buffer, Entity, Material, Mesh, Vertex};
    let quad = |x: f32| {
        [(x, 0.0), (x + 0.3, 0.0), (x + 0.3, 0.3), (x, 0.3)]
            .map(|(x, y)| Vertex::new(Vec3::new(x, y, 0.5), Vec2::ZERO, Vec3::Z))
    };
    let mut mesh = Mesh::new();
    mesh.add_buffer(
        std::sync::Arc::new(Buffer::new(quad(0.0).to_vec(), vec![0, 1, 2, 0, 2, 3]).unwrap()),
        Material::new(),
    );
    let mut phase = 0.0_f32;
    Entity::model("stream", std::sync::Arc::new(mesh)).with_update(move |e, dt| {
        phase = (phase + dt) % 1.0;
        let Some(model) = e.as_model_mut() else {
            return;
        };
        let Some(mesh) = std::sync::Arc::get_mut(&mut model.mesh) else {
            return;
        };
        if let Some(buffer) = std::sync::Arc::get_mut(&mut mesh.parts[0].buffer) {
            buffer
                .rewrite(&quad(phase - 0.5), &[0, 1, 2, 0, 2, 3])
                .unwrap();
        }
    })
}

const WARM_UP: usize = 3;
const MEASURED: usize = 20;
/// The frames' time step.
const DT: f32 = 1.0 / 30.0;

/// Allocations over `MEASURED` frames (each `world.update`, then `frame`),
/// after `WARM_UP` frames that are not counted.
fn steady(world: &mut World, mut frame: impl FnMut(&mut World)) -> usize {
    for _ in 0..WARM_UP {
        world.update(DT);
        frame(world);
    }
    allocations(|| {
        for _ in 0..MEASURED {
            world.update(DT);
            frame(world);
        }
    })
}

/// wgpu's share, as [`steady`] counts it: `WARM_UP` whole frames, then per
/// frame the recording (the update and `World::draw` into the renderer) and,
/// apart, wgpu's own encoding and submission. Returns (recording, submission).
fn wgpu_steady(
    wgpu: &mut farol_wgpu::WgpuRenderer,
    target: &farol_wgpu::OffscreenTarget,
    world: &mut World,
) -> (usize, usize) {
    for _ in 0..WARM_UP {
        world.update(DT);
        wgpu.render(world, target).unwrap();
    }
    let format = wgpu::TextureFormat::Rgba8Unorm;
    let (mut record, mut submit) = (0, 0);
    for _ in 0..MEASURED {
        record += allocations(|| {
            world.update(DT);
            wgpu.record(world, format).unwrap();
        });
        let (color, depth) = target.views();
        submit += allocations(|| wgpu.submit(color, depth));
    }
    (record, submit)
}

#[test]
fn steady_state_frames_do_not_allocate() {
    // Core: update + draw + prepare into a shader that keeps nothing.
    let mut null = farol_bench::NullRenderer::default();
    let core = steady(&mut demo_world_with_stream(), |w| {
        w.draw(&mut null).unwrap();
    });

    // GL: the renderer's whole frame (uniforms, state, draw calls, error check).
    let ctx = farol_gl::HeadlessGl::new().unwrap();
    let mut gl = farol_gl::GlRenderer::new(ctx.gl.clone()).unwrap();
    gl.watch_resets(ctx.reset_watch());
    assert!(
        ctx.reset_watch().is_active(),
        "llvmpipe gives a robust context"
    );
    let target = farol_gl::OffscreenTarget::new(ctx.gl.clone(), 160, 120).unwrap();
    let gl_frame = steady(&mut demo_world(), |w| gl.render(w, &target).unwrap());
    // With the stream: each frame rewrites its two GL buffers with
    // glBufferSubData, in storage made for streaming (DYNAMIC_DRAW, sized
    // for the buffer's reserve). (When the first upload made STATIC_DRAW
    // storage of the exact size, this counted 43 over 20 frames.)
    let gl_stream = steady(&mut demo_world_with_stream(), |w| {
        gl.render(w, &target).unwrap();
    });

    // wgpu: recording the frame (World::draw into the renderer); then, measured
    // apart, wgpu's own encoding and submission.
    let gpu = farol_wgpu::Gpu::headless(farol_wgpu::BackendChoice::Vulkan).unwrap();
    let mut wgpu = farol_wgpu::WgpuRenderer::new(&gpu).unwrap();
    let target = farol_wgpu::OffscreenTarget::new(&gpu, 160, 120);
    let mut world = demo_world_with_stream();
    let (wgpu_record, wgpu_submit) = wgpu_steady(&mut wgpu, &target, &mut world);
    println!(
        "allocations over {MEASURED} steady-state frames: core {core}, gl {gl_frame} \
         (with the stream: {gl_stream}), wgpu recording {wgpu_record}, \
         wgpu submission (inside wgpu) {wgpu_submit}"
    );
    let generation = |w: &World| {
        w.entities()
            .filter_map(|(_, e)| e.as_model())
            .map(|m| m.mesh.parts[0].buffer.generation())
            .max()
    };
    assert_eq!(
        generation(&world),
        Some((WARM_UP + MEASURED) as u64),
        "the stream was rewritten every frame"
    );
    assert_eq!(core, 0, "core allocates per frame");
    assert_eq!(gl_frame, 0, "the GL draw path allocates per frame");
    assert_eq!(
        gl_stream, 0,
        "rewriting a stream's GL buffers allocates per frame"
    );
    assert_eq!(wgpu_record, 0, "the wgpu draw path allocates per frame");
}

/// A practice's scene at 160 × 120 and `time` seconds, `edit`ed first.
fn practice_world(scene: &str, time: f32, edit: impl FnOnce(&mut farol_scene::SceneFile)) -> World {
    let scene = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../practices")
        .join(scene);
    let mut file = farol_scene::SceneFile::load(&scene).unwrap();
    file.render.size = [160, 120];
    edit(&mut file);
    file.build(&scene, time).unwrap().world
}

/// Allocations over [`MEASURED`] steady frames of worlds `make` builds, one
/// a renderer: in core (`World::draw` into a null renderer), in the wgpu
/// recording and in GL's whole frame; with the core and GL worlds after.
struct Steady {
    core: usize,
    wgpu_record: usize,
    gl: usize,
    core_world: World,
    gl_world: World,
}

impl Steady {
    /// Prints the counts for `scene` and asserts each is 0 (`what`: the
    /// frame's kind, for the messages).
    fn assert_none(&self, scene: &str, what: &str) {
        println!(
            "allocations over {MEASURED} frames of {scene}: core {}, wgpu recording {}, gl {}",
            self.core, self.wgpu_record, self.gl
        );
        assert_eq!(self.core, 0, "core allocates per {what} frame");
        assert_eq!(
            self.wgpu_record, 0,
            "the wgpu draw path allocates per {what} frame"
        );
        assert_eq!(self.gl, 0, "the GL draw path allocates per {what} frame");
    }
}

fn steady_everywhere(make: impl Fn() -> World) -> Steady {
    let mut core_world = make();
    let mut null = farol_bench::NullRenderer::default();
    let core = steady(&mut core_world, |w| w.draw(&mut null).unwrap());

    let gpu = farol_wgpu::Gpu::headless(farol_wgpu::BackendChoice::Vulkan).unwrap();
    let mut wgpu = farol_wgpu::WgpuRenderer::new(&gpu).unwrap();
    let target = farol_wgpu::OffscreenTarget::new(&gpu, 160, 120);
    let (wgpu_record, _) = wgpu_steady(&mut wgpu, &target, &mut make());

    let ctx = farol_gl::HeadlessGl::new().unwrap();
    let mut gl = farol_gl::GlRenderer::new(ctx.gl.clone()).unwrap();
    let target = farol_gl::OffscreenTarget::new(ctx.gl.clone(), 160, 120).unwrap();
    let mut gl_world = make();
    let gl_frame = steady(&mut gl_world, |w| gl.render(w, &target).unwrap());
    Steady {
        core,
        wgpu_record,
        gl: gl_frame,
        core_world,
        gl_world,
    }
}

/// Practice 6's scene: the column and its two emitters, their particles
/// pooled and streamed into one buffer each; two seconds in, smoke and
/// flame going, particles dying and being made.
#[test]
fn steady_particle_frames_do_not_allocate() {
    let live = |w: &World| -> usize {
        w.entities()
            .filter_map(|(_, e)| e.as_emitter())
            .map(|e| e.particles().len())
            .sum()
    };
    let s = steady_everywhere(|| practice_world("p6/p6.toml", 2.0, |_| {}));
    assert!(
        live(&s.core_world) > 10,
        "{} particles",
        live(&s.core_world)
    );
    s.assert_none(
        &format!("p6 ({} live particles at the end)", live(&s.gl_world)),
        "particle",
    );
}

/// Practice 8's scene: a shadow pass into the depth map, then the camera
/// pass reading it, the sun turning every frame.
#[test]
fn steady_shadow_frames_do_not_allocate() {
    let s = steady_everywhere(|| {
        practice_world("p8/p8.toml", 2.0, |f| f.world.shadow_map_size = Some(256))
    });
    assert!(s.core_world.shadow_map().is_some(), "the shadow pass ran");
    s.assert_none("p8 (a shadow pass each)", "shadow");
}

/// Practice 9's scene: the tentacle playing, its bones posed every frame.
#[test]
fn steady_skinned_frames_do_not_allocate() {
    let s = steady_everywhere(|| practice_world("p9/p9.toml", 1.0, |_| {}));
    s.assert_none("p9 (five bones posed each)", "skinned");
}

#[test]
fn steady_frames_at_1024_lights_do_not_allocate() {
    let s = steady_everywhere(|| farol_bench::many_lights(1024, 160, 120, 1.0, "").unwrap());
    s.assert_none(
        "1,024 ranged lights (a cluster grid built each)",
        "many-lights",
    );
}

/// The lab's panel, hidden: a frame records its time and builds nothing,
/// so a steady frame with the panel hidden still allocates nothing.
#[test]
fn a_hidden_lab_panel_allocates_nothing() {
    let mut world = demo_world();
    let mut lab = farol_lab::Lab::new();
    let ctx = egui::Context::default();
    let mut counted = None;
    let mut out = ctx.run_ui(egui::RawInput::default(), |ui| {
        // Warm: the first call may size what it keeps.
        lab.record_frame(1.0);
        assert!(lab.ui(ui, &mut world).is_empty());
        counted = Some(allocations(|| {
            for i in 0..(2 * farol_lab::FRAME_HISTORY) {
                lab.record_frame(i as f32);
                assert!(lab.ui(ui, &mut world).is_empty());
            }
        }));
    });
    out.textures_delta.clear();
    let n = counted.unwrap();
    println!(
        "allocations over {} hidden panel frames: {n}",
        2 * farol_lab::FRAME_HISTORY
    );
    assert_eq!(n, 0, "a hidden panel allocates");
    assert_eq!(lab.frame_times().len(), farol_lab::FRAME_HISTORY);
}

/// The lab's panel, shown: a frame with nothing new for it reads the
/// world's shown values and compares them with the last panel's
/// ([`farol_lab::Lab::stale`]), allocating nothing, and so does one whose
/// shown values changed (the demo's light orbiting), once the panel's
/// vectors have their lengths.
#[test]
fn a_shown_lab_panels_stale_check_allocates_nothing() {
    let mut world = demo_world();
    let mut lab = farol_lab::Lab::new();
    lab.set_visible(true);
    let ctx = egui::Context::default();
    let mut out = ctx.run_ui(egui::RawInput::default(), |ui| {
        lab.ui(ui, &mut world);
    });
    out.textures_delta.clear();
    assert!(!lab.stale(&world), "the panel just built is stale");
    let still = allocations(|| {
        for _ in 0..100 {
            assert!(!lab.stale(&world));
        }
    });
    let mut moved = 0;
    let moving = allocations(|| {
        for _ in 0..100 {
            world.update(0.02);
            moved += usize::from(lab.stale(&world));
        }
    });
    println!("allocations over 100 still and 100 moving stale checks: {still}, {moving}");
    assert_eq!(still, 0, "a still panel's check allocates");
    assert_eq!(moving, 0, "a moving world's check allocates");
    assert_eq!(
        moved, 100,
        "the orbiting light did not make the panel stale"
    );
}
