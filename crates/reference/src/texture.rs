//! Textures as the GPU backends sample them.

use farol_gpu::glam::{Vec2, Vec3, Vec4};
use farol_gpu::texture::{Filter, Sampler};

/// An RGBA8 image stored bottom row first (flipped on load, as the course does)
/// with its mip chain, sampled as the GPU backends' samplers do: through a
/// [`Sampler`] ([`Texture2D::sample_with`]), the course's by default
/// (`LINEAR` magnification, `LINEAR_MIPMAP_LINEAR` minification, repeat).
#[derive(Debug, Clone)]
pub struct Texture2D {
    /// Level 0 first, then [`farol_gpu::texture::mip_chain`]'s levels: the
    /// chain farol-wgpu uploads (GL's `glGenerateMipmap` is the same box
    /// filter).
    levels: Vec<image::RgbaImage>,
}

impl Texture2D {
    /// Loads an image (a file or pixels) as the backends do
    /// ([`farol_gpu::texture::ImageRef::load`]).
    pub fn load(
        image: farol_gpu::texture::ImageRef<'_>,
    ) -> Result<Self, farol_gpu::texture::TextureError> {
        Ok(Self::from_stored(image.load()?))
    }

    /// From an image stored top row first.
    pub fn from_image(img: &image::RgbaImage) -> Self {
        Self::from_stored(image::imageops::flip_vertical(img))
    }

    /// A render target's colour, stored top row first, with no mip chain
    /// (as the GPU backends keep a target: one level, `LINEAR` filtering).
    pub fn from_target(img: &image::RgbaImage) -> Self {
        Self {
            levels: vec![image::imageops::flip_vertical(img)],
        }
    }

    fn from_stored(level0: image::RgbaImage) -> Self {
        Self {
            levels: farol_gpu::texture::mip_chain(level0),
        }
    }

    /// Width and height of level 0.
    pub fn size(&self) -> (u32, u32) {
        self.levels[0].dimensions()
    }

    /// Bilinear sample of level 0, repeat wrap; texel centres at half-integers
    /// (what `LINEAR` magnification does).
    pub fn sample(&self, uv: Vec2) -> Vec4 {
        filtered(&self.levels[0], uv, Filter::Linear, Sampler::COURSE)
    }

    /// A sample at level of detail `lod` through the course's sampler
    /// ([`Texture2D::sample_with`] with [`Sampler::COURSE`]).
    pub fn sample_lod(&self, uv: Vec2, lod: f32) -> Vec4 {
        self.sample_with(uv, lod, Sampler::COURSE)
    }

    /// A sample at level of detail `lod` (log2 of texels per pixel, see
    /// [`Texture2D::lod`]) through `sampler`, by the GL specification
    /// (§8.14): magnified where `lod ≤ 0` (or NaN, from a degenerate step):
    /// level 0 by its `mag` filter; minified else, by its `min` filter on
    /// level 0 (no mipmaps), on the nearest level (`⌈lod + ½⌉ − 1`), or on
    /// the two levels around `lod` blended by its fraction; `lod` clamped
    /// to the last level. Coordinates wrap by
    /// [`farol_gpu::texture::Wrap::texel`].
    pub fn sample_with(&self, uv: Vec2, lod: f32, sampler: Sampler) -> Vec4 {
        if lod.is_nan() || lod <= 0.0 {
            return filtered(&self.levels[0], uv, sampler.mag, sampler);
        }
        let last = (self.levels.len() - 1) as f32;
        let lod = lod.min(last);
        match sampler.mipmap {
            None => filtered(&self.levels[0], uv, sampler.min, sampler),
            Some(Filter::Nearest) => {
                let level = ((lod + 0.5).ceil() - 1.0).clamp(0.0, last) as usize;
                filtered(&self.levels[level], uv, sampler.min, sampler)
            }
            Some(Filter::Linear) => {
                let (lo, frac) = (lod.floor(), lod - lod.floor());
                let a = filtered(&self.levels[lo as usize], uv, sampler.min, sampler);
                if frac == 0.0 {
                    return a;
                }
                let next = (lo as usize + 1).min(last as usize);
                let b = filtered(&self.levels[next], uv, sampler.min, sampler);
                a.lerp(b, frac)
            }
        }
    }

    /// The level of detail of a pixel whose texture coordinates change by
    /// `du_dx` from one pixel to the next along x and by `du_dy` along y: the
    /// GL specification's `λ = log2 ρ`, `ρ` the longer of the two steps in
    /// level-0 texels.
    pub fn lod(&self, du_dx: Vec2, du_dy: Vec2) -> f32 {
        let (w, h) = self.size();
        let texels = Vec2::new(w as f32, h as f32);
        let rho = (du_dx * texels).length().max((du_dy * texels).length());
        rho.log2()
    }
}

