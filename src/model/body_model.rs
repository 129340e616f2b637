//! The body model type shared by every model (the embedded default, a user's SMPL file):
//! the data of Eqs. (1) and (2) plus part labels, coupling weights (Eq. 5) and a pose prior (Eq. 6).

use super::error::invalid;
use super::parts::Part;
use super::prior::PosePrior;
use super::skeleton::{JointMask, Skeleton};
use super::skin_weights::SkinWeights;
use super::ModelError;
use glam::DVec3;

/// Plain data of a body model. Conventions: metres, +Y up, right-handed, body facing +Z, the body's
/// left at +X; the rest pose is the model's own (A-pose for the default model, T-pose for SMPL);
/// joint rotations are axis-angle relative to the rest pose, so the zero pose is the rest pose.
#[derive(Clone, Debug)]
pub struct BodyModelData {
    /// Model name, e.g. `bodyfuse-default` or `smpl-npz`.
    pub name: String,
    /// Model version string.
    pub version: String,
    /// Free-text provenance and licence line.
    pub description: String,
    /// Name of the rest pose (`A-pose`, `T-pose`).
    pub rest_pose: String,
    /// Template vertices `T_mu` (N).
    pub template: Vec<DVec3>,
    /// Triangles, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
    /// Shape blend shapes `B_s` of Eq. (2), vertex-major: entry `(3 i + c) K + k` is coordinate `c`
    /// of vertex `i` for a unit of `beta_k`.
    pub shape_dirs: Vec<f32>,
    /// Number of shape components `K`.
    pub n_shape: usize,
    /// Standard deviation of each `beta_k` over the population the basis was learned from.
    pub shape_std: Vec<f64>,
    /// Fraction of shape variance explained by the first `k + 1` components, when known.
    pub shape_variance_explained: Vec<f64>,
    /// Optional pose-corrective blend shapes `B_p` of Eq. (2), vertex-major: entry
    /// `(3 i + c) P + 9 (j - 1) + e` multiplies entry `e` (row-major) of `R_j - I` for joint `j >= 1`.
    pub pose_dirs: Option<Vec<f32>>,
    /// The kinematic tree.
    pub skeleton: Skeleton,
    /// Rest joints of the mean shape, `J(0)`.
    pub joint_template: Vec<DVec3>,
    /// Joint shape directions, joint-major: entry `j K + k` is `dJ_j / dbeta_k`, so
    /// `J(beta) = J(0) + sum_k beta_k dirs[j K + k]`.
    pub joint_shape_dirs: Vec<DVec3>,
    /// Skinning weights `W`.
    pub skin: SkinWeights,
    /// Body part of each vertex.
    pub parts: Vec<Part>,
    /// Per-vertex coupling weights `w` of Eq. (5).
    pub coupling: Vec<f64>,
    /// The pose prior of Eq. (6).
    pub pose_prior: PosePrior,
    /// Free-form build facts (JSON text) carried by the model file, if any.
    pub build_report: Option<String>,
}

/// A validated body model, with the per-vertex joint chains the Jacobians use.
#[derive(Clone, Debug)]
pub struct BodyModel {
    data: BodyModelData,
    /// For vertex `i`, `chain_joints[chain_offsets[i]..chain_offsets[i+1]]` are the joints whose
    /// rotation moves it (ancestors of its influences) and `chain_weights` the summed weight of
    /// the influences below each.
    chain_offsets: Vec<u32>,
    chain_joints: Vec<u8>,
    chain_weights: Vec<f64>,
    chain_masks: Vec<JointMask>,
}

impl BodyModel {
    /// Validates `data` (sizes agree, indices in range, values finite) and prepares the model.
    pub fn new(data: BodyModelData) -> Result<Self, ModelError> {
        validate(&data)?;
        let skeleton = &data.skeleton;
        let mut chain_offsets = vec![0u32];
        let mut chain_joints = Vec::new();
        let mut chain_weights = Vec::new();
        let mut chain_masks = Vec::with_capacity(data.template.len());
        for i in 0..data.template.len() {
            let mut mask: JointMask = 0;
            for (j, _) in data.skin.row(i) {
                mask |= skeleton.ancestors(j);
            }
            chain_masks.push(mask);
            let mut bits = mask;
            while bits != 0 {
                let k = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                let below: f64 = data
                    .skin
                    .row(i)
                    .filter(|&(j, _)| skeleton.ancestors(j) & (1 << k) != 0)
                    .map(|(_, w)| w)
                    .sum();
                chain_joints.push(k as u8);
                chain_weights.push(below);
            }
            chain_offsets.push(chain_joints.len() as u32);
        }
        Ok(Self {
            data,
            chain_offsets,
            chain_joints,
            chain_weights,
            chain_masks,
        })
    }

    /// The model's data.
    pub fn data(&self) -> &BodyModelData {
        &self.data
    }

