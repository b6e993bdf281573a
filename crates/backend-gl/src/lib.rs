//! # farol-gl
//!
//! The OpenGL 3.3 core backend of farol, on [glow] and [glutin]: the course's
//! engine in its faithful, modern form.
//!
//! - [`HeadlessGl`]: a context with no window and no X server — EGL's *device*
//!   platform, a surfaceless current context, rendering into an FBO. On a
//!   machine without a GPU this is Mesa's llvmpipe.
//! - [`window`]: a winit window with a glutin context, vsync, resizes.
//! - [`GlProgram`]: core's [`farol_gpu::Shader`] over a GL program of a
//!   [`farol_gpu::ProgramInterface`]: the uniforms it declares resolved once
//!   at link time, its sampler units set once, and what the driver reports
//!   active checked against it.
//! - [`GlRenderer`]: core's [`farol_gpu::Device`]: the three shipped programs
//!   and custom ones, buffers (a VAO over a VBO per vertex stream, and an IBO)
//!   uploaded once per [`BufferId`](farol_gpu::geometry::BufferId) and rewritten in place
//!   when streamed, textures (2D, cube) loaded once, render targets
//!   ([`TextureTarget`]) made once per id, each freed once nothing alive uses
//!   it ([`farol_gpu::GpuCache`]).
//! - [`ResetWatch`]: context loss on robust contexts (`glGetGraphicsResetStatus`),
//!   checked by the renderer every frame.
//! - [`OffscreenTarget`]: an RGBA8 UNORM colour + 24-bit depth FBO, read back
//!   into an [`image::RgbaImage`] top row first.
//! - [`OffscreenRenderer`]: the three above put together, a world in and an
//!   image out: `OffscreenRenderer::new(w, h)?.render(&mut world)?`.
//!
//! The shipped programs are `shaders/glsl/{lighting,unlit,depth}.{vert,frag}`
//! at the workspace root, one per [`farol_gpu::Builtin`]; `MAX_LIGHTS` is
//! defined into them from farol-core when they are compiled.
//! Headless, on the machine's OpenGL 3.3 (an EGL device, no display needed):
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
//! let mut gl = farol_gl::OffscreenRenderer::new(64, 48)?;
//! let image = gl.render(&mut world)?;
//! assert_eq!(image.get_pixel(32, 24).0, [255, 128, 51, 255]);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod buffer;
mod context;
mod error;
mod offscreen;
mod program;
mod renderer;
mod reset;
mod target;
mod texture;
pub mod window;

pub use window::GlWindowContext;

pub use buffer::GpuBuffer;
pub use context::{DebugLog, GlMessage, HeadlessGl};
pub use error::GlError;
pub use offscreen::OffscreenRenderer;
pub use program::{
    GlProgram, ShaderSource, assemble, builtin_declarations, builtin_defines, builtin_stage_text,
    resolve_includes, with_declarations, with_defines, with_defines_and,
};
pub use renderer::GlRenderer;
pub use reset::{ResetCause, ResetStatusFn, ResetWatch};
pub use target::{OffscreenTarget, TextureTarget};
pub use texture::{GlTexture, load_image};

/// The skinning snippet the skinned programs `#include "skinning.glsl"`:
/// `shaders/glsl/skinning.glsl`.
pub const SKINNING_GLSL: ShaderSource = ShaderSource::new(
    "shaders/glsl/skinning.glsl",
    include_str!("../../../shaders/glsl/skinning.glsl"),
);

/// The shadow lookups the lighting program `#include "shadow.glsl"`s:
/// `shaders/glsl/shadow.glsl`.
pub const SHADOW_GLSL: ShaderSource = ShaderSource::new(
    "shaders/glsl/shadow.glsl",
    include_str!("../../../shaders/glsl/shadow.glsl"),
);

/// The cluster lookup the clustered programs `#include "clusters.glsl"`:
/// `shaders/glsl/clusters.glsl`.
pub const CLUSTERS_GLSL: ShaderSource = ShaderSource::new(
    "shaders/glsl/clusters.glsl",
    include_str!("../../../shaders/glsl/clusters.glsl"),
);

/// Every file a shipped shader may `#include` ([`resolve_includes`]).
pub static GLSL_INCLUDES: [ShaderSource; 3] = [SKINNING_GLSL, SHADOW_GLSL, CLUSTERS_GLSL];

