//! The trained style model: what [`StyleModelParams::fit`] learns from labelled takes (METHOD §0-§6).

use std::collections::BTreeSet;

use motionstyle_decomp::Pca;
use motionstyle_mocap::Skeleton;
use motionstyle_mocap::cycles::{CycleParams, Segmentation};
use motionstyle_mocap::pose::PoseEncoder;
use motionstyle_rbfnn::{
    ClassificationEnsemble, StyleSequences, TranslationEnsemble, median_pairwise_distance,
};
use motionstyle_warp::select_reference;
use ndarray::{Array1, Array2, ArrayView2, Axis};
use serde::{Deserialize, Serialize};

use crate::classify::ModelSequence;
use crate::params::{StyleModelParams, ValidStyleModelParams};
use crate::prepare::{LabelledClip, SequenceRef, WarpPlan, check_layouts, sequences_of};
use crate::progress::{Progress, Stage};
use crate::translators::{SettingChoice, TranslationData, TranslationSetting, train_residual};
use crate::{PipelineError, Result};

/// Typical timing of a style, so translated motion can take the style's tempo and speed (METHOD §6).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StyleTiming {
    /// The style.
    pub style: String,
    /// Median sequence (cycle) duration, seconds.
    pub cycle_seconds: f64,
    /// Median horizontal speed of the body over a sequence, length units per second.
    pub speed: f64,
    /// Training sequences of the style.
    pub sequences: usize,
}

/// One target style's translator: per-DOF networks on standardised trajectories.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct Translator {
    pub(crate) style: String,
    /// The per-DOF networks; `None` when the inner folds chose the linear part alone (residual form).
    pub(crate) ensemble: Option<TranslationEnsemble>,
    /// Residual form ([`crate::translators`]): the networks learn stylistic − (neutral + mean offset). False in
    /// files written before it, whose networks learned the stylistic trajectory itself.
    #[serde(default)]
    pub(crate) residual: bool,
    /// Residual form: per DOF, the scale the standardised input trajectory is divided by before the network.
    #[serde(default)]
    pub(crate) input_scale: Array1<f64>,
    /// Residual form: the networks' setting (`None`: no network).
    #[serde(default)]
    pub(crate) setting: Option<TranslationSetting>,
    /// Residual form: how the setting was chosen.
    #[serde(default)]
    pub(crate) choice: Option<SettingChoice>,
    /// Per pose feature: the neutral training mean and scale used to standardise inputs and outputs.
    pub(crate) mean: Array1<f64>,
    pub(crate) scale: Array1<f64>,
    /// Mean warped trajectory (reference frames × pose features) of the style's and of the neutral training
    /// sequences: the baselines of [`crate::TranslationMethod`]. Empty in files written before they were kept.
    #[serde(default)]
    pub(crate) style_mean: Array2<f64>,
    #[serde(default)]
    pub(crate) neutral_mean: Array2<f64>,
    /// Per reference frame and pose feature, the smallest and largest standardised value of the stylistic
    /// training sequences: the networks' outputs are kept inside. Empty in files written before they were kept.
    #[serde(default)]
    pub(crate) low: Array2<f64>,
    #[serde(default)]
    pub(crate) high: Array2<f64>,
}

/// What training saw, kept in the model for provenance.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TrainingSummary {
    /// The training takes' names (files), in training order.
    pub takes: Vec<String>,
    /// The sequences cut from them.
    pub sequences: Vec<SequenceRef>,
    /// Takes used whole because they hold no complete gait cycle.
    pub whole_takes: Vec<usize>,
    /// Sequences that the warper could not take and that were linearly resampled instead.
    pub resampled: usize,
    /// Index (into `sequences`) of the warping reference.
    pub reference: usize,
}

/// A trained model: pose encoding, warping reference, PCA, one classification ensemble per style and, when a
/// neutral style was named, one translation ensemble per other style.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StyleModel {
    pub(crate) styles: Vec<String>,
    pub(crate) neutral: Option<String>,
    pub(crate) segmentation: Segmentation,
    /// Files written before the settings were stored hold none: they get the defaults, which they were trained with.
    #[serde(default)]
    pub(crate) cycles: CycleParams,
    pub(crate) encoder: PoseEncoder,
    pub(crate) plan: WarpPlan,
    pub(crate) reference: Array2<f64>,
    pub(crate) pca: Pca,
    pub(crate) classifier: ClassificationEnsemble,
    /// The classification networks' ridge parameter per training sequence (0 in files written before it).
    #[serde(default)]
    pub(crate) classify_lambda: f64,
    pub(crate) translators: Vec<Translator>,
    pub(crate) timing: Vec<StyleTiming>,
    pub(crate) blend_frames: usize,
    /// Files written before foot planting existed translate with it.
    #[serde(default = "yes")]
    pub(crate) foot_planting: bool,
    pub(crate) summary: TrainingSummary,
}

fn yes() -> bool {
    true
}

impl ValidStyleModelParams {
    /// Trains a model on labelled takes.
    ///
    /// Every take is cut into sequences (gait cycles, or whole takes, as the parameters say), encoded (pose
    /// channels in the heading frame), and warped onto one reference chosen by global similarity. PCA on the
    /// warped postures gives the coefficient trajectories the classification ensembles learn; with a neutral
    /// style, each other style's translation ensemble learns neutral → stylistic trajectories from pairs. The
    /// world's vertical, unless the parameters set it, is read from the takes first
    /// ([`StyleModelParams::with_detected_up`]) and kept in the model.
    ///
    /// # Errors
    /// Takes with different skeletons ([`PipelineError::SkeletonMismatch`]); fewer than two
    /// styles; a style (or the neutral style) without sequences; and the lower crates' errors (no foot joint to
    /// find cycles with, NaN, too few frames...).
    pub fn fit(&self, takes: &[LabelledClip]) -> Result<StyleModel> {
        self.fit_with_progress(takes, &mut |_| {})
    }

