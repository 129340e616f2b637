//! JavaScript bindings (wasm32 only): what the page and the worker call. A leaf: the core never
//! imports it. Errors cross to JavaScript as `Error`s whose message names the file and the reason.

pub mod convention;
pub mod demo;
pub mod fit;
pub mod fit_options;
pub mod fit_progress;
pub mod fit_result;
pub mod frame;
pub mod sequence;
pub mod viewer;

use wasm_bindgen::prelude::*;

pub use convention::{decide_convention, SequenceConvention};
pub use demo::demo_sequence;
pub use fit::fit_sequence_js;
pub use fit_options::{parse_fit_options, FitSettings};
pub use fit_result::FitResult;
pub use frame::{parse_frame, ParsedFrame};
pub use sequence::natural_order;
pub use viewer::Viewer;

/// Routes Rust panics to the console with their message (call once per JavaScript realm: the
/// page and each worker). Safe to call again.
#[wasm_bindgen(js_name = installPanicHook)]
pub fn install_panic_hook() {
    console_error_panic_hook::set_once();
}
