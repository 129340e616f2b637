//! Does a posed body explain a scan? The check behind every "it failed" a fit reports instead of
//! returning garbage (section 4.1's initialisation, the final single-frame fit, the sequence's
//! alignments): the median scan-to-body distance, the fraction of scan points near the body and
//! the fraction of body vertices near the scan (a body half outside the scan is wrong however
//! well it covers the points).

use super::error::FitError;
use super::scan::{quantile, FitScan};
use crate::geometry::{SurfaceIndex, TriMesh, VertexIndex};
use glam::DVec3;

/// What a body must meet to count as explaining a scan (metres).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AgreementLimits {
    /// Largest accepted median scan-to-body distance.
    pub max_median_distance: f64,
    /// Smallest accepted fraction of scan points within `near` of the body, and of body
    /// vertices within it of a scan point.
    pub min_coverage: f64,
    /// The distance of the coverage tests.
    pub near: f64,
}

impl Default for AgreementLimits {
    fn default() -> Self {
        Self {
            max_median_distance: 0.03,
            min_coverage: 0.5,
            near: 0.05,
        }
    }
}

impl AgreementLimits {
    /// `Err` in words unless the distances are positive and finite and the coverage lies in
    /// [0, 1] (`what` names whose limits these are).
    pub fn validate(&self, what: &str) -> Result<(), String> {
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if !(positive(self.max_median_distance) && positive(self.near)) {
            return Err(format!(
                "{what}: the median distance {} m and the coverage distance {} m must be positive",
                self.max_median_distance, self.near
            ));
        }
        if !(0.0..=1.0).contains(&self.min_coverage) {
            return Err(format!(
                "{what}: the coverage {} must lie in [0, 1]",
                self.min_coverage
            ));
        }
        Ok(())
    }
}

/// How well a posed body explains a scan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScanAgreement {
    /// Median distance of the scan points to the body surface (metres).
    pub median_distance: f64,
    /// Fraction of scan points within the limits' `near` of the body.
    pub scan_coverage: f64,
    /// Fraction of body vertices within `near` of a scan point.
    pub body_coverage: f64,
}

impl ScanAgreement {
    /// Measures the body `vertices` (with `triangles`) against `points` (callers pass an even
    /// subsample of a large scan), counting coverage within `near` metres.
    pub fn measure(
        vertices: &[DVec3],
        triangles: &[[u32; 3]],
        points: &[DVec3],
        near: f64,
    ) -> Result<Self, FitError> {
        Self::measure_with(None, vertices, triangles, points, near)
    }

    /// [`ScanAgreement::measure`], querying `body` instead of building an index when it holds
    /// exactly this mesh (a fit's last data pass, `DataPass::surface`, usually does: building
    /// one costs as much as a few solver iterations on a subsample).
    pub fn measure_with(
        body: Option<&SurfaceIndex>,
        vertices: &[DVec3],
        triangles: &[[u32; 3]],
        points: &[DVec3],
        near: f64,
    ) -> Result<Self, FitError> {
        if points.is_empty() {
            return Err(FitError::EmptyScan);
        }
        let built;
        let index = match body
            .filter(|b| b.mesh().positions() == vertices && b.mesh().triangles() == triangles)
        {
            Some(b) => b,
            None => {
                built = SurfaceIndex::new(TriMesh::new(vertices.to_vec(), triangles.to_vec())?)?;
                &built
            }
        };
        let mut closest = vec![None; points.len()];
        index.closest_points(points, &mut closest);
        let mut d: Vec<f64> = closest
            .iter()
            .map(|c| c.map_or(f64::INFINITY, |c| c.distance()))
            .collect();
        let scan_coverage = d.iter().filter(|&&x| x < near).count() as f64 / d.len() as f64;
        let median_distance = quantile(&mut d, 0.5);
        let body_coverage = VertexIndex::new(points)?
            .nearest_squared_distances(vertices)
            .iter()
            .filter(|&&d2| d2 < near * near)
            .count() as f64
            / vertices.len().max(1) as f64;
        Ok(Self {
            median_distance,
            scan_coverage,
            body_coverage,
        })
    }

