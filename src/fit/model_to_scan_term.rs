//! The initialisation's model-to-scan term: each model vertex to its nearest scan point,
//! Geman-McClure of the distance. With the scan-to-model terms it makes a two-way data term that
//! keeps limbs from collapsing into the torso while the pose is still coarse (section 4.1's
//! objective alone only pulls the body towards scan points).

use super::objective::{RobustScales, Weights};
use super::point_term::PointTerm;
use super::robust::Penalty;

/// The model-to-scan term of one model vertex, lambda and normalisation `scale` included.
pub fn model_to_scan_term(weights: &Weights, scales: &RobustScales, scale: f64) -> PointTerm {
    PointTerm {
        penalty: Penalty::GemanMcClure {
            sigma: scales.model_to_scan,
        },
        weight: weights.model_to_scan * scale,
    }
}
