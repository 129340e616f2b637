//! E_outside, Eq. 4: `sum over cloth points of delta_i dist(s_i, M)^2`, where delta_i is 1 for a
//! point inside the body mesh (the pseudo-normal rule of `SurfaceIndex::is_inside`).

use super::objective::Weights;
use super::point_term::PointTerm;
use super::robust::Penalty;

/// The outside term of one cloth point (`inside` = delta_i), lambda and data normalisation
/// `scale` included: quadratic inside, nothing outside (Fig. 4, left half).
pub fn outside_term(weights: &Weights, scale: f64, inside: bool) -> PointTerm {
    PointTerm {
        penalty: Penalty::Quadratic,
        weight: if inside { weights.outside * scale } else { 0.0 },
    }
}
