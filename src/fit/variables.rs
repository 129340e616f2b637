//! The unknowns of section 4.1 (T_Est, beta, theta, translation), which of them are free, and
//! where each free one sits in the normal equations.
//!
//! Masks let one solver serve every use in the paper: model-only fits (beta, theta,
//! translation), the full single-frame fit, the fusion fit (Eq. 7: T_Est and beta, theta = 0 and
//! translation fixed) and tracking (Eq. 8: T_Est, theta, translation; beta fixed).

use super::error::FitError;
use crate::model::shape::shaped_vertices;
use crate::model::{BodyModel, JointMask, ParamLayout, Pose, Template};
use glam::DVec3;

/// The current values of all unknowns.
#[derive(Clone, Debug, PartialEq)]
pub struct FitState {
    /// The free-form template T_Est (model topology, rest pose), or `None` for a model-only
    /// body whose template is `M(beta, 0)`.
    pub template: Option<Vec<DVec3>>,
    /// Shape coefficients beta (the model's K).
    pub beta: Vec<f64>,
    /// theta (one axis-angle per joint) and translation.
    pub pose: Pose,
}

impl FitState {
    /// The mean shape in the rest pose, model-only.
    pub fn rest(model: &BodyModel) -> Self {
        Self {
            template: None,
            beta: vec![0.0; model.n_shape()],
            pose: Pose::zero(model.n_joints()),
        }
    }

    /// The same shape and pose without the free-form template (a model-only body, `M(beta,
    /// theta)`): where a model-only fit starts from a detailed one.
    pub fn model_only(&self) -> Self {
        Self {
            template: None,
            beta: self.beta.clone(),
            pose: self.pose.clone(),
        }
    }

    /// The same body with a free-form template `T_Est = M(beta, 0)` (the start of the full fit).
    pub fn with_free_form(&self, model: &BodyModel) -> Self {
        let mut out = self.clone();
        out.template = Some(self.rest_template(model));
        out
    }

    /// How the body model should pose this state.
    pub fn template_ref(&self) -> Template<'_> {
        match &self.template {
            Some(t) => Template::FreeForm(t),
            None => Template::Model,
        }
    }

    /// The rest-pose template: T_Est, or `M(beta, 0)` for a model-only state.
    pub fn rest_template(&self, model: &BodyModel) -> Vec<DVec3> {
        match &self.template {
            Some(t) => t.clone(),
            None => shaped_vertices(model, &self.beta),
        }
    }

    /// Checks lengths and finiteness against `model`.
    pub fn check(&self, model: &BodyModel) -> Result<(), FitError> {
        if self.beta.len() != model.n_shape() || self.pose.rotations.len() != model.n_joints() {
            return Err(FitError::Invalid(format!(
                "state with {} shape and {} joint values for a model with {} and {}",
                self.beta.len(),
                self.pose.rotations.len(),
                model.n_shape(),
                model.n_joints()
            )));
        }
        if let Some(t) = &self.template {
            if t.len() != model.n_vertices() {
                return Err(FitError::Invalid(format!(
                    "a template of {} vertices for a {}-vertex model",
                    t.len(),
                    model.n_vertices()
                )));
            }
        }
        let finite = self.beta.iter().all(|b| b.is_finite())
            && self.pose.rotations.iter().all(|r| r.is_finite())
            && self.pose.translation.is_finite()
            && self
                .template
                .as_ref()
                .is_none_or(|t| t.iter().all(|p| p.is_finite()));
        if finite {
            Ok(())
        } else {
            Err(FitError::Diverged)
        }
    }
}

/// Which unknowns the solver may change.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct FreeVariables {
    /// The free-form template T_Est (all 3N coordinates).
    pub template: bool,
    /// beta.
    pub shape: bool,
    /// The joints whose rotation is free (bit j = joint j; bit 0 is the global orientation).
    pub pose: JointMask,
    /// The global translation.
    pub translation: bool,
}

impl FreeVariables {
    /// Every joint of `model`.
    pub fn all_joints(model: &BodyModel) -> JointMask {
        JointMask::MAX >> (64 - model.n_joints())
    }

