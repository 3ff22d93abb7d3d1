//! Minimum-norm least squares through faer's thin SVD.
//!
//! The output layer is fitted by the pseudo-inverse X = V Σ⁺ Uᵀ T, with singular values at or below
//! max(rows, cols)·ε·σ_max treated as zero (MATLAB `pinv`'s default). On a full-rank design this is the ordinary
//! least-squares solution; on a rank-deficient one (all Q neurons plus a bias on Q samples, for instance) it is
//! the solution of least norm, so weights cannot blow up along directions the data does not determine.
//! The SVD runs sequentially (`Par::Seq`), so the result does not depend on any thread pool.

// A dense numeric kernel: the minimum-norm solve indexes the SVD's factors within the shapes faer returns;
// iterators would obscure the algebra (see the crate docs).
#![allow(clippy::indexing_slicing)]

use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::svd::{ComputeSvdVectors, svd, svd_scratch};
use faer::{Mat, Par};
use ndarray::{Array2, ArrayView2};

use crate::error::{RbfError, Result};

/// Solves `min ‖A X − T‖` with the least ‖X‖: `a` is rows × cols, `t` is rows × S; returns cols × S.
///
/// # Errors
/// [`RbfError::SvdFailed`] if the SVD does not converge.
pub(crate) fn min_norm_lstsq(
    a: ArrayView2<'_, f64>,
    t: ArrayView2<'_, f64>,
) -> Result<Array2<f64>> {
    let (m, n) = a.dim();
    let k = m.min(n);
    let fa = Mat::<f64>::from_fn(m, n, |i, j| a[[i, j]]);
    let mut u = Mat::<f64>::zeros(m, k);
    let mut v = Mat::<f64>::zeros(n, k);
    let mut sv = Diag::<f64>::zeros(k);
    let par = Par::Seq;
    let mut buf = MemBuffer::new(svd_scratch::<f64>(
        m,
        n,
        ComputeSvdVectors::Thin,
        ComputeSvdVectors::Thin,
        par,
        Default::default(),
    ));
    svd(
        fa.as_ref(),
        sv.as_mut(),
        Some(u.as_mut()),
        Some(v.as_mut()),
        par,
        MemStack::new(&mut buf),
        Default::default(),
    )
    .map_err(|_| RbfError::SvdFailed { rows: m, cols: n })?;
    let sigma: Vec<f64> = (0..k).map(|i| sv[i]).collect();
    let smax = sigma.iter().copied().fold(0.0, f64::max);
    let cutoff = m.max(n) as f64 * f64::EPSILON * smax;
    let s_out = t.ncols();
    // coef = Σ⁺ Uᵀ T (k × S), then X = V coef.
    let mut coef = Array2::<f64>::zeros((k, s_out));
    for i in 0..k {
        if sigma[i] <= cutoff || sigma[i] == 0.0 {
            continue;
        }
        for c in 0..s_out {
            let mut acc = 0.0;
            for r in 0..m {
                acc += u[(r, i)] * t[[r, c]];
            }
            coef[[i, c]] = acc / sigma[i];
        }
    }
    let mut x = Array2::<f64>::zeros((n, s_out));
    for j in 0..n {
        for i in 0..k {
            let vji = v[(j, i)];
            if vji != 0.0 {
                for c in 0..s_out {
                    x[[j, c]] += vji * coef[[i, c]];
                }
            }
        }
    }
    Ok(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::array;

    #[test]
    fn full_rank_square_system_is_solved() {
        let a = array![[2.0, 1.0], [1.0, 3.0]];
        let t = array![[3.0], [5.0]];
        let x = min_norm_lstsq(a.view(), t.view()).unwrap();
        assert!((x[[0, 0]] - 0.8).abs() < 1e-14 && (x[[1, 0]] - 1.4).abs() < 1e-14);
    }

    #[test]
    fn duplicated_column_splits_weight_evenly() {
        // [a a] x = t has many solutions; the least-norm one splits the weight equally.
        let a = array![[1.0, 1.0], [2.0, 2.0], [0.5, 0.5]];
        let t = array![[2.0], [4.0], [1.0]];
        let x = min_norm_lstsq(a.view(), t.view()).unwrap();
        assert!((x[[0, 0]] - 1.0).abs() < 1e-13 && (x[[1, 0]] - 1.0).abs() < 1e-13);
    }
}
