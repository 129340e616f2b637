//! The iteration: Powell's dogleg trust region (the paper's "dogleg", section 4.1) on the
//! Gauss-Newton model of the whole objective, over all free unknowns at once.
//!
//! Each iteration linearises at the current state (robust terms by IRLS, weights recomputed from
//! the current residuals), factors the sparse normal equations once, and computes the
//! Gauss-Newton and Cauchy steps in the norm scaled by `sqrt(diag H)`. A rejected trial only
//! shrinks the region and re-blends the same two steps, so it costs a data pass but no new
//! factorisation. It stops on a small relative energy decrease, when no step decreases the
//! energy, or at the iteration cap. Everything is single-threaded and deterministic.

use super::correspondences::DataPass;
use super::coupling_term::Coupling;
use super::energy::Energies;
use super::error::FitError;
use super::linear_solver::SparseCholesky;
use super::normal_equations::NormalEquations;
use super::objective::{CouplingTarget, Objective};
use super::prior_term::{add_prior_blocks, prior_energy};
use super::progress::{FitEvent, FitStage, IterationReport, IterationTimings, Progress, Stopwatch};
use super::scan::FitScan;
use super::variables::{FitState, FreeVariables};
use super::vertex_system::VertexSystem;
use crate::geometry::MeshTopology;
use crate::model::BodyModel;
use glam::DVec3;
use std::ops::ControlFlow;

/// Without a free template, the global block is assembled residual by residual
/// (`NormalEquations::assemble_rows`) below this many scan points per model vertex, else
/// through the per-vertex blocks (measured in `docs/fitting.md`).
const ROW_ASSEMBLY_POINTS_PER_VERTEX: f64 = 2.0;

/// Stopping rules and limits of one [`minimize`] call.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverOptions {
    /// Most iterations (linearisations).
    pub max_iterations: usize,
    /// Stop when an accepted step lowers the energy by less than this fraction.
    pub relative_tolerance: f64,
    /// Most trial steps per iteration before giving up on decreasing the energy.
    pub max_trials: usize,
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self {
            max_iterations: 30,
            relative_tolerance: 1e-4,
            max_trials: 6,
        }
    }
}

/// Why a [`minimize`] call ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    /// The relative energy decrease fell under the tolerance.
    Converged,
    /// No trial step lowered the energy (a local minimum of the model's reach).
    NoDecrease,
    /// The iteration cap was reached.
    MaxIterations,
    /// Nothing is free.
    NothingFree,
}

/// The outcome of one [`minimize`] call.
#[derive(Clone, Debug, PartialEq)]
pub struct StageReport {
    /// The stage.
    pub stage: FitStage,
    /// Energies at the start.
    pub initial: Energies,
    /// Energies at the end.
    pub energies: Energies,
    /// Every iteration.
    pub iterations: Vec<IterationReport>,
    /// Why it stopped.
    pub stop: StopReason,
    /// Summed timings (the initial evaluation counts as closest points).
    pub timings: IterationTimings,
}

/// One minimisation problem: the model, the scan, the objective, which unknowns are free.
#[derive(Clone, Copy, Debug)]
pub struct Problem<'a> {
    /// The body model.
    pub model: &'a BodyModel,
    /// The scan.
    pub scan: &'a FitScan,
    /// Weights, scales, coupling target, normalisation.
    pub objective: Objective<'a>,
    /// The free unknowns.
    pub free: FreeVariables,
    /// The stage name used in progress reports.
    pub stage: FitStage,
}

struct CachedSystem {
    equations: NormalEquations,
    cholesky: SparseCholesky,
}

/// Buffers and caches reused across iterations, stages and frames: the data pass (warm-started
/// closest points), the normal equations' patterns with their symbolic factorisations (one per
/// variable mask), the coupling term's constant blocks.
#[derive(Default)]
pub struct Workspace {
    /// The last data pass (posed body, surface index, correspondences).
    pub data: DataPass,
    topology: Option<MeshTopology>,
    system: VertexSystem,
    systems: Vec<CachedSystem>,
    coupling: Option<([f64; 2], Vec<f64>, Coupling)>,
    scan_key: (usize, usize),
    vectors: Vectors,
}

