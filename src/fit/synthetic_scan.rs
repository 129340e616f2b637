//! Minimal-clothing test scans made from a mesh: points sampled uniformly over the surface
//! (area-weighted, deterministic) with Gaussian noise, for tests, examples and benchmarks.

use crate::model::synthetic::SplitMix;
use glam::DVec3;

/// `count` points on the surface of (`vertices`, `triangles`), area-weighted, each moved by
/// isotropic Gaussian noise of standard deviation `noise` (metres). Deterministic in `seed`.
pub fn sample_surface(
    vertices: &[DVec3],
    triangles: &[[u32; 3]],
    count: usize,
    noise: f64,
    seed: u64,
) -> Vec<DVec3> {
    let mut cumulative = Vec::with_capacity(triangles.len());
    let mut total = 0.0;
    for t in triangles {
        let [a, b, c] = t.map(|i| vertices[i as usize]);
        total += 0.5 * (b - a).cross(c - a).length();
        cumulative.push(total);
    }
    let mut rng = SplitMix(seed);
    let gauss = move |rng: &mut SplitMix| {
        // Box-Muller.
        let u1 = rng.uniform(f64::MIN_POSITIVE, 1.0);
        let u2 = rng.uniform(0.0, 1.0);
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    };
    (0..count)
        .map(|_| {
            let r = rng.uniform(0.0, total);
            let t = cumulative
                .partition_point(|&c| c < r)
                .min(triangles.len() - 1);
            let [a, b, c] = triangles[t].map(|i| vertices[i as usize]);
            let (mut u, mut v) = (rng.uniform(0.0, 1.0), rng.uniform(0.0, 1.0));
            if u + v > 1.0 {
                (u, v) = (1.0 - u, 1.0 - v);
            }
            let p = a + (b - a) * u + (c - a) * v;
            let n = DVec3::new(gauss(&mut rng), gauss(&mut rng), gauss(&mut rng));
            p + n * noise
        })
        .collect()
}
