//! The device contract: what OpenGL, wgpu and the CPU reference implement,
//! and nothing more.
//!
//! A device makes resources — geometry from a [`Buffer`], textures from a
//! [`TextureBinding`], render targets from a [`RenderTarget`], programs from
//! a [`ProgramRef`] — on first sight and keeps them, and it answers four
//! calls: [`Device::begin_pass`] (bind a target, clear it), [`Device::draw`]
//! (one draw with explicit [`DrawParameters`], as Fyrox's `DrawParameters`
//! and three-d's `RenderStates`), [`Device::end_pass`] (where a device
//! submits; by default nothing) and [`Device::program_interface`] (a user's
//! program's interface, which the frame reads to refuse what it cannot
//! draw). Everything else — which passes a frame has,
//! what they clear, the order of the draws, which program and which states a
//! material selects — is decided once, in core (`World::draw`).

use std::ops::Range;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use glam::Vec4;

use crate::geometry::Buffer;
use crate::groups::DrawUniforms;
use crate::lights::LightBuffers;
use crate::program::{Builtin, ProgramInterface, SamplerKind};
use crate::shader::ShaderHandle;
use crate::texture::{ImageRef, Sampler};

/// The largest render target (and shadow map) side farol makes: every device
/// wgpu runs on takes 8192.
pub const MAX_TARGET_SIZE: u32 = 8192;

/// Whether a target of `width × height` can be made: each side 1 to
/// [`MAX_TARGET_SIZE`] (a shadow map, a framebuffer).
pub fn target_size_ok(width: u32, height: u32) -> bool {
    (1..=MAX_TARGET_SIZE).contains(&width) && (1..=MAX_TARGET_SIZE).contains(&height)
}

/// A rectangle of the render target, in pixels, origin at the top-left corner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Viewport {
    /// Left edge.
    pub x: u32,
    /// Top edge.
    pub y: u32,
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
}

impl Viewport {
    /// A viewport covering a whole `width × height` target.
    pub const fn full(width: u32, height: u32) -> Self {
        Self {
            x: 0,
            y: 0,
            width,
            height,
        }
    }

    /// Whether it covers no pixel (a minimized window's): a pass over it
    /// draws nothing, and `World::draw` makes none.
    pub const fn is_empty(&self) -> bool {
        self.width == 0 || self.height == 0
    }

    /// Width over height (1 for an empty viewport, so a minimized window never
    /// produces a NaN projection).
    pub fn aspect(&self) -> f32 {
        if self.width == 0 || self.height == 0 {
            1.0
        } else {
            self.width as f32 / self.height as f32
        }
    }
}

/// The depth comparison a fragment must pass (GL's `glDepthFunc`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum DepthTest {
    /// Always passes: no depth test.
    Always,
    /// Passes when nearer than what is stored (the course's default).
    #[default]
    Less,
    /// Passes when nearer or equal (a skybox drawn at the far plane).
    LessEqual,
    /// Passes when equal (a second pass over the same geometry).
    Equal,
    /// Passes when farther.
    Greater,
}

/// Which faces are culled; front faces wind counter-clockwise.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Cull {
    /// Both faces are drawn.
    None,
    /// Back faces are culled (the course's default).
    #[default]
    Back,
    /// Front faces are culled (shadow maps, a skybox seen from inside).
    Front,
}

/// How a fragment's colour combines with the target's: the course's
/// `glBlendFunc` factors, the same for colour and alpha.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Blend {
    /// No blending: the fragment replaces the target.
    Opaque,
    /// `(SRC_ALPHA, ONE_MINUS_SRC_ALPHA)` (the course's default).
    #[default]
    Alpha,
    /// `(SRC_ALPHA, ONE)`.
    Add,
    /// `(ZERO, SRC_COLOR)`.
    Multiply,
}

/// Every fixed-function state of one draw, given explicitly: a device sets
/// exactly these and assumes nothing from the draw before.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct DrawParameters {
    /// The depth test.
    pub depth_test: DepthTest,
    /// Whether passing fragments write depth.
    pub depth_write: bool,
    /// Face culling.
    pub cull: Cull,
    /// Blending.
    pub blend: Blend,
    /// Whether colour is written at all (`false`: depth only).
    pub color_write: bool,
    /// The viewport, top-left origin, pixels.
    pub viewport: Viewport,
    /// Fragments outside this rectangle are discarded (`None`: no scissor).
    pub scissor: Option<Viewport>,
}

