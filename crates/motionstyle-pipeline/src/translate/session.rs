//! The per-cycle work of a translation with reused buffers: the cycle warped onto the reference, each style's
//! change from its networks (or a baseline), smoothed and warped back onto the cycle's own frames.

use motionstyle_rbfnn::TranslationScratch;
use motionstyle_warp::Warp;
use ndarray::{Array2, ArrayView2, ArrayViewMut2, Zip};

use super::{COVERED, TranslationMethod, smooth_frames_into};
use crate::model::{StyleModel, Translator};
use crate::prepare::{PreparedWarp, resize};
use crate::{PipelineError, Result};

/// Reusable state for translating cycle after cycle with one model: the model's warping plan checked once (with
/// the warper's buffers), the warps and the buffers of the networks, the guards and the smoothing.
/// [`crate::translate_style`] makes one per call and reuses it over the take's cycles; a caller that translates
/// many takes (a game, a batch job) keeps one ([`TranslateSession::translate`]). Once the longest cycle has been
/// seen, [`TranslateSession::cycle_change_into`] allocates nothing.
///
/// The results are [`crate::translate_with_options`]'s, to the bit. A session serves any model; given another one
/// than the last, it checks that model's plan anew.
#[derive(Clone, Debug)]
pub struct TranslateSession {
    warper: PreparedWarp,
    /// The cycle's warp onto the reference, and back.
    warp: Warp,
    inverse: Warp,
    /// The cycle warped onto the reference (reference frames × pose features).
    warped: Array2<f64>,
    /// One style's change at full weight, then the weighted sum of the styles' changes (reference frames).
    change: Array2<f64>,
    sum: Array2<f64>,
    smoothed: Array2<f64>,
    styles: StyleChange,
}

/// The buffers of one style's change to a warped cycle: the networks' standardised inputs and outputs, the
/// linear part of the residual form, the networks' support.
#[derive(Clone, Debug, Default)]
pub(crate) struct StyleChange {
    standard: Array2<f64>,
    inputs: Array2<f64>,
    outputs: Array2<f64>,
    support: Vec<f64>,
    scratch: TranslationScratch,
}

impl TranslateSession {
    /// A session for `model`, its warping plan checked.
    ///
    /// # Errors
    /// A plan the warper refuses (only a damaged model file has one; reading a file checks it).
    pub fn new(model: &StyleModel) -> Result<Self> {
        let empty = || Array2::zeros((0, 0));
        Ok(Self {
            warper: model.plan.prepare()?,
            warp: Warp::identity(1),
            inverse: Warp::identity(1),
            warped: empty(),
            change: empty(),
            sum: empty(),
            smoothed: empty(),
            styles: StyleChange::default(),
        })
    }

    /// What `style` at full weight does to one encoded cycle of the model's skeleton (frames × pose features, as
    /// [`motionstyle_mocap::pose::PoseEncoder::encode`] gives it with [`StyleModel::encoder`]), by `method`: the
    /// change in the cycle's own frames, smoothed, into `out` (resized when it is not the cycle's shape). The
    /// change [`crate::translate_with`] adds to that cycle for this style alone. Allocates nothing once a cycle
    /// as long has been seen and `out` has its shape.
    ///
    /// # Errors
    /// [`PipelineError::UnknownStyle`] for a style the model does not translate into;
    /// [`PipelineError::Warp`] or [`PipelineError::Rbf`] for a cycle of the wrong width, with a NaN, or too short
    /// for a warp (fewer than 2 frames); [`PipelineError::IncompleteModel`] for a baseline method on a model file
    /// written before the style means were stored.
    pub fn cycle_change_into(
        &mut self,
        model: &StyleModel,
        pose: ArrayView2<'_, f64>,
        style: &str,
        method: TranslationMethod,
        out: &mut Array2<f64>,
    ) -> Result<()> {
        let translator = model.translator(style)?;
        self.warp_cycle(model, pose)?;
        self.warped_change_into(translator, method, out)
    }

