//! JavaScript bindings (wasm32 only): what the page and the worker call.
