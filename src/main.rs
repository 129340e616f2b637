//! The `bodyfuse` command line: batch work on scan sequences with the same core as the browser.

mod cli;

fn main() -> std::process::ExitCode {
    cli::run()
}