    /// One style's change to the cycle [`TranslateSession::warp_cycle`] warped last, in the cycle's frames and
    /// smoothed, into `out`.
    pub(crate) fn warped_change_into(
        &mut self,
        t: &Translator,
        method: TranslationMethod,
        out: &mut Array2<f64>,
    ) -> Result<()> {
        self.styles
            .change_into(t, &self.warped, method, &mut self.change)?;
        self.back_into(Summed::One, out)
    }

    /// The weighted change of `targets` to one encoded cycle, in its own frames and smoothed, into `out`: the
    /// styles' changes at full weight summed by weight on the reference, then smoothed and warped back.
    pub(crate) fn weighted_change_into<'a>(
        &mut self,
        model: &StyleModel,
        pose: ArrayView2<'_, f64>,
        targets: impl Iterator<Item = (&'a Translator, f64)>,
        method: TranslationMethod,
        out: &mut Array2<f64>,
    ) -> Result<()> {
        self.warp_cycle(model, pose)?;
        resize(&mut self.sum, self.warped.dim());
        self.sum.fill(0.0);
        for (translator, weight) in targets {
            if weight == 0.0 {
                continue;
            }
            self.styles
                .change_into(translator, &self.warped, method, &mut self.change)?;
            self.sum.scaled_add(weight, &self.change);
        }
        self.back_into(Summed::Weighted, out)
    }

    /// `pose` warped onto the model's reference (`warped`), with the warp's inverse.
    pub(crate) fn warp_cycle(
        &mut self,
        model: &StyleModel,
        pose: ArrayView2<'_, f64>,
    ) -> Result<()> {
        if self.warper.plan() != &model.plan {
            self.warper = model.plan.prepare()?;
        }
        let reference = model.reference.view();
        self.warper.warp_into(reference, pose, &mut self.warp)?;
        resize(&mut self.warped, (reference.nrows(), pose.ncols()));
        self.warp.apply_into(pose, self.warped.view_mut())?;
        self.warp.inverse_into(&mut self.inverse);
        Ok(())
    }

    /// `change` (one style's) or `sum` (the weighted styles') smoothed over frames and warped back onto the
    /// cycle's frames, into `out`.
    fn back_into(&mut self, which: Summed, out: &mut Array2<f64>) -> Result<()> {
        let from = match which {
            Summed::One => &self.change,
            Summed::Weighted => &self.sum,
        };
        resize(&mut self.smoothed, from.dim());
        smooth_frames_into(from.view(), self.smoothed.view_mut());
        resize(out, (self.inverse.output_len(), from.ncols()));
        self.inverse
            .apply_into(self.smoothed.view(), out.view_mut())?;
        Ok(())
    }
}

impl StyleChange {
    /// The change `method` makes to the warped cycle `x` (reference frames × pose features) for one style at
    /// full weight, before smoothing, into `change`.
    pub(crate) fn change_into(
        &mut self,
        t: &Translator,
        x: &Array2<f64>,
        method: TranslationMethod,
        change: &mut Array2<f64>,
    ) -> Result<()> {
        resize(change, x.dim());
        match method {
            TranslationMethod::Networks if t.residual => self.residual_change(t, x, change)?,
            TranslationMethod::Networks => self.network_change(t, x, change)?,
            TranslationMethod::MeanStyle => {
                let style = stored_mean(&t.style_mean, x)?;
                Zip::from(change)
                    .and(style)
                    .and(x)
                    .for_each(|c, &s, &x| *c = s - x);
            }
            TranslationMethod::MeanOffset => {
                let style = stored_mean(&t.style_mean, x)?;
                let neutral = stored_mean(&t.neutral_mean, x)?;
                Zip::from(change)
                    .and(style)
                    .and(neutral)
                    .for_each(|c, &s, &n| *c = s - n);
            }
        }
        Ok(())
    }

