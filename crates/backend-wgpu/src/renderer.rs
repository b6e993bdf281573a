//! Core's [`Device`] over wgpu: a frame's draws are recorded, their uniform
//! blocks packed into one dynamic-offset buffer (one `write_buffer`), then one
//! render pass per [`Pass`] is encoded and submitted.

use std::collections::HashMap;
use std::sync::Arc;

use farol_gpu::uniforms::UniformBlock;
use farol_gpu::{
    Buffer, Builtin, Device, Draw, Frame, GpuCache, GroupKeys, LightBases, MAX_TEXTURES, Pass,
    ProgramInterface, ProgramRef, RenderTarget, SamplerKind, SamplerRead, ShaderHandle, Target,
    TargetId, TextureBinding, UniformId, Upload, VertexStream, Viewport, sampler_reads,
};

use crate::clear::ViewportClear;
use crate::device::Gpu;
use crate::error::WgpuError;
use crate::program::{BindLayouts, PipelineKey, PipelineStates, WgpuProgram};
use crate::target::{COLOR_FORMAT, DEPTH_FORMAT, OffscreenTarget};
use crate::texture::{upload, upload_cube};
use farol_gpu::texture::{Filter, ImageRef, Sampler, Wrap};

/// A texture as the programs read it: its own bind group (for a program
/// with one sampler) and its view (for a group of several).
/// A group of several samplers' key: the program's slot, each unit's view
/// and each unit's sampler ([`Sampler::code`]).
type CompositeKey = (
    usize,
    [Option<wgpu::TextureView>; MAX_TEXTURES],
    [u8; MAX_TEXTURES],
);

#[derive(Clone)]
struct Sampled {
    group: wgpu::BindGroup,
    view: wgpu::TextureView,
}

struct GpuMesh {
    vertices: wgpu::Buffer,
    /// Tangents, bone influences and colours, when the buffer has them.
    extra: [Option<wgpu::Buffer>; 3],
    /// The colour stream's GPU buffer, kept across rewrites without colours.
    color_store: Option<wgpu::Buffer>,
    vertex_count: usize,
    indices: wgpu::Buffer,
    count: u32,
    /// The [`Buffer::index_generation`] `indices` holds.
    index_generation: u64,
}

/// What a draw binds: its pipeline, textures and buffers. A run of draws
/// of one material and geometry shares one (and clones none of them).
struct Bindings {
    pipeline: wgpu::RenderPipeline,
    texture: Option<wgpu::BindGroup>,
    vertices: wgpu::Buffer,
    /// Vertex-buffer slots 1 to 3 (tangents, bone influences, colours),
    /// for the programs that read them.
    extra: [Option<wgpu::Buffer>; 3],
    indices: wgpu::Buffer,
}

struct DrawRecord {
    /// Its [`Bindings`], in `WgpuRenderer::bindings`.
    bindings: usize,
    range: std::ops::Range<u32>,
    instances: u32,
    uniform_offset: u32,
    /// Which of [`WgpuRenderer::uniform_groups`] it binds: the one as large
    /// as its program's block.
    uniform_group: usize,
    viewport: Viewport,
    scissor: Option<Viewport>,
    /// Whether it binds the light buffers (group 2).
    light_buffers: bool,
}

struct PassRecord {
    /// `None`: the screen.
    target: Option<TargetId>,
    viewport: Viewport,
    clear_color: Option<wgpu::Color>,
    clear_depth: Option<f32>,
    draws: std::ops::Range<usize>,
}

/// A [`RenderTarget`] on the GPU: its colour (sampleable) and depth
/// textures, and the bind group that samples its colour.
struct GpuTarget {
    color: Option<wgpu::TextureView>,
    depth: Option<wgpu::TextureView>,
    sampled: Option<Sampled>,
    /// Its depth as a depth sampler reads it.
    depth_sampled: Option<Sampled>,
    size: (u32, u32),
}

/// One program and its uniform block.
struct Slot {
    program: Program,
    interface: &'static ProgramInterface,
    block: UniformBlock,
    /// The keys of the uniform groups `block` holds.
    keys: GroupKeys,
}

/// A slot's program: a built-in is compiled on its first draw (as on GL),
/// so that a renderer does not parse the variants a scene never draws; a
/// reload compiles every one, all or nothing.
enum Program {
    Ready(WgpuProgram),
    /// The file errors name, and the text resolved for its variant
    /// ([`builtin_text`]).
    Pending {
        file: String,
        source: String,
    },
}

impl Program {
    /// The program, compiled now if it was pending.
    fn ready(
        &mut self,
        device: &wgpu::Device,
        interface: &'static ProgramInterface,
    ) -> Result<&mut WgpuProgram, WgpuError> {
        if let Self::Pending { file, source } = self {
            *self = Self::Ready(WgpuProgram::on_device(device, interface, file, source)?);
        }
        let Self::Ready(p) = self else {
            unreachable!("compiled above")
        };
        Ok(p)
    }

    /// The program, if it has been compiled.
    fn compiled(&self) -> Option<&WgpuProgram> {
        match self {
            Self::Ready(p) => Some(p),
            Self::Pending { .. } => None,
        }
    }
}

impl Slot {
    fn new(program: WgpuProgram) -> Self {
        Self::of(program.interface(), Program::Ready(program))
    }

    fn of(interface: &'static ProgramInterface, program: Program) -> Self {
        Self {
            block: UniformBlock::of(interface),
            interface,
            program,
            keys: GroupKeys::default(),
        }
    }

    /// Pipelines its program has created (none before it is compiled).
    fn pipelines_created(&self) -> u64 {
        self.program
            .compiled()
            .map_or(0, WgpuProgram::pipelines_created)
    }
}

/// Draws `World`s with wgpu.
pub struct WgpuRenderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    layouts: BindLayouts,
    /// One per [`Builtin`], in [`Builtin::ALL`] order, then the custom ones.
    slots: Vec<Slot>,
    /// Pipelines the programs a reload replaced had created.
    retired_pipelines: u64,
    sampler: wgpu::Sampler,
    untextured: Sampled,
    /// The cube maps' sampler (linear, no mipmaps, clamped to the edge).
    cube_sampler: wgpu::Sampler,
    /// The depth textures' sampler (nearest, repeat), and a 1×1 depth
    /// texture at 1 for a depth sampler with nothing to read.
    depth_sampler: wgpu::Sampler,
    white_depth: Sampled,
    /// A white cube map's group, and the loaded cube maps' by their faces
    /// (a failed one: white, warned once), kept for the renderer's life.
    white_cube: Sampled,
    cubes: HashMap<[std::path::PathBuf; 6], Sampled>,
    /// Uploaded buffers and texture bind groups (a failed image: the
    /// untextured group, warned once).
    cache: GpuCache<GpuMesh, Sampled>,
    /// Bind groups of the programs with several samplers, by program,
    /// views and samplers (emptied when textures are freed).
    composite: HashMap<CompositeKey, wgpu::BindGroup>,
    /// The sampler objects of materials' samplers other than the course's
    /// (which is `sampler`), made on first use.
    samplers: HashMap<Sampler, wgpu::Sampler>,
    /// An image's group through a sampler other than the course's, by its
    /// view and the sampler (emptied with `composite`).
    sampled_with: HashMap<(wgpu::TextureView, Sampler), Sampled>,
    /// Each such program's group when every unit it samples is empty (the
    /// white stand-ins), by slot: an untextured draw's, found without
    /// building and hashing its views.
    untextured_composite: HashMap<usize, wgpu::BindGroup>,
    targets: HashMap<TargetId, GpuTarget>,
    uniform_buffer: wgpu::Buffer,
    /// The uniform buffer bound at each programs' block size, `(size,
    /// group)`: a draw binds only its own program's block (CPU drivers copy
    /// the whole bound range into every draw).
    uniform_groups: Vec<(usize, wgpu::BindGroup)>,
    /// The largest program's block.
    binding_size: usize,
    /// The device's dynamic-offset alignment.
    align: usize,
    // The frame being recorded (capacities kept between frames).
    staging: Vec<u8>,
    /// Zeros, for a program that reads a vertex stream the geometry lacks.
    zeros: wgpu::Buffer,
    /// White colours (`vec4` ones), what `vcolor` reads where a buffer
    /// has no colours; grown as `zeros` is.
    ones: wgpu::Buffer,
    /// Streamed buffers' new contents, written at submission (so that
    /// recording stays free of wgpu's own allocations): the bytes, and
    /// where each run of them goes.
    streamed: Vec<u8>,
    stream_writes: Vec<(wgpu::Buffer, std::ops::Range<usize>)>,
    passes: Vec<PassRecord>,
    draws: Vec<DrawRecord>,
    /// The frame's draws' bindings.
    bindings: Vec<Bindings>,
    format: wgpu::TextureFormat,
    viewport_clear: ViewportClear,
    lost: crate::device::LostFlag,
    /// The clustered variants' storage buffers (`None`: the device has none).
    lights: Option<LightStore>,
    /// This frame's light records and cluster words, every clustered pass's
    /// one after the other (written at submission), and the key of the
    /// pass last appended ([`farol_gpu::LightBuffers::key`]) with its bases.
    light_staging: Vec<u8>,
    cell_staging: Vec<u8>,
    light_pass: Option<(u64, i32, i32)>,
    /// The last draw recorded in this pass: its key, its geometry (id,
    /// generation, image address) and index count. A draw with both the same
    /// records the same bindings again, without looking them up.
    last_draw: Option<(farol_gpu::DrawKey, farol_gpu::GeometryKey, u32)>,
}

