//! Kernel functions and the row cache of the SMO solver's Q matrix.

// A dense numeric kernel: the cache and the kernel matrices index rows (< n) and entries (< n²) within the
// shapes fixed in `QRows::new`; iterators would obscure the libsvm correspondence (see the crate docs).
#![allow(clippy::indexing_slicing)]

use std::collections::VecDeque;

use ndarray::{Array2, ArrayView2};

use crate::error::{EvalError, Result};

/// How the Gaussian kernel's γ is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Gamma {
    /// scikit-learn's `gamma='scale'`: 1 / (n_features · Var(X)) over all entries of the (standardised) training
    /// matrix, or 1 when that variance is 0. After standardisation with no constant feature, Var(X) = 1 and
    /// γ = 1 / n_features. Var(X) is summed as NumPy's `X.var()` sums it (pairwise), so that γ rounds as
    /// scikit-learn's does.
    Scale,
    /// A fixed γ > 0.
    Value(f64),
}

/// A kernel K(u, v) on feature rows.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Kernel {
    /// u · v.
    Linear,
    /// (γ u·v + coef0)^degree; the paper's quadratic and cubic kernels are γ = 1, coef0 = 1, degree 2 and 3.
    Polynomial {
        /// The exponent, ≥ 1.
        degree: u32,
        /// The scale of the dot product, > 0.
        gamma: f64,
        /// The constant term, finite.
        coef0: f64,
    },
    /// exp(−γ ‖u − v‖²).
    Gaussian {
        /// How γ is chosen.
        gamma: Gamma,
    },
}

impl Kernel {
    /// The paper's quadratic kernel (1 + u·v)².
    pub fn quadratic() -> Kernel {
        Kernel::Polynomial {
            degree: 2,
            gamma: 1.0,
            coef0: 1.0,
        }
    }

    /// The paper's cubic kernel (1 + u·v)³.
    pub fn cubic() -> Kernel {
        Kernel::Polynomial {
            degree: 3,
            gamma: 1.0,
            coef0: 1.0,
        }
    }

    /// The Gaussian kernel with γ = [`Gamma::Scale`] (1 / n_features on standardised data).
    pub fn gaussian() -> Kernel {
        Kernel::Gaussian {
            gamma: Gamma::Scale,
        }
    }

    /// Checks the kernel's own parameters.
    pub(crate) fn check(&self) -> Result<()> {
        match *self {
            Kernel::Linear => Ok(()),
            Kernel::Polynomial {
                degree,
                gamma,
                coef0,
            } => {
                // `as i32` in `resolve` would wrap a larger degree to a negative exponent.
                if degree == 0 || i32::try_from(degree).is_err() {
                    return Err(EvalError::InvalidDegree { degree });
                }
                positive("gamma", gamma)?;
                if !coef0.is_finite() {
                    return Err(EvalError::InvalidParameter {
                        name: "coef0",
                        expected: "finite",
                        value: coef0,
                    });
                }
                Ok(())
            }
            Kernel::Gaussian {
                gamma: Gamma::Value(g),
            } => positive("gamma", g),
            Kernel::Gaussian {
                gamma: Gamma::Scale,
            } => Ok(()),
        }
    }

    /// The kernel with γ resolved on the (standardised) training matrix `x`.
    pub(crate) fn resolve(&self, x: ArrayView2<'_, f64>) -> Resolved {
        match *self {
            Kernel::Linear => Resolved::Linear,
            Kernel::Polynomial {
                degree,
                gamma,
                coef0,
            } => Resolved::Polynomial {
                degree: degree as i32,
                gamma,
                coef0,
            },
            Kernel::Gaussian {
                gamma: Gamma::Value(gamma),
            } => Resolved::Gaussian { gamma },
            Kernel::Gaussian {
                gamma: Gamma::Scale,
            } => {
                // NumPy's `X.var()` (which scikit-learn's 'scale' calls): row-major entries, mean and mean
                // squared deviation both by NumPy's pairwise summation, whose rounding this reproduces; a
                // naive running sum of the ~10⁶ entries of a fold's matrix is some 10⁻¹⁴ off, and a γ that is
                // off by that much flips the f32 rounding of some libsvm-cached kernel values.
                let entries: Vec<f64> = x.iter().copied().collect();
                let n = entries.len() as f64;
                let mean = pairwise_sum(&entries) / n;
                let deviations: Vec<f64> =
                    entries.iter().map(|v| (v - mean) * (v - mean)).collect();
                let var = pairwise_sum(&deviations) / n;
                let gamma = if var > 0.0 {
                    1.0 / (x.ncols() as f64 * var)
                } else {
                    1.0
                };
                Resolved::Gaussian { gamma }
            }
        }
    }
}

