//! The floor under a scanned person: capture stages reconstruct part of the floor, and those
//! points, kept as cloth, pull the feet out along it (the legs splay or the body squats). This
//! finds a near-horizontal plane among the scan's lowest points by a seeded RANSAC, refines it by
//! least squares and accepts it only when its points cover more ground than a pair of feet; the
//! points on it (and any below it) are then dropped before fitting.

use crate::random::SplitMix;
use glam::DVec3;
use std::collections::HashSet;

/// Settings of [`detect_floor`] (lengths in metres).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FloorOptions {
    /// Candidate points lie at most this far above the scan's 0.1 % height quantile.
    pub search_band: f64,
    /// A point within this distance of the plane is on it (scanner noise plus the floor's own
    /// unevenness).
    pub tolerance: f64,
    /// Largest accepted angle between the plane's normal and +Y (degrees).
    pub max_tilt_degrees: f64,
    /// Smallest ground area (square metres, counted in `cell` squares) the plane's points must
    /// cover: two feet cover about 0.1.
    pub min_area: f64,
    /// Side of the squares that measure the covered area.
    pub cell: f64,
    /// RANSAC trials.
    pub trials: usize,
    /// At most this many candidates score each trial (an even subsample).
    pub max_scored: usize,
    /// Seed of the trials' random choices.
    pub seed: u64,
}

impl Default for FloorOptions {
    fn default() -> Self {
        Self {
            search_band: 0.15,
            tolerance: 0.01,
            max_tilt_degrees: 10.0,
            min_area: 0.25,
            cell: 0.05,
            trials: 200,
            max_scored: 4000,
            seed: 0x0F10_0125,
        }
    }
}

/// A detected floor: the plane through `point` with unit normal `normal` (pointing up, +Y).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FloorPlane {
    /// A point of the plane.
    pub point: DVec3,
    /// Its unit normal, within the tilt limit of +Y.
    pub normal: DVec3,
    /// Points within this distance of the plane are on it (metres).
    pub tolerance: f64,
    /// Scan points on or below the plane.
    pub points: usize,
    /// Ground area they cover (square metres).
    pub area: f64,
}

impl FloorPlane {
    /// Signed height of `p` above the plane (metres).
    pub fn height_of(&self, p: DVec3) -> f64 {
        self.normal.dot(p - self.point)
    }

    /// The plane's height under the feet of `points` (what stood on it, the floor's points
    /// dropped): at the horizontal centre of the lowest 2 % of them.
    pub fn ground_under(&self, points: &[DVec3]) -> f64 {
        let n = self.normal;
        if points.is_empty() || n.y.abs() < 1e-6 {
            return self.point.y;
        }
        let mut heights: Vec<f64> = points.iter().map(|p| p.y).collect();
        let k = heights.len() / 50;
        let (_, &mut low, _) = heights.select_nth_unstable_by(k, f64::total_cmp);
        let feet: Vec<DVec3> = points.iter().copied().filter(|p| p.y <= low).collect();
        let centre = feet.iter().sum::<DVec3>() / feet.len() as f64;
        self.point.y - (n.x * (centre.x - self.point.x) + n.z * (centre.z - self.point.z)) / n.y
    }

    /// Whether `p` lies on the floor or below it (to be dropped before fitting).
    pub fn is_floor(&self, p: DVec3) -> bool {
        self.height_of(p) < self.tolerance
    }
}

