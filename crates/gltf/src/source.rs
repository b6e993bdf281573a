//! Reading a `.gltf` or `.glb` and the bytes it points to: the GLB
//! container, `data:` URIs and files beside it, with every length checked
//! before it is trusted.

use std::path::{Component, Path, PathBuf};

use base64::Engine;

use crate::error::{ErrorKind, GltfError};

/// The largest file read (a `.glb`, a `.bin` or an image): 1 GiB.
pub const MAX_FILE_BYTES: u64 = 1 << 30;

/// A parsed file: its document, and each buffer's bytes.
pub(crate) struct Source {
    pub file: PathBuf,
    pub document: gltf::Document,
    pub buffers: Vec<Vec<u8>>,
}

impl Source {
    /// An error at `at` in this file.
    pub fn error(&self, at: impl Into<String>, kind: ErrorKind) -> GltfError {
        error(&self.file, at, kind)
    }

    /// The bytes of buffer view `view`, checked against its buffer.
    pub fn view(&self, view: &gltf::buffer::View<'_>) -> Result<&[u8], GltfError> {
        let at = format!("bufferViews[{}]", view.index());
        let data = &self.buffers[view.buffer().index()];
        let (start, len) = (view.offset() as u64, view.length() as u64);
        let end = start.saturating_add(len);
        if end > data.len() as u64 {
            return Err(self.error(
                at,
                ErrorKind::OutOfBounds {
                    what: format!("buffers[{}]", view.buffer().index()),
                    start,
                    end,
                    len: data.len() as u64,
                },
            ));
        }
        Ok(&data[start as usize..end as usize])
    }

    /// The encoded bytes of an image: from a buffer view, a `data:` URI or
    /// a file beside this one.
    pub fn image_bytes(&self, image: &gltf::Image<'_>) -> Result<Vec<u8>, GltfError> {
        let at = format!("images[{}]", image.index());
        match image.source() {
            gltf::image::Source::View { view, .. } => Ok(self.view(&view)?.to_vec()),
            gltf::image::Source::Uri { uri, .. } => {
                uri_bytes(&self.file, &format!("{at}.uri"), uri)
            }
        }
    }
}

pub(crate) fn error(file: &Path, at: impl Into<String>, kind: ErrorKind) -> GltfError {
    GltfError {
        file: file.to_path_buf(),
        at: at.into(),
        kind,
    }
}

/// Reads a whole file of at most [`MAX_FILE_BYTES`], refused from its size
/// before anything is read (and once one byte more has come, for a stream
/// that never ends).
pub(crate) fn read_file(file: &Path, at: &str, path: &Path) -> Result<Vec<u8>, GltfError> {
    use std::io::Read;
    let read_error = |e: std::io::Error| {
        error(
            file,
            at,
            ErrorKind::Read {
                path: path.to_path_buf(),
                reason: e.to_string(),
            },
        )
    };
    let f = std::fs::File::open(path).map_err(read_error)?;
    let too_large = |bytes| {
        error(
            file,
            at,
            ErrorKind::TooLarge {
                bytes,
                limit: MAX_FILE_BYTES,
            },
        )
    };
    let meta = f.metadata().map_err(read_error)?;
    if meta.len() > MAX_FILE_BYTES {
        return Err(too_large(meta.len()));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    f.take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(read_error)?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(too_large(bytes.len() as u64));
    }
    Ok(bytes)
}

/// Parses `bytes` (the contents of `file`): a GLB container or JSON, the
/// document validated against the schema, and every buffer resolved.
pub(crate) fn parse(file: &Path, bytes: &[u8]) -> Result<Source, GltfError> {
    let (json, bin) = if bytes.starts_with(b"glTF") {
        split_glb(file, bytes)?
    } else {
        (bytes, None)
    };
    let root: gltf::json::Root = gltf::json::deserialize::from_slice(json)
        .map_err(|e| error(file, "JSON", ErrorKind::Json(e.to_string())))?;
    // gltf-json 1.4.1's validation reads the POSITION accessor by its
    // index before it checks the index (and panics past the end): checked
    // here first.
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            let position =
                gltf::json::validation::Checked::Valid(gltf::json::mesh::Semantic::Positions);
            if let Some(index) = primitive.attributes.get(&position)
                && index.value() >= root.accessors.len()
            {
                return Err(error(
                    file,
                    format!("meshes[{m}].primitives[{p}].attributes.POSITION"),
                    ErrorKind::Json(format!(
                        "accessor {}, past the file's {} accessors",
                        index.value(),
                        root.accessors.len()
                    )),
                ));
            }
        }
    }
    let document = gltf::Document::from_json(root).map_err(|e| match e {
        gltf::Error::Validation(errors) => {
            let (path, what) = errors
                .first()
                .map_or(("JSON".to_owned(), String::new()), |(p, e)| {
                    (p.as_str().to_owned(), e.to_string())
                });
            let more = match errors.len() {
                0 | 1 => String::new(),
                n => format!(" (and {} more)", n - 1),
            };
            error(file, path, ErrorKind::Json(format!("{what}{more}")))
        }
        other => error(file, "JSON", ErrorKind::Json(other.to_string())),
    })?;
    let mut buffers = Vec::new();
    for buffer in document.buffers() {
        let at = format!("buffers[{}]", buffer.index());
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => bin.map(<[u8]>::to_vec).ok_or_else(|| {
                error(
                    file,
                    &at,
                    ErrorKind::Glb("no BIN chunk for the buffer with no URI".into()),
                )
            })?,
            gltf::buffer::Source::Uri(uri) => uri_bytes(file, &format!("{at}.uri"), uri)?,
        };
        if (data.len() as u64) < buffer.length() as u64 {
            return Err(error(
                file,
                format!("{at}.byteLength"),
                ErrorKind::OutOfBounds {
                    what: "the buffer's data".into(),
                    start: 0,
                    end: buffer.length() as u64,
                    len: data.len() as u64,
                },
            ));
        }
        buffers.push(data);
    }
    Ok(Source {
        file: file.to_path_buf(),
        document,
        buffers,
    })
}

