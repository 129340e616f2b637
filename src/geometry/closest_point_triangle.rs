//! Exact closest point on one triangle (f64), with its feature and barycentric coordinates.
//!
//! Classification follows the Voronoi regions of the triangle's vertices, edges and face.
//! Zero-area triangles (collinear or coincident corners) never divide by zero: they are treated
//! as the union of their edges.

use glam::DVec3;

use super::feature::TriangleFeature;

/// The closest point of a triangle to a query point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TriangleProjection {
    /// Closest point, `barycentric.x * a + barycentric.y * b + barycentric.z * c`.
    pub point: DVec3,
    /// Weights of corners a, b, c (non-negative, sum 1, zero on corners not in `feature`).
    pub barycentric: DVec3,
    /// Squared distance from the query point to `point`.
    pub distance_squared: f64,
    /// The face, edge or vertex holding `point`.
    pub feature: TriangleFeature,
}

/// Closest point to `p` on triangle `(a, b, c)`: the exact minimiser of dist() of section 4.1
/// (Eq. 3, 4) restricted to one triangle.
///
/// Deterministic and panic-free for every finite input, degenerate triangles included.
pub fn closest_point_triangle(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> TriangleProjection {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return vertex(p, a, 0);
    }

    let bp = p - b;
    let d3 = ab.dot(bp);
    let d4 = ac.dot(bp);
    if d3 >= 0.0 && d4 <= d3 {
        return vertex(p, b, 1);
    }

    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return edge(p, a, b, d1, d1 - d3, 0);
    }

    let cp = p - c;
    let d5 = ab.dot(cp);
    let d6 = ac.dot(cp);
    if d6 >= 0.0 && d5 <= d6 {
        return vertex(p, c, 2);
    }

    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return edge(p, c, a, -d6, d2 - d6, 2);
    }

    let va = d3 * d6 - d5 * d4;
    let (d43, d56) = (d4 - d3, d5 - d6);
    if va <= 0.0 && d43 >= 0.0 && d56 >= 0.0 {
        return edge(p, b, c, d43, d43 + d56, 1);
    }

    // Face region. Barycentrics from triple products with the normal n = ab x ac: their relative
    // error grows like eps / sin(angle), so only near-collinear slivers (sin^2 below ~1e-14,
    // heights below ~1e-7 of their size) are left to the edge fallback.
    let n = ab.cross(ac);
    let nn = n.length_squared();
    if nn > 64.0 * f64::EPSILON * ab.length_squared() * ac.length_squared() {
        let v = ap.cross(ac).dot(n) / nn;
        let w = ab.cross(ap).dot(n) / nn;
        let u = 1.0 - v - w;
        if u >= 0.0 && v >= 0.0 && w >= 0.0 {
            let point = a + ab * v + ac * w;
            return TriangleProjection {
                point,
                barycentric: DVec3::new(u, v, w),
                distance_squared: (p - point).length_squared(),
                feature: TriangleFeature::Face,
            };
        }
    }
    closest_on_edges(p, a, b, c)
}

/// Corner `corner` (at `q`) is the closest point.
fn vertex(p: DVec3, q: DVec3, corner: u8) -> TriangleProjection {
    let mut barycentric = DVec3::ZERO;
    barycentric[corner as usize] = 1.0;
    TriangleProjection {
        point: q,
        barycentric,
        distance_squared: (p - q).length_squared(),
        feature: TriangleFeature::Vertex(corner),
    }
}

/// Local edge `e` from `from` (corner `e`) to `to` (corner `(e + 1) % 3`) at parameter
/// `num / den` from `from`; a zero-length edge or an endpoint parameter gives the vertex.
fn edge(p: DVec3, from: DVec3, to: DVec3, num: f64, den: f64, e: u8) -> TriangleProjection {
    let t = if den > 0.0 { num / den } else { 0.0 };
    let next = (e + 1) % 3;
    if t.is_nan() || t <= 0.0 {
        return vertex(p, from, e);
    }
    if t >= 1.0 {
        return vertex(p, to, next);
    }
    let point = from + (to - from) * t;
    let mut barycentric = DVec3::ZERO;
    barycentric[e as usize] = 1.0 - t;
    barycentric[next as usize] = t;
    TriangleProjection {
        point,
        barycentric,
        distance_squared: (p - point).length_squared(),
        feature: TriangleFeature::Edge(e),
    }
}

/// Closest point on the three edges (the degenerate-triangle fallback); first edge wins ties.
fn closest_on_edges(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> TriangleProjection {
    let corners = [a, b, c];
    let mut best: Option<TriangleProjection> = None;
    for e in 0..3u8 {
        let from = corners[e as usize];
        let to = corners[(e as usize + 1) % 3];
        let d = to - from;
        let candidate = edge(p, from, to, d.dot(p - from), d.length_squared(), e);
        if best.is_none_or(|b| candidate.distance_squared < b.distance_squared) {
            best = Some(candidate);
        }
    }
    // Three candidates were evaluated, so `best` is set.
    best.unwrap_or_else(|| vertex(p, a, 0))
}
