//! The PLY reader and writer on hand-written files of every variant, every error case, property
//! tests (round trips, arbitrary and mutated input), and a cross-check against `ply-rs-bw`.
#![cfg(not(target_arch = "wasm32"))]

use bodyfuse::io::ply::{
    read_ply, write_ply, write_ply_to_vec, Format, PlyError, PlyErrorKind, PlyFile, PlyMesh,
    PlyWarning, PropertyKind, ScalarType,
};
use glam::Vec3;
use proptest::prelude::*;

// ---------------------------------------------------------------------------------------------
// A tiny independent encoder for hand-written files.

/// One typed value of a body.
#[derive(Clone, Copy, Debug)]
enum V {
    I8(i8),
    U8(u8),
    I16(i16),
    U16(u16),
    I32(i32),
    U32(u32),
    F32(f32),
    F64(f64),
}

impl V {
    /// `value` as the type `ty` names (any alias).
    fn of(ty: &str, value: f64) -> V {
        match ty {
            "char" | "int8" => V::I8(value as i8),
            "uchar" | "uint8" => V::U8(value as u8),
            "short" | "int16" => V::I16(value as i16),
            "ushort" | "uint16" => V::U16(value as u16),
            "int" | "int32" => V::I32(value as i32),
            "uint" | "uint32" => V::U32(value as u32),
            "float" | "float32" => V::F32(value as f32),
            "double" | "float64" => V::F64(value),
            _ => panic!("no type {ty}"),
        }
    }

    fn text(self) -> String {
        match self {
            V::I8(v) => v.to_string(),
            V::U8(v) => v.to_string(),
            V::I16(v) => v.to_string(),
            V::U16(v) => v.to_string(),
            V::I32(v) => v.to_string(),
            V::U32(v) => v.to_string(),
            V::F32(v) => v.to_string(),
            V::F64(v) => v.to_string(),
        }
    }

    fn bytes(self, big: bool) -> Vec<u8> {
        macro_rules! b {
            ($v:expr) => {
                if big {
                    $v.to_be_bytes().to_vec()
                } else {
                    $v.to_le_bytes().to_vec()
                }
            };
        }
        match self {
            V::I8(v) => b!(v),
            V::U8(v) => b!(v),
            V::I16(v) => b!(v),
            V::U16(v) => b!(v),
            V::I32(v) => b!(v),
            V::U32(v) => b!(v),
            V::F32(v) => b!(v),
            V::F64(v) => b!(v),
        }
    }
}

/// A PLY file: `ply`, the format line, `header` (lines ending in `\n`), `end_header`, then one
/// row of values per element instance.
fn file(format: Format, header: &str, rows: &[Vec<V>]) -> Vec<u8> {
    let mut out = format!("ply\nformat {} 1.0\n{header}end_header\n", format.name()).into_bytes();
    for row in rows {
        match format {
            Format::Ascii => {
                let text: Vec<String> = row.iter().map(|v| v.text()).collect();
                out.extend_from_slice(text.join(" ").as_bytes());
                out.push(b'\n');
            }
            Format::BinaryLittleEndian | Format::BinaryBigEndian => {
                for v in row {
                    out.extend(v.bytes(format == Format::BinaryBigEndian));
                }
            }
        }
    }
    out
}

const XYZ: &str = "property float x\nproperty float y\nproperty float z\n";

/// The corners of a unit square, as `float x y z` rows.
fn square_rows() -> Vec<Vec<V>> {
    [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
    ]
    .iter()
    .map(|p| p.iter().map(|&c| V::F32(c)).collect())
    .collect()
}

fn square_positions() -> Vec<Vec3> {
    vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y]
}

fn read_ok(bytes: &[u8]) -> PlyFile {
    match read_ply(bytes) {
        Ok(f) => f,
        Err(e) => panic!("{e}\n{}", String::from_utf8_lossy(bytes)),
    }
}

fn read_err(bytes: &[u8]) -> PlyError {
    match read_ply(bytes) {
        Ok(f) => panic!("read {:?}", f.mesh),
        Err(e) => e,
    }
}

/// Asserts the error's kind, that its message contains `reason`, and that the display names
/// its byte offset.
fn assert_err(bytes: &[u8], kind: PlyErrorKind, reason: &str) -> PlyError {
    let e = read_err(bytes);
    assert_eq!(e.kind(), kind, "{e}");
    let shown = e.to_string();
    assert!(shown.contains(reason), "`{shown}` lacks `{reason}`");
    assert!(shown.contains(&format!("byte {}", e.offset())), "{shown}");
    assert!(e.offset() <= bytes.len(), "{shown}");
    e
}

// ---------------------------------------------------------------------------------------------
// Every variant, in every format.

const TYPE_NAMES: [&str; 16] = [
    "char", "int8", "uchar", "uint8", "short", "int16", "ushort", "uint16", "int", "int32", "uint",
    "uint32", "float", "float32", "double", "float64",
];
const INT_TYPE_NAMES: [&str; 12] = [
    "char", "int8", "uchar", "uint8", "short", "int16", "ushort", "uint16", "int", "int32", "uint",
    "uint32",
];

