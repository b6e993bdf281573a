//! A world in, an image out: the headless context, renderer and target that
//! every offscreen use of the GL backend puts together.

use farol_gpu::Frame;
use glow::HasContext;

use crate::{context::HeadlessGl, error::GlError, renderer::GlRenderer, target::OffscreenTarget};

/// A headless GL context with a [`GlRenderer`] (watching for context resets)
/// and a `width × height` RGBA8 [`OffscreenTarget`].
#[derive(Debug)]
pub struct OffscreenRenderer {
    /// The renderer, on `context`.
    pub renderer: GlRenderer,
    /// The framebuffer frames are drawn into.
    pub target: OffscreenTarget,
    /// The context; its `debug` log holds the driver's messages. Declared
    /// last so that it is dropped last: the renderer and the target delete
    /// their GL objects on it.
    pub context: HeadlessGl,
}

impl OffscreenRenderer {
    /// A context, renderer and target of `width × height`.
    pub fn new(width: u32, height: u32) -> Result<Self, GlError> {
        let context = HeadlessGl::new()?;
        let mut renderer = GlRenderer::new(context.gl.clone())?;
        renderer.watch_resets(context.reset_watch());
        let target = OffscreenTarget::new(context.gl.clone(), width, height)?;
        Ok(Self {
            renderer,
            target,
            context,
        })
    }

    /// Draws `world` into the target (making the context current first:
    /// another GL user on this thread, such as wgpu's GL backend, may have
    /// taken it).
    pub fn draw(&mut self, world: &mut impl Frame) -> Result<(), GlError> {
        self.context.make_current()?;
        self.renderer.render(world, &self.target)
    }

    /// A new `width × height` target in place of the old one (the renderer,
    /// its programs and its uploads kept).
    pub fn set_size(&mut self, width: u32, height: u32) -> Result<(), GlError> {
        self.context.make_current()?;
        self.target = OffscreenTarget::new(self.context.gl.clone(), width, height)?;
        Ok(())
    }

    /// Waits until the GPU has finished every frame drawn so far.
    pub fn finish(&self) -> Result<(), GlError> {
        self.context.make_current()?;
        // SAFETY: a plain call on the current context.
        unsafe { self.context.gl.finish() };
        Ok(())
    }

    /// The target's pixels, top row first.
    pub fn read(&self) -> Result<image::RgbaImage, GlError> {
        self.context.make_current()?;
        Ok(self.target.read())
    }

    /// Draws `world` and reads the image back.
    pub fn render(&mut self, world: &mut impl Frame) -> Result<image::RgbaImage, GlError> {
        self.draw(world)?;
        self.read()
    }
}
