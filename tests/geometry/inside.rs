//! The inside indicator of Eq. 4 (pseudo-normals) on a sphere, a body-like union of capsules and
//! an open mesh; compared with parry3d's pseudo-normal inside test too.

use bodyfuse::geometry::shapes::{icosphere, CapsuleBody};
use bodyfuse::geometry::{Feature, SurfaceIndex, TriMesh};
use bodyfuse::random::SplitMix;
use glam::DVec3;
use parry3d::query::PointQuery;
use parry3d::shape::{TriMesh as ParryMesh, TriMeshFlags};

#[test]
fn sign_on_a_sphere_with_every_feature_kind() {
    let mesh = icosphere(4, 1.0);
    let index = SurfaceIndex::new(mesh.clone()).unwrap();
    let mut rng = SplitMix::new(31);
    let mut kinds = [0usize; 3];
    for _ in 0..20000 {
        let r = rng.uniform(0.3, 1.7);
        if (r - 1.0).abs() < 2e-3 {
            continue; // within the tessellation's sag of the true sphere
        }
        let q = rng.direction() * r;
        let cp = index.closest_point(q).unwrap();
        assert_eq!(index.is_inside(q, &cp), r < 1.0, "r {r}: {cp:?}");
        assert_eq!(index.signed_distance(q, &cp) < 0.0, r < 1.0);
        kinds[match cp.feature {
            Feature::Face(_) => 0,
            Feature::Edge(..) => 1,
            Feature::Vertex(_) => 2,
        }] += 1;
    }
    // Points straight off vertices and edges (inside and out) exercise the pseudo-normals.
    for (v, &p) in mesh.positions().iter().enumerate() {
        for (scale, inside) in [(0.9, true), (1.1, false)] {
            let cp = index.closest_point(p * scale).unwrap();
            assert_eq!(
                index.is_inside(p * scale, &cp),
                inside,
                "vertex {v}: {cp:?}"
            );
        }
    }
    for t in 0..mesh.triangle_count() {
        let [a, b, _] = mesh.triangle_positions(t);
        for (scale, inside) in [(0.95, true), (1.05, false)] {
            let q = (a + b) * 0.5 * scale;
            let cp = index.closest_point(q).unwrap();
            assert_eq!(index.is_inside(q, &cp), inside);
        }
    }
    assert!(kinds.iter().all(|&k| k > 0), "{kinds:?}");
}

#[test]
fn sign_on_a_body_like_mesh() {
    let body = CapsuleBody::adult();
    let mesh = body.mesh(13380);
    let index = SurfaceIndex::new(mesh.clone()).unwrap();
    let parry = ParryMesh::with_flags(
        mesh.positions().iter().map(|p| p.as_vec3()).collect(),
        mesh.triangles().to_vec(),
        TriMeshFlags::ORIENTED | TriMeshFlags::HALF_EDGE_TOPOLOGY,
    );
    let mut rng = SplitMix::new(32);
    let mut checked = 0;
    for (p, n) in body.sample_surface(20000, &mut rng) {
        let q = p + n * rng.uniform(-0.03, 0.05);
        let sdf = body.signed_distance(q);
        // Away from the tessellation's sag, and away from seams where parts overlap (there the
        // nearest mesh surface may be a part buried in another one).
        let near_parts = body
            .capsules
            .iter()
            .filter(|c| c.signed_distance(q) < 0.03)
            .count();
        if sdf.abs() < 2e-3 || near_parts != 1 {
            continue;
        }
        let cp = index.closest_point(q).unwrap();
        assert_eq!(index.is_inside(q, &cp), sdf < 0.0, "{q}: sdf {sdf}, {cp:?}");
        // The signed distance matches the analytic one up to the facets' sag on thin parts.
        assert!(
            (index.signed_distance(q, &cp) - sdf).abs() < 5e-3,
            "{q}: sdf {sdf}"
        );
        checked += 1;
    }
    assert!(checked > 5000, "{checked}");
    // Per part, each capsule mesh is closed and oriented, so parry's pseudo-normal test agrees.
    if let Ok(parry) = parry {
        let mut rng = SplitMix::new(33);
        for (p, n) in body.sample_surface(2000, &mut rng) {
            let q = p + n * rng.uniform(-0.03, 0.05);
            let cp = index.closest_point(q).unwrap();
            if cp.distance() < 2e-3 {
                continue;
            }
            let theirs = parry.project_local_point(q.as_vec3(), false);
            if theirs.point.as_dvec3().distance(cp.point) < 1e-5 {
                assert_eq!(index.is_inside(q, &cp), theirs.is_inside, "{q}");
            }
        }
    }
}

#[test]
fn open_mesh_is_handled_gracefully() {
    // A sphere with a polar cap removed: an open cavity, like the body model's mouth or eyes.
    let sphere = icosphere(4, 1.0);
    let kept: Vec<[u32; 3]> = sphere
        .triangles()
        .iter()
        .copied()
        .filter(|t| {
            t.iter()
                .map(|&v| sphere.positions()[v as usize].y)
                .sum::<f64>()
                < 3.0 * 0.8
        })
        .collect();
    let mesh = TriMesh::new(sphere.positions().to_vec(), kept).unwrap();
    let index = SurfaceIndex::new(mesh).unwrap();
    let mut rng = SplitMix::new(34);
    for _ in 0..5000 {
        let d = rng.direction();
        let r = rng.uniform(0.5, 1.5);
        let q = d * r;
        let cp = index.closest_point(q).unwrap();
        // Whatever the point, the answer is finite and the sign is defined.
        assert!(cp.point.is_finite());
        let inside = index.is_inside(q, &cp);
        // Far from the hole (and away from the surface), the sign is right.
        if d.y < 0.3 && (r - 1.0).abs() > 2e-3 {
            assert_eq!(inside, r < 1.0, "{q}");
        }
    }
}

#[test]
fn degenerate_and_folded_features_never_panic() {
    // Two coincident opposite triangles (their normals cancel on the shared edges), a zero-area
    // triangle and a duplicate vertex.
    let positions = vec![
        DVec3::ZERO,
        DVec3::X,
        DVec3::Y,
        DVec3::ZERO,
        DVec3::new(2.0, 0.0, 0.0),
    ];
    let triangles = vec![[0, 1, 2], [0, 2, 1], [1, 4, 3], [3, 3, 3]];
    let index = SurfaceIndex::new(TriMesh::new(positions, triangles).unwrap()).unwrap();
    let mut rng = SplitMix::new(35);
    for _ in 0..2000 {
        let q = rng.direction() * rng.uniform(0.0, 3.0);
        let cp = index.closest_point(q).unwrap();
        let n = index.normal_at(&cp);
        assert!(n.is_finite());
        let _ = index.signed_distance(q, &cp);
    }
}
