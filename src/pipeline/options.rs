//! Settings of the sequence pipeline: the input's convention, the labels, the objective's weights
//! (section 4.1; the paper's BUFF values by default, section 6.2) and each stage's solver budget.

use super::alignment::{AlignmentStart, StartRecord};
use super::fusion_scan::FusionScanOptions;
use super::pose_guard::PoseGuard;
use crate::fit::footwear::Ground;
use crate::fit::{
    facing_yaw, AgreementLimits, FitError, FitScan, FitState, FloorOptions, Footwear, InitOptions,
    RobustScales, SkinWeightOptions, SolverOptions, Weights,
};
use crate::io::convention::{Choice, Units, UpAxis};

/// Everything [`super::fit_sequence`] needs besides the model and the scans.
#[derive(Clone, Debug, PartialEq)]
pub struct PipelineOptions {
    /// Length unit of the input files (detected from the sequence's extent by default).
    pub units: Choice<Units>,
    /// Up axis of the input files (detected by default).
    pub up: Choice<UpAxis>,
    /// Treat every point as cloth whatever the colours say (the paper's all-cloth mode, 6.2).
    pub all_cloth: bool,
    /// How each frame's floor is found and dropped before anything else (`None`: every point
    /// is kept; floor points then count as cloth and pull the feet out along the floor).
    pub floor: Option<FloorOptions>,
    /// The objective's floor height, this far (metres) below each frame's lowest scan points
    /// (its 0.1 % height quantile, as in the single-frame fit): the body may not sink below it,
    /// and a foot that reaches it lies flat (the floor and flat-foot terms). `None`: neither.
    pub floor_margin: Option<f64>,
    /// What the feet wear ([`crate::fit::footwear`]): in shoes they keep a sole's height above
    /// the floor they stand on. `Auto` decides on the first initialised frame, for the sequence.
    pub footwear: Footwear,
    /// Section 4.1's lambdas, used by every stage (the alignment has no cloth term, so only
    /// skin, coupling and prior matter there).
    pub weights: Weights,
    /// Weight of the vertex anchor added to the coupling (relative to lambda_cpl; see
    /// `Objective::anchor`): keeps every template at its place relative to the joints, so the
    /// unposed alignments line up in the fusion scan.
    pub anchor: f64,
    /// Geman-McClure scales (metres).
    pub scales: RobustScales,
    /// The skin weight g of Eq. 3 (Fig. 3).
    pub skin_weight: SkinWeightOptions,
    /// Cloth alignment (section 4.2).
    pub alignment: AlignmentOptions,
    /// Per-frame model-only poses for unposing.
    pub poses: PoseOptions,
    /// What keeps the pose steps (the model-only poses, tracking's pose-only step) on the scan.
    pub pose_guard: PoseGuard,
    /// Which alignment vertices make the fusion scan.
    pub fusion_scan: FusionScanOptions,
    /// Fusion shape (Eq. 7).
    pub fusion: FusionOptions,
    /// Tracking (Eq. 8).
    pub tracking: TrackingOptions,
    /// Frame rate used for the animation's times when the input has none (`result.glb`).
    pub fps: f64,
}

impl Default for PipelineOptions {
    fn default() -> Self {
        Self {
            units: Choice::Auto,
            up: Choice::Auto,
            all_cloth: false,
            floor: Some(FloorOptions::default()),
            floor_margin: Some(0.01),
            footwear: Footwear::Auto,
            weights: Weights::default(),
            anchor: 0.1,
            scales: RobustScales::default(),
            skin_weight: SkinWeightOptions::default(),
            alignment: AlignmentOptions::default(),
            poses: PoseOptions::default(),
            pose_guard: PoseGuard::default(),
            fusion_scan: FusionScanOptions::default(),
            fusion: FusionOptions::default(),
            tracking: TrackingOptions::default(),
            fps: 30.0,
        }
    }
}

impl PipelineOptions {
    /// The objective's floor under `scan` ([`PipelineOptions::floor_margin`]) and the feet's
    /// height above it ([`PipelineOptions::footwear`]).
    pub fn ground_under(&self, scan: &FitScan) -> Ground {
        Ground::under(scan, self.floor_margin, self.footwear)
    }

    /// These options with `footwear` (the sequence's decision).
    pub fn with_footwear(&self, footwear: Footwear) -> Self {
        Self {
            footwear,
            ..self.clone()
        }
    }

