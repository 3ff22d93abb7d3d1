//! Forward selection of regressors by orthogonal least squares (Chen, Cowan & Grant 1991; MATLAB `newrb`).
//!
//! The sweep works on a working copy of the candidate matrix, one contiguous row per candidate. After a
//! candidate is chosen, every remaining candidate is orthogonalised against it (one modified Gram-Schmidt step),
//! so step k costs O(Q·(C − k)) plus O((C − k + Q)·S) for the scores (each candidate's products with the targets
//! are updated, not recomputed), and a run of M steps O(Q·C·M + (C + Q)·M·S) after one O(Q·C·S) product —
//! with the training inputs as candidates (C = Q), O(Q²·M + Q²·S). The MSE after each step comes from a residual that is
//! projected incrementally (O(Q·S) per step), never from a fresh solve; the output weights are solved once at
//! the end, O(Q·M²) ≤ O(Q²·M). Nothing is cubic in Q.
//!
//! With a regularisation λ > 0 the sweep is Chen, Chng & Alkadhimi's regularised OLS (1996): it minimises
//! J = eᵀe + λ·gᵀg, g the weights in the orthogonal basis W = P·A⁻¹ (P the selected columns, A the unit upper
//! triangular Gram-Schmidt factor). A term w then has the weight g_s = (w·d_s)/(w·w + λ) and the regularised
//! error-reduction ratio Σ_s (w·d_s)² / ((w·w + λ)·Σ_s d_s·d_s); the residual loses g·w, so the MSE after each
//! term is the regularised fit's, and the weights on the original columns are θ = A⁻¹·g by back-substitution
//! (A recorded from the sweep's own Gram-Schmidt coefficients, O(C·M) more memory). A free bias is not
//! regularised: it is an unregularised constant term taken before the sweep, that is, candidates and targets
//! are centred first.

// A dense numeric kernel: the forward sweep indexes candidates, samples and outputs within the shapes taken
// at entry (checked by `check_problem`), in Gram-Schmidt's order; iterators would obscure the algebra (see
// the crate docs).
#![allow(clippy::indexing_slicing)]

use ndarray::{Array1, Array2, ArrayView2};
use serde::{Deserialize, Serialize};

use crate::error::{RbfError, Result, check_finite, check_len};
#[cfg(target_arch = "x86_64")]
use crate::kernel::Avx;
use crate::kernel::{Kernels, Portable, axpy, dot};

mod output;

use output::{back_substitute, centre, current_mse, fit_output};

/// Which selection criterion and stopping rule the sweep follows.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum OlsRule {
    /// MATLAB `newrb`: pick the candidate with the largest Σ_s e_s², where e_s = (p·d_s)² / ((d_s·d_s)(p·p)) is
    /// the error-reduction ratio for output s against the raw (uncentred) targets; stop once the MSE of the
    /// least-squares fit (weights and bias) is below `goal`. As in `newrb`, the goal is first checked after the
    /// second neuron: a first neuron is always followed by a second one when the cap allows it.
    Newrb {
        /// Mean squared error goal, over all samples and outputs (the paper's η).
        goal: f64,
    },
    /// Chen, Cowan & Grant (1991): pick the candidate with the largest error-reduction ratio
    /// err = Σ_s (w·d_s)² / (w·w) / Σ_s (d_s·d_s) (the share of target energy it explains, summed over outputs);
    /// stop as soon as 1 − Σ err < `rho`.
    Chen {
        /// Tolerance ρ on the unexplained share of target energy.
        rho: f64,
    },
}

/// Why a forward selection stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum StopReason {
    /// The rule's target was met: the MSE fell below the goal (newrb) or 1 − Σ err fell below ρ (Chen).
    Goal,
    /// The neuron cap, smaller than the number of candidates, was reached.
    MaxNeurons,
    /// Every candidate was used.
    Exhausted,
    /// Every remaining candidate's orthogonalised column was ~0: it would bring no new direction (for instance a
    /// duplicate of a chosen centre), so none was added.
    NoNewDirection,
    /// Not trained: a constant network built by [`crate::RbfNetwork::constant`].
    Constant,
}

