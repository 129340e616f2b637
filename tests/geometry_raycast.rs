//! Ray casting: exact hits on known shapes, agreement with a brute-force loop, occlusion
//! consistent with the first hit, degenerate inputs.

use bodyfuse::geometry::raycast::RayIndex;
use bodyfuse::geometry::shapes::{grid, icosphere};
use bodyfuse::geometry::TriMesh;
use bodyfuse::random::SplitMix;
use glam::DVec3;

/// Brute-force first hit: (t, triangle) over every triangle (Möller-Trumbore in f64).
fn brute(mesh: &TriMesh, o: DVec3, d: DVec3) -> Option<(f64, usize)> {
    let mut best: Option<(f64, usize)> = None;
    for t in 0..mesh.triangle_count() {
        let [a, b, c] = mesh.triangle_positions(t);
        let (e1, e2) = (b - a, c - a);
        let p = d.cross(e2);
        let det = e1.dot(p);
        if det == 0.0 {
            continue;
        }
        let s = o - a;
        let u = s.dot(p) / det;
        let q = s.cross(e1);
        let v = d.dot(q) / det;
        let tt = e2.dot(q) / det;
        if u >= 0.0 && v >= 0.0 && u + v <= 1.0 && tt >= 0.0 && best.is_none_or(|b| tt < b.0) {
            best = Some((tt, t));
        }
    }
    best
}

#[test]
fn a_ray_down_onto_a_plane_hits_at_its_height() {
    let mesh = grid(11, 11, 0.1);
    let index = RayIndex::new(&mesh);
    let hit = index
        .first_hit(
            DVec3::new(0.33, 0.47, 2.0),
            DVec3::new(0.0, 0.0, -1.0),
            0.0,
            10.0,
        )
        .expect("hit");
    assert!((hit.t - 2.0).abs() < 1e-12);
    assert!((hit.point - DVec3::new(0.33, 0.47, 0.0)).length() < 1e-12);
    assert!((hit.barycentric.element_sum() - 1.0).abs() < 1e-12);
    assert!(hit.barycentric.min_element() >= 0.0);
    let [a, b, c] = mesh.triangle_positions(hit.triangle as usize);
    let q = a * hit.barycentric.x + b * hit.barycentric.y + c * hit.barycentric.z;
    assert!((q - hit.point).length() < 1e-12);
    // Too short a ray, or one pointing away, misses.
    assert!(index
        .first_hit(
            DVec3::new(0.33, 0.47, 2.0),
            DVec3::new(0.0, 0.0, -1.0),
            0.0,
            1.5
        )
        .is_none());
    assert!(index
        .first_hit(
            DVec3::new(0.33, 0.47, 2.0),
            DVec3::new(0.0, 0.0, 1.0),
            0.0,
            10.0
        )
        .is_none());
}

#[test]
fn first_hits_match_brute_force_on_a_sphere() {
    let mesh = icosphere(3, 1.0);
    let index = RayIndex::new(&mesh);
    let mut rng = SplitMix::new(7);
    for _ in 0..300 {
        let o = DVec3::new(
            rng.uniform(-2.0, 2.0),
            rng.uniform(-2.0, 2.0),
            rng.uniform(-2.0, 2.0),
        ) * 1.5;
        let d = DVec3::new(
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
        );
        let ours = index.first_hit(o, d, 0.0, f64::INFINITY);
        let reference = brute(&mesh, o, d);
        match (ours, reference) {
            (Some(h), Some((t, _))) => assert!((h.t - t).abs() < 1e-9, "{} vs {t}", h.t),
            (None, None) => {}
            (a, b) => panic!("ray {o} {d}: {a:?} vs {b:?}"),
        }
        assert_eq!(
            index.occluded(o, d, 0.0, f64::INFINITY),
            reference.is_some()
        );
        if let Some((t, _)) = reference {
            // Occlusion respects the interval.
            assert!(!index.occluded(o, d, 0.0, t * 0.999));
            assert!(index.occluded(o, d, 0.0, t * 1.001));
        }
    }
}

#[test]
fn rays_from_the_centre_leave_a_sphere_at_its_radius() {
    let index = RayIndex::new(&icosphere(4, 2.0));
    for d in [DVec3::X, DVec3::NEG_Y, DVec3::new(0.3, 0.5, -0.8)] {
        let hit = index
            .first_hit(DVec3::ZERO, d.normalize(), 0.0, 10.0)
            .expect("inside hits");
        // The tessellation lies within 0.2 % of the radius.
        assert!(hit.t <= 2.0 + 1e-9 && hit.t > 1.995, "{}", hit.t);
    }
}

#[test]
fn degenerate_rays_and_empty_meshes_hit_nothing() {
    let empty = RayIndex::new(&TriMesh::new(Vec::new(), Vec::new()).unwrap());
    assert_eq!(empty.triangle_count(), 0);
    assert!(empty.first_hit(DVec3::ZERO, DVec3::X, 0.0, 1.0).is_none());
    assert!(!empty.occluded(DVec3::ZERO, DVec3::X, 0.0, 1.0));
    let index = RayIndex::new(&icosphere(1, 1.0));
    assert!(index
        .first_hit(DVec3::ZERO, DVec3::ZERO, 0.0, 1.0)
        .is_none());
    assert!(index.first_hit(DVec3::NAN, DVec3::X, 0.0, 1.0).is_none());
    assert!(index.first_hit(DVec3::ZERO, DVec3::X, 2.0, 1.0).is_none());
}
