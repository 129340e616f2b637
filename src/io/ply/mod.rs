//! The PLY polygon file format (Turk 1994): a header-driven reader for every variant scanners
//! write, and a writer (binary little-endian by default, or ascii) whose output reads back exactly.

mod ascii;
mod binary;
mod decode;
mod error;
mod header;
mod read;
mod write;

pub use error::{PlyError, PlyErrorKind};
pub use header::{Element, Format, Header, Property, PropertyKind, ScalarType};
pub use read::{read_ply, PlyFile, PlyWarning};
pub use write::{write_ply, write_ply_to_vec};

use glam::Vec3;

/// The geometry bodyfuse uses from a PLY file: a point cloud, or a mesh when `triangles` is not
/// empty. Attributes are either absent or hold exactly one entry per position.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PlyMesh {
    /// Vertex positions, in the file's own units and axes.
    pub positions: Vec<Vec3>,
    /// Per-vertex normals (`nx ny nz`), when the file has them.
    pub normals: Option<Vec<Vec3>>,
    /// Per-vertex colours as RGBA bytes (`red green blue [alpha]` or `diffuse_*`; float colours
    /// in 0..1 are scaled to 0..255; alpha is 255 when the file has none).
    pub colors: Option<Vec<[u8; 4]>>,
    /// Triangles (polygons are fan-triangulated), indices into `positions`.
    pub triangles: Vec<[u32; 3]>,
}
