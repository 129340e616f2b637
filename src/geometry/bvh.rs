//! A 4-wide bounding volume hierarchy with f32 boxes: built by obvhs (binary PLOC tree,
//! reinsertion, leaf collapse), flattened to nodes of four SIMD-tested children, refitted in
//! place after vertex motion and rebuilt by a cost policy. The nearest-primitive search over it is
//! in `bvh_nearest.rs`.
//!
//! obvhs's convenience builders time themselves with `Instant::now()`, which panics in wasm, so
//! its builder parts are called directly. Its binary tree is flattened because a closest-point
//! query must prove that no other primitive is nearer, visiting every box within the best
//! distance: with four children tested at once that proof costs half the node visits.

use std::ops::Range;

use glam::{DVec3, Vec3A, Vec4};
use obvhs::aabb::Aabb;
use obvhs::bvh2::leaf_collapser::collapse;
use obvhs::bvh2::reinsertion::ReinsertionOptimizer;
use obvhs::bvh2::Bvh2;
use obvhs::ploc::{PlocBuilder, PlocSearchDistance, SortPrecision};

/// Most primitives in one leaf: a leaf is one SIMD packet.
pub const MAX_LEAF_SIZE: u32 = 4;

/// Build settings and the rebuild policy of a [`Bvh`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BvhOptions {
    /// Most primitives in one leaf (1 to [`MAX_LEAF_SIZE`]).
    pub max_leaf_size: u32,
    /// Rebuild when the tree's surface-area cost after a refit exceeds the cost it had when it
    /// was built by this factor (a refit keeps the topology, so large motion loosens the boxes).
    pub rebuild_cost_ratio: f32,
}

impl Default for BvhOptions {
    fn default() -> Self {
        Self {
            max_leaf_size: MAX_LEAF_SIZE,
            rebuild_cost_ratio: 1.3,
        }
    }
}

/// What [`Bvh::refit_or_rebuild`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BvhUpdate {
    /// The boxes were refitted; the tree topology is unchanged.
    Refit,
    /// The tree was rebuilt from scratch because the refitted one had degraded.
    Rebuilt,
}

/// Marks a child as a leaf in [`WideNode::child`].
pub(super) const LEAF_BIT: u32 = 1 << 31;

/// Four children's boxes in SoA form (lane k is child k; plain arrays, loaded as SIMD vectors
/// by the queries) and their indices: an inner child is a node index, a leaf child is
/// `LEAF_BIT | leaf index`. Unused lanes have an empty box (min +inf, max -inf), so their
/// distance is infinite.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(16))]
pub(super) struct WideNode {
    pub(super) min: [[f32; 4]; 3],
    pub(super) max: [[f32; 4]; 3],
    pub(super) child: [u32; 4],
}

impl WideNode {
    const EMPTY: Self = Self {
        min: [[f32::INFINITY; 4]; 3],
        max: [[f32::NEG_INFINITY; 4]; 3],
        child: [u32::MAX; 4],
    };

    fn set_box(&mut self, lane: usize, aabb: &Aabb) {
        for axis in 0..3 {
            self.min[axis][lane] = aabb.min.to_array()[axis];
            self.max[axis][lane] = aabb.max.to_array()[axis];
        }
    }

    pub(super) fn lane_box(&self, lane: usize) -> Aabb {
        let v = |a: &[[f32; 4]; 3]| Vec3A::new(a[0][lane], a[1][lane], a[2][lane]);
        Aabb::new(v(&self.min), v(&self.max))
    }

    /// Squared distances from the point `q` (splatted per axis) to the four boxes.
    #[inline(always)]
    pub(super) fn distances_squared(&self, q: &[Vec4; 3]) -> Vec4 {
        let axis = |a: usize| {
            let (min, max) = (Vec4::from_array(self.min[a]), Vec4::from_array(self.max[a]));
            (min - q[a]).max(q[a] - max).max(Vec4::ZERO)
        };
        let (dx, dy, dz) = (axis(0), axis(1), axis(2));
        dx * dx + dy * dy + dz * dz
    }

