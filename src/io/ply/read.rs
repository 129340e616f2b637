//! `read_ply`: parse the header, check its counts against the file size, plan each element,
//! decode the body, then drop vertices that are not finite.

use super::binary::{self, BigEndian, LittleEndian};
use super::decode::{ElementPlan, FaceSink, Sinks, VertexLayout, VertexSink};
use super::error::{PlyError, PlyErrorKind};
use super::header::{count_lines, Format, Header, PropertyKind};
use super::{ascii, PlyMesh};
use std::fmt;

/// A PLY file as read: its header, the mesh bodyfuse uses, and what was dropped on the way.
#[derive(Clone, Debug, PartialEq)]
pub struct PlyFile {
    /// The parsed header, comments and `obj_info` lines included.
    pub header: Header,
    /// The vertices and triangles.
    pub mesh: PlyMesh,
    /// Data the reader dropped or could not use; empty for a clean file.
    pub warnings: Vec<PlyWarning>,
}

/// Something in a readable file that the reader dropped or ignored.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum PlyWarning {
    /// Vertices whose position had a NaN or infinite coordinate (depth sensors write them for
    /// missing samples) were removed and the faces re-indexed.
    NonFiniteVertices {
        /// How many vertices were removed.
        dropped: usize,
    },
    /// Triangles that used a removed non-finite vertex were removed.
    FacesWithDroppedVertices {
        /// How many triangles were removed.
        dropped: usize,
    },
    /// Faces with fewer than three indices were removed.
    ShortFaces {
        /// How many faces were removed.
        dropped: usize,
    },
    /// Normals with a NaN or infinite component were set to zero.
    NonFiniteNormals {
        /// How many normals were zeroed.
        count: usize,
    },
    /// Only part of an attribute's properties exist (say `nx ny` without `nz`); it was ignored.
    IncompleteAttribute {
        /// `"normals"` or `"colors"`.
        attribute: &'static str,
    },
    /// The `face` element has no `vertex_indices` / `vertex_index` list; it was ignored.
    NoFaceIndices,
    /// Bytes follow the last element.
    TrailingData {
        /// How many bytes.
        bytes: usize,
    },
}

impl fmt::Display for PlyWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlyWarning::NonFiniteVertices { dropped } => {
                write!(
                    f,
                    "dropped {dropped} vertices with NaN or infinite coordinates"
                )
            }
            PlyWarning::FacesWithDroppedVertices { dropped } => {
                write!(f, "dropped {dropped} triangles that used dropped vertices")
            }
            PlyWarning::ShortFaces { dropped } => {
                write!(f, "dropped {dropped} faces with fewer than 3 vertices")
            }
            PlyWarning::NonFiniteNormals { count } => {
                write!(f, "set {count} NaN or infinite normals to zero")
            }
            PlyWarning::IncompleteAttribute { attribute } => {
                write!(f, "ignored incomplete vertex {attribute}")
            }
            PlyWarning::NoFaceIndices => {
                write!(f, "ignored the face element: it has no vertex_indices list")
            }
            PlyWarning::TrailingData { bytes } => {
                write!(f, "ignored {bytes} bytes after the last element")
            }
        }
    }
}

/// Reads a PLY file (any format) from its bytes. Never panics: malformed input is a
/// [`PlyError`] naming the reason and where it was found.
pub fn read_ply(bytes: &[u8]) -> Result<PlyFile, PlyError> {
    let (header, body_start) = Header::parse(bytes)?;
    let body = &bytes[body_start..];
    let header_lines = count_lines(&bytes[..body_start]);
    let at_header_end = |(kind, message): (PlyErrorKind, String)| {
        PlyError::new(kind, body_start, Some(header_lines), message)
    };
    check_sizes(&header, body.len()).map_err(at_header_end)?;
    let mut warnings = Vec::new();
    let plan = plan(&header, &mut warnings).map_err(at_header_end)?;

    let mut sinks = Sinks {
        vertices: VertexSink::new(plan.layout, plan.vertex_count),
        faces: FaceSink::new(plan.face_count, plan.vertex_count),
    };
    let elements = &header.elements;
    let trailing = match header.format {
        Format::Ascii => ascii::read_body(
            body,
            body_start,
            header_lines + 1,
            elements,
            &plan.elements,
            &mut sinks,
        )?,
        Format::BinaryLittleEndian => binary::read_body::<LittleEndian>(
            body,
            body_start,
            elements,
            &plan.elements,
            &mut sinks,
        )?,
        Format::BinaryBigEndian => {
            binary::read_body::<BigEndian>(body, body_start, elements, &plan.elements, &mut sinks)?
        }
    };
    if trailing > 0 {
        warnings.push(PlyWarning::TrailingData { bytes: trailing });
    }
    if sinks.faces.short_faces > 0 {
        warnings.push(PlyWarning::ShortFaces {
            dropped: sinks.faces.short_faces,
        });
    }
    let mut mesh = PlyMesh {
        positions: sinks.vertices.positions,
        normals: sinks.vertices.normals,
        colors: sinks.vertices.colors,
        triangles: sinks.faces.triangles,
    };
    drop_non_finite(&mut mesh, &mut warnings);
    Ok(PlyFile {
        header,
        mesh,
        warnings,
    })
}

