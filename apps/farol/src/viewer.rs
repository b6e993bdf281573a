//! Showing a world: in a window with mouse and keyboard controls, or headless
//! into a PNG or an animated GIF. `farol demo` and `farol view` both use it.

// Built without any window backend (no `gl`, no `wgpu` feature) only the
// headless path remains; the window machinery is then unused, not wrong.
#![cfg_attr(
    not(any(feature = "gl", feature = "wgpu")),
    allow(unused_imports, dead_code)
)]

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use farol_core::glam::{Quat, Vec3};
use farol_core::{EntityId, Transform, Viewport, World};
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::keyboard::{Key, NamedKey};
use winit::window::{Window, WindowId};

use crate::backend::{Backend, Headless};
#[cfg(any(feature = "gl", feature = "wgpu"))]
use farol_backends::{Capture, WindowRenderer};

/// Frames per second of animations and GIFs.
pub const FPS: u32 = 30;

/// How to show the world.
#[derive(Debug, Clone)]
pub struct ViewOptions {
    /// The backend.
    pub backend: Backend,
    /// Window or image size.
    pub size: (u32, u32),
    /// Render offscreen instead of opening a window.
    pub headless: bool,
    /// Stop after this many frames (headless default: 90, three seconds; one
    /// for a PNG of a [`ViewOptions::still`] world).
    pub frames: Option<u32>,
    /// Where headless output goes (`.png`: the last frame; `.gif`: all frames).
    pub out: Option<PathBuf>,
    /// Window title prefix.
    pub title: String,
    /// Default output when there is no display.
    pub default_out: PathBuf,
    /// Keep a headlight: the first light's direction follows the camera.
    pub headlight: bool,
    /// Nothing in the world moves by itself (`farol view`): a headless PNG
    /// then takes one frame, not the GIF's default count.
    pub still: bool,
    /// Where F12 writes its screenshots.
    pub screenshot_dir: PathBuf,
    /// Open with the lab's panel shown.
    pub lab: bool,
    /// Shaders to draw with and watch (hot reload).
    pub shaders: Option<PathBuf>,
    /// The scene file the world was built from, and its text: the lab's
    /// "save scene" writes the edited world back beside it.
    pub scene: Option<(PathBuf, farol_scene::SceneFile)>,
}

/// An orbit/zoom/pan camera around a target.
#[derive(Debug, Clone, Copy)]
struct OrbitControl {
    target: Vec3,
    yaw: f32,
    pitch: f32,
    distance: f32,
}

impl OrbitControl {
    fn from_camera(camera: &Transform, target: Vec3) -> Self {
        let offset = camera.position - target;
        let distance = offset.length().max(1e-4);
        let dir = offset / distance;
        Self {
            target,
            yaw: dir.x.atan2(dir.z),
            pitch: (-dir.y).asin(),
            distance,
        }
    }

    fn transform(&self) -> Transform {
        let rotation = Quat::from_rotation_y(self.yaw) * Quat::from_rotation_x(self.pitch);
        Transform {
            position: self.target + rotation * Vec3::new(0.0, 0.0, self.distance),
            rotation,
            scale: Vec3::ONE,
        }
    }
}

/// The camera the window shows (and the controls move): the first that
/// draws to the screen, not into a Framebuffer.
fn camera_id(world: &World) -> Result<EntityId> {
    let screen = |id: &&EntityId| {
        world
            .get(**id)
            .and_then(|e| e.as_camera())
            .is_some_and(|c| c.target.is_none())
    };
    world
        .cameras()
        .iter()
        .find(screen)
        .copied()
        .context("the scene has no camera that draws to the screen")
}

fn models_centre(world: &World) -> Vec3 {
    world
        .model_bounds()
        .map_or(Vec3::ZERO, |(lo, hi)| 0.5 * (lo + hi))
}

