//! Cloth alignment (section 4.2): every frame registered with the single-frame objective and
//! every scan point treated as skin (no cloth term), frames in sequence order, each starting from
//! the previous frame's result (the first from the automatic initialisation and a model-only
//! fit). The alignment's free-form template is `T_cloth^k`, already in the canonical pose (the
//! solver optimises the unposed template), and its pose is `theta_k`. Pose and template are
//! optimised in alternation (see [`alternate`]) so that every frame's template stays anchored to
//! the model's joints and the fusion scan is sharp.
//!
//! A frame whose start explains its scan much worse than the previous frame's start did (a
//! large pose change between sparse frames) also tries a pose-only start with the shape held
//! ([`Recovery`](super::Recovery)).
//!
//! Recovery from failure: a frame whose fit fails or does not explain its scan (median point
//! distance over [`AlignmentOptions::max_median_distance`](super::AlignmentOptions)) is fitted
//! again from the automatic initialisation; if that fails too it is skipped with a warning and
//! the next frame starts from the last good one, so one bad frame cannot poison the rest.

use super::error::PipelineError;
use super::input::InputFrame;
use super::options::{PipelineOptions, Recovery};
use super::progress::{EventSink, FitRelay, PipelineEvent, PipelineStage};
use crate::fit::footwear::{Ground, SHOE_SOLE};
use crate::fit::progress::Stopwatch;
use crate::fit::{
    decide_footwear, initialise, minimize, Energies, FitError, FitScan, FitStage, FitState,
    Footwear, FreeVariables, InitOptions, Objective, Problem, ScanAgreement, SolverOptions,
    Workspace,
};
use crate::geometry::SurfaceIndex;
use crate::model::shape::shaped_vertices;
use crate::model::{BodyModel, PosedBody};
use glam::DVec3;
use std::borrow::Cow;

/// How a frame's alignment was started.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AlignmentStart {
    /// From the automatic initialisation (the first frame).
    Initialised,
    /// From the previous aligned frame.
    Previous,
    /// From the previous aligned frame, whose model-only fit won over the automatic
    /// initialisation's ([`Restart`](super::Restart)).
    PreviousOverRestart,
    /// From the automatic initialisation's model-only fit, which won over the one from the
    /// previous frame ([`Restart`](super::Restart)).
    Restarted,
    /// From a pose-only fit from the previous frame's pose with its shape held ([`Recovery`]),
    /// which won over the other starts.
    Recovered,
    /// From the automatic initialisation after the start from the previous frame failed.
    Reinitialised,
}

impl AlignmentStart {
    /// A short name for reports.
    pub fn name(self) -> &'static str {
        match self {
            AlignmentStart::Initialised => "initialised",
            AlignmentStart::Previous => "previous",
            AlignmentStart::PreviousOverRestart => "previous (over a restart)",
            AlignmentStart::Restarted => "restarted",
            AlignmentStart::Recovered => "recovered",
            AlignmentStart::Reinitialised => "reinitialised",
        }
    }
}

/// How a frame's alignment started; the next frame's [`Recovery`] and
/// [`Restart`](super::Restart) read it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StartRecord {
    /// How it was started.
    pub kind: AlignmentStart,
    /// Energy of the model-only fit that started it (the alignment's objective on its
    /// subsample): what the next frame's start is compared with.
    pub energy: f64,
    /// Energy of the restart's model-only fit where one ran (won or lost), on the same
    /// subsample: what [`Restart::WhileItHelps`](super::Restart) reads.
    pub restart_energy: Option<f64>,
}

/// One frame's cloth alignment.
#[derive(Clone, Debug)]
pub struct FrameAlignment {
    /// `T_cloth^k` (the free-form template, canonical pose), beta, `theta_k`, translation.
    pub state: FitState,
    /// The posed alignment `M(T_cloth^k, theta_k)` (internal frame).
    pub posed: Vec<DVec3>,
    /// Final energies per term.
    pub energies: Energies,
    /// Median distance of the scan's points to the aligned surface (metres).
    pub median_distance: f64,
    /// How it was started, with the start's energy and the restart's.
    pub start: StartRecord,
    /// Solver iterations over all its steps.
    pub iterations: usize,
    /// Seconds it took.
    pub seconds: f64,
    /// What the feet were taken to wear (decided on the first initialised frame when `Auto`).
    pub footwear: Footwear,
    /// The gap (metres) between the scan and the feet that decided it ([`feet_gap`]), on the
    /// frame that decided.
    pub feet_gap: Option<f64>,
}

