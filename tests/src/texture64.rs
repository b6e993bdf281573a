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
//! - Filtering: the course's `LINEAR_MIPMAP_LINEAR` with `REPEAT`: bilinear
//!   within a level, linear between the two levels around `λ = log2 ρ`, `ρ`
//!   the longer of a pixel's two steps in level-0 texels; level 0 alone
//!   when `λ ≤ 0` (magnified).

use std::path::Path;

type Rgba = [f64; 4];

struct Level {
    width: usize,
    height: usize,
    /// Bottom row first, each channel in 0..=255.
    texels: Vec<[u8; 4]>,
}

impl Level {
    fn texel(&self, i: i64, j: i64) -> Rgba {
        let x = i.rem_euclid(self.width as i64) as usize;
        let y = j.rem_euclid(self.height as i64) as usize;
        self.texels[y * self.width + x].map(|c| f64::from(c) / 255.0)
    }

    /// The bilinear blend of the four texels around `(u, v)`; texel centres
    /// sit at half-integers of `u · width`, `v · height`.
    fn bilinear(&self, u: f64, v: f64) -> Rgba {
        let s = u * self.width as f64 - 0.5;
        let t = v * self.height as f64 - 0.5;
        let (s0, t0) = (s.floor(), t.floor());
        let (fs, ft) = (s - s0, t - t0);
        let (i, j) = (s0 as i64, t0 as i64);
        let mix = |a: Rgba, b: Rgba, f: f64| -> Rgba {
            std::array::from_fn(|k| a[k] + (b[k] - a[k]) * f)
        };
        let near = mix(self.texel(i, j), self.texel(i + 1, j), fs);
        let far = mix(self.texel(i, j + 1), self.texel(i + 1, j + 1), fs);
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
        let mut levels = vec![Level {
            width,
            height,
            texels,
        }];
        while let Some(last) = levels.last().filter(|l| l.width > 1 || l.height > 1) {
            let next = last.halved();
            levels.push(next);
        }
        Ok(Self { levels, has_alpha })
    }

    /// `λ` for a pixel whose texture coordinates step by `du_dx` to the
    /// next pixel right and by `du_dy` to the next one down.
    pub fn lod(&self, du_dx: [f64; 2], du_dy: [f64; 2]) -> f64 {
        let (w, h) = (self.levels[0].width as f64, self.levels[0].height as f64);
        let len = |d: [f64; 2]| ((d[0] * w).powi(2) + (d[1] * h).powi(2)).sqrt();
        len(du_dx).max(len(du_dy)).log2()
    }

    /// The filtered colour at `(u, v)` and level of detail `lod`.
    pub fn sample(&self, uv: [f64; 2], lod: f64) -> Rgba {
        if lod.is_nan() || lod <= 0.0 {
            return self.levels[0].bilinear(uv[0], uv[1]);
        }
        let last = (self.levels.len() - 1) as f64;
        let lod = lod.min(last);
        let lo = lod.floor();
        let frac = lod - lo;
        let a = self.levels[lo as usize].bilinear(uv[0], uv[1]);
        if frac == 0.0 {
            return a;
        }
        let b = self.levels[(lo as usize + 1).min(last as usize)].bilinear(uv[0], uv[1]);
        std::array::from_fn(|k| a[k] + (b[k] - a[k]) * frac)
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
    fn bilinear_wraps_and_halving_rounds_half_up() {
        // Bottom row red, top row blue.
        let l = level(2, 2, |_, y| {
            if y == 0 {
                [255, 0, 0, 255]
            } else {
                [0, 0, 255, 255]
            }
        });
        assert_eq!(l.bilinear(0.25, 0.25), [1.0, 0.0, 0.0, 1.0]);
        assert_eq!(l.bilinear(0.25, 0.75), [0.0, 0.0, 1.0, 1.0]);
        // On the top edge, half of the top row and half of the wrapped bottom.
        assert_eq!(l.bilinear(0.25, 1.0), [0.5, 0.0, 0.5, 1.0]);
        let m = level(2, 1, |x, _| [x as u8, 1, 2, 3]).halved();
        // (2 · (0 + 1) + 2) / 4 = 1: the one row read twice, rounded half up.
        assert_eq!(m.texels, [[1, 1, 2, 3]]);
        assert_eq!((m.width, m.height), (1, 1));
    }
}
