//! Errors of the geometry module: malformed meshes are reported, never panicked on.

use thiserror::Error;

/// Why a mesh or a query input was rejected.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum GeometryError {
    /// The mesh has no triangles: there is no surface to query.
    #[error("the mesh has no triangles")]
    EmptyMesh,
    /// A triangle names a vertex that does not exist.
    #[error("triangle {triangle} names vertex {vertex}, but the mesh has {vertex_count} vertices")]
    VertexIndexOutOfRange {
        /// Index of the offending triangle.
        triangle: usize,
        /// The vertex index it names.
        vertex: u32,
        /// Number of vertices in the mesh.
        vertex_count: usize,
    },
    /// A vertex position is NaN or infinite.
    #[error("vertex {vertex} has a non-finite position")]
    NonFiniteVertex {
        /// Index of the offending vertex.
        vertex: usize,
    },
    /// New positions were given for a mesh with a different number of vertices.
    #[error("expected {expected} vertex positions, got {got}")]
    VertexCountMismatch {
        /// The mesh's vertex count.
        expected: usize,
        /// The number of positions given.
        got: usize,
    },
    /// A source vertex for a geodesic distance does not exist.
    #[error("source vertex {vertex} does not exist (the mesh has {vertex_count} vertices)")]
    SourceOutOfRange {
        /// The vertex index given.
        vertex: u32,
        /// Number of vertices in the mesh.
        vertex_count: usize,
    },
}