/// The JSON chunk and the BIN chunk (if any) of a GLB, every length
/// checked against the bytes there are.
fn split_glb<'a>(file: &Path, bytes: &'a [u8]) -> Result<(&'a [u8], Option<&'a [u8]>), GltfError> {
    let bad = |at: &str, reason: String| error(file, at, ErrorKind::Glb(reason));
    let word = |at: usize| -> Option<u32> {
        bytes
            .get(at..at + 4)
            .and_then(|b| b.try_into().ok())
            .map(u32::from_le_bytes)
    };
    let (Some(version), Some(length)) = (word(4), word(8)) else {
        return Err(bad(
            "GLB header",
            format!("{} bytes, shorter than the 12-byte header", bytes.len()),
        ));
    };
    if version != 2 {
        return Err(bad("GLB header", format!("version {version}, not 2")));
    }
    if length as usize != bytes.len() {
        return Err(bad(
            "GLB header",
            format!("says {length} bytes, and the file has {}", bytes.len()),
        ));
    }
    let mut at = 12usize;
    let mut chunks = Vec::new();
    while at < bytes.len() {
        let n = chunks.len();
        let here = format!("GLB chunk {n}");
        let (Some(len), Some(kind)) = (word(at), word(at + 4)) else {
            return Err(bad(&here, format!("truncated header at byte {at}")));
        };
        let start = at + 8;
        let end = start
            .checked_add(len as usize)
            .filter(|&e| e <= bytes.len());
        let Some(end) = end else {
            return Err(bad(
                &here,
                format!(
                    "says {len} bytes from byte {start}, past the file's {}",
                    bytes.len()
                ),
            ));
        };
        chunks.push((kind, &bytes[start..end]));
        // Chunks are padded to 4 bytes.
        at = end.next_multiple_of(4);
    }
    const JSON: u32 = 0x4E4F_534A;
    const BIN: u32 = 0x004E_4942;
    match chunks.as_slice() {
        [(JSON, json), rest @ ..] => {
            let bin = rest.iter().find(|(k, _)| *k == BIN).map(|(_, b)| *b);
            Ok((json, bin))
        }
        [(kind, _), ..] => Err(bad("GLB chunk 0", format!("type 0x{kind:08X}, not JSON"))),
        [] => Err(bad("GLB", "no JSON chunk".into())),
    }
}

/// The bytes a URI names: a `data:` URI decoded, or a file beside `file`
/// (percent-decoded; an absolute path, another scheme, or a path that
/// leaves `file`'s folder is refused).
fn uri_bytes(file: &Path, at: &str, uri: &str) -> Result<Vec<u8>, GltfError> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let Some((_, payload)) = rest.split_once(";base64,") else {
            return Err(error(
                file,
                at,
                ErrorKind::Uri {
                    uri: shorten(uri),
                    reason: "is a data: URI that is not base64",
                },
            ));
        };
        return base64::engine::general_purpose::STANDARD
            .decode(payload.trim_end())
            .map_err(|e| error(file, at, ErrorKind::Base64(e.to_string())));
    }
    let refuse = |reason| {
        error(
            file,
            at,
            ErrorKind::Uri {
                uri: shorten(uri),
                reason,
            },
        )
    };
    if uri.contains("://") || uri.starts_with('/') || uri.starts_with('\\') {
        return Err(refuse(
            "is not a relative path: farol reads only files beside the glTF",
        ));
    }
    let decoded = percent_decode(uri).ok_or_else(|| refuse("has a bad %-escape"))?;
    let relative = Path::new(&decoded);
    let mut depth = 0i32;
    for c in relative.components() {
        match c {
            Component::Normal(_) => depth += 1,
            Component::CurDir => {}
            Component::ParentDir => {
                depth -= 1;
                if depth < 0 {
                    return Err(refuse("leaves the glTF file's folder"));
                }
            }
            Component::RootDir | Component::Prefix(_) => {
                return Err(refuse(
                    "is not a relative path: farol reads only files beside the glTF",
                ));
            }
        }
    }
    let path = file.parent().unwrap_or(Path::new("")).join(relative);
    read_file(file, at, &path)
}

/// `%XX` escapes decoded (URIs in glTF are URI-encoded).
fn percent_decode(s: &str) -> Option<String> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = s.get(i + 1..i + 3)?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// A URI for a message: a long `data:` URI cut short.
fn shorten(uri: &str) -> String {
    if uri.len() > 60 {
        let cut = (0..=60)
            .rev()
            .find(|&i| uri.is_char_boundary(i))
            .unwrap_or(0);
        format!("{}…", &uri[..cut])
    } else {
        uri.to_owned()
    }
}
