//! The sequence pipeline (section 4) on tiny synthetic sequences: accuracy against the ground
//! truth with colour segmentation and all-cloth, determinism, unreadable frames and frames that
//! cannot be aligned.
#![cfg(not(target_arch = "wasm32"))]

mod pipeline_common;

use bodyfuse::fit::{
    footwear, AgreementLimits, Footwear, InitOptions, PointLabel, ScanAgreement, SingleFrameOptions,
};
use bodyfuse::io::convention::{Bounds, Choice, Units, UpAxis};
use bodyfuse::io::ply::{read_ply, write_ply_to_vec, Format};
use bodyfuse::model::default_model::default_model;
use bodyfuse::pipeline::labelled_frame::LabelledFrame;
use bodyfuse::pipeline::options::LEG_SKIN_FOR_FITTED_BETA;
use bodyfuse::pipeline::poses::{NEIGHBOUR_ROUNDS, RESTART_GAIN};
use bodyfuse::pipeline::progress::FitRelay;
use bodyfuse::pipeline::tracking::{fallback_body, track_frame, Tracking};
use bodyfuse::pipeline::{
    fit_sequence, fusion_shape, prepare_input, AlignmentStart, BodyPose, FrameSelection,
    FrameStatus, NoPipelineProgress, PipelineEvent, PipelineOptions, PipelineStage, PoseStart,
    Recovery, Restart, ScanSequence, SequenceResult,
};
use bodyfuse::synth::SynthConfig;
use glam::DVec3;
use pipeline_common::*;
use std::ops::ControlFlow;
use std::sync::OnceLock;

const POINTS: usize = 5000;

fn truth() -> &'static Synthetic {
    static T: OnceLock<Synthetic> = OnceLock::new();
    T.get_or_init(|| synthetic(default_model(), "shortlong", "hips", 3, POINTS, 7))
}

fn fit(sequence: ScanSequence, all_cloth: bool) -> SequenceResult {
    let options = PipelineOptions {
        all_cloth,
        ..PipelineOptions::default()
    };
    fit_sequence(default_model(), sequence, &options, &mut NoPipelineProgress).unwrap()
}

fn colour_fit() -> &'static SequenceResult {
    static R: OnceLock<SequenceResult> = OnceLock::new();
    R.get_or_init(|| fit(truth().sequence(), false))
}

fn all_cloth_fit() -> &'static SequenceResult {
    static R: OnceLock<SequenceResult> = OnceLock::new();
    R.get_or_init(|| fit(truth().sequence(), true))
}

