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
    Ok(image::imageops::flip_vertical(&decode(path)?))
}

/// The course's cube-map face order (its files' order): left, right, front,
/// back, top, bottom.
pub const CUBE_FACE_NAMES: [&str; 6] = ["left", "right", "front", "back", "top", "bottom"];

/// Where each face in the course's order goes, as GL's cube-map layer index
/// (+X, −X, +Y, −Y, +Z, −Z = 0..6, wgpu's layer order too): right → +X,
/// left → −X, top → +Y, bottom → −Y, front → +Z, back → −Z.
pub const CUBE_FACE_LAYERS: [usize; 6] = [1, 0, 4, 5, 2, 3];

/// The direction a cube map's texel centre at `(s, t)` (each in 0..1; `t =
/// 0` the face image's first row) of layer `layer` (+X, −X, +Y, −Y, +Z,
/// −Z = 0..6) looks along: the inverse of the GL spec's face selection
/// (OpenGL 4.6, table 8.19: for +X `sc = −rz`, `tc = −ry`; −X `sc = rz`,
/// `tc = −ry`; +Y `sc = rx`, `tc = rz`; −Y `sc = rx`, `tc = −rz`; +Z `sc =
/// rx`, `tc = −ry`; −Z `sc = −rx`, `tc = −ry`; `s = (sc/|ma| + 1)/2`). Not
/// normalized: the major axis is ±1. Stand-in skies are made with it.
pub fn cube_direction(layer: usize, s: f32, t: f32) -> glam::Vec3 {
    let (sc, tc) = (2.0 * s - 1.0, 2.0 * t - 1.0);
    match layer {
        0 => glam::Vec3::new(1.0, -tc, -sc),
        1 => glam::Vec3::new(-1.0, -tc, sc),
        2 => glam::Vec3::new(sc, 1.0, tc),
        3 => glam::Vec3::new(sc, -1.0, -tc),
        4 => glam::Vec3::new(sc, -tc, 1.0),
        _ => glam::Vec3::new(-sc, -tc, -1.0),
    }
}

/// Decodes a cube map's six faces, in the course's order (left, right,
/// front, back, top, bottom), returned in layer order (+X, −X, +Y, −Y, +Z,
/// −Z). Faces are *not* flipped (2D textures are). Every face must be
/// square and the size of the first; an error names the face's file.
pub fn load_cube(faces: &[PathBuf; 6]) -> Result<[image::RgbaImage; 6], TextureError> {
    let mut layers: [image::RgbaImage; 6] = Default::default();
    let mut side = None;
    for (i, path) in faces.iter().enumerate() {
        let img = decode(path)?.to_rgba8();
        check_face(i, path, img.dimensions(), &mut side)?;
        layers[CUBE_FACE_LAYERS[i]] = img;
    }
    Ok(layers)
}

/// Checks a cube map's faces from their headers alone, as [`load_cube`]
/// would (square, one size), without decoding a pixel; a face that cannot
/// be read is left to the loader (drawn white with a warning, as a missing
/// 2D texture is). Scenes call it when they load, so that a cube map of
/// mismatched faces is an error naming the face's file before any frame.
pub fn check_cube(faces: &[PathBuf; 6]) -> Result<(), TextureError> {
    let mut side = None;
    for (i, path) in faces.iter().enumerate() {
        if let Some(size) = image_size(path) {
            check_face(i, path, size, &mut side)?;
        }
    }
    Ok(())
}

/// Face `i` (the course's order) of `size` is square and the size of the
/// faces before it (`side`, set by the first).
fn check_face(
    i: usize,
    path: &Path,
    (w, h): (u32, u32),
    side: &mut Option<u32>,
) -> Result<(), TextureError> {
    let err = |reason: String| TextureError {
        path: path.to_path_buf(),
        reason,
    };
    if w != h {
        return Err(err(format!(
            "the {} face of a cube map must be square, not {w}×{h}",
            CUBE_FACE_NAMES[i]
        )));
    }
    match *side {
        None => *side = Some(w),
        Some(s) if s != w => {
            return Err(err(format!(
                "the {} face is {w}×{h}, the first face {s}×{s}: a cube map's faces are one size",
                CUBE_FACE_NAMES[i]
            )));
        }
        Some(_) => {}
    }
    Ok(())
}