/// Rejects a header whose counts need more bytes than follow it, before anything sized by a
/// count is allocated. An element needs at least the size of its scalars and list counts in
/// binary, and at least two bytes (a digit and a separator) per property in ascii.
fn check_sizes(header: &Header, body_len: usize) -> Result<(), (PlyErrorKind, String)> {
    let ascii = header.format == Format::Ascii;
    // The last ascii value may end the file without a line break.
    let room = if ascii { body_len + 1 } else { body_len };
    let mut need: usize = 0;
    for e in &header.elements {
        let per: usize = if ascii {
            2 * e.properties.len()
        } else {
            e.properties
                .iter()
                .map(|p| match p.kind {
                    PropertyKind::Scalar(t) => t.size(),
                    PropertyKind::List { count, .. } => count.size(),
                })
                .sum()
        };
        let total = per.checked_mul(e.count).and_then(|n| n.checked_add(need));
        match total {
            Some(total) if total <= room => need = total,
            _ => {
                return Err((
                    PlyErrorKind::CountExceedsData,
                    format!(
                        "the header declares {} `{}` elements of at least {per} bytes each, more \
                         than the {body_len} bytes after the header can hold (truncated file?)",
                        e.count, e.name
                    ),
                ))
            }
        }
    }
    Ok(())
}

/// What to do with every element, and the checked counts the sinks reserve.
struct Plan {
    elements: Vec<ElementPlan>,
    layout: VertexLayout,
    vertex_count: usize,
    face_count: usize,
}

/// Finds the `vertex` and `face` elements (the first of each name) and plans every element.
fn plan(header: &Header, warnings: &mut Vec<PlyWarning>) -> Result<Plan, (PlyErrorKind, String)> {
    let missing = || {
        (
            PlyErrorKind::MissingProperty,
            "the file has no `vertex` element".to_owned(),
        )
    };
    let vi = header
        .elements
        .iter()
        .position(|e| e.name == "vertex")
        .ok_or_else(missing)?;
    let vertex = &header.elements[vi];
    if u32::try_from(vertex.count).is_err() {
        return Err((
            PlyErrorKind::CountExceedsData,
            format!(
                "{} vertices are more than 32-bit indices address",
                vertex.count
            ),
        ));
    }
    let (vertex_plan, layout) = ElementPlan::vertex(vertex, warnings)?;
    let mut vertex_plan = Some(vertex_plan);
    let fi = header.elements.iter().position(|e| e.name == "face");
    let mut face_plan = None;
    let mut face_count = 0;
    if let Some(fi) = fi {
        let face = &header.elements[fi];
        let indices = ["vertex_indices", "vertex_index"]
            .iter()
            .find_map(|name| face.property_index(name));
        match indices {
            Some(i) => {
                let property = &face.properties[i];
                match property.kind {
                    PropertyKind::List { item, .. } if item.is_integer() => {}
                    _ => {
                        return Err((
                            PlyErrorKind::BadHeader,
                            format!(
                                "face property `{}` is not a list of integers",
                                property.name
                            ),
                        ))
                    }
                }
                face_plan = Some(ElementPlan::face(face, i));
                face_count = face.count;
            }
            None => warnings.push(PlyWarning::NoFaceIndices),
        }
    }
    let elements = header
        .elements
        .iter()
        .enumerate()
        .map(|(i, e)| {
            let planned = if i == vi {
                vertex_plan.take()
            } else if Some(i) == fi {
                face_plan.take()
            } else {
                None
            };
            planned.unwrap_or_else(|| ElementPlan::skip(e))
        })
        .collect();
    Ok(Plan {
        elements,
        layout,
        vertex_count: vertex.count,
        face_count,
    })
}

