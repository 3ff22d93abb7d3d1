//! Labelled data sets: a folder of motion files with a labels table, filters that select takes, and the
//! sequences (gait cycles or whole takes) cut from them with their provenance (METHOD §0-§1).
//!
//! The labels table (by default `DIR/labels.csv`) is CSV with a header. It needs the columns `file` (a path
//! relative to `DIR`) and `style`; `actor`, `content` and `take` are recognised; every other column is kept as
//! metadata and can be filtered on. Filters are `COLUMN=VALUE` and must all hold; a style subset then keeps only
//! the listed styles.
//!
//! ```
//! use motionstyle_mocap::dataset::{Dataset, DatasetSpec, write_synthetic};
//! use motionstyle_synth::SynthParams;
//!
//! let dir = std::env::temp_dir().join(format!("motionstyle-doc-{}", std::process::id()));
//! let takes = SynthParams::new().actors(1).takes_per_style(1).styles(&["neutral", "happy"]).generate()?;
//! write_synthetic(&dir, &takes)?;
//! let spec = DatasetSpec::new(&dir).filter("style=happy".parse()?);
//! let data = Dataset::load(&spec)?;
//! assert_eq!(data.takes().len(), 1);
//! assert_eq!(data.takes()[0].label.actor.as_deref(), Some("actor1"));
//! std::fs::remove_dir_all(&dir)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod labels;

use std::path::{Path, PathBuf};

pub use labels::{Filter, KNOWN_COLUMNS, LabelRow, Labels, read_labels};

use crate::cycles::{self, CycleParams, Segmentation};
use crate::{Clip, MocapError, Result, bvh};

/// One synthetic take with its labels: what the `motionstyle-synth` walkers make, and what [`write_synthetic`]
/// and [`Dataset::from_synthetic`] take. It lives here, not in the walkers' crate, because that crate depends on
/// this one.
#[derive(Clone, Debug, PartialEq)]
pub struct SynthTake {
    /// The motion.
    pub clip: Clip,
    /// Style label (for the walkers, a name from `motionstyle_synth::STYLE_NAMES`).
    pub style: String,
    /// Actor label, `actor1`, `actor2`, ...
    pub actor: String,
    /// Take label within style and actor, `001`, `002`, ...
    pub take: String,
    /// Walking direction in degrees about +Y from +Z (90 = towards +X, 180 = towards −Z).
    pub heading: f64,
}

/// Which takes of a folder to use; see [`DatasetSpec::select`] and [`Dataset::load`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DatasetSpec {
    dir: PathBuf,
    labels: Option<PathBuf>,
    filters: Vec<Filter>,
    styles: Vec<String>,
}

impl DatasetSpec {
    /// Every take listed in `dir/labels.csv`.
    pub fn new(dir: impl Into<PathBuf>) -> Self {
        Self {
            dir: dir.into(),
            labels: None,
            filters: Vec::new(),
            styles: Vec::new(),
        }
    }

    /// The labels table (default `DIR/labels.csv`). File paths in it stay relative to `DIR`.
    pub fn labels(mut self, path: impl Into<PathBuf>) -> Self {
        self.labels = Some(path.into());
        self
    }

    /// Adds a filter (default none); a take is kept when every filter holds.
    pub fn filter(mut self, f: Filter) -> Self {
        self.filters.push(f);
        self
    }

    /// Adds several filters.
    pub fn filters(mut self, fs: impl IntoIterator<Item = Filter>) -> Self {
        self.filters.extend(fs);
        self
    }

    /// Keeps only these styles (default: all).
    pub fn styles<S: AsRef<str>>(mut self, styles: &[S]) -> Self {
        self.styles = styles.iter().map(|s| s.as_ref().to_owned()).collect();
        self
    }

    /// The data folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The labels table's path.
    pub fn labels_path(&self) -> PathBuf {
        self.labels
            .clone()
            .unwrap_or_else(|| self.dir.join("labels.csv"))
    }

