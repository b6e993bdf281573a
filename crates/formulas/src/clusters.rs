//! Many lights in one pass: the light buffer and the clustered (froxel) grid.
//!
//! The course's path stays as it is: up to [`farol_gpu::uniforms::MAX_LIGHTS`] lights,
//! written with `Light::prepare` into the `lights[i]` uniforms. A
//! frame with more (or a world set to [`Clustering::Always`]) draws its lit
//! materials with [`farol_gpu::program::Builtin::LightingClustered`] instead, which reads
//! its lights from two buffers the frame fills once per camera pass:
//!
//! - the **light buffer**: every active light's [`LightUniform`] (64 bytes:
//!   the `lights[i]` struct, in eye space), in the world's order;
//! - the **cluster buffer**: the camera's view volume cut into
//!   `tiles_x × tiles_y` screen tiles and `slices` depth slices, spaced
//!   exponentially over the depths the ranged lights reach (within the near
//!   and far planes; the first slice takes everything nearer, the last
//!   everything farther); for each cluster `(first, count)`, then the list
//!   of the light indices that can reach it.
//!
//! A fragment finds its cluster from its eye-space position `P`:
//!
//! ```text
//! c = projection · (P, 1);  ndc = c.xy / c.w
//! x = clamp(floor((ndc.x · 0.5 + 0.5) · tiles_x), 0, tiles_x − 1)    (y alike)
//! s = clamp(floor((ln(−P.z) − ln(d₀)) · slices / ln(d₁ / d₀)), 0, slices − 1)   (d₀, d₁: the slices' span)
//! cluster = (s · tiles_y + y) · tiles_x + x
//! ```
//!
//! and loops over its list only. A light with a range `r`
//! (`Light::range`) is listed in the clusters its sphere can touch;
//! a light without (directional, or the course's unbounded point light) in
//! every cluster. Only the clusters something lit is drawn in get lists
//! ([`LightGrid::build_within`], given the eye-space boxes of the pass's lit
//! parts): no fragment reads the others. Lists keep ascending light order, and a light left out
//! adds exactly 0 where it is left out ([`crate::lighting::range_window`] is
//! 0 past the range), so the clustered sum is the brute-force sum term for
//! term: [`crate::lighting::shade_some`] over [`LightGrid::lights_at`].
//!
//! The grid is built on the CPU each pass ([`LightGrid::build`]): per
//! light, the screen rectangle of its sphere's bounding box and its depth
//! range give a block of clusters (conservative, with a margin of a hundredth
//! of a cluster, so that a fragment on a boundary rounds into a cluster that
//! lists it), and within the block the clusters whose eye-space box (1 %
//! larger) its sphere touches; then a counting sort. Its vectors keep their capacity: a
//! steady frame allocates nothing.

use glam::{Mat4, Vec3, Vec4};

use crate::lighting::LightUniform;

/// The most lights a frame takes in the light buffer; more are dropped with
/// one warning.
pub const MAX_CLUSTER_LIGHTS: usize = 4096;

/// The ratio between the depths the slices may start or end at
/// ([`LightGrid::build`]).
const SLICE_STEP: f32 = 1.02;

/// When the frame uses the light buffer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Clustering {
    /// When more than [`farol_gpu::uniforms::MAX_LIGHTS`] lights are enabled (the default).
    #[default]
    Auto,
    /// Always (the same picture as the course's path, through the buffer).
    Always,
    /// Never: the course's path, the lights past [`farol_gpu::uniforms::MAX_LIGHTS`]
    /// dropped with one warning.
    Never,
}

/// The grid's size.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ClusterSettings {
    /// Screen tiles across.
    pub tiles_x: u32,
    /// Screen tiles up.
    pub tiles_y: u32,
    /// Depth slices.
    pub slices: u32,
}