impl DrawParameters {
    /// The course's states over `viewport`: `LESS` depth test with writes,
    /// back faces culled, alpha blending, colour written, no scissor.
    pub fn new(viewport: Viewport) -> Self {
        Self {
            depth_test: DepthTest::Less,
            depth_write: true,
            cull: Cull::Back,
            blend: Blend::Alpha,
            color_write: true,
            viewport,
            scissor: None,
        }
    }
}

/// Names a [`RenderTarget`]; devices key their copies by it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TargetId(u64);

/// A texture a pass renders into and later draws sample: its size and
/// attachments (RGBA8 UNORM colour, sampleable; 32-bit float depth). A
/// device makes it the first time it sees its id and keeps it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct RenderTarget {
    id: TargetId,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Whether it has a colour attachment.
    pub color: bool,
    /// Whether it has a depth attachment.
    pub depth: bool,
}

impl RenderTarget {
    /// A new target (an id no other target has) with colour and depth.
    pub fn new(width: u32, height: u32) -> Self {
        Self::with_attachments(width, height, true, true)
    }

    /// A new target with the attachments asked for (a shadow map: depth only).
    pub fn with_attachments(width: u32, height: u32, color: bool, depth: bool) -> Self {
        static NEXT: AtomicU64 = AtomicU64::new(1);
        Self {
            id: TargetId(NEXT.fetch_add(1, Ordering::Relaxed)),
            width,
            height,
            color,
            depth,
        }
    }

    /// The course's `Framebuffer(color, depth)`, checked: a new target
    /// with the attachments asked for, refused with no attachment or a side
    /// of 0 or over [`MAX_TARGET_SIZE`].
    pub fn framebuffer(
        width: u32,
        height: u32,
        color: bool,
        depth: bool,
    ) -> Result<Self, FramebufferError> {
        let target = Self::with_attachments(width, height, color, depth);
        target.check()?;
        Ok(target)
    }

    /// Whether the target can be made: an attachment, each side 1 to
    /// [`MAX_TARGET_SIZE`]. `World::draw` skips a
    /// camera whose target fails, with one warning.
    pub fn check(&self) -> Result<(), FramebufferError> {
        if !self.color && !self.depth {
            return Err(FramebufferError::NoAttachment);
        }
        if target_size_ok(self.width, self.height) {
            Ok(())
        } else {
            Err(FramebufferError::Size {
                width: self.width,
                height: self.height,
            })
        }
    }

    /// Its id.
    pub fn id(&self) -> TargetId {
        self.id
    }
}

/// Why a framebuffer cannot be made ([`RenderTarget::framebuffer`],
/// [`RenderTarget::check`]).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FramebufferError {
    /// Neither a colour nor a depth attachment.
    #[error("a framebuffer needs a colour or a depth attachment; this one has neither")]
    NoAttachment,
    /// A side of 0 or over [`MAX_TARGET_SIZE`].
    #[error(
        "framebuffer size {width} × {height} is out of range: each side must be 1 to {}",
        MAX_TARGET_SIZE
    )]
    Size {
        /// Width asked for.
        width: u32,
        /// Height asked for.
        height: u32,
    },
}

