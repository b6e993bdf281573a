//! # farol-bench
//!
//! The benchmark scenarios behind `cargo bench -p farol-bench` and
//! `farol bench`. Every figure that claims speed is a ratio against a baseline
//! measured in the same process, on the same adapter, interleaved frame by
//! frame ([`interleave`]); absolute times are printed too but mean little off
//! a real GPU.
//!
//! - [`loader`]: `.msh.xml` throughput on course-shaped files.
//! - [`bare`]: a frame drawn by farol and by a bare program that uploads the
//!   same mesh and draws it with the same shader and uniforms written by hand
//!   every frame, per backend: the Practice-5 frame ([`practice5`], bound by
//!   its fragments) and the draw-bound scene ([`draw_bound`], 10,000 small
//!   models, bound by the engine's per-draw work).
//! - [`with_point_lights`]: the scenes of the light-scaling table.
//! - [`cpu_frame`]: `World::draw` of 1,000 models with 8 lights into a
//!   [`NullRenderer`].
//! - [`first_frame`]: context + compile + upload + first readback.
//! - [`particles`]: the CPU's share of a frame of 10,000 particles
//!   (simulate, write the stream, upload it) against a plain copy of the
//!   stream's bytes.
//! ```
//! // The draw-bound scenario: 100 small models, each its own draw.
//! let world = farol_bench::draw_bound(100);
//! let models = world.entities().filter(|(_, e)| e.as_model().is_some()).count();
//! assert_eq!(models, 100);
//! ```

pub mod bare;
mod null;
pub mod particles;
pub mod seed;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::Result;
use farol_core::glam::Vec3;
use farol_core::{Entity, Light, World};

pub use null::{NullRenderer, NullShader};

/// Makes glibc's allocator keep large blocks on its heap instead of mapping
/// and unmapping them (`M_MMAP_THRESHOLD` 1 GiB, `M_TOP_PAD` 512 MiB); a
/// no-op elsewhere. Call it first thing in a benchmark process.
///
/// Why: every wgpu frame of the draw-bound scene allocates and frees several
/// megabytes of staging memory (in wgpu and in lavapipe). Under glibc's
/// dynamic mmap threshold those blocks were mapped fresh on some frames and
/// reused on others, and on lavapipe one side of a comparison ran 1.0× or
/// 1.7× the other's time from run to run, in either creation order. With the
/// threshold fixed, both sides ran at the same speed, 1.000 and 1.024 in two
/// runs (BENCHMARKS.md).
pub fn steady_allocator() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only changes allocator tuning; called before the
    // benchmark starts its threads.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 1 << 30);
        libc::mallopt(libc::M_TOP_PAD, 1 << 29);
    }
}

/// The Practice-5 scene file.
pub fn practice5_scene() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/practice5.toml")
}

/// The Practice-5 world at `width × height`, static (animation not advanced).
pub fn practice5(width: u32, height: u32) -> Result<World> {
    let scene = practice5_scene();
    let mut file = farol_scene::SceneFile::load(&scene)?;
    file.render.size = [width, height];
    Ok(file.build(&scene, 0.0)?.world)
}

pub use farol_backends::{Backend, Headless};

/// Something that draws one frame and waits for it to finish.
pub trait FrameRunner {
    /// Draws one frame of `world` and waits until the GPU is done with it.
    fn frame(&mut self, world: &mut World) -> Result<()>;
    /// Reads the last frame's colour back, top row first.
    fn read(&mut self) -> Result<image::RgbaImage>;
}

/// farol's own renderer on any backend ([`Headless`]), with its offscreen
/// target.
impl FrameRunner for Headless {
    fn frame(&mut self, world: &mut World) -> Result<()> {
        self.draw(world)?;
        self.finish()?;
        Ok(())
    }

    fn read(&mut self) -> Result<image::RgbaImage> {
        Ok(Headless::read(self)?)
    }
}

/// Per-frame times of one side of a comparison.
#[derive(Debug, Clone)]
pub struct FrameTimes {
    /// Every frame's time, sorted.
    sorted: Vec<Duration>,
}

impl FrameTimes {
    /// The time below which a fraction `q` (0..=1) of the frames fell.
    pub fn quantile(&self, q: f64) -> Duration {
        let last = self.sorted.len().saturating_sub(1);
        self.sorted
            .get((last as f64 * q.clamp(0.0, 1.0)).round() as usize)
            .copied()
            .unwrap_or_default()
    }

    /// The median frame.
    pub fn median(&self) -> Duration {
        self.quantile(0.5)
    }
}