impl Default for ClusterSettings {
    /// 48 × 28 tiles (17 × 21 pixels at 800 × 600), 64 slices: with lists
    /// only where something lit is drawn ([`LightGrid::build_within`]), a
    /// fragment of the bunny among 1,024 ranged lights loops over 38 of
    /// them (69 with 24 × 14 × 32) for a build of about 3 ms (see
    /// BENCHMARKS.md).
    fn default() -> Self {
        Self {
            tiles_x: 48,
            tiles_y: 28,
            slices: 64,
        }
    }
}

impl ClusterSettings {
    /// One cluster: every light in one list, none culled (not even one out
    /// of sight), the brute-force loop.
    pub const BRUTE_FORCE: Self = Self {
        tiles_x: 1,
        tiles_y: 1,
        slices: 1,
    };

    /// How many clusters: `tiles_x · tiles_y · slices`.
    pub fn clusters(&self) -> usize {
        self.tiles_x as usize * self.tiles_y as usize * self.slices as usize
    }

    /// Each side at least 1, and at most 64 tiles and 64 slices.
    pub fn clamped(self) -> Self {
        Self {
            tiles_x: self.tiles_x.clamp(1, 64),
            tiles_y: self.tiles_y.clamp(1, 64),
            slices: self.slices.clamp(1, 64),
        }
    }
}

/// One pass's light buffer and cluster grid (see the module's text).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LightGrid {
    settings: ClusterSettings,
    projection: Mat4,
    /// `ln(d₀)` and `slices / ln(d₁ / d₀)`, d₀ and d₁ the slices' span.
    depth: [f32; 2],
    near: f32,
    far: f32,
    lights: Vec<LightUniform>,
    /// [`LightGrid::light_bytes`]'s records.
    packed: Vec<[Vec4; 4]>,
    /// This pass's (cluster, light) pairs, in light order.
    pairs: Vec<(u32, u32)>,
    /// `(first, count)` per cluster, `first` counted from the start of
    /// `cells`; then the lists.
    cells: Vec<u32>,
    /// Each light's block of clusters: `[x0, x1, y0, y1, s0, s1]`, inclusive;
    /// `x0 > x1` for none.
    spans: Vec<[u32; 6]>,
    active: bool,
    /// Whether `near` and `far` are the projection's own (not the stand-ins
    /// of a degenerate one): only then are lights beyond them left out.
    planes: bool,
    /// Each cluster's eye-space bounding box (min, max), a little enlarged,
    /// for the projection and size they were made for.
    boxes: Vec<[Vec3; 2]>,
    boxes_for: Option<(Mat4, ClusterSettings, [f32; 2])>,
    /// The planes between tile columns (`tiles_x + 1`, normals toward the
    /// next column) and rows (`tiles_y + 1`), and the slices' edges (`slices
    /// + 1` eye depths), made with the boxes.
    columns: Vec<Vec4>,
    rows: Vec<Vec4>,
    edges: Vec<f32>,
    /// Each tile corner's ray (its points on the near and far planes).
    rays: Vec<[Vec3; 2]>,
    /// The depths the slices span: the ranged lights' reach within the
    /// planes (the planes without ranged lights).
    slices: [f32; 2],
    /// Per cluster, whether something lit is drawn in it (see
    /// [`LightGrid::build_within`]); empty: every cluster.
    occupied: Vec<bool>,
}

impl LightGrid {
    /// Whether this pass uses the buffers ([`LightGrid::build`] made it so;
    /// [`LightGrid::clear`] unmakes it).
    pub fn active(&self) -> bool {
        self.active
    }

    /// Not used this pass (the course's `lights[i]` path).
    pub fn clear(&mut self) {
        self.active = false;
        self.lights.clear();
        self.cells.clear();
    }

    /// The grid's size.
    pub fn settings(&self) -> ClusterSettings {
        self.settings
    }

    /// The pass's lights, in eye space, in the world's order.
    pub fn lights(&self) -> &[LightUniform] {
        &self.lights
    }

    /// The cluster buffer: `(first, count)` per cluster, then the lists.
    pub fn cells(&self) -> &[u32] {
        &self.cells
    }

