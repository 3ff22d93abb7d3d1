//! `motionstyle rbf-fit`: train one RBF network by orthogonal least squares on CSV matrices (rows = samples),
//! for scripting and for checking against other implementations (MATLAB `newrb`, Chen et al.'s OLS).

use std::path::PathBuf;

use anyhow::{Context, bail};
use motionstyle::experiments::reports::RbfFitReport;
use motionstyle::rbfnn::RbfNetwork;

use motionstyle::experiments::csv::read;

/// Which training rule to follow.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Rule {
    /// MATLAB newrb: stop when the MSE is below --goal (checked from the second neuron on, as newrb does).
    Newrb,
    /// Chen, Cowan & Grant: stop when 1 - sum(err) < --rho (no --goal); the bias is a constant candidate.
    Chen,
}

/// Arguments of `rbf-fit`.
#[derive(clap::Args)]
pub struct Args {
    /// Training inputs: CSV, one sample per row (Q x R).
    #[arg(long)]
    inputs: PathBuf,
    /// Training targets: CSV, one sample per row (Q x S).
    #[arg(long)]
    targets: PathBuf,
    /// Spread of the Gaussian units (a unit gives 0.5 at this distance).
    #[arg(long, allow_negative_numbers = true)]
    spread: f64,
    /// MSE goal (the paper's eta) for the newrb rule [default: 0]. Not accepted with --rule chen, which stops
    /// by --rho alone.
    #[arg(long, allow_negative_numbers = true)]
    goal: Option<f64>,
    /// At most this many neurons (default: one per training sample).
    #[arg(long)]
    max_neurons: Option<usize>,
    /// Training rule.
    #[arg(long, value_enum, default_value_t = Rule::Newrb)]
    rule: Rule,
    /// Chen's rho (required with --rule chen).
    #[arg(long, allow_negative_numbers = true)]
    rho: Option<f64>,
    /// Inputs to predict after training: CSV, one sample per row (N x R).
    #[arg(long)]
    predict: Option<PathBuf>,
    /// Print the result as JSON.
    #[arg(long)]
    json: bool,
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let inputs = read(&args.inputs)?.values;
    let targets = read(&args.targets)?.values;
    let mut params = RbfNetwork::params(args.spread);
    params = match (args.rule, args.rho, args.goal) {
        (Rule::Newrb, None, goal) => params.goal(goal.unwrap_or(0.0)),
        (Rule::Chen, Some(rho), None) => params.rho(rho),
        (Rule::Chen, None, _) => bail!("--rule chen needs --rho"),
        (Rule::Chen, Some(_), Some(_)) => {
            bail!("--goal applies to --rule newrb only: the chen rule stops by --rho")
        }
        (Rule::Newrb, Some(_), _) => bail!("--rho applies to --rule chen only"),
    };
    if let Some(n) = args.max_neurons {
        params = params.max_neurons(n);
    }
    let net = params.fit(inputs.view(), targets.view()).with_context(|| {
        format!(
            "training on {} and {}",
            args.inputs.display(),
            args.targets.display()
        )
    })?;
    let predictions = match &args.predict {
        Some(path) => {
            let x = read(path)?.values;
            let y = net
                .predict(x.view())
                .with_context(|| format!("predicting {}", path.display()))?;
            Some(y)
        }
        None => None,
    };
    let out = RbfFitReport::new(&net, predictions.as_ref());
    if args.json {
        crate::out::json(&out, false)
    } else {
        crate::out::print(&out.text())
    }
}
