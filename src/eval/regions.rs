//! Where the error lies: the registration error of section 6.2 split by body region (head,
//! torso, arms, hands, thighs, shins, feet), with each region's mean signed offset, which tells
//! a body that is too wide under loose cloth (positive) from one that sinks in (negative).
//!
//! Regions come from each model vertex's dominant skinning joint, by SMPL-style joint name, so
//! they apply to ground truth with the model's topology (every synthetic sequence).

use super::metric::Registration;
use crate::model::parts::label_by_dominant_joint;
use crate::model::BodyModel;
use serde::Serialize;

/// A body region of the per-region report.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BodyRegion {
    /// Head and neck.
    Head,
    /// Pelvis, spine and collar bones.
    Torso,
    /// From the shoulder to the elbow.
    UpperArms,
    /// From the elbow to the wrist.
    Forearms,
    /// Wrists, hands and fingers.
    Hands,
    /// From the hip to the knee.
    Thighs,
    /// From the knee to the ankle.
    Shins,
    /// Ankles, feet and toes.
    Feet,
    /// Joints with names of none of the above.
    Other,
}

impl BodyRegion {
    /// Every region, head to feet.
    pub const ALL: [BodyRegion; 9] = [
        BodyRegion::Head,
        BodyRegion::Torso,
        BodyRegion::UpperArms,
        BodyRegion::Forearms,
        BodyRegion::Hands,
        BodyRegion::Thighs,
        BodyRegion::Shins,
        BodyRegion::Feet,
        BodyRegion::Other,
    ];

    /// The region's name in reports (`head`, `upper_arms`, ...).
    pub fn name(self) -> &'static str {
        match self {
            BodyRegion::Head => "head",
            BodyRegion::Torso => "torso",
            BodyRegion::UpperArms => "upper_arms",
            BodyRegion::Forearms => "forearms",
            BodyRegion::Hands => "hands",
            BodyRegion::Thighs => "thighs",
            BodyRegion::Shins => "shins",
            BodyRegion::Feet => "feet",
            BodyRegion::Other => "other",
        }
    }

    /// The region a joint's skin belongs to, by SMPL-style name (`left_hip` drives the thigh,
    /// `left_knee` the shin, `left_shoulder` the upper arm, and so on).
    pub fn of_joint(name: &str) -> BodyRegion {
        let side = name
            .strip_prefix("left_")
            .or_else(|| name.strip_prefix("right_"));
        match side.unwrap_or(name) {
            "head" | "neck" | "jaw" => BodyRegion::Head,
            n if n.contains("eye") => BodyRegion::Head,
            "pelvis" | "collar" => BodyRegion::Torso,
            n if n.starts_with("spine") => BodyRegion::Torso,
            "shoulder" => BodyRegion::UpperArms,
            "elbow" => BodyRegion::Forearms,
            "wrist" => BodyRegion::Hands,
            n if n.starts_with("hand") || n.starts_with("finger") => BodyRegion::Hands,
            "hip" => BodyRegion::Thighs,
            "knee" => BodyRegion::Shins,
            "ankle" | "foot" => BodyRegion::Feet,
            n if n.starts_with("toe") => BodyRegion::Feet,
            _ => BodyRegion::Other,
        }
    }
}

/// Each vertex's region from its dominant skinning joint.
pub fn vertex_regions(model: &BodyModel) -> Vec<BodyRegion> {
    label_by_dominant_joint(
        model.skeleton(),
        &model.data().skin.dominant_joints(),
        BodyRegion::of_joint,
    )
}

/// One region's error over every evaluated mesh.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RegionStats {
    /// The region.
    pub region: BodyRegion,
    /// Its ground-truth vertices (per mesh).
    pub vertices: usize,
    /// RMS of the registration error over its vertices of every mesh (mm).
    pub rms_mm: f64,
    /// Mean signed offset (mm): positive where the result stands outside the ground truth.
    pub mean_offset_mm: f64,
}

/// Number of regions (the accumulator's sums are indexed by `BodyRegion as usize`).
const REGIONS: usize = BodyRegion::ALL.len();

/// Sums per region over several meshes with the same ground-truth topology.
#[derive(Clone, Debug)]
pub struct RegionAccumulator {
    regions: Vec<BodyRegion>,
    squares: [f64; REGIONS],
    offsets: [f64; REGIONS],
    counts: [usize; REGIONS],
    meshes: usize,
}

