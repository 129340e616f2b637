//! `bodyfuse synth` and `bodyfuse eval` end to end: the folder layout, the preview, the metric of
//! the ground truth against itself, a fit of some frames, and named errors for bad arguments and
//! missing frames.
#![cfg(not(target_arch = "wasm32"))]

use std::path::Path;
use std::process::Command;

fn run(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_bodyfuse"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn copy_gt_as_result(seq: &Path, result: &Path, stems: &[&str]) {
    std::fs::create_dir_all(result.join("frames")).unwrap();
    for stem in stems {
        let name = format!("{stem}.body.ply");
        std::fs::copy(
            seq.join("gt").join(&name),
            result.join("frames").join(&name),
        )
        .unwrap();
    }
    std::fs::copy(
        seq.join("gt/body_tpose.ply"),
        result.join("fusion_shape.ply"),
    )
    .unwrap();
}

#[test]
fn synth_writes_the_layout_and_eval_of_ground_truth_is_zero() {
    let dir = tempfile::tempdir().unwrap();
    let seq = dir.path().join("seq");
    let seq_s = seq.to_str().unwrap();
    let (ok, _, err) = run(&[
        "synth",
        "-o",
        seq_s,
        "--outfit",
        "soccer",
        "--motion",
        "hips",
        "--frames",
        "2",
        "--points",
        "3000",
        "--preview",
        "--seed",
        "3",
    ]);
    assert!(ok, "{err}");
    let stems = ["soccer_hips.000000", "soccer_hips.000001"];
    for stem in stems {
        assert!(seq.join(format!("{stem}.ply")).is_file());
        assert!(seq.join(format!("gt/{stem}.body.ply")).is_file());
        assert_eq!(
            std::fs::metadata(seq.join(format!("gt/{stem}.labels.bin")))
                .unwrap()
                .len(),
            16 + 2 * 3000
        );
    }
    let png = std::fs::read(seq.join("preview.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let truth: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(seq.join("gt/truth.json")).unwrap()).unwrap();
    assert_eq!(truth["units"], "mm");
    assert_eq!(truth["frames"].as_array().unwrap().len(), 2);

    let result = dir.path().join("result");
    copy_gt_as_result(&seq, &result, &stems);
    let (ok, out, err) = run(&["eval", result.to_str().unwrap(), "--gt", seq_s, "--json"]);
    assert!(ok, "{err}");
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(report["mean_rms_mm"], 0.0);
    assert_eq!(report["fusion_shape"]["error_mm"]["rms"], 0.0);
    // Every body region of the default model, none off.
    let regions = report["regions"].as_array().unwrap();
    let names: Vec<&str> = regions
        .iter()
        .map(|r| r["region"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "head",
            "torso",
            "upper_arms",
            "forearms",
            "hands",
            "thighs",
            "shins",
            "feet"
        ]
    );
    let vertices: u64 = regions
        .iter()
        .map(|r| r["vertices"].as_u64().unwrap())
        .sum();
    assert_eq!(vertices, truth["model"]["vertices"].as_u64().unwrap());
    for r in regions
        .iter()
        .chain(report["fusion_shape_regions"].as_array().unwrap())
    {
        assert_eq!(
            (r["rms_mm"].as_f64(), r["mean_offset_mm"].as_f64()),
            (Some(0.0), Some(0.0))
        );
    }
    assert!(result.join("eval.json").is_file());
    let (ok, table, _) = run(&["eval", result.to_str().unwrap(), "--gt", seq_s]);
    assert!(ok && table.contains("average of 2 frames"), "{table}");
    assert!(
        table.contains("by region") && table.contains("thighs"),
        "{table}"
    );

    // A missing result frame is an error naming it.
    std::fs::remove_file(result.join("frames/soccer_hips.000001.body.ply")).unwrap();
    let (ok, _, err) = run(&["eval", result.to_str().unwrap(), "--gt", seq_s]);
    assert!(!ok && err.contains("soccer_hips.000001.body.ply"), "{err}");

    // With a result.json, only the frames it lists with a body are evaluated, and the others
    // are named with why: a fit of some of the frames (`--frames`), or one that skipped a frame.
    let listing = |frames: serde_json::Value| {
        let doc = serde_json::json!({ "frames": frames });
        std::fs::write(result.join("result.json"), doc.to_string()).unwrap();
    };
    listing(serde_json::json!([{"stem": "soccer_hips.000000", "status": "fitted"}]));
    let (ok, table, err) = run(&["eval", result.to_str().unwrap(), "--gt", seq_s]);
    assert!(ok, "{err}");
    assert!(table.contains("average of 1 frames"), "{table}");
    assert!(
        table.contains("soccer_hips.000001 (not among the fit's frames)"),
        "{table}"
    );
    listing(serde_json::json!([
        {"stem": "soccer_hips.000000", "status": "fitted"},
        {"stem": "soccer_hips.000001", "status": "skipped", "reason": "no body here"},
    ]));
    let (ok, out, err) = run(&["eval", result.to_str().unwrap(), "--gt", seq_s, "--json"]);
    assert!(ok, "{err}");
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(report["frames"].as_array().unwrap().len(), 1);
    assert_eq!(
        report["left_out"][0],
        "soccer_hips.000001 (skipped by the fit: no body here)"
    );
    // A frame it lists as fitted must have its body.
    listing(serde_json::json!([
        {"stem": "soccer_hips.000000", "status": "fitted"},
        {"stem": "soccer_hips.000001", "status": "fitted"},
    ]));
    let (ok, _, err) = run(&["eval", result.to_str().unwrap(), "--gt", seq_s]);
    assert!(!ok && err.contains("soccer_hips.000001.body.ply"), "{err}");
    // Another tool's result.json, whose frames have no stems, is matched by index.
    std::fs::copy(
        seq.join("gt/soccer_hips.000000.body.ply"),
        result.join("frames/soccer_hips.000001.body.ply"),
    )
    .unwrap();
    listing(serde_json::json!([{"joints": []}, {"joints": []}]));
    let (ok, table, err) = run(&["eval", result.to_str().unwrap(), "--gt", seq_s]);
    assert!(ok && table.contains("average of 2 frames"), "{err}{table}");
    // One that lists none of the ground truth's frames is an error.
    listing(serde_json::json!([{"stem": "other.000000", "status": "fitted"}]));
    let (ok, _, err) = run(&["eval", result.to_str().unwrap(), "--gt", seq_s]);
    assert!(!ok && err.contains("none of its frames"), "{err}");
}

#[test]
fn bad_arguments_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x");
    let out = out.to_str().unwrap();
    let (ok, _, err) = run(&["synth", "-o", out, "--outfit", "tuxedo"]);
    assert!(
        !ok && err.contains("tuxedo") && err.contains("shortlong"),
        "{err}"
    );
    let (ok, _, err) = run(&["synth", "-o", out, "--motion", "moonwalk"]);
    assert!(!ok && err.contains("moonwalk"), "{err}");
    let (ok, _, err) = run(&["eval", out, "--gt", dir.path().to_str().unwrap()]);
    assert!(!ok && err.contains("truth.json"), "{err}");
}
