//! A deforming mesh prepared for the queries of section 4.1: connectivity, pseudo-normals and a
//! triangle BVH with per-leaf SIMD packets, kept in step with the vertex positions.

use glam::DVec3;
use obvhs::aabb::Aabb;

use super::bvh::{padded_aabb, Bvh, BvhOptions, BvhUpdate};
use super::error::GeometryError;
use super::mesh::TriMesh;
use super::pseudo_normals::PseudoNormals;
use super::topology::MeshTopology;
use super::triangle_packet::TrianglePacket;

/// The body surface M(T_Est, theta) as the fitting queries it: closest points with their feature
/// (`nearest.rs`, dist() of Eq. 3 and 4) and the inside indicator (`inside.rs`, delta_i of Eq. 4).
///
/// Create it once per connectivity; call [`SurfaceIndex::set_positions`] after every optimiser
/// step (refit, or rebuild when the tree has degraded). Queries take `&self`, so callers may run
/// them from several threads over chunks of points.
#[derive(Debug, Clone)]
pub struct SurfaceIndex {
    pub(super) mesh: TriMesh,
    pub(super) topology: MeshTopology,
    pub(super) normals: PseudoNormals,
    /// Whether `normals` match the current positions (see [`SurfaceIndex::refit_positions`]).
    pub(super) normals_current: bool,
    pub(super) bvh: Bvh,
    /// Triangle index held by each BVH slot.
    pub(super) slot_triangle: Vec<u32>,
    /// Corner positions of each slot's triangle (copied from the mesh, so results are bitwise
    /// those of a brute-force loop over the mesh).
    pub(super) slot_corners: Vec<[DVec3; 3]>,
    /// Each leaf's triangles in f32 SIMD form, for the prefilter.
    pub(super) packets: Vec<TrianglePacket>,
    /// Largest absolute vertex coordinate (scales the prefilter's margin).
    pub(super) scale: f64,
    /// Mean edge length at the last (re)build (sizes the groups of the batch query).
    pub(super) spacing: f64,
}

impl SurfaceIndex {
    /// Indexes `mesh` with the default BVH options; fails on a mesh without triangles.
    pub fn new(mesh: TriMesh) -> Result<Self, GeometryError> {
        Self::with_options(mesh, BvhOptions::default())
    }

    /// Indexes `mesh` with the given BVH options; fails on a mesh without triangles.
    pub fn with_options(mesh: TriMesh, options: BvhOptions) -> Result<Self, GeometryError> {
        if mesh.triangle_count() == 0 {
            return Err(GeometryError::EmptyMesh);
        }
        let topology = MeshTopology::new(&mesh);
        let normals = PseudoNormals::new(&mesh, &topology);
        let bvh = Bvh::build(&triangle_boxes(&mesh), options);
        let mut index = Self {
            mesh,
            topology,
            normals,
            normals_current: true,
            bvh,
            slot_triangle: Vec::new(),
            slot_corners: Vec::new(),
            packets: Vec::new(),
            scale: 0.0,
            spacing: 0.0,
        };
        index.reorder_slots();
        Ok(index)
    }

    /// The mesh at its current positions.
    pub fn mesh(&self) -> &TriMesh {
        &self.mesh
    }

    /// The mesh's connectivity.
    pub fn topology(&self) -> &MeshTopology {
        &self.topology
    }

    /// Face normals and edge/vertex pseudo-normals at the current positions.
    ///
    /// Panics after [`SurfaceIndex::refit_positions`] until [`SurfaceIndex::update_normals`].
    pub fn normals(&self) -> &PseudoNormals {
        assert!(
            self.normals_current,
            "normals are stale: call update_normals after refit_positions"
        );
        &self.normals
    }

    /// Whether the normals match the current positions.
    pub fn normals_current(&self) -> bool {
        self.normals_current
    }

    /// The triangle BVH.
    pub fn bvh(&self) -> &Bvh {
        &self.bvh
    }

    /// Moves the vertices (same count), refits the BVH and recomputes the normals; rebuilds the
    /// BVH when the refitted tree has degraded past [`BvhOptions::rebuild_cost_ratio`].
    pub fn set_positions(&mut self, positions: &[DVec3]) -> Result<BvhUpdate, GeometryError> {
        let update = self.refit_positions(positions)?;
        self.update_normals();
        Ok(update)
    }

    /// Recomputes the normals if the vertices moved since they were last computed.
    pub fn update_normals(&mut self) {
        if !self.normals_current {
            self.normals.update(&self.mesh, &self.topology);
            self.normals_current = true;
        }
    }

    /// Like [`SurfaceIndex::set_positions`] but leaves the normals stale (closest points only):
    /// the inside test and [`SurfaceIndex::normals`] need [`SurfaceIndex::update_normals`]
    /// first. The angle-weighted vertex normals are the refit's most expensive part, and
    /// queries with closest points only (skin points, Eq. 3) do not read them.
    pub fn refit_positions(&mut self, positions: &[DVec3]) -> Result<BvhUpdate, GeometryError> {
        self.mesh.set_positions(positions)?;
        self.normals_current = false;
        self.copy_corners();
        let bvh = &self.bvh;
        let corners = &self.slot_corners;
        let leaf_boxes: Vec<Aabb> = (0..bvh.leaf_count())
            .map(|leaf| padded_aabb(corners[bvh.leaf_slots(leaf)].as_flattened()))
            .collect();
        let mesh = &self.mesh;
        let update = self
            .bvh
            .refit_or_rebuild(&leaf_boxes, || triangle_boxes(mesh));
        if update == BvhUpdate::Rebuilt {
            self.reorder_slots();
        }
        Ok(update)
    }

    /// Moves the vertices and always rebuilds the BVH from scratch.
    pub fn set_positions_and_rebuild(&mut self, positions: &[DVec3]) -> Result<(), GeometryError> {
        self.mesh.set_positions(positions)?;
        self.normals.update(&self.mesh, &self.topology);
        self.normals_current = true;
        self.bvh.rebuild(&triangle_boxes(&self.mesh));
        self.reorder_slots();
        Ok(())
    }

    /// Re-reads the BVH's slot order, then the slots' corners and packets, and the mean edge
    /// length (the batch query's grouping scale; kept between rebuilds).
    fn reorder_slots(&mut self) {
        self.slot_triangle.clear();
        self.slot_triangle
            .extend_from_slice(self.bvh.primitive_order());
        self.copy_corners();
        let perimeter: f64 = self
            .slot_corners
            .iter()
            .map(|[a, b, c]| a.distance(*b) + b.distance(*c) + c.distance(*a))
            .sum();
        self.spacing = perimeter / (3 * self.slot_corners.len()).max(1) as f64;
    }

    /// Copies the corner positions into slot order and repacks the leaves.
    fn copy_corners(&mut self) {
        let mesh = &self.mesh;
        self.slot_corners.clear();
        self.slot_corners.extend(
            self.slot_triangle
                .iter()
                .map(|&t| mesh.triangle_positions(t as usize)),
        );
        let bvh = &self.bvh;
        let corners = &self.slot_corners;
        self.packets.clear();
        self.packets.extend(
            (0..bvh.leaf_count()).map(|leaf| TrianglePacket::new(&corners[bvh.leaf_slots(leaf)])),
        );
        self.scale = mesh
            .positions()
            .iter()
            .fold(0.0, |m: f64, p| m.max(p.abs().max_element()));
    }
}

fn triangle_boxes(mesh: &TriMesh) -> Vec<Aabb> {
    (0..mesh.triangle_count())
        .map(|t| padded_aabb(&mesh.triangle_positions(t)))
        .collect()
}
