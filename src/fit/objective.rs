//! What is minimised: the weights lambda and robust scales of section 4.1's terms, the coupling
//! target of Eq. 5 (M(beta, 0), or a fixed template as in section 4.3), and the normalisation.

use glam::DVec3;

/// The lambdas of section 4.1. Defaults are the paper's BUFF values (section 6.2): skin 100,
/// outside 100, fit 3, coupling 1; the paper gives none for the prior (0.01 here,
/// measured in `docs/fitting.md`). `model_to_scan` is the initialisation's two-way term, off in the
/// objective proper.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Weights {
    /// lambda_skin (Eq. 3).
    pub skin: f64,
    /// lambda_outside (Eq. 4).
    pub outside: f64,
    /// lambda_fit (Geman-McClure on every cloth point; 1 for wide clothing, section 6.2).
    pub fit: f64,
    /// lambda_cpl (Eq. 5).
    pub coupling: f64,
    /// lambda_prior (Eq. 6).
    pub prior: f64,
    /// Weight of the optional shape prior `|beta|^2` (beta has unit variance); 0 = off, as the
    /// paper found it made no significant difference.
    pub shape_prior: f64,
    /// Weight of the shape bound `sum_k max(0, |beta_k| - B)^2` with `B` =
    /// [`SHAPE_BOUND`](super::prior_term::SHAPE_BOUND) standard deviations: free of cost
    /// within it, it keeps beta where the model's shape space holds bodies (an all-skin
    /// alignment filling a wide skirt drives beta to 28-114 sd); 0 = off, the default (on the
    /// skirt it helps at 40k points and hurts at 150k: `docs/pipeline.md`).
    pub shape_bound: f64,
    /// Weight of the model-to-scan term (model vertex to nearest scan point, Geman-McClure):
    /// the initialisation's two-way term, and the pipeline's guard that keeps a model-only pose
    /// from leaving the scan ([`Objective::model_to_scan_allowance`]).
    pub model_to_scan: f64,
    /// Weight of the floor term (posed body vertices below [`Objective::floor`]), where one is set.
    pub floor: f64,
    /// Weight of the flat-foot term (the soles of feet on [`Objective::floor`] level,
    /// `foot_flat_term.rs`), where a floor is set.
    pub foot_flat: f64,
}

impl Default for Weights {
    fn default() -> Self {
        Self {
            skin: 100.0,
            outside: 100.0,
            fit: 3.0,
            coupling: 1.0,
            prior: 0.003,
            shape_prior: 0.0,
            shape_bound: 0.0,
            model_to_scan: 0.0,
            floor: 100.0,
            foot_flat: 100.0,
        }
    }
}

/// Scales sigma of the Geman-McClure penalties, in metres (where a residual pays half the
/// saturated cost `sigma^2`).
///
/// E_fit has two: a body confined to the shape space cannot swell locally, so a wide scale
/// lets tight and moderately loose cloth hold its volume (`fit`); a free template can, and
/// with that scale it swells out towards loose cloth wherever it lies within reach, so while
/// T_Est is free only cloth within a few millimetres pulls (`fit_free_form`). Measured in
/// `docs/fitting.md`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobustScales {
    /// sigma of E_skin (Eq. 3): skin points farther than this are treated as outliers.
    pub skin: f64,
    /// sigma of E_fit while the template is the model's (`M(beta, 0)`, or a fixed T_Est):
    /// cloth within about this distance pulls the body, looser cloth barely.
    pub fit: f64,
    /// sigma of E_fit while the free-form template T_Est is free (full, fusion, tracking).
    pub fit_free_form: f64,
    /// sigma of the initialisation's model-to-scan term.
    pub model_to_scan: f64,
}

impl Default for RobustScales {
    fn default() -> Self {
        Self {
            skin: 0.02,
            fit: 0.03,
            fit_free_form: 0.003,
            model_to_scan: 0.05,
        }
    }
}

/// What T_Est's edges are coupled to in Eq. 5.
#[derive(Clone, Copy, Debug)]
pub enum CouplingTarget<'a> {
    /// The model's shape `M(beta, 0)` (section 4.1): couples T_Est and beta both ways.
    Model,
    /// A fixed template with the model's topology, e.g. the fusion shape T_Fu (section 4.3, Eq. 8).
    Fixed(&'a [DVec3]),
}

