//! `cargo xtask`: the project's automation, in Rust so it runs wherever cargo does.
//!
//! - `cargo xtask test`: system packages, then `cargo fmt --check`, clippy with
//!   `-D warnings` (also on `farol` built with one backend or none, and on the
//!   fuzz targets, which are also built on stable), the API docs with no
//!   warning (`cargo doc`, `RUSTDOCFLAGS=-D warnings`), the whole test suite, and
//!   40-s fuzz smokes where a nightly toolchain exists (else a `SKIPPED` line,
//!   counted in the closing summary).
//! - `cargo xtask demo`: system packages, then the demo.

use std::env;
use std::process::{Command, ExitCode};

/// Debian packages the renderers load at run time (Mesa's CPU drivers, EGL,
/// Vulkan, and Xvfb for window tests). No -dev packages are needed.
const SYSTEM_PACKAGES: &[&str] = &[
    "mesa-vulkan-drivers",
    "libvulkan1",
    "xvfb",
    "xauth",
    "libegl1",
    "libegl-mesa0",
    "libgl1-mesa-dri",
    "libgles2",
    "libglx-mesa0",
    "libxkbcommon-x11-0",
];

fn main() -> ExitCode {
    let args: Vec<String> = env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("test") => test(&args[1..]),
        Some("demo") => demo(&args[1..]),
        Some("packages") => system_packages(),
        Some("bunny") => bunny(),
        Some("bench-three-d") => bench_three_d(&args[1..]),
        Some("bench-peers") => bench_peers(&args[1..]),
        _ => {
            eprintln!(
                "usage: cargo xtask <command>\n\n\
                 commands:\n  \
                 test      install what the tests need, then fmt --check, clippy -D warnings, docs, all tests\n  \
                 demo      install what the demo needs, then run `farol demo` (extra arguments pass through)\n  \
                 packages  install (or print the command for) the system packages only\n  \
                 bunny     re-make data/bunny.msh.xml from the npm package `bunny` (needs npm and the network)\n  \
                 bench-three-d [N ...]\n            \
                 build crates/bench/three-d (three-d 0.19, a separate program) and time it on the\n            \
                 many-lights scene at each count (default 16 64 256 1024; a window, under xvfb-run -a)\n  \
                 bench-peers [N ...]\n            \
                 farol-gl, the seed's program and three-d 0.19 on the bunny under N point lights\n            \
                 (default 2 10 66 256), each run in a process of its own, interleaved, three times:\n            \
                 a table of frame and first-frame medians and their ratios (cold shader cache)"
            );
            Err("no command given".into())
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask: {e}");
            ExitCode::FAILURE
        }
    }
}

type Result<T = ()> = std::result::Result<T, String>;

/// `cargo xtask bench-three-d [N ...]`: three-d 0.19 on farol's many-lights
/// scene (BENCHMARKS.md, "Many lights"), a program of its own in
/// `crates/bench/three-d` (its own lock file; three-d is no dependency of
/// farol), each count in its own process with 20 minutes to finish.
fn bench_three_d(counts: &[String]) -> Result {
    let root = env::var("CARGO_MANIFEST_DIR").map_or_else(|_| ".".into(), |d| format!("{d}/.."));
    let program = build_three_d(&root)?;
    let bunny = format!("{root}/data/bunny.msh.xml");
    let defaults = ["16", "64", "256", "1024"].map(String::from);
    let counts = if counts.is_empty() {
        &defaults[..]
    } else {
        counts
    };
    for n in counts {
        let status = Command::new("timeout")
            .args(["1200", "xvfb-run", "-a", &program, n, &bunny])
            .env("NODEVICE_SELECT", "1")
            .status()
            .map_err(|e| format!("timeout xvfb-run: {e}"))?;
        if !status.success() {
            println!("three-d 0.19, {n} lights: no frame ({status})");
        }
    }
    Ok(())
}

/// Builds three-d's program (`crates/bench/three-d`, its own lock file and
/// target directory) and returns its path.
fn build_three_d(root: &str) -> Result<String> {
    let dir = format!("{root}/crates/bench/three-d");
    let target = format!("{root}/target/three-d");
    run(
        "cargo",
        &[
            "build",
            "--release",
            "--manifest-path",
            &format!("{dir}/Cargo.toml"),
            "--target-dir",
            &target,
        ],
    )?;
    Ok(format!("{target}/release/farol-three-d-lights"))
}

