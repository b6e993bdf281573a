//! 2D textures from image files (PNG, JPEG, TGA).

use std::path::Path;

use farol_gpu::texture::{Filter, ImageRef, Sampler, Wrap};
use std::sync::Arc;

use glow::HasContext;

use crate::error::GlError;

/// A 2D texture: RGBA8, mipmapped, linear filtering, repeat wrap, the image
/// flipped vertically on load as the course does (so `v = 0` is the bottom row).
pub struct GlTexture {
    gl: Arc<glow::Context>,
    texture: glow::Texture,
    size: (u32, u32),
}

impl std::fmt::Debug for GlTexture {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GlTexture")
            .field("size", &self.size)
            .finish()
    }
}

/// Decodes an image file as every backend uploads it (see
/// [`farol_gpu::texture::load_image`]).
pub fn load_image(path: &Path) -> Result<image::RgbaImage, GlError> {
    farol_gpu::texture::load_image(path).map_err(|e| GlError::Texture {
        path: e.path,
        reason: e.reason,
    })
}

/// `glTexImage2D` of RGBA8 pixels into `target` (a 2D texture or a cube
/// face) at mip `level`.
///
/// # Safety
/// A current context, the texture bound to `target` and `UNPACK_ALIGNMENT`
/// 1 (RGBA8 rows are packed).
unsafe fn image_rgba8(gl: &glow::Context, target: u32, level: i32, img: &image::RgbaImage) {
    // SAFETY: the caller's; the data is the image's w × h × 4 bytes.
    unsafe {
        gl.tex_image_2d(
            target,
            level,
            glow::RGBA8 as i32,
            img.width() as i32,
            img.height() as i32,
            0,
            glow::RGBA,
            glow::UNSIGNED_BYTE,
            glow::PixelUnpackData::Slice(Some(img.as_raw())),
        );
    }
}

impl GlTexture {
    /// Loads an image (a file or pixels in memory); a missing or unreadable
    /// file is an error naming it.
    pub fn load(gl: Arc<glow::Context>, image: ImageRef<'_>) -> Result<Self, GlError> {
        let img = image.load().map_err(|e| GlError::Texture {
            path: e.path,
            reason: e.reason,
        })?;
        Self::from_rgba(gl, &img)
    }

    /// Uploads RGBA8 pixels, bottom row first, with the mip chain every
    /// device uploads ([`farol_gpu::texture::mip_chain`], not
    /// `glGenerateMipmap`, whose filter for a side that is not a power of two
    /// is the driver's own).
    pub fn from_rgba(gl: Arc<glow::Context>, img: &image::RgbaImage) -> Result<Self, GlError> {
        let (w, h) = img.dimensions();
        let levels = farol_gpu::texture::mip_chain(img.clone());
        // SAFETY: a current context; each level's data is its w × h × 4 bytes.
        unsafe {
            let texture = gl.create_texture().map_err(GlError::Gl)?;
            gl.bind_texture(glow::TEXTURE_2D, Some(texture));
            gl.pixel_store_i32(glow::UNPACK_ALIGNMENT, 1);
            for (level, l) in levels.iter().enumerate() {
                image_rgba8(&gl, glow::TEXTURE_2D, level as i32, l);
            }
            gl.tex_parameter_i32(
                glow::TEXTURE_2D,
                glow::TEXTURE_MAX_LEVEL,
                levels.len() as i32 - 1,
            );
            gl.tex_parameter_i32(
                glow::TEXTURE_2D,
                glow::TEXTURE_MIN_FILTER,
                glow::LINEAR_MIPMAP_LINEAR as i32,
            );
            gl.tex_parameter_i32(
                glow::TEXTURE_2D,
                glow::TEXTURE_MAG_FILTER,
                glow::LINEAR as i32,
            );
            gl.tex_parameter_i32(glow::TEXTURE_2D, glow::TEXTURE_WRAP_S, glow::REPEAT as i32);
            gl.tex_parameter_i32(glow::TEXTURE_2D, glow::TEXTURE_WRAP_T, glow::REPEAT as i32);
            gl.bind_texture(glow::TEXTURE_2D, None);
            Ok(Self {
                gl,
                texture,
                size: (w, h),
            })
        }
    }

    /// A cube map from its six faces in the course's order (left, right,
    /// front, back, top, bottom), each going to its GL face (right → +X,
    /// left → −X, top → +Y, bottom → −Y, front → +Z, back → −Z), not
    /// flipped: linear filtering, no mipmaps, clamped to the edge. The
    /// renderer enables seamless filtering across faces.
    pub fn load_cube(
        gl: Arc<glow::Context>,
        faces: &[std::path::PathBuf; 6],
    ) -> Result<Self, GlError> {
        let layers = farol_gpu::texture::load_cube(faces).map_err(|e| GlError::Texture {
            path: e.path,
            reason: e.reason,
        })?;
        Self::cube_from_layers(gl, &layers)
    }

