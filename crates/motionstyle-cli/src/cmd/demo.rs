//! `motionstyle demo [--out DIR] [--seed N] [--json]`: writes the synthetic walkers as a labelled data set (one
//! BVH file per take and `labels.csv` with `file,style,actor,take`) and says what it made, including the gait
//! cycles found in every take.
//!
//! `--json` prints one object: `{"dir", "seed", "files": [path], "styles": [name], "actors": [name],
//! "takes": [{"file", "style", "actor", "take", "frames", "heading", "cycles"}], "total_cycles",
//! "takes_without_cycles"}`; `heading` is the walking direction in degrees about +Y from +Z (90 = +X, 180 = −Z),
//! `cycles` the number of complete gait cycles that `motionstyle cycles` would report.
//!
//! The command is a sequence of steps ([`write_dataset`], then [`count_cycles`]) so that later steps (training,
//! classification, translation) can be appended and can reuse the data set just written.

use std::path::{Path, PathBuf};

use anyhow::Context;
use motionstyle::mocap::cycles::{CycleParams, Segmentation};
use motionstyle::mocap::dataset::{Dataset, DatasetSpec, write_synthetic};
use motionstyle::mocap::synth::{SynthParams, SynthTake};
use serde::Serialize;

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

/// What [`write_dataset`] wrote.
pub struct Written {
    /// The folder.
    pub dir: PathBuf,
    /// The seed used.
    pub seed: u64,
    /// Every file written, `labels.csv` last.
    pub files: Vec<PathBuf>,
    /// The takes, in the order of `files`.
    pub takes: Vec<SynthTake>,
}

/// Step 1: generates the default synthetic data set ([`SynthParams::new`] with `seed`) and writes it into `dir`.
///
/// # Errors
/// When generation fails or a file cannot be written (the error names it).
pub fn write_dataset(dir: &Path, seed: u64) -> anyhow::Result<Written> {
    let takes = SynthParams::new()
        .seed(seed)
        .generate()
        .context("generating the synthetic walkers")?;
    let files = write_synthetic(dir, &takes)
        .with_context(|| format!("writing the demo data set to {}", dir.display()))?;
    Ok(Written {
        dir: dir.to_owned(),
        seed,
        files,
        takes,
    })
}

/// Step 2: reads the written data set back through its labels, as any other data set would be read, and counts
/// the complete gait cycles of every take (in `labels.csv` order).
///
/// # Errors
/// When a file cannot be read back or cycle detection fails.
pub fn count_cycles(written: &Written) -> anyhow::Result<(Dataset, Vec<usize>)> {
    let data = Dataset::load(&DatasetSpec::new(&written.dir))?;
    let seqs = data.sequences(Segmentation::Cycles, &CycleParams::default())?;
    let mut counts = vec![0; data.takes().len()];
    for s in &seqs.sequences {
        counts[s.take] += 1;
    }
    Ok((data, counts))
}

#[derive(Serialize)]
struct TakeJson {
    file: String,
    style: String,
    actor: String,
    take: String,
    frames: usize,
    heading: f64,
    cycles: usize,
}

#[derive(Serialize)]
struct Report {
    dir: String,
    seed: u64,
    files: Vec<String>,
    styles: Vec<String>,
    actors: Vec<String>,
    takes: Vec<TakeJson>,
    total_cycles: usize,
    takes_without_cycles: usize,
}

fn distinct<'a>(names: impl Iterator<Item = &'a String>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for n in names {
        if !out.contains(n) {
            out.push(n.clone());
        }
    }
    out
}

fn report(written: &Written, data: &Dataset, cycles: &[usize]) -> Report {
    let takes = data
        .takes()
        .iter()
        .zip(&written.takes)
        .zip(cycles)
        .map(|((t, s), &c)| TakeJson {
            file: t.label.file.display().to_string(),
            style: s.style.clone(),
            actor: s.actor.clone(),
            take: s.take.clone(),
            frames: t.clip.frames(),
            heading: s.heading,
            cycles: c,
        })
        .collect();
    Report {
        dir: written.dir.display().to_string(),
        seed: written.seed,
        files: written
            .files
            .iter()
            .map(|f| f.display().to_string())
            .collect(),
        styles: distinct(written.takes.iter().map(|t| &t.style)),
        actors: distinct(written.takes.iter().map(|t| &t.actor)),
        takes,
        total_cycles: cycles.iter().sum(),
        takes_without_cycles: cycles.iter().filter(|&&c| c == 0).count(),
    }
}

fn heading_name(degrees: f64) -> String {
    let d = degrees.rem_euclid(360.0);
    [(0.0, "+Z"), (90.0, "+X"), (180.0, "-Z"), (270.0, "-X")]
        .into_iter()
        .find(|&(a, _)| a == d)
        .map_or_else(|| format!("{d}°"), |(_, name)| name.to_owned())
}

fn text(r: &Report) -> Result<String, std::fmt::Error> {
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
    Ok(out)
}

/// Runs the command.
///
/// # Errors
/// When the data set cannot be generated, written or read back.
pub fn run(args: Args) -> anyhow::Result<()> {
    let written = write_dataset(&args.out, args.seed)?;
    let (data, cycles) = count_cycles(&written)?;
    let r = report(&written, &data, &cycles);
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
