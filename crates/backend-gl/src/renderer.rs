//! Core's [`Device`] over OpenGL.

use std::collections::HashMap;
use std::sync::Arc;

use farol_gpu::{
    Blend, Builtin, Cull, DepthTest, Device, Draw, DrawKey, Frame, GeometryKey, GpuCache,
    MAX_TEXTURES, Pass, ProgramRef, SamplerKind, SamplerRead, ShaderHandle, Target, TargetId,
    TextureBinding, Upload, Viewport, sampler_reads,
};
use glow::HasContext;

use crate::buffer::GpuBuffer;
use crate::error::GlError;
use crate::program::GlProgram;
use crate::reset::{ResetCause, ResetWatch};
use crate::target::{OffscreenTarget, TextureTarget};
use crate::texture::{GlTexture, SamplerObjects};

/// Draws `World`s with OpenGL: the built-in programs and custom ones by
/// [`ShaderHandle`], buffers uploaded once per [`BufferId`](farol_gpu::geometry::BufferId),
/// textures loaded once per path, each freed once nothing alive uses it
/// ([`GpuCache`]), render targets made once per [`TargetId`].
pub struct GlRenderer {
    gl: Arc<glow::Context>,
    /// One per [`Builtin`], in [`Builtin::ALL`] order, each compiled on
    /// its first draw (`None` until then; all at once by a reload).
    builtins: Vec<Option<GlProgram>>,
    programs: Vec<GlProgram>,
    /// GL program objects this renderer has created ([`GlRenderer::programs_created`]).
    programs_created: u64,
    /// Uploaded buffers, and loaded textures (`None` for one that failed:
    /// drawn untextured, warned once).
    cache: GpuCache<GpuBuffer, Option<GlTexture>>,
    targets: HashMap<TargetId, TextureTarget>,
    /// Loaded cube maps by their faces (`None`: failed, white, warned once),
    /// kept for the renderer's life.
    cubes: HashMap<[std::path::PathBuf; 6], Option<GlTexture>>,
    white: GlTexture,
    white_cube: GlTexture,
    /// The sampler objects of materials' samplers other than the course's.
    samplers: SamplerObjects,
    /// The framebuffer screen passes draw into (`None`: the default one) and its height.
    screen: Option<glow::Framebuffer>,
    screen_height: u32,
    /// The height of the current pass's target (GL's viewport origin is its
    /// bottom-left corner).
    target_height: u32,
    reset: ResetWatch,
    /// The GL state this renderer set during the current frame.
    bound: Bound,
    /// The clustered variants' light and cluster buffers, made on first use.
    light_buffers: Option<LightBuffers>,
    /// `GL_MAX_TEXTURE_BUFFER_SIZE`: the most texels a buffer texture reads
    /// (GL 3.3 guarantees 65,536; the cluster buffer of the default grid
    /// needs 172,032 and more).
    max_buffer_texels: u64,
}

/// The light buffer and the cluster buffer as GL 3.3 reads them: two buffer
/// objects, each behind a buffer texture (RGBA32F, R32UI), and the pass whose
/// grid they hold.
struct LightBuffers {
    lights: (glow::Buffer, glow::Texture),
    cells: (glow::Buffer, glow::Texture),
    serial: u64,
}

/// What the renderer last set, so that a draw sets only what differs from
/// the draw before (`None`: unknown, set it). Forgotten at the start of each
/// frame: between frames others may use the context.
#[derive(Debug, Default, Clone, Copy)]
struct Bound {
    depth_test: Option<DepthTest>,
    depth_write: Option<bool>,
    cull: Option<Cull>,
    blend: Option<Blend>,
    color_write: Option<bool>,
    viewport: Option<Viewport>,
    scissor: Option<Option<Viewport>>,
    program: Option<glow::Program>,
    /// Per unit, the texture bound and the target it is bound to.
    textures: [Option<(u32, Option<glow::Texture>)>; MAX_TEXTURES],
    /// Per unit, the sampler object bound (`Some(None)`: 0, the texture's
    /// own parameters).
    samplers: [Option<Option<glow::Sampler>>; MAX_TEXTURES],
    vao: Option<glow::VertexArray>,
    /// The geometry (id, generation, image address) whose vertex array is
    /// bound, and its index count.
    geometry: Option<(farol_gpu::GeometryKey, i32)>,
    /// Whether the light buffers are bound to their units.
    light_buffers: bool,
    /// The draw whose states, program and textures these are (`None`
    /// after anything else set one of them).
    draw: Option<DrawKey>,
}

