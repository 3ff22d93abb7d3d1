//! The demo job on the synthetic walkers: writes them as a labelled data set ([`write_dataset`]), reads it back
//! and counts the gait cycles of every take ([`count_cycles`]), then trains on takes 001-002, classifies the
//! held-out takes 003 and translates one held-out neutral walk into every style ([`run_job`]), writing the
//! translations, the model, `report.md` and `report.html` (the report, the translations walking in a viewer).
//! The `motionstyle demo` command prints what these return.

use std::path::{Path, PathBuf};

use motionstyle_mocap::cycles::{CycleParams, Segmentation};
use motionstyle_mocap::dataset::{Dataset, DatasetSpec, write_synthetic};
use motionstyle_mocap::formats::{WriteOptions, write_motion};
use motionstyle_pipeline::{LabelledClip, StyleModelParams, classify_style, translate_style};
use motionstyle_synth::{SynthParams, SynthTake};
use serde::Serialize;

use crate::error::{ExperimentsError, Result};
use crate::page::{Viewer, demo_page};
use crate::plot::confusion_svg;

/// The file that marks a folder the demo wrote.
pub const MARKER: &str = ".motionstyle-demo";

/// Step 0: refuses `dir` unless it is the demo's own, then marks it as the demo's ([`MARKER`]), creating it when
/// missing. The demo's own: missing, empty, or holding the marker of an earlier demo; `force` takes any folder.
/// So a user's own `model.json` or `report.md` is never replaced unless asked.
///
/// # Errors
/// [`ExperimentsError::NotTheDemosFolder`] naming one of the files already there; [`ExperimentsError::Io`]
/// (`--out DIR`, or the marker) when the folder cannot be read, created or marked.
pub fn claim(dir: &Path, force: bool) -> Result<()> {
    let out = || format!("--out {}", dir.display());
    let io = |source| ExperimentsError::Io {
        path: out(),
        source,
    };
    if !force && !dir.join(MARKER).exists() {
        match std::fs::read_dir(dir) {
            Ok(mut entries) => {
                if let Some(entry) = entries.next() {
                    return Err(ExperimentsError::NotTheDemosFolder {
                        dir: dir.display().to_string(),
                        entry: entry
                            .map_err(io)?
                            .file_name()
                            .to_string_lossy()
                            .into_owned(),
                    });
                }
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(io(e)),
        }
    }
    std::fs::create_dir_all(dir).map_err(io)?;
    let marker = dir.join(MARKER);
    std::fs::write(
        &marker,
        "Written by `motionstyle demo`: the files of the demo in this folder may be replaced by the next demo.\n",
    )
    .map_err(|e| ExperimentsError::io(&marker, e))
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
pub fn write_dataset(dir: &Path, seed: u64) -> Result<Written> {
    let takes = SynthParams::new()
        .seed(seed)
        .generate()
        .map_err(|e| ExperimentsError::from(e).in_step("generating the synthetic walkers"))?;
    let files = write_synthetic(dir, &takes).map_err(|e| {
        ExperimentsError::from(e).in_step(format!("writing the demo data set to {}", dir.display()))
    })?;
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
pub fn count_cycles(written: &Written) -> Result<(Dataset, Vec<usize>)> {
    let data = Dataset::load(&DatasetSpec::new(&written.dir))?;
    let seqs = data.sequences(Segmentation::Cycles, &CycleParams::default())?;
    let mut counts = vec![0; data.takes().len()];
    for s in &seqs.sequences {
        counts[s.take] += 1;
    }
    Ok((data, counts))
}

/// What the whole job (step 3) did.
#[derive(Serialize)]
pub struct Job {
    /// The model file written.
    pub model: String,
    /// Training takes (001-002 of every actor and style).
    pub train_takes: usize,
    /// Held-out takes (003).
    pub test_takes: usize,
    /// Per style, the share of its held-out takes classified right.
    pub accuracy: std::collections::BTreeMap<String, f64>,
    /// Every held-out take's verdict.
    pub classified: Vec<Classified>,
    /// The held-out neutral walk translated into each style.
    pub translations: Vec<Translated>,
    /// The glTF file with the input and all translations as animations.
    pub glb: String,
    /// The Markdown report written.
    pub report: String,
    /// The HTML page written beside it: the report, the translations walking in the viewer, the held-out
    /// verdicts as a confusion matrix.
    pub page: String,
    /// Wall-clock time of the job.
    pub seconds: f64,
}

/// A held-out take and the style the model gave it.
#[derive(Serialize)]
pub struct Classified {
    /// The file name.
    pub file: String,
    /// Its labelled style.
    pub truth: String,
    /// The model's verdict.
    pub style: String,
}

/// One translation of the held-out neutral walk.
#[derive(Serialize)]
pub struct Translated {
    /// The target style.
    pub style: String,
    /// The BVH file written.
    pub file: String,
    /// Its frames.
    pub frames: usize,
    /// The model's verdict on the translation.
    pub recognised_as: String,
}

/// The neutral style of the synthetic walkers.
pub const NEUTRAL: &str = "neutral";

/// Step 3: trains on takes 001-002, classifies takes 003, translates a held-out neutral walk into every style.
///
/// # Errors
/// When training, classification or translation fails, or an output cannot be written.
pub fn run_job(written: &Written, data: &Dataset) -> Result<Job> {
    let started = std::time::Instant::now();
    let all = LabelledClip::from_dataset(data);
    let held_out = |t: &LabelledClip| t.name.ends_with("_003.bvh");
    let (test, train): (Vec<LabelledClip>, Vec<LabelledClip>) = all.into_iter().partition(held_out);
    let params = StyleModelParams::new().neutral(Some(NEUTRAL.into()));
    let model = params
        .fit(&train)
        .map_err(|e| ExperimentsError::from(e).in_step("training the style model"))?;
    let model_path = written.dir.join("model.json");
    model.save(&model_path)?;

    let mut classified = Vec::with_capacity(test.len());
    let mut right: std::collections::BTreeMap<String, (usize, usize)> = Default::default();
    for t in &test {
        let c = classify_style(&model, &t.clip)
            .map_err(|e| ExperimentsError::from(e).in_step(format!("classifying {}", t.name)))?;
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
        .ok_or(ExperimentsError::NoNeutralTake)?;
    let out_dir = written.dir.join("translated");
    std::fs::create_dir_all(&out_dir).map_err(|e| ExperimentsError::io(&out_dir, e))?;
    let stem = short(&input.name).trim_end_matches(".bvh").to_string();
    let mut translations = Vec::new();
    let mut clips = vec![(NEUTRAL.to_string(), input.clip.clone())];
    for style in model.translation_styles() {
        let out = translate_style(&model, &input.clip, style, 1.0)
            .map_err(|e| ExperimentsError::from(e).in_step(format!("translating into {style}")))?;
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
    let refs: Vec<(&str, &motionstyle_mocap::Clip)> =
        clips.iter().map(|(s, c)| (s.as_str(), c)).collect();
    // A body of boxes on the joints, so that any glTF viewer (not only an engine that retargets) shows the walks.
    let with_body = WriteOptions {
        body: true,
        ..WriteOptions::default()
    };
    write_motion(&glb, &refs, &with_body)?;

    let mut job = Job {
        model: model_path.display().to_string(),
        train_takes: train.len(),
        test_takes: test.len(),
        accuracy,
        classified,
        translations,
        glb: glb.display().to_string(),
        report: written.dir.join("report.md").display().to_string(),
        page: written.dir.join("report.html").display().to_string(),
        seconds: 0.0,
    };
    job.seconds = started.elapsed().as_secs_f64();
    let text = markdown(&job, &stem);
    let mut clips = clips.into_iter();
    let input = clips
        .next()
        .map(|(style, clip)| (format!("{style} (input)"), clip))
        .ok_or(ExperimentsError::NoNeutralTake)?;
    let viewer = Viewer::new(
        &model,
        input,
        clips.collect(),
        "the takes 001-002 (the input is a held-out take 003)",
    )
    .map_err(|e| e.in_step("drawing the translations"))?;
    let page = demo_page(&text, viewer, vec![confusion_plot(&job)])?;
    for (path, content) in [(&job.report, text), (&job.page, page)] {
        std::fs::write(path, content).map_err(|e| ExperimentsError::Io {
            path: path.clone(),
            source: e,
        })?;
    }
    Ok(job)
}

/// The held-out takes by the style they were given, as a confusion matrix (styles in order of first appearance).
fn confusion_plot(job: &Job) -> (String, String) {
    let classes = distinct(job.classified.iter().map(|c| &c.truth));
    let mut confusion: std::collections::BTreeMap<
        String,
        std::collections::BTreeMap<String, usize>,
    > = Default::default();
    for c in &job.classified {
        *confusion
            .entry(c.truth.clone())
            .or_default()
            .entry(c.style.clone())
            .or_default() += 1;
    }
    (
        "The held-out takes 003 (rows: their style) by the style the model gave them (columns)"
            .to_owned(),
        confusion_svg("Held-out takes classified", &classes, &confusion),
    )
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

/// One take of the written data set.
#[derive(Serialize)]
pub struct TakeSummary {
    /// The file, as `labels.csv` names it.
    pub file: String,
    /// Its style.
    pub style: String,
    /// Its actor.
    pub actor: String,
    /// Its take number (`001`...).
    pub take: String,
    /// Frames.
    pub frames: usize,
    /// Walking direction in degrees about +Y from +Z (90 = +X, 180 = −Z).
    pub heading: f64,
    /// Complete gait cycles found ([`count_cycles`]).
    pub cycles: usize,
}

/// What the demo made: the data set ([`write_dataset`], [`count_cycles`]) and, once run, the job ([`run_job`]).
#[derive(Serialize)]
pub struct Summary {
    /// The folder.
    pub dir: String,
    /// The seed of the walkers.
    pub seed: u64,
    /// Every file written, `labels.csv` last.
    pub files: Vec<String>,
    /// The styles, in order of first appearance.
    pub styles: Vec<String>,
    /// The actors, in order of first appearance.
    pub actors: Vec<String>,
    /// Every take, in `labels.csv` order.
    pub takes: Vec<TakeSummary>,
    /// Gait cycles in all takes.
    pub total_cycles: usize,
    /// Takes in which no complete cycle was found.
    pub takes_without_cycles: usize,
    /// The job, when it has been run.
    pub job: Option<Job>,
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

/// The tally of the data set: its files, styles, actors and every take's frames, heading and `cycles` (as
/// [`count_cycles`] returns them for `data`); no job yet.
pub fn summary(written: &Written, data: &Dataset, cycles: &[usize]) -> Summary {
    let takes = data
        .takes()
        .iter()
        .zip(&written.takes)
        .zip(cycles)
        .map(|((t, s), &c)| TakeSummary {
            file: t.label.file.display().to_string(),
            style: s.style.clone(),
            actor: s.actor.clone(),
            take: s.take.clone(),
            frames: t.clip.frames(),
            heading: s.heading,
            cycles: c,
        })
        .collect();
    Summary {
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

impl Summary {
    /// The summary as the `motionstyle demo` command prints it: what was written, the takes one per line, and
    /// what the job did.
    pub fn text(&self) -> String {
        // Writing into a String cannot fail.
        self.write_text().unwrap_or_default()
    }

    fn write_text(&self) -> std::result::Result<String, std::fmt::Error> {
        let r = self;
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
            writeln!(out, "page: {} (open it in a browser)", j.page)?;
        }
        Ok(out)
    }
}
