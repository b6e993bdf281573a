//! Context loss: `glGetGraphicsResetStatus` on a robust context.
//!
//! A GPU reset (a hung shader, a driver update, a laptop switching GPUs)
//! leaves a *robust* context lost: every call afterwards does nothing and
//! `glGetGraphicsResetStatus` says why. farol's contexts ask for
//! `LOSE_CONTEXT_ON_RESET` robustness where the driver offers it, and the
//! renderer checks the status once per frame, so a loss becomes
//! [`GlError::ContextLost`] — a clear error and a clean exit — instead of
//! frames that silently stay black. glow does not expose the call, so its
//! entry point is loaded by hand here.

use std::ffi::{CStr, c_void};

use crate::error::GlError;

/// `glGetGraphicsResetStatus`'s signature.
pub type ResetStatusFn = unsafe extern "system" fn() -> u32;

pub use crate::error::ResetCause;

/// Watches one context for resets. Cheap to copy; a watch without an entry
/// point (a context that is not robust) never reports one.
#[derive(Debug, Clone, Copy, Default)]
pub struct ResetWatch {
    status: Option<ResetStatusFn>,
}

impl ResetWatch {
    /// A watch that never reports (for contexts without robustness).
    pub const NONE: Self = Self { status: None };

    /// Loads `glGetGraphicsResetStatus` (core since 4.5) or its KHR, ARB or
    /// EXT form through `get_proc_address`; [`ResetWatch::NONE`] if none exists.
    ///
    /// # Safety
    /// `get_proc_address` must return null or the address of the named GL
    /// function for the context this watch will be used with, and that
    /// context must be current whenever [`ResetWatch::check`] runs.
    pub unsafe fn load(get_proc_address: impl Fn(&CStr) -> *const c_void) -> Self {
        for name in [
            c"glGetGraphicsResetStatus",
            c"glGetGraphicsResetStatusKHR",
            c"glGetGraphicsResetStatusARB",
            c"glGetGraphicsResetStatusEXT",
        ] {
            let address = get_proc_address(name);
            if !address.is_null() {
                // SAFETY: a non-null address of this GL function, whose
                // signature is `GLenum (void)`.
                let status =
                    unsafe { std::mem::transmute::<*const c_void, ResetStatusFn>(address) };
                return Self {
                    status: Some(status),
                };
            }
        }
        Self::NONE
    }

    /// A watch over a status function obtained elsewhere (a context made by
    /// the caller; a stand-in that simulates a reset in tests).
    pub fn from_status_fn(status: ResetStatusFn) -> Self {
        Self {
            status: Some(status),
        }
    }

    /// Whether this watch can see a reset at all.
    pub fn is_active(&self) -> bool {
        self.status.is_some()
    }

    /// `Err(GlError::ContextLost)` once the context has been reset.
    pub fn check(&self) -> Result<(), GlError> {
        let Some(status) = self.status else {
            return Ok(());
        };
        // SAFETY: `load`'s contract (or the caller's function) — a current
        // context's glGetGraphicsResetStatus, which takes no arguments.
        let cause = match unsafe { status() } {
            glow::NO_ERROR => return Ok(()),
            glow::GUILTY_CONTEXT_RESET => ResetCause::Guilty,
            glow::INNOCENT_CONTEXT_RESET => ResetCause::Innocent,
            _ => ResetCause::Unknown,
        };
        Err(GlError::ContextLost(cause))
    }
}
