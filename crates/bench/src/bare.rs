//! Bare programs: a world's frame drawn without farol's engine — the mesh
//! uploaded by hand, the same shader source, and every frame the camera, the
//! lights and each model's matrices read from the world and computed with
//! plain glam, the uniforms written by hand. The baseline of the overhead
//! ratios.
//!
//! They draw every model entity of the world with the first model's mesh (its
//! first buffer and material): the Practice-5 bunny, or the many small models
//! of the draw-bound scene ([`crate::draw_bound`]). They do what an efficient
//! hand-written program does and farol does not: uniforms that are the same
//! for every draw (lights, ambient, material) are written once per frame on
//! GL, and the render state is set once per frame.

use std::sync::Arc;

use anyhow::{Context, Result, anyhow};
use farol_core::glam::{Mat3, Mat4, Vec3, Vec4};
use farol_core::{LightKind, MAX_LIGHTS, Vertex, World};
use glow::HasContext;

use crate::{Backend, FrameRunner};

/// The bare program for `backend`, drawing `world`'s models.
pub fn for_backend(backend: Backend, world: &World) -> Result<Box<dyn FrameRunner>> {
    Ok(match (backend, backend.wgpu_choice()) {
        (Backend::Gl, _) => Box::new(BareGl::new(world)?),
        (_, Some(choice)) => Box::new(BareWgpu::new(world, choice)?),
        (other, None) => anyhow::bail!("the bare program has no {} version", other.label()),
    })
}

/// The first model's mesh and material, copied once to be uploaded by hand.
pub(crate) struct HandMesh {
    pub(crate) vertices: Vec<Vertex>,
    pub(crate) indices: Vec<u32>,
    pub(crate) color: Vec4,
    pub(crate) shininess: f32,
    pub(crate) size: (u32, u32),
}

pub(crate) fn hand_mesh(world: &World) -> Result<HandMesh> {
    let camera = world
        .get(*world.cameras().first().context("no camera")?)
        .and_then(|e| e.as_camera())
        .context("no camera")?;
    let (_, model) = world
        .entities()
        .find(|(_, e)| e.as_model().is_some())
        .context("no model")?;
    let part = &model.as_model().context("no model")?.mesh.parts[0];
    Ok(HandMesh {
        vertices: part.buffer.vertices().to_vec(),
        indices: part.buffer.indices().to_vec(),
        color: part.material.color(),
        shininess: f32::from(part.material.shininess()),
        size: (camera.viewport.width, camera.viewport.height),
    })
}

/// What one frame needs beyond the models: read from the world by hand.
pub(crate) struct HandFrame {
    pub(crate) view: Mat4,
    pub(crate) projection: Mat4,
    pub(crate) ambient: Vec3,
    /// The enabled lights in eye space (vector, colour, linear attenuation),
    /// at most as many as the capacity it was made with.
    pub(crate) lights: Vec<(Vec4, Vec3, f32)>,
}

impl HandFrame {
    /// A frame of at most `lights` lights (sized once: reading allocates
    /// nothing).
    pub(crate) fn new(lights: usize) -> Self {
        Self {
            view: Mat4::IDENTITY,
            projection: Mat4::IDENTITY,
            ambient: Vec3::ZERO,
            lights: Vec::with_capacity(lights),
        }
    }

    /// Reads the camera and the enabled lights (the first as many as it
    /// holds); allocates nothing.
    pub(crate) fn read(&mut self, world: &World) -> Result<()> {
        let cam = world
            .get(*world.cameras().first().context("no camera")?)
            .context("no camera")?;
        self.view = cam.transform.matrix().inverse();
        self.projection = cam.as_camera().context("no camera")?.projection_matrix();
        self.ambient = world.ambient();
        self.lights.clear();
        for e in world.lights().iter().filter_map(|&id| world.get(id)) {
            let Some(l) = e.as_light().filter(|l| l.enabled) else {
                continue;
            };
            if self.lights.len() == self.lights.capacity() {
                break;
            }
            let v = match l.kind {
                LightKind::Directional => {
                    (self.view * l.direction.extend(0.0)).truncate().extend(0.0)
                }
                // (The bare baseline draws the course's lights: a spot as a point.)
                LightKind::Point | LightKind::Spot => (self.view
                    * e.transform.position.extend(1.0))
                .truncate()
                .extend(1.0),
            };
            self.lights.push((v, l.color, l.linear_attenuation));
        }
        Ok(())
    }
}

