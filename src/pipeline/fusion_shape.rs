//! The fusion shape (Eq. 7): `T_Fu = argmin_{T_Est, beta} E(T_Est, M(beta, 0), 0; S_Fu)`, the
//! single-frame objective on the fusion scan with theta = 0 (and no translation: the unposed
//! alignments live in the canonical frame). Cloth points must stay outside the body (E_outside)
//! and pull it loosely (E_fit); skin points hold it (E_skin, weighted by g of Fig. 3).
//!
//! Every fusion point weighs as much as the surface its vertex stands for
//! ([`FusionScan::vertex_weight`]), so the sums approximate integrals over the body as a scan's
//! do, and lambda_fit is [`super::FusionOptions::fit_weight_for`] (1 with skin points, the
//! per-frame stages' 3 all cloth). Skin points whose
//! unposed positions disagree over the frames weigh less ([`skin_consistency_weight`], not in
//! the paper). Where skin points hold part of the body, a weak shape prior `|beta|^2`
//! ([`super::FusionOptions::shape_prior`], not in the paper) chooses among the bodies that loose
//! cloth leaves equally possible.
//!
//! Where the scans show skin but the legs are all cloth, beta stays the per-frame fits' typical
//! shape and Eq. 7 fits T_Fu alone ([`super::FusionBeta`], not in the paper).
//!
//! Steps: beta alone from the alignments' mean shape (a clothed body, so E_outside pushes the
//! surface in from outside where E_fit alone would barely pull a body that started too thin),
//! then T_Est and beta on a subsample, then on every fusion point.

use super::free_form::FreeFormSteps;
use super::fusion_scan::FusionScan;
use super::options::PipelineOptions;
use super::progress::FitRelay;
use crate::fit::agreement::ScanAgreement;
use crate::fit::prior_term::SHAPE_BOUND;
use crate::fit::skin_weight::set_skin_weights_from_alignment;
use crate::fit::{
    minimize, Energies, FitError, FitScan, FitStage, FitState, FreeVariables, Objective,
    PointLabel, Problem, Workspace,
};
use crate::geometry::{SurfaceIndex, TriMesh};
use crate::model::parts::{is_leg_joint, label_by_dominant_joint};
use crate::model::{BodyModel, Pose, PosedBody};
use glam::DVec3;

/// The result of Eq. 7.
#[derive(Clone, Debug, PartialEq)]
pub struct FusionShape {
    /// `T_Fu`: the personalised template in the canonical pose (internal frame, model topology).
    pub template: Vec<DVec3>,
    /// Its shape-space part beta (the joints are `J(beta)`).
    pub beta: Vec<f64>,
    /// Final energies per term on every fusion point.
    pub energies: Energies,
    /// Fraction of the fusion scan's cloth points inside `T_Fu`.
    pub inside_fraction: f64,
    /// Solver iterations over all steps.
    pub iterations: usize,
    /// Fusion points used in the last step.
    pub points: usize,
    /// The weight of the shape prior `|beta|^2` it ran with.
    pub shape_prior: f64,
    /// Whether beta was held at the per-frame fits' typical shape ([`super::FusionBeta`]).
    pub beta_held: bool,
    /// The skin fraction of the fusion scan's leg surface ([`leg_skin_fraction`]).
    pub leg_skin_fraction: f64,
    /// How well `T_Fu` explains the fusion scan ([`fusion_agreement`]).
    pub agreement: ScanAgreement,
}

/// About how many fusion points [`fusion_agreement`] measures.
pub const AGREEMENT_POINTS: usize = 20_000;

/// How well the body `vertices` (model topology, canonical pose) explains the fusion points of
/// `scan`: [`ScanAgreement`] on about [`AGREEMENT_POINTS`] of them, spatially even
/// ([`FitScan::subsample`]), coverage within `near` metres; `surface` is queried when it holds
/// exactly this body. What [`FusionShape::agreement`] records and
/// [`super::FusionOptions::acceptance`] judges.
pub fn fusion_agreement(
    model: &BodyModel,
    scan: &FitScan,
    vertices: &[DVec3],
    surface: Option<&SurfaceIndex>,
    near: f64,
) -> Result<ScanAgreement, FitError> {
    let triangles = &model.data().triangles;
    ScanAgreement::measure_subsample(
        surface,
        vertices,
        triangles,
        scan,
        AGREEMENT_POINTS,
        near,
        &[],
    )
}

/// The weight of Eq. 7's shape prior when the fusion scan has skin points
/// ([`super::FusionOptions::shape_prior`]).
pub const SHAPE_PRIOR_WITH_SKIN: f64 = 1e-4;