/// The floor under the scan `points` (metres, +Y up), or `None` when none is seen (a scan
/// cropped above the floor, or one whose lowest points are only the feet). Deterministic.
pub fn detect_floor(points: &[DVec3], options: &FloorOptions) -> Option<FloorPlane> {
    let finite = || points.iter().copied().filter(|p| p.is_finite());
    let mut ys: Vec<f64> = finite().map(|p| p.y).collect();
    if ys.len() < 3 {
        return None;
    }
    let k = (ys.len() - 1) / 1000;
    let (_, &mut low, _) = ys.select_nth_unstable_by(k, f64::total_cmp);
    let candidates: Vec<DVec3> = finite()
        .filter(|p| p.y <= low + options.search_band)
        .collect();
    if candidates.len() < 3 {
        return None;
    }
    let stride = candidates.len().div_ceil(options.max_scored.max(3));
    let scored: Vec<DVec3> = candidates.iter().copied().step_by(stride).collect();
    let min_up = options.max_tilt_degrees.to_radians().cos();
    let mut rng = SplitMix::new(options.seed);
    let mut pick = |n: usize| (rng.next_u64() % n as u64) as usize;
    let mut best: Option<(usize, DVec3, DVec3)> = None;
    for _ in 0..options.trials {
        let (a, b, c) = (
            candidates[pick(candidates.len())],
            candidates[pick(candidates.len())],
            candidates[pick(candidates.len())],
        );
        let Some(mut normal) = (b - a).cross(c - a).try_normalize() else {
            continue;
        };
        if normal.y < 0.0 {
            normal = -normal;
        }
        if normal.y < min_up {
            continue;
        }
        let count = scored
            .iter()
            .filter(|p| normal.dot(**p - a).abs() < options.tolerance)
            .count();
        if best.is_none_or(|(n, _, _)| count > n) {
            best = Some((count, a, normal));
        }
    }
    let (_, point, normal) = best?;
    let on_plane = |point: DVec3, normal: DVec3| {
        candidates
            .iter()
            .copied()
            .filter(move |p| normal.dot(*p - point).abs() < options.tolerance)
    };
    let inliers: Vec<DVec3> = on_plane(point, normal).collect();
    let (point, normal) = least_squares_plane(&inliers).unwrap_or((point, normal));
    if normal.y < min_up {
        return None;
    }
    let cells: HashSet<(i64, i64)> = on_plane(point, normal)
        .map(|p| {
            (
                (p.x / options.cell).floor() as i64,
                (p.z / options.cell).floor() as i64,
            )
        })
        .collect();
    let area = cells.len() as f64 * options.cell * options.cell;
    if area < options.min_area {
        return None;
    }
    let mut plane = FloorPlane {
        point,
        normal,
        tolerance: options.tolerance,
        points: 0,
        area,
    };
    plane.points = finite().filter(|p| plane.is_floor(*p)).count();
    Some(plane)
}