/// Uploads `mesh` by hand: its vertices (position, texture coordinates and
/// normal on attributes 0 to 2) and indices in a new vertex array.
///
/// # Safety
///
/// `gl` is current.
pub(crate) unsafe fn upload_mesh(gl: &glow::Context, mesh: &HandMesh) -> Result<glow::VertexArray> {
    // SAFETY: the caller's current context; plain object creation.
    unsafe {
        let vao = gl.create_vertex_array().map_err(|e| anyhow!(e))?;
        gl.bind_vertex_array(Some(vao));
        let vbo = gl.create_buffer().map_err(|e| anyhow!(e))?;
        gl.bind_buffer(glow::ARRAY_BUFFER, Some(vbo));
        gl.buffer_data_u8_slice(
            glow::ARRAY_BUFFER,
            bytemuck::cast_slice(&mesh.vertices),
            glow::STATIC_DRAW,
        );
        let ibo = gl.create_buffer().map_err(|e| anyhow!(e))?;
        gl.bind_buffer(glow::ELEMENT_ARRAY_BUFFER, Some(ibo));
        gl.buffer_data_u8_slice(
            glow::ELEMENT_ARRAY_BUFFER,
            bytemuck::cast_slice(&mesh.indices),
            glow::STATIC_DRAW,
        );
        for (i, (n, off)) in [(3, 0), (2, 12), (3, 20)].into_iter().enumerate() {
            gl.enable_vertex_attrib_array(i as u32);
            gl.vertex_attrib_pointer_f32(i as u32, n, glow::FLOAT, false, 32, off);
        }
        gl.bind_vertex_array(None);
        Ok(vao)
    }
}

/// The frame's start as farol's GL frame makes it for the hand-drawn
/// models: the whole `size` target cleared to black with depth 1, then the
/// course's depth test (`LESS`, writes on) and back faces culled.
///
/// # Safety
///
/// `gl` is current, with the target bound.
pub(crate) unsafe fn clear_for_models(gl: &glow::Context, size: (u32, u32)) {
    // SAFETY: the caller's contract; plain state changes.
    unsafe {
        gl.viewport(0, 0, size.0 as i32, size.1 as i32);
        gl.clear_color(0.0, 0.0, 0.0, 1.0);
        gl.depth_mask(true);
        gl.clear(glow::COLOR_BUFFER_BIT | glow::DEPTH_BUFFER_BIT);
        gl.enable(glow::DEPTH_TEST);
        gl.depth_func(glow::LESS);
        gl.enable(glow::CULL_FACE);
        gl.cull_face(glow::BACK);
        gl.front_face(glow::CCW);
    }
}

/// What every draw of the hand-drawn models shares, once a frame: the
/// ambient, the light count, the material's colour and shininess, no
/// texture, and the colour sampler on unit 0 (`locations` in the order of
/// [`GL_NAMES`]).
///
/// # Safety
///
/// `gl` is current, with the program of `locations` in use.
pub(crate) unsafe fn material_uniforms(
    gl: &glow::Context,
    locations: &[Option<glow::UniformLocation>],
    frame: &HandFrame,
    mesh: &HandMesh,
) {
    let (l, f, m) = (locations, frame, mesh);
    // SAFETY: the caller's contract.
    unsafe {
        gl.uniform_3_f32(l[3].as_ref(), f.ambient.x, f.ambient.y, f.ambient.z);
        gl.uniform_1_i32(l[4].as_ref(), f.lights.len() as i32);
        gl.uniform_4_f32(l[5].as_ref(), m.color.x, m.color.y, m.color.z, m.color.w);
        gl.uniform_1_f32(l[6].as_ref(), m.shininess);
        gl.uniform_1_i32(l[7].as_ref(), 0);
        gl.uniform_1_i32(l[8].as_ref(), 0);
    }
}

