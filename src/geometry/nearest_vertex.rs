//! Nearest mesh vertex of a point, to carry per-vertex values (the skin weight g of Eq. 3) over
//! to scan points "by nearest distance" (section 4.1).
//!
//! Uses the same BVH and traversal as the closest-point query, over the vertices instead of the
//! triangles, so it refits as the mesh moves.

use glam::{DVec3, Vec4};
use obvhs::aabb::Aabb;

use super::bvh::{padded_aabb, Bvh, BvhOptions, BvhUpdate, MAX_LEAF_SIZE};
use super::bvh_nearest::TraversalStack;
use super::error::GeometryError;
use super::mesh::check_finite;
use super::triangle_packet::PREFILTER_RELATIVE;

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
    /// Each leaf's points in f32 SIMD form (x, y, z per lane; +inf on unused lanes).
    packets: Vec<[Vec4; 3]>,
    /// Positions in vertex order (for hints).
    positions: Vec<DVec3>,
    /// Largest absolute coordinate (scales the prefilter's margin).
    scale: f64,
}

impl VertexIndex {
    /// Build options: full leaves of four points (one SIMD packet).
    pub const DEFAULT_OPTIONS: BvhOptions = BvhOptions {
        max_leaf_size: MAX_LEAF_SIZE,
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
            packets: Vec::new(),
            positions: positions.to_vec(),
            scale: 0.0,
        };
        index.reorder_slots();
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
        self.copy_points();
        let bvh = &self.bvh;
        let points = &self.slot_point;
        let leaf_boxes: Vec<Aabb> = (0..bvh.leaf_count())
            .map(|leaf| padded_aabb(&points[bvh.leaf_slots(leaf)]))
            .collect();
        let update = self
            .bvh
            .refit_or_rebuild(&leaf_boxes, || point_boxes(positions));
        if update == BvhUpdate::Rebuilt {
            self.reorder_slots();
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
        let q = query.as_vec3();
        let margin = PREFILTER_RELATIVE * (query.abs().max_element() + self.scale);
        let threshold = |bound: f64| ((bound.sqrt() + margin).powi(2) as f32).min(f32::MAX);
        self.bvh.nearest(query, bound, stack, |leaf| {
            let [x, y, z] = self.packets[leaf];
            let (dx, dy, dz) = (x - q.x, y - q.y, z - q.z);
            let approx = (dx * dx + dy * dy + dz * dz).to_array();
            for (lane, slot) in self.bvh.leaf_slots(leaf).enumerate() {
                if approx[lane] > threshold(bound) {
                    continue;
                }
                let d2 = (query - self.slot_point[slot]).length_squared();
                let vertex = self.slot_vertex[slot];
                let better = match best {
                    None => true,
                    Some(b) => {
                        d2 < b.distance_squared || (d2 == b.distance_squared && vertex < b.vertex)
                    }
                };
                if better {
                    bound = d2;
                    best = Some(NearestVertex {
                        vertex,
                        distance_squared: d2,
                    });
                }
            }
            bound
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

    /// Per query, the squared distance to its nearest vertex (infinite when there is none).
    pub fn nearest_squared_distances(&self, queries: &[DVec3]) -> Vec<f64> {
        let mut nearest = vec![None; queries.len()];
        self.nearest_vertices(queries, &mut nearest);
        nearest
            .iter()
            .map(|n| n.map_or(f64::INFINITY, |n| n.distance_squared))
            .collect()
    }

    fn reorder_slots(&mut self) {
        self.slot_vertex.clear();
        self.slot_vertex
            .extend_from_slice(self.bvh.primitive_order());
        self.copy_points();
    }

    /// Copies the positions into slot order and repacks the leaves.
    fn copy_points(&mut self) {
        let positions = &self.positions;
        self.slot_point.clear();
        self.slot_point
            .extend(self.slot_vertex.iter().map(|&v| positions[v as usize]));
        let bvh = &self.bvh;
        let points = &self.slot_point;
        self.packets.clear();
        self.packets.extend((0..bvh.leaf_count()).map(|leaf| {
            let mut packet = [[f32::INFINITY; 4]; 3];
            for (lane, p) in points[bvh.leaf_slots(leaf)].iter().enumerate() {
                for (axis, value) in p.as_vec3().to_array().into_iter().enumerate() {
                    packet[axis][lane] = value;
                }
            }
            packet.map(Vec4::from_array)
        }));
        self.scale = positions
            .iter()
            .fold(0.0, |m: f64, p| m.max(p.abs().max_element()));
    }
}

fn point_boxes(positions: &[DVec3]) -> Vec<Aabb> {
    positions
        .iter()
        .map(|p| padded_aabb(std::slice::from_ref(p)))
        .collect()
}
