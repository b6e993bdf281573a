//! The lab's panel in a window, on GL, wgpu-Vulkan and wgpu-GL, painted by
//! egui_glow and egui-wgpu: showing it changes the window's pixels, an
//! unchanged panel runs no egui and paints the same pixels, a changed one
//! runs egui and paints others, the panel's pixels agree across the three
//! backends, hiding it gives back the frame exactly, an edit made through
//! the panel's model (a light's colour) changes the frame as the reference
//! renders the edited world, a shader reloaded in the window (hot
//! reload) draws the next frame, a broken one refused, and the comparison
//! with the formula (`farol_lab::compare`) shows a dark heat map for the
//! shipped shader, lights the sphere and nothing else for a known mistake
//! saved into the window, and goes dark again when it is fixed.
//!
//! Without a display it re-runs itself under `xvfb-run -a`. It has its own
//! `main` (no test harness) because winit wants its event loop on the main
//! thread. `FAROL_LAB_SHOT=path.png` writes the frame with the panel (the
//! README's picture).

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::process::ExitCode;

use farol_backends::{Backend, Capture, WindowRenderer};
use farol_conformance::compare;
use farol_conformance::display::run_window_test;
use farol_conformance::scenes;
use farol_core::World;
use farol_core::glam::Vec3;
use farol_lab::Edit;
use farol_lab::window::Overlay;
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::WindowEvent;
use winit::event_loop::ActiveEventLoop;
use winit::window::{Window, WindowId};

/// The window's size (`FAROL_LAB_TIMING`: 800 × 600, as BENCHMARKS.md's
/// figure is).
fn size() -> (u32, u32) {
    if std::env::var_os("FAROL_LAB_TIMING").is_some() {
        (800, 600)
    } else {
        (480, 320)
    }
}

// wgpu's GL backend first: its EGL context cannot be made once glutin's
// has been current on this thread (EGL_BAD_ACCESS).
const KINDS: [Backend; 3] = [Backend::WgpuGl, Backend::Wgpu, Backend::Gl];

fn main() -> ExitCode {
    run_window_test(
        "window_lab",
        |app: App| app.outcome,
        &format!(
            "the lab's panel on each of {KINDS:?}: shown changes the window, hidden gives the frame back exactly, an edit renders as the reference's, a reloaded shader draws the next frame, the heat map against the formula is dark for the shipped shader and lit on the sphere by a known mistake"
        ),
        KINDS.len(),
    )
}

#[derive(Default)]
struct App {
    current: Option<(WindowRenderer, Overlay, World)>,
    kind: usize,
    frames: u32,
    /// The frame before the panel was shown.
    before: Option<image::RgbaImage>,
    /// The last frame read with the panel.
    shown: Option<image::RgbaImage>,
    /// Frames egui still ran while the panel was unchanged (egui's
    /// animations), before the unchanged check.
    settling: u32,
    /// The first backend's frame with the panel, and its name.
    panel: Option<(String, image::RgbaImage)>,
    /// egui's runs at the last frame read with the panel.
    runs: u64,
    outcome: Option<Result<(), String>>,
}

/// One frame: the panel run (if shown), the world drawn, the panel painted,
/// and what the window shows read back; or, not `read`, waited for only
/// (`glFinish`, the device's poll: the timing's frames, since on wgpu's GL
/// backend a read back draws the frame twice).
fn frame(
    open: &mut WindowRenderer,
    overlay: &mut Overlay,
    world: &mut World,
    read: bool,
) -> Result<Option<image::RgbaImage>, String> {
    let capture = if read { Capture::Shown } else { Capture::No };
    frame_capturing(open, overlay, world, capture)
}