/// Draws `count` indices of `vao` once for every model entity of `world`,
/// writing its `mvp`, `modelView` and `normalMatrix` (`matrices`, those
/// uniforms' locations) for `frame`'s camera first.
///
/// # Safety
///
/// `gl` is current, with the program of `matrices` in use.
pub(crate) unsafe fn draw_models(
    gl: &glow::Context,
    matrices: &[Option<glow::UniformLocation>],
    frame: &HandFrame,
    world: &World,
    vao: glow::VertexArray,
    count: i32,
) {
    // SAFETY: the caller's current context and program.
    unsafe {
        gl.bind_vertex_array(Some(vao));
        for model in models(world) {
            let model_view = frame.view * model;
            let mvp = frame.projection * model_view;
            let normal = Mat3::from_mat4(model_view).inverse().transpose();
            gl.uniform_matrix_4_f32_slice(matrices[0].as_ref(), false, &mvp.to_cols_array());
            gl.uniform_matrix_4_f32_slice(matrices[1].as_ref(), false, &model_view.to_cols_array());
            gl.uniform_matrix_3_f32_slice(matrices[2].as_ref(), false, &normal.to_cols_array());
            gl.draw_elements(glow::TRIANGLES, count, glow::UNSIGNED_INT, 0);
        }
        gl.bind_vertex_array(None);
    }
}

/// The model matrices of every model entity, in the world's order.
fn models(world: &World) -> impl Iterator<Item = Mat4> + '_ {
    world
        .entities()
        .filter(|(_, e)| e.as_model().is_some())
        .map(|(_, e)| e.transform.matrix())
}

/// A GL program's fixed-function state, as the driver reports it after a
/// frame: what the same-work test compares between farol and a bare program
/// (pixels alone cannot show blending or binding differences on an opaque,
/// untextured model).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GlState {
    /// `GL_BLEND` enabled.
    pub blend: bool,
    /// Source and destination factors, colour then alpha.
    pub blend_func: [i32; 4],
    /// `GL_CULL_FACE` enabled, the face culled, the front face.
    pub cull: (bool, i32, i32),
    /// `GL_DEPTH_TEST` enabled, the depth function, depth writes.
    pub depth: (bool, i32, bool),
    /// The 2D texture bound on unit 0 (0: none).
    pub texture_unit_0: i32,
    /// `GL_SCISSOR_TEST` enabled.
    pub scissor: bool,
}

impl GlState {
    /// Queries the current context.
    pub fn query(gl: &glow::Context) -> Self {
        // SAFETY: plain queries on the current context.
        unsafe {
            let int = |p| gl.get_parameter_i32(p);
            gl.active_texture(glow::TEXTURE0);
            Self {
                blend: gl.is_enabled(glow::BLEND),
                blend_func: [
                    int(glow::BLEND_SRC_RGB),
                    int(glow::BLEND_DST_RGB),
                    int(glow::BLEND_SRC_ALPHA),
                    int(glow::BLEND_DST_ALPHA),
                ],
                cull: (
                    gl.is_enabled(glow::CULL_FACE),
                    int(glow::CULL_FACE_MODE),
                    int(glow::FRONT_FACE),
                ),
                depth: (
                    gl.is_enabled(glow::DEPTH_TEST),
                    int(glow::DEPTH_FUNC),
                    int(glow::DEPTH_WRITEMASK) != 0,
                ),
                texture_unit_0: int(glow::TEXTURE_BINDING_2D),
                scissor: gl.is_enabled(glow::SCISSOR_TEST),
            }
        }
    }
}

/// The bare OpenGL program.
pub struct BareGl {
    gl: Arc<glow::Context>,
    ctx: farol_gl::HeadlessGl,
    program: glow::Program,
    vao: glow::VertexArray,
    count: i32,
    fbo: farol_gl::OffscreenTarget,
    mesh: HandMesh,
    frame: HandFrame,
    /// mvp, modelView, normalMatrix, ambient, numLights, materialColor,
    /// shininess, useTexture, texSampler, then per light vector, color,
    /// linearAtt, cosOuter, cosInner.
    loc: Vec<Option<glow::UniformLocation>>,
}

