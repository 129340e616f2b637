//! A bounding volume hierarchy (obvhs `Bvh2`, f32 boxes) with a conservative nearest-primitive
//! traversal, refit after vertex motion, and a rebuild policy.
//!
//! obvhs builds the tree (PLOC, reinsertion, leaf collapse: its builder parts are called directly,
//! without the convenience builders' timer, which panics in wasm) and refits it; it has no
//! closest-point query, so [`Bvh::nearest`] walks its nodes depth-first, nearer child first, and
//! prunes a box only when it is certainly farther than the best primitive so far. The boxes are
//! f32 but padded to contain the f64 primitives, and the pruning test leaves room for f32 rounding,
//! so the caller's exact f64 evaluation sees every primitive that could be the nearest.

use glam::{DVec3, Vec3A};
use obvhs::aabb::Aabb;
use obvhs::bvh2::leaf_collapser::collapse;
use obvhs::bvh2::reinsertion::ReinsertionOptimizer;
use obvhs::bvh2::Bvh2;
use obvhs::ploc::{PlocBuilder, PlocSearchDistance, SortPrecision};

/// Build settings and the rebuild policy of a [`Bvh`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BvhOptions {
    /// Most primitives in one leaf (1 to 255).
    pub max_leaf_size: u32,
    /// Rebuild when the tree's surface-area cost after a refit exceeds the cost it had when it
    /// was built by this factor (a refit keeps the topology, so large motion loosens the boxes).
    pub rebuild_cost_ratio: f32,
}

