//! `farol`: the command line of the farol engine.

#[cfg(feature = "bench")]
use farol::bench;
use farol::{backend, check, convert, demo, info, render, standins, viewer};

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// farol — a small, exact 3D engine for the course's practices.
#[derive(Parser)]
#[command(name = "farol", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Window or headless output, shared by `demo` and `view`.
#[derive(clap::Args, Debug, Clone)]
struct ShowArgs {
    /// The backend to draw with.
    #[arg(long, value_enum, default_value_t = backend::Backend::DEFAULT)]
    backend: backend::Backend,
    /// Window or image size, WIDTHxHEIGHT.
    #[arg(long, default_value = "800x600", value_parser = farol::parse_size)]
    size: (u32, u32),
    /// Render offscreen (no window) to --out.
    #[arg(long)]
    headless: bool,
    /// Stop after this many frames (headless default: 90, three seconds at
    /// 30 fps; `farol view` to a .png: 1, since nothing in a view moves).
    #[arg(long)]
    frames: Option<u32>,
    /// Headless output: a .png (the last frame) or a .gif (every frame).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Where F12 writes a window's screenshots (PNG, the frame without the
    /// lab's panel).
    #[arg(long, default_value = ".")]
    screenshot_dir: PathBuf,
    /// Open the window with the lab's panel shown (Tab or F1 toggles it).
    #[arg(long)]
    lab: bool,
    /// Draw with the shaders of DIR (laid out as farol's shaders/: glsl/,
    /// wgsl/) and reload them whenever one is saved (a broken one is
    /// reported, and the last good ones keep drawing); `--shaders` alone
    /// watches ./shaders, the shipped ones of a checkout.
    #[arg(long, value_name = "DIR", num_args = 0..=1, default_missing_value = "shaders")]
    shaders: Option<PathBuf>,
}

fn parse_view(s: &str) -> Result<farol_core::DebugView, String> {
    farol_core::DebugView::from_name(s).ok_or_else(|| {
        let names: Vec<_> = farol_core::DebugView::ALL
            .iter()
            .map(|v| v.name())
            .collect();
        format!("{s:?}: a view of {}", names.join(", "))
    })
}

fn parse_time(s: &str) -> Result<f32, String> {
    let t: f32 = s.trim().parse().map_err(|e| format!("{s:?}: {e}"))?;
    if (0.0..=86_400.0).contains(&t) {
        Ok(t)
    } else {
        Err(format!("{s:?}: a time from 0 to 86400 seconds"))
    }
}

impl ShowArgs {
    fn options(
        &self,
        title: &str,
        default_out: &str,
        headlight: bool,
        still: bool,
    ) -> viewer::ViewOptions {
        viewer::ViewOptions {
            backend: self.backend,
            size: self.size,
            headless: self.headless,
            frames: self.frames,
            out: self.out.clone(),
            title: title.to_owned(),
            default_out: PathBuf::from(default_out),
            headlight,
            still,
            screenshot_dir: self.screenshot_dir.clone(),
            lab: self.lab,
            shaders: self.shaders.clone(),
            scene: None,
        }
    }
}

