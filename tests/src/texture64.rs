//! The end-to-end oracle's own 2D texture, in f64: what a GPU's sampler
//! reads from an image file, written here from the GL specification and
//! sharing nothing with the engine's samplers (`farol_reference`'s textures,
//! `farol_gpu::texture`'s mip chain). Only the file's decoding is shared,
//! through the `image` crate every loader uses.
//!
//! - Rows: `v = 0` is the file's bottom row (GL's texture origin; farol
//!   flips images on upload so that every device agrees).
//! - Mip levels: each the 2 × 2 box mean of the one above, rounded to 8
//!   bits as an RGBA8 level is stored, halving each side down to 1 × 1.
//! - Filtering, by the material's sampler ([`Sampling`]; the course's is
//!   `LINEAR_MIPMAP_LINEAR` with `REPEAT`): `λ = log2 ρ`, `ρ` the longer of
//!   a pixel's two steps in level-0 texels; magnified where `λ ≤ 0` (level
//!   0 by the magnification filter); else the minification filter on level
//!   0 (no mipmaps), on the level nearest `λ`, or on the two around it
//!   blended. Nearest: the texel holding the point; linear: the four around
//!   it. Each texel index wrapped per axis (OpenGL 4.6, §8.14.2).

use std::path::Path;

type Rgba = [f64; 4];

struct Level {
    width: usize,
    height: usize,
    /// Bottom row first, each channel in 0..=255.
    texels: Vec<[u8; 4]>,
}

/// A wrap mode: what an index past the edge reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WrapMode {
    /// Tiled.
    Repeat,
    /// Tiled, every other tile mirrored.
    Mirrored,
    /// The edge texel, outward.
    Clamp,
}

impl WrapMode {
    /// Index `i` in a row (or column) of `n` texels.
    fn index(self, i: i64, n: usize) -> usize {
        let n = n as i64;
        let k = match self {
            Self::Repeat => i.rem_euclid(n),
            Self::Mirrored => {
                // Period 2n: 0 … n−1, then n−1 … 0.
                let m = i.rem_euclid(2 * n);
                if m < n { m } else { 2 * n - 1 - m }
            }
            Self::Clamp => i.max(0).min(n - 1),
        };
        k as usize
    }
}

/// A sampler as the oracle reads one: wrap per axis, whether each filter
/// is linear, and the mipmap mode (`None`: level 0 alone; `Some(false)`:
/// the nearest level; `Some(true)`: the two around `λ`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Sampling {
    /// Along `u`, along `v`.
    pub wrap: [WrapMode; 2],
    /// Magnification linear (else nearest).
    pub mag_linear: bool,
    /// Minification linear within a level (else nearest).
    pub min_linear: bool,
    /// Between levels.
    pub mip_linear: Option<bool>,
}

impl Sampling {
    /// The course's: repeat, linear, linear between levels.
    pub const COURSE: Self = Self {
        wrap: [WrapMode::Repeat; 2],
        mag_linear: true,
        min_linear: true,
        mip_linear: Some(true),
    };

    /// What a material's sampler asks for.
    pub fn of(s: farol_core::Sampler) -> Self {
        let wrap = |w: farol_core::Wrap| match w {
            farol_core::Wrap::Repeat => WrapMode::Repeat,
            farol_core::Wrap::MirroredRepeat => WrapMode::Mirrored,
            farol_core::Wrap::ClampToEdge => WrapMode::Clamp,
        };
        let linear = |f: farol_core::Filter| f == farol_core::Filter::Linear;
        Self {
            wrap: [wrap(s.wrap_u), wrap(s.wrap_v)],
            mag_linear: linear(s.mag),
            min_linear: linear(s.min),
            mip_linear: s.mipmap.map(linear),
        }
    }
}

impl Level {
    fn texel(&self, i: i64, j: i64, wrap: [WrapMode; 2]) -> Rgba {
        let x = wrap[0].index(i, self.width);
        let y = wrap[1].index(j, self.height);
        self.texels[y * self.width + x].map(|c| f64::from(c) / 255.0)
    }

