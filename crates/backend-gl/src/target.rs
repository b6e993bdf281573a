//! Offscreen render targets and readback.

use std::rc::Rc;

use glow::HasContext;

use crate::error::GlError;

/// An FBO with an RGBA8 UNORM colour renderbuffer and a 24-bit depth one.
pub struct OffscreenTarget {
    gl: Rc<glow::Context>,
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
    pub fn new(gl: Rc<glow::Context>, width: u32, height: u32) -> Result<Self, GlError> {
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
