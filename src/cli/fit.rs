//! `bodyfuse fit`: the sequence pipeline of section 4 on PLY files or a folder, writing the output
//! folder of DESIGN.md (`fusion_shape.ply`, `fusion_scan.ply`, `frames/`, `result.glb`,
//! `result.json`). Progress (stage, frame, iteration, energy) goes to stderr, as bars on a
//! terminal and plain lines otherwise; bad files are reported by name and skipped; the exit status
//! is non-zero only when nothing could be fitted.

use bodyfuse::fit::Footwear;
use bodyfuse::io::convention::{Choice, Units, UpAxis};
use bodyfuse::io::scan::read_scan;
use bodyfuse::io::sequence::collect_ply_files;
use bodyfuse::model::default_model::default_model;
use bodyfuse::model::{load_model, BodyModel};
use bodyfuse::output::fit_output_files;
use bodyfuse::output::result_json::result_json;
use bodyfuse::pipeline::{
    fit_sequence, parse_weight_overrides, FrameSelection, FrameStatus, FusionBeta, PipelineEvent,
    PipelineOptions, PipelineProgress, PipelineStage, ScanSequence, SequenceResult,
};
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::borrow::Cow;
use std::io::IsTerminal;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

/// Arguments of `bodyfuse fit`.
#[derive(Args, Clone, Debug)]
pub struct FitArgs {
    /// PLY files and/or folders of PLY files (frames in natural order of their names).
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// Output folder (created; files of the same names are overwritten).
    #[arg(short, long)]
    pub output: PathBuf,
    /// A body model file (bodyfuse .glb or SMPL-layout .npz); the embedded default if absent.
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Treat every point as cloth (no skin term), whatever the colours.
    #[arg(long)]
    pub all_cloth: bool,
    /// Keep the points of the floor under each scan (by default a floor plane is found and its
    /// points dropped; kept, they count as cloth).
    #[arg(long)]
    pub keep_floor: bool,
    /// What the feet wear: auto (decided on the first frame from how far the scan stands off
    /// the feet), shoes (the feet keep 15 mm above the floor they stand on: a shoe's unseen sole)
    /// or barefoot (bare feet or socks: they may reach the lowest points).
    #[arg(long, default_value = "auto")]
    pub footwear: Footwear,
    /// Length unit of the files: auto, mm, cm, dm or m.
    #[arg(long, default_value = "auto")]
    pub units: Choice<Units>,
    /// Up axis of the files: auto, y or z.
    #[arg(long, default_value = "auto")]
    pub up: Choice<UpAxis>,
    /// Frames to fit, by position in the sorted list: A:B[:STEP] (B exclusive), e.g. 0:30:2.
    #[arg(long, default_value = "0:")]
    pub frames: FrameSelection,
    /// Objective weights, e.g. skin=100,outside=100,fit=3,coupling=1,prior=0.003 (also floor,
    /// foot_flat).
    #[arg(long)]
    pub weights: Option<String>,
    /// Pull of each frame's body shape toward the previous frame's in the cloth alignment
    /// (default 0: off). For wide garments (skirts, dresses), where the body otherwise grows
    /// frame after frame to fill the garment: 0.1.
    #[arg(long)]
    pub shape_inertia: Option<f64>,
    /// lambda_fit of the fusion shape (Eq. 7; default 1 where the fusion scan has skin points,
    /// whatever `--weights` sets for the per-frame stages; all cloth, the same as those).
    #[arg(long)]
    pub fusion_fit: Option<f64>,
    /// lambda_fit of the per-frame model-only fits whose poses unpose the alignments and whose
    /// mean shape starts the fusion (default 0.3 on frames with skin points, whatever
    /// `--weights` sets for the other per-frame stages; on frames without, the same as those).
    #[arg(long)]
    pub poses_fit: Option<f64>,
    /// Weight of the shape prior |beta|^2 in the fusion shape (Eq. 7; default 1e-4 where some
    /// points are skin and the alignments' mean shape lies within 10 sd of the mean, else 0):
    /// how strongly the body under loose cloth leans toward the shape space's mean.
    #[arg(long)]
    pub fusion_shape_prior: Option<f64>,
    /// Scale in millimetres of the skin points' consistency weight in the fusion shape (Eq. 7;
    /// default 2, 0 = off as in the paper): a skin point of the fusion scan weighs
    /// s^2 / (s^2 + var), var the variance of its unposed position over the frames.
    #[arg(long, value_name = "MM")]
    pub fusion_skin_consistency: Option<f64>,
    /// Where the fusion shape's beta comes from: fitted (Eq. 7 fits it, as in the paper), poses
    /// (it stays the per-frame fits' typical shape, whose legs bend in every frame; Eq. 7 fits the
    /// detailed template alone) or auto (poses where the scans show skin but the legs none, as
    /// in long trousers, or where the alignments do not follow the body, as under a wide skirt;
    /// else fitted).
    #[arg(long, default_value = "auto")]
    pub fusion_beta: FusionBeta,
    /// Fit each frame's model-only pose from its cloth alignment only (by default it is also
    /// fitted from the automatic initialisation, and from the bodies of neighbouring frames that
    /// ended clearly lower, and a clearly lower energy wins; where those win by far on most
    /// frames, as under a wide skirt, `--fusion-beta auto` holds beta).
    #[arg(long)]
    pub no_pose_restart: bool,
    /// lambda_cpl of the tracking (Eq. 8) as a multiple of the coupling weight: how firmly each
    /// frame's detailed body holds to the fusion shape (default 1).
    #[arg(long)]
    pub tracking_coupling: Option<f64>,
    /// Worker threads for independent frames (default: every core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Print result.json on stdout instead of the summary.
    #[arg(long)]
    pub json: bool,
}