#[test]
fn colour_segmentation_gives_accurate_detailed_bodies() {
    let model = default_model();
    let r = colour_fit();
    assert_eq!(r.segmentation_mode, "colour");
    assert_restarts_follow_the_rule(r);
    assert!(r.skin_fraction > 0.05, "skin {:.3}", r.skin_fraction);
    // With skin points Eq. 7 carries the weak shape prior; all cloth, none.
    assert_eq!(
        r.fusion_shape.shape_prior,
        fusion_shape::SHAPE_PRIOR_WITH_SKIN
    );
    // Skin shows on the head and arms but not under the trousers: Eq. 7 holds beta.
    let leg_skin = r.fusion_shape.leg_skin_fraction;
    assert!(
        leg_skin < LEG_SKIN_FOR_FITTED_BETA,
        "leg skin {leg_skin:.3}"
    );
    assert!(r.fusion_shape.beta_held);
    assert!(r.frames.iter().all(|f| f.status == FrameStatus::Fitted));
    // The alignments follow the body under the t-shirt and trousers.
    assert!(!r.alignments_astray);
    assert!(r.frames.iter().all(|f| f.model_only.is_some()));
    // The t-shirt outfit's shoes are found on the first frame and kept for the sequence.
    assert_eq!(r.options.footwear, Footwear::Shoes);
    let gap = r.frames[0].alignment.as_ref().unwrap().feet_gap;
    assert!(gap.is_some_and(|g| g > footwear::SHOE_GAP), "{gap:?}");
    // Each frame's floor is found and its points dropped before fitting.
    for (f, t) in r.frames.iter().zip(&truth().frames) {
        let on_floor = t.labels.iter().filter(|&&l| l == 2).count();
        assert!(
            f.floor_points >= on_floor * 9 / 10 && f.floor_points < on_floor + 100,
            "{}: {} dropped, {on_floor} on the floor",
            f.name,
            f.floor_points
        );
        assert_eq!(f.points + f.floor_points, t.labels.len());
    }
    let s = score(model, r, truth());
    let fusion = fusion_posed_mm(model, r, truth());
    let poses = model_only_mm(model, r, truth());
    // The baseline of earlier methods: each frame's model alone (shape and pose parameters),
    // fitted with section 4.1's terms at the paper's weights and the true labels.
    let single = single_frame_errors(model, truth(), &SingleFrameOptions::default());
    let baseline = single.iter().map(|e| e.1).sum::<f64>() / single.len() as f64;
    eprintln!(
        "colour: detailed {:.2} mm, fusion posed {:.2}, canonical {:.2}, the pipeline's \
         model-only poses {poses:.2}, the model-only baseline {baseline:.2}",
        s.detailed_mm, fusion, s.fusion_mm
    );
    assert!(s.detailed_mm < 4.5, "detailed {:.2} mm", s.detailed_mm);
    assert!(fusion < 4.8, "fusion posed {:.2} mm", fusion);
    assert!(s.fusion_mm < 7.0, "fusion canonical {:.2} mm", s.fusion_mm);
    // The unposing poses, pulled lightly toward the cloth, are close to the truth too.
    assert!(poses < 4.5, "model-only poses {poses:.2} mm");
    assert!(
        s.detailed_mm < baseline,
        "detailed {:.2} mm not better than the model-only baseline {baseline:.2}",
        s.detailed_mm
    );
}

#[test]
fn all_cloth_is_accurate_too() {
    let model = default_model();
    let r = all_cloth_fit();
    assert_eq!(r.segmentation_mode, "all-cloth (requested)");
    assert_eq!(r.fusion_shape.shape_prior, 0.0);
    assert_eq!(r.skin_fraction, 0.0);
    // No skin anywhere: Eq. 7 fits beta, as in the paper.
    assert!(!r.fusion_shape.beta_held);
    assert_eq!(r.fusion_shape.leg_skin_fraction, 0.0);
    let s = score(model, r, truth());
    let fusion = fusion_posed_mm(model, r, truth());
    eprintln!(
        "all-cloth: detailed {:.2} mm, fusion posed {:.2}, canonical {:.2}",
        s.detailed_mm, fusion, s.fusion_mm
    );
    assert!(s.detailed_mm < 4.8, "detailed {:.2} mm", s.detailed_mm);
    assert!(fusion < 5.0, "fusion posed {:.2} mm", fusion);
    // Both pass section 4.1's acceptance: the tracked bodies on their scans, the fusion shape on
    // the fusion scan.
    let near = |a: &ScanAgreement| a.median_distance < 0.01 && a.scan_coverage > 0.9;
    assert!(
        near(&r.fusion_shape.agreement),
        "{:?}",
        r.fusion_shape.agreement
    );
    for f in &r.frames {
        let a = f.tracking.as_ref().unwrap().agreement;
        assert!(a.as_ref().is_some_and(near), "{}: {a:?}", f.name);
    }
}

#[test]
fn the_same_input_gives_the_same_result() {
    let a = colour_fit();
    let b = fit(truth().sequence(), false);
    assert_eq!(a.fusion_shape.template, b.fusion_shape.template);
    for (fa, fb) in a.frames.iter().zip(&b.frames) {
        assert_eq!(fa.body(), fb.body(), "{}", fa.stem);
    }
}