    /// Checks ranges; the message names the setting.
    pub fn validate(&self) -> Result<(), String> {
        let w = &self.weights;
        for (name, v) in [
            ("skin", w.skin),
            ("outside", w.outside),
            ("fit", w.fit),
            ("coupling", w.coupling),
            ("prior", w.prior),
            ("shape_prior", w.shape_prior),
            ("shape_bound", w.shape_bound),
            ("floor", w.floor),
            ("foot_flat", w.foot_flat),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("weight {name} = {v} must be finite and >= 0"));
            }
        }
        if let Some(m) = self.floor_margin.filter(|m| !(m.is_finite() && *m >= 0.0)) {
            return Err(format!("floor margin = {m} m must be finite and >= 0"));
        }
        if !(self.anchor.is_finite() && self.anchor >= 0.0) {
            return Err(format!("anchor = {} must be finite and >= 0", self.anchor));
        }
        let s = &self.scales;
        if !(s.skin > 0.0 && s.fit > 0.0 && s.skin.is_finite() && s.fit.is_finite()) {
            return Err("robust scales must be positive".into());
        }
        if !(self.fps.is_finite() && self.fps > 0.0) {
            return Err(format!("fps = {} must be positive", self.fps));
        }
        let g = &self.pose_guard;
        if !(g.weight.is_finite() && g.weight >= 0.0 && g.slack.is_finite() && g.slack >= 0.0) {
            return Err(format!(
                "pose guard weight {} and slack {} m must be finite and >= 0",
                g.weight, g.slack
            ));
        }
        if !(self.alignment.max_median_distance > 0.0) {
            return Err("the alignment's acceptance distance must be positive".into());
        }
        match &self.alignment.restart {
            Restart::WhenPoor(limits) => limits.validate("the alignment's restart")?,
            Restart::WhileItHelps { energy_ratio }
                if !(energy_ratio.is_finite() && *energy_ratio >= 1.0) =>
            {
                return Err(format!(
                    "the restart's energy ratio = {energy_ratio} must be finite and >= 1"
                ));
            }
            _ => {}
        }
        self.fusion
            .acceptance
            .validate("the fusion shape's acceptance")?;
        self.tracking
            .acceptance
            .validate("the tracking's acceptance")?;
        if self.tracking.check_points == 0 {
            return Err("the tracking's check needs at least one point".into());
        }
        if let Some(r) = &self.alignment.recovery {
            if !(r.energy_ratio.is_finite() && r.energy_ratio >= 1.0) {
                return Err(format!(
                    "the recovery's energy ratio = {} must be finite and >= 1",
                    r.energy_ratio
                ));
            }
        }
        // Stage settings that must be finite and non-negative where they are set.
        for (name, v) in [
            ("fusion fit weight", self.fusion.fit_weight),
            ("poses fit weight", self.poses.fit_weight),
            ("fusion shape prior", self.fusion.shape_prior),
            (
                "fusion skin consistency (m)",
                Some(self.fusion.skin_consistency),
            ),
            ("shape inertia", Some(self.alignment.shape_inertia)),
            ("tracking coupling", Some(self.tracking.coupling_scale)),
        ] {
            if let Some(v) = v.filter(|v| !(v.is_finite() && *v >= 0.0)) {
                return Err(format!("{name} = {v} must be finite and >= 0"));
            }
        }
        Ok(())
    }
}

/// Whether a frame's alignment also fits the model from the automatic initialisation (the
/// lower-energy model-only fit, from it or from the previous frame's pose, starts the rounds).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Restart {
    /// Only from the previous frame (and re-initialised when that alignment fails).
    Never,
    /// When the model-only fit from the previous pose does not meet these limits on
    /// [`AlignmentOptions::check_points`] points (a limb that moved far between frames);
    /// 95 % within 30 mm and a 6 mm median separated the frames where the restart won from
    /// those where it did not on 8-frame sequences of 30k points.
    WhenPoor(AgreementLimits),
    /// While the restart may help. It runs on the frame after the initialisation; after a
    /// frame whose restart won (or whose recovery won, or that was re-initialised) or lost by
    /// no more than `energy_ratio` (its energy within that multiple of the winner's); and
    /// wherever the fit from the previous pose ends above `energy_ratio` times the previous
    /// frame's start energy (a limb that moved far). So after a clear loss it waits, frame
    /// after frame, for the start energy to rise. Under a wide skirt the restart's fit, which
    /// cannot follow the cloth, loses clearly on most frames and then stops costing time; in
    /// tight clothes it wins, or loses by a hair, and runs on every frame. Not in the paper.
    WhileItHelps {
        /// The margin of a clear loss and the rise of the start energy that calls it back.
        energy_ratio: f64,
    },
    /// On every frame.
    Always,
}

impl Restart {
    /// Whether a frame whose model-only fit from the previous frame's pose ended at `energy`
    /// also fits from the automatic initialisation, given how the previous frame started;
    /// `poor` says whether that fit fails the given limits (only [`Restart::WhenPoor`] asks).
    pub fn wanted(
        &self,
        previous: StartRecord,
        energy: f64,
        poor: impl FnOnce(&AgreementLimits) -> Result<bool, FitError>,
    ) -> Result<bool, FitError> {
        Ok(match self {
            Restart::Never => false,
            Restart::Always => true,
            Restart::WhenPoor(limits) => poor(limits)?,
            Restart::WhileItHelps { energy_ratio } => {
                let waiting = match previous.kind {
                    AlignmentStart::Previous => true,
                    AlignmentStart::PreviousOverRestart => previous
                        .restart_energy
                        .is_some_and(|r| r > energy_ratio * previous.energy),
                    _ => false,
                };
                // NaN energies compare false: the restart runs.
                !(waiting && energy <= energy_ratio * previous.energy)
            }
        })
    }
}

