//! `bodyfuse fit` end to end on a tiny synthetic sequence written in metres: the output folder
//! of DESIGN.md, `--frames` selection, outputs in the input's units.
#![cfg(not(target_arch = "wasm32"))]

use bodyfuse::io::ply::{read_ply, write_ply_to_vec, Format};
use bodyfuse::pipeline::poses::NEIGHBOUR_ROUNDS;
use std::path::Path;
use std::process::Command;

fn run(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_bodyfuse"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Rewrites every scan of `dir` from millimetres to metres.
fn to_metres(dir: &Path) -> Vec<String> {
    let mut stems = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "ply") {
            let mut ply = read_ply(&std::fs::read(&path).unwrap()).unwrap();
            for p in &mut ply.mesh.positions {
                *p /= 1000.0;
            }
            let bytes = write_ply_to_vec(&ply.mesh, Format::BinaryLittleEndian, &[]).unwrap();
            std::fs::write(&path, bytes).unwrap();
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            stems.push(name.trim_end_matches(".ply").to_string());
        }
    }
    stems.sort();
    stems
}

#[test]
fn fit_writes_the_folder_for_the_selected_frames_in_the_input_units() {
    let dir = tempfile::tempdir().unwrap();
    let scans = dir.path().join("scans");
    let out = dir.path().join("fit");
    let s = |p: &Path| p.to_string_lossy().into_owned();
    let (ok, err) = run(&[
        "synth",
        "-o",
        &s(&scans),
        "--frames",
        "3",
        "--points",
        "4000",
        "--outfit",
        "soccer",
    ]);
    assert!(ok, "{err}");
    let stems = to_metres(&scans);
    assert_eq!(stems.len(), 3);
    let (ok, err) = run(&[
        "fit",
        &s(&scans),
        "-o",
        &s(&out),
        "--frames",
        "0:3:2",
        "--shape-inertia",
        "0.25",
        "--footwear",
        "barefoot",
        "--tracking-coupling",
        "2.5",
        "--fusion-shape-prior",
        "0.0002",
        "--poses-fit",
        "0.5",
        "--fusion-skin-consistency",
        "3",
        "--fusion-beta",
        "poses",
        "--no-pose-restart",
    ]);
    assert!(ok, "{err}");
    for f in [
        "fusion_shape.ply",
        "fusion_scan.ply",
        "result.glb",
        "result.json",
    ] {
        assert!(out.join(f).is_file(), "{f} missing; {err}");
    }
    for (k, stem) in stems.iter().enumerate() {
        let body = out.join(format!("frames/{stem}.body.ply"));
        let alignment = out.join(format!("frames/{stem}.alignment.ply"));
        assert_eq!(body.is_file(), k != 1, "{}", body.display());
        assert_eq!(alignment.is_file(), k != 1, "{}", alignment.display());
        if k == 1 {
            continue;
        }
        let mesh = read_ply(&std::fs::read(&body).unwrap()).unwrap().mesh;
        let ys = mesh.positions.iter().map(|p| p.y);
        let height = ys.clone().fold(f32::MIN, f32::max) - ys.fold(f32::MAX, f32::min);
        assert!(
            (1.4..2.1).contains(&height),
            "height {height} (metres expected)"
        );
        assert!(!mesh.triangles.is_empty());
    }
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("result.json")).unwrap()).unwrap();
    assert_eq!(json["convention"]["units"], "m", "{}", json["convention"]);
    assert_eq!(json["frames"].as_array().map(Vec::len), Some(2));
    // Every option that shapes the result is recorded, and every term's energy.
    let p = &json["parameters"];
    assert_eq!(p["weights"]["foot_flat"], 100.0, "{p}");
    assert_eq!(p["floor_margin_mm"], 10.0, "{p}");
    // The footwear given on the command line is used as is, with no gap measured.
    assert_eq!(p["footwear"], "barefoot", "{p}");
    assert!(p["feet_gap_mm"].is_null(), "{p}");
    assert!(p["fusion"]["refine_rounds"].is_u64(), "{p}");
    assert!(p["tracking"]["free_pose"].is_boolean(), "{p}");
    assert_eq!(p["alignment"]["shape_inertia"], 0.25, "{p}");
    assert_eq!(p["tracking"]["coupling_scale"], 2.5, "{p}");
    assert_eq!(p["fusion"]["shape_prior"], 0.0002, "{p}");
    assert_eq!(json["fusion_shape"]["shape_prior"], 0.0002, "{json}");
    assert_eq!(p["poses"]["fit_weight"]["with_skin"], 0.5, "{p}");
    assert_eq!(p["poses"]["fit_weight"]["without_skin"], 0.5, "{p}");
    // Eq. 7's lambda_fit by default: 1 with skin points, the per-frame weight all cloth.
    assert_eq!(p["fusion"]["fit_weight"]["with_skin"], 1.0, "{p}");
    assert_eq!(
        p["fusion"]["fit_weight"]["without_skin"], p["weights"]["fit"],
        "{p}"
    );
    assert!(p["fusion_scan"]["max_inward_offset_mm"].is_f64(), "{p}");
    assert_eq!(p["fusion"]["skin_consistency_mm"], 3.0, "{p}");
    // Held, the fusion shape's beta is the per-frame fits' typical shape it was unposed with.
    assert_eq!(p["fusion"]["beta"], "poses", "{p}");
    let fusion = &json["fusion_shape"];
    assert_eq!(fusion["beta_held"], true, "{fusion}");
    let leg_skin = fusion["leg_skin_fraction"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&leg_skin), "{fusion}");
    assert_eq!(json["beta"], json["unposing_beta"], "{json}");
    let (ok, err) = run(&["fit", &s(&scans), "-o", &s(&out), "--shape-inertia=-1"]);
    assert!(!ok && err.contains("shape inertia"), "{err}");
    let (ok, err) = run(&["fit", &s(&scans), "-o", &s(&out), "--tracking-coupling=nan"]);
    assert!(!ok && err.contains("tracking coupling"), "{err}");
    let (ok, err) = run(&["fit", &s(&scans), "-o", &s(&out), "--fusion-shape-prior=-1"]);
    assert!(!ok && err.contains("fusion shape prior"), "{err}");
    let (ok, err) = run(&["fit", &s(&scans), "-o", &s(&out), "--poses-fit=-1"]);
    assert!(!ok && err.contains("poses fit weight"), "{err}");
    let (ok, err) = run(&[
        "fit",
        &s(&scans),
        "-o",
        &s(&out),
        "--fusion-skin-consistency=-1",
    ]);
    assert!(!ok && err.contains("fusion skin consistency"), "{err}");
    let (ok, err) = run(&["fit", &s(&scans), "-o", &s(&out), "--fusion-beta=sometimes"]);
    assert!(
        !ok && err.contains("expected auto, fitted or poses"),
        "{err}"
    );
    let fitted = &json["frames"][0];
    assert!(
        fitted["tracking"]["energies"]["foot_flat"].is_f64(),
        "{fitted}"
    );
    // Each tracked body and the fusion shape are measured against their scans, and the limits
    // they had to meet are recorded.
    let median = |a: &serde_json::Value| a["median_distance_mm"].as_f64().unwrap_or(f64::NAN);
    assert!(median(&fitted["tracking"]["agreement"]) < 30.0, "{fitted}");
    assert!(median(&fusion["agreement"]) < 30.0, "{fusion}");
    assert_eq!(fitted["tracking"]["agreement"]["meets_acceptance"], true);
    assert_eq!(fusion["agreement"]["meets_acceptance"], true);
    for stage in ["tracking", "fusion"] {
        let limits = &p[stage]["acceptance"];
        assert_eq!(limits["max_median_distance_mm"], 30.0, "{limits}");
        assert_eq!(limits["near_mm"], 50.0, "{limits}");
    }
    assert_eq!(p["tracking"]["check_points"], 3000, "{p}");
    // The second frame's alignment also tried a restart (the default rule runs one after an
    // initialised frame), whose energy is recorded; the first had none.
    assert_eq!(p["alignment"]["restart"]["mode"], "helping", "{p}");
    assert_eq!(p["alignment"]["restart"]["energy_ratio"], 1.02, "{p}");
    assert!(fitted["alignment"]["restart_energy"].is_null(), "{fitted}");
    let second = &json["frames"][1]["alignment"];
    assert!(second["restart_energy"].is_f64(), "{second}");
    // The model-only poses were fitted from the alignments alone, as asked.
    assert_eq!(p["poses"]["restart"], false, "{p}");
    assert_eq!(json["poses"]["alignments_astray"], false, "{json}");
    let model_only = &fitted["model_only"];
    assert!(model_only["energy_from_alignment"].is_f64(), "{model_only}");
    assert!(
        model_only["energy_from_initialisation"].is_null(),
        "{model_only}"
    );
    assert_eq!(model_only["restarted"], false, "{model_only}");
    assert!(
        model_only["energy_from_neighbour"].is_null(),
        "{model_only}"
    );
    assert_eq!(model_only["start"], "alignment", "{model_only}");
    assert!(model_only["start_frame"].is_null(), "{model_only}");
    assert_eq!(model_only["energy"], model_only["energy_from_alignment"]);
    assert_eq!(p["poses"]["neighbour_rounds"], NEIGHBOUR_ROUNDS, "{p}");
    let glb = std::fs::read(out.join("result.glb")).unwrap();
    assert_eq!(&glb[..4], b"glTF");
    let (ok, err) = run(&["fit", &s(&dir.path().join("nothing")), "-o", &s(&out)]);
    assert!(!ok);
    assert!(err.contains("nothing"), "{err}");
}
