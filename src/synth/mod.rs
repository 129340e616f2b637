//! The project's own BUFF (section 5.2): synthetic clothed scan sequences whose naked body is
//! known. A subject (shape-space body plus personal detail) wears an outfit (garments laid on
//! the body with thickness, wrinkles, folds and a skirt that bridges the legs), performs a motion
//! (BUFF's hips, shoulders mill, tilt twist left, A-T-U-squat) and is scanned by a ring of
//! virtual cameras (ray-cast visibility, noise, outliers, a partial floor, colours). The ground
//! truth is the posed body per frame, the rest body, the parameters and per-point labels.
//!
//! Plain computation with no file system and no threads (it runs in the browser as is): a
//! [`Generator`] makes [`SynthFrame`]s, [`files`] turns them into bytes, the caller writes them.
//! One file per concern: [`subject`], [`atlas`], [`garment`], [`outfit`], [`wrinkles`],
//! [`skirt`], [`motion`], [`refine`], [`scene`], [`scanner`], [`colour`], [`truth`], [`files`].
//!
//! Determinism: the same configuration and seed give the same bytes. Random numbers are
//! SplitMix and the generator's own sin/cos/exp/ln come from the pure-Rust `libm`, so they
//! agree across platforms; posing goes through the model's Rodrigues formula (std's sin/cos),
//! whose last bits may differ between platforms' maths libraries.

pub mod atlas;
pub mod colour;
pub mod files;
pub mod garment;
pub mod motion;
pub mod outfit;
pub mod refine;
pub mod rng;
pub mod scanner;
pub mod scene;
pub mod skirt;
pub mod subject;
pub mod truth;
pub mod wrinkles;

use crate::model::{BodyModel, Pose};
use glam::DVec3;
use motion::Motion;
use outfit::Outfit;
use rng::Rng;
use scanner::{
    camera_ring, floor_patch, scan_mesh, scan_points, PointLabel, ScanFrame, ScannerConfig, Stage,
};
use scene::Layout;
use subject::{Subject, SubjectSpec};
use thiserror::Error;
use truth::*;

/// Frame rate the cloth dynamics are computed at (BUFF's 60 fps).
pub const DYNAMICS_FPS: f64 = 60.0;

/// Why a sequence could not be generated.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SynthError {
    /// A subject, outfit or motion name the generator does not know.
    #[error("unknown {what} {name:?} (known: {known})")]
    UnknownName {
        /// `subject`, `outfit` or `motion`.
        what: &'static str,
        /// The name given.
        name: String,
        /// The names it knows.
        known: String,
    },
    /// A setting out of range.
    #[error("{0}")]
    Invalid(String),
}

/// What to generate.
#[derive(Clone, Debug, PartialEq)]
pub struct SynthConfig {
    /// Subject preset ([`subject::SUBJECTS`]) or `random`.
    pub subject: String,
    /// Outfit ([`outfit::OUTFITS`]).
    pub outfit: String,
    /// Motion ([`motion::MOTIONS`]).
    pub motion: String,
    /// Number of frames.
    pub frames: usize,
    /// Frame rate; `None` spreads the frames evenly over one performance of the motion.
    pub fps: Option<f64>,
    /// The scanner.
    pub scanner: ScannerConfig,
    /// Scan meshes (visible clothed surface triangles) instead of point clouds.
    pub mesh: bool,
    /// Seed of everything random.
    pub seed: u64,
}

impl Default for SynthConfig {
    fn default() -> Self {
        Self {
            subject: "male-average".into(),
            outfit: "shortlong".into(),
            motion: "hips".into(),
            frames: 10,
            fps: None,
            scanner: ScannerConfig::default(),
            mesh: false,
            seed: 0,
        }
    }
}

