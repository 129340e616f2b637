//! Errors of the segmentation: inputs that do not fit together are reported, never panicked on.

use crate::geometry::GeometryError;
use thiserror::Error;

/// Why a sequence could not be segmented.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SegmentError {
    /// No frames were given.
    #[error("the sequence has no frames")]
    NoFrames,
    /// The number of alignments differs from the number of frames.
    #[error("{alignments} alignments for {frames} frames (one alignment per frame is needed)")]
    AlignmentCount {
        /// Frames given.
        frames: usize,
        /// Alignments given.
        alignments: usize,
    },
    /// An alignment is not in the body model's topology.
    #[error("frame {frame}: the alignment has {got} vertices, the body model {expected}")]
    AlignmentSize {
        /// The frame.
        frame: usize,
        /// The model's vertex count.
        expected: usize,
        /// The alignment's vertex count.
        got: usize,
    },
    /// A frame's colours do not match its points.
    #[error("frame {frame}: {colours} colours for {points} points")]
    ColourCount {
        /// The frame.
        frame: usize,
        /// Points in the frame.
        points: usize,
        /// Colours given.
        colours: usize,
    },
    /// An alignment cannot be indexed (non-finite vertices).
    #[error("frame {frame}: {source}")]
    Alignment {
        /// The frame.
        frame: usize,
        /// The geometry error.
        source: GeometryError,
    },
    /// The body model's mesh cannot be used (no triangles).
    #[error("the body model's mesh: {0}")]
    ModelMesh(GeometryError),
    /// An option is out of range.
    #[error("invalid segmentation option: {0}")]
    Option(String),
}
