//! The light records and the light buffers: one light as the shaders read
//! it, a pass's buffers as a draw carries them, and the one rule that finds a
//! fragment's cluster.

use glam::{Mat4, Vec3, Vec4};

pub use crate::uniforms::{LightUniform, NO_CONE};

impl Default for LightUniform {
    /// A black directional light along +Z, without a cone or a range.
    fn default() -> Self {
        Self::UNSHAPED
    }
}

impl LightUniform {
    /// The course's light: `vector`, colour and linear attenuation, without
    /// a cone or a range.
    pub const fn new(vector: Vec4, color: Vec3, linear_attenuation: f32) -> Self {
        Self {
            vector,
            color,
            linear_attenuation,
            ..Self::UNSHAPED
        }
    }

    /// Whether the formula shapes this light beyond the course's: a point
    /// or spot light (`w == 1`) with a range (`range > 0`) or a cone
    /// (`cos_outer > NO_CONE`), the two tests `shade_some` and the shaders
    /// make. A frame none of whose lights is shaped draws with the course's
    /// loop ([`crate::program::LightingVariant::shaped`] off), which computes the same.
    pub fn shaped(&self) -> bool {
        self.vector.w == 1.0 && (self.range > 0.0 || self.cos_outer > NO_CONE)
    }
}

/// A pass's light buffer and cluster buffer, for the draws of a clustered
/// program (`clusters`): what a device binds, as data.
#[derive(Debug, Clone, Copy)]
pub struct LightBuffers<'a> {
    /// The pass they belong to (its frame group's key: equal keys, equal
    /// buffers).
    pub key: u64,
    /// Every light of the pass, eye space, in the world's order.
    pub lights: &'a [LightUniform],
    /// The same records as the shaders read them (64 bytes each).
    pub light_bytes: &'a [u8],
    /// Per cluster `(first, count)`, then the lists of light indices.
    pub cells: &'a [u32],
}

impl<'a> LightBuffers<'a> {
    /// The cluster buffer's bytes.
    pub fn cell_bytes(&self) -> &'a [u8] {
        bytemuck::cast_slice(self.cells)
    }

    /// The lights cluster `cluster` lists, `(index, light)`, in ascending
    /// order (none for a cluster past the buffer).
    pub fn cluster_lights(
        self,
        cluster: usize,
    ) -> impl Iterator<Item = (usize, &'a LightUniform)> + 'a {
        let (cells, lights) = (self.cells, self.lights);
        let (first, count) = match cells.get(2 * cluster..2 * cluster + 2) {
            Some(&[first, count]) => (first as usize, count as usize),
            _ => (0, 0),
        };
        cells
            .get(first..first + count)
            .unwrap_or(&[])
            .iter()
            .filter_map(move |&i| lights.get(i as usize).map(|l| (i as usize, l)))
    }
}

/// The cluster a fragment at eye-space `p` reads, from the three uniforms
/// the shaders read (`clusterProjection`, `clusterGrid`, `clusterDepth`):
/// the shaders' formula (see the module's text), the one every CPU lookup
/// uses.
pub fn cluster_at(projection: &Mat4, grid: Vec4, depth: Vec4, p: Vec3) -> usize {
    let (tiles_x, tiles_y, slices) = (grid.x as i64, grid.y as i64, grid.z as i64);
    let c = *projection * p.extend(1.0);
    let tile = |ndc: f32, n: i64| {
        (((ndc * 0.5 + 0.5) * n as f32).floor() as i64).clamp(0, (n - 1).max(0)) as usize
    };
    let x = tile(c.x / c.w, tiles_x);
    let y = tile(c.y / c.w, tiles_y);
    let d = -p.z;
    let slice = if d > 0.0 {
        (((d.ln() - depth.x) * depth.y).floor() as i64).clamp(0, (slices - 1).max(0)) as usize
    } else {
        0
    };
    (slice * tiles_y.max(0) as usize + y) * tiles_x.max(0) as usize + x
}

/// Keeps `v`'s capacity at least half again its length, growing it to three
/// times its length when it is not: a grid whose size moves from frame to
/// frame (its lights wander) then settles in a capacity it stays within,
/// where growing only when full would reallocate at every new largest frame
/// (a steady frame allocates nothing; `tests/tests/alloc.rs`).
pub fn keep_headroom<T>(v: &mut Vec<T>) {
    let len = v.len();
    if v.capacity() < len + len / 2 {
        v.reserve_exact(3 * len - len);
    }
}
