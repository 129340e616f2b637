//! The free-form steps that end both the fusion shape (Eq. 7) and tracking (Eq. 8): the free
//! unknowns on a subsample of the scan, then on every point.

use super::progress::FitRelay;
use crate::fit::{
    minimize, Energies, FitError, FitScan, FitStage, FitState, FreeVariables, Objective, Problem,
    SolverOptions, Workspace,
};
use crate::model::BodyModel;

/// What the free-form steps solve, and their budgets.
#[derive(Clone, Copy, Debug)]
pub struct FreeFormSteps<'a> {
    /// The objective.
    pub objective: Objective<'a>,
    /// The free unknowns.
    pub free: FreeVariables,
    /// The steps' name in progress reports.
    pub stage: FitStage,
    /// Points of the subsample step (0, or at least the scan's points: no such step).
    pub subsample: usize,
    /// The subsample step's solver.
    pub subsample_solver: &'a SolverOptions,
    /// The solver of the step on every point.
    pub full_solver: &'a SolverOptions,
}

/// How the free-form steps ended.
#[derive(Clone, Copy, Debug)]
pub struct FreeFormOutcome {
    /// Solver iterations over both steps.
    pub iterations: usize,
    /// Energies per term on every point at the end.
    pub energies: Energies,
    /// Fraction of the scan's cloth points inside the body at the end.
    pub inside_fraction: f64,
}

impl<'a> FreeFormSteps<'a> {
    /// Runs the steps from `state`; `reweight` updates the scan's weights from the state between
    /// the subsample step and the step on every point.
    pub fn run(
        &self,
        model: &BodyModel,
        scan: &mut FitScan,
        state: &mut FitState,
        ws: &mut Workspace,
        relay: &mut FitRelay,
        mut reweight: impl FnMut(&mut FitScan, &FitState) -> Result<(), FitError>,
    ) -> Result<FreeFormOutcome, FitError> {
        let mut iterations = 0;
        if self.subsample > 0 && self.subsample < scan.len() {
            let sub = scan.subsample(self.subsample);
            let problem = self.problem(model, &sub);
            iterations += minimize(&problem, state, self.subsample_solver, ws, relay)?
                .iterations
                .len();
            reweight(scan, state)?;
        }
        let problem = self.problem(model, scan);
        iterations += minimize(&problem, state, self.full_solver, ws, relay)?
            .iterations
            .len();
        let energies = ws.evaluate(&problem, state)?;
        let cloth = scan.len() - scan.skin_count();
        let inside_fraction = ws.data.inside_count as f64 / cloth.max(1) as f64;
        Ok(FreeFormOutcome {
            iterations,
            energies,
            inside_fraction,
        })
    }

    fn problem<'p>(&self, model: &'p BodyModel, scan: &'p FitScan) -> Problem<'p>
    where
        'a: 'p,
    {
        Problem {
            model,
            scan,
            objective: self.objective,
            free: self.free,
            stage: self.stage,
        }
    }
}
