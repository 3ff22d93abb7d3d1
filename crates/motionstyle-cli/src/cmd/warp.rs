//! `motionstyle warp`: time-warp one CSV matrix onto another with COW or DTW.
//!
//! What `-o` writes: the sample on the target's time base (as many rows as the target). For COW, each sample
//! segment resampled linearly onto its target segment; for DTW, the sample read, for each target frame, at the
//! mean of the sample frames the optimal path matches to it (linear interpolation between frames).
//!
//! Integer flags meet sizes here, so each is bounded: `--slack` must be smaller than the target's frame count,
//! a `--band` at least as long as the longer sequence is no band at all (every cell or boundary is within it),
//! and `--repeat` is at most 1 000 000. `-o` never replaces `--target` or `--sample`.
//!
//! What `--repeat N` times (`seconds_per_call`, the median of N in-process runs after the first): for COW the
//! whole warp (boundaries, benefit and the warped sample); for DTW the distance, as dtaidistance's
//! `distance_fast` computes it (the path, when printed, is computed once outside the timing).

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use motionstyle::pipeline::StyleModelParams;
use motionstyle::warp::{Centering, Cow, Dtw};
use ndarray::{Array2, ArrayView2};
use serde_json::json;

use crate::csv;

/// The most `--repeat` runs (the timings are kept in memory to take their median).
const MAX_REPEAT: usize = 1_000_000;

/// Warping method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Method {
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
    method: Method,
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
        crate::files::refuse_overwrite(
            out,
            &[("--target", &args.target), ("--sample", &args.sample)],
        )?;
    }
    let target = csv::read(&args.target)?;
    let sample = csv::read(&args.sample)?;
    let (t, s) = (target.values.view(), sample.values.view());
    let (mut report, warped) = match args.method {
        Method::Cow => run_cow(&args, t, s)?,
        Method::Dtw => run_dtw(&args, t, s)?,
    };
    if let (Some(path), Some(w)) = (&args.output, &warped) {
        csv::write(path, w.view(), sample.header.as_deref())?;
    }
    report["method"] = json!(match args.method {
        Method::Cow => "cow",
        Method::Dtw => "dtw",
    });
    if args.json {
        crate::out::json(&report, false)
    } else {
        let mut text = String::new();
        for (k, v) in report.as_object().into_iter().flatten() {
            if k != "path" {
                text.push_str(&format!("{k}: {v}\n"));
            }
        }
        crate::out::print(&text)
    }
}

/// The band to plan with: a band at least as long as the longer sequence admits every cell (|i − j| < that
/// length) and every COW boundary, so it is no band; saying so keeps a huge `--band` out of the index arithmetic.
fn effective_band(
    band: Option<usize>,
    t: ArrayView2<'_, f64>,
    s: ArrayView2<'_, f64>,
) -> Option<usize> {
    band.filter(|&b| b < t.nrows().max(s.nrows()))
}

fn run_cow(
    args: &Args,
    t: ArrayView2<'_, f64>,
    s: ArrayView2<'_, f64>,
) -> anyhow::Result<(serde_json::Value, Option<Array2<f64>>)> {
    if args.slack >= t.nrows() {
        anyhow::bail!(
            "--slack {}: must be smaller than the target's {} frames",
            args.slack,
            t.nrows()
        );
    }
    // The library's rule for the default segment (training's: the smallest valid one ≥ frames / 8).
    let segment = args.segment.unwrap_or_else(|| {
        StyleModelParams::new()
            .slack(args.slack)
            .warp_plan(t.nrows())
            .segment
    });
    let centering = match args.centering {
        CenteringArg::Global => Centering::Global,
        CenteringArg::PerChannel => Centering::PerChannel,
    };
    let mut cow = Cow::params(segment, args.slack)
        .power(args.power)
        .centering(centering)
        .split_remainder(args.split_remainder)
        .band(effective_band(args.band, t, s))
        .check()
        .context("COW parameters")?;
    let mut fit = cow.align(t, s).context("COW")?;
    let mut warped = fit.warp()?.apply(s)?;
    let mut report = json!({
        "target_boundaries": fit.target_boundaries,
        "sample_boundaries": fit.sample_boundaries,
        "benefit": fit.benefit,
        "segment": segment,
        "slack": args.slack,
    });
    if let Some(n) = args.repeat {
        let secs = median_time(n, || {
            cow.align_into(t, s, &mut fit)?;
            fit.warp()?.apply_into(s, warped.view_mut())?;
            Ok(())
        })?;
        add_timing(&mut report, n, secs, "align+apply");
    }
    Ok((report, Some(warped)))
}

fn run_dtw(
    args: &Args,
    t: ArrayView2<'_, f64>,
    s: ArrayView2<'_, f64>,
) -> anyhow::Result<(serde_json::Value, Option<Array2<f64>>)> {
    let mut dtw = Dtw::params()
        .band(effective_band(args.band, t, s))
        .check()?;
    let need_path = !args.no_path || args.output.is_some();
    let mut report = if need_path {
        let a = dtw.align(t, s).context("DTW")?;
        let path: Vec<[usize; 2]> = a.path.iter().map(|&(i, j)| [i, j]).collect();
        let mut r = json!({ "distance": a.distance });
        if !args.no_path {
            r["path"] = json!(path);
        }
        let warped = if args.output.is_some() {
            Some(a.warp()?.apply(s)?)
        } else {
            None
        };
        (r, warped)
    } else {
        (
            json!({ "distance": dtw.distance(t, s).context("DTW")? }),
            None,
        )
    };
    report.0["cells"] = json!(dtw.cells(t.nrows(), s.nrows())?);
    if let Some(n) = args.repeat {
        let secs = median_time(n, || {
            std::hint::black_box(dtw.distance(t, s)?);
            Ok(())
        })?;
        add_timing(&mut report.0, n, secs, "distance");
    }
    Ok(report)
}

fn add_timing(report: &mut serde_json::Value, n: usize, secs: f64, what: &str) {
    report["repeat"] = json!(n);
    report["seconds_per_call"] = json!(secs);
    report["timed"] = json!(what);
}

/// Median wall time of `n` calls (at least one).
fn median_time(
    n: usize,
    mut f: impl FnMut() -> motionstyle::warp::Result<()>,
) -> anyhow::Result<f64> {
    let n = n.clamp(1, MAX_REPEAT);
    let mut times = Vec::with_capacity(n);
    for _ in 0..n {
        let start = Instant::now();
        f()?;
        times.push(start.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    times
        .get(times.len() / 2)
        .copied()
        .context("no timing (the warp was run no time)")
}
