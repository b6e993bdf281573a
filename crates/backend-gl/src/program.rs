//! A GL program as core's [`Shader`]: locations resolved once at link time.

use std::sync::Arc;

use farol_gpu::glam::{Mat3, Mat4, Vec3, Vec4};
use farol_gpu::groups::Group;
use farol_gpu::uniforms::{MAX_LIGHTS, UniformId, UniformType};
use farol_gpu::{
    Attribute, Draw, GroupKeys, LightBases, Location, ProgramInterface, SamplerKind, Shader,
};
use glow::HasContext;

use crate::error::GlError;

/// A shader stage's source and the file name errors report: shipped ones
/// borrowed from the binary, ones read at run time (hot reload) owned.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ShaderSource {
    /// File name, for errors.
    pub file: std::borrow::Cow<'static, str>,
    /// GLSL text, starting with its `#version` line.
    pub text: std::borrow::Cow<'static, str>,
}

impl ShaderSource {
    /// A source with its file name.
    pub const fn new(file: &'static str, text: &'static str) -> Self {
        Self {
            file: std::borrow::Cow::Borrowed(file),
            text: std::borrow::Cow::Borrowed(text),
        }
    }
    /// A source read at run time.
    pub fn owned(file: impl Into<String>, text: impl Into<String>) -> Self {
        Self {
            file: std::borrow::Cow::Owned(file.into()),
            text: std::borrow::Cow::Owned(text.into()),
        }
    }
}

/// A linked GL program of a [`ProgramInterface`]. Attribute locations are
/// bound before linking to the interface's; every uniform it declares is
/// looked up once, its samplers set to their units once, and what the driver
/// reports active is checked against it.
///
/// A uniform keeps its value in the program object between draws, so the
/// program remembers the last value it wrote at each location of core's
/// layout and skips a write of the same bits: the per-frame values every draw
/// repeats (lights, ambient, the material of a mesh drawn many times) reach
/// the driver once.
pub struct GlProgram {
    gl: Arc<glow::Context>,
    program: glow::Program,
    interface: &'static ProgramInterface,
    locations: Vec<Option<glow::UniformLocation>>,
    /// The last bits written at each location below `shadow.len()`, and
    /// whether anything was written there yet.
    shadow: Vec<Option<[u32; 16]>>,
    /// The keys of the uniform groups it holds ([`GroupKeys::write`]).
    keys: GroupKeys,
    /// Set while the draw group is written: it goes through without a
    /// comparison.
    unshadowed: bool,
    /// Whether it declares the light buffers (a clustered variant).
    reads_light_buffers: bool,
    /// The locations of `mvp`, `modelView` and `normalMatrix` (`u32::MAX`
    /// where unused): written every draw without a look, never shadowed
    /// ([`Shader::write_draw_matrices`]).
    per_draw: [u32; 3],
}

impl std::fmt::Debug for GlProgram {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GlProgram")
            .field("program", &self.program)
            .finish()
    }
}

/// Inserts `#define MAX_LIGHTS n` (from farol-core) after the `#version` line.
pub fn with_defines(text: &str) -> String {
    with_defines_and(text, "")
}

/// [`with_defines`], and `extra` (whole `#define` lines, as
/// [`builtin_defines`] gives) after it.
pub fn with_defines_and(text: &str, extra: &str) -> String {
    assemble(text, extra, "")
}

/// What farol-gl compiles for a stage: its `#version` line, core's
/// `MAX_LIGHTS` and `MAX_BONES`, `extra` (the variant's `#define`s), the
/// `declarations` (a built-in program's, from its interface:
/// [`ProgramInterface::glsl_declarations`]), then `#line 2` and the rest of
/// the file, so that the driver's line numbers are the file's.
pub fn assemble(text: &str, extra: &str, declarations: &str) -> String {
    let define = format!(
        "#define MAX_LIGHTS {MAX_LIGHTS}\n#define MAX_BONES {}\n{extra}{declarations}",
        farol_gpu::uniforms::MAX_BONES
    );
    after_version(text, &define)
}

/// `text` with `block` (whole lines) after its `#version` line, then a
/// `#line` back to the file's second line (before everything, then `#line
/// 1`, for a text without one), so that the driver's line numbers stay
/// the file's.
fn after_version(text: &str, block: &str) -> String {
    match text.split_once('\n') {
        Some((version, rest)) if version.trim_start().starts_with("#version") => {
            format!("{version}\n{block}#line 2\n{rest}")
        }
        _ => format!("{block}#line 1\n{text}"),
    }
}

