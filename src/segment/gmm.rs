//! Gaussian mixture models of colours (3-vectors, CIELAB here) with full covariances and an
//! optional uniform outlier component: log-likelihoods, and EM with optional per-sample
//! weights (so a class's mixture can be refitted from soft class memberships), initialised by
//! seeded k-means++ (on densely populated colours) and trimmed Lloyd iterations.
//!
//! The outlier component (a fixed density over the colour gamut, with a learned weight) takes
//! the colours no Gaussian explains (mis-textured points, specular highlights, stray points)
//! instead of letting a Gaussian spread out over them, and bounds how much any colour can say:
//! a colour far from both classes' Gaussians has log-odds near the ratio of their outlier weights.

use super::kmeans::{dense_points, kmeans_plus_plus, trimmed_lloyd};
use crate::random::SplitMix;
use glam::{DMat3, DVec3};

/// `ln(2 pi)`.
const LN_2PI: f64 = 1.837_877_066_409_345_3;

/// A 3-D normal distribution, kept with the Cholesky factor of its covariance.
#[derive(Clone, Debug, PartialEq)]
pub struct Gaussian {
    mean: DVec3,
    covariance: DMat3,
    /// Lower Cholesky factor entries `l00, l10, l11, l20, l21, l22`.
    chol: [f64; 6],
    /// `-1.5 ln(2 pi) - ln det(L)`.
    log_norm: f64,
}

impl Gaussian {
    /// A Gaussian with `mean` and `covariance` plus `min_variance` on the diagonal (keeps it
    /// positive definite for degenerate data); `None` for non-finite input.
    pub fn new(mean: DVec3, covariance: DMat3, min_variance: f64) -> Option<Self> {
        if !mean.is_finite() || !covariance.is_finite() {
            return None;
        }
        let c = covariance + DMat3::from_diagonal(DVec3::splat(min_variance.max(1e-9)));
        let c = (c + c.transpose()) * 0.5;
        let chol = cholesky(&c)?;
        let log_norm = -1.5 * LN_2PI - (chol[0] * chol[2] * chol[5]).ln();
        Some(Self {
            mean,
            covariance: c,
            chol,
            log_norm,
        })
    }

    /// The mean.
    pub fn mean(&self) -> DVec3 {
        self.mean
    }

    /// The covariance (with the variance floor added).
    pub fn covariance(&self) -> DMat3 {
        self.covariance
    }

    /// `ln N(x; mean, covariance)`.
    pub fn log_density(&self, x: DVec3) -> f64 {
        let [l00, l10, l11, l20, l21, l22] = self.chol;
        let d = x - self.mean;
        let y0 = d.x / l00;
        let y1 = (d.y - l10 * y0) / l11;
        let y2 = (d.z - l20 * y0 - l21 * y1) / l22;
        self.log_norm - 0.5 * (y0 * y0 + y1 * y1 + y2 * y2)
    }
}

/// Cholesky factor of a symmetric 3x3 matrix, `None` unless it is positive definite.
fn cholesky(c: &DMat3) -> Option<[f64; 6]> {
    let a = |r: usize, col: usize| c.col(col)[r];
    let l00 = a(0, 0).sqrt();
    let l10 = a(1, 0) / l00;
    let l20 = a(2, 0) / l00;
    let l11 = (a(1, 1) - l10 * l10).sqrt();
    let l21 = (a(2, 1) - l20 * l10) / l11;
    let l22 = (a(2, 2) - l20 * l20 - l21 * l21).sqrt();
    let factor = [l00, l10, l11, l20, l21, l22];
    (factor.iter().all(|v| v.is_finite()) && l00 > 0.0 && l11 > 0.0 && l22 > 0.0).then_some(factor)
}

/// The uniform outlier component of a mixture.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outliers {
    /// `ln` of its density (e.g. minus the log-volume of the colour gamut).
    pub log_density: f64,
    /// Its weight never falls below this (so every colour keeps a floor likelihood).
    pub min_weight: f64,
}