/// A render target's depth as the GPUs' depth samplers read it: one level,
/// nearest, repeat, row 0 at the bottom (as the target's colour).
#[derive(Debug, Clone)]
pub struct DepthTexture {
    width: u32,
    height: u32,
    /// Bottom row first.
    values: Vec<f32>,
}

impl DepthTexture {
    /// From depth values stored top row first.
    pub fn from_top_down(width: u32, height: u32, top_down: &[f32]) -> Self {
        let mut values = Vec::with_capacity(top_down.len());
        for row in top_down.chunks(width as usize).rev() {
            values.extend_from_slice(row);
        }
        Self {
            width,
            height,
            values,
        }
    }

    /// Width and height in texels.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// The depth at texel `(x, y)`, row 0 the bottom (`texelFetch`), clamped
    /// to the edge.
    pub fn texel(&self, x: u32, y: u32) -> f32 {
        let x = x.min(self.width.saturating_sub(1));
        let y = y.min(self.height.saturating_sub(1));
        self.values
            .get((y * self.width + x) as usize)
            .copied()
            .unwrap_or(1.0)
    }

    /// The nearest texel's depth at `uv`, repeat wrap.
    pub fn sample(&self, uv: Vec2) -> f32 {
        let x = ((uv.x * self.width as f32).floor() as i64).rem_euclid(i64::from(self.width));
        let y = ((uv.y * self.height as f32).floor() as i64).rem_euclid(i64::from(self.height));
        self.values[(y as u32 * self.width + x as u32) as usize]
    }
}

/// A cube map as the GPUs sample it: six square faces in layer order (+X,
/// −X, +Y, −Y, +Z, −Z), not flipped, bilinear within a face, clamped to its
/// edge, no mipmaps.
///
/// The face and its `(s, t)` come from the direction `r` by the GL
/// specification's table (OpenGL 4.6, §8.13, table 8.19), with `ma` the
/// largest-magnitude component:
///
/// | major axis | face | sc | tc |
/// | --- | --- | --- | --- |
/// | +rx | +X | −rz | −ry |
/// | −rx | −X | +rz | −ry |
/// | +ry | +Y | +rx | +rz |
/// | −ry | −Y | +rx | −rz |
/// | +rz | +Z | +rx | −ry |
/// | −rz | −Z | −rx | −ry |
///
/// `s = (sc/|ma| + 1)/2`, `t = (tc/|ma| + 1)/2`, `t = 0` the face's first
/// row as stored.
///
/// Filtering is seamless, as GL's with `GL_TEXTURE_CUBE_MAP_SEAMLESS` and
/// Vulkan's (OpenGL 4.6 §8.13.1): a bilinear tap past a face's edge reads
/// the neighbouring face's texel there (found by the direction of the tap's
/// centre on the face's plane), and a tap past a corner the mean of the
/// three texels that meet at it. (wgpu's GL backend on llvmpipe clamps to
/// each face: it differs within half a texel of an edge.)
#[derive(Debug, Clone)]
pub struct CubeTexture {
    faces: [image::RgbaImage; 6],
}

impl CubeTexture {
    /// Loads the six faces in the course's order (left, right, front, back,
    /// top, bottom), as the backends do ([`farol_gpu::texture::load_cube`]).
    pub fn load(faces: &[std::path::PathBuf; 6]) -> Result<Self, farol_gpu::texture::TextureError> {
        Ok(Self {
            faces: farol_gpu::texture::load_cube(faces)?,
        })
    }

    /// Samples in direction `r` (need not be unit length; zero reads zero).
    pub fn sample(&self, r: farol_gpu::glam::Vec3) -> Vec4 {
        if r == Vec3::ZERO {
            return Vec4::ZERO;
        }
        let (face, st) = Self::face_of(r);
        bilinear_taps(self.faces[face].dimensions(), st, |i, j| {
            self.texel(face, i, j)
        })
    }

    /// Texel `(i, j)` of `face`, where `i` or `j` may lie one past an edge:
    /// the neighbouring face's texel there, or past a corner the mean of the
    /// three texels that meet at it. (The faces are one size: checked when
    /// they load.)
    fn texel(&self, face: usize, i: i64, j: i64) -> Vec4 {
        let n = i64::from(self.faces[face].width());
        let inside = |k: i64| (0..n).contains(&k);
        match (inside(i), inside(j)) {
            (true, true) => unorm(&self.faces[face], i as u32, j as u32),
            (false, false) => {
                let (ci, cj) = (i.clamp(0, n - 1), j.clamp(0, n - 1));
                let own = unorm(&self.faces[face], ci as u32, cj as u32);
                (own + self.across(face, i, cj) + self.across(face, ci, j)) / 3.0
            }
            _ => self.across(face, i, j),
        }
    }

