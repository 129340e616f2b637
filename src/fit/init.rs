//! Automatic initialisation of a first frame, with no landmarks and no manual input.
//!
//! The scan must already be in the internal frame (metres, +Y up: `io::convention` maps a file's
//! units and up axis). Then: the floor and the height are read off the scan's vertical extent,
//! the height sets beta along the model's height direction, several facing directions (yaw about
//! +Y) are each tried with a short model-only fit on a small subsample, the lowest energy wins,
//! a crouching body at that facing competes (a deep squat), and a longer model-only fit (beta,
//! theta, translation) refines the coarse pose. Both fits use a two-way data term, scan-to-model (every point as skin) and model-to-scan (every third model
//! vertex to its nearest scan point), with wide robust scales; the pose prior keeps the pose
//! plausible. On a scan labelled skin and cloth a second coarse-pose fit also keeps the body
//! inside the cloth (E_outside, Eq. 4), so that a wide skirt does not draw the legs into it, and
//! the lower end under that objective wins. A result that does not explain the scan is an error
//! naming the reason.

use super::agreement::{AgreementLimits, ScanAgreement};
use super::error::FitError;
use super::objective::{DataNormalisation, Objective, RobustScales, Weights};
use super::progress::{FitEvent, FitStage, Progress};
use super::scan::{quantile, FitScan, PointLabel};
use super::solver::{minimize, Problem, SolverOptions, StageReport, Workspace};
use super::variables::{FitState, FreeVariables};
use crate::io::convention::PLAUSIBLE_HEIGHT_M;
use crate::model::rotation::{axis_angle, rodrigues};
use crate::model::shape::shaped_vertices;
use crate::model::skinning::posed_vertices;
use crate::model::BodyModel;
use glam::DVec3;
use std::ops::ControlFlow;

/// Settings of [`initialise`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InitOptions {
    /// Facing directions tried, evenly spaced in yaw.
    pub yaw_hypotheses: usize,
    /// Yaw of the first hypothesis (radians about +Y; 0 faces +Z): a known facing, e.g. the
    /// previous frame's ([`facing_yaw`]), tried alone with `yaw_hypotheses = 1`.
    pub yaw_offset: f64,
    /// Scan points for each hypothesis' short fit.
    pub hypothesis_points: usize,
    /// Iterations of each hypothesis' short fit.
    pub hypothesis_iterations: usize,
    /// Scan points for the coarse-pose fit.
    pub coarse_points: usize,
    /// Iterations of the coarse-pose fit with the two-way term (limbs into place).
    pub two_way_iterations: usize,
    /// Most iterations of the coarse-pose fit's second part, scan-to-model only (point-to-plane
    /// converges much faster than the point-to-point model-to-scan term).
    pub coarse_iterations: usize,
    /// Weights of the two-way objective (skin = scan-to-model, model_to_scan, prior).
    pub weights: Weights,
    /// Its robust scales (metres).
    pub scales: RobustScales,
    /// Fewest usable scan points.
    pub min_points: usize,
    /// What the coarse fit's body must meet to be accepted. Its joints are not judged by
    /// default (`min_joint_coverage` 0): a coarse arm a little off its place is the later fits'
    /// to mend, and the sequence's first alignment starts from it.
    pub acceptance: AgreementLimits,
    /// When the lowest facing's body, after the arm stances, leaves a joint's skin under half
    /// covered, the facings whose short-fit energy is within this factor of the lowest try the
    /// arm stances too (unless the crouch won), and the lowest of their ends that covers every
    /// joint replaces it; 1 never tries them. Over 160 swept frames a facing backwards won the
    /// short fits by 1.02-1.36 where it won, the right one by 1.4-20. The sequence pipeline's
    /// alignment keeps 1 ([`crate::pipeline::AlignmentOptions`]).
    pub rival_ratio: f64,
    /// Also try a crouching body (the `crouch` preset) at the facing the standing hypotheses
    /// chose, its shape held in the short fit (freed, it explains a squat by a wrong body): a
    /// deep-squat scan is otherwise taken for a short person bent over. A sequence's first frame
    /// tries it; its restarts, which start from the previous frame's facing, do not.
    pub crouch: bool,
    /// Weight (through g, Eq. 3) of labelled cloth points in the initialisation's all-skin
    /// fits, in [0, 1]: wide cloth such as a skirt otherwise drags the legs apart or into a
    /// squat. Scans without skin points (all cloth) weigh every point fully.
    pub cloth_weight: f64,
    /// lambda_outside (Eq. 4) of the second coarse-pose fit on a scan with both skin and cloth
    /// points: labelled cloth points inside the body cost quadratically there, while they still
    /// draw the body as in the short fits (E_fit at `cloth_weight` times the skin weight, the
    /// skin's scale). The all-skin fit alone put a wide skirt's legs into the skirt on 4 to 7
    /// of 10 frames of 150k points; this one alone lost a deep squat whose limbs had to pass the
    /// cloth's points. 0: the all-skin fit only.
    pub outside_weight: f64,
}

