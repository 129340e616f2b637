//! Ties scan points to alignment vertices: each point to its nearest vertex (section 4.1's
//! "propagated to the scan points by nearest distance"), unless it lies farther than a cut-off
//! (floor patches and stray points away from the body stay unattached).

use super::error::SegmentError;
use crate::geometry::{morton_order, NearestVertex, VertexIndex};
use glam::DVec3;

/// The vertex of an unattached point.
pub const UNATTACHED: u32 = u32::MAX;

/// Points tied to vertices, in the points' order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Attachment {
    /// Each point's nearest vertex, or [`UNATTACHED`].
    pub vertex: Vec<u32>,
    /// Each point's distance to that vertex (metres; infinite when unattached).
    pub distance: Vec<f32>,
}

/// For every point, its nearest alignment vertex, or [`UNATTACHED`] when that vertex is farther
/// than `max_distance` (or the point is not finite). Queries run in Morton order so each one
/// warm-starts from a nearby answer; the result is in the points' own order. `frame` names the
/// frame in errors.
pub fn attach_points(
    points: &[DVec3],
    alignment: &[DVec3],
    max_distance: f64,
    frame: usize,
) -> Result<Attachment, SegmentError> {
    let index =
        VertexIndex::new(alignment).map_err(|source| SegmentError::Alignment { frame, source })?;
    let order = morton_order(points);
    let queries: Vec<DVec3> = order.iter().map(|&i| points[i as usize]).collect();
    let mut nearest: Vec<Option<NearestVertex>> = vec![None; queries.len()];
    index.nearest_vertices(&queries, &mut nearest);
    let limit = max_distance * max_distance;
    let mut vertex = vec![UNATTACHED; points.len()];
    let mut distance = vec![f32::INFINITY; points.len()];
    for (&i, n) in order.iter().zip(&nearest) {
        if let Some(n) = n.filter(|n| n.distance_squared <= limit) {
            vertex[i as usize] = n.vertex;
            distance[i as usize] = n.distance_squared.sqrt() as f32;
        }
    }
    Ok(Attachment { vertex, distance })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_within_the_cut_off() {
        let alignment = [DVec3::ZERO, DVec3::X, DVec3::Y];
        let points = [
            DVec3::new(0.9, 0.05, 0.0),
            DVec3::new(0.0, 0.1, 0.0),
            DVec3::new(5.0, 5.0, 5.0),
            DVec3::NAN,
            DVec3::new(0.1, 0.95, 0.0),
        ];
        let a = attach_points(&points, &alignment, 0.5, 0).unwrap();
        assert_eq!(a.vertex, vec![1, 0, UNATTACHED, UNATTACHED, 2]);
        assert!((a.distance[1] - 0.1).abs() < 1e-6 && a.distance[2].is_infinite());
        let bad = [DVec3::ZERO, DVec3::INFINITY];
        assert!(matches!(
            attach_points(&points, &bad, 0.5, 3),
            Err(SegmentError::Alignment { frame: 3, .. })
        ));
    }
}
