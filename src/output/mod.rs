//! What bodyfuse writes for people and other tools: body instances and fit results as PLY, OBJ
//! and glb files. Everything returns bytes (usable in the browser's export); the command line
//! writes them.
//!
//! [`body_export`] (a model instance), [`result_glb`] (the animated fusion shape), and the `fit`
//! output folder ([`fit_folder`]): [`frame_mesh`] (bodies and alignments in the input's frame),
//! [`fusion_scan_ply`], [`result_json`].

pub mod body_export;
pub mod fit_folder;
pub mod frame_mesh;
pub mod fusion_scan_ply;
pub mod result_glb;
pub mod result_json;

pub use fit_folder::{fit_output_files, OutputFile};