/// How a mixture is fitted.
#[derive(Clone, Debug, PartialEq)]
pub struct GmmOptions {
    /// Number of Gaussian components (fewer when the data has fewer distinct values).
    pub components: usize,
    /// Most EM iterations.
    pub iterations: usize,
    /// Lloyd iterations of the k-means initialisation.
    pub kmeans_iterations: usize,
    /// Fraction of the samples farthest from their k-means centre left out of the
    /// initialisation (they start in the outlier component, if any).
    pub trim: f64,
    /// k-means++ picks its centres among samples in cubic cells of this side (colour units)
    /// holding at least `seeding_density` of the samples, so that scattered colours cannot
    /// become centres; 0 seeds from all samples.
    pub seeding_cell: f64,
    /// Fraction of the samples a cell must hold to seed k-means++.
    pub seeding_density: f64,
    /// Floor added to every covariance's diagonal (squared colour units).
    pub min_variance: f64,
    /// EM stops when the mean log-likelihood per sample improves by less than this.
    pub tolerance: f64,
    /// Gaussians whose mixing weight falls below this are dropped (a nearly empty component
    /// would otherwise spread out to swallow stray colours).
    pub min_weight: f64,
    /// The uniform outlier component, if any.
    pub outliers: Option<Outliers>,
    /// Seed of the k-means++ initialisation.
    pub seed: u64,
}

impl Default for GmmOptions {
    fn default() -> Self {
        Self {
            components: 3,
            iterations: 30,
            kmeans_iterations: 10,
            trim: 0.0,
            seeding_cell: 0.0,
            seeding_density: 0.0,
            min_variance: 1.0,
            tolerance: 1e-4,
            min_weight: 0.01,
            outliers: None,
            seed: 0,
        }
    }
}

/// A mixture of Gaussians, optionally with a uniform outlier component.
#[derive(Clone, Debug, PartialEq)]
pub struct Gmm {
    components: Vec<Gaussian>,
    /// Natural logarithms of the Gaussians' mixing weights (with the outlier weight they sum
    /// to 1).
    log_weights: Vec<f64>,
    /// `(ln weight, ln density)` of the outlier component, if any.
    outlier: Option<(f64, f64)>,
}

impl Gmm {
    /// A mixture from Gaussians and weights (normalised to sum to 1), without outlier
    /// component; `None` if empty, of different lengths, or without positive total weight.
    pub fn new(components: Vec<Gaussian>, weights: &[f64]) -> Option<Self> {
        Self::with_outliers(components, weights, None)
    }

    /// A mixture from Gaussians, their weights and an optional `(weight, ln density)` outlier
    /// component; all weights are normalised to sum to 1. With an outlier component the
    /// Gaussians may be absent (a uniform model).
    pub fn with_outliers(
        components: Vec<Gaussian>,
        weights: &[f64],
        outlier: Option<(f64, f64)>,
    ) -> Option<Self> {
        let valid = |w: f64| w.is_finite() && w > 0.0;
        let outlier_weight = outlier.map_or(0.0, |(w, _)| if valid(w) { w } else { 0.0 });
        let total: f64 =
            weights.iter().copied().filter(|&w| valid(w)).sum::<f64>() + outlier_weight;
        if (components.is_empty() && outlier_weight == 0.0)
            || components.len() != weights.len()
            || total.is_nan()
            || total <= 0.0
        {
            return None;
        }
        let ln = |w: f64| {
            if valid(w) {
                (w / total).ln()
            } else {
                f64::NEG_INFINITY
            }
        };
        Some(Self {
            components,
            log_weights: weights.iter().map(|&w| ln(w)).collect(),
            outlier: outlier.map(|(w, d)| (ln(w), d)),
        })
    }

    /// Fits a mixture to `samples` (k-means++ and trimmed Lloyd, then EM); `None` when there
    /// are no finite samples.
    pub fn fit(samples: &[DVec3], options: &GmmOptions) -> Option<Self> {
        let weights = vec![1.0; samples.len()];
        Self::fit_weighted(samples, &weights, options)
    }

