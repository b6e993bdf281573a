//! farol's front door for a program of your own: build a
//! `World` (`farol_core::World`) with the course's words (Model, Mesh,
//! Material, Light, Camera, Emitter, Framebuffer: `farol_core`), then
//! [`show`] it. The course's practices are written this way as examples
//! (`apps/farol/examples/`, `cargo run --example p5_lighting`).
//!
//! ```no_run
//! use std::sync::Arc;
//! use farol_core::glam::Vec3;
//! use farol_core::{Camera, Entity, Light, Viewport, World};
//!
//! let mut world = World::new();
//! let bunny = farol_mesh_xml::load(&farol::data("bunny.msh.xml"))?;
//! world.add(Entity::model("bunny", Arc::new(bunny)));
//! world.add(Entity::light("sun", Light::directional(Vec3::ONE, Vec3::ONE)));
//! let camera = Camera::perspective(60.0, 0.1, 100.0, Viewport::full(800, 600));
//! world.add(Entity::camera("eye", camera).with_position(Vec3::new(0.0, 1.0, 4.0)));
//! farol::show(world, "my first farol")?;
//! # Ok::<(), anyhow::Error>(())
//! ```
//!
//! The modules below are the `farol` command line's (hidden from these
//! docs): `show` is what a program of yours needs.

#[doc(hidden)]
pub mod backend;
#[cfg(feature = "bench")]
#[doc(hidden)]
pub mod bench;
#[doc(hidden)]
pub mod check;
#[doc(hidden)]
pub mod convert;
#[doc(hidden)]
pub mod demo;
#[doc(hidden)]
pub mod info;
#[doc(hidden)]
pub mod render;
#[doc(hidden)]
pub mod standins;
#[doc(hidden)]
pub mod viewer;

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use farol_core::World;

/// A file of farol's `data/` folder: the stand-ins for the course's
/// meshes and images (`data/README.md` says where each comes from).
pub fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../data")
        .join(name)
}

/// `WIDTHxHEIGHT` (or `WIDTHXHEIGHT`), each side 1 to 16384: the `--size`
/// of the `farol` command line and of [`show`].
pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or("expected WIDTHxHEIGHT, e.g. 800x600")?;
    let parse = |v: &str| {
        v.trim()
            .parse::<u32>()
            .ok()
            .filter(|&n| (1..=16384).contains(&n))
    };
    match (parse(w), parse(h)) {
        (Some(w), Some(h)) => Ok((w, h)),
        _ => Err(format!("{s:?}: each side must be 1..=16384")),
    }
}

/// Shows `world`: in a window titled `title` with the viewer's controls
/// (drag to orbit, the wheel to zoom, `L` for the lab's panel, Esc to
/// quit), or, with `--headless` or where there is no display, rendering
/// frames into an image. The program's arguments choose:
///
/// - `--backend NAME`: `gl`, `wgpu` (Vulkan), `wgpu-gl` or `reference`;
/// - `--size WxH`: the window or image size (default 800x600);
/// - `--headless`, `--frames N` (default 90) and `--out FILE` (`.png`: the
///   last frame; `.gif`: all of them; default `TITLE.png` where `TITLE` is
///   `title` in lowercase with dashes).
///
/// An argument it does not know is an error naming it. The world moves by
/// its own updates (`Entity::with_update`, emitters, animations), 1/30 s a
/// frame.
pub fn show(world: World, title: &str) -> Result<()> {
    let mut options = viewer::ViewOptions {
        backend: backend::Backend::DEFAULT,
        size: (800, 600),
        headless: false,
        frames: None,
        out: None,
        title: title.to_owned(),
        default_out: PathBuf::from(format!(
            "{}.png",
            title
                .to_lowercase()
                .split(|c: char| !c.is_alphanumeric())
                .filter(|w| !w.is_empty())
                .collect::<Vec<_>>()
                .join("-")
        )),
        headlight: false,
        still: false,
        screenshot_dir: PathBuf::from("."),
        lab: false,
        shaders: None,
        scene: None,
    };
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        let mut value = |what: &str| {
            args.next()
                .with_context(|| format!("{arg} needs {what} after it"))
        };
        match arg.as_str() {
            "--headless" => options.headless = true,
            "--backend" => {
                let name = value("a backend's name")?;
                options.backend = backend::Backend::from_name(&name)
                    .with_context(|| format!("--backend {name}: no such backend"))?;
            }
            "--size" => {
                let size = value("WIDTHxHEIGHT")?;
                options.size = parse_size(&size).map_err(|e| anyhow::anyhow!("--size {e}"))?;
            }
            "--frames" => {
                let n = value("a number")?;
                options.frames = Some(n.parse().with_context(|| format!("--frames {n}"))?);
            }
            "--out" => options.out = Some(PathBuf::from(value("a file")?)),
            other => bail!(
                "{other}: not an argument of farol::show (--backend, --size, --headless, --frames, --out)"
            ),
        }
    }
    viewer::run(world, options)
}
