//! The `bodyfuse` command line: batch work on scan sequences with the same core as the browser.

#[cfg(not(target_arch = "wasm32"))]
mod cli;

#[cfg(not(target_arch = "wasm32"))]
fn main() -> std::process::ExitCode {
    cli::run()
}

/// The command line is native only; on wasm32 the binary is empty so that the wasm test and
/// benchmark builds (`wasm-pack test`, `cargo bench --target wasm32-wasip1`) can build every target.
#[cfg(target_arch = "wasm32")]
fn main() {}
