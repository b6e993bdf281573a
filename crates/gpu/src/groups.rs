//! A draw's uniforms as data: three groups by how often they change, each
//! with a key, and the one rule by which every device decides which of them
//! to write ([`GroupKeys::write`]).
//!
//! `World::draw` records the groups (through the [`Shader`] sink
//! that `State::prepare_frame`, `Material::prepare_material`
//! and `Material::prepare_draw` write to) and hands them to the
//! device inside the [`crate::device::Draw`]. A device never calls back into the
//! scene: it replays the groups the rule says are stale into its program
//! (GL's uniform locations, wgpu's block, the reference's block).
//!
//! | group | key | recorded |
//! |---|---|---|
//! | frame | the camera pass | once per pass: ambient, the lights, the shadow maps' and the grid's uniforms |
//! | material | the material within the pass | when the material changes: colour, shininess, texture use, `numLights` |
//! | draw | 0: never equal | every draw: `mvp`, `modelView`, `normalMatrix`, `animMatrices` |

use glam::{Mat3, Mat4, Vec3, Vec4};

use crate::shader::{Location, Shader};
use crate::uniforms::UniformId;
pub use crate::uniforms::Value;

pub use crate::shader::Group;

/// A draw's `mvp`, `modelView` and `normalMatrix`, kept apart so that a
/// device writes them its shortest way ([`Shader::write_draw_matrices`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrawMatrices {
    /// `projection · view · model`.
    pub mvp: Mat4,
    /// `view · model`.
    pub model_view: Mat4,
    /// `transpose(inverse(modelView))`.
    pub normal: Mat3,
}

/// One group of uniform values and its key. It is a [`Shader`] that
/// records every write (a write to a uniform no program declares too);
/// [`UniformGroup::write_to`] replays them, in order, into another one.
/// Its vector keeps its capacity: a steady frame records without allocating.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct UniformGroup {
    key: u64,
    values: Vec<(UniformId, Value)>,
    matrices: Option<DrawMatrices>,
}

impl UniformGroup {
    /// An empty group of key 0 (rewritten by every draw).
    pub fn new() -> Self {
        Self::default()
    }

    /// Empties it and gives it `key` (0: the group is written by every draw
    /// that carries it; see [`next_key`]).
    #[inline]
    pub fn begin(&mut self, key: u64) {
        self.key = key;
        self.values.clear();
        self.matrices = None;
    }

    /// Its key: equal keys, equal values.
    #[inline]
    pub fn key(&self) -> u64 {
        self.key
    }

    /// The values recorded, in order (the draw matrices apart:
    /// [`UniformGroup::matrices`]).
    pub fn values(&self) -> &[(UniformId, Value)] {
        &self.values
    }

    /// The draw matrices, if recorded.
    pub fn matrices(&self) -> Option<&DrawMatrices> {
        self.matrices.as_ref()
    }

    /// The last value recorded for `id`, if any.
    pub fn get(&self, id: UniformId) -> Option<Value> {
        self.values
            .iter()
            .rev()
            .find_map(|&(i, v)| (i == id).then_some(v))
    }

    /// Replays every value into `shader` ([`Shader::write_value`]), then
    /// [`Shader::write_draw_matrices`] for the draw matrices.
    #[inline]
    pub fn write_to<S: Shader + ?Sized>(&self, shader: &mut S) {
        for &(id, value) in &self.values {
            shader.write_value(id, value);
        }
        if let Some(m) = &self.matrices {
            shader.write_draw_matrices(&m.mvp, &m.model_view, &m.normal);
        }
    }

    /// The `animMatrices` recorded, in bone order: a skinned draw's pose
    /// (none for a draw that is not posed).
    pub fn bones(&self) -> impl Iterator<Item = Mat4> + '_ {
        self.values
            .iter()
            .filter_map(|&(id, v)| match (id.array_element(), v) {
                ((UniformId::ANIM_MATRICES, _), Value::Mat4(m)) => Some(m),
                _ => None,
            })
    }

    #[inline]
    fn push(&mut self, location: Location, value: Value) {
        self.values
            .push((UniformId::from_index(location.0 as usize), value));
    }
}

