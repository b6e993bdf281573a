//! 2D textures from image files (PNG, JPEG, TGA).

use std::path::Path;
use std::rc::Rc;

use glow::HasContext;

use crate::error::GlError;

/// A 2D texture: RGBA8, mipmapped, linear filtering, repeat wrap, the image
/// flipped vertically on load as the course does (so `v = 0` is the bottom row).
pub struct GlTexture {
    gl: Rc<glow::Context>,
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
/// [`farol_core::texture::load_image`]).
pub fn load_image(path: &Path) -> Result<image::RgbaImage, GlError> {
    farol_core::texture::load_image(path).map_err(|e| GlError::Texture {
        path: e.path,
        reason: e.reason,
    })
}

impl GlTexture {
    /// Loads an image file; a missing or unreadable file is an error naming it.
    pub fn load(gl: Rc<glow::Context>, path: &Path) -> Result<Self, GlError> {
        let img = load_image(path)?;
        Self::from_rgba(gl, &img)
    }

    /// Uploads RGBA8 pixels, bottom row first.
    pub fn from_rgba(gl: Rc<glow::Context>, img: &image::RgbaImage) -> Result<Self, GlError> {
        let (w, h) = img.dimensions();
        // SAFETY: a current context; the data is w × h × 4 bytes.
        unsafe {
            let texture = gl.create_texture().map_err(GlError::Gl)?;
            gl.bind_texture(glow::TEXTURE_2D, Some(texture));
            gl.pixel_store_i32(glow::UNPACK_ALIGNMENT, 1);
            gl.tex_image_2d(
                glow::TEXTURE_2D,
                0,
                glow::RGBA8 as i32,
                w as i32,
                h as i32,
                0,
                glow::RGBA,
                glow::UNSIGNED_BYTE,
                glow::PixelUnpackData::Slice(Some(img.as_raw())),
            );
            gl.generate_mipmap(glow::TEXTURE_2D);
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
