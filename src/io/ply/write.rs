//! The PLY writer: positions as `float`, optional normals as `float`, optional colours as
//! `uchar`, triangles as `list uchar int vertex_indices`, in any of the three formats. What it
//! writes reads back exactly with [`read_ply`](super::read_ply) (finite positions assumed).

use super::binary::{BigEndian, ByteOrder, LittleEndian};
use super::header::{Element, Format, Header, Property, PropertyKind, ScalarType};
use super::PlyMesh;
use glam::Vec3;
use std::io::{self, Write};

/// Bytes gathered before each `write_all`, so an unbuffered writer sees few large writes.
const CHUNK: usize = 1 << 16;

/// Writes `mesh` as a PLY file in `format`, with one `comment` line per entry of `comments`
/// (line breaks inside a comment become spaces).
///
/// The alpha channel is written only when some colour's alpha is not 255, so opaque meshes
/// get the `red green blue` layout most tools expect; the reader fills a missing alpha with 255,
/// so the round trip is exact either way. Ascii prints each `f32` in its shortest form that
/// parses back to the same value.
///
/// Fails with [`io::ErrorKind::InvalidInput`] (before writing anything) when an attribute does
/// not have one entry per position or a triangle index is out of range or above `i32::MAX`,
/// and with the writer's error when writing fails.
pub fn write_ply<W: Write>(
    mesh: &PlyMesh,
    format: Format,
    comments: &[&str],
    writer: W,
) -> io::Result<()> {
    validate(mesh)?;
    let alpha = mesh
        .colors
        .as_ref()
        .is_some_and(|c| c.iter().any(|c| c[3] != 255));
    let header = header(mesh, format, comments, alpha);
    let mut out = Chunked {
        buf: Vec::with_capacity(CHUNK + 256),
        out: writer,
    };
    out.buf.extend_from_slice(header.to_string().as_bytes());
    match format {
        Format::Ascii => write_ascii(mesh, alpha, &mut out)?,
        Format::BinaryLittleEndian => write_binary::<LittleEndian, W>(mesh, alpha, &mut out)?,
        Format::BinaryBigEndian => write_binary::<BigEndian, W>(mesh, alpha, &mut out)?,
    }
    out.finish()
}

/// [`write_ply`] into a new byte vector.
pub fn write_ply_to_vec(mesh: &PlyMesh, format: Format, comments: &[&str]) -> io::Result<Vec<u8>> {
    let mut bytes = Vec::new();
    write_ply(mesh, format, comments, &mut bytes)?;
    Ok(bytes)
}

/// Checks that `mesh` can be written as a file that reads back as the same mesh.
fn validate(mesh: &PlyMesh) -> io::Result<()> {
    let n = mesh.positions.len();
    let invalid = |message: String| Err(io::Error::new(io::ErrorKind::InvalidInput, message));
    if let Some(normals) = mesh.normals.as_ref().filter(|v| v.len() != n) {
        return invalid(format!("{} normals for {n} positions", normals.len()));
    }
    if let Some(colors) = mesh.colors.as_ref().filter(|v| v.len() != n) {
        return invalid(format!("{} colors for {n} positions", colors.len()));
    }
    let limit = n.min(i32::MAX as usize + 1);
    if let Some(t) = mesh
        .triangles
        .iter()
        .find(|t| t.iter().any(|&i| i as usize >= limit))
    {
        return invalid(format!(
            "triangle {t:?} indexes past {n} positions or above i32::MAX"
        ));
    }
    Ok(())
}

/// The header describing how `mesh` is written.
fn header(mesh: &PlyMesh, format: Format, comments: &[&str], alpha: bool) -> Header {
    let scalar = |name: &str, t: ScalarType| Property {
        name: name.to_owned(),
        kind: PropertyKind::Scalar(t),
    };
    let mut vertex: Vec<Property> = ["x", "y", "z"].map(|n| scalar(n, ScalarType::F32)).into();
    if mesh.normals.is_some() {
        vertex.extend(["nx", "ny", "nz"].map(|n| scalar(n, ScalarType::F32)));
    }
    if mesh.colors.is_some() {
        let channels: &[&str] = if alpha {
            &["red", "green", "blue", "alpha"]
        } else {
            &["red", "green", "blue"]
        };
        vertex.extend(channels.iter().map(|n| scalar(n, ScalarType::U8)));
    }
    let mut elements = vec![Element {
        name: "vertex".into(),
        count: mesh.positions.len(),
        properties: vertex,
    }];
    if !mesh.triangles.is_empty() {
        elements.push(Element {
            name: "face".into(),
            count: mesh.triangles.len(),
            properties: vec![Property {
                name: "vertex_indices".into(),
                kind: PropertyKind::List {
                    count: ScalarType::U8,
                    item: ScalarType::I32,
                },
            }],
        });
    }
    Header {
        format,
        elements,
        comments: comments.iter().map(|c| c.to_string()).collect(),
        obj_info: Vec::new(),
    }
}

/// A byte buffer handed to the writer in large pieces.
struct Chunked<W: Write> {
    buf: Vec<u8>,
    out: W,
}

impl<W: Write> Chunked<W> {
    /// Hands the buffer over once it is full.
    #[inline]
    fn spill(&mut self) -> io::Result<()> {
        if self.buf.len() >= CHUNK {
            self.out.write_all(&self.buf)?;
            self.buf.clear();
        }
        Ok(())
    }

