//! `bodyfuse eval`: the paper's registration error (section 6.2) of a `fit` output folder
//! against a synthetic sequence's ground truth, per frame and averaged, as a table and JSON.

use bodyfuse::eval::joints::mean_joint_error;
use bodyfuse::eval::poser::{GroundTruthPoser, KnownPoses};
use bodyfuse::eval::{
    registration, vertex_regions, EvalReport, FrameReport, RegionAccumulator, Registration,
};
use bodyfuse::geometry::TriMesh;
use bodyfuse::io::convention::{detect_convention, Bounds, Choice, Units, UpAxis};
use bodyfuse::io::ply::{read_ply, PlyMesh};
use bodyfuse::model::default_model::default_model;
use bodyfuse::model::{Pose, PosedBody, Template};
use bodyfuse::synth::truth::{FrameTruth, Truth};
use clap::Args;
use glam::DVec3;
use serde_json::Value;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Arguments of `bodyfuse eval`.
#[derive(Args)]
pub struct EvalArgs {
    /// The output folder of `bodyfuse fit` (frames/<stem>.body.ply, fusion_shape.ply, result.json).
    result: PathBuf,
    /// The synthetic sequence folder whose gt/ holds the ground truth (or the gt/ folder itself).
    #[arg(long)]
    gt: PathBuf,
    /// Length unit of the result's meshes: auto, mm, cm, dm or m (the ground truth is in mm).
    #[arg(long, default_value = "auto")]
    units: Choice<Units>,
    /// Print the report as JSON instead of a table (it is always written to RESULT/eval.json).
    #[arg(long)]
    json: bool,
}

fn read_mesh(path: &Path) -> Result<PlyMesh, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    read_ply(&bytes)
        .map(|f| f.mesh)
        .map_err(|e| format!("{}: {e}", path.display()))
}

fn positions(mesh: &PlyMesh, scale: f64) -> Vec<DVec3> {
    mesh.positions
        .iter()
        .map(|p| p.as_dvec3() * scale)
        .collect()
}

