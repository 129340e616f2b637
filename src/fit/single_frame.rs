//! The public entry: one scan in, one body out (section 4.1). Initialise automatically (or start
//! from a given state, e.g. the previous frame), fit the model alone with section 4.1's terms
//! (beta, theta, translation; E_fit at its wide scale), compute the skin weights g on that body
//! (Fig. 3), then minimise the single-frame objective over T_Est and beta at that pose (E_fit at
//! its narrow scale), first on a subsample, then on every point. Points on a floor detected under
//! the scan are dropped first ([`super::floor_plane`]); a floor plane under the scan's lowest
//! points keeps the body from sinking through it, and feet in shoes keep a sole's height above
//! the ground ([`super::footwear`]). A finished body that does not explain
//! the scan ([`super::agreement`]) is an error, not a result.

use super::agreement::{AgreementLimits, ScanAgreement};
use super::energy::Energies;
use super::error::FitError;
use super::floor_plane::{FloorOptions, FloorPlane};
use super::footwear::{feet_gap, Footwear, Ground};
use super::init::{initialise, InitOptions, InitReport};
use super::objective::{DataNormalisation, Objective, RobustScales, Weights};
use super::progress::{FitEvent, FitStage, Progress};
use super::scan::FitScan;
use super::skin_weight::{set_skin_weights_from_alignment, SkinWeightOptions};
use super::solver::{minimize, Problem, SolverOptions, StageReport, Workspace};
use super::variables::{FitState, FreeVariables};
use crate::geometry::TriMesh;
use crate::model::{BodyModel, PosedBody};
use std::borrow::Cow;
use std::ops::ControlFlow;

/// Settings of [`fit_single_frame`]; the defaults are the paper's BUFF weights.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SingleFrameOptions {
    /// Section 4.1's lambdas.
    pub weights: Weights,
    /// Robust scales (metres).
    pub scales: RobustScales,
    /// g's logistic (Fig. 3).
    pub skin_weight: SkinWeightOptions,
    /// The automatic initialisation.
    pub init: InitOptions,
    /// Scan points of the model-only stage.
    pub model_only_points: usize,
    /// Its solver limits.
    pub model_only_solver: SolverOptions,
    /// Scan points of the free-form stage's first part (0: none, go straight to every point).
    pub free_form_subsample: usize,
    /// Solver limits of that first part.
    pub free_form_subsample_solver: SolverOptions,
    /// Solver limits of the free-form stage on every point.
    pub free_form_solver: SolverOptions,
    /// Whether theta and the translation stay free in the free-form stage. Off by default: the
    /// model-only stage settles the pose with the wide E_fit scale; with T_Est free and the
    /// narrow one, weakly constrained parts (feet in shoes, limbs in loose sleeves) drift
    /// while T_Est compensates (measured in `docs/fitting.md`).
    pub free_form_pose: bool,
    /// How data terms are weighed against the coupling and prior.
    pub normalisation: DataNormalisation,
    /// The floor term's plane: this far (metres) below the scan's 0.1 % height quantile
    /// ([`floor_below_scan`]); `None`: no floor term.
    pub floor_margin: Option<f64>,
    /// What the feet wear ([`super::footwear`]): shoes keep them a sole's height above the
    /// ground. `Auto` decides from the first body near the scan (the
    /// initialisation's, or the given state's).
    pub footwear: Footwear,
    /// How [`fit_single_frame`] finds a floor under the scan to drop; `None`: keep every point.
    pub floor_detection: Option<FloorOptions>,
    /// What the finished body must meet ([`ScanAgreement`]), measured on about
    /// `acceptance_points` scan points.
    pub acceptance: AgreementLimits,
    /// Scan points of that check.
    pub acceptance_points: usize,
}

/// A floor plane `margin` below the scan's 0.1 % height quantile (its lowest points, whether
/// floor, shoes or bare feet, with stray outliers ignored): the posed body may not sink
/// below it (the floor term of [`Objective::floor`]).
pub fn floor_below_scan(scan: &FitScan, margin: f64) -> f64 {
    scan.height_quantile(0.001) - margin
}