    /// The light buffer as the GPU reads it: 64 bytes, four `vec4`s, per
    /// light, packed by `farol_gpu::program::light_buffer_record` (the
    /// shaders' readers are generated from the same table):
    ///
    /// ```text
    /// (vector.xyz, range)  (color, linearAtt)  (spotDirection, vector.w)  (cosOuter, cosInner, 0, 0)
    /// ```
    ///
    /// (`range` is 0 for a directional light and one without a range.)
    pub fn light_bytes(&self) -> &[u8] {
        bytemuck::cast_slice(&self.packed)
    }

    /// The cluster buffer as the GPU reads it.
    pub fn cell_bytes(&self) -> &[u8] {
        bytemuck::cast_slice(&self.cells)
    }

    /// The `clusterGrid` uniform: tiles across, tiles up, slices, 0.
    pub fn grid_uniform(&self) -> Vec4 {
        Vec4::new(
            self.settings.tiles_x as f32,
            self.settings.tiles_y as f32,
            self.settings.slices as f32,
            0.0,
        )
    }

    /// The `clusterDepth` uniform: `ln(d₀)`, `slices / ln(d₁ / d₀)`, 0, 0.
    pub fn depth_uniform(&self) -> Vec4 {
        Vec4::new(self.depth[0], self.depth[1], 0.0, 0.0)
    }

    /// The projection the grid was built for (`clusterProjection`).
    pub fn projection(&self) -> Mat4 {
        self.projection
    }

    /// Rebuilds the grid for a camera pass: `lights`, the pass's light
    /// records in eye space, in the world's order; clusters of the view
    /// volume of `projection` (perspective or orthographic; its near and
    /// far planes are read off it).
    pub fn build(
        &mut self,
        lights: impl IntoIterator<Item = LightUniform>,
        projection: &Mat4,
        settings: ClusterSettings,
    ) {
        self.build_within(lights, projection, settings, None);
    }

