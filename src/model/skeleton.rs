//! The kinematic tree: joint names and parents (SMPL's n = 24 ball joints, section 3), with the
//! ancestor sets that tell which joints move which vertices.

use super::error::invalid;
use super::ModelError;

/// Most joints a model may have (ancestor sets are 64-bit masks).
pub const MAX_JOINTS: usize = 64;

/// A set of joints as a bit mask (bit `j` = joint `j`).
pub type JointMask = u64;

/// A kinematic tree whose joints are ordered parents first (joint 0 is the root).
#[derive(Clone, Debug, PartialEq)]
pub struct Skeleton {
    names: Vec<String>,
    parents: Vec<Option<usize>>,
    /// `ancestors[j]`: joint `j` and all its ancestors.
    ancestors: Vec<JointMask>,
}

impl Skeleton {
    /// Builds a tree from names and parents; parents must precede their children and only the
    /// first joint may be a root.
    pub fn new(names: Vec<String>, parents: Vec<Option<usize>>) -> Result<Self, ModelError> {
        let n = parents.len();
        if n == 0 || n > MAX_JOINTS {
            return Err(invalid!("{n} joints (1 to {MAX_JOINTS} supported)"));
        }
        if names.len() != n {
            return Err(invalid!("{} joint names for {n} joints", names.len()));
        }
        let mut ancestors = Vec::with_capacity(n);
        for (j, p) in parents.iter().enumerate() {
            match (j, p) {
                (0, None) => ancestors.push(1),
                (0, Some(_)) => return Err(invalid!("the first joint must be the root")),
                (_, Some(p)) if *p < j => ancestors.push(ancestors[*p] | (1 << j)),
                (_, p) => {
                    return Err(invalid!(
                        "joint {j} ({}) has parent {p:?}: parents must precede children",
                        names[j]
                    ))
                }
            }
        }
        Ok(Self {
            names,
            parents,
            ancestors,
        })
    }

    /// SMPL's 24 joint names, in SMPL's order.
    pub const SMPL_NAMES: [&'static str; 24] = [
        "pelvis",
        "left_hip",
        "right_hip",
        "spine1",
        "left_knee",
        "right_knee",
        "spine2",
        "left_ankle",
        "right_ankle",
        "spine3",
        "left_foot",
        "right_foot",
        "neck",
        "left_collar",
        "right_collar",
        "head",
        "left_shoulder",
        "right_shoulder",
        "left_elbow",
        "right_elbow",
        "left_wrist",
        "right_wrist",
        "left_hand",
        "right_hand",
    ];

    /// SMPL's parent table (the default model uses the same tree).
    pub const SMPL_PARENTS: [i32; 24] = [
        -1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19, 20, 21,
    ];

    /// Number of joints.
    pub fn len(&self) -> usize {
        self.parents.len()
    }

    /// Always false: a skeleton has at least its root.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Joint names, in joint order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The parent of each joint (`None` for the root).
    pub fn parents(&self) -> &[Option<usize>] {
        &self.parents
    }

    /// The parent of joint `j`.
    pub fn parent(&self, j: usize) -> Option<usize> {
        self.parents[j]
    }

    /// Joint `j` and its ancestors, as a mask.
    pub fn ancestors(&self, j: usize) -> JointMask {
        self.ancestors[j]
    }

    /// The index of the joint called `name`.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// The children of joint `j`, in joint order.
    pub fn children(&self, j: usize) -> impl Iterator<Item = usize> + '_ {
        (0..self.len()).filter(move |&c| self.parents[c] == Some(j))
    }

    /// The joint that mirrors `j` left/right, by name (`left_*` <-> `right_*`); itself otherwise.
    pub fn mirror(&self, j: usize) -> usize {
        let name = &self.names[j];
        let other = if let Some(rest) = name.strip_prefix("left_") {
            format!("right_{rest}")
        } else if let Some(rest) = name.strip_prefix("right_") {
            format!("left_{rest}")
        } else {
            return j;
        };
        self.index_of(&other).unwrap_or(j)
    }
}

/// Converts a parent table with `-1` (or any negative value) for the root.
pub fn parents_from_i64(table: &[i64]) -> Vec<Option<usize>> {
    table.iter().map(|&p| usize::try_from(p).ok()).collect()
}