    /// The selected rows of the labels table, in table order, without reading any motion file.
    ///
    /// # Errors
    /// As [`Labels::read`]; [`MocapError::InvalidParameter`] for a filter on a column the table lacks (`filter`,
    /// listing the columns), a style the table does not have (`styles`, listing the known ones, after the
    /// filters), or a selection with no take (`filter`).
    pub fn select(&self) -> Result<Vec<LabelRow>> {
        let table = Labels::read(&self.labels_path())?;
        table.check_filters(&self.filters)?;
        let rows: Vec<LabelRow> = table
            .rows
            .into_iter()
            .filter(|r| self.filters.iter().all(|f| f.matches(r)))
            .collect();
        if !self.styles.is_empty() {
            let mut known: Vec<&str> = rows.iter().map(|r| r.style.as_str()).collect();
            known.sort_unstable();
            known.dedup();
            if let Some(s) = self.styles.iter().find(|s| !known.contains(&s.as_str())) {
                return Err(MocapError::InvalidParameter {
                    name: "styles",
                    reason: format!(
                        "unknown style `{s}`; the selected takes have {}",
                        known.join(", ")
                    ),
                });
            }
        }
        let rows: Vec<LabelRow> = rows
            .into_iter()
            .filter(|r| self.styles.is_empty() || self.styles.contains(&r.style))
            .collect();
        if rows.is_empty() {
            let f: Vec<String> = self.filters.iter().map(Filter::to_string).collect();
            return Err(MocapError::InvalidParameter {
                name: "filter",
                reason: format!(
                    "no take of {} matches [{}]",
                    self.labels_path().display(),
                    f.join(", ")
                ),
            });
        }
        Ok(rows)
    }
}

/// One take: its clip, its labels and where it came from.
#[derive(Clone, Debug, PartialEq)]
pub struct Take {
    /// The motion (frames × channels).
    pub clip: Clip,
    /// Its row of the labels table.
    pub label: LabelRow,
    /// The file it was read from (the data folder joined with [`LabelRow::file`]).
    pub path: PathBuf,
}

/// One sequence of a data set: frames `start..end` (end exclusive) of take `take`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Sequence {
    /// Index into [`Dataset::takes`].
    pub take: usize,
    /// First frame.
    pub start: usize,
    /// One past the last frame.
    pub end: usize,
    /// The take's style.
    pub style: String,
    /// True when the sequence is the whole take rather than a detected cycle.
    pub whole: bool,
}

impl Sequence {
    /// Number of frames.
    pub fn len(&self) -> usize {
        self.end - self.start
    }

    /// True when the sequence has no frames (never, for sequences from [`Dataset::sequences`]).
    pub fn is_empty(&self) -> bool {
        self.end <= self.start
    }
}

/// The sequences of a data set and what was skipped.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Sequences {
    /// In take order, then time order.
    pub sequences: Vec<Sequence>,
    /// One line per take that gave no sequence, naming its file.
    pub warnings: Vec<String>,
}

/// Labelled takes in memory.
#[derive(Clone, Debug, PartialEq)]
pub struct Dataset {
    takes: Vec<Take>,
}