/// `cargo xtask bench-peers [N ...]`: farol-gl, the seed's program
/// (`farol_bench::seed`) and three-d 0.19 on the peers' scene
/// (`farol_bench::peers_scene`) at each light count, each side a process of
/// its own (a cold first frame; `MESA_SHADER_CACHE_DISABLE=true`), the sides
/// interleaved and their order rotated from one count and one repetition to
/// the next, three repetitions. Prints a table of the medians of each side
/// and the ratios; asserts nothing (BENCHMARKS.md keeps the table).
fn bench_peers(counts: &[String]) -> Result {
    let root = env::var("CARGO_MANIFEST_DIR").map_or_else(|_| ".".into(), |d| format!("{d}/.."));
    run(
        &cargo(),
        &[
            "build",
            "--release",
            "-p",
            "farol-bench",
            "--example",
            "peer",
        ],
    )?;
    let peer = format!("{root}/target/release/examples/peer");
    let three_d = build_three_d(&root)?;
    let bunny = format!("{root}/data/bunny.msh.xml");
    let defaults = ["2", "10", "66", "256"].map(String::from);
    let counts = if counts.is_empty() {
        &defaults[..]
    } else {
        counts
    };
    // (frame, first frame) in ms, per count and side: farol, the seed,
    // three-d, and the seed with farol's lights[16] (at 16 lights or fewer).
    const SIDES: [&str; 4] = ["farol", "seed", "three-d", "seed-16"];
    let mut results: Vec<[Vec<(f64, f64)>; 4]> =
        counts.iter().map(|_| Default::default()).collect();
    const REPETITIONS: usize = 3;
    for rep in 0..REPETITIONS {
        for (c, n) in counts.iter().enumerate() {
            let sides = if n.parse::<usize>().is_ok_and(|n| n <= 16) {
                4
            } else {
                3
            };
            for k in 0..sides {
                let side = (k + c + rep) % sides;
                let (program, args): (&str, Vec<&str>) = match side {
                    2 => ("xvfb-run", vec!["-a", &three_d, n, &bunny]),
                    _ => (&peer, vec![SIDES[side], n]),
                };
                let out = Command::new("timeout")
                    .arg("1200")
                    .arg(program)
                    .args(&args)
                    .env("NODEVICE_SELECT", "1")
                    .env("MESA_SHADER_CACHE_DISABLE", "true")
                    .output()
                    .map_err(|e| format!("cannot start {program}: {e}"))?;
                let text = String::from_utf8_lossy(&out.stdout);
                let numbers: Vec<f64> = text
                    .split(|ch: char| !(ch.is_ascii_digit() || ch == '.'))
                    .filter_map(|w| w.parse().ok())
                    .collect();
                // peer: "first F median M"; three-d: "three-d 0.19, N lights:
                // first frame F ms, median M ms".
                let (first, frame) = match numbers.as_slice() {
                    [.., f, m] if out.status.success() => (*f, *m),
                    _ => {
                        return Err(format!(
                            "{program} {}: no times ({}): {text}{}",
                            args.join(" "),
                            out.status,
                            String::from_utf8_lossy(&out.stderr)
                        ));
                    }
                };
                eprintln!(
                    "xtask: {} lights, {}: frame {frame:.2} ms, first {first:.0} ms",
                    n, SIDES[side]
                );
                results[c][side].push((frame, first));
            }
        }
    }
    let median = |v: &[(f64, f64)], pick: fn(&(f64, f64)) -> f64| {
        let mut x: Vec<f64> = v.iter().map(pick).collect();
        x.sort_by(f64::total_cmp);
        (x[(x.len() - 1) / 2] + x[x.len() / 2]) / 2.0
    };
    println!(
        "\n## Peers: the bunny at 800×600 under N point lights, farol-gl, the seed's program, three-d 0.19\n"
    );
    println!(
        "Each side a process of its own, cold shader cache, {REPETITIONS} runs interleaved; medians of the runs, in ms.\n"
    );
    println!(
        "| lights | farol frame | seed frame | seed, lights[16] | three-d frame | farol / seed | three-d / farol | farol first | seed first | three-d first | farol first / seed first |"
    );
    println!("| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |");
    for (c, n) in counts.iter().enumerate() {
        let [f, s, t, s16] = &results[c];
        let frame = |v: &[(f64, f64)]| median(v, |x| x.0);
        let first = |v: &[(f64, f64)]| median(v, |x| x.1);
        let s16 = if s16.is_empty() {
            "—".to_owned()
        } else {
            format!("{:.2}", frame(s16))
        };
        println!(
            "| {n} | {:.2} | {:.2} | {s16} | {:.2} | {:.2} | {:.2} | {:.0} | {:.0} | {:.0} | {:.2} |",
            frame(f),
            frame(s),
            frame(t),
            frame(f) / frame(s),
            frame(t) / frame(f),
            first(f),
            first(s),
            first(t),
            first(f) / first(s)
        );
    }
    Ok(())
}

