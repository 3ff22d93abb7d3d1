//! The crate's one error type.

/// What can go wrong when training or using RBF networks and their ensembles.
///
/// Every variant carries the values that caused it, so that a message can name the parameter or the sample.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RbfError {
    /// The spread must be finite and strictly positive, and not so small that the width √(ln 2)/spread
    /// overflows (below about 4.6e-309).
    #[error("spread must be finite and > 0 (with a finite width sqrt(ln 2)/spread), got {spread}")]
    InvalidSpread {
        /// The rejected spread.
        spread: f64,
    },
    /// A Gaussian width `b` given directly (as to [`gaussian_design`](crate::gaussian_design)) must be finite
    /// and strictly positive.
    #[error("Gaussian width must be finite and > 0, got {width}")]
    InvalidWidth {
        /// The rejected width.
        width: f64,
    },
    /// The MSE goal (the paper's η) must be finite and ≥ 0.
    #[error("MSE goal must be finite and >= 0, got {goal}")]
    InvalidGoal {
        /// The rejected goal.
        goal: f64,
    },
    /// Chen's ρ must lie in [0, 1].
    #[error("rho must lie in [0, 1], got {rho}")]
    InvalidRho {
        /// The rejected ρ.
        rho: f64,
    },
    /// The neuron cap must be at least 1.
    #[error("the maximum number of neurons must be at least 1, got {max_neurons}")]
    InvalidMaxNeurons {
        /// The rejected cap.
        max_neurons: usize,
    },
    /// The cap on candidate centres must be at least 1.
    #[error("the number of candidate centres must be at least 1, got {max_candidates}")]
    InvalidMaxCandidates {
        /// The rejected cap.
        max_candidates: usize,
    },
    /// The new-direction tolerance must lie in [0, 1).
    #[error("new-direction tolerance must lie in [0, 1), got {tolerance}")]
    InvalidTolerance {
        /// The rejected tolerance.
        tolerance: f64,
    },
    /// The regularisation λ of regularised OLS must be finite and ≥ 0.
    #[error("regularisation lambda must be finite and >= 0, got {lambda}")]
    InvalidRegularization {
        /// The rejected λ.
        lambda: f64,
    },
    /// A matrix or a list that must hold something is empty.
    #[error("{what} is empty")]
    Empty {
        /// Which argument.
        what: String,
    },
    /// Two shapes that must agree do not.
    #[error("{what}: expected {expected}, got {got}")]
    ShapeMismatch {
        /// Which argument, and which dimension.
        what: String,
        /// The size the other arguments imply.
        expected: usize,
        /// The size found.
        got: usize,
    },
    /// A value is NaN or infinite.
    #[error("{what}: value at row {row}, column {col} is not finite ({value})")]
    NonFinite {
        /// Which argument.
        what: String,
        /// Row of the offending value.
        row: usize,
        /// Column of the offending value.
        col: usize,
        /// The value itself.
        value: f64,
    },
    /// Classification needs at least two styles.
    #[error("classification needs at least two styles, got {classes}")]
    SingleClass {
        /// How many styles were given.
        classes: usize,
    },
    /// A style has no training sequence.
    #[error("style `{label}` has no training sequence")]
    EmptyClass {
        /// The style's label.
        label: String,
    },
    /// Two styles share a label, so a vote could not name its winner.
    #[error("style label `{label}` is given twice")]
    DuplicateLabel {
        /// The repeated label.
        label: String,
    },
    /// The classification ensemble needs at least two coefficient trajectories (C₁ and one C_i).
    #[error("classification needs at least 2 components per sequence, got {components}")]
    TooFewComponents {
        /// Columns found.
        components: usize,
    },
    /// The SVD behind the minimum-norm output fit did not converge.
    #[error("the SVD of the {rows} x {cols} output-layer design matrix did not converge")]
    SvdFailed {
        /// Rows of the design matrix (samples).
        rows: usize,
        /// Columns (neurons, plus the bias).
        cols: usize,
    },
    /// A deserialised model whose parts do not fit together (e.g. a file edited by hand).
    #[error("invalid model: {what}: {reason}")]
    InvalidModel {
        /// Which part.
        what: String,
        /// What is wrong with it.
        reason: String,
    },
    /// One member of an ensemble failed to train.
    #[error("{member}: {source}")]
    Member {
        /// Which member: style, component or degree of freedom.
        member: String,
        /// Why it failed.
        #[source]
        source: Box<RbfError>,
    },
}

/// Results of this crate.
pub type Result<T> = std::result::Result<T, RbfError>;

/// Checks that every value of `m` is finite, naming `what` and the first offending cell otherwise.
pub(crate) fn check_finite(what: &str, m: ndarray::ArrayView2<'_, f64>) -> Result<()> {
    // Prediction checks every input: scan a contiguous matrix in vectorised blocks and look for the cell only
    // when there is one to name.
    if m.as_slice_memory_order().is_some_and(all_finite) {
        return Ok(());
    }
    match m.indexed_iter().find(|(_, v)| !v.is_finite()) {
        Some(((row, col), &value)) => Err(RbfError::NonFinite {
            what: what.to_owned(),
            row,
            col,
            value,
        }),
        None => Ok(()),
    }
}

/// Whether every value is finite; the blocks are reduced without branches, so they vectorise.
pub(crate) fn all_finite(values: &[f64]) -> bool {
    // Counting the finite values of a block (|v| ≤ MAX is false for ±∞ and NaN) keeps the loop free of
    // branches, so it vectorises even on baseline SSE2.
    values.chunks(64).all(|c| {
        c.iter()
            .map(|v| u64::from(v.abs() <= f64::MAX))
            .sum::<u64>()
            == c.len() as u64
    })
}

/// Checks that `got` equals `expected`, naming `what` otherwise.
pub(crate) fn check_len(what: &str, expected: usize, got: usize) -> Result<()> {
    if expected == got {
        Ok(())
    } else {
        Err(RbfError::ShapeMismatch {
            what: what.to_owned(),
            expected,
            got,
        })
    }
}
