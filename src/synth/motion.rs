//! Motions like BUFF's (section 5.2, Fig. 6 and 7): "hips" (hip circling), "shoulders_mill" (arm
//! circles), "tilt_twist_left" and the "A-T-U-squat" BUFF's ground truth was captured with.
//! Each is a smooth trajectory of a few body-level quantities (a [`Stance`]: root translation
//! and rotation, spine bend, arm directions and elbow flexion) that [`pose_from_stance`] turns
//! into the model's pose parameters: one axis-angle per joint relative to its rest pose, with
//! the feet kept planted on the floor by two-bone inverse kinematics.

use crate::model::rotation::{axis_angle, rodrigues};
use crate::model::{BodyModel, Pose};
use crate::synth::rng::dm;
use crate::synth::SynthError;
use glam::{DMat3, DVec3};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// The motion names [`Motion::by_name`] knows.
pub const MOTIONS: [&str; 4] = ["hips", "shoulders_mill", "tilt_twist_left", "atu_squat"];

/// One arm of a stance, in the chest's frame (spine3), which is the world frame at rest.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmStance {
    /// Elevation of the upper arm from hanging down (0) through horizontal (pi/2) to up (pi).
    pub elevation: f64,
    /// Swing forward of the arm's plane from the frontal plane (radians; pi/2 points forward).
    pub forward: f64,
    /// Elbow flexion (radians).
    pub elbow: f64,
    /// Which way the forearm bends: 0 towards the front, pi/2 upwards.
    pub bend_up: f64,
}

/// Body-level description of a pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stance {
    /// Root translation from the rest position (metres).
    pub translation: DVec3,
    /// Pelvis rotation (axis-angle, world): x bends forward, y turns left, z tilts right.
    pub pelvis: DVec3,
    /// Spine rotation relative to the pelvis (axis-angle), spread over the three spine joints.
    pub spine: DVec3,
    /// Left and right arm.
    pub arms: [ArmStance; 2],
}

/// A named motion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    /// Canonical name (used in file names).
    pub name: &'static str,
    /// Length of one performance (seconds).
    pub duration: f64,
}

/// Stance parameters in keyframe form: translation (3), pelvis (3), spine (3), then per arm
/// elevation, forward, elbow, bend_up.
type Params = [f64; 17];

fn arm(elevation: f64, forward: f64, elbow: f64, bend_up: f64) -> ArmStance {
    ArmStance {
        elevation,
        forward,
        elbow,
        bend_up,
    }
}

fn deg(d: f64) -> f64 {
    d.to_radians()
}

impl Motion {
    /// The motion called `name` (see [`MOTIONS`]; `-` may stand for `_`).
    pub fn by_name(name: &str) -> Result<Self, SynthError> {
        let canonical = name.replace('-', "_");
        let (name, duration) = match canonical.as_str() {
            "hips" => ("hips", 4.0),
            "shoulders_mill" => ("shoulders_mill", 4.0),
            "tilt_twist_left" => ("tilt_twist_left", 6.0),
            "atu_squat" | "a_t_u_squat" => ("atu_squat", 8.0),
            _ => {
                return Err(SynthError::UnknownName {
                    what: "motion",
                    name: name.to_string(),
                    known: MOTIONS.join(", "),
                })
            }
        };
        Ok(Self { name, duration })
    }

