//! Reports on a data set without training a model: PCA explained variance (the paper's Fig. 7) and the RBF
//! style-feature table (Table 2, Fig. 3).

use std::collections::BTreeMap;

use motionstyle_decomp::{Pca, RbfModelParams, RmseTable, SfPair, rmse_table};
use motionstyle_warp::select_reference;
use ndarray::{Array2, ArrayView2};
use serde::{Deserialize, Serialize};

use motionstyle_pipeline::pairing::pair;
use motionstyle_pipeline::parts::check_layouts;
use motionstyle_pipeline::prepare::sequences_of;
use motionstyle_pipeline::{LabelledClip, PipelineError, Result, StyleModelParams};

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

/// Cuts every take into sequences and encodes their poses, as training does.
///
/// # Errors
/// Different skeletons; no sequence at all; the lower crates' errors.
pub fn encode_set(params: &StyleModelParams, takes: &[LabelledClip]) -> Result<EncodedSet> {
    params.check()?;
    check_layouts(takes)?;
    let clips: Vec<&motionstyle_mocap::Clip> = takes.iter().map(|t| &t.clip).collect();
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
        );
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
    Ok(rmse_table(&groups, &RbfModelParams::new(max_rbf))?)
}
