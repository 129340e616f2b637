//! A body-like closed surface: a union of capsules (torso, head, limbs) in metres, Y up, facing
//! +Z, sized like an adult, meshed as one closed capsule mesh per part (parts overlap).
//!
//! Its analytic signed distance is known, so tests can check the inside indicator against it.

use glam::DVec3;

use crate::geometry::mesh::TriMesh;
use crate::random::SplitMix;

/// A capsule: the points within `radius` of the segment `a`-`b`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Capsule {
    /// One end of the axis.
    pub a: DVec3,
    /// The other end of the axis.
    pub b: DVec3,
    /// Radius.
    pub radius: f64,
}

impl Capsule {
    /// Signed distance to the capsule's surface (negative inside).
    pub fn signed_distance(&self, p: DVec3) -> f64 {
        (p - self.closest_axis_point(p)).length() - self.radius
    }

    /// Outward unit normal of the surface point nearest to `p` (any unit vector on the axis).
    pub fn normal(&self, p: DVec3) -> DVec3 {
        (p - self.closest_axis_point(p))
            .try_normalize()
            .unwrap_or(DVec3::X)
    }

    fn closest_axis_point(&self, p: DVec3) -> DVec3 {
        let axis = self.b - self.a;
        let t = (p - self.a).dot(axis) / axis.length_squared().max(f64::MIN_POSITIVE);
        self.a + axis * t.clamp(0.0, 1.0)
    }

    fn area(&self) -> f64 {
        let r = self.radius;
        std::f64::consts::TAU * r * (self.a.distance(self.b) + 2.0 * r)
    }

    /// Meshes the capsule with `rings` latitude rings of `segments` vertices plus two poles,
    /// spaced evenly along its profile; appends to `positions`/`triangles`.
    fn mesh_into(
        &self,
        rings: usize,
        segments: usize,
        positions: &mut Vec<DVec3>,
        triangles: &mut Vec<[u32; 3]>,
    ) {
        let r = self.radius;
        let axis = self.b - self.a;
        let len = axis.length();
        let w = if len > 0.0 { axis / len } else { DVec3::Y };
        let u = w.any_orthonormal_vector();
        let v = w.cross(u);
        let half = std::f64::consts::FRAC_PI_2 * r;
        let profile = 2.0 * half + len;
        // (height along the axis from `a`, distance from the axis) at profile arclength s.
        let at = |s: f64| -> (f64, f64) {
            if s < half {
                let t = s / r;
                (-r * t.cos(), r * t.sin())
            } else if s <= half + len {
                (s - half, r)
            } else {
                let t = (s - half - len) / r;
                (len + r * t.sin(), r * t.cos())
            }
        };
        let base = positions.len() as u32;
        positions.push(self.a - w * r);
        for i in 1..=rings {
            let (h, rho) = at(profile * i as f64 / (rings + 1) as f64);
            for j in 0..segments {
                let angle = std::f64::consts::TAU * j as f64 / segments as f64;
                positions.push(self.a + w * h + (u * angle.cos() + v * angle.sin()) * rho);
            }
        }
        positions.push(self.b + w * r);
        let top = base + 1 + (rings * segments) as u32;
        let ring = |i: usize, j: usize| base + 1 + (i * segments + j % segments) as u32;
        for j in 0..segments {
            triangles.push([base, ring(0, j + 1), ring(0, j)]);
            for i in 0..rings - 1 {
                triangles.push([ring(i, j), ring(i, j + 1), ring(i + 1, j + 1)]);
                triangles.push([ring(i, j), ring(i + 1, j + 1), ring(i + 1, j)]);
            }
            triangles.push([ring(rings - 1, j), ring(rings - 1, j + 1), top]);
        }
    }
}

/// A body-like union of capsules.
#[derive(Debug, Clone, PartialEq)]
pub struct CapsuleBody {
    /// The parts.
    pub capsules: Vec<Capsule>,
}

impl CapsuleBody {
    /// A 1.75 m adult in an A-pose: pelvis, abdomen, chest, neck, head, and per side upper arm,
    /// forearm, hand, thigh, shin and foot (17 capsules).
    pub fn adult() -> Self {
        let c = |a: [f64; 3], b: [f64; 3], radius: f64| Capsule {
            a: DVec3::from_array(a),
            b: DVec3::from_array(b),
            radius,
        };
        let mut capsules = vec![
            c([-0.08, 0.96, 0.0], [0.08, 0.96, 0.0], 0.13),
            c([-0.06, 1.12, 0.0], [0.06, 1.12, 0.0], 0.125),
            c([-0.09, 1.30, 0.0], [0.09, 1.30, 0.0], 0.14),
            c([0.0, 1.40, 0.0], [0.0, 1.53, 0.0], 0.055),
            c([0.0, 1.60, 0.01], [0.0, 1.67, 0.01], 0.095),
        ];
        for side in [-1.0, 1.0] {
            let x = |v: f64| side * v;
            capsules.extend([
                c([x(0.20), 1.39, 0.0], [x(0.34), 1.15, 0.0], 0.047),
                c([x(0.34), 1.15, 0.0], [x(0.45), 0.93, 0.03], 0.037),
                c([x(0.46), 0.90, 0.035], [x(0.50), 0.80, 0.04], 0.03),
                c([x(0.095), 0.90, 0.0], [x(0.11), 0.50, 0.01], 0.078),
                c([x(0.11), 0.50, 0.01], [x(0.12), 0.10, -0.01], 0.052),
                c([x(0.12), 0.045, -0.04], [x(0.13), 0.045, 0.14], 0.042),
            ]);
        }
        Self { capsules }
    }

