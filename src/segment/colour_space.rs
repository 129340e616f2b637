//! Colours in a perceptual space: 8-bit sRGB to CIELAB (D65 white), where Euclidean distances
//! roughly follow perceived differences, so one Gaussian covers a skin tone's lit and shaded
//! points along an elongated lightness axis.

use glam::{DMat3, DVec3};
use std::sync::OnceLock;

/// sRGB primaries to CIE XYZ, D65 white (IEC 61966-2-1), columns are R, G, B.
const SRGB_TO_XYZ: DMat3 = DMat3::from_cols(
    DVec3::new(0.412_456_4, 0.212_672_9, 0.019_333_9),
    DVec3::new(0.357_576_1, 0.715_152_2, 0.119_192_0),
    DVec3::new(0.180_437_5, 0.072_175_0, 0.950_304_1),
);

/// The D65 reference white in XYZ (Y = 1).
const WHITE_D65: DVec3 = DVec3::new(0.950_47, 1.0, 1.088_83);

/// CIELAB's linear-segment threshold `(6/29)^3`.
const EPSILON: f64 = 216.0 / 24_389.0;

/// CIELAB's linear-segment slope `(29/6)^2 / 3`.
const KAPPA_SLOPE: f64 = 841.0 / 108.0;

/// `ln` of the volume of the sRGB gamut in CIELAB (about 8.2e5 cubic units, the integral of the
/// conversion's Jacobian determinant over the RGB cube): a uniform density over the gamut is
/// `-LAB_GAMUT_LOG_VOLUME` (the colour models' outlier component).
pub const LAB_GAMUT_LOG_VOLUME: f64 = 13.617;

/// The sRGB transfer curve decoded to linear light for every byte value.
fn linear_table() -> &'static [f64; 256] {
    static TABLE: OnceLock<[f64; 256]> = OnceLock::new();
    TABLE.get_or_init(|| {
        let mut table = [0.0; 256];
        for (byte, entry) in table.iter_mut().enumerate() {
            let c = byte as f64 / 255.0;
            *entry = if c <= 0.040_45 {
                c / 12.92
            } else {
                ((c + 0.055) / 1.055).powf(2.4)
            };
        }
        table
    })
}

/// An 8-bit sRGB colour in linear light (0..1 per channel).
pub fn srgb_to_linear(rgb: [u8; 3]) -> DVec3 {
    let t = linear_table();
    DVec3::new(t[rgb[0] as usize], t[rgb[1] as usize], t[rgb[2] as usize])
}

/// An 8-bit sRGB colour in CIELAB: `x` = L* (0..100), `y` = a* (green-red), `z` = b*
/// (blue-yellow).
pub fn srgb_to_lab(rgb: [u8; 3]) -> DVec3 {
    let xyz = SRGB_TO_XYZ * srgb_to_linear(rgb) / WHITE_D65;
    let f = |t: f64| {
        if t > EPSILON {
            t.cbrt()
        } else {
            KAPPA_SLOPE * t + 4.0 / 29.0
        }
    };
    let (fx, fy, fz) = (f(xyz.x), f(xyz.y), f(xyz.z));
    DVec3::new(116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: DVec3, b: DVec3, tol: f64) -> bool {
        (a - b).abs().max_element() < tol
    }

    #[test]
    fn reference_colours() {
        // White, black and the primaries against published CIELAB (D65) values.
        assert!(close(
            srgb_to_lab([255, 255, 255]),
            DVec3::new(100.0, 0.0, 0.0),
            0.01
        ));
        assert!(close(srgb_to_lab([0, 0, 0]), DVec3::ZERO, 1e-9));
        assert!(close(
            srgb_to_lab([255, 0, 0]),
            DVec3::new(53.24, 80.09, 67.20),
            0.05
        ));
        assert!(close(
            srgb_to_lab([0, 255, 0]),
            DVec3::new(87.73, -86.18, 83.18),
            0.05
        ));
        assert!(close(
            srgb_to_lab([0, 0, 255]),
            DVec3::new(32.30, 79.19, -107.86),
            0.05
        ));
        // Mid grey is neutral.
        let grey = srgb_to_lab([119, 119, 119]);
        assert!((grey.x - 50.0).abs() < 0.5 && grey.y.abs() < 0.01 && grey.z.abs() < 0.01);
    }

    #[test]
    fn gamut_volume() {
        // Midpoint rule over the RGB cube of |det d(Lab)/d(rgb)|, with the conversion on
        // continuous values (the same formulas without the byte table).
        let lab = |rgb: DVec3| {
            let lin = rgb.to_array().map(|c| {
                if c <= 0.040_45 {
                    c / 12.92
                } else {
                    ((c + 0.055) / 1.055).powf(2.4)
                }
            });
            let xyz = SRGB_TO_XYZ * DVec3::from_array(lin) / WHITE_D65;
            let f = |t: f64| {
                if t > EPSILON {
                    t.cbrt()
                } else {
                    KAPPA_SLOPE * t + 4.0 / 29.0
                }
            };
            let (fx, fy, fz) = (f(xyz.x), f(xyz.y), f(xyz.z));
            DVec3::new(116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz))
        };
        let (n, h) = (24, 1e-5);
        let mut volume = 0.0;
        for i in 0..n * n * n {
            let c = (DVec3::new((i % n) as f64, (i / n % n) as f64, (i / n / n) as f64) + 0.5)
                / n as f64;
            let d = |axis: DVec3| (lab(c + axis * h) - lab(c - axis * h)) / (2.0 * h);
            let j = DMat3::from_cols(d(DVec3::X), d(DVec3::Y), d(DVec3::Z));
            volume += j.determinant().abs() / (n * n * n) as f64;
        }
        assert!(
            (volume.ln() - LAB_GAMUT_LOG_VOLUME).abs() < 0.05,
            "{}",
            volume.ln()
        );
    }

    #[test]
    fn skin_is_warm() {
        // A typical light skin tone has positive a* and b*.
        let lab = srgb_to_lab([224, 172, 146]);
        assert!(lab.y > 8.0 && lab.z > 12.0, "{lab}");
    }
}