/// [`frame`], reading back what `capture` says; the frame drawn where the
/// viewer draws it (the whole window, or the comparison's corner).
fn frame_capturing(
    open: &mut WindowRenderer,
    overlay: &mut Overlay,
    world: &mut World,
    capture: Capture,
) -> Result<Option<image::RgbaImage>, String> {
    let size = open.window().inner_size();
    let camera = world.cameras()[0];
    let viewport = overlay.lab.compare().viewport([size.width, size.height]);
    if let Some(c) = world.get_mut(camera).and_then(|e| e.as_camera_mut()) {
        c.viewport = viewport;
    }
    overlay.run(open.window(), world, 1.0);
    let read = capture != Capture::No;
    let shot = open
        .present(world, capture, &mut |target| overlay.paint(target))
        .map_err(|e| e.to_string())?
        .ok_or("no frame could be drawn")?;
    if !read {
        open.finish().map_err(|e| e.to_string())?;
    }
    Ok(shot)
}

/// How far, per channel, any pixel of a backend's frame with the panel may
/// be from the first backend's: egui_glow and egui-wgpu blend egui's
/// triangles in their own shaders, and the world under the panel is drawn
/// within the conformance tests' 2/255 of the formula on each (measured:
/// max 1/255 between wgpu-Vulkan and wgpu-GL, 0 between GL and wgpu-GL).
const PANEL_ACROSS_BACKENDS: u8 = 2;

/// The timing's pairs of blocks, and frames a block (its first two not
/// kept).
const PAIRS: usize = 32;
const BLOCK: usize = 12;

/// The median of `v`.
fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The panel's cost a frame, timed in [`PAIRS`] pairs of blocks of
/// [`BLOCK`] frames: in each pair, a block with the panel shown (`change`
/// run before each of its frames) and one hidden, each frame waited for,
/// not read back ([`frame`]). A pair's difference is the difference of its
/// blocks' medians, so that each side is timed as it runs (shown frame
/// after shown frame) and both on the same machine moment; returns the
/// median, first and third quartile of the pairs' differences, and the
/// median frame with the panel.
fn paired(
    open: &mut WindowRenderer,
    overlay: &mut Overlay,
    world: &mut World,
    change: &mut dyn FnMut(&mut Overlay, usize),
) -> Result<([f64; 3], f64), String> {
    let (mut differences, mut shown) = (Vec::new(), Vec::new());
    for pair in 0..PAIRS {
        let mut medians = [0.0; 2];
        for (side, median_ms) in medians.iter_mut().enumerate() {
            overlay.lab.set_visible(side == 0);
            let mut block = Vec::new();
            for i in 0..BLOCK {
                if side == 0 {
                    change(overlay, pair * BLOCK + i);
                }
                let t = std::time::Instant::now();
                frame(open, overlay, world, false)?;
                if i >= 2 {
                    block.push(t.elapsed().as_secs_f64() * 1000.0);
                }
            }
            if side == 0 {
                shown.extend_from_slice(&block);
            }
            *median_ms = median(&mut block);
        }
        differences.push(medians[0] - medians[1]);
    }
    overlay.lab.set_visible(false);
    differences.sort_by(f64::total_cmp);
    let n = differences.len();
    let quartiles = [
        differences[n / 2],
        differences[n / 4],
        differences[3 * n / 4],
    ];
    Ok((quartiles, median(&mut shown)))
}

