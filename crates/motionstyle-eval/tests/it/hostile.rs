//! Malformed and extreme inputs (issue 14, "no panic, no silent wrong answer"): every public entry point, given
//! bad data or bad parameters, returns the specific typed error; absurd but finite features (near 1e300) that
//! would overflow are refused rather than classified.

use motionstyle_eval::{
    Baseline, Confusion, Distance, EvalError, Fold, FoldSet, Gamma, GroupFolds, Kernel, Knn,
    Standardizer, Svm, confusion_over_folds, leave_one_out,
};
use ndarray::Array2;

/// Rows alternate between two classes, separated along every feature.
fn two_classes(rows: usize, cols: usize) -> (Array2<f64>, Vec<usize>) {
    let x = Array2::from_shape_fn((rows, cols), |(i, j)| {
        ((i * 7 + j * 3) % 5) as f64 * 0.1 + if i % 2 == 0 { 1.0 } else { -1.0 }
    });
    (x, (0..rows).map(|i| i % 2).collect())
}

fn with(mut x: Array2<f64>, at: (usize, usize), v: f64) -> Array2<f64> {
    x[at] = v;
    x
}

type Case<'a> = (
    &'a str,
    Box<dyn Fn() -> Result<(), EvalError> + 'a>,
    EvalError,
);

