//! The fusion scan (section 4.2, Fig. 2c): the union of every frame's unposed cloth alignment
//! `T_cloth^k` (already in the canonical pose), one point per alignment vertex and frame, with
//! each vertex's variance across frames (where the cloth moves: for display) and each point's
//! label from its frame's vertex labels and a weight for the surface its vertex stands for.
//!
//! The model's vertices are far from evenly spread (the default model's face and hands hold
//! about 60 % of them on a fifth of the surface), so a plain sum over the fusion points, unlike
//! one over a scanner's points, would let the face and hands outweigh the legs and torso
//! threefold. Each point is weighted by its vertex's area on the mean template instead.
//!
//! Only alignment vertices that the frame's scan observes (a scan point within
//! [`FusionScanOptions::max_support_distance`]) join the union: where the scan has no data
//! (armpits, crotch, soles, the inside of a skirt) the alignment is the coupling's smooth guess,
//! which may cut through the body and would carve it away.

use crate::fit::PointLabel;
use crate::geometry::{vertex_areas, VertexIndex};
use crate::model::normals::vertex_normals;
use crate::model::unpose::unpose_vertices;
use crate::model::{BodyModel, Pose, PosedBody, Template};
use glam::DVec3;

/// Which alignment vertices join the fusion scan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FusionScanOptions {
    /// A vertex joins when its frame's nearest scan point is this close (metres; infinite:
    /// every vertex, as in the paper).
    pub max_support_distance: f64,
    /// A frame's vertex leaves the union when, unposed, it lies more than this (metres) inside
    /// the median over the frames of that vertex's unposed positions (offsets along the mean
    /// template's normal): a frame whose pose is slightly off would otherwise carve its error
    /// into the shape through E_outside. Infinite: every observed vertex, as in the paper.
    /// 1 mm by default (`docs/pipeline.md`). It was 3 mm: on synthetic shortlong, 6 frames, all
    /// cloth, that took the detailed bodies from 8.1 to 3.8 mm (6 mm: 4.8). With today's poses
    /// 1 mm takes six 12 x 40k all-cloth sequences from 3.51 to 3.30 mm on average (the
    /// female-petite squat 4.09 -> 2.96) and leaves their colour fits within 0.04 mm.
    pub max_inward_offset: f64,
}

impl Default for FusionScanOptions {
    fn default() -> Self {
        Self {
            max_support_distance: 0.01,
            max_inward_offset: 0.001,
        }
    }
}

/// Clears `observed[k][v]` where frame k's template lies more than `max_inward` inside the
/// median of vertex v's positions over the frames (see
/// [`FusionScanOptions::max_inward_offset`]).
pub fn drop_inward_outliers(
    templates: &[Vec<DVec3>],
    triangles: &[[u32; 3]],
    max_inward: f64,
    observed: &mut [Vec<bool>],
) {
    if !max_inward.is_finite() || templates.len() < 3 {
        return;
    }
    let n = templates[0].len();
    let frames = templates.len() as f64;
    let mean: Vec<DVec3> = (0..n)
        .map(|v| templates.iter().map(|t| t[v]).sum::<DVec3>() / frames)
        .collect();
    let normals = vertex_normals(&mean, triangles);
    let mut offsets = Vec::with_capacity(templates.len());
    for v in 0..n {
        offsets.clear();
        offsets.extend(templates.iter().map(|t| (t[v] - mean[v]).dot(normals[v])));
        let mut sorted = offsets.clone();
        sorted.sort_by(f64::total_cmp);
        let median = sorted[sorted.len() / 2];
        for (k, d) in offsets.iter().enumerate() {
            if *d < median - max_inward {
                observed[k][v] = false;
            }
        }
    }
}

/// `S_Fu = {T_cloth^k}`: canonical-pose points (internal frame), frame after frame.
#[derive(Clone, Debug, PartialEq)]
pub struct FusionScan {
    /// The points.
    pub points: Vec<DVec3>,
    /// Their labels (the alignment vertices' labels of their frame).
    pub labels: Vec<PointLabel>,
    /// Each point's alignment vertex.
    pub point_vertex: Vec<u32>,
    /// Each point's frame (position among the fused frames).
    pub point_frame: Vec<u32>,
    /// Vertices per frame (the model's vertex count).
    pub vertices: usize,
    /// Number of fused frames.
    pub frames: usize,
    /// Per model vertex, the variance of its canonical position over the frames (m^2: the mean
    /// squared distance to its mean position; every frame counts).
    pub vertex_variance: Vec<f64>,
    /// Per model vertex, the weight of its points: its area on the mean unposed template over
    /// that area's mean over the points (so the points' weights average 1; all 1 without
    /// triangles).
    pub vertex_weight: Vec<f64>,
}

