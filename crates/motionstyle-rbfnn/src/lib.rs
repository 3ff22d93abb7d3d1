//! RBF neural networks trained by orthogonal least squares, their ensembles, and the paper's two uses of them:
//! style classification by majority vote and style translation (Etemad & Arya 2013, §6; METHOD §5-§6).
//!
//! This crate owns the numeric part only: it takes plain matrices (already warped, already projected on
//! principal components) and knows nothing about skeletons or files.
//!
//! - [`RbfNetwork`]: Gaussian hidden units a_i(x) = exp(−(b‖x − c_i‖)²), b = √(ln 2)/spread, and a linear output
//!   layer with bias, trained like MATLAB `newrb` (the candidates are the training inputs, at most
//!   [`DEFAULT_MAX_CANDIDATES`] of them by default, see below; forward selection by orthogonal least squares;
//!   stop at an MSE goal or a neuron cap) or by Chen, Cowan & Grant's ρ rule;
//!   optionally regularised ([`RbfNetworkParams::regularization`]) and without a bias ([`RbfNetworkParams::bias`]).
//!   [`forward_ols`] exposes the selection on any candidate matrix. [`RbfNetwork::constant`] builds a network
//!   without neurons.
//! - [`RbfEnsemble`]: one network per trajectory, trained in parallel with identical results for any thread
//!   count; [`majority_vote`] with deterministic tie-breaking.
//! - [`ClassificationEnsemble`] (network i maps C₁ → C_i, votes by eq. 10) and [`TranslationEnsemble`]
//!   (network j maps a neutral DOF trajectory to the stylistic one; trained with one set of parameters, or
//!   assembled by [`TranslationEnsemble::from_networks`] from networks each trained with its own);
//!   [`TranslationEnsembleParams::fit_grid`] trains one per point of a (spread, λ, cap) grid, equal to the bit to
//!   separate fits, sharing per spread the design and per (spread, λ) one sweep among the caps.
//!
//! # Choices the paper leaves open
//! - The output layer is fitted by a minimum-norm least-squares solve through faer's thin SVD (pseudo-inverse,
//!   singular values below max(rows, cols)·ε·σ_max dropped, as MATLAB `pinv`), so a rank-deficient layer
//!   (e.g. every sample a centre, plus the bias) gives the least-norm weights instead of blowing up.
//! - Unlike `newrb`, a candidate whose orthogonalised column is ~0 (a duplicate of a chosen centre) is never
//!   added; when only such candidates remain, training stops with [`StopReason::NoNewDirection`].
//! - Cost: training is O(Q²·R) for the Gaussian design matrix, O(Q²·S) once for the candidates' products with
//!   the targets, then O(Q²·M + Q·M·S) for M neurons on Q samples with S outputs (incremental Gram-Schmidt on the
//!   candidate matrix, candidate-target products updated rather than recomputed, the MSE after each neuron from
//!   an incrementally projected residual) and one O(Q·M²) SVD at the end. There is no Q³ step beyond M = Q;
//!   memory is 2·Q² + Q·S doubles (with λ > 0, Q·M + M·S more for the factor A and the weights g, and
//!   O(M²·S) back-substitution instead of the SVD), so Q in the thousands is practical.
//! - A bounded candidate set (a deviation from `newrb`, whose candidates are all Q samples): with more than
//!   [`RbfNetworkParams::max_candidates`] samples (default [`DEFAULT_MAX_CANDIDATES`] = 256), C evenly spaced samples
//!   in training order are offered as centres ([`candidate_samples`]) while every sample still counts in the
//!   fit, so the Q² terms above become C·Q and training cost and memory grow linearly with the data. A network
//!   has at most a few dozen neurons, chosen among the candidates; at or below the cap nothing changes, to the
//!   bit (the golden vectors all are). `max_candidates(None)` restores `newrb`'s rule.
//! - `newrb` checks its goal only from the second neuron on; so does [`OlsRule::Newrb`], to reproduce it.
//! - Regularised OLS (ROLS): Chen, Chng & Alkadhimi, "Regularized orthogonal least squares algorithm for
//!   constructing radial basis function networks", Int. J. Control 64(5), 1996. With λ > 0
//!   ([`RbfNetworkParams::regularization`], [`OlsOptions::regularization`]; default 0) the sweep minimises
//!   J = eᵀe + λ·gᵀg, g the weights in the orthogonal basis W = Φ·A⁻¹. A chosen direction w gets the weight
//!   g_s = w·d_s/(w·w + λ); candidates are ranked by the regularised error-reduction ratio
//!   Σ_s (w·d_s)²/((w·w + λ)·Σ_s d_s·d_s) (the newrb score with w·w + λ in place of w·w), Chen's rule stops
//!   when 1 − Σ rerr < ρ; the residual loses g·w, so the reported MSEs and the newrb goal are those of the
//!   regularised fit; the output weights are θ = A⁻¹·g by back-substitution on the unit upper triangular
//!   Gram-Schmidt factor, recorded from the sweep's own (modified Gram-Schmidt) coefficients. At λ = 0
//!   nothing changes: the same sweep and the minimum-norm solve, so golden vectors and model files are the
//!   same to the bit.
//! - Under ROLS newrb's free bias is not regularised: it is an unregularised constant term taken before the
//!   sweep (candidates and targets are centred, and its share of the energy counts in Σ rerr), so for huge λ
//!   the network tends to the targets' mean. Because λ = 0 keeps newrb's selection, which leaves the bias out,
//!   a tiny λ > 0 may select other centres than λ = 0. Chen's constant candidate stays a candidate and is
//!   regularised like the others, as in the paper. Without a bias ([`RbfNetworkParams::bias`]`(false)`) the output
//!   tends to 0 far from every centre, what the pipeline's residual networks need.
//! - A fit can end with no neuron (with λ > 0 and a bias, when every candidate is constant once centred: all
//!   training inputs equal); such a network, like one from [`RbfNetwork::constant`], outputs its bias, and
//!   its [`RbfNetwork::max_activation`] is 0.
//!
//! # Errors, not panics
//! Bad data and bad parameters are errors ([`RbfError`]), never panics. Library code denies clippy's
//! `unwrap_used`, `expect_used`, `panic`, `unreachable` and `indexing_slicing` (tests may use them); the dense
//! kernels (Gaussian units and dot products, the lane packs, the OLS sweep, the output-layer solves) allow
//! indexing, with the reason at the top of each module: their indices stay within shapes checked at entry,
//! and their fixed order of operations, which the golden vectors pin down, reads best as written.
//!
//! # Prediction
//! - Prediction uses its own exponential (within 2 ulp of the C library's, 0 below e⁻⁷⁰⁸): the C library's
//!   `exp` is AVX-encoded on current x86 machines and, called from baseline SSE code once the process's upper
//!   vector state is dirty, cost ~300 ns a call instead of 6. Training keeps the C library's `exp`, so trained
//!   networks do not change.
//! - On x86-64 CPUs with AVX2 the prediction kernels run compiled for AVX2, chosen at run time. They use no
//!   fused multiply-add and the same order of operations as the baseline build, so every machine gives the same
//!   bits.
//! - A [`TranslationEnsemble`] evaluates its DOF networks four at a time, one per vector lane, from a layout
//!   derived from the networks when it is trained or deserialised (never serialised: model files hold the
//!   networks only). Its outputs equal each network's own [`RbfNetwork::predict`] up to rounding (distances
//!   summed in another order), within a bound the tests derive. The crate's criterion bench `rbf` translates
//!   60 DOFs × 120 frames (10 neurons each) in about 25 µs on a 2-vCPU Sapphire Rapids guest.
//!
//! # Example
//! ```
//! use motionstyle_rbfnn::{RbfNetwork, StopReason};
//! use ndarray::Array2;
//!
//! // 21 samples of a sine, one input and one output per row.
//! let x = Array2::from_shape_fn((21, 1), |(i, _)| -1.0 + 0.1 * i as f64);
//! let y = x.mapv(|v| (3.0 * v).sin());
//! let net = RbfNetwork::params(0.4).goal(1e-4).fit(x.view(), y.view())?;
//! assert_eq!(net.report().stop_reason, StopReason::Goal);
//! let fit = net.predict(x.view())?;
//! let mse = (&fit - &y).mapv(|e| e * e).mean().unwrap();
//! assert!(mse < 1e-4);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]
#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::unreachable,
        clippy::indexing_slicing
    )
)]
#![doc(test(attr(deny(warnings))))]

