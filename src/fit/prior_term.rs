//! E_prior, Eq. 6: the Mahalanobis pose prior `(theta - mu)^T Sigma^-1 (theta - mu)` through the
//! model's [`PosePrior`] Gauss-Newton residuals, the optional shape prior `|beta - mean|^2`
//! (beta has unit variance in the default model; the mean is zero unless the objective names
//! one, [`super::Objective::shape_mean`]), and the shape bound
//! `sum_k max(0, |beta_k| - SHAPE_BOUND)^2` (not in the paper).

use crate::model::{BodyModel, PosePrior};

/// How many standard deviations from the mean shape beta may go free of cost (the shape bound):
/// the fitted people of the synthetic sequences stay within 4-8.2.
pub const SHAPE_BOUND: f64 = 10.0;

/// How far `b` lies beyond the shape bound (0 within it), signed like `b`.
fn beyond_bound(b: f64) -> f64 {
    b.signum() * (b.abs() - SHAPE_BOUND).max(0.0)
}

/// Component `k` of `beta - mean` (`mean` zero when `None`, and past its end).
fn shape_offset(beta: &[f64], mean: Option<&[f64]>, k: usize) -> f64 {
    beta[k] - mean.and_then(|m| m.get(k)).copied().unwrap_or(0.0)
}

/// The weighted prior energies `(lambda_prior E_prior, lambda_shape |beta - mean|^2 +
/// lambda_bound sum_k max(0, |beta_k| - SHAPE_BOUND)^2)` (`shape_mean`:
/// [`super::Objective::shape_mean`]).
pub fn prior_energy(
    prior: &PosePrior,
    theta: &[f64],
    beta: &[f64],
    shape_mean: Option<&[f64]>,
    l_pose: f64,
    [l_shape, l_bound]: [f64; 2],
) -> (f64, f64) {
    let pose = if l_pose > 0.0 {
        l_pose * prior.energy(theta)
    } else {
        0.0
    };
    let shape = l_shape
        * (0..beta.len())
            .map(|k| shape_offset(beta, shape_mean, k).powi(2))
            .sum::<f64>();
    let bound = l_bound * beta.iter().map(|&b| beyond_bound(b).powi(2)).sum::<f64>();
    (pose, shape + bound)
}

/// Adds the priors' Gauss-Newton blocks over the model's global columns (pose `3j + a`, shape
/// `3J + k`): `H += l L^T L`, `g += l L^T r` for the pose, `H += l_s I`,
/// `g += l_s (beta - mean)` for the shape, and for each `beta_k` beyond the bound
/// `H += l_b`, `g += l_b (beta_k - sign(beta_k) SHAPE_BOUND)`. `hessian` is `P x P` row-major
/// with `P` the model's global column count.
#[allow(clippy::too_many_arguments)]
pub fn add_prior_blocks(
    model: &BodyModel,
    theta: &[f64],
    beta: &[f64],
    shape_mean: Option<&[f64]>,
    l_pose: f64,
    [l_shape, l_bound]: [f64; 2],
    hessian: &mut [f64],
    gradient: &mut [f64],
) {
    let p = gradient.len();
    let n = model.n_pose();
    if l_pose > 0.0 {
        let prior = &model.data().pose_prior;
        let l = prior.residual_jacobian();
        let mut r = vec![0.0; n];
        prior.residuals(theta, &mut r);
        for row in 0..n {
            if r[row] == 0.0 && l[row * n + row] == 0.0 {
                continue;
            }
            for a in row..n {
                let la = l[row * n + a];
                if la == 0.0 {
                    continue;
                }
                gradient[a] += l_pose * la * r[row];
                for b in row..n {
                    hessian[a * p + b] += l_pose * la * l[row * n + b];
                }
            }
        }
    }
    if l_shape > 0.0 {
        for k in 0..beta.len() {
            let c = n + k;
            hessian[c * p + c] += l_shape;
            gradient[c] += l_shape * shape_offset(beta, shape_mean, k);
        }
    }
    if l_bound > 0.0 {
        for (k, &b) in beta.iter().enumerate() {
            let beyond = beyond_bound(b);
            if beyond != 0.0 {
                let c = n + k;
                hessian[c * p + c] += l_bound;
                gradient[c] += l_bound * beyond;
            }
        }
    }
}
