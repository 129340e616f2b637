//! What a fitted sequence holds: per frame the cloth alignment (section 4.2) and the tracked
//! detailed body (Eq. 8), the fusion scan and fusion shape (Eq. 7), the labels' origin, the
//! convention, timings per stage, the parameters used and every warning.

use super::alignment::FrameAlignment;
use super::frames::FrameSelection;
use super::fusion_scan::FusionScan;
use super::fusion_shape::FusionShape;
use super::input::RejectedFile;
use super::options::PipelineOptions;
use super::poses::BodyPose;
use super::tracking::TrackedFrame;
use crate::io::convention::Convention;
use glam::DVec3;

/// What became of a frame.
#[derive(Clone, Debug, PartialEq)]
pub enum FrameStatus {
    /// Aligned and tracked.
    Fitted,
    /// Aligned, but tracking failed, or its body explained the scan less than the fallback
    /// ([`super::tracking::Tracking::Replaced`]): the body is the fusion shape in the frame's
    /// model-only pose (the alignment's without one).
    TrackingFailed(String),
    /// Not aligned (the reason names the file): no outputs for this frame.
    Skipped(String),
}

/// One input frame's results.
#[derive(Clone, Debug)]
pub struct FrameResult {
    /// Position in the whole input sequence.
    pub index: usize,
    /// The file's name.
    pub name: String,
    /// The stem naming its outputs.
    pub stem: String,
    /// Scan points fitted (the file's, less the floor's).
    pub points: usize,
    /// Points dropped as the floor.
    pub floor_points: usize,
    /// Scan points labelled skin.
    pub skin_points: usize,
    /// What became of it.
    pub status: FrameStatus,
    /// The cloth alignment (absent when skipped).
    pub alignment: Option<FrameAlignment>,
    /// The model-only body (beta, theta, translation) whose pose unposed the alignment, with
    /// where it was fitted from and every start's energy (absent when skipped, or when the fit
    /// failed).
    pub model_only: Option<BodyPose>,
    /// The tracked detailed body (absent when skipped).
    pub tracking: Option<TrackedFrame>,
}

impl FrameResult {
    /// The posed detailed body (internal frame), when the frame has one.
    pub fn body(&self) -> Option<&[DVec3]> {
        self.tracking.as_ref().map(|t| t.posed.as_slice())
    }

    /// Whether the frame has a body.
    pub fn is_fitted(&self) -> bool {
        self.tracking.is_some()
    }
}

/// Wall-clock seconds per stage.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StageTimings {
    /// Input conversion.
    pub input: f64,
    /// Cloth alignment of every frame.
    pub alignment: f64,
    /// Segmentation.
    pub segmentation: f64,
    /// Model-only poses of every frame.
    pub poses: f64,
    /// Fusion scan.
    pub fusion_scan: f64,
    /// Fusion shape.
    pub fusion_shape: f64,
    /// Tracking of every frame.
    pub tracking: f64,
    /// The whole run.
    pub total: f64,
}

/// The result of [`super::fit_sequence`].
#[derive(Clone, Debug)]
pub struct SequenceResult {
    /// The body model's name.
    pub model_name: String,
    /// Its version.
    pub model_version: String,
    /// Units and up axis of the input, and how they were decided; outputs use the same.
    pub convention: Convention,
    /// Every selected, readable frame in order (skipped ones included, with the reason).
    pub frames: Vec<FrameResult>,
    /// Selected files that could not be read.
    pub rejected: Vec<RejectedFile>,
    /// Number of files in the whole sequence, and the selection applied.
    pub total_files: usize,
    /// The `--frames` selection.
    pub selection: FrameSelection,
    /// How the labels were obtained (e.g. `all-cloth (no colour)`).
    pub segmentation_mode: String,
    /// Fraction of the aligned frames' points labelled skin.
    pub skin_fraction: f64,
    /// The fusion scan (canonical pose, internal frame).
    pub fusion_scan: FusionScan,
    /// The fusion shape T_Fu and beta.
    pub fusion_shape: FusionShape,
    /// Whether most frames' cloth alignments led their model-only fits astray
    /// ([`super::poses::alignments_astray`]); `FusionBeta::Auto` then held beta.
    pub alignments_astray: bool,
    /// The shape the alignments were unposed with (the mean model-only beta).
    pub unposing_beta: Vec<f64>,
    /// Seconds per stage.
    pub timings: StageTimings,
    /// Worker threads used for independent frames.
    pub threads: usize,
    /// The options used.
    pub options: PipelineOptions,
    /// Every warning, in the order raised.
    pub warnings: Vec<String>,
}

impl SequenceResult {
    /// Frames with a body.
    pub fn fitted(&self) -> impl Iterator<Item = &FrameResult> {
        self.frames.iter().filter(|f| f.is_fitted())
    }
}
