//! Shared helpers: random meshes and points, and feature comparison.

use bodyfuse::geometry::shapes::icosphere;
use bodyfuse::geometry::{ClosestPoint, Feature, TriMesh};
use bodyfuse::random::SplitMix;
use glam::DVec3;

/// A value that is exactly representable in f32 (so f32 and f64 references see the same input).
pub fn f32_exact(p: DVec3) -> DVec3 {
    p.as_vec3().as_dvec3()
}

/// An icosphere with every vertex jittered radially and tangentially (non-convex, irregular).
pub fn bumpy_sphere(subdivisions: u32, seed: u64) -> TriMesh {
    let sphere = icosphere(subdivisions, 1.0);
    let mut rng = SplitMix::new(seed);
    let positions: Vec<DVec3> = sphere
        .positions()
        .iter()
        .map(|&p| f32_exact(p * rng.uniform(0.8, 1.2) + rng.direction() * 0.02))
        .collect();
    TriMesh::new(positions, sphere.triangles().to_vec()).unwrap()
}

/// A soup of random triangles in the unit cube, some of them degenerate (collinear corners,
/// repeated corners, coincident triangles).
pub fn random_soup(count: usize, seed: u64) -> TriMesh {
    let mut rng = SplitMix::new(seed);
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for t in 0..count {
        let base = DVec3::new(rng.unit(), rng.unit(), rng.unit());
        let a = base;
        let b = base + rng.direction() * rng.uniform(0.01, 0.2);
        let c = match t % 7 {
            0 => a + (b - a) * rng.uniform(-0.5, 1.5), // collinear
            1 => a,                                    // repeated corner
            _ => base + rng.direction() * rng.uniform(0.01, 0.2),
        };
        let first = positions.len() as u32;
        positions.extend([a, b, c].map(f32_exact));
        triangles.push([first, first + 1, first + 2]);
        if t % 11 == 0 {
            triangles.push([first, first + 1, first + 2]); // duplicate triangle
        }
    }
    TriMesh::new(positions, triangles).unwrap()
}

/// Query points: near and far random points, plus mesh vertices and edge points exactly.
pub fn query_points(mesh: &TriMesh, count: usize, seed: u64) -> Vec<DVec3> {
    let mut rng = SplitMix::new(seed);
    let centre = mesh.positions().iter().sum::<DVec3>() / mesh.vertex_count() as f64;
    (0..count)
        .map(|i| {
            let t = mesh.triangles()[rng.next_u64() as usize % mesh.triangle_count()];
            let p = |k: usize| mesh.positions()[t[k] as usize];
            let q = match i % 6 {
                0 => p(0),                                              // exactly on a vertex
                1 => p(0) + (p(1) - p(0)) * 0.5,                        // on an edge
                2 => centre + rng.direction() * rng.uniform(3.0, 30.0), // far away
                _ => p(0) + rng.direction() * rng.uniform(0.0, 0.3),    // near
            };
            f32_exact(q)
        })
        .collect()
}

/// The feature as a set of mesh vertices (edges shared by two triangles compare equal).
pub fn feature_vertices(mesh: &TriMesh, feature: Feature) -> Vec<u32> {
    let mut v = match feature {
        Feature::Face(t) => mesh.triangles()[t as usize].to_vec(),
        Feature::Edge(t, e) => {
            let tri = mesh.triangles()[t as usize];
            vec![tri[e as usize], tri[(e as usize + 1) % 3]]
        }
        Feature::Vertex(v) => vec![v],
    };
    v.sort_unstable();
    v
}

/// Checks a result's internal consistency: barycentrics on the simplex, zero off the feature,
/// and the point they give.
pub fn assert_consistent(mesh: &TriMesh, query: DVec3, cp: &ClosestPoint) {
    let tri = mesh.triangles()[cp.triangle as usize];
    let b = cp.barycentric;
    assert!(
        b.min_element() >= 0.0 && (b.element_sum() - 1.0).abs() < 1e-12,
        "{cp:?}"
    );
    let active = feature_vertices(mesh, cp.feature);
    for k in 0..3 {
        if !active.contains(&tri[k]) {
            assert_eq!(b[k], 0.0, "weight off the feature: {cp:?}");
        }
    }
    let corners = mesh.triangle_positions(cp.triangle as usize);
    let point = corners[0] * b.x + corners[1] * b.y + corners[2] * b.z;
    assert!(point.distance(cp.point) < 1e-12, "{cp:?}");
    assert!(
        (query.distance_squared(cp.point) - cp.distance_squared).abs()
            <= 1e-12 * (1.0 + cp.distance_squared)
    );
}