/// The uniforms the bare GL programs look up, in their locations' order
/// (the lights' follow).
pub(crate) const GL_NAMES: [&str; 9] = [
    "mvp",
    "modelView",
    "normalMatrix",
    "ambient",
    "numLights",
    "materialColor",
    "shininess",
    "useTexture",
    "texSampler",
];

impl BareGl {
    /// Compiles the lighting shader and uploads the world's first mesh by hand.
    pub fn new(world: &World) -> Result<Self> {
        Self::with_sources(
            world,
            &farol_gl::LIGHTING_VERT.text,
            &farol_gl::LIGHTING_FRAG.text,
        )
    }

    /// [`BareGl::new`] with other GLSL sources of the lighting program's
    /// uniforms (a probe's variant of it).
    pub fn with_sources(world: &World, vert: &str, frag: &str) -> Result<Self> {
        let mesh = hand_mesh(world)?;
        let ctx = farol_gl::HeadlessGl::new()?;
        let gl = ctx.gl.clone();
        let fbo = farol_gl::OffscreenTarget::new(gl.clone(), mesh.size.0, mesh.size.1)?;
        // SAFETY: a current context; plain object creation.
        unsafe {
            let compile = |stage, src: &str| -> Result<glow::Shader> {
                let s = gl.create_shader(stage).map_err(|e| anyhow!(e))?;
                // Practice 5's variant of the shipped program, as farol draws
                // an untextured material under the course's lights
                // (farol_core::Builtin::LightingCourse), with the
                // declarations farol generates for it.
                let src = farol_gl::builtin_stage_text(
                    farol_core::Builtin::LightingCourse,
                    stage == glow::VERTEX_SHADER,
                    &farol_gl::ShaderSource::owned("bare", src),
                )?;
                gl.shader_source(s, &src);
                gl.compile_shader(s);
                if !gl.get_shader_compile_status(s) {
                    return Err(anyhow!(gl.get_shader_info_log(s)));
                }
                Ok(s)
            };
            let program = gl.create_program().map_err(|e| anyhow!(e))?;
            gl.attach_shader(program, compile(glow::VERTEX_SHADER, vert)?);
            gl.attach_shader(program, compile(glow::FRAGMENT_SHADER, frag)?);
            for (i, name) in ["vpos", "vtex", "vnormal"].iter().enumerate() {
                gl.bind_attrib_location(program, i as u32, name);
            }
            // No colours: `vcolor` reads the context's generic white.
            gl.bind_attrib_location(program, 6, "vcolor");
            gl.link_program(program);
            if !gl.get_program_link_status(program) {
                return Err(anyhow!(gl.get_program_info_log(program)));
            }
            // Each sampler on its unit, once (the cube samplers must not
            // share unit 0 with the 2D one, or nothing draws).
            gl.use_program(Some(program));
            for s in farol_core::program::LIGHTING.samplers {
                let at = gl.get_uniform_location(program, s.name);
                gl.uniform_1_i32(at.as_ref(), s.unit as i32);
            }
            gl.use_program(None);
            let mut names: Vec<String> = GL_NAMES.iter().map(|s| (*s).to_owned()).collect();
            for i in 0..MAX_LIGHTS {
                for f in ["vector", "color", "linearAtt", "cosOuter", "cosInner"] {
                    names.push(format!("lights[{i}].{f}"));
                }
            }
            let loc = names
                .iter()
                .map(|n| gl.get_uniform_location(program, n))
                .collect();
            let vao = upload_mesh(&gl, &mesh)?;
            Ok(Self {
                count: mesh.indices.len() as i32,
                gl,
                ctx,
                program,
                vao,
                fbo,
                mesh,
                frame: HandFrame::new(MAX_LIGHTS),
                loc,
            })
        }
    }

    /// The GL state after the last frame (see [`GlState`]).
    pub fn state(&self) -> Result<GlState> {
        self.ctx.make_current()?;
        Ok(GlState::query(&self.gl))
    }
}

