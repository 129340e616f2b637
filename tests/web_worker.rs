//! The web bindings in a dedicated worker, where the page's parsing runs
//! (`wasm-pack test --headless --chrome --mode no-install`).
#![cfg(all(target_arch = "wasm32", target_os = "unknown"))]

mod web_common;

use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_dedicated_worker);

#[wasm_bindgen_test]
fn runs_in_a_worker() {
    let global = js_sys::global();
    assert!(js_sys::Reflect::has(&global, &"importScripts".into()).unwrap());
    assert!(!js_sys::Reflect::has(&global, &"document".into()).unwrap());
}

#[wasm_bindgen_test]
fn ascii_parse_and_convert() {
    web_common::ascii_parse_and_convert();
}

#[wasm_bindgen_test]
fn binary_parse_and_convert() {
    web_common::binary_parse_and_convert();
}

#[wasm_bindgen_test]
fn sequence_convention() {
    web_common::sequence_convention();
}

#[wasm_bindgen_test]
fn natural_frame_order() {
    web_common::natural_frame_order();
}

#[wasm_bindgen_test]
fn malformed_files_are_named_errors() {
    web_common::malformed_files_are_named_errors();
}