impl SynthConfig {
    /// The default subject in `outfit` performing `motion` over `frames` frames, each scanned
    /// with about `points` points (the default scanner otherwise).
    pub fn scanned(outfit: &str, motion: &str, frames: usize, points: usize) -> Self {
        Self {
            outfit: outfit.into(),
            motion: motion.into(),
            frames,
            scanner: ScannerConfig {
                points,
                ..ScannerConfig::default()
            },
            ..Self::default()
        }
    }
}

/// One generated frame (metres, model frame; the files are in millimetres).
#[derive(Clone, Debug)]
pub struct SynthFrame {
    /// Frame index.
    pub index: usize,
    /// File stem `<outfit>_<motion>.<index:06>`.
    pub stem: String,
    /// Time in the motion (seconds).
    pub time: f64,
    /// The true pose.
    pub pose: Pose,
    /// The scan.
    pub scan: ScanFrame,
    /// The posed ground-truth body (model topology).
    pub body: Vec<DVec3>,
    /// The posed joints.
    pub joints: Vec<DVec3>,
}

/// A sequence generator: subject, outfit, motion and scanner set up once, frames on demand.
pub struct Generator<'m> {
    model: &'m BodyModel,
    config: SynthConfig,
    subject: Subject,
    outfit: Outfit,
    motion: Motion,
    layout: Layout,
    cameras: Vec<DVec3>,
    floor: (Vec<DVec3>, Vec<[u32; 3]>),
    floor_y: f64,
}

impl<'m> Generator<'m> {
    /// Sets up a sequence; fails on unknown names or settings out of range.
    pub fn new(model: &'m BodyModel, config: SynthConfig) -> Result<Self, SynthError> {
        if config.frames == 0 || config.frames > 100_000 {
            return Err(SynthError::Invalid(format!(
                "frames must be 1 to 100000, got {}",
                config.frames
            )));
        }
        if !config.mesh && (config.scanner.points < 100 || config.scanner.points > 20_000_000) {
            return Err(SynthError::Invalid(format!(
                "points must be 100 to 20000000, got {}",
                config.scanner.points
            )));
        }
        if let Some(fps) = config.fps.filter(|f| !(f.is_finite() && *f > 0.0)) {
            return Err(SynthError::Invalid(format!(
                "fps must be positive, got {fps}"
            )));
        }
        if !(config.scanner.noise.is_finite() && config.scanner.noise >= 0.0) {
            return Err(SynthError::Invalid(
                "noise must be finite and non-negative".into(),
            ));
        }
        for joint in [
            "pelvis",
            "left_ankle",
            "right_ankle",
            "spine3",
            "left_shoulder",
        ] {
            if model.skeleton().index_of(joint).is_none() {
                return Err(SynthError::Invalid(format!(
                    "the body model has no joint {joint:?} (SMPL joint names are needed)"
                )));
            }
        }
        let motion = Motion::by_name(&config.motion)?;
        let spec = SubjectSpec::by_name(&config.subject, config.seed)?;
        let outfit = Outfit::by_name(&config.outfit, &spec, config.seed)?;
        let subject = Subject::new(model, spec)?;
        let layout = Layout::new(model, &subject, &outfit, config.seed);
        let mut generator = Self {
            model,
            config,
            subject,
            outfit,
            motion,
            layout,
            cameras: Vec::new(),
            floor: (Vec::new(), Vec::new()),
            floor_y: 0.0,
        };
        // The stage is set around the subject standing in the first frame.
        let scene = generator.scene(0);
        generator.floor_y = scene
            .positions
            .iter()
            .map(|p| p.y)
            .fold(f64::INFINITY, f64::min)
            - 0.0005;
        let lm = &generator.subject.landmarks;
        let feet = (lm.joint(model, "left_ankle") + lm.joint(model, "right_ankle")) * 0.5;
        let centre = DVec3::new(feet.x, 0.0, feet.z + 0.03);
        generator.cameras = camera_ring(centre, generator.floor_y);
        generator.floor = floor_patch(centre, generator.floor_y, generator.config.seed);
        Ok(generator)
    }