/// The alignment's recovery from a pose change too large for its model-only fits (a deep squat
/// between sparse frames): when the better of the start from the previous frame and the
/// restart explains its scan much worse than the previous frame's start did, a third start
/// fits the pose alone from the previous frame's, with the shape held at the previous frame's,
/// for more iterations than the usual model-only fit, which then follows; the lowest energy
/// wins. Not in the paper, whose 60 fps frames move little.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Recovery {
    /// Tried when the best model-only energy exceeds this multiple of the previous frame's.
    pub energy_ratio: f64,
    /// Iterations of the pose-only fit.
    pub iterations: usize,
}

impl Default for Recovery {
    fn default() -> Self {
        Self {
            energy_ratio: 1.3,
            iterations: 30,
        }
    }
}

/// Section 4.2's cloth alignment: the first frame from the automatic initialisation and a
/// model-only fit, every later one from the previous frame's result; then rounds alternating
/// the pose (template fixed) and `T_Est` with beta (pose fixed), every point as skin.
#[derive(Clone, Debug, PartialEq)]
pub struct AlignmentOptions {
    /// The automatic initialisation ([`crate::fit::initialise`]) of the first frame and of a
    /// re-initialised one, as given; the restarts' ([`Self::restart_init`]) and the poses
    /// stage's start from it too.
    pub init: InitOptions,
    /// Points of the model-only fit after the initialisation.
    pub model_only_points: usize,
    /// Its solver limits.
    pub model_only_solver: SolverOptions,
    /// Points of every round but the last (0: every point throughout).
    pub subsample: usize,
    /// Rounds for a frame started from the previous one (the last on every point).
    pub rounds: usize,
    /// Alternate pose and template steps in each round (true) or optimise both at once.
    pub alternate: bool,
    /// Rounds for a frame started from the initialisation.
    pub first_rounds: usize,
    /// When a frame after the first also starts from the automatic initialisation.
    pub restart: Restart,
    /// The third start after a large pose change (`None`: off).
    pub recovery: Option<Recovery>,
    /// Facing hypotheses of that restart, evenly spaced from the previous frame's facing
    /// (`InitOptions::yaw_offset`); the first frame and a re-initialisation try the
    /// initialisation's own.
    pub restart_facings: usize,
    /// Most iterations of the restarts' coarse-pose fit (its scan-to-model part,
    /// `InitOptions::coarse_iterations`), in the alignment and in the poses stage; 30, the
    /// initialisation's own. Under a wide skirt that fit runs to its cap on nearly every
    /// frame while the legs spread into the skirt (every point is skin there); elsewhere it
    /// mostly ends within 1-9 iterations, but an arm that swings into place does so after
    /// 12-15 slow ones. 10 made the skirt's alignment faster and its fits better but the
    /// t-shirt's all-cloth fits worse (`docs/pipeline.md`, "The restarts' coarse pose").
    pub restart_coarse_iterations: usize,
    /// Solver limits of a round's pose step.
    pub pose_solver: SolverOptions,
    /// Solver limits of a round's template step.
    pub template_solver: SolverOptions,
    /// A frame's alignment is accepted when the median distance of its scan points to the
    /// aligned surface is under this (metres); otherwise it is re-initialised, then skipped.
    pub max_median_distance: f64,
    /// Scan points used for that check.
    pub check_points: usize,
    /// Weight of a pull of beta toward the previous frame's in a frame after the first: the
    /// shape prior `lambda |beta - beta_prev|^2` ([`crate::fit::Objective::shape_mean`]) added
    /// to the objective's own. Not in the paper: with every point skin, a body under a wide
    /// skirt grows frame after frame to fill it (0: off).
    pub shape_inertia: f64,
}

impl Default for AlignmentOptions {
    fn default() -> Self {
        let limits = |max_iterations| SolverOptions {
            max_iterations,
            relative_tolerance: 1e-3,
            ..SolverOptions::default()
        };
        // Speed (150k-point frames, one core, 4 frames x 4 sequences): 2 rounds instead of 3,
        // 10k model-only points instead of 20k and one restart facing instead of 4 took a
        // frame after the first from 2.5 s to 1.6-1.8 s, the errors within 0.15 mm
        // (`docs/pipeline.md`). 7 model-only iterations instead of 15 (the restart's fit, which
        // wins on most frames, converges in 4): errors within -0.09 / +0.05 mm on six 20-frame
        // sequences of 40k points, about 0.2 s less per frame.
        Self {
            // One facing tries the arm stances, as before stop 34: with the rival facings
            // (`InitOptions::rival_ratio`) the skirt / hips sequence's first alignment (every
            // point as skin) started from a wrong body, and Table 1's skirt / hips with colour
            // went from 3.92 to 48.5 mm.
            init: InitOptions {
                rival_ratio: 1.0,
                ..InitOptions::default()
            },
            model_only_points: 10_000,
            model_only_solver: limits(7),
            subsample: 20_000,
            rounds: 2,
            alternate: true,
            first_rounds: 5,
            // While it helps: on the 30 x 150k t-shirt / A-T-U-squat (every point skin) the
            // restart won where the start energy rose (by 3-110 %, winning by 3-54 %), lost by
            // at most 0.43 % elsewhere, and the start energy moved 0.96-1.02 times the previous
            // frame's; under the skirt it lost by 3.4-69 % on 26 of 29 frames (shoulders mill)
            // and all 29 (hips), about 0.9 s each (`docs/pipeline.md`). `WhenPoor` once lost
            // 0.07 mm on soccer for no time saved.
            restart: Restart::WhileItHelps { energy_ratio: 1.02 },
            recovery: Some(Recovery::default()),
            restart_facings: 1,
            restart_coarse_iterations: 30,
            pose_solver: limits(3),
            template_solver: limits(3),
            max_median_distance: 0.01,
            check_points: 3000,
            shape_inertia: 0.0,
        }
    }
}

