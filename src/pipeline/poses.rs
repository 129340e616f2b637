//! Body poses for unposing (section 4.2): per frame, the single-frame objective (section 4.1)
//! with the frame's skin/cloth labels over the model alone (beta, theta, translation), started
//! from the cloth alignment. The alignment's own pose is poorly determined (its free-form
//! template can absorb a pose error at little coupling cost), while the model's pose under
//! the cloth terms is not; unposing every posed alignment with these poses and one shared shape
//! lines the alignments up in the canonical frame (measured in `docs/fit-output.md`). Without
//! skin points, [`super::pose_guard`] keeps the limbs on the scan.
//!
//! Each frame is also fitted from the automatic initialisation on its labelled scan
//! ([`super::options::PoseOptions::restart`], not in the paper); a clearly lower energy wins: an
//! all-skin alignment fills a wide skirt with the legs, and the model-only fit started there
//! stays with them. A frame that both starts leave in a poor minimum is then fitted from the
//! bodies of the neighbouring frames that ended clearly lower ([`neighbour_starts`]).

use super::error::PipelineError;
use super::labelled_frame::LabelledFrame;
use super::options::PipelineOptions;
use super::progress::FitRelay;
use crate::fit::scan::median;
use crate::fit::{
    initialise, minimize, FitError, FitScan, FitStage, FitState, FreeVariables, Objective, Problem,
    Workspace,
};
use crate::model::parts::is_arm_joint;
use crate::model::BodyModel;

/// The step name in progress reports.
pub const POSE_STEP: FitStage = FitStage::Custom("body pose");

/// The fit from the automatic initialisation replaces the one from the alignment only when its
/// final energy is below this fraction of the other's. Near-equal minima differ in the pose
/// alone, and the alignment's start carries the sequence's continuity: taking every slightly
/// lower one made the all-cloth squat (12 x 40k, soccer; when the restart ran all cloth too)
/// 2.96 -> 3.23 mm.
pub const RESTART_GAIN: f64 = 0.8;

/// A frame's alignment is astray when a fit from another start (the automatic initialisation or
/// a neighbour's body) ends with less than 1 / `ALIGNMENT_ASTRAY_FACTOR` of the energy of the
/// fit from the alignment. Under a wide skirt (12 x 40k, shoulders mill, colour, four facings)
/// the initialisation's ended 1.8-37 times lower on the 11 frames it initialised, over 4 times
/// on 8; on six t-shirt and soccer sequences (72 frames) at most 2.4 times lower, and within 2 %
/// on all but three. The neighbours' fits count too: with the skin an astray alignment does
/// not reach labelled skin, the initialisation's fit under the skirt sometimes ends in a poor
/// minimum where a neighbour's body still finds the good one (12 x 40k shoulders mill: 6 of 12
/// frames astray by the initialisation alone, so not most, and all 12 with the neighbours).
pub const ALIGNMENT_ASTRAY_FACTOR: f64 = 4.0;

/// The final energies of a frame's two model-only fits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseEnergies {
    /// The fit started from the cloth alignment.
    pub from_alignment: f64,
    /// The fit started from the automatic initialisation, or where that beats the alignment's
    /// ([`RESTART_GAIN`]), the lower of it and the fit from its body with the alignment's arms
    /// (`None`: not tried, or the initialisation failed).
    pub from_initialisation: Option<f64>,
    /// The lowest of the fits started from a neighbour's body ([`neighbour_starts`]; `None`:
    /// not tried).
    pub from_neighbour: Option<f64>,
}

impl PoseEnergies {
    /// Whether the fit from the automatic initialisation is the frame's body: its energy ended
    /// below [`RESTART_GAIN`] times the other's.
    pub fn restarted(&self) -> bool {
        self.from_initialisation
            .is_some_and(|e| e < RESTART_GAIN * self.from_alignment)
    }

