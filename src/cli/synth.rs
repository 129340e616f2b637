//! `bodyfuse synth`: writes a synthetic clothed scan sequence with its ground truth (the layout
//! of `docs/synthetic-data.md`), and optionally a PNG preview.

use bodyfuse::model::default_model::default_model;
use bodyfuse::preview::{contact_sheet, encode_png, View};
use bodyfuse::synth::files::{body_ply, labels_bin, scan_ply};
use bodyfuse::synth::scanner::{PointLabel, ScannerConfig};
use bodyfuse::synth::{Generator, SynthConfig, SynthFrame};
use clap::Args;
use glam::DVec3;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `bodyfuse synth`.
#[derive(Args)]
pub struct SynthArgs {
    /// Output folder (created; existing files of the same names are overwritten).
    #[arg(short, long)]
    output: PathBuf,
    /// Subject: male-average, male-tall, male-heavy, female-average, female-petite,
    /// female-curvy, or random (drawn from the seed).
    #[arg(long, default_value = "male-average")]
    subject: String,
    /// Outfit: shortlong (t-shirt, long pants), soccer (jersey, shorts, socks), skirt, minimal.
    #[arg(long, default_value = "shortlong")]
    outfit: String,
    /// Motion: hips, shoulders_mill, tilt_twist_left, atu_squat.
    #[arg(long, default_value = "hips")]
    motion: String,
    /// Number of frames.
    #[arg(long, default_value_t = 10)]
    frames: usize,
    /// Frame rate; without it the frames are spread evenly over one performance of the motion.
    #[arg(long)]
    fps: Option<f64>,
    /// Points per frame.
    #[arg(long, default_value_t = 150_000)]
    points: usize,
    /// Depth noise standard deviation (mm).
    #[arg(long, default_value_t = 1.0)]
    noise: f64,
    /// Seed of everything random (same seed, same bytes).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Write meshes (the visible clothed surface's triangles) instead of point clouds.
    #[arg(long)]
    mesh: bool,
    /// Also write preview.png: front and side views of a few frames.
    #[arg(long)]
    preview: bool,
}

fn write(path: &Path, bytes: &[u8]) -> Result<(), String> {
    std::fs::write(path, bytes).map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// Generates and writes the sequence.
pub fn run(args: &SynthArgs) -> Result<(), String> {
    let model = default_model();
    let config = SynthConfig {
        subject: args.subject.clone(),
        outfit: args.outfit.clone(),
        motion: args.motion.clone(),
        frames: args.frames,
        fps: args.fps,
        scanner: ScannerConfig {
            points: args.points,
            noise: args.noise / 1000.0,
            ..ScannerConfig::default()
        },
        mesh: args.mesh,
        seed: args.seed,
    };
    let generator = Generator::new(model, config).map_err(|e| e.to_string())?;
    let gt = args.output.join("gt");
    std::fs::create_dir_all(&gt).map_err(|e| format!("cannot create {}: {e}", gt.display()))?;
    let comment = format!(
        "bodyfuse synth: subject {}, outfit {}, motion {}, seed {}",
        generator.subject().spec.name,
        generator.outfit().name,
        generator.motion().name,
        args.seed
    );
    write(
        &gt.join("body_tpose.ply"),
        &body_ply(
            generator.rest_body(),
            generator.triangles(),
            "ground-truth body T_GT, rest pose (theta = 0)",
        ),
    )?;
    let n = generator.frame_count();
    let preview_frames: Vec<usize> = if n <= 4 {
        (0..n).collect()
    } else {
        (0..4).map(|i| i * n / 4).collect()
    };
    let mut previews: Vec<SynthFrame> = Vec::new();
    let mut truths = Vec::with_capacity(n);
    let start = Instant::now();
    for k in 0..n {
        let frame = generator.frame(k);
        write(
            &args.output.join(format!("{}.ply", frame.stem)),
            &scan_ply(&frame.scan, &comment),
        )?;
        write(
            &gt.join(format!("{}.body.ply", frame.stem)),
            &body_ply(
                &frame.body,
                generator.triangles(),
                "ground-truth body, posed",
            ),
        )?;
        write(
            &gt.join(format!("{}.labels.bin", frame.stem)),
            &labels_bin(&frame.scan),
        )?;
        truths.push(generator.frame_truth(&frame));
        eprintln!(
            "synth: frame {}/{n} {} ({} points, {:.1} s)",
            k + 1,
            frame.stem,
            frame.scan.positions.len(),
            start.elapsed().as_secs_f64()
        );
        if args.preview && preview_frames.contains(&k) {
            previews.push(frame);
        }
    }
    let truth = generator.truth(truths);
    let json = serde_json::to_string_pretty(&truth).map_err(|e| e.to_string())?;
    write(&gt.join("truth.json"), json.as_bytes())?;
    if args.preview {
        let sets: Vec<_> = previews
            .iter()
            .map(|f| (f.scan.positions.as_slice(), f.scan.colours.as_slice()))
            .collect();
        // Frame on the subject (skin and cloth points), not the floor or the outliers.
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for f in &previews {
            for (p, &l) in f.scan.positions.iter().zip(&f.scan.labels) {
                if l <= PointLabel::Cloth as u8 {
                    lo = lo.min(*p);
                    hi = hi.max(*p);
                }
            }
        }
        let sheet = contact_sheet(&sets, &[View::Front, View::Side], 320, (lo, hi));
        let path = args.output.join("preview.png");
        write(&path, &encode_png(&sheet))?;
        eprintln!("synth: wrote {}", path.display());
    }
    eprintln!(
        "synth: wrote {n} frames of {} to {}",
        generator.sequence_name(),
        args.output.display()
    );
    Ok(())
}