/// A draw the frame refuses rather than draw wrong in silence
/// (`World::draw`); every device's error holds it.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FrameError {
    /// A posed model's skinned mesh given a program that cannot skin: a
    /// built-in one with no skinned variant, or a shader of the user's whose
    /// interface does not skin ([`ProgramInterface::skins`]). It would be
    /// drawn in its bind pose.
    #[error(
        "model `{model}`: its mesh is skinned and posed, but program `{program}` cannot skin \
         (the model would be drawn in its bind pose); draw it with the lighting, unlit or \
         depth-only program, or a shader of its own that declares `animMatrices` and reads \
         `vboneIndices`"
    )]
    CannotSkin {
        /// The model's name.
        model: String,
        /// The program's name ([`Builtin::name`], or a user program's
        /// interface's [`ProgramInterface::name`]).
        program: &'static str,
    },
    /// A model drawn with a normal map whose buffer has no tangents: the
    /// normal map's frame would be built from zeros (NaN normals).
    #[error(
        "model `{model}`: its material has a normal map, but a buffer it draws has no tangents \
         (the normal map would turn its normals into NaN); give the mesh file `<tangents>` or \
         compute them with `Buffer::with_computed_tangents`"
    )]
    NoTangents {
        /// The model's name.
        model: String,
    },
    /// A sky box whose mesh is skinned (a skeleton and buffers with bone
    /// influences): a sky is drawn unposed around the camera, so it would
    /// show its bind pose.
    #[error(
        "sky box `{sky}`: its mesh is skinned, but a sky box is drawn unposed around the camera \
         (it would show its bind pose); give the sky a mesh without bones"
    )]
    SkinnedSky {
        /// The sky box entity's name.
        sky: String,
    },
}

/// The course's name for a render target: colour and depth attachments a
/// camera draws into (`Camera::set_framebuffer`) and later draws
/// sample (`TextureSource::Target`, `TextureSource::TargetDepth`).
pub type Framebuffer = RenderTarget;

/// Where a pass draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Target {
    /// What the device presents or reads back: a window's surface, an
    /// offscreen image.
    Screen,
    /// A texture.
    Texture(RenderTarget),
}

/// One pass: a target, the rectangle drawn, and what is cleared first.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pass {
    /// Where it draws.
    pub target: Target,
    /// The rectangle it covers (and clears), top-left origin.
    pub viewport: Viewport,
    /// Colour the viewport is cleared to (`None`: kept).
    pub clear_color: Option<Vec4>,
    /// Depth the viewport is cleared to (`None`: kept).
    pub clear_depth: Option<f32>,
}

/// Which program a draw runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ProgramRef {
    /// One farol ships; every device has it.
    Builtin(Builtin),
    /// One the user registered with the device (its interface was checked then).
    Custom(ShaderHandle),
}

pub use crate::program::MAX_TEXTURES;

/// What a draw's texture slot (a sampler's unit) reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TextureBinding<'a> {
    /// Nothing: the slot reads white (also what an image that failed to
    /// load reads, warned once).
    #[default]
    None,
    /// A 2D image (a file or pixels in memory), loaded (and mipmapped) once
    /// per path or pixels, read through a sampler ([`Sampler::COURSE`]
    /// unless the material says otherwise).
    Image(ImageRef<'a>, Sampler),
    /// A render target's colour, once a pass has drawn into it.
    Target(RenderTarget),
    /// A render target's depth (read by a depth sampler: nearest, one
    /// level, `v = 0` its bottom row as for its colour), once a pass has
    /// drawn into it.
    TargetDepth(RenderTarget),
    /// A cube map's six faces, in the course's order (left, right, front,
    /// back, top, bottom; see [`crate::texture::load_cube`]).
    Cube(&'a [std::path::PathBuf; 6]),
}

impl TextureBinding<'_> {
    /// The binding by address: a kind and the image's, faces' or target's
    /// identity. Equal for the same binding while what it borrows lives (a
    /// pass); unlike `==`, it never compares paths' text.
    #[inline]
    pub fn identity(&self) -> (u8, u64) {
        match *self {
            Self::None => (0, 0),
            Self::Image(image, sampler) => {
                let (kind, n) = image.identity();
                // Addresses and ids stay below 2⁴⁸: the sampler above.
                (kind, n ^ (u64::from(sampler.code()) << 48))
            }
            Self::Target(t) => (2, t.id().0),
            Self::TargetDepth(t) => (3, t.id().0),
            Self::Cube(faces) => (4, std::ptr::from_ref(faces) as u64),
        }
    }
}

