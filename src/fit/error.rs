//! Why a fit could not be done: every failure names its reason instead of returning garbage.

use crate::geometry::GeometryError;
use thiserror::Error;

/// A fitting failure (section 4.1's objective could not be minimised, or its input is unusable).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FitError {
    /// The scan has no usable (finite) point.
    #[error("the scan has no usable points")]
    EmptyScan,
    /// Too few points to constrain a body.
    #[error("the scan has {got} usable points; at least {need} are needed")]
    TooFewPoints {
        /// Usable points.
        got: usize,
        /// The minimum.
        need: usize,
    },
    /// The scan does not look like one standing person in metres (wrong units, or not a body).
    #[error("the scan's extent does not look like a person: {0}")]
    Implausible(String),
    /// Inputs that do not fit together (lengths, variable masks).
    #[error("invalid fitting input: {0}")]
    Invalid(String),
    /// The automatic initialisation found no body that explains the scan.
    #[error("automatic initialisation failed: {0}")]
    InitialisationFailed(String),
    /// The finished fit's body does not explain the scan (far from it, or outside it).
    #[error("the fitted body does not explain the scan: {0}")]
    PoorFit(String),
    /// The normal equations could not be factored even with strong damping.
    #[error("the linear solve failed: {0}")]
    LinearSolve(String),
    /// The optimisation produced non-finite values.
    #[error("the optimisation diverged (non-finite values)")]
    Diverged,
    /// The progress callback asked to stop.
    #[error("the fit was cancelled")]
    Cancelled,
    /// A geometry query failed.
    #[error("geometry: {0}")]
    Geometry(#[from] GeometryError),
}
