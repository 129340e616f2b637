//! Geometry query benchmarks on a body-sized mesh (13,380 vertices, a union of 17 capsules) with
//! 150k scan-like points: closest point (cold, chained, warm; random and Morton order), BVH refit
//! and rebuild, nearest vertex, geodesic distances, and parry3d's projection as the reference.
//! One thread. Runs natively and as WebAssembly (wasm32-wasip1 under Node).

use std::hint::black_box;

use bodyfuse::geometry::shapes::CapsuleBody;
use bodyfuse::geometry::{
    geodesic_distances, morton_order, ClosestPoint, GeodesicMethod, NearestVertex, SurfaceIndex,
    TraversalStack, TriMesh, VertexIndex,
};
use criterion::measurement::WallTime;
use criterion::{criterion_group, criterion_main, BatchSize, BenchmarkGroup, Criterion};
use glam::DVec3;

const QUERIES: usize = 150_000;

struct Scene {
    mesh: TriMesh,
    /// The mesh after a small smooth deformation (about 5 mm): one optimiser step.
    moved: Vec<DVec3>,
    random: Vec<DVec3>,
    morton: Vec<DVec3>,
}

fn scene() -> Scene {
    let body = CapsuleBody::adult();
    let mesh = body.mesh(13_380);
    let random = body.scan_points(QUERIES, 0.02, 1);
    let morton = morton_order(&random)
        .iter()
        .map(|&i| random[i as usize])
        .collect();
    let moved = mesh
        .positions()
        .iter()
        .map(|&p| p + DVec3::new((p.y * 9.0).sin(), (p.x * 7.0).cos(), (p.z * 11.0).sin()) * 0.003)
        .collect();
    eprintln!(
        "body-like mesh: {} vertices, {} triangles; {} queries (2% far outliers)",
        mesh.vertex_count(),
        mesh.triangle_count(),
        QUERIES
    );
    Scene {
        mesh,
        moved,
        random,
        morton,
    }
}

fn cold(index: &SurfaceIndex, queries: &[DVec3]) -> f64 {
    let mut stack = TraversalStack::default();
    queries
        .iter()
        .map(|&q| {
            index
                .closest_point_with(q, None, &mut stack)
                .map_or(0.0, |c| c.distance_squared)
        })
        .sum()
}

fn closest_points(c: &mut Criterion) {
    let s = scene();
    let index = SurfaceIndex::new(s.mesh.clone()).unwrap();
    // Hints from the previous optimiser iteration: answers on the mesh before its last step.
    let mut before = SurfaceIndex::new(s.mesh.clone()).unwrap();
    before.set_positions(&s.moved).unwrap();
    let previous = |queries: &[DVec3]| {
        let mut r = vec![None; queries.len()];
        before.closest_points(queries, &mut r);
        r
    };
    let (previous_random, previous_morton) = (previous(&s.random), previous(&s.morton));

    let mut g = c.benchmark_group("closest_point_150k");
    g.sample_size(10);
    g.bench_function("cold_random_order", |b| {
        b.iter(|| black_box(cold(&index, &s.random)))
    });
    g.bench_function("cold_morton_order", |b| {
        b.iter(|| black_box(cold(&index, &s.morton)))
    });
    let mut results: Vec<Option<ClosestPoint>> = vec![None; QUERIES];
    g.bench_function("chained_morton_order", |b| {
        b.iter(|| {
            results.fill(None);
            index.closest_points(&s.morton, &mut results);
            black_box(&results);
        })
    });
    g.bench_function("warm_random_order", |b| {
        b.iter_batched_ref(
            || previous_random.clone(),
            |results| index.closest_points(&s.random, results),
            BatchSize::LargeInput,
        )
    });
    g.bench_function("warm_morton_order", |b| {
        b.iter_batched_ref(
            || previous_morton.clone(),
            |results| index.closest_points(&s.morton, results),
            BatchSize::LargeInput,
        )
    });
    g.bench_function("warm_morton_order_with_inside_test", |b| {
        b.iter_batched_ref(
            || previous_morton.clone(),
            |results| {
                index.closest_points(&s.morton, results);
                s.morton
                    .iter()
                    .zip(results.iter())
                    .filter(|(q, r)| r.is_some_and(|r| index.is_inside(**q, &r)))
                    .count()
            },
            BatchSize::LargeInput,
        )
    });
    parry_reference(&mut g, &s);
    // Sorting the scan once per frame makes it coherent (the fitting's recommended order).
    g.bench_function("morton_order_of_the_queries", |b| {
        b.iter(|| black_box(morton_order(&s.random)))
    });
    g.finish();
}