/// The lighting shader's vertex stage, as shipped.
pub const LIGHTING_VERT: ShaderSource = ShaderSource::new(
    "shaders/glsl/lighting.vert",
    include_str!("../../../shaders/glsl/lighting.vert"),
);
/// The lighting shader's fragment stage, as shipped.
pub const LIGHTING_FRAG: ShaderSource = ShaderSource::new(
    "shaders/glsl/lighting.frag",
    include_str!("../../../shaders/glsl/lighting.frag"),
);
/// The unlit program's vertex stage, as shipped.
pub const UNLIT_VERT: ShaderSource = ShaderSource::new(
    "shaders/glsl/unlit.vert",
    include_str!("../../../shaders/glsl/unlit.vert"),
);
/// The unlit program's fragment stage, as shipped.
pub const UNLIT_FRAG: ShaderSource = ShaderSource::new(
    "shaders/glsl/unlit.frag",
    include_str!("../../../shaders/glsl/unlit.frag"),
);
/// The depth-only program's vertex stage, as shipped.
pub const DEPTH_VERT: ShaderSource = ShaderSource::new(
    "shaders/glsl/depth.vert",
    include_str!("../../../shaders/glsl/depth.vert"),
);
/// The depth-only program's fragment stage, as shipped.
pub const DEPTH_FRAG: ShaderSource = ShaderSource::new(
    "shaders/glsl/depth.frag",
    include_str!("../../../shaders/glsl/depth.frag"),
);
/// The skybox's vertex stage, as shipped.
pub const SKYBOX_VERT: ShaderSource = ShaderSource::new(
    "shaders/glsl/skybox.vert",
    include_str!("../../../shaders/glsl/skybox.vert"),
);
/// The skybox's fragment stage, as shipped.
pub const SKYBOX_FRAG: ShaderSource = ShaderSource::new(
    "shaders/glsl/skybox.frag",
    include_str!("../../../shaders/glsl/skybox.frag"),
);

/// The shadow-map viewer's vertex stage, as shipped.
pub const DEPTH_VIEW_VERT: ShaderSource = ShaderSource::new(
    "shaders/glsl/depth_view.vert",
    include_str!("../../../shaders/glsl/depth_view.vert"),
);
/// The shadow-map viewer's fragment stage, as shipped.
pub const DEPTH_VIEW_FRAG: ShaderSource = ShaderSource::new(
    "shaders/glsl/depth_view.frag",
    include_str!("../../../shaders/glsl/depth_view.frag"),
);

/// The debug program's vertex stage, as shipped.
pub const DEBUG_VERT: ShaderSource = ShaderSource::new(
    "shaders/glsl/debug.vert",
    include_str!("../../../shaders/glsl/debug.vert"),
);
/// The debug program's fragment stage, as shipped.
pub const DEBUG_FRAG: ShaderSource = ShaderSource::new(
    "shaders/glsl/debug.frag",
    include_str!("../../../shaders/glsl/debug.frag"),
);

/// The wire program's vertex stage, as shipped.
pub const WIRE_VERT: ShaderSource = ShaderSource::new(
    "shaders/glsl/wire.vert",
    include_str!("../../../shaders/glsl/wire.vert"),
);
/// The wire program's fragment stage, as shipped.
pub const WIRE_FRAG: ShaderSource = ShaderSource::new(
    "shaders/glsl/wire.frag",
    include_str!("../../../shaders/glsl/wire.frag"),
);

/// The shipped GLSL stages of a built-in program: `(vertex, fragment)`.
pub fn builtin_sources(program: farol_gpu::Builtin) -> (ShaderSource, ShaderSource) {
    match program {
        b if b.is_lighting() => (LIGHTING_VERT, LIGHTING_FRAG),
        farol_gpu::Builtin::Unlit | farol_gpu::Builtin::UnlitSkinned => (UNLIT_VERT, UNLIT_FRAG),
        farol_gpu::Builtin::DepthOnly
        | farol_gpu::Builtin::DepthOnlySkinned
        | farol_gpu::Builtin::DepthOnlyMasked
        | farol_gpu::Builtin::DepthOnlyMaskedSkinned => (DEPTH_VERT, DEPTH_FRAG),
        farol_gpu::Builtin::Skybox => (SKYBOX_VERT, SKYBOX_FRAG),
        b if b.is_debug() => (DEBUG_VERT, DEBUG_FRAG),
        farol_gpu::Builtin::Wire | farol_gpu::Builtin::WireSkinned => (WIRE_VERT, WIRE_FRAG),
        _ => (DEPTH_VIEW_VERT, DEPTH_VIEW_FRAG),
    }
}
