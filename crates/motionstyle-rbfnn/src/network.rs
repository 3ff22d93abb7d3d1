//! One RBF network: Gaussian hidden layer, linear output layer with bias, trained by OLS (METHOD §5).

use ndarray::{
    Array1, Array2, ArrayView1, ArrayView2, ArrayViewMut2, Axis, CowArray, Ix2, concatenate,
};
use serde::{Deserialize, Serialize};

use crate::ensemble::member_error;
use crate::error::{RbfError, Result, check_finite, check_len};
use crate::kernel::{
    gaussian, gaussian_design_rows, min_sq_dist, rbf_forward, sq_dist_view, width_from_spread,
};
use crate::ols::{self, DEFAULT_MIN_DIRECTION, OlsOptions, OlsRule, StopReason};

/// Training parameters of an [`RbfNetwork`]; build with [`RbfNetwork::params`], check with
/// [`RbfNetworkParams::check`] and train with [`ValidRbfNetworkParams::fit`] (or check and train at once with
/// [`RbfNetworkParams::fit`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RbfNetworkParams {
    spread: f64,
    rule: OlsRule,
    max_neurons: Option<usize>,
    min_direction: f64,
    regularization: f64,
    bias: bool,
    max_candidates: Option<usize>,
}

checked_params! {
    /// [`RbfNetworkParams`] that [`RbfNetworkParams::check`] accepted: trains an [`RbfNetwork`] with
    /// [`ValidRbfNetworkParams::fit`].
    ValidRbfNetworkParams(RbfNetworkParams)
}

/// The default cap on candidate centres ([`RbfNetworkParams::max_candidates`]): with more training samples than this,
/// an evenly spaced subset of them is offered, so training cost grows linearly, not quadratically, with the data.
pub const DEFAULT_MAX_CANDIDATES: usize = 256;

/// Chen's constant candidate, when the ρ rule selected it (it is the network's bias).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ChenBias {
    /// How many neurons had been chosen before the constant term.
    pub after_neurons: usize,
    /// Its error-reduction ratio.
    pub error_reduction: f64,
    /// The MSE once it was added.
    pub mse: f64,
}

/// What training did, neuron by neuron.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainingReport {
    /// 0-based training-sample indices of the chosen centres, in the order chosen.
    pub selected: Vec<usize>,
    /// MSE (over samples and outputs) of the least-squares fit after each neuron; with a regularisation, of
    /// the regularised fit (the network's own training MSE once the last neuron is in).
    pub mse_after_each_neuron: Vec<f64>,
    /// Chen's error-reduction ratio of each neuron (share of the raw target energy it explains); with a
    /// regularisation, the regularised ratio Σ_s (w·d_s)² / ((w·w + λ)·Σ_s d_s·d_s).
    pub error_reduction: Vec<f64>,
    /// MSE before any neuron: of the targets' mean (newrb) or of zero (Chen).
    pub initial_mse: f64,
    /// Under the Chen rule, the constant candidate if it was selected.
    pub chen_bias: Option<ChenBias>,
    /// Why training stopped.
    pub stop_reason: StopReason,
    /// The regularisation λ of regularised OLS the network was trained with (0: plain OLS). Absent from the
    /// serialised form when 0, so files written before it existed, and networks trained without it, read and
    /// write the same.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub regularization: f64,
}

/// Whether `v` is zero (serde's `skip_serializing_if` wants a reference).
fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// A trained Gaussian RBF network: y(x) = bias + Σᵢ wᵢ exp(−(b‖x − cᵢ‖)²), b = √(ln 2)/spread.
///
/// Serialises with serde; with `serde_json`'s `float_roundtrip` the round trip is exact to the bit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawNetwork")]
pub struct RbfNetwork {
    spread: f64,
    width: f64,
    centres: Array2<f64>,
    weights: Array2<f64>,
    bias: Array1<f64>,
    report: TrainingReport,
}

/// The serialised form, checked before it becomes a network so that a corrupt file cannot cause a panic.
#[derive(Deserialize)]
struct RawNetwork {
    spread: f64,
    width: f64,
    centres: Array2<f64>,
    weights: Array2<f64>,
    bias: Array1<f64>,
    report: TrainingReport,
}

impl TryFrom<RawNetwork> for RbfNetwork {
    type Error = RbfError;