fn run(program: &str, args: &[&str]) -> Result {
    run_with(program, args, &[])
}

/// [`run`], with `vars` set in the program's environment too.
fn run_with(program: &str, args: &[&str], vars: &[(&str, &str)]) -> Result {
    let shown: String = vars.iter().map(|(k, v)| format!("{k}={v:?} ")).collect();
    eprintln!("xtask: running {shown}{program} {}", args.join(" "));
    let status = Command::new(program)
        .args(args)
        .env("NODEVICE_SELECT", "1")
        .envs(vars.iter().copied())
        .status()
        .map_err(|e| format!("cannot start {program}: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("`{program} {}` failed ({status})", args.join(" ")))
    }
}

fn cargo() -> String {
    env::var("CARGO").unwrap_or_else(|_| "cargo".into())
}

fn missing_packages() -> Vec<&'static str> {
    SYSTEM_PACKAGES
        .iter()
        .copied()
        .filter(|p| {
            let out = Command::new("dpkg-query")
                .args(["-W", "-f=${db:Status-Status}", p])
                .output();
            !matches!(out, Ok(o) if o.status.success() && o.stdout == b"installed")
        })
        .collect()
}

fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

/// Installs the missing system packages through apt when running as root;
/// otherwise prints the exact command and fails.
fn system_packages() -> Result {
    if Command::new("dpkg-query")
        .arg("--version")
        .output()
        .is_err()
    {
        eprintln!(
            "xtask: not a Debian-based system; make sure Mesa's EGL/Vulkan drivers and Xvfb are installed"
        );
        return Ok(());
    }
    let missing = missing_packages();
    if missing.is_empty() {
        return Ok(());
    }
    let list = missing.join(" ");
    if !is_root() {
        return Err(format!(
            "missing system packages; install them with:\n  sudo apt-get update && sudo apt-get install -y --no-install-recommends {list}"
        ));
    }
    eprintln!("xtask: installing {list}");
    let apt = |args: &[&str]| -> Result {
        let status = Command::new("apt-get")
            .args(args)
            .env("DEBIAN_FRONTEND", "noninteractive")
            .status()
            .map_err(|e| format!("cannot run apt-get: {e}"))?;
        status
            .success()
            .then_some(())
            .ok_or_else(|| format!("apt-get {} failed", args.join(" ")))
    };
    apt(&["update", "-qq"])?;
    let mut install = vec!["install", "-y", "-qq", "--no-install-recommends"];
    install.extend(&missing);
    apt(&install)
}

/// The Khronos glTF-Validator's npm package the tests run on node (its
/// version pinned), installed under `target/gltf-validator/` when npm is
/// there and it is not; without npm, the test that needs it says SKIPPED.
const GLTF_VALIDATOR: &str = "gltf-validator@2.0.0-dev.3.10";

fn gltf_validator() -> Result {
    let dir = std::path::Path::new("target/gltf-validator");
    if dir.join("node_modules/gltf-validator").is_dir() {
        return Ok(());
    }
    let has_npm = Command::new("npm")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !has_npm {
        eprintln!("xtask: no npm: the glTF-Validator test will say SKIPPED");
        return Ok(());
    }
    std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
    run(
        "npm",
        &[
            "install",
            "--silent",
            "--no-audit",
            "--no-fund",
            "--prefix",
            "target/gltf-validator",
            GLTF_VALIDATOR,
        ],
    )
}

