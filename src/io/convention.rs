//! Length units and up axis of a scan: detected from the floor and the extent of a person, or
//! forced.
//!
//! bodyfuse works internally in metres with +Y up (DESIGN.md). Scanners write millimetres
//! (BUFF), centimetres, decimetres (MakeHuman) or metres, with +Y or +Z up. A standing person is
//! 1-2.1 m tall, so the extent along the up axis tells the unit. The up axis is the one a floor
//! lies across when the scans show one (a crouching person on a wide floor patch is less tall
//! than the patch is deep); otherwise it is the longer of the Y and Z extents (X is left out: arm
//! span can match height in a T-pose, depth never does).

use glam::Vec3;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// A length unit a scan can be written in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Units {
    /// Millimetres (BUFF and most 4D scanners).
    Mm,
    /// Centimetres.
    Cm,
    /// Decimetres (MakeHuman's base mesh).
    Dm,
    /// Metres (bodyfuse's internal unit).
    M,
}

impl Units {
    /// Every unit, smallest first.
    pub const ALL: [Units; 4] = [Units::Mm, Units::Cm, Units::Dm, Units::M];

    /// How many metres one unit is.
    pub fn metres_per_unit(self) -> f64 {
        match self {
            Units::Mm => 1e-3,
            Units::Cm => 1e-2,
            Units::Dm => 1e-1,
            Units::M => 1.0,
        }
    }

    /// The unit's short name (`mm`, `cm`, `dm`, `m`).
    pub fn name(self) -> &'static str {
        match self {
            Units::Mm => "mm",
            Units::Cm => "cm",
            Units::Dm => "dm",
            Units::M => "m",
        }
    }
}

impl fmt::Display for Units {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Units {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Units::ALL
            .into_iter()
            .find(|u| u.name().eq_ignore_ascii_case(s))
            .ok_or_else(|| format!("unknown unit '{s}' (expected mm, cm, dm or m)"))
    }
}

/// The axis of a scan's own frame that points up.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum UpAxis {
    /// +Y up (BUFF, SMPL, MakeHuman, glTF).
    Y,
    /// +Z up (many scanners and CAD tools).
    Z,
}

impl UpAxis {
    /// Maps a point of the scan's frame to bodyfuse's +Y-up frame (a rotation, so handedness
    /// is kept: Z-up `(x, y, z)` becomes `(x, z, -y)`).
    pub fn to_y_up(self, p: Vec3) -> Vec3 {
        match self {
            UpAxis::Y => p,
            UpAxis::Z => Vec3::new(p.x, p.z, -p.y),
        }
    }

    /// The inverse of [`UpAxis::to_y_up`]: back to the scan's own frame.
    pub fn from_y_up(self, p: Vec3) -> Vec3 {
        match self {
            UpAxis::Y => p,
            UpAxis::Z => Vec3::new(p.x, -p.z, p.y),
        }
    }
}

impl fmt::Display for UpAxis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            UpAxis::Y => "y",
            UpAxis::Z => "z",
        })
    }
}

impl FromStr for UpAxis {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "y" | "+y" => Ok(UpAxis::Y),
            "z" | "+z" => Ok(UpAxis::Z),
            _ => Err(format!("unknown up axis '{s}' (expected y or z)")),
        }
    }
}

/// A user's choice for one convention: detect it, or force a value.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Choice<T> {
    /// Detect from the data.
    Auto,
    /// Use this value whatever the data looks like.
    Forced(T),
}

impl<T: FromStr<Err = String>> FromStr for Choice<T> {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        if s.eq_ignore_ascii_case("auto") {
            Ok(Choice::Auto)
        } else {
            s.parse().map(Choice::Forced)
        }
    }
}

/// An axis-aligned bounding box in a scan's own frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bounds {
    /// The smallest coordinate on each axis.
    pub min: Vec3,
    /// The largest coordinate on each axis.
    pub max: Vec3,
}