    fn try_from(r: RawNetwork) -> Result<Self> {
        check_len(
            "weights: rows (neurons)",
            r.centres.nrows(),
            r.weights.nrows(),
        )?;
        check_len("bias: length (outputs)", r.weights.ncols(), r.bias.len())?;
        width_from_spread(r.spread)?;
        Ok(Self {
            spread: r.spread,
            width: r.width,
            centres: r.centres.as_standard_layout().into_owned(),
            weights: r.weights.as_standard_layout().into_owned(),
            bias: r.bias,
            report: r.report,
        })
    }
}

impl RbfNetwork {
    /// Parameters for a network of Gaussian units of the given `spread` (the distance at which a unit outputs
    /// 0.5). Defaults: the newrb rule with goal 0, no neuron cap (at most one neuron per sample), new-direction
    /// tolerance [`DEFAULT_MIN_DIRECTION`], no regularisation (λ = 0), a free bias.
    pub fn params(spread: f64) -> RbfNetworkParams {
        RbfNetworkParams {
            spread,
            rule: OlsRule::Newrb { goal: 0.0 },
            max_neurons: None,
            min_direction: DEFAULT_MIN_DIRECTION,
            regularization: 0.0,
            bias: true,
            max_candidates: Some(DEFAULT_MAX_CANDIDATES),
        }
    }

    /// A network without neurons, `n_inputs` → `bias.len()`, whose output is `bias` for every input; `spread`
    /// only sets the (unused) width. An ensemble member that should contribute a constant (0 for a residual
    /// network with no evidence) is one of these. Its report selects nothing, has initial MSE 0 and stop
    /// reason [`StopReason::Constant`]; [`RbfNetwork::max_activation`] is 0 for it.
    ///
    /// # Errors
    /// [`RbfError::InvalidSpread`]; [`RbfError::Empty`] if `bias` is empty; [`RbfError::NonFinite`].
    pub fn constant(n_inputs: usize, bias: Array1<f64>, spread: f64) -> Result<RbfNetwork> {
        width_from_spread(spread)?;
        if bias.is_empty() {
            return Err(RbfError::Empty {
                what: "bias".into(),
            });
        }
        check_finite("bias", bias.view().insert_axis(Axis(0)))?;
        Ok(RbfNetwork {
            spread,
            width: width_from_spread(spread)?,
            centres: Array2::zeros((0, n_inputs)),
            weights: Array2::zeros((0, bias.len())),
            bias,
            report: TrainingReport {
                selected: Vec::new(),
                mse_after_each_neuron: Vec::new(),
                error_reduction: Vec::new(),
                initial_mse: 0.0,
                chen_bias: None,
                stop_reason: StopReason::Constant,
                regularization: 0.0,
            },
        })
    }

    /// The spread the network was trained with.
    pub fn spread(&self) -> f64 {
        self.spread
    }

    /// The hidden units' width b = √(ln 2)/spread.
    pub fn width(&self) -> f64 {
        self.width
    }

