//! Spatially coherent query order: a permutation sorting points along a Morton (Z-order) curve.
//!
//! Consecutive queries then land on nearby triangles, so the BVH nodes they visit are in cache
//! and each query can be warm-started from the previous one's answer.

use glam::DVec3;

/// Bits per axis of the Morton code (3 x 21 = 63 bits).
const BITS: u32 = 21;

/// Indices of `points` in Morton order over their bounding box (ties by index, so deterministic).
/// Non-finite points come last, in their original order.
pub fn morton_order(points: &[DVec3]) -> Vec<u32> {
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for p in points.iter().filter(|p| p.is_finite()) {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let cells = ((1u64 << BITS) - 1) as f64;
    let scale = (hi - lo).max(DVec3::splat(f64::MIN_POSITIVE)).recip() * cells;
    let mut keyed: Vec<(u64, u32)> = points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let code = if p.is_finite() {
                let c = ((*p - lo) * scale).clamp(DVec3::ZERO, DVec3::splat(cells));
                spread(c.x as u64) | spread(c.y as u64) << 1 | spread(c.z as u64) << 2
            } else {
                u64::MAX
            };
            (code, i as u32)
        })
        .collect();
    keyed.sort_unstable();
    keyed.into_iter().map(|(_, i)| i).collect()
}

/// Spreads the low 21 bits of `x` so that bit k moves to bit 3k.
fn spread(x: u64) -> u64 {
    let mut x = x & 0x1f_ffff;
    x = (x | x << 32) & 0x1f_0000_0000_ffff;
    x = (x | x << 16) & 0x1f_0000_ff00_00ff;
    x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
    x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
    x = (x | x << 2) & 0x1249_2492_4924_9249;
    x
}
