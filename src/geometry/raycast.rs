//! Ray casting against a triangle mesh: the first hit along a ray and an any-hit occlusion test,
//! for the virtual scanner's visibility (which parts of a clothed body the cameras see; holes at
//! soles, armpits, crotch and inside folds, as in real scans, section 5.2).
//!
//! The tree is obvhs's binary BVH (`Bvh2`, f32 boxes padded to contain the f64 triangles), built
//! with its builder parts directly (the convenience builders time themselves with
//! `Instant::now()`, which panics in wasm) and traversed with its own ray traversal, nearer child
//! first. Triangles are intersected exactly in f64 (Möller-Trumbore); a hit exactly on an edge
//! counts for both triangles, the lower-numbered wins ties.

use glam::{DVec3, Vec3A};
use obvhs::aabb::Aabb;
use obvhs::cwbvh::bvh2_to_cwbvh::bvh2_to_cwbvh;
use obvhs::cwbvh::CwBvh;
use obvhs::ploc::{PlocBuilder, PlocSearchDistance, SortPrecision};
use obvhs::ray::{Ray, RayHit};

use super::bvh::padded_aabb;
use super::mesh::TriMesh;

/// Most triangles in one leaf of the ray tree.
const MAX_LEAF: u32 = 3;

/// Relative slack added to the f32 ray interval so box tests never cut off an f64 hit.
const T_SLACK: f32 = 1e-5;

/// Where a ray first meets the mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RayHitPoint {
    /// The triangle hit.
    pub triangle: u32,
    /// Ray parameter of the hit: the point is `origin + t * direction`.
    pub t: f64,
    /// Weights of the triangle's corners (in its index order) at the hit.
    pub barycentric: DVec3,
    /// The hit point.
    pub point: DVec3,
}

/// A triangle mesh prepared for ray queries. Build once per set of positions (the tree is not
/// refitted: a scanner frame builds one and casts all its rays).
#[derive(Clone)]
pub struct RayIndex {
    tree: CwBvh,
    /// Triangle index held by each BVH slot.
    slot_triangle: Vec<u32>,
    /// Corner positions of each slot's triangle.
    slot_corners: Vec<[DVec3; 3]>,
    /// Each slot's triangle as first corner and two edges in f32, for the traversal's tests.
    slot_edges: Vec<[Vec3A; 3]>,
}

impl RayIndex {
    /// Indexes the triangles of `mesh` (a mesh without triangles gives an index every ray misses).
    pub fn new(mesh: &TriMesh) -> Self {
        let n = mesh.triangle_count();
        let boxes: Vec<Aabb> = (0..n)
            .map(|t| padded_aabb(&mesh.triangle_positions(t)))
            .collect();
        let tree = if n == 0 {
            CwBvh::default()
        } else {
            let tree = PlocBuilder::with_capacity(n).build(
                PlocSearchDistance::Minimum,
                &boxes,
                (0..n as u32).collect(),
                SortPrecision::U64,
                1,
            );
            bvh2_to_cwbvh(&tree, MAX_LEAF, true, false)
        };
        let slot_triangle = tree.primitive_indices.clone();
        let slot_corners: Vec<[DVec3; 3]> = slot_triangle
            .iter()
            .map(|&t| mesh.triangle_positions(t as usize))
            .collect();
        let slot_edges = slot_corners
            .iter()
            .map(|[a, b, c]| {
                let a32 = Vec3A::from(a.as_vec3());
                [
                    a32,
                    Vec3A::from((*b - *a).as_vec3()),
                    Vec3A::from((*c - *a).as_vec3()),
                ]
            })
            .collect();
        Self {
            tree,
            slot_triangle,
            slot_corners,
            slot_edges,
        }
    }

    /// Number of triangles indexed.
    pub fn triangle_count(&self) -> usize {
        self.slot_triangle.len()
    }

