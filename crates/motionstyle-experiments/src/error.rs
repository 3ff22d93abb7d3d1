//! The error type of the demo job, the report page and the charts; the evaluation itself and the data-set
//! reports return the pipeline's [`PipelineError`].

use motionstyle_pipeline::PipelineError;

/// Result with [`ExperimentsError`].
pub type Result<T, E = ExperimentsError> = std::result::Result<T, E>;

/// Everything that can go wrong in the demo job, building the report page or drawing a chart.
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
}

impl ExperimentsError {
    /// This error, said to have happened in `step` (shown before it, as one more cause).
    pub fn in_step(self, step: impl Into<String>) -> Self {
        Self::Step {
            step: step.into(),
            source: Box::new(self),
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