/// Under a wide skirt the all-skin alignments fill the skirt with the legs, and a model-only fit
/// started from them stays there. Fitted from the automatic initialisation too (and from the
/// neighbouring frames' bodies where those ended clearly lower), most frames end far lower: the
/// alignments are astray, Eq. 7 holds beta, and the bodies are better for it.
#[test]
fn alignments_that_fill_a_skirt_are_found_astray() {
    let model = default_model();
    let truth = synthetic(model, "skirt", "shoulders_mill", 3, POINTS, 7);
    let fit = |restart| {
        let mut options = PipelineOptions::default();
        options.poses.restart = restart;
        fit_sequence(model, truth.sequence(), &options, &mut NoPipelineProgress).unwrap()
    };
    let (restarted, plain) = (fit(true), fit(false));
    assert!(restarted.alignments_astray);
    assert!(restarted.fusion_shape.beta_held);
    let poses: Vec<&BodyPose> = restarted
        .frames
        .iter()
        .map(|f| f.model_only.as_ref().unwrap())
        .collect();
    assert!(poses.iter().any(|p| p.energies.restarted()), "{poses:?}");
    // Each body is its lowest start, but for gains too small to count.
    for p in &poses {
        let e = &p.energies;
        let starts = [
            Some(e.from_alignment),
            e.from_initialisation,
            e.from_neighbour,
        ];
        let lowest = starts.into_iter().flatten().fold(f64::INFINITY, f64::min);
        assert!(
            p.energy >= lowest && p.energy < lowest / RESTART_GAIN,
            "{p:?}"
        );
    }
    // Without the restart nothing tells, and the skirt's legs show skin: beta is fitted.
    assert!(!plain.alignments_astray && !plain.fusion_shape.beta_held);
    assert!(plain
        .frames
        .iter()
        .all(|f| f.model_only.as_ref().is_some_and(|p| {
            p.start == PoseStart::Alignment
                && p.energies.from_initialisation.is_none()
                && p.energies.from_neighbour.is_none()
        })));
    let with = score(model, &restarted, &truth).detailed_mm;
    let without = score(model, &plain, &truth).detailed_mm;
    eprintln!("skirt: detailed {with:.2} mm, without the poses' restart {without:.2} mm");
    assert!(
        with < 0.9 * without,
        "{with:.2} mm against {without:.2} mm without"
    );
}

/// Every alignment started as the default `Restart::WhileItHelps` says (`Restart::wanted` on
/// the frame before's record): its restart was skipped (`Previous`) only where the rule waits,
/// and ran where the start from the previous pose won over it. Returns how many were skipped.
fn assert_restarts_follow_the_rule(result: &SequenceResult) -> usize {
    let rule = PipelineOptions::default().alignment.restart;
    assert!(matches!(rule, Restart::WhileItHelps { .. }), "{rule:?}");
    let aligned: Vec<_> = result
        .frames
        .iter()
        .filter_map(|f| f.alignment.as_ref())
        .collect();
    let mut skipped = 0;
    for pair in aligned.windows(2) {
        let (before, after) = (pair[0], pair[1]);
        let starts = (before.start, after.start);
        // Where the start from the previous pose won (or the restart was skipped), its energy
        // is the start energy, the one the rule read.
        let wanted = rule
            .wanted(before.start, after.start.energy, |_| {
                unreachable!("only WhenPoor measures the agreement")
            })
            .unwrap();
        let restart_energy = after.start.restart_energy;
        match after.start.kind {
            AlignmentStart::Previous => {
                assert!(!wanted && restart_energy.is_none(), "{starts:?}");
                skipped += 1;
            }
            AlignmentStart::PreviousOverRestart => {
                assert!(wanted && restart_energy.is_some(), "{starts:?}")
            }
            AlignmentStart::Restarted => assert!(restart_energy.is_some(), "{starts:?}"),
            _ => {}
        }
    }
    skipped
}