    fn union(&self) -> Aabb {
        (0..4)
            .filter(|&lane| self.child[lane] != u32::MAX)
            .fold(Aabb::INVALID, |acc, lane| acc.union(&self.lane_box(lane)))
    }
}

/// A 4-wide BVH over primitives given by their bounding boxes.
///
/// Primitives are addressed by *slot*: leaf `l` holds slots [`Bvh::leaf_slots`]`(l)`, and
/// [`Bvh::primitive_order`] maps a slot to the caller's primitive index. Slots and leaves are in
/// tree order, so callers that keep per-slot or per-leaf data read it coherently.
#[derive(Debug, Clone)]
pub struct Bvh {
    pub(super) nodes: Vec<WideNode>,
    leaves: Vec<(u32, u32)>,
    order: Vec<u32>,
    options: BvhOptions,
    built_cost: f32,
}

impl Bvh {
    /// Builds a tree over `boxes` (primitive `i` has box `boxes[i]`; may be empty).
    pub fn build(boxes: &[Aabb], options: BvhOptions) -> Self {
        let mut bvh = Self {
            nodes: Vec::new(),
            leaves: Vec::new(),
            order: Vec::new(),
            options,
            built_cost: 0.0,
        };
        bvh.rebuild(boxes);
        bvh
    }

    /// Rebuilds the tree from scratch over `boxes` (primitive order).
    pub fn rebuild(&mut self, boxes: &[Aabb]) {
        self.nodes.clear();
        self.leaves.clear();
        self.order.clear();
        if !boxes.is_empty() {
            let binary = build_binary(boxes, self.options.max_leaf_size);
            self.flatten(&binary);
        }
        self.built_cost = self.cost();
    }

    /// Slot-to-primitive map: slot `s` holds primitive `primitive_order()[s]`.
    pub fn primitive_order(&self) -> &[u32] {
        &self.order
    }

    /// Number of leaves.
    pub fn leaf_count(&self) -> usize {
        self.leaves.len()
    }

    /// The slots of leaf `leaf` (at most [`MAX_LEAF_SIZE`]).
    pub fn leaf_slots(&self, leaf: usize) -> Range<usize> {
        let (first, count) = self.leaves[leaf];
        first as usize..(first + count) as usize
    }

    /// Number of 4-wide nodes.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Surface-area cost of the tree: the summed half-areas of inner children plus leaf
    /// half-areas weighted by their primitive counts, relative to the root (lower is faster).
    pub fn cost(&self) -> f32 {
        let Some(root) = self.nodes.first() else {
            return 0.0;
        };
        let root_area = root.union().half_area().max(f32::MIN_POSITIVE);
        let mut total = 0.0;
        for node in &self.nodes {
            for lane in 0..4 {
                let child = node.child[lane];
                if child == u32::MAX {
                    continue;
                }
                let weight = if child & LEAF_BIT != 0 {
                    self.leaves[(child & !LEAF_BIT) as usize].1 as f32
                } else {
                    1.0
                };
                total += node.lane_box(lane).half_area() * weight;
            }
        }
        total / root_area
    }

    /// Refits the boxes bottom-up after the primitives moved; `leaf_boxes[l]` bounds leaf `l`.
    pub fn refit(&mut self, leaf_boxes: &[Aabb]) {
        // Children come after their parents, so one reverse sweep sees children first.
        for n in (0..self.nodes.len()).rev() {
            for lane in 0..4 {
                let child = self.nodes[n].child[lane];
                if child == u32::MAX {
                    continue;
                }
                let aabb = if child & LEAF_BIT != 0 {
                    leaf_boxes[(child & !LEAF_BIT) as usize]
                } else {
                    self.nodes[child as usize].union()
                };
                self.nodes[n].set_box(lane, &aabb);
            }
        }
    }

    /// Refits, then rebuilds if the cost grew past [`BvhOptions::rebuild_cost_ratio`].
    ///
    /// `leaf_boxes` are per current leaf, `boxes` per primitive (used on rebuild); after a
    /// rebuild the leaves and slot order change, so callers re-read them.
    pub fn refit_or_rebuild(
        &mut self,
        leaf_boxes: &[Aabb],
        boxes: impl FnOnce() -> Vec<Aabb>,
    ) -> BvhUpdate {
        self.refit(leaf_boxes);
        if self.cost() > self.built_cost * self.options.rebuild_cost_ratio {
            self.rebuild(&boxes());
            BvhUpdate::Rebuilt
        } else {
            BvhUpdate::Refit
        }
    }

