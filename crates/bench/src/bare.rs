//! Bare programs: the Practice-5 frame drawn without farol's engine — the same
//! mesh uploaded by hand, the same shader source, every uniform computed with
//! glam and written by hand each frame. The baseline of the overhead ratio.

use std::rc::Rc;

use anyhow::{Context, Result, anyhow};
use farol_core::glam::{Mat3, Mat4, Vec3, Vec4};
use farol_core::{LightKind, Vertex, World};
use glow::HasContext;

use crate::{FrameBackend, FrameRunner};

/// The bare program for `backend`, drawing `world`'s first model.
pub fn for_backend(backend: FrameBackend, world: &World) -> Result<Box<dyn FrameRunner>> {
    Ok(match backend {
        FrameBackend::Gl => Box::new(BareGl::new(world)?),
        FrameBackend::WgpuVulkan | FrameBackend::WgpuGl => {
            Box::new(BareWgpu::new(world, backend.wgpu_choice())?)
        }
    })
}

/// Everything the shader needs, computed once from the world by plain glam.
struct HandUniforms {
    mvp: Mat4,
    model_view: Mat4,
    normal: Mat3,
    ambient: Vec3,
    color: Vec4,
    shininess: f32,
    lights: Vec<(Vec4, Vec3, f32)>,
    vertices: Vec<Vertex>,
    indices: Vec<u32>,
    size: (u32, u32),
}

fn hand_uniforms(world: &World) -> Result<HandUniforms> {
    let cam_entity = world
        .get(*world.cameras().first().context("no camera")?)
        .context("no camera")?;
    let cam = cam_entity.as_camera().context("no camera")?;
    let view = cam_entity.transform.matrix().inverse();
    let projection = cam.projection_matrix();
    let (_, model) = world
        .entities()
        .find(|(_, e)| e.as_model().is_some())
        .context("no model")?;
    let part = &model.as_model().context("no model")?.mesh.parts[0];
    let model_view = view * model.transform.matrix();
    let lights = world
        .lights()
        .iter()
        .filter_map(|&id| world.get(id))
        .filter_map(|e| e.as_light().map(|l| (l, e.transform.position)))
        .map(|(l, p)| {
            let v = match l.kind {
                LightKind::Directional => (view * l.direction.extend(0.0)).truncate().extend(0.0),
                LightKind::Point => (view * p.extend(1.0)).truncate().extend(1.0),
            };
            (v, l.color, l.linear_attenuation)
        })
        .collect();
    Ok(HandUniforms {
        mvp: projection * model_view,
        model_view,
        normal: Mat3::from_mat4(model_view).inverse().transpose(),
        ambient: world.ambient(),
        color: part.material.color(),
        shininess: f32::from(part.material.shininess()),
        lights,
        vertices: part.buffer.vertices().to_vec(),
        indices: part.buffer.indices().to_vec(),
        size: (cam.viewport.width, cam.viewport.height),
    })
}

/// The bare OpenGL program.
pub struct BareGl {
    gl: Rc<glow::Context>,
    ctx: farol_gl::HeadlessGl,
    program: glow::Program,
    vao: glow::VertexArray,
    count: i32,
    fbo: farol_gl::OffscreenTarget,
    u: HandUniforms,
    loc: Vec<Option<glow::UniformLocation>>,
}

