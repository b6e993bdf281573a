//! Practice 6: billboards, particles and their emitters.
//!
//! A [`Billboard`] is a unit quad that always faces the camera. A
//! [`Particle`] is a billboard that moves, turns and fades; an [`Emitter`]
//! makes them at a random rate with random values drawn from its ranges,
//! updates them and drops the dead ones. Everything random comes from the
//! emitter's own seeded [`Rng`], and the world advances emitters in fixed
//! steps ([`crate::world::World::update`]), so a scene at a given time has the same
//! particles on every device and on every run.
//!
//! Drawing: a billboard is one draw of a shared quad. An emitter is **one
//! draw for all its particles**: each camera pass writes every live
//! particle's quad, already facing that camera, into a streamed
//! [`Buffer`] (world space, one colour a particle in the colour stream),
//! sorted back to front. The course draws each particle on its own, in
//! creation order, unsorted.

use std::sync::{Arc, OnceLock};

use glam::{Mat3, Mat4, Vec2, Vec3, Vec3A, Vec4};

use crate::material::Material;
use crate::mesh::{Buffer, Vertex};
use crate::random::Rng;
use crate::transform::Transform;

/// Live particles one emitter may hold; emission stops at it (with one
/// warning) until some die.
pub const MAX_PARTICLES: usize = 100_000;
/// The highest emission rate an emitter takes, in particles a second:
/// 10,000 in each step of 1/60 s.
pub const MAX_RATE: f32 = 600_000.0;

/// The unit quad every billboard draws: −0.5..0.5 in x and y at z = 0,
/// facing +Z, texture coordinates (0, 0)–(1, 1), counter-clockwise.
pub fn unit_quad() -> &'static Arc<Buffer> {
    static QUAD: OnceLock<Arc<Buffer>> = OnceLock::new();
    QUAD.get_or_init(|| {
        let vertices = CORNERS.map(|(corner, uv)| Vertex::new(corner.extend(0.0), uv, Vec3::Z));
        #[allow(clippy::expect_used)] // six indices below four vertices
        let quad =
            Buffer::new(vertices.to_vec(), QUAD_INDICES.to_vec()).expect("the unit quad is valid");
        Arc::new(quad)
    })
}

/// The corners of the unit quad and their texture coordinates.
const CORNERS: [(Vec2, Vec2); 4] = [
    (Vec2::new(-0.5, -0.5), Vec2::new(0.0, 0.0)),
    (Vec2::new(0.5, -0.5), Vec2::new(1.0, 0.0)),
    (Vec2::new(0.5, 0.5), Vec2::new(1.0, 1.0)),
    (Vec2::new(-0.5, 0.5), Vec2::new(0.0, 1.0)),
];

/// The quad's two counter-clockwise triangles over [`CORNERS`].
const QUAD_INDICES: [u32; 6] = [0, 1, 2, 0, 2, 3];

/// A float's bits as an integer that sorts as the floats do (negative
/// below positive; NaN past infinity).
fn ordered_bits(x: f32) -> u32 {
    let b = x.to_bits();
    if b & 0x8000_0000 != 0 {
        !b
    } else {
        b | 0x8000_0000
    }
}

/// `(sin, cos)` of an angle in degrees, written out so that a stream is
/// the same bits whatever the platform's `libm`, and exact at every
/// multiple of 90° (where `to_radians().sin_cos()` gives 1e-8 for 0): the
/// angle is reduced to its nearest multiple of 90° in degrees, and Cephes's
/// minimax polynomials (`sinf`, `cosf`) take the rest, within ±45°, to
/// about 1 ulp. Cheaper than the library's call, and the stream makes one a
/// particle a frame.
pub fn sin_cos_degrees(degrees: f32) -> (f32, f32) {
    let turns = degrees * (1.0 / 90.0);
    if turns.is_nan() || turns.abs() >= 4_194_304.0 {
        // Past 2²² quarter turns (or NaN) the float holds no fraction of one.
        return degrees.to_radians().sin_cos();
    }
    // Rounded to the nearest quarter turn by adding 1.5·2²³, whose float
    // keeps no fraction (baseline x86-64 has no rounding instruction; a
    // `round` call costs more than the polynomials), the quarter's count
    // left in the low bits.
    const SHIFT: f32 = 12_582_912.0;
    let shifted = turns + SHIFT;
    let quarter = shifted - SHIFT;
    let k = shifted.to_bits() & 3;
    let x = (degrees - quarter * 90.0) * (std::f32::consts::PI / 180.0);
    let z = x * x;
    let sin = x + x * z * (-1.666_665_5e-1 + z * (8.332_161e-3 + z * -1.951_529_6e-4));
    let cos = 1.0 - 0.5 * z + z * z * (4.166_664_6e-2 + z * (-1.388_731_6e-3 + z * 2.443_315_7e-5));
    // The quarter turns, without a branch (random spins would mispredict
    // one): odd ones swap sine and cosine, and the sign bits follow.
    let (a, b) = if k & 1 == 0 { (sin, cos) } else { (cos, sin) };
    (
        f32::from_bits(a.to_bits() ^ ((k & 2) << 30)),
        f32::from_bits(b.to_bits() ^ (((k + 1) & 2) << 30)),
    )
}

