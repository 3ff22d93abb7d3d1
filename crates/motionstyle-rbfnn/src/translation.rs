//! Translation mode (§6): one network per DOF mapping the warped neutral trajectory of that DOF (an m-vector)
//! to the warped stylistic trajectory of the same DOF; no PCA.

use ndarray::{Array1, Array2, ArrayView2, ArrayViewMut2};
use serde::{Deserialize, Serialize};

use crate::ensemble::{RbfEnsemble, member_error, non_empty, train_all};
use crate::error::{RbfError, Result, check_finite, check_len};
use crate::lanes::{LanePack, LaneScratch};
use crate::network::{RbfNetwork, RbfNetworkParams, ValidRbfNetworkParams};

/// Default neuron cap per DOF (METHOD §6: 5-10 RBFs suffice, more than 15 over-fit).
pub const DEFAULT_TRANSLATION_NEURONS: usize = 10;

/// Parameters of a [`TranslationEnsemble`]: those of every per-DOF network.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TranslationEnsembleParams {
    network: RbfNetworkParams,
}

checked_params! {
    /// [`TranslationEnsembleParams`] that [`TranslationEnsembleParams::check`] accepted: trains a
    /// [`TranslationEnsemble`] with [`ValidTranslationEnsembleParams::fit`].
    ValidTranslationEnsembleParams(TranslationEnsembleParams)
}

/// One network per DOF, for one target style.
///
/// Serialises as its networks; the prediction layout (the networks interleaved four at a time, as much
/// memory again as the networks' centres and weights) is rebuilt when it is deserialised.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "RawTranslation")]
pub struct TranslationEnsemble {
    frames: usize,
    dofs: usize,
    ensemble: RbfEnsemble,
    /// Derived from `ensemble`; `None` when its networks are not all m → m (reported by `predict_into`).
    #[serde(skip)]
    pack: Option<LanePack>,
}

/// The serialised form.
#[derive(Deserialize)]
struct RawTranslation {
    frames: usize,
    dofs: usize,
    ensemble: RbfEnsemble,
}

impl From<RawTranslation> for TranslationEnsemble {
    fn from(r: RawTranslation) -> Self {
        Self::new(r.frames, r.dofs, r.ensemble)
    }
}

/// Reusable buffers for [`TranslationEnsemble::predict_into`] and [`TranslationEnsemble::support_into`]: the
/// input interleaved by groups of four DOFs and the activations of one group (m·J + 4·M doubles), a copy of the
/// output when `out` is not in standard layout, and the input's trajectories one DOF after another.
#[derive(Debug, Clone, Default)]
pub struct TranslationScratch {
    lanes: LaneScratch,
    output: Vec<f64>,
    /// The input's DOF trajectories, one contiguous row each ([`TranslationEnsemble::support_into`]).
    trajectories: Array2<f64>,
}

impl TranslationEnsemble {
    /// Parameters with per-DOF networks of the given `spread`, capped at 10 neurons (METHOD §6); the goal
    /// defaults to 0, so the cap decides.
    pub fn params(spread: f64) -> TranslationEnsembleParams {
        TranslationEnsembleParams {
            network: RbfNetwork::params(spread).max_neurons(DEFAULT_TRANSLATION_NEURONS),
        }
    }

    fn new(frames: usize, dofs: usize, ensemble: RbfEnsemble) -> Self {
        let pack = LanePack::new(ensemble.members()).filter(|p| {
            p.nets() == dofs
                && ensemble
                    .members()
                    .iter()
                    .all(|n| n.fits(frames, frames).is_ok())
        });
        Self {
            frames,
            dofs,
            ensemble,
            pack,
        }
    }

