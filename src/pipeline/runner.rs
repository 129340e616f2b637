//! [`fit_sequence`]: section 4 end to end. Input (one convention for the sequence), cloth
//! alignment of every frame in order (4.2), segmentation, model-only poses, fusion scan (4.2:
//! the posed alignments unposed with those poses), fusion shape (Eq. 7), tracking of every frame
//! (Eq. 8). Independent frames (poses, tracking) run in parallel natively. Plain computation on
//! bytes already read (no file system), so the browser's worker runs the same function.

use super::alignment::{align_sequence, FrameAlignment};
use super::error::PipelineError;
use super::fusion_scan::{observed_vertices, FusionScan};
use super::fusion_shape::{fit_fusion_shape, FusionShape};
use super::input::{prepare_input, ScanSequence};
use super::labelled_frame::LabelledFrame;
use super::options::{FusionBeta, PipelineOptions};
use super::parallel::{for_each_frame, worker_threads};
use super::poses::{
    alignments_astray, body_pose, body_pose_from, mean_beta, neighbour_starts, typical_beta,
    BodyPose,
};
use super::progress::{FitRelay, PipelineEvent, PipelineProgress, PipelineStage};
use super::result::{FrameResult, FrameStatus, SequenceResult, StageTimings};
use super::segmentation::{default_segmenter, AllCloth, SegmentFrame, Segmenter};
use super::tracking::{fallback_body, fusion_pose, track_frame, TrackedFrame, Tracking};
use crate::fit::progress::Stopwatch;
use crate::fit::{FitError, FitState, PointLabel};
use crate::model::{BodyModel, Pose};
use std::ops::ControlFlow;

/// Fits a sequence with the default segmentation: skin/cloth from colour
/// ([`super::ColourSegmenter`]), every point cloth without colour or with
/// [`PipelineOptions::all_cloth`].
pub fn fit_sequence(
    model: &BodyModel,
    sequence: ScanSequence,
    options: &PipelineOptions,
    progress: &mut dyn PipelineProgress,
) -> Result<SequenceResult, PipelineError> {
    let mut segmenter = default_segmenter(options.all_cloth);
    fit_sequence_with(model, sequence, options, segmenter.as_mut(), progress)
}

/// Forwards events and keeps every warning.
struct Recorder<'a> {
    inner: &'a mut dyn PipelineProgress,
    warnings: Vec<String>,
}

impl PipelineProgress for Recorder<'_> {
    fn event(&mut self, event: &PipelineEvent) -> ControlFlow<()> {
        if let PipelineEvent::Warning { message, .. } = event {
            self.warnings.push(message.clone());
        }
        self.inner.event(event)
    }
}

impl Recorder<'_> {
    fn send(&mut self, event: PipelineEvent) -> Result<(), PipelineError> {
        match self.event(&event) {
            ControlFlow::Continue(()) => Ok(()),
            ControlFlow::Break(()) => Err(PipelineError::Cancelled),
        }
    }

    /// Runs `stage` (on `frames` frames) between its `StageStarted` and `StageFinished` events;
    /// `seconds` gets its wall-clock time.
    fn stage<T>(
        &mut self,
        stage: PipelineStage,
        frames: usize,
        seconds: &mut f64,
        run: impl FnOnce(&mut Self) -> Result<T, PipelineError>,
    ) -> Result<T, PipelineError> {
        let clock = Stopwatch::start();
        self.send(PipelineEvent::StageStarted { stage, frames })?;
        let out = run(self)?;
        *seconds = clock.elapsed();
        self.send(PipelineEvent::StageFinished {
            stage,
            seconds: *seconds,
        })?;
        Ok(out)
    }
}

/// Warns that `what` failed on the frame `name` with `error`, and says what is done `instead`
/// (nothing once the run is cancelled: the failure is the cancel).
fn warn_failed(relay: &mut FitRelay, name: &str, what: &str, error: &FitError, instead: &str) {
    if !relay.cancelled {
        let _ = relay.warn(format!("{name}: {what} failed ({error}); {instead}"));
    }
}

