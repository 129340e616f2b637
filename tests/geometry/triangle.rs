//! The single-triangle closest point: features, barycentrics, degenerate triangles.

use bodyfuse::geometry::{closest_point_triangle, TriangleFeature};
use bodyfuse::random::SplitMix;
use glam::DVec3;
use proptest::prelude::*;

const A: DVec3 = DVec3::new(0.0, 0.0, 0.0);
const B: DVec3 = DVec3::new(1.0, 0.0, 0.0);
const C: DVec3 = DVec3::new(0.0, 1.0, 0.0);

/// An independent reference: the in-plane projection if it is inside, else the best of the
/// three segments, each segment clamped.
fn reference(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let segment = |x: DVec3, y: DVec3| {
        let d = y - x;
        let t = if d.length_squared() > 0.0 {
            ((p - x).dot(d) / d.length_squared()).clamp(0.0, 1.0)
        } else {
            0.0
        };
        p.distance_squared(x + d * t)
    };
    let edges = segment(a, b).min(segment(b, c)).min(segment(c, a));
    let n = (b - a).cross(c - a);
    if n.length_squared() < 1e-20 {
        return edges;
    }
    let q = p - n * ((p - a).dot(n) / n.length_squared());
    let inside = [(a, b), (b, c), (c, a)]
        .iter()
        .all(|&(x, y)| (y - x).cross(q - x).dot(n) >= 0.0);
    if inside {
        edges.min(p.distance_squared(q))
    } else {
        edges
    }
}

#[test]
fn features_of_a_right_triangle() {
    let z = DVec3::Z * 0.5;
    let cases = [
        (DVec3::new(0.2, 0.2, 0.0) + z, TriangleFeature::Face),
        (DVec3::new(0.5, -0.3, 0.0) + z, TriangleFeature::Edge(0)),
        (DVec3::new(0.8, 0.8, 0.0) + z, TriangleFeature::Edge(1)),
        (DVec3::new(-0.4, 0.5, 0.0) + z, TriangleFeature::Edge(2)),
        (DVec3::new(-0.3, -0.2, 0.0) + z, TriangleFeature::Vertex(0)),
        (DVec3::new(1.5, -0.1, 0.0), TriangleFeature::Vertex(1)),
        (DVec3::new(-0.1, 1.5, 0.0), TriangleFeature::Vertex(2)),
        // Exactly on features: the lower-dimensional one is reported.
        (DVec3::new(0.5, 0.0, 0.0), TriangleFeature::Edge(0)),
        (DVec3::new(0.5, 0.0, 0.3), TriangleFeature::Edge(0)),
        (DVec3::new(0.0, 0.0, 0.0), TriangleFeature::Vertex(0)),
        (DVec3::new(1.0, 0.0, 0.0), TriangleFeature::Vertex(1)),
        (DVec3::new(0.0, 1.0, -2.0), TriangleFeature::Vertex(2)),
    ];
    for (p, feature) in cases {
        let r = closest_point_triangle(p, A, B, C);
        assert_eq!(r.feature, feature, "at {p}");
        let point = A * r.barycentric.x + B * r.barycentric.y + C * r.barycentric.z;
        assert!(point.distance(r.point) < 1e-15);
        assert!((r.distance_squared - reference(p, A, B, C)).abs() < 1e-15);
    }
    let edge = closest_point_triangle(DVec3::new(0.25, -1.0, 0.0), A, B, C);
    assert_eq!(edge.barycentric, DVec3::new(0.75, 0.25, 0.0));
    let face = closest_point_triangle(DVec3::new(0.25, 0.5, 2.0), A, B, C);
    assert!(face.barycentric.distance(DVec3::new(0.25, 0.25, 0.5)) < 1e-15);
    assert!((face.distance_squared - 4.0).abs() < 1e-15);
}

#[test]
fn degenerate_triangles_give_finite_answers() {
    let mut rng = SplitMix::new(7);
    let degenerate = [
        (A, A, A),
        (A, B, B),
        (A, B, A),
        (A, B, DVec3::new(2.0, 0.0, 0.0)),
        (A, B, DVec3::new(0.5, 0.0, 0.0)),
        (A, B, DVec3::new(0.5, 1e-300, 0.0)),
        (
            A,
            DVec3::new(1e-200, 0.0, 0.0),
            DVec3::new(0.0, 1e-200, 0.0),
        ),
    ];
    for (a, b, c) in degenerate {
        for _ in 0..200 {
            let p = rng.direction() * rng.uniform(0.0, 3.0);
            let r = closest_point_triangle(p, a, b, c);
            assert!(
                r.point.is_finite() && r.barycentric.is_finite(),
                "{a} {b} {c} {p}: {r:?}"
            );
            assert!(
                r.barycentric.min_element() >= 0.0
                    && (r.barycentric.element_sum() - 1.0).abs() < 1e-12
            );
            let expected = reference(p, a, b, c);
            assert!(
                (r.distance_squared - expected).abs() <= 1e-12 * (1.0 + expected),
                "{a} {b} {c} {p}: {r:?} vs {expected}"
            );
        }
    }
}

fn vec3(range: f64) -> impl Strategy<Value = DVec3> {
    (-range..range, -range..range, -range..range).prop_map(|(x, y, z)| DVec3::new(x, y, z))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn matches_the_reference(p in vec3(3.0), a in vec3(1.0), b in vec3(1.0), c in vec3(1.0), squash in 0.0..1.0f64) {
        // Squash sometimes flattens the triangle towards a segment.
        let c = if squash < 0.2 { a + (b - a) * squash * 5.0 + (c - a) * 1e-12 } else { c };
        let r = closest_point_triangle(p, a, b, c);
        let expected = reference(p, a, b, c);
        prop_assert!((r.distance_squared - expected).abs() <= 1e-9 * (1.0 + expected), "{:?} vs {}", r, expected);
        let point = a * r.barycentric.x + b * r.barycentric.y + c * r.barycentric.z;
        prop_assert!(point.distance(r.point) < 1e-9);
        prop_assert!(r.barycentric.min_element() >= 0.0);
    }
}
