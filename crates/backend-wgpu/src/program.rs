//! A WGSL program whose `Uniforms` struct is core's layout, and its pipelines.

use std::collections::HashMap;

use farol_core::uniforms::{ATTRIBUTES, block_layout};
use farol_core::{BlendMode, Vertex};

use crate::device::Gpu;
use crate::error::WgpuError;
use crate::layout::check_uniform_layout;
use crate::target::DEPTH_FORMAT;

/// The bind group layouts every program shares: group 0 the uniform block
/// (dynamic offset), group 1 the colour texture and its sampler.
#[derive(Debug)]
pub(crate) struct BindLayouts {
    pub uniforms: wgpu::BindGroupLayout,
    pub texture: wgpu::BindGroupLayout,
    pub pipeline: wgpu::PipelineLayout,
}

impl BindLayouts {
    pub fn new(device: &wgpu::Device) -> Self {
        let uniforms = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("farol uniforms"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: true,
                    min_binding_size: wgpu::BufferSize::new(block_layout().size as u64),
                },
                count: None,
            }],
        });
        let texture = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("farol texture"),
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
        let pipeline = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("farol"),
            bind_group_layouts: &[Some(&uniforms), Some(&texture)],
            immediate_size: 0,
        });
        Self {
            uniforms,
            texture,
            pipeline,
        }
    }
}

/// The render states a material selects.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) struct PipelineKey {
    pub culling: bool,
    pub depth_write: bool,
    pub blend: BlendMode,
    pub format: wgpu::TextureFormat,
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
    /// The colour target's blending.
    pub blend: wgpu::BlendState,
    /// The colour target's format.
    pub format: wgpu::TextureFormat,
}

impl PipelineStates {
    fn of(key: PipelineKey) -> Self {
        Self {
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleList,
                front_face: wgpu::FrontFace::Ccw,
                cull_mode: key.culling.then_some(wgpu::Face::Back),
                ..Default::default()
            },
            depth_stencil: wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(key.depth_write),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            },
            blend: blend_state(key.blend),
            format: key.format,
        }
    }
}

/// A WGSL program (entry points `vs_main`, `fs_main`) checked against core's
/// uniform layout, with its pipelines per set of render states.
#[derive(Debug)]
pub struct WgpuProgram {
    file: String,
    module: wgpu::ShaderModule,
    pipelines: HashMap<PipelineKey, (wgpu::RenderPipeline, PipelineStates)>,
}

fn blend_state(blend: BlendMode) -> wgpu::BlendState {
    // The same factors for colour and alpha, as the GL backend's glBlendFunc.
    let component = |src, dst| wgpu::BlendComponent {
        src_factor: src,
        dst_factor: dst,
        operation: wgpu::BlendOperation::Add,
    };
    let c = match blend {
        BlendMode::Alpha => component(
            wgpu::BlendFactor::SrcAlpha,
            wgpu::BlendFactor::OneMinusSrcAlpha,
        ),
        BlendMode::Add => component(wgpu::BlendFactor::SrcAlpha, wgpu::BlendFactor::One),
        BlendMode::Mul => component(wgpu::BlendFactor::Zero, wgpu::BlendFactor::Src),
    };
    wgpu::BlendState { color: c, alpha: c }
}

impl WgpuProgram {
    /// Checks `source` against core's layout (naga), then compiles it; errors
    /// name `file` and, for the layout, the member.
    pub fn new(gpu: &Gpu, file: &str, source: &str) -> Result<Self, WgpuError> {
        check_uniform_layout(file, source)?;
        let scope = gpu.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = gpu
            .device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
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
            module,
            pipelines: HashMap::new(),
        })
    }

    /// The pipeline for a set of render states, made on first use.
    pub(crate) fn pipeline(
        &mut self,
        device: &wgpu::Device,
        layouts: &BindLayouts,
        key: PipelineKey,
    ) -> wgpu::RenderPipeline {
        if let Some((p, _)) = self.pipelines.get(&key) {
            return p.clone();
        }
        let states = PipelineStates::of(key);
        let offsets = [
            std::mem::offset_of!(Vertex, position),
            std::mem::offset_of!(Vertex, texcoord),
            std::mem::offset_of!(Vertex, normal),
        ];
        let attributes: Vec<wgpu::VertexAttribute> = ATTRIBUTES
            .iter()
            .zip(offsets)
            .map(|(a, offset)| wgpu::VertexAttribute {
                format: if a.components == 2 {
                    wgpu::VertexFormat::Float32x2
                } else {
                    wgpu::VertexFormat::Float32x3
                },
                offset: offset as u64,
                shader_location: a.location,
            })
            .collect();
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(&self.file),
            layout: Some(&layouts.pipeline),
            vertex: wgpu::VertexState {
                module: &self.module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: size_of::<Vertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &attributes,
                })],
            },
            primitive: states.primitive,
            depth_stencil: Some(states.depth_stencil.clone()),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &self.module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: states.format,
                    blend: Some(states.blend),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        self.pipelines.insert(key, (pipeline.clone(), states));
        pipeline
    }

    /// The states of every pipeline made so far.
    pub fn pipeline_states(&self) -> impl Iterator<Item = &PipelineStates> {
        self.pipelines.values().map(|(_, s)| s)
    }
}
