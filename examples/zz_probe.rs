#[path = "../tests/pipeline_common/mod.rs"]
mod common;
use bodyfuse::geometry::{SurfaceIndex, TriMesh};
use bodyfuse::model::default_model::default_model;
use bodyfuse::pipeline::segmentation::default_segmenter;
use bodyfuse::pipeline::*;
use common::*;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let (outfit, motion, frames, points, cloth) = (
        a[1].as_str(),
        a[2].as_str(),
        a[3].parse().unwrap(),
        a[4].parse().unwrap(),
        a[5] == "cloth",
    );
    let model = default_model();
    let truth = synthetic(model, outfit, motion, frames, points, 0);
    let options = PipelineOptions::default();
    let mut seg = default_segmenter(cloth);
    let r = fit_sequence_with(
        model,
        truth.sequence(),
        &options,
        seg.as_mut(),
        &mut NoPipelineProgress,
    )
    .unwrap();
    let s = score(model, &r, &truth);
    println!(
        "detailed {:.2} fusion canonical {:.2} frames {:?}",
        s.detailed_mm,
        s.fusion_mm,
        s.frames
            .iter()
            .map(|f| (f.1 * 10.0).round() / 10.0)
            .collect::<Vec<_>>()
    );
    per_frame(model, &r, &truth);
    println!(
        "fusion inside fraction {:.3} energies {:?}",
        r.fusion_shape.inside_fraction, r.fusion_shape.energies
    );
    // per joint canonical breakdown
    let fu = &r.fusion_shape.template;
    let index =
        SurfaceIndex::new(TriMesh::new(fu.clone(), model.data().triangles.clone()).unwrap())
            .unwrap();
    let dom = model.data().skin.dominant_joints();
    let nj = model.n_joints();
    let mut sums = vec![(0.0f64, 0.0f64, 0usize, glam::DVec3::ZERO); nj];
    for (i, p) in truth.rest.iter().enumerate() {
        let c = index.closest_point(*p).unwrap();
        let j = dom[i];
        sums[j].0 += c.distance_squared;
        sums[j].1 -= index.signed_distance(*p, &c);
        sums[j].2 += 1;
        sums[j].3 += fu[i] - *p;
    }
    let names = model.skeleton().names();
    for j in 0..nj {
        let s = sums[j];
        if s.2 == 0 {
            continue;
        }
        let n = s.2 as f64;
        println!(
            "{:>16} rms {:6.1} signed {:+6.1} shift {:6.1} {:6.1} {:6.1}",
            names[j],
            (s.0 / n).sqrt() * 1e3,
            s.1 / n * 1e3,
            s.3.x / n * 1e3,
            s.3.y / n * 1e3,
            s.3.z / n * 1e3
        );
    }
}
pub fn per_frame(
    model: &bodyfuse::model::BodyModel,
    r: &SequenceResult,
    truth: &common::Synthetic,
) {
    let dom = model.data().skin.dominant_joints();
    let names = model.skeleton().names();
    for f in r.fitted() {
        let gt = truth.frame(&f.stem).unwrap();
        let body = f.body().unwrap();
        let mut sums = vec![(0.0f64, 0usize, glam::DVec3::ZERO); model.n_joints()];
        for i in 0..gt.body.len() {
            let d = body[i] - gt.body[i];
            sums[dom[i]].0 += d.length_squared();
            sums[dom[i]].1 += 1;
            sums[dom[i]].2 += d;
        }
        let mut rows: Vec<(f64, usize)> = sums
            .iter()
            .enumerate()
            .filter(|s| s.1 .1 > 0)
            .map(|(j, s)| ((s.0 / s.1 as f64).sqrt() * 1e3, j))
            .collect();
        rows.sort_by(|a, b| b.0.total_cmp(&a.0));
        let txt: Vec<String> = rows
            .iter()
            .take(6)
            .map(|(e, j)| {
                let v = sums[*j].2 / sums[*j].1 as f64 * 1e3;
                format!("{} {:.0} ({:.0} {:.0} {:.0})", names[*j], e, v.x, v.y, v.z)
            })
            .collect();
        let mo = f.model_only.as_ref().map(|m| {
            let b = bodyfuse::model::PosedBody::new(
                model,
                bodyfuse::model::Template::Model,
                &m.beta,
                &m.pose,
            )
            .vertices;
            error_mm(model, &b, &gt.body)
        });
        let al = f
            .alignment
            .as_ref()
            .map(|a| error_mm(model, &a.posed, &gt.body));
        println!(
            "{} model-only {:?} alignment {:?}: {}",
            f.stem,
            mo,
            al,
            txt.join(", ")
        );
    }
}
