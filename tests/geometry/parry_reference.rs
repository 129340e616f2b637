//! Closest points and features against parry3d's point projection (f32) on the same meshes.

use bodyfuse::geometry::{SurfaceIndex, TriMesh};
use glam::DVec3;
use parry3d::query::PointQuery;
use parry3d::shape::{FeatureId, TriMesh as ParryMesh};

use crate::common::{bumpy_sphere, feature_vertices, query_points, random_soup};

fn parry_mesh(mesh: &TriMesh) -> ParryMesh {
    let vertices = mesh.positions().iter().map(|p| p.as_vec3()).collect();
    ParryMesh::new(vertices, mesh.triangles().to_vec()).unwrap()
}

/// parry's feature mapped to mesh vertices (its local edge 2 is corners 0-2, the same edge as ours).
fn parry_feature_vertices(mesh: &TriMesh, triangle: u32, feature: FeatureId) -> Vec<u32> {
    let tri = mesh.triangles()[triangle as usize];
    let mut v = match feature {
        FeatureId::Vertex(i) => vec![tri[i as usize]],
        FeatureId::Edge(0) => vec![tri[0], tri[1]],
        FeatureId::Edge(1) => vec![tri[1], tri[2]],
        FeatureId::Edge(_) => vec![tri[0], tri[2]],
        _ => tri.to_vec(),
    };
    v.sort_unstable();
    v
}

/// Whether a triangle is a near-collinear sliver (sine of its corner angle below 1e-4).
fn is_sliver(mesh: &TriMesh, t: u32) -> bool {
    let [a, b, c] = mesh.triangle_positions(t as usize);
    (b - a).cross(c - a).length() <= 1e-4 * (b - a).length() * (c - a).length()
}

/// The distinct corner positions of a feature, as sortable bit patterns.
fn corner_points(mesh: &TriMesh, vertices: &[u32]) -> Vec<[u64; 3]> {
    let mut points: Vec<[u64; 3]> = vertices
        .iter()
        .map(|&v| mesh.positions()[v as usize].to_array().map(f64::to_bits))
        .collect();
    points.sort_unstable();
    points.dedup();
    points
}

fn compare(mesh: TriMesh, queries: &[DVec3]) -> (usize, usize) {
    let parry = parry_mesh(&mesh);
    let index = SurfaceIndex::new(mesh.clone()).unwrap();
    let (mut same_feature, mut compared, mut parry_missed) = (0, 0, 0);
    for &q in queries {
        let ours = index.closest_point(q).unwrap();
        let (proj, feature) = parry.project_local_point_and_get_feature(q.as_vec3());
        let theirs = proj.point.as_dvec3();
        let d_theirs = theirs.distance(q);
        let scale = 1.0 + q.length();
        // Never farther than parry (up to its f32 precision). Where parry is farther, it missed
        // a near-degenerate sliver (collinear corners up to f32 rounding), which its f32
        // projection does not handle reliably.
        assert!(
            ours.distance() <= d_theirs + 2e-6 * scale,
            "{q}: ours {ours:?}, parry {theirs} ({feature:?})"
        );
        if ours.distance() < d_theirs - 2e-6 * scale {
            assert!(
                is_sliver(&mesh, ours.triangle),
                "{q}: ours {ours:?}, parry {theirs} ({feature:?})"
            );
            parry_missed += 1;
            continue;
        }
        // Our point is on our triangle; parry's triangle, evaluated in f64, is no closer than ours.
        let [a, b, c] = mesh.triangle_positions(proj.subshape as usize);
        let recomputed = bodyfuse::geometry::closest_point_triangle(q, a, b, c);
        assert!(ours.distance_squared <= recomputed.distance_squared);
        // Feature labels are compared where they are well defined: away from the surface, and on
        // proper triangles (on a collinear sliver one edge covers the others).
        let proper = !is_sliver(&mesh, ours.triangle) && !is_sliver(&mesh, proj.subshape);
        if ours.point.distance(theirs) < 1e-5 * scale && ours.distance() > 1e-4 && proper {
            compared += 1;
            // Compared as point sets: coincident vertices (repeated corners) are the same feature.
            let ours_v = corner_points(&mesh, &feature_vertices(&mesh, ours.feature));
            let theirs_v = corner_points(
                &mesh,
                &parry_feature_vertices(&mesh, proj.subshape, feature),
            );
            if ours_v == theirs_v {
                same_feature += 1;
            } else {
                // A different label is acceptable only on the boundary between two adjacent
                // features, where f32 rounding decides: the point is then on the smaller one.
                let (small, large) = if ours_v.len() <= theirs_v.len() {
                    (&ours_v, &theirs_v)
                } else {
                    (&theirs_v, &ours_v)
                };
                assert!(
                    small.iter().all(|v| large.contains(v)),
                    "{q}: ours {ours:?}, parry {feature:?} on {}",
                    proj.subshape
                );
                let p = |v: &[u64; 3]| {
                    DVec3::new(
                        f64::from_bits(v[0]),
                        f64::from_bits(v[1]),
                        f64::from_bits(v[2]),
                    )
                };
                let off = match small.as_slice() {
                    [v] => ours.point.distance(p(v)),
                    [x, y] => {
                        let r = bodyfuse::geometry::closest_point_triangle(
                            ours.point,
                            p(x),
                            p(y),
                            p(y),
                        );
                        r.distance_squared.sqrt()
                    }
                    _ => 0.0,
                };
                assert!(
                    off < 1e-5 * scale,
                    "{q}: ours {ours:?}, parry {feature:?} on {} ({off})",
                    proj.subshape
                );
            }
        }
    }
    eprintln!("{} queries: same feature {same_feature} of {compared} compared; parry missed {parry_missed}", queries.len());
    (same_feature, compared)
}

#[test]
fn closest_points_match_parry3d() {
    let sphere = bumpy_sphere(3, 21);
    let queries = query_points(&sphere, 3000, 22);
    let (same, compared) = compare(sphere, &queries);
    assert!(
        compared > 1000 && same as f64 > 0.98 * compared as f64,
        "{same} of {compared}"
    );

    let soup = random_soup(400, 23);
    let queries = query_points(&soup, 3000, 24);
    let (same, compared) = compare(soup, &queries);
    assert!(
        compared > 1000 && same as f64 > 0.98 * compared as f64,
        "{same} of {compared}"
    );
}
