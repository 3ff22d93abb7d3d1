//! Regularised OLS (Chen, Chng & Alkadhimi 1996; issue 13 item 2): λ = 0 is plain OLS to the bit; against a
//! naive classical Gram-Schmidt reference; shrinkage as λ grows; typed errors; networks without a bias or
//! without neurons; translation ensembles built from per-DOF networks.

use motionstyle_rbfnn::{
    ClassificationEnsemble, OlsOptions, OlsRule, RbfError, RbfNetwork, StopReason,
    TranslationEnsemble, forward_ols, gaussian_design, width_from_spread,
};
use ndarray::{Array1, Array2, Axis, concatenate};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

use crate::prediction::assert_matches_reference;

/// Deterministic values in (−1, 1).
fn wave(i: usize, k: f64) -> f64 {
    (i as f64 * k).sin() * (i as f64 * 0.37 * k).cos()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// What the naive reference computes.
struct Naive {
    selected: Vec<usize>,
    error_reduction: Vec<f64>,
    mse: Vec<f64>,
    initial_mse: f64,
    stop: StopReason,
    /// One row per selected term, one column per output.
    weights: Array2<f64>,
    bias: Vec<f64>,
    /// κ₁(A) times the largest ‖p_k‖/‖w_k‖ of the terms: how much rounding in the sweep can grow in θ.
    cond: f64,
}

/// Regularised forward OLS written as plainly as possible: at every step each remaining candidate is
/// orthogonalised afresh against every chosen direction by classical Gram-Schmidt (coefficients taken on
/// the original column), its regularised score computed from scratch, the best taken (the first on ties);
/// the residual is recomputed from all terms; θ = A⁻¹·g from the explicit factor A. With `free_bias` the
/// constant is the first, unregularised direction.
fn naive(
    p: &Array2<f64>,
    d: &Array2<f64>,
    lambda: f64,
    free_bias: bool,
    rule: OlsRule,
    cap: usize,
) -> Naive {
    let (q, c) = p.dim();
    let s = d.ncols();
    let tol2 = motionstyle_rbfnn::DEFAULT_MIN_DIRECTION.powi(2);
    let targets: Vec<Vec<f64>> = (0..s).map(|o| d.column(o).to_vec()).collect();
    let dd: Vec<f64> = targets.iter().map(|t| dot(t, t)).collect();
    let energy: f64 = dd.iter().sum();
    // The chosen directions, their original columns and their weights g (one per output).
    let mut basis: Vec<Vec<f64>> = Vec::new();
    let mut columns: Vec<Vec<f64>> = Vec::new();
    let mut g: Vec<Vec<f64>> = Vec::new();
    let mut err_sum = 0.0;
    if free_bias {
        let ones = vec![1.0; q];
        let w1: Vec<f64> = targets.iter().map(|t| dot(&ones, t)).collect();
        err_sum = w1.iter().map(|v| v * v).sum::<f64>() / q as f64 / energy;
        g.push(w1.iter().map(|v| v / q as f64).collect());
        basis.push(ones.clone());
        columns.push(ones);
    }
    let residual_mse = |basis: &[Vec<f64>], g: &[Vec<f64>]| -> f64 {
        let mut sse = 0.0;
        for (o, t) in targets.iter().enumerate() {
            for i in 0..q {
                let fit: f64 = basis.iter().zip(g).map(|(w, gk)| gk[o] * w[i]).sum();
                sse += (t[i] - fit).powi(2);
            }
        }
        sse / (q * s) as f64
    };
    let initial_mse = residual_mse(&basis, &g);
    let mut remaining: Vec<usize> = (0..c).collect();
    let (mut selected, mut error_reduction, mut mse) = (vec![], vec![], vec![]);
    let mut stop = if cap >= c {
        StopReason::Exhausted
    } else {
        StopReason::MaxNeurons
    };
    while selected.len() < cap.min(c) {
        let mut best: Option<(usize, f64, Vec<f64>)> = None;
        for (pos, &j) in remaining.iter().enumerate() {
            let pj = p.column(j).to_vec();
            let mut w = pj.clone();
            for b in &basis {
                let a = dot(b, &pj) / dot(b, b);
                for (wi, bi) in w.iter_mut().zip(b) {
                    *wi -= a * bi;
                }
            }
            let ww = dot(&w, &w);
            if ww <= tol2 * dot(&pj, &pj) || ww == 0.0 {
                continue;
            }
            let wd: Vec<f64> = targets.iter().map(|t| dot(&w, t)).collect();
            let score = match rule {
                OlsRule::Chen { .. } => {
                    wd.iter().map(|v| v * v).sum::<f64>() / ((ww + lambda) * energy)
                }
                OlsRule::Newrb { .. } => wd
                    .iter()
                    .zip(&dd)
                    .map(|(v, dds)| (v * v / (dds * (ww + lambda))).powi(2))
                    .sum(),
            };
            if best.as_ref().is_none_or(|b| score > b.1) {
                best = Some((pos, score, w));
            }
        }
        let Some((pos, _, w)) = best else {
            stop = StopReason::NoNewDirection;
            break;
        };
        let j = remaining.remove(pos);
        let ww = dot(&w, &w);
        let wd: Vec<f64> = targets.iter().map(|t| dot(&w, t)).collect();
        let err = wd.iter().map(|v| v * v).sum::<f64>() / ((ww + lambda) * energy);
        g.push(wd.iter().map(|v| v / (ww + lambda)).collect());
        basis.push(w);
        columns.push(p.column(j).to_vec());
        selected.push(j);
        error_reduction.push(err);
        mse.push(residual_mse(&basis, &g));
        err_sum += err;
        let met = match rule {
            OlsRule::Newrb { goal } => selected.len() >= 2 && mse[mse.len() - 1] < goal,
            OlsRule::Chen { rho } => 1.0 - err_sum < rho,
        };
        if met {
            stop = StopReason::Goal;
            break;
        }
    }
    // A[i][k] = w_i·p_k / w_i·w_i above the unit diagonal; θ = A⁻¹·g and A⁻¹ by back-substitution.
    let n = basis.len();
    let a = Array2::from_shape_fn((n, n), |(i, k)| match i.cmp(&k) {
        std::cmp::Ordering::Less => dot(&basis[i], &columns[k]) / dot(&basis[i], &basis[i]),
        std::cmp::Ordering::Equal => 1.0,
        std::cmp::Ordering::Greater => 0.0,
    });
    let solve = |rhs: &Array2<f64>| {
        let mut x = rhs.clone();
        for i in (0..n).rev() {
            for k in i + 1..n {
                let row = x.row(k).to_owned();
                x.row_mut(i).scaled_add(-a[[i, k]], &row);
            }
        }
        x
    };
    let g_mat = Array2::from_shape_fn((n, s), |(i, o)| g[i][o]);
    let theta = solve(&g_mat);
    let a_inv = solve(&Array2::eye(n));
    let norm1 = |m: &Array2<f64>| {
        m.columns()
            .into_iter()
            .map(|c| c.iter().map(|v| v.abs()).sum::<f64>())
            .fold(0.0, f64::max)
    };
    let growth = basis
        .iter()
        .zip(&columns)
        .map(|(w, p)| (dot(p, p) / dot(w, w)).sqrt())
        .fold(1.0, f64::max);
    let first = usize::from(free_bias);
    Naive {
        selected,
        error_reduction,
        mse,
        initial_mse,
        stop,
        weights: theta.slice(ndarray::s![first.., ..]).to_owned(),
        bias: if free_bias {
            theta.row(0).to_vec()
        } else {
            vec![0.0; s]
        },
        cond: norm1(&a) * norm1(&a_inv) * growth,
    }
}

/// A small problem: Q jittered 1-D or 2-D inputs, S smooth outputs with an offset, the Gaussian design for
/// `spread` (Q × Q: column j is candidate j).
fn small_problem(q: usize, r: usize, s: usize, spread: f64, seed: usize) -> [Array2<f64>; 3] {
    let x = Array2::from_shape_fn((q, r), |(i, k)| {
        2.0 * i as f64 / q as f64 + 0.3 * wave(seed * 31 + i * r + k + 1, 0.9) - 1.0
            + k as f64 * 0.1
    });
    let y = Array2::from_shape_fn((q, s), |(i, o)| {
        1.5 + o as f64 + (3.0 * x[[i, 0]] + o as f64).sin() + 0.2 * wave(seed + i * 7 + o, 1.3)
    });
    let design = gaussian_design(x.view(), width_from_spread(spread).unwrap()).unwrap();
    [x, y, design]
}

/// Asserts `got` is within `tol · scale` of `want`, entry by entry.
fn assert_close(what: &str, got: &[f64], want: &[f64], tol: f64, scale: f64) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= tol * scale,
            "{what}[{k}]: {g} vs {w} (off by {:e}, allowed {:e})",
            (g - w).abs(),
            tol * scale
        );
    }
}

