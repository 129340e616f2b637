//! Rotations in exponential coordinates (axis-angle, the paper's omega per joint, section 3):
//! Rodrigues' formula, its derivative, and the logarithm back to axis-angle.

use glam::{DMat3, DVec3};

/// Below this angle (radians) the Taylor series replace the closed forms, which lose precision.
const SMALL_ANGLE: f64 = 1e-4;

/// The cross-product matrix `[w]x`, with `[w]x v = w x v`.
pub fn skew(w: DVec3) -> DMat3 {
    DMat3::from_cols(
        DVec3::new(0.0, w.z, -w.y),
        DVec3::new(-w.z, 0.0, w.x),
        DVec3::new(w.y, -w.x, 0.0),
    )
}

/// `(sin t / t, (1 - cos t) / t^2, (t - sin t) / t^3)` for `t = |w|`, exact at `t = 0`.
fn coefficients(w: DVec3) -> (f64, f64, f64) {
    let t2 = w.length_squared();
    let t = t2.sqrt();
    if t < SMALL_ANGLE {
        (1.0 - t2 / 6.0, 0.5 - t2 / 24.0, 1.0 / 6.0 - t2 / 120.0)
    } else {
        let (s, c) = t.sin_cos();
        (s / t, (1.0 - c) / t2, (t - s) / (t2 * t))
    }
}

/// Rodrigues' formula: the rotation by `|w|` radians about `w / |w|`,
/// `R = I + sin t / t [w]x + (1 - cos t) / t^2 [w]x^2`, with the correct limit at `w = 0`.
pub fn rodrigues(w: DVec3) -> DMat3 {
    let (a, b, _) = coefficients(w);
    let k = skew(w);
    DMat3::IDENTITY + k * a + (k * k) * b
}

/// The left Jacobian of SO(3): a small change `dw` of the exponential coordinates changes
/// `R(w)` by `dR = [J_l(w) dw]x R(w)` (the spatial angular velocity is `J_l(w) dw`).
/// `J_l = I + (1 - cos t) / t^2 [w]x + (t - sin t) / t^3 [w]x^2`.
pub fn left_jacobian(w: DVec3) -> DMat3 {
    let (_, b, c) = coefficients(w);
    let k = skew(w);
    DMat3::IDENTITY + k * b + (k * k) * c
}

/// `R(w)` and its three partial derivatives `dR/dw_a = [J_l(w) e_a]x R(w)`.
pub fn rodrigues_with_derivatives(w: DVec3) -> (DMat3, [DMat3; 3]) {
    let r = rodrigues(w);
    let j = left_jacobian(w);
    (r, [0, 1, 2].map(|a| skew(j.col(a)) * r))
}

/// The axis-angle vector of a rotation matrix (the inverse of [`rodrigues`], angle in `[0, pi]`).
pub fn axis_angle(r: DMat3) -> DVec3 {
    glam::DQuat::from_mat3(&r).normalize().to_scaled_axis()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: DMat3, b: DMat3, tol: f64) -> bool {
        (0..3).all(|c| (a.col(c) - b.col(c)).abs().max_element() < tol)
    }

    #[test]
    fn rodrigues_matches_quaternion_and_is_orthonormal() {
        for w in [
            DVec3::new(0.3, -1.2, 0.7),
            DVec3::new(2.9, 0.1, -0.4),
            DVec3::new(1e-7, -2e-7, 3e-8),
            DVec3::ZERO,
        ] {
            let r = rodrigues(w);
            let q = DMat3::from_quat(glam::DQuat::from_scaled_axis(w));
            assert!(close(r, q, 1e-12), "{w}");
            assert!(close(r * r.transpose(), DMat3::IDENTITY, 1e-12));
            assert!((axis_angle(r) - w).length() < 1e-9);
        }
    }

    #[test]
    fn small_angle_branch_is_continuous() {
        let axis = DVec3::new(0.6, -0.8, 0.0);
        for t in [0.99 * SMALL_ANGLE, 1.01 * SMALL_ANGLE] {
            let w = axis * t;
            let q = DMat3::from_quat(glam::DQuat::from_scaled_axis(w));
            assert!(close(rodrigues(w), q, 1e-13));
        }
        // Across the switch the Jacobian changes by about |dw| / 2 = 1e-7, not by a jump.
        let below = left_jacobian(axis * 0.999 * SMALL_ANGLE);
        let above = left_jacobian(axis * 1.001 * SMALL_ANGLE);
        assert!(close(below, above, 2e-7));
    }

    #[test]
    fn derivatives_match_finite_differences() {
        for w in [
            DVec3::new(0.3, -1.2, 0.7),
            DVec3::new(1e-6, 2e-6, -1e-6),
            DVec3::ZERO,
        ] {
            let (_, d) = rodrigues_with_derivatives(w);
            for (a, da) in d.iter().enumerate() {
                let h = 1e-6;
                let mut e = DVec3::ZERO;
                e[a] = h;
                let fd = (rodrigues(w + e) - rodrigues(w - e)) * (0.5 / h);
                assert!(close(*da, fd, 1e-8), "w={w} a={a}");
            }
        }
    }
}
