//! Principal component analysis of postures (METHOD §4, paper §5.2).

use crate::error::{DecompError, Result, check_finite};
use crate::linalg::{self, Backend};
use crate::view::{faer_mut, faer_ref};
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, Par};
use ndarray::{Array1, Array2, ArrayView1, ArrayView2, ArrayViewMut2, Axis};
use serde::{Deserialize, Serialize};

/// Parameters of a PCA fit. Build with [`Pca::params`], check with [`PcaParams::check`],
/// fit with [`ValidPcaParams::fit`] (or both at once with [`PcaParams::fit`]).
#[derive(Debug, Clone, PartialEq)]
pub struct PcaParams {
    n_components: usize,
    backend: Backend,
}

checked_params! {
    /// [`PcaParams`] that [`PcaParams::check`] accepted: fits a [`Pca`] with [`ValidPcaParams::fit`].
    ValidPcaParams(PcaParams)
}

impl PcaParams {
    /// The parameters of [`Pca::params`].
    pub(crate) fn new(n_components: usize) -> Self {
        Self {
            n_components,
            backend: Backend::default(),
        }
    }

    /// The factorisation library. Default [`Backend::Faer`].
    pub fn backend(mut self, backend: Backend) -> Self {
        self.backend = backend;
        self
    }

    /// Validates the parameters alone, once (the data are checked by [`ValidPcaParams::fit`]).
    ///
    /// # Errors
    /// [`DecompError::InvalidParameter`] if `n_components` is 0.
    pub fn check(self) -> Result<ValidPcaParams> {
        if self.n_components == 0 {
            return Err(DecompError::InvalidParameter {
                name: "n_components",
                value: "0".into(),
                reason: "must be at least 1",
            });
        }
        Ok(ValidPcaParams(self))
    }

    /// Checks the parameters, then fits: [`PcaParams::check`] and [`ValidPcaParams::fit`].
    ///
    /// # Errors
    /// As those two.
    pub fn fit(&self, data: ArrayView2<'_, f64>) -> Result<Pca> {
        self.clone().check()?.fit(data)
    }

    /// Checks the parameters, then fits: [`PcaParams::check`] and [`ValidPcaParams::fit_stacked`].
    ///
    /// # Errors
    /// As those two.
    pub fn fit_stacked(&self, blocks: &[ArrayView2<'_, f64>]) -> Result<Pca> {
        self.clone().check()?.fit_stacked(blocks)
    }
}

/// Flips `v` so that its largest-magnitude entry (the first on ties) is positive.
fn fix_sign(mut v: faer::ColMut<'_, f64>) {
    let mut best = 0;
    for i in 1..v.nrows() {
        if v[i].abs() > v[best].abs() {
            best = i;
        }
    }
    if v.nrows() > 0 && v[best] < 0.0 {
        for i in 0..v.nrows() {
            v[i] = -v[i];
        }
    }
}

/// A fitted PCA: mean posture, orthonormal components sorted by decreasing variance, and the variance
/// spectrum of all min(n, p) components.
///
/// Deserialisation checks that the parts fit together, so a model read from a file cannot make
/// [`transform`](Self::transform) panic.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "PcaRepr")]
pub struct Pca {
    mean: Array1<f64>,
    components: Array2<f64>,
    mean_projection: Array1<f64>,
    spectrum: Vec<f64>,
    total_variance: f64,
    n_samples: usize,
}

/// The serialised form of [`Pca`], validated into one.
#[derive(Deserialize)]
struct PcaRepr {
    mean: Array1<f64>,
    components: Array2<f64>,
    mean_projection: Array1<f64>,
    spectrum: Vec<f64>,
    total_variance: f64,
    n_samples: usize,
}

impl TryFrom<PcaRepr> for Pca {
    type Error = DecompError;