/// A turn of `degrees` about Z, through [`sin_cos_degrees`] (a billboard
/// and a particle at the same spin turn by the same bits).
fn rotation_z_degrees(degrees: f32) -> Mat3 {
    let (s, c) = sin_cos_degrees(degrees);
    Mat3::from_cols(Vec3::new(c, s, 0.0), Vec3::new(-s, c, 0.0), Vec3::Z)
}

/// Sorts `keys` by their upper 32 bits, keeping the order of equal ones (an
/// LSD radix sort in three passes of 11, 11 and 10 bits, their counts taken
/// in one read; a pass whose digit is the same in every key is skipped).
/// `scratch` is its second buffer, kept by the caller so a steady sort
/// allocates nothing.
fn radix_sort_by_high_half(keys: &mut Vec<u64>, scratch: &mut Vec<u64>) {
    const BITS: u32 = 11;
    const DIGITS: usize = 1 << BITS;
    let digit = |k: u64, pass: u32| ((k >> (32 + BITS * pass)) as usize) & (DIGITS - 1);
    let mut counts = [[0u32; DIGITS]; 3];
    for &k in keys.iter() {
        for (pass, c) in (0..).zip(counts.iter_mut()) {
            c[digit(k, pass)] += 1;
        }
    }
    scratch.clear();
    scratch.resize(keys.len(), 0);
    for (pass, c) in (0..).zip(counts.iter_mut()) {
        if c.iter().any(|&n| n as usize == keys.len()) {
            continue;
        }
        let mut at = 0;
        for n in c.iter_mut() {
            let here = *n;
            *n = at;
            at += here;
        }
        for &k in keys.iter() {
            let d = digit(k, pass);
            scratch[c[d] as usize] = k;
            c[d] += 1;
        }
        std::mem::swap(keys, scratch);
    }
}

/// The model matrix of a billboard, the course's:
/// `T(position) · R_view⁻¹ · Rz(spin) · S(size.x, size.y, 1) · S(scale)`.
/// `R_view⁻¹` is the transpose of the view's rotation (the camera's own
/// rotation), so the quad's +Z points back at the camera and its x and y
/// are the screen's; `spin` is in degrees, counter-clockwise on screen.
pub fn billboard_matrix(view: &Mat4, position: Vec3, spin: f32, size: Vec2, scale: Vec3) -> Mat4 {
    let facing = Mat3::from_mat4(*view).transpose();
    Mat4::from_translation(position)
        * Mat4::from_mat3(facing)
        * Mat4::from_mat3(rotation_z_degrees(spin))
        * Mat4::from_scale(Vec3::new(size.x * scale.x, size.y * scale.y, scale.z))
}

/// The size in pixels of a material's colour image, or 1 × 1 without one
/// (the course's default billboard size).
pub fn texture_size(material: &Material) -> Vec2 {
    material
        .image()
        .and_then(crate::material::ImageRef::size)
        .map_or(Vec2::ONE, |(w, h)| Vec2::new(w as f32, h as f32))
}

/// The course's Billboard: a material on a unit quad that faces the camera.
#[derive(Debug, Clone, PartialEq)]
pub struct Billboard {
    /// What it looks like.
    pub material: Material,
    /// Its size in world units (default: the texture's size in pixels, or 1 × 1).
    pub size: Vec2,
    /// Its turn about the view axis, in degrees, counter-clockwise.
    pub spin: f32,
}

impl Billboard {
    /// A billboard of `material`, sized as its texture in pixels (1 × 1
    /// without one), not turned.
    pub fn new(material: Material) -> Self {
        Self {
            size: texture_size(&material),
            material,
            spin: 0.0,
        }
    }

    /// Its model matrix seen through `view`, at `transform`'s position and
    /// scale ([`billboard_matrix`]; the entity's rotation is not used: a
    /// billboard faces the camera).
    pub fn model_matrix(&self, view: &Mat4, transform: &Transform) -> Mat4 {
        billboard_matrix(
            view,
            transform.position,
            self.spin,
            self.size,
            transform.scale,
        )
    }
}

