//! One `glBlitFramebuffer` between two textures on wgpu's GL backend.
//!
//! wgpu offers no `COPY_DST` on a GL surface (its texture is a
//! renderbuffer), so a copy into the frame is a draw: a quad whose every
//! pixel llvmpipe rasterizes and shades. A blit between two buffers of
//! one format, one sample and one row order, unscaled and unscissored, is
//! on Mesa's copy path instead (`util_try_blit_via_copy_region`, a
//! `memcpy` of rows on llvmpipe). wgpu's textures on GL keep its rows top
//! first (it flips what it draws, and flips again when it presents), so
//! the blit copies a rectangle to the same rectangle with no flip.

use glow017::HasContext as _;

/// Two framebuffers of wgpu's GL context, to read from one texture and
/// draw into another with one blit ([`GlBlit::copy`]).
pub struct GlBlit {
    device: wgpu::Device,
    read: glow017::Framebuffer,
    draw: glow017::Framebuffer,
}

impl std::fmt::Debug for GlBlit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GlBlit").finish_non_exhaustive()
    }
}

/// A texture as GL names it: a renderbuffer (a surface's) or a 2D texture.
#[derive(Clone, Copy)]
enum Attachment {
    Renderbuffer(glow017::Renderbuffer),
    Texture(glow017::Texture),
}

/// What `texture` is on wgpu's GL backend, or why it cannot be blitted.
fn attachment(texture: &wgpu::Texture) -> Result<Attachment, String> {
    use wgpu::hal::gles::TextureInner;
    if texture.sample_count() != 1 || texture.mip_level_count() != 1 {
        return Err(format!(
            "{:?}: {} samples, {} mip levels (a blit here takes one of each)",
            texture.format(),
            texture.sample_count(),
            texture.mip_level_count()
        ));
    }
    // SAFETY: the raw handle is only read; the texture outlives its use.
    let hal = unsafe { texture.as_hal::<wgpu::hal::api::Gles>() }
        .ok_or("the texture is not on wgpu's GL backend")?;
    match &hal.inner {
        TextureInner::Renderbuffer { raw } => Ok(Attachment::Renderbuffer(*raw)),
        TextureInner::Texture { raw, target } if *target == glow017::TEXTURE_2D => {
            Ok(Attachment::Texture(*raw))
        }
        other => Err(format!("a texture GL cannot blit from here ({other:?})")),
    }
}

impl GlBlit {
    /// The framebuffers, on `device`'s GL context: `None` where the device
    /// is not on wgpu's GL backend, or its context makes none.
    pub fn new(device: &wgpu::Device) -> Option<Self> {
        let [read, draw] = on_context(device, |gl| {
            // SAFETY: the context is current; the framebuffers are farol's,
            // bound by no wgpu command.
            unsafe {
                let read = gl.create_framebuffer().ok()?;
                match gl.create_framebuffer() {
                    Ok(draw) => Some([read, draw]),
                    Err(_) => {
                        gl.delete_framebuffer(read);
                        None
                    }
                }
            }
        })??;
        Some(Self {
            device: device.clone(),
            read,
            draw,
        })
    }

