//! One parsed scan file, held in wasm memory until the sequence's convention is known; then its
//! points leave as typed arrays in bodyfuse's frame (metres, +Y up).

use super::convention::SequenceConvention;
use crate::io::convention::{Bounds, UpAxis};
use crate::io::ply::PlyMesh;
use crate::io::scan::parse_scan;
use js_sys::{Float32Array, Uint8Array};
use wasm_bindgen::prelude::*;

/// The colour of points in files without colours (a light grey).
pub const DEFAULT_COLOR: [u8; 4] = [200, 200, 200, 255];

/// A scan file as read: its points in the file's own frame and units, its bounds and warnings.
#[wasm_bindgen]
pub struct ParsedFrame {
    name: String,
    mesh: PlyMesh,
    bounds: Bounds,
    floor: Option<UpAxis>,
    warnings: Vec<String>,
}

/// Reads the PLY file `name` (a file name or relative path, used in messages) from `bytes`.
/// Fails with a message naming the file and the reason for a malformed or empty file.
#[wasm_bindgen(js_name = parseFrame)]
pub fn parse_frame(name: &str, bytes: &[u8]) -> Result<ParsedFrame, JsError> {
    ParsedFrame::read(name, bytes).map_err(|e| JsError::new(&e))
}

impl ParsedFrame {
    /// [`parse_frame`] with the message as a plain string.
    pub fn read(name: &str, bytes: &[u8]) -> Result<ParsedFrame, String> {
        let scan = parse_scan(name, bytes).map_err(|e| e.to_string())?;
        let (bounds, floor) = scan
            .convention_cues()
            .ok_or_else(|| format!("{name}: the file holds no usable points"))?;
        Ok(ParsedFrame {
            name: scan.name,
            bounds,
            floor,
            warnings: scan.ply.warnings.iter().map(ToString::to_string).collect(),
            mesh: scan.ply.mesh,
        })
    }

    /// The mesh as read.
    pub fn mesh(&self) -> &PlyMesh {
        &self.mesh
    }
}

#[wasm_bindgen]
impl ParsedFrame {
    /// The name it was read under.
    #[wasm_bindgen(getter)]
    pub fn name(&self) -> String {
        self.name.clone()
    }

    /// How many points (vertices) it has.
    #[wasm_bindgen(getter, js_name = pointCount)]
    pub fn point_count(&self) -> u32 {
        self.mesh.positions.len() as u32
    }

    /// How many triangles it has (0 for a point cloud).
    #[wasm_bindgen(getter, js_name = triangleCount)]
    pub fn triangle_count(&self) -> u32 {
        self.mesh.triangles.len() as u32
    }

    /// True when the file has per-vertex colours.
    #[wasm_bindgen(getter, js_name = hasColors)]
    pub fn has_colors(&self) -> bool {
        self.mesh.colors.is_some()
    }

    /// What the reader dropped or ignored, one sentence each.
    #[wasm_bindgen(getter)]
    pub fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    /// Bounds in the file's own frame and units: min x y z, max x y z.
    #[wasm_bindgen(getter)]
    pub fn bounds(&self) -> Vec<f32> {
        let (a, b) = (self.bounds.min, self.bounds.max);
        vec![a.x, a.y, a.z, b.x, b.y, b.z]
    }

    /// The axis of the file's frame that a floor lies across at the low end of the scan (`y` or
    /// `z`), or an empty string when the scan shows no floor: passed on to `decideConvention`.
    #[wasm_bindgen(getter)]
    pub fn floor(&self) -> String {
        self.floor.map(|axis| axis.to_string()).unwrap_or_default()
    }

    /// Positions in bodyfuse's frame (metres, +Y up) under the sequence's convention: x y z per
    /// point, in a fresh array the caller owns (its buffer can be transferred).
    pub fn positions(&self, convention: &SequenceConvention) -> Float32Array {
        let c = convention.convention();
        let flat: Vec<f32> = self
            .mesh
            .positions
            .iter()
            .flat_map(|&p| c.to_internal(p).to_array())
            .collect();
        Float32Array::from(flat.as_slice())
    }

    /// RGBA bytes per point (a light grey for files without colours), in a fresh array.
    pub fn colors(&self) -> Uint8Array {
        let flat: Vec<u8> = match &self.mesh.colors {
            Some(colors) => colors.iter().flatten().copied().collect(),
            None => DEFAULT_COLOR.repeat(self.mesh.positions.len()),
        };
        Uint8Array::from(flat.as_slice())
    }
}