#[test]
fn positions_of_every_scalar_type_and_alias() {
    for format in Format::ALL {
        for ty in TYPE_NAMES {
            let header =
                format!("element vertex 2\nproperty {ty} x\nproperty {ty} y\nproperty {ty} z\n");
            let rows = vec![
                vec![V::of(ty, 1.0), V::of(ty, 2.0), V::of(ty, 3.0)],
                vec![V::of(ty, 100.0), V::of(ty, 0.0), V::of(ty, 7.0)],
            ];
            let f = read_ok(&file(format, &header, &rows));
            assert_eq!(
                f.mesh.positions,
                [Vec3::new(1.0, 2.0, 3.0), Vec3::new(100.0, 0.0, 7.0)],
                "{format:?} {ty}"
            );
            let expected = ScalarType::from_name(ty).unwrap();
            assert_eq!(
                f.header.elements[0].properties[0].kind,
                PropertyKind::Scalar(expected)
            );
        }
    }
}

#[test]
fn signed_and_extreme_values_decode_exactly() {
    for format in Format::ALL {
        let header = "element vertex 1\nproperty double x\nproperty int y\nproperty short z\n\
                      property uint big\nproperty char small\n";
        let rows = vec![vec![
            V::F64(-1.25e-3),
            V::I32(-2_000_000_000),
            V::I16(-32768),
            V::U32(u32::MAX),
            V::I8(-128),
        ]];
        let f = read_ok(&file(format, header, &rows));
        assert_eq!(
            f.mesh.positions,
            [Vec3::new(-1.25e-3, -2e9, -32768.0)],
            "{format:?}"
        );
    }
}

#[test]
fn face_lists_of_every_count_and_index_type() {
    for format in Format::ALL {
        for count in INT_TYPE_NAMES {
            for index in INT_TYPE_NAMES {
                let header = format!(
                    "element vertex 4\n{XYZ}element face 2\nproperty list {count} {index} vertex_indices\n"
                );
                let mut rows = square_rows();
                rows.push(vec![
                    V::of(count, 3.0),
                    V::of(index, 0.0),
                    V::of(index, 1.0),
                    V::of(index, 2.0),
                ]);
                rows.push(vec![
                    V::of(count, 3.0),
                    V::of(index, 0.0),
                    V::of(index, 2.0),
                    V::of(index, 3.0),
                ]);
                let f = read_ok(&file(format, &header, &rows));
                assert_eq!(
                    f.mesh.triangles,
                    [[0, 1, 2], [0, 2, 3]],
                    "{format:?} {count} {index}"
                );
                assert!(f.warnings.is_empty(), "{:?}", f.warnings);
            }
        }
    }
}

#[test]
fn vertex_index_is_accepted_and_polygons_are_fan_triangulated() {
    for format in Format::ALL {
        let header = format!(
            "element vertex 5\n{XYZ}element face 3\nproperty list uchar uint vertex_index\n"
        );
        let mut rows = square_rows();
        rows.push(vec![V::F32(0.5), V::F32(2.0), V::F32(0.0)]);
        let face = |ids: &[u32]| {
            let mut row = vec![V::U8(ids.len() as u8)];
            row.extend(ids.iter().map(|&i| V::U32(i)));
            row
        };
        rows.push(face(&[0, 1, 2, 4, 3]));
        rows.push(face(&[1, 2]));
        rows.push(face(&[]));
        let f = read_ok(&file(format, &header, &rows));
        assert_eq!(
            f.mesh.triangles,
            [[0, 1, 2], [0, 2, 4], [0, 4, 3]],
            "{format:?}"
        );
        assert_eq!(f.warnings, [PlyWarning::ShortFaces { dropped: 2 }]);
    }
}

#[test]
fn point_clouds_have_no_triangles() {
    for format in Format::ALL {
        let f = read_ok(&file(
            format,
            &format!("element vertex 4\n{XYZ}"),
            &square_rows(),
        ));
        assert_eq!(f.mesh.positions, square_positions());
        assert!(f.mesh.triangles.is_empty());
        assert_eq!((f.mesh.normals, f.mesh.colors), (None, None));
    }
}

#[test]
fn unknown_elements_and_properties_are_skipped() {
    for format in Format::ALL {
        let header = "element camera 2\nproperty float view\nproperty list int double matrix\n\
             element vertex 4\nproperty uchar flags\nproperty float x\nproperty list uchar float extra\n\
             property float y\nproperty double confidence\nproperty float z\n\
             element face 2\nproperty int id\nproperty list uchar int vertex_indices\n\
             property list ushort uchar tags\nproperty float quality\n\
             element material 1\nproperty uchar r\nproperty list uint short ids\n";
        let mut rows = vec![
            vec![V::F32(1.0), V::I32(2), V::F64(0.5), V::F64(0.25)],
            vec![V::F32(2.0), V::I32(0)],
        ];
        for (i, p) in square_positions().iter().enumerate() {
            let mut row = vec![V::U8(9), V::F32(p.x), V::U8(i as u8)];
            row.extend((0..i).map(|k| V::F32(k as f32)));
            row.extend([V::F32(p.y), V::F64(0.9), V::F32(p.z)]);
            rows.push(row);
        }
        rows.push(vec![
            V::I32(7),
            V::U8(3),
            V::I32(0),
            V::I32(1),
            V::I32(2),
            V::U16(2),
            V::U8(1),
            V::U8(2),
            V::F32(0.5),
        ]);
        rows.push(vec![
            V::I32(8),
            V::U8(3),
            V::I32(0),
            V::I32(2),
            V::I32(3),
            V::U16(0),
            V::F32(0.5),
        ]);
        rows.push(vec![V::U8(1), V::U32(3), V::I16(-1), V::I16(2), V::I16(3)]);
        let f = read_ok(&file(format, header, &rows));
        assert_eq!(f.mesh.positions, square_positions(), "{format:?}");
        assert_eq!(f.mesh.triangles, [[0, 1, 2], [0, 2, 3]], "{format:?}");
        assert!(f.warnings.is_empty(), "{format:?} {:?}", f.warnings);
        assert_eq!(f.header.elements.len(), 4);
    }
}

