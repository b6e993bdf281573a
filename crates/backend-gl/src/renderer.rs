//! Core's [`Renderer`] over OpenGL.

use std::rc::Rc;

use farol_core::material::COLOR_TEXTURE_UNIT;
use farol_core::{
    BlendMode, Camera, GpuCache, Material, Mesh, MeshPart, Renderer, ShaderHandle, State, World,
};
use glow::HasContext;

use crate::buffer::GpuBuffer;
use crate::error::GlError;
use crate::program::GlProgram;
use crate::reset::{ResetCause, ResetWatch};
use crate::target::OffscreenTarget;
use crate::texture::GlTexture;

/// Draws [`World`]s with OpenGL: the lighting program, custom programs by
/// [`ShaderHandle`], buffers uploaded once per [`farol_core::mesh::BufferId`],
/// textures loaded once per path, each freed once nothing alive uses it
/// ([`GpuCache`]).
pub struct GlRenderer {
    gl: Rc<glow::Context>,
    lighting: GlProgram,
    programs: Vec<GlProgram>,
    /// Uploaded buffers, and loaded textures (`None` for one that failed:
    /// drawn untextured, warned once).
    cache: GpuCache<GpuBuffer, Option<GlTexture>>,
    white: GlTexture,
    target_height: u32,
    reset: ResetWatch,
    /// The GL state this renderer set during the current frame.
    bound: Bound,
}

/// What the renderer last set, so that a draw sets only what differs from
/// the draw before (`None`: unknown, set it). Forgotten at the start of each
/// frame: between frames others may use the context.
#[derive(Debug, Default, Clone, Copy)]
struct Bound {
    culling: Option<bool>,
    depth_write: Option<bool>,
    blend: Option<BlendMode>,
    program: Option<glow::Program>,
    texture: Option<Option<glow::Texture>>,
    vao: Option<glow::VertexArray>,
}

impl std::fmt::Debug for GlRenderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GlRenderer")
            .field("programs", &self.programs.len())
            .field("buffers", &self.cache.buffer_count())
            .field("textures", &self.cache.texture_count())
            .finish()
    }
}

impl GlRenderer {
    /// A renderer on a current context, with farol's lighting program compiled.
    pub fn new(gl: Rc<glow::Context>) -> Result<Self, GlError> {
        let lighting = GlProgram::lighting(gl.clone())?;
        let white = GlTexture::from_rgba(
            gl.clone(),
            &image::RgbaImage::from_pixel(1, 1, image::Rgba([255; 4])),
        )?;
        Ok(Self {
            white,
            gl,
            lighting,
            programs: Vec::new(),
            cache: GpuCache::default(),
            target_height: 1,
            reset: ResetWatch::NONE,
            bound: Bound::default(),
        })
    }

    /// Checks `watch` before every frame: once the context is lost, rendering
    /// fails with [`GlError::ContextLost`] instead of drawing nothing.
    pub fn watch_resets(&mut self, watch: ResetWatch) {
        self.reset = watch;
    }

    /// The GL function table.
    pub fn gl(&self) -> &Rc<glow::Context> {
        &self.gl
    }

    /// The built-in lighting program.
    pub fn lighting_program(&self) -> &GlProgram {
        &self.lighting
    }

    /// Registers a program for materials to name with [`Material::set_shader`].
    pub fn add_program(&mut self, program: GlProgram) -> ShaderHandle {
        self.programs.push(program);
        ShaderHandle((self.programs.len() - 1) as u32)
    }

    /// Uploads a mesh's buffers and loads its textures now, so that a missing
    /// or unreadable texture is reported, as an error naming the file, when the
    /// model is loaded. (Drawing a model whose texture fails does not fail: it
    /// is drawn untextured, with one warning.)
    pub fn prepare(&mut self, mesh: &Mesh) -> Result<(), GlError> {
        for part in &mesh.parts {
            let gl = &self.gl;
            let image = part.material.image();
            self.cache
                .buffer(&part.buffer, image, |b| GpuBuffer::new(gl.clone(), b))?;
            if let Some(path) = image
                && self.cache.get_texture(path).is_none()
            {
                let t = GlTexture::load(gl.clone(), path)?;
                self.cache.texture(path, |_| Some(t));
            }
        }
        Ok(())
    }

    /// The texture to bind for a material: its image, white (no change to the
    /// colour) when its image failed to load (warned once), or none when it
    /// has no image and the shader does not sample.
    fn texture_for(&mut self, material: &Material) -> Option<glow::Texture> {
        let path = material.image()?;
        let (gl, bound) = (&self.gl, &mut self.bound);
        let loaded = self.cache.texture(path, |path| {
            // Loading binds (then unbinds) the new texture.
            bound.texture = None;
            GlTexture::load(gl.clone(), path)
                .inspect_err(|e| log::warn!("{e}; drawing the material untextured"))
                .ok()
        });
        Some(loaded.as_ref().unwrap_or(&self.white).raw())
    }

    /// Frees the GPU copies of buffers whose [`Buffer`] no longer exists, and
    /// the textures no remaining buffer is drawn with (see [`GpuCache`]).
    pub fn collect_garbage(&mut self) {
        self.cache.collect_garbage();
    }

    /// Number of buffers held on the GPU.
    pub fn gpu_buffer_count(&self) -> usize {
        self.cache.buffer_count()
    }

    /// Number of textures held on the GPU (the white stand-in not counted).
    pub fn gpu_texture_count(&self) -> usize {
        self.cache.texture_count()
    }

