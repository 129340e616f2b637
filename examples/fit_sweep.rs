//! Parameter sweeps of the single-frame fit on synthetic clothed scans (not part of the test
//! suite): `cargo run --release --example fit_sweep -- [KEY=VALUE ...]`.
//!
//! Keys: `outfits=soccer,shortlong,skirt,minimal` (each `outfit[/motion[/frame]]`),
//! `points=20000`, `frames=8` (the synthetic sequence's length, which sets each frame's time),
//! `labels=gt|cloth` (ground-truth skin/cloth labels, or every point cloth: the all-cloth mode),
//! `floor=drop|cloth` (what the ground-truth floor and outlier points become; the fit finds
//! and drops a floor kept as cloth itself), `outliers=drop|cloth` (the outliers alone), and
//! the options: `sigma_fit`, `sigma_skin` (mm), `w_skin`, `w_out`, `w_fit`, `w_cpl`, `w_prior`,
//! `model_points`, `sub_points`, `sub_iters`, `full_iters`, `two_way_iters`, `coarse_iters`,
//! `init_outside` (the initialisation's coarse-pose E_outside weight), `joint_cover` (the
//! least accepted coverage of a joint's skin, `AgreementLimits::min_joint_coverage`), `rivals` (the
//! initialisation's `rival_ratio`; 1: only the lowest facing tries the arm stances), `crouch=0|1`
//! (the initialisation's crouch hypothesis), `footwear=auto|shoes|barefoot`, `gaps=1` (print the feet's gap, `fit::footwear`, on
//! the initialisation's, the model-only and the final body; -1: feet not seen).
//! Prints, per scan, the paper's error (every ground-truth vertex to the result surface, mm)
//! of the model-only and the full fit, the cloth inside fraction and the time.

use bodyfuse::fit::*;
use bodyfuse::geometry::{SurfaceIndex, TriMesh};
use bodyfuse::model::default_model::default_model;
use bodyfuse::model::{BodyModel, PosedBody};
use bodyfuse::synth::{Generator, SynthConfig, SynthFrame};
use glam::DVec3;
use std::collections::HashMap;

fn frame(
    model: &BodyModel,
    outfit: &str,
    motion: &str,
    (k, frames): (usize, usize),
    points: usize,
) -> SynthFrame {
    let config = SynthConfig::scanned(outfit, motion, frames, points);
    Generator::new(model, config).unwrap().frame(k)
}

/// RMS and mean signed distance (positive: ground truth inside the result) in mm.
fn surface_error(model: &BodyModel, result: &[DVec3], gt: &[DVec3]) -> (f64, f64) {
    let index =
        SurfaceIndex::new(TriMesh::new(result.to_vec(), model.data().triangles.clone()).unwrap())
            .unwrap();
    let (mut d2, mut signed) = (0.0, 0.0);
    for p in gt {
        let c = index.closest_point(*p).unwrap();
        d2 += c.distance_squared;
        signed -= index.signed_distance(*p, &c);
    }
    let n = gt.len() as f64;
    ((d2 / n).sqrt() * 1e3, signed / n * 1e3)
}