/// A recorder declares every uniform of the vocabulary: its location is
/// the id's index.
impl Shader for UniformGroup {
    fn location(&self, name: &str) -> Option<Location> {
        UniformId::from_name(name).and_then(|id| self.uniform_location(id))
    }
    #[inline]
    fn uniform_location(&self, id: UniformId) -> Option<Location> {
        Some(Location(id.index() as u32))
    }
    fn set_int(&mut self, location: Location, value: i32) {
        self.push(location, Value::Int(value));
    }
    fn set_float(&mut self, location: Location, value: f32) {
        self.push(location, Value::Float(value));
    }
    fn set_vec3(&mut self, location: Location, value: Vec3) {
        self.push(location, Value::Vec3(value));
    }
    fn set_vec4(&mut self, location: Location, value: Vec4) {
        self.push(location, Value::Vec4(value));
    }
    fn set_mat3(&mut self, location: Location, value: &Mat3) {
        self.push(location, Value::Mat3(*value));
    }
    fn set_mat4(&mut self, location: Location, value: &Mat4) {
        self.push(location, Value::Mat4(*value));
    }
    #[inline]
    fn write_draw_matrices(&mut self, mvp: &Mat4, model_view: &Mat4, normal: &Mat3) {
        self.matrices = Some(DrawMatrices {
            mvp: *mvp,
            model_view: *model_view,
            normal: *normal,
        });
    }
}

/// A key no group has had yet (never 0), for [`UniformGroup::begin`].
pub fn next_key() -> u64 {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

/// A draw's three groups.
#[derive(Debug, Clone, Copy)]
pub struct DrawUniforms<'a> {
    /// The pass's values; its key names the pass.
    pub frame: &'a UniformGroup,
    /// The material's; its key names the material within the pass.
    pub material: &'a UniformGroup,
    /// The draw's own.
    pub draw: &'a UniformGroup,
}

impl DrawUniforms<'_> {
    /// Writes all three groups into `shader`, skipping none: what a
    /// recorder of draws or a block made for one draw wants.
    pub fn write_all<S: Shader + ?Sized>(&self, shader: &mut S) {
        self.frame.write_to(shader);
        self.material.write_to(shader);
        self.draw.write_to(shader);
    }
}

/// Where a pass's records start in the light and cluster buffers a device
/// binds (`clusterLightBase`, `clusterCellBase`): 0 and 0 for a device that
/// binds one pass's buffers at a time; a device that packs every pass of a
/// frame into one buffer says where this pass's begin.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LightBases {
    /// The pass's first light record.
    pub light: i32,
    /// The pass's first word of the cluster buffer.
    pub cell: i32,
}

/// Which groups [`GroupKeys::write`] wrote.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Written {
    /// The frame group (and the light bases).
    pub frame: bool,
    /// The material group.
    pub material: bool,
}

/// The keys of the groups one program holds: what every device keeps per
/// program, and the skip rule, written once.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct GroupKeys {
    frame: u64,
    material: u64,
}

impl GroupKeys {
    /// Writes `uniforms` into `shader` (the program these keys belong to):
    ///
    /// - the frame group, then `bases`, when its key is 0 or not the one
    ///   this program holds; the material's key is then forgotten;
    /// - the material group when its key is 0 or not the one held;
    /// - the draw group always.
    ///
    /// Each group begins with [`Shader::begin_group`].
    #[inline]
    pub fn write<S: Shader + ?Sized>(
        &mut self,
        uniforms: &DrawUniforms<'_>,
        bases: LightBases,
        shader: &mut S,
    ) -> Written {
        let mut written = Written::default();
        let frame = uniforms.frame.key();
        if frame == 0 || frame != self.frame {
            shader.begin_group(Group::Frame);
            uniforms.frame.write_to(shader);
            shader.write_int(UniformId::CLUSTER_LIGHT_BASE, bases.light);
            shader.write_int(UniformId::CLUSTER_CELL_BASE, bases.cell);
            self.frame = frame;
            self.material = 0;
            written.frame = true;
        }
        let material = uniforms.material.key();
        if material == 0 || material != self.material {
            shader.begin_group(Group::Material);
            uniforms.material.write_to(shader);
            self.material = material;
            written.material = true;
        }
        shader.begin_group(Group::Draw);
        uniforms.draw.write_to(shader);
        written
    }

