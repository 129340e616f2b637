//! The guard of the pipeline's pose steps (the model-only poses of `super::poses` and the
//! pose-only step of tracking): the model-to-scan term with an allowance measured at the step's
//! start (`crate::fit::model_to_scan_term`), so that a limb cannot leave the scan where no skin
//! point holds it. Not in the paper.

use crate::fit::{coverage_allowance, FitError, FitScan, FitState, Objective};
use crate::model::{BodyModel, PosedBody};

/// When and how strongly the pose steps are kept on the scan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoseGuard {
    /// Weight of the model-to-scan term (0: off).
    pub weight: f64,
    /// How far (metres) every vertex may move from the scan for free, beyond its distance at
    /// the start.
    pub slack: f64,
    /// Only in steps whose scan has no skin points (all cloth); else in every pose step.
    pub without_skin_only: bool,
}

impl Default for PoseGuard {
    fn default() -> Self {
        // Measured on 4-frame sequences of 20k points, all cloth (`docs/pipeline.md`).
        Self {
            weight: 100.0,
            slack: 0.01,
            without_skin_only: true,
        }
    }
}

impl PoseGuard {
    /// The allowance for a pose step from `state` on `scan`, or `None` where the guard is off.
    pub fn allowance(
        &self,
        model: &BodyModel,
        state: &FitState,
        scan: &FitScan,
    ) -> Result<Option<Vec<f64>>, FitError> {
        if self.weight <= 0.0 || (self.without_skin_only && scan.skin_count() > 0) {
            return Ok(None);
        }
        let posed = PosedBody::new(model, state.template_ref(), &state.beta, &state.pose);
        let mut allowance = coverage_allowance(&posed.vertices, scan.points(), self.slack)?;
        // Nothing is seen under a shoe's sole (and the floor is gone): the feet are free to
        // settle where E_outside and E_fit put them.
        for (a, part) in allowance.iter_mut().zip(&model.data().parts) {
            if part.is_foot() {
                *a = f64::INFINITY;
            }
        }
        Ok(Some(allowance))
    }

    /// `objective` with the guard's term at `allowance` (unchanged for `None`).
    pub fn apply<'a>(
        &self,
        objective: Objective<'a>,
        allowance: Option<&'a [f64]>,
    ) -> Objective<'a> {
        match allowance {
            None => objective,
            Some(a) => {
                let mut o = objective;
                o.weights.model_to_scan = self.weight;
                o.model_to_scan_allowance = Some(a);
                o
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fit::synthetic_scan::sample_surface;
    use crate::model::default_model::default_model;

    #[test]
    fn the_guard_is_on_where_no_skin_holds_the_body() {
        let model = default_model();
        let state = FitState::rest(model);
        let posed = PosedBody::new(model, state.template_ref(), &state.beta, &state.pose);
        let points = sample_surface(&posed.vertices, &model.data().triangles, 2000, 0.0, 1);
        let cloth = FitScan::new(&points, None).unwrap();
        let skin = FitScan::all_skin(&points).unwrap();
        assert_eq!((skin.skin_count(), cloth.skin_count()), (points.len(), 0));
        let guard = PoseGuard::default();
        assert!(guard.allowance(model, &state, &skin).unwrap().is_none());
        let a = guard.allowance(model, &state, &cloth).unwrap().unwrap();
        assert_eq!(a.len(), model.n_vertices());
        assert!(a.iter().all(|&x| x >= guard.slack));
        let parts = &model.data().parts;
        assert!((0..a.len()).all(|i| parts[i].is_foot() == a[i].is_infinite()));
        let everywhere = PoseGuard {
            without_skin_only: false,
            ..guard
        };
        assert!(everywhere
            .allowance(model, &state, &skin)
            .unwrap()
            .is_some());
        let off = PoseGuard {
            weight: 0.0,
            ..guard
        };
        assert!(off.allowance(model, &state, &cloth).unwrap().is_none());
        let o = guard.apply(Objective::default(), Some(&a));
        assert_eq!(o.weights.model_to_scan, guard.weight);
        assert!(o.model_to_scan_allowance.is_some());
        let unchanged = guard.apply(Objective::default(), None);
        assert_eq!(unchanged.weights, Objective::default().weights);
    }
}