impl AlignmentOptions {
    /// The automatic initialisation of a restart (the alignment's and the poses stage's): the
    /// [`Self::restart_facings`] facings from `previous`'s and a coarse-pose fit of at most
    /// [`Self::restart_coarse_iterations`], the rest of [`Self::init`].
    pub fn restart_init(&self, previous: &FitState) -> InitOptions {
        InitOptions {
            yaw_hypotheses: self.restart_facings.max(1),
            yaw_offset: facing_yaw(previous),
            coarse_iterations: self.restart_coarse_iterations,
            ..self.init
        }
    }
}

/// lambda_fit of a model-only pose fit on a frame with skin points, by default
/// ([`PoseOptions::fit_weight_for`]).
pub const POSES_FIT_WEIGHT_WITH_SKIN: f64 = 0.3;

/// lambda_fit of Eq. 7 on a fusion scan with skin points, by default
/// ([`FusionOptions::fit_weight_for`]).
pub const FUSION_FIT_WEIGHT_WITH_SKIN: f64 = 1.0;

/// A stage's lambda_fit: `explicit` where set, else `with_skin` on data with skin points and
/// `weights_fit` (the per-frame stages' lambda_fit) on data without. Without skin points E_fit
/// is the only term that draws the body to the scan, so it keeps its full weight there.
fn fit_weight_by_skin(
    explicit: Option<f64>,
    has_skin: bool,
    with_skin: f64,
    weights_fit: f64,
) -> f64 {
    explicit.unwrap_or(if has_skin { with_skin } else { weights_fit })
}

/// The default [`FusionOptions::skin_consistency`] (metres).
pub const SKIN_CONSISTENCY: f64 = 0.002;

/// [`FusionBeta::Auto`] holds beta where less than this fraction of the fusion scan's leg
/// surface (area-weighted) is skin: legs all in trousers (0.001 measured under the t-shirt
/// outfit's jeans, against 0.36-0.45 in shorts and 0.21 under a skirt).
pub const LEG_SKIN_FOR_FITTED_BETA: f64 = 0.05;

/// Where the fusion shape's beta comes from ([`FusionOptions::beta`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FusionBeta {
    /// `Poses` where the scans show skin but the legs (almost) none
    /// ([`LEG_SKIN_FOR_FITTED_BETA`]) or where the alignments are astray
    /// ([`FusionBeta::given_alignments`]), else `Fitted`.
    #[default]
    Auto,
    /// Eq. 7 as written: beta is fitted with T_Fu.
    Fitted,
    /// beta stays the per-frame model-only fits' typical shape (their mean without the frames
    /// far from the others, [`super::poses::typical_beta`]; the refinement round unposes the
    /// alignments with it); Eq. 7 fits T_Fu alone, coupled to `M(beta, 0)`. Not in the paper.
    Poses,
}

impl FusionBeta {
    /// The name its [`FromStr`](std::str::FromStr) reads.
    pub fn name(self) -> &'static str {
        match self {
            Self::Auto => "auto",
            Self::Fitted => "fitted",
            Self::Poses => "poses",
        }
    }

    /// `Poses` in place of `Auto` where the cloth alignments do not follow the body
    /// ([`super::poses::alignments_astray`]): their union then holds the cloth's shape, not the
    /// body's (a skirt filled with the legs), and a beta fitted to it runs out of the shape
    /// space. Not in the paper.
    pub fn given_alignments(self, astray: bool) -> Self {
        match self {
            Self::Auto if astray => Self::Poses,
            other => other,
        }
    }

    /// Whether Eq. 7 holds beta, for a fusion scan with skin points somewhere (`has_skin`)
    /// whose leg surface is `leg_skin` skin (a fraction, area-weighted). All cloth, `Auto`
    /// fits it: the per-frame fits see the same cloth as Eq. 7 and no skin holds either.
    pub fn holds(self, has_skin: bool, leg_skin: f64) -> bool {
        match self {
            Self::Auto => has_skin && leg_skin < LEG_SKIN_FOR_FITTED_BETA,
            Self::Fitted => false,
            Self::Poses => true,
        }
    }
}

impl std::str::FromStr for FusionBeta {
    type Err = String;

