//! The two factorisations the crate needs, behind a backend switch: the right singular vectors of a centred
//! data matrix (PCA) and the nested least-squares path of a design matrix (RBF amplitudes).
//!
//! Both backends factorise the data themselves rather than forming normal equations or a covariance matrix,
//! so accuracy is governed by the condition number of the data, not its square. faer always runs
//! sequentially (`Par::Seq`), so results are the same bits whatever the thread count.

// A dense numeric kernel: QR and back-substitution index R, Qᵀy and y within the shapes taken from `a` at
// entry (checked there); iterators would obscure the algebra, so indexing stays (see the crate docs).
#![allow(clippy::indexing_slicing)]

use crate::error::{DecompError, Result};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::{householder, qr::no_pivoting::factor as qr, svd};
use faer::{Conj, Mat, Par};
use serde::{Deserialize, Serialize};

/// Which linear-algebra library factorises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[non_exhaustive]
pub enum Backend {
    /// Pure Rust (faer), sequential. The default; needs no system library.
    #[default]
    Faer,
    /// LAPACK through ndarray-linalg and the system OpenBLAS (`dgesvd`, `dgeqrf`). Only with the `lapack`
    /// feature.
    #[cfg(feature = "lapack")]
    Lapack,
}

/// Singular values (descending, length min(n, p)) and right singular vectors (p × min(n, p), one per column)
/// of an n × p matrix.
pub(crate) fn right_singular(a: &Mat<f64>, backend: Backend) -> Result<(Vec<f64>, Mat<f64>)> {
    match backend {
        Backend::Faer => right_singular_faer(a),
        #[cfg(feature = "lapack")]
        Backend::Lapack => lapack::right_singular(a),
    }
}

fn right_singular_faer(a: &Mat<f64>) -> Result<(Vec<f64>, Mat<f64>)> {
    let (n, p) = a.shape();
    let size = n.min(p);
    let mut s = faer::diag::Diag::<f64>::zeros(size);
    let mut v = Mat::<f64>::zeros(p, size);
    let (no, thin) = (svd::ComputeSvdVectors::No, svd::ComputeSvdVectors::Thin);
    let req = svd::svd_scratch::<f64>(n, p, no, thin, Par::Seq, Default::default());
    // faer reduces a tall matrix by Householder QR before bidiagonalising, the accurate route for n ≫ p.
    svd::svd(
        a.as_ref(),
        s.as_mut(),
        None,
        Some(v.as_mut()),
        Par::Seq,
        MemStack::new(&mut MemBuffer::new(req)),
        Default::default(),
    )
    .map_err(|e| DecompError::Factorisation {
        routine: "faer svd",
        detail: format!("{e:?}"),
    })?;
    Ok((s.column_vector().iter().copied().collect(), v))
}

/// The least-squares fits of `y` on every leading block of columns of `a` (m × k, m ≥ k, full column rank).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LstsqPath {
    /// `coefficients[j]` has the j + 1 coefficients of the fit on the first j + 1 columns.
    pub coefficients: Vec<Vec<f64>>,
    /// `rss[j]` is the residual sum of squares of the fit on the first j columns (`rss[0]` = ‖y‖²); built as a
    /// suffix sum of non-negative terms, so it is non-increasing in j in floating point too, not only in exact
    /// arithmetic.
    pub rss: Vec<f64>,
}

/// Householder QR of `a` once; every prefix fit follows from R's leading blocks and Qᵀy.
///
/// # Errors
/// [`DecompError::ShapeMismatch`] unless `a` is m × k with m ≥ k and `y` has m rows (the RBF fit always
/// passes such a pair: it selects at most one function per new direction); [`DecompError::Factorisation`]
/// if a LAPACK routine fails.
pub(crate) fn lstsq_path(a: Mat<f64>, y: &[f64], backend: Backend) -> Result<LstsqPath> {
    let (m, k) = a.shape();
    if m < k || y.len() != m {
        return Err(DecompError::ShapeMismatch {
            what: "least-squares design (rows ≥ columns, one row per target)",
            expected: (y.len(), k.min(y.len())),
            got: (m, k),
        });
    }
    let (r, qty, tail) = match backend {
        Backend::Faer => qr_faer(a, y),
        #[cfg(feature = "lapack")]
        Backend::Lapack => lapack::qr(a, y)?,
    };
    let mut rss = vec![0.0; k + 1];
    rss[k] = tail;
    for j in (0..k).rev() {
        rss[j] = rss[j + 1] + qty[j] * qty[j];
    }
    let coefficients = (1..=k).map(|j| back_substitute(&r, &qty, j)).collect();
    Ok(LstsqPath { coefficients, rss })
}

