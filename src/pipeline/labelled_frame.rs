//! One aligned frame with its skin/cloth labels, as the per-frame stages after the
//! segmentation see it (model-only poses, the poses on the fusion shape, tracking).

use super::alignment::FrameAlignment;
use super::segmentation::set_skin_weights;
use crate::fit::{FitError, FitScan, PointLabel, SkinWeightOptions};
use crate::geometry::TriMesh;
use crate::model::BodyModel;
use glam::DVec3;

/// An aligned frame's scan points with their labels, and its cloth alignment with the labels
/// of its vertices.
#[derive(Clone, Copy, Debug)]
pub struct LabelledFrame<'a> {
    /// The scan points (internal frame).
    pub points: &'a [DVec3],
    /// The height of the dropped floor they stood on (`FitScan::ground`).
    pub ground: Option<f64>,
    /// Skin or cloth per point.
    pub labels: &'a [PointLabel],
    /// Skin or cloth per alignment vertex.
    pub vertex_labels: &'a [PointLabel],
    /// The frame's cloth alignment.
    pub alignment: &'a FrameAlignment,
}

impl LabelledFrame<'_> {
    /// The frame's scan (about `subsample` of its points, or every point with `None`) with g
    /// (Eq. 3) of its skin points over the posed alignment.
    pub fn weighted_scan(
        &self,
        model: &BodyModel,
        skin_weight: &SkinWeightOptions,
        subsample: Option<usize>,
    ) -> Result<FitScan, FitError> {
        let mut scan = FitScan::new(self.points, Some(self.labels))?.with_ground(self.ground);
        if let Some(count) = subsample {
            scan = scan.subsample(count);
        }
        if scan.skin_count() > 0 {
            let mesh = TriMesh::new(self.alignment.posed.clone(), model.data().triangles.clone())?;
            set_skin_weights(&mut scan, &mesh, self.vertex_labels, skin_weight)?;
        }
        Ok(scan)
    }
}
