//! The tiny sequence both targets fit (natively in `tests/pipeline_cross_target.rs`, as
//! WebAssembly through the web bindings in `tests/web_worker.rs`), a summary of a result that
//! both compare with the committed native reference (`tests/data/tiny_fit_reference.json`),
//! and the comparison.
//!
//! The summary holds T_Fu's beta, every 37th vertex of T_Fu and of each frame's posed detailed
//! body (and the sums of all their coordinates and squares, so a difference anywhere shows),
//! and each frame's pose. Regenerate the reference natively after a deliberate pipeline change:
//! `BODYFUSE_BLESS=1 cargo test --test pipeline_cross_target`.
#![allow(dead_code)]

use bodyfuse::pipeline::{Budget, FrameStatus, PipelineOptions, SequenceResult};
use bodyfuse::synth::scanner::ScannerConfig;
use bodyfuse::synth::{Generator, SynthConfig};
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Frames of the sequence.
pub const FRAMES: usize = 2;
/// Points per scan.
pub const POINTS: usize = 2500;
/// The synthetic sequence's seed: with [`FRAMES`] and [`POINTS`] the page's demo sequence at
/// `?demo=2x2500` (`demoSequence(2, 2500, 0)`) is this input, so browser timings compare.
pub const SEED: u64 = 0;
/// Vertices between two sampled vertices of a summary.
pub const STRIDE: usize = 37;
/// Largest difference allowed between targets, in metres for vertices and radians or metres for
/// pose parameters: 1 micrometre, a thousandth of the method's millimetre accuracy.
pub const TOLERANCE: f64 = 1e-6;
/// The options the web bindings get for this case (a preview budget, colours used).
pub const WEB_OPTIONS: &str = r#"{"effort":"preview"}"#;
/// Where the native reference lives, from the crate root.
pub const REFERENCE_PATH: &str = "tests/data/tiny_fit_reference.json";

/// The scan files (`<outfit>_<motion>.<k>.ply`, millimetres, +Y up, coloured) of the sequence.
pub fn files() -> Vec<(String, Vec<u8>)> {
    let model = bodyfuse::model::default_model::default_model();
    let config = SynthConfig {
        frames: FRAMES,
        scanner: ScannerConfig {
            points: POINTS,
            ..ScannerConfig::default()
        },
        seed: SEED,
        ..SynthConfig::default()
    };
    Generator::new(model, config)
        .expect("a valid synthetic sequence")
        .scan_files("tiny cross-target sequence")
}

/// The pipeline options of [`WEB_OPTIONS`], built natively: the defaults with the preview budget.
pub fn options() -> PipelineOptions {
    let mut o = PipelineOptions::default();
    Budget::PREVIEW.apply(&mut o);
    o
}

/// The compared numbers of one frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrameSummary {
    /// The frame's stem.
    pub stem: String,
    /// `fitted`, `tracking-failed` or `skipped`.
    pub status: String,
    /// theta_k: axis-angle per joint, flattened.
    pub pose: Vec<f64>,
    /// The translation.
    pub translation: [f64; 3],
    /// Every [`STRIDE`]th vertex of the posed detailed body (metres, +Y up).
    pub body_sample: Vec<[f64; 3]>,
    /// Sums of x, y, z and of squared coordinates over every vertex of the body.
    pub body_moments: [f64; 4],
}

/// The compared numbers of a fitted sequence.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Vertices of T_Fu.
    pub vertices: usize,
    /// T_Fu's beta.
    pub fusion_beta: Vec<f64>,
    /// Every [`STRIDE`]th vertex of T_Fu.
    pub fusion_sample: Vec<[f64; 3]>,
    /// Sums of x, y, z and of squared coordinates over every vertex of T_Fu.
    pub fusion_moments: [f64; 4],
    /// Per input frame.
    pub frames: Vec<FrameSummary>,
}