impl std::fmt::Debug for GlRenderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GlRenderer")
            .field("programs", &self.programs.len())
            .field("buffers", &self.cache.buffer_count())
            .field("textures", &self.cache.texture_count())
            .field("targets", &self.targets.len())
            .finish()
    }
}

impl GlRenderer {
    /// A renderer on a current context; farol's programs are compiled on
    /// their first draw ([`GlRenderer::programs_created`]).
    pub fn new(gl: Arc<glow::Context>) -> Result<Self, GlError> {
        // Compiled on first use: a frame waits only for what it draws.
        let builtins = Builtin::ALL.iter().map(|_| None).collect();
        let pixel = image::RgbaImage::from_pixel(1, 1, image::Rgba([255; 4]));
        let white = GlTexture::from_rgba(gl.clone(), &pixel)?;
        let white_cube =
            GlTexture::cube_from_layers(gl.clone(), &std::array::from_fn(|_| pixel.clone()))?;
        // SAFETY: a plain query on the current context.
        let max_buffer_texels =
            unsafe { gl.get_parameter_i32(glow::MAX_TEXTURE_BUFFER_SIZE) }.max(0) as u64;
        Ok(Self {
            white,
            white_cube,
            samplers: SamplerObjects::new(gl.clone()),
            cubes: HashMap::new(),
            gl,
            programs_created: 0,
            builtins,
            programs: Vec::new(),
            cache: GpuCache::default(),
            targets: HashMap::new(),
            screen: None,
            screen_height: 1,
            target_height: 1,
            reset: ResetWatch::NONE,
            bound: Bound::default(),
            light_buffers: None,
            max_buffer_texels,
        })
    }

    /// Uploads the pass's light buffers ([`farol_gpu::LightBuffers`]) when
    /// the buffers hold another pass's, and binds them to their units
    /// ([`farol_gpu::program::LIGHT_BUFFER_UNIT`], `CLUSTER_BUFFER_UNIT`).
    #[inline(never)]
    fn bind_light_buffers(&mut self, light: &farol_gpu::LightBuffers<'_>) -> Result<(), GlError> {
        let gl: &glow::Context = &self.gl;
        if self.light_buffers.is_none() {
            // SAFETY: plain object creation on the current context.
            let made = unsafe {
                let pair = || -> Result<(glow::Buffer, glow::Texture), GlError> {
                    Ok((
                        gl.create_buffer().map_err(GlError::Gl)?,
                        gl.create_texture().map_err(GlError::Gl)?,
                    ))
                };
                LightBuffers {
                    lights: pair()?,
                    cells: pair()?,
                    serial: 0,
                }
            };
            self.light_buffers = Some(made);
        }
        let Some(buffers) = self.light_buffers.as_mut() else {
            return Ok(());
        };
        let upload = light.key == 0 || light.key != buffers.serial;
        if !upload && self.bound.light_buffers {
            return Ok(());
        }
        // Each buffer's unit, objects, texel format and bytes, its name and
        // bytes a texel.
        let units = [
            (
                farol_gpu::program::LIGHT_BUFFER_UNIT,
                buffers.lights,
                glow::RGBA32F,
                light.light_bytes,
                "light buffer",
                16,
            ),
            (
                farol_gpu::program::CLUSTER_BUFFER_UNIT,
                buffers.cells,
                glow::R32UI,
                light.cell_bytes(),
                "cluster buffer",
                4,
            ),
        ];
        if upload {
            // Past the limit, texelFetch reads 0: lights would go missing
            // without a word.
            for (_, _, _, bytes, what, texel) in units {
                within_buffer_limit(what, bytes.len() / texel, self.max_buffer_texels)?;
            }
        }
        // SAFETY: the objects belong to this context; the bytes outlive the calls.
        unsafe {
            for (unit, (buffer, texture), format, bytes, _, _) in units {
                if upload {
                    gl.bind_buffer(glow::TEXTURE_BUFFER, Some(buffer));
                    // Orphaned and refilled: a draw still reading the old
                    // contents keeps them.
                    gl.buffer_data_u8_slice(glow::TEXTURE_BUFFER, bytes, glow::STREAM_DRAW);
                    gl.bind_buffer(glow::TEXTURE_BUFFER, None);
                }
                gl.active_texture(glow::TEXTURE0 + unit);
                gl.bind_texture(glow::TEXTURE_BUFFER, Some(texture));
                if upload {
                    gl.tex_buffer(glow::TEXTURE_BUFFER, format, Some(buffer));
                }
            }
        }
        buffers.serial = light.key;
        self.bound.light_buffers = true;
        Ok(())
    }

