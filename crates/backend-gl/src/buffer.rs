//! A mesh buffer on the GPU: a VAO over a VBO per vertex stream (vertices;
//! tangents, bone influences and colours where the buffer has them) and an IBO.

use std::sync::Arc;

use farol_gpu::{Attribute, Buffer, VertexStream};
use glow::HasContext;

use crate::error::GlError;

/// One [`Buffer`] uploaded: a vertex array with its vertex and index buffers.
/// An attribute whose stream the buffer lacks is left disabled (GL then
/// reads its generic value: `(0, 0, 0, 1)`, white for `vcolor`).
pub struct GpuBuffer {
    gl: Arc<glow::Context>,
    vao: glow::VertexArray,
    vbo: glow::Buffer,
    /// Tangents, bone influences and colours, when the buffer has them.
    extra: [Option<glow::Buffer>; 3],
    ibo: glow::Buffer,
    index_count: i32,
    /// Bytes the vertex and index buffers hold (a rewrite that fits reuses them).
    capacity: (usize, usize),
    /// Bytes the colour buffer holds.
    color_capacity: usize,
    /// Whether `vcolor` reads the colour buffer (else its generic white).
    colors_enabled: bool,
    /// The [`Buffer::index_generation`] the index buffer holds.
    index_generation: u64,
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
    pub fn new(gl: Arc<glow::Context>, buffer: &Buffer) -> Result<Self, GlError> {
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
            // A stream (rewritten at least once) gets room for what its
            // buffer has reserved, so growing within it keeps the storage.
            let streamed = buffer.generation() > 0;
            let upload = |target, bytes: &[u8], room: usize, capacity: &mut usize| {
                if streamed {
                    write_growing(&gl, target, bytes, capacity, room)
                } else {
                    gl.buffer_data_u8_slice(target, bytes, glow::STATIC_DRAW);
                    *capacity = bytes.len();
                    Ok(())
                }
            };
            let mut extra = [None; 3];
            let mut color_capacity = 0;
            for (slot, stream) in EXTRA.into_iter().enumerate() {
                if let Some(bytes) = stream_bytes(buffer, stream) {
                    let b = gl.create_buffer().map_err(GlError::Gl)?;
                    gl.bind_buffer(glow::ARRAY_BUFFER, Some(b));
                    let mut capacity = 0;
                    let room = buffer.color_capacity() * size_of::<farol_gpu::glam::Vec4>();
                    upload(glow::ARRAY_BUFFER, bytes, room, &mut capacity)?;
                    if stream == VertexStream::Color {
                        color_capacity = capacity;
                    }
                    extra[slot] = Some(b);
                }
            }
            let mut capacity = (0, 0);
            gl.bind_buffer(glow::ARRAY_BUFFER, Some(vbo));
            upload(
                glow::ARRAY_BUFFER,
                bytemuck::cast_slice(buffer.vertices()),
                buffer.vertex_capacity() * size_of::<farol_gpu::Vertex>(),
                &mut capacity.0,
            )?;
            gl.bind_buffer(glow::ELEMENT_ARRAY_BUFFER, Some(ibo));
            upload(
                glow::ELEMENT_ARRAY_BUFFER,
                bytemuck::cast_slice(buffer.indices()),
                buffer.index_capacity() * size_of::<u32>(),
                &mut capacity.1,
            )?;
            let made = Self {
                gl,
                vao,
                vbo,
                extra,
                ibo,
                index_count,
                capacity,
                color_capacity,
                colors_enabled: buffer.colors().is_some(),
                index_generation: buffer.index_generation(),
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
        // New storage is sized for what the buffer has room for, so a
        // stream that grows within its reserve reuses it.
        let room = (
            buffer.vertex_capacity() * size_of::<farol_gpu::Vertex>(),
            buffer.index_capacity() * size_of::<u32>(),
        );
        // SAFETY: a current context; the element buffer is bound through
        // this buffer's own VAO, which is unbound after.
        unsafe {
            let gl = &self.gl;
            gl.bind_vertex_array(Some(self.vao));
            gl.bind_buffer(glow::ARRAY_BUFFER, Some(self.vbo));
            write_growing(
                gl,
                glow::ARRAY_BUFFER,
                vertices,
                &mut self.capacity.0,
                room.0,
            )?;
            // Indices a stream kept (its quads' pattern) are not sent again.
            if self.index_generation != buffer.index_generation() {
                gl.bind_buffer(glow::ELEMENT_ARRAY_BUFFER, Some(self.ibo));
                write_growing(
                    gl,
                    glow::ELEMENT_ARRAY_BUFFER,
                    indices,
                    &mut self.capacity.1,
                    room.1,
                )?;
                self.index_generation = buffer.index_generation();
            }
            // A rewrite drops tangents and bone influences.
            for (slot, b) in self.extra.iter_mut().enumerate().take(2) {
                if let Some(b) = b.take() {
                    gl.delete_buffer(b);
                    disable_stream(gl, EXTRA[slot]);
                }
            }
            // Colours stream as the vertices do; the buffer stays while
            // a rewrite has none (the attribute is then disabled: white).
            match (buffer.colors(), self.extra[2]) {
                (Some(colors), existing) => {
                    let bytes: &[u8] = bytemuck::cast_slice(colors);
                    let b = match existing {
                        Some(b) => b,
                        None => {
                            let b = gl.create_buffer().map_err(GlError::Gl)?;
                            self.extra[2] = Some(b);
                            self.color_capacity = 0;
                            b
                        }
                    };
                    gl.bind_buffer(glow::ARRAY_BUFFER, Some(b));
                    let room = buffer.color_capacity() * size_of::<farol_gpu::glam::Vec4>();
                    write_growing(
                        gl,
                        glow::ARRAY_BUFFER,
                        bytes,
                        &mut self.color_capacity,
                        room,
                    )?;
                    if existing.is_none() || !self.colors_enabled {
                        enable_attribute(gl, Attribute::Color, b);
                        self.colors_enabled = true;
                    }
                }
                (None, _) if self.colors_enabled => {
                    disable_stream(gl, VertexStream::Color);
                    self.colors_enabled = false;
                }
                (None, _) => {}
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
        for a in Attribute::ALL {
            let vbo = match a.stream() {
                VertexStream::Vertex => Some(self.vbo),
                VertexStream::Tangent => self.extra[0],
                VertexStream::Skin => self.extra[1],
                VertexStream::Color => self.extra[2],
            };
            if let Some(vbo) = vbo {
                // SAFETY: the caller bound the VAO; the VBO holds the stream.
                unsafe { enable_attribute(&self.gl, a, vbo) };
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

/// Writes `bytes` at the start of the buffer bound to `target`, which holds
/// `capacity` bytes: in place when they fit, else into new storage of
/// `room` bytes (at least `bytes`; `DYNAMIC_DRAW`: it streams).
///
/// # Safety
/// A current context with the buffer to write bound to `target`.
unsafe fn write_growing(
    gl: &glow::Context,
    target: u32,
    bytes: &[u8],
    capacity: &mut usize,
    room: usize,
) -> Result<(), GlError> {
    // SAFETY: the caller's contract.
    unsafe {
        if bytes.len() > *capacity {
            let size = room.max(bytes.len());
            let size_i32 = i32::try_from(size)
                .map_err(|_| GlError::Gl(format!("a {size}-byte stream exceeds GL's sizes")))?;
            gl.buffer_data_size(target, size_i32, glow::DYNAMIC_DRAW);
            *capacity = size;
        }
        if !bytes.is_empty() {
            gl.buffer_sub_data_u8_slice(target, 0, bytes);
        }
    }
    Ok(())
}

/// The streams besides the vertices, in `GpuBuffer::extra` order.
const EXTRA: [VertexStream; 3] = [
    VertexStream::Tangent,
    VertexStream::Skin,
    VertexStream::Color,
];

/// Enables attribute `a` and lays it out over `vbo`, its stream's buffer.
///
/// # Safety
/// A current context with the VAO to change bound.
unsafe fn enable_attribute(gl: &glow::Context, a: Attribute, vbo: glow::Buffer) {
    let stride = a.stream().stride() as i32;
    // SAFETY: the caller's contract; `vbo` holds the stream.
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

/// Disables every attribute of `stream` in the bound VAO.
///
/// # Safety
/// A current context with the VAO to change bound.
unsafe fn disable_stream(gl: &glow::Context, stream: VertexStream) {
    for a in Attribute::ALL.into_iter().filter(|a| a.stream() == stream) {
        // SAFETY: the caller's contract.
        unsafe { gl.disable_vertex_attrib_array(a.location()) };
    }
}

/// A buffer's bytes for a stream other than its vertices, if it has them.
fn stream_bytes(buffer: &Buffer, stream: VertexStream) -> Option<&[u8]> {
    match stream {
        VertexStream::Vertex => Some(bytemuck::cast_slice(buffer.vertices())),
        VertexStream::Tangent => buffer.tangents().map(bytemuck::cast_slice),
        VertexStream::Skin => buffer.skin().map(bytemuck::cast_slice),
        VertexStream::Color => buffer.colors().map(bytemuck::cast_slice),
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
