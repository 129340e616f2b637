//! The BVH closest-point query equals brute force, with and without hints, before and after
//! refits and rebuilds; bad inputs give errors, not panics.

use bodyfuse::geometry::shapes::{grid, icosphere};
use bodyfuse::geometry::{
    morton_order, BvhOptions, BvhUpdate, ClosestPoint, Feature, GeometryError, SurfaceIndex,
    TraversalStack, TriMesh,
};
use bodyfuse::random::SplitMix;
use glam::DVec3;
use proptest::prelude::*;

use crate::common::{assert_consistent, bumpy_sphere, query_points, random_soup};

fn assert_matches_brute_force(index: &SurfaceIndex, queries: &[DVec3]) {
    let mut stack = TraversalStack::default();
    let mut rng = SplitMix::new(3);
    for &q in queries {
        let expected = index.closest_point_brute_force(q).unwrap();
        assert_eq!(index.closest_point(q), Some(expected), "query {q}");
        let hint = (rng.next_u64() % index.mesh().triangle_count() as u64) as u32;
        assert_eq!(
            index.closest_point_with(q, Some(hint), &mut stack),
            Some(expected)
        );
        assert_consistent(index.mesh(), q, &expected);
    }
}

#[test]
fn bvh_equals_brute_force_on_meshes_and_soups() {
    for leaf in [1, 4, 8] {
        let options = BvhOptions {
            max_leaf_size: leaf,
            ..BvhOptions::default()
        };
        for mesh in [bumpy_sphere(3, 1), random_soup(500, 2)] {
            let queries = query_points(&mesh, 600, 4);
            let index = SurfaceIndex::with_options(mesh, options).unwrap();
            assert_matches_brute_force(&index, &queries);
        }
    }
}

#[test]
fn batch_with_warm_starts_equals_single_queries() {
    let mesh = bumpy_sphere(3, 5);
    let queries = query_points(&mesh, 1000, 6);
    let index = SurfaceIndex::new(mesh).unwrap();
    let expected: Vec<_> = queries.iter().map(|&q| index.closest_point(q)).collect();
    let mut results = vec![None; queries.len()];
    index.closest_points(&queries, &mut results);
    assert_eq!(results, expected);
    // Second pass warm-starts every query from its previous answer.
    index.closest_points(&queries, &mut results);
    assert_eq!(results, expected);
    // Morton order gives the same answers per point.
    let order = morton_order(&queries);
    let sorted: Vec<DVec3> = order.iter().map(|&i| queries[i as usize]).collect();
    let mut sorted_results = vec![None; sorted.len()];
    index.closest_points(&sorted, &mut sorted_results);
    for (k, &i) in order.iter().enumerate() {
        assert_eq!(sorted_results[k], expected[i as usize]);
    }
}

#[test]
fn refit_and_rebuild_keep_answers_exact() {
    let mesh = bumpy_sphere(3, 7);
    let queries = query_points(&mesh, 500, 8);
    let mut index = SurfaceIndex::new(mesh.clone()).unwrap();
    let before: Vec<_> = queries.iter().map(|&q| index.closest_point(q)).collect();
    // Moving the vertices to where they were must refit to exactly the same answers.
    assert_eq!(
        index.set_positions(mesh.positions()).unwrap(),
        BvhUpdate::Refit
    );
    let after: Vec<_> = queries.iter().map(|&q| index.closest_point(q)).collect();
    assert_eq!(before, after);

    // Small motion refits; large motion eventually triggers a rebuild; both stay exact.
    let mut rng = SplitMix::new(9);
    let mut saw_rebuild = false;
    for step in 0..6 {
        let scale = if step < 3 { 0.01 } else { 0.5 };
        let moved: Vec<DVec3> = mesh
            .positions()
            .iter()
            .map(|&p| p + rng.direction() * scale * rng.unit() + DVec3::X * p.y * p.y * scale)
            .collect();
        let update = index.set_positions(&moved).unwrap();
        saw_rebuild |= update == BvhUpdate::Rebuilt;
        assert_matches_brute_force(&index, &queries[..200]);
        let fresh =
            SurfaceIndex::new(TriMesh::new(moved.clone(), mesh.triangles().to_vec()).unwrap())
                .unwrap();
        for &q in &queries[..200] {
            assert_eq!(index.closest_point(q), fresh.closest_point(q));
        }
    }
    assert!(
        saw_rebuild,
        "large motion should degrade the refitted tree past the policy"
    );
    index.set_positions_and_rebuild(mesh.positions()).unwrap();
    let rebuilt: Vec<_> = queries.iter().map(|&q| index.closest_point(q)).collect();
    assert_eq!(before, rebuilt);
}