/// Three frames of a skirt's hips (12 frames of 20k points): an initialisation whose coarse pose
/// fits every point as skin (`outside_weight` 0, the default before it kept cloth outside)
/// leaves the middle frame's legs in a poor minimum, 66 mm from the truth. Fitted again from a
/// neighbouring frame's body, which ended far lower, it finds them. The default initialisation
/// finds them on every frame by itself.
#[test]
fn a_frame_in_a_poor_minimum_starts_again_from_its_neighbour() {
    let model = default_model();
    let config = SynthConfig {
        seed: 7,
        ..SynthConfig::scanned("skirt", "hips", 12, 20_000)
    };
    let truth = synthetic_frames(model, config, 6..9);
    let fit_with = |outside_weight, rounds| {
        let mut options = PipelineOptions::default();
        options.alignment.init.outside_weight = outside_weight;
        options.poses.neighbour_rounds = rounds;
        fit_sequence(model, truth.sequence(), &options, &mut NoPipelineProgress).unwrap()
    };
    let fit = |rounds| fit_with(0.0, rounds);
    let (with, without) = (fit(NEIGHBOUR_ROUNDS), fit(0));
    // Under the skirt the restart's model-only body loses clearly, and the next one waits.
    let skipped = assert_restarts_follow_the_rule(&with);
    eprintln!("skirt hips: {skipped} alignment restarts skipped");
    assert!(skipped > 0, "no restart skipped under the skirt");
    let starts: Vec<PoseStart> = with
        .frames
        .iter()
        .map(|f| f.model_only.as_ref().unwrap().start)
        .collect();
    assert!(
        starts.iter().any(|s| matches!(s, PoseStart::Neighbour(_))),
        "{starts:?}"
    );
    assert!(without.frames.iter().all(|f| {
        let p = f.model_only.as_ref().unwrap();
        p.energies.from_neighbour.is_none() && !matches!(p.start, PoseStart::Neighbour(_))
    }));
    let (a, b) = (
        score(model, &with, &truth).detailed_mm,
        score(model, &without, &truth).detailed_mm,
    );
    eprintln!("skirt hips: detailed {a:.2} mm, without neighbour starts {b:.2} mm");
    assert!(
        a < 5.0 && a < 0.5 * b,
        "{a:.2} mm against {b:.2} mm without"
    );
    let outside = InitOptions::default().outside_weight;
    let by_itself = fit_with(outside, 0);
    let c = score(model, &by_itself, &truth).detailed_mm;
    eprintln!("skirt hips: detailed {c:.2} mm from the default initialisation alone");
    assert!(c < 5.0, "{c:.2} mm");
}

/// The sparse deep squat: soccer / A-T-U-squat, female-petite, 12 frames (frame 8 is the squat,
/// reached from frame 7's hips at 42 degrees).
fn sparse_squat(points: usize) -> SynthConfig {
    SynthConfig {
        subject: "female-petite".into(),
        seed: 4,
        ..SynthConfig::scanned("soccer", "atu_squat", 12, points)
    }
}

/// Two frames of a sparse squat (12 frames over the whole motion): between them the hips bend
/// from 42 to 94 degrees. The model-only fits from the previous pose and from the automatic
/// initialisation both end in a wrong body whose shape leaves the shape space; the recovery
/// (the pose alone, the shape held) finds the squat.
#[test]
fn a_large_pose_change_between_sparse_frames_is_recovered() {
    let model = default_model();
    let truth = synthetic_frames(model, sparse_squat(POINTS), 7..9);
    let fit = |recovery| {
        let mut options = PipelineOptions::default();
        options.alignment.recovery = recovery;
        let r = fit_sequence(model, truth.sequence(), &options, &mut NoPipelineProgress).unwrap();
        // The soccer kit's legs show skin: Eq. 7 fits beta.
        let leg_skin = r.fusion_shape.leg_skin_fraction;
        assert!(
            leg_skin > LEG_SKIN_FOR_FITTED_BETA,
            "leg skin {leg_skin:.3}"
        );
        assert!(!r.fusion_shape.beta_held);
        let squat = &r.frames[1];
        let error = error_mm(model, squat.body().expect("fitted"), &truth.frames[1].body);
        let start = squat.alignment.as_ref().expect("aligned").start.kind;
        (start, error)
    };
    let (start, recovered) = fit(Some(Recovery::default()));
    let (plain_start, plain) = fit(None);
    eprintln!("squat frame: {recovered:.2} mm ({start:?}), without the recovery {plain:.2} mm ({plain_start:?})");
    assert_eq!(start, AlignmentStart::Recovered);
    assert!(recovered < 5.0, "with the recovery {recovered:.2} mm");
    assert!(
        plain > 3.0 * recovered,
        "without {plain:.2} mm, with {recovered:.2} mm"
    );
}