impl Bounds {
    /// The bounds of `points`, or `None` when there are none.
    pub fn of_points(points: &[Vec3]) -> Option<Bounds> {
        let first = *points.first()?;
        let (min, max) = points
            .iter()
            .fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p)));
        Some(Bounds { min, max })
    }

    /// The bounds of `points` without their most extreme 0.1 % on each side of each axis, or
    /// `None` when there are none: the extent of the person, not of a scanner's stray outliers
    /// (used to detect units and up axis and to frame views).
    pub fn of_points_robust(points: &[Vec3]) -> Option<Bounds> {
        let exact = Bounds::of_points(points)?;
        let trim = points.len() / 1000;
        if trim == 0 {
            return Some(exact);
        }
        let mut values = Vec::with_capacity(points.len());
        let mut min = Vec3::ZERO;
        let mut max = Vec3::ZERO;
        for axis in 0..3 {
            values.clear();
            values.extend(points.iter().map(|p| p[axis]));
            let last = values.len() - 1;
            min[axis] = *values.select_nth_unstable_by(trim, f32::total_cmp).1;
            max[axis] = *values.select_nth_unstable_by(last - trim, f32::total_cmp).1;
        }
        Some(Bounds { min, max })
    }

    /// The smallest box holding both.
    pub fn union(self, other: Bounds) -> Bounds {
        Bounds {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    /// The box's size along each axis.
    pub fn extent(self) -> Vec3 {
        self.max - self.min
    }
}

/// The thickness of the slab at the low end of an axis that a floor must fill, as a fraction of
/// the scan's extent along that axis (3 %: 5 cm for a standing person, enough for a floor a
/// degree off level).
const FLOOR_SLAB: f32 = 0.03;

/// Cells per side of the grid over the other two axes on which a floor's cover is counted.
const FLOOR_GRID: usize = 16;

/// How many times more grid cells the low slab must cover than the points above it for a floor:
/// a floor patch spreads wider than the person standing on it, while soles, or the back of a
/// person along a horizontal axis, cover less than the body behind or above them.
const FLOOR_SPREAD: f64 = 1.5;

/// The fewest grid cells the slab, and what stands on it, must each cover for a floor test to say
/// anything (a flat board has nothing above its slab).
const FLOOR_MIN_CELLS: usize = 12;

/// The axis (Y or Z) that a floor lies across at its low end, or `None` when the scan shows no
/// floor. `bounds` are the scan's robust bounds ([`Bounds::of_points_robust`]); points outside
/// them (stray outliers) are not counted.
///
/// The test needs no units (it runs before they are known): along each candidate axis, the slab
/// at the low end ([`FLOOR_SLAB`] of the extent) and the points above it are projected on a
/// coarse grid over the other two axes; a floor covers [`FLOOR_SPREAD`] times as many cells as
/// what stands on it. Only cover counts, not numbers of points, so a sparsely sampled floor is
/// found as well as a dense one. (The pipeline's [`crate::fit::detect_floor`] later fits the
/// plane itself, in metres, to drop its points.)
pub fn floor_axis(points: &[Vec3], bounds: Bounds) -> Option<UpAxis> {
    [(UpAxis::Y, 1, [0, 2]), (UpAxis::Z, 2, [0, 1])]
        .into_iter()
        .filter_map(|(axis, up, across)| {
            floor_spread(points, bounds, up, across).map(|spread| (axis, spread))
        })
        .filter(|&(_, spread)| spread >= FLOOR_SPREAD)
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(axis, _)| axis)
}

/// The ratio of the grid cells (over axes `across`) that the slab at the low end of axis `up`
/// covers to those the points above it cover; `None` when either covers too few cells to tell.
fn floor_spread(points: &[Vec3], bounds: Bounds, up: usize, across: [usize; 2]) -> Option<f64> {
    let extent = bounds.extent();
    let slab_top = bounds.min[up] + FLOOR_SLAB * extent[up];
    let cell_of = |p: Vec3| -> Option<usize> {
        let mut index = 0;
        for axis in across {
            if !(bounds.min[axis]..=bounds.max[axis]).contains(&p[axis]) || extent[axis] <= 0.0 {
                return None;
            }
            let t = (p[axis] - bounds.min[axis]) / extent[axis];
            index = index * FLOOR_GRID + ((t * FLOOR_GRID as f32) as usize).min(FLOOR_GRID - 1);
        }
        Some(index)
    };
    let mut slab = [false; FLOOR_GRID * FLOOR_GRID];
    let mut above = [false; FLOOR_GRID * FLOOR_GRID];
    for &p in points {
        if !(bounds.min[up]..=bounds.max[up]).contains(&p[up]) {
            continue;
        }
        if let Some(cell) = cell_of(p) {
            if p[up] <= slab_top {
                slab[cell] = true;
            } else {
                above[cell] = true;
            }
        }
    }
    let count = |cells: &[bool]| cells.iter().filter(|&&c| c).count();
    let (slab, above) = (count(&slab), count(&above));
    (slab.min(above) >= FLOOR_MIN_CELLS).then(|| slab as f64 / above as f64)
}

