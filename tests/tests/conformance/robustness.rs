//! Hostile assets and resource limits: textures that are not images, truncated,
//! decompression bombs or empty; a model whose only fault is its texture; a
//! mesh larger than the device allows; a destroyed device; a lost GL context;
//! and GPU objects
//! freed when their meshes go (1,000 load/draw/drop cycles per backend).

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::path::{Path, PathBuf};
use std::sync::Arc;

use farol_conformance::compare::images;
use farol_conformance::scenes;
use farol_core::glam::{Vec2, Vec3, Vec4};
use farol_core::lighting::to_rgba8;
use farol_core::texture::load_image;
use farol_core::{Buffer, Vertex};

fn dir() -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("robustness");
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 == 1 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

/// A PNG that is only a header declaring `w × h` pixels, then its end.
fn png_header_only(w: u32, h: u32) -> Vec<u8> {
    let mut out = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut chunk = |kind: &[u8], data: &[u8]| {
        out.extend((data.len() as u32).to_be_bytes());
        let mut body = kind.to_vec();
        body.extend(data);
        out.extend(&body);
        out.extend(crc32(&body).to_be_bytes());
    };
    let mut ihdr = Vec::new();
    ihdr.extend(w.to_be_bytes());
    ihdr.extend(h.to_be_bytes());
    ihdr.extend([8, 6, 0, 0, 0]);
    chunk(b"IHDR", &ihdr);
    chunk(b"IEND", &[]);
    out
}

#[test]
fn hostile_textures_are_typed_errors_naming_the_file() {
    let d = dir();
    let good = scenes::checker_texture(&d);
    let bytes = std::fs::read(&good).unwrap();
    let cases: [(&str, Vec<u8>, &str); 4] = [
        ("not-an-image.png", b"hello, I am text".to_vec(), "decode"),
        ("truncated.png", bytes[..bytes.len() / 2].to_vec(), "decode"),
        ("bomb.png", png_header_only(100_000, 100_000), "limit"),
        ("empty.png", png_header_only(0, 0), "decode"),
    ];
    for (name, data, reason) in cases {
        let path = d.join(name);
        std::fs::write(&path, data).unwrap();
        let e = load_image(&path).unwrap_err();
        assert_eq!(e.path, path);
        assert!(e.reason.to_lowercase().contains(reason), "{name}: {e}");
        assert!(e.to_string().contains(name), "{e}");
    }
    // 20k × 20k pixels is over the side limit even if it fitted the byte limit.
    let wide = d.join("wide.png");
    std::fs::write(&wide, png_header_only(20_000, 4)).unwrap();
    assert!(
        load_image(&wide)
            .unwrap_err()
            .reason
            .to_lowercase()
            .contains("limit")
    );
}

/// A model whose only fault is its texture still loads and draws: untextured
/// (the material colour), with one warning, on every backend.
#[test]
fn a_model_with_a_broken_texture_draws_untextured_everywhere() {
    let missing = dir().join("no-such-texture.png");
    let make = || {
        let mut s = scenes::textured_quad(&missing, false);
        s.name = "broken-texture";
        s
    };
    let want = to_rgba8(Vec4::new(1.0, 0.8, 0.6, 1.0));
    let mut renders = Vec::new();
    {
        let mut gl = farol_gl::OffscreenRenderer::new(scenes::SIZE, scenes::SIZE).unwrap();
        let mut s = make();
        // Preparing reports it, as an error naming the file …
        let mesh = s
            .world
            .entities()
            .find_map(|(_, e)| e.as_model().map(|m| m.mesh.clone()))
            .unwrap();
        assert!(
            gl.renderer
                .upload(&*mesh)
                .unwrap_err()
                .to_string()
                .contains("no-such-texture.png")
        );
        // … drawing goes on without it.
        gl.draw(&mut s.world).unwrap();
        renders.push(("gl", gl.render(&mut s.world).unwrap()));
    }
    for choice in [
        farol_wgpu::BackendChoice::Vulkan,
        farol_wgpu::BackendChoice::Gl,
    ] {
        let mut wg =
            farol_wgpu::OffscreenRenderer::new(choice, scenes::SIZE, scenes::SIZE).unwrap();
        renders.push(("wgpu", wg.render(&mut make().world).unwrap()));
        assert!(wg.gpu.take_errors().is_empty());
    }
    let mut reference = farol_reference::ReferenceRenderer::new(scenes::SIZE, scenes::SIZE);
    renders.push(("reference", reference.render(&mut make().world).unwrap()));
    for (name, img) in &renders {
        assert_eq!(
            img.get_pixel(scenes::SIZE / 2, scenes::SIZE / 2).0,
            want,
            "{name}"
        );
        let d = images(img, &renders[0].1, 2);
        assert!(d.beyond * 1000 <= d.compared, "{name} vs gl: {d}");
    }
}