    /// [`ValidStyleModelParams::fit`], telling `progress` how far it got after each step (a take segmented, a sequence
    /// encoded or warped, an ensemble trained), for a progress bar on long training runs.
    ///
    /// # Errors
    /// As [`ValidStyleModelParams::fit`].
    pub fn fit_with_progress(
        &self,
        takes: &[LabelledClip],
        progress: &mut dyn FnMut(Progress),
    ) -> Result<StyleModel> {
        let (mut one, _) = self.fit_factors(takes, &[self.spread_factor], false, progress)?;
        one.pop().ok_or_else(|| PipelineError::InvalidParameter {
            name: "spread_factor",
            reason: "no model".into(),
        })
    }

    /// One model per classification spread factor of `factors`, each the model
    /// [`ValidStyleModelParams::fit`] trains with [`StyleModelParams::spread_factor`] set to that factor, to the
    /// bit, for less: the cycles, the encoding, the reference, the warping and the PCA are made once for all of
    /// them, and so are the translators where the factor does not reach them (the residual form, or a given
    /// [`StyleModelParams::translate_spread_factor`]). For choosing the spread by cross-validation.
    ///
    /// # Errors
    /// As [`ValidStyleModelParams::fit`], and [`PipelineError::InvalidParameter`] naming `spread_factor` for a
    /// factor that is not finite and positive.
    pub fn fit_spread_factors(
        &self,
        takes: &[LabelledClip],
        factors: &[f64],
    ) -> Result<Vec<StyleModel>> {
        self.check_factors(factors)?;
        Ok(self.fit_factors(takes, factors, false, &mut |_| {})?.0)
    }

    /// [`ValidStyleModelParams::fit_spread_factors`], and beside the models every training take's sequences as
    /// they see them: entry `k` is what [`StyleModel::sequences`] gives for `takes[k]`, to the bit, kept from
    /// the fit instead of cut, encoded and warped again (the models share cycles, encoding, reference and PCA,
    /// so one list serves all). For cross-validations that need the training set's features too.
    ///
    /// # Errors
    /// As [`ValidStyleModelParams::fit_spread_factors`].
    pub fn fit_spread_factors_with_sequences(
        &self,
        takes: &[LabelledClip],
        factors: &[f64],
    ) -> Result<(Vec<StyleModel>, Vec<TakeSequences>)> {
        self.check_factors(factors)?;
        self.fit_factors(takes, factors, true, &mut |_| {})
    }

    /// Each factor checked as a spread factor of these parameters.
    fn check_factors(&self, factors: &[f64]) -> Result<()> {
        for &f in factors {
            self.0.clone().spread_factor(f).check()?;
        }
        Ok(())
    }

    /// One model per entry of `variants`, each the model that variant trains on `takes`
    /// ([`StyleModelParams::fit`]), to the bit, where the variants differ from these parameters only in how
    /// the translators are trained: [`StyleModelParams::pairing`], [`StyleModelParams::residual`] and the
    /// translation λ, spread factor, goal and neuron cap. The cycles, the encoding, the reference, the warping,
    /// the PCA and the classifier are made once for all of them; only the translators are trained per
    /// variant. For comparing translator settings on one training set.
    ///
    /// # Errors
    /// As [`ValidStyleModelParams::fit`], a variant's own check's, and [`PipelineError::InvalidParameter`]
    /// naming `variants` for a variant that differs from these parameters in anything else.
    pub fn fit_translator_variants(
        &self,
        takes: &[LabelledClip],
        variants: &[StyleModelParams],
    ) -> Result<Vec<StyleModel>> {
        for (k, v) in variants.iter().enumerate() {
            let v = v.clone().check()?;
            if with_translator_settings(&self.0, &v) != *v {
                return Err(PipelineError::InvalidParameter {
                    name: "variants",
                    reason: format!(
                        "variant {k} differs from the shared parameters in more than its translator settings"
                    ),
                });
            }
        }
        if variants.is_empty() {
            return Ok(Vec::new());
        }
        let progress = &mut |_| {};
        let Prepared {
            params,
            shared,
            warped,
            coefs,
            labels,
            seq_take,
            ..
        } = self.prepare(takes, progress)?;
        let styles = &shared.styles;
        let classify_lambda = choose_classify_lambda(&params, styles, &coefs, &labels, &seq_take)?;
        let classifier = train_classifier(&params, styles, &coefs, &labels, classify_lambda)?;
        let mut warped = Some(warped);
        let mut own = Vec::with_capacity(variants.len());
        for (k, v) in variants.iter().enumerate() {
            let params = with_translator_settings(&params, v);
            let translators = match &params.neutral {
                None => Vec::new(),
                Some(neutral) => {
                    // The last variant takes the warped sequences, the others a copy.
                    let w = if k + 1 == variants.len() {
                        warped.take()
                    } else {
                        warped.clone()
                    };
                    fit_translators(
                        &params,
                        takes,
                        &shared.summary,
                        styles,
                        neutral,
                        &labels,
                        w.unwrap_or_default(),
                        progress,
                    )?
                }
            };
            own.push((classifier.clone(), classify_lambda, translators));
        }
        Ok(shared.into_models(&params, own))
    }

