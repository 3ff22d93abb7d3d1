//! What the sweep of [`super::run`] leaves to be computed apart: the MSE of a residual, and the output weights
//! of the selected columns, by minimum-norm least squares (plain OLS) or by back-substitution (regularised).

// A dense numeric kernel: the back-substitution indexes the unit upper triangular factor and the weights
// within the number of terms the sweep selected; iterators would obscure the algebra (see the crate docs).
#![allow(clippy::indexing_slicing)]

use ndarray::{Array1, Array2, ArrayView2, Axis};

use crate::error::Result;
use crate::kernel::dot;
use crate::lstsq::min_norm_lstsq;

/// Subtracts its mean from `v` and returns the mean.
pub(super) fn centre(v: &mut [f64]) -> f64 {
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    v.iter_mut().for_each(|x| *x -= mean);
    mean
}

/// θ = A⁻¹·g for the selected terms (A unit upper triangular: A[i][k] = `alpha[i·c + selected[k]]` for
/// i < k), by back-substitution; with a centred sweep (`d_mean` not empty) the bias is the constant term's
/// weight, θ₀ = mean(d) − Σ_k mean(p_k)·θ_k (the constant's row of A is the candidates' means).
pub(super) fn back_substitute(
    alpha: &[f64],
    g: &[f64],
    c: usize,
    s: usize,
    selected: &[usize],
    p_mean: &[f64],
    d_mean: &[f64],
) -> (Array2<f64>, Array1<f64>) {
    let k = selected.len();
    let mut theta = Array2::<f64>::zeros((k, s));
    for i in (0..k).rev() {
        for o in 0..s {
            let mut v = g[i * s + o];
            for (u, &ju) in selected.iter().enumerate().skip(i + 1) {
                v -= alpha[i * c + ju] * theta[[u, o]];
            }
            theta[[i, o]] = v;
        }
    }
    let bias = if d_mean.is_empty() {
        Array1::zeros(s)
    } else {
        Array1::from_shape_fn(s, |o| {
            selected
                .iter()
                .enumerate()
                .fold(d_mean[o], |b, (u, &ju)| b - p_mean[ju] * theta[[u, o]])
        })
    };
    (theta, bias)
}

/// MSE of the residual rows after removing their projection on the (orthogonalised) bias column, if any.
#[inline(always)]
pub(super) fn current_mse(resid: &[f64], ones: Option<&[f64]>, q: usize, tol2: f64) -> f64 {
    let u = ones.filter(|u| dot(u, u) > tol2 * q as f64);
    let sse: f64 = resid
        .chunks_exact(q)
        .map(|r| match u {
            Some(u) => {
                let c = dot(u, r) / dot(u, u);
                r.iter()
                    .zip(u)
                    .map(|(ri, ui)| (ri - c * ui).powi(2))
                    .sum::<f64>()
            }
            None => dot(r, r),
        })
        .sum();
    sse / resid.len() as f64
}

/// Minimum-norm least-squares fit of the selected original columns (and a constant, with `free_bias`).
pub(super) fn fit_output(
    original: ArrayView2<'_, f64>,
    targets: ArrayView2<'_, f64>,
    selected: &[usize],
    free_bias: bool,
) -> Result<(Array2<f64>, Array1<f64>)> {
    let q = targets.nrows();
    let k = selected.len();
    let cols = k + usize::from(free_bias);
    let s = targets.ncols();
    if cols == 0 {
        return Ok((Array2::zeros((0, s)), Array1::zeros(s)));
    }
    let design = Array2::from_shape_fn((q, cols), |(row, col)| match selected.get(col) {
        Some(&j) => original[[j, row]],
        None => 1.0,
    });
    let x = min_norm_lstsq(design.view(), targets)?;
    let weights = x.slice(ndarray::s![..k, ..]).to_owned();
    let bias = if free_bias {
        x.index_axis(Axis(0), k).to_owned()
    } else {
        Array1::zeros(s)
    };
    Ok((weights, bias))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn back_substitution_inverts_the_unit_triangular_factor() {
        // Two terms, candidates 3 then 1 of C = 4: A = [[1, a], [0, 1]] with a = alpha[0·4 + 1] = 2.
        let alpha = [0.0, 2.0, 0.0, 0.0];
        let g = [5.0, 1.0];
        let (theta, bias) = back_substitute(&alpha, &g, 4, 1, &[3, 1], &[], &[]);
        assert_eq!(theta.column(0).to_vec(), vec![3.0, 1.0]);
        assert_eq!(bias.to_vec(), vec![0.0]);
        // With the constant first: bias = mean(d) − Σ mean(p_k)·θ_k.
        let (theta, bias) =
            back_substitute(&alpha, &g, 4, 1, &[3, 1], &[0.0, 0.5, 0.0, 0.25], &[2.0]);
        assert_eq!(theta.column(0).to_vec(), vec![3.0, 1.0]);
        assert_eq!(bias.to_vec(), vec![2.0 - 0.25 * 3.0 - 0.5 * 1.0]);
    }
}