impl Default for InitOptions {
    fn default() -> Self {
        Self {
            yaw_hypotheses: 4,
            yaw_offset: 0.0,
            hypothesis_points: 1500,
            hypothesis_iterations: 6,
            coarse_points: 5000,
            two_way_iterations: 6,
            coarse_iterations: 30,
            weights: Weights {
                skin: 100.0,
                outside: 0.0,
                fit: 0.0,
                coupling: 0.0,
                prior: 1.0,
                shape_prior: 0.1,
                shape_bound: 0.0,
                model_to_scan: 0.0,
                floor: 0.0,
                foot_flat: 0.0,
            },
            scales: RobustScales {
                skin: 0.05,
                fit: 0.05,
                fit_free_form: 0.05,
                model_to_scan: 0.05,
            },
            min_points: 300,
            acceptance: AgreementLimits {
                min_joint_coverage: 0.0,
                ..AgreementLimits::default()
            },
            rival_ratio: 1.5,
            crouch: true,
            cloth_weight: 0.1,
            outside_weight: 100.0,
        }
    }
}

/// What the initialisation found.
#[derive(Clone, Debug, PartialEq)]
pub struct InitReport {
    /// The scan's floor height (metres, its 0.5 % height quantile).
    pub floor: f64,
    /// The scan's apparent height (metres).
    pub height: f64,
    /// Each hypothesis' yaw (radians) and energy after its short fit.
    pub hypotheses: Vec<(f64, f64)>,
    /// The crouch hypothesis' energy after its short fit ([`InitOptions::crouch`]), at the
    /// chosen yaw.
    pub crouch_energy: Option<f64>,
    /// The chosen yaw.
    pub yaw: f64,
    /// True when the crouch hypothesis won.
    pub crouched: bool,
    /// How well the coarse fit's body explains the scan (on the coarse subsample).
    pub agreement: Option<ScanAgreement>,
    /// The stages run (hypotheses, then the coarse fits).
    pub stages: Vec<StageReport>,
    /// On a labelled scan, both coarse fits' ends under the labelled objective (the lower won).
    pub coarse_energies: Option<CoarseEnergies>,
}

/// The two coarse fits' final energies, both under the labelled objective of
/// [`InitOptions::outside_weight`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CoarseEnergies {
    /// The fit under that objective.
    pub labelled: f64,
    /// The all-skin fit's end, judged by it.
    pub all_skin: f64,
}

/// `objective` without its model-to-scan term (the coarse fit's second, one-way part).
fn one_way(objective: Objective) -> Objective {
    let mut one_way = objective;
    one_way.weights.model_to_scan = 0.0;
    one_way
}

/// beta along the model's height direction (minimal norm) giving rest height `height`.
fn beta_for_height(model: &BodyModel, height: f64) -> Vec<f64> {
    let k = model.n_shape();
    let rest = shaped_vertices(model, &[]);
    let (top, bottom) = extreme_vertices(&rest);
    let h0 = rest[top].y - rest[bottom].y;
    let (dt, db) = (model.shape_dirs_of(top), model.shape_dirs_of(bottom));
    let grad: Vec<f64> = (0..k)
        .map(|j| dt[k + j] as f64 - db[k + j] as f64)
        .collect();
    let g2: f64 = grad.iter().map(|g| g * g).sum();
    let mut beta = vec![0.0; k];
    if g2 > 0.0 {
        let s = (height - h0) / g2;
        for (b, g) in beta.iter_mut().zip(&grad) {
            *b = (s * g).clamp(-2.5, 2.5);
        }
    }
    beta
}