const GL_NAMES: [&str; 9] = [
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
        let u = hand_uniforms(world)?;
        let ctx = farol_gl::HeadlessGl::new()?;
        let gl = ctx.gl.clone();
        let fbo = farol_gl::OffscreenTarget::new(gl.clone(), u.size.0, u.size.1)?;
        // SAFETY: a current context; plain object creation.
        unsafe {
            let compile = |stage, src: &str| -> Result<glow::Shader> {
                let s = gl.create_shader(stage).map_err(|e| anyhow!(e))?;
                gl.shader_source(s, &farol_gl::with_defines(src));
                gl.compile_shader(s);
                if !gl.get_shader_compile_status(s) {
                    return Err(anyhow!(gl.get_shader_info_log(s)));
                }
                Ok(s)
            };
            let program = gl.create_program().map_err(|e| anyhow!(e))?;
            gl.attach_shader(
                program,
                compile(glow::VERTEX_SHADER, farol_gl::LIGHTING_VERT.text)?,
            );
            gl.attach_shader(
                program,
                compile(glow::FRAGMENT_SHADER, farol_gl::LIGHTING_FRAG.text)?,
            );
            for (i, name) in ["vpos", "vtex", "vnormal"].iter().enumerate() {
                gl.bind_attrib_location(program, i as u32, name);
            }
            gl.link_program(program);
            if !gl.get_program_link_status(program) {
                return Err(anyhow!(gl.get_program_info_log(program)));
            }
            let mut names: Vec<String> = GL_NAMES.iter().map(|s| (*s).to_owned()).collect();
            for i in 0..u.lights.len() {
                for f in ["vector", "color", "linearAtt"] {
                    names.push(format!("lights[{i}].{f}"));
                }
            }
            let loc = names
                .iter()
                .map(|n| gl.get_uniform_location(program, n))
                .collect();
            let vao = gl.create_vertex_array().map_err(|e| anyhow!(e))?;
            gl.bind_vertex_array(Some(vao));
            let vbo = gl.create_buffer().map_err(|e| anyhow!(e))?;
            gl.bind_buffer(glow::ARRAY_BUFFER, Some(vbo));
            gl.buffer_data_u8_slice(
                glow::ARRAY_BUFFER,
                bytemuck::cast_slice(&u.vertices),
                glow::STATIC_DRAW,
            );
            let ibo = gl.create_buffer().map_err(|e| anyhow!(e))?;
            gl.bind_buffer(glow::ELEMENT_ARRAY_BUFFER, Some(ibo));
            gl.buffer_data_u8_slice(
                glow::ELEMENT_ARRAY_BUFFER,
                bytemuck::cast_slice(&u.indices),
                glow::STATIC_DRAW,
            );
            for (i, (n, off)) in [(3, 0), (2, 12), (3, 20)].into_iter().enumerate() {
                gl.enable_vertex_attrib_array(i as u32);
                gl.vertex_attrib_pointer_f32(i as u32, n, glow::FLOAT, false, 32, off);
            }
            gl.bind_vertex_array(None);
            Ok(Self {
                count: u.indices.len() as i32,
                gl,
                ctx,
                program,
                vao,
                fbo,
                u,
                loc,
            })
        }
    }
}