    /// Reads `auto`, `fitted` or `poses`.
    fn from_str(text: &str) -> Result<Self, String> {
        match text {
            "auto" => Ok(Self::Auto),
            "fitted" => Ok(Self::Fitted),
            "poses" => Ok(Self::Poses),
            _ => Err(format!(
                "fusion beta {text:?}: expected auto, fitted or poses"
            )),
        }
    }
}

/// The per-frame model-only fits that give the poses the alignments are unposed with.
#[derive(Clone, Debug, PartialEq)]
pub struct PoseOptions {
    /// Scan points used.
    pub points: usize,
    /// Solver limits.
    pub solver: SolverOptions,
    /// lambda_fit of these fits (`None`, the default: [`PoseOptions::fit_weight_for`]).
    pub fit_weight: Option<f64>,
    /// Also fit each frame with skin points from the automatic initialisation on its labelled
    /// scan and keep a clearly lower energy (on by default; not in the paper). Where that start
    /// or a neighbour's body wins by far on most frames, [`FusionBeta::Auto`] holds beta
    /// ([`super::poses::alignments_astray`]).
    pub restart: bool,
    /// With `restart`, at most this many rounds of fits from the neighbouring frames' bodies
    /// where those ended clearly lower ([`super::poses::neighbour_starts`]; default
    /// [`super::poses::NEIGHBOUR_ROUNDS`], 0: none; not in the paper).
    pub neighbour_rounds: usize,
}

impl PoseOptions {
    /// lambda_fit of the model-only fit of a frame: `fit_weight`, or by default
    /// [`POSES_FIT_WEIGHT_WITH_SKIN`] (a tenth of the paper's 3) where the frame has skin
    /// points and `weights_fit` (the other per-frame stages') where it has none. These bodies
    /// unpose the alignments and start Eq. 7, and a body held to the shape space cannot follow
    /// loose cloth locally, so a strong pull towards it moves the whole body instead; with skin
    /// holding the body, a light pull is enough. Without skin points E_fit is the only term
    /// that draws the body to the scan, and the light pull lost there (`docs/pipeline.md`).
    pub fn fit_weight_for(&self, has_skin: bool, weights_fit: f64) -> f64 {
        fit_weight_by_skin(
            self.fit_weight,
            has_skin,
            POSES_FIT_WEIGHT_WITH_SKIN,
            weights_fit,
        )
    }
}

impl Default for PoseOptions {
    fn default() -> Self {
        Self {
            points: 10_000,
            solver: SolverOptions {
                max_iterations: 10,
                relative_tolerance: 1e-4,
                ..SolverOptions::default()
            },
            fit_weight: None,
            restart: true,
            neighbour_rounds: super::poses::NEIGHBOUR_ROUNDS,
        }
    }
}

/// Eq. 7 on the fusion scan: beta alone first (theta = 0), then T_Est and beta on a subsample,
/// then on every fusion point.
#[derive(Clone, Debug, PartialEq)]
pub struct FusionOptions {
    /// Points of the shape-only start.
    pub shape_points: usize,
    /// Its solver limits.
    pub shape_solver: SolverOptions,
    /// Points of the free-form subsample (0: none).
    pub subsample: usize,
    /// Its solver limits.
    pub subsample_solver: SolverOptions,
    /// Solver limits on every fusion point.
    pub full_solver: SolverOptions,
    /// Refinement rounds: every frame's pose fitted again on `T_Fu` (the pose-only step of
    /// Eq. 8), the alignments unposed again with those poses and `T_Fu`'s beta, and Eq. 7
    /// solved again from the last fusion shape (0: the model-only poses only).
    pub refine_rounds: usize,
    /// lambda_fit of Eq. 7 (`None`, the default: [`FusionOptions::fit_weight_for`]).
    pub fit_weight: Option<f64>,
    /// Weight of the shape prior `|beta|^2` in Eq. 7 (beta in standard deviations; `None`, the
    /// default: [`super::fusion_shape::default_shape_prior`], 1e-4 when the fusion scan has skin
    /// points and its start lies within the shape space, 0 all cloth). Under loose cloth no
    /// data reach the body, and with skin holding the rest the shape space's extrapolation
    /// sets the legs and torso (the t-shirt's thighs 5 mm too wide); a weak prior picks the
    /// likelier of the bodies the scans allow. All cloth, the body already sits inside the
    /// scans and the prior made it worse.
    /// The paper's Eq. 7 has none (`Some(0.0)`); measured in `docs/pipeline.md`.
    pub shape_prior: Option<f64>,
    /// Scale s (metres) of the skin points' consistency weight in Eq. 7 (not in the paper;
    /// 0: off). A skin point of the fusion scan weighs `s^2 / (s^2 + var)` times its area
    /// weight, `var` the variance of its vertex's unposed position over the frames
    /// ([`super::fusion_shape::skin_consistency_weight`]). Skin that the frames' poses unpose
    /// inconsistently (forearms and head under a loose t-shirt: 8 and 4 mm spread, against 3.5
    /// and 3 in the soccer outfit) then pulls beta less; left at full weight it set the legs
    /// under loose trousers through the shape space (shins 20 mm short, thighs 20 mm long).
    /// 2 mm by default (`docs/pipeline.md`).
    pub skin_consistency: f64,
    /// Whether Eq. 7 fits beta or holds the per-frame fits' typical shape ([`FusionBeta`]; not in
    /// the paper when held). In the canonical pose nothing shows where legs in trousers bend:
    /// with skin only on the head and arms, the shape space carries their fit into the legs
    /// (the t-shirt's knee joints 18 mm low, thigh +16 mm, shin -14 mm). The per-frame fits see
    /// the legs bend in each frame's pose and stand on the floor, and their shape has the
    /// proportions (a deep squat's compressed bodies aside, which the typical shape leaves
    /// out). Where the legs show skin, Eq. 7 sees them and improves on that shape.
    /// `Auto` by default (`docs/pipeline.md`).
    pub beta: FusionBeta,
    /// What a fitted (not held) fusion shape must meet against the fusion scan in the canonical
    /// pose ([`super::fusion_shape::FusionShape::agreement`]; section 4.1's limits by default);
    /// one that fails is fitted again with beta held (not in the paper). Without a shape prior
    /// only the data hold beta, and on a skirt's filled alignments it ran off to 5e4 standard
    /// deviations: a body hundreds of metres wide.
    pub acceptance: AgreementLimits,
}