    /// Centres: M × R, one row per neuron (in the order chosen), one column per input dimension.
    pub fn centres(&self) -> ArrayView2<'_, f64> {
        self.centres.view()
    }

    /// Output weights: M × S, row i holds neuron i's weight to each output.
    pub fn weights(&self) -> ArrayView2<'_, f64> {
        self.weights.view()
    }

    /// Output bias, one per output (zeros for a network trained with [`RbfNetworkParams::bias`] off).
    pub fn bias(&self) -> ArrayView1<'_, f64> {
        self.bias.view()
    }

    /// Number of hidden neurons M.
    pub fn n_neurons(&self) -> usize {
        self.centres.nrows()
    }

    /// Input dimension R.
    pub fn n_inputs(&self) -> usize {
        self.centres.ncols()
    }

    /// Output dimension S.
    pub fn n_outputs(&self) -> usize {
        self.bias.len()
    }

    /// What training did.
    pub fn report(&self) -> &TrainingReport {
        &self.report
    }

    /// Predicts `inputs` (N × R: one sample per row); returns N × S.
    ///
    /// # Errors
    /// [`RbfError::ShapeMismatch`] if `inputs` does not have R columns; [`RbfError::NonFinite`] for NaN or ±∞
    /// in `inputs`.
    pub fn predict(&self, inputs: ArrayView2<'_, f64>) -> Result<Array2<f64>> {
        let mut out = Array2::zeros((inputs.nrows(), self.n_outputs()));
        self.predict_into(inputs, out.view_mut())?;
        Ok(out)
    }

    /// Predicts `inputs` (N × R) into `out` (N × S) without allocating.
    ///
    /// # Errors
    /// [`RbfError::ShapeMismatch`] if `inputs` does not have R columns or `out` is not N × S;
    /// [`RbfError::NonFinite`] for NaN or ±∞ in `inputs` (a NaN would come out as NaN outputs, an infinity as
    /// the bias alone).
    pub fn predict_into(
        &self,
        inputs: ArrayView2<'_, f64>,
        mut out: ArrayViewMut2<'_, f64>,
    ) -> Result<()> {
        check_len("inputs: columns", self.n_inputs(), inputs.ncols())?;
        check_len("out: rows", inputs.nrows(), out.nrows())?;
        check_len("out: columns", self.n_outputs(), out.ncols())?;
        check_finite("inputs", inputs)?;
        for (x, mut y) in inputs.rows().into_iter().zip(out.rows_mut()) {
            match (x.as_slice(), y.as_slice_mut()) {
                (Some(x), Some(y)) => self.predict_slice(x, y),
                _ => {
                    y.assign(&self.bias);
                    for (c, w) in self.centres.rows().into_iter().zip(self.weights.rows()) {
                        let a = gaussian(sq_dist_view(x, c), self.width);
                        y.scaled_add(a, &w);
                    }
                }
            }
        }
        Ok(())
    }

    /// The largest hidden-unit activation for one input `x` (R values): 1 at a centre, ½ at one spread from the
    /// nearest centre, 1/16 at two; 0 for a network without neurons. It says how well the training inputs cover
    /// `x`: far from every centre the output is the bias alone, a value fitted together with the neurons rather
    /// than a prediction.
    ///
    /// # Errors
    /// [`RbfError::ShapeMismatch`] if `x` does not have R values; [`RbfError::NonFinite`] for NaN or ±∞ in `x`
    /// (reported at row 0), which would otherwise read as "far from every centre".
    pub fn max_activation(&self, x: ArrayView1<'_, f64>) -> Result<f64> {
        self.max_activation_up_to(x, f64::INFINITY)
    }

    /// [`RbfNetwork::max_activation`] for a caller that only tells activations apart below `level`: the search
    /// may stop at the first centre whose activation reaches `level`. The result is the largest activation when
    /// that is below `level`, and otherwise an activation ≥ `level`, so `min(result, level)` is
    /// `min(max_activation, level)` to the bit (for `level` = +∞ it is `max_activation` itself).
    ///
    /// # Errors
    /// As [`RbfNetwork::max_activation`].
    pub fn max_activation_up_to(&self, x: ArrayView1<'_, f64>, level: f64) -> Result<f64> {
        check_len("x: length", self.n_inputs(), x.len())?;
        check_finite("x", x.insert_axis(Axis(0)))?;
        // Squared distances at which the activation surely reaches `level` (a hair inside the exact radius, so
        // that rounding cannot put a stop below it); none for a level the activation cannot reach.
        let stop = if level > 0.0 && level <= 1.0 && self.width > 0.0 {
            -level.ln() / (self.width * self.width) * (1.0 - 1e-9)
        } else {
            -1.0
        };
        let nearest = match (x.as_slice(), self.centres.as_slice()) {
            (Some(x), Some(centres)) if !x.is_empty() => {
                let d = min_sq_dist(x, centres, stop);
                if d <= stop && gaussian(d, self.width) < level {
                    // Rounding beyond the margin: the full search after all.
                    min_sq_dist(x, centres, -1.0)
                } else {
                    d
                }
            }
            _ => self
                .centres
                .rows()
                .into_iter()
                .map(|c| sq_dist_view(x, c))
                .fold(f64::INFINITY, f64::min),
        };
        Ok(if nearest.is_finite() {
            gaussian(nearest, self.width)
        } else {
            0.0
        })
    }

    /// Whether the network maps `inputs`-vectors to `outputs`-vectors.
    pub(crate) fn fits(&self, inputs: usize, outputs: usize) -> Result<()> {
        check_len("network: input dimension", inputs, self.n_inputs())?;
        check_len("network: output dimension", outputs, self.n_outputs())
    }

    /// The hot path: one sample `x` (length R) into `y` (length S). Lengths are the caller's contract
    /// ([`RbfNetwork::fits`] checks them).
    pub(crate) fn predict_slice(&self, x: &[f64], y: &mut [f64]) {
        match (
            self.centres.as_slice(),
            self.weights.as_slice(),
            self.bias.as_slice(),
        ) {
            (Some(c), Some(w), Some(b)) if !x.is_empty() && !y.is_empty() => {
                rbf_forward(x, c, w, b, self.width, y);
            }
            _ => {
                y.iter_mut().zip(&self.bias).for_each(|(yi, b)| *yi = *b);
                for (c, w) in self.centres.rows().into_iter().zip(self.weights.rows()) {
                    let a = gaussian(sq_dist_view(ArrayView1::from(x), c), self.width);
                    y.iter_mut().zip(w).for_each(|(yi, wi)| *yi += a * wi);
                }
            }
        }
    }
}

