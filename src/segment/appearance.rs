//! The per-sequence colour model of the two labels (after ClothCap's per-label appearance
//! models): a Gaussian mixture of CIELAB colours for skin and one for cloth (several garments,
//! hair and shoes: more components), each with a uniform outlier component, and a prior
//! probability of skin.
//!
//! Learning: the skin mixture is fitted to the seed colours (face and hands of the first frame);
//! the cloth mixture to the sampled colours that are clearly less skin-like than nearly all
//! seeds (`cloth_margin` below the seeds' `cloth_quantile` log-likelihood under the skin
//! Gaussians; a uniform model when there are hardly any); then EM on both classes over samples
//! from the whole sequence, the seeds held as skin. After the MRF has labelled the surface, both
//! mixtures can be refitted from those labels.

use super::colour_space::LAB_GAMUT_LOG_VOLUME;
use super::colour_table::WeightedColours;
use super::gmm::{Gmm, GmmOptions, Outliers};
use glam::DVec3;

/// Least total weight of cloth candidates for a cloth mixture; with less, cloth is uniform.
const MIN_CLOTH_CANDIDATES: f64 = 20.0;

/// Side of the CIELAB cells (units) whose population decides where k-means++ may seed.
const SEEDING_CELL: f64 = 4.0;

/// A cell seeds k-means++ if it holds this fraction of the samples (scattered stray colours
/// hardly ever do).
const SEEDING_DENSITY: f64 = 0.001;

/// EM steps of the initial fits.
const FIT_ITERATIONS: usize = 30;

/// EM steps of a refit from labels.
const REFIT_ITERATIONS: usize = 5;

/// Bounds of the skin prior (keeps the log prior odds finite).
const PRIOR_RANGE: (f64, f64) = (0.005, 0.995);

/// How the colour models are learned.
#[derive(Clone, Debug, PartialEq)]
pub struct AppearanceOptions {
    /// Gaussians of the skin mixture (lit and shaded skin, lips).
    pub skin_components: usize,
    /// Gaussians of the cloth mixture (garments, patterns, hair, shoes).
    pub cloth_components: usize,
    /// EM iterations over both classes.
    pub em_iterations: usize,
    /// Variance floor of every component (squared CIELAB units).
    pub min_variance: f64,
    /// Samples less likely under the first skin Gaussians than this quantile of the seeds, by
    /// `cloth_margin` more, start the cloth mixture.
    pub cloth_quantile: f64,
    /// Margin below the seeds' quantile (nats) for a cloth candidate.
    pub cloth_margin: f64,
    /// Smallest mixing weight of a skin Gaussian (a nearly empty one would spread out over
    /// stray colours: outliers, white or black garments).
    pub skin_min_weight: f64,
    /// Smallest mixing weight of a cloth Gaussian (small garments such as shoes stay).
    pub cloth_min_weight: f64,
    /// Smallest weight of each class's uniform outlier component (colours neither class's
    /// Gaussians explain: mis-textured points, highlights); its weight is learned above this.
    pub outlier_floor: f64,
    /// Fraction of the seeds (and cloth candidates) farthest from their k-means centre left out
    /// when the mixtures are initialised.
    pub trim: f64,
    /// Seed of the k-means++ initialisations.
    pub seed: u64,
}

impl Default for AppearanceOptions {
    fn default() -> Self {
        Self {
            skin_components: 3,
            cloth_components: 6,
            em_iterations: 15,
            min_variance: 1.0,
            cloth_quantile: 0.02,
            cloth_margin: 4.0,
            skin_min_weight: 0.02,
            cloth_min_weight: 0.005,
            outlier_floor: 0.01,
            trim: 0.3,
            seed: 0x5eed,
        }
    }
}

