//! Does a posed body explain a scan? The check behind every "it failed" a fit reports instead of
//! returning garbage (section 4.1's initialisation, the final single-frame fit, the sequence's
//! alignments): the median scan-to-body distance, the fraction of scan points near the body and
//! the fraction of body vertices near the scan (a body half outside the scan is wrong however
//! well it covers the points), and how much of each joint's skin the scan covers (a limb flung
//! into free space is wrong however well the rest of the body lies).

use super::error::FitError;
use super::scan::{quantile, FitScan};
use crate::geometry::{SurfaceIndex, TriMesh, VertexIndex};
use crate::model::normals::vertex_normals;
use crate::model::BodyModel;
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
    /// Smallest accepted fraction of a joint's skin that the scan covers ([`JointCoverage`]),
    /// for every joint that dominates at least [`JOINT_SKIN_SHARE`] of the body's vertices
    /// (0: off).
    pub min_joint_coverage: f64,
}

/// The smallest share of the body's vertices whose joint the per-joint coverage judges: smaller
/// patches (fingers, eyes) are too few vertices to judge.
pub const JOINT_SKIN_SHARE: f64 = 0.01;

/// How far in front of a body vertex, along its outward normal, cloth may stand and still cover
/// it (metres; a long skirt's hem around the shins).
pub const COVERING_REACH: f64 = 0.3;

/// The cosine of the half-angle of the cone around a vertex's outward normal in which a scan
/// point covers it (20 degrees).
const COVERING_CONE_COS: f64 = 0.9397;

impl Default for AgreementLimits {
    fn default() -> Self {
        Self {
            max_median_distance: 0.03,
            min_coverage: 0.5,
            near: 0.05,
            min_joint_coverage: 0.5,
        }
    }
}