/// NumPy's pairwise summation (`pairwise_sum` in its `loops_utils.h.src`, used by `np.add.reduce` on a
/// contiguous array): below 8 terms a running sum; up to 128, eight interleaved running sums combined as
/// ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7)) and then the tail added; above that, the halves split at a
/// multiple of 8 and summed recursively. Its error grows as O(log n) instead of a running sum's O(n).
fn pairwise_sum(v: &[f64]) -> f64 {
    const BLOCK: usize = 128;
    let n = v.len();
    if n < 8 {
        v.iter().fold(0.0, |acc, &x| acc + x)
    } else if n <= BLOCK {
        let mut r = [0.0; 8];
        r.copy_from_slice(&v[..8]);
        let whole = n - n % 8;
        for chunk in v[8..whole].chunks_exact(8) {
            for (acc, &x) in r.iter_mut().zip(chunk) {
                *acc += x;
            }
        }
        let head = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
        v[whole..].iter().fold(head, |acc, &x| acc + x)
    } else {
        let half = n / 2;
        let split = half - half % 8;
        pairwise_sum(&v[..split]) + pairwise_sum(&v[split..])
    }
}

pub(crate) fn positive(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(EvalError::InvalidParameter {
            name,
            expected: "finite and > 0",
            value,
        })
    }
}

/// A kernel whose γ is a number.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Resolved {
    Linear,
    Polynomial { degree: i32, gamma: f64, coef0: f64 },
    Gaussian { gamma: f64 },
}

impl Resolved {
    /// K from the dot product u·v and the squared norms ‖u‖², ‖v‖² (the Gaussian's ‖u − v‖² = ‖u‖² + ‖v‖² −
    /// 2u·v, as libsvm computes it in training; clamped at 0 against rounding).
    fn of_dot(self, dot: f64, sq_a: f64, sq_b: f64) -> f64 {
        match self {
            Resolved::Linear => dot,
            Resolved::Polynomial {
                degree,
                gamma,
                coef0,
            } => (gamma * dot + coef0).powi(degree),
            Resolved::Gaussian { gamma } => (-gamma * (sq_a + sq_b - 2.0 * dot).max(0.0)).exp(),
        }
    }

    /// K(a_i, b_j) for all rows: an `a.nrows() × b.nrows()` matrix from one matrix product, which is what
    /// makes a kernel row cheap on long feature vectors (thousands of columns for flattened cycles).
    pub(crate) fn matrix(self, a: ArrayView2<'_, f64>, b: ArrayView2<'_, f64>) -> Array2<f64> {
        let mut k = a.dot(&b.t());
        let sq = |m: ArrayView2<'_, f64>| -> Vec<f64> {
            m.rows().into_iter().map(|r| r.dot(&r)).collect()
        };
        let (sq_a, sq_b) = match self {
            Resolved::Gaussian { .. } => (sq(a), sq(b)),
            _ => (vec![0.0; a.nrows()], vec![0.0; b.nrows()]),
        };
        for ((i, j), v) in k.indexed_iter_mut() {
            *v = self.of_dot(*v, sq_a[i], sq_b[j]);
        }
        k
    }

    /// K(x_i, x_i) where it does not depend on x_i: the Gaussian's 1. libsvm computes the training kernel as
    /// exp(−γ(‖x_i‖² + ‖x_j‖² − 2 x_i·x_j)) with ‖x_i‖² from the same dot product, so for i = j the exponent is
    /// exactly 0 however the dot rounds; our squared norms and the matrix product sum in different orders, and
    /// their difference (up to ~1e-12 on thousands of standardised columns) would otherwise leave K_ii a few
    /// ulps below 1, which moves libsvm's f64 diagonal QD and so the solver's path.
    fn exact_self(self) -> Option<f64> {
        match self {
            Resolved::Gaussian { .. } => Some(1.0),
            Resolved::Linear | Resolved::Polynomial { .. } => None,
        }
    }

    /// Checks that no kernel value involving a row of `x` can overflow: a bound on |K(u, ·)| from the row's
    /// squared norm must be finite. By Cauchy-Schwarz |u·v| ≤ max(‖u‖², ‖v‖²), so for rows that pass
    /// |K_linear| ≤ max ‖·‖², |K_poly| ≤ max (γ‖·‖² + |coef0|)^degree, and the Gaussian's
    /// ‖u‖² + ‖v‖² − 2u·v ≤ 4 max ‖·‖² (where an overflow would be clamped to K = 1 without a trace).
    ///
    /// # Errors
    /// [`EvalError::Overflow`] naming the first row whose bound is not finite.
    pub(crate) fn check_rows(self, x: ArrayView2<'_, f64>, what: &'static str) -> Result<()> {
        for (row, r) in x.rows().into_iter().enumerate() {
            let sq = r.dot(&r);
            let bound = match self {
                Resolved::Linear => sq,
                Resolved::Polynomial {
                    degree,
                    gamma,
                    coef0,
                } => (gamma * sq + coef0.abs()).powi(degree),
                Resolved::Gaussian { .. } => 4.0 * sq,
            };
            if !bound.is_finite() {
                return Err(EvalError::Overflow {
                    what,
                    row,
                    value: bound,
                });
            }
        }
        Ok(())
    }

    /// γ of the Gaussian kernel, `None` for the others.
    pub(crate) fn gamma(self) -> Option<f64> {
        match self {
            Resolved::Gaussian { gamma } => Some(gamma),
            _ => None,
        }
    }
}