    /// [`ScanAgreement::measure_with`] on about `count` spatially even points of `scan`
    /// ([`FitScan::subsample`]), the usual way a fit's body is judged against its scan.
    pub fn measure_subsample(
        body: Option<&SurfaceIndex>,
        vertices: &[DVec3],
        triangles: &[[u32; 3]],
        scan: &FitScan,
        count: usize,
        near: f64,
    ) -> Result<Self, FitError> {
        let points = scan.subsample(count);
        Self::measure_with(body, vertices, triangles, points.points(), near)
    }

    /// `Ok` when the limits are met, else the reason in words (`what` names the body).
    pub fn check(&self, limits: &AgreementLimits, what: &str) -> Result<(), String> {
        let near_mm = limits.near * 1e3;
        if !(self.median_distance <= limits.max_median_distance) {
            return Err(format!(
                "{what} leaves the scan {:.1} mm away (median; at most {:.1} mm accepted)",
                self.median_distance * 1e3,
                limits.max_median_distance * 1e3
            ));
        }
        if self.scan_coverage < limits.min_coverage {
            return Err(format!(
                "only {:.0} % of the scan lies within {near_mm:.0} mm of {what}",
                100.0 * self.scan_coverage
            ));
        }
        if self.body_coverage < limits.min_coverage {
            return Err(format!(
                "{what} lies outside the scan: only {:.0} % of it is within {near_mm:.0} mm of a scan point",
                100.0 * self.body_coverage
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::shapes::icosphere;

    /// A 0.3 m sphere and a scan of its vertices scaled by `scale`.
    fn sphere_and_scan(scale: f64) -> (TriMesh, Vec<DVec3>) {
        let sphere = icosphere(3, 0.3);
        let scan = sphere.positions().iter().map(|p| *p * scale).collect();
        (sphere, scan)
    }

    #[test]
    fn a_body_on_its_scan_agrees_and_a_moved_one_does_not() {
        let (sphere, scan) = sphere_and_scan(1.01);
        let (v, t) = (sphere.positions(), sphere.triangles());
        let a = ScanAgreement::measure(v, t, &scan, 0.05).unwrap();
        assert!(a.median_distance < 0.004, "{a:?}");
        assert_eq!((a.scan_coverage, a.body_coverage), (1.0, 1.0));
        assert!(a.check(&AgreementLimits::default(), "the body").is_ok());

        let far: Vec<DVec3> = scan.iter().map(|p| *p + DVec3::X * 0.2).collect();
        let b = ScanAgreement::measure(v, t, &far, 0.05).unwrap();
        let why = b
            .check(&AgreementLimits::default(), "the body")
            .unwrap_err();
        assert!(why.contains("median"), "{why}");

        // The scan covers only one half of the body: every point is near, half the body is not.
        let half: Vec<DVec3> = scan.iter().copied().filter(|p| p.x > 0.0).collect();
        let c = ScanAgreement::measure(v, t, &half, 0.05).unwrap();
        assert_eq!(c.scan_coverage, 1.0);
        let limits = AgreementLimits {
            min_coverage: 0.6,
            ..AgreementLimits::default()
        };
        let why = c.check(&limits, "the body").unwrap_err();
        assert!(why.contains("outside the scan"), "{why}");
        assert!(ScanAgreement::measure(v, t, &[], 0.05).is_err());
    }

    #[test]
    fn a_given_index_is_queried_only_when_it_holds_the_body() {
        let (sphere, scan) = sphere_and_scan(1.05);
        let (v, t) = (sphere.positions(), sphere.triangles());
        let own = ScanAgreement::measure(v, t, &scan, 0.05).unwrap();
        let same = SurfaceIndex::new(sphere.clone()).unwrap();
        let reused = ScanAgreement::measure_with(Some(&same), v, t, &scan, 0.05).unwrap();
        assert_eq!(reused, own);
        // An index of another body (here a larger sphere) is not used for this one.
        let other = SurfaceIndex::new(icosphere(3, 0.35)).unwrap();
        let checked = ScanAgreement::measure_with(Some(&other), v, t, &scan, 0.05).unwrap();
        assert_eq!(checked, own);
        let wrong = ScanAgreement::measure(other.mesh().positions(), t, &scan, 0.05).unwrap();
        assert!(
            wrong.median_distance > own.median_distance + 0.01,
            "{wrong:?}"
        );
    }
}
