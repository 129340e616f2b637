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
use crate::fit::scan::median;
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

/// A frame's shape is an outlier when its beta lies farther than this many times the frames'
/// median distance from their component-wise median shape ([`typical_beta`]).
pub const SHAPE_OUTLIER_FACTOR: f64 = 3.0;

/// The frames' typical shape: the mean beta of the frames within [`SHAPE_OUTLIER_FACTOR`] times
/// the median distance (in beta, standard deviations) of the component-wise median shape. It
/// leaves out the few frames whose fit the pose distorts (a deep squat's compressed bodies,
/// 20-24 sd from the others' median against 1.5-4 for the rest); zeros for no frame.
pub fn typical_beta(model: &BodyModel, states: &[&FitState]) -> Vec<f64> {
    if states.is_empty() {
        return vec![0.0; model.n_shape()];
    }
    // The median takes the mean of the middle two for an even count (the nearest rank alone
    // would keep a partly compressed squat frame, 8.4 sd off, that this leaves out).
    let centre: Vec<f64> = (0..model.n_shape())
        .map(|k| median(&mut states.iter().map(|s| s.beta[k]).collect::<Vec<_>>()))
        .collect();
    let distances: Vec<f64> = states
        .iter()
        .map(|s| {
            s.beta
                .iter()
                .zip(&centre)
                .map(|(b, c)| (b - c) * (b - c))
                .sum::<f64>()
                .sqrt()
        })
        .collect();
    let limit = SHAPE_OUTLIER_FACTOR * median(&mut distances.clone());
    let kept: Vec<&FitState> = states
        .iter()
        .zip(&distances)
        .filter(|(_, &d)| d <= limit)
        .map(|(&s, _)| s)
        .collect();
    mean_beta(model, &kept)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::default_model::default_model;
    use crate::model::Pose;

    fn state(model: &BodyModel, first: f64, second: f64) -> FitState {
        let mut beta = vec![0.0; model.n_shape()];
        beta[0] = first;
        beta[1] = second;
        FitState {
            template: None,
            beta,
            pose: Pose::zero(model.n_joints()),
        }
    }

    #[test]
    fn the_typical_shape_leaves_out_the_frames_far_from_the_others() {
        let model = default_model();
        let close: Vec<FitState> = [0.9, 1.0, 1.1, 1.2, 0.8]
            .iter()
            .map(|&b| state(model, b, 0.0))
            .collect();
        let frames: Vec<&FitState> = close.iter().collect();
        // Without an outlier it is the mean.
        let typical = typical_beta(model, &frames);
        assert!((typical[0] - 1.0).abs() < 1e-12, "{typical:?}");
        assert_eq!(typical, mean_beta(model, &frames));
        // A compressed body far from the others is left out; the mean would follow it.
        let squat = state(model, -6.0, 4.0);
        let mut all = frames.clone();
        all.push(&squat);
        let typical = typical_beta(model, &all);
        assert!(
            (typical[0] - 1.0).abs() < 1e-12 && typical[1] == 0.0,
            "{typical:?}"
        );
        assert!(mean_beta(model, &all)[0] < 0.0);
        assert_eq!(typical_beta(model, &[]), vec![0.0; model.n_shape()]);
    }
}
