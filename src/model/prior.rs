//! The Gaussian pose prior of Eq. (6), `E_prior = (theta - mu)^T Sigma^-1 (theta - mu)`, and the
//! built-in anatomical prior used when a model carries none.
//!
//! No free motion-capture prior exists for the default model's data, so the built-in prior is
//! honest about what it is: independent per-joint Gaussians on axis-angle, zero-mean at the rest
//! pose (except a slightly bent knee), with standard deviations set from anatomical ranges of
//! motion and oriented along each bone (flexion, abduction, twist axes). The global orientation is
//! free. Any other Gaussian (e.g. learned from mocap) replaces it through [`PosePrior::new`].

use super::error::invalid;
use super::skeleton::Skeleton;
use super::ModelError;
use glam::{DMat3, DVec3};

/// A Gaussian prior over the `3 J` pose vector (translation excluded).
#[derive(Clone, Debug, PartialEq)]
pub struct PosePrior {
    mean: Vec<f64>,
    /// `Sigma^-1`, `n x n` row-major, symmetric positive semi-definite.
    precision: Vec<f64>,
    /// Upper-triangular `L` with `L^T L = Sigma^-1`, `n x n` row-major.
    sqrt_information: Vec<f64>,
    description: String,
}

impl PosePrior {
    /// A prior from its mean and inverse covariance (`n x n` row-major; rows of zeros leave a
    /// parameter free). Fails unless the precision is finite, symmetric and positive semi-definite.
    pub fn new(
        mean: Vec<f64>,
        precision: Vec<f64>,
        description: impl Into<String>,
    ) -> Result<Self, ModelError> {
        let n = mean.len();
        if precision.len() != n * n || mean.iter().chain(&precision).any(|x| !x.is_finite()) {
            return Err(invalid!("a pose prior needs a finite {n} x {n} precision"));
        }
        let scale = precision
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs()))
            .max(1e-300);
        for r in 0..n {
            for c in 0..r {
                if (precision[r * n + c] - precision[c * n + r]).abs() > 1e-9 * scale {
                    return Err(invalid!("the pose prior's precision is not symmetric"));
                }
            }
        }
        let sqrt_information = cholesky_upper(&precision, n)
            .ok_or_else(|| invalid!("the pose prior's precision is not positive semi-definite"))?;
        Ok(Self {
            mean,
            precision,
            sqrt_information,
            description: description.into(),
        })
    }

    /// The built-in anatomical prior for `skeleton` at rest joints `rest_joints` (see the module
    /// docs; the ranges are in `docs/body-model.md`).
    pub fn anatomical(skeleton: &Skeleton, rest_joints: &[DVec3]) -> Self {
        let n = 3 * skeleton.len();
        let mut mean = vec![0.0; n];
        let mut precision = vec![0.0; n * n];
        for j in 1..skeleton.len() {
            let frame = anatomical_frame(skeleton, rest_joints, j);
            let (sigma, flex_mean) = ranges(&skeleton.names()[j]);
            let sigma = sigma.map(f64::to_radians);
            let inv = DMat3::from_diagonal(DVec3::new(
                1.0 / (sigma[0] * sigma[0]),
                1.0 / (sigma[1] * sigma[1]),
                1.0 / (sigma[2] * sigma[2]),
            ));
            let block = frame * inv * frame.transpose();
            let mu = frame.col(0) * flex_mean.to_radians();
            for r in 0..3 {
                mean[3 * j + r] = mu[r];
                for c in 0..3 {
                    precision[(3 * j + r) * n + 3 * j + c] = block.col(c)[r];
                }
            }
        }
        Self::new(
            mean,
            precision,
            "anatomical: per-joint Gaussians from ranges of motion (built-in table v1)",
        )
        .expect("the anatomical prior is positive semi-definite by construction")
    }

    /// Number of pose values.
    pub fn len(&self) -> usize {
        self.mean.len()
    }

    /// True for a prior over nothing.
    pub fn is_empty(&self) -> bool {
        self.mean.is_empty()
    }

    /// The mean pose `mu` (flat axis-angle).
    pub fn mean(&self) -> &[f64] {
        &self.mean
    }

    /// The precision `Sigma^-1`, row-major.
    pub fn precision(&self) -> &[f64] {
        &self.precision
    }

    /// What the prior is and where it comes from.
    pub fn description(&self) -> &str {
        &self.description
    }

    /// `E_prior(theta)` of Eq. (6).
    pub fn energy(&self, theta: &[f64]) -> f64 {
        let mut r = vec![0.0; self.len()];
        self.residuals(theta, &mut r);
        r.iter().map(|x| x * x).sum()
    }

    /// Writes `dE_prior / dtheta = 2 Sigma^-1 (theta - mu)` into `out`.
    pub fn gradient(&self, theta: &[f64], out: &mut [f64]) {
        let n = self.len();
        assert!(
            theta.len() == n && out.len() == n,
            "pose vectors of length {n}"
        );
        for r in 0..n {
            out[r] = 2.0
                * (0..n)
                    .map(|c| self.precision[r * n + c] * (theta[c] - self.mean[c]))
                    .sum::<f64>();
        }
    }

    /// Gauss-Newton residuals `r = L (theta - mu)` with `|r|^2 = E_prior` (written into `out`).
    pub fn residuals(&self, theta: &[f64], out: &mut [f64]) {
        let n = self.len();
        assert!(
            theta.len() == n && out.len() == n,
            "pose vectors of length {n}"
        );
        for r in 0..n {
            out[r] = (r..n)
                .map(|c| self.sqrt_information[r * n + c] * (theta[c] - self.mean[c]))
                .sum();
        }
    }

    /// `dr / dtheta = L` (upper triangular, `n x n` row-major).
    pub fn residual_jacobian(&self) -> &[f64] {
        &self.sqrt_information
    }
}

