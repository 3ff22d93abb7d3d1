//! Reports on a data set without training a model: PCA explained variance (the paper's Fig. 7) and the RBF
//! style-feature table (Table 2, Fig. 3).

use std::collections::BTreeMap;
use std::path::Path;

use motionstyle_decomp::{Pca, RbfModel, RmseTable, SfPair, rmse_table};
use motionstyle_rbfnn::{RbfNetwork, StopReason};
use motionstyle_warp::select_reference;
use ndarray::{Array2, ArrayView2};
use serde::{Deserialize, Serialize};

use motionstyle_pipeline::pairing::pair;
use motionstyle_pipeline::parts::check_layouts;
use motionstyle_pipeline::prepare::sequences_of;
use motionstyle_pipeline::{
    ClipClassification, LabelledClip, PipelineError, Result, StyleModel, StyleModelParams,
};

/// Encoded pose sequences of a data set, with each sequence's style and actor.
pub struct EncodedSet {
    /// Frames × pose features, one per sequence.
    pub poses: Vec<Array2<f64>>,
    /// The style of each sequence.
    pub styles: Vec<String>,
    /// The actor of each sequence, when known.
    pub actors: Vec<Option<String>>,
    /// Pose feature names.
    pub feature_names: Vec<String>,
}

/// Cuts every take into sequences and encodes their poses, as training does (the up axis read from the takes
/// unless the parameters give one).
///
/// # Errors
/// Different skeletons; no sequence at all; the lower crates' errors.
pub fn encode_set(params: &StyleModelParams, takes: &[LabelledClip]) -> Result<EncodedSet> {
    params.clone().check()?;
    check_layouts(takes)?;
    let clips: Vec<&motionstyle_mocap::Clip> = takes.iter().map(|t| &t.clip).collect();
    // The up axis as training reads it, so the encodings are the ones a model of these takes would make.
    let params = &params.with_detected_up(&clips);
    let encoder = params.pose_params().fit(&clips)?;
    let mut set = EncodedSet {
        poses: Vec::new(),
        styles: Vec::new(),
        actors: Vec::new(),
        feature_names: encoder.pose_feature_names().to_vec(),
    };
    for t in takes {
        let (ranges, _) = sequences_of(&t.clip, params.segmentation_mode(), params.cycle_params())?;
        for e in encoder.encode_ranges(&t.clip, &ranges)? {
            set.poses.push(e.pose);
            set.styles.push(t.style.clone());
            set.actors.push(t.actor.clone());
        }
    }
    if set.poses.is_empty() {
        return Err(PipelineError::InvalidParameter {
            name: "takes",
            reason: "no sequence found in any take".into(),
        });
    }
    Ok(set)
}

/// PCA over all postures of a data set (pose channels only, never the displacement: METHOD §4).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PcaReport {
    /// Explained variance ratio of every component, descending, summing to 1.
    pub explained_variance_ratio: Vec<f64>,
    /// Components needed for 90 %, 95 % and 99 % of the variance.
    pub components_for: BTreeMap<String, usize>,
    /// Number of postures (frames) and pose features.
    pub samples: usize,
    /// Pose features.
    pub features: usize,
    /// Sequences.
    pub sequences: usize,
}

/// Fits PCA with all components on the postures of `set` and reports the variance it explains.
///
/// # Errors
/// Too few postures or zero variance (the decomposition's errors).
pub fn pca_report(set: &EncodedSet) -> Result<(Pca, PcaReport)> {
    let views: Vec<ArrayView2<'_, f64>> = set.poses.iter().map(|p| p.view()).collect();
    let samples: usize = views.iter().map(|v| v.nrows()).sum();
    let features = set.feature_names.len();
    let pca = Pca::params(features.min(samples)).fit_stacked(&views)?;
    let mut components_for = BTreeMap::new();
    for (k, f) in [("90%", 0.90), ("95%", 0.95), ("99%", 0.99)] {
        components_for.insert(k.to_string(), pca.components_for(f)?);
    }
    let report = PcaReport {
        explained_variance_ratio: pca.all_explained_variance_ratio(),
        components_for,
        samples,
        features,
        sequences: set.poses.len(),
    };
    Ok((pca, report))
}