/// `FAROL_LAB_TIMING=1`: what the panel costs a frame, unchanged (egui not
/// run, its last triangles painted), unchanged with egui run every frame,
/// and with a line of it changing every frame ([`paired`]), and egui's CPU
/// side alone; prints them (BENCHMARKS.md, "The lab's panel"). A
/// measurement, not a check: it asserts nothing.
fn time_panel(
    name: &str,
    open: &mut WindowRenderer,
    overlay: &mut Overlay,
    world: &mut World,
) -> Result<(), String> {
    let egui = overlay.egui_runs();
    let (still, with) = paired(open, overlay, world, &mut |_, _| {})?;
    let egui = overlay.egui_runs() - egui;
    // The same, egui made to run on every frame (its context handed out),
    // as if the panel did not skip it when nothing changed.
    let (forced, _) = paired(open, overlay, world, &mut |o, _| {
        o.context();
    })?;
    // The panel's CPU side alone: egui's layout and tessellation (egui made
    // to run: its context handed out), and a run with nothing new (the
    // world's shown values read and compared).
    overlay.lab.set_visible(true);
    let [mut cpu, mut idle] = [Vec::new(), Vec::new()];
    for i in 0..60 {
        let forced = i % 2 == 0;
        if forced {
            overlay.context();
        }
        let runs = overlay.egui_runs();
        let t = std::time::Instant::now();
        overlay.run(open.window(), world, 1.0);
        let ms = t.elapsed().as_secs_f64() * 1000.0;
        match overlay.egui_runs() - runs {
            1 if forced => cpu.push(ms),
            0 => idle.push(ms),
            _ => {}
        }
    }
    frame(open, overlay, world, false)?;
    let cpu = median(&mut cpu);
    let idle = if idle.is_empty() {
        "none without egui".to_string()
    } else {
        format!("{:.3} ms without", median(&mut idle))
    };
    let (changing, _) = paired(open, overlay, world, &mut |o, i| {
        o.lab.set_message(Some(format!("frame {i}")))
    })?;
    overlay.lab.set_message(None);
    overlay.lab.set_visible(false);
    let size = open.window().inner_size();
    let ms = |q: [f64; 3]| format!("{:.2} ms (quartiles {:.2}, {:.2})", q[0], q[1], q[2]);
    println!(
        "window_lab: {name}: {}x{}: the still panel {} a frame (frames with it {with:.2} ms, egui run {egui} times); with egui run every frame {}; egui's CPU side {cpu:.2} ms when it runs ({idle}); a line changing every frame: {}",
        size.width,
        size.height,
        ms(still),
        ms(forced),
        ms(changing),
    );
    Ok(())
}

/// The heat map's pixels share beyond the bar that a correct shader may
/// leave lit (the window's frame against the reference's, both at the
/// compared size: the conformance suite's 2/255, with a few edge pixels).
const DARK: f64 = 0.01;

/// Reloads the window's lighting shader from known mistake `slug`'s file
/// (`tests/mistakes/SLUG/`), the rest as shipped.
fn reload_mistake(open: &mut WindowRenderer, slug: &str) -> Result<usize, String> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("mistakes")
        .join(slug);
    open.reload_builtins(&mut |file, text| {
        let name = file.rsplit('/').next().unwrap_or(file);
        let theirs = dir
            .join(if name.ends_with(".wgsl") {
                "wgsl"
            } else {
                "glsl"
            })
            .join(name);
        match std::fs::read_to_string(&theirs) {
            Ok(t) => Ok((theirs.display().to_string(), t)),
            Err(_) => Ok((file.to_owned(), text.to_owned())),
        }
    })
}

/// The comparison's heat map after `shot` (the frame it was asked to read):
/// it must have made a new one.
fn compared<'o>(
    overlay: &'o mut Overlay,
    shot: &image::RgbaImage,
    world: &mut World,
) -> Result<&'o farol_lab::compare::Heat, String> {
    if !overlay.lab.compare_frame(shot, world) {
        return Err("the comparison made no new heat map for a changed frame".into());
    }
    if let Some(e) = overlay.lab.compare().error() {
        return Err(e.to_owned());
    }
    overlay
        .lab
        .compare()
        .heat()
        .ok_or_else(|| "no heat map".to_owned())
}

/// Reloads the window's built-in programs with the lighting shader's last
/// colour statement ending in `ending` instead of `color;`: `Ok(Err(..))`
/// when the reload is refused (its message).
fn reload(open: &mut WindowRenderer, ending: &str) -> Result<Result<usize, String>, String> {
    Ok(open.reload_builtins(&mut |file, text| {
        let text = if file.ends_with("lighting.frag") {
            text.replace("fragColor = color;", &format!("fragColor = {ending}"))
        } else if file.ends_with("lighting.wgsl") {
            text.replace("    return color;\n}", &format!("    return {ending}\n}}"))
        } else {
            text.to_owned()
        };
        Ok((file.to_owned(), text))
    }))
}

