//! Registration error (section 6.2): for each ground-truth vertex, the Euclidean distance to its
//! closest point on the result surface S (exact point-to-triangle distances over a BVH, not
//! samples), summarised as RMS, mean, median and maximum; and the same distance signed by the
//! result's inside indicator (Eq. 4's delta), which says whether the result is too big or too small.

use super::EvalError;
use crate::geometry::{SurfaceIndex, TriMesh};
use glam::DVec3;
use serde::Serialize;

/// Summary of a set of distances (in the units of the meshes).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ErrorStats {
    /// Root mean square (the paper's Table 1 figure).
    pub rms: f64,
    /// Mean.
    pub mean: f64,
    /// Median.
    pub median: f64,
    /// Largest.
    pub max: f64,
    /// Number of distances.
    pub count: usize,
}

impl ErrorStats {
    /// Summarises `distances` (all zero for an empty set).
    pub fn new(distances: &[f64]) -> Self {
        let n = distances.len();
        if n == 0 {
            return Self {
                rms: 0.0,
                mean: 0.0,
                median: 0.0,
                max: 0.0,
                count: 0,
            };
        }
        let mut sorted = distances.to_vec();
        sorted.sort_by(f64::total_cmp);
        let median = if n % 2 == 1 {
            sorted[n / 2]
        } else {
            0.5 * (sorted[n / 2 - 1] + sorted[n / 2])
        };
        Self {
            rms: (sorted.iter().map(|d| d * d).sum::<f64>() / n as f64).sqrt(),
            mean: sorted.iter().sum::<f64>() / n as f64,
            median,
            max: sorted[n - 1],
            count: n,
        }
    }
}

/// Distance from each of `points` to `surface`, and the same signed: positive where the point
/// lies inside the surface (the surface stands outside it), negative outside.
fn surface_offsets(points: &[DVec3], surface: &SurfaceIndex) -> (Vec<f64>, Vec<f64>) {
    let mut closest = vec![None; points.len()];
    surface.closest_points(points, &mut closest);
    points
        .iter()
        .zip(&closest)
        .map(|(p, c)| {
            c.map_or((f64::INFINITY, f64::NAN), |c| {
                (c.distance(), -surface.signed_distance(*p, &c))
            })
        })
        .unzip()
}

/// The registration error of one result mesh against its ground truth.
#[derive(Clone, Debug, PartialEq)]
pub struct Registration {
    /// Per ground-truth vertex, its distance to the result surface.
    pub distances: Vec<f64>,
    /// Per ground-truth vertex, the distance signed: positive where the result stands outside
    /// the ground truth (the vertex is inside the result), negative where it sinks in.
    pub offsets: Vec<f64>,
    /// Summary of `distances`.
    pub stats: ErrorStats,
}

/// The registration error of `result` (a triangle mesh, any units) against the ground-truth
/// vertices `gt` (posed like the result, same frame and units), with signed offsets. `name`
/// labels errors.
pub fn registration(gt: &[DVec3], result: &TriMesh, name: &str) -> Result<Registration, EvalError> {
    if result.triangle_count() == 0 {
        return Err(EvalError::NoSurface(name.to_string()));
    }
    let index = SurfaceIndex::new(result.clone()).map_err(|e| EvalError::BadMesh {
        name: name.to_string(),
        reason: e.to_string(),
    })?;
    let (distances, offsets) = surface_offsets(gt, &index);
    let stats = ErrorStats::new(&distances);
    Ok(Registration {
        distances,
        offsets,
        stats,
    })
}

/// [`registration`] without the offsets: per-vertex distances and their summary.
pub fn registration_error(
    gt: &[DVec3],
    result: &TriMesh,
    name: &str,
) -> Result<(Vec<f64>, ErrorStats), EvalError> {
    registration(gt, result, name).map(|r| (r.distances, r.stats))
}
