//! # farol-mesh-xml
//!
//! The course's mesh format, `.msh.xml`, as real files write it: both layouts
//! (`mesh/buffers/buffer/material` and the older `mesh/submeshes/submesh`,
//! with its Practice-7 files' `<materials>` block of named materials that
//! submeshes refer to, `<diffuse>` for the colour), one comma-separated list
//! per element, `%f`-style numbers, CRLF or LF, texture paths relative to the
//! file (backslashes allowed). An element the loader does not read is never
//! dropped in silence: it is listed in [`MeshDocument::ignored`] and warned
//! about once, with its line.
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
//! ```
//! let text = "<mesh><buffers><buffer>
//!     <material><color>1,0.5,0.2,1</color><shininess>32</shininess></material>
//!     <indices>0,1,2</indices>
//!     <coords>-1,-1,0, 1,-1,0, 0,1,0</coords>
//! </buffer></buffers></mesh>";
//! let file = std::path::Path::new("triangle.msh.xml");
//! let document = farol_mesh_xml::parse_document(text, file)?;
//! let mesh = document.to_mesh(std::path::Path::new("."));
//! assert_eq!((mesh.parts.len(), mesh.vertex_count()), (1, 3));
//! assert_eq!(mesh.parts[0].material.shininess(), 32);
//! // A mistake is an error naming the file, the line and what is wrong.
//! let broken = text.replace("0,1,2", "0,1,7");
//! let e = farol_mesh_xml::parse_document(&broken, file).unwrap_err().to_string();
//! assert!(e.contains("triangle.msh.xml") && e.contains('7'), "{e}");
//! # Ok::<(), farol_mesh_xml::LoadError>(())
//! ```

mod convert;
mod document;
mod error;
mod numbers;
mod parse;
pub mod synthetic;
mod write;

use std::path::Path;

pub use convert::resolve_texture_path;
pub use document::{
    BoneElement, BufferElement, IgnoredElement, Layout, MaterialElement, MeshDocument,
    NamedMaterialElement,
};
pub use error::{ErrorKind, LineColumn, LoadError, LoadErrorDetails};
pub use write::{NumberStyle, write_document};

/// Parses .msh.xml text; `file` names the source in errors.
pub fn parse_document(text: &str, file: &Path) -> Result<MeshDocument, LoadError> {
    let doc = parse::parse(text, file)?;
    doc.check_skeleton().map_err(|(element, e)| {
        LoadError::from(LoadErrorDetails {
            file: file.to_path_buf(),
            position: None,
            buffer: None,
            element: Some(element.to_owned()),
            kind: ErrorKind::Skeleton(e),
        })
    })?;
    Ok(doc)
}

/// The largest .msh.xml file read: 1 GiB, some 30 million vertices with
/// normals and texture coordinates — past what a GPU buffer takes by default
/// (wgpu's 256 MiB holds 8 million vertices). A larger file is refused from its
/// size before anything is read; a stream that never ends (`/dev/zero`) is
/// refused once it has given one byte more.
pub const MAX_FILE_BYTES: u64 = 1 << 30;

/// Reads and parses a .msh.xml file (at most [`MAX_FILE_BYTES`]).
pub fn load_document(path: &Path) -> Result<MeshDocument, LoadError> {
    let at = |kind| error_at(path, kind);
    let file = std::fs::File::open(path).map_err(|e| at(ErrorKind::Io(e)))?;
    let size = file
        .metadata()
        .ok()
        .filter(|m| m.is_file())
        .map(|m| m.len());
    let bytes = read_capped(file, size, MAX_FILE_BYTES).map_err(at)?;
    let text = std::str::from_utf8(&bytes).map_err(|_| at(ErrorKind::NotText))?;
    parse_document(text, path)
}

/// Reads `reader` to its end, refusing more than `limit` bytes: from `size`
/// (what the file system says) before reading anything, or once `limit + 1`
/// bytes have come from a stream that does not say.
fn read_capped(
    reader: impl std::io::Read,
    size: Option<u64>,
    limit: u64,
) -> Result<Vec<u8>, ErrorKind> {
    use std::io::Read;
    if let Some(bytes) = size.filter(|&b| b > limit) {
        return Err(ErrorKind::TooLarge {
            bytes: Some(bytes),
            limit,
        });
    }
    let mut bytes = Vec::with_capacity(size.unwrap_or(0) as usize);
    reader
        .take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(ErrorKind::Io)?;
    if bytes.len() as u64 > limit {
        return Err(ErrorKind::TooLarge { bytes: None, limit });
    }
    Ok(bytes)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stream_that_never_ends_is_cut_at_the_limit() {
        // `/dev/zero` at 1 GiB would allocate the GiB; the same path, at 1 MiB.
        let limit = 1 << 20;
        match read_capped(std::io::repeat(b' '), None, limit) {
            Err(ErrorKind::TooLarge {
                bytes: None,
                limit: l,
            }) => assert_eq!(l, limit),
            other => panic!("not refused: {other:?}"),
        }
        // A stream of exactly the limit is read whole.
        let exact = read_capped(
            std::io::Read::take(std::io::repeat(b' '), limit),
            None,
            limit,
        )
        .unwrap();
        assert_eq!(exact.len() as u64, limit);
    }

    #[test]
    fn a_claimed_size_over_the_limit_is_refused_before_reading() {
        // The reader would fail if read at all.
        struct Unreadable;
        impl std::io::Read for Unreadable {
            fn read(&mut self, _: &mut [u8]) -> std::io::Result<usize> {
                panic!("read although the size was refused")
            }
        }
        match read_capped(Unreadable, Some(11), 10) {
            Err(ErrorKind::TooLarge {
                bytes: Some(11),
                limit: 10,
            }) => {}
            other => panic!("not refused from its size: {other:?}"),
        }
    }
}
