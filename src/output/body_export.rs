//! Writes a body model instance (shape `beta`, pose `theta`, translation) as PLY, OBJ or glb.

use crate::io::obj::write_obj;
use crate::io::ply::{write_ply_to_vec, Format, PlyMesh};
use crate::model::glb::{write_model, Instance};
use crate::model::normals::vertex_normals;
use crate::model::{BodyModel, Pose, PosedBody, Template};
use glam::Vec3;

/// Output file kinds for a body instance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BodyFormat {
    /// Binary little-endian PLY of the posed mesh (positions and normals).
    Ply,
    /// Wavefront OBJ of the posed mesh.
    Obj,
    /// glTF binary: the whole model, skinned, with the instance's shape and pose applied.
    Glb,
}

impl BodyFormat {
    /// The format for a file name's extension (`.ply`, `.obj`, `.glb`), case-insensitive.
    pub fn from_path(path: &str) -> Option<Self> {
        let ext = path.rsplit_once('.')?.1.to_ascii_lowercase();
        match ext.as_str() {
            "ply" => Some(Self::Ply),
            "obj" => Some(Self::Obj),
            "glb" => Some(Self::Glb),
            _ => None,
        }
    }
}

/// The file bytes of `model` posed with `beta` and `pose` in `format`.
pub fn export_instance(
    model: &BodyModel,
    beta: &[f64],
    pose: &Pose,
    format: BodyFormat,
) -> std::io::Result<Vec<u8>> {
    if format == BodyFormat::Glb {
        let instance = Instance {
            beta: beta.to_vec(),
            pose: pose.clone(),
        };
        return Ok(write_model(model, Some(&instance)));
    }
    let posed = PosedBody::new(model, Template::Model, beta, pose);
    let tris = &model.data().triangles;
    let normals = vertex_normals(&posed.vertices, tris);
    let positions: Vec<Vec3> = posed.vertices.iter().map(|v| v.as_vec3()).collect();
    let normals: Vec<Vec3> = normals.iter().map(|v| v.as_vec3()).collect();
    let comment = format!(
        "bodyfuse body model {} {} (metres, +Y up)",
        model.data().name,
        model.data().version
    );
    match format {
        BodyFormat::Ply => {
            let mesh = PlyMesh {
                positions,
                normals: Some(normals),
                colors: None,
                triangles: tris.clone(),
            };
            write_ply_to_vec(&mesh, Format::BinaryLittleEndian, &[&comment])
        }
        _ => {
            let mut out = Vec::new();
            write_obj(&positions, Some(&normals), tris, &[&comment], &mut out)?;
            Ok(out)
        }
    }
}