/// A lone deep-squat scan on its floor patch, which is deeper than the crouching person is tall,
/// is read upright in either up axis (the floor tells it, not the longer extent), and fitted from
/// a crouching start. (At 20k points: sparser, the floor's ragged rim is trimmed off the bounds.)
#[test]
fn a_lone_deep_squat_scan_is_read_upright_from_its_floor() {
    let model = default_model();
    let truth = synthetic_frames(model, sparse_squat(4 * POINTS), 8..9);
    let (name, bytes) = truth.files().remove(0);
    let mut mesh = read_ply(&bytes).unwrap().mesh;
    let extent = Bounds::of_points_robust(&mesh.positions).unwrap().extent();
    assert!(
        extent.z > extent.y,
        "the floor is deeper than the squat is tall: {extent}"
    );

    let r = fit(truth.sequence(), false);
    let c = &r.convention;
    assert_eq!(
        (c.up, c.units, c.up_from_floor),
        (UpAxis::Y, Units::Mm, true),
        "{}",
        c.describe()
    );
    assert!((1.0..1.3).contains(&c.height_m), "{}", c.describe());
    assert_eq!(r.frames[0].status, FrameStatus::Fitted);
    let error = error_mm(model, r.frames[0].body().unwrap(), &truth.frames[0].body);
    eprintln!("lone deep squat: {error:.2} mm");
    assert!(error < 8.0, "{error:.2} mm");

    for p in &mut mesh.positions {
        *p = UpAxis::Z.from_y_up(*p);
    }
    let z_up = write_ply_to_vec(&mesh, Format::BinaryLittleEndian, &[]).unwrap();
    let sequence = ScanSequence::from_bytes(vec![(name, z_up)], FrameSelection::ALL);
    let prepared = prepare_input(sequence, Choice::Auto, Choice::Auto, None).unwrap();
    let c = prepared.convention;
    assert_eq!(
        (c.up, c.units, c.up_from_floor),
        (UpAxis::Z, Units::Mm, true),
        "{}",
        c.describe()
    );
}

#[test]
fn an_unreadable_frame_is_reported_and_the_others_fitted() {
    let mut files = truth().files();
    files.truncate(2);
    files.insert(
        1,
        (
            "broken.000001.ply".into(),
            b"ply\nformat nonsense\n".to_vec(),
        ),
    );
    let r = fit(ScanSequence::from_bytes(files, FrameSelection::ALL), true);
    assert_eq!(r.rejected.len(), 1);
    assert!(
        r.warnings.iter().any(|w| w.contains("broken.000001.ply")),
        "{:?}",
        r.warnings
    );
    assert_eq!(r.fitted().count(), 2);
}

/// A scan of a flat board the body's height: readable, but no body explains it.
fn board_ply(points: usize) -> Vec<u8> {
    let side = (points as f64).sqrt().ceil() as usize;
    let mut text = format!(
        "ply\nformat ascii 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nend_header\n",
        side * side
    );
    for i in 0..side {
        for j in 0..side {
            let x = -600.0 + 1200.0 * i as f64 / side as f64;
            let y = 1750.0 * j as f64 / side as f64;
            text.push_str(&format!("{x} {y} 0\n"));
        }
    }
    text.into_bytes()
}

#[test]
fn a_frame_that_cannot_be_aligned_is_skipped_with_a_warning() {
    let mut files = truth().files();
    files[1].1 = board_ply(POINTS);
    let r = fit(ScanSequence::from_bytes(files, FrameSelection::ALL), true);
    let name = &r.frames[1].name;
    assert!(
        matches!(r.frames[1].status, FrameStatus::Skipped(_)),
        "{:?}",
        r.frames[1].status
    );
    assert!(
        r.warnings.iter().any(|w| w.contains(name.as_str())),
        "{:?}",
        r.warnings
    );
    assert!(r.frames[0].is_fitted() && r.frames[2].is_fitted());
    let s = score(default_model(), &r, truth());
    assert!(s.detailed_mm < 6.0, "detailed {:.2} mm", s.detailed_mm);
}

/// Acceptance limits no body meets (a median within a nanometre of the scan).
fn unreachable_limits() -> AgreementLimits {
    AgreementLimits {
        max_median_distance: 1e-9,
        ..AgreementLimits::default()
    }
}

