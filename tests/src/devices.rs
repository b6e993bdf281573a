//! The four devices side by side — GL, wgpu-Vulkan, wgpu-GL and the CPU
//! reference — with a user's program registered on each, as the device
//! contract's tests use them: a world drawn on all four, or a frame of
//! passes and draws issued by hand.

use farol_core::{Device, ProgramInterface, ShaderHandle, World};
use farol_gl::ShaderSource;
use farol_reference::programs::CpuProgram;

/// A user's program in the three forms the devices take, of one interface.
#[derive(Debug, Clone)]
pub struct UserProgram {
    /// What it declares.
    pub interface: &'static ProgramInterface,
    /// Its GLSL vertex stage.
    pub vert: ShaderSource,
    /// Its GLSL fragment stage.
    pub frag: ShaderSource,
    /// Its WGSL: `(file name, source)`.
    pub wgsl: (&'static str, &'static str),
    /// Its CPU version.
    pub cpu: fn() -> Box<dyn CpuProgram>,
}

/// A frame issued by hand through [`Device`], on any device.
pub trait HandFrame {
    /// Issues the frame on `device`; `program` is the user's program's handle
    /// there.
    fn run<D: Device>(&self, device: &mut D, program: ShaderHandle) -> Result<(), D::Error>;
}

/// The four renderers of one size, the user's program (if any) registered
/// on each as the same handle.
#[derive(Debug)]
pub struct Devices {
    gl: farol_gl::OffscreenRenderer,
    wgpu: [(farol_wgpu::OffscreenRenderer, &'static str); 2],
    reference: farol_reference::ReferenceRenderer,
    handle: ShaderHandle,
}

impl Devices {
    /// The four renderers, `width × height`, with only the shipped programs.
    /// Panics when one cannot start.
    pub fn new(width: u32, height: u32) -> Self {
        let wgpu = |choice| {
            farol_wgpu::OffscreenRenderer::new(choice, width, height)
                .unwrap_or_else(|e| panic!("wgpu ({choice:?}): {e}"))
        };
        Self {
            gl: farol_gl::OffscreenRenderer::new(width, height)
                .unwrap_or_else(|e| panic!("gl: {e}")),
            wgpu: [
                (wgpu(farol_wgpu::BackendChoice::Vulkan), "wgpu-vulkan"),
                (wgpu(farol_wgpu::BackendChoice::Gl), "wgpu-gl"),
            ],
            reference: farol_reference::ReferenceRenderer::new(width, height),
            handle: ShaderHandle(0),
        }
    }

    /// [`Devices::new`] with `program` made on each device (checked against
    /// its interface there) under one handle. Panics when a device refuses it.
    pub fn with_program(width: u32, height: u32, program: &UserProgram) -> Self {
        let mut d = Self::new(width, height);
        // wgpu's GL backend made its own context current on this thread.
        d.gl.context
            .make_current()
            .unwrap_or_else(|e| panic!("gl: {e}"));
        let gl = farol_gl::GlProgram::new(
            d.gl.context.gl.clone(),
            program.interface,
            &program.vert,
            &program.frag,
        )
        .unwrap_or_else(|e| panic!("gl: {e}"));
        d.handle = d.gl.renderer.add_program(gl);
        for (r, name) in &mut d.wgpu {
            let (file, source) = program.wgsl;
            let handle = r
                .renderer
                .add_program_of(&r.gpu, program.interface, file, source)
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(handle, d.handle, "{name}");
        }
        assert_eq!(d.reference.add_program((program.cpu)()), d.handle);
        d
    }

    /// The world `make` builds (a fresh one for each), drawn on every device:
    /// `(name, image)` in the order GL, wgpu-Vulkan, wgpu-GL, reference.
    /// Panics on a device's error, wgpu's validation errors included.
    pub fn render(&mut self, make: impl Fn() -> World) -> Vec<(&'static str, image::RgbaImage)> {
        let mut images = vec![(
            "gl",
            self.gl
                .render(&mut make())
                .unwrap_or_else(|e| panic!("gl: {e}")),
        )];
        for (r, name) in &mut self.wgpu {
            let img = r
                .render(&mut make())
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            assert!(r.gpu.take_errors().is_empty(), "{name}");
            images.push((*name, img));
        }
        let img = self
            .reference
            .render(&mut make())
            .unwrap_or_else(|e| panic!("reference: {e}"));
        images.push(("reference", img));
        images
    }

    /// The handle the user's program is registered as on every device.
    pub fn handle(&self) -> ShaderHandle {
        self.handle
    }

    /// The world `make` builds (a fresh one for each) refused by every
    /// device: `(name, error)` in the order of [`Devices::render`]. Panics
    /// where a device draws it.
    pub fn refusals(&mut self, make: impl Fn() -> World) -> Vec<(&'static str, String)> {
        let refused = |name: &str, r: Result<image::RgbaImage, String>| match r {
            Ok(_) => panic!("{name} drew what it should refuse"),
            Err(e) => e,
        };
        let mut errors = vec![(
            "gl",
            refused("gl", self.gl.render(&mut make()).map_err(|e| e.to_string())),
        )];
        for (r, name) in &mut self.wgpu {
            let e = refused(name, r.render(&mut make()).map_err(|e| e.to_string()));
            errors.push((*name, e));
        }
        let e = refused(
            "reference",
            self.reference
                .render(&mut make())
                .map_err(|e| e.to_string()),
        );
        errors.push(("reference", e));
        errors
    }

    /// `frame` issued on every device, as [`Devices::render`] does a world.
    pub fn run(&mut self, frame: &impl HandFrame) -> Vec<(&'static str, image::RgbaImage)> {
        let handle = self.handle;
        let gl = &mut self.gl;
        // wgpu's GL backend makes its own context current on this thread.
        gl.context
            .make_current()
            .unwrap_or_else(|e| panic!("gl: {e}"));
        gl.renderer
            .render_with(&gl.target, |d| frame.run(d, handle))
            .unwrap_or_else(|e| panic!("gl: {e}"));
        let mut images = vec![("gl", gl.read().unwrap_or_else(|e| panic!("gl: {e}")))];
        for (r, name) in &mut self.wgpu {
            r.renderer
                .render_with(&r.target, |d| frame.run(d, handle))
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            let img = r.read().unwrap_or_else(|e| panic!("{name}: {e}"));
            assert!(r.gpu.take_errors().is_empty(), "{name}");
            images.push((*name, img));
        }
        frame
            .run(&mut self.reference, handle)
            .unwrap_or_else(|e| panic!("reference: {e}"));
        images.push(("reference", self.reference.image()));
        images
    }
}
