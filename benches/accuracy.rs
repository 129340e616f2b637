//! Accuracy and speed of the sequence pipeline (section 4) on synthetic sequences with ground
//! truth, the paper's Table 1 for this project: per outfit x motion, the registration error
//! (section 6.2, mm) of single-frame fits (4.1), a model-only baseline (shape and pose
//! parameters only, per frame), the fusion shape (Eq. 7, posed with each frame's tracked pose as
//! Table 1's "fusion mesh"; its canonical-pose error is in the JSON) and the detailed shapes
//! (Eq. 8), with colour (the pipeline's skin/cloth segmentation) and without (all cloth); the
//! single-frame and model-only columns use the synthetic ground-truth labels (section 4.1 alone);
//! plus seconds per stage and peak memory.
//!
//! `cargo bench --bench accuracy -- [--quick] [--outfits a,b] [--motions a,b] [--frames N]
//! [--points P] [--threads N] [--seed S] [--no-single] [--no-colour] [--no-all-cloth] [--keep-floor]
//! [--footwear auto|shoes|barefoot] [--restart never|poor|helping|always] [--no-recovery] [--no-pose-restart] [--pose-guard off|all-cloth|always] [--pose-guard-weight W]
//! [--pose-guard-slack METRES] [--alignment-rounds N]
//! [--restart-facings N] [--restart-coarse-iterations N] [--model-only-points N] [--model-only-iterations N]
//! [--shape-inertia W] [--fusion-fit W] [--poses-fit W] [--fusion-shape-prior W]
//! [--fusion-skin-consistency MM] [--fusion-beta auto|fitted|poses] [--tracking-coupling W]
//! [--json PATH]`
//! Defaults: every outfit and motion, 30 frames of 150,000 points, one thread. `--quick`:
//! soccer and shortlong, hips, 8 frames of 30,000 points. `--no-colour` / `--no-all-cloth`: skip
//! the run with colour / all cloth (the seconds columns then come from the other). `--keep-floor`: fit the scans' floor
//! points (as cloth) instead of dropping them. `--restart`: when a frame's alignment also starts
//! from the automatic initialisation (`AlignmentOptions::restart`; default `helping`: after a
//! restart that lost by over 2 %, the next waits until the start energy rises over 1.02 times
//! the previous frame's; `always`: every frame; `poor`: only when the start from the previous
//! pose leaves under 95 % within 30 mm or a median over 6 mm). `--no-recovery`: no pose-only start after a large pose change
//! (`AlignmentOptions::recovery`). `--no-pose-restart`: the model-only poses fitted from the
//! alignment alone (`PoseOptions::restart`). `--pose-guard`: where the pose steps are kept on the scan (`PipelineOptions::pose_guard`;
//! default `all-cloth`: in steps without skin points). The table goes to stdout, the JSON to
//! `$CARGO_TARGET_DIR/accuracy.json` (or `target/`).

#[path = "../tests/pipeline_common/mod.rs"]
mod common;

use bodyfuse::fit::{AgreementLimits, Footwear, SingleFrameOptions};
use bodyfuse::model::default_model::default_model;
use bodyfuse::model::BodyModel;
use bodyfuse::pipeline::segmentation::default_segmenter;
use bodyfuse::pipeline::{
    fit_sequence_with, FusionBeta, NoPipelineProgress, PipelineOptions, Restart, SequenceResult,
    StageTimings,
};
use bodyfuse::synth::motion::MOTIONS;
use bodyfuse::synth::outfit::OUTFITS;
use common::{fusion_posed_mm, score, single_frame_errors, synthetic, Synthetic};
use serde_json::json;
use std::time::Instant;

struct Args {
    outfits: Vec<String>,
    motions: Vec<String>,
    frames: usize,
    points: usize,
    threads: usize,
    seed: u64,
    single: bool,
    /// Run the pipeline with colour, the segmentation's labels (`--no-colour`: all cloth only).
    colour: bool,
    /// Run the all-cloth pipeline (`--no-all-cloth`: with colour only).
    all_cloth: bool,
    keep_floor: bool,
    footwear: Footwear,
    restart: Option<String>,
    recovery: bool,
    pose_restart: bool,
    pose_guard: Option<String>,
    pose_guard_weight: Option<f64>,
    pose_guard_slack: Option<f64>,
    alignment_rounds: Option<usize>,
    restart_facings: Option<usize>,
    restart_coarse_iterations: Option<usize>,
    shape_inertia: Option<f64>,
    fusion_fit: Option<f64>,
    poses_fit: Option<f64>,
    fusion_shape_prior: Option<f64>,
    fusion_skin_consistency: Option<f64>,
    fusion_beta: FusionBeta,
    tracking_coupling: Option<f64>,
    model_only_iterations: Option<usize>,
    model_only_points: Option<usize>,
    json: std::path::PathBuf,
}

