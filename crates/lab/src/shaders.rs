//! Shader hot reload's file side: a folder laid out as farol's `shaders/`
//! (`glsl/*.vert`, `glsl/*.frag`, the `glsl/*.glsl` they include,
//! `wgsl/*.wgsl`), watched with `notify`,
//! and read back for a renderer's `reload_builtins`.

use std::path::{Path, PathBuf};
use std::sync::mpsc;

use notify::Watcher;

/// Why a shader file could not be read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ShaderFileError {
    /// The file is missing, or cannot be read.
    #[error("{}: {reason}", path.display())]
    Unreadable {
        /// The file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// The file is empty (a save in progress, or a truncated file).
    #[error("{}: the file is empty", path.display())]
    Empty {
        /// The file.
        path: PathBuf,
    },
    /// The file is not UTF-8 text.
    #[error("{}: not UTF-8 text (byte {at})", path.display())]
    NotUtf8 {
        /// The file.
        path: PathBuf,
        /// The first byte that is not.
        at: usize,
    },
}

/// A watched shader folder.
pub struct ShaderDir {
    dir: PathBuf,
    events: mpsc::Receiver<notify::Result<notify::Event>>,
    /// When the last change not yet reported was seen.
    pending: std::cell::Cell<Option<std::time::Instant>>,
    _watcher: notify::RecommendedWatcher,
}

/// How long the folder must stay quiet after a change before it is
/// reported: an editor's save (or a copy) is several writes, and a reload
/// between them reads half a file.
pub const SETTLE: std::time::Duration = std::time::Duration::from_millis(100);

impl std::fmt::Debug for ShaderDir {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ShaderDir").field("dir", &self.dir).finish()
    }
}

impl ShaderDir {
    /// Watches `dir` (and its folders) for changes.
    pub fn watch(dir: &Path) -> anyhow::Result<Self> {
        let (tx, events) = mpsc::channel();
        let mut watcher = notify::recommended_watcher(tx)?;
        watcher
            .watch(dir, notify::RecursiveMode::Recursive)
            .map_err(|e| anyhow::anyhow!("cannot watch {}: {e}", dir.display()))?;
        Ok(Self {
            dir: dir.to_path_buf(),
            events,
            pending: std::cell::Cell::new(None),
            _watcher: watcher,
        })
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Whether a shader file was written, made, renamed or removed since the
    /// last time this said so, and the folder has been quiet for [`SETTLE`]
    /// since (never blocks).
    pub fn changed(&self) -> bool {
        while let Ok(event) = self.events.try_recv() {
            if let Ok(e) = event {
                let shader = e.paths.iter().any(|p| {
                    p.extension()
                        .and_then(|x| x.to_str())
                        .is_some_and(|x| matches!(x, "vert" | "frag" | "glsl" | "wgsl"))
                });
                if shader && !matches!(e.kind, notify::EventKind::Access(_)) {
                    self.pending.set(Some(std::time::Instant::now()));
                }
            }
        }
        match self.pending.get() {
            Some(at) if at.elapsed() >= SETTLE => {
                self.pending.set(None);
                true
            }
            _ => false,
        }
    }

    /// The file in this folder that stands for shipped file `shipped`
    /// (`shaders/glsl/lighting.frag` → `DIR/glsl/lighting.frag`).
    pub fn path_of(&self, shipped: &str) -> PathBuf {
        self.dir
            .join(shipped.strip_prefix("shaders/").unwrap_or(shipped))
    }

    /// The text of the file standing for `shipped`.
    pub fn read(&self, shipped: &str) -> Result<(PathBuf, String), ShaderFileError> {
        let path = self.path_of(shipped);
        let bytes = std::fs::read(&path).map_err(|e| ShaderFileError::Unreadable {
            path: path.clone(),
            reason: e.to_string(),
        })?;
        if bytes.iter().all(u8::is_ascii_whitespace) {
            return Err(ShaderFileError::Empty { path });
        }
        match String::from_utf8(bytes) {
            Ok(text) => Ok((path, text)),
            Err(e) => Err(ShaderFileError::NotUtf8 {
                path,
                at: e.utf8_error().valid_up_to(),
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn a_changed_shader_is_seen_and_bad_files_are_named() {
        let dir = std::env::temp_dir().join(format!("farol-lab-shaders-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("glsl")).unwrap();
        let file = dir.join("glsl/lighting.frag");
        std::fs::write(&file, "#version 330 core\nvoid main() {}\n").unwrap();
        let watched = ShaderDir::watch(&dir).unwrap();
        let (path, text) = watched.read("shaders/glsl/lighting.frag").unwrap();
        assert_eq!((path, text.lines().count()), (file.clone(), 2));
        assert!(!watched.changed());
        std::fs::write(&file, "#version 330 core\nvoid main() { }\n").unwrap();
        // inotify delivers within milliseconds; allow a second.
        let seen = (0..100).any(|_| {
            std::thread::sleep(std::time::Duration::from_millis(10));
            watched.changed()
        });
        assert!(seen, "the write was not seen");
        std::fs::write(&file, "  \n").unwrap();
        assert!(matches!(
            watched.read("shaders/glsl/lighting.frag"),
            Err(ShaderFileError::Empty { .. })
        ));
        std::fs::write(&file, b"#version 330\n\xff\xfe").unwrap();
        assert_eq!(
            watched.read("shaders/glsl/lighting.frag"),
            Err(ShaderFileError::NotUtf8 {
                path: file.clone(),
                at: 13
            })
        );
        std::fs::remove_file(&file).unwrap();
        let err = watched.read("shaders/glsl/lighting.frag").unwrap_err();
        assert!(err.to_string().contains("lighting.frag"), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