/// The light buffer and the cluster buffer on the GPU, and their group.
struct LightStore {
    layout: wgpu::BindGroupLayout,
    lights: wgpu::Buffer,
    cells: wgpu::Buffer,
    group: wgpu::BindGroup,
}

impl LightStore {
    fn new(device: &wgpu::Device, layout: wgpu::BindGroupLayout) -> Self {
        Self::sized(device, layout, 64 * 1024, 64 * 1024)
    }

    fn sized(
        device: &wgpu::Device,
        layout: wgpu::BindGroupLayout,
        lights: u64,
        cells: u64,
    ) -> Self {
        let usage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST;
        let lights = sized(device, "farol light buffer", lights, usage);
        let cells = sized(device, "farol cluster buffer", cells, usage);
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("farol light buffers"),
            layout: &layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: lights.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: cells.as_entire_binding(),
                },
            ],
        });
        Self {
            layout,
            lights,
            cells,
            group,
        }
    }

    /// Writes the frame's bytes, growing the buffers (and remaking the
    /// group) when they do not fit.
    fn write(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, lights: &[u8], cells: &[u8]) {
        if lights.len() as u64 > self.lights.size() || cells.len() as u64 > self.cells.size() {
            let grow = |need: usize, have: u64| (need as u64).next_power_of_two().max(have);
            *self = Self::sized(
                device,
                self.layout.clone(),
                grow(lights.len(), self.lights.size()),
                grow(cells.len(), self.cells.size()),
            );
        }
        if !lights.is_empty() {
            queue.write_buffer(&self.lights, 0, lights);
        }
        if !cells.is_empty() {
            queue.write_buffer(&self.cells, 0, cells);
        }
    }
}

impl std::fmt::Debug for WgpuRenderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WgpuRenderer")
            .field("meshes", &self.cache.buffer_count())
            .field("textures", &self.cache.texture_count())
            .field("targets", &self.targets.len())
            .finish()
    }
}

fn uniform_group(
    device: &wgpu::Device,
    layouts: &BindLayouts,
    buffer: &wgpu::Buffer,
    size: usize,
) -> wgpu::BindGroup {
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("farol uniforms"),
        layout: &layouts.uniforms,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                buffer,
                offset: 0,
                size: wgpu::BufferSize::new(size as u64),
            }),
        }],
    })
}

/// A 2D texture's group (the shared single-sampler layout).
fn texture_group(
    device: &wgpu::Device,
    layouts: &BindLayouts,
    sampler: &wgpu::Sampler,
    view: &wgpu::TextureView,
) -> wgpu::BindGroup {
    sampler_group(device, &layouts.texture, sampler, view, "farol texture")
}

/// A group of a sampler (binding 0) and a texture view (binding 1) for `layout`.
fn sampler_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    sampler: &wgpu::Sampler,
    view: &wgpu::TextureView,
    label: &str,
) -> wgpu::BindGroup {
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(label),
        layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Sampler(sampler),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: wgpu::BindingResource::TextureView(view),
            },
        ],
    })
}