    /// What every model of one training set shares, made once: the parameters with the vertical found, the
    /// styles, the cycles and their encoding, the reference and the warping, the PCA and its trajectories.
    fn prepare<'t>(
        &self,
        takes: &'t [LabelledClip],
        progress: &mut dyn FnMut(Progress),
    ) -> Result<Prepared<'t>> {
        check_layouts(takes)?;
        let clips: Vec<&motionstyle_mocap::Clip> = takes.iter().map(|t| &t.clip).collect();
        // The vertical, when not given, from the takes (stored through the cycle settings and the encoder).
        let params = self.with_detected_up(&clips);
        let styles = training_styles(&params, takes)?;
        let mut summary = segment_takes(&params, takes, &styles, progress)?;
        let encoder = params.pose.fit(&clips)?;
        let (poses, timing_raw) = encode_sequences(&encoder, takes, &summary, progress)?;
        let (reference, plan, warped, resampled) =
            warp_sequences(&params, poses, &mut summary, progress)?;
        let labels: Vec<&str> = summary
            .sequences
            .iter()
            .map(|q| takes[q.take].style.as_str())
            .collect();

        // PCA on the warped postures, then the classification ensembles on coefficient trajectories.
        let r = params
            .components
            .min(encoder.n_pose_features())
            .min(reference.nrows());
        let wviews: Vec<ArrayView2<'_, f64>> = warped.iter().map(|w| w.view()).collect();
        let pca = Pca::params(r).fit_stacked(&wviews)?;
        let coefs: Vec<Array2<f64>> = warped
            .iter()
            .map(|w| pca.transform(w.view()))
            .collect::<std::result::Result<_, _>>()?;
        let seq_take: Vec<usize> = summary.sequences.iter().map(|q| q.take).collect();
        let timing = style_timing(&styles, &labels, &timing_raw);
        Ok(Prepared {
            params,
            shared: Shared {
                styles,
                summary,
                encoder,
                plan,
                reference,
                pca,
                timing,
            },
            warped,
            resampled,
            coefs,
            labels,
            seq_take,
        })
    }

    /// The models of `factors`, and with `keep_sequences` the training takes' sequences (else an empty list).
    fn fit_factors(
        &self,
        takes: &[LabelledClip],
        factors: &[f64],
        keep_sequences: bool,
        progress: &mut dyn FnMut(Progress),
    ) -> Result<(Vec<StyleModel>, Vec<TakeSequences>)> {
        let Prepared {
            params,
            shared,
            warped,
            resampled,
            coefs,
            labels,
            seq_take,
        } = self.prepare(takes, progress)?;
        let params = &params;
        let (styles, summary) = (&shared.styles, &shared.summary);
        progress(Progress::new(Stage::Classifier, 0, 1));
        // The translators see the spread factor only in the paper's form without a translation spread of their own.
        let shared_translators = params.residual || params.translate_spread_factor.is_some();
        let mut translators: Option<Vec<Translator>> = None;
        // Kept for the training sequences only where the translators take the warped postures.
        let kept_warped = (keep_sequences && params.neutral.is_some()).then(|| warped.clone());
        let mut warped = Some(warped);
        // Per factor: its classifier, λ and translators; the rest is every factor's.
        let mut own = Vec::with_capacity(factors.len());
        for (k, &factor) in factors.iter().enumerate() {
            let params = &params.clone().spread_factor(factor);
            let classify_lambda =
                choose_classify_lambda(params, styles, &coefs, &labels, &seq_take)?;
            let classifier = train_classifier(params, styles, &coefs, &labels, classify_lambda)?;
            let last = k + 1 == factors.len();
            let translators = match (&params.neutral, translators.take()) {
                (None, _) => Vec::new(),
                (Some(_), Some(t)) if shared_translators => {
                    if !last {
                        translators = Some(t.clone());
                    }
                    t
                }
                (Some(neutral), _) => {
                    // The last model to fit them takes the warped sequences, the others a copy.
                    let w = if shared_translators || last {
                        warped.take()
                    } else {
                        warped.clone()
                    };
                    let t = fit_translators(
                        params,
                        takes,
                        summary,
                        styles,
                        neutral,
                        &labels,
                        w.unwrap_or_default(),
                        progress,
                    )?;
                    if shared_translators && !last {
                        translators = Some(t.clone());
                    }
                    t
                }
            };
            own.push((classifier, classify_lambda, translators));
        }
        let sequences = if keep_sequences {
            let warped = warped.take().or(kept_warped).unwrap_or_default();
            take_sequences(takes.len(), summary, warped, coefs, &resampled)
        } else {
            Vec::new()
        };
        let models = shared.into_models(params, own);
        progress(Progress::new(Stage::Done, 1, 1));
        Ok((models, sequences))
    }
}

impl StyleModel {
    /// The classification networks' ridge parameter per training sequence (chosen in training, or given).
    pub fn classify_lambda(&self) -> f64 {
        self.classify_lambda
    }

    /// Per translation style, the residual networks' setting (`None`: the linear part alone, or a model in the
    /// paper's form) and how it was chosen.
    pub fn translation_settings(
        &self,
    ) -> Vec<(&str, Option<TranslationSetting>, Option<&SettingChoice>)> {
        self.translators
            .iter()
            .map(|t| (t.style.as_str(), t.setting, t.choice.as_ref()))
            .collect()
    }

