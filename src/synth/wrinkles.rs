//! Wrinkles and folds of the cloth: a standing wave pattern of the fabric that drifts slowly over
//! time, plus folds that appear with the pose: rings where a limb bends (inside of knees and
//! elbows, groin), diagonal folds when the torso twists, horizontal ones when it bends.

use crate::model::skeleton::Skeleton;
use crate::model::Pose;
use crate::synth::atlas::{BodyCoord, Landmarks, Region};
use crate::synth::rng::{dm, Rng};
use std::f64::consts::TAU;

/// The pose quantities folds depend on.
#[derive(Clone, Debug, Default)]
pub struct PoseFeatures {
    /// Flexion of the elbows and knees (radians): left arm, right arm, left leg, right leg.
    pub mid_joint: [f64; 4],
    /// Flexion of the hips (radians): left, right.
    pub hip: [f64; 2],
    /// Twist of the spine about the vertical (radians, positive to the left).
    pub twist: f64,
    /// Forward bend of the spine (radians).
    pub bend: f64,
    /// Sideways bend (radians, positive to the left).
    pub side: f64,
}

impl PoseFeatures {
    /// Reads the features off a pose of a model with SMPL's joint names.
    pub fn new(skeleton: &Skeleton, pose: &Pose) -> Self {
        let angle = |name: &str| {
            skeleton
                .index_of(name)
                .map_or(0.0, |j| pose.rotations[j].length())
        };
        let spine = ["spine1", "spine2", "spine3"]
            .iter()
            .filter_map(|n| skeleton.index_of(n))
            .fold(glam::DVec3::ZERO, |acc, j| acc + pose.rotations[j]);
        Self {
            mid_joint: [
                angle("left_elbow"),
                angle("right_elbow"),
                angle("left_knee"),
                angle("right_knee"),
            ],
            hip: [angle("left_hip"), angle("right_hip")],
            twist: spine.y,
            bend: spine.x,
            side: -spine.z,
        }
    }
}

/// A garment's fabric wave pattern: a few plane waves in body coordinates with drifting phases.
#[derive(Clone, Debug)]
pub struct WrinkleField {
    waves: Vec<[f64; 4]>,
}

impl WrinkleField {
    /// A random field for one garment.
    pub fn new(rng: &mut Rng) -> Self {
        let waves = (0..4)
            .map(|_| {
                let wavelength = rng.uniform(0.05, 0.14);
                let dir = rng.uniform(0.0, TAU);
                let k = TAU / wavelength;
                [
                    k * dm::cos(dir),
                    k * dm::sin(dir),
                    rng.uniform(0.0, TAU),
                    rng.uniform(0.3, 1.2),
                ]
            })
            .collect();
        Self { waves }
    }

    /// The wrinkle height at `c` in units of the garment's wrinkle amplitude (about -1.5..1.5),
    /// at time `t` (seconds) in a pose with features `f`.
    pub fn height(&self, c: &BodyCoord, lm: &Landmarks, f: &PoseFeatures, t: f64) -> f64 {
        let radius = match c.region {
            Region::Torso => 0.14,
            Region::Head => 0.09,
            _ => 0.05,
        };
        let (u, v) = (c.s, c.phi * radius);
        let mut h = 0.0;
        for w in &self.waves {
            h += 0.35 * dm::sin(w[0] * u + w[1] * v + w[2] + w[3] * t);
        }
        let limb = match c.region {
            Region::LeftArm => Some((0, None)),
            Region::RightArm => Some((1, None)),
            Region::LeftLeg => Some((2, Some(0))),
            Region::RightLeg => Some((3, Some(1))),
            _ => None,
        };
        if let Some((mid, hip)) = limb {
            // Rings on the inside of a bent elbow or knee.
            let s_joint = lm.limb_length(c.region, 1);
            let d = (c.s - s_joint) / 0.09;
            let bend = (f.mid_joint[mid] / 1.4).min(1.2);
            h += 1.1
                * bend
                * dm::exp(-d * d)
                * dm::sin(TAU * (c.s - s_joint) / 0.04 + 1.3 * dm::sin(c.phi));
            if let Some(hip) = hip {
                let d = (c.s - 0.07) / 0.08;
                let bend = (f.hip[hip] / 1.4).min(1.2);
                h += 0.9 * bend * dm::exp(-d * d) * dm::sin(TAU * c.s / 0.045 + dm::cos(c.phi));
            }
        } else if c.region == Region::Torso {
            let twist = (f.twist / 0.8).clamp(-1.2, 1.2);
            h += 0.9 * twist.abs() * dm::sin(TAU * (c.s + twist.signum() * 0.5 * v) / 0.085);
            let bend = (f.bend / 0.6).clamp(0.0, 1.2);
            let front = dm::cos(c.phi).max(0.0);
            h += 0.9 * bend * front * dm::sin(TAU * c.s / 0.05);
            let side = (f.side / 0.5).clamp(-1.2, 1.2);
            let concave = (side.signum() * dm::sin(c.phi)).max(0.0);
            h += 0.8 * side.abs() * concave * dm::sin(TAU * c.s / 0.05 + 0.5 * dm::cos(c.phi));
        }
        h
    }
}