fn max_abs<'a>(v: impl IntoIterator<Item = &'a f64>) -> f64 {
    v.into_iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// The sweep and the reference on the same candidates: the same terms in the same order, and the same
/// ratios, MSEs and weights within ε·(Q + C)·cond (a small multiple of it).
fn check_against_naive(
    p: &Array2<f64>,
    d: &Array2<f64>,
    lambda: f64,
    free_bias: bool,
    rule: OlsRule,
    cap: usize,
) {
    let opts = OlsOptions {
        max_terms: Some(cap),
        free_bias,
        regularization: lambda,
        ..OlsOptions::new(rule)
    };
    let got = forward_ols(p.view(), d.view(), &opts).unwrap();
    let want = naive(p, d, lambda, free_bias, rule, cap);
    let case = format!("λ {lambda}, bias {free_bias}, {rule:?}");
    assert_eq!(got.selected, want.selected, "{case}: order");
    assert_eq!(got.stop_reason, want.stop, "{case}: stop");
    let tol = 16.0 * f64::EPSILON * (p.nrows() + p.ncols()) as f64 * want.cond;
    assert!(
        tol < 1e-8,
        "{case}: the problem is too ill-conditioned ({tol:e})"
    );
    assert_close(
        &format!("{case}: err"),
        &got.error_reduction,
        &want.error_reduction,
        tol,
        1.0,
    );
    assert_close(
        &format!("{case}: mse"),
        &got.mse_after_each,
        &want.mse,
        tol,
        want.initial_mse,
    );
    assert_close(
        &format!("{case}: initial mse"),
        &[got.initial_mse],
        &[want.initial_mse],
        tol,
        want.initial_mse,
    );
    let scale = max_abs(want.weights.iter().chain(&want.bias)).max(max_abs(d.iter()));
    assert_close(
        &format!("{case}: weights"),
        got.weights.as_slice().unwrap(),
        want.weights.as_standard_layout().as_slice().unwrap(),
        tol,
        scale,
    );
    assert_close(
        &format!("{case}: bias"),
        got.bias.as_slice().unwrap(),
        &want.bias,
        tol,
        scale,
    );
}

const LAMBDAS: [f64; 5] = [1e-6, 1e-3, 0.1, 1.0, 10.0];

#[test]
fn sweep_matches_naive_gram_schmidt_for_positive_lambda() {
    for (seed, (q, r, s, spread)) in [(12, 1, 1, 0.25), (10, 2, 2, 0.5), (14, 1, 2, 0.2)]
        .into_iter()
        .enumerate()
    {
        let [_, y, design] = small_problem(q, r, s, spread, seed);
        for lambda in LAMBDAS {
            for free_bias in [true, false] {
                for rule in [OlsRule::Chen { rho: 1e-3 }, OlsRule::Newrb { goal: 1e-3 }] {
                    check_against_naive(&design, &y, lambda, free_bias, rule, 7);
                }
            }
        }
        // A free bias and Chen's constant candidate offered together, every candidate allowed.
        let with_constant =
            concatenate(Axis(1), &[design.view(), Array2::ones((q, 1)).view()]).unwrap();
        check_against_naive(
            &with_constant,
            &y,
            0.05,
            false,
            OlsRule::Chen { rho: 0.0 },
            8,
        );
    }
}

#[test]
fn network_matches_naive_gram_schmidt_with_and_without_bias() {
    let (q, spread) = (13, 0.3);
    let [x, y, design] = small_problem(q, 1, 2, spread, 5);
    for lambda in [1e-4, 0.3, 3.0] {
        for bias in [true, false] {
            for rule in [OlsRule::Chen { rho: 1e-2 }, OlsRule::Newrb { goal: 1e-3 }] {
                let net = RbfNetwork::params(spread)
                    .rule(rule)
                    .max_neurons(6)
                    .regularization(lambda)
                    .bias(bias)
                    .fit(x.view(), y.view())
                    .unwrap();
                let case = format!("λ {lambda}, bias {bias}, {rule:?}");
                let chen_constant = bias && matches!(rule, OlsRule::Chen { .. });
                let cand = if chen_constant {
                    concatenate(Axis(1), &[design.view(), Array2::ones((q, 1)).view()]).unwrap()
                } else {
                    design.clone()
                };
                let free_bias = bias && !chen_constant;
                let want = naive(&cand, &y, lambda, free_bias, rule, 6);
                let tol = 16.0 * f64::EPSILON * (2 * q) as f64 * want.cond;
                // Split Chen's constant term off the reference's terms, as the network does.
                let mut neurons = vec![];
                let mut rows = vec![];
                let mut bias_want = want.bias.clone();
                for (k, &j) in want.selected.iter().enumerate() {
                    if j == q {
                        bias_want = want.weights.row(k).to_vec();
                        assert_eq!(
                            net.report().chen_bias.map(|b| b.after_neurons),
                            Some(neurons.len()),
                            "{case}"
                        );
                    } else {
                        neurons.push(j);
                        rows.push(k);
                    }
                }
                assert_eq!(net.report().selected, neurons, "{case}: order");
                assert_eq!(net.report().regularization, lambda);
                let scale = max_abs(want.weights.iter().chain(&want.bias));
                let w_want = want.weights.select(Axis(0), &rows);
                assert_close(
                    &format!("{case}: weights"),
                    &net.weights().iter().copied().collect::<Vec<_>>(),
                    &w_want.iter().copied().collect::<Vec<_>>(),
                    tol,
                    scale,
                );
                assert_close(
                    &format!("{case}: bias"),
                    &net.bias().to_vec(),
                    &bias_want,
                    tol,
                    scale,
                );
                if !bias {
                    assert!(net.bias().iter().all(|&b| b == 0.0), "{case}");
                }
            }
        }
    }
}

fn runner(seed: u8) -> TestRunner {
    TestRunner::new_with_rng(
        Config {
            cases: 48,
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &[seed; 32]),
    )
}

fn random_problem() -> impl Strategy<Value = (Array2<f64>, Array2<f64>, f64)> {
    (3usize..25, 1usize..4, 1usize..3, 0.2f64..3.0).prop_flat_map(|(q, r, s, spread)| {
        (
            proptest::collection::vec(-2.0f64..2.0, q * r),
            proptest::collection::vec(-5.0f64..5.0, q * s),
            Just((q, r, s, spread)),
        )
            .prop_map(|(xv, yv, (q, r, s, spread))| {
                (
                    Array2::from_shape_vec((q, r), xv).unwrap(),
                    Array2::from_shape_vec((q, s), yv).unwrap(),
                    spread,
                )
            })
    })
}

#[test]
fn lambda_zero_is_plain_ols_to_the_bit() {
    runner(13)
        .run(&(random_problem(), 0usize..4), |((x, y, spread), which)| {
            let rule = [
                OlsRule::Newrb { goal: 1e-3 },
                OlsRule::Newrb { goal: 0.0 },
                OlsRule::Chen { rho: 1e-3 },
                OlsRule::Chen { rho: 0.0 },
            ][which];
            let plain = RbfNetwork::params(spread)
                .rule(rule)
                .fit(x.view(), y.view())
                .unwrap();
            for zero in [0.0, -0.0] {
                let reg = RbfNetwork::params(spread)
                    .rule(rule)
                    .regularization(zero)
                    .fit(x.view(), y.view())
                    .unwrap();
                prop_assert_eq!(&reg, &plain);
                prop_assert_eq!(
                    serde_json::to_string(&reg).unwrap(),
                    serde_json::to_string(&plain).unwrap()
                );
            }
            // The same through `forward_ols`, with a free bias.
            let design = gaussian_design(x.view(), width_from_spread(spread).unwrap()).unwrap();
            let opts = OlsOptions {
                free_bias: true,
                ..OlsOptions::new(rule)
            };
            let a = forward_ols(design.view(), y.view(), &opts).unwrap();
            let b = forward_ols(
                design.view(),
                y.view(),
                &OlsOptions {
                    regularization: 0.0,
                    ..opts
                },
            )
            .unwrap();
            prop_assert_eq!(a, b);
            // Without a bias the regularised sweep itself, at a λ too small to change any w·w + λ, selects
            // and tracks exactly what plain OLS does: the same terms, ratios and MSEs to the bit.
            let unbiased = |lambda: f64| {
                RbfNetwork::params(spread)
                    .rule(rule)
                    .bias(false)
                    .regularization(lambda)
                    .fit(x.view(), y.view())
                    .unwrap()
            };
            let (p0, tiny) = (unbiased(0.0), unbiased(1e-300));
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            prop_assert_eq!(&p0.report().selected, &tiny.report().selected);
            prop_assert_eq!(
                bits(&p0.report().mse_after_each_neuron),
                bits(&tiny.report().mse_after_each_neuron)
            );
            prop_assert_eq!(
                bits(&p0.report().error_reduction),
                bits(&tiny.report().error_reduction)
            );
            prop_assert!(p0.bias().iter().chain(tiny.bias()).all(|&b| b == 0.0));
            Ok(())
        })
        .unwrap();
}

/// The 2-D problem of the network tests: Q points on a jittered curve, two smooth outputs with offsets.
fn shrink_problem() -> (Array2<f64>, Array2<f64>) {
    let q = 30;
    let x = Array2::from_shape_fn((q, 2), |(i, j)| {
        let t = i as f64;
        if j == 0 {
            (t * 0.37).sin() * 2.0
        } else {
            (t * 0.91).cos() * 1.5 + 0.01 * t
        }
    });
    let y = Array2::from_shape_fn((q, 2), |(i, j)| {
        let (a, b) = (x[[i, 0]], x[[i, 1]]);
        if j == 0 {
            (a * b).sin() + 2.3
        } else {
            a * a - b - 1.0
        }
    });
    (x, y)
}

#[test]
fn larger_lambda_shrinks_weights_and_fit_and_huge_lambda_leaves_the_bias() {
    let (x, y) = shrink_problem();
    let (q, cap) = (x.nrows(), 8);
    let mean = y.mean_axis(Axis(0)).unwrap();
    let energy = y.iter().map(|v| v * v).sum::<f64>().sqrt();
    let probe = Array2::from_shape_fn((9, 2), |(i, j)| wave(100 + 2 * i + j, 0.8) * 2.0);
    for bias in [true, false] {
        let lambdas: &[f64] = if bias {
            // λ = 0 is newrb, whose selection leaves the bias out: another problem, not the limit.
            &[1e-8, 1e-6, 1e-4, 1e-2, 1.0, 1e2, 1e4, 1e6]
        } else {
            &[0.0, 1e-8, 1e-6, 1e-4, 1e-2, 1.0, 1e2, 1e4, 1e6]
        };
        let mut last: Option<(f64, f64)> = None;
        for &lambda in lambdas {
            let net = RbfNetwork::params(0.8)
                .max_neurons(cap)
                .regularization(lambda)
                .bias(bias)
                .fit(x.view(), y.view())
                .unwrap();
            assert_eq!(net.n_neurons(), cap);
            let theta = net.weights().iter().map(|v| v * v).sum::<f64>().sqrt();
            // The fit's output about what it tends to: the targets' mean with a bias, 0 without.
            let centre = if bias { mean.clone() } else { Array1::zeros(2) };
            let fit = net.predict(x.view()).unwrap() - &centre;
            let out = fit.iter().map(|v| v * v).sum::<f64>().sqrt();
            if let Some((theta0, out0)) = last {
                let slack = 1.0 + 64.0 * f64::EPSILON * q as f64;
                assert!(
                    theta <= theta0 * slack,
                    "bias {bias}, λ {lambda}: ‖θ‖ {theta} after {theta0}"
                );
                assert!(
                    out <= out0 * slack,
                    "bias {bias}, λ {lambda}: fit {out} after {out0}"
                );
            }
            last = Some((theta, out));
        }
        // λ = 10¹²: every weight is below ‖d‖·Q/λ, up to the growth of A⁻¹, and the output is the bias.
        let huge = 1e12;
        let net = RbfNetwork::params(0.8)
            .max_neurons(cap)
            .regularization(huge)
            .bias(bias)
            .fit(x.view(), y.view())
            .unwrap();
        let bound = 1e3 * energy * q as f64 / huge;
        assert!(max_abs(net.weights().iter()) <= bound, "bias {bias}");
        let want = if bias { mean.clone() } else { Array1::zeros(2) };
        for row in net
            .predict(probe.view())
            .unwrap()
            .rows()
            .into_iter()
            .chain(net.predict(x.view()).unwrap().rows())
        {
            for (g, w) in row.iter().zip(&want) {
                assert!(
                    (g - w).abs() <= cap as f64 * bound,
                    "bias {bias}: {g} vs {w}"
                );
            }
        }
    }
}

#[test]
fn negative_or_non_finite_lambda_is_a_typed_error() {
    let (x, y) = shrink_problem();
    for bad in [-1e-12, -1.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let same = |lambda: f64| lambda.to_bits() == bad.to_bits();
        let e = RbfNetwork::params(0.8)
            .regularization(bad)
            .fit(x.view(), y.view())
            .unwrap_err();
        assert!(
            matches!(e, RbfError::InvalidRegularization { lambda } if same(lambda)),
            "{e}"
        );
        assert!(matches!(
            RbfNetwork::params(0.8).regularization(bad).check(),
            Err(RbfError::InvalidRegularization { lambda }) if same(lambda)
        ));
        assert!(matches!(
            TranslationEnsemble::params(0.8).regularization(bad).check(),
            Err(RbfError::InvalidRegularization { lambda }) if same(lambda)
        ));
        assert!(matches!(
            ClassificationEnsemble::params(0.8).regularization(bad).check(),
            Err(RbfError::InvalidRegularization { lambda }) if same(lambda)
        ));
        let opts = OlsOptions {
            regularization: bad,
            ..OlsOptions::new(OlsRule::Chen { rho: 0.01 })
        };
        assert!(matches!(
            forward_ols(x.view(), y.view(), &opts),
            Err(RbfError::InvalidRegularization { lambda }) if same(lambda)
        ));
    }
    assert!(
        RbfNetwork::params(0.8)
            .regularization(f64::MAX)
            .check()
            .is_ok()
    );
}

#[test]
fn identical_inputs_with_a_regularised_bias_give_a_network_without_neurons() {
    // Every candidate equals the constant: once the bias is taken none brings a new direction.
    let x = Array2::from_elem((6, 3), 0.25);
    let y = Array2::from_shape_fn((6, 2), |(i, o)| i as f64 + 10.0 * o as f64);
    let net = RbfNetwork::params(1.0)
        .regularization(0.5)
        .goal(1e-3)
        .fit(x.view(), y.view())
        .unwrap();
    assert_eq!(net.n_neurons(), 0);
    assert_eq!(net.report().stop_reason, StopReason::NoNewDirection);
    assert_eq!(net.bias().to_vec(), vec![2.5, 12.5]);
    let probe = Array2::from_shape_fn((4, 3), |(i, j)| (i * 3 + j) as f64);
    let out = net.predict(probe.view()).unwrap();
    for row in out.rows() {
        assert_eq!(row.to_vec(), vec![2.5, 12.5]);
    }
    assert_eq!(net.max_activation(probe.row(1)).unwrap(), 0.0);
    let back: RbfNetwork = serde_json::from_str(&serde_json::to_string(&net).unwrap()).unwrap();
    assert_eq!(back, net);
}

#[test]
fn constant_network_predicts_its_bias_and_rejects_bad_values() {
    let net = RbfNetwork::constant(4, Array1::from(vec![0.0, -1.5]), 0.7).unwrap();
    assert_eq!(
        (net.n_neurons(), net.n_inputs(), net.n_outputs()),
        (0, 4, 2)
    );
    assert_eq!(net.report().stop_reason, StopReason::Constant);
    let x = Array2::from_shape_fn((3, 4), |(i, j)| wave(i * 4 + j, 1.1) * 1e3);
    for row in net.predict(x.view()).unwrap().rows() {
        assert_eq!(row.to_vec(), vec![0.0, -1.5]);
    }
    assert_eq!(net.max_activation(x.row(0)).unwrap(), 0.0);
    assert!(matches!(
        net.max_activation(ndarray::array![1.0].view()),
        Err(RbfError::ShapeMismatch { .. })
    ));
    assert!(matches!(
        RbfNetwork::constant(4, Array1::from(vec![1.0]), 0.0),
        Err(RbfError::InvalidSpread { .. })
    ));
    assert!(matches!(
        RbfNetwork::constant(4, Array1::zeros(0), 1.0),
        Err(RbfError::Empty { .. })
    ));
    assert!(matches!(
        RbfNetwork::constant(4, Array1::from(vec![f64::NAN]), 1.0),
        Err(RbfError::NonFinite { .. })
    ));
}

#[test]
fn serialised_networks_with_and_without_lambda() {
    let (x, y) = shrink_problem();
    // Trained without regularisation, the file is as before: no new key.
    let plain = RbfNetwork::params(0.8)
        .max_neurons(4)
        .fit(x.view(), y.view())
        .unwrap();
    let v = serde_json::to_value(&plain).unwrap();
    assert!(v["report"].get("regularization").is_none(), "{v}");
    // With it, λ is recorded and read back.
    let reg = RbfNetwork::params(0.8)
        .max_neurons(4)
        .regularization(0.25)
        .fit(x.view(), y.view())
        .unwrap();
    let json = serde_json::to_string(&reg).unwrap();
    let back: RbfNetwork = serde_json::from_str(&json).unwrap();
    assert_eq!(back, reg);
    assert_eq!(back.report().regularization, 0.25);
    assert_eq!(serde_json::to_string(&back).unwrap(), json);
}

/// Frames, DOFs and the per-DOF training pairs of a small translation problem.
fn dof_problem(m: usize, dofs: usize) -> (Vec<Array2<f64>>, Vec<Array2<f64>>) {
    let seq = |n: usize, gain: f64| {
        Array2::from_shape_fn((m, dofs), |(t, j)| {
            gain * wave(n * 1000 + t * dofs + j, 0.13 + 0.01 * j as f64)
        })
    };
    let neutral: Vec<Array2<f64>> = (0..10).map(|n| seq(n, 1.0)).collect();
    let styled = neutral
        .iter()
        .map(|s| s.mapv(|v| 0.2 * v + 0.3 * v * v))
        .collect();
    (neutral, styled)
}

#[test]
fn translation_from_per_dof_networks_predicts_what_each_network_predicts() {
    let (m, dofs) = (17, 7);
    let (neutral, styled) = dof_problem(m, dofs);
    let column = |seqs: &[Array2<f64>], j: usize| {
        Array2::from_shape_fn((seqs.len(), m), |(q, t)| seqs[q][[t, j]])
    };
    // Each DOF its own parameters: spreads, caps, λ, bias on or off; two members without neurons, one built
    // and one trained (identical inputs: nothing but the bias helps).
    let nets: Vec<RbfNetwork> = (0..dofs)
        .map(|j| {
            let (xj, yj) = (column(&neutral, j), column(&styled, j));
            match j {
                2 => RbfNetwork::constant(m, Array1::zeros(m), 1.0).unwrap(),
                5 => {
                    let same = Array2::from_shape_fn(xj.dim(), |(_, t)| xj[[0, t]]);
                    RbfNetwork::params(1.0)
                        .regularization(1.0)
                        .fit(same.view(), yj.view())
                        .unwrap()
                }
                _ => RbfNetwork::params(1.0 + 0.3 * j as f64)
                    .max_neurons(1 + 2 * j)
                    .regularization([0.0, 1e-3, 0.0, 0.1, 1.0, 0.0, 10.0][j])
                    .bias(j % 2 == 0)
                    .fit(xj.view(), yj.view())
                    .unwrap(),
            }
        })
        .collect();
    assert_eq!(nets[5].n_neurons(), 0);
    let counts: Vec<usize> = nets.iter().map(RbfNetwork::n_neurons).collect();
    let ens = TranslationEnsemble::from_networks(m, dofs, nets.clone()).unwrap();
    let probe = Array2::from_shape_fn((m, dofs), |(t, j)| 1.1 * wave(77_000 + t * dofs + j, 0.13));
    assert_matches_reference(&ens, &probe);
    let out = ens.predict(probe.view()).unwrap();
    for (j, net) in nets.iter().enumerate() {
        let own = net.predict(probe.column(j).insert_axis(Axis(0))).unwrap();
        if net.n_neurons() == 0 {
            // Nothing but the bias: exact.
            assert_eq!(out.column(j).to_vec(), own.row(0).to_vec(), "DOF {j}");
            assert_eq!(out.column(j).to_vec(), net.bias().to_vec(), "DOF {j}");
        }
    }
    let support = ens.support(probe.view()).unwrap();
    assert_eq!((support[2], support[5]), (0.0, 0.0));
    assert!(
        support
            .iter()
            .enumerate()
            .all(|(j, &s)| (s > 0.0) == (counts[j] > 0))
    );
    // The serialised ensemble rebuilds the same layout and the same bits.
    let back: TranslationEnsemble =
        serde_json::from_str(&serde_json::to_string(&ens).unwrap()).unwrap();
    assert_eq!(back, ens);
    assert_eq!(back.predict(probe.view()).unwrap(), out);

    // An ensemble of nothing but constant networks.
    let consts: Vec<RbfNetwork> = (0..3)
        .map(|j| RbfNetwork::constant(m, Array1::from_elem(m, j as f64 - 1.0), 0.5).unwrap())
        .collect();
    let flat = TranslationEnsemble::from_networks(m, 3, consts).unwrap();
    let y = flat.predict(Array2::zeros((m, 3)).view()).unwrap();
    for j in 0..3 {
        assert!(y.column(j).iter().all(|&v| v == j as f64 - 1.0));
    }
}

#[test]
fn from_networks_rejects_counts_and_shapes_that_do_not_fit() {
    let m = 6;
    let net = |inputs: usize, outputs: usize| {
        RbfNetwork::constant(inputs, Array1::zeros(outputs), 1.0).unwrap()
    };
    assert!(matches!(
        TranslationEnsemble::from_networks(m, 3, vec![net(m, m), net(m, m)]),
        Err(RbfError::ShapeMismatch {
            expected: 3,
            got: 2,
            ..
        })
    ));
    let e = TranslationEnsemble::from_networks(m, 2, vec![net(m, m), net(m, m + 1)]).unwrap_err();
    assert!(
        matches!(&e, RbfError::Member { member, source } if member == "DOF 1"
            && matches!(**source, RbfError::ShapeMismatch { .. })),
        "{e}"
    );
    let e = TranslationEnsemble::from_networks(m, 2, vec![net(m - 1, m), net(m, m)]).unwrap_err();
    assert!(
        matches!(&e, RbfError::Member { member, .. } if member == "DOF 0"),
        "{e}"
    );
    assert!(matches!(
        TranslationEnsemble::from_networks(0, 1, vec![net(0, 1)]),
        Err(RbfError::Empty { .. })
    ));
    assert!(matches!(
        TranslationEnsemble::from_networks(m, 0, vec![]),
        Err(RbfError::Empty { .. })
    ));
}

#[test]
fn translation_params_pass_regularisation_and_bias_through() {
    let (m, dofs) = (12, 3);
    let (neutral, styled) = dof_problem(m, dofs);
    let ens = TranslationEnsemble::params(1.2)
        .max_neurons(4)
        .regularization(0.5)
        .bias(false)
        .fit(&neutral, &styled)
        .unwrap();
    assert_eq!(ens.ensemble().len(), dofs);
    for net in ens.ensemble().members() {
        assert_eq!(net.report().regularization, 0.5);
        assert!(net.bias().iter().all(|&b| b == 0.0));
    }
    let params = TranslationEnsemble::params(1.2)
        .regularization(0.5)
        .bias(false);
    assert_eq!(params.network_params().lambda(), 0.5);
    assert!(!params.network_params().has_bias());
    assert_eq!(
        ClassificationEnsemble::params(1.0)
            .regularization(2.0)
            .network_params()
            .lambda(),
        2.0
    );
    // Far from every training input a network without bias outputs 0.
    let far = Array2::from_elem((m, dofs), 1e3);
    assert!(ens.predict(far.view()).unwrap().iter().all(|&v| v == 0.0));
}

#[test]
fn regularised_training_invariants_on_random_problems() {
    runner(29)
        .run(
            &(random_problem(), -6.0f64..2.0, any::<bool>(), any::<bool>()),
            |((x, y, spread), log_lambda, bias, chen)| {
                let lambda = 10f64.powf(log_lambda);
                let rule = if chen {
                    OlsRule::Chen { rho: 1e-3 }
                } else {
                    OlsRule::Newrb { goal: 1e-3 }
                };
                let net = RbfNetwork::params(spread)
                    .rule(rule)
                    .regularization(lambda)
                    .bias(bias)
                    .fit(x.view(), y.view())
                    .unwrap();
                let rep = net.report();
                prop_assert!(
                    net.weights()
                        .iter()
                        .chain(net.bias())
                        .all(|w| w.is_finite())
                );
                if !bias {
                    prop_assert!(net.bias().iter().all(|&b| b == 0.0));
                }
                // Adding a term lowers the regularised cost, and the squared error with it.
                let scale = rep.initial_mse.max(1e-300);
                let mut prev = rep.initial_mse;
                for &m in &rep.mse_after_each_neuron {
                    prop_assert!(m <= prev + 1e-12 * scale, "{:?}", rep.mse_after_each_neuron);
                    prev = m;
                }
                prop_assert!(
                    rep.error_reduction
                        .iter()
                        .all(|&e| (0.0..=1.0).contains(&e))
                );
                // The MSE tracked by the sweep is the MSE of the network built from θ = A⁻¹·g, up to the
                // rounding of Q-term sums of the weights' magnitude.
                if let Some(&tracked) = rep.mse_after_each_neuron.last() {
                    let fit = net.predict(x.view()).unwrap();
                    let direct = (&fit - &y).mapv(|e| e * e).mean().unwrap();
                    let size = net
                        .weights()
                        .iter()
                        .chain(net.bias())
                        .map(|v| v.abs())
                        .sum::<f64>()
                        + max_abs(y.iter());
                    let delta = 64.0 * f64::EPSILON * x.nrows() as f64 * size;
                    prop_assert!(
                        (direct - tracked).abs() <= delta * (2.0 * size + delta),
                        "{direct} vs {tracked}"
                    );
                }
                Ok(())
            },
        )
        .unwrap();
}