impl RegionAccumulator {
    /// An empty sum over ground truth whose vertex `i` lies in `regions[i]`.
    pub fn new(regions: Vec<BodyRegion>) -> Self {
        Self {
            regions,
            squares: [0.0; REGIONS],
            offsets: [0.0; REGIONS],
            counts: [0; REGIONS],
            meshes: 0,
        }
    }

    /// Adds one mesh's registration (its distances and offsets in mm, one per vertex). Fails,
    /// naming the counts, when the ground truth has another topology than the regions'.
    pub fn add(&mut self, registration: &Registration) -> Result<(), String> {
        let n = registration.distances.len();
        if n != self.regions.len() || registration.offsets.len() != n {
            return Err(format!(
                "{n} ground-truth vertices, the regions are for {}",
                self.regions.len()
            ));
        }
        for ((region, d), o) in self
            .regions
            .iter()
            .zip(&registration.distances)
            .zip(&registration.offsets)
        {
            let k = *region as usize;
            self.squares[k] += d * d;
            self.offsets[k] += o;
            self.counts[k] += 1;
        }
        self.meshes += 1;
        Ok(())
    }

    /// The regions that hold vertices, head to feet.
    pub fn stats(&self) -> Vec<RegionStats> {
        BodyRegion::ALL
            .iter()
            .filter(|r| self.counts[**r as usize] > 0)
            .map(|&region| {
                let k = region as usize;
                let n = self.counts[k] as f64;
                RegionStats {
                    region,
                    vertices: self.counts[k] / self.meshes,
                    rms_mm: (self.squares[k] / n).sqrt(),
                    mean_offset_mm: self.offsets[k] / n,
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::metric::ErrorStats;
    use crate::model::default_model::default_model;

    #[test]
    fn smpl_joint_names_map_to_their_regions() {
        let expect = [
            ("pelvis", BodyRegion::Torso),
            ("spine3", BodyRegion::Torso),
            ("left_collar", BodyRegion::Torso),
            ("neck", BodyRegion::Head),
            ("head", BodyRegion::Head),
            ("right_shoulder", BodyRegion::UpperArms),
            ("left_elbow", BodyRegion::Forearms),
            ("right_wrist", BodyRegion::Hands),
            ("left_hand", BodyRegion::Hands),
            ("right_hip", BodyRegion::Thighs),
            ("left_knee", BodyRegion::Shins),
            ("right_ankle", BodyRegion::Feet),
            ("left_foot", BodyRegion::Feet),
            ("tail", BodyRegion::Other),
        ];
        for (name, region) in expect {
            assert_eq!(BodyRegion::of_joint(name), region, "{name}");
        }
    }

    #[test]
    fn the_default_model_has_every_body_region() {
        let model = default_model();
        let regions = vertex_regions(model);
        assert_eq!(regions.len(), model.n_vertices());
        for r in &BodyRegion::ALL[..8] {
            let n = regions.iter().filter(|x| *x == r).count();
            assert!(n > 100, "{} has {n} vertices", r.name());
        }
        assert!(!regions.contains(&BodyRegion::Other));
    }

    #[test]
    fn regions_pool_their_vertices_over_meshes() {
        let regions = vec![BodyRegion::Head, BodyRegion::Feet, BodyRegion::Feet];
        let mut acc = RegionAccumulator::new(regions);
        let registration = |d: Vec<f64>, o: Vec<f64>| Registration {
            stats: ErrorStats::new(&d),
            distances: d,
            offsets: o,
        };
        acc.add(&registration(vec![1.0, 3.0, 4.0], vec![1.0, -3.0, 4.0]))
            .unwrap();
        acc.add(&registration(vec![1.0, 0.0, 0.0], vec![-1.0, 0.0, 0.0]))
            .unwrap();
        let stats = acc.stats();
        assert_eq!(stats.len(), 2);
        assert_eq!((stats[0].region, stats[0].vertices), (BodyRegion::Head, 1));
        assert!((stats[0].rms_mm - 1.0).abs() < 1e-12 && stats[0].mean_offset_mm.abs() < 1e-12);
        assert_eq!((stats[1].region, stats[1].vertices), (BodyRegion::Feet, 2));
        assert!((stats[1].rms_mm - (25.0f64 / 4.0).sqrt()).abs() < 1e-12);
        assert!((stats[1].mean_offset_mm - 0.25).abs() < 1e-12);
        let wrong = registration(vec![1.0], vec![1.0]);
        assert!(acc
            .add(&wrong)
            .unwrap_err()
            .contains("1 ground-truth vertices"));
    }
}