/// A 1×1 depth texture cleared to 1 (the far plane), by a pass: depth
/// formats take no writes from the queue.
fn far_depth(device: &wgpu::Device, queue: &wgpu::Queue) -> wgpu::TextureView {
    let view = device
        .create_texture(&wgpu::TextureDescriptor {
            label: Some("farol far depth"),
            size: wgpu::Extent3d {
                width: 1,
                height: 1,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        })
        .create_view(&Default::default());
    let mut encoder = device.create_command_encoder(&Default::default());
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("farol far depth"),
        color_attachments: &[],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: &view,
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
    queue.submit([encoder.finish()]);
    view
}

/// A cube map's group (the shared single-sampler cube layout).
fn cube_group(
    device: &wgpu::Device,
    layouts: &BindLayouts,
    sampler: &wgpu::Sampler,
    view: &wgpu::TextureView,
) -> wgpu::BindGroup {
    sampler_group(device, &layouts.cube, sampler, view, "farol cube map")
}

/// The WGSL source and file name of a built-in program, as shipped (its
/// `#if` lines unresolved: [`builtin_source`] resolves them).
pub fn builtin_file(program: Builtin) -> (&'static str, &'static str) {
    match program {
        b if b.is_lighting() => (crate::LIGHTING_WGSL_FILE, crate::LIGHTING_WGSL),
        Builtin::Unlit | Builtin::UnlitSkinned => (crate::UNLIT_WGSL_FILE, crate::UNLIT_WGSL),
        Builtin::DepthOnly
        | Builtin::DepthOnlySkinned
        | Builtin::DepthOnlyMasked
        | Builtin::DepthOnlyMaskedSkinned => (crate::DEPTH_WGSL_FILE, crate::DEPTH_WGSL),
        Builtin::Skybox => (crate::SKYBOX_WGSL_FILE, crate::SKYBOX_WGSL),
        b if b.is_debug() => (crate::DEBUG_WGSL_FILE, crate::DEBUG_WGSL),
        Builtin::Wire | Builtin::WireSkinned => (crate::WIRE_WGSL_FILE, crate::WIRE_WGSL),
        _ => (crate::DEPTH_VIEW_WGSL_FILE, crate::DEPTH_VIEW_WGSL),
    }
}

/// The WGSL file name and the module farol compiles for a built-in
/// program, from the shipped files ([`builtin_text`]); an error names a
/// shipped file's `#include` of no shipped file.
pub fn builtin_source(program: Builtin) -> Result<(&'static str, String), WgpuError> {
    let (file, source) = builtin_file(program);
    let mut shipped = |f: &'static str, t: &'static str| Ok((f.to_owned(), t.to_owned()));
    let text = builtin_text(program, program.interface(), file, source, &mut shipped)?;
    Ok((file, text))
}

/// The module farol compiles for a built-in `program` of `interface` from
/// `text` (its file `file`): the `#if` lines resolved for the variant
/// ([`crate::preprocess`], from [`Builtin::switches`]),
/// each `#include "NAME"` line left blank and the included file (from
/// [`crate::WGSL_INCLUDES`], through `load`) appended after a `// farol:
/// FILE` line, then the declarations of the interface
/// ([`farol_gpu::ProgramInterface::wgsl_declarations`]). What is appended
/// comes after the file's last line: WGSL declares in any order, so the
/// file's lines stay its own in naga's errors.
pub fn builtin_text(
    program: Builtin,
    interface: &'static ProgramInterface,
    file: &str,
    text: &str,
    load: &mut ShippedLoader<'_>,
) -> Result<String, WgpuError> {
    // The variant's `#if` lines, from the one table.
    let switches: Vec<_> = program.switches().collect();
    let resolved = crate::preprocess(text, &switches);
    let mut out = String::with_capacity(resolved.len() + 4096);
    let mut appended = String::new();
    for (n, line) in resolved.lines().enumerate() {
        let Some(name) = farol_gpu::program::include_name(line) else {
            out.push_str(line);
            out.push('\n');
            continue;
        };
        let &(shipped, shipped_text) = crate::WGSL_INCLUDES
            .iter()
            .find(|(f, _)| f.rsplit('/').next() == Some(name))
            .ok_or_else(|| WgpuError::Shader {
                file: file.to_owned(),
                message: format!("{file}:{}: no shipped include `{name}`", n + 1),
            })?;
        let (included, included_text) = load(shipped, shipped_text)?;
        appended.push_str(&format!(
            "// farol: {included}, included at {file}:{}\n",
            n + 1
        ));
        appended.push_str(&included_text);
        appended.push('\n');
        out.push('\n');
    }
    out.push_str(&appended);
    out.push_str("// farol: the declarations of the program's interface\n");
    out.push_str(&interface.wgsl_declarations());
    if program.clustered() == Some(true) {
        out.push_str(&farol_gpu::program::wgsl_light_buffers(interface.lights));
    }
    Ok(out)
}

/// One slot per [`Builtin`], from what `load` gives for its shipped file
/// and text (the name errors give, and the text), its `#if` lines resolved
/// for its variant: each compiled now (`eager`, a reload: all or nothing),
/// or on its first draw. Without storage buffers (`light_buffers` false), a
/// clustered variant's slot holds the same variant without the buffer:
/// lights[] only.
fn builtin_slots(
    gpu: &Gpu,
    light_buffers: bool,
    eager: bool,
    load: &mut ShippedLoader<'_>,
) -> Result<Vec<Slot>, WgpuError> {
    // Each file is loaded once, and each text a variant resolves to (its
    // `#if`s) checked and compiled once.
    let mut files: HashMap<&'static str, (String, String)> = HashMap::new();
    let mut modules: Vec<(String, &'static ProgramInterface, WgpuProgram)> = Vec::new();
    Builtin::ALL
        .iter()
        .map(|&b| {
            let source_of = match b.variant() {
                Some(v) if v.clustered && !light_buffers => {
                    Builtin::of_variant(farol_gpu::LightingVariant {
                        clustered: false,
                        ..v
                    })
                }
                // The light-count view without the grid: the views' grey.
                None if b.clustered() == Some(true) && !light_buffers => match b {
                    Builtin::DebugSkinnedClustered => Builtin::DebugSkinned,
                    _ => Builtin::Debug,
                },
                _ => b,
            };
            let (shipped, text) = builtin_file(source_of);
            let (file, text) = match files.entry(shipped) {
                std::collections::hash_map::Entry::Occupied(e) => e.into_mut(),
                std::collections::hash_map::Entry::Vacant(e) => e.insert(load(shipped, text)?),
            };
            let interface = b.interface();
            let source = builtin_text(source_of, interface, file, text, load)?;
            if !eager {
                let file = file.clone();
                return Ok(Slot::of(interface, Program::Pending { file, source }));
            }
            let program = match modules
                .iter()
                .find(|(s, i, _)| *s == source && std::ptr::eq(*i, interface))
            {
                Some((_, _, p)) => p.sharing_module(),
                None => {
                    let p = WgpuProgram::new(gpu, interface, file, &source)?;
                    let variant = p.sharing_module();
                    modules.push((source, interface, p));
                    variant
                }
            };
            Ok(Slot::new(program))
        })
        .collect()
}

/// What gives a built-in program's WGSL: called with a shipped file's name
/// and text (`shaders/wgsl/lighting.wgsl`, …), it returns the name errors
/// give and the text to compile (the shipped ones, or a file being edited).
pub type ShippedLoader<'a> =
    dyn FnMut(&'static str, &'static str) -> Result<(String, String), WgpuError> + 'a;

impl WgpuRenderer {
    /// Rebuilds every built-in program from the WGSL `load` gives for each
    /// shipped file (shader hot reload: `load` reads the file being edited),
    /// each checked against its interface as at start. All or nothing: on the first error nothing
    /// changes, the last good programs keep drawing, and the error (naga's,
    /// with the file and line, or the member that does not match) comes
    /// back. Returns how many programs were rebuilt.
    pub fn reload_builtins(
        &mut self,
        gpu: &Gpu,
        load: &mut ShippedLoader<'_>,
    ) -> Result<usize, WgpuError> {
        let light_buffers = BindLayouts::has_light_buffers(&gpu.device);
        let rebuilt = builtin_slots(gpu, light_buffers, true, load)?;
        let n = rebuilt.len();
        self.retired_pipelines += self.slots[..n]
            .iter()
            .map(Slot::pipelines_created)
            .sum::<u64>();
        self.slots.splice(..n, rebuilt);
        // Bind groups made for the old programs' layouts.
        self.composite.clear();
        self.untextured_composite.clear();
        // The blocks are the interfaces', which a reload keeps: the uniform
        // buffer's binding still fits.
        Ok(n)
    }

    /// A renderer on `gpu`, with farol's programs.
    pub fn new(gpu: &Gpu) -> Result<Self, WgpuError> {
        let device = gpu.device.clone();
        let layouts = BindLayouts::new(&device);
        let light_buffers = BindLayouts::has_light_buffers(&device);
        if !light_buffers {
            log::warn!(
                "this wgpu device has no storage buffers in the fragment stage: a frame with more than {} lights draws the first {} and drops the rest",
                farol_gpu::MAX_LIGHTS,
                farol_gpu::MAX_LIGHTS
            );
        }
        let slots = builtin_slots(gpu, light_buffers, false, &mut |file, text| {
            Ok((file.to_owned(), text.to_owned()))
        })?;
        let lights = light_buffers.then(|| {
            let layout = BindLayouts::light_buffers_layout(&device);
            LightStore::new(&device, layout)
        });
        let sampler = device.create_sampler(&Self::sampler_descriptor());
        let white = upload(
            &device,
            &gpu.queue,
            &image::RgbaImage::from_pixel(1, 1, image::Rgba([255; 4])),
            "farol white",
        );
        let white_view = white.create_view(&Default::default());
        let untextured = Sampled {
            group: texture_group(&device, &layouts, &sampler, &white_view),
            view: white_view,
        };
        let cube_sampler = device.create_sampler(&Self::cube_sampler_descriptor());
        let depth_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("farol depth"),
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::Repeat,
            ..Default::default()
        });
        let far = far_depth(&device, &gpu.queue);
        let white_depth = Sampled {
            group: sampler_group(
                &device,
                &layouts.depth,
                &depth_sampler,
                &far,
                "farol far depth",
            ),
            view: far,
        };
        let white_layers: [image::RgbaImage; 6] =
            std::array::from_fn(|_| image::RgbaImage::from_pixel(1, 1, image::Rgba([255; 4])));
        let white_cube_view = upload_cube(&device, &gpu.queue, &white_layers, "farol white cube");
        let white_cube = Sampled {
            group: cube_group(&device, &layouts, &cube_sampler, &white_cube_view),
            view: white_cube_view,
        };
        let align = device.limits().min_uniform_buffer_offset_alignment as usize;
        let binding_size = Self::largest_block(&slots);
        let uniform_buffer =
            Self::uniform_buffer(&device, (binding_size.div_ceil(align) * align) * 16);
        Ok(Self {
            queue: gpu.queue.clone(),
            layouts,
            slots,
            retired_pipelines: 0,
            sampler,
            untextured,
            cube_sampler,
            depth_sampler,
            white_depth,
            white_cube,
            cubes: HashMap::new(),
            composite: HashMap::new(),
            untextured_composite: HashMap::new(),
            samplers: HashMap::new(),
            sampled_with: HashMap::new(),
            cache: GpuCache::default(),
            targets: HashMap::new(),
            uniform_buffer,
            uniform_groups: Vec::new(),
            binding_size,
            align,
            staging: Vec::new(),
            zeros: zeros(&device, 256),
            ones: ones(&device, &gpu.queue, 256),
            streamed: Vec::new(),
            stream_writes: Vec::new(),
            passes: Vec::new(),
            draws: Vec::new(),
            bindings: Vec::new(),
            format: COLOR_FORMAT,
            viewport_clear: ViewportClear::new(&device),
            lost: gpu.lost_flag(),
            lights,
            light_staging: Vec::new(),
            cell_staging: Vec::new(),
            light_pass: None,
            last_draw: None,
            device,
        })
    }

    /// Records `record` in the pass being recorded.
    fn push_draw(&mut self, record: DrawRecord) {
        self.draws.push(record);
        if let Some(pass) = self.passes.last_mut() {
            pass.draws.end = self.draws.len();
        }
    }

    /// The index in `uniform_groups` of the group binding `size` bytes of
    /// the uniform buffer (made the first time a program of that size draws).
    fn uniform_group_of(&mut self, size: usize) -> usize {
        if let Some(at) = self.uniform_groups.iter().position(|g| g.0 == size) {
            return at;
        }
        let group = uniform_group(&self.device, &self.layouts, &self.uniform_buffer, size);
        self.uniform_groups.push((size, group));
        self.uniform_groups.len() - 1
    }

    /// Every uniform group again, over a new uniform buffer.
    fn rebind_uniforms(&mut self) {
        for (size, group) in &mut self.uniform_groups {
            *group = uniform_group(&self.device, &self.layouts, &self.uniform_buffer, *size);
        }
    }

    fn largest_block(slots: &[Slot]) -> usize {
        slots
            .iter()
            .map(|s| s.interface.block_layout().size)
            .max()
            .unwrap_or(16)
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

    /// The sampler of every cube map: linear, no mipmaps, clamped to the
    /// edge (Vulkan and wgpu filter across faces).
    pub fn cube_sampler_descriptor() -> wgpu::SamplerDescriptor<'static> {
        wgpu::SamplerDescriptor {
            label: Some("farol cube map"),
            address_mode_u: wgpu::AddressMode::ClampToEdge,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            address_mode_w: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Nearest,
            ..Default::default()
        }
    }

    /// How many render pipelines this renderer has created, ever: its
    /// programs' (those a reload replaced included) and its viewport
    /// clears'. A steady frame creates none: tests count creations, so a
    /// pipeline dropped and made again shows.
    pub fn pipelines_created(&self) -> u64 {
        self.retired_pipelines
            + self.slots.iter().map(Slot::pipelines_created).sum::<u64>()
            + self.viewport_clear.pipelines_created()
    }

    /// The fixed-function states of every pipeline this renderer has made,
    /// over all its programs.
    pub fn pipeline_states(&self) -> Vec<PipelineStates> {
        self.slots
            .iter()
            .filter_map(|s| s.program.compiled())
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

    /// Compiles a WGSL program of the lighting interface (checked against
    /// it) for materials to name with `Material::set_shader`.
    pub fn add_program(
        &mut self,
        gpu: &Gpu,
        file: &str,
        source: &str,
    ) -> Result<ShaderHandle, WgpuError> {
        self.add_program_of(gpu, &farol_gpu::program::LIGHTING, file, source)
    }

    /// Compiles a WGSL program of `interface`, checked against it when it is
    /// made (a mismatch is an error naming the member), for materials to
    /// name with `Material::set_shader`.
    pub fn add_program_of(
        &mut self,
        gpu: &Gpu,
        interface: &'static ProgramInterface,
        file: &str,
        source: &str,
    ) -> Result<ShaderHandle, WgpuError> {
        self.slots
            .push(Slot::new(WgpuProgram::new(gpu, interface, file, source)?));
        let largest = Self::largest_block(&self.slots);
        if largest > self.binding_size {
            self.binding_size = largest;
            self.uniform_buffer = Self::uniform_buffer(
                &self.device,
                (largest.div_ceil(self.align) * self.align * 16).next_power_of_two(),
            );
            self.rebind_uniforms();
        }
        Ok(ShaderHandle(
            (self.slots.len() - Builtin::ALL.len() - 1) as u32,
        ))
    }

    /// Uploads a mesh's buffers and loads its textures now, so that a missing
    /// or unreadable texture is reported, as an error naming the file, when the
    /// model is loaded. (Drawing a model whose texture fails does not fail: it
    /// is drawn untextured, with one warning.)
    pub fn upload(&mut self, mesh: &impl Upload) -> Result<(), WgpuError> {
        for (buffer, image) in mesh.parts() {
            self.mesh_for(buffer, image)?;
            if let Some(image) = image
                && self.cache.get_texture(image).is_none()
            {
                let group = self.load_texture(image)?;
                self.cache.texture(image, |_| group);
            }
        }
        Ok(())
    }

    fn load_texture(&self, image: ImageRef<'_>) -> Result<Sampled, WgpuError> {
        let img = image.load().map_err(|e| WgpuError::Texture {
            path: e.path,
            reason: e.reason,
        })?;
        let texture = upload(&self.device, &self.queue, &img, &image.name());
        let view = texture.create_view(&Default::default());
        Ok(Sampled {
            group: texture_group(&self.device, &self.layouts, &self.sampler, &view),
            view,
        })
    }

    /// The GPU copy of `buffer`, drawn with the texture at `image`.
    fn mesh_for(
        &mut self,
        buffer: &Arc<Buffer>,
        image: Option<ImageRef<'_>>,
    ) -> Result<&GpuMesh, WgpuError> {
        let (device, queue) = (&self.device, &self.queue);
        let pending = Pending {
            bytes: &mut self.streamed,
            writes: &mut self.stream_writes,
        };
        self.cache.streamed(
            buffer,
            image,
            |b| upload_mesh(device, queue, b),
            |gpu, b| rewrite_mesh(device, gpu, b, pending),
        )
    }

    /// What a sampler of `kind` reads for `binding`, as a bind group of its
    /// own (for a program with one sampler, on unit 0) and as a view (for
    /// a program's group of several): an image, a render target's colour,
    /// or white (no change to the colour) when the slot is empty, its image
    /// failed to load (warned once) or the target has not been drawn yet.
    /// A cube sampler reads only a cube map, a depth sampler only a target's
    /// depth (else depth 1), a 2D one only a 2D texture: the others read white.
    fn sampled_for(&mut self, binding: &TextureBinding<'_>, kind: SamplerKind) -> Sampled {
        let white = match kind {
            SamplerKind::Texture2D => &self.untextured,
            SamplerKind::Cube => &self.white_cube,
            SamplerKind::Depth => &self.white_depth,
        };
        let (path, sampler) = match sampler_reads(kind, binding) {
            SamplerRead::White => return white.clone(),
            SamplerRead::TargetDepth(t) => {
                return self
                    .targets
                    .get(&t.id())
                    .and_then(|t| t.depth_sampled.clone())
                    .unwrap_or_else(|| white.clone());
            }
            SamplerRead::Target(t) => {
                return self
                    .targets
                    .get(&t.id())
                    .and_then(|t| t.sampled.clone())
                    .unwrap_or_else(|| white.clone());
            }
            SamplerRead::Cube(faces) => return self.cube_for(faces),
            SamplerRead::Image(image, sampler) => (image, sampler),
        };
        let course = match self.cache.get_texture(path) {
            Some(sampled) => sampled.clone(),
            None => {
                let sampled = self.load_texture(path).unwrap_or_else(|e| {
                    log::warn!("{e}; drawing the material untextured");
                    self.untextured.clone()
                });
                self.cache.texture(path, |_| sampled).clone()
            }
        };
        if sampler == Sampler::COURSE {
            return course;
        }
        self.through(course.view, sampler)
    }

    /// An image's view read through `sampler` (not the course's): its own
    /// group, and a view of level 0 alone when the sampler reads no
    /// mipmaps (so that the level of detail still tells magnification from
    /// minification, which a clamp of it would not).
    fn through(&mut self, view: wgpu::TextureView, sampler: Sampler) -> Sampled {
        let key = (view, sampler);
        if let Some(sampled) = self.sampled_with.get(&key) {
            return sampled.clone();
        }
        let view = match sampler.mipmap {
            Some(_) => key.0.clone(),
            None => key.0.texture().create_view(&wgpu::TextureViewDescriptor {
                label: Some("farol level 0"),
                mip_level_count: Some(1),
                ..Default::default()
            }),
        };
        let object = self.sampler_object(sampler).clone();
        let sampled = Sampled {
            group: texture_group(&self.device, &self.layouts, &object, &view),
            view,
        };
        self.sampled_with.insert(key, sampled.clone());
        sampled
    }

    /// The sampler object that reads as `sampler` says.
    fn sampler_object(&mut self, sampler: Sampler) -> &wgpu::Sampler {
        if sampler == Sampler::COURSE {
            return &self.sampler;
        }
        let device = &self.device;
        self.samplers.entry(sampler).or_insert_with(|| {
            let wrap = |w: Wrap| match w {
                Wrap::Repeat => wgpu::AddressMode::Repeat,
                Wrap::MirroredRepeat => wgpu::AddressMode::MirrorRepeat,
                Wrap::ClampToEdge => wgpu::AddressMode::ClampToEdge,
            };
            let filter = |f: Filter| match f {
                Filter::Nearest => wgpu::FilterMode::Nearest,
                Filter::Linear => wgpu::FilterMode::Linear,
            };
            device.create_sampler(&wgpu::SamplerDescriptor {
                label: Some("farol material sampler"),
                address_mode_u: wrap(sampler.wrap_u),
                address_mode_v: wrap(sampler.wrap_v),
                address_mode_w: wgpu::AddressMode::Repeat,
                mag_filter: filter(sampler.mag),
                min_filter: filter(sampler.min),
                mipmap_filter: match sampler.mipmap {
                    Some(Filter::Linear) => wgpu::MipmapFilterMode::Linear,
                    _ => wgpu::MipmapFilterMode::Nearest,
                },
                ..Default::default()
            })
        })
    }

    /// A cube map's faces, loaded once (a white cube if they fail, warned).
    fn cube_for(&mut self, faces: &[std::path::PathBuf; 6]) -> Sampled {
        if let Some(sampled) = self.cubes.get(faces) {
            return sampled.clone();
        }
        let sampled = match farol_gpu::texture::load_cube(faces) {
            Ok(layers) => {
                let label = faces[0].to_string_lossy();
                let view = upload_cube(&self.device, &self.queue, &layers, &label);
                Sampled {
                    group: cube_group(&self.device, &self.layouts, &self.cube_sampler, &view),
                    view,
                }
            }
            Err(e) => {
                log::warn!("{e}; drawing the material untextured");
                self.white_cube.clone()
            }
        };
        self.cubes.insert(faces.clone(), sampled.clone());
        sampled
    }

    /// The group-1 layout of the program in `slot`, when it has its own.
    fn composite_layout(&self, slot: usize) -> Option<&wgpu::BindGroupLayout> {
        self.slots[slot].program.compiled()?.composite_layout()
    }

    /// The bind group of group 1 for a draw of the program in `slot`: the
    /// one sampler's own group, or a group of all the program's samplers,
    /// made once per set of textures.
    fn textures_for(&mut self, slot: usize, draw: &Draw<'_>) -> Option<wgpu::BindGroup> {
        let interface = self.slots[slot].interface;
        if self.composite_layout(slot).is_none() {
            let sampler = interface.samplers.first()?;
            return Some(self.sampled_for(&draw.textures[0], sampler.kind).group);
        }
        let untextured = interface.samplers.iter().all(|s| {
            draw.textures
                .get(s.unit as usize)
                .is_none_or(|b| *b == TextureBinding::None)
        });
        if untextured && let Some(group) = self.untextured_composite.get(&slot) {
            return Some(group.clone());
        }
        let mut views: [Option<wgpu::TextureView>; MAX_TEXTURES] = Default::default();
        let mut reads = [Sampler::COURSE; MAX_TEXTURES];
        for sampler in interface.samplers {
            let unit = sampler.unit as usize;
            if let Some(binding) = draw.textures.get(unit) {
                views[unit] = Some(self.sampled_for(binding, sampler.kind).view);
                if let SamplerRead::Image(_, s) = sampler_reads(sampler.kind, binding) {
                    reads[unit] = s;
                }
            }
        }
        let key = (slot, views, reads.map(Sampler::code));
        if let Some(group) = self.composite.get(&key) {
            if untextured {
                self.untextured_composite.insert(slot, group.clone());
            }
            return Some(group.clone());
        }
        for &s in &reads {
            self.sampler_object(s);
        }
        let layout = self.composite_layout(slot)?;
        let mut entries = Vec::new();
        for sampler in interface.samplers {
            let unit = sampler.unit as usize;
            let sampler_object = match sampler.kind {
                SamplerKind::Texture2D if reads[unit] != Sampler::COURSE => {
                    self.samplers.get(&reads[unit])?
                }
                SamplerKind::Texture2D => &self.sampler,
                SamplerKind::Cube => &self.cube_sampler,
                SamplerKind::Depth => &self.depth_sampler,
            };
            let view = key.1[unit].as_ref()?;
            entries.push(wgpu::BindGroupEntry {
                binding: 2 * sampler.unit,
                resource: wgpu::BindingResource::Sampler(sampler_object),
            });
            entries.push(wgpu::BindGroupEntry {
                binding: 2 * sampler.unit + 1,
                resource: wgpu::BindingResource::TextureView(view),
            });
        }
        let group = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("farol textures"),
            layout,
            entries: &entries,
        });
        self.composite.insert(key, group.clone());
        Some(group)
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
    pub fn render(
        &mut self,
        world: &mut impl Frame,
        target: &OffscreenTarget,
    ) -> Result<(), WgpuError> {
        let (color, depth) = target.views();
        self.render_to_view(world, color, depth, COLOR_FORMAT)
    }

    /// Runs `frame` — passes and draws issued through [`Device`] by hand,
    /// not from a world — as one frame into `target`, and submits: what a
    /// tool or a test of the device contract does.
    pub fn render_with(
        &mut self,
        target: &OffscreenTarget,
        frame: impl FnOnce(&mut Self) -> Result<(), WgpuError>,
    ) -> Result<(), WgpuError> {
        if let Some(reason) = self.lost.reason() {
            return Err(WgpuError::DeviceLost(reason));
        }
        self.begin_frame(COLOR_FORMAT);
        frame(self)?;
        let (color, depth) = target.views();
        self.submit(color, depth);
        Ok(())
    }

    /// Draws `world` into a colour view of `format` (a window's surface texture)
    /// with a `Depth32Float` view of the same size, and submits.
    pub fn render_to_view(
        &mut self,
        world: &mut impl Frame,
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
        world: &mut impl Frame,
        format: wgpu::TextureFormat,
    ) -> Result<(), WgpuError> {
        if let Some(reason) = self.lost.reason() {
            return Err(WgpuError::DeviceLost(reason));
        }
        self.begin_frame(format);
        world.draw(self)
    }

    /// The frame reset, once for [`WgpuRenderer::record`] and
    /// [`WgpuRenderer::render_with`]: the staging bytes, the streams, the
    /// passes, the draws and the light buffers of the frame before are
    /// dropped (their capacities kept).
    fn begin_frame(&mut self, format: wgpu::TextureFormat) {
        self.format = format;
        self.staging.clear();
        self.streamed.clear();
        self.stream_writes.clear();
        self.passes.clear();
        self.draws.clear();
        self.bindings.clear();
        self.last_draw = None;
        self.light_staging.clear();
        self.cell_staging.clear();
        self.light_pass = None;
    }

    /// Uploads the recorded frame's uniforms (one `write_buffer`), encodes one
    /// render pass per recorded [`Pass`] — into `color` and `depth` for the
    /// screen, into its textures for a render target — and submits.
    ///
    /// Each pass's viewport is cleared as GL's scissored clear does: by the
    /// pass's load operation where the viewport is the whole target, else by
    /// a triangle over the viewport.
    pub fn submit(&mut self, color: &wgpu::TextureView, depth: &wgpu::TextureView) {
        let size = color.texture().size();
        let screen = (size.width, size.height);
        if self.passes.iter().any(|p| {
            let whole = Viewport::full(screen.0, screen.1);
            p.target.is_none() && p.viewport != whole
        }) {
            self.viewport_clear.prepare(&self.device, Some(self.format));
        }
        if self.passes.iter().any(|p| p.target.is_some()) {
            self.viewport_clear
                .prepare(&self.device, Some(COLOR_FORMAT));
            self.viewport_clear.prepare(&self.device, None);
        }
        // The last draw's binding reaches `binding_size` past its offset.
        if let Some(last) = self.draws.last() {
            let end = last.uniform_offset as usize + self.binding_size;
            if self.staging.len() < end {
                self.staging.resize(end, 0);
            }
        }
        if self.staging.len() as u64 > self.uniform_buffer.size() {
            self.uniform_buffer =
                Self::uniform_buffer(&self.device, self.staging.len().next_power_of_two());
            self.rebind_uniforms();
        }
        if !self.staging.is_empty() {
            self.queue
                .write_buffer(&self.uniform_buffer, 0, &self.staging);
        }
        for (buffer, range) in &self.stream_writes {
            write(&self.queue, buffer, &self.streamed[range.clone()]);
        }
        if let Some(store) = &mut self.lights
            && !self.light_staging.is_empty()
        {
            store.write(
                &self.device,
                &self.queue,
                &self.light_staging,
                &self.cell_staging,
            );
        }
        let mut encoder = self.device.create_command_encoder(&Default::default());
        for pass in &self.passes {
            let (color_view, depth_view, target, format, flipped) = match pass.target {
                None => (Some(color), Some(depth), screen, self.format, false),
                Some(id) => match self.targets.get(&id) {
                    Some(t) => (
                        t.color.as_ref(),
                        t.depth.as_ref(),
                        t.size,
                        COLOR_FORMAT,
                        true,
                    ),
                    None => continue,
                },
            };
            let whole = pass.viewport == Viewport::full(target.0, target.1);
            let load = |clear: Option<wgpu::Color>| match clear {
                Some(c) if whole => wgpu::LoadOp::Clear(c),
                _ => wgpu::LoadOp::Load,
            };
            // A partial viewport's depth is cleared by the viewport
            // triangle, which also writes depth 1.
            let depth_load = match pass.clear_depth {
                Some(d) if whole => wgpu::LoadOp::Clear(d),
                _ => wgpu::LoadOp::Load,
            };
            let color_attachment = color_view.map(|view| wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: load(pass.clear_color),
                    store: wgpu::StoreOp::Store,
                },
            });
            let attachments = [color_attachment];
            let colors: &[Option<wgpu::RenderPassColorAttachment<'_>>] = if attachments[0].is_some()
            {
                &attachments
            } else {
                &[]
            };
            let mut rp = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("farol pass"),
                color_attachments: colors,
                depth_stencil_attachment: depth_view.map(|view| {
                    wgpu::RenderPassDepthStencilAttachment {
                        view,
                        depth_ops: Some(wgpu::Operations {
                            load: depth_load,
                            store: wgpu::StoreOp::Store,
                        }),
                        stencil_ops: None,
                    }
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            // A texture target is drawn flipped (rows bottom-up, as GL's):
            // its rectangles mirror about the horizontal midline.
            let place = |v: Viewport| -> Viewport {
                if flipped {
                    Viewport {
                        y: target.1.saturating_sub(v.y + v.height),
                        ..v
                    }
                } else {
                    v
                }
            };
            let v = place(pass.viewport);
            // A pass over no pixel draws nothing (wgpu refuses an empty
            // viewport; World::draw makes no such pass).
            if v.is_empty() {
                continue;
            }
            // A partial viewport: its colour (where the target has colour)
            // and its depth cleared by one triangle; depth alone on a target
            // without colour.
            let colour_clear = pass.clear_color.filter(|_| color_view.is_some());
            if !whole && (colour_clear.is_some() || pass.clear_depth.is_some()) {
                // The part of the viewport inside the target.
                let (x, y) = (v.x.min(target.0), v.y.min(target.1));
                let (w, h) = (v.width.min(target.0 - x), v.height.min(target.1 - y));
                if w > 0 && h > 0 {
                    let rect = [x, y, w, h];
                    match colour_clear {
                        Some(c) => {
                            self.viewport_clear
                                .clear(&mut rp, Some(format), rect, target, c)
                        }
                        // (A pass with colour that clears only its depth
                        // over a partial viewport is not cleared: the frame
                        // never asks for one.)
                        None if color_view.is_none() && depth_view.is_some() => {
                            self.viewport_clear.clear(
                                &mut rp,
                                None,
                                rect,
                                target,
                                wgpu::Color::BLACK,
                            );
                        }
                        None => {}
                    }
                }
            }
            // Each draw sets only what differs from the draw before it (a
            // viewport clear sets its own pipeline, hence `None` at first).
            let mut previous: Option<&DrawRecord> = None;
            for d in &self.draws[pass.draws.clone()] {
                if previous.is_none_or(|p| p.viewport != d.viewport) {
                    let v = place(d.viewport);
                    rp.set_viewport(
                        v.x as f32,
                        v.y as f32,
                        v.width as f32,
                        v.height as f32,
                        0.0,
                        1.0,
                    );
                }
                if previous.is_none_or(|p| p.scissor != d.scissor) {
                    let s = d.scissor.map_or(Viewport::full(target.0, target.1), place);
                    let (x, y) = (s.x.min(target.0), s.y.min(target.1));
                    rp.set_scissor_rect(
                        x,
                        y,
                        s.width.min(target.0 - x),
                        s.height.min(target.1 - y),
                    );
                }
                rp.set_bind_group(
                    0,
                    &self.uniform_groups[d.uniform_group].1,
                    &[d.uniform_offset],
                );
                if d.light_buffers
                    && previous.is_none_or(|p| !p.light_buffers || p.bindings != d.bindings)
                    && let Some(store) = &self.lights
                {
                    rp.set_bind_group(2, &store.group, &[]);
                }
                // A run of draws of one material and geometry binds once.
                let b = &self.bindings[d.bindings];
                let last = previous
                    .filter(|p| p.bindings != d.bindings)
                    .map(|p| &self.bindings[p.bindings]);
                let changed = previous.is_none() || last.is_some();
                if changed {
                    if last.is_none_or(|p| p.pipeline != b.pipeline) {
                        rp.set_pipeline(&b.pipeline);
                    }
                    if let Some(texture) = &b.texture
                        && last.is_none_or(|p| p.texture.as_ref() != Some(texture))
                    {
                        rp.set_bind_group(1, texture, &[]);
                    }
                    if last.is_none_or(|p| p.vertices != b.vertices) {
                        rp.set_vertex_buffer(0, b.vertices.slice(..));
                    }
                    for (slot, extra) in b.extra.iter().enumerate() {
                        if let Some(buffer) = extra
                            && last.is_none_or(|p| p.extra[slot].as_ref() != Some(buffer))
                        {
                            rp.set_vertex_buffer(slot as u32 + 1, buffer.slice(..));
                        }
                    }
                    if last.is_none_or(|p| p.indices != b.indices) {
                        rp.set_index_buffer(b.indices.slice(..), wgpu::IndexFormat::Uint32);
                    }
                }
                rp.draw_indexed(d.range.clone(), 0, 0..d.instances);
                previous = Some(d);
            }
        }
        self.queue.submit([encoder.finish()]);
        if self.cache.collect_garbage().1 > 0 {
            // Groups of several textures hold freed ones' views.
            self.composite.clear();
            self.untextured_composite.clear();
            self.sampled_with.clear();
        }
    }

    /// Makes the GPU copy of a render target.
    fn make_target(&self, t: &RenderTarget) -> GpuTarget {
        let texture = |format, usage, label| {
            self.device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    width: t.width.max(1),
                    height: t.height.max(1),
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let usage = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING;
        let color = t.color.then(|| {
            texture(COLOR_FORMAT, usage, "farol target colour").create_view(&Default::default())
        });
        let depth_texture = t
            .depth
            .then(|| texture(DEPTH_FORMAT, usage, "farol target depth"));
        let depth = depth_texture
            .as_ref()
            .map(|d| d.create_view(&Default::default()));
        let depth_only = depth_texture.as_ref().map(|d| {
            d.create_view(&wgpu::TextureViewDescriptor {
                aspect: wgpu::TextureAspect::DepthOnly,
                ..Default::default()
            })
        });
        let sampled = color.as_ref().map(|view| Sampled {
            group: texture_group(&self.device, &self.layouts, &self.sampler, view),
            view: view.clone(),
        });
        let depth_sampled = depth_only.map(|view| Sampled {
            group: sampler_group(
                &self.device,
                &self.layouts.depth,
                &self.depth_sampler,
                &view,
                "farol target depth",
            ),
            view,
        });
        GpuTarget {
            color,
            depth,
            sampled,
            depth_sampled,
            size: (t.width.max(1), t.height.max(1)),
        }
    }
}

impl Device for WgpuRenderer {
    type Error = WgpuError;

    fn begin_pass(&mut self, pass: &Pass) -> Result<(), WgpuError> {
        self.last_draw = None;
        let target = match pass.target {
            Target::Screen => None,
            Target::Texture(t) => {
                if !self.targets.contains_key(&t.id()) {
                    let made = self.make_target(&t);
                    self.targets.insert(t.id(), made);
                }
                Some(t.id())
            }
        };
        let color = |c: farol_gpu::glam::Vec4| wgpu::Color {
            r: f64::from(c.x),
            g: f64::from(c.y),
            b: f64::from(c.z),
            a: f64::from(c.w),
        };
        self.passes.push(PassRecord {
            target,
            viewport: pass.viewport,
            clear_color: pass.clear_color.map(color),
            clear_depth: pass.clear_depth,
            draws: self.draws.len()..self.draws.len(),
        });
        Ok(())
    }

    fn program_interface(&self, program: ShaderHandle) -> Option<&'static ProgramInterface> {
        self.slots
            .get(Builtin::ALL.len() + program.0 as usize)
            .map(|s| s.interface)
    }

    fn draw(&mut self, draw: &Draw<'_>) -> Result<(), WgpuError> {
        let index = match draw.program {
            ProgramRef::Builtin(b) => b.index(),
            ProgramRef::Custom(h) => {
                let i = Builtin::ALL.len() + h.0 as usize;
                if i >= self.slots.len() {
                    return Err(WgpuError::Validation(format!(
                        "no program registered as shader handle {}",
                        h.0
                    )));
                }
                i
            }
        };
        let (target, flip_y, color) = match self.passes.last().and_then(|p| p.target) {
            None => (self.format, false, true),
            Some(id) => (
                COLOR_FORMAT,
                true,
                self.targets.get(&id).is_some_and(|t| t.color.is_some()),
            ),
        };
        let key = PipelineKey::new(&draw.parameters, target, flip_y, color);
        let slot = &mut self.slots[index];
        let light_buffers = slot
            .program
            .ready(&self.device, slot.interface)?
            .reads_light_buffers()
            && draw.lights.is_some();
        // The block keeps its values from draw to draw: each group is
        // written when its key says it changed (GroupKeys::write).
        let bases = match &draw.lights {
            Some(light) if light_buffers => {
                // The pass's buffers, appended once to the frame's; the
                // block says where they start.
                match self.light_pass {
                    Some((key, l, c)) if key == light.key && key != 0 => {
                        LightBases { light: l, cell: c }
                    }
                    _ => {
                        let l = (self.light_staging.len() / 64) as i32;
                        let c = (self.cell_staging.len() / 4) as i32;
                        self.light_staging.extend_from_slice(light.light_bytes);
                        self.cell_staging.extend_from_slice(light.cell_bytes());
                        // Wandering lights move the grid's size: room kept.
                        farol_gpu::lights::keep_headroom(&mut self.light_staging);
                        farol_gpu::lights::keep_headroom(&mut self.cell_staging);
                        self.light_pass = Some((light.key, l, c));
                        LightBases { light: l, cell: c }
                    }
                }
            }
            _ => LightBases::default(),
        };
        slot.keys.write(&draw.uniforms, bases, &mut slot.block);
        let uniform_offset = self.staging.len() as u32;
        // Up to the last light the draw uses: every program loops over
        // `lights[0..numLights]` only, and the binding's tail reads the next
        // draw's bytes unread (a 2-light draw copies 624 bytes, not 1,520).
        let bytes = slot.block.bytes();
        let interface = slot.interface;
        let block_size = interface.block_layout().size;
        let len = if interface.lights {
            let layout = interface.block_layout();
            let lights = slot
                .block
                .int(UniformId::NUM_LIGHTS)
                .clamp(0, farol_gpu::MAX_LIGHTS as i32) as usize;
            (layout.lights_offset + lights * layout.light_stride).min(bytes.len())
        } else {
            bytes.len()
        };
        self.staging.extend_from_slice(&bytes[..len]);
        let used = len.max(1).div_ceil(self.align) * self.align;
        self.staging.resize(uniform_offset as usize + used, 0);
        // The previous draw's key and geometry: its bindings again.
        let geometry = draw.geometry_key();
        let draw_key = draw.key();
        if let (Some(k), Some((last_key, last_geometry, count)), Some(last)) =
            (draw_key, self.last_draw, self.draws.last())
            && k == last_key
            && geometry == last_geometry
        {
            let record = DrawRecord {
                range: draw.indices.start.min(count)..draw.indices.end.min(count),
                instances: draw.instances,
                uniform_offset,
                ..*last
            };
            self.push_draw(record);
            return Ok(());
        }
        let program = slot.program.ready(&self.device, interface)?;
        let pipeline = program.pipeline(&self.device, &self.layouts, key);
        let reads = program.extra_streams();
        let texture = self.textures_for(index, draw);
        let mesh = self.mesh_for(draw.geometry, draw.image())?;
        let (vertices, indices, count) = (mesh.vertices.clone(), mesh.indices.clone(), mesh.count);
        let (mesh_extra, vertex_count) = (mesh.extra.clone(), mesh.vertex_count);
        // A program that reads a stream the geometry lacks reads zeros
        // (white for colours).
        let lacking = (0..2).any(|i| reads[i] && mesh_extra[i].is_none());
        let zeros_size = (vertex_count * VertexStream::Skin.stride()) as u64;
        if lacking && self.zeros.size() < zeros_size {
            self.zeros = zeros(&self.device, zeros_size);
        }
        let ones_size = (vertex_count * VertexStream::Color.stride()) as u64;
        if reads[2] && mesh_extra[2].is_none() && self.ones.size() < ones_size {
            self.ones = ones(&self.device, &self.queue, ones_size);
        }
        let extra = [0, 1, 2].map(|i| {
            reads[i].then(|| {
                mesh_extra[i].clone().unwrap_or_else(|| {
                    if i == 2 {
                        self.ones.clone()
                    } else {
                        self.zeros.clone()
                    }
                })
            })
        });
        self.bindings.push(Bindings {
            pipeline,
            texture,
            vertices,
            extra,
            indices,
        });
        let record = DrawRecord {
            bindings: self.bindings.len() - 1,
            range: draw.indices.start.min(count)..draw.indices.end.min(count),
            instances: draw.instances,
            uniform_offset,
            uniform_group: self.uniform_group_of(block_size),
            viewport: draw.parameters.viewport,
            scissor: draw.parameters.scissor,
            light_buffers,
        };
        self.push_draw(record);
        self.last_draw = draw_key.map(|k| (k, geometry, count));
        Ok(())
    }
}

/// A vertex buffer of `size` zero bytes (wgpu zeroes new buffers), what a
/// program reads for a stream the geometry lacks.
fn zeros(device: &wgpu::Device, size: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("farol zero stream"),
        size: size.next_power_of_two().max(256),
        usage: wgpu::BufferUsages::VERTEX,
        mapped_at_creation: false,
    })
}

