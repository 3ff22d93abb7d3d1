//! The fitted RBF trajectory model: evaluation, truncation to fewer functions, re-synthesis.

use super::{MAX_RBF, RbfModelParams, Sharing, gaussian};
use crate::error::{DecompError, Result, check_finite};
use crate::linalg::LstsqPath;
use crate::pca::expect_shape;
use ndarray::{Array2, ArrayView2, ArrayViewMut2};
use serde::{Deserialize, Serialize};

/// One term α · exp(−(t − centre)² / (2 width²)) of a DOF's model; `centre` and `width` in frames.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RbfTerm {
    /// μ, in frames from the first frame.
    pub centre: f64,
    /// σ, in frames.
    pub width: f64,
    /// α, in the trajectory's units.
    pub amplitude: f64,
}

/// One DOF's nested fits: functions in selection order and, for every prefix, its amplitudes and RMSE.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct DofFit {
    /// (centre, width) of each chosen function, in selection order.
    functions: Vec<(f64, f64)>,
    /// `amplitudes[j]`: the j + 1 amplitudes of the fit on the first j + 1 functions.
    amplitudes: Vec<Vec<f64>>,
    /// `rmse[j]`: RMSE of the fit on the first j functions (`rmse[0]`: RMS of the trajectory).
    rmse: Vec<f64>,
}

impl DofFit {
    pub(crate) fn new(functions: Vec<(f64, f64)>, path: LstsqPath, frames: usize) -> Self {
        let rmse = path
            .rss
            .iter()
            .map(|r| (r / frames as f64).sqrt())
            .collect();
        Self {
            functions,
            amplitudes: path.coefficients,
            rmse,
        }
    }

    /// The terms in use with at most `m` functions allowed, in selection order.
    fn active_terms(&self, m: usize) -> impl Iterator<Item = RbfTerm> + '_ {
        let used = m.min(self.functions.len());
        // amplitudes[used − 1] has `used` entries (checked on deserialisation), so the zip takes `used` terms;
        // none when used = 0.
        let amplitudes = used
            .checked_sub(1)
            .and_then(|j| self.amplitudes.get(j))
            .map_or(&[][..], Vec::as_slice);
        self.functions
            .iter()
            .zip(amplitudes)
            .map(|(&(centre, width), &amplitude)| RbfTerm {
                centre,
                width,
                amplitude,
            })
    }

    /// RMSE with at most `m` functions: `rmse[min(m, functions)]`, as `rmse` has one entry more than there are
    /// functions (checked on deserialisation). NaN only for an empty list, which construction never makes.
    fn rmse_at(&self, m: usize) -> f64 {
        self.rmse
            .iter()
            .take(m.saturating_add(1))
            .next_back()
            .copied()
            .unwrap_or(f64::NAN)
    }
}

/// A fitted Gaussian-RBF model of a frames × DOFs matrix, holding every M from 0 to `max_rbf` and
/// evaluating with the active one ([`n_rbf`](Self::n_rbf), `max_rbf` after fitting).
///
/// Deserialisation checks that the parts fit together, so a model read from a file cannot make
/// evaluation panic.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RbfModelRepr")]
pub struct RbfModel {
    n_frames: usize,
    max_rbf: usize,
    n_rbf: usize,
    sharing: Sharing,
    dofs: Vec<DofFit>,
}

/// The serialised form of [`RbfModel`], validated into one.
#[derive(Deserialize)]
struct RbfModelRepr {
    n_frames: usize,
    max_rbf: usize,
    n_rbf: usize,
    sharing: Sharing,
    dofs: Vec<DofFit>,
}

impl TryFrom<RbfModelRepr> for RbfModel {
    type Error = DecompError;