/// (R as k × k, the first k entries of Qᵀy, the squared norm of the remaining m − k entries).
fn qr_faer(mut a: Mat<f64>, y: &[f64]) -> (Mat<f64>, Vec<f64>, f64) {
    let (m, k) = a.shape();
    let bs = qr::recommended_block_size::<f64>(m, k);
    let mut coeff = Mat::<f64>::zeros(bs, k);
    let req = qr::qr_in_place_scratch::<f64>(m, k, bs, Par::Seq, Default::default());
    qr::qr_in_place(
        a.as_mut(),
        coeff.as_mut(),
        Par::Seq,
        MemStack::new(&mut MemBuffer::new(req)),
        Default::default(),
    );
    let mut qty = Mat::<f64>::from_fn(m, 1, |i, _| y[i]);
    let req = householder::apply_block_householder_sequence_transpose_on_the_left_in_place_scratch::<
        f64,
    >(m, bs, 1);
    householder::apply_block_householder_sequence_transpose_on_the_left_in_place_with_conj(
        a.as_ref(),
        coeff.as_ref(),
        Conj::No,
        qty.as_mut(),
        Par::Seq,
        MemStack::new(&mut MemBuffer::new(req)),
    );
    let r = Mat::<f64>::from_fn(k, k, |i, j| if i <= j { a[(i, j)] } else { 0.0 });
    let tail = (k..m).map(|i| qty[(i, 0)] * qty[(i, 0)]).sum();
    (r, (0..k).map(|i| qty[(i, 0)]).collect(), tail)
}

/// Solves R[..j, ..j] x = qty[..j] (R upper triangular).
fn back_substitute(r: &Mat<f64>, qty: &[f64], j: usize) -> Vec<f64> {
    let mut x = qty[..j].to_vec();
    for i in (0..j).rev() {
        let mut v = x[i];
        for c in i + 1..j {
            v -= r[(i, c)] * x[c];
        }
        x[i] = v / r[(i, i)];
    }
    x
}

#[cfg(feature = "lapack")]
mod lapack {
    use super::*;
    use ndarray::Array2;
    use ndarray_linalg::{QR, SVD};

    fn to_ndarray(a: &Mat<f64>) -> Array2<f64> {
        Array2::from_shape_fn(a.shape(), |(i, j)| a[(i, j)])
    }

    fn failed(routine: &'static str, e: ndarray_linalg::error::LinalgError) -> DecompError {
        DecompError::Factorisation {
            routine,
            detail: e.to_string(),
        }
    }

    pub(super) fn right_singular(a: &Mat<f64>) -> Result<(Vec<f64>, Mat<f64>)> {
        let (n, p) = a.shape();
        let (_, s, vt) = to_ndarray(a)
            .svd(false, true)
            .map_err(|e| failed("LAPACK dgesvd", e))?;
        let vt = vt.ok_or_else(|| DecompError::Factorisation {
            routine: "LAPACK dgesvd",
            detail: "no Vᵀ".into(),
        })?;
        let size = n.min(p);
        Ok((s.to_vec(), Mat::from_fn(p, size, |i, j| vt[(j, i)])))
    }

    pub(super) fn qr(a: Mat<f64>, y: &[f64]) -> Result<(Mat<f64>, Vec<f64>, f64)> {
        let k = a.ncols();
        let (q, r) = to_ndarray(&a)
            .qr()
            .map_err(|e| failed("LAPACK dgeqrf", e))?;
        let y = ndarray::ArrayView1::from(y);
        let qty = q.t().dot(&y);
        // The thin Q gives no trailing rotated entries, so the final residual is formed explicitly.
        let resid = &y - &q.dot(&qty);
        let tail = resid.dot(&resid);
        Ok((Mat::from_fn(k, k, |i, j| r[(i, j)]), qty.to_vec(), tail))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prefix_fits_match_separate_solves_of_small_systems() {
        // columns 1, t, t² on t = 0..5: prefix fits have closed forms
        let t: Vec<f64> = (0..6).map(f64::from).collect();
        let a = Mat::from_fn(6, 3, |i, j| t[i].powi(j as i32));
        let y: Vec<f64> = t.iter().map(|&t| 2.0 - t + 0.5 * t * t).collect();
        let path = lstsq_path(a, &y, Backend::Faer).unwrap();
        let mean = y.iter().sum::<f64>() / 6.0;
        assert!((path.coefficients[0][0] - mean).abs() < 1e-12);
        let exact = &path.coefficients[2];
        for (got, want) in exact.iter().zip([2.0, -1.0, 0.5]) {
            assert!((got - want).abs() < 1e-12, "{exact:?}");
        }
        assert!(
            path.rss[3] < 1e-24,
            "exact fit leaves no residual: {:?}",
            path.rss
        );
        let norm2: f64 = y.iter().map(|v| v * v).sum();
        assert!((path.rss[0] - norm2).abs() < 1e-12 * norm2);
        assert!(path.rss.windows(2).all(|w| w[1] <= w[0]));
    }

    #[test]
    fn a_wide_design_or_a_short_target_is_an_error_not_a_panic() {
        // issue 14: this was an assert!
        let wide = Mat::<f64>::zeros(2, 3);
        assert_eq!(
            lstsq_path(wide, &[1.0, 2.0], Backend::Faer),
            Err(DecompError::ShapeMismatch {
                what: "least-squares design (rows ≥ columns, one row per target)",
                expected: (2, 2),
                got: (2, 3),
            })
        );
        let tall = Mat::<f64>::zeros(4, 2);
        assert_eq!(
            lstsq_path(tall, &[1.0; 3], Backend::Faer),
            Err(DecompError::ShapeMismatch {
                what: "least-squares design (rows ≥ columns, one row per target)",
                expected: (3, 2),
                got: (4, 2),
            })
        );
    }
}