/// Per vertex of a posed alignment, whether a scan point lies within `max_distance`.
pub fn observed_vertices(
    posed_alignment: &[DVec3],
    scan_points: &[DVec3],
    max_distance: f64,
) -> Vec<bool> {
    if !max_distance.is_finite() {
        return vec![true; posed_alignment.len()];
    }
    let Ok(index) = VertexIndex::new(scan_points) else {
        return vec![false; posed_alignment.len()];
    };
    index
        .nearest_squared_distances(posed_alignment)
        .iter()
        .map(|&d2| d2 <= max_distance * max_distance)
        .collect()
}

impl FusionScan {
    /// The union of `templates` (each with one point per model vertex) labelled by
    /// `vertex_labels`, keeping the vertices where `observed` (one mask per template) is true,
    /// each point weighted by its vertex's area over the templates' shared `triangles` (empty:
    /// every point weighs 1).
    pub fn new(
        templates: &[&[DVec3]],
        triangles: &[[u32; 3]],
        vertex_labels: &[Vec<PointLabel>],
        observed: &[Vec<bool>],
    ) -> Result<Self, String> {
        let vertices = templates.first().map_or(0, |t| t.len());
        if templates.is_empty() || vertices == 0 {
            return Err("no alignment to fuse".into());
        }
        let matches = |l: usize| l == templates.len();
        if templates.iter().any(|t| t.len() != vertices)
            || !matches(vertex_labels.len())
            || !matches(observed.len())
            || vertex_labels.iter().any(|l| l.len() != vertices)
            || observed.iter().any(|m| m.len() != vertices)
        {
            return Err("templates, labels and masks do not match".into());
        }
        let n = templates.len() as f64;
        let mut mean = vec![DVec3::ZERO; vertices];
        for t in templates {
            for (m, p) in mean.iter_mut().zip(t.iter()) {
                *m += *p / n;
            }
        }
        let mut vertex_variance = vec![0.0; vertices];
        for t in templates {
            for ((v, m), p) in vertex_variance.iter_mut().zip(&mean).zip(t.iter()) {
                *v += (*p - *m).length_squared() / n;
            }
        }
        let mut scan = Self {
            points: Vec::new(),
            labels: Vec::new(),
            point_vertex: Vec::new(),
            point_frame: Vec::new(),
            vertices,
            frames: templates.len(),
            vertex_variance,
            vertex_weight: vec![1.0; vertices],
        };
        for (k, t) in templates.iter().enumerate() {
            for v in (0..vertices).filter(|&v| observed[k][v]) {
                scan.points.push(t[v]);
                scan.labels.push(vertex_labels[k][v]);
                scan.point_vertex.push(v as u32);
                scan.point_frame.push(k as u32);
            }
        }
        if scan.points.is_empty() {
            return Err("no alignment vertex is observed by its scan".into());
        }
        let area = vertex_areas(&mean, triangles);
        let total: f64 = scan.point_vertex.iter().map(|&v| area[v as usize]).sum();
        let mean_area = total / scan.points.len() as f64;
        if mean_area > 0.0 && mean_area.is_finite() {
            scan.vertex_weight = area.iter().map(|a| a / mean_area).collect();
        }
        Ok(scan)
    }

    /// The fusion scan of posed alignments (the model's topology), each unposed to the
    /// canonical pose with its frame's `poses[k]` and the shared shape `beta` (section 4.2: "all
    /// cloth alignment templates live in a common unposed space"), labelled and masked as in
    /// [`FusionScan::new`], less the inward outliers of [`drop_inward_outliers`].
    pub fn unposed(
        model: &BodyModel,
        posed_alignments: &[&[DVec3]],
        poses: &[&Pose],
        beta: &[f64],
        vertex_labels: &[Vec<PointLabel>],
        observed: &[Vec<bool>],
        max_inward_offset: f64,
    ) -> Result<Self, String> {
        if poses.len() != posed_alignments.len() || observed.len() != posed_alignments.len() {
            return Err("one pose per alignment expected".into());
        }
        let templates: Vec<Vec<DVec3>> = posed_alignments
            .iter()
            .zip(poses)
            .map(|(a, pose)| {
                let body = PosedBody::new(model, Template::Model, beta, pose);
                unpose_vertices(model, &body, a)
            })
            .collect();
        let mut observed = observed.to_vec();
        if templates.iter().all(|t| t.len() == model.n_vertices())
            && observed.iter().all(|m| m.len() == model.n_vertices())
        {
            drop_inward_outliers(
                &templates,
                &model.data().triangles,
                max_inward_offset,
                &mut observed,
            );
        }
        let refs: Vec<&[DVec3]> = templates.iter().map(Vec::as_slice).collect();
        Self::new(&refs, &model.data().triangles, vertex_labels, &observed)
    }