    /// The styles the model classifies, in label order.
    pub fn styles(&self) -> &[String] {
        &self.styles
    }

    /// The neutral style, when the model translates.
    pub fn neutral(&self) -> Option<&str> {
        self.neutral.as_deref()
    }

    /// The styles the model can translate into.
    pub fn translation_styles(&self) -> Vec<&str> {
        self.translators.iter().map(|t| t.style.as_str()).collect()
    }

    /// The skeleton clips must have (its layout: joint names, parents and channels).
    pub fn skeleton(&self) -> &Skeleton {
        self.encoder.skeleton()
    }

    /// How takes are cut into sequences.
    pub fn segmentation(&self) -> Segmentation {
        self.segmentation
    }

    /// The warping plan (method, COW segment and slack).
    pub fn warp_plan(&self) -> WarpPlan {
        self.plan
    }

    /// Frames of the warping reference: every sequence is learned in this time base.
    pub fn reference_frames(&self) -> usize {
        self.reference.nrows()
    }

    /// The fitted PCA (pose features of warped postures).
    pub fn pca(&self) -> &Pca {
        &self.pca
    }

    /// The pose encoder.
    pub fn encoder(&self) -> &PoseEncoder {
        &self.encoder
    }

    /// Typical timing of each style.
    pub fn timing(&self) -> &[StyleTiming] {
        &self.timing
    }

    /// What training saw.
    pub fn summary(&self) -> &TrainingSummary {
        &self.summary
    }

    /// The cycle-detection settings, used on new clips as in training (stored in model files).
    pub fn cycle_params(&self) -> &CycleParams {
        &self.cycles
    }

    /// Replaces the cycle-detection settings used on new clips (for clips recorded differently from the
    /// training takes, e.g. with another foot joint name).
    pub fn set_cycle_params(&mut self, params: CycleParams) {
        self.cycles = params;
    }

    /// The translator into `style`.
    pub(crate) fn translator(&self, style: &str) -> Result<&Translator> {
        self.translators
            .iter()
            .find(|t| t.style == style)
            .ok_or_else(|| PipelineError::UnknownStyle {
                style: style.to_owned(),
                known: self
                    .translation_styles()
                    .into_iter()
                    .map(String::from)
                    .collect(),
            })
    }
}

/// What [`ValidStyleModelParams::prepare`] makes: the parts every model of one training set shares, and what
/// their classifiers and translators are trained on.
struct Prepared<'t> {
    /// The parameters, with the vertical found.
    params: StyleModelParams,
    shared: Shared,
    /// Each sequence warped onto the reference, and whether it was linearly resampled instead.
    warped: Vec<Array2<f64>>,
    resampled: Vec<bool>,
    /// Each sequence's PC trajectory, style and take.
    coefs: Vec<Array2<f64>>,
    labels: Vec<&'t str>,
    seq_take: Vec<usize>,
}

/// The parts of a model that do not depend on its classifier or translators.
struct Shared {
    styles: Vec<String>,
    summary: TrainingSummary,
    encoder: PoseEncoder,
    plan: WarpPlan,
    reference: Array2<f64>,
    pca: Pca,
    timing: Vec<StyleTiming>,
}

impl Shared {
    /// One model per entry of `own` (a classifier, its λ and the translators), in order, with `params`'s
    /// settings: the last takes these parts, the others copies.
    fn into_models(
        self,
        params: &StyleModelParams,
        mut own: Vec<(ClassificationEnsemble, f64, Vec<Translator>)>,
    ) -> Vec<StyleModel> {
        let Some((classifier, classify_lambda, translators)) = own.pop() else {
            return Vec::new();
        };
        let last = StyleModel {
            styles: self.styles,
            neutral: params.neutral.clone(),
            segmentation: params.segmentation,
            cycles: params.cycles.clone(),
            encoder: self.encoder,
            plan: self.plan,
            reference: self.reference,
            pca: self.pca,
            classifier,
            classify_lambda,
            translators,
            timing: self.timing,
            blend_frames: params.blend_frames,
            foot_planting: params.foot_planting,
            summary: self.summary,
        };
        let mut models: Vec<StyleModel> = own
            .into_iter()
            .map(|(classifier, classify_lambda, translators)| StyleModel {
                classifier,
                classify_lambda,
                translators,
                ..last.clone()
            })
            .collect();
        models.push(last);
        models
    }
}

/// `shared` with the translator settings of `variant`: its pairing, form, and translation λ, spread factor,
/// goal and neuron cap.
fn with_translator_settings(
    shared: &StyleModelParams,
    variant: &StyleModelParams,
) -> StyleModelParams {
    StyleModelParams {
        pairing: variant.pairing,
        residual: variant.residual,
        translate_lambda: variant.translate_lambda,
        translate_spread_factor: variant.translate_spread_factor,
        translate_goal_fraction: variant.translate_goal_fraction,
        translate_neurons: variant.translate_neurons,
        ..shared.clone()
    }
}

/// The training styles, sorted: at least two, the neutral one among them.
fn training_styles(params: &StyleModelParams, takes: &[LabelledClip]) -> Result<Vec<String>> {
    let styles: Vec<String> = takes
        .iter()
        .map(|t| t.style.clone())
        .collect::<BTreeSet<_>>()
        .into_iter()
        .collect();
    if styles.len() < 2 {
        return Err(PipelineError::TooFewStyles(styles));
    }
    if let Some(n) = &params.neutral
        && !styles.contains(n)
    {
        return Err(PipelineError::UnknownStyle {
            style: n.clone(),
            known: styles,
        });
    }
    Ok(styles)
}