    /// [`Gmm::fit`] with a non-negative weight per sample (a distinct colour weighted by how
    /// many points have it counts as that many samples; weight 0 is ignored).
    pub fn fit_weighted(samples: &[DVec3], weights: &[f64], options: &GmmOptions) -> Option<Self> {
        let mut rng = SplitMix::new(options.seed);
        let k = options.components.max(1);
        let total: f64 = samples
            .iter()
            .zip(weights)
            .filter(|(s, w)| s.is_finite() && **w > 0.0)
            .map(|(_, w)| w)
            .sum();
        let seeding = dense_points(
            samples,
            weights,
            options.seeding_cell,
            options.seeding_density * total,
            k,
        );
        let mut centres = kmeans_plus_plus(samples, weights, &seeding, k, &mut rng);
        if centres.is_empty() {
            return None;
        }
        let assignment = trimmed_lloyd(
            samples,
            weights,
            &mut centres,
            options.kmeans_iterations,
            options.trim,
        );
        // Hard responsibilities; trimmed samples go to the outlier column (or nowhere).
        let k = centres.len();
        let columns = k + options.outliers.is_some() as usize;
        let mut resp = vec![0.0; samples.len() * columns];
        for (i, a) in assignment.iter().enumerate() {
            let usable = samples[i].is_finite() && weights.get(i).is_some_and(|&w| w > 0.0);
            match a {
                Some(j) => resp[i * columns + j] = 1.0,
                None if usable && columns > k => resp[i * columns + k] = 1.0,
                None => {}
            }
        }
        let mut gmm = m_step(samples, weights, &resp, k, options)?;
        gmm.refine(samples, weights, options);
        Some(gmm)
    }

    /// EM iterations from the current parameters on weighted samples (at most
    /// `options.iterations`, stopping at `options.tolerance`). The outlier component's weight is
    /// learned when `options.outliers` is set (its density is the options' one).
    pub fn refine(&mut self, samples: &[DVec3], weights: &[f64], options: &GmmOptions) {
        let mut previous = f64::NEG_INFINITY;
        for _ in 0..options.iterations {
            let (resp, mean_ll) = self.responsibilities(samples, weights, options);
            if let Some(next) = m_step(samples, weights, &resp, self.components.len(), options) {
                *self = next;
            }
            if mean_ll - previous < options.tolerance {
                break;
            }
            previous = mean_ll;
        }
    }

    /// The Gaussian components.
    pub fn components(&self) -> &[Gaussian] {
        &self.components
    }

    /// The Gaussians' mixing weights.
    pub fn weights(&self) -> Vec<f64> {
        self.log_weights.iter().map(|w| w.exp()).collect()
    }

    /// The outlier component's weight (0 without one).
    pub fn outlier_weight(&self) -> f64 {
        self.outlier.map_or(0.0, |(w, _)| w.exp())
    }

    /// `ln p(x)` under the mixture (log-sum-exp over the components).
    pub fn log_likelihood(&self, x: DVec3) -> f64 {
        let mut terms = [0.0f64; 17];
        let n = self.components.len() + self.outlier.is_some() as usize;
        if n <= terms.len() {
            let terms = &mut terms[..n];
            self.log_terms(x, self.outlier, terms);
            log_sum_exp(terms)
        } else {
            let mut terms = vec![0.0; n];
            self.log_terms(x, self.outlier, &mut terms);
            log_sum_exp(&terms)
        }
    }

    /// `ln p(x)` of the Gaussian part alone, renormalised (the outlier component left out).
    pub fn inlier_log_likelihood(&self, x: DVec3) -> f64 {
        let share = 1.0 - self.outlier_weight();
        let mut terms = vec![0.0; self.components.len()];
        self.log_terms(x, None, &mut terms);
        log_sum_exp(&terms) - share.max(f64::MIN_POSITIVE).ln()
    }

    /// Whether the Gaussians explain `x` better than the outlier component does.
    pub fn is_inlier(&self, x: DVec3) -> bool {
        match self.outlier {
            None => true,
            Some((w, d)) => {
                let mut terms = vec![0.0; self.components.len()];
                self.log_terms(x, None, &mut terms);
                log_sum_exp(&terms) > w + d
            }
        }
    }

    /// `ln(weight density)` of each component at `x`, the outlier term `outlier` last if given.
    fn log_terms(&self, x: DVec3, outlier: Option<(f64, f64)>, out: &mut [f64]) {
        for (t, (g, w)) in out
            .iter_mut()
            .zip(self.components.iter().zip(&self.log_weights))
        {
            *t = w + g.log_density(x);
        }
        if let Some((w, d)) = outlier {
            out[self.components.len()] = w + d;
        }
    }