    /// Checks `watch` before every frame: once the context is lost, rendering
    /// fails with [`GlError::ContextLost`] instead of drawing nothing.
    pub fn watch_resets(&mut self, watch: ResetWatch) {
        self.reset = watch;
    }

    /// Waits until the GPU has finished every command issued so far
    /// (`glFinish`; the renderer's context must be current).
    pub fn finish(&self) {
        // SAFETY: a plain call on the renderer's context.
        unsafe { self.gl.finish() };
    }

    /// The GL function table.
    pub fn gl(&self) -> &Arc<glow::Context> {
        &self.gl
    }

    /// A built-in program, compiled now if no draw has used it yet.
    pub fn builtin_program(&mut self, program: Builtin) -> Result<&GlProgram, GlError> {
        self.builtin_mut(program).map(|p| &*p)
    }

    /// Built-in `program`, compiled from its shipped sources on its first
    /// use (a reload compiles every one at once).
    fn builtin_mut(&mut self, program: Builtin) -> Result<&mut GlProgram, GlError> {
        let slot = &mut self.builtins[program.index()];
        if slot.is_none() {
            self.programs_created += 1;
            *slot = Some(GlProgram::builtin(self.gl.clone(), program)?);
        }
        Ok(slot.as_mut().expect("compiled above"))
    }

    /// Registers a program (checked against its interface when it was made)
    /// for materials to name with `Material::set_shader`.
    pub fn add_program(&mut self, program: GlProgram) -> ShaderHandle {
        self.programs.push(program);
        ShaderHandle((self.programs.len() - 1) as u32)
    }

    /// Uploads a mesh's buffers and loads its textures now, so that a missing
    /// or unreadable texture is reported, as an error naming the file, when the
    /// model is loaded. (Drawing a model whose texture fails does not fail: it
    /// is drawn untextured, with one warning.)
    pub fn upload(&mut self, mesh: &impl Upload) -> Result<(), GlError> {
        for (buffer, image) in mesh.parts() {
            let gl = &self.gl;
            self.cache
                .buffer(buffer, image, |b| GpuBuffer::new(gl.clone(), b))?;
            if let Some(image) = image
                && self.cache.get_texture(image).is_none()
            {
                let t = GlTexture::load(gl.clone(), image)?;
                self.cache.texture(image, |_| Some(t));
            }
        }
        Ok(())
    }

