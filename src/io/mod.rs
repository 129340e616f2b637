//! Reading and writing scans: the PLY format, frame sequences, and unit / up-axis conventions.

pub mod body_export;
pub mod convention;
pub mod obj;
pub mod ply;
pub mod scan;
pub mod sequence;