    /// The texel nearest the centre of texel `(i, j)` of `face` extended past
    /// its edge: on the face that direction points into.
    fn across(&self, face: usize, i: i64, j: i64) -> Vec4 {
        let n = self.faces[face].width();
        let (s, t) = ((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
        let (other, st) = Self::face_of(farol_gpu::texture::cube_direction(face, s, t));
        let texel = |c: f32| ((c * n as f32).floor() as i64).clamp(0, i64::from(n) - 1) as u32;
        unorm(&self.faces[other], texel(st.x), texel(st.y))
    }

    /// The face direction `r` selects and its `(s, t)` (the table above,
    /// `farol_formulas::lighting::cube_face`'s).
    fn face_of(r: Vec3) -> (usize, Vec2) {
        let (face, sc, tc, ma) = farol_formulas::lighting::cube_face(r);
        (
            face,
            Vec2::new((sc / ma + 1.0) * 0.5, (tc / ma + 1.0) * 0.5),
        )
    }
}

/// Bilinear sample of one level, repeat wrap; texel centres at half-integers.
/// One level read at `uv` by `filter`, wrapped as `sampler` says: the
/// nearest texel (`⌊u · width⌋`), or the bilinear blend of the four around
/// (texel centres at half-integers).
fn filtered(image: &image::RgbaImage, uv: Vec2, filter: Filter, sampler: Sampler) -> Vec4 {
    let (w, h) = image.dimensions();
    let texel = |i: i64, j: i64| {
        unorm(
            image,
            sampler.wrap_u.texel(i, w),
            sampler.wrap_v.texel(j, h),
        )
    };
    match filter {
        Filter::Nearest => texel(
            (uv.x * w as f32).floor() as i64,
            (uv.y * h as f32).floor() as i64,
        ),
        Filter::Linear => bilinear_taps((w, h), uv, texel),
    }
}

fn bilinear_taps(size: (u32, u32), uv: Vec2, texel: impl Fn(i64, i64) -> Vec4) -> Vec4 {
    let s = uv.x * size.0 as f32 - 0.5;
    let t = uv.y * size.1 as f32 - 0.5;
    let (s0, t0) = (s.floor(), t.floor());
    let (fs, ft) = (s - s0, t - t0);
    let (i, j) = (s0 as i64, t0 as i64);
    let near = texel(i, j).lerp(texel(i + 1, j), fs);
    let far = texel(i, j + 1).lerp(texel(i + 1, j + 1), fs);
    near.lerp(far, ft)
}

/// Texel `(x, y)` of `image`, its 8-bit channels as 0..1.
fn unorm(image: &image::RgbaImage, x: u32, y: u32) -> Vec4 {
    Vec4::from_array(image.get_pixel(x, y).0.map(|c| f32::from(c) / 255.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_repeat_and_flip() {
        // Top row red, bottom row blue (as stored in the file).
        let img = image::RgbaImage::from_fn(2, 2, |_, y| {
            if y == 0 {
                image::Rgba([255, 0, 0, 255])
            } else {
                image::Rgba([0, 0, 255, 255])
            }
        });
        let t = Texture2D::from_image(&img);
        // v = 0 is the bottom row of the file after the flip.
        assert_eq!(
            t.sample(Vec2::new(0.25, 0.25)),
            Vec4::new(0.0, 0.0, 1.0, 1.0)
        );
        assert_eq!(
            t.sample(Vec2::new(0.25, 0.75)),
            Vec4::new(1.0, 0.0, 0.0, 1.0)
        );
        // Halfway between texel centres: the mean.
        assert_eq!(
            t.sample(Vec2::new(0.25, 0.5)),
            Vec4::new(0.5, 0.0, 0.5, 1.0)
        );
        // Repeat: v = 1.0 lies between the top row and (wrapped) the bottom row.
        assert_eq!(
            t.sample(Vec2::new(0.25, 1.0)),
            Vec4::new(0.5, 0.0, 0.5, 1.0)
        );
    }

    #[test]
    fn samplers_wrap_and_filter_as_they_say() {
        use farol_gpu::texture::{Filter, Wrap};
        // Bottom row (after the flip) blue, top row red.
        let img = image::RgbaImage::from_fn(2, 2, |_, y| {
            if y == 0 {
                image::Rgba([255, 0, 0, 255])
            } else {
                image::Rgba([0, 0, 255, 255])
            }
        });
        let t = Texture2D::from_image(&img);
        let (red, blue) = (Vec4::new(1.0, 0.0, 0.0, 1.0), Vec4::new(0.0, 0.0, 1.0, 1.0));
        let with = |wrap_v, mag| Sampler {
            wrap_v,
            mag,
            ..Sampler::COURSE
        };
        let at = |s: Sampler, v: f32| t.sample_with(Vec2::new(0.25, v), -1.0, s);
        // On the top edge: clamped and mirrored read the top row alone.
        assert_eq!(at(with(Wrap::ClampToEdge, Filter::Linear), 1.0), red);
        assert_eq!(at(with(Wrap::MirroredRepeat, Filter::Linear), 1.0), red);
        assert_eq!(
            at(with(Wrap::Repeat, Filter::Linear), 1.0),
            (red + blue) / 2.0
        );
        // Nearest: the texel holding the point.
        assert_eq!(at(with(Wrap::Repeat, Filter::Nearest), 0.49), blue);
        assert_eq!(at(with(Wrap::Repeat, Filter::Nearest), 0.51), red);
        // Minified without mipmaps: level 0 by the min filter, not the mean.
        let no_mips = Sampler {
            min: Filter::Nearest,
            mipmap: None,
            ..Sampler::COURSE
        };
        assert_eq!(t.sample_with(Vec2::new(0.25, 0.25), 3.0, no_mips), blue);
        // (The course's reads the 1 × 1 level: 255 / 2 rounded up, 128.)
        let half = 128.0 / 255.0;
        assert_eq!(
            t.sample_with(Vec2::new(0.25, 0.25), 3.0, Sampler::COURSE),
            Vec4::new(half, 0.0, half, 1.0)
        );
    }

    #[test]
    fn cube_filtering_is_seamless_across_edges_and_corners() {
        // Faces in layer order (+X, −X, +Y, −Y, +Z, −Z), each one colour.
        let colours = [
            [255, 0, 0, 255],
            [0, 255, 0, 255],
            [0, 0, 255, 255],
            [255, 255, 0, 255],
            [255, 0, 255, 255],
            [0, 255, 255, 255],
        ];
        let cube = CubeTexture {
            faces: colours.map(|c| image::RgbaImage::from_pixel(4, 4, image::Rgba(c))),
        };
        let c = |i: usize| Vec4::from_array(colours[i].map(|v| f32::from(v) / 255.0));
        let close = |a: Vec4, b: Vec4| (a - b).abs().max_element() < 1e-6;
        // Inside a face: its colour.
        assert!(close(cube.sample(Vec3::X), c(0)));
        // On the +X / +Z edge: half of each (clamping would give +X alone).
        assert!(close(
            cube.sample(Vec3::new(1.0, 0.0, 1.0)),
            (c(0) + c(4)) / 2.0
        ));
        // At the +X / +Y / +Z corner: the three faces' mean.
        let corner = cube.sample(Vec3::ONE);
        assert!(close(corner, (c(0) + c(2) + c(4)) / 3.0), "{corner}");
        assert_eq!(cube.sample(Vec3::ZERO), Vec4::ZERO);
    }

    #[test]
    fn minification_reads_the_mip_chain() {
        // A 1-texel checker of two colours whose means are exact.
        let img = image::RgbaImage::from_fn(16, 16, |x, y| {
            if (x + y) % 2 == 0 {
                image::Rgba([200, 40, 120, 255])
            } else {
                image::Rgba([40, 200, 80, 255])
            }
        });
        let t = Texture2D::from_image(&img);
        assert_eq!(t.levels.len(), 5, "16, 8, 4, 2, 1");
        let mean = Vec4::new(120.0, 120.0, 100.0, 255.0) / 255.0;
        // Four texels per pixel: level 2, the flat mean (level 0 would alias).
        let step = Vec2::new(4.0 / 16.0, 0.0);
        let lod = t.lod(step, Vec2::new(0.0, 4.0 / 16.0));
        assert!((lod - 2.0).abs() < 1e-6, "{lod}");
        for uv in [Vec2::new(0.1, 0.3), Vec2::new(0.77, 0.5)] {
            assert!((t.sample_lod(uv, lod) - mean).abs().max_element() < 1e-6);
            assert!((t.sample_lod(uv, 1.5) - mean).abs().max_element() < 1e-6);
        }
        // Magnified: level 0, bilinear (the centre of the bottom-left texel,
        // the file's last row after the flip).
        assert_eq!(
            t.sample_lod(Vec2::new(0.5 / 16.0, 0.5 / 16.0), -1.0),
            Vec4::new(40.0, 200.0, 80.0, 255.0) / 255.0
        );
        // Past the last level: clamped to it.
        assert!(
            (t.sample_lod(Vec2::new(0.2, 0.2), 30.0) - mean)
                .abs()
                .max_element()
                < 1e-6
        );
    }
}
