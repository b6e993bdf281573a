//! # farol-mesh-xml
//!
//! The course's mesh format, `.msh.xml`, as real files write it: both layouts
//! (`mesh/buffers/buffer/material` and the older `mesh/submeshes/submesh`), one
//! comma-separated list per element, `%f`-style numbers, CRLF or LF, texture
//! paths relative to the file (backslashes allowed).
//!
//! - [`load`] reads a file into a [`farol_core::Mesh`] (smooth normals where the
//!   file has none, with a warning).
//! - [`load_document`] / [`parse_document`] give the file's own data model,
//!   [`MeshDocument`], element by element.
//! - [`write_document`] writes a document back; with [`NumberStyle::Exact`] the
//!   round trip is exact.
//!
//! Bad input is a [`LoadError`] naming the file, the line and column, the
//! buffer and the element — never a panic.
//!
//! Speed: one pass of [quick-xml](quick_xml) events over the text, numbers parsed
//! in place from the borrowed text with a correctly rounded fast path for
//! `%f`-style floats (see `benches/load.rs`).

mod convert;
mod document;
mod error;
mod numbers;
mod parse;
pub mod synthetic;
mod write;

use std::path::Path;

pub use convert::resolve_texture_path;
pub use document::{BoneElement, BufferElement, Layout, MaterialElement, MeshDocument};
pub use error::{ErrorKind, LineColumn, LoadError, LoadErrorDetails};
pub use write::{NumberStyle, write_document};

/// Parses .msh.xml text; `file` names the source in errors.
pub fn parse_document(text: &str, file: &Path) -> Result<MeshDocument, LoadError> {
    parse::parse(text, file)
}

/// The largest .msh.xml file read: 1 GiB, some 30 million vertices with
/// normals and texture coordinates — past what a GPU buffer takes by default
/// (wgpu's 256 MiB holds 8 million vertices). A larger file is refused from its
/// size before anything is read; a stream that never ends (`/dev/zero`) stops
/// at this many bytes.
pub const MAX_FILE_BYTES: u64 = 1 << 30;

/// Reads and parses a .msh.xml file (at most [`MAX_FILE_BYTES`]).
pub fn load_document(path: &Path) -> Result<MeshDocument, LoadError> {
    use std::io::Read;
    let at = |kind| error_at(path, kind);
    let too_large = |bytes| {
        at(ErrorKind::TooLarge {
            bytes,
            limit: MAX_FILE_BYTES,
        })
    };
    let file = std::fs::File::open(path).map_err(|e| at(ErrorKind::Io(e)))?;
    let size = file
        .metadata()
        .ok()
        .filter(|m| m.is_file())
        .map(|m| m.len());
    if let Some(bytes) = size.filter(|&b| b > MAX_FILE_BYTES) {
        return Err(too_large(Some(bytes)));
    }
    let mut bytes = Vec::with_capacity(size.unwrap_or(0) as usize);
    file.take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| at(ErrorKind::Io(e)))?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(too_large(None));
    }
    let text = std::str::from_utf8(&bytes).map_err(|_| error_at(path, ErrorKind::NotText))?;
    parse_document(text, path)
}

/// Loads a .msh.xml file as a mesh; texture paths are resolved against the
/// file's folder.
pub fn load(path: &Path) -> Result<farol_core::Mesh, LoadError> {
    let doc = load_document(path)?;
    Ok(doc.to_mesh(path.parent().unwrap_or(Path::new(""))))
}

/// Writes `mesh` to `path` as .msh.xml (texture paths relative to the file's folder).
pub fn save(mesh: &farol_core::Mesh, path: &Path, style: NumberStyle) -> std::io::Result<()> {
    let base = path.parent().unwrap_or(Path::new(""));
    std::fs::write(
        path,
        write_document(&MeshDocument::from_mesh(mesh, base), style),
    )
}

fn error_at(path: &Path, kind: ErrorKind) -> LoadError {
    LoadErrorDetails {
        file: path.to_path_buf(),
        position: None,
        buffer: None,
        element: None,
        kind,
    }
    .into()
}