    /// The texel holding `(u, v)`, or the bilinear blend of the four texels
    /// around it (texel centres at half-integers of `u · width`,
    /// `v · height`).
    fn filter(&self, u: f64, v: f64, linear: bool, wrap: [WrapMode; 2]) -> Rgba {
        let (x, y) = (u * self.width as f64, v * self.height as f64);
        if !linear {
            return self.texel(x.floor() as i64, y.floor() as i64, wrap);
        }
        let (s, t) = (x - 0.5, y - 0.5);
        let (s0, t0) = (s.floor(), t.floor());
        let (fs, ft) = (s - s0, t - t0);
        let (i, j) = (s0 as i64, t0 as i64);
        let mix = |a: Rgba, b: Rgba, f: f64| -> Rgba {
            std::array::from_fn(|k| a[k] + (b[k] - a[k]) * f)
        };
        let near = mix(self.texel(i, j, wrap), self.texel(i + 1, j, wrap), fs);
        let far = mix(
            self.texel(i, j + 1, wrap),
            self.texel(i + 1, j + 1, wrap),
            fs,
        );
        mix(near, far, ft)
    }

    /// The next level down: each texel the rounded mean of the 2 × 2 above
    /// it (a side of 1 stays 1; an odd side's last row or column is left
    /// out, as halving floors it).
    fn halved(&self) -> Self {
        let (width, height) = ((self.width / 2).max(1), (self.height / 2).max(1));
        let mut texels = Vec::with_capacity(width * height);
        for y in 0..height {
            for x in 0..width {
                let xs = [2 * x, (2 * x + 1).min(self.width - 1)];
                let ys = [2 * y, (2 * y + 1).min(self.height - 1)];
                let mut sum = [0u32; 4];
                for &yy in &ys {
                    for &xx in &xs {
                        let t = self.texels[yy * self.width + xx];
                        for k in 0..4 {
                            sum[k] += u32::from(t[k]);
                        }
                    }
                }
                // Round half up: (sum + 2) / 4.
                texels.push(sum.map(|s| ((s + 2) / 4) as u8));
            }
        }
        Self {
            width,
            height,
            texels,
        }
    }
}

/// An image file as a GPU samples it (see the module's doc).
pub struct Texture64 {
    levels: Vec<Level>,
    /// How it is read ([`Sampling::COURSE`] unless set).
    pub sampling: Sampling,
    /// Whether the file has an alpha channel (what makes a material that
    /// uses it transparent, by the course's rule).
    pub has_alpha: bool,
}

impl Texture64 {
    /// Decodes `path` and builds its mip chain.
    pub fn load(path: &Path) -> Result<Self, String> {
        let decoded = image::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let has_alpha = decoded.color().has_alpha();
        let rgba = decoded.to_rgba8();
        let (width, height) = (rgba.width() as usize, rgba.height() as usize);
        let mut texels = Vec::with_capacity(width * height);
        for y in (0..height).rev() {
            for x in 0..width {
                texels.push(rgba.get_pixel(x as u32, y as u32).0);
            }
        }
        Ok(Self::from_bottom_up(width, height, texels, has_alpha))
    }

    /// Pixels a loader decoded into memory (a glTF's embedded image), row 0
    /// the bottom row as farol stores them; transparent when any texel is
    /// (what farol's rule for pixels says, checked here from the texels).
    pub fn of_pixels(pixels: &farol_core::Pixels) -> Self {
        let rgba = pixels.image();
        let texels: Vec<[u8; 4]> = rgba.pixels().map(|p| p.0).collect();
        let has_alpha = texels.iter().any(|t| t[3] != 255);
        Self::from_bottom_up(
            rgba.width() as usize,
            rgba.height() as usize,
            texels,
            has_alpha,
        )
    }

    /// [`Texture64::load`] for a file, [`Texture64::of_pixels`] for pixels.
    pub fn of(image: farol_core::ImageRef<'_>) -> Result<Self, String> {
        match image {
            farol_core::ImageRef::File(path) => Self::load(path),
            farol_core::ImageRef::Pixels(p) => Ok(Self::of_pixels(p)),
        }
    }

    fn from_bottom_up(width: usize, height: usize, texels: Vec<[u8; 4]>, has_alpha: bool) -> Self {
        let mut levels = vec![Level {
            width,
            height,
            texels,
        }];
        while let Some(last) = levels.last().filter(|l| l.width > 1 || l.height > 1) {
            let next = last.halved();
            levels.push(next);
        }
        Self {
            levels,
            has_alpha,
            sampling: Sampling::COURSE,
        }
    }

    /// It, read through `sampler`.
    pub fn with_sampler(mut self, sampler: farol_core::Sampler) -> Self {
        self.sampling = Sampling::of(sampler);
        self
    }

