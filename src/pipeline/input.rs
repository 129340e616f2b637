//! The input stage: a sequence of named scans (files dropped on the page or named on the command
//! line) in natural order, the `--frames` selection, bad files set aside by name, and every
//! frame brought once into the internal frame (metres, +Y up) with the sequence's convention
//! (detected from the whole sequence's extent, or forced), its floor points dropped
//! ([`crate::fit::floor_plane`]).

use super::error::PipelineError;
use super::frames::FrameSelection;
use crate::fit::{detect_floor, FloorOptions, FloorPlane};
use crate::io::convention::{Choice, Convention, Units, UpAxis};
use crate::io::scan::{parse_scan, sequence_convention, Scan, ScanError};
use crate::io::sequence::{frame_stem, sort_frames};
use glam::{DVec3, Vec3};
use std::collections::HashMap;

/// A parsed input file and its position among all the sequence's files (natural order).
#[derive(Clone, Debug)]
pub struct SequenceFile {
    /// Position in the whole sequence (before selection; bad files count).
    pub index: usize,
    /// The parsed file.
    pub scan: Scan,
}

/// A file that could not be used, with its position in the sequence.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RejectedFile {
    /// Position in the whole sequence.
    pub index: usize,
    /// The file's name and the reason.
    pub error: ScanError,
}

/// The selected frames of a sequence, parsed, and the files that could not be read.
#[derive(Clone, Debug, Default)]
pub struct ScanSequence {
    /// Usable files in sequence order.
    pub files: Vec<SequenceFile>,
    /// Selected files that could not be read or parsed.
    pub rejected: Vec<RejectedFile>,
    /// Number of files in the whole sequence (before selection).
    pub total: usize,
    /// The selection that was applied.
    pub selection: FrameSelection,
}

impl ScanSequence {
    /// From named file contents in any order (e.g. a browser drop): naturally sorted by name,
    /// the selection applied, the selected files parsed; unreadable ones land in `rejected`.
    pub fn from_bytes<B: AsRef<[u8]>>(
        mut files: Vec<(String, B)>,
        selection: FrameSelection,
    ) -> ScanSequence {
        sort_frames(&mut files, |(name, _)| name);
        let total = files.len();
        let results = selection
            .indices(total)
            .into_iter()
            .map(|i| (i, parse_scan(&files[i].0, files[i].1.as_ref())))
            .collect();
        ScanSequence::from_results(total, selection, results)
    }

    /// From files already selected and parsed (the command line reads only the selected files of
    /// its naturally sorted list): `(position in the sequence, parse result)`.
    pub fn from_results(
        total: usize,
        selection: FrameSelection,
        results: Vec<(usize, Result<Scan, ScanError>)>,
    ) -> ScanSequence {
        let mut out = ScanSequence {
            total,
            selection,
            ..ScanSequence::default()
        };
        for (index, r) in results {
            match r {
                Ok(scan) => out.files.push(SequenceFile { index, scan }),
                Err(error) => out.rejected.push(RejectedFile { index, error }),
            }
        }
        out
    }
}

/// One frame in the internal frame, ready for the stages.
#[derive(Clone, Debug)]
pub struct InputFrame {
    /// Position in the whole sequence.
    pub index: usize,
    /// The file's name or path.
    pub name: String,
    /// The stem that names its outputs (`frames/<stem>.body.ply`), unique in the sequence.
    pub stem: String,
    /// Points in metres, +Y up (the scan's vertex order as read).
    pub points: Vec<DVec3>,
    /// sRGB(A) colours, one per point, when the file has them.
    pub colours: Option<Vec<[u8; 4]>>,
    /// The floor found under the scan, whose points (`FloorPlane::points`) were dropped.
    pub floor: Option<FloorPlane>,
    /// That floor's height under the feet (`FloorPlane::ground_under`; see `FitScan::ground`).
    pub ground: Option<f64>,
}

/// The input stage's result.
#[derive(Clone, Debug)]
pub struct PreparedInput {
    /// The sequence's units and up axis, and how they were decided.
    pub convention: Convention,
    /// Usable frames in order.
    pub frames: Vec<InputFrame>,
    /// Files that could not be read.
    pub rejected: Vec<RejectedFile>,
    /// What the reader dropped or renamed, naming the file.
    pub warnings: Vec<String>,
}

/// A point of a file in the internal frame (metres, +Y up), in `f64`.
pub fn to_internal(convention: &Convention, p: Vec3) -> DVec3 {
    convention.up.to_y_up(p).as_dvec3() * convention.scale_to_metres()
}

/// A point of the internal frame back in the file's frame and units.
pub fn to_file(convention: &Convention, p: DVec3) -> Vec3 {
    let q = p / convention.scale_to_metres();
    match convention.up {
        UpAxis::Y => q.as_vec3(),
        UpAxis::Z => DVec3::new(q.x, -q.z, q.y).as_vec3(),
    }
}