/// Points the first (directional) light along the camera's view, so what the
/// camera sees is lit.
fn follow_headlight(world: &mut World) {
    let Some(cam) = world.cameras().first().and_then(|&id| world.get(id)) else {
        return;
    };
    let back = cam.transform.rotation * Vec3::Z;
    if let Some(light) = world
        .lights()
        .first()
        .copied()
        .and_then(|id| world.get_mut(id))
        .and_then(|e| e.as_light_mut())
    {
        light.direction = back;
    }
}

fn set_viewport(world: &mut World, width: u32, height: u32) -> Result<()> {
    place_camera(world, Viewport::full(width, height))
}

/// Gives the first camera `viewport`.
fn place_camera(world: &mut World, viewport: Viewport) -> Result<()> {
    let id = camera_id(world)?;
    if let Some(c) = world.get_mut(id).and_then(|e| e.as_camera_mut()) {
        c.viewport = viewport;
    }
    Ok(())
}

/// Writes `world`, as edited in the lab, back as a scene beside `path`
/// (`NAME-lab.toml`, so the original stays), and says where or why not.
fn save_scene(path: &Path, file: &farol_scene::SceneFile, world: &World) -> String {
    let stem = path
        .file_stem()
        .map_or_else(|| "scene".to_owned(), |s| s.to_string_lossy().into_owned());
    let out = path.with_file_name(format!("{stem}-lab.toml"));
    let written = file
        .with_world(world)
        .to_toml(&out)
        .map_err(|e| e.to_string())
        .and_then(|text| {
            std::fs::write(&out, text).map_err(|e| format!("cannot write {}: {e}", out.display()))
        });
    match written {
        Ok(()) => format!(
            "scene saved: {} (farol render {} draws it)",
            out.display(),
            out.display()
        ),
        Err(e) => format!("the scene was not saved: {e}"),
    }
}

/// Whether a window can be opened here.
pub fn display_available() -> bool {
    std::env::var_os("DISPLAY").is_some() || std::env::var_os("WAYLAND_DISPLAY").is_some()
}

/// Shows `world` as the options say.
pub fn run(mut world: World, mut options: ViewOptions) -> Result<()> {
    set_viewport(&mut world, options.size.0, options.size.1)?;
    if !options.headless && !display_available() {
        let out = options
            .out
            .clone()
            .unwrap_or_else(|| options.default_out.clone());
        println!(
            "farol: no display here; rendering the animation to {} instead",
            out.display()
        );
        options.out = Some(out);
        options.headless = true;
    }
    if options.headless {
        return headless(world, &options);
    }
    #[cfg(any(feature = "gl", feature = "wgpu"))]
    {
        let event_loop = EventLoop::new().context("cannot start the window system")?;
        let mut app = ViewerApp::new(world, options);
        event_loop.run_app(&mut app)?;
        app.outcome.unwrap_or(Ok(()))?;
        if app.drawn == 0 {
            anyhow::bail!("the window closed before any frame was drawn");
        }
        println!(
            "farol: {} frame(s) drawn in the window with {}",
            app.drawn,
            app.options.backend.name()
        );
        Ok(())
    }
    #[cfg(not(any(feature = "gl", feature = "wgpu")))]
    anyhow::bail!(
        "this farol was built without a window backend (cargo features gl, wgpu): use --headless"
    )
}

fn headless(mut world: World, options: &ViewOptions) -> Result<()> {
    let out = options
        .out
        .clone()
        .unwrap_or_else(|| options.default_out.clone());
    let gif = out
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("gif"));
    let default_frames = if options.still && !gif { 1 } else { 3 * FPS };
    let frames = options.frames.unwrap_or(default_frames).max(1);
    let (w, h) = options.size;
    let mut renderer = Headless::new(options.backend, w, h)?;
    let bar = indicatif::ProgressBar::new(u64::from(frames));
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} frames, {eta} left")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar.set_message(format!("rendering with {}", options.backend.name()));
    if frames < 10 {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    let mut images = Vec::with_capacity(if gif { frames as usize } else { 1 });
    for i in 0..frames {
        if options.headlight {
            follow_headlight(&mut world);
        }
        let img = renderer.render(&mut world)?;
        if gif || i + 1 == frames {
            images.push(img);
        }
        world.update(1.0 / FPS as f32);
        bar.inc(1);
    }
    bar.finish_and_clear();
    if gif {
        write_gif(&out, images)?;
    } else if let Some(last) = images.pop() {
        last.save(&out)
            .with_context(|| format!("cannot write {}", out.display()))?;
    }
    println!(
        "farol: {frames} frame(s) at {w}×{h} with {} → {}",
        options.backend.name(),
        out.display()
    );
    Ok(())
}

