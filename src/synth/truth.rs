//! The ground truth of a synthetic sequence (`gt/truth.json`): the subject (shape coefficients
//! and personal detail), the outfit, the motion, the scanner, and per frame the true pose,
//! translation and joints. Every length is in millimetres in the files' frame (+Y up), poses
//! are the model's axis-angle parameters in radians.

use serde::{Deserialize, Serialize};

/// `format` value of a truth file.
pub const TRUTH_FORMAT: &str = "bodyfuse-synth-truth";
/// Version of the truth file layout.
pub const TRUTH_VERSION: u32 = 1;

/// The whole truth file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Truth {
    /// Always [`TRUTH_FORMAT`].
    pub format: String,
    /// Layout version ([`TRUTH_VERSION`]).
    pub version: u32,
    /// The program that wrote it.
    pub generator: String,
    /// Length unit of every file and every length here (`mm`).
    pub units: String,
    /// Up axis (`y`).
    pub up: String,
    /// The body model the ground truth was posed with.
    pub model: ModelTruth,
    /// The seed.
    pub seed: u64,
    /// The sequence name `<outfit>_<motion>` (file stems are `<sequence>.<frame:06>`).
    pub sequence: String,
    /// The subject.
    pub subject: SubjectTruth,
    /// The outfit.
    pub outfit: OutfitTruth,
    /// The motion.
    pub motion: MotionTruth,
    /// The scanner.
    pub scanner: ScannerTruth,
    /// Where the other ground-truth files are.
    pub files: FilesTruth,
    /// Per frame, in order.
    pub frames: Vec<FrameTruth>,
}

/// Which model posed the ground truth.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelTruth {
    /// Model name (`bodyfuse-default`).
    pub name: String,
    /// Model version.
    pub version: String,
    /// Its rest pose (`A-pose`): the pose that `theta = 0` means and `gt/body_tpose.ply` is in.
    pub rest_pose: String,
    /// Vertex and joint counts.
    pub vertices: usize,
    /// Number of joints.
    pub joints: usize,
}

/// The subject.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SubjectTruth {
    /// Preset name or `random-<seed>`.
    pub name: String,
    /// `male` or `female`.
    pub sex: String,
    /// Shape coefficients `beta` of the shape-space part.
    pub beta: Vec<f64>,
    /// Personal detail added along the rest normals of `M(beta, 0)`.
    pub displacements: Vec<DisplacementTruth>,
    /// RMS and largest displacement over the vertices (mm): what the shape space cannot explain.
    pub displacement_rms_mm: f64,
    /// Largest displacement (mm).
    pub displacement_max_mm: f64,
    /// Skin colour (sRGB, unlit).
    pub skin_srgb: [u8; 3],
}

/// One Gaussian displacement.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DisplacementTruth {
    /// What it models.
    pub name: String,
    /// Body region it acts on.
    pub region: String,
    /// Centre on the rest body (mm).
    pub centre: [f64; 3],
    /// Gaussian radius (mm).
    pub radius: f64,
    /// Height along the outward normal (mm).
    pub amplitude: f64,
}

/// The outfit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OutfitTruth {
    /// Outfit name.
    pub name: String,
    /// Garments; a point's garment id `g` (1-based) is `garments[g - 1]`.
    pub garments: Vec<GarmentTruth>,
}

/// One garment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GarmentTruth {
    /// Garment id in the label files (1-based).
    pub id: u8,
    /// Name.
    pub name: String,
    /// Its unlit colours (sRGB).
    pub colours_srgb: Vec<[u8; 3]>,
}

/// The motion.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MotionTruth {
    /// Motion name.
    pub name: String,
    /// Length of one performance (seconds).
    pub duration_s: f64,
}

/// The scanner.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScannerTruth {
    /// `points` or `mesh`.
    pub mode: String,
    /// Points requested per frame (points mode).
    pub points: usize,
    /// Depth noise standard deviation (mm).
    pub noise_mm: f64,
    /// Fraction of outliers (points mode).
    pub outlier_fraction: f64,
    /// Floor height (mm).
    pub floor_y: f64,
    /// Camera centres (mm).
    pub cameras: Vec<[f64; 3]>,
}

/// Paths of the ground-truth files, relative to the sequence folder.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FilesTruth {
    /// The rest-pose body `T_GT` (`gt/body_tpose.ply`).
    pub body_rest: String,
    /// Pattern of the posed body per frame (`gt/<stem>.body.ply`).
    pub body_posed: String,
    /// Pattern of the per-point labels (`gt/<stem>.labels.bin`).
    pub labels: String,
    /// Label codes: skin, cloth, floor, outlier.
    pub label_codes: Vec<String>,
}

/// One frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrameTruth {
    /// Frame index.
    pub index: usize,
    /// File stem (`<outfit>_<motion>.<index:06>`).
    pub stem: String,
    /// Time in the motion (seconds).
    pub time_s: f64,
    /// Pose: one axis-angle per joint (radians, 3 J values), relative to the rest pose.
    pub pose: Vec<f64>,
    /// Root translation (mm).
    pub translation: [f64; 3],
    /// Posed joint positions (mm).
    pub joints: Vec<[f64; 3]>,
    /// Points (or mesh vertices) in the scan.
    pub points: usize,
    /// Points per label: skin, cloth, floor, outlier.
    pub label_counts: [usize; 4],
}

impl Truth {
    /// Parses a truth file, checking its format and version.
    pub fn from_json(text: &str) -> Result<Self, String> {
        let truth: Truth =
            serde_json::from_str(text).map_err(|e| format!("not a truth file: {e}"))?;
        if truth.format != TRUTH_FORMAT {
            return Err(format!(
                "format is {:?}, expected {TRUTH_FORMAT:?}",
                truth.format
            ));
        }
        if truth.version != TRUTH_VERSION {
            return Err(format!(
                "version {} (this build reads {TRUTH_VERSION})",
                truth.version
            ));
        }
        Ok(truth)
    }
}
