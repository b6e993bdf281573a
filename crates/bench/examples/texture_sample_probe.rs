//! Probe: the Practice-5 frame (untextured bunny) on farol-wgpu with the WGSL
//! fragment stage sampling the texture always (the white stand-in for
//! untextured materials) against sampling only when `useTexture == 1`.
//! Interleaved frame by frame in one process; ratio of per-frame medians.
//!
//! `cargo run --release -p farol-bench --example texture_sample_probe`

use farol_bench::{FrameBackend, interleave, practice5};

const ALWAYS: &str = "    let texel = textureSample(texImage, texSampler, in.ftex);
    if (u.useTexture == 1) {
        base = base * texel;
    }";
const WHEN_TEXTURED: &str = "    if (u.useTexture == 1) {
        base = base * textureSample(texImage, texSampler, in.ftex);
    }";

fn main() -> anyhow::Result<()> {
    let (_, shipped) = farol_wgpu::builtin_source(farol_core::Builtin::Lighting);
    let shipped = shipped.as_str();
    let (always, when) = if shipped.contains(ALWAYS) {
        (shipped.to_string(), shipped.replace(ALWAYS, WHEN_TEXTURED))
    } else if shipped.contains(WHEN_TEXTURED) {
        (shipped.replace(WHEN_TEXTURED, ALWAYS), shipped.to_string())
    } else {
        anyhow::bail!("the shipped shader has neither form of the texture lookup");
    };
    let frames = 300;
    for backend in [FrameBackend::WgpuVulkan, FrameBackend::WgpuGl] {
        let mut world = practice5(800, 600)?;
        let mut sides = Vec::new();
        let mut handles = Vec::new();
        for source in [&always, &when] {
            let mut r = farol_wgpu::OffscreenRenderer::new(backend.wgpu_choice(), 800, 600)?;
            // add_program prepends core's MAX_LIGHTS itself.
            handles.push(r.renderer.add_program(&r.gpu, "probe.wgsl", source)?);
            sides.push(r);
        }
        anyhow::ensure!(handles[0] == handles[1]);
        world.set_default_shader(Some(handles[0]));
        let images: Vec<_> = sides
            .iter_mut()
            .map(|r| r.render(&mut world))
            .collect::<Result<_, _>>()?;
        anyhow::ensure!(
            images[0] == images[1],
            "the two shaders draw different pixels"
        );
        let times = interleave(2, 10, frames, |i| {
            sides[i].draw(&mut world)?;
            sides[i].finish()?;
            Ok(())
        })?;
        let (a, b) = (times[0].median(), times[1].median());
        println!(
            "{}: always {:.2} ms, only when textured {:.2} ms, ratio {:.3}",
            backend.name(),
            a.as_secs_f64() * 1e3,
            b.as_secs_f64() * 1e3,
            b.as_secs_f64() / a.as_secs_f64()
        );
    }
    Ok(())
}
