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
//! `DIR/report.md`, the page `DIR/report.html` (the report, the translations walking in a stick-figure viewer, the
//! held-out verdicts as a confusion matrix) and the model `DIR/model.json`. With `--json` the object above also
//! has `"job"`: `{"model", "train_takes", "test_takes", "accuracy": {style: x}, "classified": [{"file", "truth",
//! "style"}], "translations": [{"style", "file", "frames", "recognised_as"}], "glb", "report", "page",
//! "seconds"}`.
//!
//! The demo writes only into a folder of its own: `DIR` must be missing, empty, or written by an earlier
//! `motionstyle demo` (which leaves the marker file `DIR/.motionstyle-demo`); any other folder is refused, so a
//! user's own `model.json`, `report.md` or `report.html` is never replaced, unless `--force` says to write there
//! anyway.

use std::path::PathBuf;

use motionstyle::experiments::demo::{claim, count_cycles, run_job, summary, write_dataset};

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
STYLE_ACTOR_TAKE.bvh, labels.csv, model.json, report.md, report.html (the report with the translations walking \
in a viewer: open it in a browser), translated/NEUTRAL_TAKE_to_STYLE.bvh, \
translated/NEUTRAL_TAKE_styles.glb, and the marker .motionstyle-demo. DIR is created when missing; a DIR that \
is not empty is refused unless an earlier demo wrote it (it holds .motionstyle-demo) or --force is given. \
Nothing else in DIR is touched.";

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
        r.text()
    };
    crate::out::print(&out)
}
