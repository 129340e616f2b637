//! `result.json`: everything about a fit that is not a mesh (schema in `docs/fit-output.md`):
//! the model, the units and up axis used and how they were decided, beta, per-frame theta,
//! translation and joints, energies per term, timings per stage, the parameters, warnings and
//! skipped frames.

use crate::fit::{AgreementLimits, Energies, ScanAgreement, SolverOptions};
use crate::io::convention::{Choice, Decided};
use crate::model::{BodyModel, Pose, PosedBody, Template};
use crate::output::fusion_scan_ply::colour_scale_mm;
use crate::pipeline::input::to_file;
use crate::pipeline::{FrameResult, FrameStatus, PoseStart, Restart, SequenceResult};
use serde_json::{json, Value};

/// The `format` field.
pub const RESULT_FORMAT: &str = "bodyfuse-fit-result";
/// The `version` field (bumped when a field changes meaning).
pub const RESULT_VERSION: u32 = 1;

fn energies(e: &Energies) -> Value {
    json!({
        "skin": e.skin, "outside": e.outside, "fit": e.fit, "coupling": e.coupling,
        "prior": e.prior, "shape_prior": e.shape_prior, "floor": e.floor,
        "model_to_scan": e.model_to_scan, "foot_flat": e.foot_flat, "total": e.total(),
    })
}

fn solver(s: &SolverOptions) -> Value {
    json!({"max_iterations": s.max_iterations, "relative_tolerance": s.relative_tolerance,
           "max_trials": s.max_trials})
}

/// A body's agreement with its scan, in millimetres and fractions, and whether it meets `limits`.
fn agreement(a: &ScanAgreement, limits: &AgreementLimits) -> Value {
    json!({"median_distance_mm": a.median_distance * 1e3, "scan_coverage": a.scan_coverage,
           "body_coverage": a.body_coverage, "meets_acceptance": a.check(limits, "").is_ok()})
}

/// Acceptance limits, in millimetres and a fraction.
fn limits(l: &AgreementLimits) -> Value {
    json!({"max_median_distance_mm": l.max_median_distance * 1e3,
           "min_coverage": l.min_coverage, "near_mm": l.near * 1e3})
}

/// The alignment's restart rule ([`Restart`]).
fn restart(r: &Restart) -> Value {
    match r {
        Restart::Never => json!({"mode": "never"}),
        Restart::Always => json!({"mode": "always"}),
        Restart::WhenPoor(l) => json!({"mode": "poor", "limits": limits(l)}),
        Restart::WhileItHelps { energy_ratio } => {
            json!({"mode": "helping", "energy_ratio": energy_ratio})
        }
    }
}

fn pose(p: &Pose) -> (Value, Value) {
    (json!(p.to_flat()), json!(p.translation.to_array()))
}

fn decided(d: Decided) -> &'static str {
    match d {
        Decided::Detected => "detected",
        Decided::Forced => "forced",
    }
}

fn choice<T: std::fmt::Display>(c: &Choice<T>) -> String {
    match c {
        Choice::Auto => "auto".into(),
        Choice::Forced(t) => t.to_string(),
    }
}