/// Fits a sequence with the given segmentation hook (with [`PipelineOptions::all_cloth`] every
/// point is cloth whatever the hook says).
pub fn fit_sequence_with(
    model: &BodyModel,
    sequence: ScanSequence,
    options: &PipelineOptions,
    segmenter: &mut dyn Segmenter,
    progress: &mut dyn PipelineProgress,
) -> Result<SequenceResult, PipelineError> {
    options.validate().map_err(PipelineError::Invalid)?;
    let total_clock = Stopwatch::start();
    let mut timings = StageTimings::default();
    let mut rec = Recorder {
        inner: progress,
        warnings: Vec::new(),
    };
    let (total_files, selection) = (sequence.total, sequence.selection);

    // Input.
    let files = sequence.files.len();
    let input = rec.stage(PipelineStage::Input, files, &mut timings.input, |rec| {
        for r in &sequence.rejected {
            rec.send(PipelineEvent::Warning {
                frame: None,
                message: format!("{}: skipped: {}", r.error.name, r.error.reason),
            })?;
        }
        let input = prepare_input(sequence, options.units, options.up, options.floor.as_ref())?;
        for (k, f) in input.frames.iter().enumerate() {
            if let Some(plane) = &f.floor {
                rec.send(PipelineEvent::Note {
                    stage: PipelineStage::Input,
                    frame: Some(k),
                    text: format!(
                        "{}: {} floor points dropped ({:.2} m2 of floor, {:.1} degrees from level)",
                        f.name,
                        plane.points,
                        plane.area,
                        plane.normal.y.clamp(-1.0, 1.0).acos().to_degrees()
                    ),
                })?;
            }
        }
        for w in &input.warnings {
            rec.send(PipelineEvent::Warning {
                frame: None,
                message: w.clone(),
            })?;
        }
        rec.send(PipelineEvent::Note {
            stage: PipelineStage::Input,
            frame: None,
            text: format!("convention: {}", input.convention.describe()),
        })?;
        Ok(input)
    })?;

    // Cloth alignment (section 4.2).
    let n = input.frames.len();
    let alignments = rec.stage(PipelineStage::Alignment, n, &mut timings.alignment, |rec| {
        let mut sink = |e: PipelineEvent| rec.event(&e);
        align_sequence(model, &input.frames, options, &mut sink)
    })?;
    let aligned: Vec<usize> = (0..n).filter(|&k| alignments[k].is_ok()).collect();
    if aligned.is_empty() {
        let reasons: Vec<String> = input
            .frames
            .iter()
            .zip(&alignments)
            .filter_map(|(f, a)| a.as_ref().err().map(|e| format!("{}: {e}", f.name)))
            .collect();
        return Err(PipelineError::NothingFitted(format!(
            "no frame could be aligned: {}",
            reasons.join("; ")
        )));
    }
    let aligned_state =
        |k: usize| -> &FrameAlignment { alignments[k].as_ref().expect("aligned frames only") };
    // The footwear the alignment decided holds for every later stage (and the result).
    let decided = aligned_state(aligned[0]).footwear;
    let options = &options.with_footwear(decided);

    // Segmentation (section 4).
    let stage = PipelineStage::Segmentation;
    let labels = rec.stage(stage, aligned.len(), &mut timings.segmentation, |rec| {
        let seg_frames: Vec<SegmentFrame> = aligned
            .iter()
            .map(|&k| {
                let f = &input.frames[k];
                SegmentFrame {
                    index: f.index,
                    name: &f.name,
                    points: &f.points,
                    colours: f.colours.as_deref(),
                    alignment: &aligned_state(k).posed,
                }
            })
            .collect();
        let mut requested = AllCloth {
            reason: "requested".into(),
        };
        let hook: &mut dyn Segmenter = if options.all_cloth {
            &mut requested
        } else {
            segmenter
        };
        let labels = hook
            .segment(model, &seg_frames)
            .map_err(PipelineError::Segmentation)?;
        labels
            .check(model, &seg_frames)
            .map_err(PipelineError::Segmentation)?;
        rec.send(PipelineEvent::Note {
            stage: PipelineStage::Segmentation,
            frame: None,
            text: format!(
                "labels: {}, {:.1} % skin",
                labels.mode,
                100.0 * labels.skin_fraction()
            ),
        })?;
        Ok(labels)
    })?;
    let frames = &input.frames;
    let labelled: Vec<LabelledFrame> = aligned
        .iter()
        .enumerate()
        .map(|(j, &k)| LabelledFrame {
            points: &frames[k].points,
            ground: frames[k].ground,
            labels: &labels.points[j],
            vertex_labels: &labels.vertices[j],
            alignment: aligned_state(k),
        })
        .collect();

    // Model-only poses (section 4.1's objective with the labels), independent frames.
    let (poses, mut unposing_poses, unposing_beta, poses_shape, starts) = rec.stage(
        PipelineStage::Poses,
        aligned.len(),
        &mut timings.poses,
        |rec| {
            let mut poses = for_each_frame(aligned.len(), rec, |j, sink| {
                let k = aligned[j];
                let mut relay = FitRelay::new(PipelineStage::Poses, Some(k), sink);
                body_pose(model, &labelled[j], options, &mut relay)
                    .map_err(|e| {
                        let instead = "unposing with the alignment's pose";
                        warn_failed(
                            &mut relay,
                            &frames[k].name,
                            "the model-only pose",
                            &e,
                            instead,
                        )
                    })
                    .ok()
            })?;
            // Frames left in a poor minimum start again from their neighbours' bodies (with the
            // restart only).
            let rounds = if options.poses.restart {
                options.poses.neighbour_rounds
            } else {
                0
            };
            let refitted = neighbour_starts(&mut poses, &aligned, rounds, |plan, fits| {
                for_each_frame(aligned.len(), rec, |j, sink| {
                    let (start, own) = (&fits[plan[j]?].as_ref()?.state, &fits[j].as_ref()?.state);
                    let mut relay = FitRelay::new(PipelineStage::Poses, Some(aligned[j]), sink);
                    body_pose_from(model, &labelled[j], options, start, own, &mut relay).ok()
                })
            })?;
            if refitted > 0 {
                rec.send(PipelineEvent::Note {
                    stage: PipelineStage::Poses,
                    frame: None,
                    text: format!(
                        "{refitted} frame(s) fitted better from a neighbouring frame's body"
                    ),
                })?;
            }
            let astray = alignments_astray(poses.iter().flatten().map(|p| &p.energies));
            if astray {
                rec.send(PipelineEvent::Note {
                    stage: PipelineStage::Poses,
                    frame: None,
                    text: format!(
                        "the fits from the automatic initialisation or a neighbour's body beat \
                         those from the cloth alignments by far on most frames: the alignments \
                         do not follow the body (wide clothing?){}",
                        if options.fusion.beta == FusionBeta::Auto {
                            "; the fusion shape holds beta at the per-frame fits' typical shape"
                        } else {
                            ""
                        }
                    ),
                })?;
            }
            let unposing_states: Vec<&FitState> = poses
                .iter()
                .zip(&aligned)
                .map(|(p, &k)| p.as_ref().map_or(&aligned_state(k).state, |p| &p.state))
                .collect();
            let unposing_beta = mean_beta(model, &unposing_states);
            let poses_shape = typical_beta(model, &unposing_states);
            let unposing_poses: Vec<Pose> =
                unposing_states.iter().map(|s| s.pose.clone()).collect();
            let starts = PoseStarts { astray };
            Ok((poses, unposing_poses, unposing_beta, poses_shape, starts))
        },
    )?;

    // Fusion scan (section 4.2): every posed alignment unposed with its frame's pose and the
    // shared shape, the vertices its scan observes.
    let stage = PipelineStage::FusionScan;
    let (sources, mut fusion_scan) =
        rec.stage(stage, aligned.len(), &mut timings.fusion_scan, |_| {
            let sources = ScanSources {
                posed_alignments: aligned
                    .iter()
                    .map(|&k| aligned_state(k).posed.as_slice())
                    .collect(),
                vertex_labels: &labels.vertices,
                observed: aligned
                    .iter()
                    .map(|&k| {
                        observed_vertices(
                            &aligned_state(k).posed,
                            &input.frames[k].points,
                            options.fusion_scan.max_support_distance,
                        )
                    })
                    .collect(),
            };
            let scan = sources.unposed(model, &unposing_poses, &unposing_beta, options)?;
            Ok((sources, scan))
        })?;

    // Fusion shape (Eq. 7).
    let stage = PipelineStage::FusionShape;
    let (fusion_shape, unposing_beta) = rec.stage(stage, 1, &mut timings.fusion_shape, |rec| {
        let mut fusion_options = options.clone();
        fusion_options.fusion.beta = options.fusion.beta.given_alignments(starts.astray);
        let solve = |scan: &FusionScan, beta: &[f64], rec: &mut Recorder| {
            solve_fusion(model, scan, beta, &poses_shape, &fusion_options, rec)
        };
        let mut fusion_shape = solve(&fusion_scan, &unposing_beta, rec)?;
        let mut unposing_beta = unposing_beta;
        for _ in 0..options.fusion.refine_rounds {
            let refined: Vec<Option<Pose>> = for_each_frame(aligned.len(), rec, |j, sink| {
                let k = aligned[j];
                let mut relay = FitRelay::new(PipelineStage::FusionShape, Some(k), sink);
                let pose = &unposing_poses[j];
                fusion_pose(
                    model,
                    &labelled[j],
                    pose,
                    &fusion_shape,
                    options,
                    &mut relay,
                )
                .map_err(|e| {
                    let (what, instead) = (
                        "the pose on the fusion shape",
                        "keeping the model-only pose",
                    );
                    warn_failed(&mut relay, &frames[k].name, what, &e, instead)
                })
                .ok()
            })?;
            for (pose, r) in unposing_poses.iter_mut().zip(refined) {
                if let Some(r) = r {
                    *pose = r;
                }
            }
            unposing_beta = fusion_shape.beta.clone();
            fusion_scan = sources.unposed(model, &unposing_poses, &unposing_beta, options)?;
            fusion_shape = solve(&fusion_scan, &unposing_beta, rec)?;
        }
        Ok((fusion_shape, unposing_beta))
    })?;

    // Tracking (Eq. 8), independent frames.
    let stage = PipelineStage::Tracking;
    // Each frame's status and body: the tracked one, or the fallback where tracking failed.
    let tracked: Vec<(FrameStatus, TrackedFrame)> =
        rec.stage(stage, aligned.len(), &mut timings.tracking, |rec| {
            for_each_frame(aligned.len(), rec, |j, sink| {
                let k = aligned[j];
                let fallback_pose = fallback_pose(&poses[j], aligned_state(k));
                let fallback = || fallback_body(model, fallback_pose, &fusion_shape);
                if sink(PipelineEvent::FrameStarted {
                    stage: PipelineStage::Tracking,
                    frame: k,
                    name: frames[k].stem.clone(),
                })
                .is_break()
                {
                    return (FrameStatus::TrackingFailed("cancelled".into()), fallback());
                }
                let mut relay = FitRelay::new(PipelineStage::Tracking, Some(k), sink);
                let pose = &unposing_poses[j];
                let name = &frames[k].name;
                let instead = "its body is the fusion shape in its model-only (or alignment) pose";
                let tracking = track_frame(
                    model,
                    &labelled[j],
                    pose,
                    fallback_pose,
                    &fusion_shape,
                    options,
                    &mut relay,
                );
                let t = match tracking {
                    Ok(Tracking::Accepted(t)) => t,
                    Ok(Tracking::Kept(t, why)) => {
                        let _ = relay.warn(format!(
                            "{name}: {why}; the tracked body is kept, the nearer of the two"
                        ));
                        t
                    }
                    Ok(Tracking::Replaced(measured, why)) => {
                        let _ = relay.warn(format!("{name}: tracking failed ({why}); {instead}"));
                        return (FrameStatus::TrackingFailed(why), measured);
                    }
                    Err(e) => {
                        warn_failed(&mut relay, name, "tracking", &e, instead);
                        return (FrameStatus::TrackingFailed(e.to_string()), fallback());
                    }
                };
                let _ = relay.send(PipelineEvent::FrameFinished {
                    stage: PipelineStage::Tracking,
                    frame: k,
                    energies: t.energies,
                    seconds: t.seconds,
                });
                (FrameStatus::Fitted, t)
            })
        })?;

    // Assemble.
    let mut tracked = tracked.into_iter();
    let mut model_only = poses.into_iter();
    let mut label_sets = labels.points.iter();
    let mut out_frames = Vec::with_capacity(n);
    for (f, a) in input.frames.iter().zip(alignments) {
        let mut result = FrameResult {
            index: f.index,
            name: f.name.clone(),
            stem: f.stem.clone(),
            points: f.points.len(),
            floor_points: f.floor.map_or(0, |p| p.points),
            skin_points: 0,
            status: FrameStatus::Fitted,
            alignment: None,
            model_only: None,
            tracking: None,
        };
        match a {
            Err(why) => result.status = FrameStatus::Skipped(why),
            Ok(a) => {
                let labels = label_sets.next().expect("one label set per aligned frame");
                result.model_only = model_only.next().expect("one pose per aligned frame");
                result.skin_points = labels.iter().filter(|&&l| l == PointLabel::Skin).count();
                let (status, body) = tracked.next().expect("one tracking per aligned frame");
                result.status = status;
                result.tracking = Some(body);
                result.alignment = Some(a);
            }
        }
        out_frames.push(result);
    }
    timings.total = total_clock.elapsed();
    Ok(SequenceResult {
        model_name: model.data().name.clone(),
        model_version: model.data().version.clone(),
        convention: input.convention,
        frames: out_frames,
        rejected: input.rejected,
        total_files,
        selection,
        segmentation_mode: labels.mode.clone(),
        skin_fraction: labels.skin_fraction(),
        fusion_scan,
        fusion_shape,
        alignments_astray: starts.astray,
        unposing_beta,
        timings,
        threads: worker_threads(),
        options: options.clone(),
        warnings: rec.warnings,
    })
}

