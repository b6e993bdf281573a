//! A mesh buffer on the GPU: a VAO over a VBO per vertex stream (vertices;
//! tangents and bone influences where the buffer has them) and an IBO.

use std::rc::Rc;

use farol_core::{Attribute, Buffer, VertexStream};
use glow::HasContext;

use crate::error::GlError;

/// One [`Buffer`] uploaded: a vertex array with its vertex and index buffers.
/// An attribute whose stream the buffer lacks is left disabled (GL then
/// reads its generic value, `(0, 0, 0, 1)`).
pub struct GpuBuffer {
    gl: Rc<glow::Context>,
    vao: glow::VertexArray,
    vbo: glow::Buffer,
    /// Tangents and bone influences, when the buffer has them.
    extra: [Option<glow::Buffer>; 2],
    ibo: glow::Buffer,
    index_count: i32,
    /// Bytes the vertex and index buffers hold (a rewrite that fits reuses them).
    capacity: (usize, usize),
}

impl std::fmt::Debug for GpuBuffer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GpuBuffer")
            .field("index_count", &self.index_count)
            .finish()
    }
}

impl GpuBuffer {
    /// Uploads a buffer and lays out its attributes.
    pub fn new(gl: Rc<glow::Context>, buffer: &Buffer) -> Result<Self, GlError> {
        let index_count = i32::try_from(buffer.indices().len()).map_err(|_| {
            GlError::Gl(format!(
                "{} indices exceed what one GL draw takes",
                buffer.indices().len()
            ))
        })?;
        // SAFETY: a current context; objects are bound to this new VAO only.
        unsafe {
            let vao = gl.create_vertex_array().map_err(GlError::Gl)?;
            let vbo = gl.create_buffer().map_err(GlError::Gl)?;
            let ibo = gl.create_buffer().map_err(GlError::Gl)?;
            gl.bind_vertex_array(Some(vao));
            let mut extra = [None; 2];
            for (slot, stream) in [VertexStream::Tangent, VertexStream::Skin]
                .into_iter()
                .enumerate()
            {
                if let Some(bytes) = stream_bytes(buffer, stream) {
                    let b = gl.create_buffer().map_err(GlError::Gl)?;
                    gl.bind_buffer(glow::ARRAY_BUFFER, Some(b));
                    gl.buffer_data_u8_slice(glow::ARRAY_BUFFER, bytes, glow::STATIC_DRAW);
                    extra[slot] = Some(b);
                }
            }
            gl.bind_buffer(glow::ARRAY_BUFFER, Some(vbo));
            gl.buffer_data_u8_slice(
                glow::ARRAY_BUFFER,
                bytemuck::cast_slice(buffer.vertices()),
                glow::STATIC_DRAW,
            );
            gl.bind_buffer(glow::ELEMENT_ARRAY_BUFFER, Some(ibo));
            gl.buffer_data_u8_slice(
                glow::ELEMENT_ARRAY_BUFFER,
                bytemuck::cast_slice(buffer.indices()),
                glow::STATIC_DRAW,
            );
            let made = Self {
                gl,
                vao,
                vbo,
                extra,
                ibo,
                index_count,
                capacity: (
                    size_of_val(buffer.vertices()),
                    size_of_val(buffer.indices()),
                ),
            };
            made.setup_attribs();
            made.gl.bind_vertex_array(None);
            made.gl.bind_buffer(glow::ARRAY_BUFFER, None);
            Ok(made)
        }
    }

    /// Brings the copy up to date with a rewritten (streamed) buffer: the
    /// same GL buffers, written with `glBufferSubData` while the contents
    /// fit, else given new storage (`DYNAMIC_DRAW`: it streams). Unbinds the
    /// vertex array.
    pub fn rewrite(&mut self, buffer: &Buffer) -> Result<(), GlError> {
        self.index_count = i32::try_from(buffer.indices().len()).map_err(|_| {
            GlError::Gl(format!(
                "{} indices exceed what one GL draw takes",
                buffer.indices().len()
            ))
        })?;
        let vertices: &[u8] = bytemuck::cast_slice(buffer.vertices());
        let indices: &[u8] = bytemuck::cast_slice(buffer.indices());
        // SAFETY: a current context; the element buffer is bound through
        // this buffer's own VAO, which is unbound after.
        unsafe {
            let gl = &self.gl;
            gl.bind_vertex_array(Some(self.vao));
            for (target, object, bytes, capacity) in [
                (glow::ARRAY_BUFFER, self.vbo, vertices, &mut self.capacity.0),
                (
                    glow::ELEMENT_ARRAY_BUFFER,
                    self.ibo,
                    indices,
                    &mut self.capacity.1,
                ),
            ] {
                gl.bind_buffer(target, Some(object));
                if bytes.len() <= *capacity {
                    gl.buffer_sub_data_u8_slice(target, 0, bytes);
                } else {
                    gl.buffer_data_u8_slice(target, bytes, glow::DYNAMIC_DRAW);
                    *capacity = bytes.len();
                }
            }
            // A rewrite drops tangents and bone influences.
            for (slot, b) in self.extra.iter_mut().enumerate() {
                if let Some(b) = b.take() {
                    gl.delete_buffer(b);
                    for a in Attribute::ALL {
                        if a.stream() != VertexStream::Vertex && a.stream() as usize == slot + 1 {
                            gl.disable_vertex_attrib_array(a.location());
                        }
                    }
                }
            }
            gl.bind_vertex_array(None);
            gl.bind_buffer(glow::ARRAY_BUFFER, None);
        }
        Ok(())
    }

