//! Classifying the style of a clip (METHOD §6, classification mode): each gait cycle votes, the clip takes the
//! majority.

use std::collections::BTreeMap;

use motionstyle_mocap::Clip;
use serde::{Deserialize, Serialize};

use crate::Result;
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
    /// True when the clip held no complete gait cycle and was classified whole.
    pub whole_clip: bool,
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
/// [`crate::PipelineError::SkeletonMismatch`] when the clip's skeleton is not the model's; no sequence in the
/// clip (segmentation `cycles` on a clip without a cycle); the lower crates' errors.
pub fn classify_style(model: &StyleModel, clip: &Clip) -> Result<ClipClassification> {
    model.check_skeleton(clip, "the clip to classify")?;
    let (ranges, whole_clip) = sequences_of(clip, model.segmentation, &model.cycles)?;
    if ranges.is_empty() {
        return Err(crate::PipelineError::InvalidParameter {
            name: "clip",
            reason:
                "no gait cycle found to classify (segmentation `cycles`); use `auto` or `whole`"
                    .into(),
        });
    }
    let k = model.styles.len();
    let mut cycles = Vec::with_capacity(ranges.len());
    let mut wins = vec![0usize; k];
    let mut summed = vec![0.0f64; k];
    for r in ranges {
        let e = model.encoder.encode(clip, r.clone())?;
        let (warp, resampled) = model.plan.warp(model.reference.view(), e.pose.view())?;
        let warped = warp.apply(e.pose.view())?;
        let coefs = model.pca.transform(warped.view())?;
        let c = model.classifier.classify(coefs.view())?;
        // The classifier's labels are the model's styles in the same (sorted) order.
        wins[c.winner] += 1;
        for (s, d) in summed.iter_mut().zip(&c.summed_distance) {
            *s += d;
        }
        cycles.push(CycleVerdict {
            start: r.start,
            end: r.end,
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
            resampled,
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