/// How the data terms are scaled against the coupling and prior (the paper does not say).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DataNormalisation {
    /// Sums over scan points multiplied by `reference / N_scan_points`: the data terms weigh as
    /// a scan of `reference` points would in plain sums, whatever the scan's density or
    /// subsample. The default, 1000, was chosen by measurement (`docs/fitting.md`).
    ReferencePoints(f64),
    /// Sums multiplied by `N_model_vertices / N_scan_points` (one point per model vertex).
    ModelVertices,
    /// Plain sums over scan points (the weights then depend on the scan's density).
    Sum,
}

impl Default for DataNormalisation {
    fn default() -> Self {
        DataNormalisation::ReferencePoints(DEFAULT_REFERENCE_POINTS)
    }
}

/// The default [`DataNormalisation::ReferencePoints`].
pub const DEFAULT_REFERENCE_POINTS: f64 = 300.0;

impl DataNormalisation {
    /// The factor multiplying sums over `count` data residuals of a model with `vertices`.
    pub fn scale(&self, count: usize, vertices: usize) -> f64 {
        let count = count.max(1) as f64;
        match *self {
            DataNormalisation::ReferencePoints(r) => r / count,
            DataNormalisation::ModelVertices => vertices as f64 / count,
            DataNormalisation::Sum => 1.0,
        }
    }
}

impl RobustScales {
    /// The scales in force for a problem whose template is (`free_template`) or is not free:
    /// `fit` becomes `fit_free_form` when T_Est is free.
    pub fn in_force(&self, free_template: bool) -> Self {
        let mut s = *self;
        if free_template {
            s.fit = self.fit_free_form;
        }
        s
    }
}

/// The objective of section 4.1 apart from the data: weights, scales, coupling, normalisation.
#[derive(Clone, Copy, Debug)]
pub struct Objective<'a> {
    /// The lambdas.
    pub weights: Weights,
    /// Robust scales (metres).
    pub scales: RobustScales,
    /// Eq. 5's target.
    pub coupling: CouplingTarget<'a>,
    /// Per-vertex coupling weights `w` of Eq. 5 (`None`: the model's own, larger on hands,
    /// feet and cavities). An edge's weight is the mean of its two vertices'.
    pub coupling_weights: Option<&'a [f64]>,
    /// How data terms are normalised.
    pub normalisation: DataNormalisation,
    /// Weight, relative to lambda_cpl, of a vertex anchor added to E_cpl:
    /// `sum_i w_i^2 |T_Est,i - T_target,i|^2`. It fixes the template's position relative to the
    /// joints, which the edges of Eq. 5 leave free; 0 (the default) is the paper's edge-only term.
    pub anchor: f64,
    /// Height (metres, +Y up) of a floor the posed body must not sink below, and on which a
    /// foot that reaches it lies flat, or `None`. Not in the paper: E_outside keeps the body
    /// inside visible cloth only, and nothing is seen under a shoe's sole, so E_fit can drag
    /// feet down through it (`docs/fitting.md`) and the ankle is barely seen.
    pub floor: Option<f64>,
    /// How far (metres) above [`Objective::floor`] the feet's vertices keep, and their soles lie
    /// flat: a shoe's unseen sole ([`super::footwear`]); 0 lets bare feet reach the floor.
    pub sole: f64,
    /// Per model vertex, how far (metres) it may lie from its nearest scan point before the
    /// model-to-scan term charges it (the residual is the distance beyond this; the pipeline's
    /// pose guard); `None`: every distance is charged. Not in the paper: see
    /// [`super::model_to_scan_term`].
    pub model_to_scan_allowance: Option<&'a [f64]>,
    /// The mean the shape prior `lambda_shape |beta - mean|^2` pulls beta toward, or `None`
    /// for zero (the model's mean shape). The pipeline's alignment gives the previous frame's
    /// shape, so that beta changes little between frames.
    pub shape_mean: Option<&'a [f64]>,
}

impl Default for Objective<'_> {
    fn default() -> Self {
        Self {
            weights: Weights::default(),
            scales: RobustScales::default(),
            coupling: CouplingTarget::Model,
            coupling_weights: None,
            normalisation: DataNormalisation::default(),
            anchor: 0.0,
            floor: None,
            sole: 0.0,
            model_to_scan_allowance: None,
            shape_mean: None,
        }
    }
}
