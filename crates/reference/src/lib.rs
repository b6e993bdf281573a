//! # farol-reference
//!
//! A plain-Rust rasterizer that is a [`farol_gpu::Device`] like the GPU
//! backends, on the GPU contract and the formulas alone: each draw's uniform
//! groups go into its program's [`UniformBlock`] (a [`farol_gpu::Shader`])
//! by the one skip rule ([`farol_gpu::GroupKeys::write`]), and its programs
//! ([`programs`]) are Rust implementations of the same interfaces the GLSL and
//! WGSL sources implement, the lighting one shading with
//! [`farol_formulas::lighting::shade`]. It exists to be the oracle; it is written
//! to be read, not to be fast.
//!
//! Per draw: the program's vertex stage, clipping against the near plane,
//! face culling (counter-clockwise is front), the viewport transform and
//! scissor, pixel-centre sampling with the top-left fill rule (watertight on
//! shared edges), the draw's depth test and depth writes,
//! perspective-correct interpolation of position, normal and texcoords, the
//! program's fragment stage with texture sampling as the GPUs' sampler does
//! (bilinear when magnified, trilinear over the mip chain when minified, the
//! level of detail from the texture coordinates one pixel right and one pixel
//! down; repeat wrap), colour writes, blending by the course's factors, and
//! quantization to RGBA8 UNORM. Render targets are framebuffers of their own,
//! sampled (one level, bilinear) once their pass has ended.
//! ```
//! use std::sync::Arc;
//! use farol_core::glam::{Vec2, Vec3, Vec4};
//! use farol_core::{Buffer, Camera, Entity, Light, Material, Mesh, Vertex, Viewport, World};
//!
//! // One triangle facing the camera, lit from the front.
//! let v = |x: f32, y: f32| Vertex::new(Vec3::new(x, y, 0.0), Vec2::ZERO, Vec3::Z);
//! let triangle = Buffer::new(vec![v(-1.0, -1.0), v(1.0, -1.0), v(0.0, 1.0)], vec![0, 1, 2])?;
//! let mut mesh = Mesh::new();
//! mesh.add_buffer(Arc::new(triangle), Material::with_color(Vec4::new(1.0, 0.5, 0.2, 1.0)));
//! let mut world = World::new();
//! world.add(Entity::model("triangle", Arc::new(mesh)));
//! world.add(Entity::light("sun", Light::directional(Vec3::Z, Vec3::ONE)));
//! let camera = Camera::perspective(60.0, 0.1, 10.0, Viewport::full(64, 48));
//! world.add(Entity::camera("eye", camera).with_position(Vec3::new(0.0, 0.0, 3.0)));
//!
//! let image = farol_reference::ReferenceRenderer::new(64, 48).render(&mut world)?;
//! assert_eq!(image.get_pixel(32, 24).0, [255, 128, 51, 255]);
//! assert_eq!(image.get_pixel(0, 0).0, [0, 0, 0, 255]); // the clear colour
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod programs;
mod raster;
mod texture;

use std::collections::HashMap;
use std::path::PathBuf;

use farol_gpu::device::SamplerRead;
use farol_gpu::uniforms::UniformBlock;
use farol_gpu::{
    Builtin, Device, Draw, MAX_TEXTURES, Pass, ProgramRef, ShaderHandle, Target, TargetId,
    TextureBinding,
};
use farol_gpu::{GroupKeys, LightBases};

use crate::programs::{CpuProgram, Resources, Sampled};
pub use raster::{Framebuffer, Probed};
pub use texture::{CubeTexture, DepthTexture, Texture2D};

