//! The primitive a closest point lies on: a triangle's face, one of its edges, or a vertex.

/// The feature of a single triangle that holds the closest point (local numbering).
///
/// Edge `e` runs from corner `e` to corner `(e + 1) % 3`. On a boundary between features the
/// lower-dimensional one is reported (a point projecting exactly onto an edge is `Edge`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TriangleFeature {
    /// The interior of the triangle.
    Face,
    /// Local edge 0, 1 or 2.
    Edge(u8),
    /// Local corner 0, 1 or 2.
    Vertex(u8),
}

/// The mesh primitive that holds the closest point: "triangle, edge or point" of dist() in
/// section 4.1 (Eq. 3 and 4), so the fitting can take the analytic derivative of each case.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Feature {
    /// Interior of triangle `t`.
    Face(u32),
    /// Local edge `e` (corner `e` to corner `(e + 1) % 3`) of triangle `t`.
    Edge(u32, u8),
    /// Mesh vertex `v`.
    Vertex(u32),
}

impl Feature {
    /// The mesh-level feature for a triangle-level one, given the triangle index and its corners.
    pub fn from_triangle(triangle: u32, corners: [u32; 3], feature: TriangleFeature) -> Self {
        match feature {
            TriangleFeature::Face => Feature::Face(triangle),
            TriangleFeature::Edge(e) => Feature::Edge(triangle, e),
            TriangleFeature::Vertex(c) => Feature::Vertex(corners[c as usize]),
        }
    }
}
