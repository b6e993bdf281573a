//! What can go wrong in the wgpu backend.

use std::path::PathBuf;

/// An error of the wgpu backend.
#[derive(Debug, thiserror::Error)]
pub enum WgpuError {
    /// A draw the frame refuses ([`farol_gpu::FrameError`]).
    #[error(transparent)]
    Frame(#[from] farol_gpu::FrameError),
    /// No adapter of the requested backend.
    #[error("no wgpu adapter for {backend}: {reason}")]
    NoAdapter {
        /// The backend asked for.
        backend: String,
        /// What wgpu said.
        reason: String,
    },
    /// The device could not be created.
    #[error("cannot create the wgpu device: {0}")]
    Device(String),
    /// A WGSL source does not parse or validate.
    #[error("{file}: {message}")]
    Shader {
        /// The shader's file name.
        file: String,
        /// naga's or wgpu's message.
        message: String,
    },
    /// A WGSL source does not match its program's interface (the member named).
    #[error("{file}: uniform `{member}`: {problem}")]
    Layout {
        /// The shader's file name.
        file: String,
        /// The member at fault.
        member: String,
        /// What differs.
        problem: String,
    },
    /// A texture could not be loaded.
    #[error("texture {}: {reason}", path.display())]
    Texture {
        /// The image file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// wgpu reported a validation or out-of-memory error.
    #[error("wgpu: {0}")]
    Validation(String),
    /// Reading a target back failed.
    #[error("readback failed: {0}")]
    Readback(String),
    /// The device is lost (driver reset, or destroyed): the renderer cannot go on.
    #[error("the wgpu device is lost ({0}); restart the program")]
    DeviceLost(String),
    /// A surface could not be made or used.
    #[error("surface: {0}")]
    Surface(String),
}