    /// [`LightGrid::build`], listing lights only in the clusters that
    /// `drawn` (eye-space boxes `[min, max]` holding every lit fragment of
    /// the pass) can reach: no fragment reads the others, so leaving them
    /// empty changes no picture. `None`: every cluster (something of
    /// unknown extent is drawn: a posed skin, a program of the user's).
    pub fn build_within(
        &mut self,
        lights: impl IntoIterator<Item = LightUniform>,
        projection: &Mat4,
        settings: ClusterSettings,
        drawn: Option<&[[Vec3; 2]]>,
    ) {
        let settings = settings.clamped();
        self.settings = settings;
        self.projection = *projection;
        self.active = true;
        let ((near, far), planes) = match near_far(projection) {
            Some(planes) => (planes, true),
            None => ((0.01, 1000.0), false),
        };
        self.planes = planes;
        self.near = near;
        self.far = far;
        self.lights.clear();
        self.lights.extend(lights);
        self.packed.clear();
        self.packed
            .extend(self.lights.iter().map(farol_gpu::program::pack_light));
        // The slices span the depths the ranged lights reach, within the
        // planes: a camera's planes are far apart (the course's 0.01 to 100),
        // its lights near each other.
        let (mut reach_lo, mut reach_hi) = (f32::INFINITY, f32::NEG_INFINITY);
        for l in &self.lights {
            if l.vector.w == 1.0 && l.range > 0.0 {
                reach_lo = reach_lo.min(-l.vector.z - l.range);
                reach_hi = reach_hi.max(-l.vector.z + l.range);
            }
        }
        let (lo, hi) = (reach_lo.max(near), reach_hi.min(far));
        // Widened outward to steps of 2 % of depth, so that wandering
        // lights keep the slices (and the clusters' boxes) for several frames.
        let step = |d: f32, up: bool| {
            let k = (d / near).ln() / SLICE_STEP.ln();
            let k = if up { k.ceil() } else { k.floor() };
            (near * SLICE_STEP.powf(k)).clamp(near, far)
        };
        let (lo, hi) = if hi > lo {
            (step(lo, false), step(hi, true))
        } else {
            (lo, hi)
        };
        self.slices = if planes && hi > lo * 1.001 {
            [lo, hi]
        } else {
            [near, far]
        };
        self.depth = [
            self.slices[0].ln(),
            settings.slices as f32
                / (self.slices[1] / self.slices[0])
                    .ln()
                    .max(f32::MIN_POSITIVE),
        ];
        let key = (*projection, settings, self.slices);
        if self.planes && self.boxes_for != Some(key) {
            self.make_boxes();
            self.boxes_for = Some(key);
        }
        // The clusters a drawn box's block covers (the same conservative
        // block as a light's, so a fragment on a boundary is covered).
        self.occupied.clear();
        // The block around every drawn box: each light's is cut to it.
        let mut around = whole(settings);
        if let (Some(drawn), true) = (drawn, self.planes && settings.clusters() > 1) {
            let clusters = settings.clusters();
            self.occupied.resize(clusters, false);
            around = NONE;
            let (tx, ty) = (settings.tiles_x as usize, settings.tiles_y as usize);
            for &[lo, hi] in drawn {
                let span = self.box_span(0.5 * (lo + hi), 0.5 * (hi - lo));
                if is_empty(span) {
                    continue;
                }
                around = union(around, span);
                for s in span[4]..=span[5] {
                    for y in span[2]..=span[3] {
                        let row = (s as usize * ty + y as usize) * tx;
                        self.occupied[row + span[0] as usize..=row + span[1] as usize].fill(true);
                    }
                }
            }
        }
        self.spans.clear();
        for i in 0..self.lights.len() {
            let span = intersection(self.span(&self.lights[i]), around);
            self.spans.push(span);
        }
        // The (cluster, light) pairs in light order, counted per cluster;
        // then the running sums and the lists, a counting sort that keeps
        // each list in ascending light order.
        let clusters = settings.clusters();
        self.cells.clear();
        self.cells.resize(2 * clusters, 0);
        self.pairs.clear();
        let (tx, ty) = (settings.tiles_x as usize, settings.tiles_y as usize);
        // Within a ranged light's block, the clusters whose box its sphere
        // touches (without the projection's own planes: the whole block).
        let boxes: &[[Vec3; 2]] = if self.planes && clusters > 1 {
            &self.boxes
        } else {
            &[]
        };
        for (i, (span, light)) in self.spans.iter().zip(&self.lights).enumerate() {
            if is_empty(*span) {
                continue;
            }
            let sphere = (light.vector.w == 1.0 && light.range > 0.0 && !boxes.is_empty())
                .then(|| (light.vector.truncate(), light.range * light.range));
            for s in span[4]..=span[5] {
                for y in span[2]..=span[3] {
                    let row = (s as usize * ty + y as usize) * tx;
                    for x in span[0]..=span[1] {
                        let c = row + x as usize;
                        if self.occupied.get(c) == Some(&false) {
                            continue;
                        }
                        if let Some((centre, r2)) = sphere {
                            let [lo, hi] = boxes[c];
                            if centre.clamp(lo, hi).distance_squared(centre) > r2 {
                                continue;
                            }
                        }
                        self.cells[2 * c + 1] += 1;
                        self.pairs.push((c as u32, i as u32));
                    }
                }
            }
        }
        let mut first = 2 * clusters as u32;
        for c in 0..clusters {
            self.cells[2 * c] = first;
            first += self.cells[2 * c + 1];
            // Counted again as the lists fill.
            self.cells[2 * c + 1] = 0;
        }
        self.cells.resize(first as usize, 0);
        for &(c, i) in &self.pairs {
            let c = c as usize;
            let at = self.cells[2 * c] + self.cells[2 * c + 1];
            self.cells[at as usize] = i;
            self.cells[2 * c + 1] += 1;
        }
        keep_headroom(&mut self.pairs);
        keep_headroom(&mut self.cells);
    }

