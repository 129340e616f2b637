//! Procedural meshes with known geometry, for tests and benchmarks: a plane grid, an icosphere
//! and a body-like union of capsules (random data comes from `crate::random`).
//!
//! The body-like mesh stands in for the body model in benchmarks until the real one is embedded.

mod capsule_body;

pub use capsule_body::{Capsule, CapsuleBody};

use std::collections::HashMap;

use glam::DVec3;

use super::mesh::TriMesh;

/// A flat `nx` x `ny` vertex grid in the z = 0 plane with the given spacing, two triangles per
/// cell (alternating diagonals), normals along +z.
pub fn grid(nx: usize, ny: usize, spacing: f64) -> TriMesh {
    let nx = nx.max(2);
    let ny = ny.max(2);
    let positions = (0..ny)
        .flat_map(|j| (0..nx).map(move |i| DVec3::new(i as f64 * spacing, j as f64 * spacing, 0.0)))
        .collect();
    let mut triangles = Vec::with_capacity(2 * (nx - 1) * (ny - 1));
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            let v = |di: usize, dj: usize| ((j + dj) * nx + i + di) as u32;
            if (i + j) % 2 == 0 {
                triangles.push([v(0, 0), v(1, 0), v(1, 1)]);
                triangles.push([v(0, 0), v(1, 1), v(0, 1)]);
            } else {
                triangles.push([v(0, 0), v(1, 0), v(0, 1)]);
                triangles.push([v(1, 0), v(1, 1), v(0, 1)]);
            }
        }
    }
    TriMesh::new(positions, triangles).unwrap_or_else(|_| unreachable_mesh())
}

/// An icosahedron subdivided `subdivisions` times and projected onto a sphere of `radius`
/// around the origin (10 * 4^k + 2 vertices), outward normals.
pub fn icosphere(subdivisions: u32, radius: f64) -> TriMesh {
    let phi = (1.0 + 5f64.sqrt()) / 2.0;
    let mut positions: Vec<DVec3> = [
        (-1.0, phi, 0.0),
        (1.0, phi, 0.0),
        (-1.0, -phi, 0.0),
        (1.0, -phi, 0.0),
        (0.0, -1.0, phi),
        (0.0, 1.0, phi),
        (0.0, -1.0, -phi),
        (0.0, 1.0, -phi),
        (phi, 0.0, -1.0),
        (phi, 0.0, 1.0),
        (-phi, 0.0, -1.0),
        (-phi, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| DVec3::new(x, y, z).normalize())
    .collect();
    let mut triangles: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..subdivisions {
        let mut midpoints: HashMap<(u32, u32), u32> = HashMap::new();
        let mut midpoint = |a: u32, b: u32, positions: &mut Vec<DVec3>| {
            *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| {
                let p = (positions[a as usize] + positions[b as usize]).normalize();
                positions.push(p);
                (positions.len() - 1) as u32
            })
        };
        let mut next = Vec::with_capacity(triangles.len() * 4);
        for &[a, b, c] in &triangles {
            let ab = midpoint(a, b, &mut positions);
            let bc = midpoint(b, c, &mut positions);
            let ca = midpoint(c, a, &mut positions);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        triangles = next;
    }
    for p in &mut positions {
        *p *= radius;
    }
    TriMesh::new(positions, triangles).unwrap_or_else(|_| unreachable_mesh())
}

/// The generators above only build valid meshes; this keeps them panic-free regardless.
fn unreachable_mesh() -> TriMesh {
    TriMesh::new(Vec::new(), Vec::new()).expect("an empty mesh is always valid")
}
