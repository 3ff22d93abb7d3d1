//! The error type of the evaluation, the demo job, the report page, the charts and the jobs of the
//! command-line program; the data-set reports return the pipeline's [`PipelineError`].

use motionstyle_pipeline::PipelineError;

/// Result with [`ExperimentsError`].
pub type Result<T, E = ExperimentsError> = std::result::Result<T, E>;

/// Everything that can go wrong in an evaluation, the demo job, building the report page or drawing a chart.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ExperimentsError {
    /// Training, classifying, translating or evaluating failed.
    #[error(transparent)]
    Pipeline(#[from] PipelineError),
    /// Reading, writing or analysing motion failed.
    #[error(transparent)]
    Mocap(#[from] motionstyle_mocap::MocapError),
    /// Time warping failed.
    #[error(transparent)]
    Warp(#[from] motionstyle_warp::WarpError),
    /// PCA failed.
    #[error(transparent)]
    Decomp(#[from] motionstyle_decomp::DecompError),
    /// A file or folder could not be written.
    #[error("{path}")]
    Io {
        /// The file or folder.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// A step of a job failed; `source` says how.
    #[error("{step}")]
    Step {
        /// The step (e.g. `training the style model`).
        step: String,
        /// What went wrong.
        source: Box<ExperimentsError>,
    },
    /// The viewer's clips could not be serialised.
    #[error(transparent)]
    Json(#[from] serde_json::Error),
    /// A chart could not be drawn.
    #[error("{title}: {reason}")]
    Chart {
        /// The chart's title.
        title: String,
        /// What the drawing backend said.
        reason: String,
    },
    /// The demo's held-out takes have no take of the neutral style to translate.
    #[error("no held-out neutral take")]
    NoNeutralTake,
    /// One fold of a cross-validation failed (`fold` counts from 0, in the order of the folds); `source` says
    /// how.
    #[error("fold {fold}")]
    InFold {
        /// The fold.
        fold: usize,
        /// What went wrong in it.
        source: Box<ExperimentsError>,
    },
    /// The evaluation crate refused its input: folds that cannot be made, a baseline that cannot be fitted.
    #[error("{what}")]
    Eval {
        /// What was being done (`folds`, or the baseline's name).
        what: String,
        /// What the evaluation crate said.
        source: motionstyle_eval::EvalError,
    },
    /// A learning curve asks for more training takes per style than the folds leave
    /// ([`crate::evaluation::EvaluationParams::check_train_takes`]).
    #[error(
        "{k} training takes per style: more than the {} the folds leave of `{style}` ({takes} takes, one held \
         out per fold)",
        takes.saturating_sub(1)
    )]
    TooManyTrainTakes {
        /// The k asked for.
        k: usize,
        /// The style with the fewest takes.
        style: String,
        /// Its takes.
        takes: usize,
    },
    /// A CSV matrix could not be read or written.
    #[error(transparent)]
    Csv(#[from] crate::csv::CsvError),
    /// An output would replace one of the inputs ([`crate::files::refuse_overwrite`]).
    #[error("{output}: refusing to write over the input file {name} ({input})")]
    WouldOverwrite {
        /// The output file.
        output: String,
        /// The input's name for the user (a flag, or `IN`).
        name: String,
        /// The input file.
        input: String,
    },
    /// A data-set selection holds no take.
    #[error("{dir}: no take matches the filters")]
    NoTakeMatches {
        /// The data set's folder.
        dir: String,
    },
    /// A style named by an option is not one of the selected takes' styles.
    #[error("{option}: unknown style `{style}`; the selected takes have {}", known.join(", "))]
    UnknownStyle {
        /// The option that named it (`--neutral`).
        option: String,
        /// The style.
        style: String,
        /// The styles the selected takes have, sorted.
        known: Vec<String>,
    },
    /// An option's value that cannot be used (`--blend happy:x`).
    #[error("{option}: {reason}")]
    BadOption {
        /// The option and its value as given (`--blend happy:x`).
        option: String,
        /// What is wrong with it.
        reason: String,
    },
    /// Translating or streaming a take failed; `error` says how. Told as one line, `IN: error`, the way the
    /// pipeline's message already holds its own causes.
    #[error("{input}: {error}")]
    InInput {
        /// The take.
        input: String,
        /// What went wrong.
        error: Box<PipelineError>,
    },
    /// The demo's output folder holds files no earlier demo wrote ([`crate::demo::claim`]).
    #[error(
        "--out {dir}: the folder is not empty (it holds {entry}) and no earlier demo wrote it; the demo would \
         replace model.json, report.md, labels.csv and more there: choose a new folder, or add --force"
    )]
    NotTheDemosFolder {
        /// The folder.
        dir: String,
        /// One of the files in it.
        entry: String,
    },
}

/// The RBF networks' errors, as the pipeline tells them (`RBF network: ...`).
impl From<motionstyle_rbfnn::RbfError> for ExperimentsError {
    fn from(e: motionstyle_rbfnn::RbfError) -> Self {
        Self::Pipeline(e.into())
    }
}

impl ExperimentsError {
    /// This error, said to have happened in `step` (shown before it, as one more cause).
    pub fn in_step(self, step: impl Into<String>) -> Self {
        Self::Step {
            step: step.into(),
            source: Box::new(self),
        }
    }

    /// This error, said to have happened in fold `fold` of a cross-validation.
    pub fn in_fold(self, fold: usize) -> Self {
        Self::InFold {
            fold,
            source: Box::new(self),
        }
    }

    /// A pipeline error on the take `input` ([`Self::InInput`]).
    pub fn in_input(input: &std::path::Path, error: PipelineError) -> Self {
        Self::InInput {
            input: input.display().to_string(),
            error: Box::new(error),
        }
    }

    /// An I/O error on `path`.
    pub fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        Self::Io {
            path: path.display().to_string(),
            source,
        }
    }
}