/// The `#define` lines a built-in program is compiled with besides core's:
/// each of its variant's switches ([`farol_gpu::Builtin::switches`]:
/// `FAROL_MAPS`, `FAROL_SHADOWS`, `FAROL_SHAPED`, `FAROL_SKINNING`,
/// `FAROL_CLUSTERED`), 0 or 1; none for the programs without variants.
pub fn builtin_defines(program: farol_gpu::Builtin) -> String {
    program
        .switches()
        .map(|(name, on)| format!("#define {name} {}\n", u8::from(on)))
        .collect()
}

fn compile(
    gl: &glow::Context,
    stage: u32,
    source: &ShaderSource,
    extra: &str,
    declarations: &str,
) -> Result<glow::Shader, GlError> {
    let name = if stage == glow::VERTEX_SHADER {
        "vertex"
    } else {
        "fragment"
    };
    // SAFETY: a current context; the shader is deleted on failure.
    unsafe {
        let shader = gl.create_shader(stage).map_err(GlError::Gl)?;
        let text = assemble(&source.text, extra, declarations);
        gl.shader_source(shader, &text);
        gl.compile_shader(shader);
        if gl.get_shader_compile_status(shader) {
            Ok(shader)
        } else {
            let log = file_lines(&gl.get_shader_info_log(shader), &source.file, &text);
            gl.delete_shader(shader);
            Err(GlError::Compile {
                file: source.file.to_string(),
                stage: name,
                log,
            })
        }
    }
}

/// A driver's compile log with Mesa's `K:LINE(COLUMN):` (and NVIDIA's
/// `K(LINE) :`) prefixes written as `FILE:LINE:COLUMN:`, as compilers and
/// editors say it; other lines as they are. Source string 0 is `file`; an
/// included file's number is the one its `#line 1 K // farol: FILE` marker
/// in `text` gave it ([`resolve_includes`]).
fn file_lines(log: &str, file: &str, text: &str) -> String {
    let mut files: Vec<&str> = vec![file];
    for line in text.lines() {
        if let Some((_, name)) = line
            .strip_prefix("#line 1 ")
            .and_then(|rest| rest.split_once(" // farol: "))
        {
            files.push(name);
        }
    }
    let name_of = |k: &str| k.parse::<usize>().ok().and_then(|k| files.get(k).copied());
    let mut out = String::with_capacity(log.len());
    for line in log.lines() {
        let rewritten = line.split_once(':').and_then(|(k, rest)| {
            // Mesa: `K:12(3): error: …`
            let file = name_of(k)?;
            let (num, rest) = rest.split_once('(')?;
            let (col, rest) = rest.split_once("):")?;
            let (l, c) = (num.parse::<u32>().ok()?, col.parse::<u32>().ok()?);
            Some(format!("{file}:{l}:{c}:{rest}"))
        });
        let rewritten = rewritten.or_else(|| {
            // NVIDIA: `K(12) : error C…`
            let (k, rest) = line.split_once('(')?;
            let file = name_of(k)?;
            let (num, rest) = rest.split_once(')')?;
            let l = num.parse::<u32>().ok()?;
            Some(format!("{file}:{l}:{}", rest.trim_start_matches(' ')))
        });
        out.push_str(rewritten.as_deref().unwrap_or(line));
        out.push('\n');
    }
    out
}

/// The declarations farol-gl writes into a stage of built-in `program`,
/// from its interface: [`ProgramInterface::glsl_declarations`], the vertex
/// stage's inputs ([`ProgramInterface::glsl_attributes`]), and for the
/// clustered variants' fragment stage the light buffers and their reader
/// ([`farol_gpu::program::glsl_light_buffers`]).
pub fn builtin_declarations(program: farol_gpu::Builtin, vertex: bool) -> String {
    let interface = program.interface();
    let mut declarations = interface.glsl_declarations();
    if vertex {
        declarations += &interface.glsl_attributes();
    } else if program.clustered() == Some(true) {
        declarations += &farol_gpu::program::glsl_light_buffers(interface.lights);
    }
    declarations
}

