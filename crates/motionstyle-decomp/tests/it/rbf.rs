//! RBF trajectory models: nestedness, monotone RMSE, a brute-force reference for M = 1, evaluation.

use crate::Rng;
use motionstyle_decomp::rbf::DEFAULT_RELATIVE_WIDTHS;
use motionstyle_decomp::{DecompError, RbfModel, Sharing};
use ndarray::{Array2, s};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

fn bump(t: f64, centre: f64, width: f64) -> f64 {
    (-0.5 * ((t - centre) / width).powi(2)).exp()
}

/// RMSE of each DOF of `model` evaluated directly on the frames.
fn direct_rmse(model: &RbfModel, y: &Array2<f64>) -> Vec<f64> {
    let fit = model.evaluate_frames();
    (0..y.ncols())
        .map(|k| ((&y.column(k) - &fit.column(k)).mapv(|e| e * e).sum() / y.nrows() as f64).sqrt())
        .collect()
}

fn deterministic_runner(cases: u32) -> TestRunner {
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha))
}

#[test]
fn rmse_never_rises_with_m_on_random_trajectories() {
    let strategy = (
        2usize..50,
        1usize..4,
        1usize..10,
        any::<bool>(),
        any::<u64>(),
    );
    deterministic_runner(96)
        .run(&strategy, |(frames, dofs, max_rbf, shared, seed)| {
            let mut rng = Rng::new(seed);
            let y = Array2::from_shape_fn((frames, dofs), |_| 100.0 * rng.uniform());
            let sharing = if shared {
                Sharing::Shared
            } else {
                Sharing::PerDof
            };
            let model = RbfModel::params(max_rbf)
                .sharing(sharing)
                .fit(y.view())
                .unwrap();
            let path = model.rmse_per_dof();
            prop_assert_eq!(path.len(), max_rbf);
            prop_assert!(path[0] <= model.rms_per_dof());
            // exact: no tolerance
            prop_assert!(path.windows(2).all(|w| w[1] <= w[0]), "{:?}", path);
            let rms = model.rms_per_dof();
            for m in 1..=max_rbf {
                let sub = model.with_n_rbf(m).unwrap();
                for (k, d) in direct_rmse(&sub, &y).iter().enumerate() {
                    prop_assert!(
                        model.rmse_of_dof(k, m).unwrap() <= model.rmse_of_dof(k, m - 1).unwrap()
                    );
                    // the reported RMSE (from the QR) is the RMSE of the model that evaluation uses
                    let diff = (d - model.rmse_of_dof(k, m).unwrap()).abs();
                    prop_assert!(
                        diff <= 1e-9 * (rms + 1.0),
                        "dof {} M {}: {} vs {}",
                        k,
                        m,
                        d,
                        model.rmse_of_dof(k, m).unwrap()
                    );
                }
            }
            Ok(())
        })
        .unwrap();
}

#[test]
fn models_are_nested() {
    let mut rng = Rng::new(11);
    let y = Array2::from_shape_fn((45, 3), |(t, k)| {
        10.0 * (t as f64 / (4.0 + k as f64)).sin() + rng.uniform()
    });
    let big = RbfModel::params(8).fit(y.view()).unwrap();
    for m in 1..8 {
        let small = RbfModel::params(m).fit(y.view()).unwrap();
        let sub = big.with_n_rbf(m).unwrap();
        for k in 0..3 {
            let (a, b) = (small.terms(k).unwrap(), sub.terms(k).unwrap());
            assert_eq!(a.len(), m);
            for (x, z) in a.iter().zip(&b) {
                assert_eq!(
                    (x.centre, x.width),
                    (z.centre, z.width),
                    "M = {m}, dof {k}: same functions"
                );
                assert!((x.amplitude - z.amplitude).abs() < 1e-9 * (1.0 + z.amplitude.abs()));
            }
            let prefix = &big.terms(k).unwrap()[..m];
            assert!(
                prefix
                    .iter()
                    .zip(&b)
                    .all(|(p, q)| (p.centre, p.width) == (q.centre, q.width))
            );
        }
        for (a, b) in small.rmse_per_dof().iter().zip(&big.rmse_per_dof()[..m]) {
            assert!((a - b).abs() < 1e-12 * b.max(1.0), "M = {m}: {a} vs {b}");
        }
    }
}

#[test]
fn first_function_is_the_best_single_candidate() {
    // brute force: the best one-term least-squares fit over every (centre, width) candidate
    let frames = 37;
    let mut rng = Rng::new(12);
    let y: Vec<f64> = (0..frames)
        .map(|t| {
            5.0 * bump(t as f64, 11.0, 6.0) - 2.0 * bump(t as f64, 27.0, 2.0) + 0.3 * rng.uniform()
        })
        .collect();
    let mut best = f64::INFINITY;
    for w in DEFAULT_RELATIVE_WIDTHS.map(|f| f * (frames - 1) as f64) {
        for c in 0..frames {
            let phi: Vec<f64> = (0..frames).map(|t| bump(t as f64, c as f64, w)).collect();
            let a = phi.iter().zip(&y).map(|(p, v)| p * v).sum::<f64>()
                / phi.iter().map(|p| p * p).sum::<f64>();
            let rss: f64 = phi.iter().zip(&y).map(|(p, v)| (v - a * p).powi(2)).sum();
            best = best.min((rss / frames as f64).sqrt());
        }
    }
    let y = Array2::from_shape_vec((frames, 1), y).unwrap();
    let model = RbfModel::params(1).fit(y.view()).unwrap();
    assert!(
        (model.rmse_per_dof()[0] - best).abs() < 1e-12 * best,
        "{} vs {best}",
        model.rmse_per_dof()[0]
    );
}