/// The name the alignment's solver steps report.
pub const ALIGNMENT_STEP: FitStage = FitStage::Custom("alignment");

/// Aligns every frame in order. Per frame: the alignment, or why the frame was skipped. Fails
/// only when cancelled.
pub fn align_sequence(
    model: &BodyModel,
    frames: &[InputFrame],
    options: &PipelineOptions,
    sink: &mut EventSink,
) -> Result<Vec<Result<FrameAlignment, String>>, PipelineError> {
    let mut ws = Workspace::new();
    let mut options = Cow::Borrowed(options);
    let mut out: Vec<Result<FrameAlignment, String>> = Vec::with_capacity(frames.len());
    let mut last: Option<usize> = None;
    for (k, frame) in frames.iter().enumerate() {
        if sink(PipelineEvent::FrameStarted {
            stage: PipelineStage::Alignment,
            frame: k,
            name: frame.stem.clone(),
        })
        .is_break()
        {
            return Err(PipelineError::Cancelled);
        }
        let mut relay = FitRelay::new(PipelineStage::Alignment, Some(k), sink);
        let previous = last.and_then(|i| out[i].as_ref().ok());
        let result = align_frame(model, frame, previous, &options, &mut ws, &mut relay);
        if relay.cancelled {
            return Err(PipelineError::Cancelled);
        }
        let flow = match &result {
            Ok(a) => {
                last = Some(k);
                if options.footwear == Footwear::Auto {
                    options.to_mut().footwear = a.footwear;
                    if relay.note(footwear_note(&frame.name, a)).is_break() {
                        return Err(PipelineError::Cancelled);
                    }
                }
                relay.send(PipelineEvent::FrameFinished {
                    stage: PipelineStage::Alignment,
                    frame: k,
                    energies: a.energies,
                    seconds: a.seconds,
                })
            }
            Err(why) => relay.warn(format!("{}: skipped: {why}", frame.name)),
        };
        if flow.is_break() {
            return Err(PipelineError::Cancelled);
        }
        out.push(result);
    }
    Ok(out)
}

/// What the sequence's first initialised frame decided about the feet, for the progress.
fn footwear_note(frame: &str, a: &FrameAlignment) -> String {
    let gap = a.feet_gap.map_or("feet not seen".to_string(), |g| {
        format!("scan {:.1} mm off the feet", g * 1e3)
    });
    match a.footwear {
        Footwear::Shoes => format!(
            "{frame}: shoes ({gap}): the feet keep {:.0} mm above the floor",
            SHOE_SOLE * 1e3
        ),
        _ => format!("{frame}: bare feet or socks ({gap})"),
    }
}

/// One frame: from `previous` (the last aligned frame) when given, re-initialised on failure,
/// or the reason it failed.
fn align_frame(
    model: &BodyModel,
    frame: &InputFrame,
    previous: Option<&FrameAlignment>,
    options: &PipelineOptions,
    ws: &mut Workspace,
    relay: &mut FitRelay,
) -> Result<FrameAlignment, String> {
    let clock = Stopwatch::start();
    let scan = FitScan::all_skin(&frame.points)
        .map_err(|e| e.to_string())?
        .with_ground(frame.ground);
    let mut first_failure = None;
    if let Some(prev) = previous {
        let plan = Rounds::after(&prev.state, options);
        let started = from_previous(model, &scan, prev, options, &plan.pull, ws, relay);
        let fitted = started.and_then(|start| {
            let mut fit = alternate(model, &scan, start.state, &plan, options, ws, relay)?;
            fit.iterations += start.iterations;
            Ok((fit, start.record))
        });
        match fitted {
            Ok((fit, start)) => {
                match accept(model, fit, start, &scan, ws.data.surface(), options) {
                    Ok(mut a) => {
                        a.seconds = clock.elapsed();
                        return Ok(a);
                    }
                    Err(why) => first_failure = Some(why),
                }
            }
            Err(FitError::Cancelled) => return Err("cancelled".into()),
            Err(e) => first_failure = Some(e.to_string()),
        }
        if relay.cancelled {
            return Err("cancelled".into());
        }
        let why = first_failure.as_deref().unwrap_or("");
        let _ = relay.warn(format!(
            "{}: the alignment from the previous frame failed ({why}); re-initialising",
            frame.name
        ));
    }
    let (fit, energy) = from_scratch(model, &scan, options, ws, relay).map_err(|e| match e {
        FitError::Cancelled => "cancelled".to_string(),
        e => match &first_failure {
            Some(f) => format!("{e} (and from the previous frame: {f})"),
            None => e.to_string(),
        },
    })?;
    let start = StartRecord {
        kind: if previous.is_some() {
            AlignmentStart::Reinitialised
        } else {
            AlignmentStart::Initialised
        },
        energy,
        restart_energy: None,
    };
    let mut a = accept(model, fit, start, &scan, ws.data.surface(), options)?;
    a.seconds = clock.elapsed();
    Ok(a)
}