/// RMSE/DOF of Gaussian-RBF models of the style features SF = stylistic − neutral (METHOD §3) for M = 1..max_rbf.
///
/// All sequences of the neutral style and of `styles` are warped onto one reference chosen by global similarity;
/// each stylistic sequence is paired with its most similar neutral one (mean per-channel Pearson, same actor
/// where known).
///
/// # Errors
/// [`PipelineError::UnknownStyle`] for a style without sequences; the lower crates' errors.
pub fn sf_rmse_table(
    params: &StyleModelParams,
    set: &EncodedSet,
    neutral: &str,
    styles: &[String],
    max_rbf: usize,
) -> Result<RmseTable> {
    let known: Vec<String> = set
        .styles
        .iter()
        .cloned()
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .collect();
    for s in styles.iter().chain(std::iter::once(&neutral.to_owned())) {
        if !known.contains(s) {
            return Err(PipelineError::UnknownStyle {
                style: s.clone(),
                known,
            });
        }
    }
    let wanted: Vec<usize> = (0..set.poses.len())
        .filter(|&i| set.styles[i] == neutral || styles.contains(&set.styles[i]))
        .collect();
    let views: Vec<ArrayView2<'_, f64>> = wanted.iter().map(|&i| set.poses[i].view()).collect();
    let sel = select_reference(&views)?;
    let reference = views[sel.index];
    let plan = params.warp_plan(reference.nrows());
    let mut warped = Vec::with_capacity(views.len());
    for v in &views {
        let (w, _) = plan.warp(reference, *v)?;
        warped.push(w.apply(*v)?);
    }
    let pick = |s: &str| -> Vec<usize> {
        (0..wanted.len())
            .filter(|&k| set.styles[wanted[k]] == s)
            .collect()
    };
    let n_idx = pick(neutral);
    let n_views: Vec<ArrayView2<'_, f64>> = n_idx.iter().map(|&k| warped[k].view()).collect();
    let n_groups: Vec<Option<&str>> = n_idx
        .iter()
        .map(|&k| set.actors[wanted[k]].as_deref())
        .collect();
    let mut groups: Vec<(String, Vec<SfPair<'_>>)> = Vec::new();
    for s in styles {
        let s_idx = pick(s);
        let s_views: Vec<ArrayView2<'_, f64>> = s_idx.iter().map(|&k| warped[k].view()).collect();
        let s_groups: Vec<Option<&str>> = s_idx
            .iter()
            .map(|&k| set.actors[wanted[k]].as_deref())
            .collect();
        let pairs = pair(
            params.pairing_mode(),
            &s_views,
            &s_groups,
            &n_views,
            &n_groups,
        )?;
        let sf: Vec<SfPair<'_>> = pairs
            .iter()
            .zip(&s_idx)
            .map(|(&j, &k)| SfPair {
                stylistic: warped[k].view(),
                neutral: warped[n_idx[j]].view(),
            })
            .collect();
        groups.push((s.clone(), sf));
    }
    Ok(rmse_table(&groups, &RbfModel::params(max_rbf))?)
}
/// What a trained model holds, as `motionstyle train --json` prints it: the `model` file, its `styles`,
/// `neutral`, `translates_to`, `sequences`, `takes`, `reference_frames`, `components`, `warp`, `resampled`,
/// `whole_takes` (how many), `classify_lambda` and the `translation_settings` (`style`, `setting`,
/// `inner_folds`).
pub fn training_summary(model: &StyleModel, path: &Path) -> serde_json::Value {
    let d = model.describe();
    let settings: Vec<serde_json::Value> = model
        .translation_settings()
        .iter()
        .map(|(style, setting, choice)| {
            serde_json::json!({
                "style": style, "setting": setting, "inner_folds": choice.map(|c| c.inner_folds),
            })
        })
        .collect();
    serde_json::json!({
        "model": path, "styles": d.styles, "neutral": d.neutral, "translates_to": d.translates_to,
        "sequences": d.sequences, "takes": d.training_files.len(), "reference_frames": d.reference_frames,
        "components": d.components, "warp": d.warp, "resampled": model.summary().resampled,
        "whole_takes": model.summary().whole_takes.len(),
        "classify_lambda": model.classify_lambda(),
        "translation_settings": settings,
    })
}

/// What a trained model holds, in one line (`motionstyle train`): the file written, styles, sequences, takes,
/// reference frames, PCs, warp and the styles it translates to.
pub fn training_line(model: &StyleModel, path: &Path) -> String {
    let d = model.describe();
    format!(
        "wrote {}: styles {:?}, {} sequences from {} takes, reference {} frames, {} PCs, warp {}{}",
        path.display(),
        d.styles,
        d.sequences,
        d.training_files.len(),
        d.reference_frames,
        d.components,
        d.warp,
        if d.translates_to.is_empty() {
            String::new()
        } else {
            format!(", translates to {:?}", d.translates_to)
        }
    )
}

/// One file's verdict as `motionstyle classify --json` lists it: `{"file", "style", "votes": {style: share},
/// "cycles", "whole_clip"}`.
pub fn classified_json(file: &Path, c: &ClipClassification) -> serde_json::Value {
    serde_json::json!({
        "file": file, "style": c.style, "votes": c.votes, "cycles": c.cycles, "whole_clip": c.whole_clip,
    })
}

/// One file's verdict in a line (`motionstyle classify`): the style and its share of the cycles' votes, or that
/// the whole clip (no gait cycle) was classified.
pub fn classified_line(file: &Path, c: &ClipClassification) -> String {
    if c.whole_clip {
        format!(
            "{}: {} (the whole clip, no gait cycle)",
            file.display(),
            c.style
        )
    } else {
        let share = c.votes.get(&c.style).copied().unwrap_or(0.0);
        format!(
            "{}: {} ({:.0} % of {} cycles)",
            file.display(),
            c.style,
            100.0 * share,
            c.cycles.len()
        )
    }
}

/// An RBF network trained by orthogonal least squares, as `motionstyle rbf-fit` prints it: weights are one row
/// per neuron (M × S), predictions one row per predicted input.
#[derive(Serialize)]
pub struct RbfFitReport {
    /// The training rows chosen as centres, in order.
    pub selected: Vec<usize>,
    /// Output weights, one row per neuron.
    pub weights: Vec<Vec<f64>>,
    /// Output bias, one per target column.
    pub bias: Vec<f64>,
    /// The training MSE after each neuron was added.
    pub mse_after_each_neuron: Vec<f64>,
    /// The MSE before the first neuron.
    pub initial_mse: f64,
    /// Why training stopped.
    pub stop_reason: StopReason,
    /// The spread of the units.
    pub spread: f64,
    /// The kernel width the spread gives.
    pub width: f64,
    /// Predictions, when inputs were given to predict.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub predictions: Option<Vec<Vec<f64>>>,
    /// Hidden neurons (not in the JSON document: the rows of `weights`).
    #[serde(skip)]
    pub neurons: usize,
}

impl RbfFitReport {
    /// The report of `net`, with its `predictions` (rows = predicted inputs) when given.
    pub fn new(net: &RbfNetwork, predictions: Option<&Array2<f64>>) -> Self {
        let report = net.report();
        let rows = |m: ArrayView2<'_, f64>| m.rows().into_iter().map(|r| r.to_vec()).collect();
        Self {
            selected: report.selected.clone(),
            weights: rows(net.weights()),
            bias: net.bias().to_vec(),
            mse_after_each_neuron: report.mse_after_each_neuron.clone(),
            initial_mse: report.initial_mse,
            stop_reason: report.stop_reason,
            spread: net.spread(),
            width: net.width(),
            predictions: predictions.map(|p| rows(p.view())),
            neurons: net.n_neurons(),
        }
    }

    /// Text: the neurons, the stop reason and the MSE before and after, the rows selected, then each
    /// prediction as a CSV line (shortest round-trip numbers).
    pub fn text(&self) -> String {
        let mut s = format!(
            "{} neurons (stopped: {:?}), MSE {:e} -> {:e}\nselected training rows: {:?}\n",
            self.neurons,
            self.stop_reason,
            self.initial_mse,
            self.mse_after_each_neuron
                .last()
                .copied()
                .unwrap_or(self.initial_mse),
            self.selected
        );
        for row in self.predictions.iter().flatten() {
            let cells: Vec<String> = row.iter().map(|v| format!("{v:?}")).collect();
            s.push_str(&cells.join(","));
            s.push('\n');
        }
        s
    }
}