    /// The residual form ([`crate::translators`]): input + the style's mean offset + the networks' residual, the
    /// residual faded out where a DOF's network does not cover the input, the result kept in the training range;
    /// minus the input.
    fn residual_change(
        &mut self,
        t: &Translator,
        x: &Array2<f64>,
        change: &mut Array2<f64>,
    ) -> Result<()> {
        if t.style_mean.dim() != x.dim() || t.neutral_mean.dim() != x.dim() {
            return Err(PipelineError::IncompleteModel {
                task: "translate",
                reason: format!(
                    "the translator into `{}` holds no style means of the reference's shape",
                    t.style
                ),
            });
        }
        standardise(x, t, &mut self.standard);
        // `outputs` holds the linear part, the standardised input plus the style's mean offset.
        resize(&mut self.outputs, x.dim());
        Zip::from(self.outputs.rows_mut())
            .and(self.standard.rows())
            .and(t.style_mean.rows())
            .and(t.neutral_mean.rows())
            .for_each(|mut linear, standard, style, neutral| {
                Zip::from(&mut linear)
                    .and(standard)
                    .and(style)
                    .and(neutral)
                    .and(&t.scale)
                    .for_each(|l, &z, &s, &n, &k| *l = z + (s - n) / k);
            });
        let Some(ensemble) = &t.ensemble else {
            unstandardise(self.outputs.view(), x.view(), t, change.view_mut());
            return Ok(());
        };
        resize(&mut self.inputs, x.dim());
        Zip::from(self.inputs.rows_mut())
            .and(self.standard.rows())
            .for_each(|mut i, z| {
                Zip::from(&mut i)
                    .and(z)
                    .and(&t.input_scale)
                    .for_each(|i, &z, &s| *i = z / s);
            });
        // The residual goes into `standard`, free once the inputs are made.
        let residual = &mut self.standard;
        ensemble.predict_into(self.inputs.view(), residual.view_mut(), &mut self.scratch)?;
        self.support.resize(x.ncols(), 0.0);
        // Only supports below `COVERED` change anything (`keep` is 1 from there on).
        ensemble.support_up_to_into(
            self.inputs.view(),
            COVERED,
            &mut self.support,
            &mut self.scratch,
        )?;
        for (j, &a) in self.support.iter().enumerate() {
            let keep = (a / COVERED).min(1.0);
            if keep < 1.0 {
                residual.column_mut(j).mapv_inplace(|v| v * keep);
            }
        }
        // The residual may not take a value past the training range; the linear part itself is kept as it is.
        let bounded = t.low.dim() == x.dim() && t.high.dim() == x.dim();
        Zip::from(&mut *residual)
            .and(&self.outputs)
            .for_each(|r, &l| *r += l);
        if bounded {
            Zip::from(&mut *residual)
                .and(&self.outputs)
                .and(&t.low)
                .and(&t.high)
                .for_each(|v, &l, &lo, &hi| *v = v.max(lo.min(l)).min(hi.max(l)));
        }
        unstandardise(residual.view(), x.view(), t, change.view_mut());
        Ok(())
    }

