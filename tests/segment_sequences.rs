//! Skin/cloth segmentation of small synthetic sequences (3 frames, 10k points) against their
//! ground-truth labels, per outfit; robustness to stray colours; the all-cloth paths; bad input.
//!
//! Stand-in alignment: the segmentation needs each frame's alignment (the body model fitted to
//! all scan points), which the fitting computes and which is not part of this branch. The posed
//! ground-truth body of each frame (`SynthFrame::body`, the model's topology) stands in for it.
//! It is the naked body, so loose cloth stands off it more than it would off a cloth alignment.

mod segment_common;

use bodyfuse::eval::{vertex_majority_agreement, SegmentationScore};
use bodyfuse::geometry::VertexIndex;
use bodyfuse::model::default_model::default_model;
use bodyfuse::segment::*;
use bodyfuse::synth::scanner::ScannerConfig;
use bodyfuse::synth::SynthFrame;
use glam::DVec3;
use segment_common::{hips_sequence, stray_colours, OUTFITS};
use std::sync::OnceLock;

const FRAMES: usize = 3;
const POINTS: usize = 10_000;

/// The test sequences (generated once), one per outfit.
fn sequence(index: usize) -> &'static [SynthFrame] {
    static CACHE: [OnceLock<Vec<SynthFrame>>; 4] = [const { OnceLock::new() }; 4];
    CACHE[index].get_or_init(|| {
        let (outfit, subject) = OUTFITS[index];
        let scanner = ScannerConfig {
            points: POINTS,
            ..ScannerConfig::default()
        };
        hips_sequence(outfit, subject, FRAMES, scanner, 5)
    })
}

fn inputs(frames: &[SynthFrame]) -> (Vec<FrameColours<'_>>, Vec<&[DVec3]>) {
    let input = frames
        .iter()
        .map(|f| FrameColours {
            points: &f.scan.positions,
            colours: Some(Colours::Rgb(&f.scan.colours)),
        })
        .collect();
    let alignments = frames.iter().map(|f| f.body.as_slice()).collect();
    (input, alignments)
}

fn score(frames: &[SynthFrame], s: &Segmentation) -> SegmentationScore {
    let mut total = SegmentationScore::default();
    for (f, labels) in frames.iter().zip(&s.point_labels) {
        total.add(&SegmentationScore::of(labels, &f.scan.labels));
    }
    total
}

/// Fraction of the vertices with attached skin or cloth points whose label is the majority of
/// those points' true labels.
fn vertex_accuracy(frames: &[SynthFrame], s: &Segmentation) -> f64 {
    let (mut right, mut total) = (0, 0);
    for (k, f) in frames.iter().enumerate() {
        let (r, t) =
            vertex_majority_agreement(&s.vertex_labels[k], &s.point_vertices[k], &f.scan.labels);
        right += r;
        total += t;
    }
    right as f64 / total as f64
}

#[test]
fn accuracy_per_outfit() {
    let model = default_model();
    for (index, (outfit, subject)) in OUTFITS.iter().enumerate() {
        let frames = sequence(index);
        let (input, alignments) = inputs(frames);
        let s = segment_sequence(&input, &alignments, model, &SegmentOptions::default()).unwrap();
        assert_eq!(s.mode, SegmentMode::Colour);
        let sc = score(frames, &s);
        let vertices = vertex_accuracy(frames, &s);
        eprintln!(
            "{outfit:9} {subject:14} points {:.4} skin recall {:.4} precision {:.4} vertices {vertices:.4} floor as skin {}/{} outliers as skin {}/{}",
            sc.accuracy(),
            sc.skin_recall(),
            sc.skin_precision(),
            sc.floor_as_skin,
            sc.floor,
            sc.outliers_as_skin,
            sc.outliers
        );
        assert!(sc.accuracy() > 0.98, "{outfit}: {sc:?}");
        assert!(sc.skin_recall() > 0.97, "{outfit}: {sc:?}");
        assert!(sc.skin_precision() > 0.97, "{outfit}: {sc:?}");
        assert!(sc.accuracy_all() > 0.97, "{outfit}: {sc:?}");
        assert!(vertices > 0.97, "{outfit}: vertex accuracy {vertices}");
        // Outputs have the documented shapes.
        assert_eq!(s.vertex_labels.len(), FRAMES);
        assert!(s
            .vertex_labels
            .iter()
            .all(|v| v.len() == model.n_vertices()));
        assert!(s
            .point_labels
            .iter()
            .zip(frames)
            .all(|(l, f)| l.len() == f.scan.positions.len()));
        assert!(s
            .vertex_confidence
            .iter()
            .flatten()
            .all(|&c| (0.5..=1.0).contains(&c)));
        let cloth = s.cloth_vertices(1);
        assert_eq!(cloth, cloth_indices(&s.vertex_labels[1]));
        assert!(!cloth.is_empty() && cloth.len() < model.n_vertices());
        assert_eq!(s.fusion_labels().len(), FRAMES * model.n_vertices());
    }
}

