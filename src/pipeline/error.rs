//! Why a sequence could not be fitted (section 4's pipeline as a whole). Problems with single
//! frames are not errors: such frames are skipped with a warning and the rest goes on.

use crate::fit::FitError;
use thiserror::Error;

/// A failure of the whole pipeline: nothing usable could be produced.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PipelineError {
    /// No frame was given, or every frame was rejected or skipped.
    #[error("nothing could be fitted: {0}")]
    NothingFitted(String),
    /// The sequence's units or up axis cannot be decided (e.g. no person-sized extent).
    #[error("{0}")]
    Convention(String),
    /// Options out of range.
    #[error("invalid options: {0}")]
    Invalid(String),
    /// The segmentation hook failed.
    #[error("segmentation failed: {0}")]
    Segmentation(String),
    /// A stage that needs every frame's result failed (the fusion shape of Eq. 7).
    #[error("{stage}: {error}")]
    Stage {
        /// The stage.
        stage: &'static str,
        /// Why.
        error: FitError,
    },
    /// The progress callback asked to stop.
    #[error("the fit was cancelled")]
    Cancelled,
}
