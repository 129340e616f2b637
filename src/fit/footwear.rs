//! Shoes (not in the paper). A shoe's sole is never seen: the scan shows its bottom on the floor,
//! and nothing says where the foot inside ends. Left to the data terms, the fit term drags the
//! feet down into the sole and the legs lengthen to follow them (under long trousers the whole
//! body stands 2 cm too tall: `docs/fitting.md`). A shod foot keeps a sole's height above the
//! ground instead: the floor the scan stood on when it was dropped, else the scan's lowest points.
//!
//! Whether the feet wear shoes is read off a fitted body: a shoe's upper stands several millimetres
//! off the foot, socks and bare skin hug it. The median distance from the scan points around the
//! feet to the body says which ([`feet_gap`]).

use std::str::FromStr;

use glam::DVec3;

use super::error::FitError;
use super::scan::FitScan;
use super::single_frame::floor_below_scan;
use crate::geometry::{SurfaceIndex, TriMesh};
use crate::model::BodyModel;

/// Median gap (metres) between the scan around the feet and the body above which the feet are
/// taken to be in shoes. Synthetic shoes stand 7 mm off the foot, socks 2.5 mm, bare feet only
/// the scanner's noise (`docs/fitting.md` gives the measured gaps).
pub const SHOE_GAP: f64 = 0.004;

/// The height (metres) a shod foot keeps above the ground: less than a common
/// shoe's sole (15-30 mm), so a thin sole costs little and a thick one is partly allowed for.
pub const SHOE_SOLE: f64 = 0.015;

/// Fewest scan points around the feet for a verdict (fewer: the feet are not seen).
const MIN_FOOT_POINTS: usize = 30;

/// Scan points farther than this (metres) outside the feet's box are not around the feet.
const FOOT_BOX_REACH: f64 = 0.05;

/// What the feet wear, for the floor they stand on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Footwear {
    /// Decided from the first fitted body ([`feet_gap`] against [`SHOE_GAP`]).
    #[default]
    Auto,
    /// Shoes: the feet keep [`SHOE_SOLE`] above the ground.
    Shoes,
    /// Bare feet or socks: the feet may reach the ground.
    Barefoot,
}

impl Footwear {
    /// The name its [`FromStr`] reads.
    pub fn name(self) -> &'static str {
        match self {
            Self::Auto => "auto",
            Self::Shoes => "shoes",
            Self::Barefoot => "barefoot",
        }
    }

    /// The decision for a body whose feet show `gap` ([`feet_gap`]; `None`: not seen):
    /// `Auto` becomes `Shoes` or `Barefoot`, the others stay.
    pub fn decide(self, gap: Option<f64>) -> Self {
        match self {
            Self::Auto if gap.is_some_and(|g| g >= SHOE_GAP) => Self::Shoes,
            Self::Auto => Self::Barefoot,
            decided => decided,
        }
    }
}

impl FromStr for Footwear {
    type Err = String;

    /// Reads `auto`, `shoes` or `barefoot`.
    fn from_str(text: &str) -> Result<Self, String> {
        match text {
            "auto" => Ok(Self::Auto),
            "shoes" => Ok(Self::Shoes),
            "barefoot" => Ok(Self::Barefoot),
            _ => Err(format!(
                "footwear {text:?}: expected auto, shoes or barefoot"
            )),
        }
    }
}

/// The objective's floor under a scan and how far above it the feet keep
/// ([`super::Objective::floor`], [`super::Objective::sole`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ground {
    /// `floor_margin` below the scan's lowest points ([`floor_below_scan`]); `None`: no floor.
    pub floor: Option<f64>,
    /// In shoes, up to [`SHOE_SOLE`] above the ground the scan stood on ([`FitScan::ground`]: a
    /// dropped floor, which took the soles' lowest points with it), else above its lowest
    /// points; 0 barefoot, undecided or without a floor.
    pub sole: f64,
}

impl Ground {
    /// The floor and the feet's height above it under `scan` for `footwear`.
    pub fn under(scan: &FitScan, floor_margin: Option<f64>, footwear: Footwear) -> Self {
        let Some(margin) = floor_margin else {
            return Self {
                floor: None,
                sole: 0.0,
            };
        };
        let lowest = floor_below_scan(scan, 0.0);
        let floor = lowest - margin;
        let sole = match footwear {
            Footwear::Shoes => (scan.ground().unwrap_or(lowest) + SHOE_SOLE - floor).max(0.0),
            Footwear::Auto | Footwear::Barefoot => 0.0,
        };
        Self {
            floor: Some(floor),
            sole,
        }
    }
}