#[test]
fn elements_without_properties_or_instances_are_fine() {
    for format in Format::ALL {
        let header = format!(
            "element nothing 1000000000000\nelement vertex 4\n{XYZ}element empty 0\nproperty float a\n"
        );
        let f = read_ok(&file(format, &header, &square_rows()));
        assert_eq!(f.mesh.positions, square_positions());
    }
}

#[test]
fn comments_and_obj_info_are_kept() {
    let header = format!(
        "comment first one\ncomment\nobj_info num_cols 640\nelement vertex 4\n{XYZ}comment late\n"
    );
    for format in Format::ALL {
        let f = read_ok(&file(format, &header, &square_rows()));
        assert_eq!(f.header.comments, ["first one", "", "late"]);
        assert_eq!(f.header.obj_info, ["num_cols 640"]);
    }
}

#[test]
fn crlf_headers_and_ascii_bodies() {
    let text =
        "ply\r\nformat ascii 1.0\r\ncomment crlf\r\nelement vertex 3\r\nproperty float x\r\n\
                property float y\r\nproperty float z\r\nelement face 1\r\n\
                property list uchar int vertex_indices\r\nend_header\r\n\
                0 0 0\r\n1 0 0\r\n\r\n0\t1 0 \r\n3 0 1 2\r\n";
    let f = read_ok(text.as_bytes());
    assert_eq!(f.mesh.positions, [Vec3::ZERO, Vec3::X, Vec3::Y]);
    assert_eq!(f.mesh.triangles, [[0, 1, 2]]);
    assert_eq!(f.header.comments, ["crlf"]);

    let mut bin = format!(
        "ply\r\nformat binary_little_endian 1.0\r\nelement vertex 1\r\n{}end_header\r\n",
        XYZ.replace('\n', "\r\n")
    )
    .into_bytes();
    // A first byte of 0x0a must not be mistaken for part of the line break.
    for c in [f32::from_bits(0x0a0a_0a0a), 2.0, 3.0] {
        bin.extend(c.to_le_bytes());
    }
    let f = read_ok(&bin);
    assert_eq!(
        f.mesh.positions,
        [Vec3::new(f32::from_bits(0x0a0a_0a0a), 2.0, 3.0)]
    );
}

#[test]
fn ascii_last_line_may_lack_a_line_break() {
    let text = format!("ply\nformat ascii 1.0\nelement vertex 1\n{XYZ}end_header\n1 2 3");
    assert_eq!(
        read_ok(text.as_bytes()).mesh.positions,
        [Vec3::new(1.0, 2.0, 3.0)]
    );
}

#[test]
fn normals_and_colours_in_every_encoding() {
    for format in Format::ALL {
        let header = format!(
            "element vertex 2\n{XYZ}property float nx\nproperty float ny\nproperty float nz\n\
             property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n"
        );
        let rows: Vec<Vec<V>> = (0..2)
            .map(|i| {
                let mut row: Vec<V> = [i as f32, 0.0, 0.0, 0.0, 0.0, 1.0].map(V::F32).to_vec();
                row.extend([10 + i, 20, 30, 40].map(V::U8));
                row
            })
            .collect();
        let f = read_ok(&file(format, &header, &rows));
        assert_eq!(f.mesh.normals.unwrap(), [Vec3::Z, Vec3::Z]);
        assert_eq!(f.mesh.colors.unwrap(), [[10, 20, 30, 40], [11, 20, 30, 40]]);

        let header = format!(
            "element vertex 2\n{XYZ}property float diffuse_red\nproperty double diffuse_green\n\
             property float diffuse_blue\n"
        );
        let rows = vec![
            [0.0, 0.0, 0.0, 1.0]
                .map(V::F32)
                .into_iter()
                .chain([V::F64(0.5), V::F32(0.0)])
                .collect(),
            [1.0, 0.0, 0.0, 2.0]
                .map(V::F32)
                .into_iter()
                .chain([V::F64(-1.0), V::F32(0.2)])
                .collect(),
        ];
        let f = read_ok(&file(format, &header, &rows));
        assert_eq!(
            f.mesh.colors.unwrap(),
            [[255, 128, 0, 255], [255, 0, 51, 255]],
            "{format:?}"
        );
        assert_eq!(f.mesh.normals, None);
    }
}

#[test]
fn incomplete_attributes_are_ignored_with_a_warning() {
    let header = format!(
        "element vertex 1\n{XYZ}property float nx\nproperty uchar red\nproperty uchar green\n"
    );
    let rows = vec![vec![
        V::F32(1.0),
        V::F32(2.0),
        V::F32(3.0),
        V::F32(1.0),
        V::U8(1),
        V::U8(2),
    ]];
    let f = read_ok(&file(Format::BinaryLittleEndian, &header, &rows));
    assert_eq!(f.mesh.positions, [Vec3::new(1.0, 2.0, 3.0)]);
    assert_eq!((f.mesh.normals, f.mesh.colors), (None, None));
    assert_eq!(
        f.warnings,
        [
            PlyWarning::IncompleteAttribute {
                attribute: "normals"
            },
            PlyWarning::IncompleteAttribute {
                attribute: "colors"
            }
        ]
    );
}

