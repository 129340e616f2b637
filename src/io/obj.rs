//! A Wavefront OBJ writer for triangle meshes (positions, optional normals), readable by any
//! mesh tool.

use glam::Vec3;
use std::io::{self, Write};

/// Writes `positions` and 0-based `triangles` (and `normals`, one per position, if given) as OBJ
/// text with one `#` comment line per entry of `comments`.
pub fn write_obj<W: Write>(
    positions: &[Vec3],
    normals: Option<&[Vec3]>,
    triangles: &[[u32; 3]],
    comments: &[&str],
    writer: W,
) -> io::Result<()> {
    let n = positions.len();
    if normals.is_some_and(|v| v.len() != n) {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            "one normal per position",
        ));
    }
    if let Some(t) = triangles
        .iter()
        .find(|t| t.iter().any(|&i| i as usize >= n))
    {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("triangle {t:?} indexes past {n} positions"),
        ));
    }
    let mut w = io::BufWriter::new(writer);
    for c in comments {
        writeln!(w, "# {}", c.replace(['\n', '\r'], " "))?;
    }
    for p in positions {
        writeln!(w, "v {} {} {}", p.x, p.y, p.z)?;
    }
    if let Some(normals) = normals {
        for v in normals {
            writeln!(w, "vn {} {} {}", v.x, v.y, v.z)?;
        }
        for t in triangles {
            let [a, b, c] = t.map(|i| i + 1);
            writeln!(w, "f {a}//{a} {b}//{b} {c}//{c}")?;
        }
    } else {
        for t in triangles {
            writeln!(w, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1)?;
        }
    }
    w.flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_one_based_faces_and_rejects_bad_indices() {
        let p = [Vec3::ZERO, Vec3::X, Vec3::Y];
        let mut out = Vec::new();
        write_obj(&p, None, &[[0, 1, 2]], &["test"], &mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        assert!(text.starts_with("# test\nv 0 0 0\nv 1 0 0\n"));
        assert!(text.ends_with("f 1 2 3\n"));
        let mut out = Vec::new();
        write_obj(&p, Some(&p), &[[0, 1, 2]], &[], &mut out).unwrap();
        assert!(String::from_utf8(out)
            .unwrap()
            .ends_with("f 1//1 2//2 3//3\n"));
        assert!(write_obj(&p, None, &[[0, 1, 3]], &[], Vec::new()).is_err());
    }
}