#[test]
fn a_mesh_larger_than_the_device_allows_is_an_error() {
    let gpu = farol_wgpu::Gpu::headless(farol_wgpu::BackendChoice::Vulkan).unwrap();
    let limit = gpu.device.limits().max_buffer_size;
    let count = (limit / size_of::<Vertex>() as u64 + 1) as usize;
    let buffer = Buffer::new(
        vec![Vertex::new(Vec3::ZERO, Vec2::ZERO, Vec3::Z); count],
        vec![0, 1, 2],
    )
    .unwrap();
    let mut mesh = farol_core::Mesh::new();
    mesh.add_buffer(Arc::new(buffer), farol_core::Material::new());
    let mut r = farol_wgpu::WgpuRenderer::new(&gpu).unwrap();
    let e = r.upload(&mesh).unwrap_err();
    assert!(e.to_string().contains("exceeds this device's limit"), "{e}");
    assert!(gpu.take_errors().is_empty());
}

#[test]
fn a_destroyed_device_gives_a_clear_error_not_a_crash() {
    let gpu = farol_wgpu::Gpu::headless(farol_wgpu::BackendChoice::Vulkan).unwrap();
    let mut r = farol_wgpu::WgpuRenderer::new(&gpu).unwrap();
    let t = farol_wgpu::OffscreenTarget::new(&gpu, 32, 32);
    gpu.device.destroy();
    let mut s = scenes::zero_lights();
    let rendered = r
        .render(&mut s.world, &t)
        .and_then(|()| t.read(&gpu).map(|_| ()));
    let e = rendered
        .err()
        .or_else(|| gpu.check().err())
        .expect("an error after the device is gone");
    println!("after destroy: {e}");
}

#[test]
fn textures_go_with_the_last_mesh_that_draws_them() {
    let d = dir().join("textures-go");
    std::fs::create_dir_all(&d).unwrap();
    let a = scenes::checker_texture(&d);
    let b = d.join("other.png");
    std::fs::copy(&a, &b).unwrap();
    let quad = |t: &Path| Arc::new(scenes::quad_mesh(Some(t.to_path_buf()), Vec4::ONE));
    let mut both = BothBackends::new();

    let mut world = scenes::zero_lights();
    remove_models(&mut world.world);
    let w = &mut world.world;
    let ids = [quad(&a), quad(&a), quad(&b)].map(|m| w.add(farol_core::Entity::model("quad", m)));
    let mut counts = Vec::new();
    let mut frame = |w: &mut farol_core::World| {
        both.render(w);
        let c = (
            both.gl.renderer.gpu_texture_count(),
            both.wg.renderer.gpu_texture_count(),
        );
        counts.push(c);
        c
    };
    assert_eq!(frame(w), (2, 2), "two images, loaded once each");
    w.remove(ids[2]);
    assert_eq!(frame(w), (1, 1), "the second image went with its only mesh");
    w.remove(ids[0]);
    assert_eq!(
        frame(w),
        (1, 1),
        "the first is still drawn by the other quad"
    );
    w.remove(ids[1]);
    assert_eq!(frame(w), (0, 0), "and goes with it");
    println!("textures held (GL, wgpu) frame by frame: {counts:?}");
    assert!(both.gl.context.debug.problems().is_empty());
    assert!(both.wg.gpu.take_errors().is_empty());
}

/// The stand-in `glGetGraphicsResetStatus` of the context-loss test.
static SIMULATED_STATUS: std::sync::atomic::AtomicU32 =
    std::sync::atomic::AtomicU32::new(glow::NO_ERROR);

