//! The crate's one error type.

/// What can go wrong when fitting a baseline classifier, splitting folds or scoring predictions.
///
/// Every variant carries the values that caused it, so that a message names the argument, the row or the class.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EvalError {
    /// A matrix or a list that must hold something is empty.
    #[error("{what} is empty")]
    Empty {
        /// Which argument.
        what: &'static str,
    },
    /// Two sizes that must agree do not.
    #[error("{what}: expected {expected}, got {got}")]
    ShapeMismatch {
        /// Which argument, and which dimension.
        what: &'static str,
        /// The size the other arguments imply.
        expected: usize,
        /// The size found.
        got: usize,
    },
    /// A value is NaN or infinite.
    #[error("{what}: value at row {row}, column {col} is not finite ({value})")]
    NonFinite {
        /// Which argument.
        what: &'static str,
        /// Row (sample) of the offending value.
        row: usize,
        /// Column (feature) of the offending value.
        col: usize,
        /// The value itself.
        value: f64,
    },
    /// The cosine distance is undefined for a vector of zero norm.
    #[error("{what}: row {row} has zero norm, so its cosine distance is undefined")]
    ZeroNorm {
        /// Which argument (training or query samples).
        what: &'static str,
        /// The offending row.
        row: usize,
    },
    /// The correlation distance is undefined for a constant vector (zero variance).
    #[error("{what}: row {row} is constant, so its correlation distance is undefined")]
    ConstantRow {
        /// Which argument (training or query samples).
        what: &'static str,
        /// The offending row.
        row: usize,
    },
    /// A classifier, or a fold, needs at least two classes.
    #[error("{what} needs at least two classes, got {classes}")]
    SingleClass {
        /// What needed them.
        what: &'static str,
        /// How many distinct classes were found.
        classes: usize,
    },
    /// There are fewer training samples than neighbours to vote.
    #[error("k must lie in 1..={n_train}, got {k}")]
    InvalidK {
        /// The rejected k.
        k: usize,
        /// How many training samples there are.
        n_train: usize,
    },
    /// A real-valued parameter is out of its range.
    #[error("parameter `{name}` must be {expected}, got {value}")]
    InvalidParameter {
        /// The parameter's name.
        name: &'static str,
        /// The admissible range, in words.
        expected: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// The polynomial kernel's degree must lie in 1..=`i32::MAX` (the exponent of `f64::powi`).
    #[error("polynomial kernel degree must lie in 1..=2147483647, got {degree}")]
    InvalidDegree {
        /// The rejected degree.
        degree: u32,
    },
    /// Leaving one group of a class out needs the class to keep another group for training.
    #[error("class {class} has {groups} group(s); leaving one out per fold needs at least 2")]
    TooFewGroups {
        /// The class label.
        class: usize,
        /// How many distinct groups (takes) it has.
        groups: usize,
    },
    /// A group (take) holds samples of two classes, so it cannot be left out as one class's sequence.
    #[error("group {group} holds samples of class {first} and of class {second}")]
    GroupInTwoClasses {
        /// The group id.
        group: usize,
        /// The class of its first sample.
        first: usize,
        /// Another class found in it.
        second: usize,
    },
    /// A fold's index points past the samples it was applied to.
    #[error("fold {fold} refers to sample {index}, but there are only {n_samples}")]
    FoldIndexOutOfRange {
        /// Which fold.
        fold: usize,
        /// The offending sample index.
        index: usize,
        /// How many samples were given.
        n_samples: usize,
    },
    /// A label that is not among the classes a table was built for.
    #[error("label {label} is not one of the classes {classes:?}")]
    UnknownLabel {
        /// The offending label.
        label: usize,
        /// The known classes.
        classes: Vec<usize>,
    },
    /// A quantity computed from finite features is not finite: the features are too large for f64 arithmetic
    /// (a row's squared norm, kernel values or distances beyond `f64::MAX`), so any answer from it would be
    /// meaningless.
    #[error("{what} of row {row} overflows to {value}: the features are too large")]
    Overflow {
        /// Which quantity, and of which argument.
        what: &'static str,
        /// The sample (row) it belongs to.
        row: usize,
        /// The value reached.
        value: f64,
    },
    /// A training feature column whose mean or standard deviation overflows, so it cannot be standardised.
    #[error(
        "feature column {col}: its mean or standard deviation overflows to {value}: the features are too large"
    )]
    ColumnOverflow {
        /// The feature (column).
        col: usize,
        /// The overflowing mean or standard deviation.
        value: f64,
    },
    /// A fold asked for by number past the last one.
    #[error("fold {fold} does not exist: there are {folds} folds")]
    NoSuchFold {
        /// The fold asked for.
        fold: usize,
        /// How many there are.
        folds: usize,
    },
    /// A size whose memory cannot be allocated (e.g. leave-one-out folds of `usize::MAX` samples).
    #[error("{what}: {size} elements cannot be allocated")]
    TooLarge {
        /// What was being built.
        what: &'static str,
        /// How many elements it needed.
        size: usize,
    },
    /// A classifier name that is not one of [`crate::Baseline::ALL`]'s.
    #[error("unknown classifier `{name}`")]
    UnknownBaseline {
        /// The rejected name.
        name: String,
    },
}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, EvalError>;