#[test]
fn stray_colours_are_smoothed_away() {
    // 15% of the points get uniformly random colours (mis-textured points): the outlier
    // components and the MRF keep the labels right.
    let frames = sequence(0);
    let corrupted = stray_colours(frames, 0.15, 21);
    let input: Vec<FrameColours> = frames
        .iter()
        .zip(&corrupted)
        .map(|(f, c)| FrameColours {
            points: &f.scan.positions,
            colours: Some(Colours::Rgb(c)),
        })
        .collect();
    let alignments: Vec<&[DVec3]> = frames.iter().map(|f| f.body.as_slice()).collect();
    let options = SegmentOptions::default();
    let s = segment_sequence(&input, &alignments, default_model(), &options).unwrap();
    let sc = score(frames, &s);
    let vertices = vertex_accuracy(frames, &s);
    eprintln!(
        "15% random colours: points {:.4} recall {:.4} precision {:.4} vertices {vertices:.4}",
        sc.accuracy(),
        sc.skin_recall(),
        sc.skin_precision()
    );
    assert!(sc.accuracy() > 0.97, "{sc:?}");
    assert!(sc.skin_precision() > 0.97, "{sc:?}");
    assert!(vertices > 0.97, "{vertices}");
    // Without the smoothing, vertex labels follow the noise more.
    let mut unsmoothed = options.clone();
    unsmoothed.mrf.smoothness = 0.0;
    unsmoothed.mrf.temporal = 0.0;
    let raw = segment_sequence(&input, &alignments, default_model(), &unsmoothed).unwrap();
    assert!(vertex_accuracy(frames, &raw) < vertices);
}

#[test]
fn a_hand_the_alignment_lost_is_skin_by_its_colour() {
    // Frame 1's alignment leaves its right hand 30 cm in front of the scan's (as a wide
    // skirt's all-skin alignment can): the scan's hand is out of the alignment's reach, so no
    // vertex speaks for it, and its own colour makes it skin.
    let model = default_model();
    let frames = sequence(2);
    let (input, mut alignments) = inputs(frames);
    let parts = &model.data().parts;
    let mut lost: Vec<DVec3> = frames[1].body.clone();
    for (p, part) in lost.iter_mut().zip(parts) {
        if *part == bodyfuse::model::Part::RightHand {
            p.z += 0.3;
        }
    }
    alignments[1] = &lost;
    let s = segment_sequence(&input, &alignments, model, &SegmentOptions::default()).unwrap();
    // Each scan point's nearest vertex of the true body and of the alignment that lost the hand.
    let points = &frames[1].scan.positions;
    let nearest = |vertices: &[DVec3]| {
        let mut found = vec![None; points.len()];
        VertexIndex::new(vertices)
            .unwrap()
            .nearest_vertices(points, &mut found);
        found.into_iter().map(|n| n.unwrap()).collect::<Vec<_>>()
    };
    let (on_body, on_lost) = (nearest(&frames[1].body), nearest(&lost));
    // The scan's right-hand skin points: nearest to a right-hand vertex of the true body.
    let hand: Vec<usize> = (0..points.len())
        .filter(|&i| frames[1].scan.labels[i] == bodyfuse::synth::scanner::PointLabel::Skin as u8)
        .filter(|&i| parts[on_body[i].vertex as usize] == bodyfuse::model::Part::RightHand)
        .collect();
    assert!(hand.len() > 50, "{} hand points", hand.len());
    // Those out of the alignment's reach (farther than 5 cm from every vertex of it).
    let out_of_reach: Vec<usize> = hand
        .iter()
        .copied()
        .filter(|&i| on_lost[i].distance_squared > 0.05 * 0.05)
        .collect();
    let skin = out_of_reach
        .iter()
        .filter(|&&i| s.point_labels[1][i] == Label::Skin)
        .count();
    eprintln!(
        "{} hand points, {} out of reach, {skin} of those skin",
        hand.len(),
        out_of_reach.len()
    );
    assert!(2 * out_of_reach.len() > hand.len());
    assert!(skin as f64 > 0.95 * out_of_reach.len() as f64);
    // The rest of the frame is labelled as well as before.
    let sc = SegmentationScore::of(&s.point_labels[1], &frames[1].scan.labels);
    assert!(sc.accuracy() > 0.98 && sc.skin_precision() > 0.97, "{sc:?}");
}

#[test]
fn a_frame_without_colour_takes_its_neighbours_labels() {
    let frames = sequence(1);
    let (mut input, alignments) = inputs(frames);
    input[1].colours = None;
    let s = segment_sequence(
        &input,
        &alignments,
        default_model(),
        &SegmentOptions::default(),
    )
    .unwrap();
    assert_eq!(s.mode, SegmentMode::Colour);
    let agree = |a: &[Label], b: &[Label]| {
        a.iter().zip(b).filter(|(x, y)| x == y).count() as f64 / a.len() as f64
    };
    assert!(agree(&s.vertex_labels[1], &s.vertex_labels[0]) > 0.95);
    assert!(agree(&s.vertex_labels[1], &s.vertex_labels[2]) > 0.95);
    let sc = SegmentationScore::of(&s.point_labels[1], &frames[1].scan.labels);
    assert!(sc.accuracy() > 0.9, "{sc:?}");
}