extern "system" fn simulated_reset_status() -> u32 {
    SIMULATED_STATUS.load(std::sync::atomic::Ordering::SeqCst)
}

#[test]
fn a_lost_gl_context_gives_a_clear_error_not_a_crash() {
    use farol_gl::{GlError, ResetCause, ResetWatch};
    use glow::HasContext;
    // The real context is robust and loses itself on a reset, and is not lost.
    let ctx = farol_gl::HeadlessGl::new().unwrap();
    assert!(
        ctx.reset_watch().is_active(),
        "no robust context on {}",
        ctx.renderer()
    );
    // SAFETY: a plain query on the current context.
    let strategy = unsafe { ctx.gl.get_parameter_i32(glow::RESET_NOTIFICATION_STRATEGY) };
    assert_eq!(strategy as u32, glow::LOSE_CONTEXT_ON_RESET);
    ctx.reset_watch().check().unwrap();

    // llvmpipe cannot be made to reset, so a stand-in status reports one.
    let mut r = farol_gl::GlRenderer::new(ctx.gl.clone()).unwrap();
    r.watch_resets(ResetWatch::from_status_fn(simulated_reset_status));
    let t = farol_gl::OffscreenTarget::new(ctx.gl.clone(), 32, 32).unwrap();
    let mut s = scenes::zero_lights();
    r.render(&mut s.world, &t).unwrap();
    for (status, cause) in [
        (glow::GUILTY_CONTEXT_RESET, ResetCause::Guilty),
        (glow::INNOCENT_CONTEXT_RESET, ResetCause::Innocent),
        (glow::UNKNOWN_CONTEXT_RESET, ResetCause::Unknown),
    ] {
        SIMULATED_STATUS.store(status, std::sync::atomic::Ordering::SeqCst);
        let e = r.render(&mut s.world, &t).unwrap_err();
        assert!(matches!(e, GlError::ContextLost(c) if c == cause), "{e}");
        assert!(e.to_string().contains("OpenGL context was lost"), "{e}");
        println!("{e}");
    }
}

/// A GL and a wgpu (Vulkan) renderer with 32 × 32 targets.
struct BothBackends {
    gl: farol_gl::OffscreenRenderer,
    wg: farol_wgpu::OffscreenRenderer,
}

impl BothBackends {
    fn new() -> Self {
        Self {
            gl: farol_gl::OffscreenRenderer::new(32, 32).unwrap(),
            wg: farol_wgpu::OffscreenRenderer::new(farol_wgpu::BackendChoice::Vulkan, 32, 32)
                .unwrap(),
        }
    }

    /// Draws `world` with both.
    fn render(&mut self, world: &mut farol_core::World) {
        self.gl.draw(world).unwrap();
        self.wg.draw(world).unwrap();
    }
}

/// Empties a scene of its models (its camera stays).
fn remove_models(world: &mut farol_core::World) {
    let models: Vec<_> = world
        .entities()
        .filter(|(_, e)| e.as_model().is_some())
        .map(|(id, _)| id)
        .collect();
    for id in models {
        world.remove(id);
    }
}

/// Resident memory in bytes, from /proc.
fn rss() -> u64 {
    let statm = std::fs::read_to_string("/proc/self/statm").unwrap();
    statm
        .split_whitespace()
        .nth(1)
        .unwrap()
        .parse::<u64>()
        .unwrap()
        * 4096
}

#[test]
fn a_thousand_load_draw_drop_cycles_leave_memory_flat() {
    // Resident memory is the whole process's: the other tests of this file,
    // run on parallel threads, would count in it. Measured alone in a child.
    run_alone("memory_cycles_alone", &[]);
}

