//! The sequence pipeline of section 4: from a sequence of clothed scans to the fusion shape
//! `T_Fu`, per-frame poses `theta_k` and detailed bodies `T_Est^k`.
//!
//! One file per stage, data flowing one way: [`input`] (named scans, `--frames` [`frames`],
//! one convention for the sequence), [`alignment`] (section 4.2's cloth alignment),
//! [`segmentation`] (the skin/cloth hook, [`colour`] its colour segmenter), [`poses`] (model-only poses to unpose the
//! alignments with, kept on the scan by [`pose_guard`]), [`fusion_scan`] (Fig. 2c), [`fusion_shape`]
//! (Eq. 7), [`tracking`] (Eq. 8, frames in parallel through [`parallel`]), and [`runner`]'s
//! [`fit_sequence`] tying them together with [`progress`] events and cancellation; [`result`]
//! holds the outcome, [`options`] the settings. Shared by the stages: [`labelled_frame`] (a frame
//! with its labels, for the per-frame stages) and [`free_form`] (the free-form steps ending
//! Eq. 7 and Eq. 8). No file system and no required threads: the
//! browser's worker calls the same [`fit_sequence`]; `crate::output` turns the result into the
//! `fit` output folder's bytes.

pub mod alignment;
pub mod budget;
pub mod colour;
pub mod error;
pub mod frames;
pub mod free_form;
pub mod fusion_scan;
pub mod fusion_shape;
pub mod input;
pub mod labelled_frame;
pub mod options;
pub mod parallel;
pub mod pose_guard;
pub mod poses;
pub mod progress;
pub mod result;
pub mod runner;
pub mod segmentation;
pub mod tracking;

pub use alignment::{AlignmentStart, FrameAlignment, StartRecord};
pub use budget::Budget;
pub use colour::ColourSegmenter;
pub use error::PipelineError;
pub use frames::FrameSelection;
pub use fusion_scan::{FusionScan, FusionScanOptions};
pub use fusion_shape::FusionShape;
pub use input::{prepare_input, InputFrame, RejectedFile, ScanSequence, SequenceFile};
pub use options::{
    parse_weight_overrides, AlignmentOptions, FusionBeta, FusionOptions, PipelineOptions,
    PoseOptions, Recovery, Restart, TrackingOptions,
};
pub use pose_guard::PoseGuard;
pub use poses::{BodyPose, PoseEnergies, PoseStart};
pub use progress::{NoPipelineProgress, PipelineEvent, PipelineProgress, PipelineStage};
pub use result::{FrameResult, FrameStatus, SequenceResult, StageTimings};
pub use runner::{fit_sequence, fit_sequence_with};
pub use segmentation::{AllCloth, ProvidedLabels, SegmentFrame, Segmenter, SequenceLabels};
pub use tracking::TrackedFrame;