/// One particle: a billboard that moves, turns and fades.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Particle {
    /// World-space position.
    pub position: Vec3,
    /// World units a second.
    pub velocity: Vec3,
    /// Turn about the view axis, degrees.
    pub spin: f32,
    /// Degrees a second.
    pub spin_velocity: f32,
    /// Size in world units.
    pub size: Vec2,
    /// Colour (RGBA) multiplied into the emitter's material; with autofade
    /// its alpha is the life left.
    pub color: Vec4,
    /// Seconds it lives.
    pub lifetime: f32,
    /// Seconds it has left.
    pub remaining: f32,
    /// Whether its alpha follows `remaining / lifetime`.
    pub autofade: bool,
}

impl Particle {
    /// A particle at `position`, not turned, with all its life left.
    pub fn new(position: Vec3, size: Vec2, color: Vec4, lifetime: f32, autofade: bool) -> Self {
        let mut p = Self {
            position,
            velocity: Vec3::ZERO,
            spin: 0.0,
            spin_velocity: 0.0,
            size,
            color,
            lifetime,
            remaining: lifetime,
            autofade,
        };
        p.fade();
        p
    }

    /// One update of `dt` seconds, the course's:
    /// `remaining = max(remaining − dt, 0)`, `position += velocity·dt`,
    /// `spin += spin_velocity·dt`, and with autofade
    /// `alpha = remaining / lifetime`.
    pub fn update(&mut self, dt: f32) {
        self.remaining = (self.remaining - dt).max(0.0);
        self.position += self.velocity * dt;
        self.spin += self.spin_velocity * dt;
        self.fade();
    }

    fn fade(&mut self) {
        if self.autofade {
            self.color.w = if self.lifetime > 0.0 {
                self.remaining / self.lifetime
            } else {
                0.0
            };
        }
    }

    /// Whether it has life left.
    pub fn is_alive(&self) -> bool {
        self.remaining > 0.0
    }
}

/// A range `min..=max` an emitter draws a value from, uniformly (per
/// component for vectors).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Span<T> {
    /// The smallest value.
    pub min: T,
    /// The largest value.
    pub max: T,
}

impl<T: Copy> Span<T> {
    /// The range `min..=max`.
    pub const fn new(min: T, max: T) -> Self {
        Self { min, max }
    }
    /// The range holding `value` alone.
    pub const fn just(value: T) -> Self {
        Self {
            min: value,
            max: value,
        }
    }
}

/// What an emitter refuses.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EmitterError {
    /// A range whose minimum exceeds its maximum.
    #[error("{name}: min {min} is greater than max {max}")]
    Inverted {
        /// The range (`"rate"`, `"velocity.y"`…).
        name: String,
        /// Its minimum.
        min: f32,
        /// Its maximum.
        max: f32,
    },
    /// A negative rate, lifetime or scale.
    #[error("{name}: {value} is negative")]
    Negative {
        /// The range.
        name: String,
        /// The value.
        value: f32,
    },
    /// A NaN or an infinity.
    #[error("{name}: {value} is not a finite number")]
    NotFinite {
        /// The range.
        name: String,
        /// The value.
        value: f32,
    },
    /// A rate above [`MAX_RATE`].
    #[error("rate: {value} particles a second is above farol's cap of {MAX_RATE}")]
    RateTooHigh {
        /// The rate asked for.
        value: f32,
    },
}

/// Checks one component range.
fn check(name: &str, min: f32, max: f32, non_negative: bool) -> Result<(), EmitterError> {
    for value in [min, max] {
        if !value.is_finite() {
            return Err(EmitterError::NotFinite {
                name: name.into(),
                value,
            });
        }
        if non_negative && value < 0.0 {
            return Err(EmitterError::Negative {
                name: name.into(),
                value,
            });
        }
    }
    if min > max {
        return Err(EmitterError::Inverted {
            name: name.into(),
            min,
            max,
        });
    }
    Ok(())
}

/// Checks a vector range per component (`name.x`, `name.y`…).
fn check_components(name: &str, min: &[f32], max: &[f32]) -> Result<(), EmitterError> {
    const AXES: [&str; 4] = ["x", "y", "z", "w"];
    for (i, (lo, hi)) in min.iter().zip(max).enumerate() {
        check(&format!("{name}.{}", AXES[i]), *lo, *hi, false)?;
    }
    Ok(())
}