    /// Signed distance to the union's surface (negative inside any part).
    pub fn signed_distance(&self, p: DVec3) -> f64 {
        self.capsules
            .iter()
            .map(|c| c.signed_distance(p))
            .fold(f64::INFINITY, f64::min)
    }

    /// Meshes every part with about `vertex_budget` vertices in all, shared by surface area with
    /// near-equilateral spacing (exactly the budget when the counts allow it).
    pub fn mesh(&self, vertex_budget: usize) -> TriMesh {
        let total_area: f64 = self.capsules.iter().map(Capsule::area).sum();
        let mut layout: Vec<(usize, usize)> = self
            .capsules
            .iter()
            .map(|c| {
                let share = (vertex_budget as f64 * c.area() / total_area).max(20.0);
                let spacing = (c.area() / share).sqrt();
                let segments =
                    ((std::f64::consts::TAU * c.radius / spacing).round() as usize).max(6);
                let rings = ((share - 2.0) / segments as f64).round().max(2.0) as usize;
                (rings, segments)
            })
            .collect();
        // Hit the budget exactly by adjusting the two largest parts' rings and segments slightly.
        let count =
            |layout: &[(usize, usize)]| layout.iter().map(|(r, s)| r * s + 2).sum::<usize>();
        let mut by_size: Vec<usize> = (0..layout.len()).collect();
        by_size.sort_by_key(|&i| std::cmp::Reverse(layout[i].0 * layout[i].1));
        if let [a, b, ..] = by_size[..] {
            let (la, lb) = (layout[a], layout[b]);
            let others = count(&layout) - (la.0 * la.1 + 2) - (lb.0 * lb.1 + 2);
            let near = |x: usize, k: usize| x.saturating_sub(k).max(2)..=x + k;
            // (how far from the area-based layout, rings and segments of a, of b)
            type Choice = (usize, (usize, usize), (usize, usize));
            let mut best: Option<Choice> = None;
            for sa in near(la.1, 4) {
                for ra in near(la.0, 4) {
                    for sb in near(lb.1, 4) {
                        let used = others + ra * sa + 2 + 2;
                        let Some(rest) = vertex_budget.checked_sub(used) else {
                            continue;
                        };
                        if rest % sb != 0 || rest / sb < 2 {
                            continue;
                        }
                        let rb = rest / sb;
                        let change = sa.abs_diff(la.1)
                            + ra.abs_diff(la.0)
                            + sb.abs_diff(lb.1)
                            + rb.abs_diff(lb.0);
                        if best.is_none_or(|(c, ..)| change < c) {
                            best = Some((change, (ra, sa), (rb, sb)));
                        }
                    }
                }
            }
            if let Some((_, pa, pb)) = best {
                layout[a] = pa;
                layout[b] = pb;
            }
        }
        let mut positions = Vec::new();
        let mut triangles = Vec::new();
        for (capsule, &(rings, segments)) in self.capsules.iter().zip(&layout) {
            capsule.mesh_into(rings, segments, &mut positions, &mut triangles);
        }
        TriMesh::new(positions, triangles).unwrap_or_else(|_| super::unreachable_mesh())
    }

    /// `count` points on the union's visible surface (area-uniform), each with its outward
    /// normal, from a seeded generator.
    pub fn sample_surface(&self, count: usize, rng: &mut SplitMix) -> Vec<(DVec3, DVec3)> {
        let areas: Vec<f64> = self.capsules.iter().map(Capsule::area).collect();
        let total: f64 = areas.iter().sum();
        let mut samples = Vec::with_capacity(count);
        while samples.len() < count {
            let mut pick = rng.unit() * total;
            let capsule = self
                .capsules
                .iter()
                .zip(&areas)
                .find(|(_, &a)| {
                    pick -= a;
                    pick < 0.0
                })
                .map_or(self.capsules[0], |(c, _)| *c);
            let p = capsule_surface_point(&capsule, rng);
            // Keep only points not buried inside another part.
            if self.signed_distance(p) >= -1e-12 {
                samples.push((p, capsule.normal(p)));
            }
        }
        samples
    }

    /// Scan-like query points: surface samples moved along the normal by -5 mm to +40 mm (skin
    /// and loose clothing), plus a fraction `outliers` of far points 0.2 to 1 m off the surface.
    pub fn scan_points(&self, count: usize, outliers: f64, seed: u64) -> Vec<DVec3> {
        let mut rng = SplitMix::new(seed);
        self.sample_surface(count, &mut rng)
            .into_iter()
            .map(|(p, n)| {
                if rng.unit() < outliers {
                    p + rng.direction() * rng.uniform(0.2, 1.0)
                } else {
                    p + n * rng.uniform(-0.005, 0.04)
                }
            })
            .collect()
    }
}

/// An area-uniform point on a capsule's surface.
fn capsule_surface_point(c: &Capsule, rng: &mut SplitMix) -> DVec3 {
    let axis = c.b - c.a;
    let len = axis.length();
    let cylinder = std::f64::consts::TAU * c.radius * len;
    let spheres = 2.0 * std::f64::consts::TAU * c.radius * c.radius;
    if rng.unit() * (cylinder + spheres) < cylinder {
        let w = axis / len;
        let u = w.any_orthonormal_vector();
        let v = w.cross(u);
        let angle = rng.uniform(0.0, std::f64::consts::TAU);
        c.a + axis * rng.unit() + (u * angle.cos() + v * angle.sin()) * c.radius
    } else {
        let d = rng.direction();
        let centre = if d.dot(axis) >= 0.0 { c.b } else { c.a };
        centre + d * c.radius
    }
}
