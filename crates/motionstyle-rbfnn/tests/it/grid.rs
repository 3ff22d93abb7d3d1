//! `TranslationEnsembleParams::fit_grid`: every grid ensemble equals the separate `fit` with that spread, λ and cap.
//!
//! Tolerance: none. A grid point's sweep performs, up to its cap, exactly the floating-point operations of a
//! separate fit in the same order (same design, same starting products, same Gram-Schmidt steps; the weights
//! from the same prefix of the factor or the same SVD on the same columns), so the networks must be equal to
//! the bit: centres, weights, bias, every reported MSE and ratio, the stop reason; and so their predictions.

use std::cell::Cell;

use motionstyle_rbfnn::{
    ClassificationEnsemble, OlsRule, RbfError, RbfNetwork, StopReason, StyleSequences,
    TranslationEnsemble, TranslationEnsembleParams,
};
use ndarray::Array2;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

/// Translation parameters with every setting given.
fn params(
    spread: f64,
    rule: OlsRule,
    lambda: f64,
    cap: usize,
    bias: bool,
) -> TranslationEnsembleParams {
    TranslationEnsemble::params(spread).network(
        RbfNetwork::params(spread)
            .rule(rule)
            .max_neurons(cap)
            .regularization(lambda)
            .bias(bias),
    )
}

/// Everything a network holds, as bits.
fn bits(net: &RbfNetwork) -> Vec<u64> {
    let r = net.report();
    net.centres()
        .iter()
        .chain(net.weights())
        .chain(net.bias())
        .chain(&r.mse_after_each_neuron)
        .chain(&r.error_reduction)
        .chain([&r.initial_mse, &r.regularization, &net.spread()])
        .map(|v| v.to_bits())
        .collect()
}

/// Asserts that `grid` holds, in grid order, exactly the ensembles separate fits give; returns the stop
/// reasons and neuron counts of the networks, for the callers to check what was exercised.
fn assert_grid_is_separate_fits(
    base: &TranslationEnsembleParams,
    neutral: &[Array2<f64>],
    styled: &[Array2<f64>],
    (spreads, lambdas, caps): (&[f64], &[f64], &[usize]),
    separate: impl Fn(f64, f64, usize) -> TranslationEnsembleParams,
) -> Vec<(usize, StopReason, usize)> {
    let grid = base
        .fit_grid(neutral, styled, spreads, lambdas, caps)
        .unwrap();
    assert_eq!(grid.len(), spreads.len() * lambdas.len() * caps.len());
    let probe = neutral[0].mapv(|v| 0.7 * v + 0.1);
    let mut seen = Vec::new();
    let mut k = 0;
    for &spread in spreads {
        for &lambda in lambdas {
            for &cap in caps {
                let want = separate(spread, lambda, cap).fit(neutral, styled).unwrap();
                let got = &grid[k];
                let case = format!("grid point {k}: spread {spread}, lambda {lambda}, cap {cap}");
                assert_eq!(got.frames(), want.frames(), "{case}");
                assert_eq!(got.dofs(), want.dofs(), "{case}");
                for (j, (g, w)) in got
                    .ensemble()
                    .members()
                    .iter()
                    .zip(want.ensemble().members())
                    .enumerate()
                {
                    assert_eq!(g.report().selected, w.report().selected, "{case}, DOF {j}");
                    assert_eq!(
                        g.report().stop_reason,
                        w.report().stop_reason,
                        "{case}, DOF {j}"
                    );
                    assert_eq!(
                        g.report().chen_bias,
                        w.report().chen_bias,
                        "{case}, DOF {j}"
                    );
                    assert_eq!(bits(g), bits(w), "{case}, DOF {j}");
                    seen.push((cap, w.report().stop_reason, w.n_neurons()));
                }
                assert_eq!(got, &want, "{case}");
                let (pg, pw) = (
                    got.predict(probe.view()).unwrap(),
                    want.predict(probe.view()).unwrap(),
                );
                let b = |a: &Array2<f64>| a.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(b(&pg), b(&pw), "{case}: predictions");
                k += 1;
            }
        }
    }
    seen
}

