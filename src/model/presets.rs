//! Named poses built from a model's own rest skeleton, so they mean the same for an A-pose model
//! and a T-pose one: `rest`, `a-pose` (straight arms 45 degrees below horizontal), `t-pose`
//! (straight horizontal arms), `walk` (a mid-stride pose) and `crouch` (a deep squat, arms
//! reaching ahead).

use super::kinematics::Pose;
use super::rotation::{axis_angle, rodrigues};
use super::BodyModel;
use glam::{DMat3, DQuat, DVec3};

/// The preset names [`preset_pose`] knows.
pub const PRESETS: [&str; 5] = ["rest", "a-pose", "t-pose", "walk", "crouch"];

/// The rotation taking unit direction `from` to `to` along the shortest arc.
fn rotation_between(from: DVec3, to: DVec3) -> DMat3 {
    DMat3::from_quat(DQuat::from_rotation_arc(from.normalize(), to.normalize()))
}

/// Sets the shoulder and elbow of one arm so that the upper arm and forearm point along `dir`
/// (world frame, parents of the shoulder at rest), pre-rotated by `swing` at the shoulder.
fn aim_arm(model: &BodyModel, pose: &mut Pose, side: &str, dir: DVec3, swing: DMat3) -> Option<()> {
    let sk = model.skeleton();
    let shoulder = sk.index_of(&format!("{side}_shoulder"))?;
    let elbow = sk.index_of(&format!("{side}_elbow"))?;
    let wrist = sk.index_of(&format!("{side}_wrist"))?;
    let j = &model.data().joint_template;
    let upper = rotation_between(j[elbow] - j[shoulder], dir);
    let r_shoulder = swing * upper;
    let forearm_now = r_shoulder * (j[wrist] - j[elbow]);
    let delta = rotation_between(forearm_now, swing * dir);
    pose.rotations[shoulder] = axis_angle(r_shoulder);
    pose.rotations[elbow] = axis_angle(r_shoulder.transpose() * delta * r_shoulder);
    Some(())
}

/// Arms straight, `down` radians below horizontal, in the frontal plane.
fn arms(model: &BodyModel, pose: &mut Pose, down: f64, swing_left: f64) {
    for (side, x) in [("left", 1.0), ("right", -1.0)] {
        let dir = DVec3::new(x * down.cos(), -down.sin(), 0.0);
        let swing = rodrigues(
            DVec3::X
                * if side == "left" {
                    swing_left
                } else {
                    -swing_left
                },
        );
        aim_arm(model, pose, side, dir, swing);
    }
}

/// The named pose for `model`, or `None` for an unknown name (see [`PRESETS`]).
pub fn preset_pose(model: &BodyModel, name: &str) -> Option<Pose> {
    let mut pose = Pose::zero(model.n_joints());
    let sk = model.skeleton();
    let set = |pose: &mut Pose, joint: &str, w: DVec3| {
        if let Some(j) = sk.index_of(joint) {
            pose.rotations[j] = w;
        }
    };
    match name {
        "rest" => {}
        "a-pose" => arms(model, &mut pose, 45f64.to_radians(), 0.0),
        "t-pose" => arms(model, &mut pose, 0.0, 0.0),
        "walk" => {
            // Rotations about +X swing a hanging limb backwards; negative ones forwards.
            arms(model, &mut pose, 80f64.to_radians(), 20f64.to_radians());
            set(&mut pose, "left_hip", DVec3::X * (-25f64).to_radians());
            set(&mut pose, "left_knee", DVec3::X * 10f64.to_radians());
            set(&mut pose, "right_hip", DVec3::X * 15f64.to_radians());
            set(&mut pose, "right_knee", DVec3::X * 35f64.to_radians());
            set(&mut pose, "right_ankle", DVec3::X * 10f64.to_radians());
        }
        "crouch" => {
            // The pelvis leaning forward by 0.45 rad, thighs forward to 21 degrees below
            // horizontal, shins leaning forward, soles level, arms reaching ahead and down.
            set(&mut pose, "pelvis", DVec3::X * 0.45);
            for side in ["left", "right"] {
                set(&mut pose, &format!("{side}_hip"), DVec3::X * -1.65);
                set(&mut pose, &format!("{side}_knee"), DVec3::X * 1.7);
                set(&mut pose, &format!("{side}_ankle"), DVec3::X * -0.5);
            }
            for (side, x) in [("left", 1.0), ("right", -1.0)] {
                // Level in the chest's rest frame: the lean tips it down by 0.45 rad.
                let ahead = DVec3::new(0.15 * x, 0.0, 1.0);
                aim_arm(model, &mut pose, side, ahead, DMat3::IDENTITY);
            }
        }
        _ => return None,
    }
    Some(pose)
}