    fn try_from(r: PcaRepr) -> Result<Self> {
        let (p, k) = r.components.dim();
        let problem = if r.mean.len() != p || r.mean_projection.len() != k {
            Some(format!(
                "mean has {}, mean projection {} entries for {p} × {k} components",
                r.mean.len(),
                r.mean_projection.len()
            ))
        } else if r.spectrum.len() < k || r.spectrum.len() > p.min(r.n_samples) {
            Some(format!(
                "{} variances for {k} kept components of {p} features",
                r.spectrum.len()
            ))
        } else if !(r.total_variance.is_finite() && r.total_variance > 0.0) {
            Some(format!("total variance {}", r.total_variance))
        } else if r
            .mean
            .iter()
            .chain(&r.components)
            .chain(&r.mean_projection)
            .chain(&r.spectrum)
            .any(|v| !v.is_finite())
        {
            Some("non-finite entries".into())
        } else {
            None
        };
        match problem {
            Some(reason) => Err(DecompError::InvalidModel {
                what: "PCA model",
                reason,
            }),
            None => Ok(Self {
                mean: r.mean,
                components: r.components,
                mean_projection: r.mean_projection,
                spectrum: r.spectrum,
                total_variance: r.total_variance,
                n_samples: r.n_samples,
            }),
        }
    }
}

impl Pca {
    /// Parameters keeping `n_components` components (METHOD §4's default is 10); the full variance spectrum is
    /// computed whatever is kept. The one constructor of [`PcaParams`].
    pub fn params(n_components: usize) -> PcaParams {
        PcaParams::new(n_components)
    }

    /// Number of kept components r.
    pub fn n_components(&self) -> usize {
        self.components.ncols()
    }

    /// Number of features p (columns of the fitted data).
    pub fn n_features(&self) -> usize {
        self.components.nrows()
    }

    /// Number of samples fitted on.
    pub fn n_samples(&self) -> usize {
        self.n_samples
    }

    /// The mean posture (length p).
    pub fn mean(&self) -> ArrayView1<'_, f64> {
        self.mean.view()
    }

