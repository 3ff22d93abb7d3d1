//! Classifying the style of a clip (METHOD §6, classification mode): each gait cycle votes, the clip takes the
//! majority.

use std::collections::BTreeMap;
use std::ops::Range;

use motionstyle_mocap::Clip;
use motionstyle_rbfnn::{Classification, ClassificationScratch};
use motionstyle_warp::Warp;
use ndarray::{Array2, ArrayView2};
use serde::{Deserialize, Serialize};

use crate::Result;
use crate::across::Across;
use crate::model::StyleModel;
use crate::prepare::{PreparedWarp, resize, sequences_of};

/// The verdict on one sequence (a gait cycle, or the whole clip). The default is an empty verdict for
/// [`ClassifySession::classify_sequence_into`] to fill.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CycleVerdict {
    /// First frame.
    pub start: usize,
    /// End frame, exclusive.
    pub end: usize,
    /// The style the sequence's ensemble vote chose.
    pub style: String,
    /// Votes of the ensemble's networks per style (eq. 10).
    pub votes: BTreeMap<String, usize>,
    /// Each style's distances between predicted and actual PC coefficient trajectories, summed.
    pub summed_distance: BTreeMap<String, f64>,
    /// True when the warper could not take the sequence and it was linearly resampled.
    pub resampled: bool,
}

/// The verdict on a clip. The default is an empty verdict for [`ClassifySession::classify_into`] to fill.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ClipClassification {
    /// The style most cycles chose.
    pub style: String,
    /// Share of the cycles that chose each style (every model style present, summing to 1).
    pub votes: BTreeMap<String, f64>,
    /// One verdict per sequence.
    pub cycles: Vec<CycleVerdict>,
    /// True when the clip held no complete gait cycle and was classified whole (segmentation
    /// [`motionstyle_mocap::cycles::Segmentation::Auto`], the default). The verdict is then a guess: the model learned gait cycles, and
    /// a clip of another kind (a body standing still, a clip shorter than a step) gets the style whose cycles it
    /// is nearest to, with votes that say nothing of confidence. A model trained with
    /// [`motionstyle_mocap::cycles::Segmentation::Cycles`] refuses such a clip instead ([`crate::PipelineError::NoCycle`]); the CLI
    /// warns.
    pub whole_clip: bool,
}

/// One sequence of a clip as a model sees it: warped onto the reference and projected on the principal components.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelSequence {
    /// Frames of the clip.
    pub range: Range<usize>,
    /// Pose features warped onto the reference: reference frames × pose features.
    pub warped: Array2<f64>,
    /// PC coefficient trajectories of the warped features: reference frames × components.
    pub coefficients: Array2<f64>,
    /// True when the warper could not take the sequence and it was linearly resampled.
    pub resampled: bool,
}

impl StyleModel {
    /// The sequences of `clip` the way the model cuts, encodes and warps them (what [`classify_style`] votes on;
    /// the features of the evaluation's baselines), and whether the clip was taken whole.
    ///
    /// # Errors
    /// [`crate::PipelineError::NotRetargetable`] for a clip on another skeleton that does not map onto the model's
    /// (one that does is retargeted onto it first); the lower crates' errors.
    pub fn sequences(&self, clip: &Clip) -> Result<(Vec<ModelSequence>, bool)> {
        self.sequences_of(clip, "the clip")
    }

    /// [`StyleModel::sequences`], a skeleton mismatch naming the clip as `what`.
    fn sequences_of(&self, clip: &Clip, what: &str) -> Result<(Vec<ModelSequence>, bool)> {
        if let Some(across) = Across::new(self, clip, what)? {
            return self.sequences_of(&across.onto_model(clip)?, what);
        }
        let (ranges, whole_clip) = sequences_of(clip, self.segmentation, &self.cycles)?;
        let encoded = self.encoder.encode_ranges(clip, &ranges)?;
        let mut out = Vec::with_capacity(ranges.len());
        let mut warper = self.plan.prepare()?;
        let mut warp = Warp::identity(1);
        for (range, e) in ranges.into_iter().zip(encoded) {
            let resampled = warper.warp_into(self.reference.view(), e.pose.view(), &mut warp)?;
            let warped = warp.apply(e.pose.view())?;
            let coefficients = self.pca.transform(warped.view())?;
            out.push(ModelSequence {
                range,
                warped,
                coefficients,
                resampled,
            });
        }
        Ok((out, whole_clip))
    }
}

