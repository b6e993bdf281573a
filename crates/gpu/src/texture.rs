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
    let reader = image::ImageReader::open(path).map_err(|e| err(format!("cannot open: {e}")))?;
    let img = decode_limited(reader).map_err(err)?;
    if img.width() == 0 || img.height() == 0 {
        return Err(err("the image is empty (0 pixels)".into()));
    }
    Ok(img)
}

/// Decodes what `reader` reads, its format guessed, within the limits of
/// [`load_image`] (checked against the header before any pixel is
/// decoded); the error says why.
fn decode_limited<R: std::io::BufRead + std::io::Seek>(
    reader: image::ImageReader<R>,
) -> Result<image::DynamicImage, String> {
    let mut reader = reader
        .with_guessed_format()
        .map_err(|e| format!("cannot read: {e}"))?;
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_TEXTURE_SIDE);
    limits.max_image_height = Some(MAX_TEXTURE_SIDE);
    limits.max_alloc = Some(MAX_TEXTURE_BYTES);
    reader.limits(limits);
    reader.decode().map_err(|e| format!("cannot decode: {e}"))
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
    use super::{Filter, Sampler, Wrap};

    #[test]
    fn wraps_read_the_specification_s_texels() {
        let run = |w: Wrap| (-4..6).map(|i| w.texel(i, 3)).collect::<Vec<_>>();
        assert_eq!(run(Wrap::Repeat), [2, 0, 1, 2, 0, 1, 2, 0, 1, 2]);
        assert_eq!(run(Wrap::MirroredRepeat), [2, 2, 1, 0, 0, 1, 2, 2, 1, 0]);
        assert_eq!(run(Wrap::ClampToEdge), [0, 0, 0, 0, 0, 1, 2, 2, 2, 2]);
    }

    #[test]
    fn every_sampler_has_its_own_code_and_the_course_s_is_0() {
        let wraps = [Wrap::Repeat, Wrap::MirroredRepeat, Wrap::ClampToEdge];
        let filters = [Filter::Nearest, Filter::Linear];
        let mut codes = std::collections::HashSet::new();
        for wrap_u in wraps {
            for wrap_v in wraps {
                for mag in filters {
                    for min in filters {
                        for mipmap in [None, Some(Filter::Nearest), Some(Filter::Linear)] {
                            let s = Sampler {
                                wrap_u,
                                wrap_v,
                                mag,
                                min,
                                mipmap,
                            };
                            assert!(codes.insert(s.code()), "{s:?}");
                        }
                    }
                }
            }
        }
        assert_eq!(codes.len(), 3 * 3 * 2 * 2 * 3);
        assert_eq!(Sampler::COURSE.code(), 0);
    }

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

/// How a sampler reads a 2D image beyond `[0, 1]`, per axis (GL's and
/// glTF's wrap modes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Wrap {
    /// The image tiles (the course's, and glTF's default).
    #[default]
    Repeat,
    /// The image tiles, every other copy mirrored.
    MirroredRepeat,
    /// The edge texel extends.
    ClampToEdge,
}

impl Wrap {
    /// The texel column (or row) that integer coordinate `i` reads in a
    /// level `size` texels across, by the GL specification's rule (OpenGL
    /// 4.6, §8.14.2): `i mod size`; `(size − 1) − mirror((i mod 2·size) −
    /// size)`, `mirror(a)` being `a` for `a ≥ 0` and `−(1 + a)` else;
    /// `i` clamped to `[0, size − 1]`.
    pub fn texel(self, i: i64, size: u32) -> u32 {
        let n = i64::from(size.max(1));
        let t = match self {
            Self::Repeat => i.rem_euclid(n),
            Self::MirroredRepeat => {
                let a = i.rem_euclid(2 * n) - n;
                (n - 1) - if a >= 0 { a } else { -(1 + a) }
            }
            Self::ClampToEdge => i.clamp(0, n - 1),
        };
        t as u32
    }
}

/// How a sampler blends texels: within a level, or between levels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Filter {
    /// The nearest one.
    Nearest,
    /// A linear blend of the two (per axis) around.
    #[default]
    Linear,
}