/// Options of [`forward_ols`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OlsOptions {
    /// Selection criterion and stopping rule.
    pub rule: OlsRule,
    /// At most this many terms; `None` allows every candidate.
    pub max_terms: Option<usize>,
    /// Fit a free constant term (the network's bias) beside the selected columns, as `newrb` does. Without
    /// regularisation it takes no part in the selection, only in the fit and its MSE; with λ > 0 it is an
    /// unregularised first term, so the selection works on centred candidates and targets.
    pub free_bias: bool,
    /// A candidate whose orthogonalised column keeps less than this fraction of its original norm brings no new
    /// direction and is never selected.
    pub min_direction: f64,
    /// Regularisation λ ≥ 0 of Chen, Chng & Alkadhimi's regularised OLS (see the module docs): the sweep
    /// minimises eᵀe + λ·gᵀg. At 0 (the default) the sweep, its scores and its minimum-norm least-squares weights
    /// are exactly those of plain OLS. With λ > 0 and `free_bias`, the bias is an unregularised constant term
    /// taken first (candidates and targets are centred before the sweep; its share of the energy counts in
    /// Chen's Σ err), so even a tiny λ may select differently from λ = 0, where `newrb` leaves the bias out of
    /// the selection.
    pub regularization: f64,
}

impl OlsOptions {
    /// Options for `rule`, with no cap, no free bias, the default new-direction tolerance
    /// ([`DEFAULT_MIN_DIRECTION`]) and no regularisation (λ = 0).
    pub fn new(rule: OlsRule) -> Self {
        Self {
            rule,
            max_terms: None,
            free_bias: false,
            min_direction: DEFAULT_MIN_DIRECTION,
            regularization: 0.0,
        }
    }
}

/// Default new-direction tolerance, ≈ √ε: a column that keeps less than 1.5·10⁻⁸ of its norm after
/// orthogonalisation is, at double precision, dominated by the rounding of the Gram-Schmidt sweep.
pub const DEFAULT_MIN_DIRECTION: f64 = 1.5e-8;

/// The outcome of a forward selection.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OlsSelection {
    /// Indices of the selected candidates, in the order chosen.
    pub selected: Vec<usize>,
    /// Chen's error-reduction ratio of each selected term (share of the raw target energy it explains; with
    /// λ > 0 the regularised ratio, Σ_s (w·d_s)² / ((w·w + λ)·Σ_s d_s·d_s)).
    pub error_reduction: Vec<f64>,
    /// MSE over all samples and outputs of the least-squares fit (with λ > 0, of the regularised fit) after
    /// each selected term.
    pub mse_after_each: Vec<f64>,
    /// MSE before any term: of the mean (with a free bias) or of zero (without).
    pub initial_mse: f64,
    /// Why the selection stopped.
    pub stop_reason: StopReason,
    /// Minimum-norm least-squares weights of the selected columns (with λ > 0, the regularised weights
    /// θ = A⁻¹·g): one row per selected term (in order), one column per output.
    pub weights: Array2<f64>,
    /// The free constant term per output (zeros without `free_bias`).
    pub bias: Array1<f64>,
}

/// Selects columns of `candidates` (Q × C: rows = samples, columns = candidate regressors) that explain
/// `targets` (Q × S: rows = samples, columns = outputs) by forward orthogonal least squares, and fits their
/// weights by minimum-norm least squares; with `options.regularization` λ > 0, by Chen, Chng & Alkadhimi's
/// regularised OLS instead (see the module docs).
///
/// # Errors
/// Empty matrices, a row-count mismatch, non-finite values, or invalid options
/// ([`RbfError::InvalidGoal`], [`RbfError::InvalidRho`], [`RbfError::InvalidMaxNeurons`],
/// [`RbfError::InvalidTolerance`], [`RbfError::InvalidRegularization`]); [`RbfError::SvdFailed`] if the final
/// fit fails.
pub fn forward_ols(
    candidates: ArrayView2<'_, f64>,
    targets: ArrayView2<'_, f64>,
    options: &OlsOptions,
) -> Result<OlsSelection> {
    check_options(options)?;
    check_problem("candidates", candidates, targets)?;
    run(candidates.t(), targets, options)
}

