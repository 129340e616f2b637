//! Command-line parsing and dispatch to one module per subcommand.

mod demo;
mod eval;
mod fit;
mod info;
mod model;
mod synth;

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
    /// Describe PLY files: format, counts, attributes, bounds, detected units and up axis.
    Info(info::InfoArgs),
    /// Inspect the body model and export instances of it.
    #[command(subcommand)]
    Model(model::ModelCommand),
    /// Write a synthetic clothed scan sequence with its ground truth (naked body, parameters, labels).
    Synth(synth::SynthArgs),
    /// Fit a scan sequence: fusion shape, per-frame poses and detailed bodies (BUFF, section 4).
    Fit(fit::FitArgs),
    /// The paper's registration error of a fit result against a synthetic ground truth.
    Eval(eval::EvalArgs),
    /// Synthesise a sequence, fit it and evaluate the result (the embedded defaults).
    Demo(demo::DemoArgs),
}

/// Parses the command line and runs the subcommand; the exit status says whether all went well.
pub fn run() -> ExitCode {
    match Cli::parse().command {
        Command::Info(args) => info::run(args),
        Command::Model(command) => report(model::run(&command)),
        Command::Synth(args) => report(synth::run(&args)),
        Command::Fit(args) => report(fit::run(&args)),
        Command::Eval(args) => report(eval::run(&args)),
        Command::Demo(args) => report(demo::run(&args)),
    }
}

/// Prints a subcommand's error; the exit status says whether it succeeded.
fn report<E: std::fmt::Display>(result: Result<(), E>) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
