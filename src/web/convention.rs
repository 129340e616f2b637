//! The sequence-level decision of units and up axis, from the bounds of every frame.

use crate::io::convention::{
    detect_convention, sequence_floor_axis, Bounds, Choice, Convention, Decided, UpAxis,
};
use glam::Vec3;
use wasm_bindgen::prelude::*;

/// Units and up axis of a whole sequence, decided once from the union of its frames' bounds.
#[wasm_bindgen]
#[derive(Clone, Copy, Debug)]
pub struct SequenceConvention {
    inner: Convention,
}

impl SequenceConvention {
    /// The core's convention.
    pub fn convention(&self) -> &Convention {
        &self.inner
    }
}

#[wasm_bindgen]
impl SequenceConvention {
    /// The length unit of the files: `mm`, `cm`, `dm` or `m`.
    #[wasm_bindgen(getter)]
    pub fn units(&self) -> String {
        self.inner.units.name().into()
    }

    /// The files' up axis: `y` or `z`.
    #[wasm_bindgen(getter)]
    pub fn up(&self) -> String {
        self.inner.up.to_string()
    }

    /// True when the units were detected rather than forced.
    #[wasm_bindgen(getter, js_name = unitsDetected)]
    pub fn units_detected(&self) -> bool {
        self.inner.units_decided == Decided::Detected
    }

    /// True when the up axis was detected rather than forced.
    #[wasm_bindgen(getter, js_name = upDetected)]
    pub fn up_detected(&self) -> bool {
        self.inner.up_decided == Decided::Detected
    }

    /// The person's apparent height in metres.
    #[wasm_bindgen(getter, js_name = heightM)]
    pub fn height_m(&self) -> f64 {
        self.inner.height_m
    }

    /// False when no unit makes the sequence a plausibly sized person.
    #[wasm_bindgen(getter)]
    pub fn plausible(&self) -> bool {
        self.inner.plausible
    }

    /// One line for people, e.g. `mm (detected), up +z (detected from the floor), height 1.74 m`.
    pub fn describe(&self) -> String {
        self.inner.describe()
    }
}

/// Decides the units and up axis of a sequence from its frames' bounds in the files' own frame
/// (`bounds`: min x y z, max x y z per frame, as `ParsedFrame.bounds` gives them) and the axis
/// each frame's floor lies across (`floors`: one `ParsedFrame.floor` per frame, `y`, `z` or empty
/// for none). `units` (`auto`, `mm`, `cm`, `dm`, `m`) and `up` (`auto`, `y`, `z`) force a value
/// when not `auto`.
#[wasm_bindgen(js_name = decideConvention)]
pub fn decide_convention(
    bounds: &[f32],
    floors: Vec<String>,
    units: &str,
    up: &str,
) -> Result<SequenceConvention, JsError> {
    let units: Choice<_> = units.parse().map_err(|e: String| JsError::new(&e))?;
    let up: Choice<_> = up.parse().map_err(|e: String| JsError::new(&e))?;
    if bounds.is_empty() || bounds.len() % 6 != 0 {
        return Err(JsError::new(&format!(
            "expected 6 numbers per frame's bounds, got {}",
            bounds.len()
        )));
    }
    if floors.len() != bounds.len() / 6 {
        return Err(JsError::new(&format!(
            "expected one floor per frame ({}), got {}",
            bounds.len() / 6,
            floors.len()
        )));
    }
    let floors = floors
        .iter()
        .map(|f| match f.as_str() {
            "" => Ok(None),
            axis => axis.parse::<UpAxis>().map(Some),
        })
        .collect::<Result<Vec<_>, String>>()
        .map_err(|e| JsError::new(&e))?;
    let union = bounds
        .chunks_exact(6)
        .map(|b| Bounds {
            min: Vec3::from_slice(&b[..3]),
            max: Vec3::from_slice(&b[3..]),
        })
        .reduce(Bounds::union)
        .filter(|b| b.min.is_finite() && b.max.is_finite())
        .ok_or_else(|| JsError::new("the frames' bounds are not finite"))?;
    Ok(SequenceConvention {
        inner: detect_convention(union, sequence_floor_axis(floors), units, up),
    })
}