    fn try_from(r: RbfModelRepr) -> Result<Self> {
        let bad_dof = r.dofs.iter().position(|d| {
            let n = d.functions.len();
            n > r.max_rbf
                || d.amplitudes.len() != n
                || d.amplitudes
                    .iter()
                    .enumerate()
                    .any(|(j, a)| a.len() != j + 1 || a.iter().any(|v| !v.is_finite()))
                || d.rmse.len() != n + 1
                || d.functions
                    .iter()
                    .any(|&(c, w)| !(c.is_finite() && w.is_finite() && w > 0.0))
        });
        let reason =
            if r.n_frames < 2 || r.dofs.is_empty() || r.n_rbf > r.max_rbf || r.max_rbf > MAX_RBF {
                Some(format!(
                    "{} frames, {} DOFs, n_rbf {} of max {}",
                    r.n_frames,
                    r.dofs.len(),
                    r.n_rbf,
                    r.max_rbf
                ))
            } else {
                bad_dof.map(|k| {
                    format!("DOF {k}: function, amplitude and RMSE lists do not fit together")
                })
            };
        match reason {
            Some(reason) => Err(DecompError::InvalidModel {
                what: "RBF model",
                reason,
            }),
            None => Ok(Self {
                n_frames: r.n_frames,
                max_rbf: r.max_rbf,
                n_rbf: r.n_rbf,
                sharing: r.sharing,
                dofs: r.dofs,
            }),
        }
    }
}

impl RbfModel {
    pub(crate) fn new(
        n_frames: usize,
        max_rbf: usize,
        sharing: Sharing,
        dofs: Vec<DofFit>,
    ) -> Self {
        Self {
            n_frames,
            max_rbf,
            n_rbf: max_rbf,
            sharing,
            dofs,
        }
    }

    /// Parameters for models with up to `max_rbf` functions per DOF (the paper's M; Fig. 3 uses 1-8); the fitted
    /// model also holds every smaller M. The one constructor of [`RbfModelParams`].
    pub fn params(max_rbf: usize) -> RbfModelParams {
        RbfModelParams::new(max_rbf)
    }

    /// Frames of the fitted trajectories.
    pub fn n_frames(&self) -> usize {
        self.n_frames
    }

    /// DOFs (columns) of the fitted trajectories.
    pub fn n_dofs(&self) -> usize {
        self.dofs.len()
    }

    /// The largest M fitted.
    pub fn max_rbf(&self) -> usize {
        self.max_rbf
    }

    /// The active M used by evaluation.
    pub fn n_rbf(&self) -> usize {
        self.n_rbf
    }

    /// Whether DOFs had their own functions or shared them.
    pub fn sharing(&self) -> Sharing {
        self.sharing
    }

    /// The same model with `m` functions per DOF active (0 ≤ m ≤ `max_rbf`): the nested fit, so exactly the
    /// model a fit with `max_rbf = m` would give.
    ///
    /// # Errors
    /// [`DecompError::InvalidParameter`] when `m` > `max_rbf`.
    pub fn with_n_rbf(&self, m: usize) -> Result<Self> {
        if m > self.max_rbf {
            return Err(DecompError::InvalidParameter {
                name: "n_rbf",
                value: m.to_string(),
                reason: "cannot exceed the fitted max_rbf",
            });
        }
        Ok(Self {
            n_rbf: m,
            ..self.clone()
        })
    }

    /// The active terms of DOF `dof`, in selection order (fewer than [`n_rbf`](Self::n_rbf) when the DOF was
    /// modelled exactly earlier).
    ///
    /// # Errors
    /// [`DecompError::DofOutOfRange`] if `dof` ≥ [`n_dofs`](Self::n_dofs).
    pub fn terms(&self, dof: usize) -> Result<Vec<RbfTerm>> {
        Ok(self.dof(dof)?.active_terms(self.n_rbf).collect())
    }

    /// RMSE of DOF `dof`'s fit with `m` functions (any m; the RMSE is flat beyond the functions the DOF
    /// has), in the trajectory's units.
    ///
    /// # Errors
    /// [`DecompError::DofOutOfRange`] if `dof` ≥ [`n_dofs`](Self::n_dofs).
    pub fn rmse_of_dof(&self, dof: usize, m: usize) -> Result<f64> {
        Ok(self.dof(dof)?.rmse_at(m))
    }

    fn dof(&self, dof: usize) -> Result<&DofFit> {
        self.dofs.get(dof).ok_or(DecompError::DofOutOfRange {
            dof,
            n_dofs: self.dofs.len(),
        })
    }

    /// RMSE/DOF (RMSE of each DOF over the frames, averaged over DOFs; the paper's Fig. 3) for
    /// M = 1..=`max_rbf`, whatever the active M. Non-increasing, exactly.
    pub fn rmse_per_dof(&self) -> Vec<f64> {
        (1..=self.max_rbf).map(|m| self.mean_rmse(m)).collect()
    }

