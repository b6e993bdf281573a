//! `farol bench`: the benchmark table, every speed figure a ratio against a
//! baseline measured in the same process (see the farol-bench crate).

use std::time::Duration;

use anyhow::Result;
use farol_bench::{
    Backend, DRAW_BOUND_SIZE, FrameRunner, Headless, bare, compare, cpu_frame, draw_bound,
    first_frame, grid_build_time, interleave, loader, practice5, variant_hitch, with_point_lights,
    with_ranged_lights, with_shell_lights,
};
use farol_core::World;

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

fn ratio_of(a: Duration, b: Duration) -> f64 {
    a.as_secs_f64() / b.as_secs_f64()
}

/// A table cell: `t`'s median frame and its ratio to `base`'s.
fn median_cell(t: &farol_bench::FrameTimes, base: &farol_bench::FrameTimes) -> String {
    format!(
        " {:.2} ms ({:.2}×) |",
        ms(t.median()),
        ratio_of(t.median(), base.median())
    )
}

/// farol against the bare program on one backend: per-frame medians of each
/// side (the mean over both creation orders), the ratio of medians in each
/// order, and the mean ratio of 10th percentiles.
struct Overhead {
    medians: [Duration; 2],
    ratios: [f64; 2],
    p10: f64,
}

impl Overhead {
    fn ratio(&self) -> f64 {
        0.5 * (self.ratios[0] + self.ratios[1])
    }
}

/// Measures [`Overhead`]: `frames` frames a side, interleaved frame by frame
/// after 5 untimed rounds, once with farol created first and once with the
/// bare program first (on llvmpipe and lavapipe the order of creation has
/// moved figures by up to ~20 %).
fn overhead(
    backend: Backend,
    make: &dyn Fn() -> Result<World>,
    (w, h): (u32, u32),
    frames: u32,
) -> Result<Overhead> {
    let mut o = Overhead {
        medians: [Duration::ZERO; 2],
        ratios: [0.0; 2],
        p10: 0.0,
    };
    for order in 0..2 {
        let mut world_a = make()?;
        let mut world_b = make()?;
        let (mut farol, mut baseline) = if order == 0 {
            let f = Headless::new(backend, w, h)?;
            (f, bare::for_backend(backend, &world_b)?)
        } else {
            let b = bare::for_backend(backend, &world_b)?;
            (Headless::new(backend, w, h)?, b)
        };
        let t = compare(
            &mut [
                (&mut farol, &mut world_a),
                (baseline.as_mut(), &mut world_b),
            ],
            5,
            frames,
        )?;
        o.medians[0] += t[0].median() / 2;
        o.medians[1] += t[1].median() / 2;
        o.ratios[order] = ratio_of(t[0].median(), t[1].median());
        o.p10 += ratio_of(t[0].quantile(0.1), t[1].quantile(0.1)) / 2.0;
    }
    Ok(o)
}

/// The tables `farol bench` prints.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Table {
    /// Loader throughput.
    Loader,
    /// farol against a bare program on the Practice-5 frame.
    Overhead,
    /// farol against a bare program on 10,000 small models.
    DrawBound,
    /// Frame time by number of point lights.
    Lights,
    /// World::draw into a null renderer.
    Cpu,
    /// Context to first frame read back.
    FirstFrame,
    /// The CPU's share of a frame of 10,000 particles.
    Particles,
    /// Practice 8: the shadow pass's cost, and PCF's.
    Shadows,
    /// Practice 9: posing 64 bones, and skinning's share of a frame.
    Skinning,
    /// 16 to 1,024 ranged point lights in one pass: frames, the grid's
    /// build, the first frame at a new count.
    ManyLights,
    /// glTF: a large .glb's load against the gltf crate's own import, and
    /// a glTF scene's first frame.
    Gltf,
}