impl AgreementLimits {
    /// Each vertex's dominant joint when these limits judge joints, else none: what
    /// [`ScanAgreement::measure_with`] takes as `joints`.
    pub fn judged_joints(&self, model: &BodyModel) -> Vec<usize> {
        if self.min_joint_coverage > 0.0 {
            model.data().skin.dominant_joints()
        } else {
            Vec::new()
        }
    }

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
        for coverage in [self.min_coverage, self.min_joint_coverage] {
            if !(0.0..=1.0).contains(&coverage) {
                return Err(format!(
                    "{what}: the coverage {coverage} must lie in [0, 1]"
                ));
            }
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
    /// The joint whose skin has the lowest such fraction, among those judged (none when the
    /// measurement was given no joints).
    pub worst_joint: Option<JointCoverage>,
}

/// The fraction of one joint's skin (the vertices it dominates) that the scan covers: a vertex is
/// covered when a scan point lies within `near` of it, or in front of it, within
/// [`COVERING_REACH`] and 20 degrees of its outward normal (cloth standing off the skin). A limb
/// in free space has neither.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointCoverage {
    /// The joint.
    pub joint: usize,
    /// Fraction of its vertices covered.
    pub coverage: f64,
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
        Self::measure_with(None, vertices, triangles, points, near, &[])
    }

    /// [`ScanAgreement::measure`], querying `body` instead of building an index when it holds
    /// exactly this mesh (a fit's last data pass, `DataPass::surface`, usually does: building
    /// one costs as much as a few solver iterations on a subsample). With `joints` (each
    /// vertex's dominant joint, [`crate::model::SkinWeights::dominant_joints`]; empty for none)
    /// it also finds the joint whose skin is least covered.
    pub fn measure_with(
        body: Option<&SurfaceIndex>,
        vertices: &[DVec3],
        triangles: &[[u32; 3]],
        points: &[DVec3],
        near: f64,
        joints: &[usize],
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
        let vertex_near: Vec<bool> = VertexIndex::new(points)?
            .nearest_squared_distances(vertices)
            .iter()
            .map(|&d2| d2 < near * near)
            .collect();
        let body_coverage =
            vertex_near.iter().filter(|&&n| n).count() as f64 / vertices.len().max(1) as f64;
        Ok(Self {
            median_distance,
            scan_coverage,
            body_coverage,
            worst_joint: worst_joint(vertices, triangles, points, &vertex_near, joints),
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
        joints: &[usize],
    ) -> Result<Self, FitError> {
        let points = scan.subsample(count);
        Self::measure_with(body, vertices, triangles, points.points(), near, joints)
    }

    /// `Ok` when the limits are met, else the reason in words (`what` names the body).
    pub fn check(&self, limits: &AgreementLimits, what: &str) -> Result<(), String> {
        self.check_named(limits, what, &[])
    }

    /// [`ScanAgreement::check`], naming a poorly covered joint by `joint_names`.
    pub fn check_named(
        &self,
        limits: &AgreementLimits,
        what: &str,
        joint_names: &[String],
    ) -> Result<(), String> {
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
        if let Some(worst) = self
            .worst_joint
            .filter(|w| w.coverage < limits.min_joint_coverage)
        {
            let joint = joint_names
                .get(worst.joint)
                .map_or_else(|| format!("joint {}", worst.joint), |n| format!("the {n}"));
            return Err(format!(
                "{what} lies outside the scan at {joint}: the scan covers only {:.0} % of its skin (within {near_mm:.0} mm, or cloth in front of it)",
                100.0 * worst.coverage
            ));
        }
        Ok(())
    }
}

/// The least covered joint ([`JointCoverage`]) among those dominating at least
/// [`JOINT_SKIN_SHARE`] of the body's vertices (`vertex_near[i]`: whether vertex i is within
/// `near` of a scan point; `joints[i]`: its dominant joint).
fn worst_joint(
    vertices: &[DVec3],
    triangles: &[[u32; 3]],
    points: &[DVec3],
    vertex_near: &[bool],
    joints: &[usize],
) -> Option<JointCoverage> {
    if joints.len() != vertices.len() || vertex_near.len() != vertices.len() {
        return None;
    }
    let n_joints = joints.iter().max()? + 1;
    let mut totals = vec![0usize; n_joints];
    for &joint in joints {
        totals[joint] += 1;
    }
    let judged = ((JOINT_SKIN_SHARE * joints.len() as f64).ceil() as usize).max(1);
    let normals = vertex_normals(vertices, triangles);
    let mut covered = vec![0usize; n_joints];
    for (i, &joint) in joints.iter().enumerate() {
        if totals[joint] >= judged
            && (vertex_near[i] || covered_in_front(vertices[i], normals[i], points))
        {
            covered[joint] += 1;
        }
    }
    (0..n_joints)
        .filter(|&joint| totals[joint] >= judged)
        .map(|joint| JointCoverage {
            joint,
            coverage: covered[joint] as f64 / totals[joint] as f64,
        })
        .min_by(|a, b| a.coverage.total_cmp(&b.coverage))
}

/// Whether a scan point lies in front of `vertex`: within [`COVERING_REACH`] of it and 20
/// degrees of its outward `normal`.
fn covered_in_front(vertex: DVec3, normal: DVec3, points: &[DVec3]) -> bool {
    points.iter().any(|&p| {
        let d = p - vertex;
        let along = d.dot(normal);
        let d2 = d.length_squared();
        along > 0.0
            && d2 <= COVERING_REACH * COVERING_REACH
            && along * along >= COVERING_CONE_COS * COVERING_CONE_COS * d2
    })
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
    fn a_joint_whose_skin_is_far_from_the_scan_fails_the_check() {
        let (sphere, scan) = sphere_and_scan(1.01);
        let (v, t) = (sphere.positions(), sphere.triangles());
        // Joint 1 has the skin below y = -0.2 (a cap of about a sixth of the vertices), joint 2
        // a single vertex (too few to judge), joint 0 the rest; the scan lacks the cap.
        let mut joints: Vec<usize> = v.iter().map(|p| usize::from(p.y < -0.2)).collect();
        joints[0] = 2;
        let capless: Vec<DVec3> = scan.iter().copied().filter(|p| p.y > -0.1).collect();
        let a = ScanAgreement::measure_with(None, v, t, &capless, 0.05, &joints).unwrap();
        assert!(a.body_coverage > 0.7, "{a:?}");
        let worst = a.worst_joint.unwrap();
        assert_eq!((worst.joint, worst.coverage), (1, 0.0));
        let names = ["root", "left_foot", "tip"].map(String::from);
        let why = a
            .check_named(&AgreementLimits::default(), "the body", &names)
            .unwrap_err();
        assert!(
            why.contains("the left_foot") && why.contains("0 %"),
            "{why}"
        );
        let off = AgreementLimits {
            min_joint_coverage: 0.0,
            ..AgreementLimits::default()
        };
        assert!(a.check_named(&off, "the body", &names).is_ok());

        // The whole scan covers every joint; without joints (or with the wrong count) none is
        // judged.
        let b = ScanAgreement::measure_with(None, v, t, &scan, 0.05, &joints).unwrap();
        assert_eq!(b.worst_joint.map(|w| w.coverage), Some(1.0));
        assert!(b.check(&AgreementLimits::default(), "the body").is_ok());
        let c = ScanAgreement::measure_with(None, v, t, &capless, 0.05, &joints[1..]).unwrap();
        assert_eq!(c.worst_joint, None);
        assert!(c.check(&AgreementLimits::default(), "the body").is_ok());

        // Loose cloth 12 cm off the skin covers it though no point is near: the scan in front.
        let (_, loose) = sphere_and_scan(1.4);
        let d = ScanAgreement::measure_with(None, v, t, &loose, 0.05, &joints).unwrap();
        assert_eq!(d.body_coverage, 0.0);
        assert_eq!(d.worst_joint.map(|w| w.coverage), Some(1.0));
        // Beyond the covering reach it does not.
        let (_, far) = sphere_and_scan(2.1);
        let e = ScanAgreement::measure_with(None, v, t, &far, 0.05, &joints).unwrap();
        assert_eq!(e.worst_joint.map(|w| w.coverage), Some(0.0));
    }

    #[test]
    fn a_given_index_is_queried_only_when_it_holds_the_body() {
        let (sphere, scan) = sphere_and_scan(1.05);
        let (v, t) = (sphere.positions(), sphere.triangles());
        let own = ScanAgreement::measure(v, t, &scan, 0.05).unwrap();
        let same = SurfaceIndex::new(sphere.clone()).unwrap();
        let reused = ScanAgreement::measure_with(Some(&same), v, t, &scan, 0.05, &[]).unwrap();
        assert_eq!(reused, own);
        // An index of another body (here a larger sphere) is not used for this one.
        let other = SurfaceIndex::new(icosphere(3, 0.35)).unwrap();
        let checked = ScanAgreement::measure_with(Some(&other), v, t, &scan, 0.05, &[]).unwrap();
        assert_eq!(checked, own);
        let wrong = ScanAgreement::measure(other.mesh().positions(), t, &scan, 0.05).unwrap();
        assert!(
            wrong.median_distance > own.median_distance + 0.01,
            "{wrong:?}"
        );
    }
}