/// Upper `L` with `L^T L = A` for symmetric positive semi-definite `A` (zero pivots give zero rows).
fn cholesky_upper(a: &[f64], n: usize) -> Option<Vec<f64>> {
    let mut l = vec![0.0; n * n];
    let scale = (0..n).fold(0.0f64, |m, i| m.max(a[i * n + i].abs()));
    let tol = 1e-12 * scale.max(1e-300);
    for j in 0..n {
        let d = a[j * n + j] - (0..j).map(|k| l[k * n + j] * l[k * n + j]).sum::<f64>();
        if d < -1e-8 * scale.max(1e-300) {
            return None;
        }
        if d <= tol {
            // Zero pivot: the rest of this row of A must be (numerically) explained already.
            for c in j + 1..n {
                let off = a[j * n + c] - (0..j).map(|k| l[k * n + j] * l[k * n + c]).sum::<f64>();
                if off.abs() > 1e-6 * scale.max(1e-300) {
                    return None;
                }
            }
            continue;
        }
        let djj = d.sqrt();
        l[j * n + j] = djj;
        for c in j + 1..n {
            let off = a[j * n + c] - (0..j).map(|k| l[k * n + j] * l[k * n + c]).sum::<f64>();
            l[j * n + c] = off / djj;
        }
    }
    Some(l)
}

/// Orthonormal columns (flexion axis, abduction axis, twist axis) for joint `j`: the twist axis is
/// the bone to the joint's first child (or from its parent, for end joints), the flexion axis is
/// `+Z x twist` (lateral for limbs hanging down or sideways), the abduction axis completes the frame.
fn anatomical_frame(skeleton: &Skeleton, rest: &[DVec3], j: usize) -> DMat3 {
    let bone = match skeleton.children(j).next() {
        Some(c) => rest[c] - rest[j],
        None => skeleton
            .parent(j)
            .map(|p| rest[j] - rest[p])
            .unwrap_or(DVec3::Y),
    };
    let twist = bone.try_normalize().unwrap_or(DVec3::Y);
    let flex = DVec3::Z.cross(twist).try_normalize().unwrap_or(DVec3::X);
    let abduction = twist.cross(flex);
    DMat3::from_cols(flex, abduction, twist)
}

/// Standard deviations (degrees) about the (flexion, abduction, twist) axes and the mean flexion,
/// about a quarter of each anatomical range of motion.
fn ranges(name: &str) -> ([f64; 3], f64) {
    let side = name
        .strip_prefix("left_")
        .or_else(|| name.strip_prefix("right_"))
        .unwrap_or(name);
    match side {
        "hip" => ([35.0, 20.0, 20.0], 0.0),
        // Positive flexion swings the shank backwards (rest legs hang down): a slightly bent knee.
        "knee" => ([40.0, 5.0, 8.0], 20.0),
        "ankle" => ([18.0, 10.0, 12.0], 0.0),
        "foot" => ([15.0, 5.0, 5.0], 0.0),
        "spine1" => ([12.0, 8.0, 8.0], 0.0),
        "spine2" | "spine3" => ([8.0, 6.0, 8.0], 0.0),
        "neck" => ([20.0, 10.0, 18.0], 0.0),
        "head" => ([15.0, 10.0, 18.0], 0.0),
        "collar" => ([10.0, 10.0, 5.0], 0.0),
        "shoulder" => ([45.0, 45.0, 35.0], 0.0),
        "elbow" => ([40.0, 8.0, 30.0], 0.0),
        "wrist" => ([20.0, 10.0, 20.0], 0.0),
        "hand" => ([15.0, 10.0, 10.0], 0.0),
        _ => ([30.0, 30.0, 30.0], 0.0),
    }
}