/// The p9 scene at `w × h`, frame 27.5, skinned or (`skinned` false) the
/// same mesh without its skeleton.
fn p9_world(w: u32, h: u32, skinned: bool) -> Result<World> {
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../practices/p9/p9.toml");
    let mut f = farol_scene::SceneFile::load(&file)?;
    f.render.size = [w, h];
    f.model[0].animate = false;
    let mut world = f.build(&file, 0.0)?.world;
    let ids: Vec<_> = world.entities().map(|(id, _)| id).collect();
    for id in ids {
        if let Some(model) = world.get_mut(id).and_then(|e| e.as_model_mut()) {
            model.frame = 27.5;
            if !skinned {
                let mut mesh = farol_core::Mesh::clone(&model.mesh);
                mesh.skeleton = None;
                model.mesh = std::sync::Arc::new(mesh);
            }
        }
    }
    Ok(world)
}

/// A chain of `n` bones, each with a position, a rotation and a scale key at
/// frames 0 and 10: every bone interpolates, slerps and composes.
fn bone_chain(n: usize) -> farol_core::Skeleton {
    use farol_core::glam::{Mat4, Quat, Vec3};
    use farol_core::{Bone, Keyframe};
    fn key<T>(frame: u32, value: T) -> Keyframe<T> {
        Keyframe {
            frame: frame as f32,
            value,
        }
    }
    farol_core::Skeleton {
        last_frame: 10,
        fps: None,
        bones: (0..n)
            .map(|i| Bone {
                name: format!("b{i}"),
                parent: (i > 0).then(|| format!("b{}", i - 1)),
                inverse_pose: Mat4::from_translation(Vec3::new(0.0, -(i as f32), 0.0)),
                positions: vec![key(0, Vec3::Y), key(10, Vec3::new(0.1, 1.0, 0.0))],
                rotations: vec![key(0, Quat::IDENTITY), key(10, Quat::from_rotation_z(0.3))],
                scales: vec![key(0, Vec3::ONE), key(10, Vec3::splat(1.1))],
            })
            .collect(),
    }
}

/// The p8 scene at `w × h`, time 2 s, its shadows as `shadows` and `pcf`
/// say; with `bulb`, a point light too, casting shadows through its cube
/// when `shadows` is on.
fn p8_world(w: u32, h: u32, shadows: bool, pcf: u32, bulb: bool) -> Result<World> {
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../practices/p8/p8.toml");
    let mut f = farol_scene::SceneFile::load(&file)?;
    f.render.size = [w, h];
    f.world.shadows = shadows;
    f.world.shadow_pcf = Some(pcf);
    f.world.point_shadows = bulb;
    let mut world = f.build(&file, 2.0)?.world;
    if bulb {
        let light = farol_core::Light::point(farol_core::glam::Vec3::ONE, 0.05);
        world.add(
            farol_core::Entity::light("bulb", light)
                .with_position(farol_core::glam::Vec3::new(0.3, 4.0, -0.4)),
        );
    }
    Ok(world)
}