fn parse_args() -> Args {
    let target = std::env::var("CARGO_TARGET_DIR").unwrap_or_else(|_| "target".into());
    let mut a = Args {
        outfits: OUTFITS.iter().map(|s| s.to_string()).collect(),
        motions: MOTIONS.iter().map(|s| s.to_string()).collect(),
        frames: 30,
        points: 150_000,
        threads: 1,
        seed: 0,
        single: true,
        colour: true,
        all_cloth: true,
        keep_floor: false,
        footwear: Footwear::Auto,
        restart: None,
        recovery: true,
        pose_restart: true,
        pose_guard: None,
        pose_guard_weight: None,
        pose_guard_slack: None,
        alignment_rounds: None,
        restart_facings: None,
        restart_coarse_iterations: None,
        shape_inertia: None,
        fusion_fit: None,
        poses_fit: None,
        fusion_shape_prior: None,
        fusion_skin_consistency: None,
        fusion_beta: FusionBeta::Auto,
        tracking_coupling: None,
        model_only_iterations: None,
        model_only_points: None,
        json: std::path::Path::new(&target).join("accuracy.json"),
    };
    let list = |s: String| s.split(',').map(|x| x.trim().to_string()).collect();
    let mut it = std::env::args().skip(1);
    while let Some(arg) = it.next() {
        let mut value = || it.next().unwrap_or_else(|| panic!("{arg} needs a value"));
        match arg.as_str() {
            "--bench" => {}
            "--quick" => {
                a.outfits = vec!["soccer".into(), "shortlong".into()];
                a.motions = vec!["hips".into()];
                a.frames = 8;
                a.points = 30_000;
            }
            "--outfits" => a.outfits = list(value()),
            "--motions" => a.motions = list(value()),
            "--frames" => a.frames = value().parse().expect("--frames N"),
            "--points" => a.points = value().parse().expect("--points P"),
            "--threads" => a.threads = value().parse().expect("--threads N"),
            "--seed" => a.seed = value().parse().expect("--seed S"),
            "--no-single" => a.single = false,
            "--no-all-cloth" => a.all_cloth = false,
            "--no-colour" => a.colour = false,
            "--keep-floor" => a.keep_floor = true,
            "--footwear" => a.footwear = value().parse().unwrap_or_else(|e| panic!("{e}")),
            "--restart" => a.restart = Some(value()),
            "--no-recovery" => a.recovery = false,
            "--no-pose-restart" => a.pose_restart = false,
            "--pose-guard" => a.pose_guard = Some(value()),
            "--pose-guard-weight" => a.pose_guard_weight = Some(value().parse().expect("W")),
            "--pose-guard-slack" => a.pose_guard_slack = Some(value().parse().expect("metres")),
            "--alignment-rounds" => a.alignment_rounds = Some(value().parse().expect("N")),
            "--restart-facings" => a.restart_facings = Some(value().parse().expect("N")),
            "--restart-coarse-iterations" => {
                a.restart_coarse_iterations = Some(value().parse().expect("N"))
            }
            "--shape-inertia" => a.shape_inertia = Some(value().parse().expect("W")),
            "--fusion-fit" => a.fusion_fit = Some(value().parse().expect("W")),
            "--poses-fit" => a.poses_fit = Some(value().parse().expect("W")),
            "--fusion-shape-prior" => a.fusion_shape_prior = Some(value().parse().expect("W")),
            "--fusion-skin-consistency" => {
                a.fusion_skin_consistency = Some(value().parse().expect("millimetres"))
            }
            "--fusion-beta" => a.fusion_beta = value().parse().unwrap_or_else(|e| panic!("{e}")),
            "--tracking-coupling" => a.tracking_coupling = Some(value().parse().expect("W")),
            "--model-only-iterations" => {
                a.model_only_iterations = Some(value().parse().expect("N"))
            }
            "--model-only-points" => a.model_only_points = Some(value().parse().expect("N")),
            "--json" => a.json = value().into(),
            other => panic!("unknown argument {other}"),
        }
    }
    a
}

