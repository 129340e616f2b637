//! Up to four triangles in f32 SoA form, with a SIMD distance that decides which of them need
//! the exact f64 closest point (`closest_point_triangle.rs`).
//!
//! The f32 distance d32 is within a small relative error of the exact one; a triangle is skipped
//! only when `sqrt(d32) - margin` exceeds the best exact distance so far, with a margin of 1e-5
//! of the coordinates' magnitude (about 30 um on a body in metres, hundreds of f32 ulps). Slivers,
//! whose f32 inside test is unreliable, are never skipped. Everything that depends only on the
//! triangle (normal, edge directions, inverse lengths) is precomputed, so a query costs about a
//! hundred SIMD operations for four triangles and no division.

use glam::{BVec4A, DVec3, Vec3, Vec4};

/// Relative margin of the f32 prefilter (see the module docs).
pub(super) const PREFILTER_RELATIVE: f64 = 1e-5;

/// Three Vec4s: x, y and z of four vectors.
type V3x4 = [Vec4; 3];

/// Four triangles; lane k is triangle k. Unused lanes repeat lane 0 and are masked out.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(16))]
pub(super) struct TrianglePacket {
    a: V3x4,
    ab: V3x4,
    ac: V3x4,
    bc: V3x4,
    /// 1 / |ab|^2, 1 / |ac|^2, 1 / |bc|^2 (0 for zero-length edges).
    inv_len2: [Vec4; 3],
    /// Normal ab x ac and 1 / |n|^2.
    n: V3x4,
    inv_nn: Vec4,
    /// Inside-test directions: p projects inside iff ap.in_ab, bp.in_bc, cp.in_ca >= 0.
    in_ab: V3x4,
    in_bc: V3x4,
    in_ca: V3x4,
    /// +inf on unused lanes, 0 on used ones (added to the distances).
    unused: Vec4,
    /// Used lanes that are slivers (never skipped), lanes without a normal (edges only).
    sliver: BVec4A,
    flat: BVec4A,
    /// A flat cylinder holding all the packet's triangles: centre, unit axis, radius around the
    /// axis, half-height along it. Its distance is a cheap lower bound for the whole leaf.
    disc_centre: Vec3,
    disc_axis: Vec3,
    disc_radius: f32,
    disc_half_height: f32,
}

/// Lane-wise construction: plain arrays (indexing a SIMD vector per lane is slow).
type Lanes3 = [[f32; 4]; 3];

fn set(v: &mut Lanes3, lane: usize, x: Vec3) {
    for (axis, value) in x.to_array().into_iter().enumerate() {
        v[axis][lane] = value;
    }
}

fn load(v: &Lanes3) -> V3x4 {
    v.map(Vec4::from_array)
}

fn dot(x: V3x4, y: V3x4) -> Vec4 {
    x[0] * y[0] + x[1] * y[1] + x[2] * y[2]
}

fn sub(x: V3x4, y: V3x4) -> V3x4 {
    [x[0] - y[0], x[1] - y[1], x[2] - y[2]]
}

/// Lane-wise `x x y`, as `Vec3::cross` computes it.
fn cross(x: V3x4, y: V3x4) -> V3x4 {
    [
        x[1] * y[2] - y[1] * x[2],
        x[2] * y[0] - y[2] * x[0],
        x[0] * y[1] - y[0] * x[1],
    ]
}

/// Lane-wise `1 / x`, 0 where `x` is not positive (or NaN).
fn recip_or_zero(x: Vec4) -> Vec4 {
    Vec4::select(x.cmpgt(Vec4::ZERO), Vec4::ONE / x, Vec4::ZERO)
}

impl TrianglePacket {
    /// Packs up to four triangles (more are ignored; none gives an all-unused packet).
    /// Lane-parallel: every lane computes what a scalar pass would, operation for operation.
    pub(super) fn new(triangles: &[[DVec3; 3]]) -> Self {
        let Some(first) = triangles.first() else {
            return Self::unused();
        };
        let used = triangles.len().min(4);
        let mut corners = [[[0.0f32; 4]; 3]; 3];
        for lane in 0..4 {
            let triangle = triangles.get(lane).unwrap_or(first);
            for (corner, p) in corners.iter_mut().zip(triangle) {
                set(corner, lane, p.as_vec3());
            }
        }
        let [a, b, c] = corners.map(|c| load(&c));
        let (ab, ac, bc) = (sub(b, a), sub(c, a), sub(c, b));
        let n = cross(ab, ac);
        let nn = dot(n, n);
        let (ab2, ac2) = (dot(ab, ab), dot(ac, ac));
        let lanes = Vec4::new(0.0, 1.0, 2.0, 3.0);
        let is_used = lanes.cmplt(Vec4::splat(used as f32));
        // sin^2 of the corner angle below 1e-4: the f32 normal is too inaccurate.
        let sin2_floor = Vec4::splat(1e-4) * ab2 * ac2;
        let (disc_centre, disc_axis, disc_radius, disc_half_height) = bounding_disc(triangles);
        Self {
            disc_centre,
            disc_axis,
            disc_radius,
            disc_half_height,
            a,
            ab,
            ac,
            bc,
            inv_len2: [ab2, ac2, dot(bc, bc)].map(recip_or_zero),
            n,
            inv_nn: recip_or_zero(nn),
            in_ab: cross(n, ab),
            in_bc: cross(n, bc),
            in_ca: cross(ac, n),
            unused: Vec4::select(is_used, Vec4::ZERO, Vec4::INFINITY),
            sliver: is_used & !nn.cmpgt(sin2_floor),
            flat: !nn.cmpgt(Vec4::ZERO),
        }
    }

