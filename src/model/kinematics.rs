//! Forward kinematics down the tree: local and global joint rotations and posed joint positions
//! (the rigid part of the skinning function W of Eq. (1)).

use super::rotation::{left_jacobian, rodrigues_with_derivatives};
use super::skeleton::Skeleton;
use glam::{DMat3, DVec3};

/// A pose: axis-angle rotation of each joint relative to the rest pose (parent frame), and a
/// global translation; the paper's 75-value pose vector for 24 joints.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Pose {
    /// One axis-angle vector per joint (radians); joint 0 is the global orientation.
    pub rotations: Vec<DVec3>,
    /// Global translation, added to every posed vertex and joint (metres).
    pub translation: DVec3,
}

impl Pose {
    /// The rest pose of a model with `n_joints` joints.
    pub fn zero(n_joints: usize) -> Self {
        Self {
            rotations: vec![DVec3::ZERO; n_joints],
            translation: DVec3::ZERO,
        }
    }

    /// A pose from a flat `3 J` axis-angle vector (`theta`) and a translation.
    pub fn from_flat(theta: &[f64], translation: DVec3) -> Self {
        assert!(
            theta.len() % 3 == 0,
            "pose vector length must be a multiple of 3"
        );
        Self {
            rotations: theta
                .chunks_exact(3)
                .map(|c| DVec3::new(c[0], c[1], c[2]))
                .collect(),
            translation,
        }
    }

    /// The flat `3 J` axis-angle vector.
    pub fn to_flat(&self) -> Vec<f64> {
        self.rotations.iter().flat_map(|r| r.to_array()).collect()
    }
}

/// Rotations and positions of every joint for one pose.
#[derive(Clone, Debug, Default)]
pub struct Kinematics {
    /// `R_j = exp(theta_j)`, relative to the parent.
    pub local_rotations: Vec<DMat3>,
    /// `dR_j / dtheta_{j,a}` for `a = 0..3`.
    pub local_derivatives: Vec<[DMat3; 3]>,
    /// `G_j = G_parent R_j`: world rotation of joint `j`'s frame.
    pub global_rotations: Vec<DMat3>,
    /// Posed joint positions (translation included).
    pub joints: Vec<DVec3>,
    /// `Omega_j = G_parent J_l(theta_j)`: the world angular velocity of joint `j`'s subtree per
    /// unit change of `theta_j` (column `a` for `theta_{j,a}`).
    pub angular: Vec<DMat3>,
}

/// Poses the tree: `G_j = G_p R_j`, `p_j = p_p + G_p (J_j - J_p)`, `p_root = J_root + translation`.
pub fn forward_kinematics(
    skeleton: &Skeleton,
    rest_joints: &[DVec3],
    pose: &Pose,
    out: &mut Kinematics,
) {
    let n = skeleton.len();
    assert_eq!(rest_joints.len(), n, "rest joints for every joint");
    assert_eq!(pose.rotations.len(), n, "one rotation per joint");
    out.local_rotations.clear();
    out.local_derivatives.clear();
    out.global_rotations.clear();
    out.joints.clear();
    out.angular.clear();
    for j in 0..n {
        let w = pose.rotations[j];
        let (r, dr) = rodrigues_with_derivatives(w);
        let (g_parent, position) = match skeleton.parent(j) {
            None => (DMat3::IDENTITY, rest_joints[j] + pose.translation),
            Some(p) => (
                out.global_rotations[p],
                out.joints[p] + out.global_rotations[p] * (rest_joints[j] - rest_joints[p]),
            ),
        };
        out.local_rotations.push(r);
        out.local_derivatives.push(dr);
        out.global_rotations.push(g_parent * r);
        out.joints.push(position);
        out.angular.push(g_parent * left_jacobian(w));
    }
}