#[test]
fn non_finite_vertices_are_dropped_and_faces_follow() {
    let header =
        format!("element vertex 5\n{XYZ}element face 3\nproperty list uchar int vertex_indices\n");
    for format in Format::ALL {
        let mut rows = square_rows();
        rows.insert(
            1,
            vec![V::F32(f32::NAN), V::F32(0.0), V::F32(f32::INFINITY)],
        );
        for ids in [[0, 2, 3], [0, 1, 2], [0, 3, 4]] {
            rows.push(std::iter::once(V::U8(3)).chain(ids.map(V::I32)).collect());
        }
        let f = read_ok(&file(format, &header, &rows));
        assert_eq!(f.mesh.positions, square_positions(), "{format:?}");
        assert_eq!(f.mesh.triangles, [[0, 1, 2], [0, 2, 3]]);
        assert_eq!(
            f.warnings,
            [
                PlyWarning::NonFiniteVertices { dropped: 1 },
                PlyWarning::FacesWithDroppedVertices { dropped: 1 }
            ]
        );
        assert!(f.warnings[0].to_string().contains("1 vertices"));
    }
    let text = format!(
        "ply\nformat ascii 1.0\nelement vertex 2\n{XYZ}end_header\nnan nan nan\n-inf 0 1\n"
    );
    let f = read_ok(text.as_bytes());
    assert!(f.mesh.positions.is_empty());
    assert_eq!(f.warnings, [PlyWarning::NonFiniteVertices { dropped: 2 }]);
}

#[test]
fn other_warnings() {
    let mut bytes = file(
        Format::BinaryLittleEndian,
        &format!("element vertex 4\n{XYZ}"),
        &square_rows(),
    );
    bytes.extend_from_slice(b"junk");
    assert_eq!(
        read_ok(&bytes).warnings,
        [PlyWarning::TrailingData { bytes: 4 }]
    );

    let mut text = file(
        Format::Ascii,
        &format!("element vertex 4\n{XYZ}"),
        &square_rows(),
    );
    text.extend_from_slice(b"\n  \r\n");
    assert!(read_ok(&text).warnings.is_empty());
    text.extend_from_slice(b"7 7 7\n");
    assert_eq!(
        read_ok(&text).warnings,
        [PlyWarning::TrailingData { bytes: 11 }]
    );

    let header =
        format!("element vertex 4\n{XYZ}element face 0\nproperty list uchar int corners\n");
    let f = read_ok(&file(Format::Ascii, &header, &square_rows()));
    assert_eq!(f.warnings, [PlyWarning::NoFaceIndices]);
}

// ---------------------------------------------------------------------------------------------
// Errors.

fn find(haystack: &[u8], needle: &[u8]) -> usize {
    haystack
        .windows(needle.len())
        .position(|w| w == needle)
        .unwrap()
}

fn header_only(lines: &str) -> Vec<u8> {
    format!("ply\nformat binary_little_endian 1.0\n{lines}end_header\n").into_bytes()
}

#[test]
fn errors_in_the_header() {
    assert_err(b"", PlyErrorKind::Empty, "no bytes");
    assert_err(
        b"solid cube\nfacet normal 0 0 1\n",
        PlyErrorKind::NotPly,
        "`ply`",
    );
    assert_err(b"\x89PNG\r\n\x1a\n", PlyErrorKind::NotPly, "`ply`");
    let e = assert_err(
        format!("ply\nformat ascii 1.0\nelement vertex 1\n{XYZ}1 2 3\n").as_bytes(),
        PlyErrorKind::MissingEndHeader,
        "end_header",
    );
    assert_eq!(e.line(), None);
    let e = assert_err(
        b"ply\nformat binary_middle_endian 1.0\nend_header\n",
        PlyErrorKind::UnsupportedFormat,
        "binary_middle_endian",
    );
    assert_eq!(e.line(), Some(2));
    assert_err(
        b"ply\nformat ascii 1.1\nend_header\n",
        PlyErrorKind::UnsupportedFormat,
        "1.1",
    );
    let bytes =
        header_only("element vertex 1\nproperty float x\nproperty float64 y\nproperty quad z\n");
    let e = assert_err(&bytes, PlyErrorKind::UnknownType, "`quad`");
    assert_eq!(
        (e.line(), e.offset()),
        (Some(6), find(&bytes, b"property quad"))
    );
    assert_err(
        &header_only("property float x\n"),
        PlyErrorKind::BadHeader,
        "before any `element`",
    );
    assert_err(
        &header_only("element vertex\n"),
        PlyErrorKind::BadHeader,
        "too few fields",
    );
    assert_err(
        &header_only("element vertex 1 2\n"),
        PlyErrorKind::BadHeader,
        "unexpected `2`",
    );
    assert_err(
        &header_only("element vertex many\n"),
        PlyErrorKind::BadHeader,
        "`many`",
    );
    assert_err(
        &header_only("element vertex 1\nproperty list float int v\n"),
        PlyErrorKind::BadHeader,
        "counts must be integers",
    );
    assert_err(
        &header_only("element vertex 1\nproperty list uchar int\n"),
        PlyErrorKind::BadHeader,
        "too few fields",
    );
    assert_err(
        &header_only("elephant 3\n"),
        PlyErrorKind::BadHeader,
        "`elephant`",
    );
    assert_err(
        b"ply\nelement vertex 0\nend_header\n",
        PlyErrorKind::BadHeader,
        "no `format`",
    );
    assert_err(
        b"ply\nformat ascii 1.0\nformat ascii 1.0\nend_header\n",
        PlyErrorKind::BadHeader,
        "second `format`",
    );
    assert_err(
        b"ply\nformat ascii 1.0\nelement v\xff 1\nend_header\n",
        PlyErrorKind::BadHeader,
        "not text",
    );
}