/// The takes cut into sequences (a summary that lists them); every style must keep one.
fn segment_takes(
    params: &StyleModelParams,
    takes: &[LabelledClip],
    styles: &[String],
    progress: &mut dyn FnMut(Progress),
) -> Result<TrainingSummary> {
    let mut summary = TrainingSummary {
        takes: takes.iter().map(|t| t.name.clone()).collect(),
        ..Default::default()
    };
    for (k, t) in takes.iter().enumerate() {
        progress(Progress::new(Stage::Segmenting, k, takes.len()));
        let (ranges, whole) = sequences_of(&t.clip, params.segmentation, &params.cycles)
            .map_err(|e| e.in_take(&t.name))?;
        if whole {
            summary.whole_takes.push(k);
        }
        summary
            .sequences
            .extend(ranges.into_iter().map(|r| SequenceRef {
                take: k,
                start: r.start,
                end: r.end,
            }));
    }
    for s in styles {
        if !summary.sequences.iter().any(|q| &takes[q.take].style == s) {
            return Err(PipelineError::EmptyStyle {
                style: s.clone(),
                hint: " (no gait cycle found in its takes: try segmentation `whole` or `auto`)"
                    .into(),
            });
        }
    }
    Ok(summary)
}

/// A sequence's duration in seconds and its horizontal speed.
type SequenceTiming = (f64, f64);

/// Every sequence's pose features, and its duration and speed.
fn encode_sequences(
    encoder: &PoseEncoder,
    takes: &[LabelledClip],
    summary: &TrainingSummary,
    progress: &mut dyn FnMut(Progress),
) -> Result<(Vec<Array2<f64>>, Vec<SequenceTiming>)> {
    let n_seq = summary.sequences.len();
    let mut poses = Vec::with_capacity(n_seq);
    let mut timing_raw = Vec::with_capacity(n_seq);
    // The sequences are listed take by take: each take's are encoded together, its whole-take work done once.
    for group in summary.sequences.chunk_by(|a, b| a.take == b.take) {
        progress(Progress::new(Stage::Encoding, poses.len(), n_seq));
        let clip = &takes[group[0].take].clip;
        let ranges: Vec<_> = group.iter().map(|q| q.start..q.end).collect();
        for e in encoder.encode_ranges(clip, &ranges)? {
            timing_raw.push(sequence_timing(
                e.displacement.view(),
                clip.frame_time(),
                encoder.up().index(),
            ));
            poses.push(e.pose);
        }
    }
    Ok((poses, timing_raw))
}

/// A take's sequences as [`StyleModel::sequences`] gives them, and whether the take was taken whole
/// ([`ValidStyleModelParams::fit_spread_factors_with_sequences`]).
pub type TakeSequences = (Vec<ModelSequence>, bool);

/// At most this many sequences compete to be the warping reference (METHOD §2's global similarity is computed
/// over every pair of them); a larger training set offers an evenly spaced subset of its sequences, in training
/// order.
pub const REFERENCE_POOL: usize = 1000;

/// The reference, its warping plan, every sequence warped onto it, and whether each was resampled instead.
type WarpedSet = (Array2<f64>, WarpPlan, Vec<Array2<f64>>, Vec<bool>);

/// One reference for the whole set (recorded in the summary), and every sequence warped onto it with one path
/// for all its channels, and whether each was linearly resampled instead.
fn warp_sequences(
    params: &StyleModelParams,
    poses: Vec<Array2<f64>>,
    summary: &mut TrainingSummary,
    progress: &mut dyn FnMut(Progress),
) -> Result<WarpedSet> {
    // The reference is chosen among at most REFERENCE_POOL evenly spaced sequences (all of them below that):
    // the similarity of every pair costs N², the rest of training N.
    let pool = motionstyle_rbfnn::candidate_samples(poses.len(), Some(REFERENCE_POOL));
    let views: Vec<ArrayView2<'_, f64>> = pool.iter().map(|&i| poses[i].view()).collect();
    let selection = select_reference(&views)?;
    summary.reference = pool[selection.index];
    let reference = poses[summary.reference].clone();
    let plan = WarpPlan::new(
        params.warp,
        reference.nrows(),
        params.segment_fraction,
        params.slack,
    );
    // The plan checked once, its buffers reused; each sequence's pose is dropped once warped (a large corpus
    // holds one of the two at a time).
    let mut warper = plan.prepare()?;
    let mut warp = motionstyle_warp::Warp::identity(1);
    let total = poses.len();
    let mut warped = Vec::with_capacity(total);
    let mut flags = Vec::with_capacity(total);
    for (i, p) in poses.into_iter().enumerate() {
        progress(Progress::new(Stage::Warping, i, total));
        let resampled = warper.warp_into(reference.view(), p.view(), &mut warp)?;
        summary.resampled += usize::from(resampled);
        flags.push(resampled);
        warped.push(warp.apply(p.view())?);
    }
    Ok((reference, plan, warped, flags))
}

