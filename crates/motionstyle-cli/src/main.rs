//! The `motionstyle` command-line program: a thin shell over the `motionstyle` crate.
//!
//! Every command prints data as JSON with `--json`; failures exit with status 1 and one line on stderr that
//! names the file (and line) at fault.

mod cmd;
mod csv;
mod progress;

use clap::{Parser, Subcommand};

/// Classify and translate the style of human motion (Etemad & Arya 2013, and beyond).
#[derive(Parser)]
#[command(name = "motionstyle", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Summarise a motion file: joints, channels, frames, frame rate, gait cycles.
    Inspect(cmd::inspect::Args),
    /// Convert a motion file (resample, drop joints, change format).
    Convert(cmd::convert::Args),
    /// Detect gait cycles (left foot strike to left foot strike).
    Cycles(cmd::cycles::Args),
    /// Write the synthetic walkers and run the whole job on them.
    Demo(cmd::demo::Args),
    /// Time-warp one matrix onto another (COW or DTW).
    Warp(cmd::warp::Args),
    /// Fit an RBF network by orthogonal least squares.
    RbfFit(cmd::rbf_fit::Args),
    /// PCA of the postures of a data set: explained variance, PC scatter plots.
    Pca(cmd::pca::Args),
    /// RMSE of Gaussian-RBF models of style features against the number of RBFs.
    SfModel(cmd::sf_model::Args),
    /// Train a style model (classification, and translation from a neutral style).
    Train(cmd::train::Args),
    /// Classify the style of motion files.
    Classify(cmd::classify::Args),
    /// Translate a take into a style.
    Translate(cmd::translate::Args),
    /// Evaluate on a labelled data set: classification tables with baselines, translation metrics, ablations.
    Evaluate(cmd::evaluate::Args),
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Inspect(a) => cmd::inspect::run(a),
        Command::Convert(a) => cmd::convert::run(a),
        Command::Cycles(a) => cmd::cycles::run(a),
        Command::Demo(a) => cmd::demo::run(a),
        Command::Warp(a) => cmd::warp::run(a),
        Command::RbfFit(a) => cmd::rbf_fit::run(a),
        Command::Pca(a) => cmd::pca::run(a),
        Command::SfModel(a) => cmd::sf_model::run(a),
        Command::Train(a) => cmd::train::run(a),
        Command::Classify(a) => cmd::classify::run(a),
        Command::Translate(a) => cmd::translate::run(a),
        Command::Evaluate(a) => cmd::evaluate::run(a),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            // One line: the error and its causes, outermost first.
            let msg: Vec<String> = e.chain().map(|c| c.to_string()).collect();
            eprintln!("motionstyle: {}", msg.join(": "));
            std::process::ExitCode::FAILURE
        }
    }
}