#[test]
#[ignore = "run alone by a_thousand_load_draw_drop_cycles_leave_memory_flat"]
fn memory_cycles_alone() {
    assert_eq!(
        std::env::var(ALONE).as_deref(),
        Ok("1"),
        "run through a_thousand_load_draw_drop_cycles_leave_memory_flat"
    );
    let sphere_text = std::fs::read_to_string(
        farol_conformance::fixtures::scenes_dir().join("meshes/sphere.msh.xml"),
    )
    .unwrap();
    let mut world = scenes::zero_lights();
    remove_models(&mut world.world);
    let load = || {
        Arc::new(
            farol_mesh_xml::parse_document(&sphere_text, Path::new("s.msh.xml"))
                .unwrap()
                .to_mesh(Path::new("")),
        )
    };

    let mut both = BothBackends::new();

    let mut cycle = |w: &mut farol_core::World| {
        let id = w.add(farol_core::Entity::model("sphere", load()));
        both.render(w);
        w.remove(id);
    };
    for _ in 0..100 {
        cycle(&mut world.world);
    }
    let after_100 = rss();
    for _ in 100..1000 {
        cycle(&mut world.world);
    }
    // One more frame frees the last mesh's GPU copies.
    both.render(&mut world.world);
    let BothBackends { gl, wg } = both;
    wg.finish().unwrap();
    let after_1000 = rss();
    let growth = after_1000.saturating_sub(after_100);
    println!(
        "resident memory: {} MiB after 100 cycles, {} MiB after 1000 (+{} KiB)",
        after_100 >> 20,
        after_1000 >> 20,
        growth >> 10
    );
    assert_eq!(
        gl.renderer.gpu_buffer_count(),
        0,
        "GL buffers of dropped meshes are freed"
    );
    assert_eq!(
        wg.renderer.gpu_buffer_count(),
        0,
        "wgpu buffers of dropped meshes are freed"
    );
    // 900 meshes of 925 vertices would be ~30 MiB if kept; allow 8 MiB of allocator noise.
    assert!(
        growth < 8 << 20,
        "resident memory grew by {} KiB over 900 cycles",
        growth >> 10
    );
    // Every GL buffer the cycles made is deleted: of all the names handed out,
    // none is still a live object. (By default Mesa does not hand freed names
    // out again, so the names keep counting up; `gl_object_names_are_recycled`
    // turns reuse on and shows them recycled.)
    use glow::HasContext;
    // SAFETY: plain queries and object creation on the current context.
    let (highest, live_buffers) = unsafe {
        let probe = gl.context.gl.create_buffer().unwrap();
        let highest = probe.0.get();
        gl.context.gl.delete_buffer(probe);
        let live = |f: &dyn Fn(std::num::NonZeroU32) -> bool| {
            (1..highest)
                .filter_map(std::num::NonZeroU32::new)
                .filter(|&n| f(n))
                .count()
        };
        (
            highest,
            live(&|n| gl.context.gl.is_buffer(glow::NativeBuffer(n))),
        )
    };
    println!("GL: {highest} buffer names handed out, {live_buffers} buffers still alive");
    assert!(highest > 1000, "the cycles did upload: {highest}");
    assert_eq!(live_buffers, 0, "GL buffers of dropped meshes are deleted");
    assert!(wg.gpu.take_errors().is_empty());
}

/// Mesa's driconf switch that makes freed GL names be handed out again.
const NAME_REUSE: &str = "force_gl_names_reuse";

#[test]
fn gl_object_names_are_recycled() {
    // The switch must be set before the driver loads, hence a child process
    // running the ignored test below.
    run_alone("gl_names_with_reuse", &[(NAME_REUSE, "true")]);
}

/// Set in a child process that [`run_alone`] starts.
const ALONE: &str = "FAROL_TEST_ALONE";

/// Runs the ignored test `name` of this file in a child process of its own,
/// with `env` added, and fails if it fails or did not run.
fn run_alone(name: &str, env: &[(&str, &str)]) {
    // The test's path in the binary: this module's, less the crate's name.
    let path = match module_path!().split_once("::") {
        Some((_, module)) => format!("{module}::{name}"),
        None => name.to_owned(),
    };
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args(["--exact", &path, "--ignored", "--nocapture"])
        .env(ALONE, "1")
        .envs(env.iter().copied())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}");
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("1 passed"),
        "the child test {name} did not run: {stdout}"
    );
}