/// A state after some solver steps, with the last step's energies and the iteration count,
/// and the footwear it was fitted with (and the gap that decided it).
struct Fitted {
    state: FitState,
    energies: Energies,
    iterations: usize,
    footwear: (Footwear, Option<f64>),
}

/// A frame's model-only start: the state, how it was found with its energy (the alignment's
/// objective on the model-only subsample) and the restart's, and the solver iterations it took.
struct Start {
    state: FitState,
    record: StartRecord,
    iterations: usize,
}

/// The start of a frame from the previous frame's alignment: a model-only fit (beta, theta,
/// translation; every point skin) from the previous pose, so that the whole pose change between
/// the frames is taken by the articulated model, which cannot absorb it; then the previous
/// template's cloth detail `T_cloth^{k-1} - M(beta^{k-1}, 0)` carried onto the new shape.
/// Starting the alternation from the previous template and pose directly lets the template
/// absorb the part of a large pose change that a few pose steps do not take (measured on the
/// synthetic sequences: root rotations off by 10 degrees or more, joints by 40 mm). With
/// [`AlignmentOptions::restart`](super::AlignmentOptions), when that fit does not explain
/// the scan well, the automatic initialisation's model-only fit competes with it and the lower
/// energy wins: a local fit from the previous pose misses limbs that moved far between sparse
/// frames. When the winner is still much worse than the previous frame's start, the
/// [`Recovery`] competes too. `pull` is the shape prior of a frame after the first.
fn from_previous(
    model: &BodyModel,
    scan: &FitScan,
    previous: &FrameAlignment,
    options: &PipelineOptions,
    pull: &ShapePull,
    ws: &mut Workspace,
    relay: &mut FitRelay,
) -> Result<Start, FitError> {
    let o = &options.alignment;
    let prev = &previous.state;
    let mut state = prev.model_only();
    let sub = scan.subsample(o.model_only_points);
    let problem = model_only_problem(model, &sub, scan, options, pull);
    let report = minimize(&problem, &mut state, &o.model_only_solver, ws, relay)?;
    let mut iterations = report.iterations.len();
    let mut energy = report.energies.total();
    let restart = o.restart.wanted(previous.start, energy, |limits| {
        let posed = PosedBody::new(model, state.template_ref(), &state.beta, &state.pose).vertices;
        Ok(ScanAgreement::measure_subsample(
            ws.data.surface(),
            &posed,
            &model.data().triangles,
            scan,
            o.check_points,
            limits.near,
            &[],
        )?
        .check(limits, "the body")
        .is_err())
    })?;
    let mut kind = AlignmentStart::Previous;
    let mut restart_energy = None;
    if restart {
        let init = InitOptions {
            crouch: false,
            ..o.restart_init(prev)
        };
        // A failed restart fails the start: that is what rejects a scan of no person (a
        // board, which the free-form template could still wrap). A scan of part of the body
        // fails with it (its model-only start from the previous frame explains it no better).
        let (mut fresh, init_iterations) = initialised(model, scan, &init, ws, relay)?;
        iterations += init_iterations;
        let report = minimize(&problem, &mut fresh, &o.model_only_solver, ws, relay)?;
        iterations += report.iterations.len();
        let fresh_energy = report.energies.total();
        restart_energy = Some(fresh_energy);
        if fresh_energy < energy {
            (state, energy) = (fresh, fresh_energy);
            kind = AlignmentStart::Restarted;
        } else {
            kind = AlignmentStart::PreviousOverRestart;
        }
    }
    if let Some(recovery) = o
        .recovery
        .filter(|r| energy > r.energy_ratio * previous.start.energy)
    {
        let (held, held_iterations, held_energy) =
            recovered(model, &problem, prev, &recovery, o, ws, relay)?;
        iterations += held_iterations;
        if held_energy < energy {
            (state, energy) = (held, held_energy);
            kind = AlignmentStart::Recovered;
        }
    }
    let template = match &prev.template {
        Some(t) => {
            let old = shaped_vertices(model, &prev.beta);
            let new = shaped_vertices(model, &state.beta);
            t.iter()
                .zip(old.iter().zip(&new))
                .map(|(t, (o, n))| *n + (*t - *o))
                .collect()
        }
        None => shaped_vertices(model, &state.beta),
    };
    state.template = Some(template);
    Ok(Start {
        state,
        record: StartRecord {
            kind,
            energy,
            restart_energy,
        },
        iterations,
    })
}

