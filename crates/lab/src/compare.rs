//! Compare with the formula, live: the heat map of the frame a window drew
//! against the CPU reference's frame of the same world.
//!
//! With the comparison on ([`LiveCompare::set_on`]), the window draws its
//! frame into [`LiveCompare::viewport`]: the window's top-left corner at
//! [`reduced`] size (the reference draws on the CPU, so a big window is
//! compared at its size divided by the smallest whole factor that brings it
//! within [`MAX_PIXELS`]). The window hands the frame it captured to
//! [`LiveCompare::update`], which draws the reference of the world at that
//! size, and the heat map ([`heat_map`]), again whenever the frame, the
//! values the panel shows or the shaders (hot reload:
//! [`LiveCompare::invalidate`]) changed. The window shows the heat map
//! instead of the frame: dark where the frame is within [`BAR`] of the
//! formula, yellow to red beyond it.
//!
//! `farol check` writes the same heat map for each scene it checks.

use std::time::Instant;

use farol_core::{Viewport, World};
use image::RgbaImage;

use crate::view::View;

/// How far (per channel, /255) a pixel may be from the formula and stay
/// dark: the conformance suite's bar.
pub const BAR: u8 = 2;

/// The most pixels one comparison draws on the CPU.
pub const MAX_PIXELS: u32 = 320 * 240;

/// The largest of each pixel's channel differences between `a` and `b`
/// (`a`'s size; a pixel `b` lacks counts 255).
pub fn differences(a: &RgbaImage, b: &RgbaImage) -> Vec<u8> {
    a.enumerate_pixels()
        .map(|(x, y, p)| match b.get_pixel_checked(x, y) {
            Some(q) => (0..4).map(|k| p.0[k].abs_diff(q.0[k])).max().unwrap_or(0),
            None => 255,
        })
        .collect()
}

/// The difference `diff` ([`differences`], one per pixel of `expected`) as
/// a heat map: `expected` dimmed to a fifth where within `bar`, and from
/// yellow (`bar + 1`) to red (`bar + 62` and more) beyond it.
pub fn heat_map(expected: &RgbaImage, diff: &[u8], bar: u8) -> RgbaImage {
    let w = expected.width();
    RgbaImage::from_fn(w, expected.height(), |x, y| {
        let d = diff.get((y * w + x) as usize).copied().unwrap_or(255);
        if d <= bar {
            let p = expected.get_pixel(x, y).0;
            image::Rgba([p[0] / 5, p[1] / 5, p[2] / 5, 255])
        } else {
            let t = (f32::from(d - bar) / 62.0).min(1.0);
            image::Rgba([255, (255.0 * (1.0 - t)) as u8, 0, 255])
        }
    })
}

/// The size a window of `window` pixels is compared at: divided by the
/// smallest whole factor that brings it within [`MAX_PIXELS`].
pub fn reduced(window: [u32; 2]) -> [u32; 2] {
    let [w, h] = window;
    let pixels = u64::from(w) * u64::from(h);
    let mut k = 1u32;
    while pixels > u64::from(MAX_PIXELS) * u64::from(k) * u64::from(k) {
        k += 1;
    }
    [(w / k).max(1), (h / k).max(1)]
}

/// One comparison's outcome.
#[derive(Debug, Clone)]
pub struct Heat {
    /// The heat map ([`heat_map`]), at the compared size.
    pub image: RgbaImage,
    /// The pixels beyond [`BAR`].
    pub beyond: usize,
    /// The largest difference, /255.
    pub max: u8,
    /// How long the reference took to draw, in milliseconds.
    pub reference_ms: f32,
}

impl Heat {
    /// The share of the pixels beyond [`BAR`] (0 to 1).
    pub fn share(&self) -> f64 {
        let n = u64::from(self.image.width()) * u64::from(self.image.height());
        self.beyond as f64 / n.max(1) as f64
    }

    /// One line about it: the share beyond the bar, the worst pixel, the
    /// size and the reference's time.
    pub fn summary(&self) -> String {
        format!(
            "{:.2} % of pixels beyond {BAR}/255, worst {}/255 ({}×{}, reference {:.0} ms)",
            100.0 * self.share(),
            self.max,
            self.image.width(),
            self.image.height(),
            self.reference_ms
        )
    }
}

/// The live comparison: on or off, the last heat map and what it was made
/// of (see the module's text).
#[derive(Debug, Default)]
pub struct LiveCompare {
    on: bool,
    heat: Option<Heat>,
    /// The frame the heat map was made of.
    frame: Option<RgbaImage>,
    /// The panel's values when it was made, and as last read.
    made_of: View,
    read: View,
    /// Something the frame does not show changed (the shaders reloaded).
    stale: bool,
    /// Why the last reference could not be drawn.
    error: Option<String>,
    /// How many heat maps were made.
    made: u64,
}

