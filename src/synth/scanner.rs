//! The virtual scanner (section 5.2's multi-camera active stereo system, simplified): points are
//! sampled uniformly on the clothed surface and the partial floor, and kept where at least one
//! camera of a ring of 22 sees them unoccluded and not too obliquely (ray casting, so soles,
//! armpits, crotch and the insides of folds stay empty). Each kept point gets Gaussian depth
//! noise along its camera's line of sight, a normal, a shaded colour and its true label; a few
//! outliers float around the subject.

use crate::geometry::mesh::TriMesh;
use crate::geometry::raycast::RayIndex;
use crate::synth::colour::shade;
use crate::synth::outfit::Outfit;
use crate::synth::rng::{dm, Rng};
use crate::synth::scene::Scene;
use crate::synth::subject::Subject;
use glam::DVec3;
use std::f64::consts::TAU;

/// Point labels of the ground truth (`gt/<stem>.labels.bin`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum PointLabel {
    /// Skin (the naked body is visible there).
    Skin = 0,
    /// Cloth (including hair and shoes).
    Cloth = 1,
    /// The floor.
    Floor = 2,
    /// Outliers (stereo mismatches floating in the air).
    Outlier = 3,
}

/// Most cameras tried per point, best facing first.
const MAX_CAMERA_TRIES: usize = 6;

/// Scene label of floor triangles.
pub const FLOOR_LABEL: u8 = 255;

/// Scanner settings.
#[derive(Clone, Debug, PartialEq)]
pub struct ScannerConfig {
    /// Points per frame (point-cloud mode).
    pub points: usize,
    /// Standard deviation of the depth noise (metres).
    pub noise: f64,
    /// Fraction of points that are outliers.
    pub outliers: f64,
    /// Sampling density of the floor relative to the body.
    pub floor_density: f64,
    /// Largest angle between a surface normal and the line of sight that still measures (degrees).
    pub max_incidence_deg: f64,
}

impl Default for ScannerConfig {
    fn default() -> Self {
        Self {
            points: 150_000,
            noise: 0.001,
            outliers: 0.001,
            floor_density: 0.05,
            max_incidence_deg: 78.0,
        }
    }
}

/// One scanned frame, in metres (model frame): a point cloud, or a mesh when `triangles` is set.
#[derive(Clone, Debug, Default)]
pub struct ScanFrame {
    /// Positions.
    pub positions: Vec<DVec3>,
    /// Unit normals.
    pub normals: Vec<DVec3>,
    /// sRGB colours.
    pub colours: Vec<[u8; 3]>,
    /// [`PointLabel`] of each point.
    pub labels: Vec<u8>,
    /// Garment of each point: `g + 1` for the outfit's garment `g`, 0 for none.
    pub garments: Vec<u8>,
    /// Triangles (mesh mode only).
    pub triangles: Vec<[u32; 3]>,
}

/// The camera centres: three rings (8 low, 8 at chest height, 6 high) around `centre` at
/// floor height `floor`, 1.8 m away, like a capture stage's stereo pods.
pub fn camera_ring(centre: DVec3, floor: f64) -> Vec<DVec3> {
    let mut cams = Vec::with_capacity(22);
    for (count, height, radius, offset) in
        [(8, 0.35, 1.8, 0.0), (8, 1.2, 1.8, 0.5), (6, 2.2, 1.6, 0.25)]
    {
        for k in 0..count {
            let a = TAU * (k as f64 + offset) / count as f64;
            cams.push(DVec3::new(
                centre.x + radius * dm::sin(a),
                floor + height,
                centre.z + radius * dm::cos(a),
            ));
        }
    }
    cams
}

/// The partial floor: a grid of 4 cm cells in a disc around `centre` at height `floor`, with
/// cells dropped at random towards the rim (the stage's floor is only partly reconstructed).
pub fn floor_patch(centre: DVec3, floor: f64, seed: u64) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let mut rng = Rng::new(seed, 5);
    let cell = 0.04;
    let half = 20i32;
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for iz in -half..half {
        for ix in -half..half {
            let (x, z) = (ix as f64 * cell, iz as f64 * cell);
            let r = ((x + cell / 2.0).powi(2) + (z + cell / 2.0).powi(2)).sqrt();
            let keep = 1.0 - ((r - 0.45) / 0.35).clamp(0.0, 1.0);
            if rng.unit() >= keep * 0.9 + 0.05 * (r < 0.45) as u8 as f64 {
                continue;
            }
            let base = positions.len() as u32;
            for (dx, dz) in [(0.0, 0.0), (cell, 0.0), (cell, cell), (0.0, cell)] {
                positions.push(DVec3::new(centre.x + x + dx, floor, centre.z + z + dz));
            }
            triangles.push([base, base + 2, base + 1]);
            triangles.push([base, base + 3, base + 2]);
        }
    }
    (positions, triangles)
}