/// Why the reference renderer could not draw.
#[derive(Debug, thiserror::Error)]
pub enum ReferenceError {
    /// A draw the frame refuses ([`farol_gpu::FrameError`]).
    #[error(transparent)]
    Frame(#[from] farol_gpu::FrameError),
    /// A texture could not be loaded.
    #[error("texture {}: {reason}", path.display())]
    Texture {
        /// The image file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// A draw named a custom program this renderer has not been given.
    #[error("no CPU program registered as shader handle {0}")]
    UnknownProgram(u32),
}

/// Renders worlds on the CPU into a [`Framebuffer`]: a [`Device`] like the
/// GPU backends, its programs the [`programs`] module's.
#[derive(Debug)]
pub struct ReferenceRenderer {
    framebuffer: Framebuffer,
    /// One uniform block per built-in program, then per custom one, and
    /// the keys of the groups each holds (the skip rule every device runs).
    blocks: Vec<(UniformBlock, GroupKeys)>,
    custom: Vec<Box<dyn CpuProgram>>,
    /// Loaded textures; `None` for one that failed (drawn untextured, warned once).
    /// (Kept by the contract's cache, by path or pixels; never freed.)
    textures: farol_gpu::GpuCache<(), Option<Texture2D>>,
    /// Loaded cube maps by their faces; `None` for one that failed.
    cubes: HashMap<[PathBuf; 6], Option<CubeTexture>>,
    /// Render targets' colour and depth.
    targets: HashMap<TargetId, Framebuffer>,
    /// Their colour and depth as textures, once a pass has drawn into them.
    target_textures: HashMap<TargetId, (Texture2D, DepthTexture)>,
    /// The pass's target (`None`: the screen framebuffer).
    current: Option<TargetId>,
}

impl ReferenceRenderer {
    /// A renderer with a `width × height` target.
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            framebuffer: Framebuffer::new(width, height),
            blocks: Builtin::ALL
                .iter()
                .map(|b| (UniformBlock::of(b.interface()), GroupKeys::default()))
                .collect(),
            custom: Vec::new(),
            textures: farol_gpu::GpuCache::default(),
            cubes: HashMap::new(),
            targets: HashMap::new(),
            target_textures: HashMap::new(),
            current: None,
        }
    }

    /// Registers a CPU program for materials to name with
    /// `Material::set_shader` (the same handle the GPU
    /// backends give its GLSL and WGSL versions, when registered in the same order).
    pub fn add_program(&mut self, program: Box<dyn CpuProgram>) -> ShaderHandle {
        self.blocks
            .push((UniformBlock::of(program.interface()), GroupKeys::default()));
        self.custom.push(program);
        ShaderHandle((self.custom.len() - 1) as u32)
    }

    /// Draws `world` and returns the image, top row first.
    pub fn render(
        &mut self,
        frame: &mut impl farol_gpu::Frame,
    ) -> Result<image::RgbaImage, ReferenceError> {
        frame.draw(self)?;
        Ok(self.framebuffer.to_image())
    }

    /// Keeps, from the next render on, the last fragment written at screen
    /// pixel `(x, y)` (top-left origin): what `farol check` reports the
    /// formula's terms from. `None` keeps none.
    pub fn probe(&mut self, pixel: Option<(u32, u32)>) {
        self.framebuffer.probe(pixel);
    }

    /// The last fragment written at the probed pixel in the last render.
    pub fn probed(&self) -> Option<&Probed> {
        self.framebuffer.probed()
    }

    /// A new `width × height` screen framebuffer (the loaded textures and
    /// the registered programs kept).
    pub fn set_size(&mut self, width: u32, height: u32) {
        self.framebuffer = Framebuffer::new(width, height);
    }

    /// The screen framebuffer's colour, top row first (after passes and
    /// draws issued through [`Device`] by hand).
    pub fn image(&self) -> image::RgbaImage {
        self.framebuffer.to_image()
    }

    /// Which pixels the last render covered (any draw wrote them).
    pub fn coverage(&self) -> &[bool] {
        self.framebuffer.coverage()
    }

    /// Per pixel, which draw last wrote it (see [`Framebuffer::draw_ids`]).
    pub fn draw_ids(&self) -> &[u32] {
        self.framebuffer.draw_ids()
    }

    fn load(&mut self, image: farol_gpu::texture::ImageRef<'_>) {
        self.textures.texture(image, |image| {
            Texture2D::load(image)
                .inspect_err(|e| eprintln!("farol-reference: {e}; drawing the material untextured"))
                .ok()
        });
    }
}

impl Device for ReferenceRenderer {
    type Error = ReferenceError;

    fn begin_pass(&mut self, pass: &Pass) -> Result<(), ReferenceError> {
        let fb = match pass.target {
            Target::Screen => {
                self.current = None;
                &mut self.framebuffer
            }
            Target::Texture(t) => {
                self.current = Some(t.id());
                self.targets
                    .entry(t.id())
                    .or_insert_with(|| Framebuffer::new(t.width, t.height))
            }
        };
        fb.clear(pass.viewport, pass.clear_color, pass.clear_depth);
        Ok(())
    }

