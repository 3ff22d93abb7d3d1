//! The evaluation's classification baselines, cross-validation folds and accuracy tables (Etemad & Arya 2013,
//! §7 and Table 3; METHOD §7).
//!
//! This crate's numeric part takes plain feature matrices — rows are samples (one gait cycle each: its warped
//! trajectories, or its PC coefficient trajectories, flattened by the caller), columns are features — with one
//! class label and one group id (the take a cycle comes from) per row. It knows nothing about skeletons or files.
//!
//! - [`Knn`]: k-nearest neighbours (k = 1 by default) with the Euclidean, city-block, cosine (1 − cos) and
//!   correlation (1 − Pearson) [`Distance`]s; equal distances go to the smaller training index.
//! - [`Svm`]: C-SVC with the linear, quadratic (1 + u·v)², cubic (1 + u·v)³ and Gaussian [`Kernel`]s on features
//!   standardised on the training set ([`Standardizer`]); binary, or one-vs-one for more classes.
//! - [`GroupFolds`]: folds that leave one take of each class out, never splitting a take;
//!   [`leave_one_out`] for the plain leave-one-cycle-out figure.
//! - [`Confusion`]: per-class accuracy and their mean (the paper's "average"); [`Baseline`] names the eight
//!   classifiers of the report and runs one over folds.
//!
//! # Choices
//! - **The SVM solver is our own**, an exact SMO: libsvm's algorithm (Fan, Chen & Lin 2005, second-order
//!   working-set selection, libsvm's update and clipping, bias from the free support vectors, kernel rows
//!   cached within a byte budget), without shrinking. The crates were weighed: smartcore's `SVC` is an online
//!   LaSVM approximation run for a fixed number of epochs (2 by default) over a randomly shuffled order, so it
//!   neither reaches the dual optimum nor matches scikit-learn, and it brings its own dependency tree;
//!   linfa-svm is an exact SMO but is built on ndarray 0.16, which would put a second ndarray in the build and
//!   convert every fold. The solver is a few hundred lines with no dependency, stops at libsvm's KKT tolerance
//!   (1e-3), and is deterministic (no randomness; the one-vs-one machines train in parallel into fixed slots).
//!   Kernel values come from one matrix product per fold (the whole Q matrix when it fits the 200 MiB cache
//!   budget), which matters for flattened cycles of thousands of features.
//! - Agreement with scikit-learn 1.x, measured by `peers/sklearn_baselines.py` on seeded synthetic sets and
//!   on exported cycle features (dataset-2 walks, 1596 features): k-NN predictions are identical; with
//!   [`SvmParams::single_precision_cache`] (libsvm rounds its kernel cache to f32) SVM decision values equal
//!   `SVC(shrinking=False)`'s to ~1e-14 for all four kernels, so the solver takes libsvm's path (what that
//!   rests on, and why it is not bit-for-bit, is under that setter); with our default f64 cache they differ
//!   by up to ~1e-3 (the solve ends elsewhere inside the 1e-3 tolerance) and no prediction differed.
//! - Defaults are scikit-learn's, so figures compare with `SVC(C=1)`: the quadratic and cubic kernels are
//!   `kernel='poly', gamma=1, coef0=1, degree=2|3`; the Gaussian's γ is `gamma='scale'`, 1/(n_features·Var(X)),
//!   which is 1/n_features on standardised features without constant columns. `peers/sklearn_baselines.py`
//!   checks the predictions against scikit-learn on the same features and folds.
//! - Standardisation is fitted on the training fold only, with the population standard deviation; a constant
//!   column keeps scale 1 (it maps to 0, not NaN), as `StandardScaler` does. k-NN uses the raw features.
//! - Folds: fold k leaves out the k-th take of every class (takes in ascending id order, or shuffled by a
//!   seed), so there are as many folds as the largest class has takes; a class with fewer takes is not tested
//!   in the later folds ([`Remainder::Once`]: every sample is tested exactly once) or reuses its takes
//!   cyclically ([`Remainder::Cycle`]).
//! - Bad data and bad parameters are errors ([`EvalError`]), never panics; neither is a silently meaningless
//!   answer: features so large that a norm, a distance, a standardisation or a kernel value overflows are
//!   refused ([`EvalError::Overflow`], [`EvalError::ColumnOverflow`]) instead of voting on ∞ or NaN. Library
//!   code denies clippy's `unwrap_used`, `expect_used`, `panic`, `unreachable` and `indexing_slicing` (tests
//!   may use them); the SVM's two dense kernels (the SMO solver and the kernel-row cache, which follow libsvm
//!   line by line) allow indexing, and the cache keeps one `expect` on the solver's internal contract.
//!
//! # Example
//! ```
//! use motionstyle_eval::{Baseline, GroupFolds, confusion_over_folds};
//! use ndarray::Array2;
//!
//! // Two styles, three takes each, four cycles per take; the styles differ in the sign of feature 0.
//! let labels: Vec<usize> = (0..24).map(|i| i / 12).collect();
//! let groups: Vec<usize> = (0..24).map(|i| i / 4).collect();
//! let x = Array2::from_shape_fn((24, 3), |(i, j)| {
//!     let wobble = ((i * 7 + j * 3) % 5) as f64 * 0.1;
//!     if j == 0 { if labels[i] == 0 { -1.0 - wobble } else { 1.0 + wobble } } else { wobble }
//! });
//! let folds = GroupFolds::params().split(&labels, &groups)?.into_folds();
//! assert_eq!(folds.len(), 3);
//! for baseline in [Baseline::KnnEuclidean, Baseline::SvmGaussian] {
//!     let predictions = baseline.cross_validate(x.view(), &labels, &folds)?;
//!     let table = confusion_over_folds(&labels, &folds, &predictions)?;
//!     assert_eq!(table.average(), Some(1.0), "{}", baseline.name());
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]
#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::unreachable,
        clippy::indexing_slicing
    )
)]
#![doc(test(attr(deny(warnings))))]

/// The checked form of a parameter type, as every learner of the workspace has one: `$params::check(self)`
/// validates once and returns `$valid`, whose `fit` trains without checking the parameters again (on any
/// number of data sets). It reads as the parameters it wraps (`Deref`).
macro_rules! checked_params {
    ($(#[$doc:meta])* $valid:ident($params:ty)) => {
        $(#[$doc])*
        #[derive(Debug, Clone, PartialEq)]
        pub struct $valid(pub(crate) $params);

        impl std::ops::Deref for $valid {
            type Target = $params;

            fn deref(&self) -> &$params {
                &self.0
            }
        }
    };
}

mod accuracy;
mod baseline;
mod check;
mod error;
mod folds;
mod knn;
mod standardize;
mod svm;

pub use accuracy::Confusion;
pub use baseline::{Baseline, confusion_over_folds};
pub use error::{EvalError, Result};
pub use folds::{
    Fold, FoldSet, GroupFolds, GroupFoldsParams, LeaveOneOut, Remainder, leave_one_out,
};
pub use knn::{Distance, Knn, KnnParams, ValidKnnParams};
pub use standardize::Standardizer;
pub use svm::{Gamma, Kernel, SolverReport, Svm, SvmParams, ValidSvmParams};
