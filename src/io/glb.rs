//! The glTF 2.0 binary container (`.glb`): one buffer of typed accessors and a JSON document,
//! as the body model files and the fit's `result.glb` are written.

use glam::DVec3;
use serde_json::{json, Value};

/// glTF component type of 32-bit floats.
pub const FLOAT: u32 = 5126;
/// glTF component type of unsigned bytes.
pub const UBYTE: u32 = 5121;
/// glTF component type of unsigned 32-bit integers.
pub const UINT: u32 = 5125;
/// Buffer-view target of vertex attributes.
pub const ARRAY_BUFFER: u32 = 34962;
/// Buffer-view target of vertex indices.
pub const ELEMENT_ARRAY_BUFFER: u32 = 34963;

/// One binary buffer with a view per accessor, each 4-byte aligned; `finish` wraps a glTF JSON
/// document and the buffer into the `.glb` container.
#[derive(Default)]
pub struct GlbBuilder {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl GlbBuilder {
    /// Appends raw element bytes as a new buffer view and accessor; returns the accessor index.
    pub fn push(
        &mut self,
        bytes: &[u8],
        component: u32,
        ty: &str,
        count: usize,
        target: Option<u32>,
        bounds: Option<(Vec<f32>, Vec<f32>)>,
    ) -> usize {
        while self.bin.len() % 4 != 0 {
            self.bin.push(0);
        }
        let mut view =
            json!({"buffer": 0, "byteOffset": self.bin.len(), "byteLength": bytes.len()});
        if let Some(t) = target {
            view["target"] = json!(t);
        }
        self.bin.extend_from_slice(bytes);
        self.views.push(view);
        let mut acc = json!({"bufferView": self.views.len() - 1, "componentType": component, "count": count, "type": ty});
        if let Some((min, max)) = bounds {
            acc["min"] = json!(min);
            acc["max"] = json!(max);
        }
        self.accessors.push(acc);
        self.accessors.len() - 1
    }

    /// `f32` data with `width` components per element (`ty` names it).
    pub fn floats(
        &mut self,
        data: &[f32],
        width: usize,
        ty: &str,
        target: Option<u32>,
        bounds: bool,
    ) -> usize {
        let count = data.len() / width;
        let b = bounds.then(|| {
            let mut min = vec![f32::INFINITY; width];
            let mut max = vec![f32::NEG_INFINITY; width];
            for e in data.chunks_exact(width) {
                for c in 0..width {
                    min[c] = min[c].min(e[c]);
                    max[c] = max[c].max(e[c]);
                }
            }
            (min, max)
        });
        self.push(bytemuck::cast_slice(data), FLOAT, ty, count, target, b)
    }

    /// `DVec3` data stored as `f32` `VEC3` elements.
    pub fn vec3s(&mut self, data: &[DVec3], target: Option<u32>, bounds: bool) -> usize {
        let flat: Vec<f32> = data.iter().flat_map(|v| v.as_vec3().to_array()).collect();
        self.floats(&flat, 3, "VEC3", target, bounds)
    }

    /// Adds the accessors, views and buffer to `doc` and returns the `.glb` bytes.
    pub fn finish(mut self, mut doc: Value) -> Vec<u8> {
        while self.bin.len() % 4 != 0 {
            self.bin.push(0);
        }
        doc["accessors"] = Value::Array(self.accessors);
        doc["bufferViews"] = Value::Array(self.views);
        doc["buffers"] = json!([{"byteLength": self.bin.len()}]);
        let mut text = serde_json::to_vec(&doc).expect("JSON values serialise");
        while text.len() % 4 != 0 {
            text.push(b' ');
        }
        let total = 12 + 8 + text.len() + 8 + self.bin.len();
        let mut out = Vec::with_capacity(total);
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&(text.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&text);
        out.extend_from_slice(&(self.bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&self.bin);
        out
    }
}