/// Validates the options once.
pub(crate) fn check_options(options: &OlsOptions) -> Result<()> {
    match options.rule {
        OlsRule::Newrb { goal } if !(goal.is_finite() && goal >= 0.0) => {
            return Err(RbfError::InvalidGoal { goal });
        }
        OlsRule::Chen { rho } if !(0.0..=1.0).contains(&rho) => {
            return Err(RbfError::InvalidRho { rho });
        }
        _ => {}
    }
    if options.max_terms == Some(0) {
        return Err(RbfError::InvalidMaxNeurons { max_neurons: 0 });
    }
    if !(0.0..1.0).contains(&options.min_direction) {
        return Err(RbfError::InvalidTolerance {
            tolerance: options.min_direction,
        });
    }
    let lambda = options.regularization;
    if !(lambda.is_finite() && lambda >= 0.0) {
        return Err(RbfError::InvalidRegularization { lambda });
    }
    Ok(())
}

/// Validates a (samples × something, samples × outputs) pair.
pub(crate) fn check_problem(
    what: &str,
    inputs: ArrayView2<'_, f64>,
    targets: ArrayView2<'_, f64>,
) -> Result<()> {
    for (name, m) in [(what, inputs), ("targets", targets)] {
        if m.is_empty() {
            return Err(RbfError::Empty {
                what: name.to_owned(),
            });
        }
    }
    check_len("targets: rows (samples)", inputs.nrows(), targets.nrows())?;
    check_finite(what, inputs)?;
    check_finite("targets", targets)
}

/// The sweep itself, on validated data. `original` is C × Q: one row per candidate.
pub(crate) fn run(
    original: ArrayView2<'_, f64>,
    targets: ArrayView2<'_, f64>,
    options: &OlsOptions,
) -> Result<OlsSelection> {
    let c = original.nrows();
    let start = Start::new(original, targets, options);
    let cap = options.max_terms.unwrap_or(c);
    let mut one = sweep(original, targets, &start, options, &[cap])?;
    one.pop().ok_or_else(|| RbfError::Empty {
        what: "neuron caps".into(),
    })
}

/// What a sweep over one candidate matrix and one set of targets starts from: the working copies, their norms
/// and the candidates' products with the targets. It depends on the options only through `free_bias`, the
/// new-direction tolerance and whether the sweep is centred (λ > 0 with a free bias), so sweeps for several λ
/// (and every neuron cap) share it; [`Start::serves`] says which.
pub(crate) struct Start {
    free_bias: bool,
    centred: bool,
    min_direction: f64,
    /// The candidates, one contiguous row each (centred when `centred`).
    work: Vec<f64>,
    /// The targets, one contiguous row per output (centred when `centred`).
    tt: Vec<f64>,
    /// d_s·d_s per output of the raw targets, and their sum.
    dd: Vec<f64>,
    energy: f64,
    /// The candidates' squared norms before any centring.
    orig_pp: Vec<f64>,
    /// The means taken out by the centring (empty otherwise).
    p_mean: Vec<f64>,
    d_mean: Vec<f64>,
    /// Chen's Σ err before any term: the constant's share with a centred sweep, else 0.
    err_sum: f64,
    /// The working candidates' squared norms and their products with the working targets (C × S).
    pp: Vec<f64>,
    pd: Vec<f64>,
    /// newrb's unregularised bias column, projected along the sweep.
    ones: Option<Vec<f64>>,
    initial_mse: f64,
}

impl Start {
    /// The starting state for sweeps with `options` (only `free_bias`, `min_direction` and whether λ > 0
    /// matter). Cost O(Q·C·S) for the products, O(Q·C) for the rest.
    pub(crate) fn new(
        original: ArrayView2<'_, f64>,
        targets: ArrayView2<'_, f64>,
        options: &OlsOptions,
    ) -> Self {
        #[cfg(target_arch = "x86_64")]
        if let Some(avx) = Avx::detect() {
            // SAFETY: the CPU supports AVX (an `Avx` exists), the only requirement of `start_avx`.
            return unsafe { start_avx(avx, original, targets, options) };
        }
        Self::with(&Portable, original, targets, options)
    }