/// [`Recovery`]'s start: from `previous`'s pose, theta and translation alone with beta held at
/// `previous`'s (a shape left free explains a far pose change by a wrong shape), then
/// `problem`'s model-only fit. With its solver iterations and its energy on `problem`.
fn recovered(
    model: &BodyModel,
    problem: &Problem,
    previous: &FitState,
    recovery: &Recovery,
    options: &super::AlignmentOptions,
    ws: &mut Workspace,
    relay: &mut FitRelay,
) -> Result<(FitState, usize, f64), FitError> {
    let mut state = previous.model_only();
    let pose_only = Problem {
        free: FreeVariables::pose_only(model),
        ..*problem
    };
    let solver = SolverOptions {
        max_iterations: recovery.iterations,
        ..options.model_only_solver
    };
    let mut iterations = minimize(&pose_only, &mut state, &solver, ws, relay)?
        .iterations
        .len();
    let report = minimize(problem, &mut state, &options.model_only_solver, ws, relay)?;
    iterations += report.iterations.len();
    Ok((state, iterations, report.energies.total()))
}

/// The automatic initialisation, a model-only fit (beta, theta, translation), then
/// [`AlignmentOptions::first_rounds`](super::AlignmentOptions) alternating rounds from
/// `T_Est = M(beta, 0)`. With the model-only fit's energy ([`Start`]'s).
fn from_scratch(
    model: &BodyModel,
    scan: &FitScan,
    options: &PipelineOptions,
    ws: &mut Workspace,
    relay: &mut FitRelay,
) -> Result<(Fitted, f64), FitError> {
    let init = &options.alignment.init;
    let (mut state, mut iterations) = initialised(model, scan, init, ws, relay)?;
    let (footwear, feet_gap) = decide_footwear(model, scan, &state, options.footwear)?;
    let options = &options.with_footwear(footwear);
    let o = &options.alignment;
    let sub = scan.subsample(o.model_only_points);
    let plan = Rounds::first(options);
    let problem = model_only_problem(model, &sub, scan, options, &plan.pull);
    let report = minimize(&problem, &mut state, &o.model_only_solver, ws, relay)?;
    iterations += report.iterations.len();
    let energy = report.energies.total();
    let mut fit = alternate(
        model,
        scan,
        state.with_free_form(model),
        &plan,
        options,
        ws,
        relay,
    )?;
    fit.iterations += iterations;
    fit.footwear = (footwear, feet_gap);
    Ok((fit, energy))
}

/// The automatic initialisation on `scan`, with its solver iterations.
fn initialised(
    model: &BodyModel,
    scan: &FitScan,
    options: &InitOptions,
    ws: &mut Workspace,
    relay: &mut FitRelay,
) -> Result<(FitState, usize), FitError> {
    let (state, report) = initialise(model, scan, options, ws, relay)?;
    let iterations = report.stages.iter().map(|s| s.iterations.len()).sum();
    Ok((state, iterations))
}

