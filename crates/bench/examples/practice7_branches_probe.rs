//! Probe: what Practice 7's additions to the lighting shader cost the
//! Practice-5 frame, on GL: the bare program drawing the untextured bunny at
//! 800 × 600 with the shipped shader as farol draws it (`FAROL_MAPS 0`, the
//! `lighting` variant), and with its maps compiled in (`FAROL_MAPS 1`, the
//! `lighting-maps` variant), each against the shader as it was before
//! Practice 7 (`practice5_only/`). Interleaved frame by frame in one
//! process; ratio of per-frame medians, both orders of creation.
//!
//! `cargo run --release -p farol-bench --example practice7_branches_probe`

use farol_bench::bare::BareGl;
use farol_bench::{FrameRunner, interleave, practice5};

const P5_VERT: &str = include_str!("practice5_only/lighting.vert");
const P5_FRAG: &str = include_str!("practice5_only/lighting.frag");

fn main() -> anyhow::Result<()> {
    let mut world = practice5(800, 600)?;
    // The bare program defines FAROL_MAPS 0; the maps variant overrides it.
    let on = |s: &str| {
        s.replacen(
            "#ifndef FAROL_MAPS\n#define FAROL_MAPS 1\n#endif",
            "#undef FAROL_MAPS\n#define FAROL_MAPS 1",
            1,
        )
    };
    let (vert, frag) = (farol_gl::LIGHTING_VERT.text, farol_gl::LIGHTING_FRAG.text);
    let variants = [
        ("lighting (maps off)", vert.to_owned(), frag.to_owned()),
        ("lighting-maps", on(vert), on(frag)),
    ];
    for (name, vert, frag) in &variants {
        for p5_first in [false, true] {
            let make = |p5: bool| {
                if p5 {
                    BareGl::with_sources(&world, P5_VERT, P5_FRAG)
                } else {
                    BareGl::with_sources(&world, vert, frag)
                }
            };
            let first = make(p5_first)?;
            let second = make(!p5_first)?;
            let mut sides = if p5_first {
                [second, first]
            } else {
                [first, second]
            };
            let mut images = Vec::new();
            for s in &mut sides {
                s.frame(&mut world)?;
                images.push(s.read()?);
            }
            anyhow::ensure!(
                images[0] == images[1],
                "{name}: the shaders draw different pixels"
            );
            let times = interleave(2, 10, 300, |i| sides[i].frame(&mut world))?;
            let (now, before) = (times[0].median(), times[1].median());
            println!(
                "gl, {name} ({} first): {:.2} ms, the Practice-5 shader {:.2} ms, ratio {:.3}",
                if p5_first { "Practice 5" } else { "it" },
                now.as_secs_f64() * 1e3,
                before.as_secs_f64() * 1e3,
                now.as_secs_f64() / before.as_secs_f64()
            );
        }
    }
    Ok(())
}