    /// Whether the alignment led the fit astray: the fit from the automatic initialisation or
    /// from a neighbour's body ended below 1 / [`ALIGNMENT_ASTRAY_FACTOR`] of its energy.
    pub fn alignment_astray(&self) -> bool {
        let other = [self.from_initialisation, self.from_neighbour]
            .into_iter()
            .flatten()
            .reduce(f64::min);
        other.is_some_and(|e| e * ALIGNMENT_ASTRAY_FACTOR < self.from_alignment)
    }
}

/// Where a frame's model-only body was fitted from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PoseStart {
    /// The frame's cloth alignment.
    Alignment,
    /// The automatic initialisation on the frame's labelled scan.
    Initialisation,
    /// The body of the frame of this input index, next to it ([`neighbour_starts`]).
    Neighbour(usize),
}

/// One frame's model-only body and the energies of its fits.
#[derive(Debug, Clone)]
pub struct BodyPose {
    /// The fit with the lowest energy, unless a start's gain was too small to count
    /// ([`RESTART_GAIN`]).
    pub state: FitState,
    /// Where `state` was fitted from.
    pub start: PoseStart,
    /// Its final energy.
    pub energy: f64,
    /// Skin points of the subsampled scan it was fitted to.
    pub skin_points: usize,
    /// Every start's final energy.
    pub energies: PoseEnergies,
}

/// Whether most of the frames' alignments are astray ([`PoseEnergies::alignment_astray`]; give
/// the frames that have a pose): the all-skin alignments do not follow the body, as under a wide
/// skirt.
pub fn alignments_astray<'a>(frames: impl IntoIterator<Item = &'a PoseEnergies>) -> bool {
    let (mut fitted, mut astray) = (0, 0);
    for e in frames {
        fitted += 1;
        astray += e.alignment_astray() as usize;
    }
    fitted > 0 && 2 * astray > fitted
}

/// One frame's model-only problem: its labelled scan, subsampled to
/// [`super::options::PoseOptions::points`], and the pose guard's allowance from its alignment.
/// Every start of the frame's fit (alignment, initialisation, neighbour) solves this problem, so
/// their energies compare.
struct PoseProblem {
    scan: FitScan,
    allowance: Option<Vec<f64>>,
}

impl PoseProblem {
    fn new(
        model: &BodyModel,
        frame: &LabelledFrame,
        options: &PipelineOptions,
    ) -> Result<Self, FitError> {
        let scan = frame.weighted_scan(model, &options.skin_weight, Some(options.poses.points))?;
        let start = frame.alignment.state.model_only();
        let allowance = options.pose_guard.allowance(model, &start, &scan)?;
        Ok(Self { scan, allowance })
    }

    /// Section 4.1's objective over the model alone (beta, theta, translation), with the
    /// poses stage's lambda_fit.
    fn problem<'a>(&'a self, model: &'a BodyModel, options: &PipelineOptions) -> Problem<'a> {
        let ground = options.ground_under(&self.scan);
        let mut weights = options.weights;
        let has_skin = self.scan.skin_count() > 0;
        weights.fit = options.poses.fit_weight_for(has_skin, weights.fit);
        let objective = Objective {
            weights,
            scales: options.scales,
            floor: ground.floor,
            sole: ground.sole,
            ..Objective::default()
        };
        Problem {
            model,
            scan: &self.scan,
            objective: options
                .pose_guard
                .apply(objective, self.allowance.as_deref()),
            free: FreeVariables::model_only(model),
            stage: POSE_STEP,
        }
    }

    /// The fit from `state`, in place; its final energy.
    fn solve(
        &self,
        model: &BodyModel,
        options: &PipelineOptions,
        state: &mut FitState,
        ws: &mut Workspace,
        relay: &mut FitRelay,
    ) -> Result<f64, FitError> {
        let problem = self.problem(model, options);
        Ok(minimize(&problem, state, &options.poses.solver, ws, relay)?
            .energies
            .total())
    }