impl Default for SingleFrameOptions {
    fn default() -> Self {
        Self {
            weights: Weights::default(),
            scales: RobustScales::default(),
            skin_weight: SkinWeightOptions::default(),
            init: InitOptions::default(),
            model_only_points: 20_000,
            model_only_solver: SolverOptions {
                max_iterations: 20,
                ..SolverOptions::default()
            },
            free_form_subsample: 30_000,
            free_form_subsample_solver: SolverOptions {
                max_iterations: 6,
                relative_tolerance: 1e-3,
                ..SolverOptions::default()
            },
            free_form_solver: SolverOptions {
                max_iterations: 8,
                relative_tolerance: 5e-4,
                ..SolverOptions::default()
            },
            free_form_pose: false,
            floor_margin: Some(0.01),
            footwear: Footwear::Auto,
            floor_detection: Some(FloorOptions::default()),
            acceptance: AgreementLimits::default(),
            acceptance_points: 20_000,
            normalisation: DataNormalisation::default(),
        }
    }
}

/// The result of a single-frame fit.
#[derive(Clone, Debug)]
pub struct SingleFrameFit {
    /// The estimate: T_Est (free-form template, rest pose), beta, theta, translation.
    pub state: FitState,
    /// The posed detailed body M(T_Est, theta) (model topology, internal frame).
    pub posed: Vec<glam::DVec3>,
    /// The model-only body (beta, theta, translation) that the free-form stage started from.
    pub model_only: FitState,
    /// Final energies per term (every scan point).
    pub energies: Energies,
    /// Fraction of cloth points inside the final body (E_outside's support).
    pub inside_fraction: f64,
    /// How well the body explains the scan.
    pub agreement: ScanAgreement,
    /// The floor dropped from the scan (by [`fit_single_frame`]), if one was found.
    pub floor: Option<FloorPlane>,
    /// What the feet were taken to wear (never `Auto`).
    pub footwear: Footwear,
    /// The gap (metres) between the scan around the feet and the body that decided `Auto`
    /// ([`feet_gap`]); `None` when the footwear was given or the feet were not seen.
    pub feet_gap: Option<f64>,
    /// What the initialisation found (`None` when started from a given state).
    pub init: Option<InitReport>,
    /// Every stage run, in order.
    pub stages: Vec<StageReport>,
}

/// Fits one scan (internal frame: metres, +Y up) from scratch with the automatic initialisation.
pub fn fit_single_frame(
    model: &BodyModel,
    scan: &FitScan,
    options: &SingleFrameOptions,
    progress: &mut dyn Progress,
) -> Result<SingleFrameFit, FitError> {
    let (scan, floor) = match options.floor_detection.and_then(|o| scan.without_floor(&o)) {
        Some((rest, floor)) => (Cow::Owned(rest), Some(floor)),
        None => (Cow::Borrowed(scan), None),
    };
    if let Some(f) = &floor {
        let note = format!(
            "floor: {} points on a plane {:.1} degrees from level dropped",
            f.points,
            f.normal.y.clamp(-1.0, 1.0).acos().to_degrees()
        );
        if progress.event(&FitEvent::Note(&note)) == ControlFlow::Break(()) {
            return Err(FitError::Cancelled);
        }
    }
    let mut ws = Workspace::new();
    let (state, report) = initialise(model, &scan, &options.init, &mut ws, progress)?;
    let stages = report.stages.clone();
    let mut fit = fit_from_state(model, &scan, state, options, &mut ws, progress)?;
    fit.init = Some(report);
    fit.floor = floor;
    fit.stages.splice(0..0, stages);
    Ok(fit)
}

/// `footwear` decided for the body of `state` on `scan` (`Auto` from [`feet_gap`]), with the
/// gap when it was measured.
pub fn decide_footwear(
    model: &BodyModel,
    scan: &FitScan,
    state: &FitState,
    footwear: Footwear,
) -> Result<(Footwear, Option<f64>), FitError> {
    if footwear != Footwear::Auto {
        return Ok((footwear, None));
    }
    let posed = PosedBody::new(model, state.template_ref(), &state.beta, &state.pose);
    let gap = feet_gap(model, &posed.vertices, scan.points())?;
    Ok((footwear.decide(gap), gap))
}