    /// RMSE/DOF with no function at all (the trajectories' RMS), the baseline for [`rmse_per_dof`](Self::rmse_per_dof).
    pub fn rms_per_dof(&self) -> f64 {
        self.mean_rmse(0)
    }

    fn mean_rmse(&self, m: usize) -> f64 {
        // summed in DOF order: each term is non-increasing in m, and so is their floating-point sum
        self.dofs.iter().map(|d| d.rmse_at(m)).sum::<f64>() / self.dofs.len() as f64
    }

    /// The modelled trajectories at `times` (in frames; fractional and out-of-range times allowed), as
    /// times × DOFs.
    ///
    /// # Errors
    /// As [`evaluate_into`](Self::evaluate_into).
    pub fn evaluate(&self, times: &[f64]) -> Result<Array2<f64>> {
        let mut out = Array2::zeros((times.len(), self.n_dofs()));
        self.evaluate_into(times, out.view_mut())?;
        Ok(out)
    }

    /// [`evaluate`](Self::evaluate) into `out` (times × DOFs), allocating nothing.
    ///
    /// # Errors
    /// [`DecompError::ShapeMismatch`] when `out` is not times × DOFs; [`DecompError::NonFinite`] for a
    /// non-finite time (reported at its index, column 0).
    pub fn evaluate_into(&self, times: &[f64], out: ArrayViewMut2<'_, f64>) -> Result<()> {
        expect_shape("RBF model output", out.dim(), (times.len(), self.n_dofs()))?;
        if let Some((row, &value)) = times.iter().enumerate().find(|(_, t)| !t.is_finite()) {
            return Err(DecompError::NonFinite {
                what: "RBF evaluation times",
                row,
                col: 0,
                value,
            });
        }
        self.accumulate(times, out);
        Ok(())
    }

    /// Writes the model at `times` into `out`, whose shape the caller has checked.
    fn accumulate(&self, times: &[f64], mut out: ArrayViewMut2<'_, f64>) {
        out.fill(0.0);
        for (d, mut col) in self.dofs.iter().zip(out.columns_mut()) {
            for term in d.active_terms(self.n_rbf) {
                for (o, &t) in col.iter_mut().zip(times) {
                    *o += term.amplitude * gaussian(t, (term.centre, term.width));
                }
            }
        }
    }

    /// The modelled trajectories on the fitted frames 0..`n_frames`, as `n_frames` × DOFs.
    pub fn evaluate_frames(&self) -> Array2<f64> {
        let times: Vec<f64> = (0..self.n_frames).map(|t| t as f64).collect();
        let mut out = Array2::zeros((self.n_frames, self.n_dofs()));
        self.accumulate(&times, out.view_mut());
        out
    }

    /// Re-synthesis (paper §4, Table 2): `neutral` + the modelled style feature, as frames × DOFs of
    /// `neutral`. `neutral` must have the model's DOFs; when its frame count differs, the model is
    /// stretched over its duration (first frame onto first frame, last onto last).
    ///
    /// # Errors
    /// [`DecompError::ShapeMismatch`] when the columns differ; [`DecompError::TooFewRows`] when a
    /// stretched `neutral` has fewer than 2 frames; [`DecompError::NonFinite`] for NaN or infinity in
    /// `neutral`.
    pub fn resynthesise(&self, neutral: ArrayView2<'_, f64>) -> Result<Array2<f64>> {
        expect_shape(
            "neutral sequence",
            neutral.dim(),
            (usize::MAX, self.n_dofs()),
        )?;
        check_finite("neutral sequence", neutral)?;
        let n = neutral.nrows();
        let times: Vec<f64> = if n == self.n_frames {
            (0..n).map(|t| t as f64).collect()
        } else if n >= 2 {
            let scale = (self.n_frames - 1) as f64 / (n - 1) as f64;
            (0..n).map(|t| t as f64 * scale).collect()
        } else {
            return Err(DecompError::TooFewRows {
                what: "neutral sequence",
                need: 2,
                got: n,
            });
        };
        let mut out = self.evaluate(&times)?;
        out += &neutral;
        Ok(out)
    }
}