    /// The stance at time `t` seconds (wrapped into one performance).
    pub fn stance(&self, t: f64) -> Stance {
        let u = (t / self.duration).rem_euclid(1.0);
        match self.name {
            "hips" => {
                let w = TAU * 2.0 * u;
                let (s, c) = (dm::sin(w), dm::cos(w));
                let pelvis = DVec3::new(0.11 * s, 0.0, -0.11 * c);
                Stance {
                    translation: DVec3::new(0.05 * c, -0.025 + 0.005 * dm::sin(2.0 * w), 0.05 * s),
                    pelvis,
                    spine: -1.25 * pelvis,
                    arms: [
                        arm(deg(28.0) + 0.05 * s, deg(12.0), deg(35.0), 0.0),
                        arm(deg(28.0) - 0.05 * s, deg(12.0), deg(35.0), 0.0),
                    ],
                }
            }
            "shoulders_mill" => {
                // Alternating arm circles: down, forward, up, back.
                let w = TAU * 2.0 * u;
                let circle = |phase: f64| {
                    let a = w + phase;
                    let (s, c) = (dm::sin(a), dm::cos(a));
                    let dir = DVec3::new(0.3, -c, s).normalize();
                    let elevation = dm::acos(-dir.y);
                    let forward = dm::atan2(dir.z, dir.x);
                    arm(elevation, forward, deg(15.0), FRAC_PI_2 * s.max(0.0))
                };
                Stance {
                    translation: DVec3::new(0.0, -0.01, 0.0),
                    pelvis: DVec3::new(0.0, 0.04 * dm::sin(w), 0.0),
                    spine: DVec3::new(0.0, 0.10 * dm::sin(w), 0.0),
                    arms: [circle(0.0), circle(PI)],
                }
            }
            "tilt_twist_left" => keyframes(&TILT_TWIST, u),
            _ => keyframes(&ATU_SQUAT, u),
        }
    }

    /// The model pose at time `t` for a subject with rest joints `joints`.
    pub fn pose(&self, model: &BodyModel, joints: &[DVec3], t: f64) -> Pose {
        pose_from_stance(model, joints, &self.stance(t))
    }
}

const A_ARM: [f64; 4] = [0.75, 0.0, 0.12, 0.0];
const T_ARM: [f64; 4] = [1.50, 0.0, 0.08, 0.0];
const U_ARM: [f64; 4] = [1.55, 0.0, 1.55, FRAC_PI_2];
const FWD_ARM: [f64; 4] = [1.45, FRAC_PI_2, 0.1, 0.0];
const Z3: [f64; 3] = [0.0; 3];

/// Tilt to the left, back, twist to the left, back (arms raised to the sides).
const TILT_TWIST: [(f64, Params); 8] = [
    (0.00, params_const(Z3, Z3, Z3, A_ARM, A_ARM)),
    (
        0.10,
        params_const(Z3, Z3, Z3, [1.3, 0.0, 0.1, 0.0], [1.3, 0.0, 0.1, 0.0]),
    ),
    (
        0.30,
        params_const(
            [0.02, -0.01, 0.0],
            [0.0, 0.0, -0.10],
            [0.0, 0.0, -0.55],
            [1.3, 0.0, 0.1, 0.0],
            [1.3, 0.0, 0.1, 0.0],
        ),
    ),
    (
        0.45,
        params_const(Z3, Z3, Z3, [1.3, 0.0, 0.1, 0.0], [1.3, 0.0, 0.1, 0.0]),
    ),
    (
        0.68,
        params_const(
            [0.0, -0.015, 0.0],
            [0.0, 0.15, 0.0],
            [0.0, 0.75, 0.0],
            [1.3, 0.0, 0.1, 0.0],
            [1.3, 0.0, 0.1, 0.0],
        ),
    ),
    (
        0.83,
        params_const(Z3, Z3, Z3, [1.3, 0.0, 0.1, 0.0], [1.3, 0.0, 0.1, 0.0]),
    ),
    (0.95, params_const(Z3, Z3, Z3, A_ARM, A_ARM)),
    (1.00, params_const(Z3, Z3, Z3, A_ARM, A_ARM)),
];