    /// The fit from `body` with the arm joints' rotations of `arms` ([`is_arm_joint`]): its
    /// state and final energy.
    fn solve_with_arms(
        &self,
        model: &BodyModel,
        options: &PipelineOptions,
        body: &FitState,
        arms: &FitState,
        ws: &mut Workspace,
        relay: &mut FitRelay,
    ) -> Result<(FitState, f64), FitError> {
        let mut state = body.model_only();
        for (j, name) in model.skeleton().names().iter().enumerate() {
            if is_arm_joint(name) {
                state.pose.rotations[j] = arms.pose.rotations[j];
            }
        }
        let energy = self.solve(model, options, &mut state, ws, relay)?;
        Ok((state, energy))
    }
}

/// One frame's model-only body: beta, theta, translation (no free-form template), fitted from
/// the alignment and, with [`super::options::PoseOptions::restart`], from the automatic
/// initialisation too (and, where that wins, from its body with the alignment's arms).
pub fn body_pose(
    model: &BodyModel,
    frame: &LabelledFrame,
    options: &PipelineOptions,
    relay: &mut FitRelay,
) -> Result<BodyPose, FitError> {
    let problem = PoseProblem::new(model, frame, options)?;
    let skin_points = problem.scan.skin_count();
    let mut state = frame.alignment.state.model_only();
    let mut ws = Workspace::new();
    let from_alignment = problem.solve(model, options, &mut state, &mut ws, relay)?;
    let mut pose = BodyPose {
        state,
        start: PoseStart::Alignment,
        energy: from_alignment,
        skin_points,
        energies: PoseEnergies {
            from_alignment,
            from_initialisation: None,
            from_neighbour: None,
        },
    };
    // Without skin points the initialisation fits every point as skin, as the alignment did, and
    // the energy prefers a body that fills the cloth: all cloth, the restart made a skirt's
    // bodies worse (12 x 40k, hips: 27.9 -> 34.4 mm).
    if !options.poses.restart || skin_points == 0 {
        return Ok(pose);
    }
    // The same problem from a start that owes nothing to the alignment but its facing (not what
    // an alignment loses under cloth; `AlignmentOptions::restart_facings`, as its own restart).
    // A failed initialisation leaves the alignment's fit standing.
    let init = options.alignment.restart_init(&frame.alignment.state);
    match initialise(model, &problem.scan, &init, &mut ws, relay) {
        Ok((mut fresh, _)) => {
            let mut energy = problem.solve(model, options, &mut fresh, &mut ws, relay)?;
            // Where it wins, its body with the alignment's arms too: the all-skin alignment
            // follows arms that are skin, and the initialisation sometimes leaves one astray
            // (12 x 40k skirt, tilt twist: an arm 0.5 m off, the alignment's 64 mm).
            if energy < RESTART_GAIN * from_alignment {
                let arms = &frame.alignment.state;
                let (mixed, e) =
                    problem.solve_with_arms(model, options, &fresh, arms, &mut ws, relay)?;
                if e < energy {
                    (fresh, energy) = (mixed, e);
                }
            }
            pose.energies.from_initialisation = Some(energy);
            if pose.energies.restarted() {
                pose.state = fresh;
                pose.start = PoseStart::Initialisation;
                pose.energy = energy;
            }
        }
        Err(FitError::Cancelled) => return Err(FitError::Cancelled),
        Err(_) => {}
    }
    Ok(pose)
}

/// The default most rounds of [`neighbour_starts`]
/// ([`super::options::PoseOptions::neighbour_rounds`]): a good body travels one frame per round.
pub const NEIGHBOUR_ROUNDS: usize = 4;

