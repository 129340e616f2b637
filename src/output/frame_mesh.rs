//! A body mesh of the fit (a posed detailed body of Eq. 8, a posed cloth alignment of section
//! 4.2, the fusion shape of Eq. 7) as PLY bytes in the input's frame and units: positions mapped
//! back with the sequence's convention, vertex normals rotated with them.

use crate::io::convention::Convention;
use crate::io::ply::{write_ply_to_vec, Format, PlyMesh};
use crate::model::normals::vertex_normals;
use crate::pipeline::input::to_file;
use glam::DVec3;

/// The binary PLY of `vertices` (internal frame: metres, +Y up) with `triangles`, written in
/// `convention`'s units and up axis, with vertex normals and `comments`.
pub fn mesh_ply(
    vertices: &[DVec3],
    triangles: &[[u32; 3]],
    convention: &Convention,
    comments: &[&str],
) -> Result<Vec<u8>, String> {
    let normals = vertex_normals(vertices, triangles);
    let mesh = PlyMesh {
        positions: vertices.iter().map(|&p| to_file(convention, p)).collect(),
        normals: Some(
            normals
                .iter()
                .map(|n| convention.up.from_y_up(n.as_vec3()))
                .collect(),
        ),
        colors: None,
        triangles: triangles.to_vec(),
    };
    let units = units_comment(convention);
    let mut all: Vec<&str> = comments.to_vec();
    all.push(&units);
    write_ply_to_vec(&mesh, Format::BinaryLittleEndian, &all).map_err(|e| e.to_string())
}

/// The comment line naming a file's units and up axis.
pub fn units_comment(convention: &Convention) -> String {
    format!("units {}, +{} up", convention.units, convention.up)
}