fn tri_mesh(mesh: &PlyMesh, scale: f64, path: &Path) -> Result<TriMesh, String> {
    if mesh.triangles.is_empty() {
        return Err(format!(
            "{}: the result has no triangles (the metric needs a surface)",
            path.display()
        ));
    }
    TriMesh::new(positions(mesh, scale), mesh.triangles.clone())
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// Runs the evaluation and prints it.
pub fn run(args: &EvalArgs) -> Result<(), String> {
    let gt_dir = if args.gt.join("truth.json").is_file() {
        args.gt.clone()
    } else {
        args.gt.join("gt")
    };
    let truth_path = gt_dir.join("truth.json");
    let text = std::fs::read_to_string(&truth_path).map_err(|e| {
        format!(
            "cannot read {} ({e}): --gt must name a folder written by `bodyfuse synth`",
            truth_path.display()
        )
    })?;
    let truth = Truth::from_json(&text).map_err(|e| format!("{}: {e}", truth_path.display()))?;
    if truth.units != "mm" {
        return Err(format!(
            "{}: units {:?}, expected mm",
            truth_path.display(),
            truth.units
        ));
    }
    // The frames the fit reports (all of them without a result.json) must be there, and their
    // ground truth; the others are left out by name.
    let result_json = read_result_json(&args.result)?;
    let (evaluated, left_out) = frames_to_evaluate(result_json.as_ref(), &truth)?;
    let frames_dir = args.result.join("frames");
    let mut missing = Vec::new();
    for f in &evaluated {
        for path in [
            frames_dir.join(format!("{}.body.ply", f.stem)),
            gt_dir.join(format!("{}.body.ply", f.stem)),
        ] {
            if !path.is_file() {
                missing.push(path.display().to_string());
            }
        }
    }
    if !missing.is_empty() {
        return Err(format!("missing frame files: {}", missing.join(", ")));
    }
    let results: Vec<(PathBuf, PlyMesh)> = evaluated
        .iter()
        .map(|f| {
            let path = frames_dir.join(format!("{}.body.ply", f.stem));
            read_mesh(&path).map(|m| (path, m))
        })
        .collect::<Result<_, _>>()?;
    let scale = result_scale(&results, args.units)?;
    let rest_path = gt_dir.join("body_tpose.ply");
    let gt_rest_mesh = read_mesh(&rest_path)?;
    let gt_rest = positions(&gt_rest_mesh, 1.0);
    let mut known = KnownPoses::default();
    for f in &evaluated {
        let path = gt_dir.join(format!("{}.body.ply", f.stem));
        known
            .frames
            .push((f.stem.clone(), positions(&read_mesh(&path)?, 1.0)));
    }
    let joints = result_joints(result_json.as_ref(), &evaluated, scale)?;
    // Body regions where the ground truth has the default model's topology (as `synth` writes).
    let model = default_model();
    let regions = (truth.model.name == model.data().name && gt_rest.len() == model.n_vertices())
        .then(|| vertex_regions(model));
    let mut frame_regions = regions.clone().map(RegionAccumulator::new);
    let mut reports = Vec::new();
    for (k, (f, (path, mesh))) in evaluated.iter().zip(&results).enumerate() {
        let surface = tri_mesh(mesh, scale, path)?;
        let posed_gt = known
            .pose_ground_truth(&gt_rest, &surface, &f.stem)
            .map_err(|e| e.to_string())?;
        let name = path.display().to_string();
        let fit = registration(&posed_gt, &surface, &name).map_err(|e| e.to_string())?;
        add_to_regions(&mut frame_regions, &fit, &gt_dir)?;
        let stats = fit.stats;
        let joint_error_mm = joints.as_ref().and_then(|j| {
            let gt: Vec<DVec3> = f.joints.iter().map(|p| DVec3::from_array(*p)).collect();
            j.get(k).and_then(|r| mean_joint_error(r, &gt))
        });
        eprintln!("eval: {} RMS {:.2} mm", f.stem, stats.rms);
        reports.push(FrameReport {
            name: f.stem.clone(),
            error_mm: stats,
            joint_error_mm,
        });
    }
    let fusion_path = args.result.join("fusion_shape.ply");
    let mut fusion_regions = regions.map(RegionAccumulator::new);
    let fusion = if fusion_path.is_file() {
        let mesh = read_mesh(&fusion_path)?;
        let surface = tri_mesh(&mesh, scale, &fusion_path)?;
        let name = fusion_path.display().to_string();
        let fit = registration(&gt_rest, &surface, &name).map_err(|e| e.to_string())?;
        add_to_regions(&mut fusion_regions, &fit, &gt_dir)?;
        Some(FrameReport {
            name: "fusion_shape (canonical pose)".into(),
            error_mm: fit.stats,
            joint_error_mm: None,
        })
    } else {
        None
    };
    let report = EvalReport::new(
        reports,
        fusion,
        "known: the synthetic sequence's posed ground truth (gt/<stem>.body.ply)",
    )
    .with_left_out(left_out)
    .with_regions(
        frame_regions.map_or_else(Vec::new, |a| a.stats()),
        fusion_regions.map_or_else(Vec::new, |a| a.stats()),
    );
    let json = serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?;
    let out = args.result.join("eval.json");
    std::fs::write(&out, &json).map_err(|e| format!("cannot write {}: {e}", out.display()))?;
    if args.json {
        println!("{json}");
    } else {
        print!("{}", report.table());
    }
    Ok(())
}

/// Adds one mesh's registration to the per-region sums, if there are regions; a topology
/// mismatch is an error naming the ground-truth folder.
fn add_to_regions(
    regions: &mut Option<RegionAccumulator>,
    fit: &Registration,
    gt_dir: &Path,
) -> Result<(), String> {
    match regions {
        Some(acc) => acc
            .add(fit)
            .map_err(|e| format!("{}: {e}", gt_dir.display())),
        None => Ok(()),
    }
}

/// A result folder's `result.json`, parsed, with its path for messages.
struct ResultJson {
    path: PathBuf,
    doc: Value,
}

/// `RESULT_DIR/result.json` when there is one (`None` when it cannot be read); malformed JSON
/// is an error naming the file.
fn read_result_json(dir: &Path) -> Result<Option<ResultJson>, String> {
    let path = dir.join("result.json");
    let Ok(text) = std::fs::read_to_string(&path) else {
        return Ok(None);
    };
    let doc = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(Some(ResultJson { path, doc }))
}

/// The ground-truth frames to evaluate, and the others each with why it is left out: with a
/// `result.json` that names its frames (`frames[k].stem`), the frames it lists with a body
/// (fitted, or tracking failed) are evaluated, those it skipped or does not list (outside the
/// fit's `--frames`) are left out; otherwise every frame is evaluated.
fn frames_to_evaluate<'t>(
    result: Option<&ResultJson>,
    truth: &'t Truth,
) -> Result<(Vec<&'t FrameTruth>, Vec<String>), String> {
    let every = || Ok((truth.frames.iter().collect(), Vec::new()));
    let Some(ResultJson { path, doc }) = result else {
        return every();
    };
    let Some(frames) = doc.get("frames").and_then(Value::as_array) else {
        return every();
    };
    // Per listed stem: None when it has a body, or why it has none.
    let listed: HashMap<&str, Option<String>> = frames
        .iter()
        .filter_map(|f| {
            let stem = f.get("stem")?.as_str()?;
            let skipped = f.get("status").and_then(Value::as_str) == Some("skipped");
            let why = f
                .get("reason")
                .and_then(Value::as_str)
                .unwrap_or("no reason given");
            Some((stem, skipped.then(|| why.to_string())))
        })
        .collect();
    if listed.is_empty() {
        // A result.json without stems (another tool's): its frames go by index.
        return every();
    }
    let mut evaluated = Vec::new();
    let mut left_out = Vec::new();
    for f in &truth.frames {
        match listed.get(f.stem.as_str()) {
            Some(None) => evaluated.push(f),
            Some(Some(why)) => left_out.push(format!("{} (skipped by the fit: {why})", f.stem)),
            None => left_out.push(format!("{} (not among the fit's frames)", f.stem)),
        }
    }
    if evaluated.is_empty() {
        return Err(format!(
            "{}: none of its frames has a ground-truth frame of the same name",
            path.display()
        ));
    }
    Ok((evaluated, left_out))
}

