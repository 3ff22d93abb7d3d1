//! Gaussian-RBF models of trajectories (METHOD §3, paper §4, eq. 3-4).
//!
//! Each DOF k of a frames × DOFs matrix (a style feature, usually) is modelled as
//! Σ_{j=1..M} α_{k,j} exp(−(t − μ_j)² / (2σ_j²)), t in frames from 0.
//!
//! - **Candidates**: a centre on every frame times each width in a small set. By default the widths are
//!   [`DEFAULT_RELATIVE_WIDTHS`] × (frames − 1): from 1/32 of the sequence (a sharp feature, about one frame
//!   on a 30-frame walk cycle) to 1/2 (a near-constant offset, which the paper's model has no bias term for).
//! - **Selection** is greedy and nested (orthogonal least squares): the model with M + 1 functions is the
//!   one with M plus one more, chosen to remove the most residual energy.
//! - **Amplitudes** are the linear least-squares fit on the chosen functions, by Householder QR (never
//!   normal equations: neighbouring wide Gaussians are nearly collinear).
//!
//! Hence RMSE never rises with M (the paper's ∂RMSE/∂M ≤ 0), and not only in exact arithmetic: every
//! prefix fit comes from one QR and its residual is a suffix sum of squares, so the reported RMSE is
//! non-increasing bit for bit. A DOF stops early (fewer than M functions, RMSE flat from there) when it is
//! modelled to rounding error or no candidate adds a new direction.
//!
//! **Per-DOF by default** ([`Sharing::PerDof`]): every DOF picks its own centres and widths. The paper's
//! eq. 4 writes φ_j without k, but its Fig. 2 shows different DOFs with their own bumps, its M is "the
//! number of RBFs used for each DOF", and DOFs of a walk peak at different phases (§6), so one shared set
//! would spend most of its M on other DOFs' features. [`Sharing::Shared`] (one set for all DOFs, chosen by
//! the total error reduction) is offered for the literal reading; it is nested and monotone too.

mod model;
mod select;

pub use model::{RbfModel, RbfTerm};

use crate::error::{DecompError, Result, check_finite};
use crate::linalg::{self, Backend};
use crate::view::faer_ref;
use faer::Mat;
use ndarray::ArrayView2;
use serde::{Deserialize, Serialize};

/// The largest `max_rbf` accepted (2¹⁶ functions per DOF): far more than a DOF of any sequence can use (at
/// most one function per frame adds a new direction), small enough that the per-M RMSE table
/// ([`RbfModel::rmse_per_dof`]) is a cheap allocation, where `usize::MAX` would abort on capacity overflow.
pub const MAX_RBF: usize = 1 << 16;

/// Default candidate widths σ as fractions of the sequence duration (frames − 1).
pub const DEFAULT_RELATIVE_WIDTHS: [f64; 5] =
    [1.0 / 32.0, 1.0 / 16.0, 1.0 / 8.0, 1.0 / 4.0, 1.0 / 2.0];

/// Whether DOFs choose their basis functions separately or share one set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Sharing {
    /// Each DOF has its own centres and widths (the default; see the module docs for why).
    #[default]
    PerDof,
    /// All DOFs share centres and widths; only amplitudes differ.
    Shared,
}

/// How candidate widths are given.
#[derive(Debug, Clone, PartialEq)]
enum Widths {
    Relative(Vec<f64>),
    Frames(Vec<f64>),
}

/// Parameters of a Gaussian-RBF trajectory model. Build with [`RbfModel::params`], check with
/// [`RbfModelParams::check`], fit with [`ValidRbfModelParams::fit`] (or both at once with [`RbfModelParams::fit`]).
#[derive(Debug, Clone, PartialEq)]
pub struct RbfModelParams {
    max_rbf: usize,
    widths: Widths,
    sharing: Sharing,
    backend: Backend,
}

checked_params! {
    /// [`RbfModelParams`] that [`RbfModelParams::check`] accepted: fits an [`RbfModel`] with
    /// [`ValidRbfModelParams::fit`].
    ValidRbfModelParams(RbfModelParams)
}

impl RbfModelParams {
    /// The parameters of [`RbfModel::params`].
    pub(crate) fn new(max_rbf: usize) -> Self {
        Self {
            max_rbf,
            widths: Widths::Relative(DEFAULT_RELATIVE_WIDTHS.to_vec()),
            sharing: Sharing::default(),
            backend: Backend::default(),
        }
    }

    /// Candidate widths σ as fractions of the sequence duration (frames − 1). Default
    /// [`DEFAULT_RELATIVE_WIDTHS`].
    pub fn relative_widths(mut self, fractions: Vec<f64>) -> Self {
        self.widths = Widths::Relative(fractions);
        self
    }

    /// Candidate widths σ in frames, whatever the sequence length. Default: relative widths (see
    /// [`relative_widths`](Self::relative_widths)).
    pub fn widths_in_frames(mut self, widths: Vec<f64>) -> Self {
        self.widths = Widths::Frames(widths);
        self
    }

    /// Per-DOF or shared basis functions. Default [`Sharing::PerDof`].
    pub fn sharing(mut self, sharing: Sharing) -> Self {
        self.sharing = sharing;
        self
    }