/// The Gaussian design a forward selection runs on: the training samples offered as centres and their
/// activations at every training sample (candidates × samples, one contiguous row per candidate).
pub(crate) struct Design {
    /// Sample indices of the candidate centres, increasing.
    pub(crate) candidates: Vec<usize>,
    /// `matrix[[j, q]]`: candidate j's Gaussian at sample q.
    pub(crate) matrix: Array2<f64>,
}

/// The training samples offered as candidate centres, out of `samples`: all of them when `cap` is `None` or at
/// least `samples`; otherwise `cap` evenly spaced ones, sample ⌊i·samples/cap⌋ for i < cap (deterministic, in
/// training order, so every part of the training set is represented alike).
pub fn candidate_samples(samples: usize, cap: Option<usize>) -> Vec<usize> {
    match cap {
        Some(c) if c > 0 && c < samples => (0..c)
            // i·samples < c·samples fits in u128 whatever the sizes.
            .map(|i| (i as u128 * samples as u128 / c as u128) as usize)
            .collect(),
        _ => (0..samples).collect(),
    }
}

impl RbfNetworkParams {
    /// Uses MATLAB `newrb`'s rule with this MSE goal (the paper's η; default 0: train up to the cap).
    ///
    /// The goal belongs to the newrb rule: it replaces a Chen rule set by [`RbfNetworkParams::rho`] before, and a
    /// later [`RbfNetworkParams::rho`] discards it (Chen's rule stops by ρ alone).
    pub fn goal(mut self, goal: f64) -> Self {
        self.rule = OlsRule::Newrb { goal };
        self
    }

    /// Uses Chen, Cowan & Grant's rule: stop when 1 − Σ err < `rho` (default: the newrb rule instead). Under this
    /// rule the bias is a constant candidate among the centres, as in Chen et al., and counts toward the cap;
    /// with a regularisation it is regularised like the other candidates, as in Chen, Chng & Alkadhimi.
    ///
    /// There is no MSE goal under this rule: a goal set by [`RbfNetworkParams::goal`] before is discarded.
    pub fn rho(mut self, rho: f64) -> Self {
        self.rule = OlsRule::Chen { rho };
        self
    }

    /// Sets the rule directly (default `OlsRule::Newrb { goal: 0.0 }`).
    pub fn rule(mut self, rule: OlsRule) -> Self {
        self.rule = rule;
        self
    }

    /// Caps the number of neurons (default: none, i.e. at most one per training sample).
    pub fn max_neurons(mut self, max_neurons: usize) -> Self {
        self.max_neurons = Some(max_neurons);
        self
    }

    /// A candidate whose orthogonalised column keeps less than this fraction of its norm is never added
    /// (default [`DEFAULT_MIN_DIRECTION`] ≈ √ε).
    pub fn min_direction(mut self, tolerance: f64) -> Self {
        self.min_direction = tolerance;
        self
    }

    /// Trains by Chen, Chng & Alkadhimi's regularised OLS (1996) with this λ ≥ 0 (default 0: plain OLS, the
    /// results of `newrb` and of Chen, Cowan & Grant to the bit). The sweep minimises eᵀe + λ·gᵀg over the
    /// weights g of the orthogonalised neurons: each weight is shrunk, g = w·d/(w·w + λ), candidates are chosen
    /// by the regularised error-reduction ratio, the reported MSEs and the goal are those of the regularised
    /// fit, and the output weights are A⁻¹·g. Under the newrb rule the free bias is not regularised: it is a
    /// constant term fitted first (inputs' design columns and targets centred), so for huge λ the network
    /// tends to the targets' mean. See [`OlsOptions::regularization`].
    pub fn regularization(mut self, lambda: f64) -> Self {
        self.regularization = lambda;
        self
    }