/// Everything a frame's scan needs besides the scene.
pub struct Stage<'a> {
    /// Camera centres.
    pub cameras: &'a [DVec3],
    /// Floor patch vertices and triangles.
    pub floor: &'a (Vec<DVec3>, Vec<[u32; 3]>),
    /// The subject (skin tone).
    pub subject: &'a Subject,
    /// The outfit (garment colours).
    pub outfit: &'a Outfit,
}

/// The scene with the floor appended: one mesh for sampling and ray casting.
struct World {
    positions: Vec<DVec3>,
    normals: Vec<DVec3>,
    uv: Vec<[f64; 2]>,
    triangles: Vec<[u32; 3]>,
    labels: Vec<u8>,
    two_sided: Vec<bool>,
    flat: Vec<bool>,
    rays: RayIndex,
}

impl World {
    fn new(scene: &Scene, stage: &Stage) -> Self {
        let mut positions = scene.positions.clone();
        let mut normals = scene.normals.clone();
        let mut uv = scene.uv.clone();
        let mut triangles = scene.triangles.clone();
        let mut labels = scene.labels.clone();
        let mut two_sided = scene.two_sided.clone();
        let mut flat = scene.flat.clone();
        let base = positions.len() as u32;
        positions.extend_from_slice(&stage.floor.0);
        normals.extend(stage.floor.0.iter().map(|_| DVec3::Y));
        uv.extend(stage.floor.0.iter().map(|p| [p.x, p.z]));
        for t in &stage.floor.1 {
            triangles.push(t.map(|i| i + base));
            labels.push(FLOOR_LABEL);
            two_sided.push(false);
            flat.push(true);
        }
        let mesh = TriMesh::new(positions.clone(), triangles.clone())
            .unwrap_or_else(|_| TriMesh::new(Vec::new(), Vec::new()).expect("empty mesh"));
        let rays = RayIndex::new(&mesh);
        Self {
            positions,
            normals,
            uv,
            triangles,
            labels,
            two_sided,
            flat,
            rays,
        }
    }

    fn corners(&self, t: usize) -> [DVec3; 3] {
        self.triangles[t].map(|i| self.positions[i as usize])
    }

    /// The shading normal at barycentric `b` of triangle `t`.
    fn normal_at(&self, t: usize, b: DVec3) -> DVec3 {
        let [i, j, k] = self.triangles[t].map(|i| i as usize);
        let face = face_normal(self.corners(t));
        if self.flat[t] {
            return face;
        }
        (self.normals[i] * b.x + self.normals[j] * b.y + self.normals[k] * b.z)
            .try_normalize()
            .unwrap_or(face)
    }

    /// The first camera (best facing first) that sees point `p` with normal `n` on triangle `t`,
    /// as its unit direction from `p`, or `None`.
    fn seen_from(
        &self,
        p: DVec3,
        n: DVec3,
        t: usize,
        cameras: &[DVec3],
        cos_max: f64,
    ) -> Option<DVec3> {
        let mut cos = [f64::NEG_INFINITY; 32];
        for (c, cam) in cameras.iter().enumerate().take(32) {
            let d = (*cam - p).normalize_or_zero();
            let x = n.dot(d);
            cos[c] = if self.two_sided[t] { x.abs() } else { x };
        }
        // Best-facing camera first; most visible points need one ray. A point none of the
        // best few cameras sees counts as unseen (stereo needs a good view, and this bounds the
        // rays spent on hidden points).
        for _ in 0..MAX_CAMERA_TRIES {
            let (c, best) = cos
                .iter()
                .enumerate()
                .fold(
                    (0, f64::NEG_INFINITY),
                    |acc, (c, &x)| if x > acc.1 { (c, x) } else { acc },
                );
            if best <= cos_max {
                return None;
            }
            cos[c] = f64::NEG_INFINITY;
            let to = cameras[c] - p;
            let side = if n.dot(to) >= 0.0 { n } else { -n };
            let origin = p + side * 1e-4;
            if !self.rays.occluded(origin, cameras[c] - origin, 0.0, 1.0) {
                return to.try_normalize();
            }
        }
        None
    }
}

fn face_normal([a, b, c]: [DVec3; 3]) -> DVec3 {
    (b - a).cross(c - a).normalize_or(DVec3::Y)
}