    /// An ensemble of networks trained elsewhere, each with its own parameters (or built by
    /// [`RbfNetwork::constant`]): network j translates DOF j, so each must map `frames`-vectors to
    /// `frames`-vectors. The networks may differ in neuron count, and may have none.
    ///
    /// # Errors
    /// [`RbfError::Empty`] if `frames` or `dofs` is 0; [`RbfError::ShapeMismatch`] if there are not `dofs`
    /// networks, or (wrapped in [`RbfError::Member`], naming the DOF) if a network is not `frames` → `frames`.
    pub fn from_networks(
        frames: usize,
        dofs: usize,
        networks: Vec<RbfNetwork>,
    ) -> Result<TranslationEnsemble> {
        non_empty("sequence frames", frames)?;
        non_empty("sequence DOFs", dofs)?;
        check_len("networks: count (DOFs)", dofs, networks.len())?;
        for (j, net) in networks.iter().enumerate() {
            net.fits(frames, frames)
                .map_err(|e| member_error(format!("DOF {j}"), e))?;
        }
        Ok(Self::new(frames, dofs, RbfEnsemble::from_members(networks)))
    }

    /// Frames m per sequence.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Degrees of freedom (columns) per sequence.
    pub fn dofs(&self) -> usize {
        self.dofs
    }

    /// The per-DOF networks: member j translates DOF j.
    pub fn ensemble(&self) -> &RbfEnsemble {
        &self.ensemble
    }

    /// Buffers sized for this ensemble.
    pub fn scratch(&self) -> TranslationScratch {
        TranslationScratch::default()
    }

    /// Translates one warped neutral sequence (m × J, rows = frames) into the style; returns m × J.
    ///
    /// # Errors
    /// [`RbfError::ShapeMismatch`] for another shape; [`RbfError::NonFinite`].
    pub fn predict(&self, neutral: ArrayView2<'_, f64>) -> Result<Array2<f64>> {
        let mut out = Array2::zeros((self.frames, self.dofs));
        self.predict_into(neutral, out.view_mut(), &mut self.scratch())?;
        Ok(out)
    }

    /// Per DOF, the largest activation of that DOF's network for the DOF's trajectory in `neutral` (m × J):
    /// how well the training sequences cover this input ([`RbfNetwork::max_activation`]); J values.
    ///
    /// # Errors
    /// [`RbfError::ShapeMismatch`] for another shape; [`RbfError::NonFinite`].
    pub fn support(&self, neutral: ArrayView2<'_, f64>) -> Result<Array1<f64>> {
        let mut out = vec![0.0; self.dofs];
        self.support_into(neutral, &mut out, &mut self.scratch())?;
        Ok(Array1::from(out))
    }

    /// As [`TranslationEnsemble::support`], into `out` (J values, the same to the bit), allocating nothing once
    /// `scratch` has been used with a sequence as long.
    ///
    /// # Errors
    /// As [`TranslationEnsemble::support`]; [`RbfError::ShapeMismatch`] when `out` does not have J values.
    pub fn support_into(
        &self,
        neutral: ArrayView2<'_, f64>,
        out: &mut [f64],
        scratch: &mut TranslationScratch,
    ) -> Result<()> {
        self.support_up_to_into(neutral, f64::INFINITY, out, scratch)
    }

    /// As [`TranslationEnsemble::support_into`] for a caller that only tells supports apart below `level`
    /// ([`RbfNetwork::max_activation_up_to`]): a DOF whose support reaches `level` gets some value ≥ `level`
    /// (its search may stop at the first centre that reaches it); below `level`, its support to the bit.
    ///
    /// # Errors
    /// As [`TranslationEnsemble::support_into`].
    pub fn support_up_to_into(
        &self,
        neutral: ArrayView2<'_, f64>,
        level: f64,
        out: &mut [f64],
        scratch: &mut TranslationScratch,
    ) -> Result<()> {
        check_len("neutral: rows (frames)", self.frames, neutral.nrows())?;
        check_len("neutral: columns (DOFs)", self.dofs, neutral.ncols())?;
        check_len("ensemble: members (DOFs)", self.dofs, self.ensemble.len())?;
        check_len("out: length (DOFs)", self.dofs, out.len())?;
        check_finite("neutral", neutral)?;
        // Each DOF's trajectory is a column; one transposed copy makes them contiguous, so the distances to the
        // centres take the vectorised path.
        let trajectories = &mut scratch.trajectories;
        if trajectories.dim() != (self.dofs, self.frames) {
            *trajectories = Array2::zeros((self.dofs, self.frames));
        }
        trajectories.assign(&neutral.t());
        for ((net, x), a) in self
            .ensemble
            .members()
            .iter()
            .zip(trajectories.rows())
            .zip(out)
        {
            *a = net.max_activation_up_to(x, level)?;
        }
        Ok(())
    }

