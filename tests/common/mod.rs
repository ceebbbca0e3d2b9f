//! What several test files share: a seeded random stream (SplitMix64) and the
//! random geometry the differential tests draw from.

#![allow(dead_code)] // each test file uses a different part

use lancer::glam::Vec3;

/// SplitMix64 (Steele, Lea & Flood 2014): tiny, seedable, good enough for tests.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.f64()
    }
    pub fn f32(&mut self, a: f32, b: f32) -> f32 {
        self.range(a as f64, b as f64) as f32
    }
    pub fn below(&mut self, n: usize) -> usize {
        ((self.f64() * n as f64) as usize).min(n.saturating_sub(1))
    }
    /// Log-uniform in [a, b] (a, b > 0).
    pub fn log_uniform(&mut self, a: f64, b: f64) -> f64 {
        (a.ln() + (b.ln() - a.ln()) * self.f64()).exp()
    }
    /// A point uniform in the cube [-h, h]³.
    pub fn in_cube(&mut self, h: f32) -> Vec3 {
        Vec3::new(self.f32(-h, h), self.f32(-h, h), self.f32(-h, h))
    }
    /// A uniform unit vector.
    pub fn unit(&mut self) -> Vec3 {
        let z = self.range(-1.0, 1.0);
        let phi = self.range(0.0, std::f64::consts::TAU);
        let s = (1.0 - z * z).sqrt();
        Vec3::new((s * phi.cos()) as f32, (s * phi.sin()) as f32, z as f32)
    }
}

pub mod dd;
