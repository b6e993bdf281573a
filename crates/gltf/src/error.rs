//! What can be wrong with a glTF file, named by file and JSON path.

use std::path::PathBuf;

/// A glTF file could not be imported: the file, where in it (a JSON path
/// such as `meshes[0].primitives[1].attributes.POSITION`, or the GLB
/// header), and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}: {at}: {kind}", file.display())]
pub struct GltfError {
    /// The `.gltf` or `.glb` file.
    pub file: PathBuf,
    /// Where in it: a JSON path, or `GLB header`, `GLB chunk 0`.
    pub at: String,
    /// What is wrong.
    pub kind: ErrorKind,
}

/// What is wrong, by kind.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ErrorKind {
    /// A file could not be read.
    #[error("cannot read {}: {reason}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The system's reason.
        reason: String,
    },
    /// A file is larger than farol reads.
    #[error("{bytes} bytes, more than the {limit} farol reads")]
    TooLarge {
        /// Its size.
        bytes: u64,
        /// The limit.
        limit: u64,
    },
    /// The binary container is malformed (truncated, wrong chunk lengths).
    #[error("malformed GLB: {0}")]
    Glb(String),
    /// The JSON does not parse, or breaks the schema.
    #[error("{0}")]
    Json(String),
    /// A `data:` URI's base64 does not decode.
    #[error("bad base64 in a data: URI: {0}")]
    Base64(String),
    /// A URI farol does not follow: one that leaves the file's folder, an
    /// absolute path or another scheme.
    #[error("the URI {uri:?} {reason}")]
    Uri {
        /// The URI.
        uri: String,
        /// Why it is refused.
        reason: &'static str,
    },
    /// Bytes an accessor, view or image reads lie past the end of what
    /// holds them.
    #[error("reads bytes {start}..{end}, past the {len} bytes of {what}")]
    OutOfBounds {
        /// What holds them.
        what: String,
        /// First byte read.
        start: u64,
        /// One past the last.
        end: u64,
        /// Length of what holds them.
        len: u64,
    },
    /// A count past farol's limit, refused before anything is allocated.
    #[error("{count} {what}, more than the {limit} farol imports")]
    TooMany {
        /// What is counted.
        what: &'static str,
        /// How many the file says.
        count: u64,
        /// The limit.
        limit: u64,
    },
    /// An index past the vertex count.
    #[error("index {index} (at {at}) is past the {vertices} vertices")]
    Index {
        /// The index.
        index: u32,
        /// Its place in the index list.
        at: usize,
        /// Vertices in the primitive.
        vertices: usize,
    },
    /// A value that is not a number, or infinite.
    #[error("value {index} is {value}, not a finite number")]
    NotFinite {
        /// Which element.
        index: usize,
        /// The value.
        value: f32,
    },
    /// An accessor of a type or component type the attribute cannot have.
    #[error("is {got}, and {what} takes {want}")]
    Type {
        /// What reads it.
        what: &'static str,
        /// What it is.
        got: String,
        /// What is taken.
        want: &'static str,
    },
    /// A primitive mode farol does not draw.
    #[error("mode {0} is not drawn: farol draws triangles, strips and fans")]
    Mode(&'static str),
    /// A primitive with no POSITION.
    #[error("has no POSITION attribute")]
    NoPositions,
    /// The primitive's attributes have different counts.
    #[error("{what} has {got} elements and POSITION {want}")]
    Count {
        /// The attribute.
        what: String,
        /// Its count.
        got: usize,
        /// POSITION's count.
        want: usize,
    },
    /// An index list that is not whole triangles.
    #[error("{0} indices are not whole triangles")]
    Triangles(usize),
    /// An extension farol does not implement, that the file requires (or
    /// one farol refuses: Draco, meshopt and quantized geometry).
    #[error("needs the extension {0}, which farol does not implement")]
    Extension(String),
    /// An image could not be decoded.
    #[error("{0}")]
    Image(String),
    /// No scene or node by that name or index.
    #[error("has no scene or node {0:?}")]
    NoSuchPart(String),
    /// Nothing in the chosen scene to draw.
    #[error("has no mesh to draw")]
    Empty,
}