fn write_gif(path: &Path, frames: Vec<image::RgbaImage>) -> Result<()> {
    use image::codecs::gif::{GifEncoder, Repeat};
    let file =
        std::fs::File::create(path).with_context(|| format!("cannot write {}", path.display()))?;
    let mut encoder = GifEncoder::new_with_speed(std::io::BufWriter::new(file), 10);
    encoder.set_repeat(Repeat::Infinite)?;
    let delay = image::Delay::from_numer_denom_ms(1000, FPS);
    encoder.encode_frames(
        frames
            .into_iter()
            .map(|f| image::Frame::from_parts(f, 0, 0, delay)),
    )?;
    Ok(())
}

#[cfg(any(feature = "gl", feature = "wgpu"))]
struct ViewerApp {
    world: World,
    options: ViewOptions,
    backend: Option<WindowRenderer>,
    control: Option<OrbitControl>,
    paused: bool,
    drag: Option<(MouseButton, (f64, f64))>,
    cursor: (f64, f64),
    last: Instant,
    frames: u32,
    /// Frames actually drawn and presented (none while the window is 0 × 0).
    drawn: u32,
    title_clock: (Instant, u32),
    outcome: Option<Result<()>>,
    /// The lab's panel (Tab or F1), where the window could make one.
    overlay: Option<farol_lab::window::Overlay>,
    /// F12 was pressed: the next frame is written to a PNG, without the panel.
    screenshot: bool,
    /// The last frame's time, milliseconds (the panel's plot).
    frame_ms: f32,
    /// `--shaders`: the watched folder.
    shaders: Option<farol_lab::shaders::ShaderDir>,
    /// The last reload error printed (each is printed once).
    shader_error: Option<String>,
}

#[cfg(any(feature = "gl", feature = "wgpu"))]
impl ViewerApp {
    fn new(world: World, options: ViewOptions) -> Self {
        Self {
            world,
            options,
            backend: None,
            control: None,
            paused: false,
            drag: None,
            cursor: (0.0, 0.0),
            last: Instant::now(),
            frames: 0,
            drawn: 0,
            title_clock: (Instant::now(), 0),
            outcome: None,
            overlay: None,
            screenshot: false,
            frame_ms: 0.0,
            shaders: None,
            shader_error: None,
        }
    }

    fn open(&mut self, event_loop: &ActiveEventLoop) -> Result<()> {
        let (w, h) = self.options.size;
        let attributes = Window::default_attributes()
            .with_title(self.options.title.clone())
            .with_inner_size(PhysicalSize::new(w, h));
        let backend = WindowRenderer::open(self.options.backend, event_loop, attributes)?;
        self.overlay = farol_lab::window::Overlay::for_window(&backend)
            .map_err(|e| log::warn!("{e}; the window has no lab panel"))
            .ok();
        if let Some(o) = self.overlay.as_mut() {
            o.lab.set_visible(self.options.lab);
            o.lab.set_can_save(self.options.scene.is_some());
        }
        backend.window().request_redraw();
        self.backend = Some(backend);
        if let Some(dir) = &self.options.shaders {
            self.shaders = Some(farol_lab::shaders::ShaderDir::watch(dir)?);
            self.reload_shaders();
        }
        self.last = Instant::now();
        Ok(())
    }