/// The whole text farol-gl compiles for a stage of built-in `program`
/// from `source` (its shipped file, or an edited one): its `#include`s the
/// shipped files, the variant's defines and the interface's declarations
/// ([`assemble`]). What a tool that compiles the shipped programs itself
/// (the benchmarks' bare program) gives its driver.
pub fn builtin_stage_text(
    program: farol_gpu::Builtin,
    vertex: bool,
    source: &ShaderSource,
) -> Result<String, GlError> {
    let resolved = resolve_includes(source, &mut |s| Ok(s.clone()))?;
    Ok(assemble(
        &resolved.text,
        &builtin_defines(program),
        &builtin_declarations(program, vertex),
    ))
}

/// `source`, a stage of built-in `program`, as a program of the user's
/// would be written: its `#include`s resolved (the shipped files), and the
/// variant's `#define`s and the interface's declarations written after its
/// `#version` line, then `#line 2`. [`GlProgram::new`] compiles it like any
/// user's program (what a test of the interface check, or a probe that
/// edits a declaration, wants).
pub fn with_declarations(
    program: farol_gpu::Builtin,
    vertex: bool,
    source: &ShaderSource,
) -> Result<ShaderSource, GlError> {
    let resolved = resolve_includes(source, &mut |s| Ok(s.clone()))?;
    let declarations = builtin_defines(program) + &builtin_declarations(program, vertex);
    let text = after_version(&resolved.text, &declarations);
    Ok(ShaderSource::owned(source.file.to_string(), text))
}

/// `source` with each `#include "NAME"` line (alone on its line) replaced by
/// the text `load` gives for the shipped include of that name (`file`
/// ending in `/NAME`, from [`crate::GLSL_INCLUDES`]), between a `#line 1 K
/// // farol: FILE` line and a `#line N` back to the including file (`K` the
/// include's source-string number, 1, 2, …; `N` the line after the
/// `#include`): the driver's errors then name the include's file and line
/// (the compile error names them). Not recursive: an included file
/// includes nothing.
pub fn resolve_includes(
    source: &ShaderSource,
    load: &mut dyn FnMut(&ShaderSource) -> Result<ShaderSource, GlError>,
) -> Result<ShaderSource, GlError> {
    if !source.text.contains("#include") {
        return Ok(source.clone());
    }
    let mut out = String::with_capacity(source.text.len() + 1024);
    let mut k = 0;
    // How deep in `#if` blocks the line is: an include there would have
    // its `#line`s skipped with the block, and errors name wrong lines.
    let mut depth = 0usize;
    for (n, line) in source.text.lines().enumerate() {
        let directive = line.trim_start();
        if ["#if", "#ifdef", "#ifndef"]
            .iter()
            .any(|d| directive.split_whitespace().next() == Some(d))
        {
            depth += 1;
        } else if directive.split_whitespace().next() == Some("#endif") {
            depth = depth.saturating_sub(1);
        }
        let Some(name) = farol_gpu::program::include_name(line) else {
            out.push_str(line);
            out.push('\n');
            continue;
        };
        if depth > 0 {
            return Err(GlError::Compile {
                file: source.file.to_string(),
                stage: "include",
                log: format!(
                    "{}:{}: `#include \"{name}\"` inside an #if block: the driver skips the #line lines farol writes around it with the block, and its errors would name the wrong lines; include it outside (an unused function costs nothing)",
                    source.file,
                    n + 1
                ),
            });
        }
        let shipped = crate::GLSL_INCLUDES
            .iter()
            .find(|s| s.file.rsplit('/').next() == Some(name))
            .ok_or_else(|| GlError::Compile {
                file: source.file.to_string(),
                stage: "include",
                log: format!("{}:{}: no shipped include `{name}`", source.file, n + 1),
            })?;
        let included = load(shipped)?;
        k += 1;
        out.push_str(&format!("#line 1 {k} // farol: {}\n", included.file));
        out.push_str(&included.text);
        if !included.text.ends_with('\n') {
            out.push('\n');
        }
        // Back to the including file, at the line after the `#include`
        // (its `#line` counts from the file's line 1 on the `#version` side).
        out.push_str(&format!("#line {} 0\n", n + 2));
    }
    Ok(ShaderSource::owned(source.file.to_string(), out))
}