    /// Each cluster's eye-space box: the corners of its piece of the view
    /// volume (its tile's rectangle at its slice's two depths, the outer
    /// tiles and slices a little beyond the screen and the planes, where a
    /// fragment rounds into them), enlarged by 1 % of its size.
    fn make_boxes(&mut self) {
        let s = self.settings;
        let inverse = self.projection.inverse();
        let unproject = |x: f32, y: f32, z: f32| {
            let p = inverse * Vec4::new(x, y, z, 1.0);
            p.truncate() / p.w
        };
        let edge = |i: u32, n: u32| {
            let v = -1.0 + 2.0 * i as f32 / n as f32;
            if i == 0 {
                v - 0.01
            } else if i == n {
                v + 0.01
            } else {
                v
            }
        };
        // The first slice takes every fragment nearer, the last every one
        // farther (the shaders clamp the slice).
        let [lo, hi] = self.slices;
        let depth = |k: u32| {
            if k == 0 {
                self.near * 0.99
            } else if k == s.slices {
                self.far * 1.01
            } else {
                lo * (hi / lo).powf(k as f32 / s.slices as f32)
            }
        };
        // A plane through three points, its normal toward `toward`.
        let plane = |a: Vec3, b: Vec3, c: Vec3, toward: Vec3| {
            let mut n = (b - a).cross(c - a).normalize_or_zero();
            if n.dot(toward - a) < 0.0 {
                n = -n;
            }
            n.extend(-n.dot(a))
        };
        self.columns.clear();
        for i in 0..=s.tiles_x {
            let x = edge(i, s.tiles_x);
            self.columns.push(plane(
                unproject(x, -1.0, -1.0),
                unproject(x, 1.0, -1.0),
                unproject(x, -1.0, 1.0),
                unproject(x + 1.0, 0.0, 0.0),
            ));
        }
        self.rows.clear();
        for j in 0..=s.tiles_y {
            let y = edge(j, s.tiles_y);
            self.rows.push(plane(
                unproject(-1.0, y, -1.0),
                unproject(1.0, y, -1.0),
                unproject(-1.0, y, 1.0),
                unproject(0.0, y + 1.0, 0.0),
            ));
        }
        self.edges.clear();
        self.edges.extend((0..=s.slices).map(depth));
        // Each tile corner's ray, from the near plane to the far, once.
        self.rays.clear();
        for y in 0..=s.tiles_y {
            for x in 0..=s.tiles_x {
                let (nx, ny) = (edge(x, s.tiles_x), edge(y, s.tiles_y));
                self.rays
                    .push([unproject(nx, ny, -1.0), unproject(nx, ny, 1.0)]);
            }
        }
        self.boxes.clear();
        for slice in 0..s.slices {
            let (d0, d1) = (depth(slice), depth(slice + 1));
            for ty in 0..s.tiles_y {
                for tx in 0..s.tiles_x {
                    let mut lo = Vec3::splat(f32::INFINITY);
                    let mut hi = Vec3::splat(f32::NEG_INFINITY);
                    for (x, y) in [(tx, ty), (tx + 1, ty), (tx, ty + 1), (tx + 1, ty + 1)] {
                        let [a, b] = self.rays[(y * (s.tiles_x + 1) + x) as usize];
                        for d in [d0, d1] {
                            let t = (-d - a.z) / (b.z - a.z);
                            let p = a + (b - a) * t;
                            lo = lo.min(p);
                            hi = hi.max(p);
                        }
                    }
                    let margin = (hi - lo) * 0.01;
                    self.boxes.push([lo - margin, hi + margin]);
                }
            }
        }
    }

    /// The cluster a fragment at eye-space `p` reads ([`cluster_at`] of
    /// this grid's uniforms).
    pub fn cluster_of(&self, p: Vec3) -> usize {
        cluster_at(
            &self.projection,
            self.grid_uniform(),
            self.depth_uniform(),
            p,
        )
    }

