//! Ties scan points to alignment vertices through the closest point of the alignment's surface:
//! each point goes to the corner of the closest triangle that carries the most weight, and keeps
//! its distance to the surface. Points farther than a cut-off (stray points away from the body)
//! and points on the floor (less than a margin above the alignment's lowest point, +Y being up)
//! stay unattached.
//!
//! The closest surface point rather than the nearest vertex: the body model's vertices are
//! sparse on the torso and limbs (several centimetres apart), so a point's nearest vertex can
//! lie across a gap (arm to torso) and its distance to it says little about whether the point
//! lies on the surface.

use super::error::SegmentError;
use crate::geometry::{morton_order, ClosestPoint, SurfaceIndex, TriMesh};
use glam::DVec3;

/// The vertex of an unattached point.
pub const UNATTACHED: u32 = u32::MAX;

/// Points tied to vertices, in the points' order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Attachment {
    /// Each point's vertex, or [`UNATTACHED`].
    pub vertex: Vec<u32>,
    /// Each point's distance to the alignment's surface (metres), also for the points left
    /// unattached for being too far; infinite for the floor's and non-finite points.
    pub distance: Vec<f32>,
}

/// Attaches the points of every frame (`points[k]`) to that frame's alignment
/// (`alignments[k]`, a mesh with `triangles`), leaving unattached the points farther than
/// `max_distance` from the surface (their distance is kept), lower than `floor_margin` above
/// the alignment's lowest vertex (the floor; `None` keeps them), and non-finite ones. One
/// surface index serves the whole sequence (refitted per frame); queries run in Morton order,
/// results are in the points' order.
pub fn attach_sequence(
    points: &[&[DVec3]],
    alignments: &[&[DVec3]],
    triangles: &[[u32; 3]],
    max_distance: f64,
    floor_margin: Option<f64>,
) -> Result<Vec<Attachment>, SegmentError> {
    let mut index: Option<SurfaceIndex> = None;
    let mut out = Vec::with_capacity(points.len());
    for (k, (&frame, &alignment)) in points.iter().zip(alignments).enumerate() {
        let error = |source| SegmentError::Alignment { frame: k, source };
        match index.as_mut() {
            Some(index) => {
                index.set_positions(alignment).map_err(error)?;
            }
            None => {
                let mesh = TriMesh::new(alignment.to_vec(), triangles.to_vec()).map_err(error)?;
                index = Some(SurfaceIndex::new(mesh).map_err(error)?);
            }
        }
        let index = index.as_ref().expect("built above");
        let lowest = alignment.iter().map(|p| p.y).fold(f64::INFINITY, f64::min);
        let floor = floor_margin.map(|m| lowest + m);
        out.push(attach_frame(frame, index, max_distance, floor));
    }
    Ok(out)
}

/// One frame's attachment against an index at that frame's positions; points below height
/// `floor` are left out.
fn attach_frame(
    points: &[DVec3],
    index: &SurfaceIndex,
    max_distance: f64,
    floor: Option<f64>,
) -> Attachment {
    let order = morton_order(points);
    let queries: Vec<DVec3> = order.iter().map(|&i| points[i as usize]).collect();
    let mut closest: Vec<Option<ClosestPoint>> = vec![None; queries.len()];
    index.closest_points(&queries, &mut closest);
    let triangles = index.mesh().triangles();
    let limit = max_distance * max_distance;
    let mut vertex = vec![UNATTACHED; points.len()];
    let mut distance = vec![f32::INFINITY; points.len()];
    let above_floor = |p: DVec3| floor.is_none_or(|h| p.y >= h);
    for (&i, c) in order.iter().zip(&closest) {
        let point = points[i as usize];
        let Some(c) = c.filter(|_| above_floor(point)) else {
            continue;
        };
        distance[i as usize] = c.distance() as f32;
        if c.distance_squared <= limit {
            let corners = triangles[c.triangle as usize];
            let b = c.barycentric.to_array();
            // The heaviest corner (the first on ties).
            let heaviest = (1..3).fold(0, |best, j| if b[j] > b[best] { j } else { best });
            vertex[i as usize] = corners[heaviest];
        }
    }
    Attachment { vertex, distance }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_corner_within_the_cut_off() {
        // Two triangles forming the unit square in z = 0.
        let square = [DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.0), DVec3::Y];
        let triangles = [[0, 1, 2], [0, 2, 3]];
        let points = [
            DVec3::new(0.9, 0.05, 0.1),
            DVec3::new(0.1, 0.2, -0.1),
            DVec3::new(5.0, 5.0, 5.0),
            DVec3::NAN,
            DVec3::new(0.1, 0.95, 0.0),
        ];
        let moved: Vec<DVec3> = square.iter().map(|p| *p + DVec3::Z).collect();
        let both = [points.as_slice(), points.as_slice()];
        let a = attach_sequence(&both, &[&square, &moved], &triangles, 0.5, None).unwrap();
        assert_eq!(a[0].vertex, vec![1, 0, UNATTACHED, UNATTACHED, 3]);
        assert!((a[0].distance[0] - 0.1).abs() < 1e-6);
        // Too far to attach, with its distance kept (to the corner (1, 1, 0)); NaN has none.
        assert!((a[0].distance[2] - 57f32.sqrt()).abs() < 1e-5 && a[0].distance[3].is_infinite());
        // Frame 1's square is a metre up: everything is too far.
        assert!(a[1].vertex.iter().all(|&v| v == UNATTACHED));
        // A floor at the square's lowest corner (y = 0) plus 0.1: points below it are left out.
        let a = attach_sequence(&[&points], &[&square], &triangles, 0.5, Some(0.1)).unwrap();
        assert_eq!(a[0].vertex, vec![UNATTACHED, 0, UNATTACHED, UNATTACHED, 3]);
        assert!(a[0].distance[0].is_infinite() && a[0].distance[2].is_finite());
        let bad = [DVec3::ZERO, DVec3::INFINITY, DVec3::X, DVec3::Y];
        assert!(matches!(
            attach_sequence(&both, &[&square, &bad], &triangles, 0.5, None),
            Err(SegmentError::Alignment { frame: 1, .. })
        ));
    }
}
