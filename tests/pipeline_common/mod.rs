//! Shared by the pipeline tests and the accuracy benchmark: synthetic sequences (scan files as
//! bytes, ground truth in memory) and the paper's metric (section 6.2) on a pipeline result.
#![allow(dead_code)]

use bodyfuse::eval::registration_error;
use bodyfuse::fit::{fit_single_frame, FitScan, NoProgress, SingleFrameOptions};
use bodyfuse::geometry::TriMesh;
use bodyfuse::model::{BodyModel, PosedBody};
use bodyfuse::pipeline::parallel::for_each_frame;
use bodyfuse::pipeline::{
    prepare_input, FrameSelection, NoPipelineProgress, ProvidedLabels, ScanSequence, SequenceResult,
};
use bodyfuse::synth::files::scan_ply;
use bodyfuse::synth::{fit_labels, Generator, SynthConfig};
use glam::DVec3;

/// One synthetic frame: its scan file and what is true about it (metres, model frame).
pub struct TruthFrame {
    /// `<outfit>_<motion>.<k:06>`.
    pub stem: String,
    /// The scan as a BUFF-like PLY file (mm, +Y up).
    pub ply: Vec<u8>,
    /// The posed ground-truth body.
    pub body: Vec<DVec3>,
    /// Skin (0), cloth (1), floor (2), outlier (3) per point.
    pub labels: Vec<u8>,
    /// The true pose.
    pub pose: bodyfuse::model::Pose,
    /// The posed joints.
    pub joints: Vec<DVec3>,
}

/// A synthetic sequence.
pub struct Synthetic {
    /// Frames in order.
    pub frames: Vec<TruthFrame>,
    /// `T_GT` in the rest pose.
    pub rest: Vec<DVec3>,
    /// The subject's shape-space coefficients (`T_GT` adds personal detail to `M(beta, 0)`).
    pub beta: Vec<f64>,
}

/// Generates `frames` frames of `outfit` x `motion` with `points` points each.
pub fn synthetic(
    model: &BodyModel,
    outfit: &str,
    motion: &str,
    frames: usize,
    points: usize,
    seed: u64,
) -> Synthetic {
    let config = SynthConfig {
        seed,
        ..SynthConfig::scanned(outfit, motion, frames, points)
    };
    synthetic_frames(model, config, 0..frames)
}

/// The frames `picked` (by index, in that order) of the sequence `config` describes.
pub fn synthetic_frames(
    model: &BodyModel,
    config: SynthConfig,
    picked: impl IntoIterator<Item = usize>,
) -> Synthetic {
    let generator = Generator::new(model, config).expect("valid synthetic sequence");
    let frames = picked
        .into_iter()
        .map(|k| {
            let f = generator.frame(k);
            TruthFrame {
                ply: scan_ply(&f.scan, "synthetic test scan"),
                stem: f.stem,
                body: f.body,
                labels: f.scan.labels,
                pose: f.pose,
                joints: f.joints,
            }
        })
        .collect();
    Synthetic {
        frames,
        rest: generator.rest_body().to_vec(),
        beta: generator.subject().spec.beta.clone(),
    }
}

impl Synthetic {
    /// The scan files as named bytes.
    pub fn files(&self) -> Vec<(String, Vec<u8>)> {
        self.frames
            .iter()
            .map(|f| (format!("{}.ply", f.stem), f.ply.clone()))
            .collect()
    }

    /// The whole sequence, parsed.
    pub fn sequence(&self) -> ScanSequence {
        ScanSequence::from_bytes(self.files(), FrameSelection::ALL)
    }

    /// The ground-truth skin/cloth labels (floor and outliers count as cloth), keyed by frame.
    pub fn labels(&self) -> ProvidedLabels {
        ProvidedLabels {
            frames: self
                .frames
                .iter()
                .enumerate()
                .map(|(k, f)| (k, fit_labels(&f.labels)))
                .collect(),
            mode: "ground-truth labels".into(),
        }
    }

    /// The frame whose stem is `stem`.
    pub fn frame(&self, stem: &str) -> Option<&TruthFrame> {
        self.frames.iter().find(|f| f.stem == stem)
    }
}

/// The paper's registration error (section 6.2): RMS over the ground-truth vertices of the
/// distance to the result's surface, in mm (both in metres, the model's topology).
pub fn error_mm(model: &BodyModel, result: &[DVec3], gt: &[DVec3]) -> f64 {
    let mm = |v: &[DVec3]| v.iter().map(|p| *p * 1000.0).collect::<Vec<_>>();
    let mesh = TriMesh::new(mm(result), model.data().triangles.clone()).expect("result mesh");
    registration_error(&mm(gt), &mesh, "result")
        .expect("a surface")
        .1
        .rms
}