impl AppearanceOptions {
    /// Mixture options of one class (`skin` or cloth) with at most `iterations` EM steps.
    fn mixture(&self, skin: bool, iterations: usize) -> GmmOptions {
        GmmOptions {
            components: if skin {
                self.skin_components
            } else {
                self.cloth_components
            },
            iterations,
            trim: self.trim,
            seeding_cell: SEEDING_CELL,
            seeding_density: SEEDING_DENSITY,
            min_variance: self.min_variance,
            min_weight: if skin {
                self.skin_min_weight
            } else {
                self.cloth_min_weight
            },
            outliers: Some(Outliers {
                log_density: -LAB_GAMUT_LOG_VOLUME,
                min_weight: self.outlier_floor,
            }),
            seed: if skin { self.seed } else { self.seed ^ 0xc10f },
            ..GmmOptions::default()
        }
    }
}

/// Colour models of skin and cloth.
#[derive(Clone, Debug, PartialEq)]
pub struct AppearanceModel {
    skin: Gmm,
    cloth: Gmm,
    /// `ln(P(skin) / P(cloth))`.
    log_prior_odds: f64,
    /// The cloth model is the uniform background (no colour stood out from skin); EM leaves
    /// it as is until labelled cloth samples replace it.
    cloth_is_background: bool,
}

impl AppearanceModel {
    /// Learns both models from the seed colours (skin) and colour samples of the sequence;
    /// `None` without seeds.
    pub fn learn(
        seeds: &WeightedColours,
        samples: &WeightedColours,
        options: &AppearanceOptions,
    ) -> Option<Self> {
        let skin = Gmm::fit_weighted(
            &seeds.lab,
            &seeds.weight,
            &options.mixture(true, FIT_ITERATIONS),
        )?;
        // Likelihoods under the skin Gaussians of the seeds they explain (not the outliers).
        let mut seed_ll: Vec<(f64, f64)> = seeds
            .lab
            .iter()
            .zip(&seeds.weight)
            .filter(|(&s, &w)| w > 0.0 && skin.is_inlier(s))
            .map(|(&s, &w)| (skin.inlier_log_likelihood(s), w))
            .filter(|(ll, _)| ll.is_finite())
            .collect();
        seed_ll.sort_by(|a, b| a.0.total_cmp(&b.0));
        let threshold = weighted_quantile(&seed_ll, options.cloth_quantile)? - options.cloth_margin;
        let candidate: Vec<f64> = samples
            .lab
            .iter()
            .zip(&samples.weight)
            .map(|(&s, &w)| {
                if s.is_finite() && skin.inlier_log_likelihood(s) < threshold {
                    w
                } else {
                    0.0
                }
            })
            .collect();
        let candidates: f64 = candidate.iter().sum();
        let cloth_is_background = candidates < MIN_CLOTH_CANDIDATES;
        let cloth = if cloth_is_background {
            background()
        } else {
            Gmm::fit_weighted(
                &samples.lab,
                &candidate,
                &options.mixture(false, FIT_ITERATIONS),
            )
        }?;
        let cloth_fraction =
            (candidates / samples.total().max(1.0)).clamp(PRIOR_RANGE.0, PRIOR_RANGE.1);
        let mut model = Self {
            skin,
            cloth,
            log_prior_odds: ((1.0 - cloth_fraction) / cloth_fraction).ln(),
            cloth_is_background,
        };
        model.joint_em(seeds, samples, options);
        Some(model)
    }

