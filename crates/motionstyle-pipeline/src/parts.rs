//! Steps of training made public for the layers above (the evaluation of `motionstyle-experiments`): the
//! take-grouped inner folds, the classifier trained on given sequences, the skeleton check, and read access to
//! what a fitted model and its parameters hold.
//!
//! These are the very functions training runs, so an evaluation that calls them measures the model as trained;
//! none of them is needed to classify or translate.

use motionstyle_eval::GroupFolds;
use motionstyle_mocap::cycles::{CycleParams, Segmentation};
use motionstyle_rbfnn::ClassificationEnsemble;
use ndarray::{Array1, Array2};

use crate::params::{Pairing, StyleModelParams, WarpMethod};
use crate::prepare::{LabelledClip, WarpPlan};
use crate::{PipelineError, Result, StyleModel};

/// The most takes of one class (style) that the inner folds choosing a setting look at
/// ([`crate::translators`], [`crate::CLASSIFY_LAMBDA_CHOICES`]): with more, they use this many, evenly spaced in
/// training order (as [`motionstyle_rbfnn::candidate_samples`] picks centres), and the chosen setting is then
/// trained on every take. A setting search
/// over 3 folds and a grid of settings costs a few dozen trainings; on this many takes per style it is a bounded
/// cost, so training stays linear in the data at any size (issue 15: 100STYLE holds ~36 000 cycles), while a
/// corpus with fewer takes per style (Bandai: at most 32) is searched whole, as before.
pub const SETTING_TAKES_PER_CLASS: usize = 64;

/// The positions (into `labels`, one per take) of at most `cap` takes of each class: all of a class that has no
/// more, else `cap` evenly spaced ones in order (as [`motionstyle_rbfnn::candidate_samples`] picks centres),
/// in increasing position.
pub(crate) fn capped_per_class(labels: &[usize], cap: usize) -> Vec<usize> {
    let classes: std::collections::BTreeSet<usize> = labels.iter().copied().collect();
    let mut keep = Vec::with_capacity(labels.len().min(cap * classes.len()));
    for c in classes {
        let of: Vec<usize> = (0..labels.len()).filter(|&i| labels[i] == c).collect();
        keep.extend(
            motionstyle_rbfnn::candidate_samples(of.len(), Some(cap))
                .into_iter()
                .map(|k| of[k]),
        );
    }
    keep.sort_unstable();
    keep
}

/// Test sets of `k` take-grouped folds (fewer when a class has fewer takes, at least 2): the folds that leave one
/// take of each class out, merged `k` ways, so every take is tested once. Each sample (`labels[i]`, its class) is
/// its own take. The same `seed` gives the same folds.
///
/// # Errors
/// [`PipelineError::InvalidParameter`] (named `evaluation`) when the folds cannot be made, e.g. a class with a
/// single take.
pub fn merged_folds(labels: &[usize], seed: u64, k: usize) -> Result<Vec<Vec<usize>>> {
    let classes: std::collections::BTreeSet<usize> = labels.iter().copied().collect();
    let fewest = classes
        .iter()
        .map(|c| labels.iter().filter(|&&l| l == *c).count())
        .min()
        .unwrap_or(0);
    let k = k.clamp(2, fewest.max(2));
    let groups: Vec<usize> = (0..labels.len()).collect();
    let folds = GroupFolds::params()
        .seed(Some(seed))
        .split(labels, &groups)
        .map_err(|e| PipelineError::InvalidParameter {
            name: "evaluation",
            reason: format!("folds: {e}"),
        })?;
    let mut tests = vec![Vec::new(); k];
    for (i, fold) in folds.folds().iter().enumerate() {
        tests[i % k].extend_from_slice(fold.test());
    }
    tests.retain(|t| !t.is_empty());
    Ok(tests)
}