    fn finish(mut self) -> io::Result<()> {
        self.out.write_all(&self.buf)?;
        self.out.flush()
    }
}

fn write_binary<O: ByteOrder, W: Write>(
    mesh: &PlyMesh,
    alpha: bool,
    out: &mut Chunked<W>,
) -> io::Result<()> {
    let channels = if alpha { 4 } else { 3 };
    let put_vec3 = |buf: &mut Vec<u8>, v: Vec3| {
        for c in v.to_array() {
            buf.extend_from_slice(&O::u32_bytes(c.to_bits()));
        }
    };
    for (i, &p) in mesh.positions.iter().enumerate() {
        put_vec3(&mut out.buf, p);
        if let Some(normals) = &mesh.normals {
            put_vec3(&mut out.buf, normals[i]);
        }
        if let Some(colors) = &mesh.colors {
            out.buf.extend_from_slice(&colors[i][..channels]);
        }
        out.spill()?;
    }
    for t in &mesh.triangles {
        out.buf.push(3);
        for &i in t {
            out.buf.extend_from_slice(&O::u32_bytes(i));
        }
        out.spill()?;
    }
    Ok(())
}

fn write_ascii<W: Write>(mesh: &PlyMesh, alpha: bool, out: &mut Chunked<W>) -> io::Result<()> {
    let channels = if alpha { 4 } else { 3 };
    for (i, &p) in mesh.positions.iter().enumerate() {
        let buf = &mut out.buf;
        put_floats(buf, p)?;
        if let Some(normals) = &mesh.normals {
            buf.push(b' ');
            put_floats(buf, normals[i])?;
        }
        if let Some(colors) = &mesh.colors {
            for c in &colors[i][..channels] {
                write!(buf, " {c}")?;
            }
        }
        buf.push(b'\n');
        out.spill()?;
    }
    for [a, b, c] in &mesh.triangles {
        writeln!(out.buf, "3 {a} {b} {c}")?;
        out.spill()?;
    }
    Ok(())
}

/// The three components of `v`, separated by spaces.
fn put_floats(buf: &mut Vec<u8>, v: Vec3) -> io::Result<()> {
    put_f32(buf, v.x)?;
    buf.push(b' ');
    put_f32(buf, v.y)?;
    buf.push(b' ');
    put_f32(buf, v.z)
}

/// `v` in the shortest decimal that parses back to it: plain notation for ordinary
/// magnitudes, exponent notation for tiny or huge ones (Rust prints both shortest-exact).
fn put_f32(buf: &mut Vec<u8>, v: f32) -> io::Result<()> {
    let a = v.abs();
    if a == 0.0 || (1e-5..1e16).contains(&a) || !a.is_finite() {
        write!(buf, "{v}")
    } else {
        write!(buf, "{v:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ascii(v: f32) -> String {
        let mut buf = Vec::new();
        put_f32(&mut buf, v).unwrap();
        String::from_utf8(buf).unwrap()
    }

    #[test]
    fn floats_print_short_and_exact() {
        assert_eq!(ascii(0.1), "0.1");
        assert_eq!(ascii(1234.5), "1234.5");
        assert_eq!(ascii(1e-7), "1e-7");
        assert_eq!(ascii(3e20), "3e20");
        for v in [
            f32::MIN_POSITIVE,
            f32::MAX,
            -f32::MAX,
            1e-45,
            0.3,
            -0.0,
            16777217.0,
        ] {
            assert_eq!(
                ascii(v).parse::<f32>().unwrap().to_bits(),
                v.to_bits(),
                "{v}"
            );
        }
    }

    #[test]
    fn header_has_alpha_only_when_needed() {
        let mut mesh = PlyMesh {
            positions: vec![Vec3::ZERO; 3],
            colors: Some(vec![[1, 2, 3, 255]; 3]),
            triangles: vec![[0, 1, 2]],
            ..Default::default()
        };
        let text =
            String::from_utf8(write_ply_to_vec(&mesh, Format::Ascii, &["hi"]).unwrap()).unwrap();
        assert!(text.starts_with("ply\nformat ascii 1.0\ncomment hi\nelement vertex 3\n"));
        assert!(!text.contains("alpha"));
        assert!(text.contains("property list uchar int vertex_indices\n"));
        assert!(text.ends_with("end_header\n0 0 0 1 2 3\n0 0 0 1 2 3\n0 0 0 1 2 3\n3 0 1 2\n"));
        mesh.colors.as_mut().unwrap()[1][3] = 7;
        let text = String::from_utf8(write_ply_to_vec(&mesh, Format::Ascii, &[]).unwrap()).unwrap();
        assert!(text.contains("property uchar alpha\n"));
    }

    #[test]
    fn invalid_meshes_are_refused() {
        let mesh = PlyMesh {
            positions: vec![Vec3::ZERO; 2],
            triangles: vec![[0, 1, 2]],
            ..Default::default()
        };
        let e = write_ply_to_vec(&mesh, Format::BinaryLittleEndian, &[]).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::InvalidInput);
        let mesh = PlyMesh {
            positions: vec![Vec3::ZERO; 2],
            normals: Some(vec![Vec3::ZERO]),
            ..Default::default()
        };
        assert!(write_ply_to_vec(&mesh, Format::Ascii, &[]).is_err());
    }
}
