//! `motionstyle warp`: time-warp one CSV matrix onto another with COW or DTW
//! (`motionstyle::experiments::warping`, which says what `-o` writes and what `--repeat` times).
//!
//! Integer flags meet sizes here, so each is bounded: `--slack` must be smaller than the target's frame count,
//! a `--band` at least as long as the longer sequence is no band at all (every cell or boundary is within it),
//! and `--repeat` is at most 1 000 000. `-o` never replaces `--target` or `--sample`.

use std::num::NonZeroUsize;
use std::path::PathBuf;

use motionstyle::experiments::csv;
use motionstyle::experiments::files::refuse_overwrite;
use motionstyle::experiments::warping::{MAX_REPEAT, Method, WarpJob, report_text, warp_matrices};
use motionstyle::warp::Centering;

/// Warping method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum MethodArg {
    /// Correlation optimised warping (the paper's CoTW).
    Cow,
    /// Dynamic time warping.
    Dtw,
}

/// Segment centring for COW.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum CenteringArg {
    /// One mean over points × channels (cow.m).
    Global,
    /// Each channel centred by its own mean (the default for motion).
    PerChannel,
}

/// Arguments of `motionstyle warp`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Warping method.
    #[arg(long, value_enum)]
    method: MethodArg,
    /// Target CSV (rows = frames, columns = channels, optional header row).
    #[arg(long)]
    target: PathBuf,
    /// Sample CSV to warp onto the target.
    #[arg(long)]
    sample: PathBuf,
    /// COW segment length in points [default: the smallest valid one ≥ target frames / 8].
    #[arg(long)]
    segment: Option<usize>,
    /// COW slack in frames.
    #[arg(long, default_value_t = 2)]
    slack: usize,
    /// COW correlation power (1-4).
    #[arg(long, default_value_t = 1, allow_negative_numbers = true)]
    power: i32,
    /// COW segment centring.
    #[arg(long, value_enum, default_value_t = CenteringArg::PerChannel)]
    centering: CenteringArg,
    /// COW split-remainder mode (sequences of different lengths).
    #[arg(long)]
    split_remainder: bool,
    /// Band: COW boundaries within B frames of the diagonal; DTW cells with |i − j| ≤ B. A band at least as long
    /// as the longer sequence constrains nothing and is the same as no band.
    #[arg(long)]
    band: Option<usize>,
    /// Write the warped sample here (CSV, the target's number of rows).
    #[arg(short = 'o', long = "output")]
    output: Option<PathBuf>,
    /// Run the warp N more times in process (1 to 1 000 000) and report the median time per call.
    #[arg(long, value_name = "N",
          value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=MAX_REPEAT as u64))]
    repeat: Option<usize>,
    /// DTW: leave the path out of the output (it needs memory for every cell).
    #[arg(long)]
    no_path: bool,
    /// Print the result as JSON.
    #[arg(long)]
    json: bool,
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(out) = &args.output {
        refuse_overwrite(
            out,
            &[("--target", &args.target), ("--sample", &args.sample)],
        )?;
    }
    let target = csv::read(&args.target)?;
    let sample = csv::read(&args.sample)?;
    let (t, s) = (target.values.view(), sample.values.view());
    if args.method == MethodArg::Cow && args.slack >= t.nrows() {
        anyhow::bail!(
            "--slack {}: must be smaller than the target's {} frames",
            args.slack,
            t.nrows()
        );
    }
    let job = WarpJob {
        method: match args.method {
            MethodArg::Cow => Method::Cow,
            MethodArg::Dtw => Method::Dtw,
        },
        segment: args.segment,
        slack: args.slack,
        power: args.power,
        centering: match args.centering {
            CenteringArg::Global => Centering::Global,
            CenteringArg::PerChannel => Centering::PerChannel,
        },
        split_remainder: args.split_remainder,
        band: args.band,
        repeat: args.repeat.and_then(NonZeroUsize::new),
        path: !args.no_path,
        warped: args.output.is_some(),
    };
    let (report, warped) = warp_matrices(&job, t, s)?;
    if let (Some(path), Some(w)) = (&args.output, &warped) {
        csv::write(path, w.view(), sample.header.as_deref())?;
    }
    if args.json {
        crate::out::json(&report, false)
    } else {
        crate::out::print(&report_text(&report))
    }
}
