//! A display for the window tests: the one they find, or Xvfb.

use std::process::{Command, ExitCode};

/// Set in the child that [`rerun_without_display`] starts under `xvfb-run`.
const UNDER_XVFB: &str = "FAROL_UNDER_XVFB";

/// `None` where there is a display (X or Wayland): the caller goes on to open
/// its windows. Without one, runs this executable again under `xvfb-run -a`
/// and returns the child's result, `test` naming it in what is printed.
pub fn rerun_without_display(test: &str) -> Option<ExitCode> {
    if std::env::var_os("DISPLAY").is_some() || std::env::var_os("WAYLAND_DISPLAY").is_some() {
        return None;
    }
    if std::env::var_os(UNDER_XVFB).is_some() {
        eprintln!("{test}: still no display under xvfb-run");
        return Some(ExitCode::FAILURE);
    }
    let me = match std::env::current_exe() {
        Ok(me) => me,
        Err(e) => {
            eprintln!("{test}: cannot find its own executable ({e})");
            return Some(ExitCode::FAILURE);
        }
    };
    Some(
        match Command::new("xvfb-run")
            .arg("-a")
            .arg(&me)
            .env(UNDER_XVFB, "1")
            .status()
        {
            Ok(s) if s.success() => ExitCode::SUCCESS,
            Ok(s) => {
                eprintln!("{test}: failed under xvfb-run ({s})");
                ExitCode::FAILURE
            }
            Err(e) => {
                eprintln!(
                    "{test}: no display and xvfb-run cannot start ({e}); install xvfb (cargo xtask packages)"
                );
                ExitCode::FAILURE
            }
        },
    )
}

/// A window test's whole `main`: under a display (or Xvfb, through
/// [`rerun_without_display`]), `A`'s event loop run to its end, then the
/// exit of what `outcome` reads off the app ([`exit_with`]).
pub fn run_window_test<A: winit::application::ApplicationHandler + Default>(
    test: &str,
    outcome: impl FnOnce(A) -> Option<Result<(), String>>,
    summary: &str,
    passed: usize,
) -> ExitCode {
    if let Some(exit) = rerun_without_display(test) {
        return exit;
    }
    let mut app = A::default();
    let ran = winit::event_loop::EventLoop::new()
        .map_err(|e| e.to_string())
        .and_then(|event_loop| event_loop.run_app(&mut app).map_err(|e| e.to_string()));
    if let Err(e) = ran {
        eprintln!("{test}: the event loop failed ({e})");
        return ExitCode::FAILURE;
    }
    exit_with(test, outcome(app), summary, passed)
}

/// The exit of a window test whose event loop left `outcome`: `summary` and
/// "`passed` passed, 0 failed" on success, the reason otherwise.
pub fn exit_with(
    test: &str,
    outcome: Option<Result<(), String>>,
    summary: &str,
    passed: usize,
) -> ExitCode {
    match outcome {
        Some(Ok(())) => {
            println!("{test}: {summary}");
            println!("{passed} passed, 0 failed");
            ExitCode::SUCCESS
        }
        Some(Err(e)) => {
            eprintln!("{test}: {e}");
            ExitCode::FAILURE
        }
        None => {
            eprintln!("{test}: the event loop ended before any frame");
            ExitCode::FAILURE
        }
    }
}
