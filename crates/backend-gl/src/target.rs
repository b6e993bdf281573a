//! Offscreen render targets and readback.

use std::sync::Arc;

use glow::HasContext;

use crate::error::GlError;

/// An FBO with an RGBA8 UNORM colour renderbuffer and a 24-bit depth one.
pub struct OffscreenTarget {
    gl: Arc<glow::Context>,
    fbo: glow::Framebuffer,
    color: glow::Renderbuffer,
    depth: glow::Renderbuffer,
    width: u32,
    height: u32,
}

impl std::fmt::Debug for OffscreenTarget {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OffscreenTarget")
            .field("width", &self.width)
            .field("height", &self.height)
            .finish()
    }
}

impl OffscreenTarget {
    /// A `width × height` target (each at least 1).
    pub fn new(gl: Arc<glow::Context>, width: u32, height: u32) -> Result<Self, GlError> {
        let (width, height) = (width.max(1), height.max(1));
        // SAFETY: a current context; objects are created and attached here.
        unsafe {
            let fbo = gl.create_framebuffer().map_err(GlError::Gl)?;
            let color = gl.create_renderbuffer().map_err(GlError::Gl)?;
            let depth = gl.create_renderbuffer().map_err(GlError::Gl)?;
            gl.bind_renderbuffer(glow::RENDERBUFFER, Some(color));
            gl.renderbuffer_storage(glow::RENDERBUFFER, glow::RGBA8, width as i32, height as i32);
            gl.bind_renderbuffer(glow::RENDERBUFFER, Some(depth));
            gl.renderbuffer_storage(
                glow::RENDERBUFFER,
                glow::DEPTH_COMPONENT24,
                width as i32,
                height as i32,
            );
            gl.bind_renderbuffer(glow::RENDERBUFFER, None);
            gl.bind_framebuffer(glow::FRAMEBUFFER, Some(fbo));
            gl.framebuffer_renderbuffer(
                glow::FRAMEBUFFER,
                glow::COLOR_ATTACHMENT0,
                glow::RENDERBUFFER,
                Some(color),
            );
            gl.framebuffer_renderbuffer(
                glow::FRAMEBUFFER,
                glow::DEPTH_ATTACHMENT,
                glow::RENDERBUFFER,
                Some(depth),
            );
            let status = gl.check_framebuffer_status(glow::FRAMEBUFFER);
            gl.bind_framebuffer(glow::FRAMEBUFFER, None);
            let target = Self {
                gl,
                fbo,
                color,
                depth,
                width,
                height,
            };
            if status != glow::FRAMEBUFFER_COMPLETE {
                return Err(GlError::Gl(format!(
                    "framebuffer incomplete (status {status:#x})"
                )));
            }
            Ok(target)
        }
    }

    /// Width and height in pixels.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// The framebuffer object.
    pub fn fbo(&self) -> glow::Framebuffer {
        self.fbo
    }

    /// Binds for drawing.
    pub fn bind(&self) {
        // SAFETY: the FBO is alive.
        unsafe { self.gl.bind_framebuffer(glow::FRAMEBUFFER, Some(self.fbo)) };
    }

    /// Reads the colour back, top row first.
    pub fn read(&self) -> image::RgbaImage {
        // SAFETY: the FBO is alive.
        unsafe {
            self.gl
                .bind_framebuffer(glow::READ_FRAMEBUFFER, Some(self.fbo))
        };
        let img = read_bound_framebuffer(&self.gl, self.width, self.height);
        // SAFETY: restores the default read framebuffer.
        unsafe { self.gl.bind_framebuffer(glow::READ_FRAMEBUFFER, None) };
        img
    }
}

/// Reads the bound read framebuffer's colour (`width × height` from the origin),
/// returned top row first. Works on a window's default framebuffer too.
pub fn read_bound_framebuffer(gl: &glow::Context, width: u32, height: u32) -> image::RgbaImage {
    let mut pixels = vec![0u8; width as usize * height as usize * 4];
    // SAFETY: the buffer holds width × height RGBA8 pixels; pack alignment 1.
    unsafe {
        gl.pixel_store_i32(glow::PACK_ALIGNMENT, 1);
        gl.read_pixels(
            0,
            0,
            width as i32,
            height as i32,
            glow::RGBA,
            glow::UNSIGNED_BYTE,
            glow::PixelPackData::Slice(Some(&mut pixels)),
        );
    }
    let img = image::RgbaImage::from_raw(width, height, pixels)
        .unwrap_or_else(|| image::RgbaImage::new(width, height));
    // GL's rows run bottom to top.
    image::imageops::flip_vertical(&img)
}