    /// Model-only fit: beta, theta, translation.
    pub fn model_only(model: &BodyModel) -> Self {
        Self {
            template: false,
            shape: true,
            pose: Self::all_joints(model),
            translation: true,
        }
    }

    /// Pose-only fit: theta and translation, beta held.
    pub fn pose_only(model: &BodyModel) -> Self {
        Self {
            shape: false,
            ..Self::model_only(model)
        }
    }

    /// The full single-frame fit of section 4.1: T_Est, beta, theta, translation.
    pub fn full(model: &BodyModel) -> Self {
        Self {
            template: true,
            ..Self::model_only(model)
        }
    }

    /// The fusion fit of Eq. 7: T_Est and beta (theta fixed at 0, translation fixed).
    pub fn fusion() -> Self {
        Self::template_and_shape()
    }

    /// T_Est and beta at a fixed pose (the fusion fit, and the single-frame free-form stage
    /// after the model-only stage has settled the pose).
    pub fn template_and_shape() -> Self {
        Self {
            template: true,
            shape: true,
            pose: 0,
            translation: false,
        }
    }

    /// Tracking, Eq. 8: T_Est, theta, translation (beta fixed; couple to T_Fu).
    pub fn tracking(model: &BodyModel) -> Self {
        Self {
            template: true,
            ..Self::pose_only(model)
        }
    }

    /// Whether nothing is free.
    pub fn is_empty(&self) -> bool {
        !self.template && !self.shape && self.pose == 0 && !self.translation
    }

    /// Whether some global (non-template) parameter is free.
    pub fn any_global(&self) -> bool {
        self.shape || self.pose != 0 || self.translation
    }
}

/// Where the free unknowns sit in the normal equations: the template first (3 per vertex,
/// vertex-major), then the free global parameters in [`ParamLayout`] order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownLayout {
    /// The model's global column layout.
    pub params: ParamLayout,
    /// Number of template unknowns (3N or 0).
    pub n_template: usize,
    /// For each global column of [`ParamLayout`], its unknown index (counted from the start of
    /// the global block) or `None` when fixed.
    pub global_index: Vec<Option<usize>>,
    /// The [`ParamLayout`] column of each free global unknown.
    pub global_column: Vec<usize>,
}

impl UnknownLayout {
    /// The layout of `free` for `model`.
    pub fn new(model: &BodyModel, free: &FreeVariables) -> Self {
        let params = ParamLayout::of(model);
        let mut global_index = vec![None; params.len()];
        let mut global_column = Vec::new();
        for (col, slot) in global_index.iter_mut().enumerate() {
            let is_free = if col < 3 * params.n_joints {
                free.pose & (1 << (col / 3)) != 0
            } else if col < 3 * params.n_joints + params.n_shape {
                free.shape
            } else {
                free.translation
            };
            if is_free {
                *slot = Some(global_column.len());
                global_column.push(col);
            }
        }
        Self {
            params,
            n_template: if free.template {
                3 * model.n_vertices()
            } else {
                0
            },
            global_index,
            global_column,
        }
    }

    /// Number of free global unknowns.
    pub fn n_global(&self) -> usize {
        self.global_column.len()
    }

    /// Total number of unknowns.
    pub fn len(&self) -> usize {
        self.n_template + self.n_global()
    }

    /// Whether there is nothing to solve for.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Applies a step `delta` (one value per unknown) to `state`.
    pub fn apply(&self, state: &mut FitState, delta: &[f64], scale: f64) {
        if self.n_template > 0 {
            if let Some(t) = state.template.as_mut() {
                for (i, p) in t.iter_mut().enumerate() {
                    *p += DVec3::from_slice(&delta[3 * i..3 * i + 3]) * scale;
                }
            }
        }
        let nj = self.params.n_joints;
        let k = self.params.n_shape;
        for (u, &col) in self.global_column.iter().enumerate() {
            let d = delta[self.n_template + u] * scale;
            if col < 3 * nj {
                state.pose.rotations[col / 3][col % 3] += d;
            } else if col < 3 * nj + k {
                state.beta[col - 3 * nj] += d;
            } else {
                state.pose.translation[col - 3 * nj - k] += d;
            }
        }
    }
}
