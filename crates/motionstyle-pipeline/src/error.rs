//! The pipeline's error type: its own cases, and the lower crates' errors wrapped.

/// Result with [`PipelineError`].
pub type Result<T, E = PipelineError> = std::result::Result<T, E>;

/// Everything that can go wrong training, classifying or translating.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PipelineError {
    /// Reading, segmenting or encoding motion failed.
    #[error(transparent)]
    Mocap(#[from] motionstyle_mocap::MocapError),
    /// Time warping failed.
    #[error("time warping: {0}")]
    Warp(#[from] motionstyle_warp::WarpError),
    /// PCA failed.
    #[error("PCA: {0}")]
    Decomp(#[from] motionstyle_decomp::DecompError),
    /// Training or running an RBF network failed.
    #[error("RBF network: {0}")]
    Rbf(#[from] motionstyle_rbfnn::RbfError),
    /// A clip (or the `index`-th training clip) has another skeleton than the model's.
    #[error("{what}: its skeleton differs from the model's (joints, parents or channels)")]
    SkeletonMismatch {
        /// Which clip.
        what: String,
    },
    /// A clip on another skeleton than the model's that could not be retargeted onto it: one of the two skeletons
    /// does not map to the canonical humanoid ([`motionstyle_mocap::retarget`]), or a mapped joint cannot take a
    /// rotation.
    #[error(
        "{what}: its skeleton differs from the model's and cannot be retargeted onto it: {source}"
    )]
    NotRetargetable {
        /// Which clip.
        what: String,
        /// Why the retarget failed (an unmapped joint names the skeleton and what is missing).
        source: motionstyle_mocap::MocapError,
    },
    /// A style the model does not know.
    #[error("unknown style `{style}`; the model knows {known:?}")]
    UnknownStyle {
        /// The requested style.
        style: String,
        /// The styles it knows.
        known: Vec<String>,
    },
    /// Training needs at least two styles with sequences.
    #[error("training needs at least two styles, got {0:?}")]
    TooFewStyles(Vec<String>),
    /// A style without any sequence to learn from.
    #[error("style `{style}` has no training sequence{hint}")]
    EmptyStyle {
        /// The style.
        style: String,
        /// Why, when known (e.g. no cycle found).
        hint: String,
    },
    /// A clip in which the model's segmentation found no gait cycle (a data fault, not a parameter).
    #[error(
        "no gait cycle found in {what} (segmentation `cycles`); use segmentation `auto` or `whole`"
    )]
    NoCycle {
        /// Which clip.
        what: &'static str,
    },
    /// A model that lacks a part the request needs (written by an older version, or assembled by hand).
    #[error("the model cannot {task}: {reason}")]
    IncompleteModel {
        /// What was asked of it.
        task: &'static str,
        /// What it lacks.
        reason: String,
    },
    /// A parameter outside its valid range.
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidParameter {
        /// The parameter.
        name: &'static str,
        /// Why it is invalid.
        reason: String,
    },
    /// A model file that cannot be used.
    #[error("model file {path}: {reason}")]
    ModelFile {
        /// The file.
        path: String,
        /// What is wrong with it.
        reason: String,
    },
    /// An error in one training take, named.
    #[error("take {take}: {source}")]
    InTake {
        /// The take's name (its file).
        take: String,
        /// What went wrong.
        source: Box<PipelineError>,
    },
}

impl PipelineError {
    /// This error, said to have happened in the take called `take` (errors that already name one are kept).
    pub fn in_take(self, take: &str) -> Self {
        match self {
            e @ Self::InTake { .. } => e,
            e => Self::InTake {
                take: take.to_owned(),
                source: Box::new(e),
            },
        }
    }
}