/// The edge `[lo, hi]` a feature names, or `None` for faces and vertices.
fn edge_of(mesh: &TriMesh, feature: Feature) -> Option<[u32; 2]> {
    let Feature::Edge(t, e) = feature else {
        return None;
    };
    let tri = mesh.triangles()[t as usize];
    let (a, b) = (tri[e as usize], tri[(e as usize + 1) % 3]);
    Some([a.min(b), a.max(b)])
}

#[test]
fn features_on_an_exact_grid() {
    // Dyadic coordinates: every query below is exactly on (or exactly above) its feature.
    let mesh = grid(6, 5, 1.0);
    let index = SurfaceIndex::new(mesh.clone()).unwrap();
    for (v, &p) in mesh.positions().iter().enumerate() {
        for dz in [0.0, 0.5, -2.0] {
            let cp = index.closest_point(p + DVec3::Z * dz).unwrap();
            assert_eq!(cp.feature, Feature::Vertex(v as u32));
            assert_eq!(cp.point, p);
        }
    }
    for (t, tri) in mesh.triangles().iter().enumerate() {
        let [a, b, c] = mesh.triangle_positions(t);
        let inside = (a * 2.0 + b + c) * 0.25;
        let cp = index.closest_point(inside + DVec3::Z * 0.75).unwrap();
        assert_eq!(cp.feature, Feature::Face(t as u32));
        assert_eq!(cp.barycentric, DVec3::new(0.5, 0.25, 0.25));
        for e in 0..3 {
            let (x, y) = (tri[e], tri[(e + 1) % 3]);
            for dz in [0.0, 0.25] {
                let q = (mesh.positions()[x as usize] + mesh.positions()[y as usize]) * 0.5
                    + DVec3::Z * dz;
                let cp = index.closest_point(q).unwrap();
                assert_eq!(
                    edge_of(&mesh, cp.feature),
                    Some([x.min(y), x.max(y)]),
                    "{q}: {cp:?}"
                );
                assert_eq!(cp.distance_squared, dz * dz);
            }
        }
    }
}

#[test]
fn features_on_a_convex_sphere() {
    let mesh = icosphere(2, 1.0);
    let index = SurfaceIndex::new(mesh.clone()).unwrap();
    let normals = index.normals();
    for (v, &p) in mesh.positions().iter().enumerate() {
        let cp = index.closest_point(p + normals.vertex(v) * 0.01).unwrap();
        assert_eq!(cp.feature, Feature::Vertex(v as u32));
    }
    for (t, tri) in mesh.triangles().iter().enumerate() {
        let [a, b, c] = mesh.triangle_positions(t);
        let cp = index
            .closest_point((a + b + c) / 3.0 + normals.face(t) * 1e-3)
            .unwrap();
        assert_eq!(cp.feature, Feature::Face(t as u32));
        let cp = index.closest_point((a + b) * 0.5 * 1.01).unwrap();
        assert_eq!(
            edge_of(&mesh, cp.feature),
            Some([tri[0].min(tri[1]), tri[0].max(tri[1])])
        );
    }
}

#[test]
fn points_on_a_bumpy_mesh_project_onto_themselves() {
    let mesh = bumpy_sphere(3, 10);
    let index = SurfaceIndex::new(mesh.clone()).unwrap();
    for (v, &p) in mesh.positions().iter().enumerate() {
        assert_eq!(
            index.closest_point(p).unwrap().feature,
            Feature::Vertex(v as u32)
        );
    }
    for t in 0..mesh.triangle_count() {
        let [a, b, _] = mesh.triangle_positions(t);
        let q = (a + b) * 0.5;
        let cp = index.closest_point(q).unwrap();
        assert!(cp.distance_squared < 1e-30, "{cp:?}");
        assert!(cp.point.distance(q) < 1e-15);
    }
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    assert_eq!(
        SurfaceIndex::new(TriMesh::new(vec![DVec3::ZERO], vec![]).unwrap()).err(),
        Some(GeometryError::EmptyMesh)
    );
    assert!(matches!(
        TriMesh::new(vec![DVec3::ZERO; 2], vec![[0, 1, 2]]),
        Err(GeometryError::VertexIndexOutOfRange {
            triangle: 0,
            vertex: 2,
            ..
        })
    ));
    assert!(matches!(
        TriMesh::new(vec![DVec3::NAN; 3], vec![[0, 1, 2]]),
        Err(GeometryError::NonFiniteVertex { vertex: 0 })
    ));
    // All-degenerate mesh: one point repeated, a segment.
    let points = TriMesh::new(vec![DVec3::ONE; 3], vec![[0, 1, 2], [0, 0, 0]]).unwrap();
    let index = SurfaceIndex::new(points).unwrap();
    let cp = index.closest_point(DVec3::ZERO).unwrap();
    assert!((cp.distance_squared - 3.0).abs() < 1e-15);
    assert_eq!(index.closest_point(DVec3::NAN), None);
    assert!(!index.is_inside(DVec3::ZERO, &cp));
    let mut index = index;
    assert!(matches!(
        index.set_positions(&[DVec3::ZERO]),
        Err(GeometryError::VertexCountMismatch { .. })
    ));
    assert!(matches!(
        index.set_positions(&[DVec3::INFINITY; 3]),
        Err(GeometryError::NonFiniteVertex { .. })
    ));
    // A single triangle (the BVH root is a leaf).
    let one = TriMesh::new(vec![DVec3::ZERO, DVec3::X, DVec3::Y], vec![[0, 1, 2]]).unwrap();
    let index = SurfaceIndex::new(one).unwrap();
    assert_eq!(
        index
            .closest_point(DVec3::new(0.2, 0.2, 1.0))
            .unwrap()
            .feature,
        Feature::Face(0)
    );
}