#[derive(Default)]
struct Vectors {
    damped: Vec<f64>,
    diag: Vec<f64>,
    scale: Vec<f64>,
    gn: Vec<f64>,
    cauchy: Vec<f64>,
    h_gn: Vec<f64>,
    h_cauchy: Vec<f64>,
    step: Vec<f64>,
    h_step: Vec<f64>,
    grad_t: Vec<DVec3>,
    grad_beta: Vec<f64>,
    prior_h: Vec<f64>,
    prior_g: Vec<f64>,
}

impl Workspace {
    /// An empty workspace.
    pub fn new() -> Self {
        Self::default()
    }

    fn topology(&mut self, model: &BodyModel) -> Result<&MeshTopology, FitError> {
        if self.topology.is_none() {
            let mesh = crate::geometry::TriMesh::new(
                model.data().template.clone(),
                model.data().triangles.clone(),
            )?;
            self.topology = Some(MeshTopology::new(&mesh));
        }
        Ok(self.topology.as_ref().expect("set above"))
    }

    fn system_index(&mut self, model: &BodyModel, free: FreeVariables) -> Result<usize, FitError> {
        if let Some(k) = self.systems.iter().position(|s| s.equations.free() == free) {
            return Ok(k);
        }
        let equations = NormalEquations::new(model, self.topology(model)?, free);
        let cholesky =
            SparseCholesky::new(equations.len(), &equations.col_ptr, &equations.row_idx)?;
        self.systems.push(CachedSystem {
            equations,
            cholesky,
        });
        Ok(self.systems.len() - 1)
    }

    fn coupling(&mut self, model: &BodyModel, objective: &Objective) -> Result<(), FitError> {
        let lambda = [objective.weights.coupling, objective.anchor];
        let w = objective.coupling_weights.unwrap_or(&model.data().coupling);
        if w.len() != model.n_vertices() {
            return Err(FitError::Invalid(format!(
                "{} coupling weights for {} vertices",
                w.len(),
                model.n_vertices()
            )));
        }
        let fresh = match &self.coupling {
            Some((l, cw, _)) => *l != lambda || cw.as_slice() != w,
            None => true,
        };
        if fresh {
            let edges = self.topology(model)?.edges().to_vec();
            let c = Coupling::new(model, &edges, w, lambda[0], lambda[1]);
            self.coupling = Some((lambda, w.to_vec(), c));
        }
        Ok(())
    }

    /// The energies of `state` for `problem` (a full data pass; it becomes the warm start).
    pub fn evaluate(&mut self, problem: &Problem, state: &FitState) -> Result<Energies, FitError> {
        let model = problem.model;
        state.check(model)?;
        let key = (problem.scan.points().as_ptr() as usize, problem.scan.len());
        if key != self.scan_key {
            self.data.reset_scan();
            self.scan_key = key;
        }
        let objective = Objective {
            scales: problem.objective.scales.in_force(problem.free.template),
            ..problem.objective
        };
        let mut e = self.data.evaluate(model, state, problem.scan, &objective)?;
        let w = &problem.objective.weights;
        if let Some(t) = &state.template {
            if w.coupling > 0.0 {
                self.coupling(model, &problem.objective)?;
                let (_, _, c) = self.coupling.as_mut().expect("set above");
                e.coupling = c.evaluate(
                    model,
                    t,
                    &state.beta,
                    &problem.objective.coupling,
                    None,
                    None,
                );
            }
        }
        let theta = state.pose.to_flat();
        (e.prior, e.shape_prior) = prior_energy(
            &model.data().pose_prior,
            &theta,
            &state.beta,
            problem.objective.shape_mean,
            w.prior,
            [w.shape_prior, w.shape_bound],
        );
        if !e.is_finite() {
            return Err(FitError::Diverged);
        }
        Ok(e)
    }