fn rust_components() -> Result {
    let has = |sub: &str| {
        Command::new(cargo())
            .args([sub, "--version"])
            .output()
            .is_ok_and(|o| o.status.success())
    };
    if !has("fmt") || !has("clippy") {
        run("rustup", &["component", "add", "rustfmt", "clippy"])?;
    }
    Ok(())
}

fn test(extra: &[String]) -> Result {
    let mut steps = Steps::default();
    steps.time("system packages", system_packages)?;
    steps.time("the glTF-Validator (npm)", gltf_validator)?;
    rust_components()?;
    disk_space();
    let cargo = cargo();
    steps.time("fmt --check", || {
        run(&cargo, &["fmt", "--all", "--", "--check"])
    })?;
    steps.time("clippy (workspace)", || {
        run(
            &cargo,
            &[
                "clippy",
                "--workspace",
                "--all-targets",
                "--",
                "-D",
                "warnings",
            ],
        )
    })?;
    steps.time(
        "clippy and tree (farol with gl / wgpu / neither)",
        backend_features,
    )?;
    steps.time("docs", docs)?;
    steps.time("fuzz targets built on stable", fuzz_compiles)?;
    let mut args = vec!["test", "--workspace"];
    args.extend(extra.iter().map(String::as_str));
    // Tests that skip (the glTF samples, absent on a newcomer's machine)
    // say so with a file here (farol_conformance::skipped).
    let skipped_dir =
        std::path::Path::new(&env::var("CARGO_TARGET_DIR").unwrap_or_else(|_| "target".into()))
            .join("farol-skipped");
    let _ = std::fs::remove_dir_all(&skipped_dir);
    steps.time("test suite (build and run)", || run(&cargo, &args))?;
    let mut skipped: Vec<String> = std::fs::read_dir(&skipped_dir)
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| std::fs::read_to_string(e.path()).ok())
        .collect();
    skipped.sort();
    skipped.extend(steps.time("fuzz smokes", fuzz_smoke)?);
    for s in &skipped {
        eprintln!("xtask: SKIPPED: {s}");
    }
    steps.print();
    eprintln!(
        "xtask: every check passed: fmt, clippy (workspace, farol with gl / wgpu / neither, fuzz \
         targets), the docs with no warning, the fuzz targets built on stable, the test suite, \
         fuzz smokes; {} skipped{}",
        skipped.len(),
        if skipped.is_empty() {
            String::new()
        } else {
            format!(" ({})", skipped.join("; "))
        }
    );
    Ok(())
}