    /// The kept components Q_r as columns: p × r, orthonormal, column i has the i-th largest variance.
    pub fn components(&self) -> ArrayView2<'_, f64> {
        self.components.view()
    }

    /// Variance along each kept component (length r, descending; the covariance's eigenvalues, with the
    /// unbiased n − 1 normalisation).
    pub fn explained_variance(&self) -> &[f64] {
        // n_components ≤ spectrum.len(), checked on fitting and on deserialisation
        self.spectrum
            .get(..self.n_components())
            .unwrap_or(&self.spectrum)
    }

    /// Each kept component's share of the TOTAL variance (length r; sums to less than 1 unless every
    /// component is kept, unlike linfa's ratio over the kept ones).
    pub fn explained_variance_ratio(&self) -> Vec<f64> {
        self.explained_variance()
            .iter()
            .map(|v| v / self.total_variance)
            .collect()
    }

    /// Variance along every component the data have (length min(n, p), descending).
    pub fn all_explained_variance(&self) -> &[f64] {
        &self.spectrum
    }

    /// Every component's share of the total variance (length min(n, p), descending, sums to 1): the
    /// paper's Fig. 7.
    pub fn all_explained_variance_ratio(&self) -> Vec<f64> {
        self.spectrum
            .iter()
            .map(|v| v / self.total_variance)
            .collect()
    }

    /// Cumulative share of the total variance of the first 1, 2, … min(n, p) components (last entry 1).
    pub fn cumulative_explained_variance_ratio(&self) -> Vec<f64> {
        let mut acc = 0.0;
        self.spectrum
            .iter()
            .map(|v| {
                acc += v;
                acc / self.total_variance
            })
            .collect()
    }

    /// Total variance of the data (the covariance's trace; the sum of [`all_explained_variance`](Self::all_explained_variance)).
    pub fn total_variance(&self) -> f64 {
        self.total_variance
    }

    /// The smallest number of components whose variances add up to at least `fraction` of the total
    /// (e.g. 0.95 → how many PCs explain 95 %). Counts over all components, not only the kept ones.
    ///
    /// # Errors
    /// [`DecompError::InvalidParameter`] unless 0 < `fraction` ≤ 1.
    pub fn components_for(&self, fraction: f64) -> Result<usize> {
        if !(fraction > 0.0 && fraction <= 1.0) {
            return Err(DecompError::InvalidParameter {
                name: "fraction",
                value: fraction.to_string(),
                reason: "must be in (0, 1]",
            });
        }
        // Summed in the same order as the total, so fraction = 1 is reached exactly at the last component.
        let goal = fraction * self.total_variance;
        let mut acc = 0.0;
        for (i, v) in self.spectrum.iter().enumerate() {
            acc += v;
            if acc >= goal {
                return Ok(i + 1);
            }
        }
        Ok(self.spectrum.len())
    }

    /// Coefficients C = (X − mean) Q_r of the rows of `x` (any number of rows × p), as rows × r.
    ///
    /// # Errors
    /// As [`transform_into`](Self::transform_into).
    pub fn transform(&self, x: ArrayView2<'_, f64>) -> Result<Array2<f64>> {
        let mut out = Array2::zeros((x.nrows(), self.n_components()));
        self.transform_into(x, out.view_mut())?;
        Ok(out)
    }

    /// [`transform`](Self::transform) into `out` (rows of `x` × r), allocating nothing.
    ///
    /// # Errors
    /// [`DecompError::ShapeMismatch`] when `x` does not have p columns or `out` is not rows × r;
    /// [`DecompError::NonFinite`] for a NaN or infinity in `x`.
    pub fn transform_into(
        &self,
        x: ArrayView2<'_, f64>,
        mut out: ArrayViewMut2<'_, f64>,
    ) -> Result<()> {
        let (p, r) = self.components.dim();
        expect_shape("PCA transform input", x.dim(), (usize::MAX, p))?;
        expect_shape("PCA transform output", out.dim(), (x.nrows(), r))?;
        check_finite("PCA transform input", x)?;
        // X·Q − mean·Q rather than (X − mean)·Q: no centred copy, and the rounding differs only at eps·|X|.
        matmul(
            faer_mut(out.view_mut()),
            Accum::Replace,
            faer_ref(x),
            faer_ref(self.components.view()),
            1.0,
            Par::Seq,
        );
        out -= &self.mean_projection;
        Ok(())
    }

    /// Postures mean + Z Q_rᵀ back from coefficients `z` (any number of rows × r), as rows × p. With all
    /// components kept this returns the original rows.
    ///
    /// # Errors
    /// As [`inverse_transform_into`](Self::inverse_transform_into).
    pub fn inverse_transform(&self, z: ArrayView2<'_, f64>) -> Result<Array2<f64>> {
        let mut out = Array2::zeros((z.nrows(), self.n_features()));
        self.inverse_transform_into(z, out.view_mut())?;
        Ok(out)
    }

    /// [`inverse_transform`](Self::inverse_transform) into `out` (rows of `z` × p), allocating nothing.
    ///
    /// # Errors
    /// [`DecompError::ShapeMismatch`] when `z` does not have r columns or `out` is not rows × p;
    /// [`DecompError::NonFinite`] for a NaN or infinity in `z`.
    pub fn inverse_transform_into(
        &self,
        z: ArrayView2<'_, f64>,
        mut out: ArrayViewMut2<'_, f64>,
    ) -> Result<()> {
        let (p, r) = self.components.dim();
        expect_shape("PCA inverse-transform input", z.dim(), (usize::MAX, r))?;
        expect_shape("PCA inverse-transform output", out.dim(), (z.nrows(), p))?;
        check_finite("PCA inverse-transform input", z)?;
        out.assign(&self.mean);
        matmul(
            faer_mut(out.view_mut()),
            Accum::Add,
            faer_ref(z),
            faer_ref(self.components.t()),
            1.0,
            Par::Seq,
        );
        Ok(())
    }
}

/// Checks `got` against `expected`, where `usize::MAX` in `expected` accepts any size.
pub(crate) fn expect_shape(
    what: &'static str,
    got: (usize, usize),
    expected: (usize, usize),
) -> Result<()> {
    let fits = |g: usize, e: usize| e == usize::MAX || g == e;
    if fits(got.0, expected.0) && fits(got.1, expected.1) {
        Ok(())
    } else {
        Err(DecompError::ShapeMismatch {
            what,
            expected,
            got,
        })
    }
}

