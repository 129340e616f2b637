//! Analytic Jacobians of posed vertices (Eq. 1) for Gauss-Newton fitting.
//!
//! Parameters are split into per-vertex template blocks and global parameters. For vertex `i`:
//! - `dv_i / dT_i = M_i = sum_j w_ij G_j` (3 x 3, block diagonal over vertices; also for `T_Est`);
//! - `dv_i / dtheta_k = -[y_ik - W_ik p_k]x Omega_k`, non-zero only for the joints `k` on the
//!   chains of the joints influencing `i` (plus every joint when the model has pose correctives),
//!   where `W_ik` is the weight of `i`'s influences at or below `k`, `y_ik` their share of the
//!   posed vertex and `Omega_k` the angular velocity per unit `theta_k`;
//! - `dv_i / dbeta = sum_k W_ik (G_parent(k) - G_k) dJ_k/dbeta` (through `J(beta)`)
//!   `+ M_i B_s,i` (through the template, when it is `M(beta, 0)`);
//! - `dv_i / dtranslation = I`.
//!
//! The global columns are laid out by [`ParamLayout`]; the writers take a caller-owned buffer of
//! one `DVec3` per column and never allocate, so a fitting loop can evaluate them for ~150k
//! barycentric points per iteration.

use super::pose_correctives::pose_corrective_derivative;
use super::skeleton::JointMask;
use super::skin_weights::MAX_INFLUENCES;
use super::skinning::PosedBody;
use super::BodyModel;
use glam::{DMat3, DVec3};

/// Column layout of the global parameters: pose `theta` (3 per joint), shape `beta` (K), then
/// translation (3).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ParamLayout {
    /// Number of joints `J`.
    pub n_joints: usize,
    /// Number of shape components `K`.
    pub n_shape: usize,
}

impl ParamLayout {
    /// The layout of `model`'s parameters.
    pub fn of(model: &BodyModel) -> Self {
        Self {
            n_joints: model.n_joints(),
            n_shape: model.n_shape(),
        }
    }

    /// Column of `theta_{j,a}`.
    pub fn pose(&self, joint: usize, axis: usize) -> usize {
        3 * joint + axis
    }

    /// Column of `beta_k`.
    pub fn shape(&self, k: usize) -> usize {
        3 * self.n_joints + k
    }

    /// Column of translation axis `a`.
    pub fn translation(&self, axis: usize) -> usize {
        3 * self.n_joints + self.n_shape + axis
    }

    /// Number of global columns, `3 J + K + 3`.
    pub fn len(&self) -> usize {
        3 * self.n_joints + self.n_shape + 3
    }

    /// Never true: there is always a root and a translation.
    pub fn is_empty(&self) -> bool {
        false
    }
}

/// Jacobians of a [`PosedBody`]: borrow it with its model and ask per vertex or per point.
#[derive(Clone, Copy)]
pub struct BodyJacobian<'a> {
    model: &'a BodyModel,
    posed: &'a PosedBody,
}

impl<'a> BodyJacobian<'a> {
    /// Jacobians of `posed`, which must have been computed with `model`.
    pub fn new(model: &'a BodyModel, posed: &'a PosedBody) -> Self {
        assert_eq!(
            posed.vertices.len(),
            model.n_vertices(),
            "posed with another model"
        );
        Self { model, posed }
    }

    /// The global column layout.
    pub fn layout(&self) -> ParamLayout {
        ParamLayout::of(self.model)
    }

    /// `dv_i / dT_i = M_i`, the blended rotation (the template block of vertex `i`).
    pub fn template_block(&self, i: usize) -> DMat3 {
        self.posed.blended_rotations[i]
    }

    /// Adds `scale * dv_i / d(global)` to `out` (one `DVec3` per column of [`ParamLayout`]) and
    /// returns the joints whose pose columns it touched; shape and translation columns are
    /// always touched. `out` must have [`ParamLayout::len`] entries.
    pub fn add_vertex(&self, i: usize, scale: f64, out: &mut [DVec3]) -> JointMask {
        let model = self.model;
        let posed = self.posed;
        let kin = &posed.kinematics;
        let layout = self.layout();
        assert_eq!(out.len(), layout.len(), "one column per global parameter");
        let k_shape = layout.n_shape;
        let t = posed.rest_vertices[i];

        // Each influence's weighted share of the posed vertex: w_ij (G_j (T_i - J_j) + p_j).
        let (js, ws) = model.data().skin.row_slices(i);
        let mut share = [DVec3::ZERO; MAX_INFLUENCES];
        for (n, (&j, &w)) in js.iter().zip(ws).enumerate() {
            let j = j as usize;
            share[n] = w * (kin.global_rotations[j] * (t - posed.rest_joints[j]) + kin.joints[j]);
        }
        let skeleton = model.skeleton();
        let (chain, below) = model.chain(i);
        let (pose_cols, rest) = out.split_at_mut(3 * layout.n_joints);
        let (shape_cols, trans_cols) = rest.split_at_mut(k_shape);
        for (&k, &w_below) in chain.iter().zip(below) {
            let k = k as usize;
            let bit = 1u64 << k;
            let mut y = DVec3::ZERO;
            for (n, &j) in js.iter().enumerate() {
                if skeleton.ancestors(j as usize) & bit != 0 {
                    y += share[n];
                }
            }
            let arm = (y - w_below * kin.joints[k]) * scale;
            let omega = kin.angular[k];
            for a in 0..3 {
                pose_cols[3 * k + a] += omega.col(a).cross(arm);
            }
            let q = &posed.joint_shape_terms[3 * k * k_shape..3 * (k + 1) * k_shape];
            let f = scale * w_below;
            for (kk, col) in shape_cols.iter_mut().enumerate() {
                *col += DVec3::new(q[kk], q[k_shape + kk], q[2 * k_shape + kk]) * f;
            }
        }
        let m = posed.blended_rotations[i] * scale;
        if posed.template_is_model {
            let dirs = model.shape_dirs_of(i);
            for (kk, col) in shape_cols.iter_mut().enumerate() {
                let b = DVec3::new(
                    dirs[kk] as f64,
                    dirs[k_shape + kk] as f64,
                    dirs[2 * k_shape + kk] as f64,
                );
                *col += m * b;
            }
        }
        for (a, col) in trans_cols.iter_mut().enumerate() {
            col[a] += scale;
        }
        let mut mask = model.chain_mask(i);
        if model.has_pose_correctives() {
            for j in 1..layout.n_joints {
                for a in 0..3 {
                    let d = pose_corrective_derivative(model, i, j, &kin.local_derivatives[j][a]);
                    pose_cols[3 * j + a] += m * d;
                }
            }
            mask = JointMask::MAX >> (64 - layout.n_joints);
        }
        mask
    }

    /// Zeroes `out`, then writes `dv_i / d(global)` (see [`Self::add_vertex`]).
    pub fn write_vertex(&self, i: usize, out: &mut [DVec3]) -> JointMask {
        out.fill(DVec3::ZERO);
        self.add_vertex(i, 1.0, out)
    }

    /// Adds the Jacobian of the surface point `sum_c bary[c] v_{tri[c]}` (a closest point on a
    /// triangle) to `out`, returning the touched pose joints. Its template blocks are
    /// `bary[c] * template_block(tri[c])`.
    pub fn add_point(&self, tri: [u32; 3], bary: DVec3, out: &mut [DVec3]) -> JointMask {
        let mut mask = 0;
        for c in 0..3 {
            if bary[c] != 0.0 {
                mask |= self.add_vertex(tri[c] as usize, bary[c], out);
            }
        }
        mask
    }
}
