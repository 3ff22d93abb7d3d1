//! The paper's eight baseline classifiers by name, and running one over cross-validation folds.

use std::str::FromStr;

use ndarray::{ArrayView2, Axis};
use rayon::prelude::*;

use crate::accuracy::Confusion;
use crate::error::{EvalError, Result};
use crate::folds::FoldSet;
use crate::knn::{Distance, Knn};
use crate::svm::{Kernel, Svm};

/// One of Table 3's baselines with its default parameters: 1-NN with four distances, C-SVC (C = 1, standardised
/// features) with four kernels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Baseline {
    /// 1-NN, Euclidean distance.
    KnnEuclidean,
    /// 1-NN, city-block distance.
    KnnCityBlock,
    /// 1-NN, cosine distance.
    KnnCosine,
    /// 1-NN, correlation distance.
    KnnCorrelation,
    /// SVM, linear kernel.
    SvmLinear,
    /// SVM, (1 + u·v)².
    SvmQuadratic,
    /// SVM, (1 + u·v)³.
    SvmCubic,
    /// SVM, exp(−‖u − v‖² / n_features) on standardised features.
    SvmGaussian,
}

/// What a baseline is made of.
enum Spec {
    Knn(Distance),
    Svm(Kernel),
}

impl Baseline {
    /// All eight, in the paper's order.
    pub const ALL: [Baseline; 8] = [
        Baseline::KnnEuclidean,
        Baseline::KnnCityBlock,
        Baseline::KnnCosine,
        Baseline::KnnCorrelation,
        Baseline::SvmLinear,
        Baseline::SvmQuadratic,
        Baseline::SvmCubic,
        Baseline::SvmGaussian,
    ];

    /// The report name: `knn-euclidean`, `knn-cityblock`, `knn-cosine`, `knn-correlation`, `svm-linear`,
    /// `svm-quadratic`, `svm-cubic`, `svm-gaussian`.
    pub fn name(self) -> &'static str {
        match self {
            Baseline::KnnEuclidean => "knn-euclidean",
            Baseline::KnnCityBlock => "knn-cityblock",
            Baseline::KnnCosine => "knn-cosine",
            Baseline::KnnCorrelation => "knn-correlation",
            Baseline::SvmLinear => "svm-linear",
            Baseline::SvmQuadratic => "svm-quadratic",
            Baseline::SvmCubic => "svm-cubic",
            Baseline::SvmGaussian => "svm-gaussian",
        }
    }

    fn spec(self) -> Spec {
        match self {
            Baseline::KnnEuclidean => Spec::Knn(Distance::Euclidean),
            Baseline::KnnCityBlock => Spec::Knn(Distance::CityBlock),
            Baseline::KnnCosine => Spec::Knn(Distance::Cosine),
            Baseline::KnnCorrelation => Spec::Knn(Distance::Correlation),
            Baseline::SvmLinear => Spec::Svm(Kernel::Linear),
            Baseline::SvmQuadratic => Spec::Svm(Kernel::quadratic()),
            Baseline::SvmCubic => Spec::Svm(Kernel::cubic()),
            Baseline::SvmGaussian => Spec::Svm(Kernel::gaussian()),
        }
    }

    /// The k-NN distance of a k-NN baseline, `None` for an SVM.
    pub fn distance(self) -> Option<Distance> {
        match self.spec() {
            Spec::Knn(d) => Some(d),
            Spec::Svm(_) => None,
        }
    }

    /// The kernel of an SVM baseline, `None` for a k-NN.
    pub fn kernel(self) -> Option<Kernel> {
        match self.spec() {
            Spec::Svm(k) => Some(k),
            Spec::Knn(_) => None,
        }
    }

    /// Trains on `train_x` (`n_train × n_features`) with `train_labels` and predicts the rows of `test_x`
    /// (`n_test × n_features`).
    ///
    /// # Errors
    /// Those of [`crate::KnnParams::fit`] / [`crate::SvmParams::fit`] and of the prediction.
    pub fn fit_predict(
        self,
        train_x: ArrayView2<'_, f64>,
        train_labels: &[usize],
        test_x: ArrayView2<'_, f64>,
    ) -> Result<Vec<usize>> {
        match self.spec() {
            Spec::Knn(d) => Knn::params(d).fit(train_x, train_labels)?.predict(test_x),
            Spec::Svm(k) => Svm::params(k).fit(train_x, train_labels)?.predict(test_x),
        }
    }

    /// Runs the classifier on every fold of `x` (`n_samples × n_features`, rows are samples, `labels[i]` the
    /// class of row i): entry f holds the predictions for fold f's [`test`](crate::Fold::test) samples, in that
    /// order. Folds run in parallel, each built when it runs if `folds` computes them ([`crate::LeaveOneOut`]);
    /// results do not depend on the thread count.
    ///
    /// Features that must be fitted per fold (a warping reference, PCA) cannot go through this call: fit them
    /// on each fold's training rows and call [`Baseline::fit_predict`] instead.
    ///
    /// # Errors
    /// [`EvalError::ShapeMismatch`] (one label per row), [`EvalError::FoldIndexOutOfRange`], those of
    /// [`FoldSet::fold`] (a computed fold that cannot be allocated), and those of [`Baseline::fit_predict`] for
    /// the first fold that fails.
    pub fn cross_validate<F: FoldSet + ?Sized>(
        self,
        x: ArrayView2<'_, f64>,
        labels: &[usize],
        folds: &F,
    ) -> Result<Vec<Vec<usize>>> {
        if labels.len() != x.nrows() {
            return Err(EvalError::ShapeMismatch {
                what: "labels (one per row)",
                expected: x.nrows(),
                got: labels.len(),
            });
        }
        if let Some((fold, index)) = folds.first_index_at_least(x.nrows()) {
            return Err(EvalError::FoldIndexOutOfRange {
                fold,
                index,
                n_samples: x.nrows(),
            });
        }
        // One fold at a time per thread: a computed fold (leave-one-out) lives only while it runs.
        (0..folds.len())
            .into_par_iter()
            .map(|k| {
                let f = folds.fold(k)?;
                // Every index was checked against x.nrows() = labels.len() above.
                let train_labels: Vec<usize> = f
                    .train()
                    .iter()
                    .filter_map(|&i| labels.get(i).copied())
                    .collect();
                self.fit_predict(
                    x.select(Axis(0), f.train()).view(),
                    &train_labels,
                    x.select(Axis(0), f.test()).view(),
                )
            })
            .collect()
    }
}

