//! A wide skirt: a surface of its own that hangs from the waist under gravity, encloses hips and
//! legs with some ease and bridges the gap between the legs (what makes wide clothing hard,
//! section 6.2's "wide clothing"), with folds towards the hem and a swing that lags the hips.

use crate::synth::rng::dm;
use glam::DVec3;
use std::f64::consts::{PI, TAU};

/// Rings of the skirt surface from waist to hem.
const RINGS: usize = 40;
/// Vertices around each ring.
const SECTORS: usize = 128;

/// The cut of a skirt.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkirtShape {
    /// Waistband height above the pelvis joint (metres).
    pub waist: f64,
    /// Length from waistband to hem (metres, measured vertically).
    pub length: f64,
    /// How much wider the hem is than what it must enclose (metres of radius).
    pub flare: f64,
    /// Least gap between skirt and body below the waistband (metres).
    pub ease: f64,
    /// Number of folds around the hem.
    pub folds: usize,
    /// Fold depth at the hem (metres).
    pub fold_depth: f64,
    /// How long the hem lags behind the hips' motion (seconds).
    pub lag: f64,
}

/// The skirt surface of one frame.
#[derive(Clone, Debug, Default)]
pub struct SkirtSurface {
    /// Vertex positions (metres, world).
    pub positions: Vec<DVec3>,
    /// Outward unit normals.
    pub normals: Vec<DVec3>,
    /// Pattern coordinates: depth below the waistband (metres), angle around (radians).
    pub uv: Vec<[f64; 2]>,
    /// Triangles (outward counter-clockwise).
    pub triangles: Vec<[u32; 3]>,
}

/// Builds the skirt for one frame around the `body` points (posed, world; arms excluded by the
/// caller) hanging from the posed waist centre `waist`, with the hips moving at `velocity`
/// (metres per second) at time `t`.
pub fn build_skirt(
    shape: &SkirtShape,
    body: &[DVec3],
    waist: DVec3,
    velocity: DVec3,
    t: f64,
) -> SkirtSurface {
    let spacing = shape.length / RINGS as f64;
    let band = 0.75 * spacing + 0.005;
    // Horizontal swing of each ring: the hem trails the hips' horizontal velocity.
    let swing = DVec3::new(-velocity.x, 0.0, -velocity.z) * shape.lag;
    let swing = swing.clamp_length_max(0.08);
    let centre = |k: usize| {
        let d = k as f64 * spacing;
        let f = d / shape.length;
        DVec3::new(waist.x, waist.y - d, waist.z) + swing * f * f
    };
    // Body envelope: the largest radius in each sector of each ring's height band.
    let mut envelope = vec![0.0f64; (RINGS + 1) * SECTORS];
    for p in body {
        let above = waist.y + band - p.y;
        if above < 0.0 || above > shape.length + 2.0 * band {
            continue;
        }
        let k_lo = ((above - 2.0 * band) / spacing).ceil().max(0.0) as usize;
        let k_hi = ((above / spacing).floor() as usize).min(RINGS);
        for k in k_lo..=k_hi {
            let c = centre(k);
            let (dx, dz) = (p.x - c.x, p.z - c.z);
            let r = dx.hypot(dz);
            let sector = sector_of(dm::atan2(dx, dz));
            // Dilate by the sector's angular footprint at this radius (3 sectors either side).
            for ds in 0..7 {
                let s = (sector + SECTORS + ds - 3) % SECTORS;
                let e = &mut envelope[k * SECTORS + s];
                *e = e.max(r);
            }
        }
    }
    let mut radius = vec![0.0f64; (RINGS + 1) * SECTORS];
    for k in 0..=RINGS {
        let f = k as f64 / RINGS as f64;
        for s in 0..SECTORS {
            let body_r = envelope[k * SECTORS + s];
            let r = if k == 0 {
                body_r + 0.004
            } else {
                let prev = radius[(k - 1) * SECTORS + s];
                let step = shape.flare / RINGS as f64 * (0.4 + 1.2 * f);
                (body_r + shape.ease * f.sqrt().min(1.0)).max(prev + step)
            };
            radius[k * SECTORS + s] = r;
        }
        // Smooth around the ring, then restore the clearance.
        let ring = &mut radius[k * SECTORS..(k + 1) * SECTORS];
        for _ in 0..3 {
            let copy = ring.to_vec();
            for s in 0..SECTORS {
                ring[s] = 0.25 * copy[(s + SECTORS - 1) % SECTORS]
                    + 0.5 * copy[s]
                    + 0.25 * copy[(s + 1) % SECTORS];
            }
        }
        for s in 0..SECTORS {
            let folds = shape.fold_depth
                * dm::pow(f, 1.3)
                * dm::sin(
                    shape.folds as f64 * angle_of(s)
                        + 0.6 * dm::sin(1.3 * t)
                        + 0.4 * dm::sin(2.0 * angle_of(s)),
                );
            let floor = envelope[k * SECTORS + s] + if k == 0 { 0.003 } else { 0.006 };
            ring[s] = (ring[s] + folds).max(floor);
        }
    }
    let mut out = SkirtSurface::default();
    for k in 0..=RINGS {
        let c = centre(k);
        for s in 0..SECTORS {
            let a = angle_of(s);
            let r = radius[k * SECTORS + s];
            out.positions
                .push(c + DVec3::new(r * dm::sin(a), 0.0, r * dm::cos(a)));
            out.uv.push([k as f64 * spacing, a]);
        }
    }
    let index = |k: usize, s: usize| (k * SECTORS + s % SECTORS) as u32;
    for k in 0..RINGS {
        for s in 0..SECTORS {
            let (a, b) = (index(k, s), index(k, s + 1));
            let (c, d) = (index(k + 1, s), index(k + 1, s + 1));
            out.triangles.push([a, c, d]);
            out.triangles.push([a, d, b]);
        }
    }
    out.normals = crate::model::normals::vertex_normals(&out.positions, &out.triangles);
    out
}

/// The sector holding angle `a` (radians, 0 = front, towards +X positive).
fn sector_of(a: f64) -> usize {
    (((a + PI) / TAU * SECTORS as f64).floor() as usize).min(SECTORS - 1)
}

/// The centre angle of sector `s`.
fn angle_of(s: usize) -> f64 {
    (s as f64 + 0.5) / SECTORS as f64 * TAU - PI
}
