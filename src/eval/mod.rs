//! The paper's evaluation (section 6.2): the "registration error" of an estimated body shape,
//! the distance from every vertex of the ground-truth body `T_GT` (posed like the result) to the
//! closest point of the result's surface, as an RMS in millimetres per frame and averaged
//! (Table 1), plus the mean joint position error where the result has joints.
//!
//! Plain computation on meshes (the command line reads the files): [`metric`] (exact
//! point-to-triangle distances), [`poser`] (posing `T_GT` to a result, the hook for the fitting
//! core's optimiser), [`joints`], [`regions`] (the error per body region, with its signed offset), [`report`]
//! (table and JSON), and [`segmentation`] (skin/cloth
//! labels against the synthetic ground truth).

pub mod joints;
pub mod metric;
pub mod poser;
pub mod regions;
pub mod report;
pub mod segmentation;

pub use metric::{registration, registration_error, ErrorStats, Registration};
pub use poser::{GroundTruthPoser, KnownPoses};
pub use regions::{vertex_regions, BodyRegion, RegionAccumulator, RegionStats};
pub use report::{EvalReport, FrameReport};
pub use segmentation::{vertex_majority_agreement, SegmentationScore};

use thiserror::Error;

/// Why an evaluation could not be done.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum EvalError {
    /// The result surface has no triangles (a point cloud cannot be measured against).
    #[error("{0}: the result has no triangles (the metric needs a surface)")]
    NoSurface(String),
    /// A mesh is malformed.
    #[error("{name}: {reason}")]
    BadMesh {
        /// Which mesh.
        name: String,
        /// Why.
        reason: String,
    },
    /// No posed ground truth for a frame and no way to pose it.
    #[error("{0}")]
    CannotPose(String),
}