impl Default for BvhOptions {
    fn default() -> Self {
        Self {
            max_leaf_size: 4,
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

/// A binary BVH over primitives given by their bounding boxes.
///
/// Primitives are addressed by *slot*: leaf `first_index..first_index + prim_count` ranges index
/// [`Bvh::primitive_order`], which maps a slot to the caller's primitive index. Callers keep their
/// primitive data in slot order so leaves read contiguous memory.
#[derive(Clone)]
pub struct Bvh {
    tree: Bvh2,
    options: BvhOptions,
    built_cost: f32,
}

/// Reusable traversal stack for [`Bvh::nearest`] (one per thread or per batch).
#[derive(Debug, Clone, Default)]
pub struct TraversalStack(Vec<(u32, f32)>);

/// Relative slack of the pruning test (covers f32 rounding of boxes, query and box distance).
const PRUNE_RELATIVE: f64 = 1e-6;

impl Bvh {
    /// Builds a tree over `boxes` (primitive `i` has box `boxes[i]`; may be empty).
    pub fn build(boxes: &[Aabb], options: BvhOptions) -> Self {
        let mut bvh = Self {
            tree: Bvh2::default(),
            options,
            built_cost: 0.0,
        };
        bvh.rebuild(boxes);
        bvh
    }

    /// Rebuilds the tree from scratch over `boxes` (primitive order).
    pub fn rebuild(&mut self, boxes: &[Aabb]) {
        self.tree = if boxes.is_empty() {
            Bvh2::default()
        } else {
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
            collapse(&mut tree, self.options.max_leaf_size.clamp(1, 255), 3.0);
            reinsertion.run(&mut tree, 0.1, None);
            tree
        };
        self.built_cost = self.cost();
    }

    /// Slot-to-primitive map: slot `s` holds primitive `primitive_order()[s]`.
    pub fn primitive_order(&self) -> &[u32] {
        &self.tree.primitive_indices
    }

    /// The obvhs tree itself (nodes and primitive order), for inspection.
    pub fn tree(&self) -> &Bvh2 {
        &self.tree
    }

    /// Surface-area cost of the tree: the summed half-areas of inner nodes plus leaf half-areas
    /// weighted by their primitive counts, relative to the root (lower traverses faster).
    pub fn cost(&self) -> f32 {
        let Some(root) = self.tree.nodes.first() else {
            return 0.0;
        };
        let root_area = root.aabb().half_area().max(f32::MIN_POSITIVE);
        let total: f32 = self
            .tree
            .nodes
            .iter()
            .map(|n| n.aabb().half_area() * n.prim_count.max(1) as f32)
            .sum();
        total / root_area
    }

    /// Refits the boxes bottom-up after the primitives moved; `slot_boxes[s]` bounds slot `s`.
    pub fn refit(&mut self, slot_boxes: &[Aabb]) {
        for node in &mut self.tree.nodes {
            if node.is_leaf() {
                let first = node.first_index as usize;
                let leaf = &slot_boxes[first..first + node.prim_count as usize];
                let aabb = leaf.iter().fold(Aabb::INVALID, |acc, b| acc.union(b));
                node.set_aabb(aabb);
            }
        }
        self.tree.refit_all();
    }

    /// Refits, then rebuilds if the cost grew past [`BvhOptions::rebuild_cost_ratio`].
    ///
    /// `slot_boxes` are in the current slot order, `boxes` in primitive order (used on rebuild);
    /// after a rebuild the slot order changes, so callers re-read [`Bvh::primitive_order`].
    pub fn refit_or_rebuild(
        &mut self,
        slot_boxes: &[Aabb],
        boxes: impl FnOnce() -> Vec<Aabb>,
    ) -> BvhUpdate {
        self.refit(slot_boxes);
        if self.cost() > self.built_cost * self.options.rebuild_cost_ratio {
            self.rebuild(&boxes());
            BvhUpdate::Rebuilt
        } else {
            BvhUpdate::Refit
        }
    }

    /// Nearest-primitive search around `query`.
    ///
    /// `bound_d2` is the squared distance of the best primitive found so far (`f64::INFINITY`
    /// for none, or a warm start's exact value). `visit(slot, &mut bound_d2)` is called for every
    /// slot that may hold a primitive within the bound; it evaluates the primitive exactly and
    /// lowers `bound_d2` when it finds a closer one. A primitive is skipped only when its box is
    /// farther than the bound, with a relative slack of 1e-6 for f32 rounding, so ties and
    /// near-ties are always visited.
    pub fn nearest<F: FnMut(usize, &mut f64)>(
        &self,
        query: DVec3,
        bound_d2: &mut f64,
        stack: &mut TraversalStack,
        mut visit: F,
    ) {
        let nodes = &self.tree.nodes;
        if nodes.is_empty() || !query.is_finite() {
            return;
        }
        let q = Vec3A::from(query.as_vec3());
        let slack = PRUNE_RELATIVE * query.abs().max_element() + 1e-30;
        let threshold = |bound: f64| -> f32 {
            let r = bound.sqrt() * (1.0 + PRUNE_RELATIVE) + slack;
            (r * r * (1.0 + PRUNE_RELATIVE)) as f32
        };
        let box_d2 = |index: usize| -> f32 {
            let aabb = nodes[index].aabb();
            (aabb.min - q)
                .max(q - aabb.max)
                .max(Vec3A::ZERO)
                .length_squared()
        };

        let mut limit = threshold(*bound_d2);
        let stack = &mut stack.0;
        stack.clear();
        if box_d2(0) > limit {
            return;
        }
        let mut current = 0usize;
        loop {
            let node = &nodes[current];
            let first = node.first_index as usize;
            let mut descended = false;
            if node.is_leaf() {
                for slot in first..first + node.prim_count as usize {
                    visit(slot, bound_d2);
                }
                limit = threshold(*bound_d2);
            } else {
                let (d_left, d_right) = (box_d2(first), box_d2(first + 1));
                let (near, d_near, far, d_far) = if d_left <= d_right {
                    (first, d_left, first + 1, d_right)
                } else {
                    (first + 1, d_right, first, d_left)
                };
                if d_far <= limit {
                    stack.push((far as u32, d_far));
                }
                if d_near <= limit {
                    current = near;
                    descended = true;
                }
            }
            if !descended {
                loop {
                    match stack.pop() {
                        None => return,
                        Some((index, d)) if d <= limit => {
                            current = index as usize;
                            break;
                        }
                        Some(_) => {}
                    }
                }
            }
        }
    }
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