/// Removes vertices with a non-finite position (re-indexing faces and dropping those that used
/// them) and zeroes non-finite normals, with a warning for each.
fn drop_non_finite(mesh: &mut PlyMesh, warnings: &mut Vec<PlyWarning>) {
    let bad = mesh.positions.iter().filter(|p| !p.is_finite()).count();
    if bad > 0 {
        let mut next = 0;
        let remap: Vec<u32> = mesh
            .positions
            .iter()
            .map(|p| {
                if p.is_finite() {
                    next += 1;
                    next - 1
                } else {
                    u32::MAX
                }
            })
            .collect();
        compact(&mut mesh.positions, &remap);
        if let Some(normals) = &mut mesh.normals {
            compact(normals, &remap);
        }
        if let Some(colors) = &mut mesh.colors {
            compact(colors, &remap);
        }
        let before = mesh.triangles.len();
        mesh.triangles.retain_mut(|t| {
            *t = t.map(|i| remap[i as usize]);
            !t.contains(&u32::MAX)
        });
        warnings.push(PlyWarning::NonFiniteVertices { dropped: bad });
        let dropped = before - mesh.triangles.len();
        if dropped > 0 {
            warnings.push(PlyWarning::FacesWithDroppedVertices { dropped });
        }
    }
    if let Some(normals) = &mut mesh.normals {
        let mut count = 0;
        for n in normals.iter_mut().filter(|n| !n.is_finite()) {
            *n = glam::Vec3::ZERO;
            count += 1;
        }
        if count > 0 {
            warnings.push(PlyWarning::NonFiniteNormals { count });
        }
    }
}

/// Keeps the items whose `remap` entry is not `u32::MAX`, in order.
fn compact<T: Copy>(items: &mut Vec<T>, remap: &[u32]) {
    let mut kept = 0;
    for (i, &r) in remap.iter().enumerate() {
        if r != u32::MAX {
            items[kept] = items[i];
            kept += 1;
        }
    }
    items.truncate(kept);
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn non_finite_vertices_are_dropped_and_faces_reindexed() {
        let mut mesh = PlyMesh {
            positions: vec![Vec3::ZERO, Vec3::NAN, Vec3::X, Vec3::Y, Vec3::Z],
            normals: Some(vec![Vec3::X, Vec3::X, Vec3::NAN, Vec3::Y, Vec3::Z]),
            colors: Some(vec![[0; 4], [1; 4], [2; 4], [3; 4], [4; 4]]),
            triangles: vec![[0, 1, 2], [0, 2, 3], [2, 3, 4]],
        };
        let mut warnings = Vec::new();
        drop_non_finite(&mut mesh, &mut warnings);
        assert_eq!(mesh.positions, [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z]);
        assert_eq!(mesh.colors.unwrap(), [[0; 4], [2; 4], [3; 4], [4; 4]]);
        assert_eq!(mesh.normals.unwrap()[1], Vec3::ZERO);
        assert_eq!(mesh.triangles, [[0, 1, 2], [1, 2, 3]]);
        assert_eq!(
            warnings,
            [
                PlyWarning::NonFiniteVertices { dropped: 1 },
                PlyWarning::FacesWithDroppedVertices { dropped: 1 },
                PlyWarning::NonFiniteNormals { count: 1 },
            ]
        );
    }

    #[test]
    fn reads_a_small_ascii_mesh() {
        let text = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\n\
                    property float y\nproperty float z\nelement face 1\n\
                    property list uchar int vertex_indices\nend_header\n\
                    0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";
        let file = read_ply(text.as_bytes()).unwrap();
        assert_eq!(file.mesh.positions.len(), 4);
        assert_eq!(file.mesh.triangles, [[0, 1, 2], [0, 2, 3]]);
        assert!(file.warnings.is_empty());
    }

    #[test]
    fn counts_beyond_the_file_are_rejected_before_decoding() {
        let text = "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\n\
                    property float x\nproperty float y\nproperty float z\nend_header\n";
        let e = read_ply(text.as_bytes()).unwrap_err();
        assert_eq!(e.kind(), PlyErrorKind::CountExceedsData);
        assert_eq!(e.offset(), text.len());
    }
}
