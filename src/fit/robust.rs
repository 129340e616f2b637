//! The penalties of section 4.1: Geman-McClure rho for E_skin (Eq. 3) and E_fit, and the plain
//! square of E_outside (Eq. 4) and of the coupling and prior terms (Eq. 5, 6).
//!
//! Robust terms are minimised by iteratively reweighted least squares: around a residual `r` a
//! penalty is replaced by `omega(r) r^2` with `omega = rho'(r) / (2 r)`, recomputed every
//! iteration, which has the same gradient as rho at `r`.

/// A penalty rho of a scalar residual (a point-to-surface distance in metres).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Penalty {
    /// `rho(r) = r^2` (Eq. 4's inside cost, Fig. 4 left half).
    Quadratic,
    /// Geman-McClure with scale `sigma` in metres: `rho(r) = sigma^2 r^2 / (sigma^2 + r^2)`.
    /// Quadratic (`~ r^2`) for `|r| << sigma`, saturating at `sigma^2` for `|r| >> sigma`, so far
    /// points pay a nearly constant cost (Eq. 3 and E_fit, Fig. 4 right half).
    GemanMcClure {
        /// The scale in metres where the cost is half its limit.
        sigma: f64,
    },
}

impl Penalty {
    /// rho(r).
    pub fn value(self, r: f64) -> f64 {
        match self {
            Penalty::Quadratic => r * r,
            Penalty::GemanMcClure { sigma } => {
                let s2 = sigma * sigma;
                s2 * r * r / (s2 + r * r)
            }
        }
    }

    /// rho'(r).
    pub fn derivative(self, r: f64) -> f64 {
        match self {
            Penalty::Quadratic => 2.0 * r,
            Penalty::GemanMcClure { sigma } => {
                let s2 = sigma * sigma;
                let d = s2 + r * r;
                2.0 * r * s2 * s2 / (d * d)
            }
        }
    }

    /// The IRLS weight `omega(r) = rho'(r) / (2 r)` (its limit at `r = 0`), never negative.
    pub fn irls_weight(self, r: f64) -> f64 {
        match self {
            Penalty::Quadratic => 1.0,
            Penalty::GemanMcClure { sigma } => {
                let s2 = sigma * sigma;
                let d = s2 + r * r;
                s2 * s2 / (d * d)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivatives_match_finite_differences() {
        for p in [Penalty::Quadratic, Penalty::GemanMcClure { sigma: 0.01 }] {
            for r in [-0.05, -0.004, 0.0, 0.001, 0.01, 0.2] {
                let h = 1e-7;
                let fd = (p.value(r + h) - p.value(r - h)) / (2.0 * h);
                assert!(
                    (fd - p.derivative(r)).abs() < 1e-6 * (1.0 + fd.abs()),
                    "{p:?} {r}"
                );
                if r != 0.0 {
                    let w = p.derivative(r) / (2.0 * r);
                    assert!((w - p.irls_weight(r)).abs() < 1e-9 * (1.0 + w), "{p:?} {r}");
                }
            }
        }
    }

    #[test]
    fn geman_mcclure_is_quadratic_near_zero_and_saturates() {
        let p = Penalty::GemanMcClure { sigma: 0.02 };
        assert!((p.value(1e-4) - 1e-8).abs() < 1e-12);
        assert!((p.value(0.02) - 0.5 * 0.02 * 0.02).abs() < 1e-15);
        assert!(p.value(10.0) < 0.02 * 0.02 && p.value(10.0) > 0.99 * 0.02 * 0.02);
        assert_eq!(p.irls_weight(0.0), 1.0);
    }
}