/// Per frame: the single-frame fit's error and its model-only stage's error (mm).
/// The fit drops the floor itself unless `keep_floor` (the points stay aligned with the labels).
fn single_frames(model: &BodyModel, truth: &Synthetic, args: &Args) -> Vec<(f64, f64)> {
    let mut options = SingleFrameOptions {
        footwear: args.footwear,
        ..SingleFrameOptions::default()
    };
    if args.keep_floor {
        options.floor_detection = None;
    }
    single_frame_errors(model, truth, &options)
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v
        .filter(|x| x.is_finite())
        .fold((0.0, 0), |(s, n), x| (s + x, n + 1));
    if n == 0 {
        f64::NAN
    } else {
        s / n as f64
    }
}

fn timings_json(t: &StageTimings, frames: usize) -> serde_json::Value {
    let n = frames.max(1) as f64;
    json!({
        "input_s": t.input, "alignment_s": t.alignment, "alignment_per_frame_s": t.alignment / n,
        "segmentation_s": t.segmentation, "poses_s": t.poses, "fusion_scan_s": t.fusion_scan,
        "fusion_shape_s": t.fusion_shape, "tracking_s": t.tracking,
        "tracking_per_frame_s": t.tracking / n, "total_s": t.total,
    })
}

/// Per frame, how its cloth alignment was started (`AlignmentStart::name`) and its seconds.
fn alignment_starts(result: &SequenceResult) -> Vec<serde_json::Value> {
    result
        .frames
        .iter()
        .map(|f| match &f.alignment {
            Some(a) => json!({"start": a.start.kind.name(), "seconds": a.seconds}),
            None => serde_json::Value::Null,
        })
        .collect()
}

fn peak_memory_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

/// One run of the pipeline on `truth` (with colour, or all cloth), logged to stderr: the frames
/// it fitted and its entry in the JSON report.
fn run_row(
    model: &BodyModel,
    truth: &Synthetic,
    all_cloth: bool,
    args: &Args,
) -> (usize, serde_json::Value) {
    let (result, scores, canonical) = run_pipeline(model, truth, all_cloth, args);
    let mode = if all_cloth {
        "all cloth".to_string()
    } else {
        format!("colour ({})", result.segmentation_mode)
    };
    eprintln!(
        "  {mode}: fusion {:.2} mm (canonical {:.2}), detailed {:.2} mm ({:.0} s)",
        scores.fusion_mm, canonical, scores.detailed_mm, result.timings.total
    );
    let fitted = result.fitted().count();
    let mut row = json!({"fusion_mm": scores.fusion_mm, "fusion_canonical_mm": canonical,
        "detailed_mm": scores.detailed_mm,
        "fusion_beta_held": result.fusion_shape.beta_held,
        "per_frame_mm": scores.frames.iter().map(|f| f.1).collect::<Vec<_>>(),
        "timings": timings_json(&result.timings, fitted),
        "alignment_starts": alignment_starts(&result),
        "warnings": result.warnings});
    if !all_cloth {
        row["segmentation"] = json!(result.segmentation_mode);
        row["skin_fraction"] = json!(result.skin_fraction);
        row["leg_skin_fraction"] = json!(result.fusion_shape.leg_skin_fraction);
    }
    (fitted, row)
}