#[test]
fn malformed_inputs_get_their_specific_error() {
    let (x, labels) = two_classes(8, 3);
    let huge = x.mapv(|v| v * 1e300);
    let knn = |d: Distance, k: usize, x: &Array2<f64>, l: &[usize]| {
        Knn::params(d).k(k).fit(x.view(), l).map(drop)
    };
    let fitted = Knn::params(Distance::Euclidean)
        .fit(x.view(), &labels)
        .unwrap();
    let svm = |k: Kernel, x: &Array2<f64>| Svm::params(k).fit(x.view(), &labels).map(drop);
    let gaussian = Kernel::Gaussian {
        gamma: Gamma::Scale,
    };
    let trained = Svm::params(gaussian).fit(x.view(), &labels).unwrap();
    let folds = GroupFolds::params()
        .split(&[0, 0, 1, 1], &[0, 1, 2, 3])
        .unwrap()
        .into_folds();
    let overflow = |what, row| EvalError::Overflow {
        what,
        row,
        value: f64::INFINITY,
    };
    let cases: Vec<Case<'_>> = vec![
        (
            "knn: no samples",
            Box::new(|| knn(Distance::Euclidean, 1, &Array2::zeros((0, 3)), &[])),
            EvalError::Empty {
                what: "training features",
            },
        ),
        (
            "knn: NaN",
            Box::new(|| {
                knn(
                    Distance::Euclidean,
                    1,
                    &with(x.clone(), (2, 1), f64::NAN),
                    &labels,
                )
            }),
            EvalError::NonFinite {
                what: "training features",
                row: 2,
                col: 1,
                value: f64::NAN,
            },
        ),
        (
            "knn: labels of another length",
            Box::new(|| knn(Distance::Euclidean, 1, &x, &labels[..7])),
            EvalError::ShapeMismatch {
                what: "training labels (one per row)",
                expected: 8,
                got: 7,
            },
        ),
        (
            "knn: a single class",
            Box::new(|| knn(Distance::Euclidean, 1, &x, &[3; 8])),
            EvalError::SingleClass {
                what: "k-NN training",
                classes: 1,
            },
        ),
        (
            "knn: k = 0",
            Box::new(|| knn(Distance::Euclidean, 0, &x, &labels)),
            EvalError::InvalidParameter {
                name: "k",
                expected: "at least 1",
                value: 0.0,
            },
        ),
        (
            "knn: k larger than the sample count",
            Box::new(|| knn(Distance::CityBlock, 9, &x, &labels)),
            EvalError::InvalidK { k: 9, n_train: 8 },
        ),
        (
            "knn: cosine of a zero row",
            Box::new(|| {
                knn(
                    Distance::Cosine,
                    1,
                    &with(Array2::zeros((2, 1)), (0, 0), 1.0),
                    &[0, 1],
                )
            }),
            EvalError::ZeroNorm {
                what: "training features",
                row: 1,
            },
        ),
        (
            "knn: query of another width",
            Box::new(|| fitted.predict(Array2::zeros((2, 4)).view()).map(drop)),
            EvalError::ShapeMismatch {
                what: "query features (columns)",
                expected: 3,
                got: 4,
            },
        ),
        (
            "knn: no query rows",
            Box::new(|| fitted.predict(Array2::zeros((0, 3)).view()).map(drop)),
            EvalError::Empty {
                what: "query features",
            },
        ),
        (
            // issue 14 category 3: every distance was ∞, so every query went to the first training sample
            "knn: euclidean distances overflow",
            Box::new(|| {
                let knn = Knn::params(Distance::Euclidean).fit(huge.view(), &labels)?;
                knn.predict(huge.mapv(|v| -v).view()).map(drop)
            }),
            overflow("k-NN distances", 0),
        ),
        (
            // the infinite norm made every row 0 and every cosine distance 1
            "knn: cosine norm overflows",
            Box::new(|| knn(Distance::Cosine, 1, &huge, &labels)),
            overflow("norm of training features", 0),
        ),
        (
            "knn: correlation norm of a query overflows",
            Box::new(|| {
                let knn = Knn::params(Distance::Correlation).fit(x.view(), &labels)?;
                knn.predict(huge.view()).map(drop)
            }),
            overflow("norm of query features", 0),
        ),
        (
            "svm: C = 0",
            Box::new(|| {
                Svm::params(Kernel::Linear)
                    .c(0.0)
                    .fit(x.view(), &labels)
                    .map(drop)
            }),
            EvalError::InvalidParameter {
                name: "c",
                expected: "finite and > 0",
                value: 0.0,
            },
        ),
        (
            "svm: tol NaN",
            Box::new(|| {
                Svm::params(Kernel::Linear)
                    .tol(f64::NAN)
                    .fit(x.view(), &labels)
                    .map(drop)
            }),
            EvalError::InvalidParameter {
                name: "tol",
                expected: "finite and > 0",
                value: f64::NAN,
            },
        ),
        (
            "svm: gamma negative",
            Box::new(|| {
                svm(
                    Kernel::Gaussian {
                        gamma: Gamma::Value(-1.0),
                    },
                    &x,
                )
            }),
            EvalError::InvalidParameter {
                name: "gamma",
                expected: "finite and > 0",
                value: -1.0,
            },
        ),
        (
            "svm: degree 0",
            Box::new(|| {
                svm(
                    Kernel::Polynomial {
                        degree: 0,
                        gamma: 1.0,
                        coef0: 1.0,
                    },
                    &x,
                )
            }),
            EvalError::InvalidDegree { degree: 0 },
        ),
        (
            // `degree as i32` wrapped u32::MAX to −1: the kernel became 1/(u·v + 1) without a word
            "svm: degree past i32::MAX",
            Box::new(|| {
                svm(
                    Kernel::Polynomial {
                        degree: u32::MAX,
                        gamma: 1.0,
                        coef0: 1.0,
                    },
                    &x,
                )
            }),
            EvalError::InvalidDegree { degree: u32::MAX },
        ),
        (
            "svm: max_iter 0",
            Box::new(|| {
                Svm::params(Kernel::Linear)
                    .max_iter(Some(0))
                    .fit(x.view(), &labels)
                    .map(drop)
            }),
            EvalError::InvalidParameter {
                name: "max_iter",
                expected: "at least 1",
                value: 0.0,
            },
        ),
        (
            "svm: a single class",
            Box::new(|| Svm::params(Kernel::Linear).fit(x.view(), &[1; 8]).map(drop)),
            EvalError::SingleClass {
                what: "SVM training",
                classes: 1,
            },
        ),
        (
            // the standard deviation overflowed to ∞ and every feature standardised to 0
            "svm: features too large to standardise",
            Box::new(|| svm(gaussian, &huge)),
            EvalError::ColumnOverflow {
                col: 0,
                value: f64::INFINITY,
            },
        ),
        (
            "svm: unstandardised features too large for the kernel",
            Box::new(|| {
                let params = Svm::params(Kernel::cubic()).standardize(false);
                params.fit(x.mapv(|v| v * 1e120).view(), &labels).map(drop)
            }),
            overflow("kernel bound of training features", 0),
        ),
        (
            // the Gaussian clamps a NaN squared distance to 0, so K was 1 for every support vector
            "svm: query too large for the kernel",
            Box::new(|| trained.predict(huge.view()).map(drop)),
            overflow("kernel bound of query features", 0),
        ),
        (
            "standardizer: a column too large",
            Box::new(|| Standardizer::fit(Array2::from_elem((3, 2), f64::MAX).view()).map(drop)),
            EvalError::ColumnOverflow {
                col: 0,
                value: f64::INFINITY,
            },
        ),
        (
            "folds: one class",
            Box::new(|| GroupFolds::params().split(&[0, 0], &[0, 1]).map(drop)),
            EvalError::SingleClass {
                what: "cross-validation",
                classes: 1,
            },
        ),
        (
            "folds: a take in two classes",
            Box::new(|| {
                GroupFolds::params()
                    .split(&[0, 1, 0, 1], &[5, 5, 6, 7])
                    .map(drop)
            }),
            EvalError::GroupInTwoClasses {
                group: 5,
                first: 0,
                second: 1,
            },
        ),
        (
            "folds: a class with one take",
            Box::new(|| GroupFolds::params().split(&[0, 0, 1], &[0, 1, 2]).map(drop)),
            EvalError::TooFewGroups {
                class: 1,
                groups: 1,
            },
        ),
        (
            // issue 14 category 4: capacity overflow
            "leave-one-out: usize::MAX samples",
            Box::new(|| leave_one_out(usize::MAX)?.fold(0).map(drop)),
            EvalError::TooLarge {
                what: "training samples of a fold",
                size: usize::MAX - 1,
            },
        ),
        (
            "leave_out: usize::MAX samples",
            Box::new(|| Fold::leave_out(vec![0], usize::MAX).map(drop)),
            EvalError::TooLarge {
                what: "training samples of a fold",
                size: usize::MAX - 1,
            },
        ),
        (
            "leave_out: an index past the samples",
            Box::new(|| Fold::leave_out(vec![4], 4).map(drop)),
            EvalError::FoldIndexOutOfRange {
                fold: 0,
                index: 4,
                n_samples: 4,
            },
        ),
        (
            "cross-validate: a fold past the samples",
            Box::new(|| {
                let fold = Fold::leave_out(vec![8], 9)?;
                Baseline::KnnEuclidean
                    .cross_validate(x.view(), &labels, &[fold])
                    .map(drop)
            }),
            EvalError::FoldIndexOutOfRange {
                fold: 0,
                index: 8,
                n_samples: 8,
            },
        ),
        (
            "confusion: a prediction list per fold",
            Box::new(|| confusion_over_folds(&[0, 0, 1, 1], &folds, &[]).map(drop)),
            EvalError::ShapeMismatch {
                what: "prediction lists (one per fold)",
                expected: 2,
                got: 0,
            },
        ),
        (
            "confusion: no labels",
            Box::new(|| Confusion::from_labels(&[], &[]).map(drop)),
            EvalError::Empty {
                what: "true labels",
            },
        ),
    ];
    for (name, run, want) in &cases {
        let got = run().expect_err(name);
        // NaN != NaN: compare the debug forms, which also show every field
        assert_eq!(format!("{got:?}"), format!("{want:?}"), "{name}");
    }
}