/// Rows of Q_ij = y_i y_j K(x_i, x_j): the whole matrix from one product when it fits the byte budget (the
/// usual case: a fold's training set has hundreds of cycles), otherwise rows computed on demand and kept
/// first-in-first-out within the budget, as libsvm's cache (whose eviction order changes speed, never results).
pub(crate) struct QRows<'a> {
    x: ArrayView2<'a, f64>,
    y: &'a [f64],
    kernel: Resolved,
    storage: Storage,
    diagonal: Vec<f64>,
    single: bool,
}

enum Storage {
    /// All of Q, row-major (`n` rows of `n`).
    Full(Vec<f64>),
    Rows {
        rows: Vec<Option<Vec<f64>>>,
        fifo: VecDeque<usize>,
        capacity: usize,
    },
}

impl<'a> QRows<'a> {
    /// With `single`, entries are rounded to f32, as libsvm's `Qfloat` cache stores them.
    pub(crate) fn new(
        x: ArrayView2<'a, f64>,
        y: &'a [f64],
        kernel: Resolved,
        cache_bytes: usize,
        single: bool,
    ) -> Self {
        let n = x.nrows();
        let round = |v: f64| if single { v as f32 as f64 } else { v };
        let (storage, diagonal) = if n.saturating_mul(n).saturating_mul(8) <= cache_bytes {
            let mut k = kernel.matrix(x, x);
            if let Some(v) = kernel.exact_self() {
                k.diag_mut().fill(v);
            }
            // libsvm keeps the diagonal in f64 (QD) while the rows are Qfloat.
            let diagonal = k.diag().to_vec();
            // `indexed_iter` walks in logical row-major order whatever the product's memory layout.
            let q = k
                .indexed_iter()
                .map(|((i, j), &v)| round(y[i] * y[j] * v))
                .collect();
            (Storage::Full(q), diagonal)
        } else {
            let diagonal = (0..n)
                .map(|i| {
                    kernel.exact_self().unwrap_or_else(|| {
                        let r = x.slice(ndarray::s![i..i + 1, ..]);
                        kernel.matrix(r, r)[[0, 0]]
                    })
                })
                .collect();
            // Two rows must fit at once: the SMO update reads the rows of both working-set indices.
            let capacity = (cache_bytes / (8 * n.max(1))).max(2);
            let storage = Storage::Rows {
                rows: vec![None; n],
                fifo: VecDeque::new(),
                capacity,
            };
            (storage, diagonal)
        };
        QRows {
            x,
            y,
            kernel,
            storage,
            diagonal,
            single,
        }
    }

    /// K(x_i, x_i) (equal to Q_ii, since y_i² = 1).
    pub(crate) fn diagonal(&self) -> &[f64] {
        &self.diagonal
    }

    /// Makes row i resident without evicting row `keep`.
    pub(crate) fn ensure(&mut self, i: usize, keep: usize) {
        let Storage::Rows {
            rows,
            fifo,
            capacity,
        } = &mut self.storage
        else {
            return;
        };
        if rows[i].is_some() {
            return;
        }
        if fifo.len() >= *capacity
            && let Some(pos) = fifo.iter().position(|&r| r != keep)
            && let Some(old) = fifo.remove(pos)
        {
            rows[old] = None;
        }
        let mut k = self
            .kernel
            .matrix(self.x.slice(ndarray::s![i..i + 1, ..]), self.x);
        if let Some(v) = self.kernel.exact_self() {
            k[[0, i]] = v;
        }
        let yi = self.y[i];
        let single = self.single;
        let row = k
            .iter()
            .zip(self.y)
            .map(|(&v, &yt)| {
                let q = yi * yt * v;
                if single { q as f32 as f64 } else { q }
            })
            .collect();
        rows[i] = Some(row);
        fifo.push_back(i);
    }