fn mesh_strategy() -> impl Strategy<Value = TriMesh> {
    (1usize..120, any::<u64>()).prop_map(|(n, seed)| random_soup(n, seed))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn bvh_answer_equals_brute_force(mesh in mesh_strategy(), seed in any::<u64>(), leaf in 1u32..9) {
        let queries = query_points(&mesh, 60, seed);
        let index = SurfaceIndex::with_options(mesh, BvhOptions { max_leaf_size: leaf, ..BvhOptions::default() }).unwrap();
        for q in queries {
            let expected: Option<ClosestPoint> = index.closest_point_brute_force(q);
            prop_assert_eq!(index.closest_point(q), expected);
        }
    }

    #[test]
    fn refitted_answer_equals_brute_force(mesh in mesh_strategy(), seed in any::<u64>(), scale in 0.0..0.3f64) {
        let queries = query_points(&mesh, 40, seed);
        let mut rng = SplitMix::new(seed);
        let moved: Vec<DVec3> = mesh.positions().iter().map(|&p| p + rng.direction() * scale).collect();
        let mut index = SurfaceIndex::new(mesh).unwrap();
        index.set_positions(&moved).unwrap();
        for q in queries {
            prop_assert_eq!(index.closest_point(q), index.closest_point_brute_force(q));
        }
    }
}

#[test]
fn grouped_batch_equals_single_queries_on_a_body() {
    // Dense, coherent scan-like queries (the batch groups them) with outliers and bad points.
    let body = bodyfuse::geometry::shapes::CapsuleBody::adult();
    let mesh = body.mesh(3000);
    let mut queries = body.scan_points(6000, 0.05, 51);
    queries[100] = DVec3::NAN;
    queries[101] = DVec3::new(0.0, 1.0, 30.0);
    let order = morton_order(&queries);
    let sorted: Vec<DVec3> = order.iter().map(|&i| queries[i as usize]).collect();
    let mut index = SurfaceIndex::new(mesh.clone()).unwrap();
    for order_name in ["morton", "given"] {
        let qs = if order_name == "morton" {
            &sorted
        } else {
            &queries
        };
        let mut results = vec![None; qs.len()];
        index.closest_points(qs, &mut results);
        for (q, r) in qs.iter().zip(&results) {
            assert_eq!(*r, index.closest_point(*q), "{order_name} order, {q}");
        }
        // Warm-started from those answers after the mesh moved.
        let moved: Vec<DVec3> = mesh
            .positions()
            .iter()
            .map(|&p| p + DVec3::new(p.y.sin(), 0.0, p.x.cos()) * 0.004)
            .collect();
        index.set_positions(&moved).unwrap();
        index.closest_points(qs, &mut results);
        for (k, (q, r)) in qs.iter().zip(&results).enumerate() {
            assert_eq!(*r, index.closest_point(*q), "{order_name} order, warm, {q}");
            if k % 10 == 0 {
                assert_eq!(*r, index.closest_point_brute_force(*q));
            }
        }
        index.set_positions(mesh.positions()).unwrap();
    }
}

#[test]
fn indices_can_be_shared_across_threads() {
    fn assert_send_sync<T: Send + Sync>() {}
    assert_send_sync::<SurfaceIndex>();
    assert_send_sync::<bodyfuse::geometry::VertexIndex>();
    // Chunks of one batch, answered from several threads, equal the single-threaded batch.
    let mesh = bumpy_sphere(3, 61);
    let queries = query_points(&mesh, 4000, 62);
    let index = SurfaceIndex::new(mesh).unwrap();
    let mut serial = vec![None; queries.len()];
    index.closest_points(&queries, &mut serial);
    let mut parallel = vec![None; queries.len()];
    std::thread::scope(|scope| {
        for (q, r) in queries.chunks(1000).zip(parallel.chunks_mut(1000)) {
            let index = &index;
            scope.spawn(move || index.closest_points(q, r));
        }
    });
    assert_eq!(serial, parallel);
}
