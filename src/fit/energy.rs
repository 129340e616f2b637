//! The energy of section 4.1, term by term, each already multiplied by its lambda.

/// `E = l_skin E_skin + l_outside E_outside + l_fit E_fit + l_cpl E_cpl + l_prior E_prior`
/// (section 4.1), plus the optional shape prior and the initialisation's model-to-scan term.
/// Every field holds the weighted term (lambda included), in the normalisation of
/// `docs/fitting.md` (data terms per scan point, scaled to the model's vertex count).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Energies {
    /// `l_skin E_skin` (Eq. 3).
    pub skin: f64,
    /// `l_outside E_outside` (Eq. 4).
    pub outside: f64,
    /// `l_fit E_fit`.
    pub fit: f64,
    /// `l_cpl E_cpl` (Eq. 5).
    pub coupling: f64,
    /// `l_prior E_prior` (Eq. 6).
    pub prior: f64,
    /// The optional shape prior `l_shape |beta - mean|^2` with the shape bound
    /// (`l_bound sum_k max(0, |beta_k| - SHAPE_BOUND)^2`).
    pub shape_prior: f64,
    /// The initialisation's model-to-scan term (model vertices to their nearest scan point).
    pub model_to_scan: f64,
    /// The floor term (body vertices below the floor plane, squared depth).
    pub floor: f64,
    /// The flat-foot term (sole heights of the feet on the floor).
    pub foot_flat: f64,
}

impl Energies {
    /// The sum of all terms.
    pub fn total(&self) -> f64 {
        self.skin
            + self.outside
            + self.fit
            + self.coupling
            + self.prior
            + self.shape_prior
            + self.model_to_scan
            + self.floor
            + self.foot_flat
    }

    /// The data terms only (skin, outside, fit, model-to-scan, floor, flat feet).
    pub fn data(&self) -> f64 {
        self.skin + self.outside + self.fit + self.model_to_scan + self.floor + self.foot_flat
    }

    /// Whether every term is finite.
    pub fn is_finite(&self) -> bool {
        self.total().is_finite()
    }
}