/// Each of `n` takes' sequences as [`StyleModel::sequences`] gives them, from the fit's warped postures and
/// coefficients (the summary lists sequences take by take), and whether the take was taken whole.
fn take_sequences(
    n: usize,
    summary: &TrainingSummary,
    warped: Vec<Array2<f64>>,
    coefficients: Vec<Array2<f64>>,
    resampled: &[bool],
) -> Vec<TakeSequences> {
    let mut out: Vec<TakeSequences> = (0..n).map(|_| (Vec::new(), false)).collect();
    for &k in &summary.whole_takes {
        if let Some((_, whole)) = out.get_mut(k) {
            *whole = true;
        }
    }
    for (((q, w), c), &r) in summary
        .sequences
        .iter()
        .zip(warped)
        .zip(coefficients)
        .zip(resampled)
    {
        if let Some((list, _)) = out.get_mut(q.take) {
            list.push(ModelSequence {
                range: q.start..q.end,
                warped: w,
                coefficients: c,
                resampled: r,
            });
        }
    }
    out
}

/// Each style's median cycle duration and speed over its sequences (`labels` gives each sequence's style).
fn style_timing(
    styles: &[String],
    labels: &[&str],
    timing_raw: &[SequenceTiming],
) -> Vec<StyleTiming> {
    styles
        .iter()
        .map(|s| {
            let idx: Vec<usize> = (0..timing_raw.len()).filter(|&i| labels[i] == s).collect();
            StyleTiming {
                style: s.clone(),
                cycle_seconds: median(idx.iter().map(|&i| timing_raw[i].0).collect()),
                speed: median(idx.iter().map(|&i| timing_raw[i].1).collect()),
                sequences: idx.len(),
            }
        })
        .collect()
}

/// The translators from `neutral` into each other style, on the warped sequences standardised by the neutral
/// ones' spread.
#[allow(clippy::too_many_arguments)]
fn fit_translators(
    params: &StyleModelParams,
    takes: &[LabelledClip],
    summary: &TrainingSummary,
    styles: &[String],
    neutral: &str,
    labels: &[&str],
    warped: Vec<Array2<f64>>,
    progress: &mut dyn FnMut(Progress),
) -> Result<Vec<Translator>> {
    let neutral_idx: Vec<usize> = (0..warped.len())
        .filter(|&i| labels[i] == neutral)
        .collect();
    let stacked: Vec<ArrayView2<'_, f64>> = neutral_idx.iter().map(|&i| warped[i].view()).collect();
    let (mean, scale) = standardiser(&stacked)?;
    let neutral_mean = mean_trajectory(neutral_idx.iter().map(|&i| &warped[i]));
    let targets: Vec<&String> = styles.iter().filter(|s| *s != neutral).collect();
    let of_style: Vec<Vec<usize>> = targets
        .iter()
        .map(|s| (0..warped.len()).filter(|&i| labels[i] == *s).collect())
        .collect();
    let style_means: Vec<Array2<f64>> = of_style
        .iter()
        .map(|idx| mean_trajectory(idx.iter().map(|&i| &warped[i])))
        .collect();
    // The means taken, the sequences are standardised in place (a large corpus holds them once).
    let mut standard = warped;
    for w in &mut standard {
        for mut row in w.rows_mut() {
            ndarray::Zip::from(&mut row)
                .and(&mean)
                .and(&scale)
                .for_each(|v, &m, &k| *v = (*v - m) / k);
        }
    }
    let data = TranslationData {
        sequences: &standard,
        style: labels.to_vec(),
        take: summary.sequences.iter().map(|q| q.take).collect(),
        actor: summary
            .sequences
            .iter()
            .map(|q| takes[q.take].actor.as_deref())
            .collect(),
    };
    let input_scale = if params.residual {
        data.input_scale(&neutral_idx)
    } else {
        Array1::zeros(0)
    };
    let mut translators = Vec::with_capacity(targets.len());
    for (k, ((s, idx), style_mean)) in targets.iter().zip(&of_style).zip(style_means).enumerate() {
        progress(Progress::new(Stage::Translators, k, targets.len()));
        let s_std = || idx.iter().map(|&i| &standard[i]);
        let mut translator = Translator {
            style: (*s).clone(),
            ensemble: None,
            residual: params.residual,
            input_scale: input_scale.clone(),
            setting: None,
            choice: None,
            mean: mean.clone(),
            scale: scale.clone(),
            style_mean,
            neutral_mean: neutral_mean.clone(),
            low: envelope(s_std(), f64::min),
            high: envelope(s_std(), f64::max),
        };
        if params.residual {
            let trained = train_residual(params, &data, neutral, s, &input_scale)?;
            translator.ensemble = trained.ensemble;
            translator.setting = trained.setting;
            translator.choice = Some(trained.choice);
        } else {
            translator.ensemble = Some(direct_ensemble(params, &data, &neutral_idx, idx)?);
        }
        translators.push(translator);
    }
    Ok(translators)
}

/// The classification ensembles (one per style, network i maps C₁ → C_i) on `sequences` labelled `labels`, with
/// the spread and goal of `params` made relative to the data.
pub(crate) fn train_classifier(
    params: &StyleModelParams,
    styles: &[String],
    sequences: &[Array2<f64>],
    labels: &[&str],
    lambda: f64,
) -> Result<ClassificationEnsemble> {
    let mut one = train_classifiers(params, styles, sequences, labels, &[lambda])?;
    Ok(one.remove(0))
}