fn frame(model: &BodyModel, r: &SequenceResult, f: &FrameResult) -> Value {
    let mut v = json!({
        "index": f.index,
        "stem": f.stem,
        "file": f.name,
        "time_s": f.index as f64 / r.options.fps,
        "points": f.points,
        "floor_points": f.floor_points,
        "skin_points": f.skin_points,
    });
    let status = match &f.status {
        FrameStatus::Fitted => "fitted",
        FrameStatus::TrackingFailed(why) => {
            v["reason"] = json!(why);
            "tracking_failed"
        }
        FrameStatus::Skipped(why) => {
            v["reason"] = json!(why);
            "skipped"
        }
    };
    v["status"] = json!(status);
    if let Some(t) = &f.tracking {
        let (theta, translation) = pose(&t.state.pose);
        let posed = PosedBody::new(
            model,
            Template::FreeForm(t.state.template.as_deref().unwrap_or(&[])),
            &t.state.beta,
            &t.state.pose,
        );
        let joints: Vec<[f32; 3]> = posed
            .joints()
            .iter()
            .map(|&j| to_file(&r.convention, j).to_array())
            .collect();
        v["pose"] = theta;
        v["translation"] = translation;
        v["translation_units"] = json!("m");
        v["joints"] = json!(joints);
        v["body_file"] = json!(format!("frames/{}.body.ply", f.stem));
        v["tracking"] = json!({
            "energies": energies(&t.energies),
            "inside_fraction": t.inside_fraction,
            "agreement": t.agreement.as_ref().map(|a| agreement(a, &r.options.tracking.acceptance)),
            "iterations": t.iterations,
            "seconds": t.seconds,
        });
    }
    if let Some(a) = &f.alignment {
        let (theta, translation) = pose(&a.state.pose);
        v["alignment_file"] = json!(format!("frames/{}.alignment.ply", f.stem));
        v["alignment"] = json!({
            "start": a.start.kind.name(),
            "start_energy": a.start.energy,
            "restart_energy": a.start.restart_energy,
            "median_distance_mm": a.median_distance * 1e3,
            "feet_gap_mm": a.feet_gap.map(|g| g * 1e3),
            "energies": energies(&a.energies),
            "iterations": a.iterations,
            "seconds": a.seconds,
            "beta": a.state.beta,
            "pose": theta,
            "translation": translation,
        });
    }
    if let Some(m) = &f.model_only {
        let (theta, translation) = pose(&m.state.pose);
        let (start, start_frame) = match m.start {
            PoseStart::Alignment => ("alignment", None),
            PoseStart::Initialisation => ("initialisation", None),
            PoseStart::Neighbour(k) => ("neighbour", Some(k)),
        };
        let e = &m.energies;
        v["model_only"] = json!({
            "beta": m.state.beta,
            "pose": theta,
            "translation": translation,
            "start": start,
            "start_frame": start_frame,
            "energy": m.energy,
            "energy_from_alignment": e.from_alignment,
            "energy_from_initialisation": e.from_initialisation,
            "energy_from_neighbour": e.from_neighbour,
            "restarted": e.restarted(),
        });
    }
    v
}

