//! Pictures of scans for people to judge: a small CPU rasteriser of coloured points (depth-tested
//! square splats, orthographic front and side views) and a PNG encoder. Used by
//! `bodyfuse synth --preview`; plain computation, so it also runs in wasm.

mod encode;
mod raster;

pub use encode::encode_png;
pub use raster::{contact_sheet, render_points, Image, View};
