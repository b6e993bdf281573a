//! Window smoke test: a real winit window with a GL 3.3 context renders a lit
//! sphere for a few frames, survives a 0 × 0 resize, and exits 0.
//!
//! Without a display it re-runs itself under `xvfb-run -a`. It has its own
//! `main` (no test harness) because winit wants its event loop on the main thread.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::path::Path;
use std::process::{Command, ExitCode};
use std::sync::Arc;

use farol_core::glam::Vec3;
use farol_core::{Camera, Entity, Light, Viewport, World};
use farol_gl::{GlRenderer, GlWindowContext};
use farol_mesh_xml::{NumberStyle, parse_document, synthetic, write_document};
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::window::{Window, WindowId};

const FRAMES: u32 = 6;

fn main() -> ExitCode {
    if std::env::var_os("DISPLAY").is_none() && std::env::var_os("WAYLAND_DISPLAY").is_none() {
        if std::env::var_os("FAROL_UNDER_XVFB").is_some() {
            eprintln!("window_smoke: still no display under xvfb-run");
            return ExitCode::FAILURE;
        }
        let me = std::env::current_exe().unwrap();
        return match Command::new("xvfb-run")
            .args(["-a"])
            .arg(&me)
            .env("FAROL_UNDER_XVFB", "1")
            .status()
        {
            Ok(s) if s.success() => ExitCode::SUCCESS,
            Ok(s) => {
                eprintln!("window_smoke: failed under xvfb-run ({s})");
                ExitCode::FAILURE
            }
            Err(e) => {
                eprintln!(
                    "window_smoke: no display and xvfb-run cannot start ({e}); install xvfb (cargo xtask packages)"
                );
                ExitCode::FAILURE
            }
        };
    }
    let event_loop = EventLoop::new().unwrap();
    let mut app = App::default();
    event_loop.run_app(&mut app).unwrap();
    match app.outcome {
        Some(Ok(())) => {
            println!("window_smoke: {FRAMES} frames rendered in a window, 0x0 resize survived");
            println!("1 passed, 0 failed");
            ExitCode::SUCCESS
        }
        Some(Err(e)) => {
            eprintln!("window_smoke: {e}");
            ExitCode::FAILURE
        }
        None => {
            eprintln!("window_smoke: the event loop ended before any frame");
            ExitCode::FAILURE
        }
    }
}

#[derive(Default)]
struct App {
    state: Option<(GlWindowContext, GlRenderer, World)>,
    frames: u32,
    outcome: Option<Result<(), String>>,
}

fn world(width: u32, height: u32) -> World {
    let text = write_document(&synthetic::uv_sphere(16, 24), NumberStyle::Fixed6);
    let mesh = parse_document(&text, Path::new("sphere.msh.xml"))
        .unwrap()
        .to_mesh(Path::new(""));
    let mut w = World::new();
    w.set_ambient(Vec3::splat(0.2));
    w.add(
        Entity::camera(
            "camera",
            Camera::perspective(60.0, 0.1, 10.0, Viewport::full(width, height)),
        )
        .with_position(Vec3::new(0.0, 0.0, 1.8)),
    );
    w.add(Entity::light(
        "sun",
        Light::directional(Vec3::ONE, Vec3::ONE),
    ));
    w.add(Entity::light("red", Light::point(Vec3::X, 0.2)).with_position(Vec3::new(0.0, 0.0, 5.0)));
    w.add(Entity::model("sphere", Arc::new(mesh)));
    w
}

impl App {
    fn fail(&mut self, event_loop: &ActiveEventLoop, message: String) {
        self.outcome = Some(Err(message));
        event_loop.exit();
    }

    fn frame(&mut self) -> Result<bool, String> {
        let (ctx, renderer, world) = self.state.as_mut().ok_or("no window")?;
        let size = ctx.window.inner_size();
        // Follow the window's size; a 0 × 0 viewport draws nothing and must not fail.
        let camera = world.cameras()[0];
        if let Some(c) = world.get_mut(camera).and_then(|e| e.as_camera_mut()) {
            c.viewport = Viewport::full(size.width, size.height);
        }
        ctx.bind();
        renderer
            .render_bound(world, size.height)
            .map_err(|e| e.to_string())?;
        self.frames += 1;
        if self.frames == FRAMES {
            let shot = ctx.screenshot();
            let lit = shot.pixels().filter(|p| p[0] > 40).count();
            if lit < 50 {
                return Err(format!(
                    "the window shows almost nothing ({lit} lit pixels)"
                ));
            }
            // Minimized and restored, repeatedly: the surface ignores 0 × 0 and
            // frames still render.
            for (w, h) in [(0, 0), (160, 120), (0, 0), (1, 1), (0, 0), (200, 90)].repeat(3) {
                ctx.resize(w, h);
                if let Some(c) = world.get_mut(camera).and_then(|e| e.as_camera_mut()) {
                    c.viewport = Viewport::full(w, h);
                }
                renderer.render_bound(world, h).map_err(|e| e.to_string())?;
            }
            if let Some(p) = ctx.debug.problems().first() {
                return Err(format!("GL reported: {}", p.text));
            }
        }
        ctx.swap_buffers().map_err(|e| e.to_string())?;
        Ok(self.frames >= FRAMES)
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.state.is_some() {
            return;
        }
        let attributes = Window::default_attributes()
            .with_title("farol window smoke test")
            .with_inner_size(PhysicalSize::new(160, 120));
        let made = GlWindowContext::new(event_loop, attributes).and_then(|ctx| {
            let mut renderer = GlRenderer::new(ctx.gl.clone())?;
            renderer.watch_resets(ctx.reset_watch());
            println!(
                "window_smoke: robust context (reset status watched): {}",
                ctx.reset_watch().is_active()
            );
            let size = ctx.window.inner_size();
            Ok((ctx, renderer, world(size.width, size.height)))
        });
        match made {
            Ok(state) => {
                state.0.window.request_redraw();
                self.state = Some(state);
            }
            Err(e) => self.fail(event_loop, e.to_string()),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                if let Some((ctx, ..)) = &self.state {
                    ctx.resize(size.width, size.height);
                }
            }
            WindowEvent::RedrawRequested => match self.frame() {
                Ok(true) => {
                    self.outcome = Some(Ok(()));
                    event_loop.exit();
                }
                Ok(false) => {
                    if let Some((ctx, ..)) = &self.state {
                        ctx.window.request_redraw();
                    }
                }
                Err(e) => self.fail(event_loop, e),
            },
            _ => {}
        }
    }
}
