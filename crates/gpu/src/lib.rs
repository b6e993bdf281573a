//! # farol-gpu
//!
//! The GPU contract of farol: what OpenGL, wgpu and the CPU reference
//! implement, and nothing of the scene. It knows no World, Material, Light
//! or Camera. It holds:
//!
//! - geometry ([`geometry`]: vertices, their streams, index buffers);
//! - textures ([`texture`]: decoding images as every device uploads them),
//!   render targets and viewports ([`device`]);
//! - the program interfaces ([`program`]) and the uniform vocabulary
//!   ([`uniforms`]);
//! - draws as data ([`Draw`]): explicit states, a program, the uniform
//!   groups ([`groups`]) and the light buffers ([`lights`]);
//! - the rules every device shares: when a uniform group is written
//!   ([`GroupKeys::write`]), which cluster a fragment reads
//!   ([`lights::cluster_at`]), how GPU copies are kept and freed
//!   ([`GpuCache`]).
//!
//! Above it, `farol-core` holds the formulas and the scene, and its
//! `World::draw` turns a scene into [`Draw`]s; below it, each device
//! depends on this crate alone.
//!
//! ```
//! use farol_gpu::{DrawUniforms, GroupKeys, LightBases, Shader, UniformGroup, UniformId};
//! use farol_gpu::uniforms::UniformBlock;
//!
//! // A pass's values, recorded once, with the pass's key ...
//! let mut frame = UniformGroup::new();
//! frame.begin(farol_gpu::groups::next_key());
//! frame.write_vec3(UniformId::AMBIENT, farol_gpu::glam::Vec3::splat(0.2));
//! let (material, draw) = (UniformGroup::new(), UniformGroup::new());
//! let uniforms = DrawUniforms { frame: &frame, material: &material, draw: &draw };
//! // ... written into a program's block by the one skip rule.
//! let mut block = UniformBlock::new();
//! let mut keys = GroupKeys::default();
//! assert!(keys.write(&uniforms, LightBases::default(), &mut block).frame);
//! assert!(!keys.write(&uniforms, LightBases::default(), &mut block).frame);
//! assert_eq!(block.vec3(UniformId::AMBIENT).x, 0.2);
//! ```

pub mod device;
pub mod geometry;
pub mod gpu_cache;
pub mod groups;
pub mod lights;
pub mod program;
pub mod shader;
pub mod texture;
pub mod uniforms;

pub use device::{
    Blend, Cull, DepthTest, Device, Draw, DrawKey, DrawParameters, Frame, FrameError, Framebuffer,
    FramebufferError, GeometryKey, MAX_TEXTURES, Pass, ProgramRef, RenderTarget, SamplerRead,
    Target, TargetId, TextureBinding, Upload, Viewport, sampler_reads,
};
pub use geometry::{Buffer, BufferError, BufferId, StreamIndices, Vertex, VertexSkin};
pub use glam;
pub use gpu_cache::GpuCache;
pub use groups::{DrawUniforms, GroupKeys, LightBases, UniformGroup};
pub use lights::{LightBuffers, LightUniform};
pub use program::{
    Attribute, Builtin, DebugView, LightingVariant, ProgramInterface, SamplerDecl, SamplerKind,
    VertexStream,
};
pub use shader::{Location, Shader, ShaderHandle};
pub use uniforms::{Frequency, MAX_LIGHTS, UniformId, UniformType};
