//! Progress of the sequence pipeline (section 4: cloth alignment, segmentation, fusion scan,
//! fusion shape, tracking) and cancellation: every stage, frame and solver iteration is reported
//! to a [`PipelineProgress`], which stops the run by answering `ControlFlow::Break`.
//!
//! Events are owned values (`Send`), so frames fitted on worker threads can report them to the
//! caller's thread.

use crate::fit::{Energies, FitEvent, FitStage, Progress};
use std::fmt;
use std::ops::ControlFlow;

/// The stages of the pipeline, in the order they run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PipelineStage {
    /// Reading the sequence into the internal frame (units and up axis).
    Input,
    /// Cloth alignment of every frame (section 4.2: every point as skin, frames in order).
    Alignment,
    /// Skin/cloth labels of scan points and alignment vertices (section 4).
    Segmentation,
    /// Per-frame model-only body poses, for unposing the alignments (section 4.2).
    Poses,
    /// The union of the unposed alignments (section 4.2, Fig. 2c).
    FusionScan,
    /// The single-frame objective on the fusion scan with theta = 0 (Eq. 7).
    FusionShape,
    /// Per-frame detail and pose coupled to the fusion shape (section 4.3, Eq. 8).
    Tracking,
}

impl PipelineStage {
    /// Every stage, in order.
    pub const ALL: [PipelineStage; 7] = [
        PipelineStage::Input,
        PipelineStage::Alignment,
        PipelineStage::Segmentation,
        PipelineStage::Poses,
        PipelineStage::FusionScan,
        PipelineStage::FusionShape,
        PipelineStage::Tracking,
    ];

    /// A short name (`alignment`, `fusion_shape`, ...), as used in `result.json`.
    pub fn name(self) -> &'static str {
        match self {
            PipelineStage::Input => "input",
            PipelineStage::Alignment => "alignment",
            PipelineStage::Segmentation => "segmentation",
            PipelineStage::Poses => "poses",
            PipelineStage::FusionScan => "fusion_scan",
            PipelineStage::FusionShape => "fusion_shape",
            PipelineStage::Tracking => "tracking",
        }
    }
}

impl fmt::Display for PipelineStage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// What the pipeline reports. `frame` is the frame's position in the fitted sequence (0-based,
/// after `--frames` selection).
#[derive(Clone, Debug, PartialEq)]
pub enum PipelineEvent {
    /// A stage begins; `frames` is how many frames it will work on (1 for whole-sequence stages).
    StageStarted {
        /// The stage.
        stage: PipelineStage,
        /// Frames to process.
        frames: usize,
    },
    /// A frame begins within a stage.
    FrameStarted {
        /// The stage.
        stage: PipelineStage,
        /// Position in the sequence.
        frame: usize,
        /// The frame's input stem.
        name: String,
    },
    /// One solver iteration (section 4.1's dogleg) finished.
    Iteration {
        /// The pipeline stage.
        stage: PipelineStage,
        /// The frame, or `None` for whole-sequence stages (fusion shape).
        frame: Option<usize>,
        /// The solver step within the stage (initialisation, model-only, free-form, ...).
        step: FitStage,
        /// Iteration number within the step, from 1.
        iteration: usize,
        /// Scan points used.
        points: usize,
        /// Energies per term after the iteration.
        energies: Energies,
    },
    /// A frame is done within a stage.
    FrameFinished {
        /// The stage.
        stage: PipelineStage,
        /// Position in the sequence.
        frame: usize,
        /// Final energies.
        energies: Energies,
        /// Seconds it took.
        seconds: f64,
    },
    /// Something the user should know: a frame skipped, re-initialised, a file rejected.
    Warning {
        /// The frame concerned, if any.
        frame: Option<usize>,
        /// The message (names the file).
        message: String,
    },
    /// A free-text note from the solver (e.g. the facing hypothesis chosen).
    Note {
        /// The stage.
        stage: PipelineStage,
        /// The frame, if any.
        frame: Option<usize>,
        /// The note.
        text: String,
    },
    /// A stage is done.
    StageFinished {
        /// The stage.
        stage: PipelineStage,
        /// Wall-clock seconds.
        seconds: f64,
    },
}

/// Receives [`PipelineEvent`]s; `ControlFlow::Break(())` cancels the run, which then ends with
/// [`super::PipelineError::Cancelled`] after the current solver iteration. Any
/// `FnMut(&PipelineEvent) -> ControlFlow<()>` is one.
pub trait PipelineProgress {
    /// Handles one event.
    fn event(&mut self, event: &PipelineEvent) -> ControlFlow<()>;
}

impl<F: FnMut(&PipelineEvent) -> ControlFlow<()>> PipelineProgress for F {
    fn event(&mut self, event: &PipelineEvent) -> ControlFlow<()> {
        self(event)
    }
}

/// A [`PipelineProgress`] that ignores everything and never cancels.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoPipelineProgress;

impl PipelineProgress for NoPipelineProgress {
    fn event(&mut self, _: &PipelineEvent) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }
}

/// Where a stage's events go: a callback taking owned events (the caller's progress directly,
/// or a channel to it from a worker thread).
pub type EventSink<'a> = dyn FnMut(PipelineEvent) -> ControlFlow<()> + 'a;

/// Turns the fitting core's [`FitEvent`]s of one stage and frame into [`PipelineEvent`]s.
pub struct FitRelay<'a, 'b> {
    /// The pipeline stage.
    pub stage: PipelineStage,
    /// The frame, if any.
    pub frame: Option<usize>,
    /// Where events go.
    pub sink: &'a mut EventSink<'b>,
    /// Set once the sink asked to stop.
    pub cancelled: bool,
}

impl<'a, 'b> FitRelay<'a, 'b> {
    /// A relay for `stage` and `frame` into `sink`.
    pub fn new(stage: PipelineStage, frame: Option<usize>, sink: &'a mut EventSink<'b>) -> Self {
        Self {
            stage,
            frame,
            sink,
            cancelled: false,
        }
    }

    /// Sends a pipeline event, remembering a cancel.
    pub fn send(&mut self, event: PipelineEvent) -> ControlFlow<()> {
        if self.cancelled {
            return ControlFlow::Break(());
        }
        let flow = (self.sink)(event);
        if flow.is_break() {
            self.cancelled = true;
        }
        flow
    }

    /// Sends a note about this relay's frame.
    pub fn note(&mut self, text: String) -> ControlFlow<()> {
        let (stage, frame) = (self.stage, self.frame);
        self.send(PipelineEvent::Note { stage, frame, text })
    }

    /// Sends a warning about this relay's frame.
    pub fn warn(&mut self, message: String) -> ControlFlow<()> {
        let frame = self.frame;
        self.send(PipelineEvent::Warning { frame, message })
    }
}

impl Progress for FitRelay<'_, '_> {
    fn event(&mut self, event: &FitEvent) -> ControlFlow<()> {
        let (stage, frame) = (self.stage, self.frame);
        match event {
            FitEvent::Iteration(it) => self.send(PipelineEvent::Iteration {
                stage,
                frame,
                step: it.stage,
                iteration: it.iteration,
                points: it.points,
                energies: it.energies,
            }),
            FitEvent::Note(text) => self.send(PipelineEvent::Note {
                stage,
                frame,
                text: text.to_string(),
            }),
            _ if self.cancelled => ControlFlow::Break(()),
            _ => ControlFlow::Continue(()),
        }
    }
}