fn extreme_vertices(v: &[DVec3]) -> (usize, usize) {
    let mut top = 0;
    let mut bottom = 0;
    for (i, p) in v.iter().enumerate() {
        if p.y > v[top].y {
            top = i;
        }
        if p.y < v[bottom].y {
            bottom = i;
        }
    }
    (top, bottom)
}

/// The facing of `state`: the yaw about +Y (radians, 0 facing +Z) of its root rotation, as
/// [`InitOptions::yaw_offset`] takes it.
pub fn facing_yaw(state: &FitState) -> f64 {
    let forward = rodrigues(state.pose.rotations[0]) * DVec3::Z;
    forward.x.atan2(forward.z)
}

/// A rest-pose state with shape `beta`, turned by `yaw` about +Y (about the root joint), standing
/// on `floor` with its horizontal centre at `centre`.
fn placed_state(model: &BodyModel, beta: &[f64], yaw: f64, floor: f64, centre: DVec3) -> FitState {
    let mut state = FitState::rest(model);
    state.beta.copy_from_slice(beta);
    state.pose.rotations[0] = DVec3::new(0.0, yaw, 0.0);
    let rest = shaped_vertices(model, beta);
    let root = crate::model::shape::joints(model, beta)[0];
    let rot = glam::DMat3::from_rotation_y(yaw);
    let (_, bottom) = extreme_vertices(&rest);
    let mean = rest.iter().copied().sum::<DVec3>() / rest.len() as f64;
    let turned_mean = rot * (mean - root) + root;
    state.pose.translation = DVec3::new(
        centre.x - turned_mean.x,
        floor - rest[bottom].y,
        centre.z - turned_mean.z,
    );
    state
}

/// The `crouch` preset at `yaw`, with the shape whose crouch is `height` tall, standing on
/// `floor` with its horizontal centre at `centre`; `None` when the model lacks the joints.
fn crouched_state(
    model: &BodyModel,
    height: f64,
    yaw: f64,
    floor: f64,
    centre: DVec3,
) -> Option<FitState> {
    let crouch = crate::model::presets::preset_pose(model, "crouch")?;
    let vertical_extent = |v: &[DVec3]| {
        let (top, bottom) = extreme_vertices(v);
        v[top].y - v[bottom].y
    };
    let mean_shape = vec![0.0; model.n_shape()];
    let ratio = vertical_extent(&posed_vertices(model, &mean_shape, &crouch))
        / vertical_extent(&shaped_vertices(model, &mean_shape));
    let beta = beta_for_height(model, height / ratio.max(0.1));
    let mut state = FitState::rest(model);
    state.beta.copy_from_slice(&beta);
    state.pose.rotations = crouch.rotations.clone();
    state.pose.rotations[0] =
        axis_angle(glam::DMat3::from_rotation_y(yaw) * rodrigues(crouch.rotations[0]));
    // Placed by its posed vertices: the lowest on the floor, the mean over `centre`.
    let v = posed_vertices(model, &beta, &state.pose);
    let (_, bottom) = extreme_vertices(&v);
    let mean = v.iter().copied().sum::<DVec3>() / v.len() as f64;
    state.pose.translation = DVec3::new(centre.x - mean.x, floor - v[bottom].y, centre.z - mean.z);
    Some(state)
}

/// Whether the model-only body of `state` leaves no joint's skin under half covered by `scan`
/// (the default [`AgreementLimits::min_joint_coverage`], [`ScanAgreement::worst_joint`]).
fn joints_covered(
    model: &BodyModel,
    state: &FitState,
    scan: &FitScan,
    joints: &[usize],
) -> Result<bool, FitError> {
    let body = posed_vertices(model, &state.beta, &state.pose);
    let limits = AgreementLimits::default();
    let agreement = ScanAgreement::measure_with(
        None,
        &body,
        &model.data().triangles,
        scan.points(),
        limits.near,
        joints,
    )?;
    Ok(agreement
        .worst_joint
        .is_none_or(|w| w.coverage >= limits.min_joint_coverage))
}