/// Runs the scenarios (`only` those, if any) and prints Markdown tables.
pub fn run(quick: bool, only: &[Table], backends: &[Backend]) -> Result<()> {
    farol_bench::steady_allocator();
    let wanted = |t: Table| only.is_empty() || only.contains(&t);
    let gpus: Vec<Backend> = Backend::GPUS
        .into_iter()
        .filter(|b| backends.is_empty() || backends.contains(b))
        .collect();
    if gpus.is_empty() {
        anyhow::bail!(
            "--backend: the tables compare GPU backends (gl, wgpu, wgpu-gl), and none was named"
        );
    }
    let frames = if quick { 40 } else { 300 };
    let (w, h) = (800, 600);
    println!("# farol bench{}\n", if quick { " (quick)" } else { "" });

    if wanted(Table::Loader) {
        println!(
            "## Loader\n\n| file | size | ms per load (median) | MB/s |\n| --- | ---: | ---: | ---: |"
        );
        let small = farol_mesh_xml::synthetic::course_bunny_sized();
        let large = farol_mesh_xml::write_document(
            &farol_mesh_xml::synthetic::uv_sphere(475, 756),
            farol_mesh_xml::NumberStyle::Fixed6,
        );
        for (name, text, runs) in [
            ("course-bunny-sized (36k vertices)", &small, 40),
            ("10× (359k vertices)", &large, 4),
        ] {
            let (bytes, t) = loader(text, if quick { runs / 4 } else { runs })?;
            println!(
                "| {name} | {:.1} MB | {:.2} | {:.0} |",
                bytes as f64 / 1e6,
                ms(t),
                bytes as f64 / 1e6 / t.as_secs_f64()
            );
        }
    }
    if wanted(Table::Overhead) {
        println!(
            "\n## Engine overhead: the Practice-5 frame at {w}×{h}, farol against a bare program\n"
        );
        println!(
            "{frames} frames of each side, interleaved one by one; times are per-frame medians.\n\
         Each pair is measured twice, once with each side created first (on llvmpipe and\n\
         lavapipe the order of creation has moved figures by up to ~20 %), and the ratio\n\
         of medians is shown for both orders with their mean; the last column compares\n\
         the 10th percentiles (the frames least disturbed by the rest of the machine).\n"
        );
        println!(
            "| backend | farol ms/frame | bare ms/frame | farol / bare (mean) | farol first | bare first | p10 ratio |"
        );
        println!("| --- | ---: | ---: | ---: | ---: | ---: | ---: |");
        for &backend in &gpus {
            let o = overhead(backend, &|| practice5(w, h), (w, h), frames)?;
            println!(
                "| {} | {:.2} | {:.2} | {:.3} | {:.3} | {:.3} | {:.3} |",
                backend.label(),
                ms(o.medians[0]),
                ms(o.medians[1]),
                o.ratio(),
                o.ratios[0],
                o.ratios[1],
                o.p10
            );
        }
    }
    if wanted(Table::DrawBound) {
        let models = 10_000;
        let (dw, dh) = DRAW_BOUND_SIZE;
        let draw_frames = if quick { 10 } else { 60 };
        println!(
            "\n## Engine overhead, draw-bound: {models} small models at {dw}×{dh}, farol against a bare program\n"
        );
        println!(
            "Each model a tetrahedron (4 triangles) with its own transform, 2 lights: the engine's\n\
         per-draw work dominates the frame. The bare program reads the camera, the lights\n\
         and every model's transform from the world each frame and writes each draw's\n\
         uniforms by hand (on GL, what every draw shares once per frame). {draw_frames} frames\n\
         a side, interleaved, both creation orders, as above.\n"
        );
        println!(
            "| backend | farol ms/frame | bare ms/frame | farol / bare (mean) | farol first | bare first | farol ns/draw | bare ns/draw |"
        );
        println!("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |");
        for &backend in &gpus {
            let o = overhead(
                backend,
                &|| Ok(draw_bound(models)),
                DRAW_BOUND_SIZE,
                draw_frames,
            )?;
            let per_draw = |d: Duration| d.as_secs_f64() * 1e9 / models as f64;
            println!(
                "| {} | {:.2} | {:.2} | {:.3} | {:.3} | {:.3} | {:.0} | {:.0} |",
                backend.label(),
                ms(o.medians[0]),
                ms(o.medians[1]),
                o.ratio(),
                o.ratios[0],
                o.ratios[1],
                per_draw(o.medians[0]),
                per_draw(o.medians[1]),
            );
        }
    }
    if wanted(Table::Shadows) {
        println!(
            "\n## Shadows: the Practice-8 frame at {w}×{h}, with and without the shadow map\n"
        );
        println!(
            "The p8 scene (a ground, three boxes, two columns: one buffer) under its sun; the\n\
         shadow map 1024 × 1024 (the bulb's cube: six 1024 × 1024 faces). Per-frame medians,\n\
         the variants interleaved frame by frame on one renderer; ratios against the frame\n\
         without shadows (the bulb's two columns: against the bulb unshadowed).\n"
        );
        println!(
            "| backend | no shadows | shadows (the course's) | shadows, PCF 3 × 3 | no shadows, a bulb too | both shadowed (the bulb's cube: 6 passes) |"
        );
        println!("| --- | ---: | ---: | ---: | ---: | ---: |");
        for &backend in &gpus {
            let mut farol = Headless::new(backend, w, h)?;
            let mut worlds = [
                p8_world(w, h, false, 0, false)?,
                p8_world(w, h, true, 0, false)?,
                p8_world(w, h, true, 1, false)?,
                p8_world(w, h, false, 0, true)?,
                p8_world(w, h, true, 0, true)?,
            ];
            let times = interleave(worlds.len(), 3, frames / 2, |i| farol.frame(&mut worlds[i]))?;
            print!("| {} |", backend.label());
            for (i, t) in times.iter().enumerate() {
                // The bulb's columns against the frame with the bulb unshadowed.
                let base = if i < 3 { &times[0] } else { &times[3] };
                print!("{}", median_cell(t, base));
            }
            println!();
        }
    }
    if wanted(Table::Skinning) {
        println!("\n## Skinning (Practice 9)\n");
        let chain = bone_chain(farol_core::uniforms::MAX_BONES);
        let parents = chain.parent_indices();
        let mut out = Vec::with_capacity(chain.bones.len());
        let runs = if quick { 2_000 } else { 20_000 };
        let start = std::time::Instant::now();
        for i in 0..runs {
            chain.pose_into(std::hint::black_box(i as f32 % 10.0), &parents, &mut out);
            std::hint::black_box(&out);
        }
        let per = start.elapsed() / runs;
        println!(
            "Posing {} bones (each a lerped position, a slerped rotation and a lerped scale, \
             composed parents first, times its inverse pose), the mean of {runs} poses: \
             **{:.2} µs**.\n",
            chain.bones.len(),
            per.as_secs_f64() * 1e6
        );
        println!(
            "The p9 scene at {w}×{h}, the tentacle at frame 27.5, skinned against the same mesh\n\
             without its skeleton (the plain lighting program), interleaved frame by frame.\n"
        );
        println!("| backend | unskinned | skinned |\n| --- | ---: | ---: |");
        for &backend in &gpus {
            let mut farol = Headless::new(backend, w, h)?;
            let mut worlds = [p9_world(w, h, false)?, p9_world(w, h, true)?];
            let times = interleave(worlds.len(), 3, frames / 2, |i| farol.frame(&mut worlds[i]))?;
            println!(
                "| {} | {:.2} ms | {:.2} ms ({:.2}×) |",
                backend.label(),
                ms(times[0].median()),
                ms(times[1].median()),
                ratio_of(times[1].median(), times[0].median())
            );
        }
    }
    if wanted(Table::Lights) {
        let counts = [1usize, 2, 8, farol_core::MAX_LIGHTS, 64];
        println!(
            "\n## Light scaling: point lights around the bunny at {w}×{h} (past MAX_LIGHTS = {}, the light buffer; these have no range, so every cluster lists them all)\n",
            farol_core::MAX_LIGHTS
        );
        println!("Per-frame medians, the light counts interleaved frame by frame.\n");
        print!("| backend |");
        for n in counts {
            print!(" {n} |");
        }
        println!("\n| --- |{}", " ---: |".repeat(counts.len()));
        for &backend in &gpus {
            let mut farol = Headless::new(backend, w, h)?;
            let mut worlds: Vec<_> = counts
                .iter()
                .map(|&n| with_point_lights(w, h, n))
                .collect::<Result<_>>()?;
            let times = interleave(worlds.len(), 3, frames / 2, |i| farol.frame(&mut worlds[i]))?;
            print!("| {} |", backend.label());
            for t in &times {
                print!("{}", median_cell(t, &times[0]));
            }
            println!();
        }
    }
    if wanted(Table::ManyLights) {
        let counts = [16usize, 64, 256, 1024];
        println!("\n## Many lights: ranged point lights around the bunny at {w}×{h}\n");
        println!(
            "The Practice-5 bunny lit by N coloured point lights with ranges on a shell around\n\
             it (`farol_bench::with_ranged_lights`: the ranges shrink as N grows, so a fragment\n\
             is reached by about the same handful of lights). 16 lights take the course's\n\
             `lights[]` path, and also the light buffer (`clustering = always`); more take the\n\
             light buffer and the 48 × 28 × 64 cluster grid, built on the CPU every frame.\n\
             Per-frame medians, the counts interleaved frame by frame on one renderer; ratios\n\
             against 16 lights on the course's path. Then, on that warm renderer, the first\n\
             frame of a new world at 16 and at 1,024 lights (its meshes uploaded, no program\n\
             built).\n"
        );
        println!(
            "| backend | 16, lights[] | 16, buffer | 64 | 256 | 1,024 | first frame: 16 | first frame: 1,024 |"
        );
        println!("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |");
        for &backend in &gpus {
            let mut farol = Headless::new(backend, w, h)?;
            let mut worlds = vec![with_ranged_lights(w, h, 16)?];
            let mut always = with_ranged_lights(w, h, 16)?;
            always.set_clustering(farol_core::Clustering::Always);
            worlds.push(always);
            for &n in &counts[1..] {
                worlds.push(with_ranged_lights(w, h, n)?);
            }
            let times = interleave(worlds.len(), 3, frames / 2, |i| farol.frame(&mut worlds[i]))?;
            print!("| {} |", backend.label());
            for t in &times {
                print!("{}", median_cell(t, &times[0]));
            }
            for n in [16, 1024] {
                let mut fresh = with_ranged_lights(w, h, n)?;
                let start = std::time::Instant::now();
                farol.frame(&mut fresh)?;
                print!(" {:.1} ms |", ms(start.elapsed()));
            }
            println!();
        }
        println!(
            "\nThe same lights without their ranges (`with_shell_lights`), as three-d 0.19's\n\
             point lights (which have none) draw them: every light in every cluster, every\n\
             fragment looping over all. Per-frame medians, interleaved as above.\n"
        );
        println!("| backend | 16 | 64 | 256 | 1,024 |\n| --- | ---: | ---: | ---: | ---: |");
        for &backend in &gpus {
            let mut farol = Headless::new(backend, w, h)?;
            let mut worlds = counts
                .iter()
                .map(|&n| with_shell_lights(w, h, n, false))
                .collect::<Result<Vec<_>>>()?;
            let times = interleave(worlds.len(), 2, frames / 4, |i| farol.frame(&mut worlds[i]))?;
            print!("| {} |", backend.label());
            for t in &times {
                print!(" {:.2} ms |", ms(t.median()));
            }
            println!();
        }
        println!(
            "\nThe grid's build alone (`World::lit_boxes` and `LightGrid::build_within`, the median of 200 builds):\n"
        );
        println!("| lights | 16 | 64 | 256 | 1,024 |\n| --- | ---: | ---: | ---: | ---: |");
        print!("| µs |");
        for &n in &counts {
            let t = grid_build_time(&with_ranged_lights(w, h, n)?, 200)?;
            print!(" {:.1} |", t.as_secs_f64() * 1e6);
        }
        println!();
    }
    if wanted(Table::Cpu) {
        println!("\n## CPU cost of a frame (no GPU): World::draw into a null renderer\n");
        let one = cpu_frame(1, 8, if quick { 200 } else { 2000 })?;
        let many = cpu_frame(1000, 8, if quick { 5 } else { 50 })?;
        println!(
            "| models | lights | µs per frame | ns per model |\n| ---: | ---: | ---: | ---: |"
        );
        println!(
            "| 1 | 8 | {:.2} | {:.0} |",
            one.as_secs_f64() * 1e6,
            one.as_secs_f64() * 1e9
        );
        println!(
            "| 1000 | 8 | {:.1} | {:.0} |",
            many.as_secs_f64() * 1e6,
            many.as_secs_f64() * 1e9 / 1000.0
        );
    }
    if wanted(Table::Particles) {
        let n = if quick { 60 } else { 600 };
        let c = farol_bench::particles::particle_costs(n)?;
        println!(
            "\n## Particles: the CPU's share of a frame, one emitter, {} live particles\n",
            c.live
        );
        println!(
            "Per-frame medians over {n} frames, the parts interleaved frame by frame; the\n\
         baseline copies as many bytes as the stream holds ({:.2} MB: four vertices,\n\
         four colours and six indices a particle).\n",
            c.stream_bytes as f64 / 1e6
        );
        println!("| part | µs per frame | × the copy |\n| --- | ---: | ---: |");
        let us = |d: Duration| d.as_secs_f64() * 1e6;
        for (what, t) in [
            ("simulate one 1/60 s step (Emitter::update)", c.simulate),
            (
                "write the stream: sort, face the camera (Emitter::write_stream)",
                c.write,
            ),
            (
                "upload it on GL (glBufferSubData ×3, glFinish)",
                c.gl_upload,
            ),
            ("**update + upload**", c.total()),
            ("baseline: copy the stream's bytes", c.copy),
        ] {
            println!("| {what} | {:.0} | {:.2} |", us(t), ratio_of(t, c.copy));
        }
    }
    if wanted(Table::FirstFrame) {
        println!(
            "\n## Time to first frame ({w}×{h}): context or device, compile, upload, draw, readback\n"
        );
        println!("| backend | ms |\n| --- | ---: |");
        for &backend in &gpus {
            let t = first_frame(backend, w, h)?;
            println!("| {} | {:.0} |", backend.label(), ms(t));
        }
        println!(
            "\n## A new variant's first frame ({w}×{h}): Practice 7 after two Practice-5 frames, on one renderer\n"
        );
        println!(
            "| backend | first Practice-7 frame, ms | its steady frame, ms | hitch, ms |\n| --- | ---: | ---: | ---: |"
        );
        for &backend in &gpus {
            let (first, steady) = variant_hitch(backend, w, h)?;
            println!(
                "| {} | {:.0} | {:.1} | {:.0} |",
                backend.label(),
                ms(first),
                ms(steady),
                ms(first.saturating_sub(steady))
            );
        }
    }
    if wanted(Table::Gltf) {
        gltf_tables(quick, w, h, &gpus)?;
    }
    Ok(())
}

