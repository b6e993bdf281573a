//! A WGSL program checked against its interface, and its pipelines.

use std::collections::HashMap;

use farol_gpu::{
    Blend, Cull, DepthTest, DrawParameters, MAX_TEXTURES, ProgramInterface, SamplerDecl,
    SamplerKind, VertexStream,
};

use crate::device::Gpu;
use crate::error::WgpuError;
use crate::layout::check_interface;
use crate::target::DEPTH_FORMAT;

/// The bind group layouts every program shares: group 0 the uniform block
/// (dynamic offset), group 1 the colour texture and its sampler (for the
/// programs that sample one).
#[derive(Debug)]
pub(crate) struct BindLayouts {
    pub uniforms: wgpu::BindGroupLayout,
    pub texture: wgpu::BindGroupLayout,
    /// Groups 0 and 1.
    pub textured: wgpu::PipelineLayout,
    /// Group 1 as a cube map and its sampler.
    pub cube: wgpu::BindGroupLayout,
    /// Groups 0 and 1 (a cube map).
    pub cubed: wgpu::PipelineLayout,
    /// Group 1 as a depth texture and its (non-filtering) sampler.
    pub depth: wgpu::BindGroupLayout,
    /// Groups 0 and 1 (a depth texture).
    pub depthed: wgpu::PipelineLayout,
    /// Group 0 only.
    pub untextured: wgpu::PipelineLayout,
}

impl BindLayouts {
    /// Group 0: the uniform block at a dynamic offset. (Equal descriptors
    /// make compatible layouts, so every program's pipeline takes the
    /// renderer's group 0.)
    pub fn uniforms_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
        device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("farol uniforms"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: true,
                    // Each program's block is its own size; the binding is
                    // as large as the largest.
                    min_binding_size: None,
                },
                count: None,
            }],
        })
    }

    /// Group 2 of the clustered variants: the light buffer and the cluster
    /// buffer, read-only storage (`farol_gpu::clusters`).
    pub fn light_buffers_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
        let entry = |binding| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only: true },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("farol light buffers"),
            entries: &[entry(0), entry(1)],
        })
    }

    /// Whether `device` can bind the light buffers (two storage buffers in
    /// the fragment stage).
    pub fn has_light_buffers(device: &wgpu::Device) -> bool {
        device.limits().max_storage_buffers_per_shader_stage >= 2
    }

    pub fn new(device: &wgpu::Device) -> Self {
        let uniforms = Self::uniforms_layout(device);
        let sampled = |label, view_dimension| {
            device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some(label),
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
                            view_dimension,
                            multisampled: false,
                        },
                        count: None,
                    },
                ],
            })
        };
        let texture = sampled("farol texture", wgpu::TextureViewDimension::D2);
        let depth = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("farol depth texture"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::NonFiltering),
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    // Read as unfilterable floats (`texture_2d<f32>`, `.r`
                    // the depth): wgpu's GL backend cannot sample a
                    // `texture_depth_2d` without a comparison.
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: false },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
            ],
        });
        let depthed = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("farol depth-sampling"),
            bind_group_layouts: &[Some(&uniforms), Some(&depth)],
            immediate_size: 0,
        });
        let cube = sampled("farol cube map", wgpu::TextureViewDimension::Cube);
        let cubed = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("farol cube-mapped"),
            bind_group_layouts: &[Some(&uniforms), Some(&cube)],
            immediate_size: 0,
        });
        let textured = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("farol textured"),
            bind_group_layouts: &[Some(&uniforms), Some(&texture)],
            immediate_size: 0,
        });
        let untextured = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("farol untextured"),
            bind_group_layouts: &[Some(&uniforms)],
            immediate_size: 0,
        });
        Self {
            uniforms,
            texture,
            textured,
            cube,
            cubed,
            depth,
            depthed,
            untextured,
        }
    }
}

/// What a pipeline fixes: a draw's fixed-function states (its viewport and
/// scissor are set per draw), the target's colour format, and whether the
/// target is a texture (drawn flipped: see `flip_y` in the shaders).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) struct PipelineKey {
    pub depth_test: DepthTest,
    pub depth_write: bool,
    pub cull: Cull,
    pub blend: Blend,
    pub color_write: bool,
    pub format: wgpu::TextureFormat,
    pub flip_y: bool,
    /// Whether the target has a colour attachment (a depth-only target:
    /// the pipeline has no fragment stage).
    pub color: bool,
}

impl PipelineKey {
    pub fn new(p: &DrawParameters, format: wgpu::TextureFormat, flip_y: bool, color: bool) -> Self {
        Self {
            color,
            depth_test: p.depth_test,
            depth_write: p.depth_write,
            cull: p.cull,
            blend: p.blend,
            color_write: p.color_write,
            format,
            flip_y,
        }
    }
}

