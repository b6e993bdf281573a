//! The [`Shader`] contract: a backend-agnostic sink for uniform values.

use glam::{Mat3, Mat4, Vec3, Vec4};

use crate::uniforms::{LightUniform, UniformBlock, UniformId, Value};

/// Where a backend keeps one uniform: a GL uniform location, a byte offset in a
/// uniform buffer, an index in a CPU table. Opaque to core.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Location(pub u32);

/// A shader program created by a backend (e.g. a material's custom shader).
/// Handles are issued by the backend that compiled the program; `None` in a
/// `Material` or `State` means the backend's built-in lighting shader.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ShaderHandle(pub u32);

/// Which group a device is writing ([`Shader::begin_group`]; see [`crate::groups`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Group {
    /// The pass's values.
    Frame,
    /// The material's.
    Material,
    /// The draw's own: different every draw.
    Draw,
}

/// A sink for uniform values, implemented by every backend's shader program.
///
/// Like OpenGL, a name the program does not use has no location and writes to it
/// are dropped: [`Shader::location`] returns `None` and the `write_*` methods
/// do nothing. The code that writes uniforms is generic over the sink, so a
/// device's writes are dispatched statically (and inlined).
///
/// Backends resolve every [`UniformId`] of core's layout once, when the program
/// is created, so [`Shader::uniform_location`] is an array lookup: the per-draw
/// path (a draw's groups replayed by [`crate::groups::GroupKeys::write`])
/// does no string work and no allocation.
pub trait Shader {
    /// The location of a uniform by its full name (`"mvp"`, `"lights[3].color"`),
    /// or `None` if the program has no such uniform.
    fn location(&self, name: &str) -> Option<Location>;

    /// The location of a uniform of core's layout; `None` if the program does not use it.
    fn uniform_location(&self, id: UniformId) -> Option<Location>;

    /// Sets an `int` (also a sampler's texture unit).
    fn set_int(&mut self, location: Location, value: i32);
    /// Sets a `float`.
    fn set_float(&mut self, location: Location, value: f32);
    /// Sets a `vec3`.
    fn set_vec3(&mut self, location: Location, value: Vec3);
    /// Sets a `vec4`.
    fn set_vec4(&mut self, location: Location, value: Vec4);
    /// Sets a `mat3` (column-major).
    fn set_mat3(&mut self, location: Location, value: &Mat3);
    /// Sets a `mat4` (column-major).
    fn set_mat4(&mut self, location: Location, value: &Mat4);

    /// Sets an `int` of core's layout, if the program uses it.
    fn write_int(&mut self, id: UniformId, value: i32) {
        if let Some(l) = self.uniform_location(id) {
            self.set_int(l, value);
        }
    }
    /// Sets a `float` of core's layout, if the program uses it.
    fn write_float(&mut self, id: UniformId, value: f32) {
        if let Some(l) = self.uniform_location(id) {
            self.set_float(l, value);
        }
    }
    /// Sets a `vec3` of core's layout, if the program uses it.
    fn write_vec3(&mut self, id: UniformId, value: Vec3) {
        if let Some(l) = self.uniform_location(id) {
            self.set_vec3(l, value);
        }
    }
    /// Sets a `vec4` of core's layout, if the program uses it.
    fn write_vec4(&mut self, id: UniformId, value: Vec4) {
        if let Some(l) = self.uniform_location(id) {
            self.set_vec4(l, value);
        }
    }
    /// Sets a `mat3` of core's layout, if the program uses it.
    fn write_mat3(&mut self, id: UniformId, value: &Mat3) {
        if let Some(l) = self.uniform_location(id) {
            self.set_mat3(l, value);
        }
    }
    /// Sets a `mat4` of core's layout, if the program uses it.
    fn write_mat4(&mut self, id: UniformId, value: &Mat4) {
        if let Some(l) = self.uniform_location(id) {
            self.set_mat4(l, value);
        }
    }
    /// Sets a value of core's layout by its type's `write_*`, if the
    /// program uses it.
    #[inline]
    fn write_value(&mut self, id: UniformId, value: Value) {
        match value {
            Value::Int(v) => self.write_int(id, v),
            Value::Float(v) => self.write_float(id, v),
            Value::Vec3(v) => self.write_vec3(id, v),
            Value::Vec4(v) => self.write_vec4(id, v),
            Value::Mat3(v) => self.write_mat3(id, &v),
            Value::Mat4(v) => self.write_mat4(id, &v),
        }
    }
    /// Sets `lights[index]`, every field of the record, those the program
    /// uses ([`LightUniform::fields`]).
    fn write_light(&mut self, index: usize, light: &LightUniform) {
        for (field, value) in light.fields() {
            self.write_value(UniformId::light(index, field), value);
        }
    }
    /// Says which group the writes that follow belong to
    /// ([`crate::groups::GroupKeys::write`]); nothing by default. A device
    /// that remembers what it wrote (GL compares each location's value with
    /// the last) can leave the draw group's values uncompared: they change
    /// every draw.
    #[inline]
    fn begin_group(&mut self, _group: Group) {}

    /// Sets a draw's own matrices, `mvp`, `modelView` and `normalMatrix`, as
    /// `Material::prepare_draw` computed them: three `write_*` by
    /// default. They differ from draw to draw, so a device may write them
    /// its shortest way (GL: straight to their locations, never compared
    /// with the last ones).
    fn write_draw_matrices(&mut self, mvp: &Mat4, model_view: &Mat4, normal: &Mat3) {
        self.write_mat4(UniformId::MVP, mvp);
        self.write_mat4(UniformId::MODEL_VIEW, model_view);
        self.write_mat3(UniformId::NORMAL_MATRIX, normal);
    }
}

/// The CPU-side uniform block is itself a [`Shader`]: every uniform its
/// program declares has a location, its byte offset.
impl Shader for UniformBlock {
    fn location(&self, name: &str) -> Option<Location> {
        UniformId::from_name(name).and_then(|id| self.uniform_location(id))
    }
    fn uniform_location(&self, id: UniformId) -> Option<Location> {
        self.offset(id).map(|o| Location(o as u32))
    }
    fn set_int(&mut self, location: Location, value: i32) {
        self.put(location.0 as usize, &[value.cast_unsigned()]);
    }
    fn set_float(&mut self, location: Location, value: f32) {
        self.put(location.0 as usize, &[value.to_bits()]);
    }
    fn set_vec3(&mut self, location: Location, value: Vec3) {
        self.put(location.0 as usize, &value.to_array().map(f32::to_bits));
    }
    fn set_vec4(&mut self, location: Location, value: Vec4) {
        self.put(location.0 as usize, &value.to_array().map(f32::to_bits));
    }
    fn set_mat3(&mut self, location: Location, value: &Mat3) {
        // Three columns, each padded to 16 bytes.
        for (c, col) in [value.x_axis, value.y_axis, value.z_axis]
            .iter()
            .enumerate()
        {
            self.put(
                location.0 as usize + 16 * c,
                &col.to_array().map(f32::to_bits),
            );
        }
    }
    fn set_mat4(&mut self, location: Location, value: &Mat4) {
        self.put(
            location.0 as usize,
            &value.to_cols_array().map(f32::to_bits),
        );
    }
}
