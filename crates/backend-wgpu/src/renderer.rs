//! Core's [`Renderer`] over wgpu: a frame's draws are recorded, their uniform
//! blocks packed into one dynamic-offset buffer (one `write_buffer`), then one
//! render pass per camera is encoded and submitted.

use std::path::Path;
use std::sync::Arc;

use farol_core::uniforms::{UniformBlock, block_layout};
use farol_core::{
    Buffer, Camera, GpuCache, Material, Mesh, MeshPart, Renderer, ShaderHandle, State, Viewport,
    World,
};

use crate::clear::ViewportClear;
use crate::device::Gpu;
use crate::error::WgpuError;
use crate::program::{BindLayouts, PipelineKey, PipelineStates, WgpuProgram};
use crate::target::{COLOR_FORMAT, OffscreenTarget};
use crate::texture::{load_image, upload};

struct GpuMesh {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    count: u32,
}

struct DrawRecord {
    pipeline: wgpu::RenderPipeline,
    texture: wgpu::BindGroup,
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    count: u32,
    uniform_offset: u32,
}

struct PassRecord {
    viewport: Viewport,
    clear: wgpu::Color,
    draws: std::ops::Range<usize>,
}

/// Draws [`World`]s with wgpu.
pub struct WgpuRenderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    layouts: BindLayouts,
    lighting: WgpuProgram,
    programs: Vec<WgpuProgram>,
    sampler: wgpu::Sampler,
    untextured: wgpu::BindGroup,
    /// Uploaded buffers and texture bind groups (a failed image: the
    /// untextured group, warned once).
    cache: GpuCache<GpuMesh, wgpu::BindGroup>,
    uniform_buffer: wgpu::Buffer,
    uniform_group: wgpu::BindGroup,
    stride: usize,
    // The frame being recorded (capacities kept between frames).
    block: UniformBlock,
    /// The `State::serial` whose frame uniforms `block` holds (0: none).
    block_serial: u64,
    staging: Vec<u8>,
    passes: Vec<PassRecord>,
    draws: Vec<DrawRecord>,
    format: wgpu::TextureFormat,
    viewport_clear: ViewportClear,
    lost: crate::device::LostFlag,
}

impl std::fmt::Debug for WgpuRenderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WgpuRenderer")
            .field("meshes", &self.cache.buffer_count())
            .field("textures", &self.cache.texture_count())
            .finish()
    }
}

fn uniform_group(
    device: &wgpu::Device,
    layouts: &BindLayouts,
    buffer: &wgpu::Buffer,
) -> wgpu::BindGroup {
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("farol uniforms"),
        layout: &layouts.uniforms,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                buffer,
                offset: 0,
                size: wgpu::BufferSize::new(block_layout().size as u64),
            }),
        }],
    })
}

fn texture_group(
    device: &wgpu::Device,
    layouts: &BindLayouts,
    sampler: &wgpu::Sampler,
    texture: &wgpu::Texture,
) -> wgpu::BindGroup {
    let view = texture.create_view(&Default::default());
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("farol texture"),
        layout: &layouts.texture,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Sampler(sampler),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: wgpu::BindingResource::TextureView(&view),
            },
        ],
    })
}

impl WgpuRenderer {
    /// A renderer on `gpu`, with farol's lighting program.
    pub fn new(gpu: &Gpu) -> Result<Self, WgpuError> {
        let device = gpu.device.clone();
        let layouts = BindLayouts::new(&device);
        let lighting = WgpuProgram::new(gpu, crate::LIGHTING_WGSL_FILE, crate::LIGHTING_WGSL)?;
        let sampler = device.create_sampler(&Self::sampler_descriptor());
        let white = upload(
            &device,
            &gpu.queue,
            &image::RgbaImage::from_pixel(1, 1, image::Rgba([255; 4])),
            "farol white",
        );
        let untextured = texture_group(&device, &layouts, &sampler, &white);
        let align = device.limits().min_uniform_buffer_offset_alignment as usize;
        let stride = block_layout().size.div_ceil(align) * align;
        let uniform_buffer = Self::uniform_buffer(&device, stride * 16);
        let uniform_group = uniform_group(&device, &layouts, &uniform_buffer);
        Ok(Self {
            queue: gpu.queue.clone(),
            layouts,
            lighting,
            programs: Vec::new(),
            sampler,
            untextured,
            cache: GpuCache::default(),
            uniform_buffer,
            uniform_group,
            stride,
            block: UniformBlock::new(),
            block_serial: 0,
            staging: Vec::new(),
            passes: Vec::new(),
            draws: Vec::new(),
            format: COLOR_FORMAT,
            viewport_clear: ViewportClear::new(&device),
            lost: gpu.lost_flag(),
            device,
        })
    }

