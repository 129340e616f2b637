//! Per-vertex body-part labels and the coupling weights of Eq. (5) that follow from them.

use super::skeleton::Skeleton;

/// The body part a template vertex belongs to. Cavities are open interior regions (eye sockets,
/// mouth) that scans never see; fitting should down-weight data terms there.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Part {
    /// Everything not listed below (torso, arms, legs, neck).
    Body = 0,
    /// Head and face (not the cavities).
    Head = 1,
    /// The body's left hand (+X side).
    LeftHand = 2,
    /// The body's right hand.
    RightHand = 3,
    /// The body's left foot.
    LeftFoot = 4,
    /// The body's right foot.
    RightFoot = 5,
    /// The left eye socket.
    LeftEyeCavity = 6,
    /// The right eye socket.
    RightEyeCavity = 7,
    /// The inside of the mouth.
    MouthCavity = 8,
}

impl Part {
    /// Every part, in label order.
    pub const ALL: [Part; 9] = [
        Part::Body,
        Part::Head,
        Part::LeftHand,
        Part::RightHand,
        Part::LeftFoot,
        Part::RightFoot,
        Part::LeftEyeCavity,
        Part::RightEyeCavity,
        Part::MouthCavity,
    ];

    /// The part's name in model files (`body`, `head`, `left_hand`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Part::Body => "body",
            Part::Head => "head",
            Part::LeftHand => "left_hand",
            Part::RightHand => "right_hand",
            Part::LeftFoot => "left_foot",
            Part::RightFoot => "right_foot",
            Part::LeftEyeCavity => "left_eye_cavity",
            Part::RightEyeCavity => "right_eye_cavity",
            Part::MouthCavity => "mouth_cavity",
        }
    }

    /// The part called `name`.
    pub fn from_name(name: &str) -> Option<Part> {
        Part::ALL.into_iter().find(|p| p.name() == name)
    }

    /// Hands.
    pub fn is_hand(self) -> bool {
        matches!(self, Part::LeftHand | Part::RightHand)
    }

    /// Feet.
    pub fn is_foot(self) -> bool {
        matches!(self, Part::LeftFoot | Part::RightFoot)
    }

    /// Eye sockets and the mouth's inside.
    pub fn is_cavity(self) -> bool {
        matches!(
            self,
            Part::LeftEyeCavity | Part::RightEyeCavity | Part::MouthCavity
        )
    }

    /// The head, cavities included.
    pub fn is_head(self) -> bool {
        self == Part::Head || self.is_cavity()
    }

    /// The default coupling weight of Eq. (5)'s `diag(w)`: 3 on hands, feet and cavities
    /// (noisy or unseen in scans), 1 elsewhere. The default model ships the same values.
    pub fn default_coupling(self) -> f64 {
        if self.is_hand() || self.is_foot() || self.is_cavity() {
            3.0
        } else {
            1.0
        }
    }
}

/// The part a joint's dominant skin weight implies, by SMPL-style joint name (`head`, `jaw`,
/// `*eye*`, `left_wrist`/`left_hand*`, `left_ankle`/`left_foot`, and the right side alike).
pub fn part_of_joint(name: &str) -> Part {
    match name {
        "head" | "jaw" => Part::Head,
        n if n.contains("eye") => Part::Head,
        n if n == "left_wrist" || n.starts_with("left_hand") => Part::LeftHand,
        n if n == "right_wrist" || n.starts_with("right_hand") => Part::RightHand,
        "left_ankle" | "left_foot" => Part::LeftFoot,
        "right_ankle" | "right_foot" => Part::RightFoot,
        _ => Part::Body,
    }
}

/// Whether a joint of that SMPL-style name moves a thigh or a shin (`left_hip`, `left_knee` and
/// the right side alike): its vertices are the leg's.
pub fn is_leg_joint(name: &str) -> bool {
    matches!(name, "left_hip" | "right_hip" | "left_knee" | "right_knee")
}

/// Whether a joint of that SMPL-style name moves an arm: `left_collar`, `left_shoulder`,
/// `left_elbow`, `left_wrist`, `left_hand*` and the right side alike.
pub fn is_arm_joint(name: &str) -> bool {
    let side = name
        .strip_prefix("left_")
        .or_else(|| name.strip_prefix("right_"));
    side.is_some_and(|j| {
        matches!(j, "collar" | "shoulder" | "elbow" | "wrist") || j.starts_with("hand")
    })
}

/// Part labels from each vertex's dominant joint (used for models that carry no labels, such as
/// SMPL files; finds no cavities). `dominant[i]` is vertex `i`'s joint with the largest weight.
pub fn parts_from_dominant_joints(skeleton: &Skeleton, dominant: &[usize]) -> Vec<Part> {
    label_by_dominant_joint(skeleton, dominant, part_of_joint)
}

/// A per-vertex label from each vertex's dominant joint: `label` of the joint's name, looked up
/// once per joint. `dominant[i]` is vertex `i`'s joint with the largest weight.
pub fn label_by_dominant_joint<T: Copy>(
    skeleton: &Skeleton,
    dominant: &[usize],
    label: impl Fn(&str) -> T,
) -> Vec<T> {
    let table: Vec<T> = skeleton.names().iter().map(|n| label(n)).collect();
    dominant.iter().map(|&j| table[j]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arm_joints_are_the_collars_down_to_the_hands() {
        for arm in [
            "left_collar",
            "right_shoulder",
            "left_elbow",
            "right_wrist",
            "left_hand",
            "right_hand_index1",
        ] {
            assert!(is_arm_joint(arm), "{arm}");
        }
        for other in [
            "spine3",
            "neck",
            "head",
            "left_hip",
            "right_knee",
            "collar",
            "hand",
        ] {
            assert!(!is_arm_joint(other), "{other}");
        }
    }
}
