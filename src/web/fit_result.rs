//! A finished fit as JavaScript sees it: per frame the posed detailed body (Eq. 8) in
//! bodyfuse's frame (metres, +Y up, like the viewer's scan points), the fusion shape T_Fu, the
//! model's faces, and the `fit` output folder's files (`result.json`, `result.glb`, PLYs) as
//! bytes. Every array getter returns a fresh typed array whose buffer can be transferred.

use crate::model::BodyModel;
use crate::output::{fit_output_files, OutputFile};
use crate::pipeline::{FrameStatus, SequenceResult};
use glam::DVec3;
use js_sys::{Float32Array, Uint32Array, Uint8Array};
use wasm_bindgen::prelude::*;

/// The result of [`super::fit::fit_sequence_js`].
#[wasm_bindgen]
pub struct FitResult {
    result: SequenceResult,
    files: Vec<OutputFile>,
    triangles: Vec<u32>,
}

impl FitResult {
    /// The result and its output files for `model`.
    pub fn new(model: &BodyModel, result: SequenceResult) -> Result<FitResult, String> {
        let files = fit_output_files(model, &result)?;
        let triangles = model.data().triangles.iter().flatten().copied().collect();
        Ok(FitResult {
            result,
            files,
            triangles,
        })
    }

    /// The core's result.
    pub fn sequence_result(&self) -> &SequenceResult {
        &self.result
    }

    /// The output files.
    pub fn output_files(&self) -> &[OutputFile] {
        &self.files
    }

    fn frame(&self, k: u32) -> Result<&crate::pipeline::FrameResult, JsError> {
        self.result.frames.get(k as usize).ok_or_else(|| {
            JsError::new(&format!(
                "frame {k} is out of range ({} frames)",
                self.result.frames.len()
            ))
        })
    }
}

fn float32(points: &[DVec3]) -> Float32Array {
    let flat: Vec<f32> = points.iter().flat_map(|p| p.as_vec3().to_array()).collect();
    Float32Array::from(flat.as_slice())
}

#[wasm_bindgen]
impl FitResult {
    /// Frames of the fitted sequence (skipped ones included).
    #[wasm_bindgen(getter, js_name = frameCount)]
    pub fn frame_count(&self) -> u32 {
        self.result.frames.len() as u32
    }

    /// Position of result frame `k` among the files given to the fit (natural order).
    #[wasm_bindgen(js_name = frameIndex)]
    pub fn frame_index(&self, k: u32) -> Result<u32, JsError> {
        Ok(self.frame(k)?.index as u32)
    }

    /// The file name of result frame `k`.
    #[wasm_bindgen(js_name = frameName)]
    pub fn frame_name(&self, k: u32) -> Result<String, JsError> {
        Ok(self.frame(k)?.name.clone())
    }

    /// `fitted`, `tracking-failed` (the body is T_Fu in the frame's pose) or `skipped`.
    #[wasm_bindgen(js_name = frameStatus)]
    pub fn frame_status(&self, k: u32) -> Result<String, JsError> {
        Ok(match self.frame(k)?.status {
            FrameStatus::Fitted => "fitted",
            FrameStatus::TrackingFailed(_) => "tracking-failed",
            FrameStatus::Skipped(_) => "skipped",
        }
        .into())
    }

    /// The posed detailed body of result frame `k` (x y z per vertex, metres, +Y up), or
    /// `undefined` for a skipped frame.
    #[wasm_bindgen(js_name = frameBody)]
    pub fn frame_body(&self, k: u32) -> Result<Option<Float32Array>, JsError> {
        Ok(self.frame(k)?.body().map(float32))
    }

    /// T_Fu in the canonical pose (x y z per vertex, metres, +Y up).
    #[wasm_bindgen(js_name = fusionShape)]
    pub fn fusion_shape(&self) -> Float32Array {
        float32(&self.result.fusion_shape.template)
    }

    /// The body model's triangles (three vertex indices each) for every body above.
    pub fn faces(&self) -> Uint32Array {
        Uint32Array::from(self.triangles.as_slice())
    }

    /// How many output files there are.
    #[wasm_bindgen(getter, js_name = fileCount)]
    pub fn file_count(&self) -> u32 {
        self.files.len() as u32
    }

    /// Output file `i`'s path in the output folder (`result.glb`, `frames/<stem>.body.ply`, ...).
    #[wasm_bindgen(js_name = filePath)]
    pub fn file_path(&self, i: u32) -> Result<String, JsError> {
        self.files
            .get(i as usize)
            .map(|f| f.path.clone())
            .ok_or_else(|| JsError::new(&format!("no output file {i}")))
    }

    /// Output file `i`'s bytes.
    #[wasm_bindgen(js_name = fileBytes)]
    pub fn file_bytes(&self, i: u32) -> Result<Uint8Array, JsError> {
        self.files
            .get(i as usize)
            .map(|f| Uint8Array::from(f.bytes.as_slice()))
            .ok_or_else(|| JsError::new(&format!("no output file {i}")))
    }

    /// Every warning raised, in order (each names its file).
    #[wasm_bindgen(getter)]
    pub fn warnings(&self) -> Vec<String> {
        self.result.warnings.clone()
    }

    /// Wall-clock seconds of the whole fit.
    #[wasm_bindgen(getter)]
    pub fn seconds(&self) -> f64 {
        self.result.timings.total
    }

    /// One line for people: frames fitted, units, labels, seconds.
    pub fn describe(&self) -> String {
        let r = &self.result;
        format!(
            "fitted {} of {} frame(s); input {}; labels {}; {:.1} s",
            r.fitted().count(),
            r.frames.len(),
            r.convention.describe(),
            r.segmentation_mode,
            r.timings.total
        )
    }
}
