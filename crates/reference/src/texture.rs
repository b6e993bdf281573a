//! Textures as the GPU backends sample them.

use std::path::Path;

use farol_core::glam::{Vec2, Vec4};

/// An RGBA8 image stored bottom row first (flipped on load, as the course does),
/// sampled bilinearly at level 0 with repeat wrap — what GL's and wgpu's
/// `LINEAR` magnification do.
#[derive(Debug, Clone)]
pub struct Texture2D {
    image: image::RgbaImage,
}

impl Texture2D {
    /// Loads an image file as the backends do ([`farol_core::texture::load_image`]).
    pub fn load(path: &Path) -> Result<Self, farol_core::texture::TextureError> {
        Ok(Self {
            image: farol_core::texture::load_image(path)?,
        })
    }

    /// From an image stored top row first.
    pub fn from_image(img: &image::RgbaImage) -> Self {
        Self {
            image: image::imageops::flip_vertical(img),
        }
    }

    /// Bilinear sample of level 0, repeat wrap; texel centres at half-integers.
    pub fn sample(&self, uv: Vec2) -> Vec4 {
        let (w, h) = self.image.dimensions();
        let s = uv.x * w as f32 - 0.5;
        let t = uv.y * h as f32 - 0.5;
        let (s0, t0) = (s.floor(), t.floor());
        let (fs, ft) = (s - s0, t - t0);
        let texel = |x: f32, y: f32| {
            let xi = (x as i64).rem_euclid(i64::from(w)) as u32;
            let yi = (y as i64).rem_euclid(i64::from(h)) as u32;
            Vec4::from_array(self.image.get_pixel(xi, yi).0.map(|c| f32::from(c) / 255.0))
        };
        let near = texel(s0, t0).lerp(texel(s0 + 1.0, t0), fs);
        let far = texel(s0, t0 + 1.0).lerp(texel(s0 + 1.0, t0 + 1.0), fs);
        near.lerp(far, ft)
    }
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
}
