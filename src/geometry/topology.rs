//! Mesh connectivity: undirected edges, the faces around each edge and around each vertex.
//!
//! Computed once per connectivity (the body's triangles never change while it deforms) and
//! shared by the pseudo-normals (edge and vertex normals) and the geodesic distances.

use super::mesh::TriMesh;

/// Compressed rows: the items of row `i` are `items[offsets[i]..offsets[i + 1]]`.
#[derive(Debug, Clone, Default)]
struct Rows {
    offsets: Vec<u32>,
    items: Vec<u32>,
}

impl Rows {
    /// Groups `(row, item)` pairs into rows; `pairs` must be sorted by row.
    fn from_sorted_pairs(row_count: usize, pairs: impl Iterator<Item = (u32, u32)>) -> Self {
        let mut offsets = vec![0u32; row_count + 1];
        let mut items = Vec::new();
        for (row, item) in pairs {
            offsets[row as usize + 1] += 1;
            items.push(item);
        }
        for i in 0..row_count {
            offsets[i + 1] += offsets[i];
        }
        Self { offsets, items }
    }

    fn row(&self, i: usize) -> &[u32] {
        &self.items[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }
}

/// Edges and adjacency of a [`TriMesh`].
///
/// Local edge `e` of a triangle `[i0, i1, i2]` runs from corner `e` to corner `(e + 1) % 3`:
/// edge 0 is i0-i1, edge 1 is i1-i2, edge 2 is i2-i0. Boundary edges have one face, manifold
/// interior edges two, non-manifold edges more; all are handled.
#[derive(Debug, Clone, Default)]
pub struct MeshTopology {
    edges: Vec<[u32; 2]>,
    triangle_edges: Vec<[u32; 3]>,
    edge_faces: Rows,
    vertex_faces: Rows,
    vertex_neighbours: Rows,
}

impl MeshTopology {
    /// Computes the connectivity of `mesh` (deterministic: edges are numbered in sorted order).
    pub fn new(mesh: &TriMesh) -> Self {
        let triangles = mesh.triangles();
        let vertex_count = mesh.vertex_count();

        // Every (undirected edge, triangle, local edge), sorted so equal edges are adjacent.
        let mut half_edges: Vec<([u32; 2], u32, u8)> = Vec::with_capacity(3 * triangles.len());
        for (t, tri) in triangles.iter().enumerate() {
            for e in 0..3u8 {
                let (a, b) = (tri[e as usize], tri[(e as usize + 1) % 3]);
                half_edges.push(([a.min(b), a.max(b)], t as u32, e));
            }
        }
        half_edges.sort_unstable();

        let mut edges: Vec<[u32; 2]> = Vec::new();
        let mut triangle_edges = vec![[0u32; 3]; triangles.len()];
        let mut edge_face_pairs = Vec::with_capacity(half_edges.len());
        for &(key, t, e) in &half_edges {
            if edges.last() != Some(&key) {
                edges.push(key);
            }
            let edge = (edges.len() - 1) as u32;
            triangle_edges[t as usize][e as usize] = edge;
            edge_face_pairs.push((edge, t));
        }
        edge_face_pairs.dedup();
        let edge_faces = Rows::from_sorted_pairs(edges.len(), edge_face_pairs.into_iter());

        let mut vertex_face_pairs: Vec<(u32, u32)> = triangles
            .iter()
            .enumerate()
            .flat_map(|(t, tri)| tri.iter().map(move |&v| (v, t as u32)))
            .collect();
        vertex_face_pairs.sort_unstable();
        vertex_face_pairs.dedup();
        let vertex_faces = Rows::from_sorted_pairs(vertex_count, vertex_face_pairs.into_iter());

        let mut neighbour_pairs: Vec<(u32, u32)> = edges
            .iter()
            .filter(|[a, b]| a != b)
            .flat_map(|&[a, b]| [(a, b), (b, a)])
            .collect();
        neighbour_pairs.sort_unstable();
        let vertex_neighbours = Rows::from_sorted_pairs(vertex_count, neighbour_pairs.into_iter());

        Self {
            edges,
            triangle_edges,
            edge_faces,
            vertex_faces,
            vertex_neighbours,
        }
    }

    /// Undirected edges as `[lower, higher]` vertex index pairs.
    pub fn edges(&self) -> &[[u32; 2]] {
        &self.edges
    }

    /// The undirected edge index of each triangle's local edges 0, 1, 2.
    pub fn triangle_edges(&self) -> &[[u32; 3]] {
        &self.triangle_edges
    }

    /// Triangles sharing undirected edge `edge` (one on a boundary, two inside a manifold).
    pub fn edge_faces(&self, edge: usize) -> &[u32] {
        self.edge_faces.row(edge)
    }

    /// Triangles that use vertex `vertex`.
    pub fn vertex_faces(&self, vertex: usize) -> &[u32] {
        self.vertex_faces.row(vertex)
    }

    /// Vertices joined to `vertex` by an edge.
    pub fn vertex_neighbours(&self, vertex: usize) -> &[u32] {
        self.vertex_neighbours.row(vertex)
    }

    /// Whether undirected edge `edge` has exactly one face (an open boundary or a cavity's rim).
    pub fn is_boundary_edge(&self, edge: usize) -> bool {
        self.edge_faces(edge).len() == 1
    }
}
