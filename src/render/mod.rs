//! The wgpu renderer (wasm32 only): scan points and fitted bodies as splats, WebGPU or WebGL2, drawn to a canvas
//! or offscreen with a pixel readback. A leaf: the core never imports it.

pub mod camera;
pub mod gpu;
pub mod mesh_splats;
pub mod offscreen;
pub mod points;
pub mod renderer;

pub use camera::OrbitCamera;
pub use gpu::{resolve, Backend, BackendChoice, GpuError};
pub use renderer::{Readback, Renderer, BACKGROUND, DEFAULT_POINT_SIZE};