    /// Enables and lays out every attribute whose stream this buffer has,
    /// each over its stream's VBO.
    ///
    /// # Safety
    /// This buffer's VAO must be bound.
    unsafe fn setup_attribs(&self) {
        let gl = &self.gl;
        for a in Attribute::ALL {
            let vbo = match a.stream() {
                VertexStream::Vertex => Some(self.vbo),
                VertexStream::Tangent => self.extra[0],
                VertexStream::Skin => self.extra[1],
            };
            let Some(vbo) = vbo else { continue };
            let stride = a.stream().stride() as i32;
            // SAFETY: the caller bound the VAO; the VBO holds the stream.
            unsafe {
                gl.bind_buffer(glow::ARRAY_BUFFER, Some(vbo));
                gl.enable_vertex_attrib_array(a.location());
                if a.is_integer() {
                    gl.vertex_attrib_pointer_i32(
                        a.location(),
                        a.components() as i32,
                        glow::INT,
                        stride,
                        a.offset() as i32,
                    );
                } else {
                    gl.vertex_attrib_pointer_f32(
                        a.location(),
                        a.components() as i32,
                        glow::FLOAT,
                        false,
                        stride,
                        a.offset() as i32,
                    );
                }
            }
        }
    }

    /// Draws the triangles with the current program (binds the vertex array,
    /// draws, unbinds it).
    pub fn draw(&self) {
        self.bind();
        self.draw_bound();
        // SAFETY: unbinding on the current context.
        unsafe { self.gl.bind_vertex_array(None) };
    }

    /// The vertex array object.
    pub fn vao(&self) -> glow::VertexArray {
        self.vao
    }

    /// Binds the vertex array.
    pub fn bind(&self) {
        // SAFETY: the VAO is alive and complete.
        unsafe { self.gl.bind_vertex_array(Some(self.vao)) };
    }

    /// Draws the triangles of `indices` (a range of the index buffer),
    /// `instances` times, with the current program and the vertex array
    /// [`GpuBuffer::bind`] bound. The range is clamped to the buffer's.
    pub fn draw_range(&self, indices: std::ops::Range<u32>, instances: u32) {
        Self::draw_range_on(&self.gl, self.index_count, indices, instances);
    }

    /// Its index count.
    pub fn index_count(&self) -> i32 {
        self.index_count
    }

    /// [`GpuBuffer::draw_range`] for the bound vertex array of a buffer of
    /// `index_count` indices.
    pub(crate) fn draw_range_on(
        gl: &glow::Context,
        index_count: i32,
        indices: std::ops::Range<u32>,
        instances: u32,
    ) {
        let end = (indices.end as i32).min(index_count);
        let start = (indices.start as i32).min(end);
        // SAFETY: the caller bound the VAO; the range lies in its element buffer.
        unsafe {
            if instances == 1 {
                gl.draw_elements(glow::TRIANGLES, end - start, glow::UNSIGNED_INT, start * 4);
            } else {
                gl.draw_elements_instanced(
                    glow::TRIANGLES,
                    end - start,
                    glow::UNSIGNED_INT,
                    start * 4,
                    instances as i32,
                );
            }
        }
    }

    /// Draws the triangles with the current program and the vertex array
    /// [`GpuBuffer::bind`] bound.
    pub fn draw_bound(&self) {
        // SAFETY: the caller bound this VAO; its element buffer holds `index_count` u32s.
        unsafe {
            self.gl
                .draw_elements(glow::TRIANGLES, self.index_count, glow::UNSIGNED_INT, 0);
        }
    }
}

/// A buffer's bytes for a stream other than its vertices, if it has them.
fn stream_bytes(buffer: &Buffer, stream: VertexStream) -> Option<&[u8]> {
    match stream {
        VertexStream::Vertex => Some(bytemuck::cast_slice(buffer.vertices())),
        VertexStream::Tangent => buffer.tangents().map(bytemuck::cast_slice),
        VertexStream::Skin => buffer.skin().map(bytemuck::cast_slice),
    }
}

impl Drop for GpuBuffer {
    fn drop(&mut self) {
        // SAFETY: these objects belong to this context.
        unsafe {
            self.gl.delete_vertex_array(self.vao);
            self.gl.delete_buffer(self.vbo);
            for b in self.extra.into_iter().flatten() {
                self.gl.delete_buffer(b);
            }
            self.gl.delete_buffer(self.ibo);
        }
    }
}
