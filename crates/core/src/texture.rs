//! Decoding texture images the way every backend uploads them.

use std::path::{Path, PathBuf};

/// Largest width or height accepted, in pixels.
pub const MAX_TEXTURE_SIDE: u32 = 16384;
/// Largest decoded allocation accepted, in bytes (a 8192 × 8192 RGBA8 image).
pub const MAX_TEXTURE_BYTES: u64 = 256 << 20;

/// A texture image could not be used.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("texture {}: {reason}", path.display())]
pub struct TextureError {
    /// The image file.
    pub path: PathBuf,
    /// Why.
    pub reason: String,
}

/// Decodes an image file (PNG, JPEG, TGA) to RGBA8, flipped vertically so that
/// row 0 is the image's bottom row, as the course loads textures.
///
/// Hostile files are refused without decoding them: a declared size over
/// [`MAX_TEXTURE_SIDE`] per side or [`MAX_TEXTURE_BYTES`] decoded (image's
/// `Limits`, checked against the header before any pixel is decoded), a
/// truncated or non-image file, or an empty (0-pixel) image.
pub fn load_image(path: &Path) -> Result<image::RgbaImage, TextureError> {
    let err = |reason: String| TextureError {
        path: path.to_path_buf(),
        reason,
    };
    let mut reader = image::ImageReader::open(path)
        .map_err(|e| err(format!("cannot open: {e}")))?
        .with_guessed_format()
        .map_err(|e| err(format!("cannot read: {e}")))?;
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_TEXTURE_SIDE);
    limits.max_image_height = Some(MAX_TEXTURE_SIDE);
    limits.max_alloc = Some(MAX_TEXTURE_BYTES);
    reader.limits(limits);
    let img = reader
        .decode()
        .map_err(|e| err(format!("cannot decode: {e}")))?;
    if img.width() == 0 || img.height() == 0 {
        return Err(err("the image is empty (0 pixels)".into()));
    }
    Ok(image::imageops::flip_vertical(&img.to_rgba8()))
}