/// The weight of Eq. 7's shape prior when [`super::FusionOptions::shape_prior`] is `None`:
/// [`SHAPE_PRIOR_WITH_SKIN`] where the fusion scan has skin points and the start (the
/// model-only poses' mean shape; in a refinement round the previous fusion shape's) lies
/// within [`SHAPE_BOUND`] standard deviations of the mean on every component, else 0. All
/// cloth, the prior lost; a start beyond the bound describes no body of the shape space
/// (all-skin alignments that fill a skirt reach 18-114 sd), and a pull toward the mean from
/// there made the skirt's fusion shape worse.
pub fn default_shape_prior(skin: bool, start_beta: &[f64]) -> f64 {
    let plausible = start_beta.iter().all(|b| b.abs() <= SHAPE_BOUND);
    if skin && plausible {
        SHAPE_PRIOR_WITH_SKIN
    } else {
        0.0
    }
}

/// The factor on a skin point's weight in Eq. 7 (not in the paper): `s^2 / (s^2 + var)`, where
/// `var` (m^2) is the variance of its vertex's unposed position over the frames and `s`
/// ([`super::FusionOptions::skin_consistency`], metres) the scale; 1 when `s` is 0 (off).
/// Consistent skin keeps its weight; skin the frames' poses unpose apart counts less.
pub fn skin_consistency_weight(variance: f64, scale: f64) -> f64 {
    if scale > 0.0 {
        scale * scale / (scale * scale + variance.max(0.0))
    } else {
        1.0
    }
}

/// Each fusion point's weight in Eq. 7: its vertex's area weight
/// ([`FusionScan::point_weights`]), times [`skin_consistency_weight`] of its vertex's variance
/// for skin points (`skin_consistency`: the scale s in metres, 0 off).
pub fn point_weights(fusion: &FusionScan, skin_consistency: f64) -> Vec<f64> {
    fusion
        .point_weights()
        .zip(fusion.point_variance())
        .zip(&fusion.labels)
        .map(|((w, var), &label)| match label {
            PointLabel::Skin => w * skin_consistency_weight(var, skin_consistency),
            PointLabel::Cloth => w,
        })
        .collect()
}

/// Which model vertices are the legs' (thighs and shins: dominant joint a hip or a knee).
pub fn leg_vertices(model: &BodyModel) -> Vec<bool> {
    label_by_dominant_joint(
        model.skeleton(),
        &model.data().skin.dominant_joints(),
        is_leg_joint,
    )
}

/// The fraction of the fusion scan's leg surface that is skin: the area weights
/// ([`FusionScan::point_weights`]) of its skin points on `legs` vertices over those of all its
/// points there (0 with none there).
pub fn leg_skin_fraction(fusion: &FusionScan, legs: &[bool]) -> f64 {
    let (mut skin, mut all) = (0.0, 0.0);
    for ((w, &v), &label) in fusion
        .point_weights()
        .zip(&fusion.point_vertex)
        .zip(&fusion.labels)
    {
        if legs.get(v as usize).copied().unwrap_or(false) {
            all += w;
            if label == PointLabel::Skin {
                skin += w;
            }
        }
    }
    if all > 0.0 {
        skin / all
    } else {
        0.0
    }
}

/// The step names reported to progress.
pub const FUSION_SHAPE_ONLY: FitStage = FitStage::Custom("fusion shape-only");
/// The free-form steps' name.
pub const FUSION_FREE_FORM: FitStage = FitStage::Custom("fusion free-form");