/// How a 2D image is sampled: wrap modes and filters (a GL sampler object,
/// a wgpu sampler, a glTF `samplers[i]`). Every device draws each of these
/// states, and the reference by the GL specification's formulas (§8.14).
///
/// Level selection (`λ = log2 ρ`): magnified (`mag`, on level 0) where
/// `λ ≤ 0`, minified (`min`) where `λ > 0`, with the levels `mipmap` says:
/// none (level 0 alone), the nearest level, or the two around `λ` blended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Sampler {
    /// Wrap along `u`.
    pub wrap_u: Wrap,
    /// Wrap along `v`.
    pub wrap_v: Wrap,
    /// The magnification filter.
    pub mag: Filter,
    /// The minification filter, within a level.
    pub min: Filter,
    /// Between levels: `None` reads level 0 alone.
    pub mipmap: Option<Filter>,
}

impl Sampler {
    /// The course's sampler, every 2D image's unless its material says
    /// otherwise: repeat, `LINEAR` magnification, `LINEAR_MIPMAP_LINEAR`
    /// minification (trilinear).
    pub const COURSE: Self = Self {
        wrap_u: Wrap::Repeat,
        wrap_v: Wrap::Repeat,
        mag: Filter::Linear,
        min: Filter::Linear,
        mipmap: Some(Filter::Linear),
    };

    /// A number that tells samplers apart, 0 for [`Sampler::COURSE`] (it
    /// is folded into a binding's identity).
    pub fn code(self) -> u8 {
        let wrap = |w: Wrap| match w {
            Wrap::Repeat => 0u8,
            Wrap::MirroredRepeat => 1,
            Wrap::ClampToEdge => 2,
        };
        let filter = |f: Filter| u8::from(f == Filter::Nearest);
        let mipmap = match self.mipmap {
            Some(Filter::Linear) => 0u8,
            Some(Filter::Nearest) => 1,
            None => 2,
        };
        wrap(self.wrap_u)
            | wrap(self.wrap_v) << 2
            | filter(self.mag) << 4
            | filter(self.min) << 5
            | mipmap << 6
    }
}

impl Default for Sampler {
    fn default() -> Self {
        Self::COURSE
    }
}

/// A 2D image already decoded in memory (a glTF file's embedded image): RGBA8
/// stored as every device uploads it, row 0 the image's bottom row. Each has
/// an id no other has, by which devices keep their copy, as they keep a
/// file's by its path.
#[derive(Debug, Clone)]
pub struct Pixels {
    id: u64,
    name: String,
    image: image::RgbaImage,
    alpha: bool,
}

impl PartialEq for Pixels {
    fn eq(&self, other: &Self) -> bool {
        self.id == other.id
    }
}
impl Eq for Pixels {}
impl std::hash::Hash for Pixels {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        self.id.hash(state);
    }
}

impl Pixels {
    /// Pixels from an image whose row 0 is its top row (as decoders give
    /// and as glTF's UVs address it): flipped as [`load_image`] flips a
    /// file. `name` says where it came from in warnings and errors
    /// (`"Box.glb: images[0]"`). An empty image is refused.
    pub fn from_top_down(
        name: impl Into<String>,
        image: image::RgbaImage,
    ) -> Result<Self, TextureError> {
        let name = name.into();
        if image.width() == 0 || image.height() == 0 {
            return Err(TextureError {
                path: PathBuf::from(&name),
                reason: "the image is empty (0 pixels)".into(),
            });
        }
        static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
        let alpha = image.pixels().any(|p| p.0[3] < 255);
        Ok(Self {
            id: NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            name,
            image: image::imageops::flip_vertical(&image),
            alpha,
        })
    }

    /// Decodes an encoded image (PNG, JPEG) held in memory with the limits
    /// of [`load_image`]; `name` names it in the error. `opaque`: every
    /// alpha set to 1 (for a material that ignores it, glTF's OPAQUE).
    pub fn decode(
        name: impl Into<String>,
        bytes: &[u8],
        opaque: bool,
    ) -> Result<Self, TextureError> {
        let name = name.into();
        let err = |reason: String| TextureError {
            path: PathBuf::from(&name),
            reason,
        };
        let mut img = decode_limited(image::ImageReader::new(std::io::Cursor::new(bytes)))
            .map_err(err)?
            .to_rgba8();
        if opaque {
            for px in img.pixels_mut() {
                px.0[3] = 255;
            }
        }
        Self::from_top_down(name, img)
    }

