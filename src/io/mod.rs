//! Reading and writing files: the PLY, OBJ and glb formats, frame sequences, and unit / up-axis
//! conventions. Nothing here knows about the body model.

pub mod convention;
pub mod glb;
pub mod obj;
pub mod ply;
pub mod scan;
pub mod sequence;
