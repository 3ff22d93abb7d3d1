//! `motionstyle demo [--out DIR] [--seed N] [--json]`: writes the synthetic walkers as a labelled data set (one
//! BVH file per take and `labels.csv` with `file,style,actor,take`) and says what it made, including the gait
//! cycles found in every take.
//!
//! `--json` prints one object: `{"dir", "seed", "files": [path], "styles": [name], "actors": [name],
//! "takes": [{"file", "style", "actor", "take", "frames", "heading", "cycles"}], "total_cycles",
//! "takes_without_cycles"}`; `heading` is the walking direction in degrees about +Y from +Z (90 = +X, 180 = −Z),
//! `cycles` the number of complete gait cycles that `motionstyle cycles` would report.
//!
//! Then it runs the whole job on that data set (`motionstyle::experiments::demo::run_job`): trains a style
//! model on takes 001 and 002 of every actor (neutral as the neutral style), classifies the held-out takes 003, translates one held-out neutral walk
//! into every other style (BVH files in `DIR/translated/`, and all of them as animations of one GLB), and writes
//! `DIR/report.md` and the model `DIR/model.json`. With `--json` the object above also has `"job"`: `{"model",
//! "train_takes", "test_takes", "accuracy": {style: x}, "classified": [{"file", "truth", "style"}],
//! "translations": [{"style", "file", "frames", "recognised_as"}], "glb", "report", "seconds"}`.

use std::path::PathBuf;

use motionstyle::experiments::demo::{Summary, count_cycles, run_job, summary, write_dataset};

/// Arguments of `motionstyle demo`.
#[derive(clap::Args)]
#[command(
    after_help = "DIR is created when missing. When it exists and is not empty, the files the demo writes \
    (STYLE_ACTOR_TAKE.bvh and labels.csv) are replaced and nothing else in it is touched."
)]
pub struct Args {
    /// Folder to write the data set into.
    #[arg(long, value_name = "DIR", default_value = "motionstyle-demo")]
    pub out: PathBuf,
    /// Seed of the synthetic walkers; the same seed writes the same files.
    #[arg(long, value_name = "N", default_value_t = 2013)]
    pub seed: u64,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

fn heading_name(degrees: f64) -> String {
    let d = degrees.rem_euclid(360.0);
    [(0.0, "+Z"), (90.0, "+X"), (180.0, "-Z"), (270.0, "-X")]
        .into_iter()
        .find(|&(a, _)| a == d)
        .map_or_else(|| format!("{d}°"), |(_, name)| name.to_owned())
}

fn text(r: &Summary) -> Result<String, std::fmt::Error> {
    use std::fmt::Write as _;
    let mut out = String::new();
    writeln!(
        out,
        "wrote {} BVH files and labels.csv to {}",
        r.files.len() - 1,
        r.dir
    )?;
    writeln!(out, "styles: {}", r.styles.join(", "))?;
    writeln!(out, "actors: {}", r.actors.join(", "))?;
    let (min, max) = r.takes.iter().fold((usize::MAX, 0), |(a, b), t| {
        (a.min(t.cycles), b.max(t.cycles))
    });
    let per_take = if min == max {
        min.to_string()
    } else {
        format!("{min}-{max}")
    };
    writeln!(
        out,
        "gait cycles: {} in all, {per_take} per take, {} take(s) without a cycle",
        r.total_cycles, r.takes_without_cycles
    )?;
    for t in &r.takes {
        writeln!(
            out,
            "  {:<26} {:<8} {:<7} take {}  {:>4} frames  towards {:<3}  {} cycles",
            t.file,
            t.style,
            t.actor,
            t.take,
            t.frames,
            heading_name(t.heading),
            t.cycles
        )?;
    }
    if let Some(j) = &r.job {
        writeln!(
            out,
            "\ntrained a style model on {} takes -> {}",
            j.train_takes, j.model
        )?;
        let acc: Vec<String> = j
            .accuracy
            .iter()
            .map(|(s, a)| format!("{s} {:.0} %", 100.0 * a))
            .collect();
        writeln!(out, "held-out takes classified right: {}", acc.join(", "))?;
        for t in &j.translations {
            writeln!(
                out,
                "translated into {:<8} {:>4} frames, recognised as {:<8} {}",
                t.style, t.frames, t.recognised_as, t.file
            )?;
        }
        writeln!(out, "all styles as animations of one glTF file: {}", j.glb)?;
        writeln!(out, "report: {} ({:.1} s)", j.report, j.seconds)?;
    }
    Ok(out)
}

/// Runs the command.
///
/// # Errors
/// When the data set cannot be generated, written or read back, or a step of the job fails.
pub fn run(args: Args) -> anyhow::Result<()> {
    let written = write_dataset(&args.out, args.seed)?;
    let (data, cycles) = count_cycles(&written)?;
    let mut r = summary(&written, &data, &cycles);
    r.job = Some(run_job(&written, &data)?);
    let out = if args.json {
        serde_json::to_string_pretty(&r)? + "\n"
    } else {
        text(&r)?
    };
    // A reader that stops early (`| head`) is not a failure of the demo.
    match std::io::Write::write_all(&mut std::io::stdout().lock(), out.as_bytes()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.into()),
        _ => Ok(()),
    }
}