#[test]
#[ignore = "run by gl_object_names_are_recycled, with Mesa's force_gl_names_reuse set"]
fn gl_names_with_reuse() {
    use glow::HasContext;
    assert_eq!(
        std::env::var(NAME_REUSE).as_deref(),
        Ok("true"),
        "run through gl_object_names_are_recycled"
    );
    let texture = scenes::checker_texture(&dir());
    let quad = || {
        Arc::new(scenes::quad_mesh(
            Some(texture.clone()),
            Vec4::new(1.0, 1.0, 1.0, 1.0),
        ))
    };
    let mut world = scenes::zero_lights();
    remove_models(&mut world.world);
    let w = &mut world.world;

    let ctx = farol_gl::HeadlessGl::new().unwrap();
    let gl = ctx.gl.clone();
    // The next free name of each kind: made and deleted at once.
    // SAFETY: object creation and deletion on the current context.
    let next_names = || unsafe {
        let b = gl.create_buffer().unwrap();
        let t = gl.create_texture().unwrap();
        let p = gl.create_program().unwrap();
        gl.delete_buffer(b);
        gl.delete_texture(t);
        gl.delete_program(p);
        [b.0.get(), t.0.get(), p.0.get()]
    };
    let target = farol_gl::OffscreenTarget::new(gl.clone(), 32, 32).unwrap();
    let mut highest = [0u32; 3];
    let track = |highest: &mut [u32; 3]| {
        for (h, n) in highest.iter_mut().zip(next_names()) {
            *h = (*h).max(n);
        }
    };

    // One renderer, 1,000 textured meshes loaded, drawn and dropped.
    let mut r = farol_gl::GlRenderer::new(gl.clone()).unwrap();
    for _ in 0..1000 {
        let id = w.add(farol_core::Entity::model("quad", quad()));
        r.render(w, &target).unwrap();
        w.remove(id);
        track(&mut highest);
    }
    r.render(w, &target).unwrap();
    let buffers_after_meshes = highest[0];
    drop(r);
    // 50 renderers (a program, the white texture, the checker) made, used, dropped.
    for _ in 0..50 {
        let mut r = farol_gl::GlRenderer::new(gl.clone()).unwrap();
        let id = w.add(farol_core::Entity::model("quad", quad()));
        r.render(w, &target).unwrap();
        w.remove(id);
        drop(r);
        track(&mut highest);
    }
    assert!(
        ctx.debug.problems().is_empty(),
        "{:?}",
        ctx.debug.problems()
    );
    // VAOs are per-context objects whose names Mesa never reuses: show them
    // deleted instead. glow has no glIsVertexArray; binding a name that is no
    // VAO is GL_INVALID_OPERATION in a core context (debug output off for it).
    // SAFETY: plain state changes, queries and object creation on the current context.
    let (vaos, live_vaos) = unsafe {
        let probe = gl.create_vertex_array().unwrap();
        gl.delete_vertex_array(probe);
        let n = probe.0.get();
        gl.disable(glow::DEBUG_OUTPUT);
        while gl.get_error() != glow::NO_ERROR {}
        let live = (1..n)
            .filter_map(std::num::NonZeroU32::new)
            .filter(|&v| {
                gl.bind_vertex_array(Some(glow::NativeVertexArray(v)));
                gl.get_error() == glow::NO_ERROR
            })
            .count();
        gl.bind_vertex_array(None);
        (n, live)
    };
    println!(
        "over 1,000 meshes and 50 renderers: highest buffer name {} ({} after the meshes), \
         texture {}, program/shader {}; {vaos} VAO names handed out, {live_vaos} alive",
        highest[0], buffers_after_meshes, highest[1], highest[2]
    );
    // Each mesh holds a VBO and an IBO; the previous mesh's pair is freed by the
    // frame after it goes, so a handful of names serve all 2,100 buffers.
    assert!(
        highest[0] <= 8,
        "buffer names are not recycled: {}",
        highest[0]
    );
    // A renderer holds two textures and a program of two shaders.
    assert!(
        highest[1] <= 4,
        "texture names are not recycled: {}",
        highest[1]
    );
    assert!(
        highest[2] <= 6,
        "program names are not recycled: {}",
        highest[2]
    );
    assert!(vaos > 1000, "the cycles made VAOs: {vaos}");
    assert_eq!(live_vaos, 0, "VAOs of dropped meshes are deleted");
    assert!(
        ctx.debug.problems().is_empty(),
        "{:?}",
        ctx.debug.problems()
    );
}