    /// As [`TranslationEnsemble::predict`], into `out` (m × J), allocating nothing once `scratch` has been
    /// used (its buffers grow on first use).
    ///
    /// The outputs are those of each DOF's [`RbfNetwork::predict`] up to rounding: the activations may differ
    /// in the last bits (distances summed in another order), the sums over neurons are done alike.
    ///
    /// # Errors
    /// [`RbfError::ShapeMismatch`] when `neutral` or `out` is not m × J, or when a deserialised ensemble's
    /// networks are not m → m; [`RbfError::NonFinite`].
    pub fn predict_into(
        &self,
        neutral: ArrayView2<'_, f64>,
        mut out: ArrayViewMut2<'_, f64>,
        scratch: &mut TranslationScratch,
    ) -> Result<()> {
        check_len("neutral: rows (frames)", self.frames, neutral.nrows())?;
        check_len("neutral: columns (DOFs)", self.dofs, neutral.ncols())?;
        check_len("out: rows (frames)", self.frames, out.nrows())?;
        check_len("out: columns (DOFs)", self.dofs, out.ncols())?;
        check_finite("neutral", neutral)?;
        let Some(pack) = &self.pack else {
            // Only an inconsistent deserialised ensemble, or one with nothing to compute, has no layout.
            check_len("ensemble: members (DOFs)", self.dofs, self.ensemble.len())?;
            for net in self.ensemble.members() {
                net.fits(self.frames, self.frames)?;
            }
            return Ok(());
        };
        match out.as_slice_mut() {
            Some(y) => pack.predict(neutral, y, &mut scratch.lanes),
            None => {
                scratch.output.resize(self.frames * self.dofs, 0.0);
                pack.predict(neutral, &mut scratch.output, &mut scratch.lanes);
                let y = ArrayView2::from_shape((self.frames, self.dofs), &scratch.output[..])
                    .map_err(|_| RbfError::ShapeMismatch {
                        what: "scratch: length".into(),
                        expected: self.frames * self.dofs,
                        got: scratch.output.len(),
                    })?;
                out.assign(&y);
            }
        }
        Ok(())
    }
}

impl TranslationEnsembleParams {
    /// MSE goal of every network (default 0: the cap decides).
    pub fn goal(mut self, goal: f64) -> Self {
        self.network = self.network.goal(goal);
        self
    }

    /// Neuron cap per DOF (default 10).
    pub fn max_neurons(mut self, max_neurons: usize) -> Self {
        self.network = self.network.max_neurons(max_neurons);
        self
    }

    /// Regularisation λ of every network ([`RbfNetworkParams::regularization`]; default 0: plain OLS).
    pub fn regularization(mut self, lambda: f64) -> Self {
        self.network = self.network.regularization(lambda);
        self
    }

    /// Whether every network has an output bias ([`RbfNetworkParams::bias`]; default `true`). A residual network,
    /// whose output must be 0 far from every training input, has none.
    pub fn bias(mut self, on: bool) -> Self {
        self.network = self.network.bias(on);
        self
    }

    /// Replaces the networks' parameters altogether (default: spread given, cap 10).
    pub fn network(mut self, network: RbfNetworkParams) -> Self {
        self.network = network;
        self
    }

    /// The per-DOF networks' parameters.
    pub fn network_params(&self) -> &RbfNetworkParams {
        &self.network
    }