    /// Whether the network has an output bias (default `true`: newrb's free bias, or Chen's constant
    /// candidate). With `false` there is no bias at all (the bias vector is zeros and no constant candidate is
    /// offered), so the output tends to 0 far from every centre: what a residual network needs.
    pub fn bias(mut self, on: bool) -> Self {
        self.bias = on;
        self
    }

    /// Caps the candidate centres the forward selection chooses from (default [`DEFAULT_MAX_CANDIDATES`];
    /// `None`: every training sample, as MATLAB `newrb` does). With Q training samples and a cap C < Q, the
    /// candidates are C evenly spaced samples, sample ⌊i·Q/C⌋ for i < C ([`candidate_samples`]), and every sample
    /// still counts in the fit: the design is C × Q, so training costs O(C·Q·(R + M)) in place of O(Q²·(R + M))
    /// and memory C·Q in place of 2·Q². Below the cap nothing changes, to the bit.
    pub fn max_candidates(mut self, max_candidates: Option<usize>) -> Self {
        self.max_candidates = max_candidates;
        self
    }

    /// These parameters with another spread, λ and neuron cap: one point of a grid.
    pub(crate) fn with_grid_point(self, spread: f64, lambda: f64, cap: usize) -> Self {
        Self {
            spread,
            regularization: lambda,
            max_neurons: Some(cap),
            ..self
        }
    }

    /// The spread.
    pub fn spread(&self) -> f64 {
        self.spread
    }

    /// The regularisation λ (0 unless set by [`RbfNetworkParams::regularization`]).
    pub fn lambda(&self) -> f64 {
        self.regularization
    }

    /// Whether the network gets an output bias ([`RbfNetworkParams::bias`]).
    pub fn has_bias(&self) -> bool {
        self.bias
    }

    /// Validates the parameters, once: the result trains without checking them again.
    ///
    /// # Errors
    /// [`RbfError::InvalidSpread`], [`RbfError::InvalidGoal`], [`RbfError::InvalidRho`],
    /// [`RbfError::InvalidMaxNeurons`], [`RbfError::InvalidTolerance`],
    /// [`RbfError::InvalidRegularization`] (λ negative or not finite) or [`RbfError::InvalidMaxCandidates`].
    pub fn check(self) -> Result<ValidRbfNetworkParams> {
        width_from_spread(self.spread)?;
        if self.max_candidates == Some(0) {
            return Err(RbfError::InvalidMaxCandidates { max_candidates: 0 });
        }
        ols::check_options(&self.options(usize::MAX))?;
        Ok(ValidRbfNetworkParams(self))
    }

    fn options(&self, extra_candidates: usize) -> OlsOptions {
        OlsOptions {
            rule: self.rule,
            max_terms: self.max_neurons,
            free_bias: extra_candidates == 0 && self.bias,
            min_direction: self.min_direction,
            regularization: self.regularization,
        }
    }

    /// Checks the parameters, then fits: [`RbfNetworkParams::check`] and [`ValidRbfNetworkParams::fit`].
    ///
    /// # Errors
    /// As those two.
    pub fn fit(
        &self,
        inputs: ArrayView2<'_, f64>,
        targets: ArrayView2<'_, f64>,
    ) -> Result<RbfNetwork> {
        self.check()?.fit(inputs, targets)
    }

    /// The candidate centres and their Gaussian design for `inputs` with these parameters' spread and cap.
    ///
    /// # Errors
    /// [`RbfError::InvalidSpread`] (see [`width_from_spread`]).
    pub(crate) fn design(&self, inputs: ArrayView2<'_, f64>) -> Result<Design> {
        let candidates = candidate_samples(inputs.nrows(), self.max_candidates);
        let matrix = gaussian_design_rows(inputs, &candidates, width_from_spread(self.spread)?);
        Ok(Design { candidates, matrix })
    }