    /// A packet with no triangle: every lane unused.
    fn unused() -> Self {
        let zero = [Vec4::ZERO; 3];
        let (disc_centre, disc_axis, disc_radius, disc_half_height) = bounding_disc(&[]);
        Self {
            disc_centre,
            disc_axis,
            disc_radius,
            disc_half_height,
            a: zero,
            ab: zero,
            ac: zero,
            bc: zero,
            inv_len2: [Vec4::ZERO; 3],
            n: zero,
            inv_nn: Vec4::ZERO,
            in_ab: zero,
            in_bc: zero,
            in_ca: zero,
            unused: Vec4::INFINITY,
            sliver: BVec4A::FALSE,
            flat: BVec4A::FALSE,
        }
    }

    /// A lower bound on the squared distance from `p` to every triangle of the packet (from its
    /// bounding disc; f32, so compare it with the same margin as the distances).
    #[inline]
    pub(super) fn lower_bound_squared(&self, p: Vec3) -> f32 {
        let v = p - self.disc_centre;
        let along = v.dot(self.disc_axis);
        let across = (v.length_squared() - along * along).max(0.0).sqrt();
        let lateral = (across - self.disc_radius).max(0.0);
        let normal = (along.abs() - self.disc_half_height).max(0.0);
        lateral * lateral + normal * normal
    }

    /// Approximate squared distances from `p` to the four triangles (+inf on unused lanes, 0 on
    /// slivers).
    pub(super) fn distances_squared(&self, p: V3x4) -> Vec4 {
        // Squared distance from `v` (query minus segment start) to the segment along `e`.
        let segment = |v: V3x4, e: V3x4, inv_len2: Vec4| {
            let t = (dot(v, e) * inv_len2).clamp(Vec4::ZERO, Vec4::ONE);
            let w = [v[0] - e[0] * t, v[1] - e[1] * t, v[2] - e[2] * t];
            dot(w, w)
        };
        let ap = sub(p, self.a);
        let bp = sub(ap, self.ab);
        let cp = sub(ap, self.ac);
        let edges = segment(ap, self.ab, self.inv_len2[0])
            .min(segment(ap, self.ac, self.inv_len2[1]))
            .min(segment(bp, self.bc, self.inv_len2[2]));
        let inside = dot(ap, self.in_ab).cmpge(Vec4::ZERO)
            & dot(bp, self.in_bc).cmpge(Vec4::ZERO)
            & dot(cp, self.in_ca).cmpge(Vec4::ZERO);
        let h = dot(ap, self.n);
        let face = h * h * self.inv_nn;
        let d = Vec4::select(inside & !self.flat, face.min(edges), edges) + self.unused;
        Vec4::select(self.sliver, Vec4::ZERO, d)
    }
}

/// Centre, unit axis (the area-weighted normal, or +z), radius and half-height of a cylinder
/// containing `triangles`, computed in f64 and padded for f32 rounding.
fn bounding_disc(triangles: &[[DVec3; 3]]) -> (Vec3, Vec3, f32, f32) {
    let corners = triangles.as_flattened();
    if corners.is_empty() {
        return (Vec3::ZERO, Vec3::Z, f32::INFINITY, f32::INFINITY);
    }
    let centre = corners.iter().sum::<DVec3>() / corners.len() as f64;
    let normal: DVec3 = triangles.iter().map(|[a, b, c]| (b - a).cross(c - a)).sum();
    let axis = normal.try_normalize().unwrap_or(DVec3::Z);
    // sqrt is monotonic and correctly rounded: the largest root is the root of the largest.
    let (mut radius2, mut half_height) = (0.0f64, 0.0f64);
    for &p in corners {
        let v = p - centre;
        let along = v.dot(axis);
        half_height = half_height.max(along.abs());
        radius2 = radius2.max(v.length_squared() - along * along);
    }
    let radius = radius2.sqrt();
    // Pad by the f32 rounding of the corners, the centre and the query (relative 1e-6 of the
    // coordinates), so the bound stays below the true distance.
    let pad = 1e-6 * (centre.abs().max_element() + radius + half_height) + 1e-30;
    (
        centre.as_vec3(),
        axis.as_vec3(),
        (radius + pad) as f32,
        (half_height + pad) as f32,
    )
}
