//! The error type of everything that builds or loads a body model.

/// Why a body model could not be built or loaded. Every malformed input ends here, never in a panic.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The glTF / glb container itself is unreadable (not glb, bad JSON, failed validation).
    #[error("not a readable glTF binary: {0}")]
    Gltf(String),
    /// A valid glTF file that is not a bodyfuse body model, or one with inconsistent contents.
    #[error("not a bodyfuse body model: {0}")]
    Format(String),
    /// An `.npz` archive that is not a usable SMPL-layout model.
    #[error("not a usable SMPL-layout .npz model: {0}")]
    Npz(String),
    /// Model arrays whose sizes or values do not fit together.
    #[error("invalid body model: {0}")]
    Invalid(String),
}

/// Shorthand for building a [`ModelError::Invalid`] with a formatted message.
macro_rules! invalid {
    ($($arg:tt)*) => { $crate::model::ModelError::Invalid(format!($($arg)*)) };
}
pub(crate) use invalid;
