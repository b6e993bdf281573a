//! The loader's error: which file, where, which buffer and element, what is wrong.

use std::fmt;
use std::path::PathBuf;

/// Line and column (both from 1; the column counts characters).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LineColumn {
    /// Line, from 1.
    pub line: usize,
    /// Column, from 1.
    pub column: usize,
}

impl LineColumn {
    /// The line and column of a byte offset in `text`.
    pub fn of(text: &str, offset: usize) -> Self {
        let before = &text.as_bytes()[..offset.min(text.len())];
        let line_start = before
            .iter()
            .rposition(|&b| b == b'\n')
            .map_or(0, |p| p + 1);
        Self {
            line: before.iter().filter(|&&b| b == b'\n').count() + 1,
            column: String::from_utf8_lossy(&before[line_start..])
                .chars()
                .count()
                + 1,
        }
    }
}

/// What is wrong.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ErrorKind {
    /// The file could not be read. The I/O error is part of the message and
    /// not also a `source()`, so that a chain printer says it once.
    #[error("cannot read the file: {0}")]
    Io(std::io::Error),
    /// The file is larger than [`crate::MAX_FILE_BYTES`]; nothing of it was parsed.
    #[error("the file is {} bytes; farol reads .msh.xml files of at most {limit} bytes", bytes.map_or_else(|| format!("over {limit}"), |b| b.to_string()))]
    TooLarge {
        /// Its size, where the file system tells it (a regular file).
        bytes: Option<u64>,
        /// [`crate::MAX_FILE_BYTES`].
        limit: u64,
    },
    /// The file is not UTF-8 text.
    #[error("the file is not UTF-8 text")]
    NotText,
    /// The file holds nothing but whitespace.
    #[error("the file is empty")]
    Empty,
    /// The XML itself is broken.
    #[error("malformed XML: {0}")]
    Xml(String),
    /// The root element is not `mesh`.
    #[error("the root element is <{0}>, expected <mesh>")]
    NotAMesh(String),
    /// A number that does not parse.
    #[error("value #{index} {text:?} is not a valid {expected}")]
    BadNumber {
        /// Position in the list, from 0.
        index: usize,
        /// The token.
        text: String,
        /// What was expected ("number", "unsigned integer", …).
        expected: &'static str,
    },
    /// NaN or infinite.
    #[error("value #{index} {text:?} is not finite")]
    NotFinite {
        /// Position in the list, from 0.
        index: usize,
        /// The token.
        text: String,
    },
    /// A list whose length is not a multiple of what each entry needs.
    #[error("has {count} values, not a multiple of {per}")]
    NotMultiple {
        /// Values found.
        count: usize,
        /// Values per entry.
        per: usize,
    },
    /// A per-vertex list whose entry count differs from the vertex count.
    #[error("has {count} values for {vertices} vertices (expected {expected})")]
    CountMismatch {
        /// Values found.
        count: usize,
        /// Vertices (from `coords`).
        vertices: usize,
        /// Values expected.
        expected: usize,
    },
    /// An index past the last vertex.
    #[error("index #{position} is {value}, but there are only {vertices} vertices")]
    IndexOutOfRange {
        /// Position in `indices`.
        position: usize,
        /// The index.
        value: u32,
        /// Vertices (from `coords`).
        vertices: usize,
    },
    /// Shininess outside 0..255.
    #[error("{0:?} is outside 0..255")]
    ShininessOutOfRange(String),
    /// A required element is missing.
    #[error("is missing")]
    Missing,
    /// An element given twice.
    #[error("appears twice")]
    Duplicate,
    /// A value not among the allowed words.
    #[error("{text:?} is not one of {allowed}")]
    BadWord {
        /// What was written.
        text: String,
        /// The allowed values.
        allowed: &'static str,
    },
    /// A list of the wrong length (a colour takes 3 or 4 values, a cube map six names).
    #[error("has {count} values, expected {expected}")]
    ValueCount {
        /// Values found.
        count: usize,
        /// Values expected.
        expected: &'static str,
    },
    /// A value that must be greater than zero (a refraction coefficient).
    #[error("{0:?} must be greater than 0")]
    NotPositive(String),
    /// A buffer's material has a normal map, but the buffer no texture
    /// coordinates to sample it at.
    #[error("a normal map needs texture coordinates, and this buffer has no <texcoords>")]
    NormalMapWithoutTexcoords,
    /// A submesh names a material the file's `<materials>` does not define.
    #[error("names the material {name:?}, but the file defines {defined}")]
    UnknownMaterial {
        /// The name the submesh gives.
        name: String,
        /// What the file defines: "only \"a\", \"b\"", or "no named material".
        defined: String,
    },
    /// A bone's keyframe number is not a non-negative integer.
    #[error("frame {0} is not a non-negative whole number")]
    BadFrame(f32),
    /// The skeleton, or a buffer's influences on it, fail core's checks
    /// (the message names the bone or the buffer and vertex, and the value).
    #[error("{0}")]
    Skeleton(farol_core::SkeletonError),
}

/// A .msh.xml file could not be loaded.
///
/// Displays as `file:line:column: buffer N: <element>: what is wrong`, leaving
/// out the parts that do not apply. Its fields are those of
/// [`LoadErrorDetails`], reached through `Deref` (boxed, so a `Result` stays small).
#[derive(Debug)]
pub struct LoadError(Box<LoadErrorDetails>);

impl From<LoadErrorDetails> for LoadError {
    fn from(details: LoadErrorDetails) -> Self {
        Self(Box::new(details))
    }
}

impl std::ops::Deref for LoadError {
    type Target = LoadErrorDetails;
    fn deref(&self) -> &LoadErrorDetails {
        &self.0
    }
}

/// Everything a [`LoadError`] says.
#[derive(Debug)]
pub struct LoadErrorDetails {
    /// The file.
    pub file: PathBuf,
    /// Where in the file, if known.
    pub position: Option<LineColumn>,
    /// Which `buffer`/`submesh` (from 0), if the problem is inside one.
    pub buffer: Option<usize>,
    /// The element at fault (`coords`, `material/shininess`, …), if any.
    pub element: Option<String>,
    /// What is wrong.
    pub kind: ErrorKind,
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some(p) = self.position {
            write!(f, ":{}:{}", p.line, p.column)?;
        }
        if let Some(b) = self.buffer {
            write!(f, ": buffer {b}")?;
        }
        if let Some(e) = &self.element {
            write!(f, ": <{e}>")?;
        }
        write!(f, ": {}", self.kind)
    }
}

/// No `source()`: the message already says the cause (an I/O error's text
/// included), and printing a chain would say it twice.
impl std::error::Error for LoadError {}