    /// Row i of Q.
    ///
    /// # Panics
    /// If row i was not made resident by [`QRows::ensure`] (an internal contract of the solver).
    pub(crate) fn row(&self, i: usize) -> &[f64] {
        match &self.storage {
            Storage::Full(q) => {
                let n = self.diagonal.len();
                &q[i * n..(i + 1) * n]
            }
            // The solver calls `ensure` for every row it reads, two lines before; a Result here would only
            // move this check into the SMO update, and a fallback row would be a silently wrong answer.
            #[allow(clippy::expect_used)]
            Storage::Rows { rows, .. } => rows[i]
                .as_deref()
                .expect("QRows::ensure must precede QRows::row"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::Array2;

    /// Deterministic rows with ~1600 columns of mixed sign and size, like standardised flattened cycles.
    fn long_rows(n: usize, d: usize) -> Array2<f64> {
        Array2::from_shape_fn((n, d), |(i, j)| {
            ((i * 7919 + j * 104_729) as f64 * 0.618_033_988_7).sin()
                * (1.0 + (j % 11) as f64 * 0.3)
        })
    }

    /// The sum of `v` accurate to ~1 ulp (Neumaier's compensated summation), as the reference.
    fn compensated_sum(v: &[f64]) -> f64 {
        let (mut sum, mut carry) = (0.0f64, 0.0f64);
        for &x in v {
            let t = sum + x;
            carry += if sum.abs() >= x.abs() {
                (sum - t) + x
            } else {
                (x - t) + sum
            };
            sum = t;
        }
        sum + carry
    }

    #[test]
    fn gaussian_diagonal_is_exactly_one_in_both_cache_layouts() {
        let x = long_rows(40, 1600);
        let y: Vec<f64> = (0..40)
            .map(|i| if i % 3 == 0 { 1.0 } else { -1.0 })
            .collect();
        let kernel = Resolved::Gaussian {
            gamma: 1.0 / 1600.0,
        };
        // The precondition that makes this test able to fail: the literal expansion misses 1 on this data.
        let literal = kernel.matrix(x.view(), x.view());
        assert!(literal.diag().iter().any(|&v| v != 1.0));
        for (bytes, single) in [
            (1 << 20, false),
            (1 << 20, true),
            (2048, false),
            (2048, true),
        ] {
            let mut q = QRows::new(x.view(), &y, kernel, bytes, single);
            assert!(q.diagonal().iter().all(|&v| v == 1.0));
            for i in 0..40 {
                q.ensure(i, i);
                assert_eq!(q.row(i)[i], 1.0, "row {i}, {bytes} bytes, single {single}");
            }
        }
    }

    #[test]
    fn pairwise_sum_is_a_running_sum_below_eight_terms_and_accurate_above() {
        let short = [0.1, 0.2, 0.3, 1e16, -1e16, 0.7, 0.4];
        assert_eq!(pairwise_sum(&short), short.iter().fold(0.0, |a, &b| a + b));
        for n in [8, 9, 127, 128, 129, 1000, 100_003] {
            let v: Vec<f64> = (0..n)
                .map(|i| (i as f64 * 0.37).sin() * 1e3 + 0.1)
                .collect();
            let exact = compensated_sum(&v);
            let scale: f64 = v.iter().map(|x| x.abs()).sum();
            // Pairwise summation's bound: ε · (8 + ⌈log₂(n/8)⌉) · Σ|v|.
            let bound = f64::EPSILON * (8.0 + (n as f64 / 8.0).log2().ceil()) * scale;
            assert!((pairwise_sum(&v) - exact).abs() <= bound, "n = {n}");
        }
    }

    /// On ~10⁵ standardised entries, γ = 1 / (d · Var) is within pairwise summation's error of the exact value;
    /// a running sum was some 10⁻¹⁴ off on real folds, far outside this.
    #[test]
    fn scale_gamma_is_as_accurate_as_numpy_var() {
        let x = long_rows(300, 1600);
        let n = x.nrows() as f64;
        let mean = x.sum_axis(ndarray::Axis(0)) / n;
        let sd = x.var_axis(ndarray::Axis(0), 0.0).mapv(f64::sqrt);
        let z = (&x - &mean) / &sd;
        let entries: Vec<f64> = z.iter().copied().collect();
        let m = compensated_sum(&entries) / entries.len() as f64;
        let dev: Vec<f64> = entries.iter().map(|v| (v - m) * (v - m)).collect();
        let want = 1.0 / (1600.0 * (compensated_sum(&dev) / entries.len() as f64));
        let got = Kernel::gaussian().resolve(z.view()).gamma().unwrap();
        let levels = (entries.len() as f64 / 8.0).log2().ceil();
        assert!(
            ((got - want) / want).abs() <= 2.0 * levels * f64::EPSILON,
            "{got:e} vs {want:e}"
        );
    }
}