/// A, T, U (arms up, elbows bent), squat with arms forward, back to A.
const ATU_SQUAT: [(f64, Params); 10] = [
    (0.00, params_const(Z3, Z3, Z3, A_ARM, A_ARM)),
    (0.08, params_const(Z3, Z3, Z3, A_ARM, A_ARM)),
    (0.22, params_const(Z3, Z3, Z3, T_ARM, T_ARM)),
    (0.30, params_const(Z3, Z3, Z3, T_ARM, T_ARM)),
    (0.44, params_const(Z3, Z3, Z3, U_ARM, U_ARM)),
    (0.52, params_const(Z3, Z3, Z3, U_ARM, U_ARM)),
    (
        0.68,
        params_const(
            [0.0, -0.30, -0.10],
            [0.45, 0.0, 0.0],
            [0.15, 0.0, 0.0],
            FWD_ARM,
            FWD_ARM,
        ),
    ),
    (
        0.76,
        params_const(
            [0.0, -0.30, -0.10],
            [0.45, 0.0, 0.0],
            [0.15, 0.0, 0.0],
            FWD_ARM,
            FWD_ARM,
        ),
    ),
    (0.92, params_const(Z3, Z3, Z3, A_ARM, A_ARM)),
    (1.00, params_const(Z3, Z3, Z3, A_ARM, A_ARM)),
];

/// Packs keyframe values into [`Params`] order.
const fn params_const(t: [f64; 3], p: [f64; 3], s: [f64; 3], l: [f64; 4], r: [f64; 4]) -> Params {
    [
        t[0], t[1], t[2], p[0], p[1], p[2], s[0], s[1], s[2], l[0], l[1], l[2], l[3], r[0], r[1],
        r[2], r[3],
    ]
}

/// Smoothstep interpolation between the keyframes around `u` (keys sorted by time, 0 to 1).
fn keyframes(keys: &[(f64, Params)], u: f64) -> Stance {
    let mut k = 0;
    while k + 2 < keys.len() && keys[k + 1].0 <= u {
        k += 1;
    }
    let (u0, a) = keys[k];
    let (u1, b) = keys[k + 1];
    let x = ((u - u0) / (u1 - u0).max(1e-9)).clamp(0.0, 1.0);
    let s = x * x * (3.0 - 2.0 * x);
    let mut p = [0.0; 17];
    for i in 0..17 {
        p[i] = a[i] + (b[i] - a[i]) * s;
    }
    let v = |i: usize| DVec3::new(p[i], p[i + 1], p[i + 2]);
    Stance {
        translation: v(0),
        pelvis: v(3),
        spine: v(6),
        arms: [
            arm(p[9], p[10], p[11], p[12]),
            arm(p[13], p[14], p[15], p[16]),
        ],
    }
}

/// Forward kinematics as the pose is built joint by joint (parents first).
struct Chain<'a> {
    rest: &'a [DVec3],
    parents: Vec<Option<usize>>,
    global: Vec<DMat3>,
    position: Vec<DVec3>,
    pose: Pose,
}

impl Chain<'_> {
    /// Sets joint `j`'s world rotation (its parent's must be set), recording the local one.
    fn set_global(&mut self, j: usize, g: DMat3) {
        let (parent_g, position) = match self.parents[j] {
            None => (DMat3::IDENTITY, self.rest[j] + self.pose.translation),
            Some(p) => (
                self.global[p],
                self.position[p] + self.global[p] * (self.rest[j] - self.rest[p]),
            ),
        };
        self.pose.rotations[j] = axis_angle(parent_g.transpose() * g);
        self.global[j] = parent_g * rodrigues(self.pose.rotations[j]);
        self.position[j] = position;
    }

    /// Sets joint `j`'s local rotation.
    fn set_local(&mut self, j: usize, local: DVec3) {
        let parent_g = self.parents[j].map_or(DMat3::IDENTITY, |p| self.global[p]);
        self.set_global(j, parent_g * rodrigues(local));
    }

    /// The world position joint `j` will have once its parent is posed.
    fn position_of(&self, j: usize) -> DVec3 {
        match self.parents[j] {
            None => self.rest[j] + self.pose.translation,
            Some(p) => self.position[p] + self.global[p] * (self.rest[j] - self.rest[p]),
        }
    }
}

