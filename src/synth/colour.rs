//! Per-point colour as a scanner's colour cameras record it (section 5.2: BUFF has texture, and
//! skin colour is what separates skin from cloth): skin tones, garment colours and patterns, lit
//! by the capture stage's LED panels (ambient plus two soft directional lights), with sensor noise.

use crate::synth::rng::{dm, Rng};
use glam::DVec3;

/// A garment's colouring, evaluated in garment coordinates `(u, v)`: `u` runs along the body
/// (metres), `v` around it (radians).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Pattern {
    /// One colour (linear RGB).
    Solid([f64; 3]),
    /// Stripes along the body (`count` pairs around it), as on a football jersey.
    Stripes {
        /// First colour.
        a: [f64; 3],
        /// Second colour.
        b: [f64; 3],
        /// Number of stripe pairs around the body.
        count: f64,
    },
    /// Rings around the limb every `period` metres (socks).
    Hoops {
        /// Main colour.
        a: [f64; 3],
        /// Ring colour.
        b: [f64; 3],
        /// Ring spacing (metres).
        period: f64,
    },
    /// A woven fabric: the colour with a fine twill texture (denim).
    Twill([f64; 3]),
}

impl Pattern {
    /// The palette the pattern draws from (for checks that colours match labels).
    pub fn palette(&self) -> Vec<[f64; 3]> {
        match *self {
            Pattern::Solid(c) | Pattern::Twill(c) => vec![c],
            Pattern::Stripes { a, b, .. } | Pattern::Hoops { a, b, .. } => vec![a, b],
        }
    }

    /// The unlit colour at garment coordinates `(u, v)`.
    pub fn albedo(&self, u: f64, v: f64) -> [f64; 3] {
        match *self {
            Pattern::Solid(c) => c,
            Pattern::Stripes { a, b, count } => {
                if dm::sin(v * count) > 0.0 {
                    a
                } else {
                    b
                }
            }
            Pattern::Hoops { a, b, period } => {
                if (u / period).rem_euclid(1.0) < 0.25 {
                    b
                } else {
                    a
                }
            }
            Pattern::Twill(c) => {
                let t = 0.9 + 0.1 * dm::sin(900.0 * u + 25.0 * v);
                [c[0] * t, c[1] * t, c[2] * t]
            }
        }
    }
}

/// Lighting of the capture stage: ambient plus a key light from the front above and a fill light
/// from behind; the result is gamma-encoded to 8-bit sRGB with per-point noise.
pub fn shade(albedo: [f64; 3], normal: DVec3, rng: &mut Rng) -> [u8; 3] {
    let key = DVec3::new(0.25, 0.75, 0.6).normalize();
    let fill = DVec3::new(-0.3, 0.4, -0.85).normalize();
    let light = 0.42 + 0.5 * normal.dot(key).max(0.0) + 0.2 * normal.dot(fill).max(0.0);
    let noise = 1.0 + 0.03 * rng.normal();
    albedo.map(|c| encode(c * light * noise))
}

/// Entries of the linear-to-sRGB table.
const LUT: usize = 4096;

/// Linear (0..1, clamped) to an sRGB byte through a table built once with the deterministic
/// maths (linear interpolation between entries).
fn encode(linear: f64) -> u8 {
    static TABLE: std::sync::OnceLock<Vec<f64>> = std::sync::OnceLock::new();
    let table = TABLE.get_or_init(|| {
        (0..=LUT)
            .map(|i| 255.0 * srgb(i as f64 / LUT as f64))
            .collect()
    });
    let x = linear.clamp(0.0, 1.0) * LUT as f64;
    let i = (x as usize).min(LUT - 1);
    let f = x - i as f64;
    (table[i] * (1.0 - f) + table[i + 1] * f + 0.5) as u8
}

/// Linear to sRGB transfer (the standard piecewise curve).
fn srgb(c: f64) -> f64 {
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * dm::pow(c, 1.0 / 2.4) - 0.055
    }
}

/// Linear RGB to sRGB bytes without lighting (for reports and checks).
pub fn to_srgb8(c: [f64; 3]) -> [u8; 3] {
    c.map(|x| (255.0 * srgb(x.clamp(0.0, 1.0)) + 0.5) as u8)
}
