//! Nearest vertex: equals brute force, before and after refits.

use bodyfuse::geometry::shapes::CapsuleBody;
use bodyfuse::geometry::{NearestVertex, VertexIndex};
use bodyfuse::random::SplitMix;
use glam::DVec3;
use proptest::prelude::*;

fn brute_force(points: &[DVec3], q: DVec3) -> Option<NearestVertex> {
    points
        .iter()
        .enumerate()
        .map(|(v, p)| NearestVertex {
            vertex: v as u32,
            distance_squared: q.distance_squared(*p),
        })
        .min_by(|a, b| {
            a.distance_squared
                .total_cmp(&b.distance_squared)
                .then(a.vertex.cmp(&b.vertex))
        })
}

#[test]
fn nearest_vertex_on_a_body_like_mesh() {
    let body = CapsuleBody::adult();
    let mesh = body.mesh(4000);
    let queries = body.scan_points(3000, 0.05, 41);
    let mut index = VertexIndex::new(mesh.positions()).unwrap();
    let mut results = vec![None; queries.len()];
    index.nearest_vertices(&queries, &mut results);
    for (q, r) in queries.iter().zip(&results) {
        assert_eq!(*r, brute_force(mesh.positions(), *q));
        assert_eq!(index.nearest_vertex(*q), *r);
    }
    let mut rng = SplitMix::new(42);
    let moved: Vec<DVec3> = mesh
        .positions()
        .iter()
        .map(|&p| p + rng.direction() * 0.01)
        .collect();
    index.set_positions(&moved).unwrap();
    for q in &queries[..500] {
        assert_eq!(index.nearest_vertex(*q), brute_force(&moved, *q));
    }
}

#[test]
fn empty_and_duplicate_points() {
    let index = VertexIndex::new(&[]).unwrap();
    assert!(index.is_empty());
    assert_eq!(index.nearest_vertex(DVec3::ZERO), None);
    let index = VertexIndex::new(&[DVec3::ONE; 5]).unwrap();
    assert_eq!(index.nearest_vertex(DVec3::ZERO).unwrap().vertex, 0);
    assert_eq!(index.nearest_vertex(DVec3::NAN), None);
    assert!(VertexIndex::new(&[DVec3::NAN]).is_err());
}

#[test]
fn squared_distances_per_query() {
    let index = VertexIndex::new(&[DVec3::ZERO, DVec3::X]).unwrap();
    let d2 = index.nearest_squared_distances(&[
        DVec3::new(0.0, 0.5, 0.0),
        DVec3::new(1.0, 0.0, 0.25),
        DVec3::NAN,
    ]);
    assert_eq!(d2[..2], [0.25, 0.0625]);
    assert_eq!(d2[2], f64::INFINITY);
    assert!(VertexIndex::new(&[])
        .unwrap()
        .nearest_squared_distances(&[DVec3::ZERO])[0]
        .is_infinite());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn equals_brute_force(seed in any::<u64>(), n in 1usize..400) {
        let mut rng = SplitMix::new(seed);
        let points: Vec<DVec3> = (0..n).map(|_| DVec3::new(rng.unit(), rng.unit(), rng.unit()).round() * 0.5 + rng.direction() * 0.1).collect();
        let index = VertexIndex::new(&points).unwrap();
        for _ in 0..50 {
            let q = rng.direction() * rng.uniform(0.0, 2.0);
            prop_assert_eq!(index.nearest_vertex(q), brute_force(&points, q));
        }
    }
}