/// Sorts the hypotheses lowest energy first (ties keep their order) and returns the first's yaw.
fn lowest_first(hypotheses: &mut [(f64, FitState, f64, bool)]) -> f64 {
    hypotheses.sort_by(|a, b| a.0.total_cmp(&b.0));
    hypotheses[0].2
}

/// An arm stance tried by the initialisation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum ArmStance {
    /// Straight out sideways (the T-pose's arm).
    Horizontal,
    /// Raised 75 degrees above horizontal, in the frontal plane.
    Raised,
}

/// `state` with one arm's shoulder and elbow set to `stance` (the rest of the pose kept).
fn with_arm(
    model: &BodyModel,
    state: &FitState,
    side: &str,
    stance: ArmStance,
) -> Option<FitState> {
    let sk = model.skeleton();
    let shoulder = sk.index_of(&format!("{side}_shoulder"))?;
    let elbow = sk.index_of(&format!("{side}_elbow"))?;
    let t = crate::model::presets::preset_pose(model, "t-pose")?;
    let mut out = state.clone();
    let mut w = t.rotations[shoulder];
    if stance == ArmStance::Raised {
        // The left arm points along +X: raising it turns it about +Z; the right one about -Z.
        let sign = if side == "left" { 1.0 } else { -1.0 };
        w = axis_angle(rodrigues(DVec3::Z * (sign * 75f64.to_radians())) * rodrigues(w));
    }
    out.pose.rotations[shoulder] = w;
    out.pose.rotations[elbow] = t.rotations[elbow];
    Some(out)
}