/// Times `frames` frames of each of `sides` sides, interleaved frame by frame
/// (side 0, side 1, …, side 0, …) after `warmup` untimed rounds; `frame(i)`
/// draws and waits for one frame of side `i`.
///
/// Interleaving single frames exposes both sides to the same drift of clock,
/// caches and neighbours, and the per-frame times let the caller compare
/// medians, which shrug off the frames a preemption stretched. On this
/// project's CPU drivers, rounds of 10 frames each varied 0.4–2.5× between
/// rounds, while the ratio of per-frame medians moved by a few percent.
pub fn interleave(
    sides: usize,
    warmup: u32,
    frames: u32,
    mut frame: impl FnMut(usize) -> Result<()>,
) -> Result<Vec<FrameTimes>> {
    for _ in 0..warmup {
        for i in 0..sides {
            frame(i)?;
        }
    }
    let mut times = vec![Vec::with_capacity(frames as usize); sides];
    for _ in 0..frames {
        for (i, side) in times.iter_mut().enumerate() {
            let t = Instant::now();
            frame(i)?;
            side.push(t.elapsed());
        }
    }
    Ok(times
        .into_iter()
        .map(|mut sorted| {
            sorted.sort_unstable();
            FrameTimes { sorted }
        })
        .collect())
}

/// [`interleave`] over runners, each drawing its own world.
pub fn compare(
    runners: &mut [(&mut dyn FrameRunner, &mut World)],
    warmup: u32,
    frames: u32,
) -> Result<Vec<FrameTimes>> {
    interleave(runners.len(), warmup, frames, |i| {
        let (runner, world) = &mut runners[i];
        runner.frame(world)
    })
}

/// Loader throughput on a generated file: `(bytes, median time per load)`
/// over `runs` loads after one untimed load.
pub fn loader(text: &str, runs: u32) -> Result<(usize, Duration)> {
    farol_mesh_xml::parse_document(text, Path::new("bench.msh.xml"))?;
    let mut times = Vec::with_capacity(runs as usize);
    for _ in 0..runs.max(1) {
        let t = Instant::now();
        std::hint::black_box(farol_mesh_xml::parse_document(
            std::hint::black_box(text),
            Path::new("bench.msh.xml"),
        )?);
        times.push(t.elapsed());
    }
    times.sort_unstable();
    Ok((text.len(), times[times.len() / 2]))
}

/// The Practice-5 bunny with `n` coloured point lights around it instead of its
/// own (the first `MAX_LIGHTS` are used).
pub fn with_point_lights(width: u32, height: u32, n: usize) -> Result<World> {
    let mut world = practice5(width, height)?;
    for id in world.lights().to_vec() {
        world.remove(id);
    }
    for i in 0..n {
        let a = i as f32 / n.max(1) as f32 * std::f32::consts::TAU;
        let position = Vec3::new(5.0 * a.cos(), 1.0, 5.0 * a.sin());
        let color = Vec3::new(
            0.5 + 0.5 * a.cos(),
            0.5 + 0.5 * (a + 2.1).cos(),
            0.5 + 0.5 * (a + 4.2).cos(),
        );
        world.add(
            Entity::light(
                format!("light {i}"),
                Light::point(color / n as f32 * 2.0, 0.2),
            )
            .with_position(position),
        );
    }
    Ok(world)
}

/// The Practice-5 bunny with `n` coloured point lights with ranges on a
/// shell around it instead of its own lights (the many-lights benchmark),
/// its ambient kept. The shell's radius is 1.3 bounding radii `R` of the
/// bunny and each range `0.6 R + 1.5 R · √(8 / n)`, so that a point of the
/// bunny is reached by about the same number of lights at every count (a
/// vertex by 12.7 of 16, 14.8 of 64 and of 256, 15.9 of 1,024, as
/// measured): the grid's work, not the lighting's, is what grows.
pub fn with_ranged_lights(width: u32, height: u32, n: usize) -> Result<World> {
    with_shell_lights(width, height, n, true)
}

/// [`with_ranged_lights`]'s lights, with their ranges or (`ranged` false)
/// without: every light reaching every fragment, as three-d's point lights
/// (which have no range) draw the scene.
pub fn with_shell_lights(width: u32, height: u32, n: usize, ranged: bool) -> Result<World> {
    let mut world = practice5(width, height)?;
    for id in world.lights().to_vec() {
        world.remove(id);
    }
    let (lo, hi) = world
        .model_bounds()
        .ok_or_else(|| anyhow::anyhow!("the Practice-5 scene has no model"))?;
    let (centre, radius) = ((lo + hi) * 0.5, (hi - lo).length() * 0.5);
    let range = radius * (0.6 + 1.5 * (8.0 / n.max(1) as f32).sqrt());
    for i in 0..n {
        // A Fibonacci sphere: even cover whatever the count.
        let y = 1.0 - 2.0 * (i as f32 + 0.5) / n.max(1) as f32;
        let a = i as f32 * 2.399_963;
        let r = (1.0 - y * y).max(0.0).sqrt();
        let position = centre + Vec3::new(r * a.cos(), y, r * a.sin()) * (1.3 * radius);
        let hue = i as f32 * 0.618_034 * std::f32::consts::TAU;
        let color = Vec3::new(
            0.5 + 0.5 * hue.cos(),
            0.5 + 0.5 * (hue + 2.1).cos(),
            0.5 + 0.5 * (hue + 4.2).cos(),
        ) * 0.5;
        let mut light = Light::point(color, 0.2);
        if ranged {
            light = light.with_range(range)?;
        }
        world.add(Entity::light(format!("light {i}"), light).with_position(position));
    }
    Ok(world)
}