    /// Evaluates and linearises `problem` at `state`, returning the normal equations (`H` and the
    /// half-gradient `g`, `dE/dx = 2 g`) for inspection (tests, diagnostics).
    pub fn linearize_at(
        &mut self,
        problem: &Problem,
        state: &FitState,
    ) -> Result<&NormalEquations, FitError> {
        self.evaluate(problem, state)?;
        let k = self.system_index(problem.model, problem.free)?;
        self.linearize(problem, state, k)?;
        Ok(&self.systems[k].equations)
    }

    /// Linearises at the state of the last [`Workspace::evaluate`] into system `k`.
    fn linearize(&mut self, problem: &Problem, state: &FitState, k: usize) -> Result<(), FitError> {
        let model = problem.model;
        let n = model.n_vertices();
        let p = crate::model::ParamLayout::of(model).len();
        let edges = self.topology(model)?.edges().len();
        // Without a free template, few residuals are cheaper row by row than per vertex.
        let by_rows = !problem.free.template
            && (problem.scan.len() as f64) < ROW_ASSEMBLY_POINTS_PER_VERTEX * n as f64;
        if by_rows {
            self.system.reset_rows();
        } else {
            self.system.reset(n, edges);
        }
        self.data.accumulate(model, problem.scan, &mut self.system);
        let v = &mut self.vectors;
        v.prior_h.clear();
        v.prior_h.resize(p * p, 0.0);
        v.prior_g.clear();
        v.prior_g.resize(p, 0.0);
        let w = &problem.objective.weights;
        add_prior_blocks(
            model,
            &state.pose.to_flat(),
            &state.beta,
            problem.objective.shape_mean,
            w.prior,
            [w.shape_prior, w.shape_bound],
            &mut v.prior_h,
            &mut v.prior_g,
        );
        let free = problem.free;
        let use_coupling = free.template && w.coupling > 0.0 && state.template.is_some();
        if use_coupling {
            self.coupling(model, &problem.objective)?;
        }
        let v = &mut self.vectors;
        v.grad_t.clear();
        v.grad_t.resize(n, DVec3::ZERO);
        v.grad_beta.clear();
        v.grad_beta.resize(model.n_shape(), 0.0);
        let with_shape = free.shape && matches!(problem.objective.coupling, CouplingTarget::Model);
        let coupling = if use_coupling {
            let (_, _, c) = self.coupling.as_mut().expect("set above");
            let t = state.template.as_ref().expect("checked");
            c.evaluate(
                model,
                t,
                &state.beta,
                &problem.objective.coupling,
                Some(&mut v.grad_t),
                Some(&mut v.grad_beta),
            );
            Some((&*c, v.grad_t.as_slice(), v.grad_beta.as_slice(), with_shape))
        } else {
            None
        };
        let eq = &mut self.systems[k].equations;
        if by_rows {
            eq.assemble_rows(
                model,
                &self.data.posed,
                &self.system.rows,
                &v.prior_h,
                &v.prior_g,
            );
            return Ok(());
        }
        eq.assemble(
            model,
            &self.data.posed,
            &self.system,
            coupling,
            &v.prior_h,
            &v.prior_g,
        );
        Ok(())
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn scaled_norm(scale: &[f64], x: &[f64]) -> f64 {
    scale
        .iter()
        .zip(x)
        .map(|(d, v)| (d * v) * (d * v))
        .sum::<f64>()
        .sqrt()
}

/// Minimises `problem`'s objective from `state` (updated in place) with the dogleg method,
/// reporting every iteration to `progress` (which may cancel).
pub fn minimize(
    problem: &Problem,
    state: &mut FitState,
    options: &SolverOptions,
    ws: &mut Workspace,
    progress: &mut dyn Progress,
) -> Result<StageReport, FitError> {
    let model = problem.model;
    let free = problem.free;
    if free.template && state.template.is_none() {
        return Err(FitError::Invalid(
            "a free template needs a free-form state (FitState::with_free_form)".into(),
        ));
    }
    let stage = problem.stage;
    let cancelled = |flow: ControlFlow<()>| match flow {
        ControlFlow::Break(()) => Err(FitError::Cancelled),
        ControlFlow::Continue(()) => Ok(()),
    };
    cancelled(progress.event(&FitEvent::StageStarted {
        stage,
        points: problem.scan.len(),
    }))?;
    let mut timings = IterationTimings::default();
    let mut watch = Stopwatch::start();
    let mut energies = ws.evaluate(problem, state)?;
    timings.closest_points += watch.lap();
    timings.total = timings.closest_points;
    let initial = energies;
    let mut report = StageReport {
        stage,
        initial,
        energies,
        iterations: Vec::new(),
        stop: StopReason::MaxIterations,
        timings,
    };
    if free.is_empty() {
        report.stop = StopReason::NothingFree;
        return Ok(report);
    }
    let k = ws.system_index(model, free)?;
    let n = ws.systems[k].equations.len();
    let mut radius = f64::NAN;
    let mut scale_max: Vec<f64> = vec![0.0; n];
    for iteration in 1..=options.max_iterations {
        let mut t = IterationTimings::default();
        let total = Stopwatch::start();
        let mut watch = Stopwatch::start();
        ws.linearize(problem, state, k)?;
        t.assembly = watch.lap();

        // Factor H + mu D^2 (mu tiny; raised only if H is numerically singular).
        let sys = &mut ws.systems[k];
        let eq = &sys.equations;
        let v = &mut ws.vectors;
        eq.diagonal(&mut v.diag);
        let max_diag = v.diag.iter().fold(0.0f64, |m, &d| m.max(d)).max(1e-300);
        v.scale.clear();
        for (c, &d) in v.diag.iter().enumerate() {
            scale_max[c] = scale_max[c].max(d.max(1e-12 * max_diag).sqrt());
            v.scale.push(scale_max[c]);
        }
        let mut mu = 1e-9;
        loop {
            v.damped.clear();
            v.damped.extend_from_slice(&eq.values);
            for c in 0..n {
                v.damped[eq.diagonal_position(c)] += mu * v.scale[c] * v.scale[c];
            }
            match sys.cholesky.factor(&eq.col_ptr, &eq.row_idx, &v.damped) {
                Ok(()) => break,
                Err(e) if mu > 1e3 => return Err(e),
                Err(_) => mu = (mu * 1e3).max(1e-6),
            }
        }
        t.factorization = watch.lap();

        // Gauss-Newton step (H + mu D^2) gn = -g; H gn = -g - mu D^2 gn.
        v.gn.clear();
        v.gn.extend(eq.gradient.iter().map(|g| -g));
        sys.cholesky.solve(&mut v.gn);
        if v.gn.iter().any(|x| !x.is_finite()) {
            return Err(FitError::Diverged);
        }
        v.h_gn.clear();
        v.h_gn
            .extend((0..n).map(|c| -eq.gradient[c] - mu * v.scale[c] * v.scale[c] * v.gn[c]));
        // Cauchy step along -D^-2 g.
        v.cauchy.clear();
        v.cauchy
            .extend((0..n).map(|c| eq.gradient[c] / (v.scale[c] * v.scale[c])));
        v.h_cauchy.resize(n, 0.0);
        eq.multiply(&v.cauchy, &mut v.h_cauchy);
        let gg = dot(&eq.gradient, &v.cauchy);
        let curvature = dot(&v.cauchy, &v.h_cauchy);
        let alpha = if curvature > 0.0 { gg / curvature } else { 0.0 };
        for c in 0..n {
            v.cauchy[c] *= -alpha;
            v.h_cauchy[c] *= -alpha;
        }
        let gn_norm = scaled_norm(&v.scale, &v.gn);
        let cauchy_norm = scaled_norm(&v.scale, &v.cauchy);
        if !radius.is_finite() {
            radius = gn_norm;
        }
        t.solve = watch.lap();

        let mut accepted = false;
        let mut trials = 0;
        let before = energies;
        let mut last_step_norm = 0.0;
        while trials < options.max_trials {
            trials += 1;
            let mut watch = Stopwatch::start();
            // The dogleg step for this radius, and H step.
            let v = &mut ws.vectors;
            v.step.resize(n, 0.0);
            v.h_step.resize(n, 0.0);
            let step_norm;
            if gn_norm <= radius {
                v.step.copy_from_slice(&v.gn);
                v.h_step.copy_from_slice(&v.h_gn);
                step_norm = gn_norm;
            } else if cauchy_norm >= radius || cauchy_norm == 0.0 {
                let s = if cauchy_norm > 0.0 {
                    radius / cauchy_norm
                } else {
                    0.0
                };
                for c in 0..n {
                    v.step[c] = s * v.cauchy[c];
                    v.h_step[c] = s * v.h_cauchy[c];
                }
                step_norm = radius;
            } else {
                let (mut a, mut b) = (0.0, 0.0);
                for c in 0..n {
                    let dc = v.scale[c] * v.cauchy[c];
                    let dd = v.scale[c] * (v.gn[c] - v.cauchy[c]);
                    a += dd * dd;
                    b += 2.0 * dc * dd;
                }
                let c0 = cauchy_norm * cauchy_norm - radius * radius;
                let tau =
                    ((-b + (b * b - 4.0 * a * c0).max(0.0).sqrt()) / (2.0 * a)).clamp(0.0, 1.0);
                for c in 0..n {
                    v.step[c] = v.cauchy[c] + tau * (v.gn[c] - v.cauchy[c]);
                    v.h_step[c] = v.h_cauchy[c] + tau * (v.h_gn[c] - v.h_cauchy[c]);
                }
                step_norm = radius;
            }
            let eq = &ws.systems[k].equations;
            let predicted = -(2.0 * dot(&eq.gradient, &v.step) + dot(&v.step, &v.h_step));
            let mut trial = state.clone();
            eq.layout.apply(&mut trial, &v.step, 1.0);
            t.solve += watch.lap();
            let result = ws.evaluate(problem, &trial);
            t.closest_points += watch.lap();
            last_step_norm = step_norm;
            let trial_energies = match result {
                Ok(e) => e,
                Err(FitError::Diverged) => {
                    radius = 0.25 * step_norm;
                    continue;
                }
                Err(e) => return Err(e),
            };
            let actual = before.total() - trial_energies.total();
            let rho = if predicted > 0.0 {
                actual / predicted
            } else {
                -1.0
            };
            if actual > 0.0 && rho > 1e-4 {
                *state = trial;
                energies = trial_energies;
                accepted = true;
                if rho > 0.75 && step_norm >= 0.99 * radius {
                    radius = (3.0 * step_norm).max(radius);
                } else if rho < 0.25 {
                    radius = 0.25 * step_norm;
                }
                break;
            }
            radius = 0.25 * step_norm;
        }
        if !accepted {
            // Leave the data pass at the current state for the caller.
            let mut watch = Stopwatch::start();
            energies = ws.evaluate(problem, state)?;
            t.closest_points += watch.lap();
        }
        t.total = total.elapsed();
        report.timings.add(&t);
        let it = IterationReport {
            stage,
            iteration,
            energies,
            trials,
            accepted,
            radius,
            points: problem.scan.len(),
            timings: t,
        };
        let flow = progress.event(&FitEvent::Iteration(&it));
        report.iterations.push(it);
        report.energies = energies;
        cancelled(flow)?;
        let _ = last_step_norm;
        if !accepted {
            report.stop = StopReason::NoDecrease;
            break;
        }
        let relative = (before.total() - energies.total()) / before.total().abs().max(1e-300);
        if relative < options.relative_tolerance {
            report.stop = StopReason::Converged;
            break;
        }
    }
    cancelled(progress.event(&FitEvent::StageFinished {
        stage,
        energies: &report.energies,
        iterations: report.iterations.len(),
    }))?;
    Ok(report)
}
