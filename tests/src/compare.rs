//! Image comparison: against the oracle, or image against image; evidence on failure.

use std::path::{Path, PathBuf};

use crate::probe::Oracle;

/// How far an image is from what it should be.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Difference {
    /// Pixels compared.
    pub compared: usize,
    /// Pixels with any channel more than `tolerance` away.
    pub beyond: usize,
    /// Largest difference in any channel, in 1/255.
    pub max: u8,
    /// Mean absolute difference per channel, in 1/255.
    pub mean: f64,
}

impl std::fmt::Display for Difference {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} pixels compared, {} ({:.3} %) beyond tolerance, max {}/255, mean {:.3}/255",
            self.compared,
            self.beyond,
            100.0 * self.beyond as f64 / self.compared.max(1) as f64,
            self.max,
            self.mean
        )
    }
}

fn accumulate(d: &mut Difference, sum: &mut u64, a: [u8; 4], b: [u8; 4], tolerance: u8) {
    let worst = (0..4).map(|i| a[i].abs_diff(b[i])).max().unwrap_or(0);
    d.compared += 1;
    d.max = d.max.max(worst);
    d.beyond += usize::from(worst > tolerance);
    *sum += (0..4).map(|i| u64::from(a[i].abs_diff(b[i]))).sum::<u64>();
}

/// Compares every interior pixel of `actual` with the oracle's colour there.
/// Returns the difference and the expected image (interior pixels only, the
/// rest transparent black).
pub fn against_oracle(
    actual: &image::RgbaImage,
    oracle: &Oracle,
    tolerance: u8,
) -> (Difference, image::RgbaImage) {
    against_oracle_layered(actual, oracle, tolerance, 0)
}

/// [`against_oracle`] where `per_layer` more is allowed for each fragment
/// blended into a pixel after the first. Under many layers of textured
/// smoke the three GPU paths agree with one another but drift from the
/// `f32` formula by a rounding a layer (measured: up to 5/255 under a
/// dozen layers, none beyond 1/255 a layer). The CPU drivers filter and
/// blend in fixed point; rounding the source colour to 8 bits before the
/// blend alone does not remove the drift, so no single cause is claimed.
pub fn against_oracle_layered(
    actual: &image::RgbaImage,
    oracle: &Oracle,
    tolerance: u8,
    per_layer: u8,
) -> (Difference, image::RgbaImage) {
    let (w, h) = actual.dimensions();
    OracleImage::new(oracle, w, h).against(actual, tolerance, per_layer)
}

/// The oracle's claim on every pixel of a `width × height` frame, traced
/// once ([`Oracle::interior_hit`]: nine rays a pixel), so that each
/// renderer's image is compared with it without tracing it again: the
/// colour and the fragments blended into it where the pixel is interior,
/// `None` where the oracle makes no claim.
pub struct OracleImage {
    width: u32,
    /// Per pixel: the colour, the fragments blended into it, and the last
    /// draw that wrote it.
    hits: Vec<Option<([u8; 4], u32, usize)>>,
}

impl OracleImage {
    /// Traces every pixel, its rows shared between two threads.
    pub fn new(oracle: &Oracle, width: u32, height: u32) -> Self {
        let row = |y: u32| {
            (0..width)
                .map(move |x| {
                    oracle
                        .interior_hit(x, y)
                        .map(|h| (h.color, h.layers, h.draw))
                })
                .collect::<Vec<_>>()
        };
        let half = height / 2;
        let (top, bottom) = std::thread::scope(|scope| {
            let top = scope.spawn(|| (0..half).flat_map(row).collect::<Vec<_>>());
            let bottom: Vec<_> = (half..height).flat_map(row).collect();
            (top.join().expect("the oracle's thread"), bottom)
        });
        let mut hits = top;
        hits.extend(bottom);
        Self { width, hits }
    }

    /// Whether the oracle makes a claim on pixel `(x, y)` (it is interior).
    pub fn is_interior(&self, x: u32, y: u32) -> bool {
        self.hits[(y * self.width + x) as usize].is_some()
    }