/// [`train_classifier`] for each λ of `lambdas` (one or more), sharing what does not depend on λ.
fn train_classifiers(
    params: &StyleModelParams,
    styles: &[String],
    sequences: &[Array2<f64>],
    labels: &[&str],
    lambdas: &[f64],
) -> Result<Vec<ClassificationEnsemble>> {
    let groups: Vec<StyleSequences> = styles
        .iter()
        .map(|s| {
            let seqs = (0..sequences.len())
                .filter(|&i| labels[i] == s)
                .map(|i| sequences[i].clone())
                .collect();
            StyleSequences::new(s.clone(), seqs)
        })
        .collect();
    let c1 = rows_of(sequences.iter().map(|c| c.column(0).to_owned()));
    // One sample, or all alike: no scale in the data, the spread factor is taken as is.
    let spread = params.spread_factor * median_pairwise_distance(c1.view(), 200).unwrap_or(1.0);
    let target_var = mean_variance(
        sequences
            .iter()
            .map(|c| c.slice(ndarray::s![.., 1..]).to_owned()),
    );
    let per_style = sequences.len() as f64 / styles.len().max(1) as f64;
    let scaled: Vec<f64> = lambdas.iter().map(|l| l * per_style).collect();
    Ok(ClassificationEnsemble::params(spread)
        .goal(params.goal_fraction * target_var)
        .max_neurons(params.classify_neurons)
        .check()?
        .fit_lambdas(&groups, &scaled)?)
}

/// Ridge parameters λ (per training sequence) the inner folds choose the classification networks' from.
pub const CLASSIFY_LAMBDA_CHOICES: [f64; 4] = [0.0, 0.001, 0.01, 0.1];

/// The classification networks' λ: the user's, or in the automatic mode the one of [`CLASSIFY_LAMBDA_CHOICES`]
/// whose ensembles classify held-out takes best over take-grouped inner folds (at most 3) of the training
/// sequences' own PC trajectories, ties going to the smaller summed distance of held-out sequences to their own
/// style's predictions, then to the smaller λ. 0 (plain OLS) without the automatic mode or with fewer than two
/// takes of a style, where no take can be held out. The folds look at
/// [`crate::parts::SETTING_TAKES_PER_CLASS`] takes of each style at most (evenly spaced in training order); the
/// chosen λ is trained on every take.
fn choose_classify_lambda(
    params: &StyleModelParams,
    styles: &[String],
    sequences: &[Array2<f64>],
    labels: &[&str],
    take: &[usize],
) -> Result<f64> {
    if let Some(l) = params.classify_lambda {
        return Ok(l);
    }
    if !params.auto_settings {
        return Ok(0.0);
    }
    let mut takes: Vec<usize> = take.to_vec();
    takes.sort_unstable();
    takes.dedup();
    let take_label: Vec<usize> = takes
        .iter()
        .map(|&t| {
            let first = take.iter().position(|&x| x == t).unwrap_or(0);
            styles.iter().position(|s| s == labels[first]).unwrap_or(0)
        })
        .collect();
    if (0..styles.len()).any(|c| take_label.iter().filter(|&&l| l == c).count() < 2) {
        return Ok(0.0);
    }
    // The search looks at a bounded number of takes per style; the chosen λ is trained on all of them.
    let searched =
        crate::parts::capped_per_class(&take_label, crate::parts::SETTING_TAKES_PER_CLASS);
    let (takes, take_label): (Vec<usize>, Vec<usize>) =
        searched.iter().map(|&k| (takes[k], take_label[k])).unzip();
    let in_search: std::collections::BTreeSet<usize> = takes.iter().copied().collect();
    let tests = crate::parts::merged_folds(&take_label, 0, 3)?;
    // Per λ: right and counted held-out sequences per style, and their summed distance to their own style.
    let n = CLASSIFY_LAMBDA_CHOICES.len();
    let mut right = vec![vec![0usize; styles.len()]; n];
    let mut count = vec![vec![0usize; styles.len()]; n];
    let mut own = vec![0.0; n];
    for test in &tests {
        let held: Vec<usize> = test.iter().map(|&k| takes[k]).collect();
        let (tr, te): (Vec<usize>, Vec<usize>) = (0..sequences.len())
            .filter(|&i| in_search.contains(&take[i]))
            .partition(|&i| !held.contains(&take[i]));
        let tr_seq: Vec<Array2<f64>> = tr.iter().map(|&i| sequences[i].clone()).collect();
        let tr_lab: Vec<&str> = tr.iter().map(|&i| labels[i]).collect();
        let ensembles =
            train_classifiers(params, styles, &tr_seq, &tr_lab, &CLASSIFY_LAMBDA_CHOICES)?;
        for (l, ensemble) in ensembles.iter().enumerate() {
            for &i in &te {
                let v = ensemble.classify(sequences[i].view())?;
                let truth = styles.iter().position(|s| s == labels[i]).unwrap_or(0);
                count[l][truth] += 1;
                right[l][truth] += usize::from(v.winner == truth);
                own[l] += v.summed_distance[truth];
            }
        }
    }
    let mut best: Option<(f64, (f64, f64))> = None;
    for (l, &lambda) in CLASSIFY_LAMBDA_CHOICES.iter().enumerate() {
        let present = count[l].iter().filter(|&&c| c > 0).count().max(1) as f64;
        let accuracy = right[l]
            .iter()
            .zip(&count[l])
            .filter(|(_, c)| **c > 0)
            .map(|(&r, &c)| r as f64 / c as f64)
            .sum::<f64>()
            / present;
        let better = best.is_none_or(|(_, (a, d))| accuracy > a || (accuracy == a && own[l] < d));
        if better {
            best = Some((lambda, (accuracy, own[l])));
        }
    }
    Ok(best.map_or(0.0, |(l, _)| l))
}

