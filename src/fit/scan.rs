//! The scan as the fit sees it: points in the internal frame (metres, +Y up), each labelled skin
//! or cloth (section 4: S_skin and S_cloth) with its skin weight g (Eq. 3) and the surface area
//! it stands for, kept in Morton order so that consecutive closest-point queries are spatially
//! coherent.

use super::error::FitError;
use super::floor_plane::{detect_floor, FloorOptions, FloorPlane};
use crate::geometry::morton_order;
use glam::DVec3;

/// The value below which a fraction `q` (clamped to [0, 1]) of `values` lie (the nearest rank;
/// `values` is reordered). `values` must not be empty.
pub(crate) fn quantile(values: &mut [f64], q: f64) -> f64 {
    let k = ((values.len() - 1) as f64 * q.clamp(0.0, 1.0)).round() as usize;
    *values.select_nth_unstable_by(k, f64::total_cmp).1
}

/// The median of `values`: the middle value, or the mean of the middle two for an even count
/// (`values` is reordered). `values` must not be empty.
pub(crate) fn median(values: &mut [f64]) -> f64 {
    let n = values.len();
    let (lower, &mut upper, _) = values.select_nth_unstable_by(n / 2, f64::total_cmp);
    if n % 2 == 1 {
        return upper;
    }
    // The selection leaves the smaller half below: its largest is the other middle value.
    let below = lower
        .iter()
        .copied()
        .max_by(f64::total_cmp)
        .unwrap_or(upper);
    0.5 * (below + upper)
}

/// Whether a scan point is skin (Eq. 3) or cloth (Eq. 4 and E_fit).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PointLabel {
    /// In S_skin: fitted tightly (E_skin).
    Skin,
    /// In S_cloth: kept outside the body (E_outside) and loosely fitted (E_fit).
    Cloth,
}

/// A scan ready for fitting: finite points in metres (+Y up, the model's frame), labels,
/// per-point skin weights g (1 until [`super::skin_weight`] sets them) and point weights (1
/// unless set: a scanner samples the surface evenly, a fusion scan does not).
#[derive(Clone, Debug)]
pub struct FitScan {
    points: Vec<DVec3>,
    labels: Vec<PointLabel>,
    skin_weights: Vec<f64>,
    /// Each point's share of the surface (mean about 1), multiplying its data terms.
    point_weights: Vec<f64>,
    /// For each stored point, its index in the caller's input.
    source: Vec<u32>,
    /// Height (metres) of the floor the scan stood on, when that floor's points were dropped.
    ground: Option<f64>,
}

impl FitScan {
    /// A scan from points in metres, +Y up, and their labels (`None`: every point is cloth, the
    /// paper's all-cloth mode). Non-finite points are dropped; an empty result is an error.
    pub fn new(points: &[DVec3], labels: Option<&[PointLabel]>) -> Result<Self, FitError> {
        if let Some(l) = labels {
            if l.len() != points.len() {
                return Err(FitError::Invalid(format!(
                    "{} labels for {} points",
                    l.len(),
                    points.len()
                )));
            }
        }
        let order = morton_order(points);
        let mut scan = Self {
            points: Vec::with_capacity(points.len()),
            labels: Vec::with_capacity(points.len()),
            skin_weights: Vec::with_capacity(points.len()),
            point_weights: Vec::with_capacity(points.len()),
            source: Vec::with_capacity(points.len()),
            ground: None,
        };
        for i in order {
            let p = points[i as usize];
            if !p.is_finite() {
                continue;
            }
            scan.points.push(p);
            scan.labels
                .push(labels.map_or(PointLabel::Cloth, |l| l[i as usize]));
            scan.skin_weights.push(1.0);
            scan.point_weights.push(1.0);
            scan.source.push(i);
        }
        if scan.points.is_empty() {
            return Err(FitError::EmptyScan);
        }
        Ok(scan)
    }

