//! # farol-core
//!
//! The scene and its frame: the course's [`World`], [`Entity`], [`Model`],
//! [`Mesh`], [`Material`], [`Light`], [`Camera`], [`Billboard`], [`Emitter`],
//! [`Bone`] and [`Framebuffer`], the per-draw [`State`], and
//! [`World::draw`], which turns the scene into draws of plain data for any
//! [`Device`].
//!
//! It stands on two crates it re-exports, so that `farol_core::…` names
//! everything a practice needs: `farol-gpu`, the GPU contract, which knows
//! no scene ([`device`], [`program`], [`uniforms`], [`groups`], [`geometry`],
//! [`texture`]), and `farol-formulas`, the formulas as pure functions
//! ([`lighting::shade`], the oracle of every conformance test; [`clusters`],
//! [`animation`], [`shadow`], [`transform`], [`random`]).
//!
//! Nothing here talks to a GPU. A device implements the [`Device`] contract
//! (begin a pass on a target; one draw with explicit [`DrawParameters`] and
//! its uniforms as keyed groups); [`World::draw`] is the frame, written
//! once: its passes, their clears, the order of the draws, each draw's
//! program, states, textures and uniform groups ([`DrawGroups`]).
//!
//! Practice 6's billboards, particles and emitters are in [`particles`]: an
//! emitter is simulated in fixed steps by [`World::update`] from its own
//! seeded [`Rng`], and drawn as one streamed buffer per camera pass.
//!
//! Practice 9's skeletal animation is evaluated in [`animation`]: keys,
//! bone matrices, the checks, and linear blend skinning on the CPU.
//!
//! Practice 8's shadow map is in [`shadow`]: with shadows on
//! ([`World::set_shadows`]) the frame begins with a depth pass from the first
//! directional light, which the lighting program's shadow variants read.
//!
//! Conventions (as in the course and in OpenGL): right-handed, Y up, cameras look
//! down −Z, matrices are column-major and multiply column vectors (`P · V · M · v`),
//! projections map depth to the OpenGL clip range `[-w, w]`.
//! A world, drawn by the CPU reference (any [`Device`] draws it the same way):
//!
//! ```
//! use std::sync::Arc;
//! use farol_core::glam::{Vec2, Vec3, Vec4};
//! use farol_core::{Buffer, Camera, Entity, Light, Material, Mesh, Vertex, Viewport, World};
//!
//! // One triangle facing the camera, lit from the front.
//! let v = |x: f32, y: f32| Vertex::new(Vec3::new(x, y, 0.0), Vec2::ZERO, Vec3::Z);
//! let triangle = Buffer::new(vec![v(-1.0, -1.0), v(1.0, -1.0), v(0.0, 1.0)], vec![0, 1, 2])?;
//! let mut mesh = Mesh::new();
//! mesh.add_buffer(Arc::new(triangle), Material::with_color(Vec4::new(1.0, 0.5, 0.2, 1.0)));
//! let mut world = World::new();
//! world.add(Entity::model("triangle", Arc::new(mesh)));
//! world.add(Entity::light("sun", Light::directional(Vec3::Z, Vec3::ONE)));
//! let camera = Camera::perspective(60.0, 0.1, 10.0, Viewport::full(64, 48));
//! world.add(Entity::camera("eye", camera).with_position(Vec3::new(0.0, 0.0, 3.0)));
//!
//! let image = farol_reference::ReferenceRenderer::new(64, 48).render(&mut world)?;
//! // The centre is the triangle's colour, lit head-on: orange.
//! assert_eq!(image.get_pixel(32, 24).0, [255, 128, 51, 255]);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub use farol_gpu::{
    device, geometry, gpu_cache, groups, lights, program, shader, texture, uniforms,
};

pub use farol_formulas::{lighting, random, transform};

pub mod animation;
pub mod camera;
pub mod clusters;
pub mod entity;
pub mod light;
pub mod material;
pub mod mesh;
pub mod particles;
pub mod shadow;
pub mod state;
pub mod world;

pub use animation::SkeletonError;
pub use camera::{Camera, Projection, Viewport};
pub use clusters::{ClusterSettings, Clustering, LightGrid};
pub use entity::{DEFAULT_FPS, Entity, EntityId, EntityKind, Model};
pub use farol_gpu::LightBuffers;
pub use farol_gpu::device::{
    Blend, Cull, DepthTest, Device, Draw, DrawKey, DrawParameters, Frame, FrameError, Framebuffer,
    FramebufferError, GeometryKey, MAX_TEXTURES, Pass, ProgramRef, RenderTarget, Target, TargetId,
    TextureBinding, Upload,
};
pub use farol_gpu::glam;
pub use farol_gpu::gpu_cache::GpuCache;
pub use farol_gpu::groups::{DrawUniforms, GroupKeys, LightBases, UniformGroup};
pub use farol_gpu::program::{
    Attribute, Builtin, DebugView, LightingVariant, ProgramInterface, SamplerDecl, SamplerKind,
    VertexStream,
};
pub use farol_gpu::shader::{Location, Shader, ShaderHandle};
pub use farol_gpu::uniforms::{Frequency, MAX_LIGHTS, UniformId, UniformType};
pub use light::{Light, LightError, LightKind};
pub use lighting::{LightUniform, shade};
pub use material::{
    BlendMode, Filter, Image2D, ImageRef, Material, Pixels, Sampler, TextureSource, Wrap,
};
pub use mesh::{
    Bone, Buffer, BufferError, Keyframe, Mesh, MeshPart, Skeleton, StreamIndices, Vertex,
    VertexSkin,
};
pub use particles::{Billboard, Emitter, EmitterError, Particle, Span};
pub use random::Rng;
pub use shadow::{DepthOrtho, ShadowError, ShadowFrame, ShadowSettings};
pub use state::{ActiveLight, State};
pub use transform::Transform;
pub use world::{DrawGroups, ParentError, World};
