//! Pose and shape tracking (section 4.3, Eq. 8): per frame, `T_Est^k` coupled to the fusion
//! shape `T_Fu` instead of the shape space (`E_cpl(T_Est, T_Fu)`), optimised with `theta_k`
//! (and the translation) on the frame's scan with its skin/cloth labels; beta stays the fusion's.
//!
//! Steps: the pose alone on `T_Fu` from the frame's model-only pose (`super::poses`), with
//! E_fit at the wide scale of a fixed template; then `T_Est^k` at that pose (and `theta_k` too
//! with [`TrackingOptions::free_pose`](super::TrackingOptions)) on a subsample, then on every
//! point. Freeing theta with `T_Est^k` lets the pose drift while the template compensates under
//! the narrow free-form scale (on the synthetic shortlong sequence: joint errors 7 -> 10 mm,
//! detailed bodies 4.2 -> 6.8 mm), as in the single-frame fit (`docs/fitting.md`). g (Eq. 3)
//! comes from the frame's alignment and its segmented cloth vertices (Fig. 3).

use super::free_form::FreeFormSteps;
use super::fusion_shape::FusionShape;
use super::labelled_frame::LabelledFrame;
use super::options::PipelineOptions;
use super::progress::FitRelay;
use crate::fit::progress::Stopwatch;
use crate::fit::{
    minimize, CouplingTarget, Energies, FitError, FitScan, FitStage, FitState, FreeVariables,
    Objective, Problem, ScanAgreement, Workspace,
};
use crate::model::{BodyModel, Pose, PosedBody};
use glam::DVec3;

/// One tracked frame: the detailed body of Eq. 8.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackedFrame {
    /// `T_Est^k` (canonical pose), beta (the fusion's), `theta_k`, translation.
    pub state: FitState,
    /// The posed detailed body `M(T_Est^k, theta_k)` (internal frame).
    pub posed: Vec<DVec3>,
    /// Final energies per term on every point.
    pub energies: Energies,
    /// Fraction of the frame's cloth points inside the body.
    pub inside_fraction: f64,
    /// How well the posed body explains the frame's scan
    /// ([`TrackingOptions::check_points`](super::TrackingOptions) spatially even points);
    /// `None` only for the fallback body of a frame whose tracking ended in an error.
    pub agreement: Option<ScanAgreement>,
    /// Solver iterations over all steps.
    pub iterations: usize,
    /// Seconds it took.
    pub seconds: f64,
}

/// The pose-only step's name in progress reports.
pub const TRACKING_POSE: FitStage = FitStage::Custom("tracking pose");
/// The free-form steps' name.
pub const TRACKING_FREE_FORM: FitStage = FitStage::Custom("tracking free-form");

/// A frame's tracking judged by [`TrackingOptions::acceptance`](super::TrackingOptions).
#[derive(Clone, Debug, PartialEq)]
pub enum Tracking {
    /// The tracked body explains the scan.
    Accepted(TrackedFrame),
    /// The tracked body fails the limits (the reason), but the fallback body is no closer to
    /// the scan (median distance): it is kept. Wide clothing does this: under a skirt the legs
    /// stand far from every scan point, and the body fails on its coverage, however right.
    Kept(TrackedFrame, String),
    /// The tracked body fails the limits (the reason) and the fallback body, [`fallback_body`]
    /// in the frame's fallback pose (measured), is closer to the scan: it replaces it.
    Replaced(TrackedFrame, String),
}

/// Solves Eq. 8 for one labelled `frame` (g of Eq. 3 from its alignment), started from `pose`,
/// coupled to `fusion`, and judges the tracked body against the frame's scan; the fallback body
/// it is compared with is `fusion` in `fallback_pose` (the frame's model-only pose).
pub fn track_frame(
    model: &BodyModel,
    frame: &LabelledFrame,
    pose: &Pose,
    fallback_pose: &Pose,
    fusion: &FusionShape,
    options: &PipelineOptions,
    relay: &mut FitRelay,
) -> Result<Tracking, FitError> {
    let clock = Stopwatch::start();
    let mut scan = frame.weighted_scan(model, &options.skin_weight, None)?;
    let objective = tracking_objective(fusion, &scan, options);
    let o = &options.tracking;
    let mut ws = Workspace::new();
    let mut state = on_fusion(fusion, pose);
    let pose_iterations = pose_on_fusion(
        model, &scan, &objective, &mut state, options, &mut ws, relay,
    )?;
    let free = if o.free_pose {
        FreeVariables::tracking(model)
    } else {
        FreeVariables {
            pose: 0,
            translation: false,
            ..FreeVariables::tracking(model)
        }
    };
    let steps = FreeFormSteps {
        objective,
        free,
        stage: TRACKING_FREE_FORM,
        subsample: o.subsample,
        subsample_solver: &o.subsample_solver,
        full_solver: &o.full_solver,
    };
    let end = steps.run(model, &mut scan, &mut state, &mut ws, relay, |_, _| Ok(()))?;
    let posed = PosedBody::new(model, state.template_ref(), &state.beta, &state.pose).vertices;
    // One set of spatially even points judges both the tracked body and the fallback.
    let even = scan.subsample(o.check_points);
    let (triangles, near) = (&model.data().triangles, o.acceptance.near);
    let measure = |body: &[DVec3], surface| {
        ScanAgreement::measure_with(surface, body, triangles, even.points(), near, &[])
    };
    let agreement = measure(&posed, ws.data.surface())?;
    let tracked = TrackedFrame {
        state,
        posed,
        energies: end.energies,
        inside_fraction: end.inside_fraction,
        agreement: Some(agreement),
        iterations: pose_iterations + end.iterations,
        seconds: clock.elapsed(),
    };
    let Err(why) = agreement.check(&o.acceptance, "the tracked body") else {
        return Ok(Tracking::Accepted(tracked));
    };
    let mut fallback = fallback_body(model, fallback_pose, fusion);
    let theirs = measure(&fallback.posed, None)?;
    fallback.agreement = Some(theirs);
    let medians = format!(
        "median {:.1} mm against the fallback's {:.1}",
        agreement.median_distance * 1e3,
        theirs.median_distance * 1e3
    );
    Ok(if theirs.median_distance < agreement.median_distance {
        Tracking::Replaced(fallback, format!("{why}; {medians}"))
    } else {
        Tracking::Kept(tracked, format!("{why}; {medians}"))
    })
}