/// Solves Eq. 7 on `fusion`, starting from `start_beta` (the alignments' mean shape), or with
/// beta held at `poses_shape` (the per-frame fits' typical shape) where
/// [`super::FusionOptions::beta`] says so.
pub fn fit_fusion_shape(
    model: &BodyModel,
    fusion: &FusionScan,
    start_beta: &[f64],
    poses_shape: &[f64],
    options: &PipelineOptions,
    relay: &mut FitRelay,
) -> Result<FusionShape, FitError> {
    let o = &options.fusion;
    let mut scan = FitScan::new(&fusion.points, Some(&fusion.labels))?
        .with_point_weights(&point_weights(fusion, o.skin_consistency))?;
    let has_skin = scan.skin_count() > 0;
    let mut weights = options.weights;
    weights.fit = o.fit_weight_for(has_skin, weights.fit);
    weights.shape_prior = o
        .shape_prior
        .unwrap_or_else(|| default_shape_prior(has_skin, start_beta));
    let objective = Objective {
        weights,
        scales: options.scales,
        anchor: options.anchor,
        ..Objective::default()
    };
    let leg_skin = leg_skin_fraction(fusion, &leg_vertices(model));
    let beta_held = o.beta.holds(has_skin, leg_skin);
    let mut ws = Workspace::new();
    let mut state = FitState {
        template: None,
        beta: if beta_held { poses_shape } else { start_beta }.to_vec(),
        pose: Pose::zero(model.n_joints()),
    };
    let shape_only = FreeVariables {
        template: false,
        shape: true,
        pose: 0,
        translation: false,
    };
    let shape_iterations = if beta_held {
        0
    } else {
        set_weights(model, &mut scan, &state, options)?;
        let sub = scan.subsample(o.shape_points);
        let problem = Problem {
            model,
            scan: &sub,
            objective,
            free: shape_only,
            stage: FUSION_SHAPE_ONLY,
        };
        minimize(&problem, &mut state, &o.shape_solver, &mut ws, relay)?
            .iterations
            .len()
    };

    let mut state = state.with_free_form(model);
    set_weights(model, &mut scan, &state, options)?;
    let steps = FreeFormSteps {
        objective,
        free: FreeVariables {
            shape: !beta_held,
            ..FreeVariables::fusion()
        },
        stage: FUSION_FREE_FORM,
        subsample: o.subsample,
        subsample_solver: &o.subsample_solver,
        full_solver: &o.full_solver,
    };
    let end = steps.run(
        model,
        &mut scan,
        &mut state,
        &mut ws,
        relay,
        |scan, state| set_weights(model, scan, state, options),
    )?;
    let agreement = fusion_agreement(
        model,
        &scan,
        &ws.data.posed.vertices,
        ws.data.surface(),
        o.acceptance.near,
    )?;
    Ok(FusionShape {
        agreement,
        template: state.rest_template(model),
        beta: state.beta,
        energies: end.energies,
        inside_fraction: end.inside_fraction,
        iterations: shape_iterations + end.iterations,
        points: scan.len(),
        shape_prior: weights.shape_prior,
        beta_held,
        leg_skin_fraction: leg_skin,
    })
}