/// The checked form of a parameter type, as every learner of the workspace has one: `$params::check(self)`
/// validates once (nested parameters included) and returns `$valid`, whose `fit` trains without checking the
/// parameters again (on any number of data sets). It reads as the parameters it wraps (`Deref`).
macro_rules! checked_params {
    ($(#[$doc:meta])* $valid:ident($params:ty)) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct $valid(pub(crate) $params);

        impl std::ops::Deref for $valid {
            type Target = $params;

            fn deref(&self) -> &$params {
                &self.0
            }
        }
    };
}

mod classification;
mod ensemble;
mod error;
mod kernel;
mod lanes;
mod lstsq;
mod network;
mod ols;
mod translation;
mod validate;

pub use classification::{
    Classification, ClassificationEnsemble, ClassificationEnsembleParams, ClassificationScratch,
    StyleSequences, ValidClassificationEnsembleParams,
};
pub use ensemble::{RbfEnsemble, Vote, majority_vote};
pub use error::{RbfError, Result};
pub use kernel::{gaussian_design, median_pairwise_distance, width_from_spread};
pub use network::{
    ChenBias, DEFAULT_MAX_CANDIDATES, RbfNetwork, RbfNetworkParams, TrainingReport,
    ValidRbfNetworkParams, candidate_samples,
};
pub use ols::{DEFAULT_MIN_DIRECTION, OlsOptions, OlsRule, OlsSelection, StopReason, forward_ols};
pub use translation::{
    DEFAULT_TRANSLATION_NEURONS, TranslationEnsemble, TranslationEnsembleParams,
    TranslationScratch, ValidTranslationEnsembleParams,
};
