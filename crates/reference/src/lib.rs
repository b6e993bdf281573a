//! # farol-reference
//!
//! A plain-Rust rasterizer that implements core's contract like the GPU
//! backends — [`farol_core::Material::prepare`] writes its uniforms into core's
//! [`UniformBlock`], which is a [`farol_core::Shader`] — and shades every covered
//! pixel with [`farol_core::lighting::shade`]. It exists to be the oracle; it is
//! written to be read, not to be fast.
//!
//! Per draw: the vertex stage of the lighting shader on the CPU (clip position
//! from `mvp`, eye-space position from `modelView`, the normal through
//! `normalMatrix`, normalized), clipping against the near plane, back-face
//! culling (counter-clockwise is front), the viewport transform, pixel-centre
//! sampling with the top-left fill rule (watertight on shared edges), a `LESS`
//! depth test, perspective-correct interpolation of position, normal and
//! texcoords, texture sampling as the GPUs' sampler does (bilinear when
//! magnified, trilinear over the mip chain when minified, the level of detail
//! from the texture coordinates one pixel right and one pixel down; repeat
//! wrap), blending by the course's factors, and quantization to RGBA8 UNORM.

mod raster;
mod texture;

use std::collections::HashMap;
use std::path::PathBuf;

use farol_core::uniforms::UniformBlock;
use farol_core::{Camera, MeshPart, Renderer, State, Viewport, World};

pub use raster::Framebuffer;
pub use texture::Texture2D;

/// Why the reference renderer could not draw.
#[derive(Debug, thiserror::Error)]
pub enum ReferenceError {
    /// A texture could not be loaded.
    #[error("texture {}: {reason}", path.display())]
    Texture {
        /// The image file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
}

/// Renders worlds on the CPU into a [`Framebuffer`].
#[derive(Debug)]
pub struct ReferenceRenderer {
    framebuffer: Framebuffer,
    block: UniformBlock,
    /// Loaded textures; `None` for one that failed (drawn untextured, warned once).
    textures: HashMap<PathBuf, Option<Texture2D>>,
    viewport: Viewport,
}

impl ReferenceRenderer {
    /// A renderer with a `width × height` target.
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            framebuffer: Framebuffer::new(width, height),
            block: UniformBlock::new(),
            textures: HashMap::new(),
            viewport: Viewport::full(width, height),
        }
    }

    /// Draws `world` and returns the image, top row first.
    pub fn render(&mut self, world: &mut World) -> Result<image::RgbaImage, ReferenceError> {
        world.draw(self)?;
        Ok(self.framebuffer.to_image())
    }

    /// Which pixels the last render covered (any draw wrote them).
    pub fn coverage(&self) -> &[bool] {
        self.framebuffer.coverage()
    }

    /// Per pixel, which draw last wrote it (see [`Framebuffer::draw_ids`]).
    pub fn draw_ids(&self) -> &[u32] {
        self.framebuffer.draw_ids()
    }
}

impl Renderer for ReferenceRenderer {
    type Error = ReferenceError;

    fn begin_camera(&mut self, camera: &Camera, _state: &State) -> Result<(), ReferenceError> {
        self.viewport = camera.viewport;
        self.framebuffer.clear(camera.viewport, camera.clear_color);
        Ok(())
    }

    fn draw(&mut self, part: &MeshPart, state: &State) -> Result<(), ReferenceError> {
        let material = &part.material;
        material.prepare(state, &mut self.block);
        let texture = match material.image() {
            Some(path) => {
                if !self.textures.contains_key(path) {
                    let t = Texture2D::load(path)
                        .inspect_err(|e| {
                            eprintln!("farol-reference: {e}; drawing the material untextured")
                        })
                        .ok();
                    self.textures.insert(path.to_path_buf(), t);
                }
                self.textures.get(path).and_then(Option::as_ref)
            }
            None => None,
        };
        self.framebuffer
            .draw(&part.buffer, material, &self.block, texture, self.viewport);
        Ok(())
    }
}
