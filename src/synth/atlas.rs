//! Body-surface coordinates on the subject's rest template, for placing garments by body region:
//! which region a point belongs to (from the skinning weights), how far along its limb it lies
//! and at which angle around it, and the landmark heights garments are cut at.

use crate::model::{BodyModel, Part};
use crate::synth::rng::dm;
use glam::DVec3;

/// A body region, from the summed skinning weights of its joints.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Region {
    /// Pelvis, spine and collar bones.
    Torso = 0,
    /// Neck and head.
    Head = 1,
    /// The left arm (shoulder to hand, +X side).
    LeftArm = 2,
    /// The right arm.
    RightArm = 3,
    /// The left leg (hip to toes).
    LeftLeg = 4,
    /// The right leg.
    RightLeg = 5,
}

/// Joint names of each region, in [`Region`] order; a limb's names run root to tip.
const REGION_JOINTS: [&[&str]; 6] = [
    &[
        "pelvis",
        "spine1",
        "spine2",
        "spine3",
        "left_collar",
        "right_collar",
    ],
    &["neck", "head"],
    &["left_shoulder", "left_elbow", "left_wrist", "left_hand"],
    &["right_shoulder", "right_elbow", "right_wrist", "right_hand"],
    &["left_hip", "left_knee", "left_ankle", "left_foot"],
    &["right_hip", "right_knee", "right_ankle", "right_foot"],
];

/// Where a rest-pose surface point lies on the body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyCoord {
    /// Its region.
    pub region: Region,
    /// Its model part (hands, feet, head cavities).
    pub part: Part,
    /// Limbs: distance along the limb's bone chain from its root joint (metres). Torso and head:
    /// height above the rest pelvis joint.
    pub s: f64,
    /// Angle around the limb's bone (or, for torso and head, the vertical axis), 0 at the
    /// front, increasing towards the body's left, in radians (-pi, pi].
    pub phi: f64,
    /// The rest position itself.
    pub rest: DVec3,
}

/// Landmarks of one subject's rest skeleton and surface that garments are cut at.
#[derive(Clone, Debug)]
pub struct Landmarks {
    /// Rest joints `J(beta)`.
    pub joints: Vec<DVec3>,
    /// Joint indices of each region's chain.
    chains: [Vec<usize>; 6],
    /// Cumulative bone lengths along each limb chain (0 at the root).
    lengths: [Vec<f64>; 6],
    /// Highest point of the rest template.
    pub head_top: f64,
    /// Lowest point of the rest template (soles).
    pub sole: f64,
}

impl Landmarks {
    /// Landmarks of the rest template `rest` with joints `joints` of `model`.
    pub fn new(model: &BodyModel, joints: Vec<DVec3>, rest: &[DVec3]) -> Self {
        let sk = model.skeleton();
        let chains: [Vec<usize>; 6] =
            REGION_JOINTS.map(|names| names.iter().filter_map(|n| sk.index_of(n)).collect());
        let lengths = chains.clone().map(|c| {
            let mut acc = vec![0.0];
            for w in c.windows(2) {
                let last = *acc.last().unwrap_or(&0.0);
                acc.push(last + (joints[w[1]] - joints[w[0]]).length());
            }
            acc
        });
        let head_top = rest.iter().map(|p| p.y).fold(f64::MIN, f64::max);
        let sole = rest.iter().map(|p| p.y).fold(f64::MAX, f64::min);
        Self {
            joints,
            chains,
            lengths,
            head_top,
            sole,
        }
    }

    /// The rest position of the joint called `name` (the origin when the model lacks it).
    pub fn joint(&self, model: &BodyModel, name: &str) -> DVec3 {
        model
            .skeleton()
            .index_of(name)
            .map_or(DVec3::ZERO, |j| self.joints[j])
    }

    /// Length along a limb from its root to its `k`-th chain joint (0 = root).
    pub fn limb_length(&self, region: Region, k: usize) -> f64 {
        let l = &self.lengths[region as usize];
        l[k.min(l.len() - 1)]
    }

    /// The rest position of a region's `k`-th chain joint (0 = root; clamped to the tip).
    pub fn chain_joint(&self, region: Region, k: usize) -> DVec3 {
        let c = &self.chains[region as usize];
        self.joints[c[k.min(c.len() - 1)]]
    }

    /// The rest pelvis joint.
    pub fn pelvis(&self) -> DVec3 {
        self.joints[0]
    }

    /// Body coordinates of a rest point with per-region weights `weights` and model part `part`.
    pub fn locate(&self, rest: DVec3, weights: &[f32; 6], part: Part) -> BodyCoord {
        let mut best = 0;
        for r in 1..6 {
            if weights[r] > weights[best] {
                best = r;
            }
        }
        let region = [
            Region::Torso,
            Region::Head,
            Region::LeftArm,
            Region::RightArm,
            Region::LeftLeg,
            Region::RightLeg,
        ][best];
        let (s, phi) = match region {
            Region::Torso | Region::Head => {
                let p = rest - self.pelvis();
                (p.y, dm::atan2(p.x, p.z))
            }
            _ => self.along_limb(region, rest),
        };
        BodyCoord {
            region,
            part,
            s,
            phi,
            rest,
        }
    }

    /// Arc length and angle of the closest point of a limb's bone polyline.
    fn along_limb(&self, region: Region, p: DVec3) -> (f64, f64) {
        let chain = &self.chains[region as usize];
        let lengths = &self.lengths[region as usize];
        let mut best = (f64::INFINITY, 0.0, 0.0);
        for k in 0..chain.len().saturating_sub(1) {
            let (a, b) = (self.joints[chain[k]], self.joints[chain[k + 1]]);
            let axis = b - a;
            let len2 = axis.length_squared().max(1e-12);
            let t = ((p - a).dot(axis) / len2).clamp(if k == 0 { -1.0 } else { 0.0 }, 1.0);
            let q = a + axis * t;
            let d = (p - q).length_squared();
            if d < best.0 {
                let dir = axis / len2.sqrt();
                // Reference direction: the body's front (+Z) made perpendicular to the bone
                // (up for bones that point forward, such as the feet).
                let front = if dir.z.abs() > 0.9 {
                    DVec3::Y
                } else {
                    DVec3::Z
                };
                let e1 = (front - dir * front.dot(dir)).normalize();
                let e2 = dir.cross(e1);
                let r = p - q;
                let phi = dm::atan2(r.dot(e2), r.dot(e1));
                best = (d, lengths[k] + t * len2.sqrt(), phi);
            }
        }
        (best.1, best.2)
    }
}

/// Per-vertex region weights of `model` (summed skinning weights per [`Region`]).
pub fn region_weights(model: &BodyModel) -> Vec<[f32; 6]> {
    let sk = model.skeleton();
    let mut joint_region = vec![0usize; model.n_joints()];
    for (r, names) in REGION_JOINTS.iter().enumerate() {
        for n in names.iter() {
            if let Some(j) = sk.index_of(n) {
                joint_region[j] = r;
            }
        }
    }
    (0..model.n_vertices())
        .map(|i| {
            let mut w = [0f32; 6];
            for (j, wj) in model.data().skin.row(i) {
                w[joint_region[j]] += wj as f32;
            }
            w
        })
        .collect()
}