/// What a sampler reads: the sampler fallback table, the one rule every
/// device follows ([`sampler_reads`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SamplerRead<'a> {
    /// A 2D image (white, for its kind, if it fails to load; warned once),
    /// and the sampler that reads it.
    Image(ImageRef<'a>, Sampler),
    /// A render target's colour (white before its first pass).
    Target(RenderTarget),
    /// A render target's depth (depth 1 before its first pass).
    TargetDepth(RenderTarget),
    /// A cube map's faces (a white cube if they fail to load).
    Cube(&'a [std::path::PathBuf; 6]),
    /// White of the sampler's kind: a white 2D texture, a white cube, or
    /// depth 1 (which every depth compare passes).
    White,
}

/// What a sampler of `kind` reads for `binding`: a 2D sampler reads an
/// image or a target's colour, a cube sampler a cube map, a depth sampler
/// a target's depth; an empty slot, or a binding of another kind, reads
/// white of the sampler's kind.
///
/// A device may leave an empty slot unbound for a built-in program (GL
/// does: on llvmpipe a bound texture costs even unsampled): each built-in
/// samples a slot only when its material group's `use*` uniform says the
/// slot is filled, so none reads an empty one. A user's program may sample
/// any slot it declares, so every device binds it what this table says.
///
/// | sampler \ binding | `None` | `Image` | `Target` | `TargetDepth` | `Cube` |
/// |---|---|---|---|---|---|
/// | `Texture2D` | white | the image | the colour | white | white |
/// | `Cube` | white cube | white cube | white cube | white cube | the cube |
/// | `Depth` | depth 1 | depth 1 | depth 1 | the depth | depth 1 |
#[inline]
pub fn sampler_reads<'a>(kind: SamplerKind, binding: &TextureBinding<'a>) -> SamplerRead<'a> {
    match (kind, *binding) {
        (SamplerKind::Texture2D, TextureBinding::Image(image, sampler)) => {
            SamplerRead::Image(image, sampler)
        }
        (SamplerKind::Texture2D, TextureBinding::Target(t)) => SamplerRead::Target(t),
        (SamplerKind::Cube, TextureBinding::Cube(faces)) => SamplerRead::Cube(faces),
        (SamplerKind::Depth, TextureBinding::TargetDepth(t)) => SamplerRead::TargetDepth(t),
        _ => SamplerRead::White,
    }
}

/// One draw, as data: explicit states, a program, its uniform groups, the
/// light buffers, its textures by unit, and the geometry. A device writes
/// what it is given and never calls back into the scene.
#[derive(Debug, Clone)]
pub struct Draw<'a> {
    /// Fixed-function states.
    pub parameters: DrawParameters,
    /// The program.
    pub program: ProgramRef,
    /// The uniform values, in their three groups; a device writes them by
    /// [`crate::groups::GroupKeys::write`].
    pub uniforms: DrawUniforms<'a>,
    /// The pass's light buffers, when it has them (a clustered program
    /// reads them; the others ignore them).
    pub lights: Option<LightBuffers<'a>>,
    /// Textures by unit.
    pub textures: [TextureBinding<'a>; MAX_TEXTURES],
    /// The geometry: its vertices and indices.
    pub geometry: &'a Arc<Buffer>,
    /// The indices drawn.
    pub indices: Range<u32>,
    /// Instances drawn (1: not instanced).
    pub instances: u32,
    /// The run of draws it belongs to ([`Draw::next_run`]; 0: none). Draws
    /// of one run differ only in their geometry and their draw group
    /// (`model`, `bone_matrices`): their pass, material, program,
    /// states and textures are the same, so the run is their [`DrawKey`]
    /// and a device compares one number instead of those values.
    /// `World::draw` makes one run of each material's run of draws.
    pub run: u64,
}

/// What decides a draw's fixed-function states, program and textures: its
/// pass and material (their groups' keys), program, states and textures (by
/// address, [`TextureBinding::identity`]). A device that sees the previous
/// draw's key again need set none of them again ([`Draw::key`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DrawKey {
    /// A run of draws ([`Draw::run`]): what its first draw decided.
    Run(u64),
    /// A draw of no run, by its values.
    Values {
        /// The frame group's key: its pass.
        frame: u64,
        /// The material group's key.
        material: u64,
        /// The program.
        program: ProgramRef,
        /// The fixed-function states.
        parameters: DrawParameters,
        /// The textures ([`TextureBinding::identity`]).
        textures: [(u8, u64); MAX_TEXTURES],
    },
}