/// The peers' scene (`cargo xtask bench-peers`, and three-d's program in
/// `crates/bench/three-d`): the Practice-5 bunny at `width × height` under
/// `n` point lights without a range on a shell around it
/// ([`with_shell_lights`]), which every light of every fragment reaches.
pub fn peers_scene(width: u32, height: u32, n: usize) -> Result<World> {
    with_shell_lights(width, height, n, false)
}

/// The many-lights scene of `farol demo lights`
/// ([`farol_scene::many_lights_text`]) with `count` lights and `extra`
/// scene-file text appended, at `width × height`, advanced to `time`
/// seconds.
pub fn many_lights(count: usize, width: u32, height: u32, time: f32, extra: &str) -> Result<World> {
    let scene = practice5_scene().with_file_name("lights.toml");
    let mut text =
        farol_scene::many_lights_text(count, "../data/bunny.msh.xml", "../data/cube.msh.xml");
    text += extra;
    let mut file = farol_scene::SceneFile::parse(&text, &scene)?;
    file.render.size = [width, height];
    Ok(file.build(&scene, time)?.world)
}

/// The median time of [`farol_core::LightGrid::build_within`] for the
/// lights of `world` seen by its first camera, with the boxes of what it
/// draws lit ([`World::lit_boxes`], timed too), over `runs` builds after one.
pub fn grid_build_time(world: &World, runs: u32) -> Result<Duration> {
    let camera = world
        .get(
            *world
                .cameras()
                .first()
                .ok_or_else(|| anyhow::anyhow!("no camera"))?,
        )
        .ok_or_else(|| anyhow::anyhow!("no camera"))?;
    let view = camera.transform.matrix().inverse();
    let projection = camera
        .as_camera()
        .ok_or_else(|| anyhow::anyhow!("no camera"))?
        .projection_matrix();
    let lights: Vec<farol_core::ActiveLight> = world
        .lights()
        .iter()
        .filter_map(|&id| world.get(id))
        .filter_map(|e| {
            Some(farol_core::ActiveLight {
                light: *e.as_light()?,
                position: e.transform.position,
            })
        })
        .collect();
    let mut grid = farol_core::LightGrid::default();
    let settings = world.cluster_settings();
    let mut boxes = Vec::new();
    let mut build = |grid: &mut farol_core::LightGrid| {
        let bounded = world.lit_boxes(&view, &mut boxes);
        grid.build_within(
            std::hint::black_box(&lights)
                .iter()
                .map(|a: &farol_core::ActiveLight| a.light.eye_space(a.position, &view)),
            &projection,
            settings,
            bounded.then_some(&boxes[..]),
        );
    };
    build(&mut grid);
    let mut times = Vec::with_capacity(runs as usize);
    for _ in 0..runs {
        let t = Instant::now();
        build(&mut grid);
        times.push(t.elapsed());
        std::hint::black_box(grid.cells());
    }
    times.sort_unstable();
    Ok(times[times.len() / 2])
}

/// Side of the draw-bound scene's image: small, so that the GPU's (here the
/// CPU driver's) per-pixel work stays far below the engine's per-draw work.
pub const DRAW_BOUND_SIZE: (u32, u32) = (160, 120);