impl Dataset {
    /// Reads every take [`DatasetSpec::select`] selects, in table order.
    ///
    /// # Errors
    /// As [`DatasetSpec::select`]; [`MocapError::Io`] naming a listed file that does not exist or cannot be read;
    /// [`MocapError::Parse`] from [`bvh::read_file`] for a file that is not valid BVH.
    pub fn load(spec: &DatasetSpec) -> Result<Self> {
        let takes = spec
            .select()?
            .into_iter()
            .map(|label| {
                let path = spec.dir.join(&label.file);
                let clip = bvh::read_file(&path)?;
                Ok(Take { clip, label, path })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self { takes })
    }

    /// A data set of takes already in memory.
    pub fn from_takes(takes: Vec<Take>) -> Self {
        Self { takes }
    }

    /// The synthetic takes, labelled as [`write_synthetic`] would label them, with paths relative to no folder.
    pub fn from_synthetic(takes: &[SynthTake]) -> Self {
        Self::from_takes(
            takes
                .iter()
                .map(|t| {
                    let label = synthetic_label(t, 0);
                    Take {
                        clip: t.clip.clone(),
                        path: label.file.clone(),
                        label,
                    }
                })
                .collect(),
        )
    }

    /// The takes.
    pub fn takes(&self) -> &[Take] {
        &self.takes
    }

    /// The takes, in table order, moved out of the data set (no copy of their motion).
    pub fn into_takes(self) -> Vec<Take> {
        self.takes
    }

    /// The distinct styles, sorted.
    pub fn styles(&self) -> Vec<String> {
        let mut s: Vec<String> = self.takes.iter().map(|t| t.label.style.clone()).collect();
        s.sort();
        s.dedup();
        s
    }

    /// The sequences of every take under `mode` (see [`cycles::segment`]). A take without a complete cycle in
    /// [`Segmentation::Cycles`] mode gives a warning, not an error.
    ///
    /// # Errors
    /// As [`cycles::segment`] (invalid parameters, a take without frames or without a recognisable left foot in
    /// modes `Auto` and `Cycles`), with the take's file named in the message.
    pub fn sequences(&self, mode: Segmentation, params: &CycleParams) -> Result<Sequences> {
        let mut out = Sequences {
            sequences: Vec::new(),
            warnings: Vec::new(),
        };
        for (i, take) in self.takes.iter().enumerate() {
            let report = cycles::segment(&take.clip, mode, params).map_err(|e| {
                MocapError::InvalidParameter {
                    name: "dataset",
                    reason: format!("{}: {e}", take.path.display()),
                }
            })?;
            if report.cycles.is_empty() {
                out.warnings.push(format!(
                    "{}: no complete gait cycle ({} strikes found); take skipped",
                    take.path.display(),
                    report.strikes.len()
                ));
            }
            out.sequences.extend(report.cycles.iter().map(|c| Sequence {
                take: i,
                start: c.start,
                end: c.end,
                style: take.label.style.clone(),
                whole: report.whole_clip,
            }));
        }
        Ok(out)
    }

    /// The frames of `seq` as a clip of their own.
    ///
    /// # Errors
    /// [`MocapError::InvalidParameter`] when `seq` does not lie within its take (or names no take).
    pub fn clip(&self, seq: &Sequence) -> Result<Clip> {
        let take = self
            .takes
            .get(seq.take)
            .ok_or_else(|| MocapError::InvalidParameter {
                name: "sequence",
                reason: format!("take {} of a {}-take data set", seq.take, self.takes.len()),
            })?;
        take.clip.slice_frames(seq.start..seq.end)
    }
}

fn synthetic_label(t: &SynthTake, line: usize) -> LabelRow {
    LabelRow {
        file: PathBuf::from(format!("{}_{}_{}.bvh", t.style, t.actor, t.take)),
        style: t.style.clone(),
        actor: Some(t.actor.clone()),
        content: None,
        take: Some(t.take.clone()),
        extra: Default::default(),
        line,
    }
}

/// Writes synthetic takes into `dir` (created if needed): one BVH file per take, named `STYLE_ACTOR_TAKE.bvh`,
/// and `labels.csv` with the columns `file,style,actor,take`. Files of those names are replaced; nothing else in
/// `dir` is touched. Returns the paths written, `labels.csv` last.
///
/// # Errors
/// [`MocapError::InvalidParameter`] when two takes would share a file name; [`MocapError::Io`] naming the path
/// that could not be created or written.
pub fn write_synthetic(dir: &Path, takes: &[SynthTake]) -> Result<Vec<PathBuf>> {
    let io = |path: &Path| {
        let path = path.to_owned();
        move |source| MocapError::Io { path, source }
    };
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let labels: Vec<LabelRow> = takes
        .iter()
        .enumerate()
        .map(|(i, t)| synthetic_label(t, i + 2))
        .collect();
    for (i, l) in labels.iter().enumerate() {
        if let Some(j) = labels[..i].iter().position(|m| m.file == l.file) {
            return Err(MocapError::InvalidParameter {
                name: "takes",
                reason: format!(
                    "takes {j} and {i} would both be written to {}",
                    l.file.display()
                ),
            });
        }
    }
    let mut written = Vec::with_capacity(takes.len() + 1);
    let mut csv = String::from("file,style,actor,take\n");
    for (t, l) in takes.iter().zip(&labels) {
        let path = dir.join(&l.file);
        bvh::write_file(&path, &t.clip, &bvh::WriteOptions::new())?;
        csv.push_str(&format!(
            "{},{},{},{}\n",
            l.file.display(),
            l.style,
            l.get("actor"),
            l.get("take")
        ));
        written.push(path);
    }
    let path = dir.join("labels.csv");
    std::fs::write(&path, csv).map_err(io(&path))?;
    written.push(path);
    Ok(written)
}