    /// [`Start::new`] with the products of `kernels`; always inlined, so that each caller compiles it for its
    /// own features.
    #[inline(always)]
    fn with<K: Kernels>(
        kernels: &K,
        original: ArrayView2<'_, f64>,
        targets: ArrayView2<'_, f64>,
        options: &OlsOptions,
    ) -> Self {
        let q = original.ncols();
        let centred = centred(options);
        // Working copies, one contiguous row per candidate / output.
        let mut work: Vec<f64> = original.iter().copied().collect();
        let mut tt: Vec<f64> = targets.t().iter().copied().collect();
        let dd: Vec<f64> = tt.chunks_exact(q).map(|d| dot(d, d)).collect();
        let energy: f64 = dd.iter().sum();
        let tol2 = options.min_direction * options.min_direction;
        let orig_pp: Vec<f64> = work.chunks_exact(q).map(|p| dot(p, p)).collect();
        // Regularised with a free bias: the constant is the first, unregularised term. Orthogonalising against
        // it centres every candidate and target; the means are the constant's Gram-Schmidt coefficients (a row
        // of A) and its weights. A candidate left ~0 by the centring is a constant: it brings no new direction,
        // and `orig_pp` (the norms before centring) says so.
        let mut p_mean = Vec::new();
        let mut d_mean = Vec::new();
        let mut err_sum = 0.0;
        if centred {
            p_mean = work.chunks_exact_mut(q).map(centre).collect();
            d_mean = tt.chunks_exact_mut(q).map(centre).collect();
            if energy > 0.0 {
                err_sum = d_mean.iter().map(|m| m * m * q as f64).sum::<f64>() / energy;
            }
        }
        let pp: Vec<f64> = work.chunks_exact(q).map(|p| dot(p, p)).collect();
        // p_j·d_s for every candidate and output, kept up to date through the sweep: orthogonalising p_j
        // against w changes it by −α·(w·d_s), so the score of a candidate costs O(S) instead of O(Q·S).
        // Four outputs at a time, each product summed as `dot` sums it.
        let outputs: Vec<&[f64]> = tt.chunks_exact(q).collect();
        let mut pd: Vec<f64> = Vec::with_capacity(original.nrows() * outputs.len());
        for p in work.chunks_exact(q) {
            for d in outputs.chunks(4) {
                if let &[d0, d1, d2, d3] = d {
                    pd.extend(kernels.dots(p, [d0, d1, d2, d3]));
                } else {
                    pd.extend(d.iter().map(|d| dot(p, d)));
                }
            }
        }
        let ones = (options.free_bias && !centred).then(|| vec![1.0; q]);
        // The residual starts as the (working) targets.
        let initial_mse = current_mse(&tt, ones.as_deref(), q, tol2);
        Self {
            free_bias: options.free_bias,
            centred,
            min_direction: options.min_direction,
            work,
            tt,
            dd,
            energy,
            orig_pp,
            p_mean,
            d_mean,
            err_sum,
            pp,
            pd,
            ones,
            initial_mse,
        }
    }

    /// Whether a sweep with `options` may start from here (as if from its own [`Start::new`]).
    pub(crate) fn serves(&self, options: &OlsOptions) -> bool {
        self.free_bias == options.free_bias
            && self.centred == centred(options)
            && self.min_direction.to_bits() == options.min_direction.to_bits()
    }
}

/// [`Start::with`] on AVX registers, compiled for AVX (not FMA): the same bits as the portable code.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn start_avx(
    avx: Avx,
    original: ArrayView2<'_, f64>,
    targets: ArrayView2<'_, f64>,
    options: &OlsOptions,
) -> Start {
    Start::with(&avx, original, targets, options)
}

/// Whether the sweep centres candidates and targets first: regularised, with newrb's free bias.
pub(crate) fn centred(options: &OlsOptions) -> bool {
    options.regularization > 0.0 && options.free_bias
}

