//! The crate's one error type.

use thiserror::Error;

/// Everything that can go wrong in this crate: bad data or bad parameters, each carrying the values that
/// caused it.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum DecompError {
    /// A parameter is outside its valid range.
    #[error("invalid parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        /// The parameter's name, as its setter is called.
        name: &'static str,
        /// The offending value, formatted.
        value: String,
        /// What the valid range is.
        reason: &'static str,
    },
    /// Not enough rows (samples or frames) to fit.
    #[error("{what}: need at least {need} rows, got {got}")]
    TooFewRows {
        /// Which input.
        what: &'static str,
        /// The minimum.
        need: usize,
        /// What was given.
        got: usize,
    },
    /// An input has no columns.
    #[error("{what}: the matrix has no columns")]
    NoColumns {
        /// Which input.
        what: &'static str,
    },
    /// A NaN or infinity in an input matrix.
    #[error("{what}: non-finite value {value} at row {row}, column {col}")]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// Row of the first offending element.
        row: usize,
        /// Column of the first offending element.
        col: usize,
        /// The offending element.
        value: f64,
    },
    /// Every column of the data is constant, so there is no variance to decompose.
    #[error("{what}: the data have zero variance (all rows equal)")]
    ZeroVariance {
        /// Which input.
        what: &'static str,
    },
    /// Finite data too large for a quantity derived from it (e.g. the squared deviations behind PCA's
    /// variances) to be represented in f64 (issue 14): rescale the data, e.g. change its units.
    #[error(
        "{what}: {quantity} overflows f64 (largest deviation {largest:e}); rescale the data, e.g. change units"
    )]
    Overflow {
        /// Which input.
        what: &'static str,
        /// What overflows.
        quantity: &'static str,
        /// The largest magnitude behind it (here the largest |deviation from the mean|; may be infinite).
        largest: f64,
    },
    /// More principal components were asked for than the data can have.
    #[error("n_components = {requested} exceeds min(samples, features) = {max}")]
    TooManyComponents {
        /// What was asked for.
        requested: usize,
        /// The largest possible number.
        max: usize,
    },
    /// Two matrices (or a matrix and a model) have incompatible shapes.
    #[error("{what}: expected shape {expected:?} (rows, columns), got {got:?}")]
    ShapeMismatch {
        /// Which input.
        what: &'static str,
        /// The expected shape; `usize::MAX` marks a free dimension.
        expected: (usize, usize),
        /// The shape given.
        got: (usize, usize),
    },
    /// A DOF index past the model's DOFs.
    #[error("DOF {dof} is out of range: the model has {n_dofs} DOFs")]
    DofOutOfRange {
        /// The index asked for.
        dof: usize,
        /// How many DOFs the model has.
        n_dofs: usize,
    },
    /// A list that must not be empty is empty (e.g. a style group without sequences).
    #[error("{what} is empty")]
    Empty {
        /// What is empty.
        what: String,
    },
    /// Two groups share a name.
    #[error("duplicate name `{name}`")]
    DuplicateName {
        /// The repeated name.
        name: String,
    },
    /// A deserialised model is inconsistent (e.g. edited by hand, or written by another version).
    #[error("invalid {what}: {reason}")]
    InvalidModel {
        /// Which model type.
        what: &'static str,
        /// What is inconsistent.
        reason: String,
    },
    /// A factorisation failed to converge (the SVD's iteration limit, or a LAPACK error code).
    #[error("{routine} failed: {detail}")]
    Factorisation {
        /// Which routine.
        routine: &'static str,
        /// What it reported.
        detail: String,
    },
}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, DecompError>;

/// Returns the first non-finite element of `x` as an error, scanning rows in order.
pub(crate) fn check_finite(what: &'static str, x: ndarray::ArrayView2<'_, f64>) -> Result<()> {
    for (row, r) in x.outer_iter().enumerate() {
        if let Some((col, &value)) = r.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(DecompError::NonFinite {
                what,
                row,
                col,
                value,
            });
        }
    }
    Ok(())
}