/// Colour and labels of a surface point.
fn appearance(
    world: &World,
    t: usize,
    b: DVec3,
    n: DVec3,
    stage: &Stage,
    rng: &mut Rng,
) -> ([u8; 3], u8, u8) {
    let label = world.labels[t];
    let [i, j, k] = world.triangles[t].map(|i| i as usize);
    // Pattern coordinates: the nearest corner's when the angle wraps across the triangle.
    let corner = if b.x >= b.y && b.x >= b.z {
        i
    } else if b.y >= b.z {
        j
    } else {
        k
    };
    let (ui, uj, uk) = (world.uv[i], world.uv[j], world.uv[k]);
    let spread = (ui[1] - uj[1])
        .abs()
        .max((ui[1] - uk[1]).abs())
        .max((uj[1] - uk[1]).abs());
    let uv = if spread > 1.0 {
        world.uv[corner]
    } else {
        [
            ui[0] * b.x + uj[0] * b.y + uk[0] * b.z,
            ui[1] * b.x + uj[1] * b.y + uk[1] * b.z,
        ]
    };
    match label {
        FLOOR_LABEL => {
            let speckle = 0.85 + 0.15 * dm::sin(37.0 * uv[0]) * dm::sin(41.0 * uv[1]);
            let g = 0.30 * speckle;
            (shade([g, g, g * 1.03], n, rng), PointLabel::Floor as u8, 0)
        }
        0 => {
            let tone = stage.subject.spec.skin_tone;
            let blotch = 1.0 + 0.04 * dm::sin(23.0 * uv[0] + 3.0 * uv[1]);
            (
                shade(tone.map(|c| c * blotch), n, rng),
                PointLabel::Skin as u8,
                0,
            )
        }
        g => {
            let garment = &stage.outfit.garments[g as usize - 1];
            (
                shade(garment.pattern.albedo(uv[0], uv[1]), n, rng),
                PointLabel::Cloth as u8,
                g,
            )
        }
    }
}

/// Scans `scene` as a point cloud of `config.points` points.
pub fn scan_points(
    scene: &Scene,
    stage: &Stage,
    config: &ScannerConfig,
    rng: &mut Rng,
) -> ScanFrame {
    let world = World::new(scene, stage);
    let cos_max = dm::cos(config.max_incidence_deg.to_radians());
    // Area-weighted triangle choice (the floor at a lower density).
    let weights: Vec<f64> = (0..world.triangles.len())
        .map(|t| {
            let [a, b, c] = world.corners(t);
            let area = 0.5 * (b - a).cross(c - a).length();
            if world.labels[t] == FLOOR_LABEL {
                area * config.floor_density
            } else {
                area
            }
        })
        .collect();
    let table = AliasTable::new(&weights);
    let n_outliers = ((config.points as f64) * config.outliers).round() as usize;
    let n_surface = config.points.saturating_sub(n_outliers);
    let mut out = ScanFrame::default();
    if table.is_empty() {
        return out;
    }
    // Candidates are drawn in batches and tested in triangle order (nearby rays traverse the
    // same part of the tree); a final batch that overshoots is thinned at random.
    let mut visible: Vec<(u32, DVec3, DVec3)> = Vec::with_capacity(n_surface + n_surface / 16);
    let mut rate = 0.9;
    for _round in 0..12 {
        if visible.len() >= n_surface {
            break;
        }
        let need = n_surface - visible.len();
        let batch = (need as f64 / rate * 1.03) as usize + 16;
        let mut candidates: Vec<(u32, f64, f64)> = (0..batch)
            .map(|_| (table.sample(rng) as u32, rng.unit(), rng.unit()))
            .collect();
        candidates.sort_by_key(|c| c.0);
        let before = visible.len();
        for (t, u1, u2) in candidates {
            let r1 = u1.sqrt();
            let b = DVec3::new(1.0 - r1, r1 * (1.0 - u2), r1 * u2);
            let t = t as usize;
            let [pa, pb, pc] = world.corners(t);
            let p = pa * b.x + pb * b.y + pc * b.z;
            let n = world.normal_at(t, b);
            if let Some(view) = world.seen_from(p, n, t, stage.cameras, cos_max) {
                visible.push((t as u32, b, view));
            }
        }
        rate = ((visible.len() - before) as f64 / batch as f64).max(0.02);
    }
    if visible.len() > n_surface {
        let mut keep = vec![true; visible.len()];
        let mut excess = visible.len() - n_surface;
        while excess > 0 {
            let i = rng.below(keep.len());
            if keep[i] {
                keep[i] = false;
                excess -= 1;
            }
        }
        let mut k = keep.iter();
        visible.retain(|_| *k.next().unwrap_or(&true));
    }
    visible.sort_by_key(|v| v.0);
    for (t, b, view) in visible {
        let t = t as usize;
        let [pa, pb, pc] = world.corners(t);
        let p = pa * b.x + pb * b.y + pc * b.z;
        let n = world.normal_at(t, b);
        let n = if n.dot(view) < 0.0 { -n } else { n };
        let (colour, label, garment) = appearance(&world, t, b, n, stage, rng);
        out.positions.push(p + view * (config.noise * rng.normal()));
        out.normals.push(n);
        out.colours.push(colour);
        out.labels.push(label);
        out.garments.push(garment);
    }
    add_outliers(&mut out, &scene.body, n_outliers, rng);
    out
}