/// g (Eq. 3, Fig. 3) of every fusion point from the current body in the canonical pose.
fn set_weights(
    model: &BodyModel,
    scan: &mut FitScan,
    state: &FitState,
    options: &PipelineOptions,
) -> Result<(), FitError> {
    if scan.skin_count() == 0 {
        return Ok(());
    }
    let posed = PosedBody::new(model, state.template_ref(), &state.beta, &state.pose);
    let mesh = TriMesh::new(posed.vertices, model.data().triangles.clone())?;
    set_skin_weights_from_alignment(scan, &mesh, &options.skin_weight)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fit::AgreementLimits;

    #[test]
    fn skin_consistency_weighs_spread_skin_down_and_is_off_at_zero() {
        let s = 0.002;
        assert_eq!(skin_consistency_weight(0.0, s), 1.0);
        assert!((skin_consistency_weight(s * s, s) - 0.5).abs() < 1e-15);
        let (near, far) = (
            skin_consistency_weight(0.003f64.powi(2), s),
            skin_consistency_weight(0.008f64.powi(2), s),
        );
        assert!(far < near && near < 0.5, "{near} {far}");
        assert!((far - 4.0 / 68.0).abs() < 1e-12);
        assert_eq!(skin_consistency_weight(1.0, 0.0), 1.0);
        assert_eq!(skin_consistency_weight(-1e-9, s), 1.0);
    }

    /// Two vertices over two frames: vertex 0 at the origin in frame 0 and at `moved` in frame
    /// 1, vertex 1 at +X in both; frame 0 labels vertex 0 skin, frame 1 cloth; vertex 1 is skin
    /// in both.
    fn two_frame_fusion(moved: DVec3) -> FusionScan {
        let a = [DVec3::ZERO, DVec3::X];
        let b = [moved, DVec3::X];
        let labels = vec![
            vec![PointLabel::Skin, PointLabel::Skin],
            vec![PointLabel::Cloth, PointLabel::Skin],
        ];
        let all = vec![vec![true; 2]; 2];
        FusionScan::new(&[&a, &b], &[], &labels, &all).unwrap()
    }

    #[test]
    fn only_skin_that_moves_over_the_frames_loses_weight() {
        // Vertex 0 moves 4 mm between the two frames (variance (2 mm)^2), vertex 1 stays put.
        let fusion = two_frame_fusion(DVec3::new(0.0, 0.004, 0.0));
        // Points in frame order: (frame 0: v0 skin, v1 skin), (frame 1: v0 cloth, v1 skin).
        let w = point_weights(&fusion, 0.002);
        assert!((w[0] - 0.5).abs() < 1e-12, "{w:?}");
        assert_eq!(&w[1..], &[1.0, 1.0, 1.0]);
        assert_eq!(point_weights(&fusion, 0.0), [1.0; 4]);
    }

    #[test]
    fn the_leg_skin_fraction_weighs_the_legs_skin_by_area() {
        // With `[true, false]` vertex 0 is a leg's: skin in frame 0, cloth in frame 1.
        let fusion = two_frame_fusion(DVec3::ZERO);
        assert!((leg_skin_fraction(&fusion, &[true, false]) - 0.5).abs() < 1e-12);
        assert_eq!(leg_skin_fraction(&fusion, &[false, true]), 1.0);
        assert_eq!(
            leg_skin_fraction(&fusion, &[false, false]),
            0.0,
            "no legs seen"
        );
        assert_eq!(leg_skin_fraction(&fusion, &[]), 0.0, "no labels: no legs");
    }

    #[test]
    fn the_default_models_legs_are_its_thighs_and_shins() {
        let model = crate::model::default_model::default_model();
        let legs = leg_vertices(model);
        let parts = &model.data().parts;
        let count = legs.iter().filter(|&&l| l).count();
        assert!(count > model.n_vertices() / 20, "{count}");
        assert!(legs.iter().zip(parts).all(|(&l, p)| !l || !p.is_hand()));
        // The feet's part reaches up over the ankle, where the knee's weight can still lead.
        let on_feet = legs
            .iter()
            .zip(parts)
            .filter(|(&l, p)| l && p.is_foot())
            .count();
        assert!(on_feet * 50 < count, "{on_feet} of {count}");
        // Every leg vertex lies below the pelvis joint in the rest pose.
        let pelvis = model.data().joint_template[0].y;
        let rest = &model.data().template;
        assert!(legs
            .iter()
            .zip(rest)
            .all(|(&l, v)| !l || v.y < pelvis + 0.05));
    }

    #[test]
    fn a_fusion_shape_must_explain_its_fusion_scan() {
        let model = crate::model::default_model::default_model();
        let rest = model.data().template.clone();
        // Three frames of the rest body, each a few millimetres out along +z.
        let frames: Vec<Vec<DVec3>> = (1..=3)
            .map(|k| {
                rest.iter()
                    .map(|v| *v + DVec3::Z * 0.002 * k as f64)
                    .collect()
            })
            .collect();
        let refs: Vec<&[DVec3]> = frames.iter().map(Vec::as_slice).collect();
        let n = model.n_vertices();
        let fusion = FusionScan::new(
            &refs,
            &model.data().triangles,
            &vec![vec![PointLabel::Cloth; n]; 3],
            &vec![vec![true; n]; 3],
        )
        .unwrap();
        let scan = FitScan::new(&fusion.points, Some(&fusion.labels)).unwrap();
        let limits = AgreementLimits::default();
        let check = |offset: DVec3, scale: f64| {
            let body: Vec<DVec3> = rest.iter().map(|v| *v * scale + offset).collect();
            fusion_agreement(model, &scan, &body, None, limits.near)
                .unwrap()
                .check(&limits, "the fusion shape")
        };
        assert_eq!(check(DVec3::ZERO, 1.0), Ok(()));
        // A body beside the scan, and one grown far past it (what a runaway beta gives).
        for (offset, scale) in [(DVec3::X * 0.5, 1.0), (DVec3::ZERO, 300.0)] {
            let why = check(offset, scale).unwrap_err();
            assert!(why.starts_with("the fusion shape leaves the scan"), "{why}");
        }
    }

    #[test]
    fn the_default_prior_needs_skin_and_a_start_within_the_shape_space() {
        let near = [1.9, -2.0, 0.3];
        assert_eq!(default_shape_prior(true, &near), SHAPE_PRIOR_WITH_SKIN);
        assert_eq!(default_shape_prior(false, &near), 0.0);
        let bound = [SHAPE_BOUND, -SHAPE_BOUND];
        assert_eq!(default_shape_prior(true, &bound), SHAPE_PRIOR_WITH_SKIN);
        let filled_skirt = [0.5, -28.6, 3.0];
        assert_eq!(default_shape_prior(true, &filled_skirt), 0.0);
        assert_eq!(default_shape_prior(true, &[f64::NAN]), 0.0);
    }
}
