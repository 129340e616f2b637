//! E_skin, Eq. 3: `sum over skin points of g(s_i) rho(dist(s_i, M(T_Est, theta)))`, rho Geman-McClure.

use super::objective::{RobustScales, Weights};
use super::point_term::PointTerm;
use super::robust::Penalty;

/// The skin term of one skin point with skin weight `g` (Fig. 3), lambda and data
/// normalisation `scale` included.
pub fn skin_term(weights: &Weights, scales: &RobustScales, scale: f64, g: f64) -> PointTerm {
    PointTerm {
        penalty: Penalty::GemanMcClure { sigma: scales.skin },
        weight: weights.skin * scale * g,
    }
}
