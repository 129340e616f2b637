//! A built-in demo sequence: synthetic clothed scans (`crate::synth`) as PLY files, so a first
//! visit (and the browser tests) can load and fit something without any file.

use crate::model::default_model::default_model;
use crate::synth::scanner::ScannerConfig;
use crate::synth::{Generator, SynthConfig};
use js_sys::{Array, Object, Reflect, Uint8Array};
use wasm_bindgen::prelude::*;

/// `frames` synthetic scans (1 to 60) of `points` points each (500 to 200,000) of the default
/// subject in the `shortlong` outfit, as `[{ name, bytes }]` PLY files (millimetres, +Y up,
/// coloured), deterministic for a `seed`.
#[wasm_bindgen(js_name = demoSequence)]
pub fn demo_sequence(frames: u32, points: u32, seed: u32) -> Result<Array, JsError> {
    if !(1..=60).contains(&frames) {
        return Err(JsError::new(&format!(
            "demo: {frames} frames (expected 1 to 60)"
        )));
    }
    if !(500..=200_000).contains(&points) {
        return Err(JsError::new(&format!(
            "demo: {points} points per scan (expected 500 to 200000)"
        )));
    }
    let config = SynthConfig {
        frames: frames as usize,
        scanner: ScannerConfig {
            points: points as usize,
            ..ScannerConfig::default()
        },
        seed: u64::from(seed),
        ..SynthConfig::default()
    };
    let generator =
        Generator::new(default_model(), config).map_err(|e| JsError::new(&format!("demo: {e}")))?;
    let out = Array::new();
    for (name, bytes) in generator.scan_files("bodyfuse demo sequence (synthetic)") {
        let entry = Object::new();
        Reflect::set(&entry, &"name".into(), &name.into())
            .map_err(|_| JsError::new("demo: cannot build the file list"))?;
        Reflect::set(&entry, &"bytes".into(), &Uint8Array::from(bytes.as_slice()))
            .map_err(|_| JsError::new("demo: cannot build the file list"))?;
        out.push(&entry);
    }
    Ok(out)
}
