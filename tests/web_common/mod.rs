//! Checks of the web bindings shared by the page and the worker test files (each file runs
//! them in its own realm). PLY files are written here byte by byte, not with the crate's writer.

use bodyfuse::web::{decide_convention, natural_order, parse_frame, ParsedFrame};
use wasm_bindgen::{JsCast, JsValue};

/// An ascii PLY of three coloured points of a "person" 1750 mm tall along +Z.
pub fn ascii_mm_z_up() -> Vec<u8> {
    b"ply\nformat ascii 1.0\ncomment made in a test\nelement vertex 3\n\
      property float x\nproperty float y\nproperty float z\n\
      property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n\
      0 0 0 255 0 0\n300 200 1750 0 255 0\n100 50 900 0 0 255\n"
        .to_vec()
}

/// A binary little-endian PLY of three points (no colours) of a person 1.8 m tall along +Y.
pub fn binary_m_y_up() -> Vec<u8> {
    let mut bytes = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\n\
      property float x\nproperty float y\nproperty float z\nend_header\n"
        .to_vec();
    for p in [[0.0f32, 0.0, 0.0], [0.4, 1.8, 0.3], [0.2, 0.9, 0.1]] {
        for c in p {
            bytes.extend_from_slice(&c.to_le_bytes());
        }
    }
    bytes
}

/// The message of a `JsError` once it has crossed into JavaScript.
pub fn message(err: impl Into<JsValue>) -> String {
    err.into()
        .dyn_into::<js_sys::Error>()
        .map(|e| String::from(e.message()))
        .unwrap_or_else(|v| format!("{v:?}"))
}

fn parse(name: &str, bytes: &[u8]) -> ParsedFrame {
    parse_frame(name, bytes).unwrap_or_else(|e| panic!("{name} should parse: {}", message(e)))
}

fn assert_close(got: &[f32], want: &[f32]) {
    assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
    for (g, w) in got.iter().zip(want) {
        assert!((g - w).abs() < 1e-5, "{got:?} vs {want:?}");
    }
}

/// An ascii file in mm with +Z up: values, colours, bounds, and the convention that turns it
/// into metres with +Y up.
pub fn ascii_parse_and_convert() {
    let frame = parse("scan.ply", &ascii_mm_z_up());
    assert_eq!(frame.name(), "scan.ply");
    assert_eq!(frame.point_count(), 3);
    assert_eq!(frame.triangle_count(), 0);
    assert!(frame.has_colors());
    assert!(frame.warnings().is_empty(), "{:?}", frame.warnings());
    assert_close(&frame.bounds(), &[0.0, 0.0, 0.0, 300.0, 200.0, 1750.0]);

    assert_eq!(frame.floor(), "", "three points show no floor");
    let convention =
        decide_convention(&frame.bounds(), vec![frame.floor()], "auto", "auto").unwrap();
    assert_eq!(convention.units(), "mm");
    assert_eq!(convention.up(), "z");
    assert!(convention.units_detected() && convention.up_detected());
    assert!(convention.plausible());
    assert!((convention.height_m() - 1.75).abs() < 1e-6);
    assert!(convention.describe().contains("mm (detected)"));

    // Z-up (x, y, z) in mm becomes Y-up (x, z, -y) in metres.
    let positions = frame.positions(&convention).to_vec();
    assert_close(
        &positions,
        &[0.0, 0.0, 0.0, 0.3, 1.75, -0.2, 0.1, 0.9, -0.05],
    );
    let colors = frame.colors().to_vec();
    assert_eq!(colors, [255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255]);
}

/// A binary file in metres with +Y up passes through unchanged and gets the default colour.
pub fn binary_parse_and_convert() {
    let frame = parse("dir/frame.ply", &binary_m_y_up());
    assert_eq!(frame.point_count(), 3);
    assert!(!frame.has_colors());
    let convention =
        decide_convention(&frame.bounds(), vec![frame.floor()], "auto", "auto").unwrap();
    assert_eq!(
        (convention.units().as_str(), convention.up().as_str()),
        ("m", "y")
    );
    assert_close(
        &frame.positions(&convention).to_vec(),
        &[0.0, 0.0, 0.0, 0.4, 1.8, 0.3, 0.2, 0.9, 0.1],
    );
    let grey = bodyfuse::web::frame::DEFAULT_COLOR;
    assert_eq!(frame.colors().to_vec(), grey.repeat(3));
}