/// The median distance (metres) from the scan points around the feet of the posed body
/// `vertices` (model topology) to the body, over the points whose closest body point lies on a
/// foot triangle; `None` when fewer than [`MIN_FOOT_POINTS`] do (feet not seen).
pub fn feet_gap(
    model: &BodyModel,
    vertices: &[DVec3],
    points: &[DVec3],
) -> Result<Option<f64>, FitError> {
    let data = model.data();
    let is_foot = |i: u32| data.parts[i as usize].is_foot();
    let (mut lo, mut hi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
    for (v, _) in vertices
        .iter()
        .zip(&data.parts)
        .filter(|(_, p)| p.is_foot())
    {
        lo = lo.min(*v);
        hi = hi.max(*v);
    }
    if !(lo.is_finite() && hi.is_finite()) {
        return Ok(None);
    }
    let (lo, hi) = (lo - FOOT_BOX_REACH, hi + FOOT_BOX_REACH);
    let near: Vec<DVec3> = points
        .iter()
        .copied()
        .filter(|p| p.cmpge(lo).all() && p.cmple(hi).all())
        .collect();
    if near.len() < MIN_FOOT_POINTS {
        return Ok(None);
    }
    let index = SurfaceIndex::new(TriMesh::new(vertices.to_vec(), data.triangles.clone())?)?;
    let mut closest = vec![None; near.len()];
    index.closest_points(&near, &mut closest);
    let mut gaps: Vec<f64> = closest
        .iter()
        .flatten()
        .filter(|c| {
            data.triangles[c.triangle as usize]
                .iter()
                .all(|&i| is_foot(i))
        })
        .map(|c| c.distance())
        .collect();
    if gaps.len() < MIN_FOOT_POINTS {
        return Ok(None);
    }
    let middle = gaps.len() / 2;
    let (_, median, _) = gaps.select_nth_unstable_by(middle, f64::total_cmp);
    Ok(Some(*median))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::default_model::default_model;
    use crate::model::normals::vertex_normals;
    use crate::model::{Pose, PosedBody, Template};

    /// The default model at rest and points on its feet's vertices pushed `offset` out along
    /// their normals (and a few on the rest of the body).
    fn feet_scan(offset: f64) -> (Vec<DVec3>, Vec<DVec3>) {
        let model = default_model();
        let beta = vec![0.0; model.n_shape()];
        let body = PosedBody::new(model, Template::Model, &beta, &Pose::zero(model.n_joints()));
        let normals = vertex_normals(&body.vertices, &model.data().triangles);
        let points = (0..body.vertices.len())
            .filter(|&i| model.data().parts[i].is_foot() || i % 50 == 0)
            .map(|i| body.vertices[i] + normals[i] * offset)
            .collect();
        (body.vertices, points)
    }

    #[test]
    fn shoes_stand_off_the_feet_and_bare_feet_do_not() {
        let model = default_model();
        let (body, shoe) = feet_scan(0.008);
        let gap = feet_gap(model, &body, &shoe).unwrap().expect("feet seen");
        assert!((gap - 0.008).abs() < 0.002, "{gap}");
        assert_eq!(Footwear::Auto.decide(Some(gap)), Footwear::Shoes);
        let (body, skin) = feet_scan(0.001);
        let gap = feet_gap(model, &body, &skin).unwrap().expect("feet seen");
        assert!(gap < 0.002, "{gap}");
        assert_eq!(Footwear::Auto.decide(Some(gap)), Footwear::Barefoot);
        // No points near the feet: no verdict, and Auto takes the feet as bare.
        let far: Vec<DVec3> = shoe.iter().map(|p| *p + DVec3::Y * 3.0).collect();
        assert_eq!(feet_gap(model, &body, &far).unwrap(), None);
        assert_eq!(Footwear::Auto.decide(None), Footwear::Barefoot);
    }

    #[test]
    fn a_given_footwear_is_kept_and_only_shoes_raise_the_feet() {
        for given in [Footwear::Shoes, Footwear::Barefoot] {
            assert_eq!(given.decide(Some(0.0)), given);
            assert_eq!(given.decide(Some(1.0)), given);
            assert_eq!(given.name().parse(), Ok(given));
        }
        assert_eq!("auto".parse(), Ok(Footwear::Auto));
        let sandals = "sandals".parse::<Footwear>().unwrap_err();
        assert!(sandals.contains("sandals"), "{sandals}");
        // Shoes keep the feet SHOE_SOLE above the scan's lowest points, or above the floor it
        // stood on when that floor was dropped.
        let points: Vec<DVec3> = (0..1000)
            .map(|i| DVec3::new(0.0, 0.02 + i as f64 * 1e-3, 0.0))
            .collect();
        let scan = FitScan::all_skin(&points).unwrap();
        let lowest = floor_below_scan(&scan, 0.0);
        let shod = Ground::under(&scan, Some(0.01), Footwear::Shoes);
        let floor = shod.floor.unwrap();
        assert!((floor - (lowest - 0.01)).abs() < 1e-12, "{shod:?}");
        assert!(
            (floor + shod.sole - (lowest + SHOE_SOLE)).abs() < 1e-12,
            "{shod:?}"
        );
        let on_floor = scan.clone().with_ground(Some(0.0));
        let shod = Ground::under(&on_floor, Some(0.01), Footwear::Shoes);
        assert!(
            (shod.floor.unwrap() + shod.sole - SHOE_SOLE).abs() < 1e-12,
            "{shod:?}"
        );
        for bare in [Footwear::Barefoot, Footwear::Auto] {
            let g = Ground::under(&on_floor, Some(0.01), bare);
            assert_eq!((g.floor, g.sole), (Some(floor), 0.0));
        }
        let none = Ground::under(&scan, None, Footwear::Shoes);
        assert_eq!((none.floor, none.sole), (None, 0.0));
    }
}