#[test]
fn errors_in_what_the_mesh_needs() {
    assert_err(
        &header_only("element point 0\nproperty float x\n"),
        PlyErrorKind::MissingProperty,
        "no `vertex` element",
    );
    assert_err(
        &header_only("element vertex 0\nproperty float x\nproperty float y\n"),
        PlyErrorKind::MissingProperty,
        "no `z` property",
    );
    assert_err(
        &header_only(
            "element vertex 0\nproperty list uchar float x\nproperty float y\nproperty float z\n",
        ),
        PlyErrorKind::MissingProperty,
        "`x` is a list",
    );
    assert_err(
        &header_only(&format!(
            "element vertex 0\n{XYZ}element face 0\nproperty list uchar float vertex_indices\n"
        )),
        PlyErrorKind::BadHeader,
        "not a list of integers",
    );
}

#[test]
fn counts_beyond_the_file_size_are_rejected_up_front() {
    for (format, count) in [
        (Format::BinaryLittleEndian, "5"),
        (Format::BinaryBigEndian, "18446744073709551615"),
        (Format::Ascii, "3"),
    ] {
        let header = format!("element vertex {count}\n{XYZ}");
        let bytes = file(format, &header, &square_rows()[..2]);
        let e = assert_err(&bytes, PlyErrorKind::CountExceedsData, "`vertex` elements");
        assert_eq!(
            e.offset(),
            bytes.len() - if format == Format::Ascii { 12 } else { 24 }
        );
    }
    // Lists count at least their length prefix.
    let header = format!(
        "element vertex 4\n{XYZ}element face 1000\nproperty list uint int vertex_indices\n"
    );
    assert_err(
        &file(Format::BinaryLittleEndian, &header, &square_rows()),
        PlyErrorKind::CountExceedsData,
        "1000 `face`",
    );
    let huge = format!("element vertex 4\n{XYZ}element face 9223372036854775807\nproperty list uchar int vertex_indices\n");
    assert_err(
        &file(Format::BinaryLittleEndian, &huge, &square_rows()),
        PlyErrorKind::CountExceedsData,
        "`face`",
    );
    assert_err(
        &file(Format::Ascii, &huge, &square_rows()),
        PlyErrorKind::CountExceedsData,
        "`face`",
    );
}

#[test]
fn truncated_data() {
    let header =
        format!("element vertex 4\n{XYZ}element face 2\nproperty list uchar int vertex_indices\n");
    let mut rows = square_rows();
    rows.push(vec![V::U8(3), V::I32(0), V::I32(1), V::I32(2)]);
    rows.push(vec![V::U8(3), V::I32(0), V::I32(2), V::I32(3)]);
    for format in [Format::BinaryLittleEndian, Format::BinaryBigEndian] {
        let mut bytes = file(format, &header, &rows);
        bytes.truncate(bytes.len() - 13);
        let e = assert_err(
            &bytes,
            PlyErrorKind::Truncated,
            "`face` element 1 needs 1 more bytes",
        );
        assert_eq!(e.offset(), bytes.len());
        // A list cut short cannot be told from a corrupt count; the message names both.
        bytes = file(format, &header, &rows);
        bytes.truncate(bytes.len() - 3);
        let e = assert_err(&bytes, PlyErrorKind::BadListCount, "truncated file");
        assert_eq!(e.offset(), bytes.len() - 10);
    }
    let mut text = file(Format::Ascii, &header, &rows);
    text.truncate(text.len() - 8);
    let e = assert_err(
        &text,
        PlyErrorKind::Truncated,
        "after 1 of 2 `face` elements",
    );
    assert_eq!(e.line(), Some(15));
}

#[test]
fn bad_ascii_numbers_and_value_counts() {
    let body = |rows: &str| {
        format!("ply\nformat ascii 1.0\nelement vertex 2\n{XYZ}property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n{rows}").into_bytes()
    };
    let bytes = body("1 2 3 4 5 6\n1 2 abc 4 5 6\n");
    let e = assert_err(
        &bytes,
        PlyErrorKind::BadNumber,
        "`abc` is not a valid float",
    );
    assert_eq!((e.line(), e.offset()), (Some(12), find(&bytes, b"abc")));
    assert!(e.to_string().contains("line 12"));
    assert_err(
        &body("1 2 3 4 5 256\n1 2 3 4 5 6\n"),
        PlyErrorKind::BadNumber,
        "256 is out of range for uchar",
    );
    assert_err(
        &body("1 2 3 4 5 6.5\n1 2 3 4 5 6\n"),
        PlyErrorKind::BadNumber,
        "`6.5` is not a valid uchar",
    );
    assert_err(
        &body("1 2 3 4 5 6\n10 20 3 4 5\n"),
        PlyErrorKind::ValueCount,
        "line ends before",
    );
    let bytes = body("1 2 3 4 5 6 7\n1 2 3 4 5 6\n");
    let e = assert_err(&bytes, PlyErrorKind::ValueCount, "extra value `7`");
    assert_eq!((e.line(), e.offset()), (Some(11), find(&bytes, b"7\n")));
    let mut bytes = body("1 2 3 4 5 6\n1 2 3 4 5 #\n");
    let at = find(&bytes, b"#");
    bytes[at] = 0xff;
    assert_err(&bytes, PlyErrorKind::BadNumber, "not text");
}

