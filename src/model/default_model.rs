//! The embedded default body model (`assets/body_model.glb`, built from CC0 MakeHuman data by
//! `scripts/model/build_default_model.py`), compiled into the binary and the wasm package.

use super::glb::read_model;
use super::{BodyModel, ModelError};
use std::sync::OnceLock;

/// The embedded model file.
pub const DEFAULT_MODEL_GLB: &[u8] = include_bytes!("../../assets/body_model.glb");

/// The SHA-256 of [`DEFAULT_MODEL_GLB`] recorded when it was built (`assets/body_model.glb.sha256`).
pub const DEFAULT_MODEL_SHA256: &str = {
    let text = include_str!("../../assets/body_model.glb.sha256").as_bytes();
    let (hex, _) = text.split_at(64);
    match std::str::from_utf8(hex) {
        Ok(s) => s,
        Err(_) => panic!("assets/body_model.glb.sha256 must start with a hex digest"),
    }
};

/// Parses the embedded model (a fresh copy each call).
pub fn load_default_model() -> Result<BodyModel, ModelError> {
    read_model(DEFAULT_MODEL_GLB)
}

/// The embedded model, parsed once per process.
pub fn default_model() -> &'static BodyModel {
    static MODEL: OnceLock<BodyModel> = OnceLock::new();
    MODEL
        .get_or_init(|| load_default_model().expect("the embedded default model is valid (tested)"))
}
