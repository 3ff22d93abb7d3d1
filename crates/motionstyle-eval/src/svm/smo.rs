//! The exact C-SVC dual solver: SMO with libsvm's second-order working-set selection (Fan, Chen & Lin 2005,
//! WSS2), without shrinking.
//!
//! It solves min ½ αᵀQα − eᵀα subject to 0 ≤ α_i ≤ C and yᵀα = 0, Q_ij = y_i y_j K(x_i, x_j), and stops when the
//! maximal KKT violation m(α) − M(α) falls below `tol` (libsvm's `eps`). The update and clipping follow libsvm's
//! `Solver::Solve` step for step, so that with the kernel cache rounded to f32 as libsvm's is, the iterates are
//! scikit-learn's (`shrinking=False`) to the last bits; shrinking only changes the path, not the stopping rule.

// A dense numeric kernel: SMO indexes α, ∇, y and the Q rows by sample (< n, the length of each); it follows
// libsvm's `Solver::Solve` line by line, which iterators would hide (see the crate docs).
#![allow(clippy::indexing_slicing)]

use ndarray::ArrayView2;

use super::kernel::{QRows, Resolved};

/// libsvm's τ: a floor for a non-positive curvature a_ij (non-PSD kernels, duplicated points).
const TAU: f64 = 1e-12;

/// What one solve produced.
pub(crate) struct Solution {
    pub(crate) alpha: Vec<f64>,
    pub(crate) rho: f64,
    pub(crate) iterations: usize,
    pub(crate) converged: bool,
}

/// Solver settings for one binary problem.
pub(crate) struct Settings {
    pub(crate) c: f64,
    pub(crate) tol: f64,
    pub(crate) max_iter: usize,
    pub(crate) cache_bytes: usize,
    pub(crate) single: bool,
}

/// Solves the dual for rows `x` (samples) with labels `y` ∈ {+1, −1}.
pub(crate) fn solve(x: ArrayView2<'_, f64>, y: &[f64], kernel: Resolved, s: &Settings) -> Solution {
    let n = x.nrows();
    let c = s.c;
    let mut q = QRows::new(x, y, kernel, s.cache_bytes, s.single);
    let qd = q.diagonal().to_vec();
    let mut alpha = vec![0.0; n];
    // The gradient of the objective, Qα − e, at α = 0.
    let mut grad = vec![-1.0; n];
    let mut iterations = 0;
    let mut converged = false;
    while iterations < s.max_iter {
        let Some((i, j)) = select(&mut q, &qd, y, &alpha, &grad, c, s.tol) else {
            converged = true;
            break;
        };
        iterations += 1;
        q.ensure(i, j);
        q.ensure(j, i);
        let (qi, qj) = (q.row(i), q.row(j));
        let (old_i, old_j) = (alpha[i], alpha[j]);
        let (mut ai, mut aj) = (old_i, old_j);
        if y[i] != y[j] {
            let quad = curvature(qd[i] + qd[j] + 2.0 * qi[j]);
            let delta = (-grad[i] - grad[j]) / quad;
            let diff = ai - aj;
            ai += delta;
            aj += delta;
            if diff > 0.0 {
                if aj < 0.0 {
                    aj = 0.0;
                    ai = diff;
                }
            } else if ai < 0.0 {
                ai = 0.0;
                aj = -diff;
            }
            // Both bounds are C, so libsvm's `diff > C_i − C_j` reads `diff > 0`.
            if diff > 0.0 {
                if ai > c {
                    ai = c;
                    aj = c - diff;
                }
            } else if aj > c {
                aj = c;
                ai = c + diff;
            }
        } else {
            let quad = curvature(qd[i] + qd[j] - 2.0 * qi[j]);
            let delta = (grad[i] - grad[j]) / quad;
            let sum = ai + aj;
            ai -= delta;
            aj += delta;
            if sum > c {
                if ai > c {
                    ai = c;
                    aj = sum - c;
                }
            } else if aj < 0.0 {
                aj = 0.0;
                ai = sum;
            }
            if sum > c {
                if aj > c {
                    aj = c;
                    ai = sum - c;
                }
            } else if ai < 0.0 {
                ai = 0.0;
                aj = sum;
            }
        }
        let (di, dj) = (ai - old_i, aj - old_j);
        for ((g, &a), &b) in grad.iter_mut().zip(qi).zip(qj) {
            *g += a * di + b * dj;
        }
        alpha[i] = ai;
        alpha[j] = aj;
    }
    let rho = offset(y, &alpha, &grad, c);
    Solution {
        alpha,
        rho,
        iterations,
        converged,
    }
}