#[test]
fn bad_list_counts() {
    let header =
        format!("element vertex 3\n{XYZ}element face 1\nproperty list char int vertex_indices\n");
    let rows = |count: V| {
        let mut rows = square_rows()[..3].to_vec();
        rows.push(vec![count, V::I32(0), V::I32(1), V::I32(2)]);
        rows
    };
    for format in Format::ALL {
        assert_err(
            &file(format, &header, &rows(V::I8(-3))),
            PlyErrorKind::BadListCount,
            "list count -3 is negative",
        );
    }
    let header =
        format!("element vertex 3\n{XYZ}element face 1\nproperty list uint int vertex_indices\n");
    for format in [Format::BinaryLittleEndian, Format::BinaryBigEndian] {
        assert_err(
            &file(format, &header, &rows(V::U32(4_000_000_000))),
            PlyErrorKind::BadListCount,
            "list of 4000000000 int values",
        );
    }
    assert_err(
        &file(Format::Ascii, &header, &rows(V::U32(4_000_000_000))),
        PlyErrorKind::ValueCount,
        "line ends before",
    );
    // Skipped lists are checked the same way.
    let header = format!("element vertex 3\n{XYZ}property list uint double junk\n");
    let mut rows = square_rows()[..3].to_vec();
    rows[0].push(V::U32(1 << 30));
    rows[1].push(V::U32(0));
    rows[2].push(V::U32(0));
    assert_err(
        &file(Format::BinaryLittleEndian, &header, &rows),
        PlyErrorKind::BadListCount,
        "`vertex` element 0",
    );
}

#[test]
fn bad_face_indices() {
    let header =
        format!("element vertex 4\n{XYZ}element face 1\nproperty list uchar int vertex_indices\n");
    for format in Format::ALL {
        let mut rows = square_rows();
        rows.push(vec![V::U8(3), V::I32(0), V::I32(-1), V::I32(2)]);
        assert_err(
            &file(format, &header, &rows),
            PlyErrorKind::NegativeIndex,
            "face index -1 is negative",
        );
        rows.pop();
        rows.push(vec![V::U8(3), V::I32(0), V::I32(1), V::I32(4)]);
        let e = assert_err(
            &file(format, &header, &rows),
            PlyErrorKind::IndexOutOfRange,
            "index 4 is past the last of 4 vertices",
        );
        if format != Format::Ascii {
            assert_eq!(e.offset(), file(format, &header, &rows).len() - 4);
        }
    }
    // A face element before the vertex element is checked against the vertex count too.
    let header =
        format!("element face 1\nproperty list uchar uint vertex_indices\nelement vertex 4\n{XYZ}");
    let mut rows = vec![vec![V::U8(3), V::U32(0), V::U32(1), V::U32(9)]];
    rows.extend(square_rows());
    assert_err(
        &file(Format::BinaryLittleEndian, &header, &rows),
        PlyErrorKind::IndexOutOfRange,
        "index 9",
    );
    rows[0][3] = V::U32(3);
    assert_eq!(
        read_ok(&file(Format::BinaryLittleEndian, &header, &rows))
            .mesh
            .triangles,
        [[0, 1, 3]]
    );
}

#[test]
fn empty_faces_reserve_no_more_than_the_body_holds() {
    let header = format!(
        "element vertex 4\n{XYZ}element face 100000\nproperty list uchar int vertex_indices\n"
    );
    let mut bytes = file(Format::BinaryLittleEndian, &header, &square_rows());
    bytes.extend(vec![0u8; 100_000]);
    let f = read_ok(&bytes);
    assert!(f.mesh.triangles.capacity() <= bytes.len() / 13);
    assert_eq!(f.warnings, [PlyWarning::ShortFaces { dropped: 100_000 }]);
}

// ---------------------------------------------------------------------------------------------
// The writer.

fn sample_mesh(n: usize, normals: bool, colors: bool, alpha: bool) -> PlyMesh {
    let positions: Vec<Vec3> = (0..n)
        .map(|i| {
            let t = i as f32 * 0.618_034;
            Vec3::new(t.sin() * 400.0, i as f32 * 1.7e-3, (t * 3.1).cos() / 7.0)
        })
        .collect();
    PlyMesh {
        normals: normals.then(|| positions.iter().map(|p| p.normalize_or_zero()).collect()),
        colors: colors.then(|| {
            (0..n)
                .map(|i| {
                    [
                        i as u8,
                        (i * 7) as u8,
                        (i * 13) as u8,
                        if alpha { (i * 3) as u8 } else { 255 },
                    ]
                })
                .collect()
        }),
        triangles: (0..n.saturating_sub(2) as u32)
            .map(|i| [i, i + 1, i + 2])
            .collect(),
        positions,
    }
}

#[test]
fn large_meshes_round_trip_in_every_format() {
    let mesh = sample_mesh(20_000, true, true, false);
    for format in Format::ALL {
        let bytes = write_ply_to_vec(&mesh, format, &["bodyfuse test"]).unwrap();
        let f = read_ok(&bytes);
        assert_eq!(f.mesh, mesh, "{format:?}");
        assert!(f.warnings.is_empty());
        assert_eq!(f.header.comments, ["bodyfuse test"]);
    }
}

#[test]
fn writer_header_layout() {
    let mesh = sample_mesh(4, true, true, true);
    let bytes = write_ply_to_vec(&mesh, Format::BinaryBigEndian, &["a\nb"]).unwrap();
    let text = String::from_utf8_lossy(&bytes);
    let header = "ply\nformat binary_big_endian 1.0\ncomment a b\nelement vertex 4\n\
                  property float x\nproperty float y\nproperty float z\n\
                  property float nx\nproperty float ny\nproperty float nz\n\
                  property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n\
                  element face 2\nproperty list uchar int vertex_indices\nend_header\n";
    assert!(text.starts_with(header), "{text}");
    assert_eq!(bytes.len(), header.len() + 4 * 28 + 2 * 13);
    assert_eq!(read_ok(&bytes).mesh, mesh);
}