/// The fusion shape `T_Fu` in `pose`: the body of a frame whose tracking failed (unmeasured,
/// no energies).
pub fn fallback_body(model: &BodyModel, pose: &Pose, fusion: &FusionShape) -> TrackedFrame {
    let state = on_fusion(fusion, pose);
    let posed = PosedBody::new(model, state.template_ref(), &state.beta, &state.pose).vertices;
    TrackedFrame {
        state,
        posed,
        energies: Energies::default(),
        inside_fraction: 0.0,
        agreement: None,
        iterations: 0,
        seconds: 0.0,
    }
}

/// The fusion shape `T_Fu` (template and beta) in `pose`: where Eq. 8 starts.
fn on_fusion(fusion: &FusionShape, pose: &Pose) -> FitState {
    FitState {
        template: Some(fusion.template.clone()),
        beta: fusion.beta.clone(),
        pose: pose.clone(),
    }
}

/// The objective of Eq. 8: section 4.1's terms with E_cpl coupled to `T_Fu` at
/// [`TrackingOptions::coupling_scale`](super::TrackingOptions) times lambda_cpl, on the
/// floor under the frame's `scan`.
pub fn tracking_objective<'a>(
    fusion: &'a FusionShape,
    scan: &FitScan,
    options: &PipelineOptions,
) -> Objective<'a> {
    let ground = options.ground_under(scan);
    let mut weights = options.weights;
    weights.coupling *= options.tracking.coupling_scale;
    Objective {
        weights,
        scales: options.scales,
        coupling: CouplingTarget::Fixed(&fusion.template),
        anchor: options.anchor,
        floor: ground.floor,
        sole: ground.sole,
        ..Objective::default()
    }
}

/// The pose-only step of Eq. 8: theta and the translation of `state` (whose template is
/// `T_Fu`) on a subsample of `scan` (labels and g set), E_fit at the fixed template's wide
/// scale, kept on the scan by [`super::pose_guard`]. Returns the solver iterations.
pub fn pose_on_fusion(
    model: &BodyModel,
    scan: &FitScan,
    objective: &Objective,
    state: &mut FitState,
    options: &PipelineOptions,
    ws: &mut Workspace,
    relay: &mut FitRelay,
) -> Result<usize, FitError> {
    let o = &options.tracking;
    if o.pose_points == 0 {
        return Ok(0);
    }
    let sub = scan.subsample(o.pose_points);
    let allowance = options.pose_guard.allowance(model, state, &sub)?;
    let problem = Problem {
        model,
        scan: &sub,
        objective: options.pose_guard.apply(*objective, allowance.as_deref()),
        free: FreeVariables::pose_only(model),
        stage: TRACKING_POSE,
    };
    Ok(minimize(&problem, state, &o.pose_solver, ws, relay)?
        .iterations
        .len())
}

/// A frame's pose on the fusion shape alone (the pose-only step of Eq. 8 from `pose`): the
/// pose the alignment is unposed with when the fusion is refined
/// ([`FusionOptions::refine_rounds`](super::FusionOptions)).
pub fn fusion_pose(
    model: &BodyModel,
    frame: &LabelledFrame,
    pose: &Pose,
    fusion: &FusionShape,
    options: &PipelineOptions,
    relay: &mut FitRelay,
) -> Result<Pose, FitError> {
    let scan = frame.weighted_scan(model, &options.skin_weight, None)?;
    let mut state = on_fusion(fusion, pose);
    let objective = tracking_objective(fusion, &scan, options);
    pose_on_fusion(
        model,
        &scan,
        &objective,
        &mut state,
        options,
        &mut Workspace::new(),
        relay,
    )?;
    Ok(state.pose)
}