/// A frame with first axis along `dir` and second axis the part of `pole` perpendicular to it.
fn frame(dir: DVec3, pole: DVec3) -> DMat3 {
    let u = dir.normalize();
    let w = (pole - u * pole.dot(u))
        .try_normalize()
        .unwrap_or_else(|| u.any_orthonormal_vector());
    DMat3::from_cols(u, w, u.cross(w))
}

/// The rotation taking the rest bone `rest_dir` (with its bend plane `rest_pole`) to `dir`
/// (bend plane `pole`).
fn aim(rest_dir: DVec3, rest_pole: DVec3, dir: DVec3, pole: DVec3) -> DMat3 {
    frame(dir, pole) * frame(rest_dir, rest_pole).transpose()
}

/// Turns a stance into the model's pose for a subject with rest joints `rest`: root, spine
/// (spread over three joints), head kept level, collars shrugging with raised arms, arms aimed
/// in the chest frame, legs by two-bone IK with the ankles planted at their rest positions.
pub fn pose_from_stance(model: &BodyModel, rest: &[DVec3], stance: &Stance) -> Pose {
    let sk = model.skeleton();
    let n = model.n_joints();
    let mut c = Chain {
        rest,
        parents: sk.parents().to_vec(),
        global: vec![DMat3::IDENTITY; n],
        position: vec![DVec3::ZERO; n],
        pose: Pose::zero(n),
    };
    c.pose.translation = stance.translation;
    let j = |name: &str| sk.index_of(name);
    // Root and spine.
    c.set_local(0, stance.pelvis);
    for name in ["spine1", "spine2", "spine3"] {
        if let Some(s) = j(name) {
            c.set_local(s, stance.spine / 3.0);
        }
    }
    let chest = j("spine3").map_or(c.global[0], |s| c.global[s]);
    // Neck and head: undo the torso's tilt, keep most of its heading.
    if let (Some(neck), Some(head)) = (j("neck"), j("head")) {
        let f = chest * DVec3::Z;
        let yaw = dm::atan2(f.x, f.z) * 0.8;
        let target = rodrigues(DVec3::Y * yaw);
        let needed = axis_angle(chest.transpose() * target);
        c.set_local(neck, needed * 0.5);
        c.set_local(head, needed * 0.5);
    }
    // Arms.
    for (k, side) in [(0usize, "left"), (1, "right")] {
        let a = stance.arms[k];
        let x = if k == 0 { 1.0 } else { -1.0 };
        let (Some(collar), Some(sh), Some(el), Some(wr)) = (
            j(&format!("{side}_collar")),
            j(&format!("{side}_shoulder")),
            j(&format!("{side}_elbow")),
            j(&format!("{side}_wrist")),
        ) else {
            continue;
        };
        let shrug = 0.3 * (a.elevation - FRAC_PI_2).max(0.0);
        c.set_local(collar, DVec3::Z * (x * shrug));
        let (se, ce) = (dm::sin(a.elevation), dm::cos(a.elevation));
        let dir_local = DVec3::new(x * se * dm::cos(a.forward), -ce, se * dm::sin(a.forward));
        let pole_local = DVec3::Z * dm::cos(a.bend_up) + DVec3::Y * dm::sin(a.bend_up);
        let dir = chest * dir_local;
        let pole = chest * pole_local;
        let upper0 = rest[el] - rest[sh];
        let fore0 = rest[wr] - rest[el];
        let g_upper = aim(upper0, DVec3::Z, dir, pole);
        c.set_global(sh, g_upper);
        // Forearm: the upper arm's direction turned towards the pole by the elbow angle; the
        // rest forearm keeps its own small bend relative to the rest upper arm.
        let w = (pole - dir.normalize() * pole.dot(dir.normalize())).normalize_or(DVec3::Z);
        let fore = dir.normalize() * dm::cos(a.elbow) + w * dm::sin(a.elbow);
        let hinge_rest = upper0.normalize().cross(DVec3::Z).normalize_or(DVec3::X);
        let hinge = dir.normalize().cross(w);
        let g_fore = frame(fore, hinge) * frame(fore0, hinge_rest).transpose();
        c.set_global(el, g_fore);
        c.set_global(wr, g_fore);
        if let Some(hand) = j(&format!("{side}_hand")) {
            c.set_global(hand, g_fore);
        }
    }
    // Legs: ankles stay where they are at rest; knees bend forward (the pelvis's front).
    let front = c.global[0] * DVec3::Z;
    for side in ["left", "right"] {
        let (Some(hip), Some(knee), Some(ankle)) = (
            j(&format!("{side}_hip")),
            j(&format!("{side}_knee")),
            j(&format!("{side}_ankle")),
        ) else {
            continue;
        };
        let h = c.position_of(hip);
        let target = rest[ankle];
        let l1 = (rest[knee] - rest[hip]).length();
        let l2 = (rest[ankle] - rest[knee]).length();
        let to = target - h;
        let d = to.length().clamp((l1 - l2).abs() + 1e-4, l1 + l2 - 1e-4);
        let u = to.normalize_or(DVec3::NEG_Y);
        let cos_a = ((l1 * l1 + d * d - l2 * l2) / (2.0 * l1 * d)).clamp(-1.0, 1.0);
        let w = (front - u * front.dot(u)).normalize_or(DVec3::Z);
        let k = h + (u * cos_a + w * (1.0 - cos_a * cos_a).sqrt()) * l1;
        let ankle_pos = h + u * d;
        let thigh0 = rest[knee] - rest[hip];
        let shin0 = rest[ankle] - rest[knee];
        // Each bone's pole is its own direction turned forward in the bend plane (about the
        // knee's hinge): `front` itself would flip to behind a thigh that passes it in a deep
        // squat, twisting the leg half a turn.
        let hinge = u.cross(w);
        let pole_of = |bone: DVec3| hinge.cross(bone);
        c.set_global(hip, aim(thigh0, DVec3::Z, k - h, pole_of(k - h)));
        c.set_global(
            knee,
            aim(shin0, DVec3::Z, ankle_pos - k, pole_of(ankle_pos - k)),
        );
        // Feet flat, facing where they faced at rest.
        c.set_global(ankle, DMat3::IDENTITY);
        if let Some(foot) = j(&format!("{side}_foot")) {
            c.set_global(foot, DMat3::IDENTITY);
        }
    }
    c.pose
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::default_model::default_model;
    use crate::model::shape::joints;

    /// No joint's local rotation jumps between instants 1/400 of a motion apart (the fastest,
    /// the shoulders mill's arm passing its pole, turns 0.1 rad; a bone frame whose pole flips
    /// twists the limb half a turn, which the scans then show).
    #[test]
    fn every_joint_turns_continuously() {
        let model = default_model();
        let rest = joints(model, &vec![0.0; model.n_shape()]);
        let names = model.skeleton().names();
        for name in MOTIONS {
            let motion = Motion::by_name(name).unwrap();
            let steps = 400;
            let dt = motion.duration / steps as f64;
            let mut previous: Option<Pose> = None;
            for step in 0..=steps {
                let pose = motion.pose(model, &rest, step as f64 * dt);
                if let Some(p) = &previous {
                    for (j, (a, b)) in p.rotations.iter().zip(&pose.rotations).enumerate() {
                        let turn = axis_angle(rodrigues(*a).transpose() * rodrigues(*b)).length();
                        assert!(
                            turn < 0.25,
                            "{name}: {} turns {turn:.2} rad at t = {:.2} s",
                            names[j],
                            step as f64 * dt
                        );
                    }
                }
                previous = Some(pose);
            }
        }
    }
}