/// The plane y = a x + b z + c closest (vertically, least squares) to `points`, as a point and
/// an upward unit normal; `None` when they do not fix one (fewer than three, or collinear).
fn least_squares_plane(points: &[DVec3]) -> Option<(DVec3, DVec3)> {
    if points.len() < 3 {
        return None;
    }
    let mean = points.iter().copied().sum::<DVec3>() / points.len() as f64;
    let (mut xx, mut xz, mut zz, mut xy, mut zy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for p in points {
        let d = *p - mean;
        xx += d.x * d.x;
        xz += d.x * d.z;
        zz += d.z * d.z;
        xy += d.x * d.y;
        zy += d.z * d.y;
    }
    let det = xx * zz - xz * xz;
    if !(det > 1e-12 * xx * zz) {
        return None;
    }
    let a = (xy * zz - zy * xz) / det;
    let b = (zy * xx - xy * xz) / det;
    Some((mean, DVec3::new(-a, 1.0, -b).normalize()))
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::fit::scan::FitScan;

    /// A box-shaped "person" (0.4 x 1.7 x 0.3 m) standing on y = `floor`, plus optionally a
    /// floor disc of radius `radius` around it, both with +-2 mm noise.
    fn scene(floor: f64, radius: Option<f64>, tilt: f64) -> Vec<DVec3> {
        let mut rng = SplitMix::new(7);
        let mut pts = Vec::new();
        for _ in 0..20_000 {
            let y = rng.uniform(0.0, 1.7);
            let side = rng.unit();
            let p = if side < 0.5 {
                DVec3::new(
                    rng.uniform(-0.2, 0.2),
                    y,
                    if side < 0.25 { -0.15 } else { 0.15 },
                )
            } else {
                DVec3::new(
                    if side < 0.75 { -0.2 } else { 0.2 },
                    y,
                    rng.uniform(-0.15, 0.15),
                )
            };
            pts.push(p + DVec3::Y * floor + rng.vec3(0.002));
        }
        if let Some(r) = radius {
            for _ in 0..3000 {
                let (x, z) = (rng.uniform(-r, r), rng.uniform(-r, r));
                if x * x + z * z > r * r || (x.abs() < 0.2 && z.abs() < 0.15) {
                    continue;
                }
                let y = floor + tilt * x;
                pts.push(DVec3::new(x, y, z) + rng.vec3(0.002));
            }
        }
        pts
    }

    #[test]
    fn finds_a_level_floor_and_its_points() {
        let pts = scene(0.3, Some(0.7), 0.0);
        let plane = detect_floor(&pts, &FloorOptions::default()).expect("a floor");
        assert!(
            plane.height_of(DVec3::new(0.0, 0.3, 0.0)).abs() < 0.002,
            "{plane:?}"
        );
        assert!(plane.normal.y > 0.9999, "{plane:?}");
        assert!(plane.area > 0.8, "{plane:?}");
        let dropped = pts.iter().filter(|p| plane.is_floor(**p)).count();
        // The floor's points and the box's lowest centimetre.
        assert!((2000..2700).contains(&dropped), "{dropped}");
    }

    #[test]
    fn finds_a_tilted_floor() {
        let tilt = 5f64.to_radians().tan();
        let pts = scene(0.0, Some(0.8), tilt);
        let plane = detect_floor(&pts, &FloorOptions::default()).expect("a floor");
        let expected = DVec3::new(-tilt, 1.0, 0.0).normalize();
        assert!(plane.normal.dot(expected) > 0.9995, "{plane:?}");
        assert!(plane.height_of(DVec3::new(0.5, 0.5 * tilt, 0.0)).abs() < 0.003);
        // The ground under what stands on it: the plane's height under its lowest points,
        // wherever they stand on the slope (a post at x = 0.5).
        let post: Vec<DVec3> = (0..1000)
            .map(|i| DVec3::new(0.5, 0.5 * tilt + 0.012 + i as f64 * 1.7e-3, 0.0))
            .collect();
        let ground = plane.ground_under(&post);
        assert!((ground - 0.5 * tilt).abs() < 0.003, "{ground}");
    }

    #[test]
    fn a_scan_without_its_floor_stands_on_it() {
        let pts = scene(0.3, Some(0.7), 0.0);
        let scan = FitScan::all_skin(&pts).unwrap();
        assert_eq!(scan.ground(), None);
        let (rest, plane) = scan
            .without_floor(&FloorOptions::default())
            .expect("a floor");
        let ground = rest.ground().expect("the dropped floor's height");
        assert!((ground - 0.3).abs() < 0.003, "{ground}");
        // Its lowest points went with the floor's: they stand above the ground by its tolerance.
        assert!(rest.height_quantile(0.001) > ground + 0.5 * plane.tolerance);
        assert_eq!(rest.subsample(500).ground(), Some(ground));
    }

    #[test]
    fn no_floor_without_one_or_when_it_is_too_small() {
        assert_eq!(
            detect_floor(&scene(0.0, None, 0.0), &FloorOptions::default()),
            None
        );
        // A ring 5 cm wide around the feet: less ground than the area limit.
        assert_eq!(
            detect_floor(&scene(0.0, Some(0.26), 0.0), &FloorOptions::default()),
            None
        );
        assert_eq!(
            detect_floor(&[DVec3::ZERO; 2], &FloorOptions::default()),
            None
        );
        assert_eq!(
            detect_floor(&[DVec3::NAN; 10], &FloorOptions::default()),
            None
        );
    }

    #[test]
    fn too_steep_a_plane_is_no_floor() {
        let tilt = 20f64.to_radians().tan();
        assert_eq!(
            detect_floor(&scene(0.0, Some(0.8), tilt), &FloorOptions::default()),
            None
        );
    }

    #[test]
    fn deterministic() {
        let pts = scene(0.1, Some(0.6), 0.0);
        let o = FloorOptions::default();
        assert_eq!(detect_floor(&pts, &o), detect_floor(&pts, &o));
    }
}
