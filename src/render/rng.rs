//! PCG32: a small, fast, statistically good random stream for sampling (no_std,
//! no allocation, 16 bytes of state).

/// O'Neill's PCG32 (PCG-XSH-RR with 64-bit state; "PCG: A Family of Simple Fast
/// Space-Efficient Statistically Good Algorithms for Random Number Generation",
/// 2014): a 64-bit LCG whose output is a xorshift of the high bits rotated by its
/// top five bits. `stream` selects one of 2⁶³ independent sequences.
///
/// ```
/// use lancer::render::Pcg32;
/// let mut rng = Pcg32::new(42, 54);
/// assert_eq!(rng.next_u32(), 0xa15c02b7); // the reference implementation's first output
/// let x = rng.next_f32();
/// assert!((0.0..1.0).contains(&x));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Pcg32 {
    state: u64,
    inc: u64,
}

const MULTIPLIER: u64 = 6_364_136_223_846_793_005;

impl Pcg32 {
    /// The stream `stream` started at `seed` (`pcg32_srandom_r` of the reference code).
    pub const fn new(seed: u64, stream: u64) -> Pcg32 {
        let inc = (stream << 1) | 1;
        let mut state = 0u64.wrapping_mul(MULTIPLIER).wrapping_add(inc);
        state = state.wrapping_add(seed);
        state = state.wrapping_mul(MULTIPLIER).wrapping_add(inc);
        Pcg32 { state, inc }
    }

    /// A stream for pixel `(i, j)` of an image rendered with `seed`: the pixel's
    /// samples depend on nothing else, so an image is the same whatever the tiling
    /// or the number of threads. The pixel index is mixed by SplitMix64's finaliser
    /// so that neighbouring pixels start far apart.
    pub fn for_pixel(seed: u64, i: u32, j: u32) -> Pcg32 {
        let key = ((j as u64) << 32) | i as u64;
        Pcg32::new(splitmix64(key ^ splitmix64(seed)), seed)
    }

    /// The next 32 random bits.
    #[inline]
    pub fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old.wrapping_mul(MULTIPLIER).wrapping_add(self.inc);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        let rot = (old >> 59) as u32;
        xorshifted.rotate_right(rot)
    }

    /// Uniform in [0, 1): the top 24 bits, so every value is an exact f32 and 1 is
    /// never returned.
    #[inline]
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u32() >> 8) as f32 * (1.0 / (1u32 << 24) as f32)
    }
}

/// SplitMix64's output function (Steele, Lea & Flood 2014): a bijective mixer.
#[inline]
pub(crate) fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The first outputs of `pcg32-demo` (seed 42, stream 54) from the reference C
    /// implementation (pcg-random.org, pcg-c-basic).
    #[test]
    fn matches_the_reference_stream() {
        let mut rng = Pcg32::new(42, 54);
        let expected = [0xa15c02b7u32, 0x7b47f409, 0xba1d3330, 0x83d2f293, 0xbfa4784b, 0xcbed606e];
        for e in expected {
            assert_eq!(rng.next_u32(), e);
        }
    }

    #[test]
    fn floats_are_in_the_unit_interval_with_the_right_mean() {
        let mut rng = Pcg32::new(7, 1);
        let n = 100_000;
        let mut sum = 0.0f64;
        for _ in 0..n {
            let x = rng.next_f32();
            assert!((0.0..1.0).contains(&x));
            sum += x as f64;
        }
        // Mean of U[0,1) is 1/2 with standard error 1/sqrt(12 n) ≈ 9.1e-4: 5σ.
        assert!((sum / n as f64 - 0.5).abs() < 5.0 * 9.2e-4);
    }

    #[test]
    fn pixels_get_distinct_streams() {
        let a = Pcg32::for_pixel(1, 0, 0).next_u32();
        let b = Pcg32::for_pixel(1, 1, 0).next_u32();
        let c = Pcg32::for_pixel(1, 0, 1).next_u32();
        let d = Pcg32::for_pixel(2, 0, 0).next_u32();
        assert!(a != b && a != c && b != c && a != d);
        assert_eq!(Pcg32::for_pixel(1, 5, 9), Pcg32::for_pixel(1, 5, 9));
    }
}
