//! Closest point on the mesh surface with the primitive it lies on: dist() of section 4.1.

use glam::DVec3;

use super::bvh::TraversalStack;
use super::closest_point_triangle::{closest_point_triangle, TriangleProjection};
use super::feature::Feature;
use super::surface_index::SurfaceIndex;

/// The closest point of the mesh to a query point s: dist(s, M) of Eq. 3 and 4 and everything its
/// analytic derivative needs.
///
/// With q = sum_i b_i v_i (`barycentric` b over the corners v_i of `triangle`, zero on corners
/// outside `feature`), d = |s - q| and n = (s - q) / d, the derivatives hold in all three cases
/// (face, edge, vertex) because q minimises |s - q| over the triangle:
/// d(dist)/ds = n and d(dist)/dv_i = -b_i n; for the squared distance 2(s - q) and -2 b_i (s - q).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosestPoint {
    /// The triangle holding the closest point (for edges and vertices: one of those touching it,
    /// the lowest-numbered among equally close ones).
    pub triangle: u32,
    /// The face, edge or vertex holding the closest point.
    pub feature: Feature,
    /// Weights of `triangle`'s corners (in its index order); zero on corners not in `feature`.
    pub barycentric: DVec3,
    /// The closest point q.
    pub point: DVec3,
    /// |s - q|^2.
    pub distance_squared: f64,
}

impl ClosestPoint {
    /// dist(s, M) = |s - q|.
    pub fn distance(&self) -> f64 {
        self.distance_squared.sqrt()
    }

    fn from_projection(triangle: u32, corners: [u32; 3], projection: TriangleProjection) -> Self {
        Self {
            triangle,
            feature: Feature::from_triangle(triangle, corners, projection.feature),
            barycentric: projection.barycentric,
            point: projection.point,
            distance_squared: projection.distance_squared,
        }
    }
}

/// Best candidate so far: the lowest squared distance, ties broken by the lower triangle index
/// (so the answer does not depend on traversal order).
#[derive(Clone, Copy)]
struct Best {
    triangle: u32,
    projection: TriangleProjection,
}

impl Best {
    fn offer(best: &mut Option<Best>, triangle: u32, projection: TriangleProjection) {
        let better = match best {
            None => true,
            Some(b) => {
                projection.distance_squared < b.projection.distance_squared
                    || (projection.distance_squared == b.projection.distance_squared
                        && triangle < b.triangle)
            }
        };
        if better {
            *best = Some(Best {
                triangle,
                projection,
            });
        }
    }
}

impl SurfaceIndex {
    /// Closest point of the mesh to `query` (exact in f64); `None` only for a non-finite query.
    pub fn closest_point(&self, query: DVec3) -> Option<ClosestPoint> {
        self.closest_point_with(query, None, &mut TraversalStack::default())
    }

    /// Closest point of the mesh to `query`, warm-started from `hint` (e.g. last iteration's
    /// triangle for this point): its exact distance is the initial search bound. The answer is the
    /// same as without a hint; a good hint only makes it faster. An out-of-range hint is ignored.
    pub fn closest_point_with(
        &self,
        query: DVec3,
        hint: Option<u32>,
        stack: &mut TraversalStack,
    ) -> Option<ClosestPoint> {
        if !query.is_finite() {
            return None;
        }
        let triangles = self.mesh.triangles();
        let mut best: Option<Best> = None;
        let mut bound = f64::INFINITY;
        if let Some(t) = hint.filter(|&t| (t as usize) < triangles.len()) {
            let [a, b, c] = self.mesh.triangle_positions(t as usize);
            let projection = closest_point_triangle(query, a, b, c);
            bound = projection.distance_squared;
            Best::offer(&mut best, t, projection);
        }
        self.bvh.nearest(query, &mut bound, stack, |slot, bound| {
            let [a, b, c] = self.slot_corners[slot];
            let projection = closest_point_triangle(query, a, b, c);
            if projection.distance_squared <= *bound {
                *bound = projection.distance_squared;
                Best::offer(&mut best, self.slot_triangle[slot], projection);
            }
        });
        best.map(|b| {
            ClosestPoint::from_projection(b.triangle, triangles[b.triangle as usize], b.projection)
        })
    }

    /// Closest points for a batch of queries, in order, into `results` (same length).
    ///
    /// Each entry of `results` that already holds a result (e.g. from the previous optimiser
    /// iteration for the same scan point) warm-starts its query; an empty entry is warm-started
    /// from the previous query's answer, which pays off when queries are spatially coherent (scan
    /// order, or [`super::morton::morton_order`]). Answers never depend on the hints. To run in
    /// parallel, split `queries` and `results` into matching chunks.
    pub fn closest_points(&self, queries: &[DVec3], results: &mut [Option<ClosestPoint>]) {
        let mut stack = TraversalStack::default();
        let mut previous: Option<u32> = None;
        for (query, result) in queries.iter().zip(results.iter_mut()) {
            let hint = result.map(|r| r.triangle).or(previous);
            *result = self.closest_point_with(*query, hint, &mut stack);
            previous = result.map(|r| r.triangle).or(previous);
        }
    }

    /// Closest point by testing every triangle (the reference the BVH answer equals exactly).
    pub fn closest_point_brute_force(&self, query: DVec3) -> Option<ClosestPoint> {
        if !query.is_finite() {
            return None;
        }
        let mut best: Option<Best> = None;
        for t in 0..self.mesh.triangle_count() {
            let [a, b, c] = self.mesh.triangle_positions(t);
            Best::offer(&mut best, t as u32, closest_point_triangle(query, a, b, c));
        }
        let triangles = self.mesh.triangles();
        best.map(|b| {
            ClosestPoint::from_projection(b.triangle, triangles[b.triangle as usize], b.projection)
        })
    }
}
