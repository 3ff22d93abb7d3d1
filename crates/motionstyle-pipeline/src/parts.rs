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

use crate::params::{Pairing, StyleModelParams};
use crate::prepare::{LabelledClip, WarpPlan};
use crate::{PipelineError, Result, StyleModel};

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
