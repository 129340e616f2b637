//! One midpoint subdivision of the model mesh: every triangle becomes four, every edge gets a
//! vertex at its midpoint. Positions of new vertices are the midpoints of their edge's posed
//! ends, so the refined skin lies exactly on the ground-truth body's flat triangles while cloth
//! offsets and wrinkles get twice the resolution (about 6 mm edges on the default model).

use glam::DVec3;
use std::collections::HashMap;

/// The refined connectivity of a mesh.
#[derive(Clone, Debug)]
pub struct Refinement {
    /// For each refined vertex, the coarse vertices it is the midpoint of (`a == b` for a
    /// coarse vertex, which keeps its index).
    pub parents: Vec<[u32; 2]>,
    /// Refined triangles, same orientation as the coarse ones.
    pub triangles: Vec<[u32; 3]>,
    /// The coarse triangle each refined triangle lies in.
    pub coarse_triangle: Vec<u32>,
}

impl Refinement {
    /// Subdivides `triangles` over `n_vertices` coarse vertices.
    pub fn new(n_vertices: usize, triangles: &[[u32; 3]]) -> Self {
        let mut parents: Vec<[u32; 2]> = (0..n_vertices as u32).map(|i| [i, i]).collect();
        let mut edge_vertex: HashMap<(u32, u32), u32> = HashMap::with_capacity(triangles.len() * 2);
        let mut midpoint = |a: u32, b: u32, parents: &mut Vec<[u32; 2]>| -> u32 {
            let key = (a.min(b), a.max(b));
            *edge_vertex.entry(key).or_insert_with(|| {
                parents.push([key.0, key.1]);
                (parents.len() - 1) as u32
            })
        };
        let mut refined = Vec::with_capacity(triangles.len() * 4);
        let mut coarse = Vec::with_capacity(triangles.len() * 4);
        for (t, &[a, b, c]) in triangles.iter().enumerate() {
            let ab = midpoint(a, b, &mut parents);
            let bc = midpoint(b, c, &mut parents);
            let ca = midpoint(c, a, &mut parents);
            refined.extend_from_slice(&[[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
            coarse.extend_from_slice(&[t as u32; 4]);
        }
        Self {
            parents,
            triangles: refined,
            coarse_triangle: coarse,
        }
    }

    /// Number of refined vertices.
    pub fn vertex_count(&self) -> usize {
        self.parents.len()
    }

    /// Refined positions from coarse ones (midpoints of the parents).
    pub fn positions(&self, coarse: &[DVec3], out: &mut Vec<DVec3>) {
        out.clear();
        out.extend(
            self.parents
                .iter()
                .map(|&[a, b]| (coarse[a as usize] + coarse[b as usize]) * 0.5),
        );
    }

    /// Refined unit normals from coarse vertex normals (normalised sums of the parents').
    pub fn normals(&self, coarse: &[DVec3], out: &mut Vec<DVec3>) {
        out.clear();
        out.extend(self.parents.iter().map(|&[a, b]| {
            (coarse[a as usize] + coarse[b as usize])
                .try_normalize()
                .unwrap_or(coarse[a as usize])
        }));
    }

    /// Any per-vertex quantity averaged from the parents with `mix`.
    pub fn map<T: Clone>(&self, coarse: &[T], mix: impl Fn(&T, &T) -> T) -> Vec<T> {
        self.parents
            .iter()
            .map(|&[a, b]| {
                if a == b {
                    coarse[a as usize].clone()
                } else {
                    mix(&coarse[a as usize], &coarse[b as usize])
                }
            })
            .collect()
    }
}
