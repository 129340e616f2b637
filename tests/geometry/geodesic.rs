//! Geodesic distances against exact ones on a plane grid and a sphere (great circles).

use bodyfuse::geometry::shapes::{grid, icosphere};
use bodyfuse::geometry::{
    geodesic_distances, GeodesicMethod, GeometryError, MeshTopology, TriMesh,
};
use glam::DVec3;

struct Error {
    max_abs: f64,
    mean_rel: f64,
}

fn error(
    mesh: &TriMesh,
    sources: &[u32],
    method: GeodesicMethod,
    exact: impl Fn(DVec3) -> f64,
) -> Error {
    let topology = MeshTopology::new(mesh);
    let d = geodesic_distances(mesh, &topology, sources, method).unwrap();
    let (mut max_abs, mut rel_sum, mut count) = (0.0f64, 0.0, 0);
    for (v, &p) in mesh.positions().iter().enumerate() {
        let e = exact(p);
        max_abs = max_abs.max((d[v] - e).abs());
        if e > 0.05 {
            rel_sum += (d[v] - e).abs() / e;
            count += 1;
        }
    }
    Error {
        max_abs,
        mean_rel: rel_sum / count as f64,
    }
}

fn report(name: &str, fm: &Error, dj: &Error) {
    eprintln!(
        "{name}: fast marching max {:.4} mean rel {:.3}%; edge graph max {:.4} mean rel {:.3}%",
        fm.max_abs,
        100.0 * fm.mean_rel,
        dj.max_abs,
        100.0 * dj.mean_rel
    );
}

#[test]
fn plane_grid_point_source() {
    let mesh = grid(101, 101, 0.01);
    let centre = 50 * 101 + 50;
    let c = mesh.positions()[centre];
    let exact = |p: DVec3| p.distance(c);
    let fm = error(&mesh, &[centre as u32], GeodesicMethod::FastMarching, exact);
    let dj = error(&mesh, &[centre as u32], GeodesicMethod::EdgeGraph, exact);
    report("plane 101x101, point source", &fm, &dj);
    assert!(
        fm.mean_rel < 0.02 && fm.max_abs < 0.02,
        "{} {}",
        fm.mean_rel,
        fm.max_abs
    );
    assert!(fm.mean_rel < dj.mean_rel / 2.0);
}

#[test]
fn plane_grid_line_source_is_exact() {
    // Every vertex on x = 0 is a source: the distance is x, and straight fronts are exact.
    let mesh = grid(60, 40, 0.02);
    let sources: Vec<u32> = (0..40).map(|j| (j * 60) as u32).collect();
    let fm = error(&mesh, &sources, GeodesicMethod::FastMarching, |p| p.x);
    let dj = error(&mesh, &sources, GeodesicMethod::EdgeGraph, |p| p.x);
    report("plane 60x40, line source", &fm, &dj);
    assert!(fm.max_abs < 1e-12, "{}", fm.max_abs);
}

#[test]
fn sphere_great_circles() {
    let mesh = icosphere(5, 1.0);
    let source = mesh.positions()[0];
    let great_circle = |p: DVec3| {
        p.normalize()
            .dot(source.normalize())
            .clamp(-1.0, 1.0)
            .acos()
    };
    let fm = error(&mesh, &[0], GeodesicMethod::FastMarching, great_circle);
    let dj = error(&mesh, &[0], GeodesicMethod::EdgeGraph, great_circle);
    report("icosphere 10242 vertices, point source", &fm, &dj);
    assert!(
        fm.mean_rel < 0.02 && fm.max_abs < 0.03,
        "{} {}",
        fm.mean_rel,
        fm.max_abs
    );
    assert!(fm.mean_rel < dj.mean_rel);

    // A cap of sources (like a cloth region): distance to the nearest source vertex.
    let cap: Vec<u32> = (0..mesh.vertex_count() as u32)
        .filter(|&v| mesh.positions()[v as usize].y > 0.7)
        .collect();
    let cap_points: Vec<DVec3> = cap.iter().map(|&v| mesh.positions()[v as usize]).collect();
    let nearest_source = |p: DVec3| {
        cap_points
            .iter()
            .map(|s| p.normalize().dot(s.normalize()).clamp(-1.0, 1.0).acos())
            .fold(f64::INFINITY, f64::min)
    };
    let fm = error(&mesh, &cap, GeodesicMethod::FastMarching, nearest_source);
    let dj = error(&mesh, &cap, GeodesicMethod::EdgeGraph, nearest_source);
    report("icosphere 10242 vertices, cap source", &fm, &dj);
    assert!(fm.mean_rel < 0.02, "{}", fm.mean_rel);
    assert!(fm.mean_rel < dj.mean_rel);
}

#[test]
fn unreachable_and_bad_sources() {
    let two = TriMesh::new(
        vec![
            DVec3::ZERO,
            DVec3::X,
            DVec3::Y,
            DVec3::Z * 5.0,
            DVec3::Z * 5.0 + DVec3::X,
            DVec3::Z * 5.0 + DVec3::Y,
        ],
        vec![[0, 1, 2], [3, 4, 5]],
    )
    .unwrap();
    let topology = MeshTopology::new(&two);
    let d = geodesic_distances(&two, &topology, &[0], GeodesicMethod::FastMarching).unwrap();
    assert_eq!(&d[..3], &[0.0, 1.0, 1.0]);
    assert!(d[3..].iter().all(|x| x.is_infinite()));
    let none = geodesic_distances(&two, &topology, &[], GeodesicMethod::FastMarching).unwrap();
    assert!(none.iter().all(|x| x.is_infinite()));
    assert!(matches!(
        geodesic_distances(&two, &topology, &[6], GeodesicMethod::EdgeGraph),
        Err(GeometryError::SourceOutOfRange { vertex: 6, .. })
    ));
}
