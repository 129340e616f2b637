//! The one seeded random generator behind every piece of synthetic data (test meshes, synthetic
//! models and scans, the synthetic sequences): SplitMix (Steele, Lea, Flood 2014), integer
//! arithmetic only, so a seed gives the same numbers on every platform.

use glam::DVec3;

/// A deterministic pseudo-random sequence (SplitMix); the field is its state.
#[derive(Clone, Debug)]
pub struct SplitMix(pub u64);

impl SplitMix {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// A vector with coordinates uniform in `[-r, r)`.
    pub fn vec3(&mut self, r: f64) -> DVec3 {
        DVec3::new(
            self.uniform(-r, r),
            self.uniform(-r, r),
            self.uniform(-r, r),
        )
    }

    /// A direction uniform on the unit sphere.
    pub fn direction(&mut self) -> DVec3 {
        let z = self.uniform(-1.0, 1.0);
        let a = self.uniform(0.0, std::f64::consts::TAU);
        let r = (1.0 - z * z).max(0.0).sqrt();
        DVec3::new(r * a.cos(), r * a.sin(), z)
    }
}

#[cfg(test)]
mod tests {
    use super::SplitMix;

    #[test]
    fn reproducible_and_in_range() {
        let (mut a, mut b) = (SplitMix::new(5), SplitMix::new(5));
        for _ in 0..1000 {
            assert_eq!(a.next_u64(), b.next_u64());
            let u = a.uniform(-2.0, 3.0);
            assert!((-2.0..3.0).contains(&u));
            assert!((a.direction().length() - 1.0).abs() < 1e-12);
            b.uniform(0.0, 1.0);
            b.direction();
        }
    }
}