impl FrameRunner for BareGl {
    fn frame(&mut self, world: &mut World) -> Result<()> {
        self.ctx.make_current()?;
        self.frame.read(world)?;
        let (gl, m, f, l) = (&self.gl, &self.mesh, &self.frame, &self.loc);
        self.fbo.bind();
        // SAFETY: objects of this context; locations of this program.
        unsafe {
            clear_for_models(gl, m.size);
            // The material's alpha blending, as farol (and the course) set it.
            gl.enable(glow::BLEND);
            gl.blend_func(glow::SRC_ALPHA, glow::ONE_MINUS_SRC_ALPHA);
            gl.active_texture(glow::TEXTURE0);
            gl.bind_texture(glow::TEXTURE_2D, None);
            gl.use_program(Some(self.program));
            // What every draw shares, once per frame.
            material_uniforms(gl, l, f, m);
            for (i, (v, c, a)) in f.lights.iter().enumerate() {
                let base = 9 + 5 * i;
                gl.uniform_4_f32(l[base].as_ref(), v.x, v.y, v.z, v.w);
                gl.uniform_3_f32(l[base + 1].as_ref(), c.x, c.y, c.z);
                gl.uniform_1_f32(l[base + 2].as_ref(), *a);
                // The course's light: no cone (spotDirection and range stay 0).
                let none = farol_core::lighting::NO_CONE;
                gl.uniform_1_f32(l[base + 3].as_ref(), none);
                gl.uniform_1_f32(l[base + 4].as_ref(), none);
            }
            // Each model: its three matrices, then the draw.
            draw_models(gl, &l[..3], f, world, self.vao, self.count);
            gl.finish();
        }
        Ok(())
    }

    fn read(&mut self) -> Result<image::RgbaImage> {
        self.ctx.make_current()?;
        Ok(self.fbo.read())
    }
}

/// The bare wgpu program.
pub struct BareWgpu {
    gpu: farol_wgpu::Gpu,
    pipeline: wgpu::RenderPipeline,
    states: farol_wgpu::PipelineStates,
    sampler: wgpu::SamplerDescriptor<'static>,
    uniform_layout: wgpu::BindGroupLayout,
    uniforms: wgpu::Buffer,
    uniform_group: wgpu::BindGroup,
    texture_group: wgpu::BindGroup,
    vertices: wgpu::Buffer,
    /// White colours for `vcolor`.
    colors: wgpu::Buffer,
    /// Zero tangents for `vtangent`.
    tangents: wgpu::Buffer,
    indices: wgpu::Buffer,
    count: u32,
    target: farol_wgpu::OffscreenTarget,
    depth: wgpu::TextureView,
    /// The uniform binding's size (the whole block), and the device's
    /// dynamic-offset alignment.
    block: usize,
    align: usize,
    /// Every draw's uniform block, at `stride` bytes apart.
    bytes: Vec<u8>,
    stride: usize,
    mesh: HandMesh,
    frame: HandFrame,
}

/// The WGSL `Uniforms` struct's byte offsets, written here by hand.
mod offsets {
    pub const MVP: usize = 0;
    pub const MODEL_VIEW: usize = 64;
    pub const NORMAL_MATRIX: usize = 128;
    pub const AMBIENT: usize = 176;
    pub const NUM_LIGHTS: usize = 188;
    pub const MATERIAL_COLOR: usize = 192;
    pub const SHININESS: usize = 208;
    pub const USE_TEXTURE: usize = 212;
    // useNormalTexture, useReflectTexture, useRefractTexture, refractCoef
    // (216..232), eyeToWorld (240..288) and the shadow map's shadowMatrix,
    // shadowLight, shadowBias, shadowSlopeBias, shadowPcf (288..368) and
    // the point light's pointShadowLight, pointShadowNear, pointShadowFar,
    // pointShadowBias (368..384), the light buffer's uniforms (384..492;
    // clusterLights 0), alphaCutoff (492; at 0 it cuts nothing, every alpha
    // being at least 0, and the model is opaque) and normalScale (496)
    // stay zero: Practice 5 reads none.
    pub const LIGHTS: usize = 512;
    pub const LIGHT_STRIDE: usize = 64;
    /// In a light: `cosOuter` and `cosInner` (a light without a cone has
    /// both at `farol_core::lighting::NO_CONE`); `spotDirection` and `range`
    /// stay zero.
    pub const COS_OUTER: usize = 48;
    pub const COS_INNER: usize = 52;
}