    /// Per-sample responsibilities (row-major: one row per sample of the Gaussians, then the
    /// outlier column when `options.outliers` is set; zero rows for samples of weight 0 or
    /// non-finite ones) and the weighted mean log-likelihood.
    fn responsibilities(
        &self,
        samples: &[DVec3],
        weights: &[f64],
        options: &GmmOptions,
    ) -> (Vec<f64>, f64) {
        let outlier = options.outliers.map(|o| {
            let w = self.outlier.map_or(o.min_weight.ln(), |(w, _)| w);
            (w, o.log_density)
        });
        let k = self.components.len();
        let columns = k + outlier.is_some() as usize;
        let mut resp = vec![0.0; samples.len() * columns];
        let (mut total_ll, mut total_w) = (0.0, 0.0);
        for (i, (x, &w)) in samples.iter().zip(weights).enumerate() {
            if w.is_nan() || w <= 0.0 || !x.is_finite() {
                continue;
            }
            let row = &mut resp[i * columns..(i + 1) * columns];
            self.log_terms(*x, outlier, row);
            let ll = log_sum_exp(row);
            for r in row.iter_mut() {
                *r = (*r - ll).exp();
            }
            total_ll += w * ll;
            total_w += w;
        }
        (resp, total_ll / total_w.max(f64::MIN_POSITIVE))
    }
}

/// `ln sum exp(terms)`, stable; `-inf` for an empty slice or all `-inf`.
pub fn log_sum_exp(terms: &[f64]) -> f64 {
    let max = terms.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !max.is_finite() {
        return max;
    }
    max + terms.iter().map(|t| (t - max).exp()).sum::<f64>().ln()
}

/// Weighted maximum-likelihood parameters from responsibilities `resp` (rows of `k` Gaussian
/// columns, plus an outlier column when `options.outliers` is set). Gaussians below
/// `options.min_weight` are dropped (the heaviest always stays); the outlier weight is at least
/// its floor.
fn m_step(
    samples: &[DVec3],
    weights: &[f64],
    resp: &[f64],
    k: usize,
    options: &GmmOptions,
) -> Option<Gmm> {
    let columns = k + options.outliers.is_some() as usize;
    let mut mass = vec![0.0; columns];
    let mut sums = vec![DVec3::ZERO; k];
    for (i, (x, &w)) in samples.iter().zip(weights).enumerate() {
        if w.is_nan() || w <= 0.0 || !x.is_finite() {
            continue;
        }
        for j in 0..columns {
            let r = w * resp[i * columns + j];
            mass[j] += r;
            if j < k {
                sums[j] += *x * r;
            }
        }
    }
    let total: f64 = mass.iter().sum();
    let means: Vec<DVec3> = sums
        .iter()
        .zip(&mass)
        .map(|(s, &m)| *s / m.max(f64::MIN_POSITIVE))
        .collect();
    let mut covs = vec![DMat3::ZERO; k];
    for (i, (x, &w)) in samples.iter().zip(weights).enumerate() {
        if w.is_nan() || w <= 0.0 || !x.is_finite() {
            continue;
        }
        for j in 0..k {
            let r = w * resp[i * columns + j];
            if r > 0.0 {
                let d = *x - means[j];
                covs[j] += outer(d, d) * r;
            }
        }
    }
    let heaviest = mass[..k].iter().copied().fold(0.0, f64::max);
    let mut components = Vec::with_capacity(k);
    let mut kept_mass = Vec::with_capacity(k);
    for j in 0..k {
        if mass[j] <= 0.0 || (mass[j] < options.min_weight * total && mass[j] < heaviest) {
            continue;
        }
        if let Some(g) = Gaussian::new(means[j], covs[j] / mass[j], options.min_variance) {
            components.push(g);
            kept_mass.push(mass[j]);
        }
    }
    let kept: f64 = kept_mass.iter().sum();
    let outlier = options.outliers.map(|o| {
        // The outlier component's share of the kept mass, kept within its floor.
        let out = if columns > k { mass[k] } else { 0.0 };
        let floor = o.min_weight.clamp(0.0, 0.5);
        let share = (out / (kept + out).max(f64::MIN_POSITIVE)).clamp(floor, 1.0 - floor);
        (share / (1.0 - share) * kept, o.log_density)
    });
    Gmm::with_outliers(components, &kept_mass, outlier)
}

