//! `bodyfuse info` on real files: every file is listed, a bad one is reported by name with its
//! reason, the exit status says whether any failed, and `--json` is machine-readable.
#![cfg(not(target_arch = "wasm32"))]

use bodyfuse::io::ply::{write_ply_to_vec, Format, PlyMesh};
use glam::Vec3;
use std::path::Path;
use std::process::Command;

fn person_mesh(scale: f32, z_up: bool) -> PlyMesh {
    let positions = (0..200)
        .map(|i| {
            let t = i as f32 / 199.0;
            let (x, h, d) = (0.4 * (t * 13.0).sin(), 1.75 * t, 0.25 * (t * 7.0).cos());
            let p = if z_up {
                Vec3::new(x, d, h)
            } else {
                Vec3::new(x, h, d)
            };
            p * scale
        })
        .collect();
    PlyMesh {
        positions,
        colors: Some(vec![[200, 150, 120, 255]; 200]),
        ..Default::default()
    }
}

fn write(dir: &Path, name: &str, mesh: &PlyMesh, format: Format) {
    std::fs::write(dir.join(name), write_ply_to_vec(mesh, format, &[]).unwrap()).unwrap();
}

fn info(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_bodyfuse"))
        .arg("info")
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

#[test]
fn lists_a_folder_in_order_and_reports_the_bad_file() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = person_mesh(1000.0, true);
    write(dir.path(), "seq.10.ply", &mesh, Format::BinaryLittleEndian);
    write(dir.path(), "seq.9.ply", &mesh, Format::Ascii);
    std::fs::write(
        dir.path().join("seq.5.ply"),
        b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nend_header\n1\n2\n",
    )
    .unwrap();

    let (ok, stdout, stderr) = info(&[dir.path().to_str().unwrap()]);
    assert!(!ok, "a failed file must fail the command");
    assert!(stderr.contains("1 of 3 files failed"), "{stderr}");
    let order: Vec<_> = ["seq.5.ply", "seq.9.ply", "seq.10.ply"]
        .iter()
        .map(|n| {
            stdout
                .find(n)
                .unwrap_or_else(|| panic!("{n} missing from:\n{stdout}"))
        })
        .collect();
    assert!(
        order.windows(2).all(|w| w[0] < w[1]),
        "natural order:\n{stdout}"
    );
    assert!(
        stdout.contains("the vertex element has no `y` property"),
        "the bad file's reason:\n{stdout}"
    );
    assert!(stdout.contains("binary_little_endian") && stdout.contains("ascii"));
    assert!(
        stdout.contains("mm (detected), up +z (detected), height 1.75 m"),
        "{stdout}"
    );
    assert!(stdout.contains("sequence: 2 of 3 files read"), "{stdout}");
}

#[test]
fn json_output_and_forced_conventions() {
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "a.ply",
        &person_mesh(100.0, false),
        Format::BinaryBigEndian,
    );
    let file = dir.path().join("a.ply");
    let (ok, stdout, _) = info(&["--json", "--up", "z", file.to_str().unwrap()]);
    assert!(ok);
    let doc: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let f = &doc["files"][0];
    assert_eq!(f["format"], "binary_big_endian");
    assert_eq!(f["vertices"], 200);
    assert_eq!(f["attributes"], serde_json::json!(["positions", "colours"]));
    assert_eq!(f["convention"]["up"], "z");
    assert_eq!(f["convention"]["up_decided"], "forced");
    assert_eq!(doc["failed"], 0);
    assert_eq!(doc["sequence"]["frames"], 1);

    let (ok, stdout, _) = info(&["--json", file.to_str().unwrap()]);
    assert!(ok);
    let doc: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(doc["files"][0]["convention"]["units"], "cm");
    assert_eq!(doc["files"][0]["convention"]["up"], "y");
}

#[test]
fn a_missing_input_is_a_clear_error() {
    let (ok, _, stderr) = info(&["/nonexistent/scans"]);
    assert!(!ok);
    assert!(
        stderr.contains("/nonexistent/scans: no such file or folder"),
        "{stderr}"
    );
}
