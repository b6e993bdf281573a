//! Window smoke test: a winit window with a wgpu surface (Vulkan, then wgpu's GL
//! backend) renders a lit sphere for a few frames each — the last one read
//! back from the surface, where lit pixels must show —, survives a 0 × 0
//! size, and exits 0.
//!
//! Without a display it re-runs itself under `xvfb-run -a`. It has its own
//! `main` (no test harness) because winit wants its event loop on the main thread.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::process::ExitCode;
use std::sync::Arc;

use farol_conformance::display::run_window_test;
use farol_conformance::scenes;
use farol_core::{Viewport, World};
use farol_wgpu::window::WgpuWindow;
use farol_wgpu::{BackendChoice, WgpuRenderer};
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::WindowEvent;
use winit::event_loop::ActiveEventLoop;
use winit::window::{Window, WindowId};

const FRAMES: u32 = 5;
const BACKENDS: [BackendChoice; 2] = [BackendChoice::Vulkan, BackendChoice::Gl];

fn main() -> ExitCode {
    run_window_test(
        "window_wgpu",
        |app: App| app.outcome,
        &format!(
            "{FRAMES} frames in a wgpu window on each of {BACKENDS:?}, the last read back and lit, 0x0 survived"
        ),
        BACKENDS.len(),
    )
}

#[derive(Default)]
struct App {
    current: Option<(WgpuWindow, WgpuRenderer, World)>,
    backend: usize,
    frames: u32,
    outcome: Option<Result<(), String>>,
}

impl App {
    fn open(&mut self, event_loop: &ActiveEventLoop) -> Result<(), String> {
        let backend = BACKENDS[self.backend];
        let attributes = Window::default_attributes()
            .with_title(format!("farol wgpu smoke test ({backend:?})"))
            .with_inner_size(PhysicalSize::new(160, 120));
        let window = Arc::new(
            event_loop
                .create_window(attributes)
                .map_err(|e| e.to_string())?,
        );
        let surface = WgpuWindow::new(window, backend).map_err(|e| e.to_string())?;
        let renderer = WgpuRenderer::new(&surface.gpu).map_err(|e| e.to_string())?;
        surface.window.request_redraw();
        self.current = Some((surface, renderer, scenes::lit_sphere().world));
        self.frames = 0;
        Ok(())
    }

    /// Renders one frame; `Ok(true)` when this backend is done.
    fn frame(&mut self) -> Result<bool, String> {
        let (surface, renderer, world) = self.current.as_mut().ok_or("no window")?;
        let size = surface.window.inner_size();
        let camera = world.cameras()[0];
        if let Some(c) = world.get_mut(camera).and_then(|e| e.as_camera_mut()) {
            c.viewport = Viewport::full(size.width, size.height);
        }
        self.frames += 1;
        if self.frames < FRAMES {
            surface.render(renderer, world).map_err(|e| e.to_string())?;
        } else {
            // The last frame is read back from the surface: the sphere shows.
            let shot = surface
                .render_and_capture(renderer, world)
                .map_err(|e| e.to_string())?
                .ok_or("no frame could be drawn")?;
            let lit = shot.pixels().filter(|p| p[0] > 40).count();
            println!(
                "window_wgpu: {:?}: {lit} lit pixels of {}×{} in the window ({:?})",
                BACKENDS[self.backend],
                shot.width(),
                shot.height(),
                surface.format()
            );
            if lit < 50 {
                return Err(format!(
                    "the window shows almost nothing ({lit} lit pixels)"
                ));
            }
            // Minimized and restored, repeatedly: 0 × 0 is ignored and
            // rendering skips such frames.
            for (w, h) in [(0, 0), (160, 120), (0, 0), (1, 1), (0, 0), (200, 90)].repeat(3) {
                surface.resize(w, h);
                surface.render(renderer, world).map_err(|e| e.to_string())?;
            }
            let _ = surface.window.request_inner_size(PhysicalSize::new(0, 0));
            surface.render(renderer, world).map_err(|e| e.to_string())?;
            return Ok(true);
        }
        Ok(false)
    }

    fn fail(&mut self, event_loop: &ActiveEventLoop, message: String) {
        self.outcome = Some(Err(message));
        event_loop.exit();
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.current.is_none()
            && self.outcome.is_none()
            && let Err(e) = self.open(event_loop)
        {
            self.fail(event_loop, format!("{:?}: {e}", BACKENDS[self.backend]));
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                if let Some((surface, ..)) = &mut self.current {
                    surface.resize(size.width, size.height);
                }
            }
            WindowEvent::RedrawRequested => match self.frame() {
                Ok(true) => {
                    self.current = None;
                    self.backend += 1;
                    if self.backend == BACKENDS.len() {
                        self.outcome = Some(Ok(()));
                        event_loop.exit();
                    } else if let Err(e) = self.open(event_loop) {
                        self.fail(event_loop, format!("{:?}: {e}", BACKENDS[self.backend]));
                    }
                }
                Ok(false) => {
                    if let Some((surface, ..)) = &self.current {
                        surface.window.request_redraw();
                    }
                }
                Err(e) => self.fail(event_loop, format!("{:?}: {e}", BACKENDS[self.backend])),
            },
            _ => {}
        }
    }
}
