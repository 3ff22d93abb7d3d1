//! Support-vector classification on standardised features (§7, Table 3): C-SVC with the linear, quadratic,
//! cubic and Gaussian kernels, binary or one-vs-one multi-class.

mod kernel;
mod smo;

use ndarray::{Array1, Array2, ArrayView2, Axis};
use rayon::prelude::*;

use crate::check;
use crate::error::{EvalError, Result};
use crate::standardize::Standardizer;

pub use kernel::{Gamma, Kernel};
use kernel::{Resolved, positive};

/// Parameters of an [`Svm`]; build with [`Svm::params`], check with [`SvmParams::check`], fit
/// with [`ValidSvmParams::fit`] (or both at once with [`SvmParams::fit`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SvmParams {
    kernel: Kernel,
    c: f64,
    tol: f64,
    max_iter: Option<usize>,
    cache_bytes: usize,
    single_precision_cache: bool,
    standardize: bool,
}

checked_params! {
    /// [`SvmParams`] that [`SvmParams::check`] accepted: fits an [`Svm`] with [`ValidSvmParams::fit`].
    ValidSvmParams(SvmParams)
}

/// How the solve of one binary machine ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub struct SolverReport {
    /// The pair's first (smaller) class.
    pub first: usize,
    /// The pair's second class.
    pub second: usize,
    /// SMO iterations run.
    pub iterations: usize,
    /// Whether the KKT violation fell below the tolerance (otherwise the iteration cap stopped it, and the
    /// machine is used as it stands, as libsvm does).
    pub converged: bool,
    /// Number of support vectors (α_i > 0).
    pub n_support: usize,
}

/// One binary machine: decision(x) = Σ coef_i K(sv_i, x) − ρ, positive for `first`.
#[derive(Debug, Clone)]
struct Machine {
    first: usize,
    second: usize,
    support: Array2<f64>,
    coef: Array1<f64>,
    rho: f64,
}

/// A fitted support-vector classifier: the training standardisation, the kernel with its γ resolved, and one
/// machine per pair of classes (one in total for two classes).
///
/// Labels are predicted as libsvm does: each pair's machine votes, the class with most votes wins and a tie
/// goes to the smaller label; a decision value of exactly 0 votes for the pair's second class.
#[derive(Debug, Clone)]
pub struct Svm {
    standardizer: Option<Standardizer>,
    n_features: usize,
    kernel: Resolved,
    classes: Vec<usize>,
    machines: Vec<Machine>,
    reports: Vec<SolverReport>,
}

impl Svm {
    /// Parameters for a C-SVC with the given kernel; every other setting has a documented default.
    pub fn params(kernel: Kernel) -> SvmParams {
        SvmParams {
            kernel,
            c: 1.0,
            tol: 1e-3,
            max_iter: None,
            cache_bytes: 200 << 20,
            single_precision_cache: false,
            standardize: true,
        }
    }

    /// The distinct training labels, ascending.
    pub fn classes(&self) -> &[usize] {
        &self.classes
    }

    /// The Gaussian kernel's γ as used (resolved from [`Gamma::Scale`] on the training data); `None` for the
    /// other kernels.
    pub fn gamma(&self) -> Option<f64> {
        self.kernel.gamma()
    }

    /// One report per binary machine, pairs in lexicographic order of (first, second) class.
    pub fn reports(&self) -> &[SolverReport] {
        &self.reports
    }

    /// Decision values: `n_query × n_pairs`, one column per pair of classes in the order of [`Svm::reports`];
    /// positive means the pair's second (larger) class, as scikit-learn's binary `decision_function`.
    ///
    /// `x` is `n_query × n_features`, in the original (unstandardised) units.
    ///
    /// # Errors
    /// [`EvalError::Empty`], [`EvalError::ShapeMismatch`] (column count), [`EvalError::NonFinite`];
    /// [`EvalError::Overflow`] when a query row's kernel values or a decision value would overflow.
    pub fn decision_function(&self, x: ArrayView2<'_, f64>) -> Result<Array2<f64>> {
        Ok(self.raw_decisions(x)?.mapv(|v| -v))
    }

    /// The predicted label of each query row (`n_query × n_features`, original units).
    ///
    /// # Errors
    /// As [`Svm::decision_function`].
    pub fn predict(&self, x: ArrayView2<'_, f64>) -> Result<Vec<usize>> {
        let raw = self.raw_decisions(x)?;
        raw.rows()
            .into_iter()
            .map(|row| {
                let mut votes = vec![0usize; self.classes.len()];
                for (m, &d) in self.machines.iter().zip(row) {
                    let winner = if d > 0.0 { m.first } else { m.second };
                    if let Some(v) = self
                        .classes
                        .binary_search(&winner)
                        .ok()
                        .and_then(|pos| votes.get_mut(pos))
                    {
                        *v += 1;
                    }
                }
                // The first class with the most votes: the smaller label wins a tie.
                self.classes
                    .iter()
                    .zip(&votes)
                    .reduce(|best, c| if c.1 > best.1 { c } else { best })
                    .map(|(&class, _)| class)
                    .ok_or(EvalError::Empty {
                        what: "SVM classes",
                    })
            })
            .collect()
    }