/// Decodes an image file with the limits of [`load_image`], not flipped.
fn decode(path: &Path) -> Result<image::DynamicImage, TextureError> {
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
    Ok(img)
}

/// Whether the image file at `path` has an alpha channel, from its header
/// alone (no pixel is decoded); `false` for anything but a regular file that
/// can be read (a missing texture is drawn with a white stand-in, opaque; a
/// device or a pipe is never read from).
pub fn has_alpha_channel(path: &Path) -> bool {
    use image::ImageDecoder;
    if !std::fs::metadata(path).is_ok_and(|m| m.is_file()) {
        return false;
    }
    image::ImageReader::open(path)
        .and_then(|r| r.with_guessed_format())
        .ok()
        .and_then(|r| r.into_decoder().ok())
        .is_some_and(|d| d.color_type().has_alpha())
}

/// The size in pixels of the image file at `path`, from its header alone;
/// `None` for anything but a regular, readable image file.
pub fn image_size(path: &Path) -> Option<(u32, u32)> {
    if !std::fs::metadata(path).is_ok_and(|m| m.is_file()) {
        return None;
    }
    image::image_dimensions(path).ok()
}

/// The next mip level of an RGBA8 image: half the size (at least 1 a side),
/// each texel the rounded mean of the (up to) 2 × 2 texels above it. The box
/// filter of GL's `glGenerateMipmap`, done on the CPU for wgpu (which has no
/// such call) and for the reference renderer.
pub fn next_mip_level(img: &image::RgbaImage) -> image::RgbaImage {
    let (w, h) = img.dimensions();
    let (nw, nh) = ((w / 2).max(1), (h / 2).max(1));
    image::RgbaImage::from_fn(nw, nh, |x, y| {
        let xs = [(2 * x).min(w - 1), (2 * x + 1).min(w - 1)];
        let ys = [(2 * y).min(h - 1), (2 * y + 1).min(h - 1)];
        let mut sum = [0u32; 4];
        for &sy in &ys {
            for &sx in &xs {
                for (s, c) in sum.iter_mut().zip(img.get_pixel(sx, sy).0) {
                    *s += u32::from(c);
                }
            }
        }
        image::Rgba(sum.map(|s| ((s + 2) / 4) as u8))
    })
}

/// Every mip level of `level0`, from itself down to 1 × 1.
pub fn mip_chain(level0: image::RgbaImage) -> Vec<image::RgbaImage> {
    let mut levels = vec![level0];
    while let Some(last) = levels.last().filter(|l| l.width() > 1 || l.height() > 1) {
        let next = next_mip_level(last);
        levels.push(next);
    }
    levels
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn alpha_channels_are_read_from_the_header() {
        let dir = std::env::temp_dir().join(format!("farol-alpha-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (rgba, rgb) = (dir.join("a.png"), dir.join("b.png"));
        image::RgbaImage::new(2, 2).save(&rgba).unwrap();
        image::RgbImage::new(2, 2).save(&rgb).unwrap();
        assert!(has_alpha_channel(&rgba));
        assert!(!has_alpha_channel(&rgb));
        assert!(!has_alpha_channel(&dir.join("missing.png")));
        assert!(!has_alpha_channel(&dir), "a folder");
        assert!(
            !has_alpha_channel(Path::new("/dev/zero")),
            "a device is not read"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn mip_levels_average_and_handle_odd_sizes() {
        let img = image::RgbaImage::from_fn(3, 2, |x, _| image::Rgba([(x * 100) as u8, 0, 0, 255]));
        let m = next_mip_level(&img);
        assert_eq!(m.dimensions(), (1, 1));
        assert_eq!(m.get_pixel(0, 0).0, [50, 0, 0, 255]);
        let chain = mip_chain(image::RgbaImage::new(8, 2));
        let sizes: Vec<_> = chain.iter().map(|l| l.dimensions()).collect();
        assert_eq!(sizes, [(8, 2), (4, 1), (2, 1), (1, 1)]);
    }
}