    fn program_interface(
        &self,
        program: farol_gpu::ShaderHandle,
    ) -> Option<&'static farol_gpu::ProgramInterface> {
        self.custom.get(program.0 as usize).map(|p| p.interface())
    }

    fn draw(&mut self, draw: &Draw<'_>) -> Result<(), ReferenceError> {
        for binding in &draw.textures {
            match binding {
                TextureBinding::Image(image, _) => self.load(*image),
                TextureBinding::Cube(faces) if !self.cubes.contains_key(*faces) => {
                    let c = CubeTexture::load(faces)
                        .inspect_err(|e| {
                            eprintln!("farol-reference: {e}; drawing the material untextured")
                        })
                        .ok();
                    self.cubes.insert((*faces).clone(), c);
                }
                _ => {}
            }
        }
        let (index, program): (usize, &dyn CpuProgram) = match draw.program {
            ProgramRef::Builtin(b) => (b.index(), programs::builtin(b)),
            ProgramRef::Custom(h) => {
                let p = self
                    .custom
                    .get(h.0 as usize)
                    .ok_or(ReferenceError::UnknownProgram(h.0))?;
                (Builtin::ALL.len() + h.0 as usize, p.as_ref())
            }
        };
        let (block, keys) = &mut self.blocks[index];
        // One pass's buffers at a time: their bases are 0.
        keys.write(&draw.uniforms, LightBases::default(), block);
        let block = &*block;
        let clustered =
            matches!(draw.program, ProgramRef::Builtin(b) if b.clustered() == Some(true));
        let grid = draw.lights.filter(|_| clustered);
        let lights: Vec<_> = match grid {
            Some(g) => g.lights.to_vec(),
            None => block.lights().collect(),
        };
        // Each unit as its program's sampler reads it, by the contract's
        // table (farol_gpu::sampler_reads); `None` reads white.
        let mut textures = [None; MAX_TEXTURES];
        for sampler in program.interface().samplers {
            let unit = sampler.unit as usize;
            let Some(binding) = draw.textures.get(unit) else {
                continue;
            };
            textures[unit] = match farol_gpu::device::sampler_reads(sampler.kind, binding) {
                SamplerRead::Image(image, s) => self
                    .textures
                    .get_texture(image)
                    .and_then(Option::as_ref)
                    .map(|t| Sampled::Flat(t, s)),
                // A target has one level, read as the GPUs read it.
                SamplerRead::Target(t) => self
                    .target_textures
                    .get(&t.id())
                    .map(|(c, _)| Sampled::Flat(c, farol_gpu::texture::Sampler::COURSE)),
                SamplerRead::TargetDepth(t) => self
                    .target_textures
                    .get(&t.id())
                    .map(|(_, d)| Sampled::Depth(d)),
                SamplerRead::Cube(faces) => self
                    .cubes
                    .get(faces)
                    .and_then(Option::as_ref)
                    .map(Sampled::Cube),
                SamplerRead::White => None,
            };
        }
        let resources = Resources {
            uniforms: block,
            lights: &lights,
            grid,
            textures,
        };
        let fb = match self.current {
            None => &mut self.framebuffer,
            Some(id) => match self.targets.get_mut(&id) {
                Some(fb) => fb,
                None => &mut self.framebuffer,
            },
        };
        // The index range, once per instance (the shipped programs read no
        // instance index, so each instance draws the same triangles again).
        let indices = draw.geometry.indices();
        let end = (draw.indices.end as usize).min(indices.len());
        let start = (draw.indices.start as usize).min(end);
        for _ in 0..draw.instances {
            fb.draw(
                draw.geometry,
                &indices[start..end],
                program,
                &draw.parameters,
                &resources,
            );
        }
        Ok(())
    }

    fn end_pass(&mut self, pass: &Pass) -> Result<(), ReferenceError> {
        if let Target::Texture(t) = pass.target
            && let Some(fb) = self.targets.get(&t.id())
        {
            let (w, h) = fb.size();
            self.target_textures.insert(
                t.id(),
                (
                    Texture2D::from_target(&fb.to_image()),
                    DepthTexture::from_top_down(w, h, fb.depth()),
                ),
            );
        }
        Ok(())
    }
}