    /// Validates the parameters (its networks'), once: the result trains without checking them again.
    ///
    /// # Errors
    /// As [`RbfNetworkParams::check`].
    pub fn check(self) -> Result<ValidTranslationEnsembleParams> {
        self.network.check()?;
        Ok(ValidTranslationEnsembleParams(self))
    }

    /// Checks the parameters, then fits: [`TranslationEnsembleParams::check`] and
    /// [`ValidTranslationEnsembleParams::fit`].
    ///
    /// # Errors
    /// As those two.
    pub fn fit(
        &self,
        neutral: &[Array2<f64>],
        stylistic: &[Array2<f64>],
    ) -> Result<TranslationEnsemble> {
        self.check()?.fit(neutral, stylistic)
    }

    /// Trains one ensemble per point of the grid `spreads` × `lambdas` × `caps` on the same pairs, in that nesting
    /// order (spread outermost, cap innermost: the ensemble for `(spreads[a], lambdas[b], caps[c])` is at
    /// `(a·lambdas.len() + b)·caps.len() + c`), each equal to the bit to what [`TranslationEnsembleParams::fit`] gives
    /// with these parameters, that spread ([`RbfNetworkParams::regularization`]`(λ)`,
    /// [`TranslationEnsembleParams::max_neurons`]`(cap)`): same centres, weights, bias and report. Every other setting
    /// (rule and goal, bias, new-direction tolerance) is taken from `self`; its own spread, λ and cap are not used.
    ///
    /// The work is shared: per DOF the Gaussian design is computed once per spread, and so are the
    /// candidates' products with the targets (twice when the grid mixes λ = 0 and λ > 0 under newrb's free
    /// bias, whose regularised sweep centres them); per (spread, λ) one forward sweep runs up to the largest
    /// cap, and the smaller caps' networks are its prefixes (forward selection is nested), with the stop
    /// reason and the output weights a sweep stopped at that cap gets (θ = A⁻¹·g on the first M terms with
    /// λ > 0, the minimum-norm solve on the first M columns at λ = 0). The DOFs train in parallel, with the
    /// same results for any thread count. On the pipeline's grid (3 × 3 × 3, no bias, Q = 100 pairs of
    /// 33 frames, 60 DOFs; the crate's bench `rbf`, `translation_grid`) it runs about 4 times as fast as the
    /// 27 separate fits; what remains is mostly the 9 sweeps' Gram-Schmidt steps, which λ does not share
    /// (different λ soon select different centres).
    ///
    /// # Errors
    /// [`RbfError::Empty`] naming `spreads`, `lambdas` or `caps` when one is empty; for the first grid point
    /// (in grid order) whose parameters are invalid, the error of [`TranslationEnsembleParams::check`]
    /// ([`RbfError::InvalidSpread`], [`RbfError::InvalidRegularization`], [`RbfError::InvalidMaxNeurons`],
    /// …); then the errors of [`TranslationEnsembleParams::fit`] about the sequences; a DOF's training error wrapped
    /// in [`RbfError::Member`] naming the DOF (the first in DOF order), around one naming the grid point.
    pub fn fit_grid(
        &self,
        neutral: &[Array2<f64>],
        stylistic: &[Array2<f64>],
        spreads: &[f64],
        lambdas: &[f64],
        caps: &[usize],
    ) -> Result<Vec<TranslationEnsemble>> {
        non_empty("spreads", spreads.len())?;
        non_empty("lambdas", lambdas.len())?;
        non_empty("caps", caps.len())?;
        for &spread in spreads {
            for &lambda in lambdas {
                for &cap in caps {
                    self.network.with_grid_point(spread, lambda, cap).check()?;
                }
            }
        }
        let (frames, dofs) = check_pairs(neutral, stylistic)?;
        let jobs: Vec<usize> = (0..dofs).collect();
        let per_dof = train_all(&jobs, &|j, _| format!("DOF {j}"), &|&j| {
            let x = stack_column(neutral, j)?;
            let t = stack_column(stylistic, j)?;
            self.network
                .fit_grid_checked(x.view(), t.view(), spreads, lambdas, caps)
        })?;
        let points = spreads.len() * lambdas.len() * caps.len();
        let mut members: Vec<Vec<RbfNetwork>> =
            (0..points).map(|_| Vec::with_capacity(dofs)).collect();
        for networks in per_dof {
            for (point, net) in members.iter_mut().zip(networks) {
                point.push(net);
            }
        }
        Ok(members
            .into_iter()
            .map(|m| TranslationEnsemble::new(frames, dofs, RbfEnsemble::from_members(m)))
            .collect())
    }
}

