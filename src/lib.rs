//! bodyfuse: body shape under clothing from 3D scan sequences.
//!
//! The method is Zhang, Pujades, Black, Pons-Moll, "Detailed, accurate, human shape estimation
//! from clothed 3D scan sequences" (CVPR 2017, "BUFF"). The core (everything but `web` and
//! `render`) is plain Rust that runs natively and in WebAssembly; data flows one way:
//! `io` -> model/geometry -> fitting -> pipeline -> outputs. The web bindings and the renderer are
//! leaves that only exist on `wasm32` and that the core never imports.

pub mod io;

#[cfg(target_arch = "wasm32")]
pub mod render;
#[cfg(target_arch = "wasm32")]
pub mod web;