    /// Copies the pixels `[x, y, width, height]` (top row 0) of `from` to
    /// the same pixels of `to`: both of one format, one sample and one mip
    /// level, `to` a surface's texture or a 2D texture. It runs at once,
    /// in the context's order: after what was submitted, before what is
    /// submitted or presented next.
    pub fn copy(
        &self,
        from: &wgpu::Texture,
        to: &wgpu::Texture,
        [x, y, w, h]: [u32; 4],
    ) -> Result<(), String> {
        if from.format() != to.format() {
            return Err(format!(
                "a blit from {:?} to {:?} is no copy",
                from.format(),
                to.format()
            ));
        }
        let fits = |t: &wgpu::Texture| {
            x.checked_add(w).is_some_and(|e| e <= t.width())
                && y.checked_add(h).is_some_and(|e| e <= t.height())
        };
        if !fits(from) || !fits(to) {
            return Err(format!(
                "[{x}, {y}, {w}, {h}] is not within {}×{} and {}×{}",
                from.width(),
                from.height(),
                to.width(),
                to.height()
            ));
        }
        let (source, target) = (attachment(from)?, attachment(to)?);
        // SAFETY: the context is current, wgpu's commands so far already
        // issued on it (its GL queue runs them as they are submitted); the
        // textures live through the call. What is changed is set back as
        // wgpu leaves it between submissions (no framebuffer bound, no
        // scissor test), and the attachments are let go, so no deleted
        // texture stays held.
        self.on_context(|gl| unsafe {
            let (read, draw) = (glow017::READ_FRAMEBUFFER, glow017::DRAW_FRAMEBUFFER);
            let complete = [
                bind(gl, read, self.read, source),
                bind(gl, draw, self.draw, target),
            ];
            let result = if complete.iter().all(|&s| s == glow017::FRAMEBUFFER_COMPLETE) {
                clear_errors(gl);
                gl.disable(glow017::SCISSOR_TEST);
                let (x0, y0, x1, y1) = (x as i32, y as i32, (x + w) as i32, (y + h) as i32);
                gl.blit_framebuffer(
                    x0,
                    y0,
                    x1,
                    y1,
                    x0,
                    y0,
                    x1,
                    y1,
                    glow017::COLOR_BUFFER_BIT,
                    glow017::NEAREST,
                );
                match gl.get_error() {
                    0 => Ok(()),
                    e => Err(format!("glBlitFramebuffer: GL error {e:#x}")),
                }
            } else {
                Err(format!("incomplete framebuffers ({complete:#x?})"))
            };
            attach(gl, read, None);
            attach(gl, draw, None);
            gl.bind_framebuffer(glow017::FRAMEBUFFER, None);
            result
        })
    }

    /// The pixels of `texture` (a surface's or a 2D texture, of an 8-bit
    /// RGBA or BGRA format), as RGBA rows, top first: what wgpu cannot copy
    /// out of a GL surface. It reads at once, after what was submitted.
    pub fn read(&self, texture: &wgpu::Texture) -> Result<Vec<u8>, String> {
        use wgpu::TextureFormat as F;
        if !matches!(
            texture.format(),
            F::Rgba8Unorm | F::Rgba8UnormSrgb | F::Bgra8Unorm | F::Bgra8UnormSrgb
        ) {
            return Err(format!("no RGBA read of {:?}", texture.format()));
        }
        let source = attachment(texture)?;
        let (w, h) = (texture.width(), texture.height());
        let mut pixels = vec![0u8; w as usize * h as usize * 4];
        // SAFETY: as in `copy`; the read writes `w × h` RGBA pixels, packed
        // (alignment 1), into a buffer of that size.
        self.on_context(|gl| unsafe {
            let read = glow017::READ_FRAMEBUFFER;
            let result = match bind(gl, read, self.read, source) {
                glow017::FRAMEBUFFER_COMPLETE => {
                    clear_errors(gl);
                    // Packed rows into memory; wgpu's own packing (it sets
                    // its row length and buffer as it reads) given back.
                    let pack = [glow017::PACK_ALIGNMENT, glow017::PACK_ROW_LENGTH]
                        .map(|p| gl.get_parameter_i32(p));
                    let buffer = gl.get_parameter_buffer(glow017::PIXEL_PACK_BUFFER_BINDING);
                    gl.bind_buffer(glow017::PIXEL_PACK_BUFFER, None);
                    gl.pixel_store_i32(glow017::PACK_ALIGNMENT, 1);
                    gl.pixel_store_i32(glow017::PACK_ROW_LENGTH, 0);
                    gl.read_pixels(
                        0,
                        0,
                        w as i32,
                        h as i32,
                        glow017::RGBA,
                        glow017::UNSIGNED_BYTE,
                        glow017::PixelPackData::Slice(Some(&mut pixels)),
                    );
                    let error = gl.get_error();
                    gl.pixel_store_i32(glow017::PACK_ALIGNMENT, pack[0]);
                    gl.pixel_store_i32(glow017::PACK_ROW_LENGTH, pack[1]);
                    gl.bind_buffer(glow017::PIXEL_PACK_BUFFER, buffer);
                    match error {
                        0 => Ok(pixels),
                        e => Err(format!("glReadPixels: GL error {e:#x}")),
                    }
                }
                status => Err(format!("incomplete framebuffer ({status:#x})")),
            };
            attach(gl, read, None);
            gl.bind_framebuffer(glow017::FRAMEBUFFER, None);
            result
        })
    }

