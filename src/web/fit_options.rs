//! The fit options the worker passes as JSON: `allCloth`, `keepFloor`, `footwear`, `units`, `up`,
//! `frames`, `effort` and `weights`, turned into the core's [`PipelineOptions`] and [`FrameSelection`].

use crate::io::convention::Choice;
use crate::pipeline::{parse_weight_overrides, Budget, FrameSelection, PipelineOptions};
use serde::Deserialize;

/// The JSON the worker sends; every field is optional.
#[derive(Debug, Default, Deserialize)]
#[serde(default, deny_unknown_fields, rename_all = "camelCase")]
struct FitOptionsJson {
    /// Every point is cloth (the paper's all-cloth mode).
    all_cloth: bool,
    /// Keep each scan's floor points (dropped by default).
    keep_floor: bool,
    /// `auto` (default), `shoes` or `barefoot` (as `bodyfuse fit --footwear`).
    footwear: Option<String>,
    /// `auto` (default), `mm`, `cm`, `dm` or `m`.
    units: Option<String>,
    /// `auto` (default), `y` or `z`.
    up: Option<String>,
    /// `A:B[:STEP]` over the loaded frames (default: all).
    frames: Option<String>,
    /// `full` (default: the pipeline's own budgets) or `preview` ([`Budget::PREVIEW`]).
    effort: Option<String>,
    /// Weight overrides, e.g. `fit=1,coupling=2` (as `bodyfuse fit --weights`).
    weights: Option<String>,
}

/// What a fit in the browser runs with.
#[derive(Clone, Debug, PartialEq)]
pub struct FitSettings {
    /// The pipeline's options.
    pub options: PipelineOptions,
    /// Which of the given frames to fit.
    pub selection: FrameSelection,
}

/// Parses the worker's options JSON (`{}` or empty for the defaults); the message names the bad
/// field and value.
pub fn parse_fit_options(json: &str) -> Result<FitSettings, String> {
    let text = if json.trim().is_empty() { "{}" } else { json };
    let o: FitOptionsJson = serde_json::from_str(text).map_err(|e| format!("fit options: {e}"))?;
    let auto = |v: &Option<String>| v.clone().unwrap_or_else(|| "auto".into());
    let mut options = PipelineOptions {
        all_cloth: o.all_cloth,
        units: auto(&o.units)
            .parse::<Choice<_>>()
            .map_err(|e| format!("fit options: units: {e}"))?,
        up: auto(&o.up)
            .parse::<Choice<_>>()
            .map_err(|e| format!("fit options: up: {e}"))?,
        ..PipelineOptions::default()
    };
    if o.keep_floor {
        options.floor = None;
    }
    if let Some(f) = &o.footwear {
        options.footwear = f.parse().map_err(|e| format!("fit options: {e}"))?;
    }
    match o.effort.as_deref().unwrap_or("full") {
        "full" => {}
        "preview" => Budget::PREVIEW.apply(&mut options),
        other => {
            return Err(format!(
                "fit options: effort: unknown value {other:?} (expected full or preview)"
            ))
        }
    }
    if let Some(spec) = &o.weights {
        parse_weight_overrides(spec, &mut options.weights)
            .map_err(|e| format!("fit options: {e}"))?;
    }
    let selection = match &o.frames {
        Some(s) if !s.trim().is_empty() => s.parse().map_err(|e| format!("fit options: {e}"))?,
        _ => FrameSelection::ALL,
    };
    options
        .validate()
        .map_err(|e| format!("fit options: {e}"))?;
    Ok(FitSettings { options, selection })
}