/// Validates paired sequences for training; returns their shape (frames, DOFs).
fn check_pairs(neutral: &[Array2<f64>], stylistic: &[Array2<f64>]) -> Result<(usize, usize)> {
    non_empty("neutral sequences", neutral.len())?;
    check_len("stylistic: sequences", neutral.len(), stylistic.len())?;
    let (frames, dofs) = neutral.first().map_or((0, 0), |s| s.dim());
    non_empty("sequence frames", frames)?;
    non_empty("sequence DOFs", dofs)?;
    for (name, list) in [("neutral", neutral), ("stylistic", stylistic)] {
        for (n, seq) in list.iter().enumerate() {
            check_len(
                &format!("{name} sequence {n}: rows (frames)"),
                frames,
                seq.nrows(),
            )?;
            check_len(
                &format!("{name} sequence {n}: columns (DOFs)"),
                dofs,
                seq.ncols(),
            )?;
            check_finite(&format!("{name} sequence {n}"), seq.view())?;
        }
    }
    Ok((frames, dofs))
}

/// Q × m: row q is column `col` of `sequences[q]`.
///
/// # Errors
/// [`RbfError::ShapeMismatch`] when a sequence has another frame count than the first, or no column `col`
/// (the callers have checked both).
pub(crate) fn stack_column(sequences: &[Array2<f64>], col: usize) -> Result<Array2<f64>> {
    let m = sequences.first().map_or(0, |s| s.nrows());
    let mut out = Array2::zeros((sequences.len(), m));
    for (q, (mut row, seq)) in out.rows_mut().into_iter().zip(sequences).enumerate() {
        if seq.nrows() != m {
            return Err(RbfError::ShapeMismatch {
                what: format!("sequence {q}: rows (frames)"),
                expected: m,
                got: seq.nrows(),
            });
        }
        let column = seq
            .columns()
            .into_iter()
            .nth(col)
            .ok_or_else(|| RbfError::ShapeMismatch {
                what: format!("sequence {q}: columns"),
                expected: col + 1,
                got: seq.ncols(),
            })?;
        row.iter_mut().zip(column).for_each(|(o, &v)| *o = v);
    }
    Ok(out)
}

impl ValidTranslationEnsembleParams {
    /// Trains on paired sequences: `neutral[q]` and `stylistic[q]` are warped onto one reference, both m × J
    /// (rows = frames, columns = DOFs). One sample per pair; network j learns column j.
    ///
    /// # Errors
    /// [`RbfError::Empty`] without pairs or frames; [`RbfError::ShapeMismatch`] when the lists differ in
    /// length or a sequence differs in shape; [`RbfError::NonFinite`]; a DOF's training
    /// error wrapped in [`RbfError::Member`] (the first in DOF order).
    pub fn fit(
        &self,
        neutral: &[Array2<f64>],
        stylistic: &[Array2<f64>],
    ) -> Result<TranslationEnsemble> {
        let (frames, dofs) = check_pairs(neutral, stylistic)?;
        let jobs: Vec<usize> = (0..dofs).collect();
        let members = train_all(&jobs, &|j, _| format!("DOF {j}"), &|&j| {
            let x = stack_column(neutral, j)?;
            let t = stack_column(stylistic, j)?;
            ValidRbfNetworkParams(self.network).fit(x.view(), t.view())
        })?;
        Ok(TranslationEnsemble::new(
            frames,
            dofs,
            RbfEnsemble::from_members(members),
        ))
    }
}