/// Which neighbours' bodies each frame's fits start from in a round of [`neighbour_starts`]:
/// the frames next to it in `poses` (the aligned frames in order) that `fresh` marks as changed
/// in the last round and whose energy on their own scan is below [`RESTART_GAIN`] times the
/// frame's, the lowest first. Frames without skin points or without a pose take none.
pub fn neighbour_plan(poses: &[Option<BodyPose>], fresh: &[bool]) -> Vec<Vec<usize>> {
    (0..poses.len())
        .map(|j| {
            let Some(own) = poses[j].as_ref().filter(|p| p.skin_points > 0) else {
                return Vec::new();
            };
            let mut lower: Vec<(usize, f64)> = [j.wrapping_sub(1), j + 1]
                .into_iter()
                .filter(|&i| i < poses.len() && fresh[i])
                .filter_map(|i| Some((i, poses[i].as_ref()?.energy)))
                .filter(|&(_, e)| e < RESTART_GAIN * own.energy)
                .collect();
            lower.sort_by(|a, b| a.1.total_cmp(&b.1));
            lower.into_iter().map(|(i, _)| i).collect()
        })
        .collect()
}

/// Refits frames from their neighbours' bodies (not in the paper): in up to `rounds` rounds, each
/// frame whose neighbours ended with a clearly lower energy ([`neighbour_plan`]) is fitted again
/// from each of those bodies, and the lowest final energy, if below [`RESTART_GAIN`] times its
/// own, replaces its body.
/// A wide skirt leaves the automatic initialisation in a poor minimum on some frames (12 x 40k,
/// hips: energies 0.4-2.1 against 0.04-0.2 on the frames it fitted well), and the next frame's
/// body is a far better start. Both neighbours are tried, not only the lower: the lower may
/// stand in another pose (12 x 40k skirt, tilt twist: frame 4 stands as frame 3 to 16 mm at
/// every joint, frame 5's wrist 389 mm away; the fit from frame 5's body, the lower, ended 15
/// times above frame 3's energy). `round(plan, poses)` fits, independently, every frame `j` with
/// `plan[j] == Some(i)` from frame `i`'s body ([`body_pose_from`]), giving its state and final
/// energy (`None` where it did not or failed); it is called once for each frame's lowest
/// neighbour and once more for the second where there is one. `aligned` holds the frames'
/// input indices.
/// Returns how many frames' bodies came from a neighbour in the end.
pub fn neighbour_starts(
    poses: &mut [Option<BodyPose>],
    aligned: &[usize],
    rounds: usize,
    mut round: impl FnMut(
        &[Option<usize>],
        &[Option<BodyPose>],
    ) -> Result<Vec<Option<(FitState, f64)>>, PipelineError>,
) -> Result<usize, PipelineError> {
    let mut fresh = vec![true; poses.len()];
    for _ in 0..rounds {
        let plans = neighbour_plan(poses, &fresh);
        if plans.iter().all(Vec::is_empty) {
            break;
        }
        // Each frame's lowest fit over its planned neighbours, and the neighbour it came from:
        // one round call per rank (a frame has two neighbours at most).
        let mut best: Vec<Option<(FitState, f64, usize)>> = vec![None; poses.len()];
        let ranks = plans.iter().map(Vec::len).max().unwrap_or(0);
        for rank in 0..ranks {
            let plan: Vec<Option<usize>> = plans.iter().map(|p| p.get(rank).copied()).collect();
            let fits = round(&plan, poses)?;
            for ((best, fit), i) in best.iter_mut().zip(fits).zip(&plan) {
                if let (Some((state, energy)), Some(i)) = (fit, *i) {
                    if best.as_ref().is_none_or(|b| energy < b.1) {
                        *best = Some((state, energy, i));
                    }
                }
            }
        }
        fresh.fill(false);
        for (j, fit) in best.into_iter().enumerate() {
            let (Some((state, energy, i)), Some(pose)) = (fit, poses[j].as_mut()) else {
                continue;
            };
            let best = pose
                .energies
                .from_neighbour
                .map_or(energy, |e| e.min(energy));
            pose.energies.from_neighbour = Some(best);
            if energy < RESTART_GAIN * pose.energy {
                pose.state = state;
                pose.start = PoseStart::Neighbour(aligned[i]);
                pose.energy = energy;
                fresh[j] = true;
            }
        }
    }
    let from_neighbour = poses.iter().flatten();
    Ok(from_neighbour
        .filter(|p| matches!(p.start, PoseStart::Neighbour(_)))
        .count())
}

