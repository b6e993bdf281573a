//! # farol-wgpu
//!
//! The wgpu backend of farol: the same core contract as `farol-gl`, in WGSL.
//!
//! - [`Gpu`]: instance, adapter, device and queue, headless, on the backend of
//!   your choice ([`BackendChoice`]: Vulkan — lavapipe on a CPU-only machine —,
//!   GL over EGL, or `WGPU_BACKEND`); validation errors are collected.
//! - [`check_interface`]: naga's reflection of a WGSL source checked against
//!   its program's interface (`farol_gpu::ProgramInterface`), member by member.
//! - [`WgpuProgram`]: a shader module whose `Uniforms` struct is its
//!   interface's block. Core writes it through core's CPU-side `UniformBlock` (a
//!   `farol_gpu::Shader`); every draw's block goes into one dynamic-offset
//!   uniform buffer, uploaded with one `write_buffer` per frame.
//! - [`WgpuRenderer`]: core's `farol_gpu::Device`: records the frame's passes
//!   and draws, then encodes one render pass per pass, render targets included.
//! - [`OffscreenTarget`]: `Rgba8Unorm` colour + `Depth32Float`, read back into an
//!   [`image::RgbaImage`] (rows padded to 256 bytes on the GPU, stripped here).
//! - [`OffscreenRenderer`]: a headless `Gpu`, a renderer and a target put
//!   together, a world in and an image out:
//!   `OffscreenRenderer::new(BackendChoice::Vulkan, w, h)?.render(&mut world)?`.
//! - [`window`]: a winit window surface, preferring a non-sRGB format.
//!
//! farol's projections use OpenGL's clip depth (`[-w, w]`); the WGSL vertex
//! stage maps it to wgpu's `[0, w]` (`z' = (z + w) / 2`), which changes nothing
//! that the lighting formula sees.
//! Headless, on wgpu's Vulkan (or `BackendChoice::Gl`):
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
//! let mut wgpu = farol_wgpu::OffscreenRenderer::new(farol_wgpu::BackendChoice::Vulkan, 64, 48)?;
//! let image = wgpu.render(&mut world)?;
//! assert_eq!(image.get_pixel(32, 24).0, [255, 128, 51, 255]);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod clear;
mod device;
mod error;
mod layout;
mod offscreen;
mod program;
mod renderer;
mod target;
mod texture;
pub mod window;

pub use device::{BackendChoice, Gpu, LostFlag};
pub use error::WgpuError;
pub use layout::{check_interface, check_uniform_layout};
pub use offscreen::OffscreenRenderer;
pub use program::{PipelineStates, WgpuProgram};
pub use renderer::{ShippedLoader, WgpuRenderer, builtin_file, builtin_source, builtin_text};
pub use target::{OffscreenTarget, read_texture};
pub use texture::load_image;
/// The wgpu this backend is built on (for code that draws beside it, such as
/// the lab's panel).
pub use wgpu;

/// Every file a shipped WGSL shader may `#include` ([`builtin_text`]):
/// `(file, text)`.
pub const WGSL_INCLUDES: [(&str, &str); 3] = [
    (
        "shaders/wgsl/skinning.wgsl",
        include_str!("../../../shaders/wgsl/skinning.wgsl"),
    ),
    (
        "shaders/wgsl/shadow.wgsl",
        include_str!("../../../shaders/wgsl/shadow.wgsl"),
    ),
    (
        "shaders/wgsl/clusters.wgsl",
        include_str!("../../../shaders/wgsl/clusters.wgsl"),
    ),
];

/// The lighting shader as shipped: `shaders/wgsl/lighting.wgsl`, its `#if`
/// lines unresolved ([`builtin_source`] gives a variant's
/// text, [`preprocess`] resolves them).
pub const LIGHTING_WGSL: &str = include_str!("../../../shaders/wgsl/lighting.wgsl");

/// Its file name, for errors.
pub const LIGHTING_WGSL_FILE: &str = "shaders/wgsl/lighting.wgsl";
/// The unlit program as shipped: `shaders/wgsl/unlit.wgsl`, its `#if`
/// lines unresolved ([`builtin_source`]).
pub const UNLIT_WGSL: &str = include_str!("../../../shaders/wgsl/unlit.wgsl");
/// Its file name, for errors.
pub const UNLIT_WGSL_FILE: &str = "shaders/wgsl/unlit.wgsl";
/// The depth-only program as shipped: `shaders/wgsl/depth.wgsl`.
pub const DEPTH_WGSL: &str = include_str!("../../../shaders/wgsl/depth.wgsl");
/// Its file name, for errors.
pub const DEPTH_WGSL_FILE: &str = "shaders/wgsl/depth.wgsl";

