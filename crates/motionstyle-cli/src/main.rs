//! The `motionstyle` command-line program: a thin shell over the `motionstyle` crate.
//!
//! Every command prints data as JSON with `--json`. Exit status:
//! - 0: success; also when standard output is a pipe its reader closed early (`... --json | head`): the program
//!   stops writing and ends quietly (see `out`);
//! - 1: a failure, with one line on stderr that names the file (and line) or the flag at fault; a failed write
//!   to standard output (a full disk) is such a failure;
//! - 2: the command line itself is wrong (an unknown flag, a missing value, a number outside a flag's documented
//!   range), said by clap with the flag named.
//!
//! Nothing the program writes replaces a file it reads (`motionstyle::experiments::files::refuse_overwrite`).

// Bad data and bad arguments are errors, never panics: no unwrap/expect/panic outside tests.
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)
)]

mod cmd;
mod out;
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
    /// Translate a take frame by frame through a live style stream, as a game would.
    Stream(cmd::stream::Args),
    /// Move a take onto another humanoid skeleton.
    Retarget(cmd::retarget::Args),
    /// Evaluate on a labelled data set: classification tables with baselines, translation metrics, ablations.
    Evaluate(cmd::evaluate::Args),
}

fn main() -> std::process::ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        // A wrong command line: clap's message on stderr, status 2.
        Err(e) if e.use_stderr() => e.exit(),
        // --help and --version go to standard output, checked like every other output.
        Err(e) => return report(out::print(&e.render().to_string())),
    };
    report(match cli.command {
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
        Command::Stream(a) => cmd::stream::run(a),
        Command::Retarget(a) => cmd::retarget::run(a),
        Command::Evaluate(a) => cmd::evaluate::run(a),
    })
}

/// The exit status of a command's result, with its error (if any) as one line on stderr.
fn report(result: anyhow::Result<()>) -> std::process::ExitCode {
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        // The reader of our output has what it wanted (`| head`): not a failure.
        Err(e) if out::is_closed(&e) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            // One line: the error and its causes, outermost first.
            let msg: Vec<String> = e.chain().map(|c| c.to_string()).collect();
            out::note!("motionstyle: {}", msg.join(": "));
            std::process::ExitCode::FAILURE
        }
    }
}