/// A random translation problem: Q pairs of m × J sequences; with `dup`, pair 1 repeats pair 0's neutral
/// sequence (with another stylistic one), so the sweep can run out of new directions.
fn problem() -> impl Strategy<Value = (Vec<Array2<f64>>, Vec<Array2<f64>>)> {
    (2usize..10, 1usize..5, 1usize..3, any::<bool>()).prop_flat_map(|(q, m, dofs, dup)| {
        (
            proptest::collection::vec(-2.0f64..2.0, q * m * dofs),
            proptest::collection::vec(-3.0f64..3.0, q * m * dofs),
        )
            .prop_map(move |(xv, yv)| {
                let seqs = |v: &[f64]| -> Vec<Array2<f64>> {
                    v.chunks_exact(m * dofs)
                        .map(|c| Array2::from_shape_vec((m, dofs), c.to_vec()).unwrap())
                        .collect()
                };
                let mut neutral = seqs(&xv);
                if dup {
                    neutral[1] = neutral[0].clone();
                }
                // Partly a function of the input, partly noise.
                let styled = seqs(&yv)
                    .into_iter()
                    .zip(&neutral)
                    .map(|(noise, n)| n.mapv(|v| (1.5 * v).sin()) + noise * 0.3)
                    .collect();
                (neutral, styled)
            })
    })
}

fn runner(seed: u8, cases: u32) -> TestRunner {
    TestRunner::new_with_rng(
        Config {
            cases,
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &[seed; 32]),
    )
}

#[test]
fn every_grid_ensemble_is_the_separate_fit_on_random_problems() {
    // Goal 0 (the caps decide), a goal that stops early, and Chen's rule (its constant candidate with a bias);
    // λ = 0 and λ > 0 in the same grid; with and without bias; caps unsorted, repeated and beyond Q.
    let (goal_stops, no_direction, capped_prefix, exhausted) =
        (Cell::new(0), Cell::new(0), Cell::new(0), Cell::new(0));
    runner(41, 64)
        .run(
            &(
                problem(),
                (0usize..3, any::<bool>()),
                (proptest::collection::vec(0.3f64..3.0, 1..3), -4.0f64..1.0),
                proptest::collection::vec(1usize..12, 1..4),
            ),
            |((neutral, styled), (rule, bias), (spreads, log_lambda), caps)| {
                // A goal between the sweep's first MSEs: about a tenth of the targets' mean square.
                let energy = styled.iter().flatten().map(|v| v * v).sum::<f64>()
                    / styled.iter().map(|s| s.len()).sum::<usize>() as f64;
                let rule = [
                    OlsRule::Newrb { goal: 0.0 },
                    OlsRule::Newrb { goal: 0.1 * energy },
                    OlsRule::Chen { rho: 0.05 },
                ][rule];
                let lambdas = [0.0, 10f64.powf(log_lambda), 1.0];
                // Its own spread, λ and cap are overridden by the grid's.
                let base = params(99.0, rule, 5.0, 2, bias);
                let seen = assert_grid_is_separate_fits(
                    &base,
                    &neutral,
                    &styled,
                    (&spreads, &lambdas, &caps),
                    |spread, lambda, cap| params(spread, rule, lambda, cap, bias),
                );
                let top = caps.iter().copied().max().unwrap();
                for (cap, reason, n) in seen {
                    match reason {
                        StopReason::Goal if cap < top => goal_stops.set(goal_stops.get() + 1),
                        StopReason::NoNewDirection => no_direction.set(no_direction.get() + 1),
                        StopReason::Exhausted => exhausted.set(exhausted.get() + 1),
                        StopReason::MaxNeurons if cap < top && n == cap => {
                            capped_prefix.set(capped_prefix.get() + 1)
                        }
                        _ => {}
                    }
                }
                Ok(())
            },
        )
        .unwrap();
    // The cases exercised early stops and smaller caps taken as prefixes of a longer sweep.
    assert!(goal_stops.get() > 0, "no goal stop below the largest cap");
    assert!(no_direction.get() > 0, "no sweep ran out of new directions");
    assert!(capped_prefix.get() > 0, "no smaller cap cut a longer sweep");
    assert!(exhausted.get() > 0, "no cap beyond Q used every candidate");
}

