//! One scan file read by name: the PLY parse, with the file's name in every error and warning
//! (a path natively, a dropped file's name in the browser), and a sequence's shared convention.

use super::convention::{
    detect_convention, floor_axis, sequence_floor_axis, Bounds, Choice, Convention, Units, UpAxis,
};
use super::ply::{read_ply, PlyFile};
use std::fmt;

/// A scan read from a named source.
#[derive(Clone, Debug)]
pub struct Scan {
    /// Where it came from (a path or a dropped file's name).
    pub name: String,
    /// What the file held.
    pub ply: PlyFile,
}

impl Scan {
    /// The bounds of the scan's points in its own frame, or `None` for an empty scan.
    pub fn bounds(&self) -> Option<Bounds> {
        Bounds::of_points(&self.ply.mesh.positions)
    }

    /// The bounds without stray outliers ([`Bounds::of_points_robust`]): what conventions are
    /// detected from.
    pub fn robust_bounds(&self) -> Option<Bounds> {
        Bounds::of_points_robust(&self.ply.mesh.positions)
    }

    /// What the scan says about its convention: its robust bounds and the axis a floor lies
    /// across ([`floor_axis`]), or `None` for an empty scan.
    pub fn convention_cues(&self) -> Option<(Bounds, Option<UpAxis>)> {
        let bounds = self.robust_bounds()?;
        Some((bounds, floor_axis(&self.ply.mesh.positions, bounds)))
    }
}

/// A file that could not be used: its name and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScanError {
    /// The file's name or path.
    pub name: String,
    /// The reason, for people.
    pub reason: String,
}

impl fmt::Display for ScanError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.name, self.reason)
    }
}

impl std::error::Error for ScanError {}

/// Parses a PLY file's bytes; a malformed file or one without any usable point is an error
/// naming the file.
pub fn parse_scan(name: &str, bytes: &[u8]) -> Result<Scan, ScanError> {
    let error = |reason: String| ScanError {
        name: name.to_owned(),
        reason,
    };
    let ply = read_ply(bytes).map_err(|e| error(e.to_string()))?;
    if ply.mesh.positions.is_empty() {
        return Err(error("the file holds no usable points".to_owned()));
    }
    Ok(Scan {
        name: name.to_owned(),
        ply,
    })
}

/// Reads and parses a PLY file from disk (in the browser build there is no file system, and this
/// returns the platform's "unsupported" error naming the file).
pub fn read_scan(path: &std::path::Path) -> Result<Scan, ScanError> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| ScanError {
        name: name.clone(),
        reason: format!("cannot read the file: {e}"),
    })?;
    parse_scan(&name, &bytes)
}

/// The convention shared by a whole sequence: detected once from the union of its frames'
/// robust bounds and the floor most of them show (a person moving still has one height and one
/// up axis), or forced.
pub fn sequence_convention<'a>(
    frames: impl IntoIterator<Item = &'a Scan>,
    units: Choice<Units>,
    up: Choice<UpAxis>,
) -> Option<Convention> {
    let cues: Vec<_> = frames
        .into_iter()
        .filter_map(Scan::convention_cues)
        .collect();
    let bounds = cues.iter().map(|c| c.0).reduce(Bounds::union)?;
    let floor = sequence_floor_axis(cues.iter().map(|c| c.1));
    Some(detect_convention(bounds, floor, units, up))
}

#[cfg(test)]
mod tests {
    use super::*;

    const CUBE_MM: &str = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n500 1750 300\n";

    #[test]
    fn errors_name_the_file() {
        let err = parse_scan("scans/bad.ply", b"not a ply").unwrap_err();
        assert_eq!(err.name, "scans/bad.ply");
        assert!(err.to_string().starts_with("scans/bad.ply: "), "{err}");
        let empty = "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
        let err = parse_scan("empty.ply", empty.as_bytes()).unwrap_err();
        assert!(err.reason.contains("no usable points"), "{err}");
    }

    #[test]
    fn a_sequence_shares_one_convention() {
        let a = parse_scan("a.ply", CUBE_MM.as_bytes()).unwrap();
        let c = sequence_convention([&a, &a], Choice::Auto, Choice::Auto).unwrap();
        assert_eq!((c.units, c.up), (Units::Mm, UpAxis::Y));
        assert!(sequence_convention([], Choice::Auto, Choice::Auto).is_none());
    }
}