/// The course's Emitter: makes particles of one material at a random rate,
/// each with values drawn from its ranges, and updates them.
///
/// Each [`Emitter::update`] of `dt` seconds:
/// 1. while emitting, `n = uniform(rate)·dt + carry`: ⌊n⌋ new particles,
///    and the fraction carried to the next update;
/// 2. each starts at the emitter's position with, drawn in this order,
///    velocity x, y, z, spin velocity, scale, lifetime and colour r, g, b,
///    a; its size is the texture's pixel size × scale;
/// 3. every particle is updated ([`Particle::update`]) and the dead are
///    removed, emitting or not.
///
/// A clone shares its original's streams until either writes one: the
/// writer then makes its own.
#[derive(Debug, Clone)]
pub struct Emitter {
    /// The particles' material (its colour multiplies each particle's).
    pub material: Material,
    autofade: bool,
    rate: Span<f32>,
    velocity: Span<Vec3>,
    spin_velocity: Span<f32>,
    scale: Span<f32>,
    lifetime: Span<f32>,
    color: Span<Vec4>,
    emitting: bool,
    carry: f32,
    rng: Rng,
    /// The texture's size in pixels (1 × 1 without one).
    sprite: Vec2,
    /// Live particles in creation order; the pool keeps its capacity.
    particles: Vec<Particle>,
    warned_full: bool,
    /// One streamed buffer per camera pass of a frame (each faces its camera).
    streams: Vec<Arc<Buffer>>,
    /// Scratch for sorting: a key a particle, its eye-space depth's
    /// [`ordered_bits`] then its index; and the radix sort's second buffer.
    order: Vec<u64>,
    scratch: Vec<u64>,
}

impl Emitter {
    /// An emitter of `material`, emitting, seeded with 0: rate 10 a
    /// second, no velocity or spin, scale 1, lifetime 1 s, white.
    pub fn new(material: Material, autofade: bool) -> Self {
        Self {
            sprite: texture_size(&material),
            material,
            autofade,
            rate: Span::just(10.0),
            velocity: Span::just(Vec3::ZERO),
            spin_velocity: Span::just(0.0),
            scale: Span::just(1.0),
            lifetime: Span::just(1.0),
            color: Span::just(Vec4::ONE),
            emitting: true,
            carry: 0.0,
            rng: Rng::new(0),
            particles: Vec::new(),
            warned_full: false,
            streams: Vec::new(),
            order: Vec::new(),
            scratch: Vec::new(),
        }
    }

    /// Restarts its generator from `seed`.
    pub fn set_seed(&mut self, seed: u64) {
        self.rng = Rng::new(seed);
    }
    /// Whether new particles fade with the life they have left.
    pub fn autofade(&self) -> bool {
        self.autofade
    }
    /// Sets autofade for the particles made from now on.
    pub fn set_autofade(&mut self, autofade: bool) {
        self.autofade = autofade;
    }
    /// Particles a second.
    pub fn rate(&self) -> Span<f32> {
        self.rate
    }
    /// Sets the rate range: finite, not negative, min ≤ max, at most [`MAX_RATE`].
    pub fn set_rate(&mut self, min: f32, max: f32) -> Result<(), EmitterError> {
        check("rate", min, max, true)?;
        if max > MAX_RATE {
            return Err(EmitterError::RateTooHigh { value: max });
        }
        self.rate = Span::new(min, max);
        Ok(())
    }
    /// Initial velocity, world units a second, drawn per component.
    pub fn velocity(&self) -> Span<Vec3> {
        self.velocity
    }
    /// Sets the velocity range (each component min ≤ max).
    pub fn set_velocity(&mut self, min: Vec3, max: Vec3) -> Result<(), EmitterError> {
        check_components("velocity", &min.to_array(), &max.to_array())?;
        self.velocity = Span::new(min, max);
        Ok(())
    }
    /// Spin velocity, degrees a second.
    pub fn spin_velocity(&self) -> Span<f32> {
        self.spin_velocity
    }
    /// Sets the spin velocity range.
    pub fn set_spin_velocity(&mut self, min: f32, max: f32) -> Result<(), EmitterError> {
        check("spin_velocity", min, max, false)?;
        self.spin_velocity = Span::new(min, max);
        Ok(())
    }
    /// Scale, times the texture's pixel size.
    pub fn scale(&self) -> Span<f32> {
        self.scale
    }
    /// Sets the scale range (not negative).
    pub fn set_scale(&mut self, min: f32, max: f32) -> Result<(), EmitterError> {
        check("scale", min, max, true)?;
        self.scale = Span::new(min, max);
        Ok(())
    }
    /// Lifetime, seconds.
    pub fn lifetime(&self) -> Span<f32> {
        self.lifetime
    }
    /// Sets the lifetime range (not negative).
    pub fn set_lifetime(&mut self, min: f32, max: f32) -> Result<(), EmitterError> {
        check("lifetime", min, max, true)?;
        self.lifetime = Span::new(min, max);
        Ok(())
    }
    /// Colour (RGBA), drawn per component.
    pub fn color(&self) -> Span<Vec4> {
        self.color
    }
    /// Sets the colour range (each component min ≤ max).
    pub fn set_color(&mut self, min: Vec4, max: Vec4) -> Result<(), EmitterError> {
        check_components("color", &min.to_array(), &max.to_array())?;
        self.color = Span::new(min, max);
        Ok(())
    }
    /// Starts or stops emission (live particles go on until they die).
    pub fn emit(&mut self, emitting: bool) {
        self.emitting = emitting;
    }
    /// Whether it is emitting.
    pub fn is_emitting(&self) -> bool {
        self.emitting
    }
    /// The live particles, in creation order.
    pub fn particles(&self) -> &[Particle] {
        &self.particles
    }
    /// The fraction of a particle carried to the next update.
    pub fn carry(&self) -> f32 {
        self.carry
    }
    /// The texture's size in pixels that scales every particle.
    pub fn sprite_size(&self) -> Vec2 {
        self.sprite
    }