    /// Runs `f` on the device's GL context, locked (made current) for it.
    fn on_context<R>(
        &self,
        f: impl FnOnce(&glow017::Context) -> Result<R, String>,
    ) -> Result<R, String> {
        on_context(&self.device, f).ok_or("the device is not on wgpu's GL backend")?
    }
}

/// Runs `f` on `device`'s GL context, locked (made current) for it: `None`
/// where the device is not on wgpu's GL backend.
pub(crate) fn on_context<R>(
    device: &wgpu::Device,
    f: impl FnOnce(&glow017::Context) -> R,
) -> Option<R> {
    // SAFETY: the raw device is only used for its context, which the lock
    // makes current on this thread for `f` alone.
    let hal = unsafe { device.as_hal::<wgpu::hal::api::Gles>() }?;
    let gl = hal.context().lock();
    Some(f(&gl))
}

/// Binds `framebuffer` to `binding` with `a` as its colour: its status
/// (`FRAMEBUFFER_COMPLETE` when it can be used).
///
/// # Safety
/// `gl`'s context must be current, `framebuffer` and `a` its objects.
unsafe fn bind(
    gl: &glow017::Context,
    binding: u32,
    framebuffer: glow017::Framebuffer,
    a: Attachment,
) -> u32 {
    // SAFETY: as the caller promised.
    unsafe {
        gl.bind_framebuffer(binding, Some(framebuffer));
        attach(gl, binding, Some(a));
        gl.check_framebuffer_status(binding)
    }
}

/// Attaches `a` (or nothing: what was attached let go) as the colour of the
/// framebuffer bound to `binding`.
///
/// # Safety
/// `gl`'s context must be current, `a` one of its objects.
unsafe fn attach(gl: &glow017::Context, binding: u32, a: Option<Attachment>) {
    let at = glow017::COLOR_ATTACHMENT0;
    // SAFETY: the caller made the context current.
    unsafe {
        match a {
            Some(Attachment::Renderbuffer(r)) => {
                gl.framebuffer_renderbuffer(binding, at, glow017::RENDERBUFFER, Some(r))
            }
            Some(Attachment::Texture(t)) => {
                gl.framebuffer_texture_2d(binding, at, glow017::TEXTURE_2D, Some(t), 0)
            }
            None => gl.framebuffer_renderbuffer(binding, at, glow017::RENDERBUFFER, None),
        }
    }
}

/// Clears the error flags GL holds (at most a few), so that the next one
/// read is the next call's.
///
/// # Safety
/// `gl`'s context must be current.
unsafe fn clear_errors(gl: &glow017::Context) {
    for _ in 0..8 {
        // SAFETY: the caller made the context current.
        if unsafe { gl.get_error() } == 0 {
            break;
        }
    }
}

impl Drop for GlBlit {
    fn drop(&mut self) {
        let (read, draw) = (self.read, self.draw);
        // SAFETY: the context is current; the framebuffers are its own and
        // no longer used.
        on_context(&self.device, |gl| unsafe {
            gl.delete_framebuffer(read);
            gl.delete_framebuffer(draw);
        });
    }
}
