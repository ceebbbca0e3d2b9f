//! SplitMix64 for the accelerators' unit tests (Steele, Lea & Flood 2014): seeded,
//! reproducible, no dependency (the public one, `testkit::Rng`, needs the
//! `testkit` feature).

use glam::Vec3;

pub(crate) struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [a, b) with 24 random bits.
    pub fn f32(&mut self, a: f32, b: f32) -> f32 {
        let u = (self.next() >> 40) as f32 / (1u64 << 24) as f32;
        a + (b - a) * u
    }

    /// In `0..n` (0 for n = 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }

    /// A point uniform in the cube [−h, h]³.
    pub fn in_cube(&mut self, h: f32) -> Vec3 {
        Vec3::new(self.f32(-h, h), self.f32(-h, h), self.f32(-h, h))
    }
}