    /// The mouse's orbit control, made from the camera where it is on the
    /// first drag or wheel turn; the camera's own animation (p6's orbit)
    /// stops then, so the two do not fight.
    fn take_control(&mut self) -> Option<&mut OrbitControl> {
        if self.control.is_none() {
            let cam = camera_id(&self.world).ok()?;
            let centre = models_centre(&self.world);
            let e = self.world.get_mut(cam)?;
            e.set_update(None);
            self.control = Some(OrbitControl::from_camera(&e.transform, centre));
        }
        self.control.as_mut()
    }

    fn frame(&mut self) -> Result<bool> {
        if self.shaders.as_ref().is_some_and(|d| d.changed()) {
            self.reload_shaders();
        }
        let now = Instant::now();
        let dt = (now - self.last).as_secs_f32();
        self.last = now;
        self.world.update(if self.paused { 0.0 } else { dt });
        let Some(backend) = self.backend.as_mut() else {
            return Ok(false);
        };
        let size = backend.window().inner_size();
        // The whole window, or the comparison's corner (farol_lab::compare).
        let window = [size.width, size.height];
        let viewport = self
            .overlay
            .as_ref()
            .map_or(Viewport::full(size.width, size.height), |o| {
                o.lab.compare().viewport(window)
            });
        place_camera(&mut self.world, viewport)?;
        let comparing = self.overlay.as_ref().is_some_and(|o| o.lab.compare().on());
        if let Some(control) = self.control {
            let id = camera_id(&self.world)?;
            if let Some(e) = self.world.get_mut(id) {
                e.transform = control.transform();
            }
        }
        if self.options.headlight {
            follow_headlight(&mut self.world);
        }
        if let Some(overlay) = self.overlay.as_mut() {
            overlay.run(backend.window(), &mut self.world, self.frame_ms);
            if overlay.lab.take_save_request()
                && let Some((path, file)) = &self.options.scene
            {
                let message = save_scene(path, file, &self.world);
                println!("farol: {message}");
                overlay.lab.set_message(Some(message));
            }
        }
        let capture = std::mem::take(&mut self.screenshot);
        let mut shot = None;
        let overlay = &mut self.overlay;
        let drawn = backend.present(
            &mut self.world,
            if capture || comparing {
                Capture::Frame
            } else {
                Capture::No
            },
            &mut |target| {
                if let Some(o) = overlay.as_mut() {
                    o.paint(target);
                }
            },
        )?;
        if let Some(image) = drawn {
            self.drawn += 1;
            shot = image;
        }
        self.frame_ms = now.elapsed().as_secs_f32() * 1000.0;
        self.frames += 1;
        let (since, count) = self.title_clock;
        if now.duration_since(since).as_secs_f32() > 0.5 {
            let ms = now.duration_since(since).as_secs_f32() * 1000.0
                / (self.frames - count).max(1) as f32;
            let state = if self.paused { " — paused" } else { "" };
            backend.window().set_title(&format!(
                "{} — {} — {ms:.1} ms/frame{state}",
                self.options.title,
                self.options.backend.name()
            ));
            self.title_clock = (now, self.frames);
        }
        if let Some(image) = shot {
            // Comparing, the window shows the heat map: F12 writes it.
            let mut heat = None;
            if let Some(o) = self.overlay.as_mut().filter(|_| comparing) {
                o.lab.compare_frame(&image, &mut self.world);
                if capture {
                    heat = o.lab.compare().heat().map(|h| h.image.clone());
                }
            }
            if capture {
                self.save_screenshot(heat.as_ref().unwrap_or(&image));
            }
        }
        Ok(self.options.frames.is_some_and(|n| self.frames >= n))
    }