#[test]
fn deterministic() {
    let frames = sequence(3);
    let (input, alignments) = inputs(frames);
    let options = SegmentOptions::default();
    let a = segment_sequence(&input, &alignments, default_model(), &options).unwrap();
    let b = segment_sequence(&input, &alignments, default_model(), &options).unwrap();
    assert_eq!(a.point_labels, b.point_labels);
    assert_eq!(a.vertex_labels, b.vertex_labels);
    assert_eq!(a.vertex_confidence, b.vertex_confidence);
    assert_eq!(a.appearance, b.appearance);
}

#[test]
fn all_cloth_without_colour_or_on_request() {
    let model = default_model();
    let rest = &model.data().template;
    let points: Vec<DVec3> = rest
        .iter()
        .step_by(7)
        .map(|p| *p + DVec3::Z * 0.002)
        .collect();
    let rgb = vec![[200u8, 150, 120]; points.len()];
    let alignments = [rest.as_slice(), rest.as_slice()];
    let plain = [
        FrameColours {
            points: &points,
            colours: None,
        },
        FrameColours {
            points: &[],
            colours: None,
        },
    ];
    let s = segment_sequence(&plain, &alignments, model, &SegmentOptions::default()).unwrap();
    assert_eq!(s.mode, SegmentMode::AllCloth(AllClothReason::NoColour));
    assert!(s.is_all_cloth() && s.appearance.is_none());
    assert_eq!(s.point_labels[0], vec![Label::Cloth; points.len()]);
    assert!(s.point_labels[1].is_empty());
    assert_eq!(s.cloth_vertices(0).len(), model.n_vertices());
    assert!(s.point_vertices.iter().all(|v| v.is_empty()));
    let coloured = [
        FrameColours {
            points: &points,
            colours: Some(Colours::Rgb(&rgb)),
        },
        plain[1],
    ];
    let options = SegmentOptions {
        all_cloth: true,
        ..SegmentOptions::default()
    };
    let s = segment_sequence(&coloured, &alignments, model, &options).unwrap();
    assert_eq!(s.mode, SegmentMode::AllCloth(AllClothReason::Requested));
    assert!(s.point_labels[0].iter().all(|l| l.is_cloth()));
    // Colours, but no point near the face or hands: no skin model.
    let far: Vec<DVec3> = points.iter().map(|p| *p + DVec3::X * 5.0).collect();
    let away = [
        FrameColours {
            points: &far,
            colours: Some(Colours::Rgb(&rgb)),
        },
        plain[1],
    ];
    let s = segment_sequence(&away, &alignments, model, &SegmentOptions::default()).unwrap();
    assert!(s.is_all_cloth());
}

#[test]
fn bad_input_is_an_error() {
    let model = default_model();
    let rest = model.data().template.as_slice();
    let points = [DVec3::ZERO, DVec3::Y];
    let frame = FrameColours {
        points: &points,
        colours: None,
    };
    let options = SegmentOptions::default();
    let run = |frames: &[FrameColours], alignments: &[&[DVec3]], options: &SegmentOptions| {
        segment_sequence(frames, alignments, model, options).unwrap_err()
    };
    assert_eq!(run(&[], &[], &options), SegmentError::NoFrames);
    assert!(matches!(
        run(&[frame, frame], &[rest], &options),
        SegmentError::AlignmentCount { .. }
    ));
    assert!(matches!(
        run(&[frame], &[&rest[..100]], &options),
        SegmentError::AlignmentSize { frame: 0, .. }
    ));
    let rgb = [[1u8, 2, 3]];
    let short = FrameColours {
        points: &points,
        colours: Some(Colours::Rgb(&rgb)),
    };
    assert!(matches!(
        run(&[frame, short], &[rest, rest], &options),
        SegmentError::ColourCount { frame: 1, .. }
    ));
    let mut broken = rest.to_vec();
    broken[5] = DVec3::NAN;
    assert!(matches!(
        run(&[frame], &[&broken], &options),
        SegmentError::Alignment { frame: 0, .. }
    ));
    let mut bad = options.clone();
    bad.mrf.smoothness = -1.0;
    assert!(matches!(
        run(&[frame], &[rest], &bad),
        SegmentError::Option(_)
    ));
    let mut bad = options.clone();
    bad.appearance.skin_components = 0;
    assert!(matches!(
        run(&[frame], &[rest], &bad),
        SegmentError::Option(_)
    ));
    // Errors read as sentences.
    let e = run(&[frame], &[&rest[..100]], &options);
    assert!(e.to_string().contains("100 vertices"), "{e}");
}