    /// EM over both classes: each sample belongs to skin with its posterior probability, the
    /// seeds with certainty; the prior is the samples' mean posterior.
    fn joint_em(
        &mut self,
        seeds: &WeightedColours,
        samples: &WeightedColours,
        options: &AppearanceOptions,
    ) {
        let all: Vec<DVec3> = seeds.lab.iter().chain(&samples.lab).copied().collect();
        let n_seeds = seeds.lab.len();
        let mut skin_w: Vec<f64> = seeds
            .weight
            .iter()
            .chain(&samples.weight)
            .copied()
            .collect();
        let mut cloth_w = vec![0.0; all.len()];
        let (skin_step, cloth_step) = (options.mixture(true, 1), options.mixture(false, 1));
        let total = samples.total().max(f64::MIN_POSITIVE);
        let mut previous = f64::NAN;
        for _ in 0..options.em_iterations {
            let mut skin_mass = 0.0;
            for (i, (x, &w)) in samples.lab.iter().zip(&samples.weight).enumerate() {
                let p = logistic(self.posterior_log_odds(*x));
                skin_w[n_seeds + i] = w * p;
                cloth_w[n_seeds + i] = w * (1.0 - p);
                skin_mass += w * p;
            }
            self.skin.refine(&all, &skin_w, &skin_step);
            if !self.cloth_is_background {
                self.cloth.refine(&all, &cloth_w, &cloth_step);
            }
            let prior = (skin_mass / total).clamp(PRIOR_RANGE.0, PRIOR_RANGE.1);
            self.log_prior_odds = (prior / (1.0 - prior)).ln();
            if (prior - previous).abs() < 1e-5 {
                break;
            }
            previous = prior;
        }
    }

    /// Refits both mixtures (a few EM steps from the current ones) to colours with known labels;
    /// the prior becomes the skin fraction. A class without samples keeps its mixture; a uniform
    /// cloth model is replaced by a mixture fitted to the cloth samples once there are enough.
    pub fn refit(
        &mut self,
        skin: &WeightedColours,
        cloth: &WeightedColours,
        options: &AppearanceOptions,
    ) {
        if !skin.is_empty() {
            self.skin.refine(
                &skin.lab,
                &skin.weight,
                &options.mixture(true, REFIT_ITERATIONS),
            );
        }
        if self.cloth_is_background {
            if cloth.total() >= MIN_CLOTH_CANDIDATES {
                let fresh = options.mixture(false, FIT_ITERATIONS);
                if let Some(model) = Gmm::fit_weighted(&cloth.lab, &cloth.weight, &fresh) {
                    self.cloth = model;
                    self.cloth_is_background = false;
                }
            }
        } else if !cloth.is_empty() {
            self.cloth.refine(
                &cloth.lab,
                &cloth.weight,
                &options.mixture(false, REFIT_ITERATIONS),
            );
        }
        let prior = (skin.total() / (skin.total() + cloth.total()).max(1.0))
            .clamp(PRIOR_RANGE.0, PRIOR_RANGE.1);
        self.log_prior_odds = (prior / (1.0 - prior)).ln();
    }

    /// `ln P(skin | colour) - ln P(cloth | colour)` for a CIELAB colour.
    fn posterior_log_odds(&self, lab: DVec3) -> f64 {
        self.likelihood_ratio(lab) + self.log_prior_odds
    }

    /// `ln p(colour | skin) - ln p(colour | cloth)`.
    fn likelihood_ratio(&self, lab: DVec3) -> f64 {
        self.skin.log_likelihood(lab) - self.cloth.log_likelihood(lab)
    }

    /// The evidence of a CIELAB colour for skin (nats, positive means skin): the log-likelihood
    /// ratio plus the log prior odds where the prior favours cloth. A prior favouring skin
    /// (mostly bare sequences) is left out, so colours neither model explains stay neutral
    /// instead of turning skin: a cloth point taken for skin pulls the body onto the cloth
    /// (Eq. 3), a skin point taken for cloth only loses its tight fit.
    pub fn log_odds(&self, lab: DVec3) -> f64 {
        self.likelihood_ratio(lab) + self.log_prior_odds.min(0.0)
    }

    /// The skin mixture.
    pub fn skin(&self) -> &Gmm {
        &self.skin
    }

    /// The cloth mixture.
    pub fn cloth(&self) -> &Gmm {
        &self.cloth
    }

    /// Whether the cloth model is the uniform background (nothing but skin-like colours seen).
    pub fn cloth_is_uniform(&self) -> bool {
        self.cloth_is_background
    }

    /// The prior probability of skin.
    pub fn skin_prior(&self) -> f64 {
        logistic(self.log_prior_odds)
    }
}