    /// The library solving the least-squares problems. Default [`Backend::Faer`].
    pub fn backend(mut self, backend: Backend) -> Self {
        self.backend = backend;
        self
    }

    /// The largest M fitted.
    pub fn max_rbf(&self) -> usize {
        self.max_rbf
    }

    /// Validates the parameters alone, once.
    ///
    /// # Errors
    /// [`DecompError::InvalidParameter`] when `max_rbf` is 0 or above [`MAX_RBF`], or the width list is
    /// empty or holds a width that is not finite and positive.
    pub fn check(self) -> Result<ValidRbfModelParams> {
        if self.max_rbf == 0 {
            return Err(DecompError::InvalidParameter {
                name: "max_rbf",
                value: "0".into(),
                reason: "must be at least 1",
            });
        }
        if self.max_rbf > MAX_RBF {
            return Err(DecompError::InvalidParameter {
                name: "max_rbf",
                value: self.max_rbf.to_string(),
                reason: "must be at most MAX_RBF = 65536",
            });
        }
        let (name, w) = match &self.widths {
            Widths::Relative(w) => ("relative_widths", w),
            Widths::Frames(w) => ("widths_in_frames", w),
        };
        if w.is_empty() || w.iter().any(|&x| !(x.is_finite() && x > 0.0)) {
            return Err(DecompError::InvalidParameter {
                name,
                value: format!("{w:?}"),
                reason: "needs at least one width, each finite and > 0",
            });
        }
        Ok(ValidRbfModelParams(self))
    }

    /// Candidate widths in frames for a sequence of `frames` frames.
    fn widths_for(&self, frames: usize) -> Vec<f64> {
        match &self.widths {
            Widths::Relative(w) => w.iter().map(|f| f * (frames - 1) as f64).collect(),
            Widths::Frames(w) => w.clone(),
        }
    }

    /// Checks the parameters, then fits: [`RbfModelParams::check`] and [`ValidRbfModelParams::fit`].
    ///
    /// # Errors
    /// As those two.
    pub fn fit(&self, trajectories: ArrayView2<'_, f64>) -> Result<RbfModel> {
        self.clone().check()?.fit(trajectories)
    }
}

/// exp(−(t − μ)² / (2σ²)) for `(μ, σ)`.
pub(crate) fn gaussian(t: f64, (centre, width): (f64, f64)) -> f64 {
    let d = (t - centre) / width;
    (-0.5 * d * d).exp()
}

impl ValidRbfModelParams {
    /// Fits the model to `trajectories`: frames × DOFs (rows are frames, columns DOFs).
    ///
    /// # Errors
    /// [`DecompError::InvalidParameter`] for a relative width whose width in
    /// frames overflows; [`DecompError::TooFewRows`] with fewer than 2 frames; [`DecompError::NoColumns`];
    /// [`DecompError::NonFinite`];
    /// [`DecompError::Factorisation`] if a LAPACK routine fails.
    pub fn fit(&self, trajectories: ArrayView2<'_, f64>) -> Result<RbfModel> {
        let (m, k) = trajectories.dim();
        if m < 2 {
            return Err(DecompError::TooFewRows {
                what: "RBF model trajectories",
                need: 2,
                got: m,
            });
        }
        if k == 0 {
            return Err(DecompError::NoColumns {
                what: "RBF model trajectories",
            });
        }
        check_finite("RBF model trajectories", trajectories)?;
        let widths = self.widths_for(m);
        if widths.iter().any(|w| !w.is_finite()) {
            return Err(DecompError::InvalidParameter {
                name: "relative_widths",
                value: format!("{widths:?}"),
                reason: "each fraction × (frames − 1) must be a finite width in frames",
            });
        }
        let candidates: Vec<(f64, f64)> = widths
            .iter()
            .flat_map(|&w| (0..m).map(move |c| (c as f64, w)))
            .collect();
        let mut phi = Mat::<f64>::zeros(m, candidates.len());
        for (col, &candidate) in phi.col_iter_mut().zip(&candidates) {
            for (t, v) in col.iter_mut().enumerate() {
                *v = gaussian(t as f64, candidate);
            }
        }
        let y = faer_ref(trajectories).to_owned();
        let chosen = select::select(&phi, &y, self.max_rbf, self.sharing);
        let mut dofs = Vec::with_capacity(k);
        for (picks, yj) in chosen.iter().zip(y.col_iter()) {
            // `select` picks column indices of `phi`, so every pick names a candidate.
            let mut a = Mat::<f64>::zeros(m, picks.len());
            let mut terms = Vec::with_capacity(picks.len());
            for (mut col, &c) in a.col_iter_mut().zip(picks) {
                col.copy_from(phi.col(c));
                terms.extend(candidates.get(c));
            }
            let yj: Vec<f64> = yj.iter().copied().collect();
            let path = linalg::lstsq_path(a, &yj, self.backend)?;
            dofs.push(model::DofFit::new(terms, path, m));
        }
        Ok(RbfModel::new(m, self.max_rbf, self.sharing, dofs))
    }
}