    /// `λ` for a pixel whose texture coordinates step by `du_dx` to the
    /// next pixel right and by `du_dy` to the next one down.
    pub fn lod(&self, du_dx: [f64; 2], du_dy: [f64; 2]) -> f64 {
        let (w, h) = (self.levels[0].width as f64, self.levels[0].height as f64);
        let len = |d: [f64; 2]| ((d[0] * w).powi(2) + (d[1] * h).powi(2)).sqrt();
        len(du_dx).max(len(du_dy)).log2()
    }

    /// Whether a sample at `(u, v)` and `lod` is too close to call: where
    /// its sampler jumps (a nearest filter's texel boundary, a nearest
    /// level's switch, or magnification's turning into a different
    /// minification), a GPU's own rounding of the coordinates or of `λ`
    /// may land on either side. (Within 1/32 of a texel, 0.05 of a level.)
    pub fn too_close_to_call(&self, uv: [f64; 2], lod: f64) -> bool {
        let sm = self.sampling;
        let near = |x: f64, step: f64| (x - x.round()).abs() < step;
        // Magnification turns into minification at λ = 0: a jump where
        // their filters differ.
        if sm.mag_linear != sm.min_linear && lod.abs() < 0.05 {
            return true;
        }
        let magnified = lod.is_nan() || lod <= 0.0;
        let linear = if magnified {
            sm.mag_linear
        } else {
            sm.min_linear
        };
        let last = (self.levels.len() - 1) as f64;
        // The one or two levels read (one given twice).
        let levels: [usize; 2] = match sm.mip_linear {
            _ if magnified => [0, 0],
            None => [0, 0],
            Some(false) => {
                let l = lod.min(last);
                if near(l - 0.5, 0.05) && l < last {
                    return true;
                }
                [l.round() as usize; 2]
            }
            Some(true) => {
                let l = lod.min(last);
                // Nearest texels of two levels blended by λ's fraction: a
                // GPU's λ (per 2 × 2 pixels, approximated) moves the blend.
                if !linear && l < last {
                    let (a, b) = (self.sample(uv, lod - 0.1), self.sample(uv, lod + 0.1));
                    if (0..4).any(|k| (a[k] - b[k]).abs() > 8.0 / 255.0) {
                        return true;
                    }
                }
                [
                    l.floor() as usize,
                    (l.floor() as usize + 1).min(last as usize),
                ]
            }
        };
        !linear
            && levels.into_iter().any(|l| {
                let level = &self.levels[l];
                near(uv[0] * level.width as f64, 1.0 / 32.0)
                    || near(uv[1] * level.height as f64, 1.0 / 32.0)
            })
    }

    /// The filtered colour at `(u, v)` and level of detail `lod`.
    pub fn sample(&self, uv: [f64; 2], lod: f64) -> Rgba {
        let sm = self.sampling;
        let at =
            |level: usize, linear: bool| self.levels[level].filter(uv[0], uv[1], linear, sm.wrap);
        if lod.is_nan() || lod <= 0.0 {
            return at(0, sm.mag_linear);
        }
        let last = self.levels.len() - 1;
        let lod = lod.min(last as f64);
        let lo = lod.floor() as usize;
        let frac = lod - lod.floor();
        match sm.mip_linear {
            None => at(0, sm.min_linear),
            // The nearest level, a tie (`frac = ½`) going to the lower.
            Some(false) => at(
                if frac > 0.5 { (lo + 1).min(last) } else { lo },
                sm.min_linear,
            ),
            Some(true) => {
                let a = at(lo, sm.min_linear);
                if frac == 0.0 {
                    return a;
                }
                let b = at((lo + 1).min(last), sm.min_linear);
                std::array::from_fn(|k| a[k] + (b[k] - a[k]) * frac)
            }
        }
    }
}

/// A cube map as a GPU samples it, the oracle's own: six faces from the
/// course's files (left, right, front, back, top, bottom: −X, +X, +Z, −Z,
/// +Y, −Y), not flipped (row 0 is the file's first), the face chosen by
/// the GL specification's table (OpenGL 4.6, table 8.19), bilinear within
/// it, and seamless: a texel past a face's edge is the neighbouring face's
/// texel nearest its centre, and past a corner the mean of the three that
/// meet there. One level, as farol keeps cube maps.
pub struct Cube64 {
    /// In layer order: +X, −X, +Y, −Y, +Z, −Z.
    faces: Vec<Level>,
}