/// Frame `frame`'s model-only body fitted from a neighbour's body `start`, and from `start`
/// with the arms of `own` (the frame's body so far): the lower of the two, its state and final
/// energy on the same problem as [`body_pose`]'s. The arms swing farther between frames than
/// the rest (12 x 40k skirt, shoulders mill: a neighbour's body put one frame's legs right and
/// its arm half a metre off).
pub fn body_pose_from(
    model: &BodyModel,
    frame: &LabelledFrame,
    options: &PipelineOptions,
    start: &FitState,
    own: &FitState,
    relay: &mut FitRelay,
) -> Result<(FitState, f64), FitError> {
    let problem = PoseProblem::new(model, frame, options)?;
    let mut ws = Workspace::new();
    let mut state = start.model_only();
    let energy = problem.solve(model, options, &mut state, &mut ws, relay)?;
    let (mixed, e) = problem.solve_with_arms(model, options, start, own, &mut ws, relay)?;
    Ok(if e < energy {
        (mixed, e)
    } else {
        (state, energy)
    })
}

/// A frame's shape is an outlier when its beta lies farther than this many times the frames'
/// median distance from their component-wise median shape ([`typical_beta`]).
pub const SHAPE_OUTLIER_FACTOR: f64 = 3.0;

/// The frames' typical shape: the mean beta of the frames within [`SHAPE_OUTLIER_FACTOR`] times
/// the median distance (in beta, standard deviations) of the component-wise median shape. It
/// leaves out the few frames whose fit the pose distorts (a deep squat's compressed bodies,
/// 20-24 sd from the others' median against 1.5-4 for the rest); zeros for no frame.
pub fn typical_beta(model: &BodyModel, states: &[&FitState]) -> Vec<f64> {
    if states.is_empty() {
        return vec![0.0; model.n_shape()];
    }
    // The median takes the mean of the middle two for an even count (the nearest rank alone
    // would keep a partly compressed squat frame, 8.4 sd off, that this leaves out).
    let centre: Vec<f64> = (0..model.n_shape())
        .map(|k| median(&mut states.iter().map(|s| s.beta[k]).collect::<Vec<_>>()))
        .collect();
    let distances: Vec<f64> = states
        .iter()
        .map(|s| {
            s.beta
                .iter()
                .zip(&centre)
                .map(|(b, c)| (b - c) * (b - c))
                .sum::<f64>()
                .sqrt()
        })
        .collect();
    let limit = SHAPE_OUTLIER_FACTOR * median(&mut distances.clone());
    let kept: Vec<&FitState> = states
        .iter()
        .zip(&distances)
        .filter(|(_, &d)| d <= limit)
        .map(|(&s, _)| s)
        .collect();
    mean_beta(model, &kept)
}

