//! `farol check --shaders DIR [SCENE…]`: a student's shaders against the
//! formula. Each scene is drawn with the shaders of DIR (laid out as
//! farol's `shaders/`; a file DIR lacks is the shipped one) on a GPU
//! backend, and by the CPU reference, which is the formula; every pixel is
//! compared. For each scene it writes the frame, the reference and a heat
//! map of their difference as PNGs (and the three in a row,
//! `side-by-side.png`), and a page showing them; it
//! prints a table, with the worst pixel and the formula's terms there, and
//! a hint where one of the course's known mistakes (`tests/mistakes/`)
//! draws the same frame. It passes when every scene does.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use farol_backends::{Backend, Headless};
use farol_core::glam::Vec3;
use farol_core::uniforms::UniformId;
use farol_lab::compare::{differences, heat_map};
use farol_reference::ReferenceRenderer;

/// A pixel differs when a channel is off by more than this (/255), unless
/// its scene says otherwise.
pub const BAR: u8 = 2;

/// A scene passes when at most this share of its pixels is beyond its bar:
/// the GPUs' and the reference's silhouettes and minified texels may differ
/// on a few (the shipped shaders' worst scene is measured in the test
/// `the_shipped_shaders_pass_every_scene`).
pub const PASS_SHARE: f64 = 0.005;

/// A scene of the default set: the file (from the repository's root), the
/// time drawn, the size (`None`: the file's) and its bar.
struct Default {
    file: &'static str,
    time: f32,
    size: Option<[u32; 2]>,
    bar: u8,
}

/// The scenes `farol check` draws when given none: the practices', and
/// those of the conformance suite that show each known mistake.
const DEFAULT_SCENES: &[Default] = &[
    Default {
        file: "tests/scenes/practice5.toml",
        time: 0.0,
        size: None,
        bar: BAR,
    },
    Default {
        file: "tests/scenes/camera-moved.toml",
        time: 0.0,
        size: None,
        bar: BAR,
    },
    Default {
        file: "tests/scenes/point-distance.toml",
        time: 0.0,
        size: None,
        bar: BAR,
    },
    Default {
        file: "tests/scenes/directional.toml",
        time: 0.0,
        size: None,
        bar: BAR,
    },
    Default {
        file: "tests/scenes/scaled.toml",
        time: 0.0,
        size: None,
        bar: BAR,
    },
    Default {
        file: "tests/scenes/spot-lights.toml",
        time: 0.0,
        size: None,
        bar: BAR,
    },
    Default {
        file: "tests/scenes/shadow-pcf.toml",
        time: 0.0,
        size: None,
        bar: 4,
    },
    // Minified bricks: each GPU picks its mip level per 2 × 2 pixels.
    Default {
        file: "practices/p7/p7.toml",
        time: 1.0,
        size: Some([320, 240]),
        bar: 12,
    },
    Default {
        file: "practices/p9/p9.toml",
        time: 27.5 / 16.0,
        size: Some([320, 240]),
        bar: BAR,
    },
];

/// One of the course's known mistakes: its name, and the shader files it
/// changes (the shipped file's path, its text with the mistake).
struct Mistake {
    slug: &'static str,
    name: &'static str,
    files: &'static [(&'static str, &'static str)],
}

macro_rules! mistake {
    ($slug:literal, $name:literal, $glsl:literal, $wgsl:literal) => {
        Mistake {
            slug: $slug,
            name: $name,
            files: &[
                (
                    concat!("shaders/glsl/", $glsl),
                    include_str!(concat!("../../../tests/mistakes/", $slug, "/glsl/", $glsl)),
                ),
                (
                    concat!("shaders/wgsl/", $wgsl),
                    include_str!(concat!("../../../tests/mistakes/", $slug, "/wgsl/", $wgsl)),
                ),
            ],
        }
    };
}

