//! Face normals and the pseudo-normals of edges and vertices (Baerentzen and Aanaes 2005).
//!
//! The inside indicator delta_i of Eq. 4 compares the vector from the closest point to the scan
//! point with "the mesh surface normal" there. On a face that is the face normal; on an edge it is
//! the normalised sum of the unit normals of the faces sharing it; on a vertex it is the
//! angle-weighted sum of the unit normals of the faces around it. With these, the sign is exact
//! for closed, consistently oriented meshes, and degrades gracefully at open boundaries (an edge
//! with one face uses that face's normal).

use glam::DVec3;

use super::feature::Feature;
use super::mesh::TriMesh;
use super::topology::MeshTopology;

/// Unit normals of every face, edge and vertex of a mesh; recompute after the mesh moves.
///
/// A zero-area triangle has a zero normal and contributes nothing to its neighbours; a feature
/// whose normals cancel (or that has only degenerate faces) gets a zero normal.
#[derive(Debug, Clone, Default)]
pub struct PseudoNormals {
    face: Vec<DVec3>,
    edge: Vec<DVec3>,
    vertex: Vec<DVec3>,
}

impl PseudoNormals {
    /// Computes all normals of `mesh`, whose connectivity is `topology`.
    pub fn new(mesh: &TriMesh, topology: &MeshTopology) -> Self {
        let mut normals = Self::default();
        normals.update(mesh, topology);
        normals
    }

    /// Recomputes the normals in place for new positions of the same connectivity.
    pub fn update(&mut self, mesh: &TriMesh, topology: &MeshTopology) {
        let positions = mesh.positions();
        self.face.clear();
        self.face.extend(mesh.triangles().iter().map(|&[a, b, c]| {
            let (a, b, c) = (
                positions[a as usize],
                positions[b as usize],
                positions[c as usize],
            );
            (b - a).cross(c - a).normalize_or_zero()
        }));

        self.edge.clear();
        self.edge.extend((0..topology.edges().len()).map(|e| {
            let sum: DVec3 = topology
                .edge_faces(e)
                .iter()
                .map(|&t| self.face[t as usize])
                .sum();
            sum.normalize_or_zero()
        }));

        self.vertex.clear();
        self.vertex.resize(mesh.vertex_count(), DVec3::ZERO);
        for (t, tri) in mesh.triangles().iter().enumerate() {
            let n = self.face[t];
            if n == DVec3::ZERO {
                continue;
            }
            let angles = corner_angles(tri.map(|v| positions[v as usize]));
            for (corner, angle) in angles.into_iter().enumerate() {
                self.vertex[tri[corner] as usize] += n * angle;
            }
        }
        for n in &mut self.vertex {
            *n = n.normalize_or_zero();
        }
    }

    /// Unit normal of triangle `t` (zero if it has no area).
    pub fn face(&self, t: usize) -> DVec3 {
        self.face[t]
    }

    /// Pseudo-normal of undirected edge `edge` (see [`MeshTopology::edges`]).
    pub fn edge(&self, edge: usize) -> DVec3 {
        self.edge[edge]
    }

    /// Angle-weighted pseudo-normal of vertex `v`.
    pub fn vertex(&self, v: usize) -> DVec3 {
        self.vertex[v]
    }

    /// The normal the inside test of Eq. 4 uses at `feature`: face normal, edge or vertex
    /// pseudo-normal. Falls back to the face normal of `triangle` when the pseudo-normal is zero.
    pub fn at(&self, topology: &MeshTopology, triangle: u32, feature: Feature) -> DVec3 {
        let n = match feature {
            Feature::Face(t) => self.face[t as usize],
            Feature::Edge(t, e) => {
                self.edge[topology.triangle_edges()[t as usize][e as usize] as usize]
            }
            Feature::Vertex(v) => self.vertex[v as usize],
        };
        if n == DVec3::ZERO {
            self.face[triangle as usize]
        } else {
            n
        }
    }
}

/// Interior angles of a triangle with positive area at its three corners: two from `acos`, the
/// third as their complement to pi (saves a third of the inverse cosines, the refit's hot spot).
fn corner_angles([a, b, c]: [DVec3; 3]) -> [f64; 3] {
    let at_a = (b - a).angle_between(c - a);
    let at_b = (c - b).angle_between(a - b);
    [at_a, at_b, (std::f64::consts::PI - at_a - at_b).max(0.0)]
}
