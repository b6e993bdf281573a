//! Practice 6's particle cost: 10,000 live particles in one emitter, the
//! CPU's share of a frame (simulate one step, write the stream facing the
//! camera, upload it), against a baseline measured in the same process: a
//! plain copy of as many bytes as the stream holds.

use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use farol_core::glam::{Mat4, Vec3};
use farol_core::{Emitter, Material};

/// Live particles in the scenario.
pub const LIVE: usize = 10_000;
/// The simulation step the scenario advances by.
pub const STEP: f32 = 1.0 / 60.0;

/// An emitter in its steady state with about [`LIVE`] particles: lifetime
/// 2 s, made at `LIVE / 2` a second, flying out in every direction.
pub fn steady_emitter() -> Result<Emitter> {
    let mut material = Material::new();
    material.set_lighting(false);
    material.set_depth_write(false);
    let mut e = Emitter::new(material, true);
    e.set_rate(LIVE as f32 / 2.0, LIVE as f32 / 2.0)?;
    e.set_lifetime(2.0, 2.0)?;
    e.set_velocity(Vec3::splat(-3.0), Vec3::splat(3.0))?;
    e.set_spin_velocity(-90.0, 90.0)?;
    e.set_scale(0.05, 0.1)?;
    e.set_seed(1);
    // Three seconds: past one lifetime, the count steady.
    for _ in 0..180 {
        e.update(STEP, Vec3::ZERO);
    }
    Ok(e)
}

/// The camera the stream faces.
pub fn view() -> Mat4 {
    farol_core::glam::camera::rh::view::look_at_mat4(Vec3::new(0.0, 5.0, 20.0), Vec3::ZERO, Vec3::Y)
}

/// Median per-frame times of each part of the CPU's work on particles.
#[derive(Debug, Clone, Copy)]
pub struct ParticleCosts {
    /// Particles live during the measurement (the last frame's).
    pub live: usize,
    /// Bytes the stream holds (vertices, colours, indices).
    pub stream_bytes: usize,
    /// `Emitter::update` by one step: make, move, turn, fade, drop the dead.
    pub simulate: Duration,
    /// `Emitter::write_stream`: sort far to near, four corners facing the
    /// camera and one colour a particle.
    pub write: Duration,
    /// The GL renderer's upload of the stream (`glBufferSubData` of its
    /// three buffers).
    pub gl_upload: Duration,
    /// The baseline: copying `stream_bytes` from one buffer to another.
    pub copy: Duration,
}

impl ParticleCosts {
    /// Simulation, stream and GL upload together.
    pub fn total(&self) -> Duration {
        self.simulate + self.write + self.gl_upload
    }
}

fn median(mut times: Vec<Duration>) -> Duration {
    times.sort();
    times[times.len() / 2]
}

/// Measures [`ParticleCosts`] over `frames` frames, the parts interleaved
/// frame by frame.
pub fn particle_costs(frames: usize) -> Result<ParticleCosts> {
    let mut emitter = steady_emitter()?;
    let view = view();
    let gl = farol_gl::HeadlessGl::new()?;
    let stream = emitter
        .write_stream(0, &view)
        .context("the emitter has particles")?
        .clone();
    let mut gpu = farol_gl::GpuBuffer::new(gl.gl.clone(), &stream)?;
    let stream_bytes = size_of_val(stream.vertices())
        + stream.colors().map_or(0, size_of_val)
        + size_of_val(stream.indices());
    drop(stream);
    let source = vec![1u8; stream_bytes];
    let mut sink = vec![0u8; stream_bytes];
    let (mut simulate, mut write, mut upload, mut copy) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut live = 0;
    for _ in 0..frames {
        let t = Instant::now();
        emitter.update(STEP, Vec3::ZERO);
        simulate.push(t.elapsed());

        let t = Instant::now();
        let stream = emitter.write_stream(0, &view).context("particles")?;
        write.push(t.elapsed());
        live = stream.vertices().len() / 4;

        let t = Instant::now();
        gpu.rewrite(stream)?;
        // SAFETY: a plain query on the current context.
        unsafe { glow::HasContext::finish(&*gl.gl) };
        upload.push(t.elapsed());

        let t = Instant::now();
        sink.copy_from_slice(std::hint::black_box(&source));
        std::hint::black_box(&mut sink);
        copy.push(t.elapsed());
    }
    Ok(ParticleCosts {
        live,
        stream_bytes,
        simulate: median(simulate),
        write: median(write),
        gl_upload: median(upload),
        copy: median(copy),
    })
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn the_scenario_holds_ten_thousand_particles() {
        let mut e = steady_emitter().unwrap();
        let n = e.particles().len();
        assert!((9_900..=10_100).contains(&n), "{n}");
        let s = e.write_stream(0, &view()).unwrap();
        assert_eq!(s.vertices().len(), 4 * n);
    }
}
