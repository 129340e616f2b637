//! Closest points for many queries at once: spatially coherent queries share one traversal.
//!
//! Consecutive queries (scan order or Morton order) are grouped while they stay within a few
//! triangle spacings of each other. The group's first query is answered by a normal search; every
//! other query gets an exact upper bound from its own hint (last iteration's triangle) or from
//! the first query's triangle. One box-to-box traversal then collects the leaves that can come
//! within the largest bound of the group's box, and each query scans those leaves' boxes four at
//! a time. Queries whose bound is too large for the group (far outliers) search on their own.
//! Answers are exactly those of [`SurfaceIndex::closest_point`].

use glam::{DVec3, Vec4};

use super::bvh_nearest::{prune_slack, prune_threshold, LeafCandidates, TraversalStack};
use super::nearest::{ClosestPoint, Search};
use super::surface_index::SurfaceIndex;

/// Most queries in one group.
const GROUP_SIZE: usize = 32;

/// Largest extent of a group and largest bound a grouped query may have, in mean edge lengths.
const GROUP_REACH: f64 = 3.0;

impl SurfaceIndex {
    /// Closest points for a batch of queries, in order, into `results` (same length).
    ///
    /// Each entry of `results` that already holds a result (e.g. from the previous optimiser
    /// iteration for the same scan point) warm-starts its query. Spatially coherent queries
    /// (scan order, or [`super::morton::morton_order`]) share work, so keep the scan points in
    /// such an order. Answers never depend on the hints or the order. To run in parallel, split
    /// `queries` and `results` into matching chunks.
    pub fn closest_points(&self, queries: &[DVec3], results: &mut [Option<ClosestPoint>]) {
        let n = queries.len().min(results.len());
        let mut stack = TraversalStack::default();
        let mut candidates = LeafCandidates::default();
        // (query index, search, answered already)
        let mut members: Vec<(usize, Search, bool)> = Vec::with_capacity(GROUP_SIZE);
        // Groups span a few triangle spacings; a query whose bound reaches farther searches alone.
        let reach = GROUP_REACH * self.spacing;
        let mut previous: Option<u32> = None;
        let mut start = 0;
        while start < n {
            let end = start + group_len(&queries[start..n], reach);
            for k in start..end {
                let q = queries[k];
                if !q.is_finite() {
                    results[k] = None;
                    continue;
                }
                let mut search = Search::new(self, q);
                let leader = members.is_empty();
                if let Some(hint) = results[k].map(|r| r.triangle).or(previous) {
                    search.offer_triangle(self, hint);
                }
                let alone = leader || search.bound > reach * reach;
                if alone {
                    search.traverse(self, &mut stack);
                    if leader {
                        previous = search.best_triangle().or(previous);
                    }
                }
                members.push((k, search, alone));
            }
            let (mut lo, mut hi, mut radius2) = (DVec3::INFINITY, DVec3::NEG_INFINITY, 0.0f64);
            let mut pending = false;
            for (_, search, _) in members.iter().filter(|(_, _, done)| !done) {
                lo = lo.min(search.query());
                hi = hi.max(search.query());
                radius2 = radius2.max(search.bound);
                pending = true;
            }
            if pending {
                self.bvh
                    .leaves_near_box(lo, hi, radius2.sqrt(), &mut stack, &mut candidates);
                for (_, search, _) in members.iter_mut().filter(|(_, _, done)| !done) {
                    self.scan_candidates(search, &candidates);
                }
            }
            for (k, search, _) in members.drain(..) {
                previous = search.best_triangle().or(previous);
                results[k] = search.finish(self);
            }
            start = end;
        }
    }

    /// Completes `search` over the collected leaves: their boxes four at a time, then the leaves
    /// that may beat the bound.
    fn scan_candidates(&self, search: &mut Search, candidates: &LeafCandidates) {
        let q = search.query();
        let qv = q.as_vec3();
        let q4 = [Vec4::splat(qv.x), Vec4::splat(qv.y), Vec4::splat(qv.z)];
        let slack = prune_slack(q.abs().max_element());
        let mut limit = Vec4::splat(prune_threshold(search.bound, slack));
        for chunk in 0..candidates.leaves.len() {
            let (min, max) = (&candidates.min[chunk], &candidates.max[chunk]);
            let axis = |a: usize| {
                let (min, max) = (Vec4::from_array(min[a]), Vec4::from_array(max[a]));
                (min - q4[a]).max(q4[a] - max).max(Vec4::ZERO)
            };
            let (dx, dy, dz) = (axis(0), axis(1), axis(2));
            let mut hits = (dx * dx + dy * dy + dz * dz).cmple(limit).bitmask();
            while hits != 0 {
                let lane = hits.trailing_zeros() as usize;
                hits &= hits - 1;
                let bound = search.visit_leaf(self, candidates.leaves[chunk][lane] as usize);
                limit = Vec4::splat(prune_threshold(bound, slack));
            }
        }
    }
}

/// How many of the leading `queries` form a group: at most [`GROUP_SIZE`], with a bounding box
/// whose diagonal stays within `reach` (non-finite queries do not count against the box).
fn group_len(queries: &[DVec3], reach: f64) -> usize {
    let (mut lo, mut hi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
    for (k, q) in queries.iter().take(GROUP_SIZE).enumerate() {
        if !q.is_finite() {
            continue;
        }
        let (l, h) = (lo.min(*q), hi.max(*q));
        if k > 0 && l.distance(h) > reach {
            return k;
        }
        (lo, hi) = (l, h);
    }
    queries.len().min(GROUP_SIZE)
}