/// The fixed-function state of one pipeline, as given to wgpu: what a
/// material's render states became (and what tests compare with a bare
/// program's).
#[derive(Debug, Clone, PartialEq)]
pub struct PipelineStates {
    /// Topology, winding and culling.
    pub primitive: wgpu::PrimitiveState,
    /// Depth test, depth writes.
    pub depth_stencil: wgpu::DepthStencilState,
    /// The colour target's blending (`None`: opaque).
    pub blend: Option<wgpu::BlendState>,
    /// Which channels are written.
    pub write_mask: wgpu::ColorWrites,
    /// The colour target's format.
    pub format: wgpu::TextureFormat,
}

impl PipelineStates {
    fn of(key: PipelineKey) -> Self {
        // Drawn flipped into a texture, counter-clockwise faces turn clockwise.
        let front_face = if key.flip_y {
            wgpu::FrontFace::Cw
        } else {
            wgpu::FrontFace::Ccw
        };
        Self {
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleList,
                front_face,
                cull_mode: match key.cull {
                    Cull::None => None,
                    Cull::Back => Some(wgpu::Face::Back),
                    Cull::Front => Some(wgpu::Face::Front),
                },
                ..Default::default()
            },
            depth_stencil: wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(key.depth_write),
                depth_compare: Some(match key.depth_test {
                    DepthTest::Always => wgpu::CompareFunction::Always,
                    DepthTest::Less => wgpu::CompareFunction::Less,
                    DepthTest::LessEqual => wgpu::CompareFunction::LessEqual,
                    DepthTest::Equal => wgpu::CompareFunction::Equal,
                    DepthTest::Greater => wgpu::CompareFunction::Greater,
                }),
                stencil: Default::default(),
                bias: Default::default(),
            },
            blend: blend_state(key.blend),
            write_mask: if key.color_write {
                wgpu::ColorWrites::ALL
            } else {
                wgpu::ColorWrites::empty()
            },
            format: key.format,
        }
    }
}

/// A WGSL program (entry points `vs_main`, `fs_main`) checked against its
/// [`ProgramInterface`], with its pipelines per set of render states.
#[derive(Debug)]
pub struct WgpuProgram {
    file: String,
    interface: &'static ProgramInterface,
    /// The group-1 layout of its samplers and its pipeline layout, when it
    /// has several (or one not on unit 0).
    composite: Option<(wgpu::BindGroupLayout, wgpu::PipelineLayout)>,
    module: wgpu::ShaderModule,
    /// Whether it declares `override flip_y` (then it draws right way up
    /// into render targets).
    flips: bool,
    pipelines: HashMap<PipelineKey, (wgpu::RenderPipeline, PipelineStates)>,
    /// How many pipelines it has created.
    created: u64,
    /// The pipeline last asked for.
    last: Option<(PipelineKey, wgpu::RenderPipeline)>,
    /// Whether it reads the tangent and the skin streams.
    streams: [bool; 3],
    /// Whether it reads the light buffers at group 2 (a clustered variant).
    light_buffers: bool,
}

fn blend_state(blend: Blend) -> Option<wgpu::BlendState> {
    // The same factors for colour and alpha, as the GL backend's glBlendFunc.
    let component = |src, dst| wgpu::BlendComponent {
        src_factor: src,
        dst_factor: dst,
        operation: wgpu::BlendOperation::Add,
    };
    let c = match blend {
        Blend::Opaque => return None,
        Blend::Alpha => component(
            wgpu::BlendFactor::SrcAlpha,
            wgpu::BlendFactor::OneMinusSrcAlpha,
        ),
        Blend::Add => component(wgpu::BlendFactor::SrcAlpha, wgpu::BlendFactor::One),
        Blend::Multiply => component(wgpu::BlendFactor::Zero, wgpu::BlendFactor::Src),
    };
    Some(wgpu::BlendState { color: c, alpha: c })
}

impl WgpuProgram {
    /// Checks `source` against `interface` (naga), then compiles it; errors
    /// name `file` and, for the interface, the member. farol-wgpu binds one
    /// texture group: shared by every program whose one sampler is on unit
    /// 0, of the program's own for any other set of samplers (units 0 to
    /// `MAX_TEXTURES − 1`).
    pub fn new(
        gpu: &Gpu,
        interface: &'static ProgramInterface,
        file: &str,
        source: &str,
    ) -> Result<Self, WgpuError> {
        Self::on_device(&gpu.device, interface, file, source)
    }

