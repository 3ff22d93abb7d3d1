//! Malformed and damaged inputs (issue 14, "no panic, no silent wrong answer"): every public entry point,
//! given bad data or bad parameters, returns the specific typed error instead of panicking.

use motionstyle_decomp::{
    DecompError, MAX_RBF, Pca, RbfModel, rmse_table_of_features, style_features,
};
use ndarray::{Array2, ArrayView2};

fn walk(rows: usize, cols: usize) -> Array2<f64> {
    Array2::from_shape_fn((rows, cols), |(t, c)| {
        ((t * (c + 1)) as f64 * 0.3).sin() + c as f64
    })
}

fn with(mut x: Array2<f64>, at: (usize, usize), v: f64) -> Array2<f64> {
    x[at] = v;
    x
}

fn invalid(name: &'static str, value: &str, reason: &'static str) -> DecompError {
    DecompError::InvalidParameter {
        name,
        value: value.into(),
        reason,
    }
}

type Case<'a> = (
    &'a str,
    Box<dyn Fn() -> Result<(), DecompError> + 'a>,
    DecompError,
);

#[test]
fn malformed_inputs_get_their_specific_error() {
    let ok = walk(20, 3);
    let pca = Pca::params(2).fit(ok.view()).unwrap();
    let model = RbfModel::params(3).fit(ok.view()).unwrap();
    let no_group: Vec<(&str, Vec<ArrayView2<'_, f64>>)> = vec![("a", vec![])];
    let pca_fit = |n: usize, x: Array2<f64>| Pca::params(n).fit(x.view()).map(drop);
    let rbf_fit = |x: Array2<f64>| RbfModel::params(3).fit(x.view()).map(drop);
    let too_few = |what, got| DecompError::TooFewRows { what, need: 2, got };
    let cases: Vec<Case<'_>> = vec![
        (
            "pca: no rows",
            Box::new(|| pca_fit(1, walk(0, 3))),
            too_few("PCA data", 0),
        ),
        (
            "pca: one row",
            Box::new(|| pca_fit(1, walk(1, 3))),
            too_few("PCA data", 1),
        ),
        (
            "pca: no columns",
            Box::new(|| pca_fit(1, walk(5, 0))),
            DecompError::NoColumns { what: "PCA data" },
        ),
        (
            "pca: NaN",
            Box::new(|| pca_fit(1, with(walk(5, 3), (1, 2), f64::NAN))),
            DecompError::NonFinite {
                what: "PCA data",
                row: 1,
                col: 2,
                value: f64::NAN,
            },
        ),
        (
            "pca: zero components",
            Box::new(|| pca_fit(0, walk(5, 3))),
            invalid("n_components", "0", "must be at least 1"),
        ),
        (
            "pca: more components than features",
            Box::new(|| pca_fit(4, walk(5, 3))),
            DecompError::TooManyComponents {
                requested: 4,
                max: 3,
            },
        ),
        (
            "pca: all rows equal",
            Box::new(|| pca_fit(1, Array2::ones((5, 3)))),
            DecompError::ZeroVariance { what: "PCA data" },
        ),
        (
            "pca: no blocks",
            Box::new(|| Pca::params(1).fit_stacked(&[]).map(drop)),
            DecompError::Empty {
                what: "PCA input blocks".into(),
            },
        ),
        (
            "pca: blocks of different widths",
            Box::new(|| {
                Pca::params(1)
                    .fit_stacked(&[ok.view(), walk(4, 2).view()])
                    .map(drop)
            }),
            DecompError::ShapeMismatch {
                what: "PCA input block",
                expected: (usize::MAX, 3),
                got: (4, 2),
            },
        ),
        (
            "pca transform: wrong columns",
            Box::new(|| pca.transform(walk(4, 2).view()).map(drop)),
            DecompError::ShapeMismatch {
                what: "PCA transform input",
                expected: (usize::MAX, 3),
                got: (4, 2),
            },
        ),
        (
            "pca transform: overflows to infinity",
            Box::new(|| {
                pca.transform(with(walk(4, 3), (0, 2), f64::INFINITY).view())
                    .map(drop)
            }),
            DecompError::NonFinite {
                what: "PCA transform input",
                row: 0,
                col: 2,
                value: f64::INFINITY,
            },
        ),
        (
            "pca components_for: NaN",
            Box::new(|| pca.components_for(f64::NAN).map(drop)),
            invalid("fraction", "NaN", "must be in (0, 1]"),
        ),
        (
            "pca components_for: above 1",
            Box::new(|| pca.components_for(1.5).map(drop)),
            invalid("fraction", "1.5", "must be in (0, 1]"),
        ),
        (
            "rbf: max_rbf 0",
            Box::new(|| RbfModel::params(0).fit(ok.view()).map(drop)),
            invalid("max_rbf", "0", "must be at least 1"),
        ),
        (
            // issue 14 category 4: a size near usize::MAX aborted on capacity overflow in rmse_per_dof
            "rbf: max_rbf usize::MAX",
            Box::new(|| RbfModel::params(usize::MAX).fit(ok.view()).map(drop)),
            invalid(
                "max_rbf",
                &usize::MAX.to_string(),
                "must be at most MAX_RBF = 65536",
            ),
        ),
        (
            "rbf: no widths",
            Box::new(|| {
                RbfModel::params(3)
                    .widths_in_frames(vec![])
                    .fit(ok.view())
                    .map(drop)
            }),
            invalid(
                "widths_in_frames",
                "[]",
                "needs at least one width, each finite and > 0",
            ),
        ),
        (
            "rbf: width NaN",
            Box::new(|| {
                RbfModel::params(3)
                    .relative_widths(vec![f64::NAN])
                    .fit(ok.view())
                    .map(drop)
            }),
            invalid(
                "relative_widths",
                "[NaN]",
                "needs at least one width, each finite and > 0",
            ),
        ),
        (
            "rbf: width 0",
            Box::new(|| {
                RbfModel::params(3)
                    .widths_in_frames(vec![0.0])
                    .fit(ok.view())
                    .map(drop)
            }),
            invalid(
                "widths_in_frames",
                "[0.0]",
                "needs at least one width, each finite and > 0",
            ),
        ),
        (
            "rbf: relative width overflows in frames",
            Box::new(|| {
                RbfModel::params(3)
                    .relative_widths(vec![1e308])
                    .fit(ok.view())
                    .map(drop)
            }),
            invalid(
                "relative_widths",
                "[inf]",
                "each fraction × (frames − 1) must be a finite width in frames",
            ),
        ),
        (
            "rbf: one frame",
            Box::new(|| rbf_fit(walk(1, 3))),
            too_few("RBF model trajectories", 1),
        ),
        (
            "rbf: no columns",
            Box::new(|| rbf_fit(walk(5, 0))),
            DecompError::NoColumns {
                what: "RBF model trajectories",
            },
        ),
        (
            "rbf: infinity",
            Box::new(|| rbf_fit(with(walk(5, 2), (3, 1), f64::NEG_INFINITY))),
            DecompError::NonFinite {
                what: "RBF model trajectories",
                row: 3,
                col: 1,
                value: f64::NEG_INFINITY,
            },
        ),
        (
            "rbf evaluate: NaN time",
            Box::new(|| model.evaluate(&[1.0, f64::NAN]).map(drop)),
            DecompError::NonFinite {
                what: "RBF evaluation times",
                row: 1,
                col: 0,
                value: f64::NAN,
            },
        ),
        (
            "rbf evaluate_into: wrong output shape",
            Box::new(|| model.evaluate_into(&[1.0, 2.0], Array2::zeros((2, 2)).view_mut())),
            DecompError::ShapeMismatch {
                what: "RBF model output",
                expected: (2, 3),
                got: (2, 2),
            },
        ),
        (
            "rbf resynthesise: wrong DOFs",
            Box::new(|| model.resynthesise(walk(20, 2).view()).map(drop)),
            DecompError::ShapeMismatch {
                what: "neutral sequence",
                expected: (usize::MAX, 3),
                got: (20, 2),
            },
        ),
        (
            "rbf resynthesise: one frame",
            Box::new(|| model.resynthesise(walk(1, 3).view()).map(drop)),
            too_few("neutral sequence", 1),
        ),
        (
            "rbf with_n_rbf: above max_rbf",
            Box::new(|| model.with_n_rbf(4).map(drop)),
            invalid("n_rbf", "4", "cannot exceed the fitted max_rbf"),
        ),
        (
            // used to panic (index out of bounds) before issue 14
            "rbf terms: DOF out of range",
            Box::new(|| model.terms(3).map(drop)),
            DecompError::DofOutOfRange { dof: 3, n_dofs: 3 },
        ),
        (
            "rbf rmse_of_dof: DOF out of range",
            Box::new(|| model.rmse_of_dof(usize::MAX, 1).map(drop)),
            DecompError::DofOutOfRange {
                dof: usize::MAX,
                n_dofs: 3,
            },
        ),
        (
            "style features: shapes differ",
            Box::new(|| style_features(walk(4, 3).view(), walk(5, 3).view()).map(drop)),
            DecompError::ShapeMismatch {
                what: "neutral sequence (against the stylistic one)",
                expected: (4, 3),
                got: (5, 3),
            },
        ),
        (
            "rmse table: a group without features",
            Box::new(|| rmse_table_of_features(&no_group, &RbfModel::params(2)).map(drop)),
            DecompError::Empty {
                what: "style group `a`".into(),
            },
        ),
    ];
    for (name, run, want) in &cases {
        let got = run().expect_err(name);
        // NaN != NaN: compare the debug forms, which also show every field
        assert_eq!(format!("{got:?}"), format!("{want:?}"), "{name}");
    }
}

