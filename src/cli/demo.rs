//! `bodyfuse demo`: the whole story on the embedded defaults: a synthetic clothed sequence with
//! its ground truth (`synth`), the sequence pipeline (`fit`, section 4), and the paper's
//! registration error (`eval`, section 6.2), printed as a table.

use super::eval::EvalArgs;
use super::fit::FitArgs;
use super::synth::SynthArgs;
use bodyfuse::io::convention::Choice;
use bodyfuse::pipeline::FrameSelection;
use clap::{Args, Parser};
use std::path::PathBuf;

/// Arguments of `bodyfuse demo`.
#[derive(Args)]
pub struct DemoArgs {
    /// Folder for the sequence (`DIR/scans`) and the fit (`DIR/fit`).
    #[arg(short, long, default_value = "bodyfuse-demo")]
    output: PathBuf,
    /// Frames of the synthetic sequence.
    #[arg(long, default_value_t = 10)]
    frames: usize,
    /// Points per scan.
    #[arg(long, default_value_t = 150_000)]
    points: usize,
    /// Outfit (shortlong, soccer, skirt, minimal).
    #[arg(long, default_value = "shortlong")]
    outfit: String,
    /// Motion (hips, shoulders_mill, tilt_twist_left, atu_squat).
    #[arg(long, default_value = "hips")]
    motion: String,
    /// Worker threads for independent frames (default: every core).
    #[arg(long)]
    threads: Option<usize>,
    /// Fit with every point as cloth, ignoring the scans' colours.
    #[arg(long)]
    all_cloth: bool,
}

/// The other subcommands' arguments, parsed from words (their fields are their own).
#[derive(Parser)]
struct Synth {
    #[command(flatten)]
    args: SynthArgs,
}

#[derive(Parser)]
struct Eval {
    #[command(flatten)]
    args: EvalArgs,
}

/// Runs synth, fit and eval.
pub fn run(args: &DemoArgs) -> Result<(), String> {
    let scans = args.output.join("scans");
    let fitted = args.output.join("fit");
    let path = |p: &PathBuf| p.to_string_lossy().into_owned();
    eprintln!(
        "demo: synthesising {} frames of {} points ({} / {}) into {}",
        args.frames,
        args.points,
        args.outfit,
        args.motion,
        scans.display()
    );
    let synth = Synth::try_parse_from([
        "synth".to_string(),
        "-o".into(),
        path(&scans),
        "--frames".into(),
        args.frames.to_string(),
        "--points".into(),
        args.points.to_string(),
        "--outfit".into(),
        args.outfit.clone(),
        "--motion".into(),
        args.motion.clone(),
    ])
    .map_err(|e| e.to_string())?;
    super::synth::run(&synth.args)?;
    eprintln!("demo: fitting into {}", fitted.display());
    super::fit::run(&FitArgs {
        inputs: vec![scans.clone()],
        output: fitted.clone(),
        model: None,
        all_cloth: args.all_cloth,
        keep_floor: false,
        footwear: bodyfuse::fit::Footwear::Auto,
        units: Choice::Auto,
        up: Choice::Auto,
        frames: FrameSelection::ALL,
        weights: None,
        shape_inertia: None,
        fusion_fit: None,
        poses_fit: None,
        fusion_shape_prior: None,
        fusion_skin_consistency: None,
        fusion_beta: bodyfuse::pipeline::FusionBeta::Auto,
        no_pose_restart: false,
        tracking_coupling: None,
        threads: args.threads,
        json: false,
    })?;
    eprintln!("demo: evaluating against the ground truth");
    let eval = Eval::try_parse_from([
        "eval".to_string(),
        path(&fitted),
        "--gt".into(),
        path(&scans),
    ])
    .map_err(|e| e.to_string())?;
    super::eval::run(&eval.args)
}