    /// Rebuilds the built-in programs from the watched folder: on success
    /// the next frame uses them; on failure the last good ones draw on, and
    /// the error (file and line) goes to the panel and, once, the console.
    fn reload_shaders(&mut self) {
        let (Some(dir), Some(backend)) = (&self.shaders, &mut self.backend) else {
            return;
        };
        let result = backend.reload_builtins(&mut |file, _| {
            dir.read(file)
                .map(|(path, text)| (path.display().to_string(), text))
                .map_err(|e| e.to_string())
        });
        let message = match result {
            Ok(n) => {
                println!("farol: {n} programs rebuilt from {}", dir.dir().display());
                self.shader_error = None;
                if let Some(o) = self.overlay.as_mut() {
                    o.lab.shaders_changed();
                }
                None
            }
            Err(e) => {
                if self.shader_error.as_ref() != Some(&e) {
                    eprintln!("farol: {e}\nfarol: the last good shaders draw on");
                    self.shader_error = Some(e.clone());
                }
                Some(e)
            }
        };
        if let Some(o) = self.overlay.as_mut() {
            o.lab.set_message(message);
        }
    }

    /// Writes a frame (without the panel) to a new PNG in the working
    /// directory; its path, or why it could not be written, goes to the
    /// console and the panel's message line.
    fn save_screenshot(&mut self, image: &image::RgbaImage) {
        let stamp = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        let path = self
            .options
            .screenshot_dir
            .join(format!("farol-{stamp}-{}.png", self.frames));
        let message = match image.save(&path) {
            Ok(()) => format!("screenshot: {}", path.display()),
            Err(e) => format!("cannot write the screenshot {}: {e}", path.display()),
        };
        println!("farol: {message}");
        if let Some(o) = self.overlay.as_mut() {
            o.lab.set_message(Some(message));
        }
    }

    fn key(&mut self, event_loop: &ActiveEventLoop, key: &Key) {
        match key {
            Key::Named(NamedKey::Escape) => event_loop.exit(),
            Key::Named(NamedKey::Tab | NamedKey::F1) => {
                if let Some(o) = self.overlay.as_mut() {
                    o.lab.toggle();
                }
            }
            Key::Named(NamedKey::F12) => self.screenshot = true,
            Key::Named(NamedKey::Space) => self.paused = !self.paused,
            Key::Character(c) if c.as_str() == "m" => {
                let show = !self.world.show_depth_map();
                self.world.set_show_depth_map(show);
            }
            // See inside the frame: the next debug view, then shaded.
            Key::Character(c) if c.as_str() == "v" => {
                let next = farol_lab::next_debug_view(self.world.debug_view());
                self.world.set_debug_view(next);
            }
            // Compare with the formula: the heat map of the frame against
            // the reference's, live (farol_lab::compare).
            Key::Character(c) if c.as_str() == "h" => {
                if let Some(o) = self.overlay.as_mut() {
                    let on = !o.lab.compare().on();
                    o.lab.apply(&mut self.world, &farol_lab::Edit::Compare(on));
                }
            }
            // Practice 9: the bones as lines.
            Key::Character(c) if c.as_str() == "b" => {
                let show = !self.world.show_bones();
                self.world.set_show_bones(show);
            }
            // Practice 9: pause the skeletons' animation, or step one frame.
            Key::Character(c) if c.as_str() == "p" || c.as_str() == "." => {
                let step = c.as_str() == ".";
                let ids: Vec<_> = self.world.entities().map(|(id, _)| id).collect();
                for id in ids {
                    if let Some(model) = self.world.get_mut(id).and_then(|e| e.as_model_mut())
                        && let Some(last) = model.mesh.skeleton.as_ref().map(|s| s.last_frame)
                    {
                        if step {
                            model.animate = false;
                            model.frame =
                                farol_core::animation::advance(model.frame, 1.0, 1.0, last);
                        } else {
                            model.animate = !model.animate;
                        }
                    }
                }
            }
            Key::Character(c) => {
                if let Some(d) = c
                    .chars()
                    .next()
                    .and_then(|c| c.to_digit(10))
                    .filter(|&d| d > 0)
                {
                    let lights = self.world.lights().to_vec();
                    if let Some(light) = lights
                        .get(d as usize - 1)
                        .and_then(|&id| self.world.get_mut(id))
                        .and_then(|e| e.as_light_mut())
                    {
                        light.enabled = !light.enabled;
                    }
                }
            }
            _ => {}
        }
    }
}