    /// Number of frames.
    pub fn frame_count(&self) -> usize {
        self.config.frames
    }

    /// The configuration.
    pub fn config(&self) -> &SynthConfig {
        &self.config
    }

    /// The subject.
    pub fn subject(&self) -> &Subject {
        &self.subject
    }

    /// The outfit.
    pub fn outfit(&self) -> &Outfit {
        &self.outfit
    }

    /// The motion.
    pub fn motion(&self) -> &Motion {
        &self.motion
    }

    /// The model.
    pub fn model(&self) -> &BodyModel {
        self.model
    }

    /// The sequence name `<outfit>_<motion>`.
    pub fn sequence_name(&self) -> String {
        format!("{}_{}", self.outfit.name, self.motion.name)
    }

    /// File stem of frame `k`.
    pub fn stem(&self, k: usize) -> String {
        format!("{}.{k:06}", self.sequence_name())
    }

    /// Time of frame `k` in the motion (seconds).
    pub fn time(&self, k: usize) -> f64 {
        match self.config.fps {
            Some(fps) => k as f64 / fps,
            None => k as f64 * self.motion.duration / self.config.frames as f64,
        }
    }

    /// The true pose of frame `k`.
    pub fn pose(&self, k: usize) -> Pose {
        self.motion
            .pose(self.model, &self.subject.joints, self.time(k))
    }

    fn scene(&self, k: usize) -> scene::Scene {
        let t = self.time(k);
        let dt = 1.0 / DYNAMICS_FPS;
        let pose = self.motion.pose(self.model, &self.subject.joints, t);
        let previous = self.motion.pose(self.model, &self.subject.joints, t - dt);
        self.layout.scene(
            self.model,
            &self.subject,
            &self.outfit,
            &pose,
            &previous,
            t,
            dt,
        )
    }

    /// Generates frame `k` (deterministic: the same `k` gives the same frame).
    pub fn frame(&self, k: usize) -> SynthFrame {
        let scene = self.scene(k);
        let stage = Stage {
            cameras: &self.cameras,
            floor: &self.floor,
            subject: &self.subject,
            outfit: &self.outfit,
        };
        let mut rng = Rng::new(self.config.seed, 1000 + k as u64);
        let scan = if self.config.mesh {
            scan_mesh(&scene, &stage, &self.config.scanner, &mut rng)
        } else {
            scan_points(&scene, &stage, &self.config.scanner, &mut rng)
        };
        SynthFrame {
            index: k,
            stem: self.stem(k),
            time: self.time(k),
            pose: self.pose(k),
            scan,
            body: scene.body,
            joints: scene.joints,
        }
    }

    /// Every frame's scan as a named PLY file (`<stem>.ply`, [`files::scan_ply`] with
    /// `comment`), in frame order: what a user would drop on the page.
    pub fn scan_files(&self, comment: &str) -> Vec<(String, Vec<u8>)> {
        (0..self.frame_count())
            .map(|k| {
                let frame = self.frame(k);
                (
                    format!("{}.ply", frame.stem),
                    files::scan_ply(&frame.scan, comment),
                )
            })
            .collect()
    }

    /// The rest-pose ground-truth body `T_GT` (metres).
    pub fn rest_body(&self) -> &[DVec3] {
        &self.subject.rest
    }