/// Classifies the style of `clip` with a trained model.
///
/// The clip is cut into sequences the way the model was trained (its segmentation mode), each is encoded,
/// warped onto the model's reference and projected on its principal components, and each style's ensemble
/// predicts the coefficient trajectories C₂..C_r from C₁; the nearest predictions vote (eq. 10). The clip's
/// style is the one most sequences chose; ties go to the smallest distance summed over the sequences, then to
/// label order.
///
/// # Errors
/// [`crate::PipelineError::NotRetargetable`] when the clip is on another skeleton than the model's and does not
/// map onto it (one that maps is retargeted onto the model's skeleton first, [`StyleModel::joint_mapping`]);
/// [`crate::PipelineError::NoCycle`] when the clip holds no sequence (segmentation `cycles` on a clip without a
/// cycle); the lower crates' errors.
pub fn classify_style(model: &StyleModel, clip: &Clip) -> Result<ClipClassification> {
    ClassifySession::new(model)?.classify(model, clip)
}

/// Reusable state for classifying clip after clip with one model: the model's warping plan checked once (with
/// the warper's buffers) and the buffers of warping, projection and voting. [`classify_style`] makes one per
/// call; a caller that classifies many clips (a game, a batch job) keeps one, and with
/// [`ClassifySession::classify_into`] reuses its verdict too: once the longest clip has been seen, warping,
/// projecting and voting on a cycle allocate nothing (segmentation and pose encoding still allocate per call
/// and per cycle).
///
/// The verdicts are [`classify_style`]'s, to the bit. A session serves any model; given another one than the
/// last, it checks that model's plan anew.
#[derive(Clone, Debug)]
pub struct ClassifySession {
    warper: PreparedWarp,
    warp: Warp,
    warped: Array2<f64>,
    coefficients: Array2<f64>,
    scratch: ClassificationScratch,
    verdict: Classification,
    wins: Vec<usize>,
    summed: Vec<f64>,
}

impl ClassifySession {
    /// A session for `model`, its warping plan checked.
    ///
    /// # Errors
    /// A plan the warper refuses (only a damaged model file has one; reading a file checks it).
    pub fn new(model: &StyleModel) -> Result<Self> {
        Ok(Self {
            warper: model.plan.prepare()?,
            warp: Warp::identity(1),
            warped: Array2::zeros((0, 0)),
            coefficients: Array2::zeros((0, 0)),
            scratch: ClassificationScratch::default(),
            verdict: Classification::default(),
            wins: Vec::new(),
            summed: Vec::new(),
        })
    }

    /// [`classify_style`] with this session's buffers.
    ///
    /// # Errors
    /// As [`classify_style`].
    pub fn classify(&mut self, model: &StyleModel, clip: &Clip) -> Result<ClipClassification> {
        let mut out = ClipClassification::default();
        self.classify_into(model, clip, &mut out)?;
        Ok(out)
    }