    /// The texture a sampler of `kind` binds for `binding`, by the
    /// contract's table ([`farol_gpu::sampler_reads`]): an image (white
    /// when it failed to load, warned once), a render target's colour or
    /// depth (white before its first pass), a cube map, or white of the
    /// sampler's kind. `None` (nothing bound) only for an empty slot of a
    /// built-in program, which never samples it. With it, the sampler
    /// object an image's sampler needs (`None`: the texture's own, the
    /// course's; every other read has its texture's own).
    fn texture_for(
        &mut self,
        binding: &TextureBinding<'_>,
        kind: SamplerKind,
        builtin: bool,
    ) -> Result<(Option<glow::Texture>, Option<glow::Sampler>), GlError> {
        if builtin && *binding == TextureBinding::None {
            return Ok((None, None));
        }
        let mut object = None;
        let white = if kind == SamplerKind::Cube {
            self.white_cube.raw()
        } else {
            self.white.raw()
        };
        let texture = match sampler_reads(kind, binding) {
            SamplerRead::White => white,
            SamplerRead::Cube(faces) => {
                if !self.cubes.contains_key(faces) {
                    let loaded = GlTexture::load_cube(self.gl.clone(), faces)
                        .inspect_err(|e| log::warn!("{e}; drawing the material untextured"))
                        .ok();
                    self.cubes.insert(faces.clone(), loaded);
                    self.bound.textures = [None; MAX_TEXTURES];
                    self.bound.draw = None;
                }
                let cube = self.cubes.get(faces).and_then(Option::as_ref);
                cube.map_or(white, GlTexture::raw)
            }
            SamplerRead::TargetDepth(t) => self
                .targets
                .get(&t.id())
                .and_then(TextureTarget::depth)
                .unwrap_or(white),
            SamplerRead::Image(image, sampler) => {
                object = self.samplers.get(sampler)?;
                let (gl, bound) = (&self.gl, &mut self.bound);
                let loaded = self.cache.texture(image, |image| {
                    // Loading binds (then unbinds) the new texture.
                    bound.textures = [None; MAX_TEXTURES];
                    bound.draw = None;
                    GlTexture::load(gl.clone(), image)
                        .inspect_err(|e| log::warn!("{e}; drawing the material untextured"))
                        .ok()
                });
                loaded.as_ref().map_or(white, GlTexture::raw)
            }
            SamplerRead::Target(t) => self
                .targets
                .get(&t.id())
                .and_then(TextureTarget::color)
                .unwrap_or(white),
        };
        Ok((Some(texture), object))
    }

    /// Rebuilds every built-in program from the sources `load` gives for
    /// each shipped stage (shader hot reload: `load` reads the file being
    /// edited), each checked against its interface as at start. All or
    /// nothing: on the first error nothing changes, the last good programs
    /// keep drawing, and the error (the file, and the driver's log with its
    /// line) comes back. Returns how many programs were rebuilt.
    pub fn reload_builtins(
        &mut self,
        load: &mut dyn FnMut(
            &crate::program::ShaderSource,
        ) -> Result<crate::program::ShaderSource, GlError>,
    ) -> Result<usize, GlError> {
        let mut rebuilt = Vec::with_capacity(Builtin::ALL.len());
        for &b in Builtin::ALL.iter() {
            let (vertex, fragment) = crate::builtin_sources(b);
            let (vertex, fragment) = (load(&vertex)?, load(&fragment)?);
            let program = GlProgram::builtin_loaded(self.gl.clone(), b, &vertex, &fragment, load);
            self.programs_created += 1;
            rebuilt.push(Some(program?));
        }
        self.builtins = rebuilt;
        self.bound.program = None;
        self.bound.draw = None;
        Ok(self.builtins.len())
    }

    /// Frees the GPU copies of buffers whose [`farol_gpu::Buffer`] no longer exists, and
    /// the textures no remaining buffer is drawn with (see [`GpuCache`]).
    pub fn collect_garbage(&mut self) {
        self.cache.collect_garbage();
    }