fn parry_reference(g: &mut BenchmarkGroup<WallTime>, s: &Scene) {
    use parry3d::query::PointQuery;
    let parry = parry3d::shape::TriMesh::new(
        s.mesh.positions().iter().map(|p| p.as_vec3()).collect(),
        s.mesh.triangles().to_vec(),
    )
    .unwrap();
    let run = |queries: &[DVec3]| -> f32 {
        queries
            .iter()
            .map(|q| {
                let q = q.as_vec3();
                let (proj, _feature) = parry.project_local_point_and_get_feature(q);
                proj.point.distance_squared(q)
            })
            .sum()
    };
    g.bench_function("parry3d_random_order", |b| {
        b.iter(|| black_box(run(&s.random)))
    });
    g.bench_function("parry3d_morton_order", |b| {
        b.iter(|| black_box(run(&s.morton)))
    });
}

fn bvh_maintenance(c: &mut Criterion) {
    let s = scene();
    let mut index = SurfaceIndex::new(s.mesh.clone()).unwrap();
    let mut g = c.benchmark_group("bvh");
    g.sample_size(20);
    let mut flip = false;
    g.bench_function("set_positions_refit", |b| {
        b.iter(|| {
            flip = !flip;
            let p = if flip {
                &s.moved[..]
            } else {
                s.mesh.positions()
            };
            black_box(index.set_positions(p).unwrap());
        })
    });
    g.bench_function("set_positions_rebuild", |b| {
        b.iter(|| {
            index.set_positions_and_rebuild(&s.moved).unwrap();
            black_box(&index);
        })
    });
    g.bench_function("build_index", |b| {
        b.iter(|| black_box(SurfaceIndex::new(s.mesh.clone()).unwrap()))
    });
    g.finish();
}

fn nearest_vertices(c: &mut Criterion) {
    let s = scene();
    let mut index = VertexIndex::new(s.mesh.positions()).unwrap();
    let mut g = c.benchmark_group("nearest_vertex_150k");
    g.sample_size(10);
    let mut results: Vec<Option<NearestVertex>> = vec![None; QUERIES];
    g.bench_function("chained_morton_order", |b| {
        b.iter(|| {
            index.nearest_vertices(&s.morton, &mut results);
            black_box(&results);
        })
    });
    g.bench_function("cold_random_order", |b| {
        b.iter(|| {
            let mut stack = TraversalStack::default();
            let sum: f64 = s
                .random
                .iter()
                .map(|&q| {
                    index
                        .nearest_vertex_with(q, None, &mut stack)
                        .map_or(0.0, |v| v.distance_squared)
                })
                .sum();
            black_box(sum)
        })
    });
    g.bench_function("refit", |b| {
        b.iter(|| black_box(index.set_positions(&s.moved).unwrap()))
    });
    g.finish();
}

fn geodesics(c: &mut Criterion) {
    let s = scene();
    let topology = bodyfuse::geometry::MeshTopology::new(&s.mesh);
    // "Cloth" sources: a shirt and trousers region (everything between the knees and the neck,
    // arms above the elbows), the skin weights' distance is taken from their vertices.
    let sources: Vec<u32> = (0..s.mesh.vertex_count() as u32)
        .filter(|&v| {
            let p = s.mesh.positions()[v as usize];
            p.y > 0.5 && p.y < 1.4 && p.x.abs() < 0.3
        })
        .collect();
    let mut g = c.benchmark_group("geodesic");
    g.sample_size(20);
    for (name, method) in [
        ("fast_marching_cloth_sources", GeodesicMethod::FastMarching),
        ("edge_graph_cloth_sources", GeodesicMethod::EdgeGraph),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| black_box(geodesic_distances(&s.mesh, &topology, &sources, method).unwrap()))
        });
    }
    // The capsule parts are separate surfaces; a connected body-sized stand-in for one source:
    // an icosphere (10,242 vertices) stretched to a torso-like ellipsoid.
    let sphere = bodyfuse::geometry::shapes::icosphere(5, 1.0);
    let ellipsoid = TriMesh::new(
        sphere
            .positions()
            .iter()
            .map(|p| *p * DVec3::new(0.25, 0.85, 0.15))
            .collect(),
        sphere.triangles().to_vec(),
    )
    .unwrap();
    let ellipsoid_topology = bodyfuse::geometry::MeshTopology::new(&ellipsoid);
    g.bench_function("fast_marching_one_source_ellipsoid_10k", |b| {
        b.iter(|| {
            let d = geodesic_distances(
                &ellipsoid,
                &ellipsoid_topology,
                &[0],
                GeodesicMethod::FastMarching,
            );
            black_box(d.unwrap())
        })
    });
    g.finish();
}

criterion_group!(
    benches,
    closest_points,
    bvh_maintenance,
    nearest_vertices,
    geodesics
);
criterion_main!(benches);