    /// A scan whose every point is skin (section 4.2's cloth alignment treats all points so).
    pub fn all_skin(points: &[DVec3]) -> Result<Self, FitError> {
        let labels = vec![PointLabel::Skin; points.len()];
        Self::new(points, Some(&labels))
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Never true (construction rejects empty scans).
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The points (Morton order).
    pub fn points(&self) -> &[DVec3] {
        &self.points
    }

    /// The labels, one per point.
    pub fn labels(&self) -> &[PointLabel] {
        &self.labels
    }

    /// The skin weights g(s_i) of Eq. 3, one per point (ignored on cloth points).
    pub fn skin_weights(&self) -> &[f64] {
        &self.skin_weights
    }

    /// The point weights, one per point: how much surface each point stands for (1 for a
    /// scanner's evenly spread points), multiplying every data term of the point.
    pub fn point_weights(&self) -> &[f64] {
        &self.point_weights
    }

    /// The scan with point weights given per input point (in the order of the points passed to
    /// [`FitScan::new`]; each finite and non-negative). Use it where the points do not sample the
    /// surface evenly, so that the data terms sum over area rather than over points.
    pub fn with_point_weights(mut self, weights: &[f64]) -> Result<Self, FitError> {
        if weights.iter().any(|w| !(w.is_finite() && *w >= 0.0))
            || self.source.iter().any(|&i| i as usize >= weights.len())
        {
            return Err(FitError::Invalid(
                "point weights must be one finite, non-negative value per input point".into(),
            ));
        }
        self.point_weights = self.source.iter().map(|&i| weights[i as usize]).collect();
        Ok(self)
    }

    /// Each point's index in the input given to [`FitScan::new`].
    pub fn source_indices(&self) -> &[u32] {
        &self.source
    }

    /// Number of skin points.
    pub fn skin_count(&self) -> usize {
        self.labels
            .iter()
            .filter(|&&l| l == PointLabel::Skin)
            .count()
    }

    /// The height (y) below which a fraction `q` of the points lie.
    pub fn height_quantile(&self, q: f64) -> f64 {
        let mut ys: Vec<f64> = self.points.iter().map(|p| p.y).collect();
        quantile(&mut ys, q)
    }

    /// Replaces the skin weights (one per point, each in [0, 1]).
    pub fn set_skin_weights(&mut self, weights: Vec<f64>) -> Result<(), FitError> {
        if weights.len() != self.points.len() || weights.iter().any(|w| !(0.0..=1.0).contains(w)) {
            return Err(FitError::Invalid(
                "skin weights must be one value in [0, 1] per point".into(),
            ));
        }
        self.skin_weights = weights;
        Ok(())
    }

    /// About `count` points spread evenly over the scan (every k-th point in Morton order, so
    /// spatially uniform); the whole scan when `count >= len`. Deterministic.
    pub fn subsample(&self, count: usize) -> FitScan {
        let n = self.points.len();
        if count >= n || count == 0 {
            return self.clone();
        }
        let picks: Vec<usize> = (0..count).map(|k| k * n / count).collect();
        self.select(&picks)
    }

    /// The points at `picks` (in that order), with their labels, weights and sources.
    fn select(&self, picks: &[usize]) -> FitScan {
        FitScan {
            points: picks.iter().map(|&i| self.points[i]).collect(),
            labels: picks.iter().map(|&i| self.labels[i]).collect(),
            skin_weights: picks.iter().map(|&i| self.skin_weights[i]).collect(),
            point_weights: picks.iter().map(|&i| self.point_weights[i]).collect(),
            source: picks.iter().map(|&i| self.source[i]).collect(),
            ground: self.ground,
        }
    }

    /// Height (metres) of the floor the scan stood on, when that floor's points were dropped
    /// ([`FitScan::without_floor`], [`FitScan::with_ground`]): what a shoe stands on, though
    /// its lowest points went with the floor's.
    pub fn ground(&self) -> Option<f64> {
        self.ground
    }

    /// The same scan standing on a floor at height `ground` (metres; see [`FitScan::ground`]).
    pub fn with_ground(mut self, ground: Option<f64>) -> Self {
        self.ground = ground;
        self
    }

    /// The scan without the points on a floor detected under it ([`detect_floor`]), standing on
    /// that floor ([`FitScan::ground`]), and the floor; `None` when none is seen. Labels, weights
    /// and source indices follow.
    pub fn without_floor(&self, options: &FloorOptions) -> Option<(FitScan, FloorPlane)> {
        let floor = detect_floor(&self.points, options)?;
        let keep: Vec<usize> = (0..self.points.len())
            .filter(|&i| !floor.is_floor(self.points[i]))
            .collect();
        (!keep.is_empty()).then(|| {
            let rest = self.select(&keep);
            let ground = floor.ground_under(rest.points());
            (rest.with_ground(Some(ground)), floor)
        })
    }

    /// The same points moved by `f` (e.g. a change of frame), re-sorted in Morton order.
    pub fn map_points(&self, f: impl Fn(DVec3) -> DVec3) -> Result<FitScan, FitError> {
        let moved: Vec<DVec3> = self.points.iter().map(|&p| f(p)).collect();
        // A floor's height means nothing in the new frame: `out` stands on none.
        let mut out = FitScan::new(&moved, Some(&self.labels))?;
        out.skin_weights = out
            .source
            .iter()
            .map(|&i| self.skin_weights[i as usize])
            .collect();
        out.point_weights = out
            .source
            .iter()
            .map(|&i| self.point_weights[i as usize])
            .collect();
        out.source = out
            .source
            .iter()
            .map(|&i| self.source[i as usize])
            .collect();
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_median_is_the_middle_value_or_the_mean_of_the_middle_two() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&mut [4.0, 1.0, 3.0, 2.0]), 2.5);
        assert_eq!(median(&mut [7.0]), 7.0);
        // Nearest-rank quantile at 0.5 takes one of the middle two instead.
        assert_eq!(quantile(&mut [4.0, 1.0, 3.0, 2.0], 0.5), 3.0);
    }

    #[test]
    fn drops_non_finite_points_and_rejects_empty_scans() {
        let pts = [DVec3::ZERO, DVec3::NAN, DVec3::ONE];
        let s = FitScan::new(&pts, None).unwrap();
        assert_eq!(s.len(), 2);
        assert!(s.labels().iter().all(|&l| l == PointLabel::Cloth));
        assert!(s.source_indices().iter().all(|&i| i != 1));
        assert_eq!(
            FitScan::new(&[DVec3::NAN], None).unwrap_err(),
            FitError::EmptyScan
        );
        assert_eq!(FitScan::new(&[], None).unwrap_err(), FitError::EmptyScan);
        assert!(FitScan::new(&pts, Some(&[PointLabel::Skin])).is_err());
    }

    #[test]
    fn subsample_is_even_and_deterministic() {
        let pts: Vec<DVec3> = (0..1000)
            .map(|i| DVec3::new(i as f64 * 0.001, 0.0, 0.0))
            .collect();
        let s = FitScan::all_skin(&pts).unwrap();
        let a = s.subsample(100);
        assert_eq!(a.len(), 100);
        assert_eq!(a.points(), s.subsample(100).points());
        assert_eq!(s.subsample(5000).len(), 1000);
        assert_eq!(a.skin_count(), 100);
    }
}