fn uniform_group(
    d: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    buffer: &wgpu::Buffer,
) -> wgpu::BindGroup {
    d.create_bind_group(&wgpu::BindGroupDescriptor {
        label: None,
        layout,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                buffer,
                offset: 0,
                size: wgpu::BufferSize::new(farol_core::program::block_layout().size as u64),
            }),
        }],
    })
}

impl BareWgpu {
    /// Builds the pipeline from the lighting WGSL and uploads the mesh by hand.
    pub fn new(world: &World, choice: farol_wgpu::BackendChoice) -> Result<Self> {
        use wgpu::util::DeviceExt;
        let mesh = hand_mesh(world)?;
        let gpu = farol_wgpu::Gpu::headless(choice)?;
        let d = &gpu.device;
        let (_, source) = farol_wgpu::builtin_source(farol_core::Builtin::LightingCourse)?;
        let module = d.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("bare"),
            source: wgpu::ShaderSource::Wgsl(farol_wgpu::with_defines(&source).into()),
        });
        let block = farol_core::program::block_layout().size;
        let uniform_layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: None,
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: true,
                    min_binding_size: wgpu::BufferSize::new(block as u64),
                },
                count: None,
            }],
        });
        // Group 1: a sampler and a texture for each of the program's
        // samplers (2D or cube), at bindings 2·unit and 2·unit + 1.
        let samplers = farol_core::program::LIGHTING.samplers;
        let dimension = |kind| match kind {
            farol_core::SamplerKind::Cube => wgpu::TextureViewDimension::Cube,
            _ => wgpu::TextureViewDimension::D2,
        };
        let entries: Vec<_> = samplers
            .iter()
            .flat_map(|s| {
                [
                    wgpu::BindGroupLayoutEntry {
                        binding: 2 * s.unit,
                        visibility: wgpu::ShaderStages::FRAGMENT,
                        ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                        count: None,
                    },
                    wgpu::BindGroupLayoutEntry {
                        binding: 2 * s.unit + 1,
                        visibility: wgpu::ShaderStages::FRAGMENT,
                        ty: wgpu::BindingType::Texture {
                            sample_type: wgpu::TextureSampleType::Float { filterable: true },
                            view_dimension: dimension(s.kind),
                            multisampled: false,
                        },
                        count: None,
                    },
                ]
            })
            .collect();
        let tbl = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: None,
            entries: &entries,
        });
        let layout = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: None,
            bind_group_layouts: &[Some(&uniform_layout), Some(&tbl)],
            immediate_size: 0,
        });
        // The course's states, written out here: back faces culled, depth
        // tested (less) and written, alpha blending on colour and alpha alike.
        let alpha = wgpu::BlendComponent {
            src_factor: wgpu::BlendFactor::SrcAlpha,
            dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
            operation: wgpu::BlendOperation::Add,
        };
        let states = farol_wgpu::PipelineStates {
            primitive: wgpu::PrimitiveState {
                cull_mode: Some(wgpu::Face::Back),
                ..Default::default()
            },
            depth_stencil: wgpu::DepthStencilState {
                format: wgpu::TextureFormat::Depth32Float,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            },
            blend: Some(wgpu::BlendState {
                color: alpha,
                alpha,
            }),
            write_mask: wgpu::ColorWrites::ALL,
            format: wgpu::TextureFormat::Rgba8Unorm,
        };
        let attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x2, 2 => Float32x3];
        // No colours: white ones, as farol binds for a buffer without.
        let color_attribute = wgpu::vertex_attr_array![6 => Float32x4];
        // No tangents: zeros (unread without a normal map).
        let tangent_attribute = wgpu::vertex_attr_array![3 => Float32x3];
        let pipeline = d.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("bare"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[
                    Some(wgpu::VertexBufferLayout {
                        array_stride: 32,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &attributes,
                    }),
                    Some(wgpu::VertexBufferLayout {
                        array_stride: 16,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &color_attribute,
                    }),
                    Some(wgpu::VertexBufferLayout {
                        array_stride: 12,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &tangent_attribute,
                    }),
                ],
            },
            primitive: states.primitive,
            depth_stencil: Some(states.depth_stencil.clone()),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: states.format,
                    blend: states.blend,
                    write_mask: states.write_mask,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        let align = d.limits().min_uniform_buffer_offset_alignment as usize;
        let stride = block.div_ceil(align) * align;
        let uniforms = d.create_buffer(&wgpu::BufferDescriptor {
            label: None,
            size: stride as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        // White, one texel a layer: a 2D texture (1 layer) and a cube (6).
        let white = |layers: u32| {
            d.create_texture_with_data(
                &gpu.queue,
                &wgpu::TextureDescriptor {
                    label: None,
                    size: wgpu::Extent3d {
                        width: 1,
                        height: 1,
                        depth_or_array_layers: layers,
                    },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format: wgpu::TextureFormat::Rgba8Unorm,
                    usage: wgpu::TextureUsages::TEXTURE_BINDING,
                    view_formats: &[],
                },
                Default::default(),
                &vec![255; 4 * layers as usize],
            )
        };
        // The course's texture state, as farol sets it: linear, mipmapped, repeat.
        let sampler_desc = wgpu::SamplerDescriptor {
            label: Some("farol linear repeat"),
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::Repeat,
            address_mode_w: wgpu::AddressMode::Repeat,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        };
        let sampler = d.create_sampler(&sampler_desc);
        let view = white(1).create_view(&Default::default());
        let white_cube = white(6).create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::Cube),
            ..Default::default()
        });
        let uniform_group = uniform_group(d, &uniform_layout, &uniforms);
        let bound: Vec<_> = samplers
            .iter()
            .flat_map(|s| {
                let view = if s.kind == farol_core::SamplerKind::Cube {
                    &white_cube
                } else {
                    &view
                };
                [
                    wgpu::BindGroupEntry {
                        binding: 2 * s.unit,
                        resource: wgpu::BindingResource::Sampler(&sampler),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2 * s.unit + 1,
                        resource: wgpu::BindingResource::TextureView(view),
                    },
                ]
            })
            .collect();
        let texture_group = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &tbl,
            entries: &bound,
        });
        let vertices = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: None,
            contents: bytemuck::cast_slice(&mesh.vertices),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let white = vec![[1.0f32; 4]; mesh.vertices.len()];
        let colors = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: None,
            contents: bytemuck::cast_slice(&white),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let tangents = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: None,
            contents: bytemuck::cast_slice(&vec![[0.0f32; 3]; mesh.vertices.len()]),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let indices = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: None,
            contents: bytemuck::cast_slice(&mesh.indices),
            usage: wgpu::BufferUsages::INDEX,
        });
        let target = farol_wgpu::OffscreenTarget::new(&gpu, mesh.size.0, mesh.size.1);
        let depth = d
            .create_texture(&wgpu::TextureDescriptor {
                label: None,
                size: wgpu::Extent3d {
                    width: mesh.size.0,
                    height: mesh.size.1,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Depth32Float,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            })
            .create_view(&Default::default());
        let count = mesh.indices.len() as u32;
        Ok(Self {
            count,
            bytes: Vec::new(),
            stride,
            block,
            align,
            states,
            sampler: sampler_desc,
            uniform_layout,
            uniform_group,
            texture_group,
            gpu,
            pipeline,
            uniforms,
            vertices,
            colors,
            tangents,
            indices,
            target,
            depth,
            mesh,
            frame: HandFrame::new(MAX_LIGHTS),
        })
    }

    /// The fixed-function states its one pipeline was made with.
    pub fn pipeline_states(&self) -> &farol_wgpu::PipelineStates {
        &self.states
    }

    /// The descriptor of its sampler.
    pub fn sampler_descriptor(&self) -> &wgpu::SamplerDescriptor<'static> {
        &self.sampler
    }

    /// Every model's uniform block, written by hand at the WGSL struct's byte
    /// offsets; returns how many draws there are. Allocates only when the
    /// model count grows.
    fn write_uniforms(&mut self, world: &World) -> usize {
        // As farol-wgpu does: each draw's block up to its last light, the
        // binding's tail reading the next draw's bytes unread.
        self.stride = (offsets::LIGHTS + offsets::LIGHT_STRIDE * self.frame.lights.len())
            .div_ceil(self.align)
            * self.align;
        let (m, f, stride) = (&self.mesh, &self.frame, self.stride);
        let draws = models(world).count();
        let need = (draws.max(1) - 1) * stride + self.block.max(stride);
        if self.bytes.len() < need {
            self.bytes.resize(need, 0);
        }
        let b = &mut self.bytes;
        fn put(b: &mut [u8], at: usize, values: &[f32]) {
            b[at..at + 4 * values.len()].copy_from_slice(bytemuck::cast_slice(values));
        }
        // The part every draw shares, in the first block; the others copy it.
        put(b, offsets::AMBIENT, &f.ambient.to_array());
        put(b, offsets::MATERIAL_COLOR, &m.color.to_array());
        put(b, offsets::SHININESS, &[m.shininess]);
        for (i, (v, c, a)) in f.lights.iter().enumerate() {
            let at = offsets::LIGHTS + offsets::LIGHT_STRIDE * i;
            put(b, at, &v.to_array());
            put(b, at + 16, &c.to_array());
            put(b, at + 28, &[*a]);
            put(b, at + offsets::COS_OUTER, &[farol_core::lighting::NO_CONE]);
            put(b, at + offsets::COS_INNER, &[farol_core::lighting::NO_CONE]);
        }
        b[offsets::NUM_LIGHTS..offsets::NUM_LIGHTS + 4]
            .copy_from_slice(&(f.lights.len() as i32).to_le_bytes());
        b[offsets::USE_TEXTURE..offsets::USE_TEXTURE + 4].copy_from_slice(&0i32.to_le_bytes());
        for i in 1..draws {
            b.copy_within(0..stride, i * stride);
        }
        for (i, model) in models(world).enumerate() {
            let model_view = f.view * model;
            let mvp = f.projection * model_view;
            let normal = Mat3::from_mat4(model_view).inverse().transpose();
            let at = i * stride;
            put(b, at + offsets::MVP, &mvp.to_cols_array());
            put(b, at + offsets::MODEL_VIEW, &model_view.to_cols_array());
            for c in 0..3 {
                put(
                    b,
                    at + offsets::NORMAL_MATRIX + 16 * c,
                    &normal.col(c).to_array(),
                );
            }
        }
        draws
    }
}