#[derive(Subcommand)]
enum Command {
    /// A course practice: p5, the lit bunny with an orbiting red light (the
    /// default); p6, a column with smoke and a flame; p7, a sky, reflection,
    /// refraction and a normal map; p8, shadows under a turning sun; p9, a
    /// skinned tentacle; lights, `--count` ranged lights over a floor of
    /// bunnies (mouse: left-drag orbit, right-drag pan, wheel zoom;
    /// keys: Tab or F1 shows the lab's panel, F12 writes a screenshot, 1/2 toggle
    /// the lights, m shows the shadow map, p pauses the
    /// skeletons, . steps one frame and b shows the bones, space pauses, Esc
    /// quits).
    Demo {
        /// The practice.
        #[arg(value_enum, default_value_t = demo::Practice::P5)]
        practice: demo::Practice,
        #[command(flatten)]
        show: ShowArgs,
        /// Show this .msh.xml or glTF file instead of the practice's first model.
        #[arg(long)]
        mesh: Option<PathBuf>,
        /// Use the course's own files from this folder (a course `data/`
        /// folder, the course's file names) instead of farol's stand-ins.
        #[arg(long, value_name = "DIR")]
        course_data: Option<PathBuf>,
        /// Seed of the particle emitters.
        #[arg(long)]
        seed: Option<u64>,
        /// The `lights` demo's light count (1 to 4096; default 256).
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..=4096))]
        count: Option<u32>,
    },
    /// Show any .msh.xml, glTF (.gltf, .glb) or .obj file under a headlight
    /// and ambient 0.2.
    View {
        /// The mesh file.
        file: PathBuf,
        #[command(flatten)]
        show: ShowArgs,
    },
    /// Describe .msh.xml and glTF files: per buffer, counts, attributes,
    /// material and textures (for glTF, what each node and material became).
    Info {
        /// The files to describe.
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
    #[cfg(feature = "bench")]
    /// Print the benchmark tables (loader, engine overhead against bare
    /// programs, light scaling, CPU cost of a frame, time to first frame).
    Bench {
        /// Fewer rounds: a quick look, noisier.
        #[arg(long)]
        quick: bool,
        /// Only these tables (repeatable); all of them when not given.
        #[arg(long, value_enum)]
        only: Vec<bench::Table>,
        /// Only these GPU backends (repeatable); all three when not given.
        #[arg(long, value_enum)]
        backend: Vec<backend::Backend>,
    },
    /// Convert an OBJ or glTF file to the course's .msh.xml (smooth normals
    /// where an OBJ has none; a glTF's bones and images kept), or a .msh.xml
    /// to a .glb.
    Convert {
        /// The OBJ, glTF (.gltf, .glb) or .msh.xml file.
        input: PathBuf,
        /// The .msh.xml or .glb file to write.
        output: PathBuf,
    },
    /// Render one frame of a scene file (TOML) headless, to a PNG.
    Render {
        /// The scene file.
        scene: PathBuf,
        /// The backend to draw with.
        #[arg(long, value_enum, default_value_t = backend::Backend::DEFAULT)]
        backend: backend::Backend,
        /// The PNG to write.
        #[arg(long, default_value = "render.png")]
        out: PathBuf,
        /// Advance the scene's animations to this time, in seconds (0 to
        /// 86400: particles advance in fixed steps, so a day is 5,184,000).
        #[arg(long, default_value_t = 0.0, value_parser = parse_time)]
        time: f32,
        /// Seed of the particle emitters (replaces the scene's `world.seed`).
        #[arg(long)]
        seed: Option<u64>,
        /// Also write the frame's shadow map (Practice 8) to this PNG, its
        /// depth as grey, one pixel a texel.
        #[arg(long)]
        depth_map: Option<PathBuf>,
        /// Draw a debug view instead of the shading: normals, world-normals,
        /// tangents, uvs, depth (linear, near black, far white), overdraw,
        /// bone-weight, shadow-texels, light-count (each pixel's cluster, as
        /// a heat map) or wireframe (over the shading).
        #[arg(long, value_parser = parse_view)]
        view: Option<farol_core::DebugView>,
        /// The bone whose weight `--view bone-weight` shows (its index).
        #[arg(long, default_value_t = 0)]
        bone: u32,
    },
    /// Check a student's shaders against the formula: each scene drawn with
    /// the shaders of DIR and by the CPU reference, compared pixel by
    /// pixel; PNGs and a page per scene in --out, a table, a hint where a
    /// known mistake fits. Exit status 0 when every scene passes, 1 if not.
    Check {
        /// The shader folder (laid out as farol's shaders/: glsl/, wgsl/; a
        /// file it lacks is the shipped one).
        #[arg(long, value_name = "DIR")]
        shaders: PathBuf,
        /// Scene files (default: the practices' and the conformance scenes
        /// that show the known mistakes).
        scenes: Vec<PathBuf>,
        /// The backend (default: gl when DIR has glsl/, else wgpu).
        #[arg(long, value_enum)]
        backend: Option<backend::Backend>,
        /// Where the images and pages go.
        #[arg(long, default_value = "farol-check")]
        out: PathBuf,
        /// The time the given scenes are drawn at, in seconds.
        #[arg(long, default_value_t = 0.0, value_parser = parse_time)]
        time: f32,
    },
    /// Write farol's stand-ins for the course's files (Practice 6's column,
    /// smoke and flame, Practice 7's sky and models, Practice 8's scene and
    /// texture) into DIR; `data/` holds these.
    Standins {
        /// Where to write them.
        dir: PathBuf,
    },
}