    /// The lights cluster `cluster` lists, `(index, light)` in ascending
    /// order.
    pub fn cluster_lights(
        &self,
        cluster: usize,
    ) -> impl Iterator<Item = (usize, &LightUniform)> + '_ {
        self.buffers(0)
            .into_iter()
            .flat_map(move |b| b.cluster_lights(cluster))
    }

    /// The buffers as a draw carries them, for the pass `key` names; `None`
    /// when the pass does not use them ([`LightGrid::active`]).
    #[inline]
    pub fn buffers(&self, key: u64) -> Option<farol_gpu::LightBuffers<'_>> {
        self.active.then(|| farol_gpu::LightBuffers {
            key,
            lights: &self.lights,
            light_bytes: self.light_bytes(),
            cells: &self.cells,
        })
    }

    /// The lights a fragment at eye-space `p` loops over.
    pub fn lights_at(&self, p: Vec3) -> impl Iterator<Item = (usize, &LightUniform)> + '_ {
        self.cluster_lights(self.cluster_of(p))
    }

    /// The columns, rows and slices a sphere touches, each slab on its own
    /// (planes between tiles, edges between slices), the radius 0.1 %
    /// larger for rounding: `[x0, x1, y0, y1, s0, s1]`, `x0 > x1` for none.
    fn slabs(&self, centre: Vec3, r: f32) -> [u32; 6] {
        let r = r * 1.001 + 1e-5 * centre.length();
        let range = |planes: &[Vec4]| -> (u32, u32) {
            let d = |i: usize| planes[i].truncate().dot(centre) + planes[i].w;
            let n = planes.len() - 1;
            let mut lo = u32::MAX;
            let mut hi = 0;
            for i in 0..n {
                if d(i) >= -r && d(i + 1) <= r {
                    lo = lo.min(i as u32);
                    hi = i as u32;
                }
            }
            if lo == u32::MAX { (1, 0) } else { (lo, hi) }
        };
        let (x0, x1) = range(&self.columns);
        let (y0, y1) = range(&self.rows);
        let depth = -centre.z;
        let (mut s0, mut s1) = (u32::MAX, 0);
        for k in 0..self.edges.len() - 1 {
            if depth + r >= self.edges[k] && depth - r <= self.edges[k + 1] {
                s0 = s0.min(k as u32);
                s1 = k as u32;
            }
        }
        if s0 == u32::MAX {
            return NONE;
        }
        [x0, x1, y0, y1, s0, s1]
    }

    /// The block of clusters light `l` can reach (everything without a
    /// range): the block of its bounding box's projection, cut to the slabs
    /// its sphere touches when the projection's planes are known.
    fn span(&self, l: &LightUniform) -> [u32; 6] {
        let block = self.projected_span(l);
        if !self.planes
            || self.columns.is_empty()
            || l.vector.w != 1.0
            || l.range <= 0.0
            || self.settings.clusters() == 1
        {
            return block;
        }
        intersection(block, self.slabs(l.vector.truncate(), l.range))
    }

    /// The block of clusters light `l`'s bounding box projects to
    /// (everything without a range).
    fn projected_span(&self, l: &LightUniform) -> [u32; 6] {
        let s = self.settings;
        let all = whole(s);
        // One cluster is the brute-force loop: every light, none culled.
        if l.vector.w != 1.0 || l.range <= 0.0 || s.clusters() == 1 {
            return all;
        }
        self.box_span(l.vector.truncate(), Vec3::splat(l.range))
    }

    /// The block of clusters an eye-space box (its centre and half sizes)
    /// projects to, with a margin of a hundredth of a cluster: every point
    /// in the box finds its cluster ([`LightGrid::cluster_of`]) in it.
    fn box_span(&self, centre: Vec3, half: Vec3) -> [u32; 6] {
        let s = self.settings;
        // Depth: the box's nearest and farthest eye distances.
        let (d0, d1) = (-centre.z - half.z, -centre.z + half.z);
        if self.planes && (d1 < self.near * 0.999 || d0 > self.far * 1.001) {
            return NONE;
        }
        let slice = |d: f32, margin: f32| -> i64 {
            if d <= 0.0 {
                return i64::MIN / 2;
            }
            ((d.ln() - self.depth[0]) * self.depth[1] + margin).floor() as i64
        };
        let clamp = |v: i64, n: u32| v.clamp(0, i64::from(n) - 1) as u32;
        let (s0, s1) = (slice(d0, -0.01), slice(d1, 0.01));
        // The screen: the bounding box's corners, projected; a corner at or
        // behind the eye plane of a perspective camera: the whole screen.
        let mut lo = glam::Vec2::splat(f32::INFINITY);
        let mut hi = glam::Vec2::splat(f32::NEG_INFINITY);
        let mut whole = false;
        for corner in 0..8 {
            let offset = Vec3::new(
                if corner & 1 == 0 { -half.x } else { half.x },
                if corner & 2 == 0 { -half.y } else { half.y },
                if corner & 4 == 0 { -half.z } else { half.z },
            );
            let c = self.projection * (centre + offset).extend(1.0);
            if c.w <= 1e-6 {
                whole = true;
                break;
            }
            let ndc = c.truncate().truncate() / c.w;
            lo = lo.min(ndc);
            hi = hi.max(ndc);
        }
        let tile = |ndc: f32, n: u32, margin: f32| -> i64 {
            ((ndc * 0.5 + 0.5) * n as f32 + margin).floor() as i64
        };
        let (x0, x1, y0, y1) = if whole {
            (0, i64::from(s.tiles_x) - 1, 0, i64::from(s.tiles_y) - 1)
        } else {
            (
                tile(lo.x, s.tiles_x, -0.01),
                tile(hi.x, s.tiles_x, 0.01),
                tile(lo.y, s.tiles_y, -0.01),
                tile(hi.y, s.tiles_y, 0.01),
            )
        };
        if x1 < 0 || y1 < 0 || x0 >= i64::from(s.tiles_x) || y0 >= i64::from(s.tiles_y) {
            return NONE;
        }
        [
            clamp(x0, s.tiles_x),
            clamp(x1, s.tiles_x),
            clamp(y0, s.tiles_y),
            clamp(y1, s.tiles_y),
            clamp(s0, s.slices),
            clamp(s1, s.slices),
        ]
    }
}