/// The pipeline's shape: residual networks (no bias), λ per pair, caps 5, 10, 20, a goal.
fn gait_problem(q: usize, m: usize, dofs: usize) -> (Vec<Array2<f64>>, Vec<Array2<f64>>) {
    let wave = |n: usize, t: usize, j: usize, k: f64| {
        let phase = (n * 7919 + j * 104_729) as f64 * 0.618_033_988_75;
        (std::f64::consts::TAU * (t as f64 / m as f64) * k + phase).sin()
    };
    let neutral: Vec<Array2<f64>> = (0..q)
        .map(|n| {
            Array2::from_shape_fn((m, dofs), |(t, j)| {
                wave(n, t, j, 1.0) + 0.3 * wave(n + 1, t, j, 2.0)
            })
        })
        .collect();
    let styled = neutral
        .iter()
        .enumerate()
        .map(|(n, s)| {
            Array2::from_shape_fn(s.dim(), |(t, j)| {
                0.4 * s[[t, j]] * s[[t, j]] + 0.1 * wave(n + 3, t, j, 3.0)
            })
        })
        .collect();
    (neutral, styled)
}

#[test]
fn pipeline_grid_equals_separate_fits_for_any_thread_count() {
    let (q, m, dofs) = (24, 9, 5);
    let (neutral, styled) = gait_problem(q, m, dofs);
    let spreads = [0.5 * 3.0, 3.0, 2.0 * 3.0];
    let lambdas = [0.01 * q as f64, 0.1 * q as f64, 1.0 * q as f64];
    let caps = [5, 10, 20];
    for goal in [0.0, 2e-3] {
        let rule = OlsRule::Newrb { goal };
        let base = params(1.0, rule, 0.0, 10, false);
        let seen = assert_grid_is_separate_fits(
            &base,
            &neutral,
            &styled,
            (&spreads, &lambdas, &caps),
            |spread, lambda, cap| params(spread, rule, lambda, cap, false),
        );
        if goal > 0.0 {
            assert!(
                seen.iter()
                    .any(|&(cap, r, n)| r == StopReason::Goal && n < cap && cap < 20),
                "the goal should stop some sweeps before a smaller cap"
            );
        }
        let fit_in = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| base.fit_grid(&neutral, &styled, &spreads, &lambdas, &caps))
                .unwrap()
        };
        assert_eq!(fit_in(1), fit_in(3));
    }
}

#[test]
fn newrb_checks_its_goal_from_the_second_neuron_in_a_grid_too() {
    // A goal every fit meets at once: cap 1 stops at its cap, larger caps after the second neuron.
    let (neutral, styled) = gait_problem(8, 4, 2);
    let rule = OlsRule::Newrb { goal: 1e9 };
    let caps = [3, 1, 2];
    let grid = params(1.0, rule, 0.0, 1, true)
        .fit_grid(&neutral, &styled, &[1.5], &[0.0, 0.3], &caps)
        .unwrap();
    for (k, ens) in grid.iter().enumerate() {
        let cap = caps[k % caps.len()];
        for net in ens.ensemble().members() {
            let (n, reason) = (net.n_neurons(), net.report().stop_reason);
            if cap == 1 {
                assert_eq!((n, reason), (1, StopReason::MaxNeurons));
            } else {
                assert_eq!((n, reason), (2, StopReason::Goal));
            }
        }
    }
    assert_grid_is_separate_fits(
        &params(1.0, rule, 0.0, 1, true),
        &neutral,
        &styled,
        (&[1.5], &[0.0, 0.3], &caps),
        |spread, lambda, cap| params(spread, rule, lambda, cap, true),
    );
}