/// Tallies fold predictions (as returned by [`Baseline::cross_validate`]) against the true labels.
///
/// # Errors
/// [`EvalError::ShapeMismatch`] when a fold's predictions do not match its test set,
/// [`EvalError::FoldIndexOutOfRange`], [`EvalError::UnknownLabel`] for a prediction outside `labels`' classes, and
/// those of [`FoldSet::fold`].
pub fn confusion_over_folds<F: FoldSet + ?Sized>(
    labels: &[usize],
    folds: &F,
    predictions: &[Vec<usize>],
) -> Result<Confusion> {
    if predictions.len() != folds.len() {
        return Err(EvalError::ShapeMismatch {
            what: "prediction lists (one per fold)",
            expected: folds.len(),
            got: predictions.len(),
        });
    }
    let mut table = Confusion::new(labels);
    for (fold, p) in predictions.iter().enumerate() {
        let f = folds.fold(fold)?;
        if p.len() != f.test().len() {
            return Err(EvalError::ShapeMismatch {
                what: "predictions of a fold (one per test sample)",
                expected: f.test().len(),
                got: p.len(),
            });
        }
        for (&i, &predicted) in f.test().iter().zip(p) {
            let truth = *labels.get(i).ok_or(EvalError::FoldIndexOutOfRange {
                fold,
                index: i,
                n_samples: labels.len(),
            })?;
            table.add(truth, predicted)?;
        }
    }
    Ok(table)
}

impl FromStr for Baseline {
    type Err = EvalError;

    /// Parses a [`Baseline::name`].
    fn from_str(s: &str) -> Result<Baseline> {
        Baseline::ALL
            .into_iter()
            .find(|b| b.name() == s)
            .ok_or_else(|| EvalError::UnknownBaseline { name: s.to_owned() })
    }
}
