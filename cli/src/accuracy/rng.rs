//! SplitMix64 (Steele, Lea & Flood 2014): a small deterministic stream, so that
//! a seed names a run exactly on every machine.

use lancer::glam::DVec3;

/// The generator state.
pub struct Rng(u64);

impl Rng {
    /// A stream for `seed`, decorrelated per `(routine, distribution)` by `salt`
    /// so that selecting a subset of the rows does not change any row's cases.
    pub fn new(seed: u64, salt: &str) -> Rng {
        // FNV-1a of the salt, mixed into the seed.
        let mut h = 0xcbf2_9ce4_8422_2325u64;
        for b in salt.bytes() {
            h = (h ^ b as u64).wrapping_mul(0x0100_0000_01b3);
        }
        let mut r = Rng(seed ^ h);
        r.next_u64();
        r
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn unit_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [a, b).
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.unit_f64()
    }

    /// 10^U(lo, hi): log-uniform between 10^lo and 10^hi.
    pub fn log_uniform(&mut self, lo: f64, hi: f64) -> f64 {
        10f64.powf(self.range(lo, hi))
    }

    /// ±1 with equal probability.
    pub fn sign(&mut self) -> f64 {
        if self.next_u64() & 1 == 0 { 1.0 } else { -1.0 }
    }

    /// `true` with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        self.unit_f64() < p
    }

    /// An integer in [lo, hi].
    pub fn int(&mut self, lo: usize, hi: usize) -> usize {
        lo + ((self.unit_f64() * (hi - lo + 1) as f64) as usize).min(hi - lo)
    }

    /// A uniformly distributed unit vector (Archimedes: z uniform, φ uniform).
    pub fn unit_vector(&mut self) -> DVec3 {
        let z = self.range(-1.0, 1.0);
        let phi = self.range(0.0, std::f64::consts::TAU);
        let s = (1.0 - z * z).max(0.0).sqrt();
        DVec3::new(s * phi.cos(), s * phi.sin(), z)
    }

    /// A unit vector perpendicular to the unit `w`, uniform on that circle.
    pub fn perpendicular(&mut self, w: DVec3) -> DVec3 {
        let (a, b) = w.any_orthonormal_pair();
        let psi = self.range(0.0, std::f64::consts::TAU);
        a * psi.cos() + b * psi.sin()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_deterministic_and_salted() {
        let a: Vec<u64> = (0..4)
            .map({
                let mut r = Rng::new(7, "sphere/dist-1e4");
                move |_| r.next_u64()
            })
            .collect();
        let mut r = Rng::new(7, "sphere/dist-1e4");
        assert_eq!(a, (0..4).map(|_| r.next_u64()).collect::<Vec<_>>());
        assert_ne!(Rng::new(7, "sphere/dist-1e4").next_u64(), Rng::new(7, "sphere/dist-1e3").next_u64());
        let mut r = Rng::new(1, "");
        for _ in 0..1000 {
            let x = r.log_uniform(-4.0, 4.0);
            assert!((1e-4..=1e4).contains(&x));
            assert!((r.unit_vector().length() - 1.0).abs() < 1e-12);
            assert!(r.int(5, 8) >= 5 && r.int(5, 8) <= 8);
        }
    }
}