/// A vertex buffer of at least `size` bytes of `f32` ones: white colours.
fn ones(device: &wgpu::Device, queue: &wgpu::Queue, size: u64) -> wgpu::Buffer {
    let size = size.next_power_of_two().max(256);
    let words = vec![1.0f32; size as usize / 4];
    make(
        device,
        queue,
        "farol white colours",
        bytemuck::cast_slice(&words),
        wgpu::BufferUsages::VERTEX,
    )
}

/// Refuses a buffer larger than the device's buffer limit.
fn check_size(device: &wgpu::Device, buffer: &Buffer) -> Result<(), WgpuError> {
    let bytes = std::mem::size_of_val(buffer.vertices())
        .max(std::mem::size_of_val(buffer.indices())) as u64;
    let limit = device.limits().max_buffer_size;
    if bytes > limit {
        return Err(WgpuError::Validation(format!(
            "a mesh buffer of {bytes} bytes exceeds this device's limit of {limit} bytes"
        )));
    }
    Ok(())
}

/// Writes `bytes` at the start of `b` (a trailing partial word padded).
fn write(queue: &wgpu::Queue, b: &wgpu::Buffer, bytes: &[u8]) {
    let whole = bytes.len() - bytes.len() % 4;
    queue.write_buffer(b, 0, &bytes[..whole]);
    if whole < bytes.len() {
        let mut tail = [0u8; 4];
        tail[..bytes.len() - whole].copy_from_slice(&bytes[whole..]);
        queue.write_buffer(b, whole as u64, &tail);
    }
}