/// The skybox as shipped: `shaders/wgsl/skybox.wgsl`.
pub const SKYBOX_WGSL: &str = include_str!("../../../shaders/wgsl/skybox.wgsl");
/// Its file name, for errors.
pub const SKYBOX_WGSL_FILE: &str = "shaders/wgsl/skybox.wgsl";
/// The shadow-map viewer (`shaders/wgsl/depth_view.wgsl`).
pub const DEPTH_VIEW_WGSL: &str = include_str!("../../../shaders/wgsl/depth_view.wgsl");
/// Its file name, for errors.
pub const DEPTH_VIEW_WGSL_FILE: &str = "shaders/wgsl/depth_view.wgsl";
/// The debug program's WGSL, as shipped (`#if FAROL_SKINNING` unresolved).
pub const DEBUG_WGSL: &str = include_str!("../../../shaders/wgsl/debug.wgsl");
/// Its file, as errors name it.
pub const DEBUG_WGSL_FILE: &str = "shaders/wgsl/debug.wgsl";
/// The wire program's WGSL, as shipped (`#if FAROL_SKINNING` unresolved).
pub const WIRE_WGSL: &str = include_str!("../../../shaders/wgsl/wire.wgsl");
/// Its file, as errors name it.
pub const WIRE_WGSL_FILE: &str = "shaders/wgsl/wire.wgsl";

/// `source` with `const MAX_LIGHTS: u32 = …;` and `const MAX_BONES: u32 =
/// …;` from farol-core appended (WGSL declarations may come in any order).
pub fn with_defines(source: &str) -> String {
    // After the source, so that naga's line numbers are the file's.
    format!(
        "{source}\nconst MAX_LIGHTS: u32 = {}u;\nconst MAX_BONES: u32 = {}u;\n",
        farol_gpu::MAX_LIGHTS,
        farol_gpu::uniforms::MAX_BONES
    )
}

/// naga's `message` about `text` (the module compiled for `file`, as
/// [`builtin_text`] made it) with each `file:LINE:COLUMN` that falls in an
/// appended include written as that include's own `INCLUDE:LINE:COLUMN`,
/// and one in the generated declarations named as such.
pub fn relabel_includes(message: &str, text: &str, file: &str) -> String {
    // Where each appended part starts (its first line, 1-based) and its name.
    let mut parts: Vec<(usize, String)> = Vec::new();
    for (n, line) in text.lines().enumerate() {
        if let Some(rest) = line.strip_prefix("// farol: ") {
            let name = match rest.split_once(", included at ") {
                Some((included, _)) => included.to_owned(),
                None => "(the declarations farol generates from the interface)".to_owned(),
            };
            parts.push((n + 2, name));
        }
    }
    if parts.is_empty() {
        return message.to_owned();
    }
    let prefix = format!("{file}:");
    let mut out = String::with_capacity(message.len());
    let mut rest = message;
    while let Some(at) = rest.find(&prefix) {
        out.push_str(&rest[..at]);
        let after = &rest[at + prefix.len()..];
        let digits = after.bytes().take_while(u8::is_ascii_digit).count();
        let part = after[..digits].parse::<usize>().ok().and_then(|line| {
            parts
                .iter()
                .rev()
                .find(|(start, _)| line >= *start)
                .map(|(start, name)| (line + 1 - start, name))
        });
        match part {
            Some((line, name)) => out.push_str(&format!("{name}:{line}")),
            None => out.push_str(&rest[at..at + prefix.len() + digits]),
        }
        rest = &after[digits..];
    }
    out.push_str(rest);
    out
}

/// Resolves a WGSL source's `#if NAME`, `#else` and `#endif` lines (each
/// alone on its line, nestable) for the `switches` given, keeping the lines
/// of the branches that hold and blank lines in place of the others (so
/// that naga's line numbers stay the file's). A name not given is off.
/// This is WGSL's half of farol's one variant mechanism: the same names,
/// from [`farol_gpu::Builtin::switches`], are `#define`s in GLSL.
pub fn preprocess(source: &str, switches: &[(&str, bool)]) -> String {
    let mut out = String::with_capacity(source.len());
    // Per open #if: (this branch holds, some enclosing branch is off).
    let mut stack: Vec<(bool, bool)> = Vec::new();
    let live = |stack: &[(bool, bool)]| stack.last().is_none_or(|&(on, off)| on && !off);
    for line in source.lines() {
        let t = line.trim();
        if let Some(name) = t.strip_prefix("#if ") {
            let parent_off = !live(&stack);
            let on = switches.iter().any(|(n, v)| *n == name.trim() && *v);
            stack.push((on, parent_off));
            out.push('\n');
        } else if t == "#else" {
            if let Some(top) = stack.last_mut() {
                top.0 = !top.0;
            }
            out.push('\n');
        } else if t == "#endif" {
            stack.pop();
            out.push('\n');
        } else {
            if live(&stack) {
                out.push_str(line);
            }
            out.push('\n');
        }
    }
    out
}