    /// A cube map from six square images of one size in layer order (+X,
    /// −X, +Y, −Y, +Z, −Z), row 0 at the top of each face.
    pub fn cube_from_layers(
        gl: Arc<glow::Context>,
        layers: &[image::RgbaImage; 6],
    ) -> Result<Self, GlError> {
        let side = layers[0].width();
        // SAFETY: a current context; each face holds side × side × 4 bytes.
        unsafe {
            let texture = gl.create_texture().map_err(GlError::Gl)?;
            gl.bind_texture(glow::TEXTURE_CUBE_MAP, Some(texture));
            gl.pixel_store_i32(glow::UNPACK_ALIGNMENT, 1);
            for (i, face) in layers.iter().enumerate() {
                image_rgba8(&gl, glow::TEXTURE_CUBE_MAP_POSITIVE_X + i as u32, 0, face);
            }
            for (param, value) in [
                (glow::TEXTURE_MIN_FILTER, glow::LINEAR),
                (glow::TEXTURE_MAG_FILTER, glow::LINEAR),
                (glow::TEXTURE_WRAP_S, glow::CLAMP_TO_EDGE),
                (glow::TEXTURE_WRAP_T, glow::CLAMP_TO_EDGE),
                (glow::TEXTURE_WRAP_R, glow::CLAMP_TO_EDGE),
            ] {
                gl.tex_parameter_i32(glow::TEXTURE_CUBE_MAP, param, value as i32);
            }
            gl.tex_parameter_i32(glow::TEXTURE_CUBE_MAP, glow::TEXTURE_MAX_LEVEL, 0);
            gl.bind_texture(glow::TEXTURE_CUBE_MAP, None);
            Ok(Self {
                gl,
                texture,
                size: (side, side),
            })
        }
    }

    /// Binds to a texture unit.
    pub fn bind(&self, unit: u32) {
        // SAFETY: the texture is alive.
        unsafe {
            self.gl.active_texture(glow::TEXTURE0 + unit);
            self.gl.bind_texture(glow::TEXTURE_2D, Some(self.texture));
        }
    }

    /// The GL texture object.
    pub fn raw(&self) -> glow::Texture {
        self.texture
    }

    /// Width and height in pixels.
    pub fn size(&self) -> (u32, u32) {
        self.size
    }
}

impl Drop for GlTexture {
    fn drop(&mut self) {
        // SAFETY: the texture belongs to this context.
        unsafe { self.gl.delete_texture(self.texture) };
    }
}

/// GL sampler objects (GL 3.3), one per [`Sampler`] a material asks for
/// other than the course's, made on first use and kept for the renderer's
/// life. The course's sampler is no object: a texture's own parameters
/// ([`GlTexture::load`]) are the course's, so a unit reading it binds
/// sampler 0.
pub(crate) struct SamplerObjects {
    gl: Arc<glow::Context>,
    made: std::collections::HashMap<Sampler, glow::Sampler>,
}

impl SamplerObjects {
    pub(crate) fn new(gl: Arc<glow::Context>) -> Self {
        Self {
            gl,
            made: std::collections::HashMap::new(),
        }
    }

    /// The object that reads as `sampler` says (`None`: the course's, the
    /// texture's own parameters).
    pub(crate) fn get(&mut self, sampler: Sampler) -> Result<Option<glow::Sampler>, GlError> {
        if sampler == Sampler::COURSE {
            return Ok(None);
        }
        if let Some(&s) = self.made.get(&sampler) {
            return Ok(Some(s));
        }
        let wrap = |w: Wrap| match w {
            Wrap::Repeat => glow::REPEAT,
            Wrap::MirroredRepeat => glow::MIRRORED_REPEAT,
            Wrap::ClampToEdge => glow::CLAMP_TO_EDGE,
        };
        let filter = |f: Filter| match f {
            Filter::Nearest => glow::NEAREST,
            Filter::Linear => glow::LINEAR,
        };
        let min = match (sampler.min, sampler.mipmap) {
            (f, None) => filter(f),
            (Filter::Nearest, Some(Filter::Nearest)) => glow::NEAREST_MIPMAP_NEAREST,
            (Filter::Linear, Some(Filter::Nearest)) => glow::LINEAR_MIPMAP_NEAREST,
            (Filter::Nearest, Some(Filter::Linear)) => glow::NEAREST_MIPMAP_LINEAR,
            (Filter::Linear, Some(Filter::Linear)) => glow::LINEAR_MIPMAP_LINEAR,
        };
        let gl = &self.gl;
        // SAFETY: a new object of the current context, set by plain calls.
        let s = unsafe {
            let s = gl.create_sampler().map_err(GlError::Gl)?;
            gl.sampler_parameter_i32(s, glow::TEXTURE_WRAP_S, wrap(sampler.wrap_u) as i32);
            gl.sampler_parameter_i32(s, glow::TEXTURE_WRAP_T, wrap(sampler.wrap_v) as i32);
            gl.sampler_parameter_i32(s, glow::TEXTURE_MAG_FILTER, filter(sampler.mag) as i32);
            gl.sampler_parameter_i32(s, glow::TEXTURE_MIN_FILTER, min as i32);
            s
        };
        self.made.insert(sampler, s);
        Ok(Some(s))
    }
}

impl Drop for SamplerObjects {
    fn drop(&mut self) {
        for &s in self.made.values() {
            // SAFETY: objects of this context, bound to no unit once dropped.
            unsafe { self.gl.delete_sampler(s) };
        }
    }
}