/// A block of clusters, `[x0, x1, y0, y1, s0, s1]` inclusive, holding none.
const NONE: [u32; 6] = [u32::MAX, 0, u32::MAX, 0, u32::MAX, 0];

/// Every cluster of a grid of `settings`.
fn whole(settings: ClusterSettings) -> [u32; 6] {
    [
        0,
        settings.tiles_x - 1,
        0,
        settings.tiles_y - 1,
        0,
        settings.slices - 1,
    ]
}

/// Whether a block holds no cluster (a range of it is reversed).
fn is_empty(b: [u32; 6]) -> bool {
    b[0] > b[1] || b[2] > b[3] || b[4] > b[5]
}

/// The clusters in both blocks.
fn intersection(a: [u32; 6], b: [u32; 6]) -> [u32; 6] {
    [
        a[0].max(b[0]),
        a[1].min(b[1]),
        a[2].max(b[2]),
        a[3].min(b[3]),
        a[4].max(b[4]),
        a[5].min(b[5]),
    ]
}

/// The smallest block holding both.
fn union(a: [u32; 6], b: [u32; 6]) -> [u32; 6] {
    [
        a[0].min(b[0]),
        a[1].max(b[1]),
        a[2].min(b[2]),
        a[3].max(b[3]),
        a[4].min(b[4]),
        a[5].max(b[5]),
    ]
}

pub use farol_gpu::lights::{cluster_at, keep_headroom};

/// The near and far distances of a projection (GL clip depth −1 and 1 at
/// the centre of the view, unprojected); `None` unless `0 < near < far`.
pub fn near_far(projection: &Mat4) -> Option<(f32, f32)> {
    let inverse = projection.inverse();
    let at = |z: f32| {
        let p = inverse * Vec4::new(0.0, 0.0, z, 1.0);
        -p.z / p.w
    };
    let (near, far) = (at(-1.0), at(1.0));
    (near.is_finite() && far.is_finite() && near > 0.0 && far > near).then_some((near, far))
}