fn run_pipeline(
    model: &BodyModel,
    truth: &Synthetic,
    all_cloth: bool,
    args: &Args,
) -> (SequenceResult, common::Scores, f64) {
    let mut options = PipelineOptions {
        footwear: args.footwear,
        ..PipelineOptions::default()
    };
    if args.keep_floor {
        options.floor = None;
    }
    match args.restart.as_deref() {
        None | Some("helping") => {}
        Some("always") => options.alignment.restart = Restart::Always,
        Some("never") => options.alignment.restart = Restart::Never,
        Some("poor") => {
            options.alignment.restart = Restart::WhenPoor(AgreementLimits {
                max_median_distance: 0.006,
                min_coverage: 0.95,
                near: 0.03,
                min_joint_coverage: 0.0,
            })
        }
        Some(other) => panic!("--restart never|poor|helping|always, not {other}"),
    }
    options.poses.restart = args.pose_restart;
    if !args.recovery {
        options.alignment.recovery = None;
    }
    match args.pose_guard.as_deref() {
        None | Some("all-cloth") => {}
        Some("off") => options.pose_guard.weight = 0.0,
        Some("always") => options.pose_guard.without_skin_only = false,
        Some(other) => panic!("--pose-guard off|all-cloth|always, not {other}"),
    }
    if let Some(w) = args.pose_guard_weight {
        options.pose_guard.weight = w;
    }
    if let Some(s) = args.pose_guard_slack {
        options.pose_guard.slack = s;
    }
    if let Some(n) = args.alignment_rounds {
        options.alignment.rounds = n;
    }
    if let Some(n) = args.restart_facings {
        options.alignment.restart_facings = n;
    }
    if let Some(n) = args.restart_coarse_iterations {
        options.alignment.restart_coarse_iterations = n;
    }
    if let Some(w) = args.fusion_fit {
        options.fusion.fit_weight = Some(w);
    }
    if let Some(w) = args.fusion_shape_prior {
        options.fusion.shape_prior = Some(w);
    }
    if let Some(w) = args.poses_fit {
        options.poses.fit_weight = Some(w);
    }
    if let Some(mm) = args.fusion_skin_consistency {
        options.fusion.skin_consistency = mm * 1e-3;
    }
    options.fusion.beta = args.fusion_beta;
    if let Some(w) = args.tracking_coupling {
        options.tracking.coupling_scale = w;
    }
    if let Some(w) = args.shape_inertia {
        options.alignment.shape_inertia = w;
    }
    if let Some(n) = args.model_only_iterations {
        options.alignment.model_only_solver.max_iterations = n;
    }
    if let Some(n) = args.model_only_points {
        options.alignment.model_only_points = n;
    }
    let mut seg = default_segmenter(all_cloth);
    let result = fit_sequence_with(
        model,
        truth.sequence(),
        &options,
        seg.as_mut(),
        &mut NoPipelineProgress,
    )
    .expect("the pipeline fits a synthetic sequence");
    let mut s = score(model, &result, truth);
    let canonical = s.fusion_mm;
    s.fusion_mm = fusion_posed_mm(model, &result, truth);
    (result, s, canonical)
}

fn main() {
    let args = parse_args();
    rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads)
        .build_global()
        .expect("thread pool");
    let model = default_model();
    let started = Instant::now();
    let mut rows = Vec::new();
    eprintln!(
        "accuracy: {} outfits x {} motions, {} frames of {} points, {} thread(s)",
        args.outfits.len(),
        args.motions.len(),
        args.frames,
        args.points,
        args.threads
    );
    for outfit in &args.outfits {
        for motion in &args.motions {
            let t = Instant::now();
            let truth = synthetic(model, outfit, motion, args.frames, args.points, args.seed);
            let synth_s = t.elapsed().as_secs_f64();
            eprintln!("{outfit}/{motion}: synthesised in {synth_s:.1} s");
            let colour = args.colour.then(|| run_row(model, &truth, false, &args));
            let all_cloth = args.all_cloth.then(|| run_row(model, &truth, true, &args));
            let (single, model_only) = if args.single {
                let t = Instant::now();
                let s = single_frames(model, &truth, &args);
                let r = (mean(s.iter().map(|x| x.0)), mean(s.iter().map(|x| x.1)));
                eprintln!(
                    "  single-frame {:.2} mm, model-only {:.2} mm ({:.0} s)",
                    r.0,
                    r.1,
                    t.elapsed().as_secs_f64()
                );
                r
            } else {
                (f64::NAN, f64::NAN)
            };
            // Frames fitted by the colour run, or by the all-cloth run without one.
            let fitted = colour.as_ref().or(all_cloth.as_ref()).map_or(0, |r| r.0);
            rows.push(json!({
                "outfit": outfit, "motion": motion, "frames": args.frames, "points": args.points,
                "fitted_frames": fitted,
                "skipped_frames": args.frames - fitted,
                "single_frame_mm": single, "model_only_mm": model_only,
                "colour": colour.map(|r| r.1),
                "all_cloth": all_cloth.map(|r| r.1),
                "synth_s": synth_s,
            }));
        }
    }
    let table = render_table(&rows);
    print!("{table}");
    let report = json!({
        "benchmark": "bodyfuse accuracy (synthetic sequences, paper section 6.2 metric)",
        "frames": args.frames, "points": args.points, "threads": args.threads, "seed": args.seed,
        "keep_floor": args.keep_floor, "colour": args.colour, "all_cloth": args.all_cloth, "footwear": args.footwear.name(), "restart": args.restart, "recovery": args.recovery, "pose_restart": args.pose_restart,
        "pose_guard": args.pose_guard,
        "pose_guard_weight": args.pose_guard_weight, "pose_guard_slack": args.pose_guard_slack,
        "alignment_rounds": args.alignment_rounds, "restart_facings": args.restart_facings,
        "restart_coarse_iterations": args.restart_coarse_iterations,
        "shape_inertia": args.shape_inertia,
        "fusion_fit": args.fusion_fit,
        "poses_fit": args.poses_fit,
        "fusion_shape_prior": args.fusion_shape_prior,
        "fusion_skin_consistency_mm": args.fusion_skin_consistency,
        "fusion_beta": args.fusion_beta.name(),
        "tracking_coupling": args.tracking_coupling,
        "model_only_iterations": args.model_only_iterations,
        "model_only_points": args.model_only_points,
        "rows": rows, "table": table,
        "wall_s": started.elapsed().as_secs_f64(),
        "peak_memory_mb": peak_memory_mb(),
    });
    if let Some(dir) = args.json.parent() {
        let _ = std::fs::create_dir_all(dir);
    }
    std::fs::write(&args.json, serde_json::to_string_pretty(&report).unwrap())
        .expect("write the JSON report");
    eprintln!(
        "wrote {} ({:.0} s, peak memory {:.0} MB)",
        args.json.display(),
        started.elapsed().as_secs_f64(),
        peak_memory_mb().unwrap_or(f64::NAN)
    );
}