    /// How many GL program objects this renderer has created, ever: each
    /// built-in program on its first draw, and all of them at each reload
    /// (a failed one too). A steady frame builds none: tests count
    /// creations, so a program deleted and built again shows.
    pub fn programs_created(&self) -> u64 {
        self.programs_created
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
    pub fn render(
        &mut self,
        world: &mut impl Frame,
        target: &OffscreenTarget,
    ) -> Result<(), GlError> {
        self.render_into(world, Some(target.fbo()), target.size().1)
    }

    /// Draws `world` into the default framebuffer, of height `height` (a window's).
    pub fn render_bound(&mut self, world: &mut impl Frame, height: u32) -> Result<(), GlError> {
        self.render_into(world, None, height)
    }

    fn render_into(
        &mut self,
        world: &mut impl Frame,
        screen: Option<glow::Framebuffer>,
        height: u32,
    ) -> Result<(), GlError> {
        self.frame_into(screen, height, |r| world.draw(r))
    }

    /// Runs `frame` — passes and draws issued through [`Device`] by hand,
    /// not from a world — as one frame into `target`: what a tool or a test
    /// of the device contract does.
    pub fn render_with(
        &mut self,
        target: &OffscreenTarget,
        frame: impl FnOnce(&mut Self) -> Result<(), GlError>,
    ) -> Result<(), GlError> {
        self.frame_into(Some(target.fbo()), target.size().1, frame)
    }

    fn frame_into(
        &mut self,
        screen: Option<glow::Framebuffer>,
        height: u32,
        frame: impl FnOnce(&mut Self) -> Result<(), GlError>,
    ) -> Result<(), GlError> {
        self.reset.check()?;
        self.screen = screen;
        self.screen_height = height;
        self.target_height = height;
        self.bound = Bound::default();
        frame(self)?;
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

/// Whether a buffer texture of `texels` texels reads them all: past
/// `GL_MAX_TEXTURE_BUFFER_SIZE` its tail reads as 0.
fn within_buffer_limit(buffer: &'static str, texels: usize, limit: u64) -> Result<(), GlError> {
    if texels as u64 > limit {
        return Err(GlError::Limit {
            what: buffer,
            texels: texels as u64,
            limit,
        });
    }
    Ok(())
}

/// GL's depth function for a depth test.
fn depth_func(test: DepthTest) -> u32 {
    match test {
        DepthTest::Always => glow::ALWAYS,
        DepthTest::Less => glow::LESS,
        DepthTest::LessEqual => glow::LEQUAL,
        DepthTest::Equal => glow::EQUAL,
        DepthTest::Greater => glow::GREATER,
    }
}

impl GlRenderer {
    /// A viewport (top-left origin) as GL's `(x, y, w, h)`, bottom-left origin.
    fn gl_rect(&self, v: Viewport) -> (i32, i32, i32, i32) {
        let y = self.target_height as i32 - (v.y + v.height) as i32;
        (v.x as i32, y, v.width as i32, v.height as i32)
    }
}

impl Device for GlRenderer {
    type Error = GlError;

    fn begin_pass(&mut self, pass: &Pass) -> Result<(), GlError> {
        let fbo = match pass.target {
            Target::Screen => {
                self.target_height = self.screen_height;
                self.screen
            }
            Target::Texture(t) => {
                self.target_height = t.height;
                let made = match self.targets.entry(t.id()) {
                    std::collections::hash_map::Entry::Occupied(e) => e.into_mut(),
                    std::collections::hash_map::Entry::Vacant(e) => {
                        e.insert(TextureTarget::new(self.gl.clone(), &t)?)
                    }
                };
                Some(made.fbo())
            }
        };
        let (x, y, w, h) = self.gl_rect(pass.viewport);
        let b = &mut self.bound;
        b.draw = None;
        // SAFETY: plain state changes on the current context.
        unsafe {
            let gl = &self.gl;
            gl.bind_framebuffer(glow::FRAMEBUFFER, fbo);
            gl.disable(glow::FRAMEBUFFER_SRGB);
            gl.enable(glow::TEXTURE_CUBE_MAP_SEAMLESS);
            gl.viewport(x, y, w, h);
            b.viewport = Some(pass.viewport);
            // The clear touches the viewport only, as the reference's does.
            gl.scissor(x, y, w, h);
            gl.enable(glow::SCISSOR_TEST);
            let mut mask = 0;
            if let Some(c) = pass.clear_color {
                gl.clear_color(c.x, c.y, c.z, c.w);
                gl.color_mask(true, true, true, true);
                b.color_write = Some(true);
                mask |= glow::COLOR_BUFFER_BIT;
            }
            if let Some(d) = pass.clear_depth {
                gl.clear_depth_f32(d);
                // Depth writes back on before the camera clears (the course's rule).
                gl.depth_mask(true);
                b.depth_write = Some(true);
                mask |= glow::DEPTH_BUFFER_BIT;
            }
            if mask != 0 {
                gl.clear(mask);
            }
            gl.disable(glow::SCISSOR_TEST);
            b.scissor = Some(None);
            // The depth test stays enabled: `Always` is its function (a
            // disabled test would also stop depth writes).
            gl.enable(glow::DEPTH_TEST);
            gl.front_face(glow::CCW);
        }
        Ok(())
    }

    fn program_interface(
        &self,
        program: ShaderHandle,
    ) -> Option<&'static farol_gpu::ProgramInterface> {
        self.programs
            .get(program.0 as usize)
            .map(GlProgram::interface)
    }

    fn draw(&mut self, draw: &Draw<'_>) -> Result<(), GlError> {
        // A run of draws of one material (the same states, program and
        // textures) sets them once: then only its uniforms and geometry.
        let key = draw.key();
        if key.is_none() || self.bound.draw != key {
            self.set_states(draw)?;
            self.bound.draw = key;
        }
        let program = self.program_mut(draw.program)?;
        program.write_uniforms(draw);
        if program.reads_light_buffers()
            && let Some(light) = &draw.lights
        {
            self.bind_light_buffers(light)?;
        }
        self.draw_geometry(draw)
    }
}

impl GlRenderer {
    /// The program `program` names: a built-in, or one registered with
    /// [`GlRenderer::add_program`] (an error naming the handle otherwise).
    fn program_mut(&mut self, program: ProgramRef) -> Result<&mut GlProgram, GlError> {
        match program {
            ProgramRef::Builtin(b) => self.builtin_mut(b),
            ProgramRef::Custom(h) => self.programs.get_mut(h.0 as usize).ok_or_else(|| {
                GlError::Gl(format!("no program registered as shader handle {}", h.0))
            }),
        }
    }

    /// Binds `draw`'s textures and program and sets its fixed-function
    /// states: only what differs from the previous draw's. (Once a run of
    /// draws: kept out of line, so the per-draw path stays small.)
    #[inline(never)]
    fn set_states(&mut self, draw: &Draw<'_>) -> Result<(), GlError> {
        let interface = self.program_mut(draw.program)?.interface();
        // Only the units the program samples are bound (`Some`), and
        // nothing for a built-in's empty slot (see `texture_for`): on
        // llvmpipe a bound (if unsampled) texture costs ~3 % of the
        // Practice-5 frame.
        let mut textures = [None; MAX_TEXTURES];
        let mut samplers = [None; MAX_TEXTURES];
        for sampler in interface.samplers {
            let unit = sampler.unit as usize;
            if let Some(binding) = draw.textures.get(unit) {
                let target = if sampler.kind == SamplerKind::Cube {
                    glow::TEXTURE_CUBE_MAP
                } else {
                    glow::TEXTURE_2D
                };
                let builtin = matches!(draw.program, ProgramRef::Builtin(_));
                let (texture, object) = self.texture_for(binding, sampler.kind, builtin)?;
                textures[unit] = Some((target, texture));
                samplers[unit] = Some(object);
            }
        }
        let p = draw.parameters;
        let rect = (self.bound.viewport != Some(p.viewport)).then(|| self.gl_rect(p.viewport));
        let scissor = p.scissor.map(|s| self.gl_rect(s));
        let gl: &glow::Context = &self.gl;
        let b = &mut self.bound;
        // Only what differs from the previous draw is set.
        // SAFETY: plain state changes on the current context, with objects of it.
        unsafe {
            for (unit, &texture) in textures.iter().enumerate() {
                if let Some((target, t)) = texture
                    && b.textures[unit] != texture
                {
                    gl.active_texture(glow::TEXTURE0 + unit as u32);
                    gl.bind_texture(target, t);
                    b.textures[unit] = texture;
                }
                if let Some(object) = samplers[unit]
                    && b.samplers[unit] != Some(object)
                {
                    gl.bind_sampler(unit as u32, object);
                    b.samplers[unit] = Some(object);
                }
            }
            if b.cull != Some(p.cull) {
                match p.cull {
                    Cull::None => gl.disable(glow::CULL_FACE),
                    Cull::Back | Cull::Front => {
                        gl.enable(glow::CULL_FACE);
                        gl.cull_face(if p.cull == Cull::Back {
                            glow::BACK
                        } else {
                            glow::FRONT
                        });
                    }
                }
                b.cull = Some(p.cull);
            }
            if b.depth_test != Some(p.depth_test) {
                gl.depth_func(depth_func(p.depth_test));
                b.depth_test = Some(p.depth_test);
            }
            if b.depth_write != Some(p.depth_write) {
                gl.depth_mask(p.depth_write);
                b.depth_write = Some(p.depth_write);
            }
            if b.color_write != Some(p.color_write) {
                let c = p.color_write;
                gl.color_mask(c, c, c, c);
                b.color_write = Some(c);
            }
            if b.blend != Some(p.blend) {
                match p.blend {
                    Blend::Opaque => gl.disable(glow::BLEND),
                    Blend::Alpha => {
                        gl.enable(glow::BLEND);
                        gl.blend_func(glow::SRC_ALPHA, glow::ONE_MINUS_SRC_ALPHA);
                    }
                    Blend::Add => {
                        gl.enable(glow::BLEND);
                        gl.blend_func(glow::SRC_ALPHA, glow::ONE);
                    }
                    Blend::Multiply => {
                        gl.enable(glow::BLEND);
                        gl.blend_func(glow::ZERO, glow::SRC_COLOR);
                    }
                }
                b.blend = Some(p.blend);
            }
            if let Some((x, y, w, h)) = rect {
                gl.viewport(x, y, w, h);
                b.viewport = Some(p.viewport);
            }
            if b.scissor != Some(p.scissor) {
                match scissor {
                    None => gl.disable(glow::SCISSOR_TEST),
                    Some((x, y, w, h)) => {
                        gl.enable(glow::SCISSOR_TEST);
                        gl.scissor(x, y, w, h);
                    }
                }
                b.scissor = Some(p.scissor);
            }
        }
        let bound = self.bound.program;
        let program = self.program_mut(draw.program)?;
        let raw = program.raw();
        if bound != Some(raw) {
            program.bind();
            self.bound.program = Some(raw);
        }
        Ok(())
    }

    /// Binds `draw`'s geometry (uploading or rewriting it first where
    /// needed) and draws its index range.
    fn draw_geometry(&mut self, draw: &Draw<'_>) -> Result<(), GlError> {
        // The same geometry as the draw before, unchanged: its vertex array
        // is bound, and no lookup is needed (the cache frees nothing until
        // the frame ends).
        // (With the same image, by address: the cache has recorded it with
        // this buffer already.)
        let geometry = draw.geometry_key();
        if let Some((last, index_count)) = self.bound.geometry
            && last == geometry
            && self.bound.vao.is_some()
        {
            buffer_draw(&self.gl, draw, index_count);
            return Ok(());
        }
        self.bind_geometry(draw, geometry)
    }

    /// [`GlRenderer::draw_geometry`] for geometry other than the last
    /// draw's: looked up (uploaded or rewritten first where needed), bound
    /// and drawn.
    #[inline(never)]
    fn bind_geometry(&mut self, draw: &Draw<'_>, geometry: GeometryKey) -> Result<(), GlError> {
        // Uploading or rewriting binds (then unbinds) a vertex array.
        let touched = std::cell::Cell::new(false);
        let buffer = self.cache.streamed(
            draw.geometry,
            draw.image(),
            |b| {
                touched.set(true);
                GpuBuffer::new(Arc::clone(&self.gl), b)
            },
            |gpu, b| {
                touched.set(true);
                gpu.rewrite(b)
            },
        )?;
        if touched.get() {
            self.bound.vao = None;
        }
        if self.bound.vao != Some(buffer.vao()) {
            buffer.bind();
            self.bound.vao = Some(buffer.vao());
        }
        self.bound.geometry = Some((geometry, buffer.index_count()));
        buffer.draw_range(draw.indices.clone(), draw.instances);
        Ok(())
    }
}

/// Draws `draw`'s index range of the bound vertex array, which holds
/// `index_count` indices ([`GpuBuffer::draw_range`] without the buffer).
fn buffer_draw(gl: &glow::Context, draw: &Draw<'_>, index_count: i32) {
    GpuBuffer::draw_range_on(gl, index_count, draw.indices.clone(), draw.instances);
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use farol_core::glam::{Vec2, Vec3};
    use farol_core::{
        Buffer, Camera, Clustering, Entity, Light, Material, Mesh, Vertex, Viewport, World,
    };

    use super::*;

    #[test]
    fn a_grid_the_driver_cannot_read_is_refused_not_drawn_without_its_lights() {
        let mut r = crate::offscreen::OffscreenRenderer::new(16, 16).unwrap();
        let mut world = World::new();
        world.set_clustering(Clustering::Always);
        world.add(
            Entity::camera(
                "camera",
                Camera::perspective(60.0, 0.1, 10.0, Viewport::full(16, 16)),
            )
            .with_position(Vec3::new(0.0, 0.0, 2.0)),
        );
        world.add(Entity::light(
            "sun",
            Light::directional(Vec3::ONE, Vec3::ONE),
        ));
        let v = |x: f32, y: f32| Vertex::new(Vec3::new(x, y, 0.0), Vec2::ZERO, Vec3::Z);
        let mut mesh = Mesh::new();
        mesh.add_buffer(
            Arc::new(
                Buffer::new(
                    vec![v(-1.0, -1.0), v(1.0, -1.0), v(0.0, 1.0)],
                    vec![0, 1, 2],
                )
                .unwrap(),
            ),
            Material::new(),
        );
        world.add(Entity::model("triangle", Arc::new(mesh)));
        let header = 2 * world.cluster_settings().clusters() as u64;
        println!(
            "GL_MAX_TEXTURE_BUFFER_SIZE: {} texels",
            r.renderer.max_buffer_texels
        );
        assert!(
            r.renderer.max_buffer_texels >= header,
            "this driver reads the default grid: {} texels, {header} needed",
            r.renderer.max_buffer_texels
        );
        r.render(&mut world).unwrap();
        // A driver at GL 3.3's minimum, 65,536 texels.
        r.renderer.max_buffer_texels = 65_536;
        let e = r.render(&mut world).unwrap_err();
        assert!(
            matches!(e, GlError::Limit { what: "cluster buffer", texels, limit: 65_536 } if texels >= header),
            "{e}"
        );
        let text = e.to_string();
        assert!(
            text.contains("65536") && text.contains("GL_MAX_TEXTURE_BUFFER_SIZE"),
            "{text}"
        );
    }
}