/// One forward sweep from `start` (made by [`Start::new`] for `original` and `targets` with options that
/// [`Start::serves`] `options`), up to the largest of `caps`, and the selection each cap gets: selection is
/// nested, so the first M terms do not depend on the cap, and the selection capped at M (`caps` replace
/// `options.max_terms`; each is clamped to C) is the sweep's first M terms, with the stop reason and the
/// output weights (minimum-norm least squares on those M columns, or θ = A⁻¹·g from the first M rows and
/// columns of the factor) of a sweep capped at M — equal to the bit to what [`run`] gives with that cap.
/// If the sweep stops earlier (goal, no new direction), larger caps get the stopped selection. One
/// selection per cap, in the order of `caps`.
pub(crate) fn sweep(
    original: ArrayView2<'_, f64>,
    targets: ArrayView2<'_, f64>,
    start: &Start,
    options: &OlsOptions,
    caps: &[usize],
) -> Result<Vec<OlsSelection>> {
    #[cfg(target_arch = "x86_64")]
    if let Some(avx) = Avx::detect() {
        // SAFETY: the CPU supports AVX (an `Avx` exists), the only requirement of `sweep_avx`.
        return unsafe { sweep_avx(avx, original, targets, start, options, caps) };
    }
    sweep_with(&Portable, original, targets, start, options, caps)
}

/// [`sweep_with`] on AVX registers, compiled for AVX (but not FMA, which would change the rounding): the same
/// operations in the same order, so the same bits.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn sweep_avx(
    avx: Avx,
    original: ArrayView2<'_, f64>,
    targets: ArrayView2<'_, f64>,
    start: &Start,
    options: &OlsOptions,
    caps: &[usize],
) -> Result<Vec<OlsSelection>> {
    sweep_with(&avx, original, targets, start, options, caps)
}