/// Shows pipeline events on stderr: one bar per stage on a terminal, plain lines otherwise.
struct Display {
    bar: Option<ProgressBar>,
    tty: bool,
    frames: usize,
}

impl Display {
    fn new() -> Self {
        Self {
            bar: None,
            tty: std::io::stderr().is_terminal(),
            frames: 0,
        }
    }

    fn line(&self, text: &str) {
        match &self.bar {
            Some(bar) => bar.println(text),
            None => eprintln!("{text}"),
        }
    }
}

impl PipelineProgress for Display {
    fn event(&mut self, event: &PipelineEvent) -> ControlFlow<()> {
        match event {
            PipelineEvent::StageStarted { stage, frames } => {
                self.frames = *frames;
                if self.tty && *stage != PipelineStage::Input {
                    let bar = ProgressBar::with_draw_target(
                        Some(*frames as u64),
                        ProgressDrawTarget::stderr(),
                    );
                    bar.set_style(
                        ProgressStyle::with_template(
                            "{prefix:>13} [{bar:30}] {pos}/{len} {elapsed_precise} {msg}",
                        )
                        .expect("a valid template")
                        .progress_chars("=> "),
                    );
                    bar.set_prefix(stage.name());
                    self.bar = Some(bar);
                } else if !self.tty {
                    eprintln!("fit: {stage}: started ({frames} frame(s))");
                }
            }
            PipelineEvent::FrameStarted { stage, frame, name } => {
                if let Some(bar) = &self.bar {
                    bar.set_message(format!("{name}"));
                } else {
                    eprintln!("fit: {stage}: frame {} {name}", frame + 1);
                }
            }
            PipelineEvent::Iteration {
                stage,
                frame,
                step,
                iteration,
                points,
                energies,
            } => {
                let frame = frame.map_or(String::new(), |f| format!(" frame {}", f + 1));
                let step = step.name();
                let text = format!(
                    "{stage}{frame}: {step} iteration {iteration} on {points} points, E = {:.5} (skin {:.4}, outside {:.4}, fit {:.4}, coupling {:.4}, prior {:.4})",
                    energies.total(),
                    energies.skin,
                    energies.outside,
                    energies.fit,
                    energies.coupling,
                    energies.prior
                );
                match &self.bar {
                    Some(bar) => bar.set_message(text),
                    None => eprintln!("fit: {text}"),
                }
            }
            PipelineEvent::FrameFinished {
                stage,
                frame,
                energies,
                seconds,
            } => match &self.bar {
                Some(bar) => bar.inc(1),
                None => eprintln!(
                    "fit: {stage}: frame {} done in {seconds:.2} s, E = {:.5}",
                    frame + 1,
                    energies.total()
                ),
            },
            PipelineEvent::Warning { message, .. } => self.line(&format!("warning: {message}")),
            PipelineEvent::Note { stage, text, .. } => {
                if self.bar.is_none() || *stage == PipelineStage::Input {
                    self.line(&format!("fit: {stage}: {text}"));
                }
            }
            PipelineEvent::StageFinished { stage, seconds } => {
                if let Some(bar) = self.bar.take() {
                    bar.finish_and_clear();
                }
                if *stage != PipelineStage::Input || !self.tty {
                    eprintln!("fit: {stage}: {seconds:.1} s");
                }
            }
        }
        ControlFlow::Continue(())
    }
}