impl Drop for OffscreenTarget {
    fn drop(&mut self) {
        // SAFETY: these objects belong to this context.
        unsafe {
            self.gl.delete_framebuffer(self.fbo);
            self.gl.delete_renderbuffer(self.color);
            self.gl.delete_renderbuffer(self.depth);
        }
    }
}

/// A [`farol_gpu::RenderTarget`] on the GPU: an FBO whose attachments are
/// textures: RGBA8 UNORM colour (linear filtering, one level, repeat wrap, as
/// drawn: row 0 at the bottom, so `v = 0` samples the bottom as for an image)
/// and 32-bit float depth (nearest, no comparison).
pub struct TextureTarget {
    gl: Arc<glow::Context>,
    fbo: glow::Framebuffer,
    color: Option<glow::Texture>,
    depth: Option<glow::Texture>,
}

impl std::fmt::Debug for TextureTarget {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TextureTarget").finish_non_exhaustive()
    }
}

impl TextureTarget {
    /// Makes the target `target` describes.
    pub fn new(gl: Arc<glow::Context>, target: &farol_gpu::RenderTarget) -> Result<Self, GlError> {
        let (w, h) = (target.width.max(1) as i32, target.height.max(1) as i32);
        // SAFETY: a current context; objects are created and attached here.
        unsafe {
            let texture = |internal: u32,
                           format: u32,
                           ty: u32,
                           filter: u32|
             -> Result<glow::Texture, GlError> {
                let t = gl.create_texture().map_err(GlError::Gl)?;
                gl.bind_texture(glow::TEXTURE_2D, Some(t));
                gl.tex_image_2d(
                    glow::TEXTURE_2D,
                    0,
                    internal as i32,
                    w,
                    h,
                    0,
                    format,
                    ty,
                    glow::PixelUnpackData::Slice(None),
                );
                for (param, value) in [
                    (glow::TEXTURE_MIN_FILTER, filter),
                    (glow::TEXTURE_MAG_FILTER, filter),
                    (glow::TEXTURE_WRAP_S, glow::REPEAT),
                    (glow::TEXTURE_WRAP_T, glow::REPEAT),
                ] {
                    gl.tex_parameter_i32(glow::TEXTURE_2D, param, value as i32);
                }
                gl.tex_parameter_i32(glow::TEXTURE_2D, glow::TEXTURE_MAX_LEVEL, 0);
                Ok(t)
            };
            let color = if target.color {
                Some(texture(
                    glow::RGBA8,
                    glow::RGBA,
                    glow::UNSIGNED_BYTE,
                    glow::LINEAR,
                )?)
            } else {
                None
            };
            let depth = if target.depth {
                // Sampled nearest, its values as stored (no comparison), as
                // wgpu's depth textures are.
                Some(texture(
                    glow::DEPTH_COMPONENT32F,
                    glow::DEPTH_COMPONENT,
                    glow::FLOAT,
                    glow::NEAREST,
                )?)
            } else {
                None
            };
            gl.bind_texture(glow::TEXTURE_2D, None);
            let fbo = gl.create_framebuffer().map_err(GlError::Gl)?;
            gl.bind_framebuffer(glow::FRAMEBUFFER, Some(fbo));
            gl.framebuffer_texture_2d(
                glow::FRAMEBUFFER,
                glow::COLOR_ATTACHMENT0,
                glow::TEXTURE_2D,
                color,
                0,
            );
            gl.framebuffer_texture_2d(
                glow::FRAMEBUFFER,
                glow::DEPTH_ATTACHMENT,
                glow::TEXTURE_2D,
                depth,
                0,
            );
            if color.is_none() {
                gl.draw_buffer(glow::NONE);
                gl.read_buffer(glow::NONE);
            }
            let status = gl.check_framebuffer_status(glow::FRAMEBUFFER);
            gl.bind_framebuffer(glow::FRAMEBUFFER, None);
            let made = Self {
                gl,
                fbo,
                color,
                depth,
            };
            if status != glow::FRAMEBUFFER_COMPLETE {
                return Err(GlError::Gl(format!(
                    "render target framebuffer incomplete (status {status:#x})"
                )));
            }
            Ok(made)
        }
    }

    /// The framebuffer object.
    pub fn fbo(&self) -> glow::Framebuffer {
        self.fbo
    }

    /// The colour texture, if it has one.
    pub fn color(&self) -> Option<glow::Texture> {
        self.color
    }

    /// The depth texture, if it has one.
    pub fn depth(&self) -> Option<glow::Texture> {
        self.depth
    }
}

impl Drop for TextureTarget {
    fn drop(&mut self) {
        // SAFETY: these objects belong to this context.
        unsafe {
            self.gl.delete_framebuffer(self.fbo);
            for t in self.color.into_iter().chain(self.depth) {
                self.gl.delete_texture(t);
            }
        }
    }
}