/// Scans `scene` as a mesh: the triangles whose centre some camera sees, with noise on the
/// vertices along their normals (no outliers: a mesh has no stray points).
pub fn scan_mesh(scene: &Scene, stage: &Stage, config: &ScannerConfig, rng: &mut Rng) -> ScanFrame {
    let world = World::new(scene, stage);
    let cos_max = dm::cos(config.max_incidence_deg.to_radians());
    let third = DVec3::splat(1.0 / 3.0);
    let mut remap = vec![u32::MAX; world.positions.len()];
    let mut out = ScanFrame::default();
    for t in 0..world.triangles.len() {
        let corners = world.corners(t);
        let centre = (corners[0] + corners[1] + corners[2]) / 3.0;
        let n = world.normal_at(t, third);
        if world
            .seen_from(centre, n, t, stage.cameras, cos_max)
            .is_none()
        {
            continue;
        }
        let tri = world.triangles[t].map(|i| {
            let i = i as usize;
            if remap[i] == u32::MAX {
                remap[i] = out.positions.len() as u32;
                let nv = world.normals[i];
                let bary = DVec3::new(
                    (world.triangles[t][0] as usize == i) as u8 as f64,
                    (world.triangles[t][1] as usize == i) as u8 as f64,
                    (world.triangles[t][2] as usize == i) as u8 as f64,
                );
                let (colour, label, garment) = appearance(&world, t, bary, nv, stage, rng);
                out.positions
                    .push(world.positions[i] + nv * (config.noise * rng.normal()));
                out.normals.push(nv);
                out.colours.push(colour);
                out.labels.push(label);
                out.garments.push(garment);
            }
            remap[i]
        });
        out.triangles.push(tri);
    }
    out
}

/// Walker's alias table: draws index `i` with probability proportional to `weights[i]` in O(1).
struct AliasTable {
    threshold: Vec<f64>,
    alias: Vec<u32>,
}

impl AliasTable {
    fn new(weights: &[f64]) -> Self {
        let n = weights.len();
        let total: f64 = weights.iter().sum();
        if n == 0 || total.is_nan() || total <= 0.0 {
            return Self {
                threshold: Vec::new(),
                alias: Vec::new(),
            };
        }
        let mut scaled: Vec<f64> = weights.iter().map(|w| w * n as f64 / total).collect();
        let mut alias: Vec<u32> = (0..n as u32).collect();
        let (mut small, mut large): (Vec<usize>, Vec<usize>) =
            (0..n).partition(|&i| scaled[i] < 1.0);
        while let (Some(s), Some(&l)) = (small.pop(), large.last()) {
            alias[s] = l as u32;
            scaled[l] -= 1.0 - scaled[s];
            if scaled[l] < 1.0 {
                large.pop();
                small.push(l);
            }
        }
        for i in large.into_iter().chain(small) {
            scaled[i] = 1.0;
        }
        Self {
            threshold: scaled,
            alias,
        }
    }

    fn is_empty(&self) -> bool {
        self.threshold.is_empty()
    }

    fn sample(&self, rng: &mut Rng) -> usize {
        let x = rng.unit() * self.threshold.len() as f64;
        let i = (x as usize).min(self.threshold.len() - 1);
        if x - (i as f64) < self.threshold[i] {
            i
        } else {
            self.alias[i] as usize
        }
    }
}

/// Adds `count` outliers uniformly in the body's bounding box grown by 15 cm.
fn add_outliers(out: &mut ScanFrame, body: &[DVec3], count: usize, rng: &mut Rng) {
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for p in body {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let (lo, hi) = (lo - 0.15, hi + 0.15);
    for _ in 0..count {
        let p = DVec3::new(
            rng.uniform(lo.x, hi.x),
            rng.uniform(lo.y, hi.y),
            rng.uniform(lo.z, hi.z),
        );
        let g = (40.0 + 120.0 * rng.unit()) as u8;
        out.positions.push(p);
        out.normals.push(rng.normal3().normalize_or(DVec3::Y));
        out.colours.push([g, g, g]);
        out.labels.push(PointLabel::Outlier as u8);
        out.garments.push(0);
    }
}
