//! Pose-corrective blend shapes `B_p(theta)` of Eq. (2) (optional: SMPL files have them, the
//! default model does not): offsets linear in the entries of `R_j(theta_j) - I`, joints `j >= 1`.

use super::BodyModel;
use glam::{DMat3, DVec3};

/// The pose feature `vec(R_j - I)` for joints `1..J`, row-major per joint (length `9 (J - 1)`).
pub fn pose_features(local_rotations: &[DMat3]) -> Vec<f64> {
    let mut out = Vec::with_capacity(9 * local_rotations.len().saturating_sub(1));
    for r in &local_rotations[1..] {
        let m = *r - DMat3::IDENTITY;
        for row in 0..3 {
            for col in 0..3 {
                out.push(m.col(col)[row]);
            }
        }
    }
    out
}

/// Adds `B_p(theta)` of vertex `i` to `v` given the pose features; no-op without correctives.
pub fn add_pose_correctives(model: &BodyModel, features: &[f64], i: usize, v: &mut DVec3) {
    if let Some(dirs) = &model.data().pose_dirs {
        let p = features.len();
        let block = &dirs[3 * i * p..3 * (i + 1) * p];
        for c in 0..3 {
            v[c] += block[c * p..(c + 1) * p]
                .iter()
                .zip(features)
                .map(|(&d, &f)| d as f64 * f)
                .sum::<f64>();
        }
    }
}

/// `dB_p(vertex i) / dtheta_{j,a}` for joint `j >= 1` and axis `a`, from `dR_j/dtheta_{j,a}`.
pub fn pose_corrective_derivative(model: &BodyModel, i: usize, j: usize, d_rot: &DMat3) -> DVec3 {
    let Some(dirs) = &model.data().pose_dirs else {
        return DVec3::ZERO;
    };
    let p = 9 * (model.n_joints() - 1);
    let base = 9 * (j - 1);
    let mut out = DVec3::ZERO;
    for c in 0..3 {
        let row = &dirs[(3 * i + c) * p + base..(3 * i + c) * p + base + 9];
        let mut s = 0.0;
        for r in 0..3 {
            for q in 0..3 {
                s += row[3 * r + q] as f64 * d_rot.col(q)[r];
            }
        }
        out[c] = s;
    }
    out
}
