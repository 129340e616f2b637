//! Progress reports and cancellation: the solver tells a [`Progress`] about every stage and
//! iteration (energies per term, timings per phase) and stops when it answers
//! `ControlFlow::Break`. A closure `FnMut(&FitEvent) -> ControlFlow<()>` is a `Progress`.

use super::energy::Energies;
use std::ops::ControlFlow;

/// A named step of a fit (the stages of section 4.1's single-frame fit and its initialisation).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FitStage {
    /// Choosing the facing direction among yaw hypotheses.
    Orientation,
    /// Model-only fit (beta, theta, translation) with the two-way data term.
    CoarsePose,
    /// Model-only fit with section 4.1's terms.
    ModelOnly,
    /// The full single-frame objective over T_Est, beta, theta and translation.
    FreeForm,
    /// A stage named by the caller (e.g. the sequence pipeline's alignment, fusion, tracking).
    Custom(&'static str),
}

impl FitStage {
    /// The stage's name in progress reports: `orientation`, `coarse pose`, `model-only`,
    /// `free-form`, or the caller's own (`alignment pose`, `tracking pose`, ...).
    pub fn name(self) -> &'static str {
        match self {
            FitStage::Orientation => "orientation",
            FitStage::CoarsePose => "coarse pose",
            FitStage::ModelOnly => "model-only",
            FitStage::FreeForm => "free-form",
            FitStage::Custom(name) => name,
        }
    }
}

/// Seconds spent per phase of one iteration.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct IterationTimings {
    /// Posing, refitting the surface index and closest points (all trial evaluations).
    pub closest_points: f64,
    /// Jacobians and normal-equation assembly.
    pub assembly: f64,
    /// Numeric Cholesky factorisation.
    pub factorization: f64,
    /// Triangular solves and the dogleg step.
    pub solve: f64,
    /// The whole iteration.
    pub total: f64,
}

impl IterationTimings {
    /// Adds another iteration's timings.
    pub fn add(&mut self, other: &IterationTimings) {
        self.closest_points += other.closest_points;
        self.assembly += other.assembly;
        self.factorization += other.factorization;
        self.solve += other.solve;
        self.total += other.total;
    }
}

/// One iteration of the trust-region solver.
#[derive(Clone, Debug, PartialEq)]
pub struct IterationReport {
    /// The stage it belongs to.
    pub stage: FitStage,
    /// Iteration number within the stage, from 1.
    pub iteration: usize,
    /// Energies per term after the iteration (at the accepted point).
    pub energies: Energies,
    /// Trial steps evaluated (1 when the first was accepted; rejected ones shrink the region).
    pub trials: usize,
    /// Whether a step was accepted.
    pub accepted: bool,
    /// Trust-region radius after the iteration (scaled norm).
    pub radius: f64,
    /// Scan points used.
    pub points: usize,
    /// Time per phase.
    pub timings: IterationTimings,
}

/// What the solver reports.
#[derive(Clone, Debug, PartialEq)]
pub enum FitEvent<'a> {
    /// A stage begins on `points` scan points.
    StageStarted {
        /// The stage.
        stage: FitStage,
        /// Scan points used.
        points: usize,
    },
    /// An iteration ended.
    Iteration(&'a IterationReport),
    /// A stage ended.
    StageFinished {
        /// The stage.
        stage: FitStage,
        /// Its final energies.
        energies: &'a Energies,
        /// Iterations it took.
        iterations: usize,
    },
    /// A free-text note (e.g. which facing hypothesis won).
    Note(&'a str),
}

/// Receives [`FitEvent`]s; `ControlFlow::Break(())` cancels the fit (it ends with
/// [`super::FitError::Cancelled`]).
pub trait Progress {
    /// Handles one event.
    fn event(&mut self, event: &FitEvent) -> ControlFlow<()>;
}

impl<F: FnMut(&FitEvent) -> ControlFlow<()>> Progress for F {
    fn event(&mut self, event: &FitEvent) -> ControlFlow<()> {
        self(event)
    }
}

/// A [`Progress`] that ignores everything and never cancels.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoProgress;

impl Progress for NoProgress {
    fn event(&mut self, _: &FitEvent) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }
}

/// A monotonic clock in seconds where the platform has one (native, WASI, browser), else 0.
#[derive(Clone, Copy, Debug)]
pub struct Stopwatch(f64);

impl Stopwatch {
    /// Starts now.
    pub fn start() -> Self {
        Self(now())
    }

    /// Seconds since the start.
    pub fn elapsed(&self) -> f64 {
        (now() - self.0).max(0.0)
    }

    /// Seconds since the start, restarting the watch.
    pub fn lap(&mut self) -> f64 {
        let t = now();
        let dt = (t - self.0).max(0.0);
        self.0 = t;
        dt
    }
}

#[cfg(not(all(target_arch = "wasm32", target_os = "unknown")))]
fn now() -> f64 {
    use std::sync::OnceLock;
    use std::time::Instant;
    static ORIGIN: OnceLock<Instant> = OnceLock::new();
    ORIGIN.get_or_init(Instant::now).elapsed().as_secs_f64()
}

/// `performance.now()` of the window or worker (seconds); 0 where there is none.
#[cfg(all(target_arch = "wasm32", target_os = "unknown"))]
fn now() -> f64 {
    use wasm_bindgen::JsCast;
    let global = js_sys::global();
    let performance = js_sys::Reflect::get(&global, &"performance".into()).ok();
    let now = performance.as_ref().and_then(|p| {
        js_sys::Reflect::get(p, &"now".into())
            .ok()?
            .dyn_into::<js_sys::Function>()
            .ok()?
            .call0(p)
            .ok()?
            .as_f64()
    });
    now.map_or(0.0, |ms| ms * 1e-3)
}