/// Layer `layer`'s major axis, then how `(sc, tc)` in `[−1, 1]` extend it
/// to a direction: the inverse of the specification's table.
fn face_direction(layer: usize, sc: f64, tc: f64) -> [f64; 3] {
    match layer {
        0 => [1.0, -tc, -sc],
        1 => [-1.0, -tc, sc],
        2 => [sc, 1.0, tc],
        3 => [sc, -1.0, -tc],
        4 => [sc, -tc, 1.0],
        _ => [-sc, -tc, -1.0],
    }
}

/// The specification's table (OpenGL 4.6, table 8.19): the layer a
/// direction selects (+X, −X, +Y, −Y, +Z, −Z), its `sc` and `tc`, and the
/// major axis's magnitude `ma` (the distance along the layer's axis). The
/// oracle's one copy: its cube maps and the point light's shadow cube
/// read it.
pub fn cube_face(d: [f64; 3]) -> (usize, f64, f64, f64) {
    let a = d.map(f64::abs);
    if a[0] >= a[1] && a[0] >= a[2] {
        if d[0] >= 0.0 {
            (0, -d[2], -d[1], a[0])
        } else {
            (1, d[2], -d[1], a[0])
        }
    } else if a[1] >= a[2] {
        if d[1] >= 0.0 {
            (2, d[0], d[2], a[1])
        } else {
            (3, d[0], -d[2], a[1])
        }
    } else if d[2] >= 0.0 {
        (4, d[0], -d[1], a[2])
    } else {
        (5, -d[0], -d[1], a[2])
    }
}

/// The layer a direction selects and its `(s, t)` in `[0, 1]`, `t = 0` the
/// face image's first row.
fn face_of(d: [f64; 3]) -> (usize, f64, f64) {
    let (layer, sc, tc, ma) = cube_face(d);
    (layer, (sc / ma + 1.0) * 0.5, (tc / ma + 1.0) * 0.5)
}

impl Cube64 {
    /// Decodes the six files, in the course's order.
    pub fn load(files: &[std::path::PathBuf]) -> Result<Self, String> {
        if files.len() != 6 {
            return Err(format!("a cube map takes six images, not {}", files.len()));
        }
        // The course's order to the layers: left −X, right +X, front +Z,
        // back −Z, top +Y, bottom −Y.
        const LAYER_OF: [usize; 6] = [1, 0, 4, 5, 2, 3];
        let mut faces: Vec<Option<Level>> = (0..6).map(|_| None).collect();
        for (i, path) in files.iter().enumerate() {
            let rgba = image::open(path)
                .map_err(|e| format!("{}: {e}", path.display()))?
                .to_rgba8();
            let (width, height) = (rgba.width() as usize, rgba.height() as usize);
            faces[LAYER_OF[i]] = Some(Level {
                width,
                height,
                texels: rgba.pixels().map(|p| p.0).collect(),
            });
        }
        Ok(Self {
            faces: faces.into_iter().flatten().collect(),
        })
    }

    /// Texel `(i, j)` of `layer`, where `i` or `j` may lie one past an edge.
    fn texel(&self, layer: usize, i: i64, j: i64) -> [f64; 4] {
        let n = self.faces[layer].width as i64;
        let inside = |k: i64| (0..n).contains(&k);
        let own = |i: i64, j: i64| {
            let f = &self.faces[layer];
            f.texels[(j.clamp(0, n - 1) * n + i.clamp(0, n - 1)) as usize]
                .map(|c| f64::from(c) / 255.0)
        };
        let across = |i: i64, j: i64| {
            let (s, t) = ((i as f64 + 0.5) / n as f64, (j as f64 + 0.5) / n as f64);
            let (other, s, t) = face_of(face_direction(layer, 2.0 * s - 1.0, 2.0 * t - 1.0));
            let f = &self.faces[other];
            let m = f.width as i64;
            let at = |c: f64| ((c * m as f64).floor() as i64).clamp(0, m - 1);
            f.texels[(at(t) * m + at(s)) as usize].map(|c| f64::from(c) / 255.0)
        };
        match (inside(i), inside(j)) {
            (true, true) => own(i, j),
            (false, false) => {
                let (ci, cj) = (i.clamp(0, n - 1), j.clamp(0, n - 1));
                let three = [own(ci, cj), across(i, cj), across(ci, j)];
                std::array::from_fn(|k| (three[0][k] + three[1][k] + three[2][k]) / 3.0)
            }
            _ => across(i, j),
        }
    }