/// The classification ensembles that training fits (one per style of `styles`, network i maps C₁ → C_i) on
/// `sequences` (each frames × channels, the first column C₁) labelled `labels`, with the spread and goal of
/// `params` made relative to the data and the ridge `lambda`.
///
/// # Errors
/// The RBF networks' errors (e.g. a style without sequences).
pub fn train_classifier(
    params: &StyleModelParams,
    styles: &[String],
    sequences: &[Array2<f64>],
    labels: &[&str],
    lambda: f64,
) -> Result<ClassificationEnsemble> {
    crate::model::train_classifier(params, styles, sequences, labels, lambda)
}

/// Checks that every take has the skeleton layout of the first, as training does.
///
/// # Errors
/// [`PipelineError::InvalidParameter`] for no take, [`PipelineError::SkeletonMismatch`] naming the first take
/// that differs.
pub fn check_layouts(takes: &[LabelledClip]) -> Result<()> {
    crate::prepare::check_layouts(takes)
}

impl StyleModel {
    /// The classification ensembles on the PC coefficient trajectories.
    pub fn classifier(&self) -> &ClassificationEnsemble {
        &self.classifier
    }

    /// The per-feature mean and scale (each of length pose features) with which the translator into `style`
    /// standardises warped pose trajectories.
    ///
    /// # Errors
    /// [`PipelineError::UnknownStyle`] when the model has no translator into `style`.
    pub fn translator_standardisation(&self, style: &str) -> Result<(&Array1<f64>, &Array1<f64>)> {
        let t = self.translator(style)?;
        Ok((&t.mean, &t.scale))
    }
}

impl StyleModelParams {
    /// How takes become sequences (set by [`StyleModelParams::segmentation`]).
    pub fn segmentation_mode(&self) -> Segmentation {
        self.segmentation
    }

    /// How sequences are warped onto the reference (set by [`StyleModelParams::warp`]).
    pub fn warp_mode(&self) -> WarpMethod {
        self.warp
    }

    /// The gait-cycle detection parameters (set by [`StyleModelParams::cycles`]).
    pub fn cycle_params(&self) -> &CycleParams {
        &self.cycles
    }

    /// The warping plan of these parameters for a reference of `frames` frames (method, segment fraction and
    /// slack as set by [`StyleModelParams::warp`], [`StyleModelParams::segment_fraction`] and
    /// [`StyleModelParams::slack`]).
    pub fn warp_plan(&self, frames: usize) -> WarpPlan {
        WarpPlan::new(self.warp, frames, self.segment_fraction, self.slack)
    }

    /// How stylistic sequences are paired with neutral ones (set by [`StyleModelParams::pairing`]).
    pub fn pairing_mode(&self) -> Pairing {
        self.pairing
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A class with no more takes than the cap keeps them all; one with more keeps the cap, evenly spaced in
    /// its own order; positions come back increasing.
    #[test]
    fn the_setting_search_keeps_at_most_the_cap_of_each_class_evenly_spaced() {
        // Class 0 at every other position (10 takes), class 1 at the 3 odd positions below 6, class 2 after.
        let labels = [0, 1, 0, 1, 0, 1, 0, 2, 0, 2, 0, 2, 0, 2, 0, 2, 0, 2, 0, 2];
        // Class 0's 10 takes (positions 0, 2, ..., 18) give their 0th, 2nd, 5th and 7th (positions 0, 4, 10,
        // 14); class 1 keeps its 3 (1, 3, 5); class 2's 7 takes (positions 7, 9, ..., 19) give their 0th, 1st,
        // 3rd and 5th (7, 9, 13, 17).
        assert_eq!(
            capped_per_class(&labels, 4),
            vec![0, 1, 3, 4, 5, 7, 9, 10, 13, 14, 17]
        );
        let all: Vec<usize> = (0..labels.len()).collect();
        assert_eq!(capped_per_class(&labels, 10), all);
        assert_eq!(capped_per_class(&labels, 100), all);
    }
}