/// Finds a first body for `scan` (internal frame) by itself: shape from the height, facing by
/// hypotheses, coarse pose by a two-way model-only fit. Fails with a reason when the scan is
/// unusable or nothing explains it.
pub fn initialise(
    model: &BodyModel,
    scan: &FitScan,
    options: &InitOptions,
    ws: &mut Workspace,
    progress: &mut dyn Progress,
) -> Result<(FitState, InitReport), FitError> {
    if scan.len() < options.min_points {
        return Err(FitError::TooFewPoints {
            got: scan.len(),
            need: options.min_points,
        });
    }
    let mut ys: Vec<f64> = scan.points().iter().map(|p| p.y).collect();
    let floor = quantile(&mut ys, 0.005);
    let top = quantile(&mut ys, 0.995);
    let height = top - floor;
    let (lo, hi) = PLAUSIBLE_HEIGHT_M;
    if !(lo..=hi).contains(&height) {
        return Err(FitError::Implausible(format!(
            "height {height:.2} m (a person in metres, +Y up, is {lo}-{hi} m; check the units and up axis)"
        )));
    }
    let mut xs: Vec<f64> = scan.points().iter().map(|p| p.x).collect();
    let mut zs: Vec<f64> = scan.points().iter().map(|p| p.z).collect();
    let centre = DVec3::new(quantile(&mut xs, 0.5), 0.0, quantile(&mut zs, 0.5));
    let beta = beta_for_height(model, height);

    let objective = Objective {
        weights: options.weights,
        scales: options.scales,
        normalisation: DataNormalisation::ModelVertices,
        ..Objective::default()
    };
    let free = FreeVariables::model_only(model);
    // Every point as skin (the short fits need no segmentation); labelled cloth points weigh
    // `cloth_weight` through g so that wide cloth (a skirt) does not inflate the legs.
    let prepare = |count: usize| -> Result<FitScan, FitError> {
        let sub = scan.subsample(count);
        let mut all = FitScan::all_skin(sub.points())?;
        if sub.skin_count() > 0 && sub.skin_count() < sub.len() {
            let g = sub
                .labels()
                .iter()
                .map(|&l| match l {
                    PointLabel::Skin => 1.0,
                    PointLabel::Cloth => options.cloth_weight,
                })
                .collect();
            all.set_skin_weights(g)?;
        }
        Ok(all)
    };
    let small = prepare(options.hypothesis_points)?;
    let mut report = InitReport {
        floor,
        height,
        hypotheses: Vec::new(),
        crouch_energy: None,
        yaw: 0.0,
        crouched: false,
        agreement: None,
        stages: Vec::new(),
        coarse_energies: None,
    };
    // Every hypothesis (facing, crouch, arm stance) gets the same short fit on `small`.
    let short_fit = |free| Problem {
        model,
        scan: &small,
        objective,
        free,
        stage: FitStage::Orientation,
    };
    let short = SolverOptions {
        max_iterations: options.hypothesis_iterations,
        ..SolverOptions::default()
    };
    // Each hypothesis: its energy after the short fit, its state, its yaw, whether crouched.
    let mut hypotheses: Vec<(f64, FitState, f64, bool)> = Vec::new();
    let n_hyp = options.yaw_hypotheses.max(1);
    for h in 0..n_hyp {
        let yaw = options.yaw_offset + std::f64::consts::TAU * h as f64 / n_hyp as f64;
        let mut state = placed_state(model, &beta, yaw, floor, centre);
        let stage = minimize(&short_fit(free), &mut state, &short, ws, progress)?;
        let e = stage.energies.total();
        report.hypotheses.push((yaw, e));
        report.stages.push(stage);
        hypotheses.push((e, state, yaw, false));
    }
    let standing_yaw = lowest_first(&mut hypotheses);
    if options.crouch {
        // At the standing hypotheses' facing (the torso and head tell it in a crouch too), with
        // the shape held. When it wins it goes on alone.
        if let Some(mut state) = crouched_state(model, height, standing_yaw, floor, centre) {
            let held = short_fit(FreeVariables::pose_only(model));
            let stage = minimize(&held, &mut state, &short, ws, progress)?;
            let e = stage.energies.total();
            report.crouch_energy = Some(e);
            report.stages.push(stage);
            if e < hypotheses[0].0 {
                hypotheses = vec![(e, state, standing_yaw, true)];
            }
        }
    }
    // Arm hypotheses: a raised or horizontal arm far from the rest pose's is out of the robust
    // terms' reach, so each arm also tries the T and the raised stance.
    let arm_stances = |energy: f64,
                       mut state: FitState,
                       ws: &mut Workspace,
                       progress: &mut dyn Progress,
                       report: &mut InitReport|
     -> Result<(f64, FitState), FitError> {
        let mut best_energy = energy;
        for side in ["left", "right"] {
            for stance in [ArmStance::Horizontal, ArmStance::Raised] {
                let Some(mut trial) = with_arm(model, &state, side, stance) else {
                    continue;
                };
                let stage = minimize(&short_fit(free), &mut trial, &short, ws, progress)?;
                let e = stage.energies.total();
                report.stages.push(stage);
                if e < best_energy {
                    best_energy = e;
                    state = trial;
                }
            }
        }
        Ok((best_energy, state))
    };
    let mut hypotheses = hypotheses.into_iter();
    let (lowest, first, yaw, crouched) = hypotheses.next().expect("at least one hypothesis");
    (report.yaw, report.crouched) = (yaw, crouched);
    let (_, mut state) = arm_stances(lowest, first, ws, progress, &mut report)?;
    // A body facing backwards, its feet pointing back out of the scan, can win the short fits
    // while the right facing's arms are out of place. When the winner leaves a joint's skin
    // uncovered, the facings near it try the arm stances too, and the lowest of their ends that
    // covers every joint replaces it.
    let joints = if options.rival_ratio > 1.0 {
        model.data().skin.dominant_joints()
    } else {
        Vec::new()
    };
    if !joints.is_empty() && !joints_covered(model, &state, &small, &joints)? {
        let mut replacement: Option<(f64, FitState, f64)> = None;
        for (energy, rival, yaw, _) in hypotheses.filter(|h| h.0 <= options.rival_ratio * lowest) {
            let (e, rival) = arm_stances(energy, rival, ws, progress, &mut report)?;
            if replacement.as_ref().is_none_or(|r| e < r.0)
                && joints_covered(model, &rival, &small, &joints)?
            {
                replacement = Some((e, rival, yaw));
            }
        }
        if let Some((_, rival, yaw)) = replacement {
            (report.yaw, report.crouched, state) = (yaw, false, rival);
        }
    }
    let note = format!(
        "facing: yaw {:.0} degrees{} chosen among {} hypotheses",
        report.yaw.to_degrees(),
        if report.crouched { ", crouching," } else { "" },
        n_hyp + usize::from(report.crouch_energy.is_some())
    );
    if progress.event(&FitEvent::Note(&note)) == ControlFlow::Break(()) {
        return Err(FitError::Cancelled);
    }

    // On a labelled scan the all-skin coarse fit runs too, and the end that is lower under the
    // labelled objective wins: E_outside keeps a skirt's legs out of it, but it also holds a
    // limb that must pass the cloth's points to reach its place (a deep squat).
    let coarse_problem_on = |scan, objective| Problem {
        model,
        scan,
        objective,
        free,
        stage: FitStage::CoarsePose,
    };
    let all_skin = prepare(options.coarse_points)?;
    let Some((labelled, labelled_objective)) = coarse_problem(scan, objective, options) else {
        let problem = coarse_problem_on(&all_skin, objective);
        coarse_fit(problem, options, &mut state, ws, progress, &mut report)?;
        return accept_coarse(model, state, report, &all_skin, options, ws);
    };
    let mut skin_state = state.clone();
    let problem = coarse_problem_on(&all_skin, objective);
    coarse_fit(problem, options, &mut skin_state, ws, progress, &mut report)?;
    let problem = coarse_problem_on(&labelled, labelled_objective);
    let labelled_end = coarse_fit(problem, options, &mut state, ws, progress, &mut report)?;
    let judge = coarse_problem_on(&labelled, one_way(labelled_objective));
    let evaluate = SolverOptions {
        max_iterations: 0,
        ..SolverOptions::default()
    };
    let mut judged = skin_state.clone();
    let skin_judged = minimize(&judge, &mut judged, &evaluate, ws, progress)?
        .energies
        .total();
    report.coarse_energies = Some(CoarseEnergies {
        labelled: labelled_end,
        all_skin: skin_judged,
    });
    if skin_judged < labelled_end {
        state = skin_state;
    } else {
        // The workspace holds the judged body's surface: the winner's again for the check.
        minimize(&judge, &mut state.clone(), &evaluate, ws, progress)?;
    }
    accept_coarse(model, state, report, &labelled, options, ws)
}