#[test]
fn writer_reports_io_errors() {
    struct Full;
    impl std::io::Write for Full {
        fn write(&mut self, _: &[u8]) -> std::io::Result<usize> {
            Err(std::io::Error::other("disk full"))
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }
    let e = write_ply(
        &sample_mesh(3, false, false, false),
        Format::Ascii,
        &[],
        Full,
    )
    .unwrap_err();
    assert_eq!(e.to_string(), "disk full");
}

// ---------------------------------------------------------------------------------------------
// Property tests.

fn finite_f32() -> impl Strategy<Value = f32> {
    use proptest::num::f32::*;
    NORMAL | SUBNORMAL | ZERO | POSITIVE | NEGATIVE
}

fn vec3() -> impl Strategy<Value = Vec3> {
    (finite_f32(), finite_f32(), finite_f32()).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

fn arb_mesh() -> impl Strategy<Value = PlyMesh> {
    (0usize..40, any::<bool>(), any::<bool>(), any::<bool>()).prop_flat_map(
        |(n, normals, colors, alpha)| {
            let positions = prop::collection::vec(vec3(), n);
            let normals = if normals {
                prop::collection::vec(vec3(), n).prop_map(Some).boxed()
            } else {
                Just(None).boxed()
            };
            let colors = if colors {
                prop::collection::vec(
                    any::<[u8; 4]>().prop_map(move |mut c| {
                        if !alpha {
                            c[3] = 255
                        }
                        c
                    }),
                    n,
                )
                .prop_map(Some)
                .boxed()
            } else {
                Just(None).boxed()
            };
            let triangles = if n == 0 {
                Just(Vec::new()).boxed()
            } else {
                prop::collection::vec([0..n as u32, 0..n as u32, 0..n as u32], 0..60).boxed()
            };
            (positions, normals, colors, triangles).prop_map(
                |(positions, normals, colors, triangles)| PlyMesh {
                    positions,
                    normals,
                    colors,
                    triangles,
                },
            )
        },
    )
}

fn arb_format() -> impl Strategy<Value = Format> {
    prop::sample::select(Format::ALL.to_vec())
}

/// Valid files exercising lists, skipped elements and every format, to mutate.
fn seed_files() -> Vec<Vec<u8>> {
    let header = format!(
        "comment seed\nelement camera 1\nproperty list uchar float m\nelement vertex 4\n{XYZ}\
         property uchar red\nproperty uchar green\nproperty uchar blue\n\
         element face 2\nproperty list uchar int vertex_indices\n"
    );
    let mut rows = vec![vec![V::U8(2), V::F32(1.0), V::F32(2.0)]];
    for mut r in square_rows() {
        r.extend([V::U8(1), V::U8(2), V::U8(3)]);
        rows.push(r);
    }
    rows.push(vec![V::U8(3), V::I32(0), V::I32(1), V::I32(2)]);
    rows.push(vec![V::U8(4), V::I32(0), V::I32(1), V::I32(2), V::I32(3)]);
    Format::ALL
        .iter()
        .map(|&f| file(f, &header, &rows))
        .collect()
}

#[derive(Clone, Debug)]
enum Mutation {
    Set(usize, u8),
    Insert(usize, u8),
    Remove(usize),
    Truncate(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let interesting = prop::sample::select(vec![
        0u8, b'0', b'9', b'-', b' ', b'\n', b'\r', 0x7f, 0xff, b'e', b'.',
    ]);
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Mutation::Set(i, b)),
        (any::<usize>(), interesting.clone()).prop_map(|(i, b)| Mutation::Set(i, b)),
        (any::<usize>(), interesting).prop_map(|(i, b)| Mutation::Insert(i, b)),
        any::<usize>().prop_map(Mutation::Remove),
        any::<usize>().prop_map(Mutation::Truncate),
    ]
}

fn apply(bytes: &mut Vec<u8>, m: &Mutation) {
    let at = |i: usize, len: usize| if len == 0 { 0 } else { i % len };
    match *m {
        Mutation::Set(i, b) if !bytes.is_empty() => {
            let i = at(i, bytes.len());
            bytes[i] = b
        }
        Mutation::Insert(i, b) => {
            let i = at(i, bytes.len() + 1);
            bytes.insert(i, b)
        }
        Mutation::Remove(i) if !bytes.is_empty() => {
            let i = at(i, bytes.len());
            bytes.remove(i);
        }
        Mutation::Truncate(i) => {
            let i = at(i, bytes.len() + 1);
            bytes.truncate(i)
        }
        _ => {}
    }
}

/// Checks what any read must satisfy: errors point inside the input, meshes are consistent.
fn check_read(bytes: &[u8]) {
    match read_ply(bytes) {
        Err(e) => {
            assert!(e.offset() <= bytes.len(), "{e}");
            assert!(!e.message().is_empty());
        }
        Ok(f) => {
            let n = f.mesh.positions.len();
            assert!(f.mesh.positions.iter().all(|p| p.is_finite()));
            assert!(f.mesh.triangles.iter().flatten().all(|&i| (i as usize) < n));
            assert!(f.mesh.normals.as_ref().is_none_or(|v| v.len() == n));
            assert!(f.mesh.colors.as_ref().is_none_or(|v| v.len() == n));
        }
    }
}

proptest! {
    #[test]
    fn round_trip_is_exact(mesh in arb_mesh(), format in arb_format(), comments in prop::collection::vec("[ -~]{0,20}", 0..3)) {
        let comments: Vec<&str> = comments.iter().map(String::as_str).collect();
        let bytes = write_ply_to_vec(&mesh, format, &comments).unwrap();
        let file = read_ply(&bytes).unwrap();
        prop_assert_eq!(&file.mesh, &mesh);
        prop_assert!(file.warnings.is_empty());
        prop_assert_eq!(file.header.comments, comments);
        prop_assert_eq!(file.header.format, format);
    }

    #[test]
    fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        check_read(&bytes);
    }

    #[test]
    fn arbitrary_bodies_after_plausible_headers_never_panic(
        format in arb_format(),
        lines in prop::collection::vec(prop::sample::select(vec![
            "element vertex 3", "element face 2", "element vertex 4000000000", "element x 0",
            "property float x", "property float y", "property float z", "property double x",
            "property uchar red", "property uchar green", "property uchar blue",
            "property list uchar int vertex_indices", "property list int uint vertex_index",
            "property list uchar float junk", "property int8 q", "comment c",
        ]), 0..12),
        body in prop::collection::vec(any::<u8>(), 0..200),
    ) {
        let mut bytes = format!("ply\nformat {} 1.0\n{}\nend_header\n", format.name(), lines.join("\n")).into_bytes();
        bytes.extend(body);
        check_read(&bytes);
    }

    #[test]
    fn mutated_valid_files_never_panic(seed in 0usize..3, mutations in prop::collection::vec(mutation(), 1..6)) {
        let mut bytes = seed_files().swap_remove(seed);
        for m in &mutations {
            apply(&mut bytes, m);
        }
        check_read(&bytes);
    }
}

