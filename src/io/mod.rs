//! Reading and writing scans: the PLY format, frame sequences, and unit / up-axis conventions.

pub mod convention;
pub mod ply;
pub mod sequence;