/// Surface RMS per dominant joint, for the worst joints.
fn breakdown(model: &BodyModel, what: &str, result: &[DVec3], gt: &[DVec3]) {
    let index =
        SurfaceIndex::new(TriMesh::new(result.to_vec(), model.data().triangles.clone()).unwrap())
            .unwrap();
    let dominant = model.data().skin.dominant_joints();
    let nj = model.n_joints();
    let mut shift = vec![DVec3::ZERO; nj];
    let mut sums = vec![(0.0, 0.0, 0usize); nj];
    for (i, p) in gt.iter().enumerate() {
        shift[dominant[i]] += result[i] - *p;
        let c = index.closest_point(*p).unwrap();
        sums[dominant[i]].0 += c.distance_squared;
        sums[dominant[i]].1 -= index.signed_distance(*p, &c);
        sums[dominant[i]].2 += 1;
    }
    let mut rows: Vec<(f64, usize, f64)> = sums
        .iter()
        .enumerate()
        .filter(|(_, s)| s.2 > 0)
        .map(|(j, s)| ((s.0 / s.2 as f64).sqrt() * 1e3, j, s.1 / s.2 as f64 * 1e3))
        .collect();
    let total: f64 = sums.iter().map(|s| s.0).sum();
    let feet: f64 = sums
        .iter()
        .enumerate()
        .filter(|(j, _)| {
            let n = &model.skeleton().names()[*j];
            n.contains("foot") || n.contains("ankle")
        })
        .map(|(_, s)| s.0)
        .sum();
    let feet_n: usize = sums
        .iter()
        .enumerate()
        .filter(|(j, _)| {
            let n = &model.skeleton().names()[*j];
            n.contains("foot") || n.contains("ankle")
        })
        .map(|(_, s)| s.2)
        .sum();
    println!(
        "  {what}: feet and ankles: {:.1} % of the vertices, {:.1} % of the squared error; RMS without them {:.2} mm",
        100.0 * feet_n as f64 / gt.len() as f64,
        100.0 * feet / total,
        ((total - feet) / (gt.len() - feet_n) as f64).sqrt() * 1e3
    );
    rows.sort_by(|a, b| b.0.total_cmp(&a.0));
    let names = model.skeleton().names();
    let text: Vec<String> = rows
        .iter()
        .take(8)
        .map(|(e, j, sd)| {
            let v = shift[*j] / sums[*j].2 as f64 * 1e3;
            format!(
                "{} {e:.1} ({sd:+.1}; {:.0} {:.0} {:.0})",
                names[*j], v.x, v.y, v.z
            )
        })
        .collect();
    println!("  {what}: {}", text.join(", "));
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn posed(model: &BodyModel, s: &FitState) -> Vec<DVec3> {
    PosedBody::new(model, s.template_ref(), &s.beta, &s.pose).vertices
}

fn main() {
    let args: HashMap<String, String> = std::env::args()
        .skip(1)
        .filter_map(|a| a.split_once('=').map(|(k, v)| (k.to_owned(), v.to_owned())))
        .collect();
    let get = |k: &str| args.get(k).map(|s| s.as_str());
    let num = |k: &str| get(k).map(|v| v.parse::<f64>().expect(k));
    let model = default_model();
    let mut options = SingleFrameOptions::default();
    if let Some(v) = num("sigma_fit") {
        options.scales.fit_free_form = v * 1e-3;
    }
    if let Some(v) = num("sigma_fit_model") {
        options.scales.fit = v * 1e-3;
    }
    if let Some(v) = num("floor_margin") {
        options.floor_margin = (v >= 0.0).then_some(v * 1e-3);
    }
    if let Some(v) = get("footwear") {
        options.footwear = v.parse().expect("footwear=auto|shoes|barefoot");
    }
    if let Some(v) = num("w_floor") {
        options.weights.floor = v;
    }
    if let Some(v) = num("w_foot_flat") {
        options.weights.foot_flat = v;
    }
    if let Some(v) = num("reference") {
        options.normalisation = DataNormalisation::ReferencePoints(v);
    }
    if let Some(v) = num("init_cloth") {
        options.init.cloth_weight = v;
    }
    if let Some(v) = num("hyp_iters") {
        options.init.hypothesis_iterations = v as usize;
    }
    if let Some(v) = num("hyp_points") {
        options.init.hypothesis_points = v as usize;
    }
    if let Some(v) = num("two_way_iters") {
        options.init.two_way_iterations = v as usize;
    }
    if let Some(v) = num("coarse_iters") {
        options.init.coarse_iterations = v as usize;
    }
    if let Some(v) = num("init_outside") {
        options.init.outside_weight = v;
    }
    if let Some(v) = num("rivals") {
        options.init.rival_ratio = v;
    }
    if let Some(v) = num("joint_cover") {
        options.acceptance.min_joint_coverage = v;
        options.init.acceptance.min_joint_coverage = v;
    }
    if let Some(v) = num("coarse_points") {
        options.init.coarse_points = v as usize;
    }
    if let Some(v) = num("yaw_hyp") {
        options.init.yaw_hypotheses = v as usize;
    }
    if let Some(v) = num("crouch") {
        options.init.crouch = v != 0.0;
    }
    if let Some(v) = num("free_pose") {
        options.free_form_pose = v != 0.0;
    }
    if let Some(v) = num("sigma_skin") {
        options.scales.skin = v * 1e-3;
    }
    if let Some(v) = num("w_skin") {
        options.weights.skin = v;
    }
    if let Some(v) = num("w_out") {
        options.weights.outside = v;
    }
    if let Some(v) = num("w_fit") {
        options.weights.fit = v;
    }
    if let Some(v) = num("w_cpl") {
        options.weights.coupling = v;
    }
    if let Some(v) = num("w_prior") {
        options.weights.prior = v;
    }
    if let Some(v) = num("model_points") {
        options.model_only_points = v as usize;
    }
    if let Some(v) = num("sub_points") {
        options.free_form_subsample = v as usize;
    }
    if let Some(v) = num("sub_iters") {
        options.free_form_subsample_solver.max_iterations = v as usize;
    }
    if let Some(v) = num("full_iters") {
        options.free_form_solver.max_iterations = v as usize;
    }
    let points = num("points").unwrap_or(20_000.0) as usize;
    let frames = num("frames").unwrap_or(8.0) as usize;
    let all_cloth = get("labels") == Some("cloth");
    let floor_as_cloth = get("floor") == Some("cloth");
    let outliers_as_cloth = get("outliers").map_or(floor_as_cloth, |v| v == "cloth");
    let outfits = match get("outfits") {
        None | Some("set") => "soccer/hips/3,soccer/shoulders_mill/5,shortlong/tilt_twist_left/4,shortlong/hips/6,skirt/hips/3,skirt/tilt_twist_left/2,minimal/hips/3,minimal/atu_squat/5",
        Some("all") => "soccer/hips/3,soccer/shoulders_mill/5,shortlong/tilt_twist_left/4,shortlong/hips/6,skirt/hips/3,skirt/tilt_twist_left/2,minimal/hips/3,minimal/atu_squat/5,skirt/hips/1,skirt/hips/5,skirt/atu_squat/2,skirt/shoulders_mill/4,shortlong/atu_squat/3,shortlong/shoulders_mill/2,soccer/tilt_twist_left/6,soccer/atu_squat/6",
        Some("clothed") => "soccer/hips/3,soccer/shoulders_mill/5,shortlong/tilt_twist_left/4,shortlong/hips/6",
        Some(list) => list,
    };
    let (mut sum_mo, mut sum_full, mut count) = (0.0, 0.0, 0);
    let (mut all_mo, mut all_full) = (Vec::new(), Vec::new());
    for spec in outfits.split(',') {
        let mut parts = spec.split('/');
        let outfit = parts.next().unwrap();
        let motion = parts.next().unwrap_or("hips");
        let k: usize = parts.next().map_or(3, |s| s.parse().unwrap());
        let truth = frame(model, outfit, motion, (k, frames), points);
        let mut pts = Vec::new();
        let mut labels = Vec::new();
        for (p, &l) in truth.scan.positions.iter().zip(&truth.scan.labels) {
            let label = match l {
                0 if !all_cloth => PointLabel::Skin,
                0 | 1 => PointLabel::Cloth,
                3 if outliers_as_cloth => PointLabel::Cloth,
                2 if floor_as_cloth => PointLabel::Cloth,
                _ => continue,
            };
            pts.push(*p);
            labels.push(label);
        }
        let scan = FitScan::new(&pts, Some(&labels)).unwrap();
        let watch = std::time::Instant::now();
        let fit = match fit_single_frame(model, &scan, &options, &mut NoProgress) {
            Ok(f) => f,
            Err(e) => {
                println!("{spec}: failed: {e}");
                continue;
            }
        };
        let seconds = watch.elapsed().as_secs_f64();
        if get("gaps").is_some() {
            let mut ws = Workspace::new();
            let (init, _) =
                initialise(model, &scan, &options.init, &mut ws, &mut NoProgress).unwrap();
            let gap = |v: &[DVec3]| {
                bodyfuse::fit::footwear::feet_gap(model, v, scan.points())
                    .unwrap()
                    .map_or(-1.0, |g| g * 1e3)
            };
            println!(
                "  feet gap (mm): init {:.2}, model-only {:.2}, full {:.2}",
                gap(&posed(model, &init)),
                gap(&posed(model, &fit.model_only)),
                gap(&fit.posed)
            );
        }
        if get("verbose").is_some() {
            let mut ws = Workspace::new();
            // The initialisation as the fit ran it: on the scan without the floor it dropped.
            let fitted_scan = options
                .floor_detection
                .and_then(|o| scan.without_floor(&o))
                .map_or_else(|| scan.clone(), |(rest, _)| rest);
            let (init, report) =
                initialise(model, &fitted_scan, &options.init, &mut ws, &mut NoProgress).unwrap();
            let (e, s) = surface_error(model, &posed(model, &init), &truth.body);
            println!(
                "  init: yaw {:.0}, error {e:.2} ({s:+.2}) mm, hypotheses {:?}",
                report.yaw.to_degrees(),
                report.hypotheses
            );
            let floor_y = truth
                .scan
                .positions
                .iter()
                .zip(&truth.scan.labels)
                .filter(|(_, &l)| l == 2)
                .map(|(p, _)| p.y)
                .fold(f64::INFINITY, f64::min);
            let min_y = |v: &[DVec3]| v.iter().map(|p| p.y).fold(f64::INFINITY, f64::min);
            let shoe_min = truth
                .scan
                .positions
                .iter()
                .zip(&truth.scan.labels)
                .filter(|(_, &l)| l == 1)
                .map(|(p, _)| p.y)
                .fold(f64::INFINITY, f64::min);
            println!(
                "  scan height quantiles above the floor (mm): 0.01 % {:.1}, 0.1 % {:.1}, 0.5 % {:.1}",
                (scan.height_quantile(0.0001) - floor_y) * 1e3,
                (scan.height_quantile(0.001) - floor_y) * 1e3,
                (scan.height_quantile(0.005) - floor_y) * 1e3
            );
            println!(
                "  heights above the floor (mm): lowest cloth point {:.1}, ground-truth body {:.1}, model-only {:.1}, full {:.1}",
                (shoe_min - floor_y) * 1e3,
                (min_y(&truth.body) - floor_y) * 1e3,
                (min_y(&posed(model, &fit.model_only)) - floor_y) * 1e3,
                (min_y(&fit.posed) - floor_y) * 1e3
            );
            if let Some(f) = &fit.floor {
                let (mut floor_kept, mut body_dropped) = (0, 0);
                for (p, &l) in truth.scan.positions.iter().zip(&truth.scan.labels) {
                    match (l == 2, f.is_floor(*p)) {
                        (true, false) => floor_kept += 1,
                        (false, true) if l <= 1 => body_dropped += 1,
                        _ => {}
                    }
                }
                println!(
                    "  dropped floor: {:.1} mm above the true one, tilt {:.2} degrees, {} points \
                     ({body_dropped} of them skin or cloth), {floor_kept} floor points kept",
                    (f.point.y - floor_y) * 1e3,
                    f.normal.y.clamp(-1.0, 1.0).acos().to_degrees(),
                    f.points,
                );
            }
            breakdown(model, "init", &posed(model, &init), &truth.body);
            breakdown(
                model,
                "model-only",
                &posed(model, &fit.model_only),
                &truth.body,
            );
            breakdown(model, "full", &fit.posed, &truth.body);
            for st in &fit.stages {
                println!(
                    "  {:?} {} its {:?} E {:.4e} -> {:.4e}",
                    st.stage,
                    st.iterations.len(),
                    st.stop,
                    st.initial.total(),
                    st.energies.total()
                );
            }
        }
        let (full, full_signed) = surface_error(model, &fit.posed, &truth.body);
        let (mo, mo_signed) = surface_error(model, &posed(model, &fit.model_only), &truth.body);
        let e = &fit.energies;
        println!(
            "{spec:32} model-only {mo:5.2} ({mo_signed:+5.2}) full {full:5.2} ({full_signed:+5.2}) mm  inside {:5.2} %  E out/total {:.3}  {seconds:.1} s  (scan median {:.1} mm, {:.0} % of the scan and {:.0} % of the body near, the least {})",
            100.0 * fit.inside_fraction,
            e.outside / e.total(),
            fit.agreement.median_distance * 1e3,
            100.0 * fit.agreement.scan_coverage,
            100.0 * fit.agreement.body_coverage,
            fit.agreement.worst_joint.map_or_else(String::new, |w| format!(
                "{} {:.0} %",
                model.skeleton().names()[w.joint],
                100.0 * w.coverage
            )),
        );
        sum_mo += mo;
        sum_full += full;
        all_mo.push(mo);
        all_full.push(full);
        count += 1;
    }
    if count > 0 {
        println!(
            "mean: model-only {:.2} full {:.2} mm; median: model-only {:.2} full {:.2} mm",
            sum_mo / count as f64,
            sum_full / count as f64,
            median(&mut all_mo),
            median(&mut all_full)
        );
    }
}