impl FrameRunner for BareGl {
    fn frame(&mut self, _world: &mut World) -> Result<()> {
        self.ctx.make_current()?;
        let (gl, u, l) = (&self.gl, &self.u, &self.loc);
        self.fbo.bind();
        // SAFETY: objects of this context; locations of this program.
        unsafe {
            gl.viewport(0, 0, u.size.0 as i32, u.size.1 as i32);
            gl.clear_color(0.0, 0.0, 0.0, 1.0);
            gl.clear(glow::COLOR_BUFFER_BIT | glow::DEPTH_BUFFER_BIT);
            gl.enable(glow::DEPTH_TEST);
            gl.enable(glow::CULL_FACE);
            // The material's alpha blending, as farol (and the course) set it.
            gl.enable(glow::BLEND);
            gl.blend_func(glow::SRC_ALPHA, glow::ONE_MINUS_SRC_ALPHA);
            gl.use_program(Some(self.program));
            gl.uniform_matrix_4_f32_slice(l[0].as_ref(), false, &u.mvp.to_cols_array());
            gl.uniform_matrix_4_f32_slice(l[1].as_ref(), false, &u.model_view.to_cols_array());
            gl.uniform_matrix_3_f32_slice(l[2].as_ref(), false, &u.normal.to_cols_array());
            gl.uniform_3_f32(l[3].as_ref(), u.ambient.x, u.ambient.y, u.ambient.z);
            gl.uniform_1_i32(l[4].as_ref(), u.lights.len() as i32);
            gl.uniform_4_f32(l[5].as_ref(), u.color.x, u.color.y, u.color.z, u.color.w);
            gl.uniform_1_f32(l[6].as_ref(), u.shininess);
            gl.uniform_1_i32(l[7].as_ref(), 0);
            gl.uniform_1_i32(l[8].as_ref(), 0);
            for (i, (v, c, a)) in u.lights.iter().enumerate() {
                let base = 9 + 3 * i;
                gl.uniform_4_f32(l[base].as_ref(), v.x, v.y, v.z, v.w);
                gl.uniform_3_f32(l[base + 1].as_ref(), c.x, c.y, c.z);
                gl.uniform_1_f32(l[base + 2].as_ref(), *a);
            }
            gl.bind_vertex_array(Some(self.vao));
            gl.draw_elements(glow::TRIANGLES, self.count, glow::UNSIGNED_INT, 0);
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
    uniforms: wgpu::Buffer,
    groups: [wgpu::BindGroup; 2],
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    count: u32,
    target: farol_wgpu::OffscreenTarget,
    depth: wgpu::TextureView,
    bytes: Vec<u8>,
    u: HandUniforms,
}

impl BareWgpu {
    /// Builds the pipeline from the lighting WGSL and uploads the mesh by hand.
    pub fn new(world: &World, choice: farol_wgpu::BackendChoice) -> Result<Self> {
        use wgpu::util::DeviceExt;
        let u = hand_uniforms(world)?;
        let gpu = farol_wgpu::Gpu::headless(choice)?;
        let d = &gpu.device;
        let module = d.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("bare"),
            source: wgpu::ShaderSource::Wgsl(
                farol_wgpu::with_defines(farol_wgpu::LIGHTING_WGSL).into(),
            ),
        });
        let ubl = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: None,
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let tbl = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: None,
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
            ],
        });
        let layout = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: None,
            bind_group_layouts: &[Some(&ubl), Some(&tbl)],
            immediate_size: 0,
        });
        let attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x2, 2 => Float32x3];
        let pipeline = d.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("bare"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: 32,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &attributes,
                })],
            },
            primitive: wgpu::PrimitiveState {
                cull_mode: Some(wgpu::Face::Back),
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: wgpu::TextureFormat::Depth32Float,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: wgpu::TextureFormat::Rgba8Unorm,
                    blend: Some(wgpu::BlendState::ALPHA_BLENDING),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        let size = farol_core::uniforms::block_layout().size;
        let uniforms = d.create_buffer(&wgpu::BufferDescriptor {
            label: None,
            size: size as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let white = d.create_texture_with_data(
            &gpu.queue,
            &wgpu::TextureDescriptor {
                label: None,
                size: wgpu::Extent3d {
                    width: 1,
                    height: 1,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Rgba8Unorm,
                usage: wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            },
            Default::default(),
            &[255; 4],
        );
        // The course's texture state, as farol sets it: linear, mipmapped, repeat.
        let sampler = d.create_sampler(&wgpu::SamplerDescriptor {
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::Repeat,
            address_mode_w: wgpu::AddressMode::Repeat,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        });
        let view = white.create_view(&Default::default());
        let groups = [
            d.create_bind_group(&wgpu::BindGroupDescriptor {
                label: None,
                layout: &ubl,
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: uniforms.as_entire_binding(),
                }],
            }),
            d.create_bind_group(&wgpu::BindGroupDescriptor {
                label: None,
                layout: &tbl,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: wgpu::BindingResource::Sampler(&sampler),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: wgpu::BindingResource::TextureView(&view),
                    },
                ],
            }),
        ];
        let vertices = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: None,
            contents: bytemuck::cast_slice(&u.vertices),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let indices = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: None,
            contents: bytemuck::cast_slice(&u.indices),
            usage: wgpu::BufferUsages::INDEX,
        });
        let target = farol_wgpu::OffscreenTarget::new(&gpu, u.size.0, u.size.1);
        let depth = d
            .create_texture(&wgpu::TextureDescriptor {
                label: None,
                size: wgpu::Extent3d {
                    width: u.size.0,
                    height: u.size.1,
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
        Ok(Self {
            count: u.indices.len() as u32,
            bytes: vec![0; size],
            gpu,
            pipeline,
            uniforms,
            groups,
            vertices,
            indices,
            target,
            depth,
            u,
        })
    }

    /// The uniform block, written by hand at the WGSL struct's byte offsets.
    fn write_uniforms(&mut self) {
        let u = &self.u;
        let b = &mut self.bytes;
        let mut put = |offset: usize, values: &[f32]| {
            b[offset..offset + 4 * values.len()].copy_from_slice(bytemuck::cast_slice(values));
        };
        put(0, &u.mvp.to_cols_array());
        put(64, &u.model_view.to_cols_array());
        for c in 0..3 {
            put(128 + 16 * c, &u.normal.col(c).to_array());
        }
        put(176, &u.ambient.to_array());
        put(192, &u.color.to_array());
        put(208, &[u.shininess]);
        for (i, (v, c, a)) in u.lights.iter().enumerate() {
            put(224 + 32 * i, &v.to_array());
            put(224 + 32 * i + 16, &c.to_array());
            put(224 + 32 * i + 28, &[*a]);
        }
        b[188..192].copy_from_slice(&(u.lights.len() as i32).to_le_bytes());
        b[212..216].copy_from_slice(&0i32.to_le_bytes());
    }
}

impl FrameRunner for BareWgpu {
    fn frame(&mut self, _world: &mut World) -> Result<()> {
        self.write_uniforms();
        let gpu = &self.gpu;
        gpu.queue.write_buffer(&self.uniforms, 0, &self.bytes);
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
            rp.set_pipeline(&self.pipeline);
            rp.set_bind_group(0, &self.groups[0], &[]);
            rp.set_bind_group(1, &self.groups[1], &[]);
            rp.set_vertex_buffer(0, self.vertices.slice(..));
            rp.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
            rp.draw_indexed(0..self.count, 0, 0..1);
        }
        gpu.queue.submit([encoder.finish()]);
        gpu.device.poll(wgpu::PollType::wait_indefinitely())?;
        Ok(())
    }

    fn read(&mut self) -> Result<image::RgbaImage> {
        Ok(self.target.read(&self.gpu)?)
    }
}