fn load(path: &Option<PathBuf>) -> Result<Cow<'static, BodyModel>, String> {
    match path {
        None => Ok(Cow::Borrowed(default_model())),
        Some(p) => {
            let bytes =
                std::fs::read(p).map_err(|e| format!("{}: cannot read: {e}", p.display()))?;
            load_model(&bytes)
                .map(Cow::Owned)
                .map_err(|e| format!("{}: {e}", p.display()))
        }
    }
}

/// Reads the selected files (bad ones become rejected entries naming the file).
fn read_sequence(args: &FitArgs) -> Result<ScanSequence, String> {
    let files = collect_ply_files(&args.inputs)?;
    if files.is_empty() {
        return Err("no PLY files in the given inputs".into());
    }
    let results = args
        .frames
        .indices(files.len())
        .into_iter()
        .map(|i| (i, read_scan(&files[i])))
        .collect();
    Ok(ScanSequence::from_results(
        files.len(),
        args.frames,
        results,
    ))
}

fn write_outputs(model: &BodyModel, result: &SequenceResult, out: &Path) -> Result<(), String> {
    std::fs::create_dir_all(out.join("frames"))
        .map_err(|e| format!("cannot create {}: {e}", out.join("frames").display()))?;
    for file in fit_output_files(model, result)? {
        let path = out.join(&file.path);
        std::fs::write(&path, &file.bytes)
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }
    Ok(())
}

fn summary(result: &SequenceResult, out: &Path) -> String {
    let t = &result.timings;
    let fitted = result.fitted().count();
    let mut s = format!(
        "fitted {fitted} of {} frame(s) ({} file(s) rejected) into {}\n",
        result.frames.len(),
        result.rejected.len(),
        out.display()
    );
    s += &format!(
        "input {}, labels {}\n",
        result.convention.describe(),
        result.segmentation_mode
    );
    s += &format!(
        "seconds: alignment {:.1}, segmentation {:.1}, poses {:.1}, fusion scan {:.1}, fusion shape {:.1}, tracking {:.1}, total {:.1} ({} thread(s))\n",
        t.alignment, t.segmentation, t.poses, t.fusion_scan, t.fusion_shape, t.tracking, t.total, result.threads
    );
    let fallbacks = result
        .frames
        .iter()
        .filter(|f| matches!(f.status, FrameStatus::TrackingFailed(_)))
        .count();
    if fallbacks > 0 {
        s += &format!(
            "{fallbacks} frame(s) whose tracking failed have the fusion shape in their pose as body\n"
        );
    }
    if !result.warnings.is_empty() {
        s += &format!(
            "{} warning(s), listed in result.json\n",
            result.warnings.len()
        );
    }
    s
}

/// Builds the pipeline options from the arguments.
pub fn options(args: &FitArgs) -> Result<PipelineOptions, String> {
    let mut o = PipelineOptions {
        units: args.units,
        up: args.up,
        all_cloth: args.all_cloth,
        footwear: args.footwear,
        ..PipelineOptions::default()
    };
    if args.keep_floor {
        o.floor = None;
    }
    if let Some(spec) = &args.weights {
        parse_weight_overrides(spec, &mut o.weights)?;
    }
    if let Some(w) = args.shape_inertia {
        o.alignment.shape_inertia = w;
    }
    if let Some(w) = args.fusion_fit {
        o.fusion.fit_weight = Some(w);
    }
    if let Some(w) = args.poses_fit {
        o.poses.fit_weight = Some(w);
    }
    if let Some(w) = args.fusion_shape_prior {
        o.fusion.shape_prior = Some(w);
    }
    if let Some(mm) = args.fusion_skin_consistency {
        o.fusion.skin_consistency = mm * 1e-3;
    }
    o.fusion.beta = args.fusion_beta;
    o.poses.restart = !args.no_pose_restart;
    if let Some(w) = args.tracking_coupling {
        o.tracking.coupling_scale = w;
    }
    Ok(o)
}

/// Runs the fit and writes the output folder.
pub fn run(args: &FitArgs) -> Result<(), String> {
    if let Some(n) = args.threads {
        if n == 0 {
            return Err("--threads must be at least 1".into());
        }
        // Fails only when a pool exists already (a second run in this process): keep it.
        let _ = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global();
    }
    let options = options(args)?;
    let model = load(&args.model)?;
    let sequence = read_sequence(args)?;
    let mut display = Display::new();
    let result =
        fit_sequence(&model, sequence, &options, &mut display).map_err(|e| e.to_string())?;
    write_outputs(&model, &result, &args.output)?;
    if args.json {
        let json = serde_json::to_string_pretty(&result_json(&model, &result))
            .map_err(|e| e.to_string())?;
        println!("{json}");
    } else {
        print!("{}", summary(&result, &args.output));
    }
    Ok(())
}
