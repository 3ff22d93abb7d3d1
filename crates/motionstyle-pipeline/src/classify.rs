//! Classifying the style of a clip (METHOD §6, classification mode): each gait cycle votes, the clip takes the
//! majority.

use std::collections::BTreeMap;
use std::ops::Range;

use motionstyle_mocap::Clip;
use ndarray::Array2;
use serde::{Deserialize, Serialize};

use crate::Result;
use crate::across::Across;
use crate::model::StyleModel;
use crate::prepare::sequences_of;

/// The verdict on one sequence (a gait cycle, or the whole clip).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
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

/// The verdict on a clip.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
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
        for (range, e) in ranges.into_iter().zip(encoded) {
            let (warp, resampled) = self.plan.warp(self.reference.view(), e.pose.view())?;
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
    let (sequences, whole_clip) = model.sequences_of(clip, "the clip to classify")?;
    if sequences.is_empty() {
        return Err(crate::PipelineError::NoCycle {
            what: "the clip to classify",
        });
    }
    let k = model.styles.len();
    let mut cycles = Vec::with_capacity(sequences.len());
    let mut wins = vec![0usize; k];
    let mut summed = vec![0.0f64; k];
    for q in sequences {
        let c = model.classifier.classify(q.coefficients.view())?;
        // The classifier's labels are the model's styles in the same (sorted) order.
        wins[c.winner] += 1;
        for (s, d) in summed.iter_mut().zip(&c.summed_distance) {
            *s += d;
        }
        cycles.push(CycleVerdict {
            start: q.range.start,
            end: q.range.end,
            style: c.label.clone(),
            votes: model
                .styles
                .iter()
                .cloned()
                .zip(c.votes.iter().copied())
                .collect(),
            summed_distance: model
                .styles
                .iter()
                .cloned()
                .zip(c.summed_distance.iter().copied())
                .collect(),
            resampled: q.resampled,
        });
    }
    let best = (0..k)
        .max_by(|&a, &b| {
            wins[a]
                .cmp(&wins[b])
                .then(summed[b].total_cmp(&summed[a]))
                .then(b.cmp(&a))
        })
        .unwrap_or(0);
    let n = cycles.len() as f64;
    Ok(ClipClassification {
        style: model.styles[best].clone(),
        votes: model
            .styles
            .iter()
            .cloned()
            .zip(wins.iter().map(|&w| w as f64 / n))
            .collect(),
        cycles,
        whole_clip,
    })
}