/// [`sweep`] with the candidate updates of `kernels`; always inlined, so that each caller compiles it for its
/// own features.
#[inline(always)]
fn sweep_with<K: Kernels>(
    kernels: &K,
    original: ArrayView2<'_, f64>,
    targets: ArrayView2<'_, f64>,
    start: &Start,
    options: &OlsOptions,
    caps: &[usize],
) -> Result<Vec<OlsSelection>> {
    debug_assert!(start.serves(options));
    let (c, q) = original.dim();
    let s = targets.ncols();
    let lambda = options.regularization;
    let regularised = lambda > 0.0;
    let tt = &start.tt;
    let tol2 = options.min_direction * options.min_direction;
    let mut work = start.work.clone();
    let mut resid = tt.clone();
    let mut pp = start.pp.clone();
    let mut pd = start.pd.clone();
    let mut ones = start.ones.clone();
    let mut err_sum = start.err_sum;
    let mut wd = vec![0.0; s];
    // Per remaining candidate, its coefficient along the newest term and its norm after removing it.
    let mut coefficients: Vec<(f64, f64)> = Vec::with_capacity(c);

    let caps: Vec<usize> = caps.iter().map(|&m| m.min(c)).collect();
    let top = caps.iter().copied().max().unwrap_or(0);
    let mut remaining: Vec<usize> = (0..c).collect();
    let mut selected = Vec::with_capacity(top);
    let mut error_reduction = Vec::with_capacity(top);
    let mut mse_after_each = Vec::with_capacity(top);
    // Regularised only: the Gram-Schmidt coefficients, one row of C per term (row i, column j: the
    // coefficient of w_i in candidate j), and the orthogonal weights g, one row of S per term.
    let mut alpha: Vec<f64> = Vec::new();
    let mut g: Vec<f64> = Vec::new();
    let mut last: Vec<f64> = Vec::new();
    // Why the sweep stopped before `top`, if it did.
    let mut ended = None;
    let scores = Scores {
        dd: &start.dd,
        energy: start.energy,
        tol2,
        lambda,
        rule: options.rule,
    };
    while selected.len() < top {
        if !last.is_empty() {
            let ww = dot(&last, &last);
            for (w, d) in wd.iter_mut().zip(tt.chunks_exact(q)) {
                *w = dot(&last, d);
            }
            if regularised {
                alpha.resize(alpha.len() + c, 0.0);
            }
            let row = alpha.len().saturating_sub(c);
            // Each remaining candidate loses its component along the new term, and its norm and sums with
            // the targets follow. Candidates go four at a time (independent sums side by side), each with
            // the operations of one at a time, in the same order.
            coefficients.clear();
            for js in remaining.chunks(4) {
                let block = match *js {
                    [j0, j1, j2, j3] => work
                        .get_disjoint_mut([
                            j0 * q..(j0 + 1) * q,
                            j1 * q..(j1 + 1) * q,
                            j2 * q..(j2 + 1) * q,
                            j3 * q..(j3 + 1) * q,
                        ])
                        .ok(),
                    _ => None,
                };
                if let Some([p0, p1, p2, p3]) = block {
                    let a = kernels
                        .dots(&last, [&*p0, &*p1, &*p2, &*p3])
                        .map(|v| v / ww);
                    let norms = kernels.axpy_norms([p0, p1, p2, p3], a.map(|v| -v), &last);
                    coefficients.extend(a.into_iter().zip(norms));
                } else {
                    for &j in js {
                        let p = &mut work[j * q..(j + 1) * q];
                        let [a] = kernels.dots(&last, [&*p]).map(|v| v / ww);
                        let [norm] = kernels.axpy_norms([p], [-a], &last);
                        coefficients.push((a, norm));
                    }
                }
            }
            for (&j, &(a, norm)) in remaining.iter().zip(&coefficients) {
                pp[j] = norm;
                axpy(&mut pd[j * s..(j + 1) * s], -a, &wd);
                if regularised {
                    alpha[row + j] = a;
                }
            }
        }
        let Some(pos) = scores.best(&remaining, &pp, &start.orig_pp, &pd) else {
            ended = Some(StopReason::NoNewDirection);
            break;
        };
        let j = remaining.remove(pos);
        last.clear();
        last.extend_from_slice(&work[j * q..(j + 1) * q]);
        let ww = dot(&last, &last);
        let explained: f64 = pd[j * s..(j + 1) * s].iter().map(|v| v * v).sum();
        // At λ = 0, ww + λ is ww to the bit: the plain ratio.
        let err = if start.energy > 0.0 {
            explained / (ww + lambda) / start.energy
        } else {
            0.0
        };
        if regularised {
            // The regularised weight of the new term; the residual is no longer orthogonal to it.
            for r in resid.chunks_exact_mut(q) {
                let gs = dot(&last, r) / (ww + lambda);
                axpy(r, -gs, &last);
                g.push(gs);
            }
        } else {
            // Project the new direction out of the residual and of the bias column (modified Gram-Schmidt).
            for r in resid.chunks_exact_mut(q) {
                let a = dot(&last, r) / ww;
                axpy(r, -a, &last);
            }
            if let Some(u) = ones.as_deref_mut() {
                let a = dot(&last, u) / ww;
                axpy(u, -a, &last);
            }
        }
        let mse = current_mse(&resid, ones.as_deref(), q, tol2);
        selected.push(j);
        error_reduction.push(err);
        mse_after_each.push(mse);
        err_sum += err;
        let met = match options.rule {
            OlsRule::Newrb { goal } => selected.len() >= 2 && mse < goal,
            OlsRule::Chen { rho } => 1.0 - err_sum < rho,
        };
        if met {
            ended = Some(StopReason::Goal);
            break;
        }
    }
    let done = selected.len();
    caps.iter()
        .map(|&m| {
            // A sweep capped at m runs as this one until min(m, done) terms; it meets the goal only if this one
            // met it at its last term, and finds no new direction only if it looks for one more term.
            let stop_reason = match ended {
                Some(StopReason::Goal) if m >= done => StopReason::Goal,
                Some(StopReason::NoNewDirection) if m > done => StopReason::NoNewDirection,
                _ if m == c => StopReason::Exhausted,
                _ => StopReason::MaxNeurons,
            };
            let chosen = &selected[..m.min(done)];
            let (weights, bias) = if regularised {
                back_substitute(&alpha, &g, c, s, chosen, &start.p_mean, &start.d_mean)
            } else {
                fit_output(original, targets, chosen, options.free_bias)?
            };
            Ok(OlsSelection {
                selected: chosen.to_vec(),
                error_reduction: error_reduction[..chosen.len()].to_vec(),
                mse_after_each: mse_after_each[..chosen.len()].to_vec(),
                initial_mse: start.initial_mse,
                stop_reason,
                weights,
                bias,
            })
        })
        .collect()
}

/// Outputs whose score terms are computed together before they are summed.
const SCORE_BLOCK: usize = 16;

