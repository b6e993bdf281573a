//! Window smoke test: a real winit window with a GL 3.3 context renders a lit
//! sphere for a few frames, survives a 0 × 0 resize, and exits 0.
//!
//! Without a display it re-runs itself under `xvfb-run -a`. It has its own
//! `main` (no test harness) because winit wants its event loop on the main thread.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::process::ExitCode;

use farol_conformance::display::run_window_test;
use farol_conformance::scenes;
use farol_core::{Viewport, World};
use farol_gl::{GlRenderer, GlWindowContext};
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::WindowEvent;
use winit::event_loop::ActiveEventLoop;
use winit::window::{Window, WindowId};

const FRAMES: u32 = 6;

fn main() -> ExitCode {
    run_window_test(
        "window_gl",
        |app: App| app.outcome,
        &format!("{FRAMES} frames rendered in a window, 0x0 resize survived"),
        1,
    )
}

#[derive(Default)]
struct App {
    state: Option<(GlWindowContext, GlRenderer, World)>,
    frames: u32,
    outcome: Option<Result<(), String>>,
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
                "window_gl: robust context (reset status watched): {}",
                ctx.reset_watch().is_active()
            );
            Ok((ctx, renderer, scenes::lit_sphere().world))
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
