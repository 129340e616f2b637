//! The model-to-scan term: each model vertex to its nearest scan point, Geman-McClure of the
//! distance beyond the vertex's allowance (none by default). Not in the paper, whose data terms
//! only pull the body towards scan points. Two uses:
//! - the initialisation's two-way data term, with no allowance: it keeps limbs from collapsing
//!   into the torso while the pose is still coarse;
//! - the pipeline's guard in pose steps without skin points, with an allowance measured at the
//!   step's start ([`coverage_allowance`]): there nothing holds a limb inside a tight sleeve,
//!   E_outside makes a body slightly wider than its cloth cheaper outside the scan than in it,
//!   E_fit saturates, and a raised arm drops out of the scan. Every vertex may stay as far from
//!   the scan as it was at the start (scan holes stay free), or a small slack, and pays only
//!   for moving farther away.

use super::error::FitError;
use super::objective::{RobustScales, Weights};
use super::point_term::PointTerm;
use super::robust::Penalty;
use crate::geometry::VertexIndex;
use glam::DVec3;

/// The model-to-scan term of one model vertex, lambda and normalisation `scale` included.
pub fn model_to_scan_term(weights: &Weights, scales: &RobustScales, scale: f64) -> PointTerm {
    PointTerm {
        penalty: Penalty::GemanMcClure {
            sigma: scales.model_to_scan,
        },
        weight: weights.model_to_scan * scale,
    }
}

/// The term's residual for a vertex `distance` metres from its nearest scan point with
/// `allowance` metres free.
pub fn beyond_allowance(distance: f64, allowance: f64) -> f64 {
    (distance - allowance).max(0.0)
}

/// Per vertex of the posed body `vertices`, its distance to the nearest of `points`, at least
/// `slack` metres: the allowance ([`Objective::model_to_scan_allowance`]) under which a step
/// from this body pays only for moving vertices away from the scan.
///
/// [`Objective::model_to_scan_allowance`]: super::Objective::model_to_scan_allowance
pub fn coverage_allowance(
    vertices: &[DVec3],
    points: &[DVec3],
    slack: f64,
) -> Result<Vec<f64>, FitError> {
    if points.is_empty() {
        return Err(FitError::EmptyScan);
    }
    Ok(VertexIndex::new(points)?
        .nearest_squared_distances(vertices)
        .iter()
        .map(|d2| d2.sqrt().max(slack))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn allowance_is_the_start_distance_or_the_slack() {
        let points = [DVec3::ZERO, DVec3::X];
        let vertices = [DVec3::new(0.0, 0.001, 0.0), DVec3::new(1.0, 0.05, 0.0)];
        let a = coverage_allowance(&vertices, &points, 0.01).unwrap();
        assert_eq!(a[0], 0.01);
        assert!((a[1] - 0.05).abs() < 1e-12);
        assert!(coverage_allowance(&vertices, &[], 0.01).is_err());
        assert_eq!(beyond_allowance(0.03, 0.05), 0.0);
        assert!((beyond_allowance(0.08, 0.05) - 0.03).abs() < 1e-12);
    }
}