/// What the selection criterion needs besides the per-candidate sums.
struct Scores<'a> {
    /// d_s·d_s per output.
    dd: &'a [f64],
    /// Σ_s d_s·d_s.
    energy: f64,
    /// Squared new-direction tolerance.
    tol2: f64,
    /// The regularisation λ, added to each candidate's w·w.
    lambda: f64,
    rule: OlsRule,
}

impl Scores<'_> {
    /// Position in `remaining` of the best eligible candidate by the rule's criterion, the first on ties.
    #[inline(always)]
    fn best(&self, remaining: &[usize], pp: &[f64], orig_pp: &[f64], pd: &[f64]) -> Option<usize> {
        let s = self.dd.len();
        let mut best: Option<(usize, f64)> = None;
        for (pos, &j) in remaining.iter().enumerate() {
            let ppj = pp[j];
            if ppj <= self.tol2 * orig_pp[j] || ppj == 0.0 {
                continue;
            }
            let pdj = &pd[j * s..(j + 1) * s];
            // At λ = 0 this is ppj to the bit, so the scores are the plain ones.
            let ppj = ppj + self.lambda;
            let score = match self.rule {
                OlsRule::Newrb { .. } => {
                    // The terms a block at a time (their divisions independent, so vectorised), then added
                    // one after another as a plain sum would.
                    let mut total = 0.0;
                    let mut terms = [0.0; SCORE_BLOCK];
                    for (v, dd) in pdj.chunks(SCORE_BLOCK).zip(self.dd.chunks(SCORE_BLOCK)) {
                        for ((t, &v), &dds) in terms.iter_mut().zip(v).zip(dd) {
                            // newrb's 0/0 for an all-zero target row becomes 0 (its NaN replacement).
                            let r = v * v / (dds * ppj);
                            *t = if dds > 0.0 { r * r } else { 0.0 };
                        }
                        total = terms[..v.len()].iter().fold(total, |a, t| a + t);
                    }
                    total
                }
                OlsRule::Chen { .. } if self.energy > 0.0 => {
                    pdj.iter().map(|v| v * v).sum::<f64>() / ppj / self.energy
                }
                OlsRule::Chen { .. } => 0.0,
            };
            if best.is_none_or(|(_, b)| score > b) {
                best = Some((pos, score));
            }
        }
        best.map(|(pos, _)| pos)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::array;

    fn regularised(rule: OlsRule, lambda: f64, free_bias: bool) -> OlsOptions {
        OlsOptions {
            free_bias,
            regularization: lambda,
            ..OlsOptions::new(rule)
        }
    }

    #[test]
    fn orthogonal_candidates_get_the_shrunk_weight_p_d_over_p_p_plus_lambda() {
        // Orthogonal columns of norms² 4, 1 and 9: nothing to orthogonalise, so θ = g = (p·d)/(p·p + λ), and
        // the regularised ratios are (p·d)²/((p·p + λ)·d·d).
        let p = array![
            [2.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 3.0],
            [0.0, 0.0, 0.0]
        ];
        let d = array![[1.0], [2.0], [3.0], [4.0]];
        let lambda = 0.5;
        let sel = forward_ols(
            p.view(),
            d.view(),
            &regularised(OlsRule::Chen { rho: 0.0 }, lambda, false),
        )
        .unwrap();
        // Scores 81/9.5 > 4/4.5 > 4/1.5: columns 2, 1, 0.
        assert_eq!(sel.selected, vec![2, 1, 0]);
        let want = [9.0 / 9.5, 2.0 / 1.5, 2.0 / 4.5];
        for (got, want) in sel.weights.column(0).iter().zip(want) {
            assert!(
                (got - want).abs() <= 4.0 * f64::EPSILON * want,
                "{got} vs {want}"
            );
        }
        let dd = 30.0;
        let err = [81.0 / (9.5 * dd), 4.0 / (1.5 * dd), 4.0 / (4.5 * dd)];
        for (got, want) in sel.error_reduction.iter().zip(err) {
            assert!(
                (got - want).abs() <= 4.0 * f64::EPSILON * want,
                "{got} vs {want}"
            );
        }
        // The residual loses g·w: samples 0-2 keep d − g·p, sample 3 all of d.
        let r = [1.0 - 2.0 * want[2], 2.0 - want[1], 3.0 - 3.0 * want[0], 4.0];
        let mse = r.iter().map(|v| v * v).sum::<f64>() / 4.0;
        assert!((sel.mse_after_each[2] - mse).abs() <= 8.0 * f64::EPSILON * mse);
    }

    #[test]
    fn a_constant_candidate_brings_nothing_after_a_regularised_free_bias() {
        let p = array![[1.0, 0.0], [1.0, 1.0], [1.0, 0.0]];
        let d = array![[1.0], [3.0], [2.0]];
        let sel = forward_ols(
            p.view(),
            d.view(),
            &regularised(OlsRule::Newrb { goal: 0.0 }, 1.0, true),
        )
        .unwrap();
        assert_eq!(sel.selected, vec![1]);
        assert_eq!(sel.stop_reason, StopReason::NoNewDirection);
        // The bias alone explains the mean: the initial MSE is the targets' variance.
        assert!((sel.initial_mse - 2.0 / 3.0).abs() <= 4.0 * f64::EPSILON);
    }

    #[test]
    fn lambda_must_be_finite_and_non_negative() {
        for bad in [-1.0, f64::NAN, f64::INFINITY] {
            let opts = regularised(OlsRule::Chen { rho: 0.1 }, bad, false);
            assert!(matches!(
                check_options(&opts),
                Err(RbfError::InvalidRegularization { .. })
            ));
        }
        assert!(check_options(&regularised(OlsRule::Chen { rho: 0.1 }, 0.0, false)).is_ok());
    }

    /// Every number of a selection, as bits.
    fn selection_bits(s: &OlsSelection) -> Vec<u64> {
        let floats = s
            .error_reduction
            .iter()
            .chain(&s.mse_after_each)
            .chain(std::iter::once(&s.initial_mse))
            .chain(s.weights.iter())
            .chain(s.bias.iter());
        s.selected
            .iter()
            .map(|&j| j as u64)
            .chain(floats.map(|v| v.to_bits()))
            .collect()
    }

    #[test]
    fn the_avx_sweep_gives_the_portable_sweep_s_bits() {
        let Some(avx) = Avx::detect() else {
            eprintln!("skipped: this CPU has no AVX, so only the portable sweep runs here");
            return;
        };
        // Gaussian-like candidates (C = Q = 41, not a multiple of the 8 lanes or the 4-candidate blocks) and
        // 6 outputs of mixed magnitudes.
        let mut x = 7u64;
        let mut next = move || {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        let (c, q, s) = (41, 41, 6);
        let original = Array2::from_shape_fn((c, q), |_| (-4.0 * next()).exp());
        let targets =
            Array2::from_shape_fn((q, s), |(_, k)| (next() - 0.5) * 10f64.powi(k as i32 - 2));
        for rule in [OlsRule::Newrb { goal: 0.0 }, OlsRule::Chen { rho: 0.0 }] {
            for lambda in [0.0, 0.05] {
                for free_bias in [false, true] {
                    let options = regularised(rule, lambda, free_bias);
                    let start = Start::new(original.view(), targets.view(), &options);
                    let portable_start =
                        Start::with(&Portable, original.view(), targets.view(), &options);
                    let fast =
                        sweep(original.view(), targets.view(), &start, &options, &[5, 30]).unwrap();
                    let slow = sweep_with(
                        &Portable,
                        original.view(),
                        targets.view(),
                        &portable_start,
                        &options,
                        &[5, 30],
                    )
                    .unwrap();
                    let with_avx =
                        // SAFETY: `avx` exists, so the CPU supports AVX.
                        unsafe { sweep_avx(avx, original.view(), targets.view(), &portable_start, &options, &[5, 30]) }
                            .unwrap();
                    for (f, (s, a)) in fast.iter().zip(slow.iter().zip(&with_avx)) {
                        assert!(
                            f.selected.len() >= 5,
                            "{rule:?} λ {lambda}: {:?}",
                            f.selected
                        );
                        assert_eq!(
                            selection_bits(f),
                            selection_bits(s),
                            "{rule:?} λ {lambda} bias {free_bias}"
                        );
                        assert_eq!(
                            selection_bits(a),
                            selection_bits(s),
                            "{rule:?} λ {lambda} bias {free_bias}"
                        );
                    }
                }
            }
        }
    }
}
