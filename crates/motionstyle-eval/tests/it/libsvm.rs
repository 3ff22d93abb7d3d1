//! The f32-cache SVM against a slow transcription of libsvm's C-SVC (`svm.cpp`: `Kernel::kernel_rbf`,
//! `SVC_Q::get_Q`, `Solver::Solve` without shrinking, `select_working_set`, `calculate_rho`, `k_function`).
//!
//! The problems are long feature vectors (~1600 columns, as the flattened cycles of real exports), where our
//! matrix product and squared norms round differently from a sequential dot product by ~1e-12 absolute: enough
//! that a Gaussian K(x_i, x_i) computed literally from ‖x_i‖² + ‖x_i‖² − 2x_i·x_i lands a few ulps below 1,
//! while libsvm's is exactly 1 (it takes ‖x_i‖² from the same dot product). That diagonal is the f64 QD of the
//! solver's step and working-set choice; when it was off, some solves took another path and ended elsewhere
//! inside the stopping tolerance (3.25e-4 apart on a real fold of 1596 features, ~1e-7 here).

use motionstyle_eval::{Kernel, Standardizer, Svm};
use ndarray::{Array2, ArrayView1, Axis};

use crate::Noise;

const TAU: f64 = 1e-12;

fn dot(a: ArrayView1<'_, f64>, b: ArrayView1<'_, f64>) -> f64 {
    a.iter().zip(b).fold(0.0, |s, (u, v)| s + u * v)
}

/// libsvm's training kernel: exp(−γ(‖x_i‖² + ‖x_j‖² − 2 x_i·x_j)), squared norms from the same `dot`.
fn rbf_train(x: &Array2<f64>, gamma: f64) -> Array2<f64> {
    let sq: Vec<f64> = x.rows().into_iter().map(|r| dot(r, r)).collect();
    Array2::from_shape_fn((x.nrows(), x.nrows()), |(i, j)| {
        (-gamma * (sq[i] + sq[j] - 2.0 * dot(x.row(i), x.row(j)))).exp()
    })
}

/// libsvm's `Solver::Solve` for C-SVC (p = −1, all bounds C, α = 0 at the start, no shrinking), with Q stored
/// as `Qfloat` = f32 and QD in f64. Returns (α, ρ, iterations).
fn libsvm_solve(k: &Array2<f64>, y: &[f64], c: f64, eps: f64) -> (Vec<f64>, f64, usize) {
    let l = y.len();
    let q = Array2::from_shape_fn((l, l), |(i, j)| (y[i] * y[j] * k[[i, j]]) as f32 as f64);
    let qd: Vec<f64> = (0..l).map(|i| k[[i, i]]).collect();
    let mut alpha = vec![0.0; l];
    let mut g = vec![-1.0; l];
    let upper = |a: f64| a >= c;
    let lower = |a: f64| a <= 0.0;
    let mut iter = 0;
    loop {
        let mut gmax = f64::NEG_INFINITY;
        let mut gmax_idx = None;
        for t in 0..l {
            if y[t] == 1.0 {
                if !upper(alpha[t]) && -g[t] >= gmax {
                    gmax = -g[t];
                    gmax_idx = Some(t);
                }
            } else if !lower(alpha[t]) && g[t] >= gmax {
                gmax = g[t];
                gmax_idx = Some(t);
            }
        }
        let mut gmax2 = f64::NEG_INFINITY;
        let mut gmin_idx = None;
        let mut obj_diff_min = f64::INFINITY;
        if let Some(i) = gmax_idx {
            for j in 0..l {
                let (grad_diff, quad_coef) = if y[j] == 1.0 {
                    if lower(alpha[j]) {
                        continue;
                    }
                    gmax2 = gmax2.max(g[j]);
                    (gmax + g[j], qd[i] + qd[j] - 2.0 * y[i] * q[[i, j]])
                } else {
                    if upper(alpha[j]) {
                        continue;
                    }
                    gmax2 = gmax2.max(-g[j]);
                    (gmax - g[j], qd[i] + qd[j] + 2.0 * y[i] * q[[i, j]])
                };
                if grad_diff > 0.0 {
                    let obj_diff =
                        -(grad_diff * grad_diff) / if quad_coef > 0.0 { quad_coef } else { TAU };
                    if obj_diff <= obj_diff_min {
                        gmin_idx = Some(j);
                        obj_diff_min = obj_diff;
                    }
                }
            }
        }
        let (Some(i), Some(j)) = (gmax_idx, gmin_idx) else {
            break;
        };
        if gmax + gmax2 < eps {
            break;
        }
        iter += 1;
        let (old_i, old_j) = (alpha[i], alpha[j]);
        if y[i] != y[j] {
            let quad = qd[i] + qd[j] + 2.0 * q[[i, j]];
            let delta = (-g[i] - g[j]) / if quad > 0.0 { quad } else { TAU };
            let diff = alpha[i] - alpha[j];
            alpha[i] += delta;
            alpha[j] += delta;
            if diff > 0.0 {
                if alpha[j] < 0.0 {
                    alpha[j] = 0.0;
                    alpha[i] = diff;
                }
            } else if alpha[i] < 0.0 {
                alpha[i] = 0.0;
                alpha[j] = -diff;
            }
            // libsvm's `diff > C_i - C_j`, with C_i = C_j = C.
            if diff > 0.0 {
                if alpha[i] > c {
                    alpha[i] = c;
                    alpha[j] = c - diff;
                }
            } else if alpha[j] > c {
                alpha[j] = c;
                alpha[i] = c + diff;
            }
        } else {
            let quad = qd[i] + qd[j] - 2.0 * q[[i, j]];
            let delta = (g[i] - g[j]) / if quad > 0.0 { quad } else { TAU };
            let sum = alpha[i] + alpha[j];
            alpha[i] -= delta;
            alpha[j] += delta;
            if sum > c {
                if alpha[i] > c {
                    alpha[i] = c;
                    alpha[j] = sum - c;
                }
            } else if alpha[j] < 0.0 {
                alpha[j] = 0.0;
                alpha[i] = sum;
            }
            if sum > c {
                if alpha[j] > c {
                    alpha[j] = c;
                    alpha[i] = sum - c;
                }
            } else if alpha[i] < 0.0 {
                alpha[i] = 0.0;
                alpha[j] = sum;
            }
        }
        let (dai, daj) = (alpha[i] - old_i, alpha[j] - old_j);
        for t in 0..l {
            g[t] += q[[i, t]] * dai + q[[j, t]] * daj;
        }
    }
    let (mut ub, mut lb, mut nr_free, mut sum_free) = (f64::INFINITY, f64::NEG_INFINITY, 0, 0.0);
    for t in 0..l {
        let yg = y[t] * g[t];
        if upper(alpha[t]) {
            if y[t] == -1.0 {
                ub = ub.min(yg);
            } else {
                lb = lb.max(yg);
            }
        } else if lower(alpha[t]) {
            if y[t] == 1.0 {
                ub = ub.min(yg);
            } else {
                lb = lb.max(yg);
            }
        } else {
            nr_free += 1;
            sum_free += yg;
        }
    }
    let rho = if nr_free > 0 {
        sum_free / nr_free as f64
    } else {
        (ub + lb) / 2.0
    };
    (alpha, rho, iter)
}