impl LiveCompare {
    /// Whether the window compares its frame with the formula.
    pub fn on(&self) -> bool {
        self.on
    }

    /// Turns the comparison on or off (off, its heat map is dropped).
    pub fn set_on(&mut self, on: bool) {
        self.on = on;
        if !on {
            self.heat = None;
            self.frame = None;
            self.error = None;
        }
    }

    /// The viewport the window's frame draws into: the whole window, or
    /// with the comparison on its top-left corner at [`reduced`] size.
    pub fn viewport(&self, window: [u32; 2]) -> Viewport {
        if self.on {
            let [w, h] = reduced(window);
            Viewport::full(w, h)
        } else {
            Viewport::full(window[0], window[1])
        }
    }

    /// Has the next [`LiveCompare::update`] draw the reference again
    /// (the shaders were reloaded).
    pub fn invalidate(&mut self) {
        self.stale = true;
    }

    /// Hands over the frame the window drew into [`LiveCompare::viewport`]
    /// (`shot`, the whole window as captured, top row first): when it, the
    /// panel's values or the shaders changed since the last heat map, draws
    /// the reference of `world` at the viewport's size and the heat map
    /// again. Returns whether it did.
    pub fn update(&mut self, shot: &RgbaImage, world: &mut World) -> bool {
        if !self.on {
            return false;
        }
        let [w, h] = reduced([shot.width(), shot.height()]);
        self.read.read(world);
        // Compared in place: a frame that changes nothing allocates nothing.
        let same_frame = self.frame.as_ref().is_some_and(|f| {
            f.dimensions() == (w, h)
                && (0..h).all(|y| (0..w).all(|x| f.get_pixel(x, y) == shot.get_pixel(x, y)))
        });
        let made = self.heat.is_some() || self.error.is_some();
        if same_frame && self.read == self.made_of && !self.stale && made {
            return false;
        }
        let frame = image::imageops::crop_imm(shot, 0, 0, w, h).to_image();
        let start = Instant::now();
        match farol_reference::ReferenceRenderer::new(w, h).render(world) {
            Ok(expected) => {
                let diff = differences(&expected, &frame);
                self.heat = Some(Heat {
                    image: heat_map(&expected, &diff, BAR),
                    beyond: diff.iter().filter(|&&d| d > BAR).count(),
                    max: diff.iter().copied().max().unwrap_or(0),
                    reference_ms: start.elapsed().as_secs_f32() * 1000.0,
                });
                self.error = None;
            }
            Err(e) => {
                self.heat = None;
                self.error = Some(format!("the reference cannot draw this world: {e}"));
            }
        }
        self.frame = Some(frame);
        std::mem::swap(&mut self.made_of, &mut self.read);
        self.stale = false;
        self.made += 1;
        true
    }

    /// The last heat map.
    pub fn heat(&self) -> Option<&Heat> {
        self.heat.as_ref()
    }

    /// Why the last reference could not be drawn.
    pub fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    /// How many heat maps were made (a window uploads the image again when
    /// it changes).
    pub fn made(&self) -> u64 {
        self.made
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_big_window_is_compared_at_a_whole_fraction_of_its_size() {
        assert_eq!(reduced([320, 240]), [320, 240]);
        assert_eq!(reduced([480, 320]), [240, 160]);
        assert_eq!(reduced([800, 600]), [266, 200]);
        assert_eq!(reduced([1920, 1080]), [320, 180]);
        assert_eq!(reduced([0, 0]), [1, 1]);
    }

    #[test]
    fn the_heat_map_is_dark_within_the_bar_and_yellow_to_red_beyond() {
        let expected = RgbaImage::from_pixel(4, 1, image::Rgba([200, 100, 50, 255]));
        let mut frame = expected.clone();
        frame.put_pixel(1, 0, image::Rgba([202, 100, 50, 255]));
        frame.put_pixel(2, 0, image::Rgba([203, 100, 50, 255]));
        frame.put_pixel(3, 0, image::Rgba([0, 100, 50, 255]));
        let diff = differences(&expected, &frame);
        assert_eq!(diff, [0, 2, 3, 200]);
        let heat = heat_map(&expected, &diff, BAR);
        assert_eq!(heat.get_pixel(0, 0).0, [40, 20, 10, 255]);
        assert_eq!(heat.get_pixel(1, 0).0, [40, 20, 10, 255]);
        assert_eq!(heat.get_pixel(2, 0).0, [255, 250, 0, 255]);
        assert_eq!(heat.get_pixel(3, 0).0, [255, 0, 0, 255]);
    }
}
