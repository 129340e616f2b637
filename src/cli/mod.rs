//! Command-line parsing and dispatch to one module per subcommand.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Body shape under clothing from 3D scan sequences.
#[derive(Parser)]
#[command(name = "bodyfuse", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {}

/// Parses the command line and runs the subcommand; the exit status says whether all went well.
pub fn run() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {}
}