fn curvature(a: f64) -> f64 {
    if a > 0.0 { a } else { TAU }
}

/// WSS2: i maximises −y_t ∇_t over I_up; j minimises the second-order decrease −b²/a over I_low among the
/// violating t. `None` when the maximal violation is below `tol` (optimal). Ties go to the later index, as in
/// libsvm (`>=`, `<=`), to keep the same path.
fn select(
    q: &mut QRows<'_>,
    qd: &[f64],
    y: &[f64],
    alpha: &[f64],
    grad: &[f64],
    c: f64,
    tol: f64,
) -> Option<(usize, usize)> {
    let mut gmax = f64::NEG_INFINITY;
    let mut best_i = None;
    for t in 0..y.len() {
        if y[t] > 0.0 {
            if alpha[t] < c && -grad[t] >= gmax {
                gmax = -grad[t];
                best_i = Some(t);
            }
        } else if alpha[t] > 0.0 && grad[t] >= gmax {
            gmax = grad[t];
            best_i = Some(t);
        }
    }
    let i = best_i?;
    q.ensure(i, i);
    let qi = q.row(i);
    let mut gmax2 = f64::NEG_INFINITY;
    let mut best_j = None;
    let mut min_obj = f64::INFINITY;
    for t in 0..y.len() {
        let (violation, quad) = if y[t] > 0.0 {
            if alpha[t] <= 0.0 {
                continue;
            }
            gmax2 = gmax2.max(grad[t]);
            (gmax + grad[t], qd[i] + qd[t] - 2.0 * y[i] * qi[t])
        } else {
            if alpha[t] >= c {
                continue;
            }
            gmax2 = gmax2.max(-grad[t]);
            (gmax - grad[t], qd[i] + qd[t] + 2.0 * y[i] * qi[t])
        };
        if violation > 0.0 {
            let obj = -(violation * violation) / curvature(quad);
            if obj <= min_obj {
                min_obj = obj;
                best_j = Some(t);
            }
        }
    }
    if gmax + gmax2 < tol {
        return None;
    }
    best_j.map(|j| (i, j))
}

/// The bias ρ (decision = Σ y_i α_i K(x_i, x) − ρ): the mean of y_i ∇_i over free α_i, or the middle of the
/// feasible interval when every α_i sits at a bound (libsvm's `calculate_rho`).
fn offset(y: &[f64], alpha: &[f64], grad: &[f64], c: f64) -> f64 {
    let (mut upper, mut lower) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut free, mut sum) = (0usize, 0.0);
    for t in 0..y.len() {
        let yg = y[t] * grad[t];
        let at_upper = alpha[t] >= c;
        let at_lower = alpha[t] <= 0.0;
        if at_upper || at_lower {
            // At the upper bound a positive sample limits ρ from below, at the lower bound from above.
            if at_upper == (y[t] < 0.0) {
                upper = upper.min(yg);
            } else {
                lower = lower.max(yg);
            }
        } else {
            free += 1;
            sum += yg;
        }
    }
    if free > 0 {
        sum / free as f64
    } else {
        (upper + lower) / 2.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::array;

    /// Two points ±1 on a line: the maximal-margin solution is w = 1, b = 0, α = ½ each (C large enough).
    #[test]
    fn two_points_give_the_textbook_solution() {
        let x = array![[1.0], [-1.0]];
        let y = [1.0, -1.0];
        let s = Settings {
            c: 10.0,
            tol: 1e-12,
            max_iter: 1000,
            cache_bytes: 1 << 20,
            single: false,
        };
        let sol = solve(x.view(), &y, Resolved::Linear, &s);
        assert!(sol.converged);
        approx::assert_abs_diff_eq!(sol.alpha[0], 0.5, epsilon = 1e-12);
        approx::assert_abs_diff_eq!(sol.alpha[1], 0.5, epsilon = 1e-12);
        approx::assert_abs_diff_eq!(sol.rho, 0.0, epsilon = 1e-12);
    }
}