/// The floor axis of a sequence: the one most of its frames with a floor agree on ([`floor_axis`]
/// per frame), or `None` when no frame shows a floor or the frames are split evenly.
pub fn sequence_floor_axis(floors: impl IntoIterator<Item = Option<UpAxis>>) -> Option<UpAxis> {
    let (y, z) = floors
        .into_iter()
        .fold((0usize, 0usize), |(y, z), floor| match floor {
            Some(UpAxis::Y) => (y + 1, z),
            Some(UpAxis::Z) => (y, z + 1),
            None => (y, z),
        });
    match y.cmp(&z) {
        std::cmp::Ordering::Greater => Some(UpAxis::Y),
        std::cmp::Ordering::Less => Some(UpAxis::Z),
        std::cmp::Ordering::Equal => None,
    }
}

/// How one convention was settled: by detection or by the user.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Decided {
    /// Detected from the scan's extent.
    Detected,
    /// Forced by the caller.
    Forced,
}

/// The frame a scan (or a whole sequence) is read in, with how it was decided.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Convention {
    /// The length unit of the file's coordinates.
    pub units: Units,
    /// How `units` was settled.
    pub units_decided: Decided,
    /// The file's up axis.
    pub up: UpAxis,
    /// How `up` was settled.
    pub up_decided: Decided,
    /// True when the detected up axis is the one a floor lies across ([`floor_axis`]); false
    /// when it came from the extents, or was forced.
    #[serde(default)]
    pub up_from_floor: bool,
    /// The extent along the up axis, in metres under `units`: the person's apparent height.
    pub height_m: f64,
    /// False when the height is outside what a person can be under any unit (then the detected
    /// unit is only the closest guess and the caller should warn or ask for `--units`).
    pub plausible: bool,
}

impl Convention {
    /// Multiplies the file's coordinates into metres.
    pub fn scale_to_metres(&self) -> f64 {
        self.units.metres_per_unit()
    }

    /// Maps a point from the file's frame into bodyfuse's frame (metres, +Y up).
    pub fn to_internal(&self, p: Vec3) -> Vec3 {
        self.up.to_y_up(p) * self.scale_to_metres() as f32
    }

    /// Maps a point from bodyfuse's frame back into the file's frame and units.
    pub fn to_file(&self, p: Vec3) -> Vec3 {
        self.up.from_y_up(p / self.scale_to_metres() as f32)
    }

    /// One line for people: e.g. `mm (detected), up +y (detected from the floor), height 1.74 m`.
    pub fn describe(&self) -> String {
        let how = |d: Decided| match d {
            Decided::Detected => "detected",
            Decided::Forced => "forced",
        };
        let warn = if self.plausible {
            ""
        } else {
            " (implausible for a standing person: force --units)"
        };
        let floor = if self.up_from_floor {
            " from the floor"
        } else {
            ""
        };
        format!(
            "{} ({}), up +{} ({}{}), height {:.2} m{}",
            self.units,
            how(self.units_decided),
            self.up,
            how(self.up_decided),
            floor,
            self.height_m,
            warn
        )
    }
}

/// The range of heights, in metres, a scanned person can plausibly have: a crouching child to a
/// very tall adult with raised arms. Used to accept a detected unit.
pub const PLAUSIBLE_HEIGHT_M: (f64, f64) = (0.4, 2.8);

/// The height the detection prefers when several units give a plausible person.
const TYPICAL_HEIGHT_M: f64 = 1.7;

