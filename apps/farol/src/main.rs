//! `farol`: the command line of the farol engine.

mod backend;
mod convert;
mod info;
mod render;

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

#[derive(Subcommand)]
enum Command {
    /// Describe .msh.xml files: per buffer, counts, attributes, material and textures.
    Info {
        /// The .msh.xml files to describe.
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
    /// Convert an OBJ file to the course's .msh.xml (smooth normals where it has none).
    Convert {
        /// The OBJ file.
        input: PathBuf,
        /// The .msh.xml file to write.
        output: PathBuf,
    },
    /// Render one frame of a scene file (TOML) headless, to a PNG.
    Render {
        /// The scene file.
        scene: PathBuf,
        /// The backend to draw with.
        #[arg(long, value_enum, default_value = "gl")]
        backend: backend::Backend,
        /// The PNG to write.
        #[arg(long, default_value = "render.png")]
        out: PathBuf,
        /// Advance the scene's animations to this time, in seconds.
        #[arg(long, default_value_t = 0.0)]
        time: f32,
    },
}

fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn"))
        .format(|buf, record| {
            use std::io::Write;
            let level = record.level().as_str().to_ascii_lowercase();
            writeln!(buf, "farol: {level}: {}", record.args())
        })
        .init();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Info { files } => info::run(&files, &mut std::io::stdout().lock()),
        Command::Convert { input, output } => convert::run(&input, &output),
        Command::Render {
            scene,
            backend,
            out,
            time,
        } => render::run(&scene, backend, &out, time),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("farol: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