    /// Compares every interior pixel of `actual` with the oracle's colour
    /// there, `per_layer` more allowed for each fragment blended into it
    /// after the first ([`against_oracle_layered`]). Returns the difference
    /// and the expected image (interior pixels only, the rest transparent
    /// black).
    pub fn against(
        &self,
        actual: &image::RgbaImage,
        tolerance: u8,
        per_layer: u8,
    ) -> (Difference, image::RgbaImage) {
        self.against_by(actual, |_| tolerance, per_layer)
    }

    /// [`OracleImage::against`], each pixel allowed `tolerance(draw)` for
    /// the last draw that wrote it (its index in the recorded draws).
    pub fn against_by(
        &self,
        actual: &image::RgbaImage,
        tolerance: impl Fn(usize) -> u8,
        per_layer: u8,
    ) -> (Difference, image::RgbaImage) {
        let (w, h) = actual.dimensions();
        assert_eq!(
            self.hits.len(),
            (w * h) as usize,
            "images of different sizes"
        );
        let mut expected = image::RgbaImage::new(w, h);
        let mut d = Difference::default();
        let mut sum = 0;
        for (i, hit) in self.hits.iter().enumerate() {
            if let Some((color, layers, draw)) = *hit {
                let (x, y) = (i as u32 % w, i as u32 / w);
                expected.put_pixel(x, y, image::Rgba(color));
                let extra = layers.saturating_sub(1).min(255) as u8;
                let allowed = tolerance(draw).saturating_add(per_layer.saturating_mul(extra));
                accumulate(&mut d, &mut sum, actual.get_pixel(x, y).0, color, allowed);
            }
        }
        d.mean = sum as f64 / (4 * d.compared.max(1)) as f64;
        (d, expected)
    }
}

/// Compares `actual` with an expected image that says `None` where it makes
/// no claim (see [`crate::scene_oracle::SceneOracle::expected`]). Returns the
/// difference and the expected image (the pixels without a claim transparent
/// black).
pub fn against_expected(
    actual: &image::RgbaImage,
    expected: &[Option<[u8; 4]>],
    tolerance: u8,
) -> (Difference, image::RgbaImage) {
    let each: Vec<_> = expected.iter().map(|p| p.map(|c| (c, tolerance))).collect();
    against_each(actual, &each)
}

/// [`against_expected`] with a bar a pixel: each expected pixel's colour
/// and how far (/255) the actual one may be from it.
pub fn against_each(
    actual: &image::RgbaImage,
    expected: &[Option<([u8; 4], u8)>],
) -> (Difference, image::RgbaImage) {
    let (w, h) = actual.dimensions();
    assert_eq!(
        expected.len(),
        (w * h) as usize,
        "images of different sizes"
    );
    let mut image = image::RgbaImage::new(w, h);
    let mut d = Difference::default();
    let mut sum = 0;
    for (i, want) in expected.iter().enumerate() {
        if let Some((want, bar)) = *want {
            let (x, y) = (i as u32 % w, i as u32 / w);
            image.put_pixel(x, y, image::Rgba(want));
            accumulate(&mut d, &mut sum, actual.get_pixel(x, y).0, want, bar);
        }
    }
    d.mean = sum as f64 / (4 * d.compared.max(1)) as f64;
    (d, image)
}

/// `image` with its red and blue channels swapped: what a shader edited to
/// write `color.bgra` draws (the hot-reload tests' visible change).
pub fn swap_red_blue(image: &image::RgbaImage) -> image::RgbaImage {
    let mut out = image.clone();
    for p in out.pixels_mut() {
        p.0.swap(0, 2);
    }
    out
}