/// The document.
pub fn result_json(model: &BodyModel, r: &SequenceResult) -> Value {
    let c = &r.convention;
    let o = &r.options;
    let d = model.data();
    let sd: Vec<f64> = r
        .fusion_scan
        .vertex_variance
        .iter()
        .map(|v| v.sqrt() * 1e3)
        .collect();
    let sd_mean = sd.iter().sum::<f64>() / sd.len().max(1) as f64;
    let sd_max = sd.iter().copied().fold(0.0, f64::max);
    let skipped: Vec<Value> = r
        .rejected
        .iter()
        .map(|x| json!({"index": x.index, "file": x.error.name, "reason": x.error.reason}))
        .chain(r.frames.iter().filter_map(|f| match &f.status {
            FrameStatus::Skipped(why) => {
                Some(json!({"index": f.index, "file": f.name, "reason": why}))
            }
            _ => None,
        }))
        .collect();
    let t = &r.timings;
    let w = &o.weights;
    let s = &o.scales;
    let parameters = json!({
        "units": choice(&o.units), "up": choice(&o.up),
        "frames": r.selection.to_string(), "input_files": r.total_files,
        "all_cloth": o.all_cloth,
        "weights": {"skin": w.skin, "outside": w.outside, "fit": w.fit, "coupling": w.coupling,
                    "prior": w.prior, "shape_prior": w.shape_prior,
                    "shape_bound": w.shape_bound, "floor": w.floor, "foot_flat": w.foot_flat},
        "floor_margin_mm": o.floor_margin.map(|m| m * 1e3),
        "footwear": o.footwear.name(),
        "feet_gap_mm": r.frames.iter().find_map(|f| f.alignment.as_ref()?.feet_gap).map(|g| g * 1e3),
        "anchor": o.anchor,
        "robust_scales_mm": {"skin": s.skin * 1e3, "fit": s.fit * 1e3},
        "skin_weight_mm": {"midpoint": o.skin_weight.midpoint * 1e3, "width": o.skin_weight.width * 1e3},
        "alignment": {
            "model_only_points": o.alignment.model_only_points,
            "model_only_solver": solver(&o.alignment.model_only_solver),
            "subsample": o.alignment.subsample, "rounds": o.alignment.rounds,
            "first_rounds": o.alignment.first_rounds, "alternate": o.alignment.alternate,
            "restart": restart(&o.alignment.restart),
            "restart_facings": o.alignment.restart_facings,
            "pose_solver": solver(&o.alignment.pose_solver),
            "template_solver": solver(&o.alignment.template_solver),
            "max_median_distance_mm": o.alignment.max_median_distance * 1e3,
            "check_points": o.alignment.check_points,
            "shape_inertia": o.alignment.shape_inertia,
        },
        "poses": {"points": o.poses.points, "solver": solver(&o.poses.solver),
                  "restart": o.poses.restart,
                  "neighbour_rounds": o.poses.neighbour_rounds,
                  "fit_weight": {"with_skin": o.poses.fit_weight_for(true, w.fit),
                                 "without_skin": o.poses.fit_weight_for(false, w.fit)}},
        "pose_guard": {"weight": o.pose_guard.weight, "slack_mm": o.pose_guard.slack * 1e3,
                       "without_skin_only": o.pose_guard.without_skin_only},
        "fusion_scan": {"max_support_distance_mm": o.fusion_scan.max_support_distance * 1e3,
                        "max_inward_offset_mm": o.fusion_scan.max_inward_offset * 1e3},
        "fusion": {
            "shape_points": o.fusion.shape_points, "shape_solver": solver(&o.fusion.shape_solver),
            "subsample": o.fusion.subsample, "subsample_solver": solver(&o.fusion.subsample_solver),
            "full_solver": solver(&o.fusion.full_solver),
            "refine_rounds": o.fusion.refine_rounds,
            "fit_weight": {"with_skin": o.fusion.fit_weight_for(true, w.fit),
                           "without_skin": o.fusion.fit_weight_for(false, w.fit)},
            "shape_prior": o.fusion.shape_prior,
            "skin_consistency_mm": o.fusion.skin_consistency * 1e3,
            "beta": o.fusion.beta.name(),
            "acceptance": limits(&o.fusion.acceptance),
        },
        "tracking": {
            "coupling_scale": o.tracking.coupling_scale, "free_pose": o.tracking.free_pose,
            "pose_points": o.tracking.pose_points, "pose_solver": solver(&o.tracking.pose_solver),
            "subsample": o.tracking.subsample, "subsample_solver": solver(&o.tracking.subsample_solver),
            "full_solver": solver(&o.tracking.full_solver),
            "acceptance": limits(&o.tracking.acceptance),
            "check_points": o.tracking.check_points,
        },
        "fps": o.fps,
    });
    json!({
        "format": RESULT_FORMAT,
        "version": RESULT_VERSION,
        "generator": concat!("bodyfuse ", env!("CARGO_PKG_VERSION")),
        "model": {
            "name": d.name, "version": d.version, "vertices": model.n_vertices(),
            "joints": model.n_joints(), "shape_components": model.n_shape(),
            "joint_names": d.skeleton.names(),
        },
        "units": c.units.name(),
        "up": c.up.to_string(),
        "convention": {
            "units": c.units.name(), "units_decided": decided(c.units_decided),
            "up": c.up.to_string(), "up_decided": decided(c.up_decided),
            "up_from_floor": c.up_from_floor,
            "height_m": c.height_m, "description": c.describe(),
        },
        "model_frame": {
            "units": "m", "up": "y",
            "note": "beta, pose, translation and result.glb are in the model's frame (metres, +Y up); meshes and joints are in the input's units and up axis",
        },
        "translation_units": "m",
        "segmentation": {"mode": r.segmentation_mode, "skin_fraction": r.skin_fraction},
        "poses": {"alignments_astray": r.alignments_astray},
        "beta": r.fusion_shape.beta,
        "unposing_beta": r.unposing_beta,
        "fusion_shape": {
            "file": "fusion_shape.ply",
            "energies": energies(&r.fusion_shape.energies),
            "inside_fraction": r.fusion_shape.inside_fraction,
            "iterations": r.fusion_shape.iterations,
            "points": r.fusion_shape.points,
            "shape_prior": r.fusion_shape.shape_prior,
            "beta_held": r.fusion_shape.beta_held,
            "leg_skin_fraction": r.fusion_shape.leg_skin_fraction,
            "agreement": agreement(&r.fusion_shape.agreement, &o.fusion.acceptance),
        },
        "fusion_scan": {
            "file": "fusion_scan.ply",
            "points": r.fusion_scan.points.len(),
            "frames": r.fusion_scan.frames,
            "skin_points": r.fusion_scan.labels.iter().filter(|&&l| l == crate::fit::PointLabel::Skin).count(),
            "std_mm": {"mean": sd_mean, "max": sd_max},
            "colour_scale_mm": colour_scale_mm(&r.fusion_scan),
        },
        "frames": r.frames.iter().map(|f| frame(model, r, f)).collect::<Vec<_>>(),
        "fitted_frames": r.fitted().count(),
        "skipped": skipped,
        "warnings": r.warnings,
        "timings_s": {
            "input": t.input, "alignment": t.alignment, "segmentation": t.segmentation,
            "poses": t.poses, "fusion_scan": t.fusion_scan, "fusion_shape": t.fusion_shape,
            "tracking": t.tracking, "total": t.total,
        },
        "threads": r.threads,
        "parameters": parameters,
    })
}