    /// The body's triangles (model topology).
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.model.data().triangles
    }

    /// The truth record of a generated frame.
    pub fn frame_truth(&self, frame: &SynthFrame) -> FrameTruth {
        let mm = |p: DVec3| (p * files::MM).to_array();
        let mut counts = [0usize; 4];
        for &l in &frame.scan.labels {
            counts[(l as usize).min(3)] += 1;
        }
        FrameTruth {
            index: frame.index,
            stem: frame.stem.clone(),
            time_s: frame.time,
            pose: frame.pose.to_flat(),
            translation: mm(frame.pose.translation),
            joints: frame.joints.iter().map(|&j| mm(j)).collect(),
            points: frame.scan.positions.len(),
            label_counts: counts,
        }
    }

    /// The whole truth file for the given frames' records.
    pub fn truth(&self, frames: Vec<FrameTruth>) -> Truth {
        let d = self.model.data();
        let spec = &self.subject.spec;
        let mm = |p: DVec3| (p * files::MM).to_array();
        let n = self.subject.detail.len().max(1) as f64;
        let rms = (self.subject.detail.iter().map(|d| d * d).sum::<f64>() / n).sqrt();
        let max = self
            .subject
            .detail
            .iter()
            .fold(0.0f64, |m, d| m.max(d.abs()));
        Truth {
            format: TRUTH_FORMAT.into(),
            version: TRUTH_VERSION,
            generator: format!("bodyfuse {} synth", env!("CARGO_PKG_VERSION")),
            units: "mm".into(),
            up: "y".into(),
            model: ModelTruth {
                name: d.name.clone(),
                version: d.version.clone(),
                rest_pose: d.rest_pose.clone(),
                vertices: self.model.n_vertices(),
                joints: self.model.n_joints(),
            },
            seed: self.config.seed,
            sequence: self.sequence_name(),
            subject: SubjectTruth {
                name: spec.name.clone(),
                sex: format!("{:?}", spec.sex).to_lowercase(),
                beta: spec.beta.clone(),
                displacements: spec
                    .bumps
                    .iter()
                    .map(|b| DisplacementTruth {
                        name: b.name.clone(),
                        region: b.region_name.to_string(),
                        centre: mm(b.centre),
                        radius: b.radius * files::MM,
                        amplitude: b.amplitude * files::MM,
                    })
                    .collect(),
                displacement_rms_mm: rms * files::MM,
                displacement_max_mm: max * files::MM,
                skin_srgb: colour::to_srgb8(spec.skin_tone),
            },
            outfit: OutfitTruth {
                name: self.outfit.name.into(),
                garments: self
                    .outfit
                    .garments
                    .iter()
                    .enumerate()
                    .map(|(g, garment)| GarmentTruth {
                        id: g as u8 + 1,
                        name: garment.name.into(),
                        colours_srgb: garment
                            .pattern
                            .palette()
                            .into_iter()
                            .map(colour::to_srgb8)
                            .collect(),
                    })
                    .collect(),
            },
            motion: MotionTruth {
                name: self.motion.name.into(),
                duration_s: self.motion.duration,
            },
            scanner: ScannerTruth {
                mode: if self.config.mesh { "mesh" } else { "points" }.into(),
                points: self.config.scanner.points,
                noise_mm: self.config.scanner.noise * files::MM,
                outlier_fraction: if self.config.mesh {
                    0.0
                } else {
                    self.config.scanner.outliers
                },
                floor_y: self.floor_y * files::MM,
                cameras: self.cameras.iter().map(|&c| mm(c)).collect(),
            },
            files: FilesTruth {
                body_rest: "gt/body_tpose.ply".into(),
                body_posed: "gt/<stem>.body.ply".into(),
                labels: "gt/<stem>.labels.bin".into(),
                label_codes: ["skin", "cloth", "floor", "outlier"]
                    .map(String::from)
                    .to_vec(),
            },
            frames,
        }
    }
}

/// The label code of a [`PointLabel`] (for tests and tools).
pub fn label_code(label: PointLabel) -> u8 {
    label as u8
}

/// The fitting's skin/cloth labels of ground-truth label codes ([`ScanFrame::labels`]): skin
/// points are skin, every other point is cloth (the floor and outliers included).
pub fn fit_labels(codes: &[u8]) -> Vec<crate::fit::PointLabel> {
    codes
        .iter()
        .map(|&code| {
            if code == PointLabel::Skin as u8 {
                crate::fit::PointLabel::Skin
            } else {
                crate::fit::PointLabel::Cloth
            }
        })
        .collect()
}