/// Decides the units and up axis of a scan or sequence from its bounds and the axis a floor lies
/// across, if any (section "Conventions" of DESIGN.md): up is the floor's axis, or else the
/// longer of the Y and Z extents; the unit is the one that makes the extent along up closest (in
/// ratio) to a typical standing height.
pub fn detect_convention(
    bounds: Bounds,
    floor: Option<UpAxis>,
    units: Choice<Units>,
    up: Choice<UpAxis>,
) -> Convention {
    let extent = bounds.extent();
    let (up, up_decided) = match (up, floor) {
        (Choice::Forced(axis), _) => (axis, Decided::Forced),
        (Choice::Auto, Some(axis)) => (axis, Decided::Detected),
        (Choice::Auto, None) if extent.z > extent.y => (UpAxis::Z, Decided::Detected),
        (Choice::Auto, None) => (UpAxis::Y, Decided::Detected),
    };
    let up_from_floor = up_decided == Decided::Detected && floor.is_some();
    let height_in_file = match up {
        UpAxis::Y => extent.y,
        UpAxis::Z => extent.z,
    } as f64;
    let (units, units_decided) = match units {
        Choice::Forced(u) => (u, Decided::Forced),
        Choice::Auto => (closest_unit(height_in_file), Decided::Detected),
    };
    let height_m = height_in_file * units.metres_per_unit();
    Convention {
        units,
        units_decided,
        up,
        up_decided,
        up_from_floor,
        height_m,
        plausible: (PLAUSIBLE_HEIGHT_M.0..=PLAUSIBLE_HEIGHT_M.1).contains(&height_m),
    }
}