    /// The first hit of the ray `origin + t * direction` with `t` in `[t_min, t_max]`, or `None`.
    /// `direction` need not be unit length (`t` is then in multiples of it); a zero or
    /// non-finite ray hits nothing.
    pub fn first_hit(
        &self,
        origin: DVec3,
        direction: DVec3,
        t_min: f64,
        t_max: f64,
    ) -> Option<RayHitPoint> {
        let ray = self.ray(origin, direction, t_min, t_max)?;
        let (lo, hi) = f32_interval(t_min, t_max);
        let mut best: Option<(f64, u32, DVec3)> = None;
        let mut hit = RayHit::none();
        self.tree.ray_traverse(ray, &mut hit, |r, slot| {
            // A cheap f32 test first, with slack; the exact f64 test decides.
            match intersect_f32(r, &self.slot_edges[slot]) {
                Some(t) if t >= lo && t <= hi => {}
                _ => return f32::INFINITY,
            }
            let Some((t, bary)) = intersect(origin, direction, &self.slot_corners[slot]) else {
                return f32::INFINITY;
            };
            if t < t_min || t > t_max {
                return f32::INFINITY;
            }
            let triangle = self.slot_triangle[slot];
            let better = match best {
                None => true,
                Some((bt, btri, _)) => t < bt || (t == bt && triangle < btri),
            };
            if better {
                best = Some((t, triangle, bary));
            }
            // Shrink the traversal interval to the best hit, with slack for f32 rounding.
            let bt = best.map_or(t, |b| b.0) as f32;
            bt * (1.0 + T_SLACK) + T_SLACK
        });
        best.map(|(t, triangle, barycentric)| RayHitPoint {
            triangle,
            t,
            barycentric,
            point: origin + t * direction,
        })
    }

    /// Whether any triangle meets the ray `origin + t * direction` with `t` in `[t_min, t_max]`
    /// (stops at the first one found). A zero or non-finite ray is never occluded.
    pub fn occluded(&self, origin: DVec3, direction: DVec3, t_min: f64, t_max: f64) -> bool {
        let Some(ray) = self.ray(origin, direction, t_min, t_max) else {
            return false;
        };
        let (lo, hi) = f32_interval(t_min, t_max);
        !self.tree.ray_traverse_miss(ray, |r, slot| {
            match intersect_f32(r, &self.slot_edges[slot]) {
                Some(t) if t >= lo && t <= hi => {}
                _ => return f32::INFINITY,
            }
            match intersect(origin, direction, &self.slot_corners[slot]) {
                Some((t, _)) if t >= t_min && t <= t_max => 0.0,
                _ => f32::INFINITY,
            }
        })
    }

    /// The f32 traversal ray, its interval widened so no f64 hit inside `[t_min, t_max]` is lost.
    fn ray(&self, origin: DVec3, direction: DVec3, t_min: f64, t_max: f64) -> Option<Ray> {
        if self.slot_triangle.is_empty()
            || !origin.is_finite()
            || !direction.is_finite()
            || direction == DVec3::ZERO
            || t_max.is_nan()
            || t_min.is_nan()
            || t_min > t_max
        {
            return None;
        }
        let hi = if t_max.is_finite() {
            (t_max as f32) * (1.0 + T_SLACK) + T_SLACK
        } else {
            f32::INFINITY
        };
        Some(Ray::new(
            Vec3A::from(origin.as_vec3()),
            Vec3A::from(direction.as_vec3()),
            0.0,
            hi,
        ))
    }
}

/// `[t_min, t_max]` widened for the f32 prefilter.
fn f32_interval(t_min: f64, t_max: f64) -> (f32, f32) {
    let pad = |t: f64| (t.abs() as f32) * T_SLACK + T_SLACK;
    (t_min as f32 - pad(t_min), t_max as f32 + pad(t_max))
}

/// The f32 prefilter: Möller-Trumbore with a small tolerance on the barycentric bounds, so it
/// never rejects a triangle the exact test accepts (up to f32 rounding of near-degenerate cases).
fn intersect_f32(ray: &Ray, [a, e1, e2]: &[Vec3A; 3]) -> Option<f32> {
    const EPS: f32 = 1e-4;
    let p = ray.direction.cross(*e2);
    let det = e1.dot(p);
    if det == 0.0 {
        return None;
    }
    let inv = 1.0 / det;
    let s = ray.origin - *a;
    let u = s.dot(p) * inv;
    if !(-EPS..=1.0 + EPS).contains(&u) {
        return None;
    }
    let q = s.cross(*e1);
    let v = ray.direction.dot(q) * inv;
    if v < -EPS || u + v > 1.0 + EPS {
        return None;
    }
    Some(e2.dot(q) * inv)
}

/// Möller-Trumbore: the ray parameter and barycentric weights where the line through `origin`
/// along `direction` meets the triangle (both sides), or `None` when it passes by or runs parallel.
fn intersect(origin: DVec3, direction: DVec3, [a, b, c]: &[DVec3; 3]) -> Option<(f64, DVec3)> {
    let e1 = *b - *a;
    let e2 = *c - *a;
    let p = direction.cross(e2);
    let det = e1.dot(p);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv = 1.0 / det;
    let s = origin - *a;
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = direction.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = e2.dot(q) * inv;
    Some((t, DVec3::new(1.0 - u - v, u, v)))
}