/// Compares two images of the same size, pixel by pixel.
pub fn images(a: &image::RgbaImage, b: &image::RgbaImage, tolerance: u8) -> Difference {
    assert_eq!(a.dimensions(), b.dimensions(), "images of different sizes");
    let mut d = Difference::default();
    let mut sum = 0;
    for (pa, pb) in a.pixels().zip(b.pixels()) {
        accumulate(&mut d, &mut sum, pa.0, pb.0, tolerance);
    }
    d.mean = sum as f64 / (4 * d.compared.max(1)) as f64;
    d
}

/// The largest channel difference between `a` and `b` outside the edge mask.
pub fn max_off_edges(a: &image::RgbaImage, b: &image::RgbaImage, edges: &[bool]) -> u8 {
    a.pixels()
        .zip(b.pixels())
        .zip(edges)
        .filter(|(_, e)| !**e)
        .map(|((p, q), _)| (0..4).map(|i| p[i].abs_diff(q[i])).max().unwrap_or(0))
        .max()
        .unwrap_or(0)
}

/// The edge mask of a `w × h` image from the reference's draw ids
/// ([`farol_reference::ReferenceRenderer::draw_ids`]): a pixel is an edge pixel
/// when its 3 × 3 neighbourhood holds more than one id (a silhouette, or one
/// draw against another), where rasterizers may disagree on coverage.
pub fn edge_mask(ids: &[u32], w: u32, h: u32) -> Vec<bool> {
    let at = |x: i64, y: i64| {
        ids[(y.clamp(0, i64::from(h) - 1) * i64::from(w) + x.clamp(0, i64::from(w) - 1)) as usize]
    };
    (0..h as i64)
        .flat_map(|y| (0..w as i64).map(move |x| (x, y)))
        .map(|(x, y)| {
            let c = at(x, y);
            (-1..=1).any(|dy| (-1..=1).any(|dx| at(x + dx, y + dy) != c))
        })
        .collect()
}

/// Where evidence goes: `target/conformance/` of this workspace.
pub fn evidence_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/conformance")
}

/// Writes `NAME-actual.png`, `NAME-expected.png` and `NAME-diff.png` (differences
/// ×16) under [`evidence_dir`]; returns the folder.
pub fn save_evidence(
    name: &str,
    actual: &image::RgbaImage,
    expected: &image::RgbaImage,
) -> PathBuf {
    let dir = evidence_dir();
    let _ = std::fs::create_dir_all(&dir);
    let diff = image::RgbaImage::from_fn(actual.width(), actual.height(), |x, y| {
        let (a, e) = (actual.get_pixel(x, y).0, expected.get_pixel(x, y).0);
        let c = |i: usize| a[i].abs_diff(e[i]).saturating_mul(16);
        image::Rgba([c(0), c(1), c(2), 255])
    });
    for (suffix, img) in [("actual", actual), ("expected", expected), ("diff", &diff)] {
        let _ = img.save(dir.join(format!("{name}-{suffix}.png")));
    }
    dir
}

/// Compares a backend's render of `scene` with the oracle: every interior pixel
/// within 2/255. Prints the figures, saves evidence on failure (and always with
/// `FAROL_KEEP_IMAGES=1`), panics on failure.
pub fn assert_matches_formula(
    backend: &str,
    scene: &mut crate::scenes::Scene,
    actual: &image::RgbaImage,
) {
    let oracle = Oracle::new(
        &crate::record(&mut scene.world).draws,
        scene.width,
        scene.height,
    );
    let (diff, expected) = against_oracle(actual, &oracle, 2);
    println!("{}: {backend} vs formula: {diff}", scene.name);
    let min = (scene.width * scene.height / 8) as usize;
    assert!(
        diff.compared > min,
        "{}: only {} pixels could be compared",
        scene.name,
        diff.compared
    );
    let name = format!("{backend}-{}", scene.name);
    if std::env::var_os("FAROL_KEEP_IMAGES").is_some() {
        save_evidence(&name, actual, &expected);
    }
    if diff.beyond > 0 {
        let dir = save_evidence(&name, actual, &expected);
        panic!(
            "{}: {backend}: {diff}; images in {}",
            scene.name,
            dir.display()
        );
    }
}
