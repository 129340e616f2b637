//! The body model of section 3: `M(beta, theta) = W(T(beta, theta), J(beta), theta, W)` (Eq. 1),
//! `T = T_mu + B_s(beta) + B_p(theta)` (Eq. 2), with analytic Jacobians, unposing, a pose prior
//! (Eq. 6) and coupling weights (Eq. 5).
//!
//! Frame: metres, +Y up, right-handed, body facing +Z, the body's left at +X. A pose is one
//! axis-angle rotation per joint relative to the rest pose (the model's own: A-pose for the
//! default model, T-pose for SMPL) plus a translation. Numerics are `f64`; bulk storage is `f32`.
//!
//! One file per stage: [`shape`] (Eq. 2's `B_s`, `J(beta)`), [`pose_correctives`] (`B_p`),
//! [`rotation`] (Rodrigues), [`kinematics`] (the tree), [`skinning`] (LBS, [`PosedBody`]),
//! [`jacobian`], [`unpose`], [`prior`] (Eq. 6); models come from [`default_model`] (embedded),
//! [`glb`] (model files) and [`smpl_npz`] (a user's SMPL file).

pub mod body_model;
pub mod default_model;
mod error;
pub mod glb;
pub mod jacobian;
pub mod kinematics;
pub mod normals;
mod npy;
pub mod parts;
pub mod pose_correctives;
pub mod presets;
pub mod prior;
pub mod rotation;
pub mod shape;
pub mod skeleton;
pub mod skin_weights;
pub mod skinning;
pub mod smpl_npz;
pub mod synthetic;
pub mod unpose;

pub use body_model::{BodyModel, BodyModelData};
pub use error::ModelError;
pub use jacobian::{BodyJacobian, ParamLayout};
pub use kinematics::Pose;
pub use parts::Part;
pub use prior::PosePrior;
pub use skeleton::{JointMask, Skeleton};
pub use skin_weights::SkinWeights;
pub use skinning::{PosedBody, Template};

/// Loads a model file by content: a bodyfuse model `.glb` or an SMPL-layout `.npz`.
pub fn load_model(bytes: &[u8]) -> Result<BodyModel, ModelError> {
    if bytes.starts_with(b"glTF") {
        glb::read_model(bytes)
    } else if bytes.starts_with(b"PK") {
        smpl_npz::read_smpl_npz(bytes)
    } else {
        Err(ModelError::Format(
            "expected a .glb body model or an SMPL .npz archive".into(),
        ))
    }
}