    /// Forgets what the program holds: its next draw writes every group
    /// (a program rebuilt, a block reset).
    pub fn forget(&mut self) {
        *self = Self::default();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::uniforms::UniformBlock;

    fn group(key: u64, id: UniformId, v: i32) -> UniformGroup {
        let mut g = UniformGroup::new();
        g.begin(key);
        g.write_int(id, v);
        g
    }

    #[test]
    fn a_group_replays_what_it_recorded_and_the_last_write_wins() {
        let mut g = UniformGroup::new();
        g.begin(7);
        g.write_int(UniformId::NUM_LIGHTS, 2);
        g.write_vec3(UniformId::AMBIENT, Vec3::new(0.1, 0.2, 0.3));
        g.write_int(UniformId::NUM_LIGHTS, 3);
        g.write_draw_matrices(
            &Mat4::IDENTITY,
            &Mat4::from_scale(Vec3::splat(2.0)),
            &Mat3::IDENTITY,
        );
        assert_eq!(g.get(UniformId::NUM_LIGHTS), Some(Value::Int(3)));
        let mut block = UniformBlock::new();
        g.write_to(&mut block);
        assert_eq!(block.int(UniformId::NUM_LIGHTS), 3);
        assert_eq!(block.vec3(UniformId::AMBIENT), Vec3::new(0.1, 0.2, 0.3));
        assert_eq!(
            block.mat4(UniformId::MODEL_VIEW),
            Mat4::from_scale(Vec3::splat(2.0))
        );
        g.begin(8);
        assert!(g.values().is_empty() && g.matrices().is_none() && g.key() == 8);
    }

    #[test]
    fn the_skip_rule_writes_a_group_when_its_key_changes_or_is_zero() {
        let (f1, f2) = (next_key(), next_key());
        let (m1, m2) = (next_key(), next_key());
        let draw = group(0, UniformId::MVP, 0);
        let mut keys = GroupKeys::default();
        let mut block = UniformBlock::new();
        let mut write = |frame: &UniformGroup, material: &UniformGroup, keys: &mut GroupKeys| {
            let u = DrawUniforms {
                frame,
                material,
                draw: &draw,
            };
            keys.write(&u, LightBases { light: 5, cell: 9 }, &mut block)
        };
        let (a, b) = (
            group(f1, UniformId::SHADOW_LIGHT, 1),
            group(f2, UniformId::SHADOW_LIGHT, 2),
        );
        let (x, y) = (
            group(m1, UniformId::NUM_LIGHTS, 1),
            group(m2, UniformId::NUM_LIGHTS, 2),
        );
        let both = Written {
            frame: true,
            material: true,
        };
        assert_eq!(write(&a, &x, &mut keys), both);
        assert_eq!(write(&a, &x, &mut keys), Written::default());
        assert_eq!(
            write(&a, &y, &mut keys),
            Written {
                frame: false,
                material: true
            }
        );
        // A new pass forgets the material: it is written again.
        assert_eq!(write(&b, &y, &mut keys), both);
        // Key 0: written every time.
        let zero = group(0, UniformId::SHADOW_LIGHT, 3);
        assert_eq!(write(&zero, &y, &mut keys), both);
        assert_eq!(write(&zero, &y, &mut keys), both);
        keys.forget();
        assert_eq!(write(&b, &y, &mut keys), both);
        assert_eq!(block.int(UniformId::CLUSTER_LIGHT_BASE), 5);
        assert_eq!(block.int(UniformId::CLUSTER_CELL_BASE), 9);
    }
}
