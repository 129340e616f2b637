//! The output folder of `bodyfuse fit` (DESIGN.md), as bytes: the command line writes the files,
//! the browser offers them for download. Meshes are in the input's frame and units;
//! `result.glb` is in glTF's frame (metres, +Y up).
//!
//! - `fusion_shape.ply`: T_Fu (Eq. 7), canonical pose, no translation;
//! - `fusion_scan.ply`: the fusion scan (section 4.2), coloured by variance across frames;
//! - `frames/<stem>.body.ply`: the posed detailed body of each frame (Eq. 8);
//! - `frames/<stem>.alignment.ply`: the posed cloth alignment of each frame (section 4.2);
//! - `result.glb`: T_Fu skinned, animated with every fitted frame's pose;
//! - `result.json`: the rest ([`super::result_json`]).

use super::frame_mesh::mesh_ply;
use super::fusion_scan_ply::fusion_scan_ply;
use super::result_glb::{write_result_glb, AnimatedBody};
use super::result_json::result_json;
use crate::model::BodyModel;
use crate::pipeline::SequenceResult;

/// One file of the output folder: its path relative to the folder (`/`-separated) and bytes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OutputFile {
    /// Relative path, e.g. `frames/soccer_hips.000003.body.ply`.
    pub path: String,
    /// The contents.
    pub bytes: Vec<u8>,
}

/// Every file of the output folder for `result`, in a fixed order.
pub fn fit_output_files(
    model: &BodyModel,
    result: &SequenceResult,
) -> Result<Vec<OutputFile>, String> {
    let c = &result.convention;
    let tris = &model.data().triangles;
    let mut files = Vec::new();
    let mut add = |path: String, bytes: Vec<u8>| files.push(OutputFile { path, bytes });
    add(
        "fusion_shape.ply".into(),
        mesh_ply(
            &result.fusion_shape.template,
            tris,
            c,
            &["bodyfuse fusion shape T_Fu (Eq. 7), canonical pose (theta = 0, no translation)"],
        )?,
    );
    add(
        "fusion_scan.ply".into(),
        fusion_scan_ply(&result.fusion_scan, c)?,
    );
    for f in &result.frames {
        let Some(body) = f.body() else { continue };
        let body_comment = format!("bodyfuse detailed body (Eq. 8), posed, frame {}", f.stem);
        add(
            format!("frames/{}.body.ply", f.stem),
            mesh_ply(body, tris, c, &[&body_comment])?,
        );
        if let Some(a) = &f.alignment {
            let comment = format!(
                "bodyfuse cloth alignment (section 4.2), posed, frame {}",
                f.stem
            );
            add(
                format!("frames/{}.alignment.ply", f.stem),
                mesh_ply(&a.posed, tris, c, &[&comment])?,
            );
        }
    }
    let fitted: Vec<_> = result.fitted().collect();
    if !fitted.is_empty() {
        let poses: Vec<_> = fitted
            .iter()
            .map(|f| f.tracking.as_ref().expect("fitted").state.pose.clone())
            .collect();
        let times: Vec<f64> = fitted
            .iter()
            .map(|f| f.index as f64 / result.options.fps)
            .collect();
        let names: Vec<String> = fitted.iter().map(|f| f.stem.clone()).collect();
        add(
            "result.glb".into(),
            write_result_glb(&AnimatedBody {
                model,
                template: &result.fusion_shape.template,
                beta: &result.fusion_shape.beta,
                poses: &poses,
                times: &times,
                frame_names: &names,
            })?,
        );
    }
    let json = serde_json::to_string_pretty(&result_json(model, result))
        .map_err(|e| format!("result.json: {e}"))?;
    add("result.json".into(), json.into_bytes());
    Ok(files)
}
