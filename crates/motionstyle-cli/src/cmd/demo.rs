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
//!
//! The demo writes only into a folder of its own: `DIR` must be missing, empty, or written by an earlier
//! `motionstyle demo` (which leaves the marker file `DIR/.motionstyle-demo`); any other folder is refused, so a
//! user's own `model.json` or `report.md` is never replaced, unless `--force` says to write there anyway.

use std::path::{Path, PathBuf};

use anyhow::Context;

use motionstyle::experiments::demo::{Summary, count_cycles, run_job, summary, write_dataset};

/// Arguments of `motionstyle demo`.
#[derive(clap::Args)]
#[command(after_help = AFTER_HELP)]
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
    /// Write into DIR even when it holds files an earlier demo did not write (the demo's files are replaced).
    #[arg(long)]
    pub force: bool,
}

const AFTER_HELP: &str = "What the demo writes into DIR, replacing files of these names: the takes \
STYLE_ACTOR_TAKE.bvh, labels.csv, model.json, report.md, translated/NEUTRAL_TAKE_to_STYLE.bvh, \
translated/NEUTRAL_TAKE_styles.glb, and the marker .motionstyle-demo. DIR is created when missing; a DIR that \
is not empty is refused unless an earlier demo wrote it (it holds .motionstyle-demo) or --force is given. \
Nothing else in DIR is touched.";

/// The file that marks a folder the demo wrote.
const MARKER: &str = ".motionstyle-demo";

/// Refuses a folder that is not the demo's own (see the module's documentation), then marks it as the demo's.
fn claim(dir: &Path, force: bool) -> anyhow::Result<()> {
    if !force && !dir.join(MARKER).exists() {
        match std::fs::read_dir(dir) {
            Ok(mut entries) => {
                if let Some(entry) = entries.next() {
                    let entry = entry.with_context(|| format!("--out {}", dir.display()))?;
                    anyhow::bail!(
                        "--out {}: the folder is not empty (it holds {}) and no earlier demo wrote it; the demo \
                         would replace model.json, report.md, labels.csv and more there: choose a new folder, or \
                         add --force",
                        dir.display(),
                        entry.file_name().to_string_lossy()
                    );
                }
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(anyhow::Error::new(e).context(format!("--out {}", dir.display()))),
        }
    }
    std::fs::create_dir_all(dir).with_context(|| format!("--out {}", dir.display()))?;
    let marker = dir.join(MARKER);
    std::fs::write(
        &marker,
        "Written by `motionstyle demo`: the files of the demo in this folder may be replaced by the next demo.\n",
    )
    .with_context(|| format!("{}", marker.display()))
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
        r.files.len().saturating_sub(1),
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
/// When `DIR` is not the demo's own (without `--force`), the data set cannot be generated, written or read
/// back, or a step of the job fails.
pub fn run(args: Args) -> anyhow::Result<()> {
    claim(&args.out, args.force)?;
    let written = write_dataset(&args.out, args.seed)?;
    let (data, cycles) = count_cycles(&written)?;
    let mut r = summary(&written, &data, &cycles);
    r.job = Some(run_job(&written, &data)?);
    let out = if args.json {
        serde_json::to_string_pretty(&r)? + "\n"
    } else {
        text(&r)?
    };
    crate::out::print(&out)
}