impl GlProgram {
    /// Compiles and links a program of `interface` and checks it against the
    /// interface; errors carry the driver's log and the file names, and for
    /// the interface, the member.
    pub fn new(
        gl: Arc<glow::Context>,
        interface: &'static ProgramInterface,
        vertex: &ShaderSource,
        fragment: &ShaderSource,
    ) -> Result<Self, GlError> {
        Self::with_extra_defines(gl, interface, vertex, fragment, "", None)
    }

    /// [`GlProgram::new`] with `extra` `#define` lines after core's.
    fn with_extra_defines(
        gl: Arc<glow::Context>,
        interface: &'static ProgramInterface,
        vertex: &ShaderSource,
        fragment: &ShaderSource,
        extra: &str,
        builtin: Option<farol_gpu::Builtin>,
    ) -> Result<Self, GlError> {
        // A built-in program's declarations, from its interface: its one
        // definition (the shipped files declare none of them).
        let (vertex_declarations, fragment_declarations) = match builtin {
            Some(b) => (
                builtin_declarations(b, true),
                builtin_declarations(b, false),
            ),
            None => (String::new(), String::new()),
        };
        let vs = compile(
            &gl,
            glow::VERTEX_SHADER,
            vertex,
            extra,
            &vertex_declarations,
        )?;
        let fs = match compile(
            &gl,
            glow::FRAGMENT_SHADER,
            fragment,
            extra,
            &fragment_declarations,
        ) {
            Ok(fs) => fs,
            Err(e) => {
                // SAFETY: vs was created above.
                unsafe { gl.delete_shader(vs) };
                return Err(e);
            }
        };
        // SAFETY: a current context; shaders are detached and deleted after linking.
        let program = unsafe {
            let program = gl.create_program().map_err(GlError::Gl)?;
            gl.attach_shader(program, vs);
            gl.attach_shader(program, fs);
            for a in Attribute::ALL {
                gl.bind_attrib_location(program, a.location(), a.name());
            }
            gl.link_program(program);
            gl.detach_shader(program, vs);
            gl.detach_shader(program, fs);
            gl.delete_shader(vs);
            gl.delete_shader(fs);
            if !gl.get_program_link_status(program) {
                let log = gl.get_program_info_log(program);
                gl.delete_program(program);
                return Err(GlError::Link {
                    files: format!("{} + {}", vertex.file, fragment.file),
                    log,
                });
            }
            program
        };
        let files = format!("{} + {}", vertex.file, fragment.file);
        let checked = check_interface(&gl, program, interface, &files);
        if let Err(e) = checked {
            // SAFETY: the program was created above.
            unsafe { gl.delete_program(program) };
            return Err(e);
        }
        // SAFETY: the program is linked.
        let locations: Vec<Option<glow::UniformLocation>> = UniformId::all()
            .map(|id| {
                interface
                    .uses(id)
                    .then(|| unsafe { gl.get_uniform_location(program, id.name()) })
                    .flatten()
            })
            .collect();
        // Each sampler reads its unit; set once, here.
        // SAFETY: the program is linked; it is made current, then none is.
        unsafe {
            gl.use_program(Some(program));
            for sampler in interface.samplers {
                if let Some(l) = gl.get_uniform_location(program, sampler.name) {
                    gl.uniform_1_i32(Some(&l), sampler.unit as i32);
                }
            }
            for (name, unit) in [
                (
                    farol_gpu::program::LIGHT_BUFFER,
                    farol_gpu::program::LIGHT_BUFFER_UNIT,
                ),
                (
                    farol_gpu::program::CLUSTER_BUFFER,
                    farol_gpu::program::CLUSTER_BUFFER_UNIT,
                ),
            ] {
                if let Some(l) = gl.get_uniform_location(program, name) {
                    gl.uniform_1_i32(Some(&l), unit as i32);
                }
            }
            gl.use_program(None);
        }
        // Either buffer (the light-count view reads the cluster buffer
        // alone). SAFETY: the program is linked.
        let reads_light_buffers = unsafe {
            [
                farol_gpu::program::LIGHT_BUFFER,
                farol_gpu::program::CLUSTER_BUFFER,
            ]
            .iter()
            .any(|name| gl.get_uniform_location(program, name).is_some())
        };
        // Drivers number locations densely from 0; the shadow covers core's
        // (a location beyond it, or a user's own uniform by name, is written
        // through every time).
        let slots = locations
            .iter()
            .flatten()
            .map(|l| l.0 as usize + 1)
            .max()
            .unwrap_or(0)
            .min(MAX_SHADOWED_LOCATIONS);
        let per_draw = [
            UniformId::MVP,
            UniformId::MODEL_VIEW,
            UniformId::NORMAL_MATRIX,
        ]
        .map(|id| locations[id.index()].as_ref().map_or(u32::MAX, |l| l.0));
        Ok(Self {
            gl,
            program,
            interface,
            locations,
            shadow: vec![None; slots],
            keys: GroupKeys::default(),
            unshadowed: false,
            reads_light_buffers,
            per_draw,
        })
    }

