//! Posing the ground truth to a result (section 6.2: "given a result mesh S, we optimize for pose
//! theta so that the posed T_GT best fits S"). The optimiser that does this belongs to the fitting
//! core; this is the hook it plugs into. Synthetic data needs no optimiser: its posed ground
//! truth is known per frame ([`KnownPoses`]).

use super::EvalError;
use crate::geometry::TriMesh;
use glam::DVec3;

/// Something that poses the rest-pose ground truth `T_GT` so that it best fits a result mesh.
pub trait GroundTruthPoser {
    /// `T_GT` (rest pose, model topology, same units as `result`) posed to fit `result` for
    /// frame `frame` (its file stem). Returns the posed vertices.
    fn pose_ground_truth(
        &self,
        gt_rest: &[DVec3],
        result: &TriMesh,
        frame: &str,
    ) -> Result<Vec<DVec3>, EvalError>;
}

/// The posed ground truth read from a synthetic sequence's `gt/<stem>.body.ply`: exact, in the
/// scan's frame, so the result is compared with the body that was really there.
#[derive(Clone, Debug, Default)]
pub struct KnownPoses {
    /// Posed vertices per frame stem.
    pub frames: Vec<(String, Vec<DVec3>)>,
}

impl GroundTruthPoser for KnownPoses {
    fn pose_ground_truth(
        &self,
        gt_rest: &[DVec3],
        _result: &TriMesh,
        frame: &str,
    ) -> Result<Vec<DVec3>, EvalError> {
        let (_, posed) = self
            .frames
            .iter()
            .find(|(stem, _)| stem == frame)
            .ok_or_else(|| {
                EvalError::CannotPose(format!("no posed ground truth for frame {frame}"))
            })?;
        if posed.len() != gt_rest.len() {
            return Err(EvalError::CannotPose(format!(
                "frame {frame}: the posed ground truth has {} vertices, T_GT has {}",
                posed.len(),
                gt_rest.len()
            )));
        }
        Ok(posed.clone())
    }
}

/// The poser of data without posed ground truth until the fitting core provides one: always an
/// error saying what is missing.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoPoser;

impl GroundTruthPoser for NoPoser {
    fn pose_ground_truth(
        &self,
        _gt_rest: &[DVec3],
        _result: &TriMesh,
        frame: &str,
    ) -> Result<Vec<DVec3>, EvalError> {
        Err(EvalError::CannotPose(format!(
            "frame {frame}: no posed ground truth, and posing T_GT to the result (section 6.2) \
             needs the fitting core's optimiser"
        )))
    }
}