fn main() -> ExitCode {
    quiet_device_select();
    // wgpu-hal reports the EGL platforms it tries and abandons as errors; the
    // real failures reach farol through wgpu's error handler. RUST_LOG overrides.
    env_logger::Builder::from_env(
        env_logger::Env::default().default_filter_or("warn,wgpu_hal=off"),
    )
    .format(|buf, record| {
        use std::io::Write;
        let level = record.level().as_str().to_ascii_lowercase();
        // Name the crate when the message is not farol's own.
        let target = record.target();
        if target.starts_with("farol") {
            writeln!(buf, "farol: {level}: {}", record.args())
        } else {
            let krate = target.split("::").next().unwrap_or(target);
            writeln!(buf, "farol: {level} ({krate}): {}", record.args())
        }
    })
    .init();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Info { files } => info::run(&files, &mut std::io::stdout().lock()),
        Command::Convert { input, output } => convert::run(&input, &output),
        #[cfg(feature = "bench")]
        Command::Bench {
            quick,
            only,
            backend,
        } => bench::run(quick, &only, &backend),
        Command::Demo {
            practice,
            show,
            mesh,
            course_data,
            seed,
            count,
        } => {
            let options = demo::DemoOptions {
                mesh: mesh.as_deref(),
                course_data: course_data.as_deref(),
                seed,
                count: count.map_or(0, |c| c as usize),
            };
            demo::demo_scene(practice, &options, show.size).and_then(|(path, file)| {
                let world = file.build(&path, 0.0)?.world;
                let mut view = show.options(practice.title(), practice.default_out(), false, false);
                view.scene = Some((path, file));
                viewer::run(world, view)
            })
        }
        Command::Standins { dir } => standins::write_all(&dir).map(|files| {
            for f in files {
                println!("{}", f.display());
            }
        }),
        Command::View { file, show } => demo::view_world(&file, show.size).and_then(|w| {
            viewer::run(
                w,
                show.options(
                    &format!("farol — {}", file.display()),
                    "farol-view.gif",
                    true,
                    true,
                ),
            )
        }),
        Command::Render {
            scene,
            backend,
            out,
            time,
            seed,
            depth_map,
            view,
            bone,
        } => render::run(
            &scene,
            backend,
            &out,
            render::Options {
                time,
                seed,
                depth_map: depth_map.as_deref(),
                view,
                bone,
            },
        ),
        Command::Check {
            shaders,
            scenes,
            backend,
            out,
            time,
        } => {
            let opts = check::Options {
                shaders,
                scenes,
                backend,
                out,
                time,
            };
            match check::run(&opts) {
                Ok(true) => Ok(()),
                Ok(false) => return ExitCode::FAILURE,
                Err(e) => Err(e),
            }
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("farol: error: {}", error_line(&e));
            ExitCode::FAILURE
        }
    }
}

/// Mesa's Vulkan device-select layer prints `error: XDG_RUNTIME_DIR is
/// invalid or not set in the environment.` a dozen times on machines without
/// that variable (CI, servers). It is harmless, and `NODEVICE_SELECT=1` turns
/// the layer off; farol sets it for itself unless the user chose a value.
/// It must happen before any Vulkan loader runs, which is why it is the first
/// thing `main` does.
fn quiet_device_select() {
    if std::env::var_os("NODEVICE_SELECT").is_none() {
        // SAFETY: the first statement of `main`: no other thread exists yet
        // that could read the environment while it changes.
        unsafe { std::env::set_var("NODEVICE_SELECT", "1") };
    }
}

/// An error and its causes on one line, `outer: inner: …`, each cause said
/// once: a cause whose text the line already holds (a library error that
/// quotes its own source) is not printed again.
fn error_line(error: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in error.chain() {
        let text = cause.to_string();
        if line.contains(text.trim()) {
            continue;
        }
        if !line.is_empty() {
            line.push_str(": ");
        }
        line.push_str(text.trim_end());
    }
    line
}
