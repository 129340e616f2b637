//! Finite-difference checks of every Jacobian block of the posed body (Eq. 1) at random poses.

use bodyfuse::model::default_model::default_model;
use bodyfuse::model::synthetic::{synthetic_model, SplitMix};
use bodyfuse::model::{BodyJacobian, BodyModel, ParamLayout, Pose, PosedBody, Template};
use glam::DVec3;

fn random_pose(rng: &mut SplitMix, joints: usize, scale: f64) -> Pose {
    Pose {
        rotations: (0..joints).map(|_| rng.vec3(scale)).collect(),
        translation: rng.vec3(0.5),
    }
}

/// Posed vertices for a global parameter vector laid out as [`ParamLayout`].
fn pose_flat(model: &BodyModel, template: Option<&[DVec3]>, params: &[f64]) -> Vec<DVec3> {
    let layout = ParamLayout::of(model);
    let nj = layout.n_joints;
    let pose = Pose::from_flat(
        &params[..3 * nj],
        DVec3::from_slice(&params[layout.translation(0)..layout.translation(0) + 3]),
    );
    let beta = &params[3 * nj..3 * nj + layout.n_shape];
    let t = template.map_or(Template::Model, Template::FreeForm);
    PosedBody::new(model, t, beta, &pose).vertices
}

/// Compares analytic global-parameter columns with central differences for the given vertices.
fn check_global(
    model: &BodyModel,
    template: Option<&[DVec3]>,
    params: &[f64],
    vertices: &[usize],
    tol: f64,
) {
    let layout = ParamLayout::of(model);
    let nj = layout.n_joints;
    let pose = Pose::from_flat(
        &params[..3 * nj],
        DVec3::from_slice(&params[layout.translation(0)..]),
    );
    let beta = &params[3 * nj..3 * nj + layout.n_shape];
    let t = template.map_or(Template::Model, Template::FreeForm);
    let posed = PosedBody::new(model, t, beta, &pose);
    let jac = BodyJacobian::new(model, &posed);
    let mut analytic: Vec<Vec<DVec3>> = Vec::new();
    let mut masks = Vec::new();
    for &i in vertices {
        let mut out = vec![DVec3::splat(f64::NAN); layout.len()];
        masks.push(jac.write_vertex(i, &mut out));
        analytic.push(out);
    }
    let h = 1e-6;
    for col in 0..layout.len() {
        let mut p = params.to_vec();
        p[col] += h;
        let plus = pose_flat(model, template, &p);
        p[col] -= 2.0 * h;
        let minus = pose_flat(model, template, &p);
        for (n, &i) in vertices.iter().enumerate() {
            let fd = (plus[i] - minus[i]) / (2.0 * h);
            let a = analytic[n][col];
            assert!(
                (fd - a).length() < tol * (1.0 + fd.length()),
                "vertex {i} column {col}: analytic {a} vs finite difference {fd}"
            );
            if col < 3 * nj && masks[n] & (1 << (col / 3)) == 0 {
                assert_eq!(a, DVec3::ZERO, "vertex {i}: column {col} outside the mask");
                assert!(
                    fd.length() < 1e-7,
                    "vertex {i}: column {col} moves outside the mask"
                );
            }
        }
    }
}

fn random_params(rng: &mut SplitMix, model: &BodyModel, scale: f64) -> Vec<f64> {
    let layout = ParamLayout::of(model);
    let mut p: Vec<f64> = (0..layout.len())
        .map(|_| rng.uniform(-scale, scale))
        .collect();
    for k in 0..layout.n_shape {
        p[layout.shape(k)] = rng.uniform(-2.0, 2.0);
    }
    p
}

#[test]
fn synthetic_model_with_correctives_all_global_blocks() {
    let model = synthetic_model(7, 9, 60, 4, true);
    let mut rng = SplitMix(11);
    for _ in 0..3 {
        let params = random_params(&mut rng, &model, 1.2);
        check_global(&model, None, &params, &(0..60).collect::<Vec<_>>(), 1e-6);
    }
}

#[test]
fn synthetic_free_form_template_global_blocks() {
    let model = synthetic_model(3, 7, 40, 3, false);
    let mut rng = SplitMix(5);
    let template: Vec<DVec3> = model
        .data()
        .template
        .iter()
        .map(|&t| t + rng.vec3(0.05))
        .collect();
    let params = random_params(&mut rng, &model, 1.0);
    check_global(
        &model,
        Some(&template),
        &params,
        &(0..40).collect::<Vec<_>>(),
        1e-6,
    );
}

#[test]
fn template_block_is_the_blended_rotation() {
    for correctives in [false, true] {
        let model = synthetic_model(9, 6, 30, 2, correctives);
        let mut rng = SplitMix(2);
        let pose = random_pose(&mut rng, 6, 1.0);
        let template: Vec<DVec3> = model.data().template.clone();
        let posed = PosedBody::new(&model, Template::FreeForm(&template), &[0.3, -0.2], &pose);
        let jac = BodyJacobian::new(&model, &posed);
        let h = 1e-6;
        for i in 0..30 {
            for a in 0..3 {
                let mut t = template.clone();
                t[i][a] += h;
                let plus =
                    PosedBody::new(&model, Template::FreeForm(&t), &[0.3, -0.2], &pose).vertices[i];
                t[i][a] -= 2.0 * h;
                let minus =
                    PosedBody::new(&model, Template::FreeForm(&t), &[0.3, -0.2], &pose).vertices[i];
                let fd = (plus - minus) / (2.0 * h);
                assert!((fd - jac.template_block(i).col(a)).length() < 1e-7);
            }
        }
    }
}

#[test]
fn point_jacobian_is_the_barycentric_combination() {
    let model = synthetic_model(4, 8, 30, 3, true);
    let mut rng = SplitMix(8);
    let posed = PosedBody::new(
        &model,
        Template::Model,
        &[0.5, 0.1, -1.0],
        &random_pose(&mut rng, 8, 1.0),
    );
    let jac = BodyJacobian::new(&model, &posed);
    let n = jac.layout().len();
    let bary = DVec3::new(0.2, 0.5, 0.3);
    let mut point = vec![DVec3::ZERO; n];
    jac.add_point([3, 9, 17], bary, &mut point);
    let mut sum = vec![DVec3::ZERO; n];
    for (c, &v) in [3usize, 9, 17].iter().enumerate() {
        jac.add_vertex(v, bary[c], &mut sum);
    }
    for c in 0..n {
        assert!((point[c] - sum[c]).length() < 1e-12);
    }
}

#[test]
fn default_model_global_blocks_at_random_poses() {
    let model = default_model();
    let mut rng = SplitMix(2017);
    // Vertices across the body: hands, feet, head, torso.
    let vertices: Vec<usize> = (0..model.n_vertices()).step_by(331).collect();
    let params = random_params(&mut rng, model, 0.6);
    check_global(model, None, &params, &vertices, 2e-6);
}
