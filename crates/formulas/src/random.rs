//! A small seeded random generator, so that particles come out the same on
//! every device, every run and every platform.
//!
//! PCG32 (O'Neill, "PCG: A Family of Simple Fast Space-Efficient
//! Statistically Good Algorithms for Random Number Generation", 2014): a
//! 64-bit linear congruential state with a permuted 32-bit output
//! (XSH-RR). Written here, not taken from a crate, because its sequence is
//! part of farol's output: a golden image of particles depends on it, and
//! a dependency's update must not move them.

/// A PCG32 generator: 64 bits of state, 32-bit outputs.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Rng {
    state: u64,
    increment: u64,
}

const MULTIPLIER: u64 = 6_364_136_223_846_793_005;

impl Rng {
    /// A generator for `seed` on PCG's default stream.
    pub fn new(seed: u64) -> Self {
        Self::with_stream(seed, 721_347_520_444_481_703)
    }

    /// A generator for `seed` on stream `stream` (`pcg32_srandom_r`).
    pub fn with_stream(seed: u64, stream: u64) -> Self {
        let mut rng = Self {
            state: 0,
            increment: (stream << 1) | 1,
        };
        rng.next_u32();
        rng.state = rng.state.wrapping_add(seed);
        rng.next_u32();
        rng
    }

    /// The next 32 random bits.
    pub fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old.wrapping_mul(MULTIPLIER).wrapping_add(self.increment);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        let rotation = (old >> 59) as u32;
        xorshifted.rotate_right(rotation)
    }

    /// A uniform `f32` in `[0, 1)`: 24 random bits, every value exact.
    pub fn unit(&mut self) -> f32 {
        (self.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0)
    }

    /// A uniform value in `[min, max)` (`min` itself when they are equal).
    pub fn range(&mut self, min: f32, max: f32) -> f32 {
        let t = self.unit();
        if min == max {
            min
        } else {
            min + (max - min) * t
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sequence_is_pcg32s() {
        // pcg-c-basic's pcg32-demo, `pcg32_srandom_r(&rng, 42, 54)`.
        let mut r = Rng::with_stream(42, 54);
        let got: Vec<u32> = (0..6).map(|_| r.next_u32()).collect();
        assert_eq!(
            got,
            [
                0xa15c02b7, 0x7b47f409, 0xba1d3330, 0x83d2f293, 0xbfa4784b, 0xcbed606e
            ]
        );
        // The default stream's increment is PCG's 1442695040888963407.
        assert_eq!(Rng::new(0).increment, 1_442_695_040_888_963_407);
        assert_ne!(Rng::new(42).next_u32(), Rng::new(43).next_u32());
    }

    #[test]
    fn units_stay_in_range_and_spread() {
        let mut r = Rng::new(7);
        let mut buckets = [0u32; 10];
        for _ in 0..100_000 {
            let u = r.unit();
            assert!((0.0..1.0).contains(&u));
            buckets[(u * 10.0) as usize] += 1;
        }
        // Each tenth within 5% of 10,000.
        for b in buckets {
            assert!((9_500..=10_500).contains(&b), "{buckets:?}");
        }
        assert_eq!(r.range(3.0, 3.0), 3.0);
        let v = r.range(-2.0, 5.0);
        assert!((-2.0..5.0).contains(&v));
    }
}