    /// [`WgpuProgram::new`] on `device`.
    pub(crate) fn on_device(
        device: &wgpu::Device,
        interface: &'static ProgramInterface,
        file: &str,
        source: &str,
    ) -> Result<Self, WgpuError> {
        let checked = check_interface(interface, file, source)?;
        let light_buffers = checked
            .global_variables
            .iter()
            .any(|(_, v)| matches!(v.space, naga::AddressSpace::Storage { .. }));
        if light_buffers && !BindLayouts::has_light_buffers(device) {
            return Err(WgpuError::Layout {
                file: file.into(),
                member: farol_gpu::program::LIGHT_BUFFER.into(),
                problem: "needs two storage buffers in the fragment stage, which this device lacks"
                    .into(),
            });
        }
        // One sampler on unit 0 binds a group shared by every such program;
        // any other set of samplers, a group layout of the program's own.
        let composite = match interface.samplers {
            [] if !light_buffers => None,
            [s] if s.unit == 0 && !light_buffers => None,
            samplers => {
                if let Some(s) = samplers.iter().find(|s| s.unit as usize >= MAX_TEXTURES) {
                    return Err(WgpuError::Layout {
                        file: file.into(),
                        member: s.name.into(),
                        problem: format!(
                            "is on unit {}: a draw binds units 0 to {}",
                            s.unit,
                            MAX_TEXTURES - 1
                        ),
                    });
                }
                Some(composite_layout(device, file, samplers, light_buffers))
            }
        };
        let flips = checked
            .overrides
            .iter()
            .any(|(_, o)| o.name.as_deref() == Some("flip_y"));
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(file),
            source: wgpu::ShaderSource::Wgsl(crate::with_defines(source).into()),
        });
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(WgpuError::Shader {
                file: file.into(),
                message: e.to_string(),
            });
        }
        Ok(Self {
            file: file.into(),
            interface,
            composite,
            module,
            flips,
            pipelines: HashMap::new(),
            created: 0,
            last: None,
            streams: [
                VertexStream::Tangent,
                VertexStream::Skin,
                VertexStream::Color,
            ]
            .map(|s| interface.reads(s)),
            light_buffers,
        })
    }

    /// Whether it reads the light buffers (group 2).
    pub(crate) fn reads_light_buffers(&self) -> bool {
        self.light_buffers
    }

    /// Another program on the same checked and compiled module, with no
    /// pipelines yet: a built-in whose variant resolves to the text of
    /// another (a clustered one on a device without storage buffers) shares
    /// its module.
    pub(crate) fn sharing_module(&self) -> Self {
        Self {
            file: self.file.clone(),
            interface: self.interface,
            composite: self.composite.clone(),
            module: self.module.clone(),
            flips: self.flips,
            pipelines: HashMap::new(),
            created: 0,
            last: None,
            streams: self.streams,
            light_buffers: self.light_buffers,
        }
    }

    /// The interface it implements.
    pub fn interface(&self) -> &'static ProgramInterface {
        self.interface
    }

    /// Whether it reads the tangent stream (`[0]`), the skin stream (`[1]`)
    /// and the colour stream (`[2]`).
    pub(crate) fn extra_streams(&self) -> [bool; 3] {
        self.streams
    }

    /// Its own group-1 layout, when it has several samplers.
    pub(crate) fn composite_layout(&self) -> Option<&wgpu::BindGroupLayout> {
        self.composite.as_ref().map(|(l, _)| l)
    }

    /// The kind of its one sampler, if it has one.
    pub(crate) fn sampler_kind(&self) -> Option<farol_gpu::SamplerKind> {
        self.interface.samplers.first().map(|s| s.kind)
    }

    /// The pipeline for a set of render states, made on first use.
    pub(crate) fn pipeline(
        &mut self,
        device: &wgpu::Device,
        layouts: &BindLayouts,
        key: PipelineKey,
    ) -> wgpu::RenderPipeline {
        // Nearly every draw uses the states of the draw before: no hashing then.
        if let Some((last, p)) = &self.last
            && *last == key
        {
            return p.clone();
        }
        if let Some((p, _)) = self.pipelines.get(&key) {
            self.last = Some((key, p.clone()));
            return p.clone();
        }
        let states = PipelineStates::of(key);
        // One vertex buffer per stream the program reads (slot = stream).
        let attributes: Vec<Vec<wgpu::VertexAttribute>> = VertexStream::ALL
            .iter()
            .map(|&stream| {
                self.interface
                    .attributes
                    .iter()
                    .filter(|a| a.stream() == stream)
                    .map(|a| wgpu::VertexAttribute {
                        format: match (a.is_integer(), a.components()) {
                            (true, _) => wgpu::VertexFormat::Sint32x4,
                            (false, 2) => wgpu::VertexFormat::Float32x2,
                            (false, 3) => wgpu::VertexFormat::Float32x3,
                            (false, _) => wgpu::VertexFormat::Float32x4,
                        },
                        offset: a.offset() as u64,
                        shader_location: a.location(),
                    })
                    .collect()
            })
            .collect();
        let buffers: Vec<Option<wgpu::VertexBufferLayout>> = VertexStream::ALL
            .iter()
            .zip(&attributes)
            .map(|(stream, attributes)| {
                // The vertex stream is always bound (it gives the vertex count).
                (*stream == VertexStream::Vertex || !attributes.is_empty()).then(|| {
                    wgpu::VertexBufferLayout {
                        array_stride: stream.stride() as u64,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes,
                    }
                })
            })
            .collect();
        let flip = ("flip_y", if key.flip_y { -1.0 } else { 1.0 });
        let constants: Vec<(&str, f64)> = self.flips.then_some(flip).into_iter().collect();
        let layout = match (&self.composite, self.sampler_kind()) {
            (Some((_, layout)), _) => layout,
            (None, Some(farol_gpu::SamplerKind::Cube)) => &layouts.cubed,
            (None, Some(farol_gpu::SamplerKind::Depth)) => &layouts.depthed,
            (None, Some(farol_gpu::SamplerKind::Texture2D)) => &layouts.textured,
            (None, None) => &layouts.untextured,
        };
        let targets = [Some(wgpu::ColorTargetState {
            format: states.format,
            blend: states.blend,
            write_mask: states.write_mask,
        })];
        // Into a target without colour, a program runs its fragment stage
        // only if that stage can do anything but colour: one that samples
        // (the masked depth-only program's cut), with no colour target.
        let fragment_targets: &[Option<wgpu::ColorTargetState>] = match key.color {
            true => &targets,
            false => &[],
        };
        let fragment = key.color || !self.interface.samplers.is_empty();
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(&self.file),
            layout: Some(layout),
            vertex: wgpu::VertexState {
                module: &self.module,
                entry_point: Some("vs_main"),
                compilation_options: wgpu::PipelineCompilationOptions {
                    constants: &constants,
                    ..Default::default()
                },
                buffers: &buffers,
            },
            primitive: states.primitive,
            depth_stencil: Some(states.depth_stencil.clone()),
            multisample: Default::default(),
            fragment: fragment.then(|| wgpu::FragmentState {
                module: &self.module,
                entry_point: Some("fs_main"),
                compilation_options: wgpu::PipelineCompilationOptions {
                    constants: &constants,
                    ..Default::default()
                },
                targets: fragment_targets,
            }),
            multiview_mask: None,
            cache: None,
        });
        self.pipelines.insert(key, (pipeline.clone(), states));
        self.created += 1;
        pipeline
    }

    /// How many pipelines it has created.
    pub fn pipelines_created(&self) -> u64 {
        self.created
    }

    /// The states of every pipeline made so far.
    pub fn pipeline_states(&self) -> impl Iterator<Item = &PipelineStates> {
        self.pipelines.values().map(|(_, s)| s)
    }
}

