//! The PLY polygon file format (Turk 1994): a header-driven reader for every variant scanners
//! write, and a writer (binary little-endian by default, ascii or big-endian) whose output reads
//! back exactly.
//!
//! - [`read_ply`] takes the whole file as bytes (no file system: it runs in wasm as is) and
//!   returns a [`PlyFile`]: the [`Header`], the [`PlyMesh`] and [`PlyWarning`]s for what it
//!   dropped (NaN vertices, short faces, trailing bytes...). Malformed input is a [`PlyError`]
//!   with a [`PlyErrorKind`], the byte offset, and the line for text; it never panics, and counts
//!   that the file cannot hold are rejected before anything is allocated for them.
//! - [`write_ply`] / [`write_ply_to_vec`] write a mesh in any [`Format`].
//!
//! Reading: `ascii`, `binary_little_endian` and `binary_big_endian` 1.0; every scalar type and
//! alias; lists with any integer count and index types. From the `vertex` element: `x y z`
//! (required), `nx ny nz`, `red green blue [alpha]` (or `diffuse_*`); from the `face` element:
//! `vertex_indices` (or `vertex_index`), fan-triangulated. Other elements and properties are
//! skipped. Binary elements without lists are decoded at precomputed fixed offsets.
//!
//! ```
//! use bodyfuse::io::ply::{read_ply, write_ply_to_vec, Format, PlyMesh};
//! use glam::Vec3;
//!
//! let mesh = PlyMesh {
//!     positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
//!     triangles: vec![[0, 1, 2]],
//!     ..Default::default()
//! };
//! let bytes = write_ply_to_vec(&mesh, Format::BinaryLittleEndian, &["made by bodyfuse"])?;
//! assert_eq!(read_ply(&bytes)?.mesh, mesh);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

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
    /// in 0..1 are scaled to 0..255, `ushort` ones from 0..65535, other integers are clamped;
    /// alpha is 255 when the file has none).
    pub colors: Option<Vec<[u8; 4]>>,
    /// Triangles (polygons are fan-triangulated), indices into `positions`.
    pub triangles: Vec<[u32; 3]>,
}