/// `a b^T`.
fn outer(a: DVec3, b: DVec3) -> DMat3 {
    DMat3::from_cols(a * b.x, a * b.y, a * b.z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaussian_matches_the_closed_form() {
        let cov = DMat3::from_cols(
            DVec3::new(4.0, 1.0, 0.5),
            DVec3::new(1.0, 3.0, 0.2),
            DVec3::new(0.5, 0.2, 2.0),
        );
        let g = Gaussian::new(DVec3::new(1.0, 2.0, 3.0), cov, 1e-12).unwrap();
        let x = DVec3::new(2.0, 0.5, 4.0);
        let d = x - g.mean();
        let expected =
            -1.5 * LN_2PI - 0.5 * cov.determinant().ln() - 0.5 * d.dot(cov.inverse() * d);
        assert!((g.log_density(x) - expected).abs() < 1e-8);
        assert!(Gaussian::new(DVec3::NAN, cov, 1.0).is_none());
        // A singular covariance becomes definite through the floor.
        assert!(Gaussian::new(DVec3::ZERO, DMat3::ZERO, 1.0).is_some());
    }

    #[test]
    fn em_recovers_two_clusters() {
        let mut rng = SplitMix::new(3);
        let mut samples = Vec::new();
        for i in 0..2000 {
            let (c, s) = if i % 4 == 0 {
                (DVec3::new(60.0, 20.0, 20.0), 2.0)
            } else {
                (DVec3::new(30.0, -5.0, -30.0), 4.0)
            };
            // Box-Muller normals per axis.
            let n = DVec3::new(normal(&mut rng), normal(&mut rng), normal(&mut rng));
            samples.push(c + n * s);
        }
        let options = GmmOptions {
            components: 2,
            ..GmmOptions::default()
        };
        let gmm = Gmm::fit(&samples, &options).unwrap();
        let weights = gmm.weights();
        let mut found: Vec<(f64, DVec3, f64)> = gmm
            .components()
            .iter()
            .zip(&weights)
            .map(|(g, &w)| (w, g.mean(), g.covariance().col(0).x.sqrt()))
            .collect();
        found.sort_by(|a, b| a.0.total_cmp(&b.0));
        assert!((found[0].0 - 0.25).abs() < 0.03, "{found:?}");
        assert!(found[0].1.distance(DVec3::new(60.0, 20.0, 20.0)) < 0.5);
        assert!(found[1].1.distance(DVec3::new(30.0, -5.0, -30.0)) < 0.5);
        assert!((found[1].2 - 4.0).abs() < 0.4, "{found:?}");
        // Same input, same mixture.
        assert_eq!(Gmm::fit(&samples, &options), Some(gmm.clone()));
        // Zero-weight samples are ignored.
        let mut weights = vec![1.0; samples.len()];
        for (i, w) in weights.iter_mut().enumerate() {
            if i % 4 == 0 {
                *w = 0.0;
            }
        }
        let one = Gmm::fit_weighted(&samples, &weights, &options).unwrap();
        assert!(one
            .components()
            .iter()
            .all(|g| g.mean().distance(DVec3::new(30.0, -5.0, -30.0)) < 3.0));
    }

    #[test]
    fn empty_and_constant_inputs() {
        assert!(Gmm::fit(&[], &GmmOptions::default()).is_none());
        let gmm = Gmm::fit(&[DVec3::ONE; 20], &GmmOptions::default()).unwrap();
        assert_eq!(gmm.components().len(), 1);
        assert!(gmm.log_likelihood(DVec3::ONE).is_finite());
        assert!(log_sum_exp(&[]).is_infinite());
        assert!((log_sum_exp(&[0.0, 0.0]) - 2f64.ln()).abs() < 1e-12);
    }

    fn normal(rng: &mut SplitMix) -> f64 {
        let u = rng.unit().max(1e-300);
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * rng.unit()).cos()
    }
}
