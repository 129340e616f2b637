//! Shape blend shapes and joints as a function of shape: `M(beta, 0) = T_mu + B_s(beta)`
//! (Eq. 2 without pose) and `J(beta)`.

use super::BodyModel;
use glam::DVec3;

/// Checks a shape vector's length; missing trailing components count as zero, extra ones are an error.
fn check_beta(model: &BodyModel, beta: &[f64]) {
    assert!(
        beta.len() <= model.n_shape(),
        "{} shape coefficients for a {}-component model",
        beta.len(),
        model.n_shape()
    );
}

/// `M(beta, 0) = T_mu + B_s beta` (Eq. 2 at the rest pose), written into `out` (N vertices).
/// `beta` may be shorter than the model's `K` (the rest count as zero).
pub fn shaped_vertices_into(model: &BodyModel, beta: &[f64], out: &mut Vec<DVec3>) {
    check_beta(model, beta);
    let d = model.data();
    out.clear();
    out.extend(d.template.iter().enumerate().map(|(i, t)| {
        let dirs = model.shape_dirs_of(i);
        let k = d.n_shape;
        let mut v = *t;
        for c in 0..3 {
            let row = &dirs[c * k..c * k + beta.len()];
            v[c] += row
                .iter()
                .zip(beta)
                .map(|(&b, &x)| b as f64 * x)
                .sum::<f64>();
        }
        v
    }));
}

/// `M(beta, 0) = T_mu + B_s beta` (Eq. 2 at the rest pose).
pub fn shaped_vertices(model: &BodyModel, beta: &[f64]) -> Vec<DVec3> {
    let mut out = Vec::with_capacity(model.n_vertices());
    shaped_vertices_into(model, beta, &mut out);
    out
}

/// Rest joints `J(beta) = J(0) + sum_k beta_k dJ/dbeta_k` (linear in shape; never regressed
/// from a free-form template's vertices).
pub fn joints(model: &BodyModel, beta: &[f64]) -> Vec<DVec3> {
    check_beta(model, beta);
    let d = model.data();
    let k = d.n_shape;
    d.joint_template
        .iter()
        .enumerate()
        .map(|(j, &j0)| {
            let dirs = &d.joint_shape_dirs[j * k..j * k + beta.len()];
            j0 + dirs.iter().zip(beta).map(|(&dj, &b)| dj * b).sum::<DVec3>()
        })
        .collect()
}