    /// Training on checked data with a precomputed design ([`RbfNetworkParams::design`]) of `inputs` for this spread
    /// and cap: an ensemble whose members share their inputs computes it once.
    pub(crate) fn fit_checked(
        &self,
        inputs: ArrayView2<'_, f64>,
        targets: ArrayView2<'_, f64>,
        design: &Design,
    ) -> Result<RbfNetwork> {
        let (candidates, extra) = self.candidates(&design.matrix)?;
        let sel = ols::run(candidates.view(), targets, &self.options(extra))?;
        self.network(inputs, &design.candidates, sel)
    }

    /// One network per (spread, λ, cap) of the grid, spread outermost and cap innermost, each equal to the bit
    /// to what these parameters with that spread, λ and cap train on checked data: per spread one design and,
    /// per kind of sweep (centred or not), one starting state with the candidates' products with the targets;
    /// per (spread, λ) one sweep up to the largest cap, whose prefixes are the smaller caps' networks.
    /// Parameters and grid values are the caller's to validate; a failing network's error names its grid
    /// point.
    pub(crate) fn fit_grid_checked(
        &self,
        inputs: ArrayView2<'_, f64>,
        targets: ArrayView2<'_, f64>,
        spreads: &[f64],
        lambdas: &[f64],
        caps: &[usize],
    ) -> Result<Vec<RbfNetwork>> {
        let top = caps.iter().copied().max().unwrap_or(1);
        let mut out = Vec::with_capacity(spreads.len() * lambdas.len() * caps.len());
        for &spread in spreads {
            let at = Self { spread, ..*self };
            let design = at.design(inputs)?;
            for (&lambda, (swept, sels)) in lambdas
                .iter()
                .zip(at.lambda_sweeps(targets, &design, lambdas, top, caps)?)
            {
                let point = |cap: usize| format!("spread {spread}, lambda {lambda}, {cap} neurons");
                let sels = sels.map_err(|e| member_error(point(top), e))?;
                for (sel, &cap) in sels.into_iter().zip(caps) {
                    let params = Self {
                        max_neurons: Some(cap),
                        ..swept
                    };
                    out.push(
                        params
                            .network(inputs, &design.candidates, sel)
                            .map_err(|e| member_error(point(cap), e))?,
                    );
                }
            }
        }
        Ok(out)
    }

    /// One network per λ of `lambdas` on checked data with a precomputed design ([`RbfNetworkParams::design`]),
    /// each equal to the bit to what [`RbfNetworkParams::fit_checked`] gives with these parameters and that λ:
    /// the sweeps of one kind (centred or not) share one starting state.
    pub(crate) fn fit_lambdas_checked(
        &self,
        inputs: ArrayView2<'_, f64>,
        targets: ArrayView2<'_, f64>,
        design: &Design,
        lambdas: &[f64],
    ) -> Result<Vec<RbfNetwork>> {
        // No cap: every candidate, as in `run` (the sweep clamps a cap to the candidates).
        let cap = self.max_neurons.unwrap_or(usize::MAX);
        self.lambda_sweeps(targets, design, lambdas, cap, &[cap])?
            .into_iter()
            .map(|(swept, sels)| {
                let sel = sels?.pop().ok_or_else(|| RbfError::Empty {
                    what: "neuron caps".into(),
                })?;
                Self {
                    max_neurons: self.max_neurons,
                    ..swept
                }
                .network(inputs, &design.candidates, sel)
            })
            .collect()
    }

    /// Per λ of `lambdas`: these parameters with that λ and the cap `top`, and their OLS sweep over `design`'s
    /// candidates up to each of `caps` ([`ols::sweep`]). At most two starting states are made, plain and centred
    /// (λ > 0 with newrb's free bias), each shared by the sweeps of its kind.
    #[allow(clippy::type_complexity)]
    fn lambda_sweeps(
        &self,
        targets: ArrayView2<'_, f64>,
        design: &Design,
        lambdas: &[f64],
        top: usize,
        caps: &[usize],
    ) -> Result<Vec<(Self, Result<Vec<ols::OlsSelection>>)>> {
        let (candidates, extra) = self.candidates(&design.matrix)?;
        let (mut plain, mut centred): (Option<ols::Start>, Option<ols::Start>) = (None, None);
        Ok(lambdas
            .iter()
            .map(|&lambda| {
                let swept = self.with_grid_point(self.spread, lambda, top);
                let options = swept.options(extra);
                let slot = if ols::centred(&options) {
                    &mut centred
                } else {
                    &mut plain
                };
                let start = slot
                    .get_or_insert_with(|| ols::Start::new(candidates.view(), targets, &options));
                (
                    swept,
                    ols::sweep(candidates.view(), targets, start, &options, caps),
                )
            })
            .collect())
    }