/// The group-1 layout of a set of samplers (each a sampler at `2·unit` and
/// its texture at `2·unit + 1`, as `check_interface` requires) and the
/// pipeline layout with it (and with group 2, the light buffers, when
/// `light_buffers`).
fn composite_layout(
    device: &wgpu::Device,
    file: &str,
    samplers: &[SamplerDecl],
    light_buffers: bool,
) -> (wgpu::BindGroupLayout, wgpu::PipelineLayout) {
    let mut entries = Vec::new();
    for s in samplers {
        let (sampler, sample_type, view_dimension) = match s.kind {
            SamplerKind::Texture2D => (
                wgpu::SamplerBindingType::Filtering,
                wgpu::TextureSampleType::Float { filterable: true },
                wgpu::TextureViewDimension::D2,
            ),
            SamplerKind::Cube => (
                wgpu::SamplerBindingType::Filtering,
                wgpu::TextureSampleType::Float { filterable: true },
                wgpu::TextureViewDimension::Cube,
            ),
            SamplerKind::Depth => (
                wgpu::SamplerBindingType::NonFiltering,
                wgpu::TextureSampleType::Float { filterable: false },
                wgpu::TextureViewDimension::D2,
            ),
        };
        entries.push(wgpu::BindGroupLayoutEntry {
            binding: 2 * s.unit,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Sampler(sampler),
            count: None,
        });
        entries.push(wgpu::BindGroupLayoutEntry {
            binding: 2 * s.unit + 1,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type,
                view_dimension,
                multisampled: false,
            },
            count: None,
        });
    }
    let group = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(file),
        entries: &entries,
    });
    let uniforms = BindLayouts::uniforms_layout(device);
    let lights = light_buffers.then(|| BindLayouts::light_buffers_layout(device));
    let pipeline = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(file),
        bind_group_layouts: &[Some(&uniforms), Some(&group), lights.as_ref()],
        immediate_size: 0,
    });
    (group, pipeline)
}