/// `state` as the initialisation's result if its body, the one the workspace last evaluated,
/// explains `coarse` (the coarse fit's points) within the acceptance limits.
fn accept_coarse(
    model: &BodyModel,
    state: FitState,
    mut report: InitReport,
    coarse: &FitScan,
    options: &InitOptions,
    ws: &Workspace,
) -> Result<(FitState, InitReport), FitError> {
    // Does the body explain the scan, and does the scan cover the body?
    let agreement = ScanAgreement::measure_with(
        ws.data.surface(),
        &ws.data.posed.vertices,
        &model.data().triangles,
        coarse.points(),
        options.acceptance.near,
        &options.acceptance.judged_joints(model),
    )?;
    report.agreement = Some(agreement);
    agreement
        .check_named(
            &options.acceptance,
            "the best body",
            model.skeleton().names(),
        )
        .map_err(FitError::InitialisationFailed)?;
    Ok((state, report))
}

/// The coarse-pose fit of `problem` from `state`: the two-way iterations, then the
/// scan-to-model ones; its stages go into `report`. The last stage's final energy.
fn coarse_fit(
    problem: Problem,
    options: &InitOptions,
    state: &mut FitState,
    ws: &mut Workspace,
    progress: &mut dyn Progress,
    report: &mut InitReport,
) -> Result<f64, FitError> {
    let solver = SolverOptions {
        max_iterations: options.two_way_iterations,
        ..SolverOptions::default()
    };
    report
        .stages
        .push(minimize(&problem, state, &solver, ws, progress)?);
    let problem = Problem {
        objective: one_way(problem.objective),
        ..problem
    };
    let solver = SolverOptions {
        max_iterations: options.coarse_iterations,
        ..SolverOptions::default()
    };
    let stage = minimize(&problem, state, &solver, ws, progress)?;
    let energy = stage.energies.total();
    report.stages.push(stage);
    Ok(energy)
}