// ---------------------------------------------------------------------------------------------
// Cross-check against ply-rs-bw.

/// Positions and face index lists as ply-rs-bw reads them.
fn read_with_ply_rs(bytes: &[u8]) -> (Vec<Vec3>, Vec<Vec<u32>>) {
    use ply_rs_bw::parser::Parser;
    use ply_rs_bw::ply::DefaultElement;
    let ply = Parser::<DefaultElement>::new()
        .read_ply(&mut &bytes[..])
        .expect("ply-rs-bw reads the file");
    let get = |e: &DefaultElement, k: &str| e[k].to_f32_lossy().unwrap();
    let positions = ply.payload["vertex"]
        .iter()
        .map(|v| Vec3::new(get(v, "x"), get(v, "y"), get(v, "z")))
        .collect();
    let faces = ply
        .payload
        .get("face")
        .map(|faces| {
            faces
                .iter()
                .map(|f| f["vertex_indices"].to_u32_list().unwrap())
                .collect()
        })
        .unwrap_or_default();
    (positions, faces)
}

fn fan(faces: &[Vec<u32>]) -> Vec<[u32; 3]> {
    faces
        .iter()
        .flat_map(|f| (2..f.len()).map(move |k| [f[0], f[k - 1], f[k]]))
        .collect()
}

#[test]
fn agrees_with_ply_rs_bw_on_written_files() {
    let mesh = sample_mesh(500, true, true, true);
    for format in Format::ALL {
        let bytes = write_ply_to_vec(&mesh, format, &["cross-check"]).unwrap();
        let (positions, faces) = read_with_ply_rs(&bytes);
        assert_eq!(positions, mesh.positions, "{format:?}");
        assert_eq!(fan(&faces), mesh.triangles, "{format:?}");
    }
}

#[test]
fn agrees_with_ply_rs_bw_on_generated_variants() {
    let mut checked = 0;
    for format in Format::ALL {
        for position in ["float", "double", "int", "short", "uchar"] {
            for (count, index) in [
                ("uchar", "int"),
                ("uchar", "uint"),
                ("ushort", "int"),
                ("int", "uint"),
                ("uchar", "ushort"),
            ] {
                let header = format!(
                    "element extra 2\nproperty list uchar float m\nproperty int k\n\
                     element vertex 6\nproperty {position} x\nproperty float w\nproperty {position} y\nproperty {position} z\n\
                     element face 3\nproperty list {count} {index} vertex_indices\nproperty uchar flag\n"
                );
                let mut rows = vec![
                    vec![V::U8(2), V::F32(0.5), V::F32(-1.0), V::I32(-5)],
                    vec![V::U8(0), V::I32(7)],
                ];
                for i in 0..6 {
                    let c = |k: usize| {
                        V::of(
                            position,
                            ((i * 7 + k * 3) % 11) as f64
                                * if position == "uchar" { 1.0 } else { 1.5 },
                        )
                    };
                    rows.push(vec![c(0), V::F32(9.0), c(1), c(2)]);
                }
                let face = |ids: &[u32]| {
                    let mut row = vec![V::of(count, ids.len() as f64)];
                    row.extend(ids.iter().map(|&i| V::of(index, i as f64)));
                    row.push(V::U8(1));
                    row
                };
                rows.extend([
                    face(&[0, 1, 2]),
                    face(&[2, 3, 4, 5]),
                    face(&[5, 0, 1, 3, 4]),
                ]);
                let bytes = file(format, &header, &rows);
                let ours = read_ok(&bytes);
                let (positions, faces) = read_with_ply_rs(&bytes);
                assert_eq!(
                    ours.mesh.positions, positions,
                    "{format:?} {position} {count} {index}"
                );
                assert_eq!(
                    ours.mesh.triangles,
                    fan(&faces),
                    "{format:?} {position} {count} {index}"
                );
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 75);
}
