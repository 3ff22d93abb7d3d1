//! Per-feature standardisation (zero mean, unit variance), fitted on a training fold and applied to its test fold.

use ndarray::{Array1, Array2, ArrayView1, ArrayView2, Axis};

use crate::check;
use crate::error::{EvalError, Result};

/// Per-column mean and scale of a training matrix, as scikit-learn's `StandardScaler`: the population standard
/// deviation (divisor n), and scale 1 for a constant column so that it maps to 0 instead of NaN.
///
/// A column counts as constant when its standard deviation is below 10·ε·max(|mean|, ε) — the rounding noise of
/// the mean of equal values — so that a column equal up to rounding does not blow up to ±1.
#[derive(Debug, Clone, PartialEq)]
pub struct Standardizer {
    mean: Array1<f64>,
    scale: Array1<f64>,
}

impl Standardizer {
    /// Fits the per-column mean and scale of `x` (`n_samples × n_features`, rows are samples).
    ///
    /// # Errors
    /// [`crate::EvalError::Empty`] for no rows or no columns, [`crate::EvalError::NonFinite`] for NaN or ±∞,
    /// [`crate::EvalError::ColumnOverflow`] when a column's mean or standard deviation overflows.
    pub fn fit(x: ArrayView2<'_, f64>) -> Result<Standardizer> {
        check::finite_matrix(x, "features to standardise")?;
        let n = x.nrows() as f64;
        let mean = x.sum_axis(Axis(0)) / n;
        let scale = x
            .axis_iter(Axis(1))
            .zip(mean.iter())
            .map(|(col, &m)| {
                let var = col.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / n;
                let sd = var.sqrt();
                if sd < 10.0 * f64::EPSILON * m.abs().max(f64::EPSILON) {
                    1.0
                } else {
                    sd
                }
            })
            .collect::<Array1<f64>>();
        // Finite features can still overflow here (values near 1e300 square to infinity); a NaN or infinite
        // mean or scale would map every value to 0 or NaN without a word.
        for (col, (&m, &s)) in mean.iter().zip(&scale).enumerate() {
            if let Some(value) = [m, s].into_iter().find(|v| !v.is_finite()) {
                return Err(EvalError::ColumnOverflow { col, value });
            }
        }
        Ok(Standardizer { mean, scale })
    }

    /// The column means (length `n_features`).
    pub fn mean(&self) -> ArrayView1<'_, f64> {
        self.mean.view()
    }

    /// The column scales (length `n_features`; 1 for constant columns).
    pub fn scale(&self) -> ArrayView1<'_, f64> {
        self.scale.view()
    }

    /// (x − mean) / scale, column by column, for `x` of `n × n_features`.
    ///
    /// # Errors
    /// [`crate::EvalError::ShapeMismatch`] for a wrong column count, [`crate::EvalError::Empty`],
    /// [`crate::EvalError::NonFinite`].
    pub fn transform(&self, x: ArrayView2<'_, f64>) -> Result<Array2<f64>> {
        check::query_matrix(x, self.mean.len())?;
        Ok((&x - &self.mean) / &self.scale)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::array;

    #[test]
    fn columns_get_zero_mean_unit_variance_and_constants_map_to_zero() {
        let x = array![[1.0, 5.0, 0.1], [3.0, 5.0, 0.1], [5.0, 5.0, 0.1]];
        let s = Standardizer::fit(x.view()).unwrap();
        let z = s.transform(x.view()).unwrap();
        let sd = (8.0f64 / 3.0).sqrt();
        for (got, want) in z.column(0).iter().zip([-2.0 / sd, 0.0, 2.0 / sd]) {
            approx::assert_abs_diff_eq!(*got, want, epsilon = 1e-15);
        }
        assert!(z.column(1).iter().all(|&v| v == 0.0));
        assert!(z.column(2).iter().all(|v| v.abs() < 1e-15));
    }
}