/// The paper's translation networks (METHOD §6 as written): network j maps the standardised neutral trajectory
/// of DOF j to the stylistic one, one sample per pair, with a free bias and plain OLS.
fn direct_ensemble(
    params: &StyleModelParams,
    data: &TranslationData<'_>,
    neutral_idx: &[usize],
    style_idx: &[usize],
) -> Result<TranslationEnsemble> {
    let pairs = data.pairs(params, style_idx, neutral_idx)?;
    let inputs: Vec<Array2<f64>> = pairs
        .iter()
        .map(|&j| data.sequences[neutral_idx[j]].clone())
        .collect();
    let s_std: Vec<Array2<f64>> = style_idx
        .iter()
        .map(|&i| data.sequences[i].clone())
        .collect();
    let spread = params.translation_spread() * per_dof_median_distance(&inputs);
    let goal = params.translation_goal() * mean_variance(s_std.iter().cloned());
    Ok(TranslationEnsemble::params(spread)
        .max_neurons(
            params
                .translate_neurons
                .unwrap_or(motionstyle_rbfnn::DEFAULT_TRANSLATION_NEURONS),
        )
        .goal(goal)
        .fit(&inputs, &s_std)?)
}

/// (duration in seconds, horizontal speed) of one encoded sequence.
fn sequence_timing(displacement: ArrayView2<'_, f64>, frame_time: f64, up: usize) -> (f64, f64) {
    let n = displacement.nrows();
    let seconds = n as f64 * frame_time;
    let travel_time = (n.max(2) - 1) as f64 * frame_time;
    (
        seconds,
        crate::prepare::horizontal_travel(displacement, up) / travel_time,
    )
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    crate::prepare::quantile(&mut v, 0.5)
}

/// The frame-by-frame mean of equally shaped trajectories; empty when there are none.
fn mean_trajectory<'a>(blocks: impl Iterator<Item = &'a Array2<f64>>) -> Array2<f64> {
    let mut sum: Option<Array2<f64>> = None;
    let mut n = 0usize;
    for b in blocks {
        match &mut sum {
            Some(acc) => *acc += b,
            None => sum = Some(b.clone()),
        }
        n += 1;
    }
    sum.map_or_else(|| Array2::zeros((0, 0)), |acc| acc / n as f64)
}

fn rows_of(rows: impl Iterator<Item = Array1<f64>>) -> Array2<f64> {
    let rows: Vec<Array1<f64>> = rows.collect();
    let m = rows.first().map_or(0, |r| r.len());
    let mut out = Array2::zeros((rows.len(), m));
    for (i, r) in rows.iter().enumerate() {
        out.row_mut(i).assign(r);
    }
    out
}

/// The element-wise `pick` (min or max) over equally shaped blocks; empty for none.
fn envelope<'a>(
    mut blocks: impl Iterator<Item = &'a Array2<f64>>,
    pick: fn(f64, f64) -> f64,
) -> Array2<f64> {
    let Some(first) = blocks.next() else {
        return Array2::zeros((0, 0));
    };
    let mut out = first.clone();
    for b in blocks {
        out.zip_mut_with(b, |o, &v| *o = pick(*o, v));
    }
    out
}

/// Mean over columns of each column's variance, all blocks' rows pooled.
fn mean_variance(blocks: impl Iterator<Item = Array2<f64>>) -> f64 {
    let blocks: Vec<Array2<f64>> = blocks.collect();
    let views: Vec<ArrayView2<'_, f64>> = blocks.iter().map(|b| b.view()).collect();
    let Ok(all) = ndarray::concatenate(Axis(0), &views) else {
        return 1.0;
    };
    if all.nrows() < 2 || all.ncols() == 0 {
        return 1.0;
    }
    all.var_axis(Axis(0), 0.0).mean().unwrap_or(1.0)
}

/// Per-feature mean and scale (standard deviation, floored so near-constant features do not blow up).
/// Without rows, mean 0 and scale 1 (nothing to standardise).
///
/// # Errors
/// [`PipelineError::InvalidParameter`] (`sequences`) when the blocks differ in width.
fn standardiser(blocks: &[ArrayView2<'_, f64>]) -> Result<(Array1<f64>, Array1<f64>)> {
    let p = blocks.first().map_or(0, |b| b.ncols());
    let identity = || (Array1::zeros(p), Array1::ones(p));
    if blocks.is_empty() {
        return Ok(identity());
    }
    let all =
        ndarray::concatenate(Axis(0), blocks).map_err(|e| PipelineError::InvalidParameter {
            name: "sequences",
            reason: format!("the warped neutral sequences do not stack into one matrix: {e}"),
        })?;
    let Some(mean) = all.mean_axis(Axis(0)) else {
        return Ok(identity());
    };
    let std = all.std_axis(Axis(0), 0.0);
    let floor = 1e-3 * std.iter().copied().fold(0.0, f64::max).max(1e-9);
    Ok((mean, std.mapv(|s| s.max(floor))))
}

/// Median over DOFs of the median pairwise distance between the samples' trajectories of that DOF.
fn per_dof_median_distance(inputs: &[Array2<f64>]) -> f64 {
    let Some(first) = inputs.first() else {
        return 1.0;
    };
    let (m, dofs) = first.dim();
    let mut per = Vec::with_capacity(dofs);
    for j in 0..dofs {
        let mut x = Array2::zeros((inputs.len(), m));
        for (k, s) in inputs.iter().enumerate() {
            x.row_mut(k).assign(&s.column(j));
        }
        per.push(median_pairwise_distance(x.view(), 60).unwrap_or(1.0));
    }
    median(per)
}