#[test]
fn a_model_file_above_max_rbf_is_refused() {
    let model = RbfModel::params(2).fit(walk(10, 1).view()).unwrap();
    let json = serde_json::to_string(&model).unwrap();
    let damaged = json.replace("\"max_rbf\":2", &format!("\"max_rbf\":{}", MAX_RBF + 1));
    assert_ne!(json, damaged);
    let err = serde_json::from_str::<RbfModel>(&damaged)
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with("invalid RBF model: 10 frames, 1 DOFs, n_rbf 2 of max 65537"),
        "{err}"
    );
}

/// What PCA's overflow error says overflows.
const SQUARES: &str =
    "the sum of squared deviations from the mean (n - 1 times the total variance)";

/// Issue 14: PCA of data near 1e300 failed with "faer svd failed: NoConvergence", and near 1e154 returned
/// infinite variances and NaN ratios. The squared deviations are refused by name, with the largest deviation.
#[test]
fn pca_of_values_whose_squares_overflow_is_refused_by_name() {
    let overflow = |largest| DecompError::Overflow {
        what: "PCA data",
        quantity: SQUARES,
        largest,
    };
    // Column 0 has mean 0 exactly, so its deviations are ±1e300.
    let x = ndarray::array![[1e300, 0.0], [-1e300, 0.0], [0.0, 1.0]];
    let got = Pca::params(1).fit(x.view()).unwrap_err();
    assert_eq!(got, overflow(1e300));
    assert!(
        got.to_string()
            .contains("overflows f64 (largest deviation 1e300)"),
        "{got}"
    );
    // A walk scaled to 1e300 and to 1e154 (squares ~1e308 summed over 60 values): the largest deviation, as a
    // plain two-pass reference computes it.
    for scale in [1e300, 1e154] {
        let x = walk(20, 3).mapv(|v| v * scale);
        let mut largest = 0.0f64;
        for col in x.columns() {
            let mean = col.sum() / 20.0;
            largest = col.iter().fold(largest, |l, v| l.max((v - mean).abs()));
        }
        assert_eq!(
            Pca::params(2).fit(x.view()),
            Err(overflow(largest)),
            "scale {scale}"
        );
    }
}