/// Whether most alignments were astray ([`alignments_astray`]).
struct PoseStarts {
    astray: bool,
}

/// What the fusion scan (section 4.2) is made of, whatever poses and shape unpose it.
struct ScanSources<'a> {
    /// Each aligned frame's posed alignment.
    posed_alignments: Vec<&'a [glam::DVec3]>,
    /// Their vertices' skin/cloth labels.
    vertex_labels: &'a [Vec<PointLabel>],
    /// Their vertices that the frame's scan observes.
    observed: Vec<Vec<bool>>,
}

impl ScanSources<'_> {
    /// The fusion scan: the posed alignments unposed with `poses` and the shared shape `beta`.
    fn unposed(
        &self,
        model: &BodyModel,
        poses: &[Pose],
        beta: &[f64],
        options: &PipelineOptions,
    ) -> Result<FusionScan, PipelineError> {
        let refs: Vec<&Pose> = poses.iter().collect();
        FusionScan::unposed(
            model,
            &self.posed_alignments,
            &refs,
            beta,
            self.vertex_labels,
            &self.observed,
            options.fusion_scan.max_inward_offset,
        )
        .map_err(|e| PipelineError::Stage {
            stage: "fusion scan",
            error: FitError::Invalid(e),
        })
    }
}

/// Eq. 7 on `scan` from `beta`, its progress relayed.
fn solve_fusion(
    model: &BodyModel,
    scan: &FusionScan,
    beta: &[f64],
    poses_shape: &[f64],
    options: &PipelineOptions,
    rec: &mut Recorder,
) -> Result<FusionShape, PipelineError> {
    let mut sink = |e: PipelineEvent| rec.event(&e);
    let mut relay = FitRelay::new(PipelineStage::FusionShape, None, &mut sink);
    let mut r = fit_fusion_shape(model, scan, beta, poses_shape, options, &mut relay);
    // A fitted beta that leaves the fusion scan is replaced by the held one.
    if let Some(shape) = r.as_ref().ok().filter(|s| !s.beta_held && !relay.cancelled) {
        let check = shape
            .agreement
            .check(&options.fusion.acceptance, "the fusion shape");
        if let Err(why) = check {
            let _ = relay.warn(format!(
                "{why}: the fusion shape is fitted again with beta held at the per-frame fits' \
                 typical shape"
            ));
            let mut held = options.clone();
            held.fusion.beta = FusionBeta::Poses;
            r = fit_fusion_shape(model, scan, beta, poses_shape, &held, &mut relay);
        }
    }
    if relay.cancelled {
        return Err(PipelineError::Cancelled);
    }
    r.map_err(|error| PipelineError::Stage {
        stage: "fusion shape (Eq. 7)",
        error,
    })
}

/// The pose a frame's fallback body takes: its model-only pose, or its alignment's without one.
fn fallback_pose<'a>(model_only: &'a Option<BodyPose>, alignment: &'a FrameAlignment) -> &'a Pose {
    model_only
        .as_ref()
        .map_or(&alignment.state.pose, |m| &m.state.pose)
}
