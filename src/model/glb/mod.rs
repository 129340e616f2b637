//! The body model file format: glTF 2.0 binary (`.glb`) with the mesh, skin and shape morph
//! targets any viewer shows, and the rest in `extras.bodyfuse_body_model` (see
//! `docs/body-model-format.md`). Reading validates everything; writing produces files that read back.

mod accessor;
mod read;
pub(crate) mod skinned;
mod write;

pub use read::read_model;
pub use write::{write_model, Instance};

/// `extras` key of the model metadata.
pub const EXTRAS_KEY: &str = "bodyfuse_body_model";
/// `format` value of a bodyfuse body model.
pub const FORMAT_NAME: &str = "bodyfuse-body-model";
/// Format version this code reads and writes.
pub const FORMAT_VERSION: u32 = 1;
