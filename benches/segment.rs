//! Skin/cloth segmentation at full size: 4 frames of 150k points per outfit, natively and as
//! WebAssembly (`cargo bench --bench segment --target wasm32-wasip1`). Before timing, the
//! accuracy against the synthetic ground truth is printed per outfit, clean and with 10% of the
//! points given random colours.
//!
//! Stand-in alignment: the posed ground-truth body of each frame (the model's topology) plays
//! the alignment the fitting will provide (the naked body, so loose cloth stands off it more
//! than it would off a cloth alignment).

#[path = "../tests/segment_common/mod.rs"]
mod segment_common;

use bodyfuse::eval::{vertex_majority_agreement, SegmentationScore};
use bodyfuse::model::default_model::default_model;
use bodyfuse::segment::{segment_sequence, Colours, FrameColours, SegmentOptions, Segmentation};
use bodyfuse::synth::scanner::ScannerConfig;
use bodyfuse::synth::SynthFrame;
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use glam::DVec3;
use segment_common::{hips_sequence, stray_colours, OUTFITS};

const FRAMES: usize = 4;

/// A full-size sequence (150k points per frame, the generator's default).
fn sequence(outfit: &str, subject: &str) -> Vec<SynthFrame> {
    hips_sequence(outfit, subject, FRAMES, ScannerConfig::default(), 3)
}

fn run(frames: &[SynthFrame], colours: &[Vec<[u8; 3]>]) -> Segmentation {
    let input: Vec<FrameColours> = frames
        .iter()
        .zip(colours)
        .map(|(f, c)| FrameColours {
            points: &f.scan.positions,
            colours: Some(Colours::Rgb(c)),
        })
        .collect();
    let alignments: Vec<&[DVec3]> = frames.iter().map(|f| f.body.as_slice()).collect();
    segment_sequence(
        &input,
        &alignments,
        default_model(),
        &SegmentOptions::default(),
    )
    .expect("valid input")
}

/// Points and vertices scored against the truth (vertices: the majority of their points).
fn report(name: &str, frames: &[SynthFrame], s: &Segmentation) {
    let mut score = SegmentationScore::default();
    let (mut right, mut total) = (0usize, 0usize);
    for (k, f) in frames.iter().enumerate() {
        score.add(&SegmentationScore::of(&s.point_labels[k], &f.scan.labels));
        let (r, t) =
            vertex_majority_agreement(&s.vertex_labels[k], &s.point_vertices[k], &f.scan.labels);
        right += r;
        total += t;
    }
    println!(
        "{name:34} points {:.4}  skin recall {:.4}  skin precision {:.4}  vertices {:.4}  floor as skin {}/{}  outliers as skin {}/{}",
        score.accuracy(),
        score.skin_recall(),
        score.skin_precision(),
        right as f64 / total.max(1) as f64,
        score.floor_as_skin,
        score.floor,
        score.outliers_as_skin,
        score.outliers,
    );
}

fn bench(c: &mut Criterion) {
    println!("accuracy, {FRAMES} frames x 150k points, ground-truth body as the alignment:");
    let mut kept = Vec::new();
    for (outfit, subject) in OUTFITS {
        let frames = sequence(outfit, subject);
        let clean = stray_colours(&frames, 0.0, 77);
        report(
            &format!("{outfit} ({subject})"),
            &frames,
            &run(&frames, &clean),
        );
        let noisy = stray_colours(&frames, 0.1, 77);
        report(
            &format!("{outfit} ({subject}), 10% random"),
            &frames,
            &run(&frames, &noisy),
        );
        if outfit == "shortlong" || outfit == "minimal" {
            kept.push((outfit, frames, clean, noisy));
        }
    }
    for (outfit, frames, clean, noisy) in &kept {
        c.bench_function(&format!("segment {FRAMES} x 150k ({outfit})"), |b| {
            b.iter(|| black_box(run(frames, clean).energy))
        });
        c.bench_function(
            &format!("segment {FRAMES} x 150k ({outfit}, 10% random colours)"),
            |b| b.iter(|| black_box(run(frames, noisy).energy)),
        );
    }
    let (_, frames, _, _) = &kept[0];
    let plain: Vec<FrameColours> = frames
        .iter()
        .map(|f| FrameColours {
            points: &f.scan.positions,
            colours: None,
        })
        .collect();
    let alignments: Vec<&[DVec3]> = frames.iter().map(|f| f.body.as_slice()).collect();
    c.bench_function(&format!("all cloth (no colour) {FRAMES} x 150k"), |b| {
        b.iter(|| {
            black_box(
                segment_sequence(
                    &plain,
                    &alignments,
                    default_model(),
                    &SegmentOptions::default(),
                )
                .map(|s| s.point_labels.len()),
            )
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(5));
    targets = bench
}
criterion_main!(benches);