/// The shape shared by all frames for unposing: the mean of the frames' betas.
pub fn mean_beta(model: &BodyModel, states: &[&FitState]) -> Vec<f64> {
    let mut beta = vec![0.0; model.n_shape()];
    for s in states {
        for (b, x) in beta.iter_mut().zip(&s.beta) {
            *b += x / states.len().max(1) as f64;
        }
    }
    beta
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::default_model::default_model;
    use crate::model::Pose;

    fn state(model: &BodyModel, first: f64, second: f64) -> FitState {
        let mut beta = vec![0.0; model.n_shape()];
        beta[0] = first;
        beta[1] = second;
        FitState {
            template: None,
            beta,
            pose: Pose::zero(model.n_joints()),
        }
    }

    #[test]
    fn the_typical_shape_leaves_out_the_frames_far_from_the_others() {
        let model = default_model();
        let close: Vec<FitState> = [0.9, 1.0, 1.1, 1.2, 0.8]
            .iter()
            .map(|&b| state(model, b, 0.0))
            .collect();
        let frames: Vec<&FitState> = close.iter().collect();
        // Without an outlier it is the mean.
        let typical = typical_beta(model, &frames);
        assert!((typical[0] - 1.0).abs() < 1e-12, "{typical:?}");
        assert_eq!(typical, mean_beta(model, &frames));
        // A compressed body far from the others is left out; the mean would follow it.
        let squat = state(model, -6.0, 4.0);
        let mut all = frames.clone();
        all.push(&squat);
        let typical = typical_beta(model, &all);
        assert!(
            (typical[0] - 1.0).abs() < 1e-12 && typical[1] == 0.0,
            "{typical:?}"
        );
        assert!(mean_beta(model, &all)[0] < 0.0);
        assert_eq!(typical_beta(model, &[]), vec![0.0; model.n_shape()]);
    }

    /// A frame's body with `energy` from `start`, on a scan with skin points.
    fn pose(model: &BodyModel, energy: Option<f64>) -> Option<BodyPose> {
        let energy = energy?;
        Some(BodyPose {
            state: state(model, energy, 0.0),
            start: PoseStart::Alignment,
            energy,
            skin_points: 100,
            energies: PoseEnergies {
                from_alignment: energy,
                from_initialisation: None,
                from_neighbour: None,
            },
        })
    }

    #[test]
    fn a_frame_starts_from_its_clearly_lower_fresh_neighbours() {
        let model = default_model();
        let poses: Vec<_> = [Some(1.0), Some(0.1), Some(0.5), None, Some(0.5), Some(0.45)]
            .into_iter()
            .map(|e| pose(model, e))
            .collect();
        let fresh = vec![true; poses.len()];
        // Frame 2 takes frame 1 (0.1) over frame 3 (no pose); frame 5's 0.45 is not clearly
        // lower than frame 4's 0.5.
        let plan = neighbour_plan(&poses, &fresh);
        let planned: Vec<&[usize]> = plan.iter().map(Vec::as_slice).collect();
        assert_eq!(planned, [&[1][..], &[], &[1], &[], &[], &[]]);
        // Only neighbours that changed in the last round count.
        let mut stale = fresh.clone();
        stale[1] = false;
        assert!(neighbour_plan(&poses, &stale).iter().all(Vec::is_empty));
        // Frames without skin points take none.
        let mut bare = poses.clone();
        bare[0].as_mut().unwrap().skin_points = 0;
        assert!(neighbour_plan(&bare, &fresh)[0].is_empty());
        // Both clearly lower neighbours, the lowest first.
        let both: Vec<_> = [Some(0.2), Some(1.0), Some(0.1)]
            .into_iter()
            .map(|e| pose(model, e))
            .collect();
        assert_eq!(neighbour_plan(&both, &[true; 3])[1], vec![2, 0]);
    }

    #[test]
    fn the_lower_fit_from_either_neighbour_wins() {
        let model = default_model();
        let mut poses: Vec<_> = [0.2, 1.0, 0.1]
            .iter()
            .map(|&e| pose(model, Some(e)))
            .collect();
        let aligned = [10, 11, 12];
        // From frame 0's body the fit ends at 0.3, from frame 2's (the lower body) at 0.5.
        let mut calls = 0;
        let refitted = neighbour_starts(&mut poses, &aligned, 1, |plan, _| {
            calls += 1;
            Ok(plan
                .iter()
                .map(|i| match *i {
                    Some(0) => Some((state(model, 0.3, 0.0), 0.3)),
                    Some(2) => Some((state(model, 0.5, 0.0), 0.5)),
                    _ => None,
                })
                .collect())
        })
        .unwrap();
        let p = poses[1].as_ref().unwrap();
        assert_eq!((refitted, calls), (1, 2));
        assert_eq!((p.start, p.energy), (PoseStart::Neighbour(10), 0.3));
        assert_eq!(p.energies.from_neighbour, Some(0.3));
    }

    #[test]
    fn a_good_body_travels_one_frame_per_round_and_only_clear_gains_count() {
        let model = default_model();
        let energies = [0.1, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0];
        let mut poses: Vec<_> = energies.iter().map(|&e| pose(model, Some(e))).collect();
        let aligned: Vec<usize> = (10..10 + poses.len()).collect();
        let mut rounds = 0;
        // Each fit from a neighbour ends 10 % above the neighbour's energy.
        let refitted = neighbour_starts(&mut poses, &aligned, NEIGHBOUR_ROUNDS, |plan, poses| {
            rounds += 1;
            Ok(plan
                .iter()
                .map(|i| {
                    let from = poses[(*i)?].as_ref()?;
                    Some((from.state.clone(), 1.1 * from.energy))
                })
                .collect())
        })
        .unwrap();
        assert_eq!((refitted, rounds), (NEIGHBOUR_ROUNDS, NEIGHBOUR_ROUNDS));
        for (j, p) in poses.iter().enumerate() {
            let p = p.as_ref().unwrap();
            if (1..=NEIGHBOUR_ROUNDS).contains(&j) {
                assert_eq!(p.start, PoseStart::Neighbour(aligned[j - 1]));
                let expected = 0.1 * 1.1f64.powi(j as i32);
                assert!((p.energy - expected).abs() < 1e-12, "{j}: {}", p.energy);
                assert_eq!(p.energies.from_neighbour, Some(p.energy));
            } else {
                assert_eq!(p.start, PoseStart::Alignment, "{j}");
            }
        }
        // A fit that ends lower, but not clearly, is recorded and left out.
        let mut poses: Vec<_> = [0.1, 1.0].iter().map(|&e| pose(model, Some(e))).collect();
        let refitted = neighbour_starts(&mut poses, &aligned, NEIGHBOUR_ROUNDS, |plan, poses| {
            Ok(plan
                .iter()
                .map(|i| Some((poses[(*i)?].as_ref()?.state.clone(), 0.9)))
                .collect())
        })
        .unwrap();
        let kept = poses[1].as_ref().unwrap();
        assert_eq!(refitted, 0);
        assert_eq!((kept.start, kept.energy), (PoseStart::Alignment, 1.0));
        assert_eq!(kept.energies.from_neighbour, Some(0.9));
    }

    #[test]
    fn most_frames_decide_whether_the_alignments_are_astray() {
        let energies = |from_initialisation: Option<f64>| {
            Some(PoseEnergies {
                from_alignment: 1.0,
                from_initialisation,
                from_neighbour: None,
            })
        };
        let lost = energies(Some(0.9 / ALIGNMENT_ASTRAY_FACTOR));
        let held = energies(Some(1.0 / ALIGNMENT_ASTRAY_FACTOR));
        let close = energies(Some(RESTART_GAIN));
        assert!(lost.unwrap().alignment_astray() && lost.unwrap().restarted());
        assert!(!held.unwrap().alignment_astray() && held.unwrap().restarted());
        // Near-equal minima keep the alignment's fit.
        assert!(!close.unwrap().restarted());
        assert!(!energies(None).unwrap().restarted());
        assert!(!energies(None).unwrap().alignment_astray());
        // A neighbour's body that ends far lower tells as well.
        let found = PoseEnergies {
            from_neighbour: Some(0.9 / ALIGNMENT_ASTRAY_FACTOR),
            ..held.unwrap()
        };
        assert!(found.alignment_astray());
        let none_lower = PoseEnergies {
            from_neighbour: Some(2.0),
            ..held.unwrap()
        };
        assert!(!none_lower.alignment_astray());
        let astray = |frames: &[Option<PoseEnergies>]| alignments_astray(frames.iter().flatten());
        assert!(astray(&[lost, lost, held]));
        assert!(!astray(&[lost, held]));
        // Frames without a pose do not count.
        assert!(astray(&[lost, None, None]));
        assert!(!astray(&[None, None]));
    }
}