/// Fits one scan starting from `state` (model-only or free-form; e.g. the previous frame's),
/// reusing `ws` (its symbolic factorisations carry over between frames). The scan is used as
/// given (no floor detection); `Auto` footwear is decided from `state`'s body. Fails with
/// [`FitError::PoorFit`] when the finished body does not explain it.
pub fn fit_from_state(
    model: &BodyModel,
    scan: &FitScan,
    state: FitState,
    options: &SingleFrameOptions,
    ws: &mut Workspace,
    progress: &mut dyn Progress,
) -> Result<SingleFrameFit, FitError> {
    state.check(model)?;
    let (footwear, feet_gap) = decide_footwear(model, scan, &state, options.footwear)?;
    let ground = Ground::under(scan, options.floor_margin, footwear);
    let objective = Objective {
        weights: options.weights,
        scales: options.scales,
        floor: ground.floor,
        sole: ground.sole,
        normalisation: options.normalisation,
        ..Objective::default()
    };
    let mut stages = Vec::new();
    let mut scan = scan.clone();
    let weights_from = |scan: &mut FitScan, state: &FitState| -> Result<(), FitError> {
        let posed = PosedBody::new(model, state.template_ref(), &state.beta, &state.pose);
        let mesh = TriMesh::new(posed.vertices, model.data().triangles.clone())?;
        set_skin_weights_from_alignment(scan, &mesh, &options.skin_weight)
    };

    // Model-only stage with section 4.1's terms.
    let mut model_state = state.model_only();
    weights_from(&mut scan, &model_state)?;
    let sub = scan.subsample(options.model_only_points);
    let problem = Problem {
        model,
        scan: &sub,
        objective,
        free: FreeVariables::model_only(model),
        stage: FitStage::ModelOnly,
    };
    stages.push(minimize(
        &problem,
        &mut model_state,
        &options.model_only_solver,
        ws,
        progress,
    )?);

    // Free-form stage: g from the model-only body, T_Est from M(beta, 0) (or the given T_Est).
    weights_from(&mut scan, &model_state)?;
    let mut full = match &state.template {
        Some(t) => FitState {
            template: Some(t.clone()),
            ..model_state.clone()
        },
        None => model_state.with_free_form(model),
    };
    let free = if options.free_form_pose {
        FreeVariables::full(model)
    } else {
        FreeVariables::template_and_shape()
    };
    if options.free_form_subsample > 0 && options.free_form_subsample < scan.len() {
        let sub = scan.subsample(options.free_form_subsample);
        let problem = Problem {
            model,
            scan: &sub,
            objective,
            free,
            stage: FitStage::FreeForm,
        };
        stages.push(minimize(
            &problem,
            &mut full,
            &options.free_form_subsample_solver,
            ws,
            progress,
        )?);
    }
    let problem = Problem {
        model,
        scan: &scan,
        objective,
        free,
        stage: FitStage::FreeForm,
    };
    let last = minimize(&problem, &mut full, &options.free_form_solver, ws, progress)?;
    let energies = last.energies;
    stages.push(last);
    let cloth = scan.len() - scan.skin_count();
    let inside_fraction = if cloth > 0 {
        ws.data.inside_count as f64 / cloth as f64
    } else {
        0.0
    };
    let agreement = ScanAgreement::measure_subsample(
        ws.data.surface(),
        &ws.data.posed.vertices,
        &model.data().triangles,
        &scan,
        options.acceptance_points,
        options.acceptance.near,
        &options.acceptance.judged_joints(model),
    )?;
    agreement
        .check_named(
            &options.acceptance,
            "the fitted body",
            model.skeleton().names(),
        )
        .map_err(FitError::PoorFit)?;
    Ok(SingleFrameFit {
        agreement,
        floor: None,
        footwear,
        feet_gap,
        posed: ws.data.posed.vertices.clone(),
        state: full,
        model_only: model_state,
        energies,
        inside_fraction,
        init: None,
        stages,
    })
}
