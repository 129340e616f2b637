//! Body poses for unposing (section 4.2): per frame, the single-frame objective (section 4.1)
//! with the frame's skin/cloth labels over the model alone (beta, theta, translation), started
//! from the cloth alignment. The alignment's own pose is poorly determined (its free-form
//! template can absorb a pose error at little coupling cost), while the model's pose under
//! the cloth terms is not; unposing every posed alignment with these poses and one shared shape
//! lines the alignments up in the canonical frame (measured in `docs/fit-output.md`). Without
//! skin points, [`super::pose_guard`] keeps the limbs on the scan.

use super::labelled_frame::LabelledFrame;
use super::options::PipelineOptions;
use super::progress::FitRelay;
use crate::fit::{
    minimize, FitError, FitStage, FitState, FreeVariables, Objective, Problem, Workspace,
};
use crate::model::BodyModel;

/// The step name in progress reports.
pub const POSE_STEP: FitStage = FitStage::Custom("body pose");

/// One frame's model-only body: beta, theta, translation (no free-form template).
pub fn body_pose(
    model: &BodyModel,
    frame: &LabelledFrame,
    options: &PipelineOptions,
    relay: &mut FitRelay,
) -> Result<FitState, FitError> {
    let o = &options.poses;
    let scan = frame.weighted_scan(model, &options.skin_weight, Some(o.points))?;
    let mut state = frame.alignment.state.model_only();
    let allowance = options.pose_guard.allowance(model, &state, &scan)?;
    let ground = options.ground_under(&scan);
    let mut weights = options.weights;
    weights.fit = o.fit_weight_for(scan.skin_count() > 0, weights.fit);
    let objective = Objective {
        weights,
        scales: options.scales,
        floor: ground.floor,
        sole: ground.sole,
        ..Objective::default()
    };
    let problem = Problem {
        model,
        scan: &scan,
        objective: options.pose_guard.apply(objective, allowance.as_deref()),
        free: FreeVariables::model_only(model),
        stage: POSE_STEP,
    };
    let mut ws = Workspace::new();
    minimize(&problem, &mut state, &o.solver, &mut ws, relay)?;
    Ok(state)
}

/// The shape shared by all frames for unposing: the mean of the frames' betas.
pub fn mean_beta(model: &BodyModel, states: &[&FitState]) -> Vec<f64> {
    let mut beta = vec![0.0; model.n_shape()];
    for s in states {
        for (b, x) in beta.iter_mut().zip(&s.beta) {
            *b += x / states.len().max(1) as f64;
        }
    }
    beta
}
