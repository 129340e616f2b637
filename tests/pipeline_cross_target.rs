//! The tiny sequence of `tiny_fit` fitted natively, checked against the committed reference that
//! the WebAssembly build (tests/web_worker.rs) is checked against too: both targets within
//! `tiny_fit::TOLERANCE` of the same numbers. `BODYFUSE_BLESS=1` rewrites the reference.
#![cfg(not(target_arch = "wasm32"))]

mod tiny_fit;

use bodyfuse::model::default_model::default_model;
use bodyfuse::pipeline::{fit_sequence, FrameSelection, NoPipelineProgress, ScanSequence};
use tiny_fit::Summary;

#[test]
fn tiny_sequence_matches_the_cross_target_reference() {
    let model = default_model();
    let sequence = ScanSequence::from_bytes(tiny_fit::files(), FrameSelection::ALL);
    let result = fit_sequence(
        model,
        sequence,
        &tiny_fit::options(),
        &mut NoPipelineProgress,
    )
    .expect("the tiny sequence fits");
    assert!(
        result.fitted().count() == tiny_fit::FRAMES,
        "{:?}",
        result.warnings
    );
    let summary = Summary::of(&result);
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(tiny_fit::REFERENCE_PATH);
    if std::env::var_os("BODYFUSE_BLESS").is_some() {
        std::fs::write(&path, summary.to_json()).expect("write the reference");
        eprintln!(
            "wrote {} ({:.2} s fit)",
            path.display(),
            result.timings.total
        );
        return;
    }
    let reference = Summary::from_json(&std::fs::read_to_string(&path).expect("the reference"));
    let (diff, what) = summary.max_difference(&reference);
    eprintln!(
        "native tiny fit: {:.2} s on {} thread(s) ({:?}); largest difference to the reference {diff:e} ({what})",
        result.timings.total, result.threads, result.timings
    );
    assert!(
        diff <= tiny_fit::TOLERANCE,
        "native result moved from the reference by {diff:e} ({what}); after a deliberate \
         pipeline change rerun with BODYFUSE_BLESS=1"
    );
}
