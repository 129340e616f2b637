//! Body poses for unposing (section 4.2): per frame, the single-frame objective (section 4.1)
//! with the frame's skin/cloth labels over the model alone (beta, theta, translation), started
//! from the cloth alignment. The alignment's own pose is poorly determined (its free-form
//! template can absorb a pose error at little coupling cost), while the model's pose under
//! the cloth terms is not; unposing every posed alignment with these poses and one shared shape
//! lines the alignments up in the canonical frame (measured in `docs/fit-output.md`). Without
//! skin points, [`super::pose_guard`] keeps the limbs on the scan.
//!
//! Each frame is also fitted from the automatic initialisation on its labelled scan
//! ([`super::options::PoseOptions::restart`], not in the paper); a clearly lower energy wins: an
//! all-skin alignment fills a wide skirt with the legs, and the model-only fit started there
//! stays with them.

use super::labelled_frame::LabelledFrame;
use super::options::PipelineOptions;
use super::progress::FitRelay;
use crate::fit::scan::median;
use crate::fit::{
    facing_yaw, initialise, minimize, FitError, FitStage, FitState, FreeVariables, InitOptions,
    Objective, Problem, Workspace,
};
use crate::model::BodyModel;

/// The step name in progress reports.
pub const POSE_STEP: FitStage = FitStage::Custom("body pose");

/// The fit from the automatic initialisation replaces the one from the alignment only when its
/// final energy is below this fraction of the other's. Near-equal minima differ in the pose
/// alone, and the alignment's start carries the sequence's continuity: taking every slightly
/// lower one made the all-cloth squat (12 x 40k, soccer; when the restart ran all cloth too)
/// 2.96 -> 3.23 mm.
pub const RESTART_GAIN: f64 = 0.8;

/// A frame's alignment is astray when the fit from the automatic initialisation ends with less
/// than 1 / `ALIGNMENT_ASTRAY_FACTOR` of the energy of the fit from the alignment. Under a wide
/// skirt (12 x 40k, shoulders mill, colour, four facings) it ended 1.8-37 times lower on the 11 frames it
/// initialised, over 4 times on 8; on six t-shirt and soccer sequences (72 frames) at most 2.4
/// times lower, and within 2 % on all but three.
pub const ALIGNMENT_ASTRAY_FACTOR: f64 = 4.0;

/// The final energies of a frame's two model-only fits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseEnergies {
    /// The fit started from the cloth alignment.
    pub from_alignment: f64,
    /// The fit started from the automatic initialisation (`None`: not tried, or the
    /// initialisation failed).
    pub from_initialisation: Option<f64>,
}

impl PoseEnergies {
    /// Whether the fit from the automatic initialisation is the frame's body: its energy ended
    /// below [`RESTART_GAIN`] times the other's.
    pub fn restarted(&self) -> bool {
        self.from_initialisation
            .is_some_and(|e| e < RESTART_GAIN * self.from_alignment)
    }

    /// Whether the alignment led the fit astray: the automatic initialisation's fit ended below
    /// 1 / [`ALIGNMENT_ASTRAY_FACTOR`] of its energy.
    pub fn alignment_astray(&self) -> bool {
        self.from_initialisation
            .is_some_and(|e| e * ALIGNMENT_ASTRAY_FACTOR < self.from_alignment)
    }
}

/// One frame's model-only body and the energies of its two fits.
#[derive(Debug, Clone)]
pub struct BodyPose {
    /// The fit from the automatic initialisation where [`PoseEnergies::restarted`], else the
    /// fit from the alignment.
    pub state: FitState,
    /// Both fits' final energies.
    pub energies: PoseEnergies,
}

/// Whether most frames' alignments are astray ([`PoseEnergies::alignment_astray`]; frames
/// without a pose do not count): the all-skin alignments do not follow the body, as under a
/// wide skirt.
pub fn alignments_astray(frames: &[Option<PoseEnergies>]) -> bool {
    let fitted: Vec<&PoseEnergies> = frames.iter().flatten().collect();
    let astray = fitted.iter().filter(|e| e.alignment_astray()).count();
    !fitted.is_empty() && 2 * astray > fitted.len()
}

/// One frame's model-only body: beta, theta, translation (no free-form template), fitted from
/// the alignment and, with [`super::options::PoseOptions::restart`], from the automatic
/// initialisation too.
pub fn body_pose(
    model: &BodyModel,
    frame: &LabelledFrame,
    options: &PipelineOptions,
    relay: &mut FitRelay,
) -> Result<BodyPose, FitError> {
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
    let from_alignment = minimize(&problem, &mut state, &o.solver, &mut ws, relay)?
        .energies
        .total();
    let mut pose = BodyPose {
        state,
        energies: PoseEnergies {
            from_alignment,
            from_initialisation: None,
        },
    };
    // Without skin points the initialisation fits every point as skin, as the alignment did, and
    // the energy prefers a body that fills the cloth: all cloth, the restart made a skirt's
    // bodies worse (12 x 40k, hips: 27.9 -> 34.4 mm).
    if !o.restart || scan.skin_count() == 0 {
        return Ok(pose);
    }
    // The same problem from a start that owes nothing to the alignment but its facing (not what
    // an alignment loses under cloth; `AlignmentOptions::restart_facings`, as its own restart).
    // A failed initialisation leaves the alignment's fit standing.
    let init = InitOptions {
        yaw_hypotheses: options.alignment.restart_facings.max(1),
        yaw_offset: facing_yaw(&frame.alignment.state),
        ..InitOptions::default()
    };
    match initialise(model, &scan, &init, &mut ws, relay) {
        Ok((mut fresh, _)) => {
            let energy = minimize(&problem, &mut fresh, &o.solver, &mut ws, relay)?
                .energies
                .total();
            pose.energies.from_initialisation = Some(energy);
            if pose.energies.restarted() {
                pose.state = fresh;
            }
        }
        Err(FitError::Cancelled) => return Err(FitError::Cancelled),
        Err(_) => {}
    }
    Ok(pose)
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

    #[test]
    fn most_frames_decide_whether_the_alignments_are_astray() {
        let energies = |from_initialisation: Option<f64>| {
            Some(PoseEnergies {
                from_alignment: 1.0,
                from_initialisation,
            })
        };
        let lost = energies(Some(0.9 / ALIGNMENT_ASTRAY_FACTOR));
        let held = energies(Some(1.0 / ALIGNMENT_ASTRAY_FACTOR));
        let close = energies(Some(RESTART_GAIN));
        assert!(lost.unwrap().alignment_astray() && lost.unwrap().restarted());
        assert!(!held.unwrap().alignment_astray() && held.unwrap().restarted());
        // Near-equal minima keep the alignment's fit.
        assert!(!close.unwrap().restarted());
        assert!(!energies(None).unwrap().restarted());
        assert!(!energies(None).unwrap().alignment_astray());
        assert!(alignments_astray(&[lost, lost, held]));
        assert!(!alignments_astray(&[lost, held]));
        // Frames without a pose do not count.
        assert!(alignments_astray(&[lost, None, None]));
        assert!(!alignments_astray(&[None, None]));
    }
}