    /// Writes the uniform groups of `draw` that this program does not hold
    /// ([`GroupKeys::write`]: the skip rule every device shares), with the
    /// light buffers' bases at 0 (GL binds one pass's buffers at a time).
    /// The program must be bound.
    #[inline]
    pub fn write_uniforms(&mut self, draw: &Draw<'_>) {
        let mut keys = self.keys;
        keys.write(&draw.uniforms, LightBases::default(), self);
        self.keys = keys;
        self.unshadowed = false;
    }

    /// Whether `bits` differ from the last write at `location` (recording
    /// them); `true` for a location without a shadow.
    #[inline]
    fn changes(&mut self, location: Location, bits: &[u32]) -> bool {
        let Some(slot) = self.shadow.get_mut(location.0 as usize) else {
            return true;
        };
        if self.unshadowed || self.per_draw.contains(&location.0) {
            // Written without looking: what the shadow held is stale now
            // (read first: a per-draw location's is already `None`).
            if slot.is_some() {
                *slot = None;
            }
            return true;
        }
        let mut value = [0u32; 16];
        value[..bits.len()].copy_from_slice(bits);
        if *slot == Some(value) {
            return false;
        }
        *slot = Some(value);
        true
    }

    /// The lighting program shipped with farol.
    pub fn lighting(gl: Arc<glow::Context>) -> Result<Self, GlError> {
        Self::builtin(gl, farol_gpu::Builtin::Lighting)
    }

    /// A program farol ships, from its sources in `shaders/glsl/`; the
    /// lighting program's variants with `#define FAROL_MAPS 0` or `1`
    /// ([`farol_gpu::Builtin::maps`]).
    pub fn builtin(gl: Arc<glow::Context>, program: farol_gpu::Builtin) -> Result<Self, GlError> {
        let (vertex, fragment) = crate::builtin_sources(program);
        Self::builtin_from(gl, program, &vertex, &fragment)
    }

    /// Built-in program `program` from other sources of its stages (a
    /// shader being edited: hot reload), with the defines of its variant
    /// and the declarations of its interface, its `#include`s the shipped
    /// ones, checked against its interface.
    pub fn builtin_from(
        gl: Arc<glow::Context>,
        program: farol_gpu::Builtin,
        vertex: &ShaderSource,
        fragment: &ShaderSource,
    ) -> Result<Self, GlError> {
        Self::builtin_loaded(gl, program, vertex, fragment, &mut |s| Ok(s.clone()))
    }

    /// [`GlProgram::builtin_from`], its `#include`s read through `load`
    /// (given each shipped include; hot reload reads the file edited).
    pub fn builtin_loaded(
        gl: Arc<glow::Context>,
        program: farol_gpu::Builtin,
        vertex: &ShaderSource,
        fragment: &ShaderSource,
        load: &mut dyn FnMut(&ShaderSource) -> Result<ShaderSource, GlError>,
    ) -> Result<Self, GlError> {
        let extra = builtin_defines(program);
        let vertex = resolve_includes(vertex, load)?;
        let fragment = resolve_includes(fragment, load)?;
        Self::with_extra_defines(
            gl,
            program.interface(),
            &vertex,
            &fragment,
            &extra,
            Some(program),
        )
    }