    /// The model's data, by value.
    pub fn into_data(self) -> BodyModelData {
        self.data
    }

    /// Number of vertices `N`.
    pub fn n_vertices(&self) -> usize {
        self.data.template.len()
    }

    /// Number of joints.
    pub fn n_joints(&self) -> usize {
        self.data.skeleton.len()
    }

    /// Number of shape components `K`.
    pub fn n_shape(&self) -> usize {
        self.data.n_shape
    }

    /// Length of the pose vector (3 per joint; translation not included).
    pub fn n_pose(&self) -> usize {
        3 * self.n_joints()
    }

    /// The kinematic tree.
    pub fn skeleton(&self) -> &Skeleton {
        &self.data.skeleton
    }

    /// Whether the model has pose-corrective blend shapes `B_p`.
    pub fn has_pose_correctives(&self) -> bool {
        self.data.pose_dirs.is_some()
    }

    /// Vertex `i`'s joint chain: joints whose rotation moves it, with the summed skin weight of
    /// its influences at or below each.
    pub(crate) fn chain(&self, i: usize) -> (&[u8], &[f64]) {
        let (a, b) = (
            self.chain_offsets[i] as usize,
            self.chain_offsets[i + 1] as usize,
        );
        (&self.chain_joints[a..b], &self.chain_weights[a..b])
    }

    /// The joints whose rotation moves vertex `i` (the non-zero pose columns of its Jacobian,
    /// without pose correctives).
    pub fn chain_mask(&self, i: usize) -> JointMask {
        self.chain_masks[i]
    }

    /// The shape blend shapes of vertex `i` as a `3 x K` row-major slice.
    pub fn shape_dirs_of(&self, i: usize) -> &[f32] {
        let k = self.data.n_shape;
        &self.data.shape_dirs[3 * i * k..3 * (i + 1) * k]
    }

    /// Replaces the pose prior (the fitting takes whichever the model carries).
    pub fn set_pose_prior(&mut self, prior: PosePrior) -> Result<(), ModelError> {
        if prior.len() != self.n_pose() {
            return Err(invalid!(
                "a pose prior over {} values for a {}-value pose",
                prior.len(),
                self.n_pose()
            ));
        }
        self.data.pose_prior = prior;
        Ok(())
    }
}

fn finite3(v: &[DVec3]) -> bool {
    v.iter().all(|p| p.is_finite())
}

fn validate(d: &BodyModelData) -> Result<(), ModelError> {
    let n = d.template.len();
    let nj = d.skeleton.len();
    let k = d.n_shape;
    if n == 0 || n > u32::MAX as usize {
        return Err(invalid!("{n} template vertices"));
    }
    if !finite3(&d.template) || !finite3(&d.joint_template) || !finite3(&d.joint_shape_dirs) {
        return Err(invalid!("non-finite template or joint values"));
    }
    if let Some(t) = d
        .triangles
        .iter()
        .find(|t| t.iter().any(|&v| v as usize >= n))
    {
        return Err(invalid!("triangle {t:?} indexes past {n} vertices"));
    }
    if d.shape_dirs.len() != 3 * n * k || d.shape_dirs.iter().any(|x| !x.is_finite()) {
        return Err(invalid!(
            "{} finite shape values expected (3 x {n} x {k}), got {}",
            3 * n * k,
            d.shape_dirs.len()
        ));
    }
    if d.shape_std.len() != k || d.shape_std.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
        return Err(invalid!("{k} positive shape standard deviations expected"));
    }
    if !d.shape_variance_explained.is_empty() && d.shape_variance_explained.len() != k {
        return Err(invalid!("shape variance explained must have {k} entries"));
    }
    if let Some(p) = &d.pose_dirs {
        let expected = 3 * n * 9 * (nj - 1);
        if p.len() != expected || p.iter().any(|x| !x.is_finite()) {
            return Err(invalid!(
                "{expected} finite pose-corrective values expected, got {}",
                p.len()
            ));
        }
    }
    if d.joint_template.len() != nj || d.joint_shape_dirs.len() != nj * k {
        return Err(invalid!(
            "joint arrays for {nj} joints and {k} components expected"
        ));
    }
    if d.skin.len() != n {
        return Err(invalid!(
            "skin weights for {} of {n} vertices",
            d.skin.len()
        ));
    }
    if d.parts.len() != n || d.coupling.len() != n {
        return Err(invalid!(
            "part labels and coupling weights must have {n} entries"
        ));
    }
    if d.coupling.iter().any(|w| !(w.is_finite() && *w >= 0.0)) {
        return Err(invalid!("coupling weights must be finite and non-negative"));
    }
    if d.pose_prior.len() != 3 * nj {
        return Err(invalid!(
            "a pose prior over {} values for {nj} joints",
            d.pose_prior.len()
        ));
    }
    Ok(())
}
