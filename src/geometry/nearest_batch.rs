//! Closest points for many queries at once: spatially coherent queries share one traversal.
//!
//! Consecutive queries (scan order or Morton order) are grouped while they stay within a few
//! triangle spacings of each other. A group's first query is answered by a normal search unless
//! it has a hint of its own; every other query gets an exact upper bound from its own hint (last
//! iteration's triangle) or from the answer before it. One box-to-box traversal then collects
//! the leaves that can come within the largest bound of the group's box, and each query scans
//! those leaves' boxes four at a time. Queries whose bound is too large for the group (far
//! outliers) search on their own. Answers are exactly those of [`SurfaceIndex::closest_point`].

use glam::{DVec3, Vec4};

use super::bvh_nearest::{prune_slack, prune_threshold, LeafCandidates, TraversalStack};
use super::nearest::{ClosestPoint, Prefiltered, Search};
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
        let mut scratch = ScanScratch::default();
        let mut members: Vec<Member> = Vec::with_capacity(GROUP_SIZE);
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
                let own_hint = results[k].map(|r| r.triangle);
                // A group's first query searches alone unless it has a hint of its own.
                let leader = members.is_empty() && own_hint.is_none();
                if let Some(hint) = own_hint.or(previous) {
                    search.offer_triangle(self, hint);
                }
                let done = leader || search.bound > reach * reach;
                if done {
                    search.traverse(self, &mut stack);
                    if leader {
                        previous = search.best_triangle().or(previous);
                    }
                }
                members.push(Member {
                    index: k,
                    search,
                    done,
                    hinted: own_hint.is_some(),
                });
            }
            let (mut lo, mut hi, mut radius2) = (DVec3::INFINITY, DVec3::NEG_INFINITY, 0.0f64);
            let mut pending = false;
            for m in members.iter().filter(|m| !m.done) {
                lo = lo.min(m.search.query());
                hi = hi.max(m.search.query());
                radius2 = radius2.max(m.search.bound);
                pending = true;
            }
            if pending {
                self.bvh
                    .leaves_near_box(lo, hi, radius2.sqrt(), &mut stack, &mut candidates);
                // Without hints of their own, members also start from the answer just before
                // them (a neighbour, tighter than the leader's).
                let mut last = previous;
                for m in members.iter_mut() {
                    if !m.done {
                        if let Some(t) =
                            last.filter(|&t| !m.hinted && m.search.best_triangle() != Some(t))
                        {
                            m.search.offer_triangle(self, t);
                        }
                        self.scan_candidates(&mut m.search, &candidates, &mut scratch);
                    }
                    last = m.search.best_triangle().or(last);
                }
            }
            for m in members.drain(..) {
                previous = m.search.best_triangle().or(previous);
                results[m.index] = m.search.finish(self);
            }
            start = end;
        }
    }

    /// Completes `search` over the collected leaves in branch-free passes where it can: the
    /// leaves whose boxes are within the bound, their triangles that pass the f32 prefilter,
    /// then the exact evaluation of those, nearest first.
    fn scan_candidates(
        &self,
        search: &mut Search,
        candidates: &LeafCandidates,
        scratch: &mut ScanScratch,
    ) {
        let q = search.query();
        let qv = q.as_vec3();
        let q4 = [Vec4::splat(qv.x), Vec4::splat(qv.y), Vec4::splat(qv.z)];
        let limit = Vec4::splat(prune_threshold(
            search.bound,
            prune_slack(q.abs().max_element()),
        ));
        let near = &mut scratch.leaves;
        near.resize(4 * candidates.leaves.len(), 0);
        let mut n_near = 0;
        for ((min, max), leaves) in candidates
            .min
            .iter()
            .zip(&candidates.max)
            .zip(&candidates.leaves)
        {
            let axis = |a: usize| {
                let (min, max) = (Vec4::from_array(min[a]), Vec4::from_array(max[a]));
                (min - q4[a]).max(q4[a] - max).max(Vec4::ZERO)
            };
            let (dx, dy, dz) = (axis(0), axis(1), axis(2));
            let hits = (dx * dx + dy * dy + dz * dz).cmple(limit).bitmask();
            for (lane, &leaf) in leaves.iter().enumerate() {
                near[n_near] = leaf;
                n_near += (hits >> lane & 1) as usize;
            }
        }
        // No disc test here: on the warm batch it cost more than the packets it saved (stop 34:
        // 0.92 of the time without it, median of 7 alternating pairs).
        let passed = &mut scratch.triangles;
        passed.resize(4 * n_near, Prefiltered::default());
        let mut n = 0;
        for &leaf in &near[..n_near] {
            n = search.prefilter_leaf(self, leaf as usize, passed, n);
        }
        search.evaluate(self, &passed[..n]);
    }
}

/// A query of the current group.
struct Member {
    /// Its index in the batch.
    index: usize,
    search: Search,
    /// Answered by a search of its own (the group's first query without a hint, or a far one).
    done: bool,
    /// Warm-started from its own previous result.
    hinted: bool,
}

/// Reused buffers of [`SurfaceIndex::scan_candidates`].
#[derive(Default)]
struct ScanScratch {
    leaves: Vec<u32>,
    triangles: Vec<Prefiltered>,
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
