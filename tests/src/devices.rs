//! The four devices side by side — GL, wgpu-Vulkan, wgpu-GL and the CPU
//! reference, farol-backends' `Headless` each — with a user's program
//! registered on each, as the device contract's tests use them: a world
//! drawn on all four, or a frame of passes and draws issued by hand.

use farol_backends::{Backend, Headless};
use farol_core::{Device, Frame, ShaderHandle, World};

/// A user's program in the three forms the devices take, of one interface
/// (farol-backends' `ProgramSources`).
pub type UserProgram = farol_backends::ProgramSources;

/// A frame issued by hand through [`Device`], on any device.
pub trait HandFrame {
    /// Issues the frame on `device`; `program` is the user's program's handle
    /// there.
    fn run<D: Device>(&self, device: &mut D, program: ShaderHandle) -> Result<(), D::Error>;
}

/// A [`HandFrame`] with its program's handle, as a [`Frame`] any renderer
/// draws.
struct Hand<'a, H>(&'a H, ShaderHandle);

impl<H: HandFrame> Frame for Hand<'_, H> {
    fn draw<D: Device>(&mut self, device: &mut D) -> Result<(), D::Error> {
        self.0.run(device, self.1)
    }
}

/// The four renderers of one size, the user's program (if any) registered
/// on each as the same handle.
#[derive(Debug)]
pub struct Devices {
    all: [Headless; 4],
    handle: ShaderHandle,
}

impl Devices {
    /// The four renderers, `width × height`, with only the shipped programs.
    /// Panics when one cannot start.
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            all: Backend::ALL.map(|b| {
                Headless::new(b, width, height).unwrap_or_else(|e| panic!("{}: {e}", b.label()))
            }),
            handle: ShaderHandle(0),
        }
    }

    /// [`Devices::new`] with `program` made on each device (checked against
    /// its interface there) under one handle. Panics when a device refuses it.
    pub fn with_program(width: u32, height: u32, program: &UserProgram) -> Self {
        let mut d = Self::new(width, height);
        let handles = d.all.each_mut().map(|r| {
            let name = r.backend().label();
            r.add_program(program)
                .unwrap_or_else(|e| panic!("{name}: {e}"))
        });
        assert!(handles.iter().all(|h| *h == handles[0]), "{handles:?}");
        d.handle = handles[0];
        d
    }

    /// The world `make` builds (a fresh one for each), drawn on every device:
    /// `(name, image)` in the order GL, wgpu-Vulkan, wgpu-GL, reference.
    /// Panics on a device's error, wgpu's validation errors included.
    pub fn render(&mut self, make: impl Fn() -> World) -> Vec<(&'static str, image::RgbaImage)> {
        self.all
            .iter_mut()
            .map(|r| {
                let name = r.backend().label();
                let img = r
                    .render(&mut make())
                    .unwrap_or_else(|e| panic!("{name}: {e}"));
                (name, img)
            })
            .collect()
    }

    /// The handle the user's program is registered as on every device.
    pub fn handle(&self) -> ShaderHandle {
        self.handle
    }

    /// The world `make` builds (a fresh one for each) refused by every
    /// device: `(name, error)` in the order of [`Devices::render`]. Panics
    /// where a device draws it.
    pub fn refusals(&mut self, make: impl Fn() -> World) -> Vec<(&'static str, String)> {
        self.all
            .iter_mut()
            .map(|r| {
                let name = r.backend().label();
                match r.render(&mut make()) {
                    Ok(_) => panic!("{name} drew what it should refuse"),
                    Err(e) => (name, e.to_string()),
                }
            })
            .collect()
    }

    /// `frame` issued on every device, as [`Devices::render`] does a world.
    pub fn run(&mut self, frame: &impl HandFrame) -> Vec<(&'static str, image::RgbaImage)> {
        let handle = self.handle;
        self.all
            .iter_mut()
            .map(|r| {
                let name = r.backend().label();
                let img = r
                    .render(&mut Hand(frame, handle))
                    .unwrap_or_else(|e| panic!("{name}: {e}"));
                (name, img)
            })
            .collect()
    }
}

/// A user's program that puts each vertex where `mvp` puts it and writes
/// one colour, in its three forms: `interface` reads `mvp` and the position
/// alone (and says whether it writes colour), `cpu` makes its CPU form, a
/// [`Flat`] of the same interface and colour.
pub fn flat_program(
    interface: &'static farol_core::ProgramInterface,
    color: [f32; 4],
    cpu: fn() -> Box<dyn farol_reference::programs::CpuProgram>,
) -> UserProgram {
    let leak = |s: String| -> &'static str { Box::leak(s.into_boxed_str()) };
    let [r, g, b, a] = color.map(|c| format!("{c:?}"));
    UserProgram {
        interface,
        vert: (
            "flat.vert",
            "#version 330 core\nuniform mat4 mvp;\nin vec3 vpos;\nvoid main() {\n    gl_Position = mvp * vec4(vpos, 1.0);\n}\n",
        ),
        frag: (
            "flat.frag",
            leak(format!(
                "#version 330 core\nout vec4 fragColor;\nvoid main() {{\n    fragColor = vec4({r}, {g}, {b}, {a});\n}}\n"
            )),
        ),
        wgsl: (
            "flat.wgsl",
            leak(format!(
                "struct Uniforms {{\n    mvp: mat4x4<f32>,\n}}\n@group(0) @binding(0) var<uniform> u: Uniforms;\n\
                 override flip_y: f32 = 1.0;\n\n\
                 @vertex\nfn vs_main(@location(0) vpos: vec3<f32>) -> @builtin(position) vec4<f32> {{\n    \
                 let clip = u.mvp * vec4<f32>(vpos, 1.0);\n    \
                 return vec4<f32>(clip.x, clip.y * flip_y, 0.5 * (clip.z + clip.w), clip.w);\n}}\n\n\
                 @fragment\nfn fs_main() -> @location(0) vec4<f32> {{\n    return vec4<f32>({r}, {g}, {b}, {a});\n}}\n"
            )),
        ),
        cpu,
    }
}

/// [`flat_program`]'s CPU form: each vertex where `mvp` puts it, `color`
/// everywhere.
#[derive(Debug)]
pub struct Flat {
    /// The program's interface.
    pub interface: &'static farol_core::ProgramInterface,
    /// The colour it writes.
    pub color: farol_core::glam::Vec4,
}

impl farol_reference::programs::CpuProgram for Flat {
    fn interface(&self) -> &'static farol_core::ProgramInterface {
        self.interface
    }
    fn vertex(
        &self,
        u: &farol_core::uniforms::UniformBlock,
        input: &farol_reference::programs::VertexInput,
    ) -> farol_reference::programs::Varying {
        farol_reference::programs::Varying {
            clip: u.mat4(farol_core::uniforms::UniformId::MVP) * input.vertex.position.extend(1.0),
            ..Default::default()
        }
    }
    fn fragment(
        &self,
        _: &farol_reference::programs::Resources<'_>,
        _: &farol_reference::programs::FragmentInput,
    ) -> farol_core::glam::Vec4 {
        self.color
    }
}