    /// Each point's variance (its vertex's).
    pub fn point_variance(&self) -> impl Iterator<Item = f64> + '_ {
        self.point_vertex
            .iter()
            .map(|&v| self.vertex_variance[v as usize])
    }

    /// Each point's weight (its vertex's), for [`crate::fit::FitScan::with_point_weights`].
    pub fn point_weights(&self) -> impl Iterator<Item = f64> + '_ {
        self.point_vertex
            .iter()
            .map(|&v| self.vertex_weight[v as usize])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn union_variance_and_observed_vertices() {
        let a = [DVec3::ZERO, DVec3::X];
        let b = [DVec3::new(0.0, 0.2, 0.0), DVec3::X];
        let labels = vec![
            vec![PointLabel::Skin, PointLabel::Cloth],
            vec![PointLabel::Cloth, PointLabel::Cloth],
        ];
        let all = vec![vec![true; 2]; 2];
        let f = FusionScan::new(&[&a, &b], &[], &labels, &all).unwrap();
        assert_eq!(f.points.len(), 4);
        assert_eq!(f.frames, 2);
        assert_eq!(f.labels[0], PointLabel::Skin);
        assert!((f.vertex_variance[0] - 0.01).abs() < 1e-12);
        assert_eq!(f.vertex_variance[1], 0.0);
        let pv: Vec<f64> = f.point_variance().collect();
        assert_eq!(pv[2], pv[0]);
        let some = vec![vec![true, false], vec![false, true]];
        let g = FusionScan::new(&[&a, &b], &[], &labels, &some).unwrap();
        assert_eq!(g.points, [a[0], b[1]]);
        assert_eq!((g.point_vertex[1], g.point_frame[1]), (1, 1));
        assert!(FusionScan::new(&[&a, &b[..1]], &[], &labels, &all).is_err());
        assert!(FusionScan::new(&[], &[], &[], &[]).is_err());
        let none = vec![vec![false; 2]; 2];
        assert!(FusionScan::new(&[&a, &b], &[], &labels, &none).is_err());
        // Without triangles every point weighs 1.
        assert!(f.point_weights().all(|w| w == 1.0));
    }

    #[test]
    fn points_weigh_as_much_surface_as_their_vertex_holds() {
        // A unit square of two triangles: vertices 0 and 2 touch both, 1 and 3 one each.
        let square = [DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.0), DVec3::Y];
        let triangles = [[0, 1, 2], [0, 2, 3]];
        let labels = vec![vec![PointLabel::Cloth; 4]];
        let f = FusionScan::new(&[&square], &triangles, &labels, &[vec![true; 4]]).unwrap();
        let expected = [4.0 / 3.0, 2.0 / 3.0, 4.0 / 3.0, 2.0 / 3.0];
        let weights: Vec<f64> = f.point_weights().collect();
        for (w, e) in weights.iter().zip(expected) {
            assert!((w - e).abs() < 1e-12, "{weights:?}");
        }
        // The weights average 1 over the points kept.
        let f = FusionScan::new(
            &[&square],
            &triangles,
            &labels,
            &[vec![true, true, false, false]],
        )
        .unwrap();
        let weights: Vec<f64> = f.point_weights().collect();
        assert!((weights.iter().sum::<f64>() - 2.0).abs() < 1e-12);
        assert!(weights[0] > weights[1]);
    }

    #[test]
    fn inward_outliers_leave_the_union() {
        let tri = [[0u32, 1, 2]];
        let base = vec![DVec3::ZERO, DVec3::X, DVec3::Y];
        let shift = |dz: f64| base.iter().map(|p| *p + DVec3::Z * dz).collect::<Vec<_>>();
        let normal_z = crate::model::normals::vertex_normals(&base, &tri)[0]
            .z
            .signum();
        let templates = vec![
            shift(0.0),
            shift(0.0),
            shift(-0.005 * normal_z),
            shift(0.005 * normal_z),
        ];
        let mut observed = vec![vec![true; 3]; 4];
        drop_inward_outliers(&templates, &tri, 0.003, &mut observed);
        assert_eq!(observed[2], [false; 3]);
        assert!(observed[0]
            .iter()
            .chain(&observed[1])
            .chain(&observed[3])
            .all(|&o| o));
        let mut all = vec![vec![true; 3]; 4];
        drop_inward_outliers(&templates, &tri, f64::INFINITY, &mut all);
        assert!(all.iter().flatten().all(|&o| o));
    }

    #[test]
    fn observed_means_a_scan_point_nearby() {
        let verts = [DVec3::ZERO, DVec3::X];
        let scan = [DVec3::new(0.0, 0.005, 0.0)];
        assert_eq!(observed_vertices(&verts, &scan, 0.01), [true, false]);
        assert_eq!(
            observed_vertices(&verts, &scan, f64::INFINITY),
            [true, true]
        );
    }
}
