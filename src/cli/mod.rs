//! Command-line parsing and dispatch to one module per subcommand.

mod model;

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
enum Command {
    /// Inspect the body model and export instances of it.
    #[command(subcommand)]
    Model(model::ModelCommand),
}

/// Parses the command line and runs the subcommand; the exit status says whether all went well.
pub fn run() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Model(c) => model::run(c),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
