//! The seed's program: farol's first lighting shader (commit `2aa5f8d`,
//! `crates/bench/seed/`, kept as it was: the course's Practice-5 loop and
//! nothing else), compiled with `lights[N]` sized to the world's lights as
//! a student's program would be, the mesh uploaded by hand and its uniforms
//! written by hand every frame. The peers' baseline (`cargo xtask
//! bench-peers`, BENCHMARKS.md), separate from [`crate::bare`], which draws
//! with farol's shader.

use std::sync::Arc;

use anyhow::{Context, Result, anyhow};
use farol_core::World;
use glow::HasContext;

use crate::FrameRunner;
use crate::bare::{
    GL_NAMES, HandFrame, HandMesh, clear_for_models, draw_models, hand_mesh, material_uniforms,
    upload_mesh,
};

/// The seed's vertex stage, verbatim.
pub const SEED_VERT: &str = include_str!("../seed/lighting.vert");
/// The seed's fragment stage, verbatim.
pub const SEED_FRAG: &str = include_str!("../seed/lighting.frag");

/// The seed's program on GL, drawing every model of a world with its first
/// mesh under all of its enabled lights.
pub struct SeedGl {
    gl: Arc<glow::Context>,
    ctx: farol_gl::HeadlessGl,
    program: glow::Program,
    vao: glow::VertexArray,
    count: i32,
    fbo: farol_gl::OffscreenTarget,
    mesh: HandMesh,
    /// mvp, modelView, normalMatrix, ambient, numLights, materialColor,
    /// shininess, useTexture, texSampler, then per light vector, color,
    /// linearAtt.
    loc: Vec<Option<glow::UniformLocation>>,
    /// The camera and the lights, read from the world each frame.
    frame: HandFrame,
}

impl SeedGl {
    /// Compiles the seed's shader with `MAX_LIGHTS` the world's light count
    /// (at least 1) and uploads the world's first mesh.
    pub fn new(world: &World) -> Result<Self> {
        Self::with_array(world, world.lights().len().max(1))
    }

    /// [`SeedGl::new`] with `lights[size]` whatever the count (`MAX_LIGHTS`
    /// `size`, at least 1; a frame draws the first `size` lights): with 16,
    /// farol's array.
    pub fn with_array(world: &World, size: usize) -> Result<Self> {
        let mesh = hand_mesh(world)?;
        let n = size.max(1);
        let ctx = farol_gl::HeadlessGl::new()?;
        let gl = ctx.gl.clone();
        let fbo = farol_gl::OffscreenTarget::new(gl.clone(), mesh.size.0, mesh.size.1)?;
        // SAFETY: a current context; plain object creation.
        unsafe {
            let compile = |stage, src: &str| -> Result<glow::Shader> {
                let s = gl.create_shader(stage).map_err(|e| anyhow!(e))?;
                // The seed's backend put MAX_LIGHTS after the #version line.
                let (version, body) = src.split_once('\n').context("an empty shader")?;
                let src = format!("{version}\n#define MAX_LIGHTS {n}\n{body}");
                gl.shader_source(s, &src);
                gl.compile_shader(s);
                if !gl.get_shader_compile_status(s) {
                    return Err(anyhow!(gl.get_shader_info_log(s)));
                }
                Ok(s)
            };
            let program = gl.create_program().map_err(|e| anyhow!(e))?;
            gl.attach_shader(program, compile(glow::VERTEX_SHADER, SEED_VERT)?);
            gl.attach_shader(program, compile(glow::FRAGMENT_SHADER, SEED_FRAG)?);
            for (i, name) in ["vpos", "vtex", "vnormal"].iter().enumerate() {
                gl.bind_attrib_location(program, i as u32, name);
            }
            gl.link_program(program);
            if !gl.get_program_link_status(program) {
                return Err(anyhow!(gl.get_program_info_log(program)));
            }
            let mut names: Vec<String> = GL_NAMES.iter().map(|s| (*s).to_owned()).collect();
            for i in 0..n {
                for f in ["vector", "color", "linearAtt"] {
                    names.push(format!("lights[{i}].{f}"));
                }
            }
            let loc = names
                .iter()
                .map(|n| gl.get_uniform_location(program, n))
                .collect();
            let vao = upload_mesh(&gl, &mesh)?;
            Ok(Self {
                count: mesh.indices.len() as i32,
                gl,
                ctx,
                program,
                vao,
                fbo,
                mesh,
                loc,
                frame: HandFrame::new(n),
            })
        }
    }
}

impl FrameRunner for SeedGl {
    fn frame(&mut self, world: &mut World) -> Result<()> {
        self.ctx.make_current()?;
        self.frame.read(world)?;
        let (gl, m, f, l) = (&self.gl, &self.mesh, &self.frame, &self.loc);
        self.fbo.bind();
        // SAFETY: objects of this context; locations of this program.
        unsafe {
            // Back faces culled, as the course (and farol) do; no blending.
            clear_for_models(gl, m.size);
            gl.use_program(Some(self.program));
            material_uniforms(gl, l, f, m);
            for (i, (v, c, a)) in f.lights.iter().enumerate() {
                let base = GL_NAMES.len() + 3 * i;
                gl.uniform_4_f32(l[base].as_ref(), v.x, v.y, v.z, v.w);
                gl.uniform_3_f32(l[base + 1].as_ref(), c.x, c.y, c.z);
                gl.uniform_1_f32(l[base + 2].as_ref(), *a);
            }
            draw_models(gl, &l[..3], f, world, self.vao, self.count);
            gl.finish();
        }
        Ok(())
    }

    fn read(&mut self) -> Result<image::RgbaImage> {
        self.ctx.make_current()?;
        Ok(self.fbo.read())
    }
}
