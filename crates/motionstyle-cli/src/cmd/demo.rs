//! `motionstyle demo [--out DIR] [--seed N] [--json]`: writes the synthetic walkers as a labelled data set (one
//! BVH file per take and `labels.csv` with `file,style,actor,take`) and says what it made, including the gait
//! cycles found in every take.
//!
//! `--json` prints one object: `{"dir", "seed", "files": [path], "styles": [name], "actors": [name],
//! "takes": [{"file", "style", "actor", "take", "frames", "heading", "cycles"}], "total_cycles",
//! "takes_without_cycles"}`; `heading` is the walking direction in degrees about +Y from +Z (90 = +X, 180 = −Z),
//! `cycles` the number of complete gait cycles that `motionstyle cycles` would report.
//!
//! Then it runs the whole job on that data set ([`run_job`]): trains a style model on takes 001 and 002 of every
//! actor (neutral as the neutral style), classifies the held-out takes 003, translates one held-out neutral walk
//! into every other style (BVH files in `DIR/translated/`, and all of them as animations of one GLB), and writes
//! `DIR/report.md` and the model `DIR/model.json`. With `--json` the object above also has `"job"`: `{"model",
//! "train_takes", "test_takes", "accuracy": {style: x}, "classified": [{"file", "truth", "style"}],
//! "translations": [{"style", "file", "frames", "recognised_as"}], "glb", "report", "seconds"}`.

use std::path::{Path, PathBuf};

use anyhow::Context;
use motionstyle::mocap::cycles::{CycleParams, Segmentation};
use motionstyle::mocap::dataset::{Dataset, DatasetSpec, write_synthetic};
use motionstyle::mocap::formats::{WriteOptions, write_motion};
use motionstyle::mocap::synth::{SynthParams, SynthTake};
use motionstyle::pipeline::{
    LabelledClip, StyleModel, StyleModelParams, classify_style, translate_style,
};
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
    job: Option<Job>,
}

/// What the whole job (step 3) did.
#[derive(Serialize)]
pub struct Job {
    model: String,
    train_takes: usize,
    test_takes: usize,
    accuracy: std::collections::BTreeMap<String, f64>,
    classified: Vec<Classified>,
    translations: Vec<Translated>,
    glb: String,
    report: String,
    seconds: f64,
}

#[derive(Serialize)]
struct Classified {
    file: String,
    truth: String,
    style: String,
}

#[derive(Serialize)]
struct Translated {
    style: String,
    file: String,
    frames: usize,
    recognised_as: String,
}

/// The neutral style of the synthetic walkers.
const NEUTRAL: &str = "neutral";

/// Step 3: trains on takes 001-002, classifies takes 003, translates a held-out neutral walk into every style.
///
/// # Errors
/// When training, classification or translation fails, or an output cannot be written.
pub fn run_job(written: &Written, data: &Dataset) -> anyhow::Result<Job> {
    let started = std::time::Instant::now();
    let all = LabelledClip::from_dataset(data);
    let held_out = |t: &LabelledClip| t.name.ends_with("_003.bvh");
    let (test, train): (Vec<LabelledClip>, Vec<LabelledClip>) = all.into_iter().partition(held_out);
    let params = StyleModelParams::new().neutral(Some(NEUTRAL.into()));
    let model = StyleModel::fit(&params, &train).context("training the style model")?;
    let model_path = written.dir.join("model.json");
    model.save(&model_path)?;

    let mut classified = Vec::with_capacity(test.len());
    let mut right: std::collections::BTreeMap<String, (usize, usize)> = Default::default();
    for t in &test {
        let c =
            classify_style(&model, &t.clip).with_context(|| format!("classifying {}", t.name))?;
        let e = right.entry(t.style.clone()).or_default();
        e.0 += usize::from(c.style == t.style);
        e.1 += 1;
        classified.push(Classified {
            file: short(&t.name),
            truth: t.style.clone(),
            style: c.style,
        });
    }
    let accuracy = right
        .into_iter()
        .map(|(s, (r, n))| (s, r as f64 / n as f64))
        .collect();

    let input = test
        .iter()
        .find(|t| t.style == NEUTRAL)
        .context("no held-out neutral take")?;
    let out_dir = written.dir.join("translated");
    std::fs::create_dir_all(&out_dir).with_context(|| format!("{}", out_dir.display()))?;
    let stem = short(&input.name).trim_end_matches(".bvh").to_string();
    let mut translations = Vec::new();
    let mut clips = vec![(NEUTRAL.to_string(), input.clip.clone())];
    for style in model.translation_styles() {
        let out = translate_style(&model, &input.clip, style, 1.0)
            .with_context(|| format!("translating into {style}"))?;
        let file = out_dir.join(format!("{stem}_to_{style}.bvh"));
        write_motion(&file, &[(style, &out)], &WriteOptions::default())?;
        let seen = classify_style(&model, &out)?.style;
        translations.push(Translated {
            style: style.to_string(),
            file: file.display().to_string(),
            frames: out.frames(),
            recognised_as: seen,
        });
        clips.push((style.to_string(), out));
    }
    let glb = out_dir.join(format!("{stem}_styles.glb"));
    let refs: Vec<(&str, &motionstyle::mocap::Clip)> =
        clips.iter().map(|(s, c)| (s.as_str(), c)).collect();
    write_motion(&glb, &refs, &WriteOptions::default())?;

    let mut job = Job {
        model: model_path.display().to_string(),
        train_takes: train.len(),
        test_takes: test.len(),
        accuracy,
        classified,
        translations,
        glb: glb.display().to_string(),
        report: written.dir.join("report.md").display().to_string(),
        seconds: 0.0,
    };
    job.seconds = started.elapsed().as_secs_f64();
    std::fs::write(&job.report, markdown(&job, &stem)).with_context(|| job.report.clone())?;
    Ok(job)
}

fn short(name: &str) -> String {
    Path::new(name)
        .file_name()
        .map_or(name.to_string(), |f| f.to_string_lossy().into_owned())
}

fn markdown(job: &Job, input: &str) -> String {
    use std::fmt::Write as _;
    let mut s = String::from("# motionstyle demo\n\n");
    let _ = writeln!(
        s,
        "Trained on {} synthetic takes (takes 001-002), tested on {} held-out takes (003).\n",
        job.train_takes, job.test_takes
    );
    let _ = writeln!(s, "| style | held-out takes classified right |\n|---|---|");
    for (st, a) in &job.accuracy {
        let _ = writeln!(s, "| {st} | {:.0} % |", 100.0 * a);
    }
    let _ = writeln!(
        s,
        "\nThe neutral walk `{input}` translated into each style (and classified again by the model):\n"
    );
    let _ = writeln!(
        s,
        "| style | frames | file | recognised as |\n|---|---|---|---|"
    );
    for t in &job.translations {
        let _ = writeln!(
            s,
            "| {} | {} | `{}` | {} |",
            t.style,
            t.frames,
            short(&t.file),
            t.recognised_as
        );
    }
    let _ = writeln!(
        s,
        "\nAll of them, with the input, are the animations of `{}`. Model: `{}`.",
        short(&job.glb),
        short(&job.model)
    );
    s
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
        job: None,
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
    let mut r = report(&written, &data, &cycles);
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