impl FusionOptions {
    /// lambda_fit of Eq. 7: `fit_weight`, or by default [`FUSION_FIT_WEIGHT_WITH_SKIN`] where
    /// the fusion scan has skin points (the paper's value for wide clothing) and `weights_fit`
    /// (the paper's 3) where it has none. The fusion points are weighted by area, which gives
    /// the loose cloth of the torso and legs more weight than the model's dense face and hands
    /// had; with skin holding the body, lambda_fit 3 swelled it towards the cloth. All cloth,
    /// E_fit is the only term that draws the body to the scan, and at 1 the outside term
    /// pressed it inside (the six 12 x 40k sequences: 4.44 -> 3.51 mm at 3; `docs/pipeline.md`).
    pub fn fit_weight_for(&self, has_skin: bool, weights_fit: f64) -> f64 {
        fit_weight_by_skin(
            self.fit_weight,
            has_skin,
            FUSION_FIT_WEIGHT_WITH_SKIN,
            weights_fit,
        )
    }
}

impl Default for FusionOptions {
    fn default() -> Self {
        Self {
            shape_points: 20_000,
            shape_solver: SolverOptions {
                max_iterations: 15,
                ..SolverOptions::default()
            },
            subsample: 60_000,
            subsample_solver: SolverOptions {
                max_iterations: 10,
                relative_tolerance: 1e-3,
                ..SolverOptions::default()
            },
            full_solver: SolverOptions {
                max_iterations: 5,
                relative_tolerance: 5e-4,
                ..SolverOptions::default()
            },
            refine_rounds: 1,
            fit_weight: None,
            shape_prior: None,
            skin_consistency: SKIN_CONSISTENCY,
            beta: FusionBeta::Auto,
            acceptance: AgreementLimits::default(),
        }
    }
}

/// Eq. 8 per frame: the pose alone on the fusion shape first, then T_Est^k and theta_k coupled
/// to T_Fu on a subsample, then on every point.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackingOptions {
    /// lambda_cpl of Eq. 8 relative to the pipeline's lambda_cpl: how firmly the detailed
    /// shapes hold to T_Fu (1, the paper's single lambda_cpl, by default).
    pub coupling_scale: f64,
    /// Whether theta and the translation stay free with `T_Est^k` after the pose-only step
    /// (Eq. 8 as written); off by default, see `super::tracking`.
    pub free_pose: bool,
    /// Points of the pose-only start.
    pub pose_points: usize,
    /// Its solver limits.
    pub pose_solver: SolverOptions,
    /// Points of the free-form subsample (0: none).
    pub subsample: usize,
    /// Its solver limits.
    pub subsample_solver: SolverOptions,
    /// Solver limits on every point.
    pub full_solver: SolverOptions,
    /// What a tracked body must meet against its frame's scan ([`TrackedFrame::agreement`](super::TrackedFrame),
    /// section 4.1's limits by default; not in the paper). A body that fails gives way to the
    /// fallback body where that lies nearer the scan ([`super::tracking::Tracking`]: the frame is
    /// then [`super::FrameStatus::TrackingFailed`]), and is kept with a warning otherwise.
    pub acceptance: AgreementLimits,
    /// Scan points (spatially even) of that check.
    pub check_points: usize,
}

impl Default for TrackingOptions {
    fn default() -> Self {
        Self {
            coupling_scale: 1.0,
            free_pose: false,
            pose_points: 10_000,
            pose_solver: SolverOptions {
                max_iterations: 6,
                relative_tolerance: 1e-3,
                ..SolverOptions::default()
            },
            subsample: 30_000,
            subsample_solver: SolverOptions {
                max_iterations: 4,
                relative_tolerance: 1e-3,
                ..SolverOptions::default()
            },
            full_solver: SolverOptions {
                max_iterations: 3,
                relative_tolerance: 5e-4,
                ..SolverOptions::default()
            },
            acceptance: AgreementLimits::default(),
            check_points: 3000,
        }
    }
}