/// The known mistakes, each a shader under `tests/mistakes/`.
const MISTAKES: &[Mistake] = &[
    mistake!(
        "world-space-view",
        "the view vector in world space instead of eye space",
        "lighting.frag",
        "lighting.wgsl"
    ),
    mistake!(
        "light-not-normalized",
        "the light vector L not normalized",
        "lighting.frag",
        "lighting.wgsl"
    ),
    mistake!(
        "phong",
        "Phong (reflect(L, N)·V) instead of Blinn-Phong (N·H)",
        "lighting.frag",
        "lighting.wgsl"
    ),
    mistake!(
        "directional-attenuation",
        "attenuation on a directional light (w = 0 has none)",
        "lighting.frag",
        "lighting.wgsl"
    ),
    mistake!(
        "no-normal-matrix",
        "the normal transformed by mat3(modelView), not the normal matrix",
        "lighting.vert",
        "lighting.wgsl"
    ),
    mistake!(
        "transposed-tangent-frame",
        "the tangent frame transposed (dot(n, T)… instead of n.x·T + …)",
        "lighting.frag",
        "lighting.wgsl"
    ),
    mistake!(
        "skinning-from-identity",
        "skinning started from the identity instead of zero",
        "skinning.glsl",
        "skinning.wgsl"
    ),
    mistake!(
        "shadow-compare-reversed",
        "the shadow compare reversed",
        "shadow.glsl",
        "shadow.wgsl"
    ),
];

/// What `farol check` is asked.
#[derive(Debug, Clone)]
pub struct Options {
    /// The student's shader folder (`glsl/`, `wgsl/`).
    pub shaders: PathBuf,
    /// Scene files; none: the default set.
    pub scenes: Vec<PathBuf>,
    /// The backend (`None`: GL when DIR has `glsl/`, else wgpu).
    pub backend: Option<Backend>,
    /// Where the images and pages go.
    pub out: PathBuf,
    /// The time the given scenes are drawn at.
    pub time: f32,
}

/// One scene's verdict.
#[derive(Debug, Clone)]
pub struct Verdict {
    /// The scene file.
    pub scene: PathBuf,
    /// Within [`PASS_SHARE`].
    pub pass: bool,
    /// The share of pixels beyond the bar.
    pub share: f64,
    /// The bar (/255).
    pub bar: u8,
    /// The worst pixel beyond the bar.
    pub worst: Option<Worst>,
    /// The formula's terms at the worst pixel, in words.
    pub terms: Option<String>,
    /// The known mistake that draws this frame, by name.
    pub hint: Option<&'static str>,
}

/// A scene's worst pixel: where, how far off (/255), the frame's colour
/// and the formula's.
pub type Worst = ((u32, u32), u8, [u8; 4], [u8; 4]);