    /// Converts obvhs's binary tree: each wide node takes the binary node's children and keeps
    /// opening the largest inner one until it has four. Nodes are numbered as they are created
    /// (siblings adjacent, every child after its parent); leaves and slots in visiting order.
    fn flatten(&mut self, binary: &Bvh2) {
        let bnodes = &binary.nodes;
        // (binary node to expand, wide node index to write)
        let mut work: Vec<(usize, usize)> = Vec::new();
        self.nodes.push(WideNode::EMPTY);
        if bnodes[0].is_leaf() {
            self.add_leaf(binary, 0, 0, 0);
            return;
        }
        work.push((0, 0));
        while let Some((b, w)) = work.pop() {
            let first = bnodes[b].first_index as usize;
            let mut lanes = vec![first, first + 1];
            while lanes.len() < 4 {
                let widest = lanes
                    .iter()
                    .enumerate()
                    .filter(|(_, &l)| !bnodes[l].is_leaf())
                    .max_by(|(_, &x), (_, &y)| {
                        let (ax, ay) = (bnodes[x].aabb().half_area(), bnodes[y].aabb().half_area());
                        ax.total_cmp(&ay)
                    })
                    .map(|(i, _)| i);
                let Some(i) = widest else { break };
                let opened = bnodes[lanes[i]].first_index as usize;
                lanes.splice(i..=i, [opened, opened + 1]);
            }
            // Push inner children in reverse so the first lane's subtree is laid out first.
            let mut inner = Vec::new();
            for (lane, &l) in lanes.iter().enumerate() {
                if bnodes[l].is_leaf() {
                    self.add_leaf(binary, l, w, lane);
                } else {
                    self.nodes[w].set_box(lane, bnodes[l].aabb());
                    inner.push((lane, l));
                }
            }
            for &(lane, l) in inner.iter().rev() {
                let child = self.nodes.len();
                self.nodes.push(WideNode::EMPTY);
                self.nodes[w].child[lane] = child as u32;
                work.push((l, child));
            }
        }
    }

    fn add_leaf(&mut self, binary: &Bvh2, b: usize, w: usize, lane: usize) {
        let node = &binary.nodes[b];
        let leaf = self.leaves.len() as u32;
        let first = node.first_index as usize;
        let count = node.prim_count as usize;
        self.leaves.push((self.order.len() as u32, count as u32));
        self.order
            .extend_from_slice(&binary.primitive_indices[first..first + count]);
        self.nodes[w].set_box(lane, node.aabb());
        self.nodes[w].child[lane] = LEAF_BIT | leaf;
    }
}

/// obvhs's binary build (PLOC, reinsertion, collapse to leaves of at most `max_leaf` prims).
fn build_binary(boxes: &[Aabb], max_leaf: u32) -> Bvh2 {
    let indices = (0..boxes.len() as u32).collect();
    let mut tree = PlocBuilder::with_capacity(boxes.len()).build(
        PlocSearchDistance::Medium,
        boxes,
        indices,
        SortPrecision::U64,
        3,
    );
    let mut reinsertion = ReinsertionOptimizer::default();
    reinsertion.run(&mut tree, 0.05, None);
    collapse(&mut tree, max_leaf.clamp(1, MAX_LEAF_SIZE), 3.0);
    reinsertion.run(&mut tree, 0.1, None);
    tree
}

/// A box around f64 points, padded so it contains them despite f32 rounding.
pub fn padded_aabb(points: &[DVec3]) -> Aabb {
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for &p in points {
        lo = lo.min(p);
        hi = hi.max(p);
    }
    let pad = (lo.abs().max(hi.abs()).max_element() * 2.5e-7 + 1e-30) as f32;
    Aabb::new(
        Vec3A::from(lo.as_vec3()) - pad,
        Vec3A::from(hi.as_vec3()) + pad,
    )
}