impl App {
    fn name(&self) -> String {
        format!("{:?}", KINDS[self.kind])
    }

    fn open(&mut self, event_loop: &ActiveEventLoop) -> Result<(), String> {
        let attributes = Window::default_attributes()
            .with_title(format!("farol lab test ({})", self.name()))
            .with_inner_size(PhysicalSize::new(size().0, size().1))
            .with_resizable(false);
        let open = WindowRenderer::open(KINDS[self.kind], event_loop, attributes)
            .map_err(|e| e.to_string())?;
        let overlay = Overlay::for_window(&open).map_err(|e| e.to_string())?;
        open.window().request_redraw();
        self.current = Some((open, overlay, scenes::lit_sphere().world));
        self.frames = 0;
        self.before = None;
        self.shown = None;
        self.settling = 0;
        Ok(())
    }

    /// One step of the check; `Ok(true)` when this kind is done.
    fn step(&mut self) -> Result<bool, String> {
        let name = self.name();
        let (open, overlay, world) = self.current.as_mut().ok_or("no window")?;
        self.frames += 1;
        // The comparison's steps read the frame as drawn, the others what
        // the window shows.
        let capture = if matches!(self.frames, 11 | 13 | 15) {
            Capture::Frame
        } else {
            Capture::Shown
        };
        let shot = frame_capturing(open, overlay, world, capture)?.ok_or("no frame read")?;
        if shot.dimensions() != size() {
            // The window manager has not given the size yet: draw on.
            return Ok(false);
        }
        match self.frames {
            // Warm-up frames, the panel hidden.
            1..=2 => {}
            3 => {
                self.before = Some(shot);
                overlay.lab.set_visible(true);
            }
            // The panel shows (its first frame lays it out; the second is read).
            4 => {}
            5 => {
                let before = self.before.as_ref().ok_or("no frame before")?;
                let d = compare::images(before, &shot, 0);
                println!(
                    "window_lab: {name}: the panel changed {} of {} pixels",
                    d.beyond, d.compared
                );
                if d.beyond < d.compared / 20 {
                    return Err(format!(
                        "showing the panel changed only {} pixels",
                        d.beyond
                    ));
                }
                if let Ok(path) = std::env::var("FAROL_LAB_SHOT")
                    && KINDS[self.kind] == Backend::Wgpu
                {
                    shot.save(&path).map_err(|e| e.to_string())?;
                    println!("window_lab: wrote {path}");
                }
                self.shown = Some(shot);
                self.runs = overlay.egui_runs();
            }
            // The panel unchanged: egui not run, the same pixels painted;
            // then a changed line in it. (While egui still animates, a
            // scroll bar fading in, it runs: this step waits for a frame
            // without.)
            6 => {
                let first = self.shown.take().ok_or("no frame with the panel")?;
                if overlay.egui_runs() != self.runs {
                    self.settling += 1;
                    if self.settling > 60 {
                        return Err(format!(
                            "on each of 60 unchanged frames egui ran ({} runs)",
                            overlay.egui_runs() - self.runs
                        ));
                    }
                    self.shown = Some(shot);
                    self.runs = overlay.egui_runs();
                    self.frames -= 1;
                    return Ok(false);
                }
                let d = compare::images(&first, &shot, 0);
                if d.beyond != 0 {
                    return Err(format!("the unchanged panel was painted differently: {d}"));
                }
                println!(
                    "window_lab: {name}: the unchanged panel painted again, egui not run ({} frame(s) of egui settling first, {} run(s) in all)",
                    self.settling,
                    overlay.egui_runs()
                );
                // The panel as this backend paints it, against the others'.
                if let Some((first_name, first)) = &self.panel {
                    let d = compare::images(first, &shot, PANEL_ACROSS_BACKENDS);
                    println!(
                        "window_lab: {name}: the frame with the panel against {first_name}'s: {d}"
                    );
                    if d.beyond != 0 {
                        return Err(format!(
                            "the frame with the panel is not {first_name}'s within {PANEL_ACROSS_BACKENDS}/255: {d}"
                        ));
                    }
                } else {
                    self.panel = Some((name.clone(), shot.clone()));
                }
                self.shown = Some(shot);
                overlay.lab.set_message(Some("a new line".into()));
            }
            7 => {
                let first = self.shown.take().ok_or("no frame with the panel")?;
                let d = compare::images(&first, &shot, 0);
                println!(
                    "window_lab: {name}: a changed panel: {} pixels changed",
                    d.beyond
                );
                if d.beyond == 0 {
                    return Err(format!("the changed panel painted the same pixels: {d}"));
                }
                // A new message makes the panel stale: egui ran for it.
                if overlay.egui_runs() == self.runs {
                    return Err("egui did not run for the panel's new message".into());
                }
                overlay.lab.set_message(None);
                overlay.lab.set_visible(false);
            }
            8 => {
                let before = self.before.as_ref().ok_or("no frame before")?;
                let d = compare::images(before, &shot, 0);
                if d.beyond != 0 {
                    return Err(format!("hiding the panel left {d} changed"));
                }
                // A scripted edit, through the panel's model: the first
                // light turns red.
                let light = world.lights()[0];
                let lab = &mut overlay.lab;
                if !lab.apply(world, &Edit::LightColor(light, Vec3::new(1.0, 0.0, 0.0))) {
                    return Err("the edit found no light".into());
                }
            }
            9 => {
                let before = self.before.as_ref().ok_or("no frame before")?;
                let changed = compare::images(before, &shot, 2).beyond;
                let mut reference = farol_reference::ReferenceRenderer::new(size().0, size().1);
                let expected = reference.render(world).map_err(|e| e.to_string())?;
                let d = compare::images(&expected, &shot, 2);
                println!(
                    "window_lab: {name}: the edit changed {changed} pixels; against the reference: {d}"
                );
                if changed < 100 {
                    return Err(format!("the edit changed only {changed} pixels"));
                }
                if d.beyond * 100 > d.compared * 2 || d.mean > 0.2 {
                    return Err(format!("the edited frame is not the reference's: {d}"));
                }
                self.before = Some(shot);
                // Hot reload in the window: a broken shader is refused and
                // a fixed one (red and blue swapped) is drawn next frame.
                let broken = reload(open, "color +;")?;
                if !broken.as_ref().is_err_and(|e| e.contains("lighting.")) {
                    return Err(format!(
                        "a broken shader was not refused by file: {broken:?}"
                    ));
                }
                reload(open, "color.bgra;")?
                    .map_err(|e| format!("the fixed shader was refused: {e}"))?;
            }
            10 => {
                let edited = self.before.as_ref().ok_or("no edited frame")?;
                let d = compare::images(&compare::swap_red_blue(edited), &shot, 0);
                println!("window_lab: {name}: after the reload: {d}");
                if d.beyond != 0 {
                    return Err(format!(
                        "the reloaded shader's frame is not the swapped one: {d}"
                    ));
                }
                if std::env::var_os("FAROL_LAB_TIMING").is_some() {
                    time_panel(&name, open, overlay, world)?;
                }
                // Compare with the formula, live: the shipped shader back,
                // and the heat map on.
                reload(open, "color;")?
                    .map_err(|e| format!("the shipped shader was refused: {e}"))?;
                if !overlay.lab.apply(world, &Edit::Compare(true)) {
                    return Err("the comparison did not turn on".into());
                }
            }
            // The shipped shader's frame against the reference: dark.
            11 => {
                let heat = compared(overlay, &shot, world)?;
                println!(
                    "window_lab: {name}: compare, the shipped shader: {}",
                    heat.summary()
                );
                if heat.image.dimensions() != (size().0 / 2, size().1 / 2) {
                    return Err(format!("compared at {:?}", heat.image.dimensions()));
                }
                if heat.share() > DARK {
                    return Err(format!(
                        "the shipped shader's heat map is lit: {}",
                        heat.summary()
                    ));
                }
                self.shown = Some(heat.image.clone());
            }
            // The window shows the heat map, over all of it; then a known
            // mistake saved (hot reload).
            12 => {
                let heat = self.shown.take().ok_or("no heat map")?;
                let wanted = image::imageops::resize(
                    &heat,
                    size().0,
                    size().1,
                    image::imageops::FilterType::Nearest,
                );
                let d = compare::images(&wanted, &shot, 3);
                println!("window_lab: {name}: the window against the heat map: {d}");
                if d.beyond * 100 > d.compared {
                    return Err(format!("the window does not show the heat map: {d}"));
                }
                reload_mistake(open, "light-not-normalized")
                    .map_err(|e| format!("the mistake was refused: {e}"))?;
                overlay.lab.shaders_changed();
            }
            // The mistake lights the heat map where it changes the frame:
            // on the sphere, and nowhere in the background.
            13 => {
                let [w, h] = [size().0 / 2, size().1 / 2];
                let mut reference = farol_reference::ReferenceRenderer::new(w, h);
                let formula = reference.render(world).map_err(|e| e.to_string())?;
                let background = *formula.get_pixel(0, 0);
                let heat = compared(overlay, &shot, world)?;
                println!(
                    "window_lab: {name}: compare, light-not-normalized: {}",
                    heat.summary()
                );
                let lit = |p: &image::Rgba<u8>| p.0[0] == 255 && p.0[2] == 0;
                let sphere = formula.pixels().filter(|&&p| p != background).count();
                let (mut on, mut off) = (0, 0);
                for (p, f) in heat.image.pixels().zip(formula.pixels()) {
                    if lit(p) {
                        if *f == background {
                            off += 1;
                        } else {
                            on += 1;
                        }
                    }
                }
                println!(
                    "window_lab: {name}: the mistake lit {on} of the sphere's {sphere} pixels, {off} of the background's"
                );
                if on * 4 < sphere || off > 0 {
                    return Err(format!(
                        "the mistake lit {on} of {sphere} sphere pixels and {off} background ones"
                    ));
                }
            }
            // The student fixes the shader and saves: the map goes dark.
            14 => {
                reload(open, "color;")?
                    .map_err(|e| format!("the fixed shader was refused: {e}"))?;
                overlay.lab.shaders_changed();
            }
            15 => {
                let heat = compared(overlay, &shot, world)?;
                println!(
                    "window_lab: {name}: compare, fixed again: {}",
                    heat.summary()
                );
                if heat.share() > DARK {
                    return Err(format!(
                        "the fixed shader's heat map is lit: {}",
                        heat.summary()
                    ));
                }
                overlay.lab.apply(world, &Edit::Compare(false));
                return Ok(true);
            }
            _ => {}
        }
        Ok(false)
    }

    fn fail(&mut self, event_loop: &ActiveEventLoop, message: String) {
        self.outcome = Some(Err(format!("{}: {message}", self.name())));
        event_loop.exit();
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.current.is_none()
            && self.outcome.is_none()
            && let Err(e) = self.open(event_loop)
        {
            self.fail(event_loop, e);
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        if let Some((open, overlay, _)) = &mut self.current {
            overlay.on_event(open.window(), &event);
        }
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                if let Some((open, ..)) = &mut self.current {
                    open.resize(size.width, size.height);
                }
            }
            WindowEvent::RedrawRequested => match self.step() {
                Ok(true) => {
                    self.current = None;
                    self.kind += 1;
                    if self.kind == KINDS.len() {
                        self.outcome = Some(Ok(()));
                        event_loop.exit();
                    } else if let Err(e) = self.open(event_loop) {
                        self.fail(event_loop, e);
                    }
                }
                Ok(false) => {
                    if self.frames > 200 {
                        self.fail(event_loop, "the window never reached its size".into());
                    } else if let Some((open, ..)) = &self.current {
                        open.window().request_redraw();
                    }
                }
                Err(e) => self.fail(event_loop, e),
            },
            _ => {}
        }
    }
}