/// The unit under which `height_in_file` is closest, by ratio, to a typical standing height.
fn closest_unit(height_in_file: f64) -> Units {
    let distance = |u: Units| {
        let h = height_in_file * u.metres_per_unit();
        if h > 0.0 {
            (h / TYPICAL_HEIGHT_M).ln().abs()
        } else {
            f64::INFINITY
        }
    };
    Units::ALL
        .into_iter()
        .min_by(|a, b| distance(*a).total_cmp(&distance(*b)))
        .unwrap_or(Units::M)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn person(height: f32, width: f32, depth: f32, z_up: bool) -> Bounds {
        let max = if z_up {
            Vec3::new(width, depth, height)
        } else {
            Vec3::new(width, height, depth)
        };
        Bounds {
            min: Vec3::ZERO,
            max,
        }
    }

    #[test]
    fn detects_every_unit_from_a_standing_height() {
        for (scale, unit) in [
            (1000.0, Units::Mm),
            (100.0, Units::Cm),
            (10.0, Units::Dm),
            (1.0, Units::M),
        ] {
            for h in [1.0_f32, 1.5, 1.75, 2.1] {
                let c = detect_convention(
                    person(h * scale, 0.6 * scale, 0.3 * scale, false),
                    None,
                    Choice::Auto,
                    Choice::Auto,
                );
                assert_eq!(c.units, unit, "height {h} m at scale {scale}");
                assert_eq!(c.units_decided, Decided::Detected);
                assert!((c.height_m - h as f64).abs() < 1e-3);
                assert!(c.plausible);
            }
        }
    }

    #[test]
    fn detects_z_up_and_keeps_t_pose_arm_span_out_of_it() {
        // Arm span (X) as long as the height must not confuse the up axis.
        let c = detect_convention(
            person(1700.0, 1750.0, 300.0, true),
            None,
            Choice::Auto,
            Choice::Auto,
        );
        assert_eq!(c.up, UpAxis::Z);
        assert_eq!(c.units, Units::Mm);
        let c = detect_convention(
            person(1700.0, 1750.0, 300.0, false),
            None,
            Choice::Auto,
            Choice::Auto,
        );
        assert_eq!(c.up, UpAxis::Y);
    }

    #[test]
    fn forced_choices_win_and_are_reported() {
        let c = detect_convention(
            person(1700.0, 500.0, 300.0, false),
            None,
            Choice::Forced(Units::Cm),
            Choice::Forced(UpAxis::Z),
        );
        assert_eq!((c.units, c.units_decided), (Units::Cm, Decided::Forced));
        assert_eq!((c.up, c.up_decided), (UpAxis::Z, Decided::Forced));
        assert!(!c.plausible, "300 cm along Z... is 3 m: implausible");
        assert!(c.describe().contains("forced"));
    }

    #[test]
    fn up_axis_maps_round_trip_and_keep_handedness() {
        let p = Vec3::new(1.0, 2.0, 3.0);
        for up in [UpAxis::Y, UpAxis::Z] {
            assert_eq!(up.from_y_up(up.to_y_up(p)), p);
        }
        // A right-handed Z-up frame's axes map to a right-handed Y-up frame.
        let (x, y, z) = (
            UpAxis::Z.to_y_up(Vec3::X),
            UpAxis::Z.to_y_up(Vec3::Y),
            UpAxis::Z.to_y_up(Vec3::Z),
        );
        assert_eq!(z, Vec3::Y);
        assert!((x.cross(y) - z).length() < 1e-6);
    }

    #[test]
    fn internal_frame_is_metres_y_up() {
        let c = detect_convention(
            person(1800.0, 500.0, 300.0, true),
            None,
            Choice::Auto,
            Choice::Auto,
        );
        let p = Vec3::new(100.0, 200.0, 1800.0);
        let q = c.to_internal(p);
        assert!((q - Vec3::new(0.1, 1.8, -0.2)).length() < 1e-6);
        assert!((c.to_file(q) - p).length() < 1e-3);
    }

    #[test]
    fn parses_choices() {
        assert_eq!("auto".parse::<Choice<Units>>(), Ok(Choice::Auto));
        assert_eq!("MM".parse::<Choice<Units>>(), Ok(Choice::Forced(Units::Mm)));
        assert_eq!("z".parse::<Choice<UpAxis>>(), Ok(Choice::Forced(UpAxis::Z)));
        assert!("feet".parse::<Choice<Units>>().is_err());
    }

    #[test]
    fn robust_bounds_ignore_stray_outliers() {
        let mut points: Vec<Vec3> = (0..10_000)
            .map(|i| {
                Vec3::new(
                    (i % 7) as f32 * 50.0,
                    (i % 1751) as f32,
                    (i % 3) as f32 * 100.0,
                )
            })
            .collect();
        points.push(Vec3::new(0.0, 9000.0, 0.0));
        points.push(Vec3::new(-5000.0, -4000.0, 7000.0));
        let exact = Bounds::of_points(&points).unwrap();
        let robust = Bounds::of_points_robust(&points).unwrap();
        assert_eq!(exact.max.y, 9000.0);
        assert!(
            robust.max.y <= 1750.0 && robust.max.y > 1700.0,
            "{robust:?}"
        );
        assert!(robust.min.x >= 0.0 && robust.max.z <= 200.0, "{robust:?}");
        let c = detect_convention(robust, None, Choice::Auto, Choice::Auto);
        assert_eq!((c.units, c.up), (Units::Mm, UpAxis::Y));
        let few = [Vec3::ZERO, Vec3::ONE];
        assert_eq!(Bounds::of_points_robust(&few), Bounds::of_points(&few));
    }

    /// Points (mm, +Y up) on an upright elliptic cylinder around the Y axis: `half_width` along
    /// X, `half_depth` along Z, from the floor to `height`, sampled every `step`.
    fn body(half_width: f32, half_depth: f32, height: f32, step: f32) -> Vec<Vec3> {
        let rings = (height / step) as usize;
        let around = (std::f32::consts::TAU * half_width.max(half_depth) / step) as usize;
        (0..=rings)
            .flat_map(|i| {
                (0..around).map(move |j| {
                    let a = std::f32::consts::TAU * j as f32 / around as f32;
                    Vec3::new(half_width * a.cos(), i as f32 * step, half_depth * a.sin())
                })
            })
            .collect()
    }

    /// Points (mm, +Y up) of a floor disc of `radius` at height 0, every `step`.
    fn floor_disc(radius: f32, step: f32) -> Vec<Vec3> {
        let n = (radius / step) as i32;
        (-n..=n)
            .flat_map(|i| (-n..=n).map(move |k| Vec3::new(i as f32 * step, 0.0, k as f32 * step)))
            .filter(|p| p.length() <= radius)
            .collect()
    }

    fn z_up(points: &[Vec3]) -> Vec<Vec3> {
        points.iter().map(|&p| UpAxis::Z.from_y_up(p)).collect()
    }

    fn detect_points(points: &[Vec3]) -> Convention {
        let bounds = Bounds::of_points_robust(points).unwrap();
        let floor = floor_axis(points, bounds);
        detect_convention(bounds, floor, Choice::Auto, Choice::Auto)
    }

    #[test]
    fn a_crouching_person_on_a_floor_deeper_than_they_are_tall_is_upright() {
        // 1.1 m tall (a deep squat, knees forward) on a floor patch 1.6 m across: the floor's
        // extent along Z is longer than the person's height, and the extents alone say +Z.
        for floor_step in [40.0, 120.0] {
            let mut points = body(250.0, 400.0, 1100.0, 20.0);
            points.extend(floor_disc(800.0, floor_step));
            let bounds = Bounds::of_points_robust(&points).unwrap();
            assert!(bounds.extent().z > bounds.extent().y);
            assert_eq!(
                detect_convention(bounds, None, Choice::Auto, Choice::Auto).up,
                UpAxis::Z,
                "the extents alone"
            );
            let c = detect_points(&points);
            assert_eq!(
                (c.up, c.up_decided, c.units),
                (UpAxis::Y, Decided::Detected, Units::Mm)
            );
            assert!(c.up_from_floor && c.plausible, "{}", c.describe());
            assert!((c.height_m - 1.1).abs() < 0.01, "{}", c.describe());
            assert!(c.describe().contains("from the floor"), "{}", c.describe());

            let c = detect_points(&z_up(&points));
            assert_eq!((c.up, c.units), (UpAxis::Z, Units::Mm), "{}", c.describe());
            assert!(c.up_from_floor);
        }
    }

    #[test]
    fn a_person_without_a_floor_shows_none_and_keeps_the_extents() {
        // Neither the soles (along Y) nor the back (along Z) spread wider than the body.
        for points in [
            body(280.0, 140.0, 1750.0, 20.0),
            body(850.0, 140.0, 1750.0, 20.0),
        ] {
            for (points, up) in [(points.clone(), UpAxis::Y), (z_up(&points), UpAxis::Z)] {
                let bounds = Bounds::of_points_robust(&points).unwrap();
                assert_eq!(floor_axis(&points, bounds), None);
                let c = detect_points(&points);
                assert_eq!((c.up, c.up_from_floor), (up, false), "{}", c.describe());
            }
        }
        // A forced axis is not "from the floor" even when there is one.
        let mut points = body(250.0, 400.0, 1100.0, 20.0);
        points.extend(floor_disc(800.0, 40.0));
        let bounds = Bounds::of_points_robust(&points).unwrap();
        let floor = floor_axis(&points, bounds);
        assert_eq!(floor, Some(UpAxis::Y));
        let c = detect_convention(bounds, floor, Choice::Auto, Choice::Forced(UpAxis::Z));
        assert_eq!((c.up, c.up_from_floor), (UpAxis::Z, false));
        assert!(floor_axis(&[], bounds).is_none());
        // A flat board is all slab with nothing on it: no floor either way.
        let board: Vec<Vec3> = (0..40)
            .flat_map(|i| (0..40).map(move |j| Vec3::new(i as f32 * 30.0, j as f32 * 45.0, 0.0)))
            .collect();
        for board in [board.clone(), z_up(&board)] {
            let bounds = Bounds::of_points_robust(&board).unwrap();
            assert_eq!(floor_axis(&board, bounds), None);
        }
    }

    #[test]
    fn a_sequence_takes_the_floor_most_of_its_frames_show() {
        use UpAxis::{Y, Z};
        assert_eq!(
            sequence_floor_axis([Some(Y), None, Some(Y), Some(Z)]),
            Some(Y)
        );
        assert_eq!(sequence_floor_axis([None, Some(Z)]), Some(Z));
        assert_eq!(sequence_floor_axis([Some(Y), Some(Z)]), None);
        assert_eq!(sequence_floor_axis([None, None]), None);
    }

    #[test]
    fn empty_or_flat_bounds_do_not_panic() {
        assert!(Bounds::of_points(&[]).is_none());
        let c = detect_convention(
            Bounds {
                min: Vec3::ZERO,
                max: Vec3::ZERO,
            },
            None,
            Choice::Auto,
            Choice::Auto,
        );
        assert!(!c.plausible);
    }
}