    /// The candidate matrix (C × Q, one row per candidate) and how many candidates it adds to the design's
    /// centres: Chen's bias is a constant candidate; newrb's a free term of the fit.
    fn candidates<'d>(&self, design: &'d Array2<f64>) -> Result<(CowArray<'d, f64, Ix2>, usize)> {
        if !(self.bias && matches!(self.rule, OlsRule::Chen { .. })) {
            return Ok((design.view().into(), 0));
        }
        let q = design.ncols();
        let with_bias = concatenate(Axis(0), &[design.view(), Array2::ones((1, q)).view()])
            .map_err(|_| RbfError::ShapeMismatch {
                what: "design: columns".into(),
                expected: q,
                got: design.ncols(),
            })?;
        Ok((with_bias.into(), 1))
    }

    /// The network of a selection made on [`RbfNetworkParams::candidates`] of the design whose centres are the samples
    /// `centres` of `inputs`.
    fn network(
        &self,
        inputs: ArrayView2<'_, f64>,
        centres: &[usize],
        sel: ols::OlsSelection,
    ) -> Result<RbfNetwork> {
        let c = centres.len();
        let constant = self.bias && matches!(self.rule, OlsRule::Chen { .. });
        let mut report = TrainingReport {
            selected: Vec::with_capacity(sel.selected.len()),
            mse_after_each_neuron: Vec::with_capacity(sel.selected.len()),
            error_reduction: Vec::with_capacity(sel.selected.len()),
            initial_mse: sel.initial_mse,
            chen_bias: None,
            stop_reason: sel.stop_reason,
            regularization: self.regularization,
        };
        let mut neuron_rows = Vec::with_capacity(sel.selected.len());
        let mut bias = sel.bias;
        // The sweep records one error reduction, one MSE and one row of weights per selected term.
        let terms = sel
            .selected
            .iter()
            .zip(&sel.error_reduction)
            .zip(&sel.mse_after_each)
            .zip(sel.weights.rows());
        for (term, (((&j, &error_reduction), &mse), weights)) in terms.enumerate() {
            if constant && j == c {
                report.chen_bias = Some(ChenBias {
                    after_neurons: report.selected.len(),
                    error_reduction,
                    mse,
                });
                bias.assign(&weights);
            } else {
                let Some(&sample) = centres.get(j) else {
                    return Err(RbfError::ShapeMismatch {
                        what: "selected candidate".into(),
                        expected: c,
                        got: j,
                    });
                };
                report.selected.push(sample);
                report.mse_after_each_neuron.push(mse);
                report.error_reduction.push(error_reduction);
                neuron_rows.push(term);
            }
        }
        let centres = inputs.select(Axis(0), &report.selected);
        let weights = sel.weights.select(Axis(0), &neuron_rows);
        check_finite("output weights", weights.view())?;
        Ok(RbfNetwork {
            spread: self.spread,
            width: width_from_spread(self.spread)?,
            centres: centres.as_standard_layout().into_owned(),
            weights: weights.as_standard_layout().into_owned(),
            bias,
            report,
        })
    }
}

impl ValidRbfNetworkParams {
    /// Trains on `inputs` (Q × R: one sample per row) and `targets` (Q × S). The candidate centres are the
    /// training inputs, at most [`RbfNetworkParams::max_candidates`] of them (C = min(Q, cap)).
    ///
    /// Cost: O(C·Q·R) for the Gaussian design matrix, O(C·Q·S) for the candidates' products with the targets,
    /// O(C·Q·M + Q·M·S) for M neurons, O(Q·M²) for the final fit; memory 2·C·Q + Q·S doubles (with a
    /// regularisation, C·M + M·S more for the Gram-Schmidt factor and the orthogonal weights).
    ///
    /// # Errors
    /// Empty or mismatched matrices, non-finite values;
    /// [`RbfError::SvdFailed`] if the output fit fails.
    pub fn fit(
        &self,
        inputs: ArrayView2<'_, f64>,
        targets: ArrayView2<'_, f64>,
    ) -> Result<RbfNetwork> {
        ols::check_problem("inputs", inputs, targets)?;
        let design = self.design(inputs)?;
        self.fit_checked(inputs, targets, &design)
    }
}
