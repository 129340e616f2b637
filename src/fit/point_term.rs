//! The generic robust point-to-surface term shared by E_skin (Eq. 3), E_outside (Eq. 4) and
//! E_fit: `weight * rho(dist(s, M))` for one scan point, with its IRLS weight.

use super::robust::Penalty;

/// One scan point's cost `weight * rho(dist)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointTerm {
    /// rho.
    pub penalty: Penalty,
    /// The point's weight (lambda, normalisation, and g or delta where they apply).
    pub weight: f64,
}

impl PointTerm {
    /// The cost at distance `d` (metres).
    pub fn energy(&self, d: f64) -> f64 {
        if self.weight == 0.0 {
            0.0
        } else {
            self.weight * self.penalty.value(d)
        }
    }

    /// The IRLS weight `omega` at `d`: the quadratic `omega d^2` has the cost's gradient at `d`.
    pub fn omega(&self, d: f64) -> f64 {
        if self.weight == 0.0 {
            0.0
        } else {
            self.weight * self.penalty.irls_weight(d)
        }
    }
}
