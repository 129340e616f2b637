//! E_fit (section 4.1, Fig. 4): Geman-McClure of dist for every cloth point, so the body keeps its
//! volume near tight cloth while far, loose cloth pays a nearly constant cost.

use super::objective::{RobustScales, Weights};
use super::point_term::PointTerm;
use super::robust::Penalty;

/// The fit term of one cloth point, lambda and data normalisation `scale` included.
pub fn fit_term(weights: &Weights, scales: &RobustScales, scale: f64) -> PointTerm {
    PointTerm {
        penalty: Penalty::GemanMcClure { sigma: scales.fit },
        weight: weights.fit * scale,
    }
}