/// The convention is decided from the union of every frame's bounds and the floor most frames
/// show, and can be forced.
pub fn sequence_convention() {
    // Two frames, each only half the person: only together are they 1.75 m tall.
    let bounds = [
        0.0, 0.0, 0.0, 400.0, 300.0, 900.0, 0.0, 0.0, 850.0, 400.0, 300.0, 1750.0,
    ];
    let none = || vec![String::new(); 2];
    let c = decide_convention(&bounds, none(), "auto", "auto").unwrap();
    assert_eq!((c.units().as_str(), c.up().as_str()), ("mm", "z"));
    assert!((c.height_m() - 1.75).abs() < 1e-6);
    assert!(!c.describe().contains("floor"), "{}", c.describe());

    // A floor across Y in most frames wins over the longer Z extent (a crouch on a wide floor).
    let floors = vec!["y".to_string(), "y".to_string()];
    let c = decide_convention(&bounds, floors, "auto", "auto").unwrap();
    assert_eq!((c.up().as_str(), c.up_detected()), ("y", true));
    assert!(c.describe().contains("from the floor"), "{}", c.describe());

    let forced = decide_convention(&bounds, none(), "cm", "y").unwrap();
    assert_eq!((forced.units().as_str(), forced.up().as_str()), ("cm", "y"));
    assert!(!forced.units_detected() && !forced.up_detected());
    assert!(forced.describe().contains("forced"));

    let bad = |floors: Vec<String>, units: &str, bounds: &[f32]| {
        message(decide_convention(bounds, floors, units, "auto").unwrap_err())
    };
    assert!(bad(none(), "feet", &bounds).contains("feet"));
    assert!(bad(vec![String::new()], "auto", &bounds[..5]).contains("6"));
    assert!(bad(vec![String::new()], "auto", &bounds).contains("one floor per frame"));
    assert!(bad(vec!["x".into(), String::new()], "auto", &bounds).contains("'x'"));
    assert!(decide_convention(&[], Vec::new(), "auto", "auto").is_err());
}

/// An ascii scan in mm with +Z up of a person crouching (1.1 m tall) on a floor patch 1.6 m
/// across: the floor tells the up axis where the extents alone would take the floor's depth.
pub fn crouch_on_a_floor() {
    let mut points = Vec::new();
    for ring in 0..=55 {
        for step in 0..126 {
            let a = std::f32::consts::TAU * step as f32 / 126.0;
            points.push([250.0 * a.cos(), 400.0 * a.sin(), ring as f32 * 20.0]);
        }
    }
    for i in -20..=20 {
        for k in -20..=20 {
            let (x, y) = (i as f32 * 40.0, k as f32 * 40.0);
            if x.hypot(y) <= 800.0 {
                points.push([x, y, 0.0]);
            }
        }
    }
    let mut ply = format!(
        "ply\nformat ascii 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nend_header\n",
        points.len()
    );
    for [x, y, z] in points {
        ply.push_str(&format!("{x} {y} {z}\n"));
    }
    let frame = parse("crouch.ply", ply.as_bytes());
    assert_eq!(frame.floor(), "z");
    let c = decide_convention(&frame.bounds(), vec![frame.floor()], "auto", "auto").unwrap();
    assert_eq!((c.units().as_str(), c.up().as_str()), ("mm", "z"));
    assert!((c.height_m() - 1.1).abs() < 0.01, "{}", c.describe());
    assert!(c.describe().contains("from the floor"), "{}", c.describe());
    let without = decide_convention(&frame.bounds(), vec![String::new()], "auto", "auto").unwrap();
    assert_eq!(
        without.up(),
        "y",
        "the extents alone take the floor's depth for up"
    );
}

/// Frames are taken in the natural order of their file names.
pub fn natural_frame_order() {
    let names = ["take/f10.ply", "take/f9.ply", "f1.ply", "take/f100.ply"]
        .map(String::from)
        .to_vec();
    assert_eq!(natural_order(names), [2, 1, 0, 3]);
    assert!(natural_order(Vec::new()).is_empty());
}

/// Malformed and empty files are errors that name the file and the reason; nothing panics.
pub fn malformed_files_are_named_errors() {
    let truncated = {
        let mut b = binary_m_y_up();
        b.truncate(b.len() - 5);
        b
    };
    let cases: [(&str, &[u8]); 5] = [
        ("empty.ply", b""),
        ("notes.txt", b"these are not the scans you are looking for"),
        ("truncated.ply", &truncated),
        (
            "short.ply",
            b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n",
        ),
        (
            "novertices.ply",
            b"ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n",
        ),
    ];
    for (name, bytes) in cases {
        let err = match parse_frame(name, bytes) {
            Ok(_) => panic!("{name} should not parse"),
            Err(e) => message(e),
        };
        assert!(err.starts_with(&format!("{name}: ")), "{err}");
        assert!(err.len() > name.len() + 10, "no reason given: {err}");
    }
}
