//! Nearest-primitive search over the 4-wide BVH: ordered depth-first, nearest child first, with
//! conservative pruning so the caller's exact f64 evaluation sees every possible winner.

use glam::{DVec3, Vec4};

use super::bvh::{Bvh, LEAF_BIT};

/// Reusable traversal stack for [`Bvh::nearest`] (one per thread or per batch).
///
/// Entries are sort keys: the f32 bits of a box's squared distance (non-negative, so they order
/// like the distances) above the child index.
#[derive(Debug, Clone, Default)]
pub struct TraversalStack(Vec<u64>);

/// A stack entry for `child` at squared distance `d2` (non-negative or +inf).
#[inline(always)]
fn key(child: u32, d2: f32) -> u64 {
    (d2.to_bits() as u64) << 32 | child as u64
}

/// The child and squared distance of a stack entry.
#[inline(always)]
fn unkey(key: u64) -> (u32, f32) {
    (key as u32, f32::from_bits((key >> 32) as u32))
}

/// Relative slack of the box pruning test (covers f32 rounding of boxes, query and distances).
const PRUNE_RELATIVE: f64 = 1e-6;

impl Bvh {
    /// Nearest-primitive search around `query`.
    ///
    /// `bound_d2` is the squared distance of the best primitive so far (`f64::INFINITY` for
    /// none, or a warm start's exact value). `visit(leaf)` is called for every leaf whose box may
    /// hold a primitive within the bound, nearest box first; it evaluates the leaf's primitives
    /// and returns the new bound. A box is skipped only when it is farther than the bound by a
    /// relative slack of 1e-6 (for f32 rounding), so ties and near-ties are always visited.
    pub fn nearest<F: FnMut(usize) -> f64>(
        &self,
        query: DVec3,
        bound_d2: f64,
        stack: &mut TraversalStack,
        mut visit: F,
    ) {
        if self.nodes.is_empty() || !query.is_finite() {
            return;
        }
        let q = query.as_vec3();
        let q4 = [Vec4::splat(q.x), Vec4::splat(q.y), Vec4::splat(q.z)];
        let slack = prune_slack(query.abs().max_element());
        let mut limit = prune_threshold(bound_d2, slack);
        let mut bound = bound_d2;
        let stack = &mut stack.0;
        stack.clear();
        stack.push(key(0, 0.0));
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let (entry, d) = unkey(stack[top]);
            if d > limit {
                continue;
            }
            if entry & LEAF_BIT != 0 {
                let visited = visit((entry & !LEAF_BIT) as usize);
                if visited != bound {
                    bound = visited;
                    limit = prune_threshold(bound, slack);
                }
                continue;
            }
            let node = &self.nodes[entry as usize];
            let d = node.distances_squared(&q4);
            let hits = d.cmple(Vec4::splat(limit));
            // The children within the limit in order, farthest first so the nearest pops next,
            // without branching on the distances: a sorting network on the keys (misses last),
            // then all four written and only the hits kept.
            let d = Vec4::select(hits, d, Vec4::INFINITY).to_array();
            let mut k = [0u64; 4];
            for (lane, k) in k.iter_mut().enumerate() {
                *k = key(node.child[lane], d[lane]);
            }
            for (i, j) in [(0, 1), (2, 3), (0, 2), (1, 3), (1, 2)] {
                (k[i], k[j]) = (k[i].min(k[j]), k[i].max(k[j]));
            }
            let n = hits.bitmask().count_ones() as usize;
            if stack.len() < top + 4 {
                stack.resize(top + 4, 0);
            }
            for i in 0..4 {
                stack[top + i] = k[n.wrapping_sub(1 + i) & 3];
            }
            top += n;
        }
    }
}

/// Leaves collected by [`Bvh::leaves_near_box`]: their indices and boxes, four to a SIMD chunk
/// (unused lanes have empty boxes).
#[derive(Debug, Clone, Default)]
pub struct LeafCandidates {
    pub(super) leaves: Vec<[u32; 4]>,
    pub(super) min: Vec<[[f32; 4]; 3]>,
    pub(super) max: Vec<[[f32; 4]; 3]>,
    len: usize,
}

impl LeafCandidates {
    fn clear(&mut self) {
        self.leaves.clear();
        self.min.clear();
        self.max.clear();
        self.len = 0;
    }

    fn push(&mut self, leaf: u32, node: &super::bvh::WideNode, lane: usize) {
        if self.len % 4 == 0 {
            self.leaves.push([u32::MAX; 4]);
            self.min.push([[f32::INFINITY; 4]; 3]);
            self.max.push([[f32::NEG_INFINITY; 4]; 3]);
        }
        let (chunk, k) = (self.len / 4, self.len % 4);
        self.leaves[chunk][k] = leaf;
        for axis in 0..3 {
            self.min[chunk][axis][k] = node.min[axis][lane];
            self.max[chunk][axis][k] = node.max[axis][lane];
        }
        self.len += 1;
    }

    /// Number of leaves collected.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether none were collected.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

impl Bvh {
    /// Collects every leaf whose box may come within distance `radius` of the box `lo`-`hi`
    /// (conservatively: boxes farther by less than the f32 slack are included).
    pub fn leaves_near_box(
        &self,
        lo: DVec3,
        hi: DVec3,
        radius: f64,
        stack: &mut TraversalStack,
        out: &mut LeafCandidates,
    ) {
        out.clear();
        if self.nodes.is_empty() || !(lo.is_finite() && hi.is_finite()) {
            return;
        }
        let slack = prune_slack(lo.abs().max(hi.abs()).max_element());
        let limit = prune_threshold(radius * radius, slack);
        let (l, h) = (lo.as_vec3(), hi.as_vec3());
        let lo4 = [Vec4::splat(l.x), Vec4::splat(l.y), Vec4::splat(l.z)];
        let hi4 = [Vec4::splat(h.x), Vec4::splat(h.y), Vec4::splat(h.z)];
        let stack = &mut stack.0;
        stack.clear();
        stack.push(key(0, 0.0));
        while let Some(entry) = stack.pop() {
            let (entry, _) = unkey(entry);
            let node = &self.nodes[entry as usize];
            let gap = |axis: usize| {
                let (min, max) = (
                    Vec4::from_array(node.min[axis]),
                    Vec4::from_array(node.max[axis]),
                );
                (min - hi4[axis]).max(lo4[axis] - max).max(Vec4::ZERO)
            };
            let (dx, dy, dz) = (gap(0), gap(1), gap(2));
            let mut hits = (dx * dx + dy * dy + dz * dz)
                .cmple(Vec4::splat(limit))
                .bitmask();
            while hits != 0 {
                let lane = hits.trailing_zeros() as usize;
                hits &= hits - 1;
                let child = node.child[lane];
                if child & LEAF_BIT != 0 {
                    out.push(child & !LEAF_BIT, node, lane);
                } else {
                    stack.push(key(child, 0.0));
                }
            }
        }
    }
}

/// Absolute slack of the pruning test for coordinates of magnitude `magnitude`.
pub(super) fn prune_slack(magnitude: f64) -> f64 {
    PRUNE_RELATIVE * magnitude + 1e-30
}

/// The f32 squared box distance above which a box is certainly farther than `bound_d2`.
/// Finite, so the empty lanes' infinite distance never passes.
pub(super) fn prune_threshold(bound_d2: f64, slack: f64) -> f32 {
    let r = bound_d2.sqrt() * (1.0 + PRUNE_RELATIVE) + slack;
    ((r * r * (1.0 + PRUNE_RELATIVE)) as f32).min(f32::MAX)
}