    /// The sampler of every 2D texture: the course's linear, mipmapped,
    /// repeating filter.
    pub fn sampler_descriptor() -> wgpu::SamplerDescriptor<'static> {
        wgpu::SamplerDescriptor {
            label: Some("farol linear repeat"),
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::Repeat,
            address_mode_w: wgpu::AddressMode::Repeat,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        }
    }

    /// The fixed-function states of every pipeline this renderer has made,
    /// over all its programs.
    pub fn pipeline_states(&self) -> Vec<PipelineStates> {
        std::iter::once(&self.lighting)
            .chain(&self.programs)
            .flat_map(WgpuProgram::pipeline_states)
            .cloned()
            .collect()
    }

    fn uniform_buffer(device: &wgpu::Device, size: usize) -> wgpu::Buffer {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("farol uniform blocks"),
            size: size as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    /// Compiles a WGSL program (checked against core's layout) for materials to
    /// name with [`Material::set_shader`].
    pub fn add_program(
        &mut self,
        gpu: &Gpu,
        file: &str,
        source: &str,
    ) -> Result<ShaderHandle, WgpuError> {
        self.programs.push(WgpuProgram::new(gpu, file, source)?);
        Ok(ShaderHandle((self.programs.len() - 1) as u32))
    }

    /// Uploads a mesh's buffers and loads its textures now, so that a missing
    /// or unreadable texture is reported, as an error naming the file, when the
    /// model is loaded. (Drawing a model whose texture fails does not fail: it
    /// is drawn untextured, with one warning.)
    pub fn prepare(&mut self, mesh: &Mesh) -> Result<(), WgpuError> {
        for part in &mesh.parts {
            let image = part.material.image();
            self.mesh_for(&part.buffer, image)?;
            if let Some(path) = image
                && self.cache.get_texture(path).is_none()
            {
                let group = self.load_texture(path)?;
                self.cache.texture(path, |_| group);
            }
        }
        Ok(())
    }

    fn load_texture(&self, path: &std::path::Path) -> Result<wgpu::BindGroup, WgpuError> {
        let img = load_image(path)?;
        let texture = upload(&self.device, &self.queue, &img, &path.to_string_lossy());
        Ok(texture_group(
            &self.device,
            &self.layouts,
            &self.sampler,
            &texture,
        ))
    }

    /// The GPU copy of `buffer`, drawn with the texture at `image`.
    fn mesh_for(
        &mut self,
        buffer: &Arc<Buffer>,
        image: Option<&Path>,
    ) -> Result<&GpuMesh, WgpuError> {
        let (device, queue) = (&self.device, &self.queue);
        self.cache
            .buffer(buffer, image, |b| upload_mesh(device, queue, b))
    }

    /// The texture bind group for a material: its image, or white (no change
    /// to the colour) when it has none or its image failed to load (warned once).
    fn texture_for(&mut self, material: &Material) -> wgpu::BindGroup {
        let Some(path) = material.image() else {
            return self.untextured.clone();
        };
        if let Some(group) = self.cache.get_texture(path) {
            return group.clone();
        }
        let group = self.load_texture(path).unwrap_or_else(|e| {
            log::warn!("{e}; drawing the material untextured");
            self.untextured.clone()
        });
        self.cache.texture(path, |_| group).clone()
    }

    /// Number of buffers held on the GPU.
    pub fn gpu_buffer_count(&self) -> usize {
        self.cache.buffer_count()
    }

    /// Number of textures held on the GPU (the white stand-in not counted).
    pub fn gpu_texture_count(&self) -> usize {
        self.cache.texture_count()
    }

    /// Draws `world` into `target` and submits.
    pub fn render(&mut self, world: &mut World, target: &OffscreenTarget) -> Result<(), WgpuError> {
        let (color, depth) = target.views();
        self.render_to_view(world, color, depth, COLOR_FORMAT)
    }

    /// Draws `world` into a colour view of `format` (a window's surface texture)
    /// with a `Depth32Float` view of the same size, and submits.
    pub fn render_to_view(
        &mut self,
        world: &mut World,
        color: &wgpu::TextureView,
        depth: &wgpu::TextureView,
        format: wgpu::TextureFormat,
    ) -> Result<(), WgpuError> {
        self.record(world, format)?;
        self.submit(color, depth);
        Ok(())
    }

    /// Runs `World::draw` into this renderer: every draw's uniform block is
    /// packed into the frame's staging bytes and its commands recorded. No GPU
    /// work and, once capacities have grown, no allocation.
    pub fn record(
        &mut self,
        world: &mut World,
        format: wgpu::TextureFormat,
    ) -> Result<(), WgpuError> {
        if let Some(reason) = self.lost.reason() {
            return Err(WgpuError::DeviceLost(reason));
        }
        self.format = format;
        self.staging.clear();
        self.passes.clear();
        self.draws.clear();
        world.draw(self)
    }

    /// Uploads the recorded frame's uniforms (one `write_buffer`), encodes one
    /// render pass per camera into `color` and `depth`, and submits.
    ///
    /// Each camera's viewport is cleared to its own colour and depth 1, as GL's
    /// scissored clear does: by the pass's load operation where the viewport is
    /// the whole target, else by a triangle over the viewport.
    pub fn submit(&mut self, color: &wgpu::TextureView, depth: &wgpu::TextureView) {
        let size = color.texture().size();
        let target = (size.width, size.height);
        let whole = Viewport::full(target.0, target.1);
        if self.passes.iter().any(|p| p.viewport != whole) {
            self.viewport_clear.prepare(&self.device, self.format);
        }
        if self.staging.len() as u64 > self.uniform_buffer.size() {
            self.uniform_buffer =
                Self::uniform_buffer(&self.device, self.staging.len().next_power_of_two());
            self.uniform_group = uniform_group(&self.device, &self.layouts, &self.uniform_buffer);
        }
        if !self.staging.is_empty() {
            self.queue
                .write_buffer(&self.uniform_buffer, 0, &self.staging);
        }
        let mut encoder = self.device.create_command_encoder(&Default::default());
        for pass in &self.passes {
            let load = if pass.viewport == whole {
                wgpu::LoadOp::Clear(pass.clear)
            } else {
                wgpu::LoadOp::Load
            };
            let mut rp = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("farol camera"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: color,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load,
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: depth,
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
            let v = pass.viewport;
            if v.width == 0 || v.height == 0 {
                continue;
            }
            rp.set_viewport(
                v.x as f32,
                v.y as f32,
                v.width as f32,
                v.height as f32,
                0.0,
                1.0,
            );
            if pass.viewport != whole {
                // The part of the viewport inside the target.
                let (x, y) = (v.x.min(target.0), v.y.min(target.1));
                let (w, h) = (v.width.min(target.0 - x), v.height.min(target.1 - y));
                if w > 0 && h > 0 {
                    self.viewport_clear.clear(
                        &mut rp,
                        self.format,
                        [x, y, w, h],
                        target,
                        pass.clear,
                    );
                }
            }
            // Each draw sets only what differs from the draw before it (a
            // viewport clear sets its own pipeline, hence `None` at first).
            let mut previous: Option<&DrawRecord> = None;
            for d in &self.draws[pass.draws.clone()] {
                if previous.is_none_or(|p| p.pipeline != d.pipeline) {
                    rp.set_pipeline(&d.pipeline);
                }
                rp.set_bind_group(0, &self.uniform_group, &[d.uniform_offset]);
                if previous.is_none_or(|p| p.texture != d.texture) {
                    rp.set_bind_group(1, &d.texture, &[]);
                }
                if previous.is_none_or(|p| p.vertices != d.vertices) {
                    rp.set_vertex_buffer(0, d.vertices.slice(..));
                }
                if previous.is_none_or(|p| p.indices != d.indices) {
                    rp.set_index_buffer(d.indices.slice(..), wgpu::IndexFormat::Uint32);
                }
                rp.draw_indexed(0..d.count, 0, 0..1);
                previous = Some(d);
            }
        }
        self.queue.submit([encoder.finish()]);
        self.cache.collect_garbage();
    }
}

impl Renderer for WgpuRenderer {
    type Error = WgpuError;

    fn begin_camera(&mut self, camera: &Camera, _state: &State) -> Result<(), WgpuError> {
        let c = camera.clear_color;
        self.passes.push(PassRecord {
            viewport: camera.viewport,
            clear: wgpu::Color {
                r: f64::from(c.x),
                g: f64::from(c.y),
                b: f64::from(c.z),
                a: 1.0,
            },
            draws: self.draws.len()..self.draws.len(),
        });
        Ok(())
    }

    fn draw(&mut self, part: &MeshPart, state: &State) -> Result<(), WgpuError> {
        let material = &part.material;
        // The block keeps its values from draw to draw: the frame uniforms
        // are written once per camera pass (see `State::serial`).
        if state.serial == 0 || state.serial != self.block_serial {
            state.prepare_frame(&mut self.block);
            self.block_serial = state.serial;
        }
        material.prepare_material(state, &mut self.block);
        Material::prepare_draw(state, &mut self.block);
        let uniform_offset = self.staging.len() as u32;
        self.staging.extend_from_slice(self.block.bytes());
        self.staging
            .resize(uniform_offset as usize + self.stride, 0);
        let key = PipelineKey {
            culling: material.culling(),
            depth_write: material.depth_write(),
            blend: material.blend(),
            format: self.format,
        };
        let program = match material.shader_or_default(state) {
            None => &mut self.lighting,
            Some(h) => self.programs.get_mut(h.0 as usize).ok_or_else(|| {
                WgpuError::Validation(format!("no program registered as shader handle {}", h.0))
            })?,
        };
        let pipeline = program.pipeline(&self.device, &self.layouts, key);
        let texture = self.texture_for(material);
        let mesh = self.mesh_for(&part.buffer, material.image())?;
        let record = DrawRecord {
            pipeline,
            texture,
            vertices: mesh.vertices.clone(),
            indices: mesh.indices.clone(),
            count: mesh.count,
            uniform_offset,
        };
        self.draws.push(record);
        if let Some(pass) = self.passes.last_mut() {
            pass.draws.end = self.draws.len();
        }
        Ok(())
    }
}

/// Uploads a buffer's vertices and indices, refusing one larger than the
/// device's buffer limit. Created unmapped and filled through the queue: a
/// lost device then yields an error, where mapped-at-creation would panic.
fn upload_mesh(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    buffer: &Buffer,
) -> Result<GpuMesh, WgpuError> {
    let bytes = std::mem::size_of_val(buffer.vertices())
        .max(std::mem::size_of_val(buffer.indices())) as u64;
    let limit = device.limits().max_buffer_size;
    if bytes > limit {
        return Err(WgpuError::Validation(format!(
            "a mesh buffer of {bytes} bytes exceeds this device's limit of {limit} bytes"
        )));
    }
    let make = |label, bytes: &[u8], usage| {
        let b = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: (bytes.len() as u64)
                .next_multiple_of(wgpu::COPY_BUFFER_ALIGNMENT)
                .max(4),
            usage: usage | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let whole = bytes.len() - bytes.len() % 4;
        queue.write_buffer(&b, 0, &bytes[..whole]);
        if whole < bytes.len() {
            let mut tail = [0u8; 4];
            tail[..bytes.len() - whole].copy_from_slice(&bytes[whole..]);
            queue.write_buffer(&b, whole as u64, &tail);
        }
        b
    };
    let vertices = make(
        "farol vertices",
        bytemuck::cast_slice(buffer.vertices()),
        wgpu::BufferUsages::VERTEX,
    );
    let indices = make(
        "farol indices",
        bytemuck::cast_slice(buffer.indices()),
        wgpu::BufferUsages::INDEX,
    );
    Ok(GpuMesh {
        vertices,
        indices,
        count: buffer.indices().len() as u32,
    })
}