    /// Draws `world` into `target`.
    pub fn render(&mut self, world: &mut World, target: &OffscreenTarget) -> Result<(), GlError> {
        target.bind();
        self.render_bound(world, target.size().1)
    }

    /// Draws `world` into the bound framebuffer of height `height` (a window's).
    pub fn render_bound(&mut self, world: &mut World, height: u32) -> Result<(), GlError> {
        self.reset.check()?;
        self.target_height = height;
        self.bound = Bound::default();
        world.draw(self)?;
        // SAFETY: unbinding on the current context.
        unsafe { self.gl.bind_vertex_array(None) };
        self.bound.vao = None;
        self.collect_garbage();
        // Hand the frame to the driver: without it llvmpipe keeps queueing
        // frames (and the storage of deleted buffers) until something waits.
        // SAFETY: a plain call on the current context.
        unsafe { self.gl.flush() };
        self.check_errors()
    }

    /// Drains `glGetError`; any error is returned.
    pub fn check_errors(&self) -> Result<(), GlError> {
        let mut codes = Vec::new();
        // SAFETY: a plain query; bounded in case of a lost context.
        unsafe {
            for _ in 0..16 {
                match self.gl.get_error() {
                    glow::NO_ERROR => break,
                    glow::CONTEXT_LOST => {
                        self.reset.check()?;
                        return Err(GlError::ContextLost(ResetCause::Unknown));
                    }
                    code => codes.push(format!("{code:#x}")),
                }
            }
        }
        if codes.is_empty() {
            Ok(())
        } else {
            Err(GlError::Gl(format!(
                "glGetError reported {}",
                codes.join(", ")
            )))
        }
    }
}

impl Renderer for GlRenderer {
    type Error = GlError;

    fn begin_camera(&mut self, camera: &Camera, _state: &State) -> Result<(), GlError> {
        let v = camera.viewport;
        // Viewports are top-left based; GL's origin is the bottom-left corner.
        let y = self.target_height as i32 - (v.y + v.height) as i32;
        let c = camera.clear_color;
        // SAFETY: plain state changes on the current context.
        unsafe {
            let gl = &self.gl;
            gl.disable(glow::FRAMEBUFFER_SRGB);
            gl.viewport(v.x as i32, y, v.width as i32, v.height as i32);
            gl.scissor(v.x as i32, y, v.width as i32, v.height as i32);
            gl.enable(glow::SCISSOR_TEST);
            gl.clear_color(c.x, c.y, c.z, 1.0);
            // Depth writes back on before the camera clears (the course's rule).
            gl.depth_mask(true);
            self.bound.depth_write = Some(true);
            gl.clear(glow::COLOR_BUFFER_BIT | glow::DEPTH_BUFFER_BIT);
            gl.disable(glow::SCISSOR_TEST);
            gl.enable(glow::DEPTH_TEST);
            gl.depth_func(glow::LESS);
            gl.front_face(glow::CCW);
            gl.cull_face(glow::BACK);
        }
        Ok(())
    }

    fn draw(&mut self, part: &MeshPart, state: &State) -> Result<(), GlError> {
        let material = &part.material;
        // Nothing bound for an untextured material: on llvmpipe a bound (if
        // unsampled) texture costs ~3 % of the Practice-5 frame.
        let texture = self.texture_for(material);
        let gl = self.gl.clone();
        let b = &mut self.bound;
        // Only what differs from the previous draw is set.
        // SAFETY: plain state changes on the current context, with objects of it.
        unsafe {
            if b.texture != Some(texture) {
                gl.active_texture(glow::TEXTURE0 + COLOR_TEXTURE_UNIT as u32);
                gl.bind_texture(glow::TEXTURE_2D, texture);
                b.texture = Some(texture);
            }
            if b.culling != Some(material.culling()) {
                if material.culling() {
                    gl.enable(glow::CULL_FACE);
                } else {
                    gl.disable(glow::CULL_FACE);
                }
                b.culling = Some(material.culling());
            }
            if b.depth_write != Some(material.depth_write()) {
                gl.depth_mask(material.depth_write());
                b.depth_write = Some(material.depth_write());
            }
            if b.blend != Some(material.blend()) {
                gl.enable(glow::BLEND);
                match material.blend() {
                    BlendMode::Alpha => gl.blend_func(glow::SRC_ALPHA, glow::ONE_MINUS_SRC_ALPHA),
                    BlendMode::Add => gl.blend_func(glow::SRC_ALPHA, glow::ONE),
                    BlendMode::Mul => gl.blend_func(glow::ZERO, glow::SRC_COLOR),
                }
                b.blend = Some(material.blend());
            }
        }
        let program = match material.shader_or_default(state) {
            None => &mut self.lighting,
            Some(h) => self.programs.get_mut(h.0 as usize).ok_or_else(|| {
                GlError::Gl(format!("no program registered as shader handle {}", h.0))
            })?,
        };
        if self.bound.program != Some(program.raw()) {
            program.bind();
            self.bound.program = Some(program.raw());
        }
        program.prepare(material, state);
        let bound = &mut self.bound;
        let buffer = self.cache.buffer(&part.buffer, material.image(), |b| {
            // Uploading binds (then unbinds) the new vertex array.
            bound.vao = None;
            GpuBuffer::new(gl.clone(), b)
        })?;
        if self.bound.vao != Some(buffer.vao()) {
            buffer.bind();
            self.bound.vao = Some(buffer.vao());
        }
        buffer.draw_bound();
        Ok(())
    }
}
