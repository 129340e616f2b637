//! How much solver work a run does: the stages' defaults ([`PipelineOptions::default`]) or a
//! capped budget for a quick preview (the browser's "preview" fit and the small cross-target
//! tests): fewer iterations per solver, fewer alternation rounds, fewer points per subsample.

use super::options::{PipelineOptions, Restart};
use crate::fit::SolverOptions;

/// Upper bounds on the pipeline's solver work; [`Budget::apply`] lowers the options to them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Budget {
    /// Most iterations of any one solver call.
    pub max_iterations: usize,
    /// Most alternation rounds of a frame's cloth alignment.
    pub max_rounds: usize,
    /// Most points of any subsample (a subsample of 0, "every point" or "none", is kept).
    pub max_points: usize,
    /// Whether frames after the first may also start from the automatic initialisation
    /// ([`super::AlignmentOptions::restart`]) or the recovery
    /// ([`super::AlignmentOptions::recovery`]); false keeps only the start from the previous
    /// frame (and the re-initialisation when that fails).
    pub restarts: bool,
    /// Most fusion refinement rounds ([`super::FusionOptions::refine_rounds`]).
    pub max_refine_rounds: usize,
}

impl Budget {
    /// A preview: two iterations per solver, one or two rounds, a few thousand points, frames
    /// started from the previous one only, no fusion refinement.
    pub const PREVIEW: Budget = Budget {
        max_iterations: 2,
        max_rounds: 1,
        max_points: 3000,
        restarts: false,
        max_refine_rounds: 0,
    };

    /// Lowers every solver limit, round count and subsample size of `options` to this budget
    /// (values already below it stay as they are).
    pub fn apply(&self, options: &mut PipelineOptions) {
        let it =
            |s: &mut SolverOptions| s.max_iterations = s.max_iterations.min(self.max_iterations);
        let pts = |n: &mut usize| {
            if *n > 0 {
                *n = (*n).min(self.max_points);
            }
        };
        let rounds = self.max_rounds.max(1);
        let a = &mut options.alignment;
        it(&mut a.model_only_solver);
        it(&mut a.pose_solver);
        it(&mut a.template_solver);
        pts(&mut a.model_only_points);
        pts(&mut a.subsample);
        pts(&mut a.check_points);
        a.rounds = a.rounds.min(rounds);
        a.first_rounds = a.first_rounds.min(rounds + 1);
        if !self.restarts {
            a.restart = Restart::Never;
            a.recovery = None;
        }
        if let Some(r) = &mut a.recovery {
            r.iterations = r.iterations.min(self.max_iterations);
        }
        let p = &mut options.poses;
        it(&mut p.solver);
        pts(&mut p.points);
        let f = &mut options.fusion;
        it(&mut f.shape_solver);
        it(&mut f.subsample_solver);
        it(&mut f.full_solver);
        pts(&mut f.shape_points);
        pts(&mut f.subsample);
        f.refine_rounds = f.refine_rounds.min(self.max_refine_rounds);
        let t = &mut options.tracking;
        it(&mut t.pose_solver);
        it(&mut t.subsample_solver);
        it(&mut t.full_solver);
        pts(&mut t.pose_points);
        pts(&mut t.subsample);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn preview_caps_every_solver_and_keeps_what_is_lower() {
        let mut o = PipelineOptions::default();
        o.tracking.subsample = 0;
        o.poses.solver.max_iterations = 1;
        Budget::PREVIEW.apply(&mut o);
        let b = Budget::PREVIEW;
        for s in [
            &o.alignment.model_only_solver,
            &o.alignment.pose_solver,
            &o.alignment.template_solver,
            &o.fusion.shape_solver,
            &o.fusion.subsample_solver,
            &o.fusion.full_solver,
            &o.tracking.pose_solver,
            &o.tracking.subsample_solver,
            &o.tracking.full_solver,
        ] {
            assert!(s.max_iterations <= b.max_iterations);
        }
        assert_eq!(o.poses.solver.max_iterations, 1);
        assert_eq!(o.tracking.subsample, 0, "'none' stays none");
        assert_eq!(o.alignment.subsample, b.max_points);
        assert_eq!(o.alignment.rounds, 1);
        assert_eq!(o.alignment.restart, Restart::Never);
        assert_eq!(o.alignment.recovery, None);
        assert_eq!(o.fusion.refine_rounds, 0);
        assert!(o.validate().is_ok());
    }
}
