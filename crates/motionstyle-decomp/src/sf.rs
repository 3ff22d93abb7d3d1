//! Style features (METHOD §3, paper §3-4): SF = stylistic − neutral, and the RMSE/DOF-against-M table of
//! their RBF models (the paper's Fig. 3 and Table 2).
//!
//! Both sequences must already be in one time base (warped onto one reference by the pipeline); this
//! module only checks that their shapes agree.

use crate::error::{DecompError, Result, check_finite};
use crate::pca::expect_shape;
use crate::rbf::RbfModelParams;
use ndarray::{Array2, ArrayView2};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The style feature SF = `stylistic` − `neutral`, frames × DOFs; both frames × DOFs with equal shapes.
///
/// # Errors
/// [`DecompError::ShapeMismatch`] when the shapes differ; [`DecompError::NonFinite`] for NaN or infinity.
pub fn style_features(
    stylistic: ArrayView2<'_, f64>,
    neutral: ArrayView2<'_, f64>,
) -> Result<Array2<f64>> {
    expect_shape(
        "neutral sequence (against the stylistic one)",
        neutral.dim(),
        stylistic.dim(),
    )?;
    check_finite("stylistic sequence", stylistic)?;
    check_finite("neutral sequence", neutral)?;
    Ok(&stylistic - &neutral)
}

/// One (stylistic, neutral) pair of sequences in the same time base, each frames × DOFs.
#[derive(Debug, Clone, Copy)]
pub struct SfPair<'a> {
    /// The stylistic sequence.
    pub stylistic: ArrayView2<'a, f64>,
    /// The neutral sequence it is compared with.
    pub neutral: ArrayView2<'a, f64>,
}

/// RMSE/DOF against M for each style: `rmse_per_dof[style][M − 1]` for M = 1..=`max_rbf`, each the mean
/// over the style's pairs of [`RbfModel::rmse_per_dof`](crate::RbfModel::rmse_per_dof). Serialises as
/// `{"max_rbf": .., "rmse_per_dof": {style: [..]}, "rms_per_dof": {..}, "pairs": {..}}`, styles sorted.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RmseTable {
    /// The largest M.
    pub max_rbf: usize,
    /// Per style, RMSE/DOF for M = 1..=`max_rbf` (non-increasing).
    pub rmse_per_dof: BTreeMap<String, Vec<f64>>,
    /// Per style, the mean RMS/DOF of the style features themselves (M = 0).
    pub rms_per_dof: BTreeMap<String, f64>,
    /// Per style, how many pairs (style-feature matrices) were averaged.
    pub pairs: BTreeMap<String, usize>,
}

/// Fits `params` to the style features of every pair of every style group and averages the RMSE/DOF paths
/// per style. Groups are `(style name, pairs)`; see [`rmse_table_of_features`] for style features computed
/// elsewhere.
///
/// # Errors
/// As [`rmse_table_of_features`], and any error of [`style_features`].
pub fn rmse_table<S: AsRef<str>>(
    groups: &[(S, Vec<SfPair<'_>>)],
    params: &RbfModelParams,
) -> Result<RmseTable> {
    let features: Vec<(&str, Vec<Array2<f64>>)> = groups
        .iter()
        .map(|(name, pairs)| {
            let sfs = pairs
                .iter()
                .map(|p| style_features(p.stylistic, p.neutral))
                .collect::<Result<_>>()?;
            Ok((name.as_ref(), sfs))
        })
        .collect::<Result<_>>()?;
    let views: Vec<(&str, Vec<ArrayView2<'_, f64>>)> = features
        .iter()
        .map(|(name, sfs)| (*name, sfs.iter().map(|a| a.view()).collect()))
        .collect();
    rmse_table_of_features(&views, params)
}

/// Fits `params` to every style-feature matrix (frames × DOFs) of every style group and averages the
/// RMSE/DOF paths per style. Groups are `(style name, style features)`.
///
/// # Errors
/// [`DecompError::DuplicateName`] when two groups share a name; [`DecompError::Empty`] when there are no
/// groups or a group is empty; any error of [`RbfModelParams::fit`].
pub fn rmse_table_of_features<S: AsRef<str>>(
    groups: &[(S, Vec<ArrayView2<'_, f64>>)],
    params: &RbfModelParams,
) -> Result<RmseTable> {
    let params = params.clone().check()?;
    if groups.is_empty() {
        return Err(DecompError::Empty {
            what: "style groups".into(),
        });
    }
    let max = params.max_rbf();
    let mut table = RmseTable {
        max_rbf: max,
        rmse_per_dof: BTreeMap::new(),
        rms_per_dof: BTreeMap::new(),
        pairs: BTreeMap::new(),
    };
    for (name, features) in groups {
        let name = name.as_ref().to_string();
        if table.pairs.contains_key(&name) {
            return Err(DecompError::DuplicateName { name });
        }
        if features.is_empty() {
            return Err(DecompError::Empty {
                what: format!("style group `{name}`"),
            });
        }
        let mut sum = vec![0.0; max];
        let mut rms = 0.0;
        for sf in features {
            let model = params.fit(*sf)?;
            for (s, r) in sum.iter_mut().zip(model.rmse_per_dof()) {
                *s += r;
            }
            rms += model.rms_per_dof();
        }
        let n = features.len() as f64;
        table
            .rmse_per_dof
            .insert(name.clone(), sum.iter().map(|s| s / n).collect());
        table.rms_per_dof.insert(name.clone(), rms / n);
        table.pairs.insert(name, features.len());
    }
    Ok(table)
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::array;

    #[test]
    fn style_feature_is_the_difference_and_shapes_must_agree() {
        let s = array![[3.0, 1.0], [5.0, 2.0]];
        let n = array![[1.0, 1.0], [1.0, 4.0]];
        assert_eq!(
            style_features(s.view(), n.view()).unwrap(),
            array![[2.0, 0.0], [4.0, -2.0]]
        );
        let short = array![[1.0, 1.0]];
        assert!(matches!(
            style_features(s.view(), short.view()),
            Err(DecompError::ShapeMismatch { .. })
        ));
    }

    #[test]
    fn table_rejects_duplicate_and_empty_groups() {
        let s = array![[3.0], [5.0], [4.0]];
        let n = array![[1.0], [1.0], [0.0]];
        let pair = SfPair {
            stylistic: s.view(),
            neutral: n.view(),
        };
        let params = RbfModelParams::new(2);
        let dup = [("a", vec![pair]), ("a", vec![pair])];
        assert!(matches!(
            rmse_table(&dup, &params),
            Err(DecompError::DuplicateName { .. })
        ));
        let empty = [("a", vec![])];
        assert!(matches!(
            rmse_table(&empty, &params),
            Err(DecompError::Empty { .. })
        ));
        let ok = rmse_table(&[("a", vec![pair, pair])], &params).unwrap();
        assert_eq!(ok.pairs["a"], 2);
        assert_eq!(ok.rmse_per_dof["a"].len(), 2);
    }
}