/// The glTF tables: a .glb of at least 50 MB (a UV sphere farol writes)
/// loaded by farol against the gltf crate's `import_slice` alone and with
/// its `Reader` for the same attributes; then the first frame of a glTF
/// scene (the Practice-8 stand-in's textured mesh as a .glb) against the
/// same mesh from its .msh.xml.
fn gltf_tables(quick: bool, w: u32, h: u32, gpus: &[Backend]) -> Result<()> {
    use std::time::Instant;
    let sphere = farol_mesh_xml::synthetic::uv_sphere(1000, 1000).to_mesh(std::path::Path::new(""));
    let (glb, _) = farol_gltf::to_glb(&sphere)?;
    let file = std::path::Path::new("sphere.glb");
    let runs = if quick { 2 } else { 7 };
    let median = |f: &mut dyn FnMut() -> Result<()>| -> Result<Duration> {
        let mut t = Vec::new();
        for _ in 0..runs {
            let start = Instant::now();
            f()?;
            t.push(start.elapsed());
        }
        t.sort();
        Ok(t[t.len() / 2])
    };
    let farol = median(&mut || {
        std::hint::black_box(farol_gltf::parse(file, &glb, None)?);
        Ok(())
    })?;
    let import = median(&mut || {
        std::hint::black_box(gltf::import_slice(&glb)?);
        Ok(())
    })?;
    let read = median(&mut || {
        let (doc, buffers, _) = gltf::import_slice(&glb)?;
        for mesh in doc.meshes() {
            for p in mesh.primitives() {
                let r = p.reader(|b| Some(&buffers[b.index()]));
                let positions: Vec<[f32; 3]> = r.read_positions().into_iter().flatten().collect();
                let normals: Vec<[f32; 3]> = r.read_normals().into_iter().flatten().collect();
                let uvs: Vec<[f32; 2]> = r
                    .read_tex_coords(0)
                    .map(|t| t.into_f32().collect())
                    .unwrap_or_default();
                let indices: Vec<u32> = r
                    .read_indices()
                    .map(|i| i.into_u32().collect())
                    .unwrap_or_default();
                std::hint::black_box((positions, normals, uvs, indices));
            }
        }
        Ok(())
    })?;
    let mb = glb.len() as f64 / 1e6;
    println!(
        "\n## glTF: loading a {mb:.1} MB .glb ({} vertices, {} triangles), medians of {runs}\n",
        sphere.vertex_count(),
        sphere.triangle_count()
    );
    println!(
        "| loader | ms | MB/s | against the gltf crate's import_slice |\n| --- | ---: | ---: | ---: |"
    );
    for (name, t) in [
        (
            "farol_gltf::parse (a farol Mesh: vertices, indices, checked)",
            farol,
        ),
        ("gltf::import_slice (JSON, validation, buffers)", import),
        (
            "gltf::import_slice + its Reader (positions, normals, UVs, indices)",
            read,
        ),
    ] {
        println!(
            "| {name} | {:.1} | {:.0} | {:.2} |",
            ms(t),
            mb / t.as_secs_f64(),
            ratio_of(t, import)
        );
    }
    // A glTF scene's first frame: load, context, compile, upload, draw, readback.
    let course = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/scene.msh.xml");
    let (scene_glb, _) = farol_gltf::to_glb(&farol_mesh_xml::load(&course)?)?;
    println!(
        "\n## glTF: the first frame of a scene ({w}×{h}): the Practice-8 stand-in's textured mesh, from its .glb and from its .msh.xml (load, context, compile, upload, draw, readback; medians of 3, interleaved)\n"
    );
    println!("| backend | .glb ms | .msh.xml ms | ratio |\n| --- | ---: | ---: | ---: |");
    for &backend in gpus {
        let frame = |mesh: farol_core::Mesh| -> Result<()> {
            let mut world = World::new();
            world.set_ambient(farol_core::glam::Vec3::splat(0.2));
            let camera =
                farol_core::Camera::perspective(60.0, 0.1, 100.0, farol_core::Viewport::full(w, h));
            let bounds = mesh.bounds().unwrap_or_default();
            let rotation = farol_core::Transform::rotation_from_euler(farol_core::glam::Vec3::new(
                -20.0, 30.0, 0.0,
            ));
            let position = camera.framing_position(rotation, bounds);
            world.add(farol_core::Entity::camera("camera", camera).with_transform(
                farol_core::Transform {
                    position,
                    rotation,
                    scale: farol_core::glam::Vec3::ONE,
                },
            ));
            world.add(farol_core::Entity::light(
                "sun",
                farol_core::Light::directional(
                    farol_core::glam::Vec3::ONE,
                    farol_core::glam::Vec3::ONE,
                ),
            ));
            world.add(farol_core::Entity::model(
                "scene",
                std::sync::Arc::new(mesh),
            ));
            std::hint::black_box(Headless::new(backend, w, h)?.render(&mut world)?);
            Ok(())
        };
        // Each side three times, in the order glb, xml, xml, glb, glb, xml
        // (a process's first context pays what later ones do not): medians.
        let (mut glbs, mut xmls) = (Vec::new(), Vec::new());
        for glb_first in [true, false, true] {
            for glb_now in [glb_first, !glb_first] {
                let start = Instant::now();
                if glb_now {
                    frame(
                        farol_gltf::parse(std::path::Path::new("scene.glb"), &scene_glb, None)?
                            .mesh,
                    )?;
                    glbs.push(start.elapsed());
                } else {
                    frame(farol_mesh_xml::load(&course)?)?;
                    xmls.push(start.elapsed());
                }
            }
        }
        glbs.sort();
        xmls.sort();
        let (t_glb, t_xml) = (glbs[1], xmls[1]);
        println!(
            "| {} | {:.0} | {:.0} | {:.2} |",
            backend.label(),
            ms(t_glb),
            ms(t_xml),
            ratio_of(t_glb, t_xml)
        );
    }
    Ok(())
}
