//! The bytes of a synthetic sequence's files, BUFF-like (section 5.2): binary PLY in millimetres
//! with +Y up, scans named `<outfit>_<motion>.<frame:06>.ply`, and the ground truth in `gt/`.
//! Everything here returns bytes; the command line writes them (no file system in the core).

use crate::io::ply::{write_ply_to_vec, Format, PlyMesh};
use crate::synth::scanner::ScanFrame;
use glam::{DVec3, Vec3};

/// Metres to the files' millimetres.
pub const MM: f64 = 1000.0;

/// Magic bytes opening a label file.
pub const LABELS_MAGIC: &[u8; 8] = b"BFLABEL1";

fn mm(p: &DVec3) -> Vec3 {
    (*p * MM).as_vec3()
}

/// A scan frame as a binary little-endian PLY (positions in mm, normals, colours; faces in
/// mesh mode).
pub fn scan_ply(scan: &ScanFrame, comment: &str) -> Vec<u8> {
    let mesh = PlyMesh {
        positions: scan.positions.iter().map(mm).collect(),
        normals: Some(scan.normals.iter().map(|n| n.as_vec3()).collect()),
        colors: Some(
            scan.colours
                .iter()
                .map(|c| [c[0], c[1], c[2], 255])
                .collect(),
        ),
        triangles: scan.triangles.clone(),
    };
    write_ply_to_vec(
        &mesh,
        Format::BinaryLittleEndian,
        &[comment, "units mm, +Y up"],
    )
    .expect("a scan is always writable")
}

/// A body mesh (metres) as a binary PLY in mm.
pub fn body_ply(vertices: &[DVec3], triangles: &[[u32; 3]], comment: &str) -> Vec<u8> {
    let mesh = PlyMesh {
        positions: vertices.iter().map(mm).collect(),
        triangles: triangles.to_vec(),
        ..Default::default()
    };
    write_ply_to_vec(
        &mesh,
        Format::BinaryLittleEndian,
        &[comment, "units mm, +Y up"],
    )
    .expect("a body mesh is always writable")
}

/// The label file of a scan: the magic `BFLABEL1`, the point count (u32 little-endian), a
/// reserved u32 (0), then one label byte per point (0 skin, 1 cloth, 2 floor, 3 outlier), then
/// one garment byte per point (0 none, `g` the truth file's garment `g`), in the scan's order.
pub fn labels_bin(scan: &ScanFrame) -> Vec<u8> {
    let n = scan.labels.len();
    let mut out = Vec::with_capacity(16 + 2 * n);
    out.extend_from_slice(LABELS_MAGIC);
    out.extend_from_slice(&(n as u32).to_le_bytes());
    out.extend_from_slice(&0u32.to_le_bytes());
    out.extend_from_slice(&scan.labels);
    out.extend_from_slice(&scan.garments);
    out
}

/// Reads a label file back: (labels, garments), or why it is malformed.
pub fn read_labels(bytes: &[u8]) -> Result<(Vec<u8>, Vec<u8>), String> {
    if bytes.len() < 16 || &bytes[..8] != LABELS_MAGIC {
        return Err("not a label file (no BFLABEL1 header)".into());
    }
    let n = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize;
    if bytes.len() != 16 + 2 * n {
        return Err(format!(
            "header says {n} points but the file has {} bytes (expected {})",
            bytes.len(),
            16 + 2 * n
        ));
    }
    Ok((bytes[16..16 + n].to_vec(), bytes[16 + n..].to_vec()))
}
