//! The worker's entry point to the sequence pipeline (section 4): named PLY bytes in, the
//! embedded body model, progress to a callback, cancel through a shared flag, a [`FitResult`]
//! out. Runs synchronously: call it in a worker, never on the page's thread.

use super::fit_options::parse_fit_options;
use super::fit_progress::JsProgress;
use super::fit_result::FitResult;
use crate::model::default_model::default_model;
use crate::pipeline::{fit_sequence, PipelineError, ScanSequence};
use js_sys::{Array, Function, Int32Array, Reflect, Uint8Array};
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

/// Fits a sequence. `files`: an array of `{ name, bytes }` (`bytes` a `Uint8Array` of a PLY
/// file; frames are taken in the natural order of the names). `options`: JSON, see
/// docs/browser.md (`{"allCloth":false,"units":"auto","up":"auto","frames":"0:","effort":"full"}`).
/// `on_progress(event)` gets every stage, frame and iteration event. `cancel`: an `Int32Array`
/// (over a `SharedArrayBuffer`) whose element 0 the page sets to nonzero to stop the run.
///
/// Errors: an `Error` whose message names the file and reason; a cancelled run throws an
/// `Error` named `AbortError`.
#[wasm_bindgen(js_name = fitSequence)]
pub fn fit_sequence_js(
    files: &Array,
    options: &str,
    on_progress: Option<Function>,
    cancel: Option<Int32Array>,
) -> Result<FitResult, JsValue> {
    super::install_panic_hook();
    let settings = parse_fit_options(options).map_err(error)?;
    let named = named_files(files).map_err(error)?;
    let sequence = ScanSequence::from_bytes(named, settings.selection);
    let mut progress = JsProgress::new(on_progress.as_ref(), cancel);
    let model = default_model();
    match fit_sequence(model, sequence, &settings.options, &mut progress) {
        Ok(result) => FitResult::new(model, result).map_err(error),
        Err(_) if progress.callback_error.is_some() => {
            Err(error(progress.callback_error.take().unwrap_or_default()))
        }
        Err(PipelineError::Cancelled) => {
            let e = js_sys::Error::new("the fit was cancelled");
            e.set_name("AbortError");
            Err(e.into())
        }
        Err(e) => Err(error(e.to_string())),
    }
}

fn error(message: impl AsRef<str>) -> JsValue {
    js_sys::Error::new(message.as_ref()).into()
}

/// `[{ name, bytes }]` as owned `(name, bytes)` pairs; the message names the bad entry.
fn named_files(files: &Array) -> Result<Vec<(String, Vec<u8>)>, String> {
    if files.length() == 0 {
        return Err("no files to fit".into());
    }
    files
        .iter()
        .enumerate()
        .map(|(i, entry)| {
            let name = Reflect::get(&entry, &"name".into())
                .ok()
                .and_then(|n| n.as_string())
                .ok_or_else(|| format!("file {i}: no name"))?;
            let bytes = Reflect::get(&entry, &"bytes".into())
                .ok()
                .and_then(|b| b.dyn_into::<Uint8Array>().ok())
                .ok_or_else(|| format!("{name}: its bytes are not a Uint8Array"))?;
            Ok((name, bytes.to_vec()))
        })
        .collect()
}
