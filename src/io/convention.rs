//! Length units and up axis of a scan: detected from the extent of a standing person, or forced.
//!
//! bodyfuse works internally in metres with +Y up (DESIGN.md). Scanners write millimetres
//! (BUFF), centimetres, decimetres (MakeHuman) or metres, with +Y or +Z up. A standing person is
//! 1-2.1 m tall, so the extent along the up axis tells the unit; the up axis is the longer of the
//! Y and Z extents (X is left out: arm span can match height in a T-pose, depth never does).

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

    /// One line for people: e.g. `mm (detected), up +z (forced), height 1.74 m`.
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
        format!(
            "{} ({}), up +{} ({}), height {:.2} m{}",
            self.units,
            how(self.units_decided),
            self.up,
            how(self.up_decided),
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

/// Decides the units and up axis of a scan or sequence from its bounds (section "Conventions" of
/// DESIGN.md): up is the longer of the Y and Z extents; the unit is the one that makes that
/// extent closest (in ratio) to a typical standing height, among those giving a plausible height.
pub fn detect_convention(bounds: Bounds, units: Choice<Units>, up: Choice<UpAxis>) -> Convention {
    let extent = bounds.extent();
    let (up, up_decided) = match up {
        Choice::Forced(axis) => (axis, Decided::Forced),
        Choice::Auto if extent.z > extent.y => (UpAxis::Z, Decided::Detected),
        Choice::Auto => (UpAxis::Y, Decided::Detected),
    };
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
            Choice::Auto,
            Choice::Auto,
        );
        assert_eq!(c.up, UpAxis::Z);
        assert_eq!(c.units, Units::Mm);
        let c = detect_convention(
            person(1700.0, 1750.0, 300.0, false),
            Choice::Auto,
            Choice::Auto,
        );
        assert_eq!(c.up, UpAxis::Y);
    }

    #[test]
    fn forced_choices_win_and_are_reported() {
        let c = detect_convention(
            person(1700.0, 500.0, 300.0, false),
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
        let c = detect_convention(robust, Choice::Auto, Choice::Auto);
        assert_eq!((c.units, c.up), (Units::Mm, UpAxis::Y));
        let few = [Vec3::ZERO, Vec3::ONE];
        assert_eq!(Bounds::of_points_robust(&few), Bounds::of_points(&few));
    }

    #[test]
    fn empty_or_flat_bounds_do_not_panic() {
        assert!(Bounds::of_points(&[]).is_none());
        let c = detect_convention(
            Bounds {
                min: Vec3::ZERO,
                max: Vec3::ZERO,
            },
            Choice::Auto,
            Choice::Auto,
        );
        assert!(!c.plausible);
    }
}