#[test]
fn a_candidate_gaussian_is_recovered_exactly() {
    let frames = 64;
    let width = DEFAULT_RELATIVE_WIDTHS[2] * 63.0;
    let y = Array2::from_shape_fn((frames, 2), |(t, k)| {
        [3.0, -1.5][k] * bump(t as f64, 20.0 + 10.0 * k as f64, width)
    });
    let model = RbfModel::params(5).fit(y.view()).unwrap();
    for k in 0..2 {
        let terms = model.terms(k).unwrap();
        assert_eq!(
            terms.len(),
            1,
            "dof {k} is modelled exactly by one function: {terms:?}"
        );
        assert_eq!(
            (terms[0].centre, terms[0].width),
            (20.0 + 10.0 * k as f64, width)
        );
        assert!((terms[0].amplitude - [3.0, -1.5][k]).abs() < 1e-12);
    }
    assert!(
        model.rmse_per_dof().iter().all(|&r| r < 1e-13),
        "{:?}",
        model.rmse_per_dof()
    );
}

#[test]
fn shared_basis_uses_one_set_of_functions() {
    let mut rng = Rng::new(13);
    let y = Array2::from_shape_fn((30, 4), |_| rng.uniform());
    let shared = RbfModel::params(4)
        .sharing(Sharing::Shared)
        .fit(y.view())
        .unwrap();
    let own = RbfModel::params(4).fit(y.view()).unwrap();
    let first: Vec<_> = shared
        .terms(0)
        .unwrap()
        .iter()
        .map(|t| (t.centre, t.width))
        .collect();
    for k in 1..4 {
        assert_eq!(
            shared
                .terms(k)
                .unwrap()
                .iter()
                .map(|t| (t.centre, t.width))
                .collect::<Vec<_>>(),
            first
        );
    }
    // each DOF choosing for itself can only do better at M = 1 (its best single function)
    for k in 0..4 {
        assert!(
            own.rmse_of_dof(k, 1).unwrap() <= shared.rmse_of_dof(k, 1).unwrap() * (1.0 + 1e-12)
        );
    }
}

#[test]
fn evaluation_resynthesis_and_serde() {
    let y = Array2::from_shape_fn((40, 2), |(t, k)| (t as f64 * 0.2 + k as f64).sin());
    let model = RbfModel::params(3).fit(y.view()).unwrap();
    let at = model.evaluate(&[2.5, 17.25]).unwrap();
    for (k, col) in at.columns().into_iter().enumerate() {
        for (i, &t) in [2.5, 17.25].iter().enumerate() {
            let want: f64 = model
                .terms(k)
                .unwrap()
                .iter()
                .map(|r| r.amplitude * bump(t, r.centre, r.width))
                .sum();
            assert!((col[i] - want).abs() < 1e-14);
        }
    }
    let neutral = Array2::from_shape_fn((40, 2), |(t, k)| t as f64 - k as f64);
    let out = model.resynthesise(neutral.view()).unwrap();
    assert_eq!(out, &neutral + &model.evaluate_frames());
    let long = Array2::<f64>::zeros((79, 2));
    let stretched = model.resynthesise(long.view()).unwrap();
    assert_eq!(
        stretched.slice(s![..;2, ..]),
        model.evaluate_frames(),
        "every other frame of the stretch is a fitted frame"
    );
    let back: RbfModel = serde_json::from_str(&serde_json::to_string(&model).unwrap()).unwrap();
    assert_eq!(back, model);
    assert_eq!(back.evaluate_frames(), model.evaluate_frames());
    let mut json = serde_json::to_value(&model).unwrap();
    json["dofs"][1]["rmse"].as_array_mut().unwrap().pop();
    let err = serde_json::from_value::<RbfModel>(json)
        .unwrap_err()
        .to_string();
    assert!(err.contains("DOF 1"), "{err}");
}

#[test]
fn bad_inputs_are_typed_errors() {
    let one = Array2::<f64>::zeros((1, 3));
    assert!(matches!(
        RbfModel::params(2).fit(one.view()),
        Err(DecompError::TooFewRows { got: 1, .. })
    ));
    let mut nan = Array2::<f64>::zeros((5, 2));
    nan[(3, 1)] = f64::NAN;
    assert!(matches!(
        RbfModel::params(2).fit(nan.view()),
        Err(DecompError::NonFinite { row: 3, col: 1, .. })
    ));
    let ok = Array2::<f64>::ones((5, 2));
    assert!(matches!(
        RbfModel::params(0).fit(ok.view()),
        Err(DecompError::InvalidParameter {
            name: "max_rbf",
            ..
        })
    ));
    let bad_w = RbfModel::params(2).relative_widths(vec![0.1, -1.0]);
    assert!(matches!(
        bad_w.fit(ok.view()),
        Err(DecompError::InvalidParameter {
            name: "relative_widths",
            ..
        })
    ));
    let model = RbfModel::params(2)
        .widths_in_frames(vec![1.0, 3.0])
        .fit(ok.view())
        .unwrap();
    assert!(matches!(
        model.with_n_rbf(3),
        Err(DecompError::InvalidParameter { name: "n_rbf", ref value, .. }) if value == "3"
    ));
    assert!(matches!(
        model.resynthesise(Array2::<f64>::zeros((5, 3)).view()),
        Err(DecompError::ShapeMismatch { .. })
    ));
    assert!(matches!(
        model.evaluate(&[f64::NAN]),
        Err(DecompError::NonFinite { row: 0, .. })
    ));
    let zero = Array2::<f64>::zeros((6, 1));
    let z = RbfModel::params(3).fit(zero.view()).unwrap();
    assert!(z.terms(0).unwrap().is_empty() && z.rmse_per_dof() == vec![0.0; 3]);
}