#[cfg(any(feature = "gl", feature = "wgpu"))]
impl ApplicationHandler for ViewerApp {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.backend.is_none()
            && self.outcome.is_none()
            && let Err(e) = self.open(event_loop)
        {
            self.outcome = Some(Err(e));
            event_loop.exit();
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        // The panel, while it shows, takes the input over it (F1, F12 and
        // the window's own events still reach the viewer).
        let panel_took = match (&mut self.overlay, &self.backend) {
            (Some(o), Some(b)) => o.on_event(b.window(), &event),
            _ => false,
        };
        let always = matches!(
            &event,
            WindowEvent::CloseRequested | WindowEvent::Resized(_) | WindowEvent::RedrawRequested
        ) || matches!(
            &event,
            WindowEvent::KeyboardInput { event, .. }
                if matches!(event.logical_key, Key::Named(NamedKey::F1 | NamedKey::F12))
        );
        if panel_took && !always {
            return;
        }
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                if let Some(b) = &mut self.backend {
                    b.resize(size.width, size.height);
                }
            }
            WindowEvent::KeyboardInput { event, .. } if event.state == ElementState::Pressed => {
                self.key(event_loop, &event.logical_key);
            }
            WindowEvent::MouseInput { state, button, .. } => {
                self.drag = (state == ElementState::Pressed).then_some((button, self.cursor));
            }
            WindowEvent::CursorMoved { position, .. } => {
                let (x, y) = (position.x, position.y);
                if let Some((button, (px, py))) = self.drag
                    && let Some(c) = self.take_control()
                {
                    let (dx, dy) = ((x - px) as f32, (y - py) as f32);
                    match button {
                        MouseButton::Left => {
                            c.yaw -= dx * 0.01;
                            c.pitch = (c.pitch - dy * 0.01).clamp(-1.55, 1.55);
                        }
                        _ => {
                            let t = c.transform();
                            let scale = c.distance * 0.002;
                            c.target += t.rotation * Vec3::new(-dx * scale, dy * scale, 0.0);
                        }
                    }
                    self.drag = Some((button, (x, y)));
                }
                self.cursor = (x, y);
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let steps = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                if let Some(c) = self.take_control() {
                    c.distance = (c.distance * 0.9f32.powf(steps)).max(1e-4);
                }
            }
            WindowEvent::RedrawRequested => match self.frame() {
                Ok(true) => {
                    self.outcome = Some(Ok(()));
                    event_loop.exit();
                }
                Ok(false) => {
                    if let Some(b) = &self.backend {
                        b.window().request_redraw();
                    }
                }
                Err(e) => {
                    self.outcome = Some(Err(e));
                    event_loop.exit();
                }
            },
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn the_lab_saves_an_edited_scene_beside_its_file_or_says_why_not() {
        let scenes = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
        let original = scenes.join("practice5.toml");
        let mut file = farol_scene::SceneFile::load(&original).unwrap();
        // Its meshes found from anywhere, so the copy may live elsewhere.
        for m in &mut file.model {
            m.mesh = std::path::absolute(scenes.join(&m.mesh)).unwrap();
        }
        let dir = std::env::temp_dir().join(format!("farol-save-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("p5.toml");
        let mut world = file.build(&path, 0.0).unwrap().world;
        world.set_ambient(Vec3::new(0.3, 0.2, 0.1));
        let message = save_scene(&path, &file, &world);
        let saved = dir.join("p5-lab.toml");
        assert!(message.contains("p5-lab.toml"), "{message}");
        let again = farol_scene::SceneFile::load(&saved).unwrap();
        assert_eq!(again.world.ambient, [0.3, 0.2, 0.1]);
        assert_eq!(again, file.with_world(&world));
        // An unwritable place: a message, and nothing else happens.
        let nowhere = dir.join("missing-folder").join("p5.toml");
        let message = save_scene(&nowhere, &file, &world);
        assert!(message.starts_with("the scene was not saved"), "{message}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