/// A GPU buffer holding `bytes`. Created unmapped and filled through the
/// queue: a lost device then yields an error, where mapped-at-creation would
/// panic.
fn make(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    label: &str,
    bytes: &[u8],
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    make_with_room(device, queue, label, bytes, 0, usage)
}

/// [`make`] with room for at least `room` bytes (a stream's reserve).
fn make_with_room(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    label: &str,
    bytes: &[u8],
    room: u64,
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    let b = sized(device, label, (bytes.len() as u64).max(room), usage);
    if !bytes.is_empty() {
        write(queue, &b, bytes);
    }
    b
}

/// An empty GPU buffer of at least `size` bytes (a multiple of the copy
/// alignment) that can be written to.
fn sized(device: &wgpu::Device, label: &str, size: u64, usage: wgpu::BufferUsages) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: size.next_multiple_of(wgpu::COPY_BUFFER_ALIGNMENT).max(4),
        usage: usage | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// Uploads a buffer's vertices and indices, refusing one larger than the
/// device's buffer limit.
fn upload_mesh(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    buffer: &Buffer,
) -> Result<GpuMesh, WgpuError> {
    check_size(device, buffer)?;
    let stream = |bytes: Option<&[u8]>, label| {
        bytes.map(|b| make(device, queue, label, b, wgpu::BufferUsages::VERTEX))
    };
    // A stream (rewritten at least once) gets room for what its buffer
    // has reserved, so growing within it needs no new GPU buffer.
    let streamed = buffer.generation() > 0;
    let with_room = |bytes: &[u8], room: usize, label, usage| {
        make_with_room(device, queue, label, bytes, room as u64, usage)
    };
    let room = |capacity: usize, size: usize| if streamed { capacity * size } else { 0 };
    let colors = buffer.colors().map(|c| {
        with_room(
            bytemuck::cast_slice(c),
            room(buffer.color_capacity(), size_of::<farol_gpu::glam::Vec4>()),
            "farol colours",
            wgpu::BufferUsages::VERTEX,
        )
    });
    Ok(GpuMesh {
        color_store: colors.clone(),
        vertices: with_room(
            bytemuck::cast_slice(buffer.vertices()),
            room(buffer.vertex_capacity(), size_of::<farol_gpu::Vertex>()),
            "farol vertices",
            wgpu::BufferUsages::VERTEX,
        ),
        extra: [
            stream(
                buffer.tangents().map(bytemuck::cast_slice),
                "farol tangents",
            ),
            stream(buffer.skin().map(bytemuck::cast_slice), "farol skin"),
            colors,
        ],
        vertex_count: buffer.vertices().len(),
        indices: with_room(
            bytemuck::cast_slice(buffer.indices()),
            room(buffer.index_capacity(), size_of::<u32>()),
            "farol indices",
            wgpu::BufferUsages::INDEX,
        ),
        count: buffer.indices().len() as u32,
        index_generation: buffer.index_generation(),
    })
}