/// The coarse-pose fit's labelled problem, on a scan with both skin and cloth points (and
/// [`InitOptions::outside_weight`] on): the labelled subsample with the short fits' terms
/// rewritten in the single-frame objective's form. Skin points as before (with the scan's own
/// weights g, Eq. 3, where it carries them), cloth points drawn by E_fit with the weight and
/// scale they had as skin and kept outside by E_outside. `None` otherwise.
fn coarse_problem<'a>(
    scan: &FitScan,
    objective: Objective<'a>,
    options: &InitOptions,
) -> Option<(FitScan, Objective<'a>)> {
    let sub = scan.subsample(options.coarse_points);
    let labelled = sub.skin_count() > 0 && sub.skin_count() < sub.len();
    if !(labelled && options.outside_weight > 0.0) {
        return None;
    }
    let mut labelled_objective = objective;
    let weights = &mut labelled_objective.weights;
    weights.outside = options.outside_weight;
    weights.fit = weights.skin * options.cloth_weight;
    labelled_objective.scales.fit = objective.scales.skin;
    Some((sub, labelled_objective))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::default_model::default_model;

    /// The coarse-pose fit's labelled problem for `labels` under `options`: how many of its
    /// points are skin, and its objective.
    fn coarse_of(
        labels: &[PointLabel],
        options: &InitOptions,
    ) -> Option<(usize, Objective<'static>)> {
        let points: Vec<DVec3> = (0..labels.len())
            .map(|i| DVec3::new(i as f64 * 0.01, (i % 7) as f64 * 0.1, 0.0))
            .collect();
        let scan = FitScan::new(&points, Some(labels)).unwrap();
        let objective = Objective {
            weights: options.weights,
            scales: options.scales,
            ..Objective::default()
        };
        let (fitted, objective) = coarse_problem(&scan, objective, options)?;
        assert!(fitted.len() <= options.coarse_points);
        Some((fitted.skin_count(), objective))
    }

    #[test]
    fn the_labelled_coarse_fit_keeps_cloth_outside_and_draws_it_as_before() {
        let options = InitOptions {
            coarse_points: 40,
            ..InitOptions::default()
        };
        let mixed: Vec<PointLabel> = (0..100)
            .map(|i| {
                if i % 3 == 0 {
                    PointLabel::Skin
                } else {
                    PointLabel::Cloth
                }
            })
            .collect();
        let (skin, o) = coarse_of(&mixed, &options).expect("a labelled scan");
        assert!(skin > 0 && skin < 40, "the labels are kept: {skin} skin");
        assert_eq!(o.weights.outside, options.outside_weight);
        assert_eq!(o.weights.fit, options.weights.skin * options.cloth_weight);
        assert_eq!(o.scales.fit, options.scales.skin);
        assert_eq!(o.weights.skin, options.weights.skin);

        // All cloth, or the term off: only the all-skin coarse fit.
        let off = InitOptions {
            outside_weight: 0.0,
            ..options
        };
        assert!(coarse_of(&[PointLabel::Cloth; 100], &options).is_none());
        assert!(coarse_of(&mixed, &off).is_none());
    }

    #[test]
    fn facing_yaw_reads_the_root_rotation_back() {
        let model = default_model();
        for yaw in [0.0, 0.7, -2.0, 3.0] {
            let state = placed_state(model, &vec![0.0; model.n_shape()], yaw, 0.0, DVec3::ZERO);
            assert!((facing_yaw(&state) - yaw).abs() < 1e-12, "{yaw}");
        }
        // A lean forward does not change the facing.
        let mut state = FitState::rest(model);
        state.pose.rotations[0] = DVec3::new(0.3, 0.0, 0.0);
        assert!(facing_yaw(&state).abs() < 1e-12);
    }
}