/// The model-only step (beta, theta, translation) of the alignment's objective on `sub`, a
/// subsample of the frame's `scan`.
fn model_only_problem<'a>(
    model: &'a BodyModel,
    sub: &'a FitScan,
    scan: &FitScan,
    options: &PipelineOptions,
    pull: &'a ShapePull,
) -> Problem<'a> {
    Problem {
        model,
        scan: sub,
        objective: objective(options, options.ground_under(scan), pull),
        free: FreeVariables::model_only(model),
        stage: ALIGNMENT_STEP,
    }
}

/// The single-frame objective (every point skin here) with the pipeline's weights, on the
/// frame's `ground`, with the shape prior of `pull`.
fn objective<'a>(options: &PipelineOptions, ground: Ground, pull: &'a ShapePull) -> Objective<'a> {
    let mut weights = options.weights;
    weights.shape_prior = pull.weight;
    Objective {
        weights,
        scales: options.scales,
        anchor: options.anchor,
        floor: ground.floor,
        sole: ground.sole,
        shape_mean: pull.mean.as_deref(),
        ..Objective::default()
    }
}

/// How a frame's alternation goes: the first frame (or a re-initialisation) takes
/// [`AlignmentOptions::first_rounds`](super::AlignmentOptions) rounds with the objective's own
/// shape prior, a frame after it [`AlignmentOptions::rounds`](super::AlignmentOptions) with the
/// pull toward the previous frame's shape.
struct Rounds {
    count: usize,
    pull: ShapePull,
}

impl Rounds {
    /// The first frame's, or a re-initialised frame's.
    fn first(options: &PipelineOptions) -> Self {
        Self {
            count: options.alignment.first_rounds,
            pull: ShapePull::none(options),
        }
    }

    /// A frame's after `previous`.
    fn after(previous: &FitState, options: &PipelineOptions) -> Self {
        Self {
            count: options.alignment.rounds,
            pull: ShapePull::toward(&previous.beta, options),
        }
    }
}

/// The alignment's shape prior: the objective's own `l_0 |beta|^2`, plus in a frame after the
/// first [`AlignmentOptions::shape_inertia`](super::AlignmentOptions) `l_1 |beta - beta_prev|^2`.
/// Their sum is one prior `(l_0 + l_1) |beta - mean|^2` (up to a constant) with
/// `mean = l_1 beta_prev / (l_0 + l_1)`.
struct ShapePull {
    weight: f64,
    mean: Option<Vec<f64>>,
}

impl ShapePull {
    /// The objective's own prior alone (the first frame, a re-initialisation).
    fn none(options: &PipelineOptions) -> Self {
        Self {
            weight: options.weights.shape_prior,
            mean: None,
        }
    }

    /// The objective's prior and the pull toward `previous` (the previous frame's beta).
    fn toward(previous: &[f64], options: &PipelineOptions) -> Self {
        let (own, inertia) = (options.weights.shape_prior, options.alignment.shape_inertia);
        if inertia.is_nan() || inertia <= 0.0 {
            return Self::none(options);
        }
        let weight = own + inertia;
        Self {
            weight,
            mean: Some(previous.iter().map(|b| inertia * b / weight).collect()),
        }
    }
}