    /// The most particles it can hold at once with updates of `dt`: each
    /// lives at most `lifetime.max` (rounded up to a whole update) and at
    /// most `rate.max · dt` are made an update, plus one carried; never more
    /// than [`MAX_PARTICLES`].
    pub fn live_bound(&self, dt: f32) -> usize {
        let bound = f64::from(self.rate.max) * f64::from(self.lifetime.max + dt.max(0.0));
        (bound.ceil() as usize + 1).min(MAX_PARTICLES)
    }

    /// One update of `dt` seconds with the emitter at `origin` (see the type).
    /// The pool is reserved for [`Emitter::live_bound`] particles, so updates
    /// at a steady rate allocate nothing.
    pub fn update(&mut self, dt: f32, origin: Vec3) {
        let bound = self.live_bound(dt);
        if self.particles.capacity() < bound {
            self.particles.reserve(bound - self.particles.len());
        }
        if self.emitting {
            let n = self.rng.range(self.rate.min, self.rate.max) * dt + self.carry;
            let whole = n.floor();
            self.carry = n - whole;
            let room = MAX_PARTICLES - self.particles.len();
            let mut count = whole as usize;
            if count > room {
                if !self.warned_full {
                    self.warned_full = true;
                    log::warn!(
                        "an emitter holds {MAX_PARTICLES} particles, farol's cap: \
                         no more until some die"
                    );
                }
                count = room;
            }
            for _ in 0..count {
                let p = self.spawn(origin);
                self.particles.push(p);
            }
        }
        for p in &mut self.particles {
            p.update(dt);
        }
        self.particles.retain(Particle::is_alive);
    }

    fn spawn(&mut self, origin: Vec3) -> Particle {
        let r = &mut self.rng;
        let (v, c) = (self.velocity, self.color);
        let velocity = Vec3::new(
            r.range(v.min.x, v.max.x),
            r.range(v.min.y, v.max.y),
            r.range(v.min.z, v.max.z),
        );
        let spin_velocity = r.range(self.spin_velocity.min, self.spin_velocity.max);
        let scale = r.range(self.scale.min, self.scale.max);
        let lifetime = r.range(self.lifetime.min, self.lifetime.max);
        let color = Vec4::new(
            r.range(c.min.x, c.max.x),
            r.range(c.min.y, c.max.y),
            r.range(c.min.z, c.max.z),
            r.range(c.min.w, c.max.w),
        );
        let mut p = Particle::new(origin, self.sprite * scale, color, lifetime, self.autofade);
        p.velocity = velocity;
        p.spin_velocity = spin_velocity;
        p
    }