    /// The filtered colour along direction `d` (zero: zero).
    pub fn sample(&self, d: [f64; 3]) -> [f64; 4] {
        if d == [0.0; 3] {
            return [0.0; 4];
        }
        let (layer, s, t) = face_of(d);
        let n = self.faces[layer].width as f64;
        let (x, y) = (s * n - 0.5, t * n - 0.5);
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let (i, j) = (x0 as i64, y0 as i64);
        let mix = |a: [f64; 4], b: [f64; 4], f: f64| -> [f64; 4] {
            std::array::from_fn(|k| a[k] + (b[k] - a[k]) * f)
        };
        let near = mix(self.texel(layer, i, j), self.texel(layer, i + 1, j), fx);
        let far = mix(
            self.texel(layer, i, j + 1),
            self.texel(layer, i + 1, j + 1),
            fx,
        );
        mix(near, far, fy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn level(width: usize, height: usize, f: impl Fn(usize, usize) -> [u8; 4]) -> Level {
        let texels = (0..height)
            .flat_map(|y| (0..width).map(move |x| (x, y)))
            .map(|(x, y)| f(x, y))
            .collect();
        Level {
            width,
            height,
            texels,
        }
    }

    #[test]
    fn the_cube_table_and_its_inverse_agree() {
        for layer in 0..6 {
            for (sc, tc) in [(0.0, 0.0), (0.5, -0.25), (-0.9, 0.7)] {
                let (back, s, t) = face_of(face_direction(layer, sc, tc));
                assert_eq!(back, layer);
                assert!((2.0 * s - 1.0 - sc).abs() < 1e-12 && (2.0 * t - 1.0 - tc).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn bilinear_wraps_and_halving_rounds_half_up() {
        // Bottom row red, top row blue.
        let l = level(2, 2, |_, y| {
            if y == 0 {
                [255, 0, 0, 255]
            } else {
                [0, 0, 255, 255]
            }
        });
        let repeat = [WrapMode::Repeat; 2];
        assert_eq!(l.filter(0.25, 0.25, true, repeat), [1.0, 0.0, 0.0, 1.0]);
        assert_eq!(l.filter(0.25, 0.75, true, repeat), [0.0, 0.0, 1.0, 1.0]);
        // On the top edge, half of the top row and half of the wrapped bottom.
        assert_eq!(l.filter(0.25, 1.0, true, repeat), [0.5, 0.0, 0.5, 1.0]);
        // Clamped, the top row alone; mirrored, the top row read again.
        let clamp = [WrapMode::Repeat, WrapMode::Clamp];
        assert_eq!(l.filter(0.25, 1.0, true, clamp), [0.0, 0.0, 1.0, 1.0]);
        let mirror = [WrapMode::Repeat, WrapMode::Mirrored];
        assert_eq!(l.filter(0.25, 1.0, true, mirror), [0.0, 0.0, 1.0, 1.0]);
        // Nearest: the texel holding the point, whatever the blend would be.
        assert_eq!(l.filter(0.25, 0.49, false, repeat), [1.0, 0.0, 0.0, 1.0]);
        assert_eq!(l.filter(0.25, 0.51, false, repeat), [0.0, 0.0, 1.0, 1.0]);
        let m = level(2, 1, |x, _| [x as u8, 1, 2, 3]).halved();
        // (2 · (0 + 1) + 2) / 4 = 1: the one row read twice, rounded half up.
        assert_eq!(m.texels, [[1, 1, 2, 3]]);
        assert_eq!((m.width, m.height), (1, 1));
    }

    #[test]
    fn wrap_indices_follow_the_specification() {
        // n = 3, from i = −4: repeat 2 0 1 2 | 0 1 2 …; mirrored, period 6,
        // 2 2 1 0 | 0 1 2 2 1 0; clamp 0 … | 0 1 2 2 ….
        let idx = |w: WrapMode| (-4..6).map(|i| w.index(i, 3)).collect::<Vec<_>>();
        assert_eq!(idx(WrapMode::Repeat), [2, 0, 1, 2, 0, 1, 2, 0, 1, 2]);
        assert_eq!(idx(WrapMode::Mirrored), [2, 2, 1, 0, 0, 1, 2, 2, 1, 0]);
        assert_eq!(idx(WrapMode::Clamp), [0, 0, 0, 0, 0, 1, 2, 2, 2, 2]);
    }
}