/// Writes kept for submission: bytes, and where each run of them goes.
struct Pending<'a> {
    bytes: &'a mut Vec<u8>,
    writes: &'a mut Vec<(wgpu::Buffer, std::ops::Range<usize>)>,
}

/// Brings a copy up to date with a rewritten (streamed) buffer: written in
/// place at submission while the contents fit, else in new GPU buffers.
fn rewrite_mesh(
    device: &wgpu::Device,
    gpu: &mut GpuMesh,
    buffer: &Buffer,
    pending: Pending<'_>,
) -> Result<(), WgpuError> {
    check_size(device, buffer)?;
    // New GPU buffers are sized for what the buffer has room for, so a
    // stream that grows within its reserve reuses them.
    let limit = device.limits().max_buffer_size;
    let room = |bytes: usize| (bytes as u64).min(limit);
    let mut write = |target: &mut wgpu::Buffer, bytes: &[u8], room: u64, label, usage| {
        if bytes.len() as u64 > target.size() {
            *target = sized(device, label, room.max(bytes.len() as u64), usage);
        }
        if !bytes.is_empty() {
            let start = pending.bytes.len();
            pending.bytes.extend_from_slice(bytes);
            pending
                .writes
                .push((target.clone(), start..pending.bytes.len()));
        }
    };
    write(
        &mut gpu.vertices,
        bytemuck::cast_slice(buffer.vertices()),
        room(buffer.vertex_capacity() * size_of::<farol_gpu::Vertex>()),
        "farol vertices",
        wgpu::BufferUsages::VERTEX,
    );
    // Indices a stream kept (its quads' pattern) are not sent again.
    if gpu.index_generation != buffer.index_generation() {
        write(
            &mut gpu.indices,
            bytemuck::cast_slice(buffer.indices()),
            room(buffer.index_capacity() * size_of::<u32>()),
            "farol indices",
            wgpu::BufferUsages::INDEX,
        );
        gpu.index_generation = buffer.index_generation();
    }
    // Colours stream as the vertices do; their GPU buffer is kept while a
    // rewrite has none (draws then read white).
    gpu.extra[2] = match buffer.colors().map(bytemuck::cast_slice::<_, u8>) {
        Some(bytes) => {
            let store = gpu.color_store.get_or_insert_with(|| {
                sized(device, "farol colours", 4, wgpu::BufferUsages::VERTEX)
            });
            write(
                store,
                bytes,
                room(buffer.color_capacity() * size_of::<farol_gpu::glam::Vec4>()),
                "farol colours",
                wgpu::BufferUsages::VERTEX,
            );
            Some(store.clone())
        }
        None => None,
    };
    gpu.count = buffer.indices().len() as u32;
    gpu.vertex_count = buffer.vertices().len();
    // A rewrite drops tangents and bone influences.
    gpu.extra[0] = None;
    gpu.extra[1] = None;
    Ok(())
}