    /// The paper's form: the networks map to the stylistic trajectory (with a bias), with two guards against
    /// extrapolation, which leave inputs like the training ones (nearly) alone; minus the input.
    ///
    /// - A network's output stays inside the range of the stylistic training cycles, frame by frame and feature
    ///   by feature: fitted with nearly as many neurons as distinct inputs, its weights can be large and cancel,
    ///   and an input between or beside the training ones then gets a value no training cycle had (with few
    ///   training takes, hundreds of degrees).
    /// - Far from every centre of a DOF's network, the network gives its bias, which was fitted together with the
    ///   neurons and is no prediction (with few training takes, held-out inputs can lie hundreds of training
    ///   standard deviations away in some features). So each DOF's output moves from the network's to the input
    ///   plus the style's mean offset as the network's largest activation falls below [`COVERED`]: linearly in
    ///   the activation, all the way at none.
    ///
    /// On Bandai dataset-2, 0.07-0.4 % of the DOFs of held-out cycles are below [`COVERED`]; on dataset-1, where
    /// each fold has one normal training take, 99 %.
    fn network_change(
        &mut self,
        t: &Translator,
        x: &Array2<f64>,
        change: &mut Array2<f64>,
    ) -> Result<()> {
        let ensemble = t
            .ensemble
            .as_ref()
            .ok_or_else(|| PipelineError::IncompleteModel {
                task: "translate",
                reason: format!("the translator into `{}` has no networks", t.style),
            })?;
        standardise(x, t, &mut self.standard);
        resize(&mut self.outputs, x.dim());
        let y = &mut self.outputs;
        ensemble.predict_into(self.standard.view(), y.view_mut(), &mut self.scratch)?;
        // Models written before the ranges and means were kept have neither guard.
        if t.low.dim() == y.dim() && t.high.dim() == y.dim() {
            Zip::from(&mut *y)
                .and(&t.low)
                .and(&t.high)
                .for_each(|v, &lo, &hi| *v = v.max(lo).min(hi));
        }
        if t.style_mean.dim() == x.dim() && t.neutral_mean.dim() == x.dim() {
            self.support.resize(x.ncols(), 0.0);
            ensemble.support_up_to_into(
                self.standard.view(),
                COVERED,
                &mut self.support,
                &mut self.scratch,
            )?;
            for (j, &a) in self.support.iter().enumerate() {
                let keep = (a / COVERED).min(1.0);
                if keep < 1.0 {
                    let k = t.scale[j];
                    Zip::from(y.column_mut(j))
                        .and(self.standard.column(j))
                        .and(t.style_mean.column(j))
                        .and(t.neutral_mean.column(j))
                        .for_each(|v, &z, &s, &n| {
                            let fallback = z + (s - n) / k;
                            *v = *v * keep + (1.0 - keep) * fallback;
                        });
                }
            }
        }
        unstandardise(y.view(), x.view(), t, change.view_mut());
        Ok(())
    }
}

/// Which change [`TranslateSession::back_into`] takes.
#[derive(Clone, Copy)]
enum Summed {
    One,
    Weighted,
}

/// `(x − mean) / scale` per pose feature, into `out`.
fn standardise(x: &Array2<f64>, t: &Translator, out: &mut Array2<f64>) {
    resize(out, x.dim());
    Zip::from(out.rows_mut())
        .and(x.rows())
        .for_each(|mut o, x| {
            Zip::from(&mut o)
                .and(x)
                .and(&t.mean)
                .and(&t.scale)
                .for_each(|o, &x, &m, &s| *o = (x - m) / s);
        });
}

/// `y · scale + mean − x` per pose feature (the standardised output back in the features' units, minus the
/// input), into `out`.
fn unstandardise(
    y: ArrayView2<'_, f64>,
    x: ArrayView2<'_, f64>,
    t: &Translator,
    mut out: ArrayViewMut2<'_, f64>,
) {
    Zip::from(out.rows_mut())
        .and(y.rows())
        .and(x.rows())
        .for_each(|mut o, y, x| {
            Zip::from(&mut o)
                .and(y)
                .and(x)
                .and(&t.scale)
                .and(&t.mean)
                .for_each(|o, &y, &x, &s, &m| *o = y * s + m - x);
        });
}

/// A stored mean of the reference's shape, or the error of a model written before the means were stored.
fn stored_mean<'a>(mean: &'a Array2<f64>, like: &Array2<f64>) -> Result<&'a Array2<f64>> {
    if mean.dim() == like.dim() {
        Ok(mean)
    } else {
        Err(PipelineError::IncompleteModel {
            task: "run the baseline translations",
            reason: "it holds no style means (written by an older version); retrain it".into(),
        })
    }
}
