//! Linear blend skinning, Eq. (1): `M(beta, theta) = W(T(beta, theta), J(beta), theta, W)` with
//! `T = template + B_p(theta)` (Eq. 2), for the model's shape space or a free-form template.

use super::kinematics::{forward_kinematics, Kinematics, Pose};
use super::pose_correctives::{add_pose_correctives, pose_features};
use super::shape::{joints, shaped_vertices_into};
use super::BodyModel;
use glam::{DMat3, DVec3};

/// Which rest-pose vertices are posed.
#[derive(Clone, Copy, Debug)]
pub enum Template<'a> {
    /// The model's shape space `M(beta, 0) = T_mu + B_s beta`: vertices depend on `beta`.
    Model,
    /// A free-form template (`T_Est`, `T_Fu`) with the model's topology; joints still come
    /// from `J(beta)`, vertices do not depend on `beta`.
    FreeForm(&'a [DVec3]),
}

/// A posed body with everything its Jacobians need (see [`super::jacobian`]).
#[derive(Clone, Debug, Default)]
pub struct PosedBody {
    /// Posed vertices `v_i` (translation included).
    pub vertices: Vec<DVec3>,
    /// The rest-pose vertices that were skinned: the template plus `B_p(theta)`.
    pub rest_vertices: Vec<DVec3>,
    /// Rest joints `J(beta)`.
    pub rest_joints: Vec<DVec3>,
    /// Joint rotations and posed positions.
    pub kinematics: Kinematics,
    /// Per-vertex blended rotation `M_i = sum_j w_ij G_j`, which is also `dv_i / dT_i`.
    pub blended_rotations: Vec<DMat3>,
    /// Per-vertex blended offset `b_i = sum_j w_ij (p_j - G_j J_j)`, so `v_i = M_i T_i + b_i`.
    pub blended_offsets: Vec<DVec3>,
    /// The shape vector used.
    pub beta: Vec<f64>,
    /// The pose used.
    pub pose: Pose,
    /// Whether the template was `M(beta, 0)` (so vertices depend on `beta` through `B_s`).
    pub template_is_model: bool,
    /// `vec(R_j - I)` for joints `1..J` (pose-corrective features; empty without correctives).
    pub pose_features: Vec<f64>,
    /// Per joint `m`, the `3 x K` row-major block `(G_parent(m) - G_m) dJ_m/dbeta`, the change of
    /// a vertex fully below `m` per unit `beta` through the joints.
    pub(crate) joint_shape_terms: Vec<f64>,
}

impl PosedBody {
    /// Poses `template` with shape `beta` (for the joints, and the vertices when
    /// `Template::Model`) and `pose`.
    pub fn new(model: &BodyModel, template: Template, beta: &[f64], pose: &Pose) -> Self {
        let mut out = Self::default();
        out.update(model, template, beta, pose);
        out
    }

    /// Recomputes in place, reusing the buffers.
    ///
    /// Panics if `beta` is longer than the model's shape space, the pose has the wrong number of
    /// joints, or a free-form template has the wrong number of vertices.
    pub fn update(&mut self, model: &BodyModel, template: Template, beta: &[f64], pose: &Pose) {
        let n = model.n_vertices();
        let k = model.n_shape();
        self.beta.clear();
        self.beta.extend_from_slice(beta);
        self.beta.resize(k, 0.0);
        self.pose.clone_from(pose);
        match template {
            Template::Model => {
                shaped_vertices_into(model, beta, &mut self.rest_vertices);
                self.template_is_model = true;
            }
            Template::FreeForm(t) => {
                assert_eq!(t.len(), n, "a free-form template needs {n} vertices");
                self.rest_vertices.clear();
                self.rest_vertices.extend_from_slice(t);
                self.template_is_model = false;
            }
        }
        self.rest_joints = joints(model, beta);
        forward_kinematics(
            model.skeleton(),
            &self.rest_joints,
            pose,
            &mut self.kinematics,
        );
        let kin = &self.kinematics;
        self.pose_features.clear();
        if model.has_pose_correctives() {
            self.pose_features = pose_features(&kin.local_rotations);
            for (i, v) in self.rest_vertices.iter_mut().enumerate() {
                add_pose_correctives(model, &self.pose_features, i, v);
            }
        }
        let offsets: Vec<DVec3> = (0..model.n_joints())
            .map(|j| kin.joints[j] - kin.global_rotations[j] * self.rest_joints[j])
            .collect();
        self.blended_rotations.clear();
        self.blended_offsets.clear();
        self.vertices.clear();
        let skin = &model.data().skin;
        for i in 0..n {
            let (js, ws) = skin.row_slices(i);
            let mut m = DMat3::ZERO;
            let mut b = DVec3::ZERO;
            for (&j, &w) in js.iter().zip(ws) {
                m += kin.global_rotations[j as usize] * w;
                b += offsets[j as usize] * w;
            }
            self.blended_rotations.push(m);
            self.blended_offsets.push(b);
            self.vertices.push(m * self.rest_vertices[i] + b);
        }
        self.joint_shape_terms.clear();
        let d = model.data();
        for j in 0..model.n_joints() {
            let g_parent = match model.skeleton().parent(j) {
                Some(p) => kin.global_rotations[p],
                None => DMat3::IDENTITY,
            };
            let diff = g_parent - kin.global_rotations[j];
            for c in 0..3 {
                for kk in 0..k {
                    let dj = d.joint_shape_dirs[j * k + kk];
                    self.joint_shape_terms.push((diff * dj)[c]);
                }
            }
        }
    }

    /// Posed joint positions (translation included).
    pub fn joints(&self) -> &[DVec3] {
        &self.kinematics.joints
    }

    /// World rotation of each joint's frame.
    pub fn global_rotations(&self) -> &[DMat3] {
        &self.kinematics.global_rotations
    }
}

/// Posed vertices of `M(beta, theta)`, Eq. (1).
pub fn posed_vertices(model: &BodyModel, beta: &[f64], pose: &Pose) -> Vec<DVec3> {
    PosedBody::new(model, Template::Model, beta, pose).vertices
}