/// Just below the overflow the SVD converges, and PCA is scale-equivariant: the same components, the variances
/// scaled by the square (the refusal is not a threshold that turns away representable data).
#[test]
fn pca_just_below_the_overflow_scales_exactly() {
    // Columns scaled apart, so that the variances are well separated and the components well conditioned.
    let x = walk(20, 3) * &ndarray::array![1.0, 3.0, 9.0];
    let plain = Pca::params(2).fit(x.view()).unwrap();
    let big = Pca::params(2).fit(x.mapv(|v| v * 1e152).view()).unwrap();
    for (a, b) in big
        .explained_variance()
        .iter()
        .zip(plain.explained_variance())
    {
        assert!((a / 1e304 - b).abs() <= 1e-12 * b, "{a} vs {b}");
    }
    for (a, b) in big.components().iter().zip(plain.components()) {
        assert!((a - b).abs() <= 1e-12, "{a} vs {b}");
    }
}

/// Values near f64::MAX whose column sums overflow: the mean is taken from scaled values, so a constant column is
/// seen as constant (zero variance), not as NaN deviations from an infinite mean.
#[test]
fn pca_mean_of_values_near_f64_max_does_not_overflow() {
    let x = Array2::from_elem((20, 2), 1.7e308);
    assert_eq!(
        Pca::params(1).fit(x.view()),
        Err(DecompError::ZeroVariance { what: "PCA data" })
    );
    // Opposite signs near the limit: the mean is finite, the deviations are not representable.
    let x = ndarray::array![[1.7e308, 1.0], [1.7e308, 2.0], [-1.7e308, 3.0]];
    // (the deviation of the third row, -2.27e308, is itself infinite).
    assert_eq!(
        Pca::params(1).fit(x.view()).unwrap_err(),
        DecompError::Overflow {
            what: "PCA data",
            quantity: SQUARES,
            largest: f64::INFINITY,
        }
    );
}
