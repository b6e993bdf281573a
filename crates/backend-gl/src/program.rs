//! A GL program as core's [`Shader`]: locations resolved once at link time.

use std::rc::Rc;

use farol_core::glam::{Mat3, Mat4, Vec3, Vec4};
use farol_core::uniforms::{ATTRIBUTES, MAX_LIGHTS, UniformId};
use farol_core::{Location, Shader};
use glow::HasContext;

use crate::error::GlError;

/// A shader stage's source and the file name errors report.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShaderSource {
    /// File name, for errors.
    pub file: &'static str,
    /// GLSL text, starting with its `#version` line.
    pub text: &'static str,
}

impl ShaderSource {
    /// A source with its file name.
    pub const fn new(file: &'static str, text: &'static str) -> Self {
        Self { file, text }
    }
}

/// A linked GL program. Attribute locations are bound before linking to core's
/// [`ATTRIBUTES`]; every uniform of core's layout is looked up once.
pub struct GlProgram {
    gl: Rc<glow::Context>,
    program: glow::Program,
    locations: Vec<Option<glow::UniformLocation>>,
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
    let define = format!("#define MAX_LIGHTS {MAX_LIGHTS}\n");
    match text.split_once('\n') {
        Some((version, rest)) if version.trim_start().starts_with("#version") => {
            format!("{version}\n{define}#line 2\n{rest}")
        }
        _ => format!("{define}#line 1\n{text}"),
    }
}

fn compile(gl: &glow::Context, stage: u32, source: &ShaderSource) -> Result<glow::Shader, GlError> {
    let name = if stage == glow::VERTEX_SHADER {
        "vertex"
    } else {
        "fragment"
    };
    // SAFETY: a current context; the shader is deleted on failure.
    unsafe {
        let shader = gl.create_shader(stage).map_err(GlError::Gl)?;
        gl.shader_source(shader, &with_defines(source.text));
        gl.compile_shader(shader);
        if gl.get_shader_compile_status(shader) {
            Ok(shader)
        } else {
            let log = gl.get_shader_info_log(shader);
            gl.delete_shader(shader);
            Err(GlError::Compile {
                file: source.file.to_owned(),
                stage: name,
                log,
            })
        }
    }
}

impl GlProgram {
    /// Compiles and links a program; errors carry the driver's log and the file names.
    pub fn new(
        gl: Rc<glow::Context>,
        vertex: &ShaderSource,
        fragment: &ShaderSource,
    ) -> Result<Self, GlError> {
        let vs = compile(&gl, glow::VERTEX_SHADER, vertex)?;
        let fs = match compile(&gl, glow::FRAGMENT_SHADER, fragment) {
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
            for a in ATTRIBUTES {
                gl.bind_attrib_location(program, a.location, a.name);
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
        // SAFETY: the program is linked.
        let locations = UniformId::all()
            .map(|id| unsafe { gl.get_uniform_location(program, id.name()) })
            .collect();
        Ok(Self {
            gl,
            program,
            locations,
        })
    }

    /// The lighting program shipped with farol.
    pub fn lighting(gl: Rc<glow::Context>) -> Result<Self, GlError> {
        Self::new(gl, &crate::LIGHTING_VERT, &crate::LIGHTING_FRAG)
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

fn native(location: Location) -> glow::UniformLocation {
    glow::NativeUniformLocation(location.0)
}

/// Uniform writes go to the current program: [`GlProgram::bind`] it first.
impl Shader for GlProgram {
    fn location(&self, name: &str) -> Option<Location> {
        match UniformId::from_name(name) {
            Some(id) => self.uniform_location(id),
            // SAFETY: a query on a linked program (not on the per-draw path).
            None => {
                unsafe { self.gl.get_uniform_location(self.program, name) }.map(|l| Location(l.0))
            }
        }
    }
    fn uniform_location(&self, id: UniformId) -> Option<Location> {
        self.locations[id.index()].as_ref().map(|l| Location(l.0))
    }
    fn set_int(&mut self, location: Location, value: i32) {
        // SAFETY: a location of this program; the program is current.
        unsafe { self.gl.uniform_1_i32(Some(&native(location)), value) }
    }
    fn set_float(&mut self, location: Location, value: f32) {
        // SAFETY: as above.
        unsafe { self.gl.uniform_1_f32(Some(&native(location)), value) }
    }
    fn set_vec3(&mut self, location: Location, v: Vec3) {
        // SAFETY: as above.
        unsafe {
            self.gl
                .uniform_3_f32(Some(&native(location)), v.x, v.y, v.z)
        }
    }
    fn set_vec4(&mut self, location: Location, v: Vec4) {
        // SAFETY: as above.
        unsafe {
            self.gl
                .uniform_4_f32(Some(&native(location)), v.x, v.y, v.z, v.w)
        }
    }
    fn set_mat3(&mut self, location: Location, m: &Mat3) {
        // SAFETY: as above.
        unsafe {
            self.gl
                .uniform_matrix_3_f32_slice(Some(&native(location)), false, &m.to_cols_array())
        }
    }
    fn set_mat4(&mut self, location: Location, m: &Mat4) {
        // SAFETY: as above.
        unsafe {
            self.gl
                .uniform_matrix_4_f32_slice(Some(&native(location)), false, &m.to_cols_array())
        }
    }
}