#[test]
fn unmet_acceptance_limits_refit_the_fusion_shape_and_judge_each_tracked_body() {
    let model = default_model();
    let mut options = PipelineOptions {
        all_cloth: true,
        ..PipelineOptions::default()
    };
    options.fusion.acceptance = unreachable_limits();
    options.tracking.acceptance = unreachable_limits();
    let r = fit_sequence(model, truth().sequence(), &options, &mut NoPipelineProgress).unwrap();
    let has_warning = |text: &str| r.warnings.iter().any(|w| w.contains(text));
    // All cloth Eq. 7 fits beta (`all_cloth_is_accurate_too`); failing the check, it is fitted
    // again with beta held at the per-frame fits' typical shape, and the run says so.
    assert!(r.fusion_shape.beta_held);
    assert!(
        has_warning("the fusion shape is fitted again with beta held"),
        "{:?}",
        r.warnings
    );
    assert!(r.fusion_shape.agreement.median_distance < 0.01);
    // Every tracked body fails too. Where the fallback body (the fusion shape in the frame's
    // model-only pose) is nearer to the scan it replaces the tracked one; otherwise the tracked
    // body is kept. Either way the run names the frame.
    for f in &r.frames {
        let t = f.tracking.as_ref().unwrap();
        let a = t.agreement.expect("measured");
        let pose = &f.model_only.as_ref().unwrap().state.pose;
        let fallback = fallback_body(model, pose, &r.fusion_shape);
        match &f.status {
            FrameStatus::TrackingFailed(why) => {
                assert!(why.contains("the tracked body leaves the scan"), "{why}");
                assert!(has_warning(&format!("{}: tracking failed", f.name)));
                assert_eq!(t.posed, fallback.posed, "{}", f.name);
            }
            FrameStatus::Fitted => {
                assert!(has_warning(&format!(
                    "{}: the tracked body leaves the scan",
                    f.name
                )));
                assert_ne!(t.posed, fallback.posed, "{}", f.name);
            }
            other => panic!("{}: {other:?}", f.name),
        }
        assert!(a.median_distance < 0.015, "{}: {a:?}", f.name);
    }
    // Nothing else changes: the fallback bodies are still close to the truth.
    let s = score(model, &r, truth());
    assert!(s.detailed_mm < 8.0, "detailed {:.2} mm", s.detailed_mm);
}

#[test]
fn a_tracked_body_far_from_its_scan_is_replaced_by_the_nearer_fallback() {
    let model = default_model();
    let r = all_cloth_fit();
    let input = prepare_input(truth().sequence(), Choice::Auto, Choice::Auto, None).unwrap();
    let (scan, fitted) = (&input.frames[1], &r.frames[1]);
    let labels = vec![PointLabel::Cloth; scan.points.len()];
    let vertex_labels = vec![PointLabel::Cloth; model.n_vertices()];
    let frame = LabelledFrame {
        points: &scan.points,
        ground: scan.ground,
        labels: &labels,
        vertex_labels: &vertex_labels,
        alignment: fitted.alignment.as_ref().unwrap(),
    };
    let model_only = &fitted.model_only.as_ref().unwrap().state.pose;
    // Without the pose-only step the pose stays where tracking starts.
    let mut options = r.options.clone();
    options.tracking.pose_points = 0;
    let track = |start: &bodyfuse::model::Pose| {
        let mut sink = |_: PipelineEvent| ControlFlow::Continue(());
        let mut relay = FitRelay::new(PipelineStage::Tracking, Some(1), &mut sink);
        let fusion = &r.fusion_shape;
        track_frame(
            model, &frame, start, model_only, fusion, &options, &mut relay,
        )
        .unwrap()
    };
    assert!(matches!(track(model_only), Tracking::Accepted(_)));
    // Started 0.3 m to the side, the tracked body cannot reach its scan.
    let mut aside = model_only.clone();
    aside.translation += DVec3::X * 0.3;
    let Tracking::Replaced(fallback, why) = track(&aside) else {
        panic!("the tracked body 0.3 m aside was not replaced");
    };
    assert!(why.starts_with("the tracked body leaves the scan"), "{why}");
    assert_eq!(
        fallback.posed,
        fallback_body(model, model_only, &r.fusion_shape).posed
    );
    let a = fallback.agreement.expect("the fallback is measured");
    assert!(a.median_distance < 0.015, "{a:?}");
}