/// The draw-bound scene: `models` small models (a tetrahedron each, four
/// triangles, one shared buffer) on a grid, each with its own transform, a
/// directional and a point light, drawn at [`DRAW_BOUND_SIZE`]. The engine's
/// per-draw work (matrices, uniforms, state, the draw call) dominates its frame.
pub fn draw_bound(models: usize) -> World {
    use farol_core::glam::{Quat, Vec2, Vec4};
    use farol_core::{Buffer, Camera, Material, Mesh, Transform, Vertex, Viewport};
    let corners = [
        Vec3::new(1.0, 1.0, 1.0),
        Vec3::new(-1.0, -1.0, 1.0),
        Vec3::new(-1.0, 1.0, -1.0),
        Vec3::new(1.0, -1.0, -1.0),
    ];
    let faces = [[0, 1, 3], [0, 2, 1], [0, 3, 2], [1, 2, 3]];
    let mut vertices = Vec::new();
    for f in faces {
        let [a, b, c] = f.map(|i| corners[i]);
        let n = (b - a).cross(c - a).normalize();
        for p in [a, b, c] {
            vertices.push(Vertex::new(p * 0.5, Vec2::ZERO, n));
        }
    }
    let indices = (0..12).collect();
    let buffer = Buffer::new(vertices, indices).expect("a tetrahedron");
    let mut mesh = Mesh::new();
    let mut material = Material::with_color(Vec4::new(1.0, 0.7, 0.4, 1.0));
    material.set_shininess(32);
    mesh.add_buffer(Arc::new(buffer), material);
    let mesh = Arc::new(mesh);
    let mut world = World::new();
    world.set_ambient(Vec3::splat(0.2));
    let side = (models as f32).sqrt().ceil().max(1.0) as usize;
    let (w, h) = DRAW_BOUND_SIZE;
    world.add(
        Entity::camera(
            "camera",
            Camera::perspective(60.0, 0.1, 1000.0, Viewport::full(w, h)),
        )
        .with_position(Vec3::new(0.0, 0.0, side as f32 * 0.9)),
    );
    world.add(Entity::light(
        "sun",
        Light::directional(Vec3::ONE, Vec3::ONE),
    ));
    world.add(
        Entity::light("red", Light::point(Vec3::X, 0.2)).with_position(Vec3::new(0.0, 0.0, 5.0)),
    );
    for i in 0..models {
        let (x, y) = ((i % side) as f32, (i / side) as f32);
        let half = 0.5 * (side as f32 - 1.0);
        world.add(
            Entity::model(format!("tetra {i}"), Arc::clone(&mesh)).with_transform(Transform {
                position: Vec3::new(x - half, y - half, 0.0),
                rotation: Quat::from_rotation_y(0.1 * i as f32) * Quat::from_rotation_x(0.3),
                scale: Vec3::splat(0.4),
            }),
        );
    }
    world
}

/// `World::draw` of `models` bunnies with `lights` point lights into a
/// [`NullRenderer`]: mean time per frame.
pub fn cpu_frame(models: usize, lights: usize, frames: u32) -> Result<Duration> {
    let mut world = with_point_lights(800, 600, lights)?;
    let (_, bunny) = world
        .entities()
        .find(|(_, e)| e.as_model().is_some())
        .ok_or_else(|| anyhow::anyhow!("no model"))?;
    let mesh = Arc::clone(
        &bunny
            .as_model()
            .ok_or_else(|| anyhow::anyhow!("no model"))?
            .mesh,
    );
    for i in 1..models {
        world.add(
            Entity::model(format!("bunny {i}"), Arc::clone(&mesh)).with_position(Vec3::new(
                i as f32 * 0.2,
                0.0,
                0.0,
            )),
        );
    }
    let mut r = NullRenderer::default();
    world.draw(&mut r)?;
    let t = Instant::now();
    for _ in 0..frames {
        world.draw(&mut r)?;
    }
    Ok(t.elapsed() / frames)
}

/// The first use of a program variant on a warm renderer: the Practice-5
/// frame drawn twice, then the Practice-7 scene (a skybox, the maps
/// variant, cube maps, a normal map), whose first frame makes the programs
/// and pipelines Practice 5 did not use and uploads its meshes and images.
/// Returns the Practice-7 scene's first frame and the median of its next
/// five, each read back.
pub fn variant_hitch(backend: Backend, width: u32, height: u32) -> Result<(Duration, Duration)> {
    let mut p5 = practice5(width, height)?;
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../practices/p7/p7.toml");
    let mut scene = farol_scene::SceneFile::load(&file)?;
    scene.render.size = [width, height];
    let mut p7 = scene.build(&file, 0.0)?.world;
    let mut frames = Headless::new(backend, width, height)?;
    for _ in 0..2 {
        frames.frame(&mut p5)?;
        std::hint::black_box(frames.read()?);
    }
    let mut timed = || -> Result<Duration> {
        let t = Instant::now();
        frames.frame(&mut p7)?;
        std::hint::black_box(frames.read()?);
        Ok(t.elapsed())
    };
    let first = timed()?;
    let mut next = (0..5).map(|_| timed()).collect::<Result<Vec<_>>>()?;
    next.sort();
    Ok((first, next[2]))
}

/// From nothing to the first frame read back: context or device, program
/// compile, mesh upload, draw, readback.
pub fn first_frame(backend: Backend, width: u32, height: u32) -> Result<Duration> {
    let mut world = practice5(width, height)?;
    let t = Instant::now();
    let image = Headless::new(backend, width, height)?.render(&mut world)?;
    std::hint::black_box(image);
    Ok(t.elapsed())
}