/// The wall-clock time of each step of `cargo xtask test`, in order.
#[derive(Default)]
struct Steps(Vec<(&'static str, std::time::Duration)>);

impl Steps {
    /// Runs `step`, recording how long it took (failed or not).
    fn time<T>(&mut self, name: &'static str, step: impl FnOnce() -> Result<T>) -> Result<T> {
        let start = std::time::Instant::now();
        let result = step();
        self.0.push((name, start.elapsed()));
        if result.is_err() {
            self.print();
        }
        result
    }

    /// Prints each step's time and the total.
    fn print(&self) {
        let total: std::time::Duration = self.0.iter().map(|(_, d)| *d).sum();
        for (name, d) in &self.0 {
            eprintln!("xtask: step {:>7.1} s  {name}", d.as_secs_f64());
        }
        eprintln!("xtask: step {:>7.1} s  in all", total.as_secs_f64());
    }
}

/// The API docs as `cargo doc` builds them, every warning an error (a
/// broken intra-doc link fails): the workspace's, and the lab's without its
/// window features, whose links must not name the windows' items then.
fn docs() -> Result {
    let cargo = cargo();
    let deny = [("RUSTDOCFLAGS", "-D warnings")];
    run_with(&cargo, &["doc", "--workspace", "--no-deps"], &deny)?;
    run_with(&cargo, &["doc", "-p", "farol-lab", "--no-deps"], &deny)
}

/// The fuzz targets (`fuzz/`, a workspace of its own) on the stable
/// toolchain, in every run: formatted, built and clippy-clean, so they cannot
/// rot where no nightly toolchain runs them.
fn fuzz_compiles() -> Result {
    let cargo = cargo();
    let manifest = ["--manifest-path", "fuzz/Cargo.toml"];
    run(
        &cargo,
        &[&["fmt"][..], &manifest, &["--", "--check"]].concat(),
    )?;
    run(&cargo, &[&["build"][..], &manifest, &["--bins"]].concat())?;
    run(
        &cargo,
        &[
            &["clippy"][..],
            &manifest,
            &["--all-targets", "--", "-D", "warnings"],
        ]
        .concat(),
    )
}

/// Disk a cold `cargo xtask test` fills under `target/` and `fuzz/target/`,
/// in GiB, as measured from a clean clone (see ARCHITECTURE.md, "CI").
const COLD_TEST_BUILD_GIB: f64 = 4.0;

/// Says how much disk is free where cargo builds, and warns when a cold
/// build would not fit: a full disk otherwise shows up as a linker's bus
/// error deep in the build.
fn disk_space() {
    let target = env::var("CARGO_TARGET_DIR").unwrap_or_else(|_| ".".into());
    let Ok(out) = Command::new("df").args(["-Pk", &target]).output() else {
        return;
    };
    // POSIX `df -P`: a header, then "device blocks used available capacity mount".
    let text = String::from_utf8_lossy(&out.stdout);
    let available_kib = text
        .lines()
        .nth(1)
        .and_then(|l| l.split_whitespace().nth(3))
        .and_then(|n| n.parse::<f64>().ok());
    let Some(available_kib) = available_kib else {
        return;
    };
    let free_gib = available_kib / (1024.0 * 1024.0);
    if free_gib < COLD_TEST_BUILD_GIB {
        eprintln!(
            "xtask: warning: {free_gib:.1} GiB free on the disk under {target}; a cold test \
             build needs about {COLD_TEST_BUILD_GIB} GiB (cargo clean frees the old one)"
        );
    } else {
        eprintln!("xtask: {free_gib:.1} GiB free for the build");
    }
}

/// The `farol` builds with fewer backends, and the crates each must leave out.
const FEATURE_SETS: [(&str, &[&str]); 3] = [
    ("gl", &["farol-wgpu", "wgpu"]),
    ("wgpu", &["farol-gl", "glutin"]),
    ("", &["farol-gl", "farol-wgpu", "wgpu", "glutin"]),
];

/// Shows that a backend is chosen by cargo feature: `farol` with only `gl`,
/// only `wgpu` or neither passes clippy, and its dependency tree holds no
/// crate of the backend left out.
fn backend_features() -> Result {
    let cargo = cargo();
    for (features, absent) in FEATURE_SETS {
        let mut args = vec!["-p", "farol", "--no-default-features"];
        if !features.is_empty() {
            args.extend(["--features", features]);
        }
        let clippy = [&["clippy"][..], &args, &["--", "-D", "warnings"]].concat();
        run(&cargo, &clippy)?;
        let tree = Command::new(&cargo)
            .args([
                "tree", "-e", "normal", "--prefix", "none", "--format", "{p}",
            ])
            .args(&args)
            .output()
            .map_err(|e| format!("cannot run cargo tree: {e}"))?;
        if !tree.status.success() {
            return Err(format!(
                "cargo tree failed: {}",
                String::from_utf8_lossy(&tree.stderr)
            ));
        }
        let tree = String::from_utf8_lossy(&tree.stdout);
        // "name vX.Y.Z", with " (*)" where a crate is listed again.
        let crates: std::collections::BTreeSet<(&str, &str)> = tree
            .lines()
            .filter_map(|l| {
                let mut words = l.split_whitespace();
                Some((words.next()?, words.next()?))
            })
            .collect();
        if let Some(found) = absent
            .iter()
            .find(|a| crates.iter().any(|(name, _)| name == *a))
        {
            return Err(format!(
                "farol with features [{features}] still depends on {found}"
            ));
        }
        eprintln!(
            "xtask: farol with features [{features}]: clippy clean, {} crates, none of {absent:?}",
            crates.len()
        );
    }
    Ok(())
}

/// The fuzz targets of `fuzz/`, each for a short run, when a nightly toolchain
/// is there (cargo-fuzz needs one); otherwise skipped, loudly, and counted in
/// the summary.
const FUZZ_TARGETS: [&str; 3] = ["msh_xml", "scene_toml", "gltf"];

/// Seconds each fuzz target runs in `cargo xtask test`.
const FUZZ_SMOKE_SECONDS: u32 = 40;

/// Runs the fuzz smokes, every target at once; returns what was skipped,
/// and why.
fn fuzz_smoke() -> Result<Vec<String>> {
    let nightly = Command::new("rustup")
        .args(["run", "nightly", "rustc", "--version"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !nightly {
        // Said once, loudly, at the end of the run (see `test`).
        return Ok(vec![format!(
            "fuzz smokes of {} (no nightly toolchain: rustup toolchain install nightly)",
            FUZZ_TARGETS.join(", ")
        )]);
    }
    let has_cargo_fuzz = Command::new(cargo())
        .args(["fuzz", "--version"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !has_cargo_fuzz {
        run(&cargo(), &["install", "cargo-fuzz", "--locked"])?;
    }
    let root = env::current_dir().map_err(|e| e.to_string())?;
    let fuzz = |args: &[&str]| {
        let mut c = Command::new("rustup");
        c.args(["run", "nightly", "cargo", "fuzz"])
            .args(args)
            .current_dir(root.join("fuzz"));
        c
    };
    // Built once, then every target fuzzed at the same time, a core each
    // (libFuzzer runs on one thread).
    let built = fuzz(&["build", "-O"])
        .status()
        .map_err(|e| format!("cannot run cargo fuzz: {e}"))?;
    if !built.success() {
        return Err("cargo fuzz build -O failed".into());
    }
    let time = format!("-max_total_time={FUZZ_SMOKE_SECONDS}");
    let mut running = Vec::new();
    for target in FUZZ_TARGETS {
        let corpus = root.join("target/fuzz-corpus").join(target);
        std::fs::create_dir_all(&corpus).map_err(|e| e.to_string())?;
        let seeds = root.join("fuzz/seeds").join(target);
        let child = fuzz(&["run", "-O", target])
            .arg(&corpus)
            .arg(&seeds)
            .args(["--", &time, "-rss_limit_mb=2048", "-timeout=10"])
            .spawn()
            .map_err(|e| format!("cannot run cargo fuzz: {e}"))?;
        running.push((target, child));
    }
    let mut failed = Vec::new();
    for (target, mut child) in running {
        match child.wait() {
            Ok(status) if status.success() => {
                eprintln!("xtask: fuzz smoke {target}: {FUZZ_SMOKE_SECONDS} s, no crash");
            }
            _ => failed.push(format!(
                "fuzz target {target} failed (its input is under fuzz/artifacts/{target}/)"
            )),
        }
    }
    if !failed.is_empty() {
        return Err(failed.join("; "));
    }
    Ok(Vec::new())
}

/// Runs `farol demo` (release build), passing extra arguments through: a
/// window where there is a display, else the animation as a GIF.
fn demo(extra: &[String]) -> Result {
    system_packages()?;
    let cargo = cargo();
    let mut args = vec!["run", "--release", "--quiet", "-p", "farol", "--", "demo"];
    args.extend(extra.iter().map(String::as_str));
    run(&cargo, &args)
}

/// Largest side of the course's bunny, in its units.
const COURSE_BUNNY_SIZE: f64 = 0.15;

/// The numbers in a slice of JavaScript array text, in order.
fn numbers(text: &str) -> Result<Vec<f64>> {
    text.split(|c: char| !(c.is_ascii_digit() || matches!(c, '-' | '+' | '.' | 'e' | 'E')))
        .filter(|t| !t.is_empty())
        .map(|t| {
            t.parse::<f64>()
                .map_err(|e| format!("bad number {t:?} in the bunny package: {e}"))
        })
        .collect()
}

/// `cargo xtask bunny`: the Stanford bunny from the npm registry's `bunny`
/// package (public domain), converted to the course format by `farol convert`
/// with smooth normals and the course bunny's material.
fn bunny() -> Result {
    let root = env::current_dir().map_err(|e| e.to_string())?;
    let work = env::temp_dir().join("farol-bunny");
    let _ = std::fs::remove_dir_all(&work);
    std::fs::create_dir_all(&work).map_err(|e| e.to_string())?;
    let status = Command::new("npm")
        .args(["pack", "bunny@1.0.1", "--silent"])
        .current_dir(&work)
        .status()
        .map_err(|e| format!("cannot run npm (install Node.js): {e}"))?;
    if !status.success() {
        return Err("npm pack bunny failed".into());
    }
    let status = Command::new("tar")
        .args(["xzf", "bunny-1.0.1.tgz"])
        .current_dir(&work)
        .status()
        .map_err(|e| e.to_string())?;
    if !status.success() {
        return Err("cannot unpack bunny-1.0.1.tgz".into());
    }
    let js = std::fs::read_to_string(work.join("package/index.js")).map_err(|e| e.to_string())?;
    let (positions, cells) = js
        .split_once("exports.cells")
        .ok_or("index.js has no exports.cells")?;
    let positions = numbers(
        positions
            .split_once("exports.positions")
            .ok_or("index.js has no exports.positions")?
            .1,
    )?;
    let cells: Vec<usize> = numbers(cells)?.into_iter().map(|c| c as usize).collect();
    if !positions.len().is_multiple_of(3)
        || !cells.len().is_multiple_of(3)
        || cells.iter().any(|&c| c >= positions.len() / 3)
    {
        return Err("the bunny package does not hold triangles over its positions".into());
    }
    let p = |i: usize| [positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]];
    // Outward-facing (counter-clockwise) triangles enclose a positive volume.
    let volume: f64 = cells
        .chunks_exact(3)
        .map(|t| {
            let (a, b, c) = (p(t[0]), p(t[1]), p(t[2]));
            a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
                + a[2] * (b[0] * c[1] - b[1] * c[0])
        })
        .sum();
    let flip = volume < 0.0;
    // Centre on the origin and scale to the course bunny's size (0.15 units
    // across its largest side), so the demo's light distances mean what they
    // mean in the course.
    let (mut lo, mut hi) = ([f64::MAX; 3], [f64::MIN; 3]);
    for v in positions.chunks_exact(3) {
        for k in 0..3 {
            lo[k] = lo[k].min(v[k]);
            hi[k] = hi[k].max(v[k]);
        }
    }
    let extent = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    let scale = COURSE_BUNNY_SIZE / extent;
    let centre: Vec<f64> = (0..3).map(|k| 0.5 * (lo[k] + hi[k])).collect();
    let positions: Vec<f64> = positions
        .iter()
        .enumerate()
        .map(|(i, c)| (c - centre[i % 3]) * scale)
        .collect();
    let mut obj = String::from(
        "# The Stanford bunny, from the npm package bunny@1.0.1\nmtllib bunny.mtl\nusemtl bunny\n",
    );
    for v in positions.chunks_exact(3) {
        obj += &format!("v {:.6} {:.6} {:.6}\n", v[0], v[1], v[2]);
    }
    for t in cells.chunks_exact(3) {
        let (b, c) = if flip { (t[2], t[1]) } else { (t[1], t[2]) };
        obj += &format!("f {} {} {}\n", t[0] + 1, b + 1, c + 1);
    }
    std::fs::write(work.join("bunny.obj"), obj).map_err(|e| e.to_string())?;
    // The course bunny's material: colour 1, 0.7, 0.4 and shininess 255.
    std::fs::write(
        work.join("bunny.mtl"),
        "newmtl bunny\nKd 1 0.7 0.4\nNs 255\n",
    )
    .map_err(|e| e.to_string())?;
    let out = root.join("data/bunny.msh.xml");
    std::fs::create_dir_all(root.join("data")).map_err(|e| e.to_string())?;
    let obj_path = work.join("bunny.obj");
    run(
        &cargo(),
        &[
            "run",
            "--quiet",
            "--release",
            "-p",
            "farol",
            "--",
            "convert",
            &obj_path.to_string_lossy(),
            &out.to_string_lossy(),
        ],
    )?;
    eprintln!(
        "xtask: wrote {} ({} vertices, {} triangles, scaled by {scale:.6} to {COURSE_BUNNY_SIZE} units{})",
        out.display(),
        positions.len() / 3,
        cells.len() / 3,
        if flip {
            ", winding flipped to counter-clockwise"
        } else {
            ""
        }
    );
    Ok(())
}