/// `1 / (1 + exp(-x))`.
pub fn logistic(x: f64) -> f64 {
    1.0 / (1.0 + (-x).exp())
}

/// The value below which a fraction `q` of the total weight lies, for `(value, weight)` pairs
/// sorted by value; `None` when empty.
fn weighted_quantile(sorted: &[(f64, f64)], q: f64) -> Option<f64> {
    let total: f64 = sorted.iter().map(|p| p.1).sum();
    let target = q.clamp(0.0, 1.0) * total;
    let mut below = 0.0;
    for &(value, weight) in sorted {
        below += weight;
        if below >= target {
            return Some(value);
        }
    }
    sorted.last().map(|p| p.0)
}

/// The uniform density over the colour gamut (the cloth model when nothing but skin is seen:
/// any colour unlike skin).
fn background() -> Option<Gmm> {
    Gmm::with_outliers(Vec::new(), &[], Some((1.0, -LAB_GAMUT_LOG_VOLUME)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::SplitMix;

    fn cloud(rng: &mut SplitMix, centre: DVec3, sigma: f64, n: usize) -> Vec<DVec3> {
        (0..n)
            .map(|_| centre + rng.direction() * sigma * rng.unit().sqrt() * 2.0)
            .collect()
    }

    fn unit(lab: Vec<DVec3>) -> WeightedColours {
        let weight = vec![1.0; lab.len()];
        WeightedColours { lab, weight }
    }

    #[test]
    fn separates_skin_from_garments() {
        let mut rng = SplitMix::new(7);
        let skin = DVec3::new(65.0, 15.0, 18.0);
        let shirt = DVec3::new(30.0, 5.0, -35.0);
        let pants = DVec3::new(20.0, 0.0, -2.0);
        // Seeds with a little hair-coloured contamination.
        let mut seeds = cloud(&mut rng, skin, 3.0, 400);
        seeds.extend(cloud(&mut rng, DVec3::new(15.0, 3.0, 5.0), 2.0, 8));
        let mut samples = cloud(&mut rng, skin, 3.0, 300);
        samples.extend(cloud(&mut rng, shirt, 4.0, 600));
        samples.extend(cloud(&mut rng, pants, 3.0, 600));
        let (seeds, samples) = (unit(seeds), unit(samples));
        let options = AppearanceOptions::default();
        let model = AppearanceModel::learn(&seeds, &samples, &options).unwrap();
        assert!(model.log_odds(skin) > 5.0);
        assert!(model.log_odds(shirt) < -5.0);
        assert!(model.log_odds(pants) < -5.0);
        assert!(
            (model.skin_prior() - 0.2).abs() < 0.05,
            "{}",
            model.skin_prior()
        );
        let again = AppearanceModel::learn(&seeds, &samples, &options);
        assert_eq!(again.as_ref(), Some(&model));
        // Refitting from labels keeps the separation and sets the prior.
        let split = |range: std::ops::Range<usize>| WeightedColours {
            lab: samples.lab[range.clone()].to_vec(),
            weight: samples.weight[range].to_vec(),
        };
        let mut refitted = model.clone();
        refitted.refit(&split(0..300), &split(300..1500), &options);
        assert!(refitted.log_odds(skin) > 5.0 && refitted.log_odds(shirt) < -5.0);
        assert!((refitted.skin_prior() - 0.2).abs() < 1e-9);
    }

    #[test]
    fn weights_act_as_counts() {
        // The same colours given once each with counts, or repeated: the same model.
        let mut rng = SplitMix::new(4);
        let skin = DVec3::new(60.0, 14.0, 16.0);
        let seeds = cloud(&mut rng, skin, 3.0, 100);
        let shirt = cloud(&mut rng, DVec3::new(30.0, 5.0, -35.0), 3.0, 100);
        let repeated: Vec<DVec3> = shirt.iter().flat_map(|&c| [c, c, c]).collect();
        let options = AppearanceOptions::default();
        let a = AppearanceModel::learn(&unit(seeds.clone()), &unit(repeated), &options).unwrap();
        let counted = WeightedColours {
            lab: shirt.clone(),
            weight: vec![3.0; shirt.len()],
        };
        let b = AppearanceModel::learn(&unit(seeds), &counted, &options).unwrap();
        for x in [skin, shirt[0], DVec3::new(50.0, 0.0, 0.0)] {
            assert!((a.log_odds(x) - b.log_odds(x)).abs() < 1e-6);
        }
    }

    #[test]
    fn stray_colours_in_the_seeds() {
        // A third of the seeds are random colours: skin is still learned, garments stay cloth.
        let mut rng = SplitMix::new(12);
        let skin = DVec3::new(62.0, 13.0, 17.0);
        let shirt = DVec3::new(35.0, -20.0, -30.0);
        let mut seeds = cloud(&mut rng, skin, 3.0, 600);
        let random = |rng: &mut SplitMix| {
            DVec3::new(
                rng.uniform(5.0, 95.0),
                rng.uniform(-60.0, 60.0),
                rng.uniform(-60.0, 60.0),
            )
        };
        seeds.extend((0..300).map(|_| random(&mut rng)));
        let mut samples = cloud(&mut rng, skin, 3.0, 500);
        samples.extend(cloud(&mut rng, shirt, 3.0, 1500));
        samples.extend((0..400).map(|_| random(&mut rng)));
        let model =
            AppearanceModel::learn(&unit(seeds), &unit(samples), &AppearanceOptions::default())
                .unwrap();
        assert!(model.log_odds(skin) > 5.0);
        assert!(model.log_odds(shirt) < -5.0);
        // A colour far from both says little.
        assert!(model.log_odds(DVec3::new(80.0, -50.0, 50.0)).abs() < 5.0);
    }

    #[test]
    fn mostly_skin_scenes_and_no_seeds() {
        let mut rng = SplitMix::new(8);
        let skin = DVec3::new(60.0, 14.0, 16.0);
        let hair = DVec3::new(12.0, 4.0, 6.0);
        let seeds = unit(cloud(&mut rng, skin, 3.0, 300));
        let options = AppearanceOptions::default();
        // Nearly all skin (minimal clothing): skin stays skin, hair is cloth.
        let mut samples = cloud(&mut rng, skin, 3.0, 2000);
        samples.extend(cloud(&mut rng, hair, 2.0, 60));
        let model = AppearanceModel::learn(&seeds, &unit(samples.clone()), &options).unwrap();
        let skin_like = samples[..2000]
            .iter()
            .filter(|&&s| model.log_odds(s) > 0.0)
            .count();
        assert!(skin_like > 1980, "{skin_like}");
        assert!(model.log_odds(hair) < -5.0);
        // Only skin: the cloth model is uniform, which loses to skin on skin.
        let only = cloud(&mut rng, skin, 3.0, 2000);
        let model = AppearanceModel::learn(&seeds, &unit(only.clone()), &options).unwrap();
        assert!(model.cloth_is_uniform());
        let skin_like = only.iter().filter(|&&s| model.log_odds(s) > 0.0).count();
        assert!(skin_like > 1980, "{skin_like}");
        assert!(model.log_odds(DVec3::new(20.0, -20.0, -40.0)) < 0.0);
        assert!(AppearanceModel::learn(&unit(Vec::new()), &unit(only), &options).is_none());
    }

    #[test]
    fn quantiles() {
        let sorted = [(1.0, 1.0), (2.0, 2.0), (3.0, 1.0)];
        assert_eq!(weighted_quantile(&sorted, 0.0), Some(1.0));
        assert_eq!(weighted_quantile(&sorted, 0.5), Some(2.0));
        assert_eq!(weighted_quantile(&sorted, 1.0), Some(3.0));
        assert_eq!(weighted_quantile(&[], 0.5), None);
    }
}