impl ValidPcaParams {
    /// Fits on `data`: rows are samples (postures, i.e. frames), columns are features (channels).
    ///
    /// # Errors
    /// As [`fit_stacked`](Self::fit_stacked).
    pub fn fit(&self, data: ArrayView2<'_, f64>) -> Result<Pca> {
        self.fit_stacked(&[data])
    }

    /// Fits on the rows of several matrices stacked (e.g. the frames of every training sequence), without
    /// concatenating them first. Every block has the same number of columns.
    ///
    /// The mean posture is removed and the centred n × p matrix is factorised by SVD (through a Householder
    /// QR when n ≫ p); the variance of component i is sᵢ² / (n − 1), the covariance's eigenvalue, computed
    /// without ever forming the covariance. Each component's sign makes its largest-magnitude loading
    /// positive (the first such loading on ties).
    ///
    /// # Errors
    /// [`DecompError::Empty`] with no blocks;
    /// [`DecompError::NoColumns`]; [`DecompError::ShapeMismatch`] when blocks differ in width;
    /// [`DecompError::TooFewRows`] with fewer than 2 rows in all; [`DecompError::NonFinite`] (its row counts
    /// across the stacked blocks); [`DecompError::TooManyComponents`] when `n_components` > min(n, p);
    /// [`DecompError::ZeroVariance`] when all rows are equal; [`DecompError::Overflow`] when the sum of squared
    /// deviations from the mean exceeds f64's range (deviations of about 1e154 and more: the variances could
    /// not be represented); [`DecompError::Factorisation`] if the SVD does not converge.
    pub fn fit_stacked(&self, blocks: &[ArrayView2<'_, f64>]) -> Result<Pca> {
        let first = blocks.first().ok_or_else(|| DecompError::Empty {
            what: "PCA input blocks".into(),
        })?;
        let p = first.ncols();
        if p == 0 {
            return Err(DecompError::NoColumns { what: "PCA data" });
        }
        let mut n = 0;
        for b in blocks {
            if b.ncols() != p {
                return Err(DecompError::ShapeMismatch {
                    what: "PCA input block",
                    expected: (usize::MAX, p),
                    got: b.dim(),
                });
            }
            check_finite("PCA data", *b).map_err(|e| match e {
                DecompError::NonFinite {
                    what,
                    row,
                    col,
                    value,
                } => DecompError::NonFinite {
                    what,
                    row: row + n,
                    col,
                    value,
                },
                other => other,
            })?;
            n += b.nrows();
        }
        if n < 2 {
            return Err(DecompError::TooFewRows {
                what: "PCA data",
                need: 2,
                got: n,
            });
        }
        let max = n.min(p);
        if self.n_components > max {
            return Err(DecompError::TooManyComponents {
                requested: self.n_components,
                max,
            });
        }
        let mut mean = Array1::<f64>::zeros(p);
        for b in blocks {
            for row in b.outer_iter() {
                mean += &row;
            }
        }
        mean /= n as f64;
        if !mean.iter().all(|m| m.is_finite()) {
            // The column sums overflowed (values near f64::MAX): sum the values scaled by 2⁻ᵏ ≤ 1/n, which
            // cannot overflow and is exact (a power of two), then scale back. Only on this path, so the mean of
            // ordinary data keeps its bits.
            let k = n.next_power_of_two().trailing_zeros();
            let scale = (0..k).fold(1.0f64, |s, _| s * 0.5);
            mean.fill(0.0);
            for b in blocks {
                for row in b.outer_iter() {
                    mean.scaled_add(scale, &row);
                }
            }
            mean.mapv_inplace(|m| m / n as f64 / scale);
        }
        let mut centred = Mat::<f64>::zeros(n, p);
        let mut at = 0;
        // The SVD works with the squares of the deviations (the covariance's scale): beyond f64's range it
        // fails to converge or returns infinite variances, so an overflowing sum is refused by name.
        let (mut sum_sq, mut largest) = (0.0f64, 0.0f64);
        for b in blocks {
            for row in b.outer_iter() {
                for (j, (&x, &m)) in row.iter().zip(&mean).enumerate() {
                    let d = x - m;
                    centred[(at, j)] = d;
                    sum_sq += d * d;
                    largest = largest.max(d.abs());
                }
                at += 1;
            }
        }
        if !sum_sq.is_finite() {
            return Err(DecompError::Overflow {
                what: "PCA data",
                quantity: "the sum of squared deviations from the mean (n - 1 times the total variance)",
                largest,
            });
        }
        let (s, mut v) = linalg::right_singular(&centred, self.backend)?;
        let denom = (n - 1) as f64;
        let spectrum: Vec<f64> = s.iter().map(|s| s * s / denom).collect();
        let total: f64 = spectrum.iter().sum();
        if total == 0.0 {
            return Err(DecompError::ZeroVariance { what: "PCA data" });
        }
        for j in 0..self.n_components {
            fix_sign(v.as_mut().col_mut(j));
        }
        let components = Array2::from_shape_fn((p, self.n_components), |(i, j)| v[(i, j)]);
        let mean_projection = mean
            .view()
            .insert_axis(Axis(0))
            .dot(&components)
            .remove_axis(Axis(0));
        Ok(Pca {
            mean,
            components,
            mean_projection,
            spectrum,
            total_variance: total,
            n_samples: n,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::array;

    #[test]
    fn two_dimensional_line_has_one_component() {
        let x = array![[0.0, 0.0], [1.0, 2.0], [2.0, 4.0], [3.0, 6.0]];
        let pca = Pca::params(2).fit(x.view()).unwrap();
        let ratio = pca.all_explained_variance_ratio();
        assert!(
            (ratio[0] - 1.0).abs() < 1e-14 && ratio[1].abs() < 1e-14,
            "{ratio:?}"
        );
        let q = pca.components();
        let norm = 5f64.sqrt();
        assert!((q[(0, 0)] - 1.0 / norm).abs() < 1e-14 && (q[(1, 0)] - 2.0 / norm).abs() < 1e-14);
        assert_eq!(pca.components_for(0.5).unwrap(), 1);
        // variance of t·(1, 2) for t = 0..3 is 5 · var(t) = 5 · 5/3
        assert!((pca.explained_variance()[0] - 25.0 / 3.0).abs() < 1e-12);
    }

    #[test]
    fn bad_inputs_are_typed_errors() {
        let x = array![[1.0, 2.0], [3.0, f64::NAN], [0.0, 1.0]];
        assert!(matches!(
            Pca::params(1).fit(x.view()),
            Err(DecompError::NonFinite { row: 1, col: 1, .. })
        ));
        let one = array![[1.0, 2.0]];
        assert!(matches!(
            Pca::params(1).fit(one.view()),
            Err(DecompError::TooFewRows { got: 1, .. })
        ));
        let flat = array![[1.0, 2.0], [1.0, 2.0], [1.0, 2.0]];
        assert!(matches!(
            Pca::params(1).fit(flat.view()),
            Err(DecompError::ZeroVariance { .. })
        ));
        let ok = array![[1.0, 2.0], [0.0, 2.5], [3.0, 1.0]];
        assert!(matches!(
            Pca::params(3).fit(ok.view()),
            Err(DecompError::TooManyComponents { max: 2, .. })
        ));
        assert!(matches!(
            Pca::params(0).fit(ok.view()),
            Err(DecompError::InvalidParameter { .. })
        ));
        let pca = Pca::params(1).fit(ok.view()).unwrap();
        assert!(matches!(
            pca.transform(array![[1.0]].view()),
            Err(DecompError::ShapeMismatch { .. })
        ));
        for fraction in [0.0, 1.5] {
            let e = pca.components_for(fraction).unwrap_err();
            assert!(
                matches!(&e, DecompError::InvalidParameter { name: "fraction", value, .. }
                    if *value == fraction.to_string()),
                "{e:?}"
            );
        }
        let wide = array![[1.0, 2.0, 3.0]];
        let blocks = [ok.view(), wide.view()];
        assert!(matches!(
            Pca::params(1).fit_stacked(&blocks),
            Err(DecompError::ShapeMismatch { .. })
        ));
    }
}