#[test]
fn empty_or_invalid_grids_are_typed_errors() {
    let (neutral, styled) = gait_problem(6, 4, 2);
    let base = TranslationEnsemble::params(1.0);
    let empty = |r: Result<Vec<TranslationEnsemble>, RbfError>| match r {
        Err(RbfError::Empty { what }) => what,
        other => panic!("expected Empty, got {other:?}"),
    };
    assert_eq!(
        empty(base.fit_grid(&neutral, &styled, &[], &[0.1], &[5])),
        "spreads"
    );
    assert_eq!(
        empty(base.fit_grid(&neutral, &styled, &[1.0], &[], &[5])),
        "lambdas"
    );
    assert_eq!(
        empty(base.fit_grid(&neutral, &styled, &[1.0], &[0.1], &[])),
        "caps"
    );
    assert_eq!(
        empty(base.fit_grid(&[], &[], &[1.0], &[0.1], &[5])),
        "neutral sequences"
    );
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            base.fit_grid(&neutral, &styled, &[1.0, bad], &[0.1], &[5]),
            Err(RbfError::InvalidSpread { .. })
        ));
    }
    for bad in [-0.1, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            base.fit_grid(&neutral, &styled, &[1.0], &[0.1, bad], &[5]),
            Err(RbfError::InvalidRegularization { .. })
        ));
    }
    assert!(matches!(
        base.fit_grid(&neutral, &styled, &[1.0], &[0.1], &[5, 0]),
        Err(RbfError::InvalidMaxNeurons { max_neurons: 0 })
    ));
    // The rule's own settings are checked as `fit` checks them.
    assert!(matches!(
        base.goal(-1.0)
            .fit_grid(&neutral, &styled, &[1.0], &[0.1], &[5]),
        Err(RbfError::InvalidGoal { .. })
    ));
    assert!(matches!(
        base.fit_grid(&neutral, &styled[..5], &[1.0], &[0.1], &[5]),
        Err(RbfError::ShapeMismatch { .. })
    ));
    // The base's own spread is not used: an invalid one does not matter.
    let grid = TranslationEnsemble::params(f64::NAN)
        .fit_grid(&neutral, &styled, &[1.0], &[0.1], &[5])
        .unwrap();
    assert_eq!(grid.len(), 1);
}

/// `ClassificationEnsembleParams::fit_lambdas`: each λ's ensemble is the separate `fit` with that λ to the bit,
/// for plain and regularised sweeps sharing their starting states, with and without a neuron cap, with newrb's
/// free bias and Chen's constant candidate; a bad λ is refused naming λ.
#[test]
fn every_lambda_s_classification_ensemble_is_the_separate_fit() {
    let (neutral, styled) = gait_problem(14, 24, 4);
    let styles = [
        StyleSequences::new("a", neutral),
        StyleSequences::new("b", styled),
    ];
    let lambdas = [0.0, 1e-3, 0.1, 0.0];
    let nets = |e: &ClassificationEnsemble| -> Vec<Vec<u64>> {
        (0..2)
            .flat_map(|s| e.style(s).expect("style").members().iter().map(bits))
            .collect()
    };
    let mut selected = Vec::new();
    for (rule, bias) in [
        (OlsRule::Newrb { goal: 0.0 }, true),
        (OlsRule::Chen { rho: 1e-4 }, true),
    ] {
        for cap in [None, Some(3)] {
            let network = |lambda: f64| {
                let n = RbfNetwork::params(2.5)
                    .rule(rule)
                    .regularization(lambda)
                    .bias(bias);
                cap.map_or(n, |c| n.max_neurons(c))
            };
            let base = ClassificationEnsemble::params(2.5).network(network(0.0));
            let all = base
                .check()
                .unwrap()
                .fit_lambdas(&styles, &lambdas)
                .unwrap();
            assert_eq!(all.len(), lambdas.len());
            for (got, &lambda) in all.iter().zip(&lambdas) {
                let want = ClassificationEnsemble::params(2.5)
                    .network(network(lambda))
                    .fit(&styles)
                    .unwrap();
                let case = format!("{rule:?}, cap {cap:?}, lambda {lambda}");
                assert_eq!(nets(got), nets(&want), "{case}");
                assert_eq!(got, &want, "{case}");
                selected.push(got.style(0).unwrap().members()[0].report().selected.len());
            }
        }
    }
    // Caps reached and not: the sweeps were not all alike.
    assert!(
        selected.contains(&3) && selected.iter().any(|&n| n > 3),
        "{selected:?}"
    );
    let bad = ClassificationEnsemble::params(2.5).check().unwrap();
    assert!(matches!(
        bad.fit_lambdas(&styles, &[0.1, f64::NAN]),
        Err(RbfError::InvalidRegularization { .. })
    ));
}