/// Applies `--weights` overrides such as `skin=100,outside=100,fit=3,coupling=1,prior=0.01`
/// (keys: skin, outside, fit, coupling or cpl, prior, shape_prior, shape_bound, floor,
/// foot_flat) to `weights`.
pub fn parse_weight_overrides(spec: &str, weights: &mut Weights) -> Result<(), String> {
    for item in spec.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let (key, value) = item
            .split_once('=')
            .ok_or_else(|| format!("--weights: {item:?} is not KEY=VALUE"))?;
        let value: f64 = value
            .trim()
            .parse()
            .map_err(|_| format!("--weights: {value:?} is not a number"))?;
        if !(value.is_finite() && value >= 0.0) {
            return Err(format!("--weights: {key} must be finite and >= 0"));
        }
        let slot = match key.trim().to_ascii_lowercase().as_str() {
            "skin" => &mut weights.skin,
            "outside" => &mut weights.outside,
            "fit" => &mut weights.fit,
            "coupling" | "cpl" => &mut weights.coupling,
            "prior" => &mut weights.prior,
            "shape_prior" | "shape" => &mut weights.shape_prior,
            "shape_bound" => &mut weights.shape_bound,
            "floor" => &mut weights.floor,
            "foot_flat" | "flat" => &mut weights.foot_flat,
            other => {
                return Err(format!(
                    "--weights: unknown key {other:?} (skin, outside, fit, coupling, prior, shape_prior, shape_bound, floor, foot_flat)"
                ))
            }
        };
        *slot = value;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fusion_beta_is_held_where_skin_shows_but_not_on_the_legs() {
        let auto = FusionBeta::Auto;
        assert!(auto.holds(true, 0.0));
        assert!(auto.holds(true, LEG_SKIN_FOR_FITTED_BETA * 0.99));
        assert!(!auto.holds(true, LEG_SKIN_FOR_FITTED_BETA));
        assert!(!auto.holds(false, 0.0), "all cloth: fitted");
        assert!(FusionBeta::Poses.holds(false, 1.0));
        assert!(!FusionBeta::Fitted.holds(true, 0.0));
        assert_eq!(auto.given_alignments(true), FusionBeta::Poses);
        assert_eq!(auto.given_alignments(false), auto);
        assert_eq!(
            FusionBeta::Fitted.given_alignments(true),
            FusionBeta::Fitted
        );
        assert_eq!(FusionOptions::default().beta, FusionBeta::Auto);
        for b in [FusionBeta::Auto, FusionBeta::Fitted, FusionBeta::Poses] {
            assert_eq!(b.name().parse::<FusionBeta>(), Ok(b));
        }
        let err = "free".parse::<FusionBeta>().unwrap_err();
        assert!(err.contains("\"free\"") && err.contains("expected auto, fitted or poses"));
    }

    #[test]
    fn restarts_start_from_the_previous_facing_with_their_own_budget() {
        let model = crate::model::default_model::default_model();
        let mut previous = FitState::rest(model);
        previous.pose.rotations[0] = glam::DVec3::new(0.0, 1.2, 0.0);
        let options = AlignmentOptions {
            restart_facings: 3,
            restart_coarse_iterations: 7,
            ..AlignmentOptions::default()
        };
        let init = options.restart_init(&previous);
        assert_eq!(init.yaw_hypotheses, 3);
        assert!((init.yaw_offset - 1.2).abs() < 1e-12);
        assert_eq!(init.coarse_iterations, 7);
        assert_eq!(
            init.hypothesis_points,
            InitOptions::default().hypothesis_points
        );
        let none = AlignmentOptions {
            restart_facings: 0,
            ..AlignmentOptions::default()
        };
        assert_eq!(none.restart_init(&previous).yaw_hypotheses, 1);
        assert_eq!(
            AlignmentOptions::default().restart_coarse_iterations,
            InitOptions::default().coarse_iterations
        );
    }

    #[test]
    fn the_restart_runs_unless_it_lost_clearly_and_the_start_holds() {
        let helping = Restart::WhileItHelps { energy_ratio: 1.02 };
        let never_poor = |_: &AgreementLimits| -> Result<bool, FitError> {
            panic!("only WhenPoor measures the agreement")
        };
        let record = |kind, restart_energy| StartRecord {
            kind,
            energy: 1.0,
            restart_energy,
        };
        let wanted = |r: &Restart, previous, energy| r.wanted(previous, energy, never_poor);
        use AlignmentStart::*;
        // After a start that was not the fit from the frame before: always.
        for kind in [Initialised, Restarted, Recovered, Reinitialised] {
            assert!(
                wanted(&helping, record(kind, Some(0.9)), 0.5).unwrap(),
                "{kind:?}"
            );
        }
        // After a restart that lost by a hair: still.
        let narrow = record(PreviousOverRestart, Some(1.02));
        assert!(wanted(&helping, narrow, 0.5).unwrap());
        // After a clear loss or a skipped restart: only when the start energy rises by over 2 %.
        for previous in [
            record(PreviousOverRestart, Some(1.03)),
            record(Previous, None),
        ] {
            assert!(!wanted(&helping, previous, 1.0).unwrap());
            assert!(!wanted(&helping, previous, 1.02).unwrap());
            assert!(wanted(&helping, previous, 1.03).unwrap());
            assert!(wanted(&helping, previous, f64::NAN).unwrap());
            assert!(wanted(&Restart::Always, previous, 0.5).unwrap());
            assert!(!wanted(&Restart::Never, previous, 9.0).unwrap());
        }
        // A lost restart without its energy on record is not taken as a clear loss.
        assert!(wanted(&helping, record(PreviousOverRestart, None), 1.0).unwrap());
        let limits = AgreementLimits {
            max_median_distance: 0.006,
            min_coverage: 0.95,
            near: 0.03,
            min_joint_coverage: 0.0,
        };
        let poor = Restart::WhenPoor(limits);
        let skipped = record(Previous, None);
        assert!(poor.wanted(skipped, 1.0, |l| Ok(*l == limits)).unwrap());
        assert!(!poor.wanted(skipped, 9.0, |_| Ok(false)).unwrap());
        let mut options = PipelineOptions::default();
        assert_eq!(options.alignment.restart, helping);
        options.alignment.restart = Restart::WhileItHelps { energy_ratio: 0.9 };
        assert!(options.validate().is_err());
    }

    #[test]
    fn weight_overrides() {
        let mut w = Weights::default();
        parse_weight_overrides("fit=1, cpl=2,prior=0.1", &mut w).unwrap();
        assert_eq!((w.fit, w.coupling, w.prior, w.skin), (1.0, 2.0, 0.1, 100.0));
        assert_eq!(w.shape_bound, 0.0, "the shape bound is off by default");
        parse_weight_overrides("shape_bound=1", &mut w).unwrap();
        assert_eq!(w.shape_bound, 1.0);
        for bad in ["fit", "fit=x", "speed=3", "fit=-1"] {
            assert!(parse_weight_overrides(bad, &mut w).is_err(), "{bad}");
        }
        assert!(PipelineOptions::default().validate().is_ok());
        let mut o = PipelineOptions::default();
        o.pose_guard.slack = f64::NAN;
        assert!(o.validate().unwrap_err().contains("pose guard"));
        let mut o = PipelineOptions::default();
        o.weights.foot_flat = -1.0;
        assert!(o.validate().unwrap_err().contains("foot_flat"));
        let mut o = PipelineOptions::default();
        o.floor_margin = Some(f64::INFINITY);
        assert!(o.validate().unwrap_err().contains("floor margin"));
        let mut o = PipelineOptions::default();
        o.alignment.shape_inertia = -0.5;
        assert!(o.validate().unwrap_err().contains("shape inertia"));
        let mut o = PipelineOptions::default();
        o.fusion.fit_weight = Some(f64::NAN);
        assert!(o.validate().unwrap_err().contains("fusion fit weight"));
        o.fusion.fit_weight = None;
        assert!(o.validate().is_ok());
        o.poses.fit_weight = Some(-0.3);
        assert!(o.validate().unwrap_err().contains("poses fit weight"));
        o.poses.fit_weight = None;
        assert!(o.validate().is_ok());
        // By default the pose fits pull lightly where skin holds the body and Eq. 7 at 1, both
        // at the other per-frame stages' weight without skin; a weight given holds for both.
        let defaults = [
            (
                o.poses.fit_weight_for(true, 3.0),
                POSES_FIT_WEIGHT_WITH_SKIN,
            ),
            (o.poses.fit_weight_for(false, 3.0), 3.0),
            (
                o.fusion.fit_weight_for(true, 3.0),
                FUSION_FIT_WEIGHT_WITH_SKIN,
            ),
            (o.fusion.fit_weight_for(false, 3.0), 3.0),
        ];
        for (weight, expected) in defaults {
            assert_eq!(weight, expected);
        }
        for has_skin in [true, false] {
            assert_eq!(fit_weight_by_skin(Some(0.5), has_skin, 1.0, 3.0), 0.5);
        }
        o.fusion.shape_prior = Some(-1e-4);
        assert!(o.validate().unwrap_err().contains("fusion shape prior"));
        o.fusion.shape_prior = None;
        assert!(o.validate().is_ok());
        for bad in [-1e-3, f64::INFINITY] {
            o.fusion.skin_consistency = bad;
            assert!(o
                .validate()
                .unwrap_err()
                .contains("fusion skin consistency"));
        }
        o.fusion.skin_consistency = 0.0;
        assert!(o.validate().is_ok());
        for ratio in [0.5, f64::NAN] {
            let mut o = PipelineOptions::default();
            o.alignment.recovery = Some(Recovery {
                energy_ratio: ratio,
                ..Recovery::default()
            });
            assert!(
                o.validate().unwrap_err().contains("energy ratio"),
                "{ratio}"
            );
        }
        o.alignment.recovery = None;
        assert!(o.validate().is_ok());
        o.tracking.coupling_scale = -1.0;
        assert!(o.validate().unwrap_err().contains("tracking coupling"));
    }
}
