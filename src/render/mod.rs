//! The wgpu renderer (wasm32 only): scans and body overlays, WebGPU or WebGL2.