/// Decides the convention once for the whole sequence, converts every frame and drops the points
/// on each frame's floor (when `floor` is given and one is found).
pub fn prepare_input(
    sequence: ScanSequence,
    units: Choice<Units>,
    up: Choice<UpAxis>,
    floor: Option<&FloorOptions>,
) -> Result<PreparedInput, PipelineError> {
    let mut warnings = Vec::new();
    if sequence.files.is_empty() {
        let why = if sequence.rejected.is_empty() {
            "no input frames (check the --frames selection)".to_string()
        } else {
            let names: Vec<String> = sequence
                .rejected
                .iter()
                .map(|r| r.error.to_string())
                .collect();
            format!("no readable frame: {}", names.join("; "))
        };
        return Err(PipelineError::NothingFitted(why));
    }
    let convention = sequence_convention(sequence.files.iter().map(|f| &f.scan), units, up)
        .ok_or_else(|| PipelineError::Convention("the sequence has no points".into()))?;
    if !convention.plausible {
        return Err(PipelineError::Convention(format!(
            "the sequence does not look like a standing person: {} (force --units and --up)",
            convention.describe()
        )));
    }
    let mut seen: HashMap<String, usize> = HashMap::new();
    let mut frames = Vec::with_capacity(sequence.files.len());
    for file in sequence.files {
        let SequenceFile { index, scan } = file;
        for w in &scan.ply.warnings {
            warnings.push(format!("{}: {w}", scan.name));
        }
        let base = frame_stem(&scan.name).to_string();
        let count = seen.entry(base.clone()).or_insert(0);
        *count += 1;
        let stem = if *count == 1 {
            base
        } else {
            let s = format!("{base}.{index}");
            warnings.push(format!(
                "{}: another input has the stem {base:?}; its outputs are named {s:?}",
                scan.name
            ));
            s
        };
        let mesh = scan.ply.mesh;
        let mut points: Vec<DVec3> = mesh
            .positions
            .iter()
            .map(|&p| to_internal(&convention, p))
            .collect();
        let mut colours = mesh.colors;
        let plane = floor.and_then(|o| detect_floor(&points, o));
        if let Some(plane) = &plane {
            let keep: Vec<bool> = points.iter().map(|p| !plane.is_floor(*p)).collect();
            retain_marked(&mut points, &keep);
            if let Some(c) = colours.as_mut() {
                retain_marked(c, &keep);
            }
        }
        let ground = plane.as_ref().map(|p| p.ground_under(&points));
        frames.push(InputFrame {
            index,
            name: scan.name,
            stem,
            points,
            colours,
            ground,
            floor: plane,
        });
    }
    Ok(PreparedInput {
        convention,
        frames,
        rejected: sequence.rejected,
        warnings,
    })
}

/// Keeps the items of `items` whose `keep` entry is true, in order.
fn retain_marked<T>(items: &mut Vec<T>, keep: &[bool]) {
    let mut marks = keep.iter();
    items.retain(|_| *marks.next().unwrap_or(&true));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::convention::{Decided, Units};

    #[test]
    fn file_frame_round_trips() {
        for up in [UpAxis::Y, UpAxis::Z] {
            let c = Convention {
                units: Units::Cm,
                units_decided: Decided::Forced,
                up,
                up_decided: Decided::Forced,
                up_from_floor: false,
                height_m: 1.7,
                plausible: true,
            };
            let p = Vec3::new(12.5, -30.25, 170.0);
            let q = to_internal(&c, p);
            assert!((to_file(&c, q) - p).length() < 1e-4);
            if up == UpAxis::Z {
                assert!((q.y - 1.7).abs() < 1e-6, "{q}");
            }
        }
    }

    #[test]
    fn bad_files_are_set_aside_by_name() {
        let good = b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n400 1750 200\n";
        let files = vec![
            ("b2.ply".to_string(), good.to_vec()),
            ("b10.ply".to_string(), b"junk".to_vec()),
            ("b1.ply".to_string(), good.to_vec()),
        ];
        let seq = ScanSequence::from_bytes(files, FrameSelection::ALL);
        assert_eq!(seq.total, 3);
        let idx: Vec<usize> = seq.files.iter().map(|f| f.index).collect();
        assert_eq!(idx, [0, 1]);
        assert_eq!(seq.rejected[0].index, 2);
        assert_eq!(seq.rejected[0].error.name, "b10.ply");
        let input = prepare_input(seq, Choice::Auto, Choice::Auto, None).unwrap();
        assert_eq!(input.convention.units, Units::Mm);
        assert_eq!(input.frames[1].stem, "b2");
        assert!((input.frames[0].points[1].y - 1.75).abs() < 1e-6);
    }

    #[test]
    fn nothing_readable_is_an_error_naming_the_files() {
        let seq = ScanSequence::from_bytes(
            vec![("x.ply".to_string(), b"nope".to_vec())],
            FrameSelection::ALL,
        );
        let e = prepare_input(seq, Choice::Auto, Choice::Auto, None).unwrap_err();
        assert!(e.to_string().contains("x.ply"), "{e}");
    }
}