    /// The interface it implements.
    pub fn interface(&self) -> &'static ProgramInterface {
        self.interface
    }

    /// Whether it reads the light buffers (a clustered variant).
    pub fn reads_light_buffers(&self) -> bool {
        self.reads_light_buffers
    }

    /// Makes this the current program (`glUseProgram`).
    pub fn bind(&self) {
        // SAFETY: the program is alive.
        unsafe { self.gl.use_program(Some(self.program)) };
    }

    /// The GL program object.
    pub fn raw(&self) -> glow::Program {
        self.program
    }

    /// The program's active uniforms as GL reports them: `(name, GL type, array size)`.
    pub fn active_uniforms(&self) -> Vec<(String, u32, i32)> {
        // SAFETY: plain queries on a linked program.
        unsafe {
            (0..self.gl.get_active_uniforms(self.program))
                .filter_map(|i| self.gl.get_active_uniform(self.program, i))
                .map(|u| (u.name, u.utype, u.size))
                .collect()
        }
    }
}

impl Drop for GlProgram {
    fn drop(&mut self) {
        // SAFETY: the program belongs to this context.
        unsafe { self.gl.delete_program(self.program) };
    }
}

/// The GL type of a uniform of core's vocabulary.
fn gl_type(ty: UniformType) -> u32 {
    match ty {
        UniformType::Int => glow::INT,
        UniformType::Float => glow::FLOAT,
        UniformType::Vec2 => glow::FLOAT_VEC2,
        UniformType::Vec3 => glow::FLOAT_VEC3,
        UniformType::Vec4 => glow::FLOAT_VEC4,
        UniformType::Mat3 => glow::FLOAT_MAT3,
        UniformType::Mat4 => glow::FLOAT_MAT4,
    }
}

/// The GL type of a sampler kind.
fn gl_sampler_type(kind: SamplerKind) -> u32 {
    match kind {
        SamplerKind::Texture2D | SamplerKind::Depth => glow::SAMPLER_2D,
        SamplerKind::Cube => glow::SAMPLER_CUBE,
    }
}

/// Checks what the linked program reports active against `interface`: every
/// active uniform is one it declares, of the declared type (a sampler of the
/// declared kind), and every active attribute is one it reads. (A declared
/// uniform the program does not use is not reported by GL, and is fine.)
fn check_interface(
    gl: &glow::Context,
    program: glow::Program,
    interface: &ProgramInterface,
    files: &str,
) -> Result<(), GlError> {
    let err = |member: &str, problem: String| GlError::Interface {
        files: files.to_owned(),
        program: interface.name,
        member: member.to_owned(),
        problem,
    };
    // SAFETY: plain queries on a linked program.
    unsafe {
        for i in 0..gl.get_active_uniforms(program) {
            let Some(u) = gl.get_active_uniform(program, i) else {
                continue;
            };
            let name = u.name.strip_suffix("[0]").unwrap_or(&u.name);
            // The clustered variants' buffers (farol_gpu::clusters).
            let buffer = match name {
                farol_gpu::program::LIGHT_BUFFER => Some(glow::SAMPLER_BUFFER),
                farol_gpu::program::CLUSTER_BUFFER => Some(glow::UNSIGNED_INT_SAMPLER_BUFFER),
                _ => None,
            };
            if let Some(ty) = buffer.filter(|_| interface.reads_clusters()) {
                if u.utype != ty {
                    return Err(err(
                        name,
                        format!(
                            "is GL type {:#x}, farol's light buffers are {ty:#x}",
                            u.utype
                        ),
                    ));
                }
                continue;
            }
            if let Some(s) = interface.samplers.iter().find(|s| s.name == name) {
                if u.utype != gl_sampler_type(s.kind) {
                    return Err(err(
                        name,
                        format!(
                            "is GL type {:#x}, the interface says {}",
                            u.utype,
                            s.kind.glsl()
                        ),
                    ));
                }
                continue;
            }
            let Some(id) = UniformId::from_name(name).filter(|id| interface.uses(*id)) else {
                return Err(err(
                    name,
                    format!("is not a uniform of the `{}` interface", interface.name),
                ));
            };
            let len = id.decl().len;
            if u.utype != gl_type(id.ty()) || u.size as usize != len {
                return Err(err(
                    name,
                    format!(
                        "is GL type {:#x} × {}, the interface says {} × {len}",
                        u.utype,
                        u.size,
                        id.ty().glsl()
                    ),
                ));
            }
        }
        for i in 0..gl.get_active_attributes(program) {
            let Some(a) = gl.get_active_attribute(program, i) else {
                continue;
            };
            if a.name.starts_with("gl_") {
                continue;
            }
            if !interface.attributes.iter().any(|x| x.name() == a.name) {
                return Err(err(
                    &a.name,
                    format!(
                        "is not a vertex attribute of the `{}` interface",
                        interface.name
                    ),
                ));
            }
        }
    }
    Ok(())
}

