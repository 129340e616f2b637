//! Closest point on the mesh surface with the primitive it lies on: dist() of section 4.1.

use glam::{DVec3, Vec3, Vec4};

use super::bvh_nearest::TraversalStack;
use super::closest_point_triangle::{closest_point_triangle, TriangleProjection};
use super::feature::Feature;
use super::surface_index::SurfaceIndex;
use super::triangle_packet::PREFILTER_RELATIVE;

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
    fn answer(&self, index: &SurfaceIndex) -> ClosestPoint {
        let corners = index.mesh.triangles()[self.triangle as usize];
        ClosestPoint::from_projection(self.triangle, corners, self.projection)
    }

    fn better_than(&self, other: &Best) -> bool {
        self.projection.distance_squared < other.projection.distance_squared
            || (self.projection.distance_squared == other.projection.distance_squared
                && self.triangle < other.triangle)
    }
}

/// A BVH slot whose triangle passed the f32 prefilter, with its approximate squared distance.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Prefiltered {
    approx: f32,
    slot: u32,
}

/// One query's search: the exact best so far, its squared distance as the bound, and the f32
/// form of the query for the leaf prefilter.
pub(super) struct Search {
    query: DVec3,
    q32: Vec3,
    p4: [Vec4; 3],
    margin: f64,
    pub(super) bound: f64,
    /// [`Search::threshold`] of `bound`, kept in step with it.
    threshold: f32,
    best: Option<Best>,
}

impl Search {
    /// A search for a finite `query` with no candidate yet.
    pub(super) fn new(index: &SurfaceIndex, query: DVec3) -> Self {
        let q = query.as_vec3();
        Self {
            query,
            q32: q,
            p4: [Vec4::splat(q.x), Vec4::splat(q.y), Vec4::splat(q.z)],
            margin: PREFILTER_RELATIVE * (query.abs().max_element() + index.scale),
            bound: f64::INFINITY,
            threshold: f32::MAX,
            best: None,
        }
    }

    /// The query point.
    pub(super) fn query(&self) -> DVec3 {
        self.query
    }

    /// The triangle of the best candidate so far.
    pub(super) fn best_triangle(&self) -> Option<u32> {
        self.best.map(|b| b.triangle)
    }

    /// Evaluates mesh triangle `t` exactly (a warm start); out-of-range indices are ignored.
    pub(super) fn offer_triangle(&mut self, index: &SurfaceIndex, t: u32) {
        if (t as usize) < index.mesh.triangle_count() {
            let [a, b, c] = index.mesh.triangle_positions(t as usize);
            self.offer(t, closest_point_triangle(self.query, a, b, c));
        }
    }

    fn offer(&mut self, triangle: u32, projection: TriangleProjection) {
        let candidate = Best {
            triangle,
            projection,
        };
        if self.best.is_none_or(|b| candidate.better_than(&b)) {
            self.bound = projection.distance_squared;
            self.threshold = ((self.bound.sqrt() + self.margin).powi(2) as f32).min(f32::MAX);
            self.best = Some(candidate);
        }
    }

    /// The f32 threshold a prefiltered squared distance must not exceed to be evaluated.
    #[inline]
    fn threshold(&self) -> f32 {
        self.threshold
    }

    /// Evaluates BVH leaf `leaf`: the f32 packet distance of its triangles, then the exact f64
    /// closest point of those that may beat the bound, nearest first. Returns the new bound.
    pub(super) fn visit_leaf(&mut self, index: &SurfaceIndex, leaf: usize) -> f64 {
        if !self.disc_may_beat(index, leaf) {
            return self.bound;
        }
        let mut passed = [Prefiltered::default(); 4];
        let n = self.prefilter_leaf(index, leaf, &mut passed, 0);
        if n > 0 {
            self.evaluate(index, &passed[..n]);
        }
        self.bound
    }

    /// Writes the triangles of BVH leaf `leaf` whose f32 distance may beat the bound to
    /// `out[n..]` (room for four is needed) and returns the new count. Branch-free: every lane
    /// is written, and only those that pass advance the count.
    #[inline]
    pub(super) fn prefilter_leaf(
        &self,
        index: &SurfaceIndex,
        leaf: usize,
        out: &mut [Prefiltered],
        mut n: usize,
    ) -> usize {
        let approx = index.packets[leaf].distances_squared(self.p4);
        let slots = index.bvh.leaf_slots(leaf);
        let used = (1u32 << slots.len()) - 1;
        let hits = approx.cmple(Vec4::splat(self.threshold())).bitmask() & used;
        for (lane, &approx) in approx.to_array().iter().enumerate() {
            out[n] = Prefiltered {
                approx,
                slot: (slots.start + lane) as u32,
            };
            n += (hits >> lane & 1) as usize;
        }
        n
    }

    /// Evaluates prefiltered triangles exactly: the nearest first (so the exact bound tightens
    /// before the others are judged), then the rest that the bound has not since ruled out.
    pub(super) fn evaluate(&mut self, index: &SurfaceIndex, passed: &[Prefiltered]) {
        let Some(nearest) = passed
            .iter()
            .enumerate()
            .min_by(|(_, x), (_, y)| x.approx.total_cmp(&y.approx))
            .map(|(k, _)| k)
        else {
            return;
        };
        self.evaluate_one(index, passed[nearest]);
        for (k, &candidate) in passed.iter().enumerate() {
            if k != nearest {
                self.evaluate_one(index, candidate);
            }
        }
    }

    /// The exact closest point of a prefiltered triangle, if it may still beat the bound.
    #[inline]
    fn evaluate_one(&mut self, index: &SurfaceIndex, candidate: Prefiltered) {
        if candidate.approx > self.threshold() {
            return;
        }
        let triangle = index.slot_triangle[candidate.slot as usize];
        // The warm start's triangle was evaluated already.
        if self.best.is_some_and(|b| b.triangle == triangle) {
            return;
        }
        let [a, b, c] = index.slot_corners[candidate.slot as usize];
        self.offer(triangle, closest_point_triangle(self.query, a, b, c));
    }

    /// Whether BVH leaf `leaf`'s bounding disc may hold a triangle that beats the bound.
    #[inline]
    pub(super) fn disc_may_beat(&self, index: &SurfaceIndex, leaf: usize) -> bool {
        index.packets[leaf].lower_bound_squared(self.q32) <= self.threshold()
    }

    /// Completes the search with a BVH traversal from the current bound.
    pub(super) fn traverse(&mut self, index: &SurfaceIndex, stack: &mut TraversalStack) {
        let bound = self.bound;
        index.bvh.nearest(self.query, bound, stack, |leaf| {
            self.visit_leaf(index, leaf)
        });
    }

    /// The answer (falls back to brute force if the f32 tree found nothing, which only meshes
    /// with coordinates beyond f32's range can cause).
    pub(super) fn finish(self, index: &SurfaceIndex) -> Option<ClosestPoint> {
        match self.best {
            Some(b) => Some(b.answer(index)),
            None => index.closest_point_brute_force(self.query),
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
        let mut search = Search::new(self, query);
        if let Some(t) = hint {
            search.offer_triangle(self, t);
        }
        search.traverse(self, stack);
        search.finish(self)
    }

    /// Closest point by testing every triangle (the reference the BVH answer equals exactly).
    pub fn closest_point_brute_force(&self, query: DVec3) -> Option<ClosestPoint> {
        if !query.is_finite() {
            return None;
        }
        let mut search = Search::new(self, query);
        for t in 0..self.mesh.triangle_count() {
            search.offer_triangle(self, t as u32);
        }
        search.best.map(|b| b.answer(self))
    }
}
