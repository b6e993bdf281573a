//! # farol-backends
//!
//! The one place farol chooses a backend. The CLI, the viewer, the
//! benchmarks and the tests name a [`Backend`], and get from here:
//!
//! - a [`Headless`] renderer with its offscreen target (every backend built,
//!   the CPU reference always);
//! - a [`WindowRenderer`]: a window, its context or surface, and the
//!   renderer that draws into it (GL and wgpu), with one way to present a
//!   frame, paint over it, wait for it, resize and reload the shaders.
//!
//! Each is an enum over the concrete renderers, so a frame is drawn by one
//! `match` and static calls: what a frame costs is the backend's own.
//! Which backends exist is the cargo features `gl` and `wgpu`.
//!
//! ```
//! use farol_backends::{Backend, Headless};
//!
//! // The reference is always built; the GPU backends where their feature is.
//! assert!(Backend::Reference.built());
//! assert_eq!(Backend::from_name("wgpu-gl"), Some(Backend::WgpuGl));
//! let mut r = Headless::new(Backend::Reference, 4, 4).unwrap();
//! // A frame with no pass leaves the target as it was made: transparent black.
//! struct Nothing;
//! impl farol_gpu::Frame for Nothing {
//!     fn draw<D: farol_gpu::Device>(&mut self, _: &mut D) -> Result<(), D::Error> {
//!         Ok(())
//!     }
//! }
//! let image = r.render(&mut Nothing).unwrap();
//! assert_eq!(image.dimensions(), (4, 4));
//! ```

use farol_gpu::Frame;

/// A backend farol can draw with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Backend {
    /// OpenGL 3.3 core (glow + glutin); headless through EGL.
    Gl,
    /// wgpu on Vulkan (lavapipe without a GPU).
    Wgpu,
    /// wgpu on its GL backend (EGL).
    WgpuGl,
    /// The CPU reference rasterizer.
    Reference,
}

impl Backend {
    /// All four, in the order the tests list them.
    pub const ALL: [Self; 4] = [Self::Gl, Self::Wgpu, Self::WgpuGl, Self::Reference];

    /// The three GPU ones.
    pub const GPUS: [Self; 3] = [Self::Gl, Self::Wgpu, Self::WgpuGl];

    /// The default: GL where it is built, else wgpu, else the reference.
    pub const DEFAULT: Self = if cfg!(feature = "gl") {
        Self::Gl
    } else if cfg!(feature = "wgpu") {
        Self::Wgpu
    } else {
        Self::Reference
    };

    /// Its name on the command line (`--backend`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Gl => "gl",
            Self::Wgpu => "wgpu",
            Self::WgpuGl => "wgpu-gl",
            Self::Reference => "reference",
        }
    }

    /// Its name in tables and test reports (the API under wgpu said).
    pub fn label(self) -> &'static str {
        match self {
            Self::Gl => "gl",
            Self::Wgpu => "wgpu-vulkan",
            Self::WgpuGl => "wgpu-gl",
            Self::Reference => "reference",
        }
    }

    /// The backend of a [`Backend::name`] or a [`Backend::label`].
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL
            .into_iter()
            .find(|b| b.name() == name || b.label() == name)
    }

    /// Whether this build has it (its cargo feature).
    pub fn built(self) -> bool {
        match self {
            Self::Gl => cfg!(feature = "gl"),
            Self::Wgpu | Self::WgpuGl => cfg!(feature = "wgpu"),
            Self::Reference => true,
        }
    }

    /// The wgpu backend it runs on, for the two wgpu ones.
    #[cfg(feature = "wgpu")]
    pub fn wgpu_choice(self) -> Option<farol_wgpu::BackendChoice> {
        match self {
            Self::Wgpu => Some(farol_wgpu::BackendChoice::Vulkan),
            Self::WgpuGl => Some(farol_wgpu::BackendChoice::Gl),
            _ => None,
        }
    }
}