/// Table 1 of the paper, for these sequences: errors in mm, then seconds per stage.
fn render_table(rows: &[serde_json::Value]) -> String {
    use std::fmt::Write;
    let f = |v: &serde_json::Value| v.as_f64().unwrap_or(f64::NAN);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<28} {:>8} {:>8} | {:>8} {:>8} | {:>8} {:>8} | {:>6} {:>7} {:>6} {:>6}",
        "registration error (mm)",
        "single",
        "model",
        "fusion",
        "detail",
        "fusion",
        "detail",
        "align",
        "fusion",
        "track",
        "total"
    );
    let _ = writeln!(
        s,
        "{:<28} {:>8} {:>8} | {:>17} | {:>17} | {:>29}",
        "outfit / motion", "frame", "only", "colour", "all cloth", "seconds (colour or all cloth)"
    );
    let mut sums = std::collections::BTreeMap::<String, Vec<[f64; 6]>>::new();
    for r in rows {
        let g = &r["colour"];
        let c = &r["all_cloth"];
        let t = if g.is_null() {
            &c["timings"]
        } else {
            &g["timings"]
        };
        let v = [
            f(&r["single_frame_mm"]),
            f(&r["model_only_mm"]),
            f(&g["fusion_mm"]),
            f(&g["detailed_mm"]),
            f(&c["fusion_mm"]),
            f(&c["detailed_mm"]),
        ];
        let _ = writeln!(
            s,
            "{:<28} {:>8.2} {:>8.2} | {:>8.2} {:>8.2} | {:>8.2} {:>8.2} | {:>6.2} {:>7.1} {:>6.2} {:>6.0}",
            format!("{} / {}", r["outfit"].as_str().unwrap_or(""), r["motion"].as_str().unwrap_or("")),
            v[0], v[1], v[2], v[3], v[4], v[5],
            f(&t["alignment_per_frame_s"]), f(&t["fusion_shape_s"]),
            f(&t["tracking_per_frame_s"]), f(&t["total_s"])
        );
        sums.entry(r["outfit"].as_str().unwrap_or("").to_string())
            .or_default()
            .push(v);
    }
    for (outfit, vs) in &sums {
        let m = |i: usize| mean(vs.iter().map(|v| v[i]));
        let _ = writeln!(
            s,
            "{:<28} {:>8.2} {:>8.2} | {:>8.2} {:>8.2} | {:>8.2} {:>8.2} |",
            format!("{outfit}: average"),
            m(0),
            m(1),
            m(2),
            m(3),
            m(4),
            m(5)
        );
    }
    s
}
