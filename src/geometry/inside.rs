//! The inside indicator delta_i of Eq. 4 and the signed distance (Fig. 4's x-axis).

use glam::DVec3;

use super::nearest::ClosestPoint;
use super::surface_index::SurfaceIndex;

impl SurfaceIndex {
    /// The normal at a closest point's feature: face normal, edge pseudo-normal (normalised sum
    /// of the faces' normals) or angle-weighted vertex pseudo-normal.
    ///
    /// Panics when the normals are stale (after [`SurfaceIndex::refit_positions`]).
    pub fn normal_at(&self, closest: &ClosestPoint) -> DVec3 {
        self.normals()
            .at(&self.topology, closest.triangle, closest.feature)
    }

    /// delta_i of Eq. 4: whether `query` is inside the mesh, i.e. the angle between the normal at
    /// its closest point and the vector from the closest point to `query` exceeds 90 degrees.
    ///
    /// A point on the surface (or a feature without a normal) counts as outside. Exact for a
    /// closed, consistently oriented mesh; near an open boundary the nearest faces decide.
    pub fn is_inside(&self, query: DVec3, closest: &ClosestPoint) -> bool {
        (query - closest.point).dot(self.normal_at(closest)) < 0.0
    }

    /// Signed distance of `query`: dist(s, M), negative inside (see [`SurfaceIndex::is_inside`]).
    pub fn signed_distance(&self, query: DVec3, closest: &ClosestPoint) -> f64 {
        if self.is_inside(query, closest) {
            -closest.distance()
        } else {
            closest.distance()
        }
    }
}