/// A draw's geometry as a device keys its copy of it: the buffer's id and
/// generation, and the address of [`Draw::image`] (0 without one), which
/// the device's cache records with the buffer.
pub type GeometryKey = (crate::geometry::BufferId, u64, usize);

impl<'a> Draw<'a> {
    /// The 2D image on unit 0, if any: the colour texture.
    #[inline]
    pub fn image(&self) -> Option<ImageRef<'a>> {
        match self.textures[0] {
            TextureBinding::Image(image, _) => Some(image),
            _ => None,
        }
    }

    /// Its [`GeometryKey`].
    #[inline]
    pub fn geometry_key(&self) -> GeometryKey {
        (
            self.geometry.id(),
            self.geometry.generation(),
            // Addresses stay below 2⁵⁶ and ids far below: the kind on top
            // keeps a file's and pixels' keys apart.
            self.image().map_or(0, |image| {
                let (kind, n) = image.identity();
                (n ^ (u64::from(kind) << 56)) as usize
            }),
        )
    }

    /// A run number no run has had yet (never 0), for [`Draw::run`].
    pub fn next_run() -> u64 {
        static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
        NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
    }

    /// Its [`DrawKey`]: its run's, or its values' (`None` when a group's
    /// key is 0: its values may change unseen).
    #[inline]
    pub fn key(&self) -> Option<DrawKey> {
        if self.run != 0 {
            return Some(DrawKey::Run(self.run));
        }
        let (frame, material) = (self.uniforms.frame.key(), self.uniforms.material.key());
        (frame != 0 && material != 0).then(|| DrawKey::Values {
            frame,
            material,
            program: self.program,
            parameters: self.parameters,
            textures: self.textures.map(|t| t.identity()),
        })
    }

    /// The interface of a built-in program (`None` for a custom one: the
    /// device knows its interface).
    pub fn builtin_interface(&self) -> Option<&'static ProgramInterface> {
        match self.program {
            ProgramRef::Builtin(b) => Some(b.interface()),
            ProgramRef::Custom(_) => None,
        }
    }
}

/// What OpenGL, wgpu and the reference implement. `World::draw`
/// calls it: for each pass `begin_pass`, its draws, `end_pass`.
pub trait Device {
    /// What can go wrong: the device's own errors and the frame's refusals.
    type Error: From<FrameError>;
    /// Binds `pass.target`, sets the viewport and clears what the pass
    /// clears, within the viewport.
    fn begin_pass(&mut self, pass: &Pass) -> Result<(), Self::Error>;
    /// Draws.
    fn draw(&mut self, draw: &Draw<'_>) -> Result<(), Self::Error>;
    /// The interface of the program registered as `program` (`None`: none
    /// is): what `World::draw` checks a draw against before it is
    /// made, as it checks the built-in programs' (a posed skinned mesh
    /// under a program that does not skin is refused, not drawn unposed).
    fn program_interface(&self, program: ShaderHandle) -> Option<&'static ProgramInterface>;
    /// Ends the pass (a device that records may encode it here).
    fn end_pass(&mut self, _pass: &Pass) -> Result<(), Self::Error> {
        Ok(())
    }
}

/// What a device draws: a frame that issues its passes and draws through a
/// [`Device`] (the scene's `World` is one; a test's hand-made frame
/// another). A device's `render` takes any, so that it needs no scene type.
pub trait Frame {
    /// Issues the frame's passes and draws to `device`.
    fn draw<D: Device>(&mut self, device: &mut D) -> Result<(), D::Error>;
}

/// Geometry a device may upload ahead of its first draw (a loaded mesh):
/// each part's buffer and the 2D image it is drawn with, if any, so that a
/// missing texture is an error when the model is loaded, not a warning at
/// its first draw.
pub trait Upload {
    /// Each part's buffer and colour image.
    fn parts(&self) -> impl Iterator<Item = (&Arc<Buffer>, Option<ImageRef<'_>>)>;
}