fn sample(v: &[DVec3]) -> Vec<[f64; 3]> {
    v.iter().step_by(STRIDE).map(|p| p.to_array()).collect()
}

fn moments(v: &[DVec3]) -> [f64; 4] {
    let s: DVec3 = v.iter().copied().sum();
    let q: f64 = v.iter().map(|p| p.length_squared()).sum();
    [s.x, s.y, s.z, q]
}

impl Summary {
    /// The summary of `result`.
    pub fn of(result: &SequenceResult) -> Summary {
        let t_fu = &result.fusion_shape.template;
        let frames = result
            .frames
            .iter()
            .map(|f| {
                let status = match f.status {
                    FrameStatus::Fitted => "fitted",
                    FrameStatus::TrackingFailed(_) => "tracking-failed",
                    FrameStatus::Skipped(_) => "skipped",
                };
                let (pose, translation) = f.tracking.as_ref().map_or((Vec::new(), [0.0; 3]), |t| {
                    let p = &t.state.pose;
                    (
                        p.rotations.iter().flat_map(|r| r.to_array()).collect(),
                        p.translation.to_array(),
                    )
                });
                let body = f.body().unwrap_or(&[]);
                FrameSummary {
                    stem: f.stem.clone(),
                    status: status.into(),
                    pose,
                    translation,
                    body_sample: sample(body),
                    body_moments: moments(body),
                }
            })
            .collect();
        Summary {
            vertices: t_fu.len(),
            fusion_beta: result.fusion_shape.beta.clone(),
            fusion_sample: sample(t_fu),
            fusion_moments: moments(t_fu),
            frames,
        }
    }

    /// Parses a summary written by [`Summary::to_json`].
    pub fn from_json(text: &str) -> Summary {
        serde_json::from_str(text).expect("a tiny-fit summary")
    }

    /// Compact JSON (one line).
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("serialisable") + "\n"
    }

    /// The largest difference to `other` over every compared number, and what it was; sums of
    /// a body's 13k coordinates are compared after dividing by the vertex count (a mean).
    /// Panics with the first structural mismatch (frame count, statuses, lengths).
    pub fn max_difference(&self, other: &Summary) -> (f64, String) {
        let mut worst = (0.0f64, String::from("every number equal"));
        let mut note = |what: String, a: &[f64], b: &[f64]| {
            assert_eq!(a.len(), b.len(), "{what}: lengths differ");
            for (i, (x, y)) in a.iter().zip(b).enumerate() {
                let d = (x - y).abs();
                if !(d <= worst.0) {
                    worst = (d, format!("{what}[{i}]: {x} vs {y}"));
                }
            }
        };
        let flat = |v: &[[f64; 3]]| v.iter().flatten().copied().collect::<Vec<_>>();
        let n = self.vertices.max(1) as f64;
        let mean = |m: &[f64; 4]| m.map(|x| x / n);
        assert_eq!(self.vertices, other.vertices, "vertex counts differ");
        note("fusion beta".into(), &self.fusion_beta, &other.fusion_beta);
        note(
            "fusion vertex".into(),
            &flat(&self.fusion_sample),
            &flat(&other.fusion_sample),
        );
        note(
            "fusion moments / n".into(),
            &mean(&self.fusion_moments),
            &mean(&other.fusion_moments),
        );
        assert_eq!(self.frames.len(), other.frames.len(), "frame counts differ");
        for (a, b) in self.frames.iter().zip(&other.frames) {
            assert_eq!((&a.stem, &a.status), (&b.stem, &b.status), "frames differ");
            let s = &a.stem;
            note(format!("{s} pose"), &a.pose, &b.pose);
            note(format!("{s} translation"), &a.translation, &b.translation);
            note(
                format!("{s} body vertex"),
                &flat(&a.body_sample),
                &flat(&b.body_sample),
            );
            note(
                format!("{s} body moments / n"),
                &mean(&a.body_moments),
                &mean(&b.body_moments),
            );
        }
        worst
    }
}