/// Errors of a pipeline result: mean over fitted frames of the detailed bodies' error, and the
/// fusion shape's error in the canonical pose.
pub struct Scores {
    /// Mean per-frame RMS of the detailed bodies (mm).
    pub detailed_mm: f64,
    /// The fusion shape against `T_GT`, both in the canonical pose (mm).
    pub fusion_mm: f64,
    /// Per frame (stem, RMS mm).
    pub frames: Vec<(String, f64)>,
}

/// Scores `result` against `truth`.
pub fn score(model: &BodyModel, result: &SequenceResult, truth: &Synthetic) -> Scores {
    let frames: Vec<(String, f64)> = result
        .fitted()
        .map(|f| {
            let gt = truth.frame(&f.stem).expect("a ground-truth frame");
            (
                f.stem.clone(),
                error_mm(model, f.body().expect("fitted"), &gt.body),
            )
        })
        .collect();
    let detailed_mm = frames.iter().map(|f| f.1).sum::<f64>() / frames.len().max(1) as f64;
    Scores {
        detailed_mm,
        fusion_mm: error_mm(model, &result.fusion_shape.template, &truth.rest),
        frames,
    }
}

/// Mean over fitted frames of the error of the model-only bodies (beta, theta, translation: the
/// baseline of earlier methods), in mm.
pub fn model_only_mm(model: &BodyModel, result: &SequenceResult, truth: &Synthetic) -> f64 {
    let errors: Vec<f64> = result
        .fitted()
        .filter_map(|f| {
            let state = &f.model_only.as_ref()?.state;
            let gt = truth.frame(&f.stem)?;
            let body = bodyfuse::model::PosedBody::new(
                model,
                bodyfuse::model::Template::Model,
                &state.beta,
                &state.pose,
            );
            Some(error_mm(model, &body.vertices, &gt.body))
        })
        .collect();
    errors.iter().sum::<f64>() / errors.len().max(1) as f64
}

/// Mean over fitted frames of the error of the fusion shape posed with each frame's tracked
/// pose (Table 1's "fusion mesh": the one shape of the sequence, in every frame), in mm.
pub fn fusion_posed_mm(model: &BodyModel, result: &SequenceResult, truth: &Synthetic) -> f64 {
    let fusion = &result.fusion_shape;
    let errors: Vec<f64> = result
        .fitted()
        .filter_map(|f| {
            let t = f.tracking.as_ref()?;
            let gt = truth.frame(&f.stem)?;
            let body = bodyfuse::model::PosedBody::new(
                model,
                bodyfuse::model::Template::FreeForm(&fusion.template),
                &fusion.beta,
                &t.state.pose,
            );
            Some(error_mm(model, &body.vertices, &gt.body))
        })
        .collect();
    errors.iter().sum::<f64>() / errors.len().max(1) as f64
}

/// Per frame: the error of a single-frame fit (section 4.1, the true labels, `options`) and of
/// its model-only stage, the baseline of earlier methods (shape and pose parameters only), in
/// mm; NaN for a frame whose fit fails.
pub fn single_frame_errors(
    model: &BodyModel,
    truth: &Synthetic,
    options: &SingleFrameOptions,
) -> Vec<(f64, f64)> {
    let input = prepare_input(
        truth.sequence(),
        bodyfuse::io::convention::Choice::Auto,
        bodyfuse::io::convention::Choice::Auto,
        None,
    )
    .expect("synthetic input");
    for_each_frame(input.frames.len(), &mut NoPipelineProgress, |k, _| {
        let f = &truth.frames[k];
        let labels = fit_labels(&f.labels);
        let scan = FitScan::new(&input.frames[k].points, Some(&labels)).expect("scan");
        match fit_single_frame(model, &scan, options, &mut NoProgress) {
            Ok(fit) => {
                let m = &fit.model_only;
                let model_only = PosedBody::new(model, m.template_ref(), &m.beta, &m.pose).vertices;
                (
                    error_mm(model, &fit.posed, &f.body),
                    error_mm(model, &model_only, &f.body),
                )
            }
            Err(e) => {
                eprintln!("  single-frame fit of {} failed: {e}", f.stem);
                (f64::NAN, f64::NAN)
            }
        }
    })
    .expect("not cancelled")
}
