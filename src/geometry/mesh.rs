//! The triangle mesh that every query runs on: f64 vertex positions and u32 triangles.

use glam::DVec3;

use super::error::GeometryError;

/// A triangle mesh (the body surface M(T_Est, theta) of section 4.1, or any other).
///
/// Positions are f64 (the optimiser's precision); triangles index them counter-clockwise seen
/// from outside, so face normals point out. Construction checks indices and finiteness; zero-area
/// triangles, duplicate vertices and unreferenced vertices are allowed.
#[derive(Debug, Clone)]
pub struct TriMesh {
    positions: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
}

impl TriMesh {
    /// Builds a mesh, rejecting out-of-range indices and non-finite positions.
    pub fn new(positions: Vec<DVec3>, triangles: Vec<[u32; 3]>) -> Result<Self, GeometryError> {
        check_finite(&positions)?;
        let vertex_count = positions.len();
        for (triangle, tri) in triangles.iter().enumerate() {
            if let Some(&vertex) = tri.iter().find(|&&v| v as usize >= vertex_count) {
                return Err(GeometryError::VertexIndexOutOfRange {
                    triangle,
                    vertex,
                    vertex_count,
                });
            }
        }
        Ok(Self {
            positions,
            triangles,
        })
    }

    /// Vertex positions.
    pub fn positions(&self) -> &[DVec3] {
        &self.positions
    }

    /// Triangles as vertex index triples.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// The three corner positions of triangle `t` (panics if `t` is out of range, like indexing).
    pub fn triangle_positions(&self, t: usize) -> [DVec3; 3] {
        let [a, b, c] = self.triangles[t];
        [
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        ]
    }

    /// Replaces the vertex positions (same count, finite), keeping the connectivity.
    pub fn set_positions(&mut self, positions: &[DVec3]) -> Result<(), GeometryError> {
        if positions.len() != self.positions.len() {
            return Err(GeometryError::VertexCountMismatch {
                expected: self.positions.len(),
                got: positions.len(),
            });
        }
        check_finite(positions)?;
        self.positions.copy_from_slice(positions);
        Ok(())
    }
}

/// Each vertex's share of the surface: a third of the area of every triangle touching it (the
/// barycentric dual area; the shares sum to the mesh's area). Triangles with an index out of
/// range of `positions` are skipped.
pub fn vertex_areas(positions: &[DVec3], triangles: &[[u32; 3]]) -> Vec<f64> {
    let mut areas = vec![0.0; positions.len()];
    for t in triangles {
        if t.iter().any(|&i| i as usize >= positions.len()) {
            continue;
        }
        let [a, b, c] = t.map(|i| positions[i as usize]);
        let third = (b - a).cross(c - a).length() / 6.0;
        for &i in t {
            areas[i as usize] += third;
        }
    }
    areas
}

/// Rejects NaN or infinite positions, naming the first.
pub(super) fn check_finite(positions: &[DVec3]) -> Result<(), GeometryError> {
    match positions.iter().position(|p| !p.is_finite()) {
        Some(vertex) => Err(GeometryError::NonFiniteVertex { vertex }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vertex_areas_share_each_triangle_in_thirds() {
        // A unit square as two triangles, plus a triangle with an index out of range.
        let p = [DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.0), DVec3::Y];
        let areas = vertex_areas(&p, &[[0, 1, 2], [0, 2, 3], [0, 1, 9]]);
        let third = 0.5 / 3.0;
        let expected = [2.0 * third, third, 2.0 * third, third];
        for (a, e) in areas.iter().zip(expected) {
            assert!((a - e).abs() < 1e-15, "{areas:?}");
        }
        assert!((areas.iter().sum::<f64>() - 1.0).abs() < 1e-15);
    }
}
