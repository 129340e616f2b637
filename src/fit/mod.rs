//! The single-frame fit of section 4.1 and the solver every later stage reuses (sections 4.2,
//! 4.3): `E = l_skin E_skin + l_outside E_outside + l_fit E_fit + l_cpl E_cpl + l_prior E_prior`
//! over the free-form template T_Est, beta, theta and translation, minimised by a dogleg trust
//! region on sparse Gauss-Newton normal equations, with an automatic initialisation.
//!
//! One file per job: whether a body explains a scan ([`agreement`]), the penalties ([`robust`]), the scan ([`scan`]), the skin weight g
//! ([`skin_weight`]), one file per term ([`skin_term`], [`outside_term`], [`fit_term`],
//! [`coupling_term`], [`prior_term`], [`floor_term`], [`foot_flat_term`] and the shoes it allows for
//! ([`footwear`]), the initialisation's
//! [`model_to_scan_term`]; the point terms share [`point_term`]), the data pass
//! ([`correspondences`]), the posed-vertex system ([`vertex_system`]), the unknowns
//! ([`variables`]), the normal equations ([`normal_equations`]), the sparse Cholesky
//! ([`linear_solver`]), the iteration ([`solver`]), the floor under the scan ([`floor_plane`]),
//! the initialisation ([`init`]), the public
//! entry ([`single_frame`]) and [`progress`].
//! `docs/fitting.md` gives the normalisation, the scales and the measured figures.

pub mod agreement;
pub mod correspondences;
pub mod coupling_term;
pub mod energy;
pub mod error;
pub mod fit_term;
pub mod floor_plane;
pub mod floor_term;
pub mod foot_flat_term;
pub mod footwear;
pub mod init;
pub mod linear_solver;
pub mod model_to_scan_term;
pub mod normal_equations;
pub mod objective;
pub mod outside_term;
pub mod point_term;
pub mod prior_term;
pub mod progress;
pub mod robust;
pub mod scan;
pub mod single_frame;
pub mod skin_term;
pub mod skin_weight;
pub mod solver;
pub mod synthetic_scan;
pub mod variables;
pub mod vertex_system;

pub use agreement::{AgreementLimits, ScanAgreement};
pub use energy::Energies;
pub use error::FitError;
pub use floor_plane::{detect_floor, FloorOptions, FloorPlane};
pub use footwear::Footwear;
pub use init::{facing_yaw, initialise, InitOptions, InitReport};
pub use model_to_scan_term::coverage_allowance;
pub use objective::{CouplingTarget, DataNormalisation, Objective, RobustScales, Weights};
pub use progress::{FitEvent, FitStage, IterationReport, IterationTimings, NoProgress, Progress};
pub use scan::{FitScan, PointLabel};
pub use single_frame::{
    decide_footwear, fit_from_state, fit_single_frame, floor_below_scan, SingleFrameFit,
    SingleFrameOptions,
};
pub use skin_weight::SkinWeightOptions;
pub use solver::{minimize, Problem, SolverOptions, StageReport, StopReason, Workspace};
pub use variables::{FitState, FreeVariables, UnknownLayout};
