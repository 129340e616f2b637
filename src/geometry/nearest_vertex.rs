//! Nearest mesh vertex of a point, to carry per-vertex values (the skin weight g of Eq. 3) over
//! to scan points "by nearest distance" (section 4.1).
//!
//! Uses the same BVH and traversal as the closest-point query, over the vertices instead of the
//! triangles, so it refits as the mesh moves.

use glam::DVec3;
use obvhs::aabb::Aabb;

use super::bvh::{padded_aabb, Bvh, BvhOptions, BvhUpdate, TraversalStack};
use super::error::GeometryError;
use super::mesh::check_finite;

/// The nearest vertex to a query point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NearestVertex {
    /// Vertex index (the lowest among equally near ones).
    pub vertex: u32,
    /// Squared distance from the query point.
    pub distance_squared: f64,
}

/// A point set (a mesh's vertices) indexed for nearest-vertex queries.
#[derive(Clone)]
pub struct VertexIndex {
    bvh: Bvh,
    slot_vertex: Vec<u32>,
    slot_point: Vec<DVec3>,
    /// Positions in vertex order (for hints).
    positions: Vec<DVec3>,
}

impl VertexIndex {
    /// Leaf size for point sets: points are cheap to test, so leaves are larger than for triangles.
    pub const DEFAULT_OPTIONS: BvhOptions = BvhOptions {
        max_leaf_size: 8,
        rebuild_cost_ratio: 1.3,
    };

    /// Indexes `positions` (may be empty: every query then answers `None`).
    pub fn new(positions: &[DVec3]) -> Result<Self, GeometryError> {
        check_finite(positions)?;
        let bvh = Bvh::build(&point_boxes(positions), Self::DEFAULT_OPTIONS);
        let mut index = Self {
            bvh,
            slot_vertex: Vec::new(),
            slot_point: Vec::new(),
            positions: positions.to_vec(),
        };
        index.reorder_slots(positions);
        Ok(index)
    }

    /// Number of indexed vertices.
    pub fn len(&self) -> usize {
        self.slot_vertex.len()
    }

    /// Whether there are no vertices.
    pub fn is_empty(&self) -> bool {
        self.slot_vertex.is_empty()
    }

    /// Moves the vertices (same count) and refits, or rebuilds if the tree degraded.
    pub fn set_positions(&mut self, positions: &[DVec3]) -> Result<BvhUpdate, GeometryError> {
        if positions.len() != self.len() {
            return Err(GeometryError::VertexCountMismatch {
                expected: self.len(),
                got: positions.len(),
            });
        }
        check_finite(positions)?;
        self.positions.copy_from_slice(positions);
        for (slot, &v) in self.slot_vertex.iter().enumerate() {
            self.slot_point[slot] = positions[v as usize];
        }
        let slot_boxes: Vec<Aabb> = self
            .slot_point
            .iter()
            .map(|p| padded_aabb(std::slice::from_ref(p)))
            .collect();
        let update = self
            .bvh
            .refit_or_rebuild(&slot_boxes, || point_boxes(positions));
        if update == BvhUpdate::Rebuilt {
            self.reorder_slots(positions);
        }
        Ok(update)
    }

    /// The nearest vertex to `query`; `None` for an empty set or a non-finite query.
    pub fn nearest_vertex(&self, query: DVec3) -> Option<NearestVertex> {
        self.nearest_vertex_with(query, None, &mut TraversalStack::default())
    }

    /// The nearest vertex to `query`, warm-started from the vertex `hint` (same answer, faster
    /// when the hint is near). An out-of-range hint is ignored.
    pub fn nearest_vertex_with(
        &self,
        query: DVec3,
        hint: Option<(u32, DVec3)>,
        stack: &mut TraversalStack,
    ) -> Option<NearestVertex> {
        if !query.is_finite() || self.is_empty() {
            return None;
        }
        let mut best: Option<NearestVertex> = None;
        let mut bound = f64::INFINITY;
        if let Some((vertex, position)) = hint.filter(|(v, _)| (*v as usize) < self.len()) {
            bound = (query - position).length_squared();
            best = Some(NearestVertex {
                vertex,
                distance_squared: bound,
            });
        }
        self.bvh.nearest(query, &mut bound, stack, |slot, bound| {
            let d2 = (query - self.slot_point[slot]).length_squared();
            let vertex = self.slot_vertex[slot];
            let better = match best {
                None => true,
                Some(b) => {
                    d2 < b.distance_squared || (d2 == b.distance_squared && vertex < b.vertex)
                }
            };
            if better {
                *bound = d2;
                best = Some(NearestVertex {
                    vertex,
                    distance_squared: d2,
                });
            }
        });
        best
    }

    /// Nearest vertices for a batch of queries into `results` (same length); each query is
    /// warm-started from the previous query's answer (helps for spatially coherent queries).
    pub fn nearest_vertices(&self, queries: &[DVec3], results: &mut [Option<NearestVertex>]) {
        let mut stack = TraversalStack::default();
        let mut previous: Option<(u32, DVec3)> = None;
        for (query, result) in queries.iter().zip(results.iter_mut()) {
            *result = self.nearest_vertex_with(*query, previous, &mut stack);
            if let Some(r) = result {
                previous = Some((r.vertex, self.positions[r.vertex as usize]));
            }
        }
    }

    fn reorder_slots(&mut self, positions: &[DVec3]) {
        self.slot_vertex.clear();
        self.slot_vertex
            .extend_from_slice(self.bvh.primitive_order());
        self.slot_point.clear();
        self.slot_point
            .extend(self.slot_vertex.iter().map(|&v| positions[v as usize]));
    }
}

fn point_boxes(positions: &[DVec3]) -> Vec<Aabb> {
    positions
        .iter()
        .map(|p| padded_aabb(std::slice::from_ref(p)))
        .collect()
}
