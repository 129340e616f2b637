//! bodyfuse: body shape under clothing from 3D scan sequences.
//!
//! The method is Zhang, Pujades, Black, Pons-Moll, "Detailed, accurate, human shape estimation
//! from clothed 3D scan sequences" (CVPR 2017, "BUFF"). The core (everything but `web` and
//! `render`) is plain Rust that runs natively and in WebAssembly; data flows one way:
//! `io` -> model/geometry -> segment -> fitting -> pipeline -> outputs. The web bindings and the renderer are
//! leaves that only exist in the browser build (`wasm32-unknown-unknown`) and that the core never imports.

pub mod eval;
pub mod fit;
pub mod geometry;
pub mod io;
pub mod model;
pub mod output;
pub mod pipeline;
pub mod preview;
pub mod random;
pub mod segment;
pub mod synth;

#[cfg(all(target_arch = "wasm32", target_os = "unknown"))]
pub mod render;
#[cfg(all(target_arch = "wasm32", target_os = "unknown"))]
pub mod web;