impl FrameRunner for BareWgpu {
    fn frame(&mut self, world: &mut World) -> Result<()> {
        self.frame.read(world)?;
        let draws = self.write_uniforms(world);
        let gpu = &self.gpu;
        let bytes = &self.bytes[..(draws.max(1) - 1) * self.stride + self.block.max(self.stride)];
        if bytes.len() as u64 > self.uniforms.size() {
            self.uniforms = gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: None,
                size: bytes.len().next_power_of_two() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            self.uniform_group = uniform_group(&gpu.device, &self.uniform_layout, &self.uniforms);
        }
        if !bytes.is_empty() {
            gpu.queue.write_buffer(&self.uniforms, 0, bytes);
        }
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        {
            let (color, _) = self.target.views();
            let mut rp = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: None,
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: color,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.depth,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            rp.set_viewport(
                0.0,
                0.0,
                self.mesh.size.0 as f32,
                self.mesh.size.1 as f32,
                0.0,
                1.0,
            );
            rp.set_pipeline(&self.pipeline);
            rp.set_bind_group(1, &self.texture_group, &[]);
            rp.set_vertex_buffer(0, self.vertices.slice(..));
            rp.set_vertex_buffer(1, self.colors.slice(..));
            rp.set_vertex_buffer(2, self.tangents.slice(..));
            rp.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
            for i in 0..draws {
                rp.set_bind_group(0, &self.uniform_group, &[(i * self.stride) as u32]);
                rp.draw_indexed(0..self.count, 0, 0..1);
            }
        }
        gpu.queue.submit([encoder.finish()]);
        gpu.device.poll(wgpu::PollType::wait_indefinitely())?;
        Ok(())
    }

    fn read(&mut self) -> Result<image::RgbaImage> {
        Ok(self.target.read(&self.gpu)?)
    }
}