    /// Writes every live particle, facing the camera of `view`, into the
    /// stream of camera pass `pass`, farthest first (equal depths in
    /// creation order), and returns it; `None` with no live particles.
    /// The quads are in world space (draw them with the identity model
    /// matrix); each particle's colour goes to its four vertices.
    pub fn write_stream(&mut self, pass: usize, view: &Mat4) -> Option<&Arc<Buffer>> {
        if self.particles.is_empty() {
            return None;
        }
        while self.streams.len() <= pass {
            self.streams.push(Arc::new(Buffer::default()));
        }
        self.order.clear();
        self.scratch.clear();
        // Both sized for the pool (the sort swaps them), so the keys, their
        // scratch and the stream never grow again.
        let capacity = self.particles.capacity();
        self.order.reserve(capacity);
        self.scratch.reserve(capacity);
        // Far first: eye space looks down −Z, so ascending z; equal depths
        // in creation order. One integer key a particle (the depth's bits,
        // ordered as the floats are, then the index): an unstable integer
        // sort, allocation-free, is stable by the index.
        let depth = view.row(2);
        for (i, p) in self.particles.iter().enumerate() {
            let z = depth.dot(p.position.extend(1.0));
            self.order
                .push((u64::from(ordered_bits(z)) << 32) | i as u64);
        }
        radix_sort_by_high_half(&mut self.order, &mut self.scratch);
        if Arc::get_mut(&mut self.streams[pass]).is_none() {
            // Someone holds the last frame's stream (a clone of this
            // emitter, a recorder): write a new one.
            self.streams[pass] = Arc::new(Buffer::default());
        }
        let stream = Arc::get_mut(&mut self.streams[pass])?;
        let (particles, order) = (&self.particles, &self.order);
        // The camera's axes: [`billboard_matrix`] applied to the unit quad's
        // corners, without building a matrix a particle.
        let facing = Mat3::from_mat4(*view).transpose();
        let (right, up) = (facing.x_axis, facing.y_axis);
        let normal = facing.z_axis.normalize_or(Vec3::Z);
        let n = order.len();
        let written = stream.rewrite_with(|vertices, colors, indices| {
            vertices.reserve((4 * capacity).saturating_sub(vertices.len()));
            colors.reserve((4 * capacity).saturating_sub(colors.len()));
            // Last frame's vectors, overwritten in place: only a grown part
            // is filled first, and whole-quad slices spare a capacity check
            // a vertex.
            vertices.resize(4 * n, Vertex::default());
            colors.resize(4 * n, Vec4::ZERO);
            let quads = vertices.chunks_exact_mut(4).zip(colors.chunks_exact_mut(4));
            // The box around the corners, gathered as they are written (no
            // second pass over the stream): a quad's corners lie within its
            // centre ± half the sum of its axes' magnitudes, a few ulps
            // wider than the corners' own box at most.
            let (mut lo, mut hi) = (Vec3A::INFINITY, Vec3A::NEG_INFINITY);
            for ((quad, color), &key) in quads.zip(order) {
                let p = &particles[(key & 0xffff_ffff) as usize];
                let (s, c) = sin_cos_degrees(p.spin);
                let x = (right * c + up * s) * p.size.x;
                let y = (up * c - right * s) * p.size.y;
                for (v, (corner, uv)) in quad.iter_mut().zip(CORNERS) {
                    *v = Vertex::new(p.position + x * corner.x + y * corner.y, uv, normal);
                }
                color.fill(p.color);
                let centre = Vec3A::from(p.position);
                let reach = (Vec3A::from(x).abs() + Vec3A::from(y).abs()) * 0.5;
                lo = lo.min(centre - reach);
                hi = hi.max(centre + reach);
            }
            // Two triangles a quad, the same pattern every frame: rewritten
            // only when the count changes.
            if indices.get().len() != 6 * n {
                let indices = indices.get_mut();
                indices.reserve((6 * capacity).saturating_sub(indices.len()));
                indices.clear();
                for q in 0..n as u32 {
                    let f = 4 * q;
                    indices.extend_from_slice(&QUAD_INDICES.map(|i| f + i));
                }
            }
            // Widened by the sums' rounding: the box must hold every corner.
            let slack = (hi - lo).abs().max(lo.abs()).max(hi.abs()) * (4.0 * f32::EPSILON);
            Some(((lo - slack).into(), (hi + slack).into()))
        });
        // Quads of whole triangles with one colour a vertex: always valid.
        written.ok()?;
        self.streams.get(pass)
    }