/// Millimetres per unit of the result's meshes (detected from their joint extent, or forced).
fn result_scale(results: &[(PathBuf, PlyMesh)], units: Choice<Units>) -> Result<f64, String> {
    let bounds = results
        .iter()
        .filter_map(|(_, m)| Bounds::of_points(&m.positions))
        .reduce(Bounds::union)
        .ok_or("the result frames hold no points")?;
    let convention = detect_convention(bounds, None, units, Choice::Forced(UpAxis::Y));
    Ok(convention.scale_to_metres() * 1000.0)
}

/// Per-frame joints (mm) of the result, from `result.json` when it has them: `frames[k].joints`
/// (in the meshes' units), or `beta` with `frames[k].pose` (or `theta`) and `translation`
/// (metres, or the file's `translation_units` or `units`) posed with the default model. `None`
/// without a result.json.
fn result_joints(
    result: Option<&ResultJson>,
    evaluated: &[&FrameTruth],
    scale: f64,
) -> Result<Option<Vec<Vec<DVec3>>>, String> {
    let Some(ResultJson { path, doc }) = result else {
        return Ok(None);
    };
    let Some(frames) = doc.get("frames").and_then(Value::as_array) else {
        return Ok(None);
    };
    let numbers = |v: Option<&Value>| -> Option<Vec<f64>> {
        v?.as_array()?.iter().map(Value::as_f64).collect()
    };
    let triples = |v: Option<&Value>| -> Option<Vec<DVec3>> {
        v?.as_array()?
            .iter()
            .map(|p| {
                let p: Vec<f64> = p
                    .as_array()?
                    .iter()
                    .map(Value::as_f64)
                    .collect::<Option<_>>()?;
                (p.len() == 3).then(|| DVec3::new(p[0], p[1], p[2]))
            })
            .collect()
    };
    let translation_units = doc
        .get("translation_units")
        .or_else(|| frames.first().and_then(|f| f.get("translation_units")))
        .or_else(|| doc.get("units"));
    let translation_scale = match translation_units.and_then(Value::as_str) {
        Some("mm") => 1.0,
        Some("cm") => 10.0,
        _ => 1000.0,
    };
    let model = default_model();
    let beta = numbers(doc.get("beta")).unwrap_or_default();
    let beta: Vec<f64> = beta.into_iter().take(model.n_shape()).collect();
    let mut out = Vec::new();
    for f in evaluated {
        let entry = frames
            .iter()
            .find(|e| e.get("stem").and_then(Value::as_str) == Some(f.stem.as_str()))
            .or_else(|| frames.get(f.index));
        let Some(entry) = entry else {
            return Ok(None);
        };
        if let Some(j) = triples(entry.get("joints")) {
            out.push(j.into_iter().map(|p| p * scale).collect());
            continue;
        }
        let Some(theta) = numbers(entry.get("pose").or_else(|| entry.get("theta"))) else {
            return Ok(None);
        };
        if theta.len() != model.n_pose() {
            return Err(format!(
                "{}: frame {} has {} pose values, the model needs {}",
                path.display(),
                f.stem,
                theta.len(),
                model.n_pose()
            ));
        }
        let t = numbers(entry.get("translation"))
            .filter(|t| t.len() == 3)
            .unwrap_or(vec![0.0; 3]);
        let pose = Pose::from_flat(
            &theta,
            DVec3::new(t[0], t[1], t[2]) * (translation_scale / 1000.0),
        );
        let posed = PosedBody::new(model, Template::Model, &beta, &pose);
        out.push(posed.joints().iter().map(|p| *p * 1000.0).collect());
    }
    Ok(Some(out))
}