    /// [`classify_style`] into `out`, reusing its verdicts: with an `out` that already holds as many cycles,
    /// warping, projecting and voting allocate nothing.
    ///
    /// # Errors
    /// As [`classify_style`]; `out` is then unspecified (but safe to reuse).
    pub fn classify_into(
        &mut self,
        model: &StyleModel,
        clip: &Clip,
        out: &mut ClipClassification,
    ) -> Result<()> {
        const WHAT: &str = "the clip to classify";
        if let Some(across) = Across::new(model, clip, WHAT)? {
            return self.classify_into(model, &across.onto_model(clip)?, out);
        }
        let (ranges, whole_clip) = sequences_of(clip, model.segmentation, &model.cycles)?;
        let encoded = model.encoder.encode_ranges(clip, &ranges)?;
        if encoded.is_empty() {
            return Err(crate::PipelineError::NoCycle { what: WHAT });
        }
        let k = model.styles.len();
        self.wins.clear();
        self.wins.resize(k, 0);
        self.summed.clear();
        self.summed.resize(k, 0.0);
        out.cycles.truncate(encoded.len());
        out.cycles.resize_with(encoded.len(), CycleVerdict::default);
        for ((range, e), verdict) in ranges.iter().zip(&encoded).zip(&mut out.cycles) {
            self.classify_sequence_into(model, e.pose.view(), verdict)?;
            verdict.start = range.start;
            verdict.end = range.end;
            // The classifier's labels are the model's styles in the same (sorted) order.
            if let Some(w) = self.wins.get_mut(self.verdict.winner) {
                *w += 1;
            }
            for (s, d) in self.summed.iter_mut().zip(&self.verdict.summed_distance) {
                *s += d;
            }
        }
        let (wins, summed) = (&self.wins, &self.summed);
        let best = (0..k)
            .max_by(|&a, &b| {
                wins[a]
                    .cmp(&wins[b])
                    .then(summed[b].total_cmp(&summed[a]))
                    .then(b.cmp(&a))
            })
            .unwrap_or(0);
        let n = out.cycles.len() as f64;
        out.style.clone_from(&model.styles[best]);
        fill_map(
            &mut out.votes,
            &model.styles,
            wins.iter().map(|&w| w as f64 / n),
        );
        out.whole_clip = whole_clip;
        Ok(())
    }

    /// The verdict on one encoded sequence of the model's skeleton (frames × pose features, as
    /// [`motionstyle_mocap::pose::PoseEncoder::encode`] gives it with [`StyleModel::encoder`]): warped onto the
    /// reference, projected and voted on as [`classify_style`] does for each cycle. `out`'s frame range is left
    /// as it was. Allocates nothing once a sequence as long has been seen and `out` has held a verdict of this
    /// model.
    ///
    /// # Errors
    /// [`crate::PipelineError::Warp`], [`crate::PipelineError::Decomp`] or [`crate::PipelineError::Rbf`] for a
    /// sequence of the wrong width, with a NaN, or too short for a warp (fewer than 2 frames).
    pub fn classify_sequence_into(
        &mut self,
        model: &StyleModel,
        pose: ArrayView2<'_, f64>,
        out: &mut CycleVerdict,
    ) -> Result<()> {
        if self.warper.plan() != &model.plan {
            self.warper = model.plan.prepare()?;
        }
        let reference = model.reference.view();
        let resampled = self.warper.warp_into(reference, pose, &mut self.warp)?;
        resize(&mut self.warped, (reference.nrows(), pose.ncols()));
        self.warp.apply_into(pose, self.warped.view_mut())?;
        resize(
            &mut self.coefficients,
            (reference.nrows(), model.pca.n_components()),
        );
        model
            .pca
            .transform_into(self.warped.view(), self.coefficients.view_mut())?;
        model.classifier.classify_into(
            self.coefficients.view(),
            &mut self.scratch,
            &mut self.verdict,
        )?;
        let v = &self.verdict;
        out.style.clone_from(&v.label);
        fill_map(&mut out.votes, &model.styles, v.votes.iter().copied());
        fill_map(
            &mut out.summed_distance,
            &model.styles,
            v.summed_distance.iter().copied(),
        );
        out.resampled = resampled;
        Ok(())
    }
}

/// `map` set to style → value, in place when it already holds exactly these styles (no allocation).
fn fill_map<V>(map: &mut BTreeMap<String, V>, styles: &[String], values: impl Iterator<Item = V>) {
    let same = map.len() == styles.len() && styles.iter().all(|s| map.contains_key(s));
    if !same {
        map.clear();
    }
    for (style, v) in styles.iter().zip(values) {
        match map.get_mut(style) {
            Some(slot) => *slot = v,
            None => {
                map.insert(style.clone(), v);
            }
        }
    }
}
