//! The generator's random numbers and transcendental functions, chosen so a seed gives the same
//! values on every platform: SplitMix integers (the model module's [`SplitMix`]) and the
//! pure-Rust `libm` port of musl's maths for sin, cos, exp, ln, atan2 and friends (std's versions
//! call the platform's libm, which differs between glibc and wasm in the last bits).

use crate::model::synthetic::SplitMix;
use glam::DVec3;

/// Deterministic maths: `libm`'s software implementations (identical on every target).
pub mod dm {
    /// Sine.
    pub fn sin(x: f64) -> f64 {
        libm::sin(x)
    }
    /// Cosine.
    pub fn cos(x: f64) -> f64 {
        libm::cos(x)
    }
    /// `e^x`.
    pub fn exp(x: f64) -> f64 {
        libm::exp(x)
    }
    /// Natural logarithm.
    pub fn ln(x: f64) -> f64 {
        libm::log(x)
    }
    /// Four-quadrant arc tangent of `y / x`.
    pub fn atan2(y: f64, x: f64) -> f64 {
        libm::atan2(y, x)
    }
    /// Arc cosine (argument clamped to [-1, 1]).
    pub fn acos(x: f64) -> f64 {
        libm::acos(x.clamp(-1.0, 1.0))
    }
    /// `x^y`.
    pub fn pow(x: f64, y: f64) -> f64 {
        libm::pow(x, y)
    }
}

/// A seeded random stream (SplitMix) with the distributions the generator needs.
#[derive(Clone, Debug)]
pub struct Rng(SplitMix);

impl Rng {
    /// A stream for `seed`, decorrelated for each `stream` (e.g. subject, frame, purpose).
    pub fn new(seed: u64, stream: u64) -> Self {
        let mut mix = SplitMix(seed ^ stream.wrapping_mul(0xD1B5_4A32_D192_ED03));
        mix.next_u64();
        Self(mix)
    }

    /// 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0.next_u64()
    }

    /// Uniform in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        self.0.uniform(0.0, 1.0)
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0.uniform(lo, hi)
    }

    /// Uniform integer in `0..n` (`n > 0`).
    pub fn below(&mut self, n: usize) -> usize {
        ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64 * n as f64) as usize % n.max(1)
    }

    /// Standard normal (Box-Muller with the deterministic maths).
    pub fn normal(&mut self) -> f64 {
        let u1 = 1.0 - self.unit();
        let u2 = self.unit();
        (-2.0 * dm::ln(u1)).sqrt() * dm::cos(std::f64::consts::TAU * u2)
    }

    /// A vector of three independent standard normals.
    pub fn normal3(&mut self) -> DVec3 {
        DVec3::new(self.normal(), self.normal(), self.normal())
    }
}
