//! Clearing one camera's viewport, as GL's scissored `glClear` and the CPU
//! reference do. wgpu's load operations clear whole attachments, so a camera
//! whose viewport is not the whole target is cleared by one triangle over its
//! viewport, scissored to it: the colour comes from the blend constant, the
//! depth is the far plane. A target without colour (a shadow map) gets the
//! same triangle without a fragment stage: depth only.

/// One triangle over the viewport at depth 1; the fragment writes 1, which the
/// blend state turns into the blend constant (the camera's clear colour).
const CLEAR_WGSL: &str = "
@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let corner = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4<f32>(corner * 2.0 - 1.0, 1.0, 1.0);
}

@fragment
fn fs_main() -> @location(0) vec4<f32> {
    return vec4<f32>(1.0);
}
";

/// The viewport-clear pipelines, one per colour format (`None`: depth only).
pub(crate) struct ViewportClear {
    module: wgpu::ShaderModule,
    pipelines: Vec<(Option<wgpu::TextureFormat>, wgpu::RenderPipeline)>,
}

impl ViewportClear {
    pub(crate) fn new(device: &wgpu::Device) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("farol viewport clear"),
            source: wgpu::ShaderSource::Wgsl(CLEAR_WGSL.into()),
        });
        Self {
            module,
            pipelines: Vec::new(),
        }
    }

    /// How many pipelines it has made (it keeps each).
    pub(crate) fn pipelines_created(&self) -> u64 {
        self.pipelines.len() as u64
    }

    /// Makes the pipeline for `format` if there is none yet (once per
    /// format; `None`: a pass with depth and no colour).
    pub(crate) fn prepare(&mut self, device: &wgpu::Device, format: Option<wgpu::TextureFormat>) {
        if self.pipelines.iter().any(|(f, _)| *f == format) {
            return;
        }
        // Colour = 1 × constant + destination × 0, alpha likewise.
        let constant = wgpu::BlendComponent {
            src_factor: wgpu::BlendFactor::Constant,
            dst_factor: wgpu::BlendFactor::Zero,
            operation: wgpu::BlendOperation::Add,
        };
        let targets = format.map(|format| {
            [Some(wgpu::ColorTargetState {
                format,
                blend: Some(wgpu::BlendState {
                    color: constant,
                    alpha: constant,
                }),
                write_mask: wgpu::ColorWrites::ALL,
            })]
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("farol viewport clear"),
            layout: None,
            vertex: wgpu::VertexState {
                module: &self.module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: Default::default(),
            depth_stencil: Some(wgpu::DepthStencilState {
                format: crate::target::DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Always),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: targets.as_ref().map(|targets| wgpu::FragmentState {
                module: &self.module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets,
            }),
            multiview_mask: None,
            cache: None,
        });
        self.pipelines.push((format, pipeline));
    }

    /// Clears `rect` (x, y, width, height; inside the target) of the pass to
    /// `color` (with a colour format) and depth 1, then gives the pass its
    /// whole `target` back as scissor. Needs [`ViewportClear::prepare`] for
    /// the pass's format first.
    pub(crate) fn clear(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        format: Option<wgpu::TextureFormat>,
        rect: [u32; 4],
        target: (u32, u32),
        color: wgpu::Color,
    ) {
        let Some((_, pipeline)) = self.pipelines.iter().find(|(f, _)| *f == format) else {
            return;
        };
        let [x, y, w, h] = rect;
        pass.set_pipeline(pipeline);
        pass.set_blend_constant(color);
        pass.set_scissor_rect(x, y, w, h);
        pass.draw(0..3, 0..1);
        pass.set_scissor_rect(0, 0, target.0, target.1);
    }
}