/// The root of the repository (the shipped scenes and shaders).
fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Runs the check; `Ok(true)` when every scene passes. A broken shader, a
/// missing folder or scene is an error.
pub fn run(opts: &Options) -> Result<bool> {
    if !opts.shaders.is_dir() {
        bail!("--shaders {}: no such folder", opts.shaders.display());
    }
    let backend = match opts.backend {
        Some(Backend::Reference) => {
            bail!("--backend reference: the reference is the formula; check a GPU backend")
        }
        Some(b) => b,
        None if opts.shaders.join("glsl").is_dir() && Backend::Gl.built() => Backend::Gl,
        None => Backend::Wgpu,
    };
    if !backend.built() {
        bail!("--backend {backend}: not built into this farol");
    }
    let lang = if backend == Backend::Gl {
        "glsl"
    } else {
        "wgsl"
    };
    let theirs = own_files(&opts.shaders, lang)?;
    if theirs.is_empty() {
        bail!(
            "--shaders {}: no {lang}/ shader files (lay it out as farol's shaders/)",
            opts.shaders.display()
        );
    }
    std::fs::create_dir_all(&opts.out)
        .with_context(|| format!("cannot make {}", opts.out.display()))?;
    let scenes: Vec<(PathBuf, f32, Option<[u32; 2]>, u8)> = if opts.scenes.is_empty() {
        DEFAULT_SCENES
            .iter()
            .map(|d| (root().join(d.file), d.time, d.size, d.bar))
            .collect()
    } else {
        opts.scenes
            .iter()
            .map(|s| (s.clone(), opts.time, None, BAR))
            .collect()
    };
    println!(
        "farol check: {} with {} ({} of its {lang} files: {})",
        opts.shaders.display(),
        backend.label(),
        theirs.len(),
        theirs
            .iter()
            .map(|(f, _)| f.trim_start_matches("shaders/"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    // The student's programs, built once (a broken shader stops here), and
    // each known mistake's, built the first time a hint needs it.
    let own_dir = |f: &str| {
        opts.shaders
            .join(f.trim_start_matches("shaders/"))
            .display()
            .to_string()
    };
    let (student, changed) = renderer(backend, &theirs, &own_dir, (1, 1))?;
    let mut renderers = Renderers {
        backend,
        student,
        changed,
        mistakes: MISTAKES.iter().map(|_| None).collect(),
    };
    let mut verdicts = Vec::new();
    for (file, time, size, bar) in &scenes {
        let v = check_scene(&mut renderers, file, (*time, *size, *bar), &opts.out)?;
        print_verdict(&v);
        verdicts.push(v);
    }
    write_index(&opts.out, &verdicts)?;
    let passed = verdicts.iter().filter(|v| v.pass).count();
    println!(
        "farol check: {passed} of {} scenes pass; pages in {}",
        verdicts.len(),
        opts.out.join("index.html").display()
    );
    Ok(passed == verdicts.len())
}

/// The shader files of `dir/lang/` that stand for shipped ones, as
/// (shipped path, text).
fn own_files(dir: &Path, lang: &str) -> Result<Vec<(String, String)>> {
    let mut out = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir.join(lang)) else {
        return Ok(out);
    };
    for e in entries {
        let path = e?.path();
        let ext = path.extension().and_then(|x| x.to_str()).unwrap_or("");
        if !matches!(ext, "vert" | "frag" | "glsl" | "wgsl") {
            continue;
        }
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        out.push((format!("shaders/{lang}/{name}"), text));
    }
    out.sort();
    Ok(out)
}

/// A headless renderer of `backend` whose built-in programs are built from
/// `files` (shipped path, text) over the shipped ones, and which of `files`
/// differ from the shipped text the reload hands over. A broken shader is
/// the error naming its file and line.
fn renderer(
    backend: Backend,
    files: &[(String, String)],
    dir_name: &dyn Fn(&str) -> String,
    (w, h): (u32, u32),
) -> Result<(Headless, Vec<String>)> {
    #[cfg(not(any(feature = "gl", feature = "wgpu")))]
    {
        let _ = (backend, files, dir_name, w, h);
        bail!("farol check needs a GPU backend: build farol with the gl or wgpu feature");
    }
    #[cfg(any(feature = "gl", feature = "wgpu"))]
    {
        let mut r = Headless::new(backend, w, h)?;
        let mut changed = Vec::new();
        r.reload_builtins(&mut |file, shipped| {
            Ok(match files.iter().find(|(f, _)| f == file) {
                Some((_, text)) => {
                    if text != shipped && !changed.iter().any(|c| c == file) {
                        changed.push(file.to_owned());
                    }
                    (dir_name(file), text.clone())
                }
                None => (file.to_owned(), shipped.to_owned()),
            })
        })
        .map_err(|e| anyhow::anyhow!("{e}"))?;
        Ok((r, changed))
    }
}

/// Per pixel, the largest channel difference.
fn share_beyond(diff: &[u8], bar: u8) -> f64 {
    diff.iter().filter(|&&d| d > bar).count() as f64 / diff.len().max(1) as f64
}

/// The renderers a check draws with: the student's, which of the student's
/// files differ from the shipped ones, and each known mistake's, in
/// [`MISTAKES`]' order (`None` until a hint first needs it).
struct Renderers {
    backend: Backend,
    student: Headless,
    changed: Vec<String>,
    mistakes: Vec<Option<Headless>>,
}

/// Draws and compares one scene, `(time, size, bar)` how it is drawn and
/// held.
fn check_scene(
    renderers: &mut Renderers,
    file: &Path,
    (time, size, bar): (f32, Option<[u32; 2]>, u8),
    out: &Path,
) -> Result<Verdict> {
    let mut scene = farol_scene::SceneFile::load(file)?;
    if let Some(s) = size {
        scene.render.size = s;
    }
    let build = || scene.build(file, time);
    let s = build()?;
    let (w, h) = (s.width, s.height);
    let gpu = &mut renderers.student;
    gpu.set_size(w, h)?;
    let frame = gpu.render(&mut build()?.world)?;
    let mut reference = ReferenceRenderer::new(w, h);
    let expected = reference.render(&mut build()?.world)?;
    let diff = differences(&frame, &expected);
    let share = share_beyond(&diff, bar);
    let pass = share <= PASS_SHARE;
    let worst = diff
        .iter()
        .enumerate()
        .max_by_key(|&(i, d)| (*d, std::cmp::Reverse(i)))
        .filter(|&(_, d)| *d > bar)
        .map(|(i, &d)| {
            let (x, y) = ((i as u32) % w, (i as u32) / w);
            (
                (x, y),
                d,
                frame.get_pixel(x, y).0,
                expected.get_pixel(x, y).0,
            )
        });
    let terms = match worst {
        Some(((x, y), ..)) => {
            reference.probe(Some((x, y)));
            reference.render(&mut build()?.world)?;
            let t = Some(reference.probed().map_or_else(
                || "no surface: the formula draws the background there".to_owned(),
                terms_of,
            ));
            reference.probe(None);
            t
        }
        None => None,
    };
    // A hint: a known mistake whose frame this one is, among those in a
    // file the student changed.
    let mut hint = None;
    if !pass {
        let mut best = (f64::INFINITY, None);
        for (m, made) in MISTAKES.iter().zip(&mut renderers.mistakes) {
            if !m
                .files
                .iter()
                .any(|(f, _)| renderers.changed.iter().any(|c| c == f))
            {
                continue;
            }
            let r = match made {
                Some(r) => r,
                None => {
                    let files: Vec<(String, String)> = m
                        .files
                        .iter()
                        .map(|(f, t)| ((*f).to_owned(), (*t).to_owned()))
                        .collect();
                    let name = |f: &str| {
                        format!(
                            "tests/mistakes/{}/{}",
                            m.slug,
                            f.trim_start_matches("shaders/")
                        )
                    };
                    made.insert(renderer(renderers.backend, &files, &name, (w, h))?.0)
                }
            };
            r.set_size(w, h)?;
            let theirs_frame = r.render(&mut build()?.world)?;
            let s = share_beyond(&differences(&frame, &theirs_frame), bar);
            if s < best.0 {
                best = (s, Some(m.name));
            }
        }
        if best.0 <= PASS_SHARE {
            hint = best.1;
        }
    }
    let stem = file
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("scene")
        .to_owned();
    let dir = out.join(&stem);
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot make {}", dir.display()))?;
    let save = |img: &image::RgbaImage, name: &str| -> Result<()> {
        let p = dir.join(name);
        img.save(&p)
            .with_context(|| format!("cannot write {}", p.display()))
    };
    let heat = heat_map(&expected, &diff, bar);
    save(&frame, "frame.png")?;
    save(&expected, "reference.png")?;
    save(&heat, "heat.png")?;
    // The three in a row, 4 pixels apart: one picture to share.
    let mut row = image::RgbaImage::from_pixel(3 * w + 8, h, image::Rgba([17, 17, 17, 255]));
    for (i, img) in [&frame, &expected, &heat].into_iter().enumerate() {
        image::imageops::replace(&mut row, img, i64::from(i as u32 * (w + 4)), 0);
    }
    save(&row, "side-by-side.png")?;
    let v = Verdict {
        scene: file.to_path_buf(),
        pass,
        share,
        bar,
        worst,
        terms,
        hint,
    };
    std::fs::write(dir.join("index.html"), page(&stem, &v))
        .with_context(|| format!("cannot write {}", dir.join("index.html").display()))?;
    Ok(v)
}

/// The formula's terms at a probed fragment: the ambient, and each light's
/// diffuse and specular (before shadows), from its eye-space position and
/// normal.
fn terms_of(p: &farol_reference::Probed) -> String {
    let u = &p.uniforms;
    let ambient = u.vec3(UniformId::AMBIENT);
    let shininess = u.float(UniformId::SHININESS);
    let (pos, n) = (p.input.eye, p.input.normal.normalize_or_zero());
    let v3 = |v: Vec3| format!("({:.3}, {:.3}, {:.3})", v.x, v.y, v.z);
    let mut s = format!(
        "P {} N {} shininess {shininess}; ambient {}",
        v3(pos),
        v3(n),
        v3(ambient)
    );
    for (i, light) in p.lights.iter().enumerate() {
        let t = farol_core::lighting::light_terms(pos, n, shininess, light, 1.0);
        let kind = if light.vector.w == 1.0 {
            "point"
        } else {
            "directional"
        };
        let _ = write!(
            s,
            "; light {i} ({kind}): N·L {:.3}, att {:.3}, diffuse {}, specular {:.3}",
            t.n_dot_l,
            t.att,
            v3(t.diffuse),
            t.specular
        );
    }
    s
}

fn verdict_words(v: &Verdict) -> String {
    let mut s = format!(
        "{} {:>7.3} % beyond {}/255",
        if v.pass { "pass" } else { "FAIL" },
        100.0 * v.share,
        v.bar
    );
    if let Some(((x, y), d, f, e)) = v.worst {
        let _ = write!(
            s,
            "; worst ({x}, {y}) off by {d}/255: frame {f:?}, formula {e:?}"
        );
    }
    s
}

fn print_verdict(v: &Verdict) {
    let name = v.scene.file_name().and_then(|n| n.to_str()).unwrap_or("?");
    println!("  {name:<22} {}", verdict_words(v));
    if !v.pass {
        if let Some(t) = &v.terms {
            println!("  {:<22}   the formula there: {t}", "");
        }
        if let Some(h) = v.hint {
            println!("  {:<22}   hint: this is the frame of {h}", "");
        }
    }
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// One scene's page: the frame, the reference and the heat map side by side.
fn page(stem: &str, v: &Verdict) -> String {
    let mut s = format!(
        "<!doctype html><meta charset=utf-8><title>farol check: {stem}</title>\n\
         <style>body{{font-family:sans-serif;background:#111;color:#ddd}}img{{width:360px;image-rendering:pixelated;border:1px solid #444}}figure{{display:inline-block;margin:4px}}</style>\n\
         <h1>{stem}: {}</h1>\n<p>{}</p>\n",
        if v.pass { "pass" } else { "FAIL" },
        escape(&verdict_words(v))
    );
    if let Some(t) = &v.terms {
        let _ = writeln!(s, "<p>The formula at the worst pixel: {}</p>", escape(t));
    }
    if let Some(h) = v.hint {
        let _ = writeln!(s, "<p><b>Hint:</b> this is the frame of {}.</p>", escape(h));
    }
    for (img, caption) in [
        ("frame.png", "your shaders"),
        ("reference.png", "the formula (the CPU reference)"),
        ("heat.png", "the difference (dark: within the bar)"),
    ] {
        let _ = writeln!(
            s,
            "<figure><img src={img}><figcaption>{caption}</figcaption></figure>"
        );
    }
    s
}

/// The summary page, linking each scene's.
fn write_index(out: &Path, verdicts: &[Verdict]) -> Result<()> {
    let mut s = String::from(
        "<!doctype html><meta charset=utf-8><title>farol check</title>\n\
         <style>body{font-family:sans-serif;background:#111;color:#ddd}a{color:#8cf}</style>\n<h1>farol check</h1>\n<ul>\n",
    );
    for v in verdicts {
        let stem = v.scene.file_stem().and_then(|n| n.to_str()).unwrap_or("?");
        let _ = writeln!(
            s,
            "<li><a href={stem}/index.html>{stem}</a>: {}</li>",
            escape(&verdict_words(v))
        );
    }
    s.push_str("</ul>\n");
    let p = out.join("index.html");
    std::fs::write(&p, s).with_context(|| format!("cannot write {}", p.display()))
}