/// Two classes of `n_per_class` samples with `d` columns in mixed units, the second shifted along a few.
fn problem(seed: u64, n_per_class: usize, d: usize) -> (Array2<f64>, Vec<usize>) {
    let mut noise = Noise::new(seed);
    let mut x = noise.matrix(2 * n_per_class, d);
    let labels: Vec<usize> = (0..2 * n_per_class).map(|i| i / n_per_class).collect();
    for (mut row, &l) in x.axis_iter_mut(Axis(0)).zip(&labels) {
        for (k, v) in row.iter_mut().enumerate() {
            *v = *v * (1.0 + (k % 7) as f64 * 30.0) + (k % 5) as f64 * 100.0;
            if l == 1 && k % 9 == 0 {
                *v += 0.25 * (1.0 + (k % 7) as f64 * 30.0);
            }
        }
    }
    (x, labels)
}

/// With the diagonal computed literally, seeds 8, 14 and 19 (of these 20) took another path (seed 8: 7e-7 away).
#[test]
fn f32_cache_gaussian_follows_libsvm_on_long_feature_vectors() {
    for seed in 0..20u64 {
        let (x, labels) = problem(seed, 30, 1600);
        let svm = Svm::params(Kernel::gaussian())
            .single_precision_cache(true)
            .fit(x.view(), &labels)
            .unwrap();
        let gamma = svm.gamma().unwrap();
        let z = Standardizer::fit(x.view())
            .unwrap()
            .transform(x.view())
            .unwrap();
        let y: Vec<f64> = labels
            .iter()
            .map(|&l| if l == 0 { 1.0 } else { -1.0 })
            .collect();
        let (alpha, rho, iterations) = libsvm_solve(&rbf_train(&z, gamma), &y, 1.0, 1e-3);
        assert_eq!(
            svm.reports()[0].iterations,
            iterations,
            "seed {seed}: another path"
        );
        // libsvm's decision at prediction: k_function's direct Σ(x − v)², not the training expansion.
        let (query, _) = problem(seed + 100, 5, 1600);
        let zq = Standardizer::fit(x.view())
            .unwrap()
            .transform(query.view())
            .unwrap();
        let ours = svm.decision_function(query.view()).unwrap();
        for (r, q) in zq.rows().into_iter().enumerate() {
            let sum: f64 = (0..y.len())
                .filter(|&t| alpha[t] > 0.0)
                .map(|t| {
                    let d2 = q
                        .iter()
                        .zip(z.row(t))
                        .map(|(a, b)| (a - b) * (a - b))
                        .sum::<f64>();
                    y[t] * alpha[t] * (-gamma * d2).exp()
                })
                .sum();
            // Same iterates: only the f64 rounding of kernel values (~1e-15 relative, summed over ≤ 60 support
            // vectors with |coef| ≤ C = 1) and of ρ separates the two.
            let want = -(sum - rho);
            assert!(
                (ours[[r, 0]] - want).abs() < 1e-12,
                "seed {seed} query {r}: {} vs {want}",
                ours[[r, 0]]
            );
        }
    }
}
