#[path = "../tests/pipeline_common/mod.rs"]
mod common;
use bodyfuse::model::default_model::default_model;
use bodyfuse::pipeline::*;
use common::*;
use std::ops::ControlFlow;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let outfit = args.get(1).cloned().unwrap_or("soccer".into());
    let frames: usize = args.get(2).map_or(4, |s| s.parse().unwrap());
    let points: usize = args.get(3).map_or(30000, |s| s.parse().unwrap());
    let motion = args.get(4).cloned().unwrap_or("hips".into());
    let model = default_model();
    let truth = synthetic(model, &outfit, &motion, frames, points, 0);
    let mut options = PipelineOptions::default();
    for kv in args.iter().skip(5) {
        let (k, v) = kv.split_once('=').unwrap();
        match k {
            "allcloth" => options.all_cloth = v == "1",
            "restart" => options.alignment.restart_each_frame = v == "1",
            "tpose" => options.tracking.free_pose = v == "1",
            "refine" => options.fusion.refine_rounds = v.parse().unwrap(),
            "inward" => options.fusion_scan.max_inward_offset = v.parse::<f64>().unwrap() / 1000.0,
            "alt" => options.alignment.alternate = v == "1",
            "rounds" => options.alignment.rounds = v.parse().unwrap(),
            "first" => options.alignment.first_rounds = v.parse().unwrap(),
            "pit" => options.alignment.pose_solver.max_iterations = v.parse().unwrap(),
            "tit" => options.alignment.template_solver.max_iterations = v.parse().unwrap(),
            "anchor" => options.anchor = v.parse().unwrap(),
            "cpl" => options.weights.coupling = v.parse().unwrap(),
            "fit" => options.weights.fit = v.parse().unwrap(),
            "sfit" => options.scales.fit = v.parse::<f64>().unwrap() / 1000.0,
            "sub" => options.alignment.subsample = v.parse().unwrap(),
            "tcpl" => options.tracking.coupling_scale = v.parse().unwrap(),
            "support" => {
                options.fusion_scan.max_support_distance = v.parse::<f64>().unwrap() / 1000.0
            }
            _ => panic!("{k}"),
        }
    }
    let mut seg = truth.labels();
    let mut progress = |e: &PipelineEvent| {
        match e {
            PipelineEvent::Iteration {
                stage,
                frame,
                step,
                iteration,
                points,
                energies,
            } => {
                eprintln!("{stage} {frame:?} {step:?} it {iteration} pts {points} E {:.4} (skin {:.4} out {:.4} fit {:.4} cpl {:.4} prior {:.4})", energies.total(), energies.skin, energies.outside, energies.fit, energies.coupling, energies.prior);
            }
            other => eprintln!("{other:?}"),
        }
        ControlFlow::Continue(())
    };
    let r = fit_sequence_with(model, truth.sequence(), &options, &mut seg, &mut progress).unwrap();
    for f in &r.frames {
        let gt = truth.frame(&f.stem).unwrap();
        let a = f.alignment.as_ref().unwrap();
        let t = f.tracking.as_ref().unwrap();
        eprintln!(
            "{}: align median {:.2} mm start {:?}; align err {:.2} mm; tracked {:.2} mm, trans {:?} vs align trans {:?}",
            f.stem,
            a.median_distance * 1e3,
            a.start,
            error_mm(model, &a.posed, &gt.body),
            error_mm(model, &t.posed, &gt.body),
            t.state.pose.translation,
            a.state.pose.translation
        );
    }
    let tfu = &r.fusion_shape.template;
    for f in &r.frames {
        let a = f.alignment.as_ref().unwrap();
        let t = a.state.template.as_ref().unwrap();
        let n = t.len() as f64;
        let off: glam::DVec3 = t.iter().zip(tfu).map(|(a, b)| *a - *b).sum::<glam::DVec3>() / n;
        let m0 = bodyfuse::model::shape::shaped_vertices(model, &a.state.beta);
        let off_m: glam::DVec3 = t.iter().zip(&m0).map(|(a, b)| *a - *b).sum::<glam::DVec3>() / n;
        let j = bodyfuse::model::shape::joints(model, &a.state.beta);
        eprintln!(
            "{}: T_cloth - T_Fu mean {:?}; T_cloth - M(beta) mean {:?}; J0 {:?}; beta0..3 {:?}",
            f.stem,
            off * 1e3,
            off_m * 1e3,
            j[0] * 1e3,
            &a.state.beta[..3]
        );
    }
    let j = bodyfuse::model::shape::joints(model, &r.fusion_shape.beta);
    eprintln!(
        "fusion J0 {:?} beta {:?}",
        j[0] * 1e3,
        &r.fusion_shape.beta[..3]
    );
    let gtoff: glam::DVec3 = truth
        .rest
        .iter()
        .zip(tfu)
        .map(|(a, b)| *a - *b)
        .sum::<glam::DVec3>()
        / tfu.len() as f64;
    eprintln!("T_GT - T_Fu mean {:?}", gtoff * 1e3);
    // Signed distance of GT rest vertices to each cloth template (negative: GT outside the template).
    let sd = |surf: &[glam::DVec3], pts: &[glam::DVec3]| {
        let idx = bodyfuse::geometry::SurfaceIndex::new(
            bodyfuse::geometry::TriMesh::new(surf.to_vec(), model.data().triangles.clone())
                .unwrap(),
        )
        .unwrap();
        let mut v: Vec<f64> = pts
            .iter()
            .map(|p| {
                let c = idx.closest_point(*p).unwrap();
                -idx.signed_distance(*p, &c) * 1e3
            })
            .collect();
        v.sort_by(f64::total_cmp);
        let n = v.len();
        format!(
            "p5 {:.1} p50 {:.1} p95 {:.1} (mm, + = GT inside)",
            v[n / 20],
            v[n / 2],
            v[19 * n / 20]
        )
    };
    let parts = |surf: &[glam::DVec3]| {
        let idx = bodyfuse::geometry::SurfaceIndex::new(
            bodyfuse::geometry::TriMesh::new(surf.to_vec(), model.data().triangles.clone())
                .unwrap(),
        )
        .unwrap();
        let mut acc = std::collections::BTreeMap::<&str, (f64, usize)>::new();
        for (i, p) in truth.rest.iter().enumerate() {
            let c = idx.closest_point(*p).unwrap();
            let part = model.data().parts[i].name();
            let y = p.y;
            let key = if part == "body" {
                if y > 0.3 {
                    "torso-up"
                } else if y > -0.05 {
                    "torso-low"
                } else {
                    "legs"
                }
            } else {
                part
            };
            let e = acc.entry(key).or_default();
            e.0 += c.distance_squared;
            e.1 += 1;
        }
        acc.iter()
            .map(|(k, (s, n))| format!("{k} {:.1}", (s / *n as f64).sqrt() * 1e3))
            .collect::<Vec<_>>()
            .join(", ")
    };
    eprintln!("pipeline fusion parts: {}", parts(tfu));
    for f in &r.frames {
        let a = f.alignment.as_ref().unwrap();
        eprintln!(
            "{}: GT rest vs T_cloth: {}",
            f.stem,
            sd(a.state.template.as_ref().unwrap(), &truth.rest)
        );
    }
    eprintln!("GT rest vs T_Fu: {}", sd(tfu, &truth.rest));
    for f in &r.frames {
        let a = f.alignment.as_ref().unwrap();
        let gt = truth.frame(&f.stem).unwrap();
        let pb = bodyfuse::model::PosedBody::new(
            model,
            a.state.template_ref(),
            &a.state.beta,
            &a.state.pose,
        );
        let je: f64 = pb
            .joints()
            .iter()
            .zip(&gt.joints)
            .map(|(a, b)| (*a - *b).length())
            .sum::<f64>()
            / gt.joints.len() as f64;
        let t = f.tracking.as_ref().unwrap();
        let pt = bodyfuse::model::PosedBody::new(
            model,
            t.state.template_ref(),
            &t.state.beta,
            &t.state.pose,
        );
        let jt: f64 = pt
            .joints()
            .iter()
            .zip(&gt.joints)
            .map(|(a, b)| (*a - *b).length())
            .sum::<f64>()
            / gt.joints.len() as f64;
        let rot: Vec<String> = a
            .state
            .pose
            .rotations
            .iter()
            .zip(&gt.pose.rotations)
            .take(4)
            .map(|(a, b)| format!("{:.1}", (*a - *b).length().to_degrees()))
            .collect();
        eprintln!("{}: alignment joint error {:.1} mm, tracking {:.1} mm; rot diff (deg) first joints {:?}", f.stem, je*1e3, jt*1e3, rot);
        let fu_t = bodyfuse::model::PosedBody::new(
            model,
            bodyfuse::model::Template::FreeForm(tfu),
            &r.fusion_shape.beta,
            &t.state.pose,
        )
        .vertices;
        let fu_a = bodyfuse::model::PosedBody::new(
            model,
            bodyfuse::model::Template::FreeForm(tfu),
            &r.fusion_shape.beta,
            &a.state.pose,
        )
        .vertices;
        let mo = f.model_only.as_ref().unwrap();
        let fu_m = bodyfuse::model::PosedBody::new(
            model,
            bodyfuse::model::Template::FreeForm(tfu),
            &r.fusion_shape.beta,
            &mo.pose,
        )
        .vertices;
        let mo_b = bodyfuse::model::PosedBody::new(
            model,
            bodyfuse::model::Template::Model,
            &mo.beta,
            &mo.pose,
        )
        .vertices;
        eprintln!("   T_Fu posed: tracked pose {:.2} mm, alignment pose {:.2} mm, model-only pose {:.2}; detailed {:.2} mm; model-only body {:.2}", error_mm(model, &fu_t, &gt.body), error_mm(model, &fu_a, &gt.body), error_mm(model, &fu_m, &gt.body), error_mm(model, &t.posed, &gt.body), error_mm(model, &mo_b, &gt.body));
    }
    let mfu = bodyfuse::model::shape::shaped_vertices(model, &r.fusion_shape.beta);
    eprintln!(
        "GT rest vs M(beta_Fu): {} err {:.2}",
        sd(&mfu, &truth.rest),
        error_mm(model, &mfu, &truth.rest)
    );
    eprintln!(
        "fusion energies {:?} inside {:.3} skin fraction {:.3}",
        r.fusion_shape.energies, r.fusion_shape.inside_fraction, r.skin_fraction
    );
    // Oracle: unpose the posed alignments with the true poses and refit the fusion.
    let mut templates = Vec::new();
    let mut vlabels = Vec::new();
    let mut templates_tr = Vec::new();
    for f in &r.frames {
        let a = f.alignment.as_ref().unwrap();
        let gt = truth.frame(&f.stem).unwrap();
        let pb = bodyfuse::model::PosedBody::new(
            model,
            bodyfuse::model::Template::Model,
            &truth.beta,
            &gt.pose,
        );
        templates.push(bodyfuse::model::unpose::unpose_vertices(
            model, &pb, &a.posed,
        ));
        let t = f.tracking.as_ref().unwrap();
        let pt = bodyfuse::model::PosedBody::new(
            model,
            bodyfuse::model::Template::Model,
            &r.fusion_shape.beta,
            &t.state.pose,
        );
        templates_tr.push(bodyfuse::model::unpose::unpose_vertices(
            model, &pt, &a.posed,
        ));
        vlabels.push(r.fusion_scan.labels[..model.n_vertices()].to_vec());
    }
    for (k, t) in templates.iter().enumerate().step_by(4) {
        eprintln!(
            "oracle template {k}: GT rest vs T: {} ; posed alignment vs posed GT: {}",
            sd(t, &truth.rest),
            sd(
                &r.frames[k].alignment.as_ref().unwrap().posed,
                &truth.frame(&r.frames[k].stem).unwrap().body
            )
        );
    }
    // Model-only poses with labels (section 4.1 terms), from the alignment's state.
    let mut templates_mo = Vec::new();
    let mut templates_bbar = Vec::new();
    let mut states = Vec::new();
    {
        let input = bodyfuse::pipeline::prepare_input(
            truth.sequence(),
            bodyfuse::io::convention::Choice::Auto,
            bodyfuse::io::convention::Choice::Auto,
        )
        .unwrap();
        let gl = truth.labels();
        let mut jerr = 0.0;
        for (k, f) in r.frames.iter().enumerate() {
            let a = f.alignment.as_ref().unwrap();
            let mut scan =
                bodyfuse::fit::FitScan::new(&input.frames[k].points, Some(&gl.frames[k].1))
                    .unwrap();
            let mesh =
                bodyfuse::geometry::TriMesh::new(a.posed.clone(), model.data().triangles.clone())
                    .unwrap();
            bodyfuse::fit::skin_weight::set_skin_weights_from_alignment(
                &mut scan,
                &mesh,
                &options.skin_weight,
            )
            .unwrap();
            let sub = scan.subsample(20000);
            let mut state = bodyfuse::fit::FitState {
                template: None,
                beta: a.state.beta.clone(),
                pose: a.state.pose.clone(),
            };
            let problem = bodyfuse::fit::Problem {
                model,
                scan: &sub,
                objective: bodyfuse::fit::Objective {
                    weights: options.weights,
                    scales: options.scales,
                    ..Default::default()
                },
                free: bodyfuse::fit::FreeVariables::model_only(model),
                stage: bodyfuse::fit::FitStage::ModelOnly,
            };
            let mut ws = bodyfuse::fit::Workspace::new();
            bodyfuse::fit::minimize(
                &problem,
                &mut state,
                &bodyfuse::fit::SolverOptions {
                    max_iterations: 20,
                    ..Default::default()
                },
                &mut ws,
                &mut bodyfuse::fit::NoProgress,
            )
            .unwrap();
            let gt = truth.frame(&f.stem).unwrap();
            let pm = bodyfuse::model::PosedBody::new(
                model,
                bodyfuse::model::Template::Model,
                &state.beta,
                &state.pose,
            );
            jerr += pm
                .joints()
                .iter()
                .zip(&gt.joints)
                .map(|(a, b)| (*a - *b).length())
                .sum::<f64>()
                / gt.joints.len() as f64;
            let pu = bodyfuse::model::PosedBody::new(
                model,
                bodyfuse::model::Template::Model,
                &state.beta,
                &state.pose,
            );
            templates_mo.push(bodyfuse::model::unpose::unpose_vertices(
                model, &pu, &a.posed,
            ));
            states.push(state);
        }
        let mut bbar = vec![0.0; model.n_shape()];
        for st in &states {
            for (b, x) in bbar.iter_mut().zip(&st.beta) {
                *b += x / states.len() as f64;
            }
        }
        for (k, f) in r.frames.iter().enumerate() {
            let pu = bodyfuse::model::PosedBody::new(
                model,
                bodyfuse::model::Template::Model,
                &bbar,
                &states[k].pose,
            );
            templates_bbar.push(bodyfuse::model::unpose::unpose_vertices(
                model,
                &pu,
                &f.alignment.as_ref().unwrap().posed,
            ));
        }
        eprintln!(
            "model-only joint error mean {:.1} mm",
            jerr / r.frames.len() as f64 * 1e3
        );
    }
    for (name, temps) in [
        ("oracle", &templates),
        ("tracked-pose", &templates_tr),
        ("model-only-pose own beta", &templates_mo),
        ("model-only-pose mean beta", &templates_bbar),
    ] {
        let refs: Vec<&[glam::DVec3]> = temps.iter().map(|t| t.as_slice()).collect();
        let input = bodyfuse::pipeline::prepare_input(
            truth.sequence(),
            bodyfuse::io::convention::Choice::Auto,
            bodyfuse::io::convention::Choice::Auto,
        )
        .unwrap();
        let gl = truth.labels();
        let labs: Vec<Vec<bodyfuse::fit::PointLabel>> = r
            .frames
            .iter()
            .enumerate()
            .map(|(k, f)| {
                bodyfuse::pipeline::segmentation::vertex_labels(
                    &f.alignment.as_ref().unwrap().posed,
                    &input.frames[k].points,
                    &gl.frames[k].1,
                )
                .unwrap()
            })
            .collect();
        let obs: Vec<Vec<bool>> = r
            .frames
            .iter()
            .enumerate()
            .map(|(k, f)| {
                bodyfuse::pipeline::fusion_scan::observed_vertices(
                    &f.alignment.as_ref().unwrap().posed,
                    &input.frames[k].points,
                    options.fusion_scan.max_support_distance,
                )
            })
            .collect();
        let fs = bodyfuse::pipeline::FusionScan::new(&refs, &labs, &obs).unwrap();
        let mut sink = |_e: PipelineEvent| ControlFlow::Continue(());
        let mut relay = bodyfuse::pipeline::progress::FitRelay::new(
            PipelineStage::FusionShape,
            None,
            &mut sink,
        );
        let fu = bodyfuse::pipeline::fusion_shape::fit_fusion_shape(
            model,
            &fs,
            &r.fusion_shape.beta,
            &options,
            &mut relay,
        )
        .unwrap();
        eprintln!(
            "{name} fusion: {:.2} mm ({}) parts {}",
            error_mm(model, &fu.template, &truth.rest),
            sd(&fu.template, &truth.rest),
            parts(&fu.template)
        );
    }
    let _ = vlabels;
    let s = score(model, &r, &truth);
    eprintln!(
        "fusion {:.2} detailed {:.2} timings {:?}",
        s.fusion_mm, s.detailed_mm, r.timings
    );
}
