//! What bodyfuse writes for people and other tools: body instances and fit results as PLY, OBJ
//! and glb files.

pub mod body_export;
pub mod result_glb;