/// `plan`'s rounds (at least one) of two steps, under its shape prior: theta and translation
/// with the template fixed, then `T_Est` and beta with the pose fixed; every round but the last
/// on a subsample, the last on every point. Optimising both at once would let the template slide: the coupling (Eq. 5) sees only
/// edges, so a shift of `T_Est` that the pose undoes costs almost nothing in a near-rigid pose,
/// and templates that drift differently per frame would blur the fusion scan.
fn alternate(
    model: &BodyModel,
    scan: &FitScan,
    mut state: FitState,
    plan: &Rounds,
    options: &PipelineOptions,
    ws: &mut Workspace,
    relay: &mut FitRelay,
) -> Result<Fitted, FitError> {
    if state.template.is_none() {
        state = state.with_free_form(model);
    }
    let o = &options.alignment;
    let ground = options.ground_under(scan);
    let sub = (o.subsample > 0 && o.subsample < scan.len()).then(|| scan.subsample(o.subsample));
    let pose = FreeVariables::pose_only(model);
    let mut iterations = 0;
    let mut energies = Energies::default();
    let rounds = plan.count.max(1);
    for round in 0..rounds {
        let last = round + 1 == rounds;
        let points = match (&sub, last) {
            (Some(s), false) => s,
            _ => scan,
        };
        let steps: Vec<(FreeVariables, &SolverOptions)> = if o.alternate {
            vec![
                (pose, &o.pose_solver),
                (FreeVariables::fusion(), &o.template_solver),
            ]
        } else {
            vec![(FreeVariables::full(model), &o.template_solver)]
        };
        for (free, solver) in steps {
            let problem = Problem {
                model,
                scan: points,
                objective: objective(options, ground, &plan.pull),
                free,
                stage: ALIGNMENT_STEP,
            };
            let report = minimize(&problem, &mut state, solver, ws, relay)?;
            iterations += report.iterations.len();
            energies = report.energies;
        }
    }
    Ok(Fitted {
        state,
        energies,
        iterations,
        footwear: (options.footwear, None),
    })
}

/// Checks that the aligned surface explains the scan (`body`: the last data pass's surface,
/// queried when it is this body) and packages the result with how it started.
fn accept(
    model: &BodyModel,
    fit: Fitted,
    start: StartRecord,
    scan: &FitScan,
    body: Option<&SurfaceIndex>,
    options: &PipelineOptions,
) -> Result<FrameAlignment, String> {
    let Fitted {
        state,
        energies,
        iterations,
        footwear: (footwear, feet_gap),
    } = fit;
    let posed = PosedBody::new(model, state.template_ref(), &state.beta, &state.pose).vertices;
    let check = options.alignment.check_points;
    let triangles = &model.data().triangles;
    let median = ScanAgreement::measure_subsample(body, &posed, triangles, scan, check, 0.03, &[])
        .map_err(|e| e.to_string())?
        .median_distance;
    if !(median <= options.alignment.max_median_distance) {
        return Err(format!(
            "the alignment does not explain the scan: median point distance {:.1} mm (limit {:.0} mm)",
            median * 1e3,
            options.alignment.max_median_distance * 1e3
        ));
    }
    let state = match state.template {
        Some(_) => state,
        None => state.with_free_form(model),
    };
    Ok(FrameAlignment {
        state,
        posed,
        energies,
        median_distance: median,
        start,
        iterations,
        seconds: 0.0,
        footwear,
        feet_gap,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `(l_0 + l_1) |beta - mean|^2` differs from `l_0 |beta|^2 + l_1 |beta - beta_prev|^2` by
    /// a constant, so both have the same minimiser and gradient.
    #[test]
    fn shape_pull_is_the_sum_of_both_priors() {
        let mut options = PipelineOptions::default();
        options.weights.shape_prior = 0.2;
        options.alignment.shape_inertia = 1.5;
        let previous = [0.4, -1.0, 2.0];
        let pull = ShapePull::toward(&previous, &options);
        let combined = |b: &[f64]| {
            let mean = pull.mean.as_deref().unwrap();
            pull.weight
                * b.iter()
                    .zip(mean)
                    .map(|(b, m)| (b - m).powi(2))
                    .sum::<f64>()
        };
        let separate = |b: &[f64]| {
            let own: f64 = b.iter().map(|b| b * b).sum();
            let inertia: f64 = b.iter().zip(&previous).map(|(b, p)| (b - p).powi(2)).sum();
            0.2 * own + 1.5 * inertia
        };
        let gap = |b: &[f64]| separate(b) - combined(b);
        assert!((gap(&[0.0, 0.0, 0.0]) - gap(&[1.0, 3.0, -2.0])).abs() < 1e-12);
        assert!(gap(&[0.0, 0.0, 0.0]) > 0.0);
        // Without inertia the objective's own prior is left as it is.
        options.alignment.shape_inertia = 0.0;
        let own = ShapePull::toward(&previous, &options);
        assert_eq!((own.weight, own.mean), (0.2, None));
    }
}