    /// The id devices key their copy by.
    pub fn id(&self) -> u64 {
        self.id
    }
    /// Where it came from, for messages.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The pixels, row 0 the bottom row.
    pub fn image(&self) -> &image::RgbaImage {
        &self.image
    }
    /// Whether any pixel is not opaque (what a file's alpha channel says
    /// for [`has_alpha_channel`]).
    pub fn has_alpha(&self) -> bool {
        self.alpha
    }
}

/// A 2D image to sample, owned: a file, loaded by the device on first use,
/// or pixels in memory.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Image2D {
    /// An image file.
    File(PathBuf),
    /// Pixels already decoded.
    Pixels(std::sync::Arc<Pixels>),
}

impl Image2D {
    /// It, borrowed.
    pub fn as_ref(&self) -> ImageRef<'_> {
        match self {
            Self::File(path) => ImageRef::File(path),
            Self::Pixels(p) => ImageRef::Pixels(p),
        }
    }
}

impl From<PathBuf> for Image2D {
    fn from(path: PathBuf) -> Self {
        Self::File(path)
    }
}

impl From<&str> for Image2D {
    fn from(path: &str) -> Self {
        Self::File(PathBuf::from(path))
    }
}

impl From<&Path> for Image2D {
    fn from(path: &Path) -> Self {
        Self::File(path.to_path_buf())
    }
}

impl From<std::sync::Arc<Pixels>> for Image2D {
    fn from(p: std::sync::Arc<Pixels>) -> Self {
        Self::Pixels(p)
    }
}

/// A 2D image to sample, borrowed: a file or pixels in memory.
#[derive(Debug, Clone, Copy)]
pub enum ImageRef<'a> {
    /// An image file.
    File(&'a Path),
    /// Pixels already decoded.
    Pixels(&'a Pixels),
}

impl PartialEq for ImageRef<'_> {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (Self::File(a), Self::File(b)) => a == b,
            (Self::Pixels(a), Self::Pixels(b)) => a.id == b.id,
            _ => false,
        }
    }
}
impl Eq for ImageRef<'_> {}

impl<'a> ImageRef<'a> {
    /// Its pixels as devices upload them, row 0 the bottom row: a file
    /// decoded by [`load_image`], or a copy of the pixels.
    pub fn load(self) -> Result<image::RgbaImage, TextureError> {
        match self {
            Self::File(path) => load_image(path),
            Self::Pixels(p) => Ok(p.image.clone()),
        }
    }
    /// Whether it has alpha: a file's channel ([`has_alpha_channel`]), or
    /// any pixel not opaque.
    pub fn has_alpha(self) -> bool {
        match self {
            Self::File(path) => has_alpha_channel(path),
            Self::Pixels(p) => p.alpha,
        }
    }
    /// Its size in pixels: a file's from its header alone ([`image_size`];
    /// `None` for a file that cannot be read), or the pixels'.
    pub fn size(self) -> Option<(u32, u32)> {
        match self {
            Self::File(path) => image_size(path),
            Self::Pixels(p) => Some(p.image.dimensions()),
        }
    }
    /// The file, if it is one.
    pub fn path(self) -> Option<&'a Path> {
        match self {
            Self::File(path) => Some(path),
            Self::Pixels(_) => None,
        }
    }
    /// How messages name it: the file's path, or the pixels' name.
    pub fn name(self) -> std::borrow::Cow<'a, str> {
        match self {
            Self::File(path) => path.to_string_lossy(),
            Self::Pixels(p) => std::borrow::Cow::Borrowed(p.name.as_str()),
        }
    }
    /// A kind and a number, equal for the same image while what it borrows
    /// lives: a file by its path's address, pixels by their id (never
    /// compares paths' text).
    #[inline]
    pub fn identity(self) -> (u8, u64) {
        match self {
            Self::File(path) => (1, path.as_os_str().as_encoded_bytes().as_ptr() as u64),
            Self::Pixels(p) => (5, p.id),
        }
    }
}