    /// The stream camera pass `pass` wrote last.
    pub fn stream(&self, pass: usize) -> Option<&Arc<Buffer>> {
        self.streams.get(pass)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    const STEP: f32 = 1.0 / 60.0;

    fn smoke() -> Emitter {
        let mut e = Emitter::new(Material::new(), true);
        e.set_rate(5.0, 10.0).unwrap();
        e.set_lifetime(1.0, 5.0).unwrap();
        e.set_velocity(Vec3::new(-0.1, 1.0, -0.1), Vec3::new(0.1, 4.0, 0.1))
            .unwrap();
        e.set_spin_velocity(30.0, 60.0).unwrap();
        e.set_scale(0.05, 0.1).unwrap();
        e.set_color(Vec4::new(0.2, 0.3, 0.4, 0.5), Vec4::new(0.6, 0.7, 0.8, 0.9))
            .unwrap();
        e.set_seed(11);
        e
    }

    #[test]
    fn sines_and_cosines_of_degrees_are_within_two_ulps_and_exact_on_the_axes() {
        let ulp = |x: f32| (x.abs().max(f32::MIN_POSITIVE)).to_bits();
        let mut worst = 0.0f64;
        for i in -200_000..=200_000 {
            let d = i as f32 * 0.0137;
            let (s, c) = sin_cos_degrees(d);
            let r = f64::from(d).to_radians();
            for (got, want) in [(s, r.sin()), (c, r.cos())] {
                // Against the f64 value, in units of the f32 result's ulp
                // (absolute near zero, where the angle's own rounding rules).
                let unit = f64::from(f32::from_bits(ulp(want as f32) + 1) - want.abs() as f32);
                worst = worst.max((f64::from(got) - want).abs() / unit.max(1e-9));
            }
        }
        assert!(worst <= 2.0, "worst {worst} ulps");
        for q in -8i32..=8 {
            let want = [(0.0, 1.0), (1.0, 0.0), (0.0, -1.0), (-1.0, 0.0)][q.rem_euclid(4) as usize];
            assert_eq!(sin_cos_degrees(90.0 * q as f32), want, "{q} quarter turns");
        }
    }

    #[test]
    fn a_particle_moves_turns_and_fades_as_the_course_says() {
        let mut p = Particle::new(Vec3::ZERO, Vec2::ONE, Vec4::ONE, 2.0, true);
        p.velocity = Vec3::new(1.0, 2.0, 0.0);
        p.spin_velocity = 90.0;
        p.update(0.5);
        assert_eq!(p.remaining, 1.5);
        assert_eq!(p.position, Vec3::new(0.5, 1.0, 0.0));
        // The spin drawing reads (students turn a quaternion it never reads).
        assert_eq!(p.spin, 45.0);
        assert_eq!(p.color.w, 0.75);
        p.update(5.0);
        assert_eq!((p.remaining, p.color.w, p.is_alive()), (0.0, 0.0, false));
        // Without autofade the colour's alpha stays.
        let mut q = Particle::new(Vec3::ZERO, Vec2::ONE, Vec4::splat(0.5), 1.0, false);
        q.update(0.5);
        assert_eq!(q.color.w, 0.5);
    }

    #[test]
    fn drawn_values_stay_in_their_ranges() {
        let mut e = smoke();
        let origin = Vec3::new(0.0, 7.0, 0.0);
        let mut seen = 0;
        for _ in 0..600 {
            let before: Vec<Particle> = e.particles().to_vec();
            e.update(STEP, origin);
            // The newest particles were made this step: one update old.
            for p in &e.particles()[before.len().min(e.particles().len())..] {
                seen += 1;
                let v = p.velocity;
                assert!((-0.1..=0.1).contains(&v.x) && (1.0..=4.0).contains(&v.y));
                assert!((-0.1..=0.1).contains(&v.z));
                assert!((30.0..=60.0).contains(&p.spin_velocity));
                assert!((1.0..=5.0).contains(&p.lifetime));
                assert!((0.05..=0.1).contains(&p.size.x) && p.size.x == p.size.y);
                assert!((0.2..=0.6).contains(&p.color.x) && (0.4..=0.8).contains(&p.color.z));
                // One step old: moved by one step of its velocity, spun by one.
                assert!((p.position - (origin + v * STEP)).length() < 1e-5);
                assert!((p.spin - p.spin_velocity * STEP).abs() < 1e-4);
                // Autofade: alpha is the life left.
                assert!((p.color.w - p.remaining / p.lifetime).abs() < 1e-6);
            }
        }
        assert!(seen > 30, "only {seen} particles in 10 s");
    }

    #[test]
    fn the_count_follows_the_rate_with_its_carry() {
        let mut e = Emitter::new(Material::new(), false);
        e.set_rate(7.0, 7.0).unwrap();
        e.set_lifetime(100.0, 100.0).unwrap();
        let mut total = 0.0f64;
        for step in 1..=600 {
            e.update(STEP, Vec3::ZERO);
            total += 7.0 * f64::from(STEP);
            // Emitted so far: the whole part of rate·time; the rest is carried.
            assert_eq!(
                e.particles().len(),
                (total + 1e-4).floor() as usize,
                "step {step}"
            );
            assert!((0.0..1.0).contains(&e.carry()));
        }
        assert_eq!(e.particles().len(), 70);
        // A random rate: 10 s at 5–10 a second gives 50–100.
        let mut s = smoke();
        s.set_lifetime(100.0, 100.0).unwrap();
        for _ in 0..600 {
            s.update(STEP, Vec3::ZERO);
        }
        assert!(
            (50..=100).contains(&s.particles().len()),
            "{}",
            s.particles().len()
        );
    }

    #[test]
    fn a_stopped_emitter_empties_and_the_dead_go() {
        let mut e = smoke();
        for _ in 0..120 {
            e.update(STEP, Vec3::ZERO);
        }
        assert!(!e.particles().is_empty());
        e.emit(false);
        assert!(!e.is_emitting());
        let mut last = e.particles().len();
        // Every particle dies within its 5 s at most.
        for _ in 0..(5 * 60 + 1) {
            e.update(STEP, Vec3::ZERO);
            assert!(e.particles().len() <= last, "none is made while stopped");
            last = e.particles().len();
            assert!(e.particles().iter().all(Particle::is_alive));
        }
        assert!(e.particles().is_empty());
    }

    #[test]
    fn the_same_seed_makes_the_same_particles() {
        let run = |seed| {
            let mut e = smoke();
            e.set_seed(seed);
            for _ in 0..200 {
                e.update(STEP, Vec3::ONE);
            }
            e.particles().to_vec()
        };
        assert_eq!(run(3), run(3));
        assert_ne!(run(3), run(4));
    }

    #[test]
    fn bad_ranges_are_errors_naming_them() {
        let mut e = Emitter::new(Material::new(), true);
        let err = e.set_rate(10.0, 5.0).unwrap_err();
        assert_eq!(err.to_string(), "rate: min 10 is greater than max 5");
        assert!(matches!(
            e.set_rate(-1.0, 5.0),
            Err(EmitterError::Negative { .. })
        ));
        assert!(matches!(
            e.set_lifetime(-1.0, 1.0),
            Err(EmitterError::Negative { .. })
        ));
        assert!(matches!(
            e.set_rate(0.0, 1e9),
            Err(EmitterError::RateTooHigh { .. })
        ));
        assert!(matches!(
            e.set_scale(0.0, f32::NAN),
            Err(EmitterError::NotFinite { .. })
        ));
        let err = e
            .set_velocity(Vec3::new(0.0, 2.0, 0.0), Vec3::new(1.0, 1.0, 1.0))
            .unwrap_err();
        assert!(err.to_string().starts_with("velocity.y:"), "{err}");
        // Refused values leave the emitter as it was.
        assert_eq!(e.rate(), Span::just(10.0));
    }

    #[test]
    fn emission_stops_at_the_cap_without_growing() {
        let mut e = Emitter::new(Material::new(), false);
        e.set_rate(MAX_RATE, MAX_RATE).unwrap();
        e.set_lifetime(100.0, 100.0).unwrap();
        for _ in 0..20 {
            e.update(STEP, Vec3::ZERO);
        }
        assert_eq!(e.particles().len(), MAX_PARTICLES);
    }

    #[test]
    fn a_billboard_faces_the_camera_at_its_size() {
        // A camera turned every which way: the quad's axes are the screen's.
        for rotation in [
            glam::Quat::IDENTITY,
            glam::Quat::from_euler(glam::EulerRot::YXZ, 0.7, -0.4, 0.2),
            glam::Quat::from_rotation_x(1.2),
        ] {
            let camera = Mat4::from_rotation_translation(rotation, Vec3::new(1.0, 2.0, 3.0));
            let view = camera.inverse();
            let m = billboard_matrix(
                &view,
                Vec3::new(0.5, 0.0, -2.0),
                0.0,
                Vec2::new(3.0, 2.0),
                Vec3::ONE,
            );
            let mv = view * m;
            let x = mv.transform_vector3(Vec3::X);
            let y = mv.transform_vector3(Vec3::Y);
            assert!((x - Vec3::new(3.0, 0.0, 0.0)).length() < 1e-5, "{x}");
            assert!((y - Vec3::new(0.0, 2.0, 0.0)).length() < 1e-5, "{y}");
            assert!((m.transform_point3(Vec3::ZERO) - Vec3::new(0.5, 0.0, -2.0)).length() < 1e-5);
        }
        // Spin turns it counter-clockwise on screen.
        let m = billboard_matrix(&Mat4::IDENTITY, Vec3::ZERO, 90.0, Vec2::ONE, Vec3::ONE);
        assert!((m.transform_vector3(Vec3::X) - Vec3::Y).length() < 1e-6);
        // Sized by the texture, 1 × 1 without one.
        assert_eq!(Billboard::new(Material::new()).size, Vec2::ONE);
    }

    #[test]
    fn a_stream_holds_every_particle_far_first() {
        let mut e = smoke();
        for _ in 0..240 {
            e.update(STEP, Vec3::ZERO);
        }
        let n = e.particles().len();
        let view =
            glam::camera::rh::view::look_at_mat4(Vec3::new(0.0, 2.0, 10.0), Vec3::ZERO, Vec3::Y);
        let stream = e.write_stream(0, &view).unwrap().clone();
        assert_eq!(stream.vertices().len(), 4 * n);
        assert_eq!(stream.indices().len(), 6 * n);
        let colors = stream.colors().unwrap();
        let depths: Vec<f32> = stream
            .vertices()
            .chunks_exact(4)
            .zip(colors.chunks_exact(4))
            .map(|(quad, c)| {
                // One colour a particle.
                assert!(c.iter().all(|x| *x == c[0]));
                let centre = quad.iter().map(|v| v.position).sum::<Vec3>() / 4.0;
                view.transform_point3(centre).z
            })
            .collect();
        assert!(depths.windows(2).all(|w| w[0] <= w[1] + 1e-4), "far first");
        // A second pass has its own stream.
        let other =
            glam::camera::rh::view::look_at_mat4(Vec3::new(10.0, 0.0, 0.0), Vec3::ZERO, Vec3::Y);
        let second = e.write_stream(1, &other).unwrap();
        assert_ne!(second.id(), stream.id());
    }
}