impl std::fmt::Display for Backend {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// What went wrong, by backend.
#[derive(Debug, thiserror::Error)]
pub enum BackendError {
    /// The backend is not in this build.
    #[error("this farol was built without the `{0}` backend (cargo feature)")]
    NotBuilt(&'static str),
    /// The backend has no window (the reference).
    #[error("the {0} backend has no window; use --headless")]
    NoWindow(&'static str),
    /// farol-gl's error.
    #[cfg(feature = "gl")]
    #[error(transparent)]
    Gl(#[from] farol_gl::GlError),
    /// farol-wgpu's error.
    #[cfg(feature = "wgpu")]
    #[error(transparent)]
    Wgpu(#[from] farol_wgpu::WgpuError),
    /// The reference's error.
    #[error(transparent)]
    Reference(#[from] farol_reference::ReferenceError),
    /// Making the window failed.
    #[cfg(any(feature = "gl", feature = "wgpu"))]
    #[error("the window could not be made: {0}")]
    Window(#[from] winit::error::OsError),
}

/// A program of the user's in the forms the backends take, of one
/// interface: GLSL stages, WGSL, and the CPU version the reference runs.
/// Each backend checks its form against the interface when it is added.
#[derive(Debug, Clone, Copy)]
pub struct ProgramSources {
    /// What it declares.
    pub interface: &'static farol_gpu::ProgramInterface,
    /// Its GLSL vertex stage: `(file name, text)`.
    pub vert: (&'static str, &'static str),
    /// Its GLSL fragment stage: `(file name, text)`.
    pub frag: (&'static str, &'static str),
    /// Its WGSL: `(file name, text)`.
    pub wgsl: (&'static str, &'static str),
    /// Its CPU version.
    pub cpu: fn() -> Box<dyn farol_reference::programs::CpuProgram>,
}

/// A headless renderer and its `width × height` RGBA8 target, on any
/// backend.
#[allow(clippy::large_enum_variant)] // a few per process: boxing would buy nothing
#[derive(Debug)]
pub enum Headless {
    /// farol-gl.
    #[cfg(feature = "gl")]
    Gl(farol_gl::OffscreenRenderer),
    /// farol-wgpu, on Vulkan or GL ([`Headless::backend`] says which).
    #[cfg(feature = "wgpu")]
    Wgpu(farol_wgpu::OffscreenRenderer, Backend),
    /// The CPU reference.
    Reference(farol_reference::ReferenceRenderer),
}

impl Headless {
    /// A `width × height` headless renderer on `backend`.
    pub fn new(backend: Backend, width: u32, height: u32) -> Result<Self, BackendError> {
        match backend {
            Backend::Reference => Ok(Self::Reference(farol_reference::ReferenceRenderer::new(
                width, height,
            ))),
            #[cfg(feature = "gl")]
            Backend::Gl => Ok(Self::Gl(farol_gl::OffscreenRenderer::new(width, height)?)),
            #[cfg(feature = "wgpu")]
            Backend::Wgpu | Backend::WgpuGl => Ok(Self::Wgpu(
                farol_wgpu::OffscreenRenderer::new(
                    backend
                        .wgpu_choice()
                        .unwrap_or(farol_wgpu::BackendChoice::Vulkan),
                    width,
                    height,
                )?,
                backend,
            )),
            #[allow(unreachable_patterns)]
            other => Err(BackendError::NotBuilt(other.name())),
        }
    }

    /// The backend it draws with.
    pub fn backend(&self) -> Backend {
        match self {
            #[cfg(feature = "gl")]
            Self::Gl(_) => Backend::Gl,
            #[cfg(feature = "wgpu")]
            Self::Wgpu(_, b) => *b,
            Self::Reference(_) => Backend::Reference,
        }
    }

    /// Draws `frame` into the target (the GPU may still be working).
    pub fn draw(&mut self, frame: &mut impl Frame) -> Result<(), BackendError> {
        match self {
            #[cfg(feature = "gl")]
            Self::Gl(r) => r.draw(frame)?,
            #[cfg(feature = "wgpu")]
            Self::Wgpu(r, _) => r.draw(frame)?,
            Self::Reference(r) => {
                r.render(frame)?;
            }
        }
        Ok(())
    }

    /// Waits until the GPU has finished every frame drawn so far.
    pub fn finish(&mut self) -> Result<(), BackendError> {
        match self {
            #[cfg(feature = "gl")]
            Self::Gl(r) => r.finish()?,
            #[cfg(feature = "wgpu")]
            Self::Wgpu(r, _) => r.finish()?,
            Self::Reference(_) => {}
        }
        Ok(())
    }

    /// The target's pixels, top row first.
    pub fn read(&mut self) -> Result<image::RgbaImage, BackendError> {
        Ok(match self {
            #[cfg(feature = "gl")]
            Self::Gl(r) => r.read()?,
            #[cfg(feature = "wgpu")]
            Self::Wgpu(r, _) => r.read()?,
            Self::Reference(r) => r.image(),
        })
    }

    /// A new `width × height` target in place of the old one: the
    /// renderer, its programs and its uploads kept (what a test of many
    /// scenes of many sizes wants).
    pub fn set_size(&mut self, width: u32, height: u32) -> Result<(), BackendError> {
        match self {
            #[cfg(feature = "gl")]
            Self::Gl(r) => r.set_size(width, height)?,
            #[cfg(feature = "wgpu")]
            Self::Wgpu(r, _) => r.set_size(width, height),
            Self::Reference(r) => r.set_size(width, height),
        }
        Ok(())
    }

    /// What the driver reported as a problem so far: GL's debug output's
    /// errors and warnings (its log keeps them); none on wgpu, whose
    /// errors fail the frame's read, and on the reference.
    pub fn problems(&self) -> Vec<String> {
        match self {
            #[cfg(feature = "gl")]
            Self::Gl(r) => r
                .context
                .debug
                .problems()
                .iter()
                .map(|m| format!("{m:?}"))
                .collect(),
            #[cfg(feature = "wgpu")]
            Self::Wgpu(..) => Vec::new(),
            Self::Reference(_) => Vec::new(),
        }
    }

    /// Makes `program` on this backend (its GLSL, WGSL or CPU form,
    /// checked against its interface): the handle a material names it by
    /// (`Material::set_shader`). Backends that add the same programs in the
    /// same order give the same handles.
    pub fn add_program(
        &mut self,
        program: &ProgramSources,
    ) -> Result<farol_gpu::ShaderHandle, BackendError> {
        Ok(match self {
            #[cfg(feature = "gl")]
            Self::Gl(r) => {
                // Another GL user on this thread (wgpu's GL backend) may
                // hold the context.
                r.context.make_current()?;
                let p = farol_gl::GlProgram::new(
                    r.context.gl.clone(),
                    program.interface,
                    &farol_gl::ShaderSource::new(program.vert.0, program.vert.1),
                    &farol_gl::ShaderSource::new(program.frag.0, program.frag.1),
                )?;
                r.renderer.add_program(p)
            }
            #[cfg(feature = "wgpu")]
            Self::Wgpu(r, _) => {
                let (file, source) = program.wgsl;
                r.renderer
                    .add_program_of(&r.gpu, program.interface, file, source)?
            }
            Self::Reference(r) => r.add_program((program.cpu)()),
        })
    }

    /// Uploads a mesh's buffers and loads its textures now, so that a
    /// missing texture is an error naming the file when the model is
    /// loaded (the reference loads at its first draw).
    pub fn upload(&mut self, mesh: &impl farol_gpu::Upload) -> Result<(), BackendError> {
        match self {
            #[cfg(feature = "gl")]
            Self::Gl(r) => {
                r.context.make_current()?;
                r.renderer.upload(mesh)?;
            }
            #[cfg(feature = "wgpu")]
            Self::Wgpu(r, _) => r.renderer.upload(mesh)?,
            Self::Reference(_) => {
                let _ = mesh;
            }
        }
        Ok(())
    }

    /// Rebuilds the built-in programs from the sources `read` gives
    /// ([`WindowRenderer::reload_builtins`]' reader): their count, or the
    /// error naming the file and line, the old programs kept. The
    /// reference's programs are Rust: it rebuilds none (0).
    #[cfg(any(feature = "gl", feature = "wgpu"))]
    pub fn reload_builtins(&mut self, read: &mut ShaderReader<'_>) -> Result<usize, String> {
        match self {
            #[cfg(feature = "gl")]
            Self::Gl(r) => {
                r.context.make_current().map_err(|e| e.to_string())?;
                window::reload_gl(&mut r.renderer, read)
            }
            #[cfg(feature = "wgpu")]
            Self::Wgpu(r, _) => window::reload_wgpu(&mut r.renderer, &r.gpu, read),
            Self::Reference(_) => Ok(0),
        }
    }

    /// The geometry buffers the backend holds on the GPU (`None` on the
    /// reference, which keeps no copies).
    pub fn gpu_buffer_count(&self) -> Option<usize> {
        match self {
            #[cfg(feature = "gl")]
            Self::Gl(r) => Some(r.renderer.gpu_buffer_count()),
            #[cfg(feature = "wgpu")]
            Self::Wgpu(r, _) => Some(r.renderer.gpu_buffer_count()),
            Self::Reference(_) => None,
        }
    }

    /// The textures the backend holds on the GPU (`None` on the reference).
    pub fn gpu_texture_count(&self) -> Option<usize> {
        match self {
            #[cfg(feature = "gl")]
            Self::Gl(r) => Some(r.renderer.gpu_texture_count()),
            #[cfg(feature = "wgpu")]
            Self::Wgpu(r, _) => Some(r.renderer.gpu_texture_count()),
            Self::Reference(_) => None,
        }
    }

    /// Draws `frame` and reads the image back.
    pub fn render(&mut self, frame: &mut impl Frame) -> Result<image::RgbaImage, BackendError> {
        self.draw(frame)?;
        self.read()
    }
}

#[cfg(any(feature = "gl", feature = "wgpu"))]
mod window;
#[cfg(any(feature = "gl", feature = "wgpu"))]
pub use window::{Capture, Paint, ShaderReader, WindowRenderer};
