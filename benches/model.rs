//! Body model speed: posing the default model (Eq. 1, 13,380 vertices) and its full Jacobian
//! (every vertex's global columns), natively and as WebAssembly (`--target wasm32-wasip1`).

use bodyfuse::model::default_model::default_model;
use bodyfuse::model::presets::preset_pose;
use bodyfuse::model::{BodyJacobian, Pose, PosedBody, Template};
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use glam::DVec3;

fn bench(c: &mut Criterion) {
    let model = default_model();
    let mut pose: Pose = preset_pose(model, "walk").expect("preset");
    pose.rotations[0] = DVec3::new(0.1, 0.4, -0.05);
    pose.translation = DVec3::new(0.1, 0.0, 0.2);
    let beta = [0.8, -0.5, 0.3, 0.1];
    let template = PosedBody::new(model, Template::Model, &beta, &Pose::zero(24)).rest_vertices;

    let mut posed = PosedBody::new(model, Template::Model, &beta, &pose);
    c.bench_function("pose default model (shape space)", |b| {
        b.iter(|| posed.update(model, Template::Model, black_box(&beta), black_box(&pose)))
    });
    c.bench_function("pose default model (free-form template)", |b| {
        b.iter(|| {
            posed.update(
                model,
                Template::FreeForm(&template),
                black_box(&beta),
                black_box(&pose),
            )
        })
    });
    let posed = PosedBody::new(model, Template::Model, &beta, &pose);
    let jac = BodyJacobian::new(model, &posed);
    let mut out = vec![DVec3::ZERO; jac.layout().len()];
    c.bench_function(
        "full Jacobian, all vertices (pose + shape + translation)",
        |b| {
            b.iter(|| {
                let mut sum = DVec3::ZERO;
                for i in 0..model.n_vertices() {
                    jac.write_vertex(i, &mut out);
                    sum += out[7] + jac.template_block(i).col(0);
                }
                black_box(sum)
            })
        },
    );
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