    /// libsvm's decision values Σ coef_i K(sv_i, x) − ρ (positive for a pair's first class), `n_query × n_pairs`.
    fn raw_decisions(&self, x: ArrayView2<'_, f64>) -> Result<Array2<f64>> {
        let z = match &self.standardizer {
            Some(s) => s.transform(x)?,
            None => {
                check::query_matrix(x, self.n_features)?;
                x.to_owned()
            }
        };
        self.kernel
            .check_rows(z.view(), "kernel bound of query features")?;
        let columns: Vec<Vec<f64>> = self
            .machines
            .par_iter()
            .map(|m| {
                let k = self.kernel.matrix(z.view(), m.support.view());
                k.dot(&m.coef).iter().map(|v| v - m.rho).collect()
            })
            .collect();
        let mut out = Array2::zeros((z.nrows(), self.machines.len()));
        for (mut to, from) in out.columns_mut().into_iter().zip(columns) {
            to.iter_mut().zip(from).for_each(|(t, d)| *t = d);
        }
        // Bounded kernel values can still sum past f64::MAX with a huge C; a NaN decision would vote silently.
        if let Some(((row, _), &value)) = out.indexed_iter().find(|(_, d)| !d.is_finite()) {
            return Err(EvalError::Overflow {
                what: "SVM decision values",
                row,
                value,
            });
        }
        Ok(out)
    }
}

impl SvmParams {
    /// Sets the box constraint C > 0. Default: 1 (scikit-learn's and libsvm's).
    pub fn c(mut self, c: f64) -> Self {
        self.c = c;
        self
    }

    /// Sets the stopping tolerance on the maximal KKT violation, > 0. Default: 1e-3 (libsvm's `eps`,
    /// scikit-learn's `tol`).
    pub fn tol(mut self, tol: f64) -> Self {
        self.tol = tol;
        self
    }

    /// Caps the SMO iterations per binary machine. Default: `None`, i.e. libsvm's max(10⁷, 100·n).
    pub fn max_iter(mut self, max_iter: Option<usize>) -> Self {
        self.max_iter = max_iter;
        self
    }

    /// Sets the kernel-row cache budget in bytes (speed only, never results). Default: 200 MiB (scikit-learn's
    /// `cache_size`).
    pub fn cache_bytes(mut self, bytes: usize) -> Self {
        self.cache_bytes = bytes;
        self
    }

    /// Rounds the cached kernel values to f32, as libsvm (and so scikit-learn) does. Default: `false`, full f64.
    ///
    /// libsvm's rounding moves the SMO iterates by ~1e-7 relative, which near the 1e-3 stopping tolerance can
    /// end a solve at a slightly different point; with this set, the solver takes `SVC(shrinking=False)`'s
    /// path and decision values match within ~1e-14 for all four kernels (checked by
    /// `peers/sklearn_baselines.py`, on real exported cycle features too). Use it to reproduce scikit-learn,
    /// not for accuracy.
    ///
    /// What the match rests on, and why it is not bit-for-bit:
    /// - the f64 parts of libsvm's solve are reproduced exactly where libsvm's own arithmetic makes them
    ///   exact: the Gaussian's K(x_i, x_i) (its diagonal QD) is exactly 1, and γ for [`Gamma::Scale`] rounds
    ///   as NumPy's `X.var()` does;
    /// - the other kernel values cannot be bit-identical: scikit-learn's libsvm computes every dot product
    ///   with BLAS `ddot` (OpenBLAS, whose SIMD kernel and so summation order is chosen for the CPU at run
    ///   time), we with one matrix product; the two differ by up to ~3e-15 relative (measured on a real fold
    ///   of 1596 features, a third of the entries bit-identical). The f32 rounding of the cache absorbs that
    ///   unless an f64 value lies that close to an f32 rounding midpoint (chance ~7e-8 per entry, none among
    ///   that fold's 114 244), and the decision values then differ by the f64 rounding of Σ coef_i K(sv_i, x)
    ///   alone (libsvm also sums ‖x − sv‖² directly at prediction, we expand it).
    pub fn single_precision_cache(mut self, single: bool) -> Self {
        self.single_precision_cache = single;
        self
    }

    /// Whether features are standardised on the training set before the kernel. Default: `true` (METHOD §7).
    pub fn standardize(mut self, standardize: bool) -> Self {
        self.standardize = standardize;
        self
    }

