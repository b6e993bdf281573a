//! What can go wrong in the GL backend.

use std::path::PathBuf;

/// An error of the GL backend.
#[derive(Debug, thiserror::Error)]
pub enum GlError {
    /// A draw the frame refuses ([`farol_gpu::FrameError`]).
    #[error(transparent)]
    Frame(#[from] farol_gpu::FrameError),
    /// No OpenGL 3.3 context could be made.
    #[error("no OpenGL 3.3 core context could be made: {0}")]
    Context(String),
    /// A shader stage did not compile.
    #[error("{file}: the {stage} shader does not compile:\n{log}")]
    Compile {
        /// The shader's file name.
        file: String,
        /// "vertex" or "fragment".
        stage: &'static str,
        /// The driver's info log.
        log: String,
    },
    /// The program did not link.
    #[error("{files}: the program does not link:\n{log}")]
    Link {
        /// The shaders' file names.
        files: String,
        /// The driver's info log.
        log: String,
    },
    /// A program does not match the interface it was made for.
    #[error("{files}: {member} {problem} (program `{program}`)")]
    Interface {
        /// The shaders' file names.
        files: String,
        /// The interface's name.
        program: &'static str,
        /// The uniform, sampler or attribute at fault.
        member: String,
        /// What is wrong with it.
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
    /// The context was lost to a GPU reset; nothing drawn with it shows again.
    #[error(
        "the OpenGL context was lost ({0}); its objects are gone, so farol stops drawing with it \
         (restart, or make a new context and renderer)"
    )]
    ContextLost(ResetCause),
    /// A buffer texture needs more texels than the driver reads.
    #[error(
        "the {what} needs {texels} texels, past this driver's GL_MAX_TEXTURE_BUFFER_SIZE of \
         {limit} (fewer lights, or a smaller grid: the scene's `cluster_grid`, \
         World::set_cluster_settings)"
    )]
    Limit {
        /// "light buffer" or "cluster buffer".
        what: &'static str,
        /// The texels it needs.
        texels: u64,
        /// The driver's limit.
        limit: u64,
    },
    /// A GL object could not be created, or a framebuffer is incomplete.
    #[error("OpenGL: {0}")]
    Gl(String),
}

/// Who caused a context reset, as `glGetGraphicsResetStatus` reports it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ResetCause {
    /// `GL_GUILTY_CONTEXT_RESET`: this context's own work.
    Guilty,
    /// `GL_INNOCENT_CONTEXT_RESET`: another context's work.
    Innocent,
    /// `GL_UNKNOWN_CONTEXT_RESET`, or a status this code does not know.
    Unknown,
}

impl std::fmt::Display for ResetCause {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Guilty => "a reset caused by this context's own work",
            Self::Innocent => "a reset caused by another program's work",
            Self::Unknown => "a reset of unknown cause",
        })
    }
}
