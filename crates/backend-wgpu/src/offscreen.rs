//! A world in, an image out: the headless device, renderer and target that
//! every offscreen use of the wgpu backend puts together.

use farol_gpu::Frame;

use crate::{
    device::BackendChoice, device::Gpu, error::WgpuError, renderer::WgpuRenderer,
    target::OffscreenTarget,
};

/// A headless [`Gpu`] with a [`WgpuRenderer`] and a `width × height` RGBA8
/// [`OffscreenTarget`].
#[derive(Debug)]
pub struct OffscreenRenderer {
    /// The device; `take_errors` drains what wgpu reported.
    pub gpu: Gpu,
    /// The renderer, on `gpu`.
    pub renderer: WgpuRenderer,
    /// The texture frames are drawn into.
    pub target: OffscreenTarget,
}

impl OffscreenRenderer {
    /// A device on `backend`, a renderer and a target of `width × height`.
    pub fn new(backend: BackendChoice, width: u32, height: u32) -> Result<Self, WgpuError> {
        let gpu = Gpu::headless(backend)?;
        let renderer = WgpuRenderer::new(&gpu)?;
        let target = OffscreenTarget::new(&gpu, width, height);
        Ok(Self {
            gpu,
            renderer,
            target,
        })
    }

    /// Draws `world` into the target and submits the frame.
    pub fn draw(&mut self, world: &mut impl Frame) -> Result<(), WgpuError> {
        self.renderer.render(world, &self.target)
    }

    /// Waits until the GPU has finished every frame submitted so far.
    pub fn finish(&self) -> Result<(), WgpuError> {
        self.gpu.finish()
    }

    /// The target's pixels, top row first; fails with any error wgpu reported.
    pub fn read(&self) -> Result<image::RgbaImage, WgpuError> {
        let img = self.target.read(&self.gpu)?;
        self.gpu.check()?;
        Ok(img)
    }

    /// A new `width × height` target in place of the old one (the renderer,
    /// its programs and its uploads kept).
    pub fn set_size(&mut self, width: u32, height: u32) {
        self.target = OffscreenTarget::new(&self.gpu, width, height);
    }

    /// Draws `world` and reads the image back.
    pub fn render(&mut self, world: &mut impl Frame) -> Result<image::RgbaImage, WgpuError> {
        self.draw(world)?;
        self.read()
    }
}