    /// The kernel.
    pub fn kernel(&self) -> Kernel {
        self.kernel
    }

    /// Checks the parameters.
    ///
    /// # Errors
    /// [`EvalError::InvalidParameter`] for C, tol or a kernel γ that is not finite and > 0, or a non-finite
    /// coef0; [`EvalError::InvalidDegree`] for degree 0 or above `i32::MAX`; [`EvalError::InvalidParameter`] for `max_iter` = 0.
    pub fn check(self) -> Result<ValidSvmParams> {
        positive("c", self.c)?;
        positive("tol", self.tol)?;
        if self.max_iter == Some(0) {
            return Err(EvalError::InvalidParameter {
                name: "max_iter",
                expected: "at least 1",
                value: 0.0,
            });
        }
        self.kernel.check()?;
        Ok(ValidSvmParams(self))
    }

    /// Checks the parameters, then fits: [`SvmParams::check`] and [`ValidSvmParams::fit`].
    ///
    /// # Errors
    /// As those two.
    pub fn fit(&self, x: ArrayView2<'_, f64>, labels: &[usize]) -> Result<Svm> {
        self.clone().check()?.fit(x, labels)
    }

    fn fit_pair(
        &self,
        z: ArrayView2<'_, f64>,
        labels: &[usize],
        kernel: Resolved,
        first: usize,
        second: usize,
    ) -> (Machine, SolverReport) {
        let of = |class: usize| {
            labels
                .iter()
                .enumerate()
                .filter(move |&(_, &l)| l == class)
                .map(|(i, _)| i)
        };
        let rows: Vec<usize> = of(first).chain(of(second)).collect();
        let sub = z.select(Axis(0), &rows);
        let n_first = of(first).count();
        let y: Vec<f64> = (0..rows.len())
            .map(|t| if t < n_first { 1.0 } else { -1.0 })
            .collect();
        let n = rows.len();
        let settings = smo::Settings {
            c: self.c,
            tol: self.tol,
            max_iter: self
                .max_iter
                .unwrap_or(10_000_000usize.max(n.saturating_mul(100))),
            cache_bytes: self.cache_bytes,
            single: self.single_precision_cache,
        };
        let sol = smo::solve(sub.view(), &y, kernel, &settings);
        let (sv, coef): (Vec<usize>, Vec<f64>) = y
            .iter()
            .zip(&sol.alpha)
            .enumerate()
            .filter(|&(_, (_, &alpha))| alpha > 0.0)
            .map(|(t, (&yt, &alpha))| (t, yt * alpha))
            .unzip();
        let machine = Machine {
            first,
            second,
            support: sub.select(Axis(0), &sv),
            coef: Array1::from(coef),
            rho: sol.rho,
        };
        let report = SolverReport {
            first,
            second,
            iterations: sol.iterations,
            converged: sol.converged,
            n_support: sv.len(),
        };
        (machine, report)
    }
}

impl ValidSvmParams {
    /// Trains on `x` (`n_train × n_features`, rows are samples) with `labels[i]` the class of row i: one machine
    /// per pair of classes, trained in parallel with results independent of the thread count.
    ///
    /// Each pair's samples are ordered as libsvm orders them (the smaller class first, each class in input
    /// order, the smaller class as y = +1), so that the solver's path matches scikit-learn's.
    ///
    /// # Errors
    /// [`EvalError::Empty`], [`EvalError::NonFinite`],
    /// [`EvalError::ShapeMismatch`] (one label per row), [`EvalError::SingleClass`];
    /// [`EvalError::ColumnOverflow`] when a feature cannot be standardised, [`EvalError::Overflow`] when a
    /// training row's kernel values could overflow (features too large for the kernel).
    pub fn fit(&self, x: ArrayView2<'_, f64>, labels: &[usize]) -> Result<Svm> {
        let classes = check::training_set(x, labels, "SVM training")?;
        let (standardizer, z) = if self.standardize {
            let s = Standardizer::fit(x)?;
            let z = s.transform(x)?;
            (Some(s), z)
        } else {
            (None, x.to_owned())
        };
        let kernel = self.kernel.resolve(z.view());
        kernel.check_rows(z.view(), "kernel bound of training features")?;
        let pairs: Vec<(usize, usize)> = classes
            .iter()
            .enumerate()
            .flat_map(|(a, &first)| {
                classes
                    .iter()
                    .skip(a + 1)
                    .map(move |&second| (first, second))
            })
            .collect();
        let trained: Vec<(Machine, SolverReport)> = pairs
            .par_iter()
            .map(|&(first, second)| self.fit_pair(z.view(), labels, kernel, first, second))
            .collect();
        let (machines, reports) = trained.into_iter().unzip();
        Ok(Svm {
            standardizer,
            n_features: x.ncols(),
            kernel,
            classes,
            machines,
            reports,
        })
    }
}