fn native(location: Location) -> glow::UniformLocation {
    glow::NativeUniformLocation(location.0)
}

/// The most uniform locations a program shadows (the lighting program has 56).
const MAX_SHADOWED_LOCATIONS: usize = 1024;

fn bits<const N: usize>(values: [f32; N]) -> [u32; N] {
    values.map(f32::to_bits)
}

/// Uniform writes go to the current program: [`GlProgram::bind`] it first.
impl Shader for GlProgram {
    #[inline]
    fn begin_group(&mut self, group: Group) {
        // The draw's values differ from draw to draw (one model each):
        // comparing them with the last ones would only cost.
        self.unshadowed = group == Group::Draw;
    }
    fn location(&self, name: &str) -> Option<Location> {
        match UniformId::from_name(name) {
            Some(id) => self.uniform_location(id),
            // SAFETY: a query on a linked program (not on the per-draw path).
            None => {
                unsafe { self.gl.get_uniform_location(self.program, name) }.map(|l| Location(l.0))
            }
        }
    }
    #[inline]
    fn uniform_location(&self, id: UniformId) -> Option<Location> {
        self.locations[id.index()].as_ref().map(|l| Location(l.0))
    }
    fn set_int(&mut self, location: Location, value: i32) {
        if self.changes(location, &[value.cast_unsigned()]) {
            // SAFETY: a location of this program; the program is current.
            unsafe { self.gl.uniform_1_i32(Some(&native(location)), value) }
        }
    }
    fn set_float(&mut self, location: Location, value: f32) {
        if self.changes(location, &[value.to_bits()]) {
            // SAFETY: as above.
            unsafe { self.gl.uniform_1_f32(Some(&native(location)), value) }
        }
    }
    fn set_vec3(&mut self, location: Location, v: Vec3) {
        if self.changes(location, &bits(v.to_array())) {
            // SAFETY: as above.
            unsafe {
                self.gl
                    .uniform_3_f32(Some(&native(location)), v.x, v.y, v.z)
            }
        }
    }
    fn set_vec4(&mut self, location: Location, v: Vec4) {
        if self.changes(location, &bits(v.to_array())) {
            // SAFETY: as above.
            unsafe {
                self.gl
                    .uniform_4_f32(Some(&native(location)), v.x, v.y, v.z, v.w)
            }
        }
    }
    #[inline]
    fn set_mat3(&mut self, location: Location, m: &Mat3) {
        let columns = m.to_cols_array();
        if self.changes(location, &bits(columns)) {
            // SAFETY: as above.
            unsafe {
                self.gl
                    .uniform_matrix_3_f32_slice(Some(&native(location)), false, &columns)
            }
        }
    }
    #[inline]
    fn set_mat4(&mut self, location: Location, m: &Mat4) {
        let columns = m.to_cols_array();
        if self.changes(location, &bits(columns)) {
            // SAFETY: as above.
            unsafe {
                self.gl
                    .uniform_matrix_4_f32_slice(Some(&native(location)), false, &columns)
            }
        }
    }
    #[inline]
    fn write_draw_matrices(&mut self, mvp: &Mat4, model_view: &Mat4, normal: &Mat3) {
        // Straight to their locations: they differ from draw to draw, so
        // comparing would only cost, and they are never shadowed.
        let at = |id: UniformId| self.locations[id.index()].as_ref();
        // SAFETY: locations of this program; the program is current.
        unsafe {
            if let Some(l) = at(UniformId::MVP) {
                self.gl
                    .uniform_matrix_4_f32_slice(Some(l), false, &mvp.to_cols_array());
            }
            if let Some(l) = at(UniformId::MODEL_VIEW) {
                self.gl
                    .uniform_matrix_4_f32_slice(Some(l), false, &model_view.to_cols_array());
            }
            if let Some(l) = at(UniformId::NORMAL_MATRIX) {
                self.gl
                    .uniform_matrix_3_f32_slice(Some(l), false, &normal.to_cols_array());
            }
        }
    }
}
