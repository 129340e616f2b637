//! Multi-source geodesic distance on the mesh: the distance from each vertex to the nearest
//! source vertex. Section 4.1's skin weight g is a logistic of this distance (on the alignment)
//! to the nearest cloth vertex.
//!
//! [`GeodesicMethod::FastMarching`] is a Dijkstra-ordered front (each vertex is finalised once, in
//! order of distance) whose update also crosses triangles: a vertex x of a triangle whose other
//! corners a, b are final takes min over t in [0, 1] of `(1 - t) d(a) + t d(b) + |x - (a + t (b - a))|`,
//! the distance through a straight front crossing edge ab (linear interpolation of the distance
//! along the edge, as in Kimmel and Sethian's fast marching on triangulated domains). It is exact
//! for straight fronts on a plane and first-order accurate elsewhere, without the zig-zag bias of
//! [`GeodesicMethod::EdgeGraph`] (Dijkstra on the edge graph, which overestimates by up to ~8% on
//! regular grids). Obtuse triangles fall back to the edge update through their endpoints.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use glam::DVec3;

use super::error::GeometryError;
use super::mesh::TriMesh;
use super::topology::MeshTopology;

/// How distances propagate between vertices.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GeodesicMethod {
    /// Shortest paths along mesh edges (Dijkstra).
    EdgeGraph,
    /// Dijkstra-ordered fast marching with triangle updates (more accurate, about as fast).
    #[default]
    FastMarching,
}

/// Geodesic distance from every vertex of `mesh` to the nearest of `sources`.
///
/// Vertices not connected to any source get `f64::INFINITY` (all of them when `sources` is
/// empty). Deterministic; fails only if a source index is out of range.
pub fn geodesic_distances(
    mesh: &TriMesh,
    topology: &MeshTopology,
    sources: &[u32],
    method: GeodesicMethod,
) -> Result<Vec<f64>, GeometryError> {
    let n = mesh.vertex_count();
    if let Some(&vertex) = sources.iter().find(|&&s| s as usize >= n) {
        return Err(GeometryError::SourceOutOfRange {
            vertex,
            vertex_count: n,
        });
    }
    let positions = mesh.positions();
    let triangles = mesh.triangles();
    let mut distance = vec![f64::INFINITY; n];
    let mut done = vec![false; n];
    let mut heap = BinaryHeap::new();
    for &s in sources {
        distance[s as usize] = 0.0;
        heap.push(Front(0.0, s));
    }

    while let Some(Front(d, v)) = heap.pop() {
        let v = v as usize;
        if done[v] || d > distance[v] {
            continue;
        }
        done[v] = true;
        for &x in topology.vertex_neighbours(v) {
            let x = x as usize;
            let candidate = d + positions[v].distance(positions[x]);
            relax(x, candidate, &done, &mut distance, &mut heap);
        }
        if method == GeodesicMethod::EdgeGraph {
            continue;
        }
        for &t in topology.vertex_faces(v) {
            let tri = triangles[t as usize];
            for corner in 0..3 {
                let (x, y) = (tri[corner] as usize, tri[(corner + 1) % 3] as usize);
                // Triangle (v, x, y): update x through edge v-y when y is final, and vice versa.
                if x == v || y == v || x == y {
                    continue;
                }
                for (target, other) in [(x, y), (y, x)] {
                    if done[other] && !done[target] {
                        let candidate = through_edge(
                            positions[target],
                            positions[v],
                            d,
                            positions[other],
                            distance[other],
                        );
                        relax(target, candidate, &done, &mut distance, &mut heap);
                    }
                }
            }
        }
    }
    Ok(distance)
}

/// Lowers the tentative distance of a vertex not yet final.
fn relax(
    x: usize,
    candidate: f64,
    done: &[bool],
    distance: &mut [f64],
    heap: &mut BinaryHeap<Front>,
) {
    if !done[x] && candidate < distance[x] {
        distance[x] = candidate;
        heap.push(Front(candidate, x as u32));
    }
}

/// min over t in [0, 1] of `(1 - t) da + t db + |x - (a + t (b - a))|`: the arrival time at `x` of
/// a planar front crossing edge ab with the given times at a and b (a convex function of t).
fn through_edge(x: DVec3, a: DVec3, da: f64, b: DVec3, db: f64) -> f64 {
    let endpoints = (da + x.distance(a)).min(db + x.distance(b));
    let e = b - a;
    let len = e.length();
    if len == 0.0 {
        return endpoints;
    }
    let dir = e / len;
    let along = (x - a).dot(dir);
    let height = (x - a - dir * along).length();
    let slope = (da - db) / len; // -d(time)/ds along the edge
    if slope.abs() >= 1.0 || height == 0.0 {
        return endpoints;
    }
    let s = along + slope * height / (1.0 - slope * slope).sqrt();
    if s <= 0.0 || s >= len {
        return endpoints;
    }
    let interior = da - slope * s + ((s - along).powi(2) + height * height).sqrt();
    interior.min(endpoints)
}

/// A heap entry: tentative distance and vertex, ordered so the heap pops the smallest distance
/// (lowest vertex first among equals).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Front(f64, u32);

impl Eq for Front {}

impl Ord for Front {
    fn cmp(&self, other: &Self) -> Ordering {
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

impl PartialOrd for Front {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
