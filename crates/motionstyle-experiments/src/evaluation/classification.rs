//! Cross-validated classification of a pair of styles (METHOD §7, Table 3): the RBF-network ensembles beside KNN
//! and SVM baselines, on the same cycles and folds.
//!
//! Folds leave one take of each style out (the paper's k-fold with one sequence of each class left out); the
//! model — pose encoding, warping reference, PCA, ensembles — is fitted on each fold's training takes only, and
//! every cycle of the left-out takes is classified. Features, per cycle: **raw**, the warped pose trajectories
//! flattened (reference frames × pose features); **pca**, the PC coefficient trajectories flattened. The
//! RBF-network ensemble on raw features learns from the pose features standardised over the fold's training
//! cycles, with the first feature in the role of C₁. Accuracy is per cycle: per style, and their mean.
//!
//! The plain leave-one-cycle-out figure (reference and PCA fitted once on all takes, and cycles of a take on both
//! sides) is available for the KNN baselines and the RBF-network ensemble on PC features, labelled as such: it
//! is what a take-blind protocol would report.

use std::collections::BTreeMap;

use motionstyle_eval::{Baseline, Confusion, GroupFolds, leave_one_out};
use ndarray::{Array1, Array2, ArrayView2, Axis};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use motionstyle_pipeline::parts::{merged_folds, train_classifier};
use motionstyle_pipeline::{
    LabelledClip, ModelSequence, PipelineError, StyleModel, StyleModelParams,
};

use crate::error::{ExperimentsError, Result};

/// How the folds were made.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Protocol {
    /// One take of each style left out per fold; everything fitted inside the fold.
    TakeGrouped,
    /// One cycle left out at a time, features fitted on all takes (optimistic: a take's other cycles train).
    LeaveOneCycleOut,
}

/// One classifier's accuracy on one pair.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ClassificationRow {
    /// The pair, `a:b`.
    pub pair: String,
    /// `rbfnn`, or a baseline's name (`knn-euclidean`, ..., `svm-gaussian`).
    pub classifier: String,
    /// `raw` or `pca`.
    pub features: String,
    /// Per style: the share of its cycles classified right.
    pub accuracy: BTreeMap<String, f64>,
    /// Mean of the per-style accuracies.
    pub average: f64,
    /// The folds.
    pub protocol: Protocol,
    /// Folds run.
    pub folds: usize,
    /// Cycles classified.
    pub cycles: usize,
}

/// What [`classify_pair`] computes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Classifiers {
    /// The eight KNN and SVM baselines on both feature sets.
    pub baselines: bool,
    /// The 1-NN Euclidean baseline on both feature sets, when the eight baselines do not run: the cheap
    /// reference the ablations are read against.
    pub nearest_neighbour: bool,
    /// The RBF-network ensemble on raw features too (it always runs on PC features).
    pub raw_rbfnn: bool,
    /// When not empty, the RBF spread factor is chosen in each fold from these, by an inner take-grouped
    /// cross-validation on the fold's training takes only (ties go to the earlier value).
    pub spread_grid: Vec<f64>,
    /// When set, each fold's training takes are subsampled to this many per style, [`LEARNING_DRAWS`] seeded
    /// draws per fold (all of a style's takes where it has no more), and the test takes classified once per draw.
    pub train_takes: Option<usize>,
}

/// Seeded draws of the training takes per fold for a learning curve.
pub const LEARNING_DRAWS: usize = 3;

/// One classifier's accuracy on several styles at once, with its confusion matrix.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MulticlassRow {
    /// The styles, as given.
    pub classes: Vec<String>,
    /// `rbfnn`, or a baseline's name.
    pub classifier: String,
    /// `raw` or `pca`.
    pub features: String,
    /// Per style: the share of its cycles classified right.
    pub accuracy: BTreeMap<String, f64>,
    /// Mean of the per-style accuracies.
    pub average: f64,
    /// `confusion[true][predicted]`: cycles of style `true` classified as `predicted`.
    pub confusion: BTreeMap<String, BTreeMap<String, usize>>,
    /// Folds run.
    pub folds: usize,
    /// Cycles classified.
    pub cycles: usize,
}

struct FoldResult {
    truth: Vec<usize>,
    /// (classifier, features) → predictions, in `truth` order.
    predicted: Vec<((String, &'static str), Vec<usize>)>,
}

/// Cross-validates the classification of `pair` on `takes` with folds that leave one take of each style out.
///
/// `params` are the model's (its neutral style is ignored); `seed` orders the takes within each style before
/// folds are made. Takes of other styles are ignored.
///
/// # Errors
/// [`PipelineError::InvalidParameter`] when a style of the pair has fewer than two takes; the errors of
/// training and of the baselines, naming the fold.
pub fn classify_pair(
    params: &StyleModelParams,
    takes: &[LabelledClip],
    pair: [&str; 2],
    seed: u64,
    which: Classifiers,
) -> Result<Vec<ClassificationRow>> {
    Ok(classify_pair_spreads(params, takes, pair, seed, which, &[], &[])?.main)
}

/// What [`classify_pair_spreads`] gives: [`classify_pair`]'s rows and the RBF-network ensemble's extra rows
/// (PC features, classifier `rbfnn`) on the same folds.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PairRows {
    /// [`classify_pair`]'s rows.
    pub main: Vec<ClassificationRow>,
    /// One list per extra spread factor, in their order.
    pub by_spread: Vec<Vec<ClassificationRow>>,
    /// The ensemble whose spread each fold chooses from the grid; empty without a grid.
    pub chosen: Vec<ClassificationRow>,
}

/// [`classify_pair`], and beside its rows on the same folds the RBF-network ensemble's row (PC features):
/// - for each factor of `spreads`, with that classification spread factor
///   ([`StyleModelParams::spread_factor`]): what [`classify_pair`] with that factor gives the ensemble;
/// - when `chosen_grid` is not empty, with the factor each fold chooses from it, as
///   [`Classifiers::spread_grid`] chooses: what [`classify_pair`] with that `spread_grid` gives the ensemble.
///
/// Both to the bit, for less: each fold's models share their preparation and features
/// ([`motionstyle_pipeline::ValidStyleModelParams::fit_spread_factors`]), and a chosen factor that is the
/// parameters' or one of `spreads` reuses that model.
///
/// # Errors
/// As [`classify_pair`]; a factor that is not finite and positive.
pub fn classify_pair_spreads(
    params: &StyleModelParams,
    takes: &[LabelledClip],
    pair: [&str; 2],
    seed: u64,
    which: Classifiers,
    spreads: &[f64],
    chosen_grid: &[f64],
) -> Result<PairRows> {
    for &f in spreads {
        params.clone().spread_factor(f).check()?;
    }
    let extra = Extra {
        spreads,
        chosen_grid,
    };
    let (results, folds) = classify_styles(params, takes, &pair, seed, &which, extra)?;
    let mut out = PairRows {
        by_spread: spreads.iter().map(|_| Vec::new()).collect(),
        ..PairRows::default()
    };
    for mut row in rows(pair, &results, Protocol::TakeGrouped, folds) {
        let list = if row.classifier == CHOSEN_KEY {
            &mut out.chosen
        } else if let Some(k) = (0..spreads.len()).find(|&k| row.classifier == spread_key(k)) {
            &mut out.by_spread[k]
        } else {
            out.main.push(row);
            continue;
        };
        row.classifier = "rbfnn".to_owned();
        list.push(row);
    }
    Ok(out)
}

/// The extra ensembles each fold trains or reuses ([`classify_pair_spreads`]).
#[derive(Clone, Copy, Default)]
struct Extra<'a> {
    spreads: &'a [f64],
    chosen_grid: &'a [f64],
}

/// The name a fold's predictions of the ensemble with the `k`-th extra spread factor go by, until
/// [`classify_pair_spreads`] sorts them out.
fn spread_key(k: usize) -> String {
    format!("rbfnn with spread #{k}")
}

/// The name of the predictions of the ensemble whose spread the fold chose, until [`classify_pair_spreads`]
/// sorts them out.
const CHOSEN_KEY: &str = "rbfnn with the spread chosen in the fold";

/// Cross-validates the classification of all of `classes` at once (the RBF ensembles vote over every style,
/// KNN natively, SVM one-vs-one), with folds that leave one take of each style out.
///
/// # Errors
/// As [`classify_pair`].
pub fn classify_multiclass(
    params: &StyleModelParams,
    takes: &[LabelledClip],
    classes: &[&str],
    seed: u64,
    which: Classifiers,
) -> Result<Vec<MulticlassRow>> {
    let (results, folds) = classify_styles(params, takes, classes, seed, &which, Extra::default())?;
    let (truth, pooled) = pool_folds(&results);
    let name = |l: usize| classes.get(l).map_or_else(String::new, |s| (*s).to_owned());
    Ok(pooled
        .into_iter()
        .filter_map(|((classifier, features), predicted)| {
            let all: Vec<usize> = (0..classes.len()).collect();
            let mut c = Confusion::new(&all);
            for (&t, &p) in truth.iter().zip(&predicted) {
                c.add(t, p).ok()?;
            }
            let mut confusion = BTreeMap::new();
            for &t in &all {
                let row: BTreeMap<String, usize> =
                    all.iter().map(|&p| (name(p), c.counts()[[t, p]])).collect();
                confusion.insert(name(t), row);
            }
            Some(MulticlassRow {
                classes: all.iter().map(|&l| name(l)).collect(),
                classifier: classifier.clone(),
                features: (*features).to_owned(),
                accuracy: c
                    .per_class()
                    .into_iter()
                    .map(|(l, a)| (name(l), a))
                    .collect(),
                average: c.average().unwrap_or(f64::NAN),
                confusion,
                folds,
                cycles: truth.len(),
            })
        })
        .collect())
}

/// The folds' results for `styles`, and the number of folds.
fn classify_styles(
    params: &StyleModelParams,
    takes: &[LabelledClip],
    styles: &[&str],
    seed: u64,
    which: &Classifiers,
    extra: Extra<'_>,
) -> Result<(Vec<FoldResult>, usize)> {
    let (takes, labels) = pair_takes(takes, styles)?;
    let groups: Vec<usize> = (0..takes.len()).collect();
    let folds = GroupFolds::params()
        .seed(Some(seed))
        .split(&labels, &groups)
        .map_err(|e| eval_error("folds", e))?
        .into_folds();
    let params = params.clone().neutral(None);
    let results: Vec<FoldResult> = folds
        .par_iter()
        .enumerate()
        .map(|(k, fold)| {
            match which.train_takes {
                None => run_fold(
                    &params,
                    &takes,
                    &labels,
                    (fold.train(), fold.test()),
                    which,
                    extra,
                ),
                Some(n) => {
                    let mut merged: Option<FoldResult> = None;
                    for draw in 0..LEARNING_DRAWS {
                        let train = subsample(fold.train(), &labels, n, seed, k, draw);
                        let r = run_fold(
                            &params,
                            &takes,
                            &labels,
                            (&train, fold.test()),
                            which,
                            extra,
                        )?;
                        merged = Some(match merged {
                            None => r,
                            Some(mut m) => {
                                m.truth.extend(r.truth);
                                for (a, b) in m.predicted.iter_mut().zip(r.predicted) {
                                    a.1.extend(b.1);
                                }
                                m
                            }
                        });
                    }
                    merged.ok_or_else(|| {
                        ExperimentsError::from(PipelineError::InvalidParameter {
                            name: "train_takes",
                            reason: "no draw".into(),
                        })
                    })
                }
            }
            .map_err(|e| e.in_fold(k))
        })
        .collect::<Result<_>>()?;
    Ok((results, folds.len()))
}

/// `n` of the takes `train` per label, drawn by a seeded shuffle of each label's takes (all of them where a
/// label has no more than `n`): deterministic in (seed, fold, draw), in ascending take order.
pub(crate) fn subsample(
    train: &[usize],
    labels: &[usize],
    n: usize,
    seed: u64,
    fold: usize,
    draw: usize,
) -> Vec<usize> {
    let mut state = seed ^ ((fold as u64) << 32) ^ ((draw as u64) << 16) ^ (n as u64);
    let mut next = move || {
        // splitmix64
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    };
    let mut classes: Vec<usize> = train.iter().map(|&i| labels[i]).collect();
    classes.sort_unstable();
    classes.dedup();
    let mut out = Vec::new();
    for c in classes {
        let mut of: Vec<usize> = train.iter().copied().filter(|&i| labels[i] == c).collect();
        // Fisher-Yates.
        for i in (1..of.len()).rev() {
            let j = (next() % (i as u64 + 1)) as usize;
            of.swap(i, j);
        }
        of.truncate(n);
        out.extend(of);
    }
    out.sort_unstable();
    out
}

/// The leave-one-cycle-out figures of the KNN baselines and of the RBF-network ensemble on PC features for
/// `pair` (see the module documentation): one model (reference, PCA) fitted on all takes, then each cycle
/// classified by classifiers trained on all the others.
///
/// # Errors
/// As [`classify_pair`].
pub fn leave_one_cycle_out(
    params: &StyleModelParams,
    takes: &[LabelledClip],
    pair: [&str; 2],
) -> Result<Vec<ClassificationRow>> {
    let f = fitted_on_all(params, takes, pair)?;
    let folds = leave_one_out(f.truth.len()).map_err(|e| eval_error("folds", e))?;
    let mut predicted = Vec::new();
    for baseline in Baseline::ALL.into_iter().filter(|b| b.distance().is_some()) {
        for (name, x) in [("raw", &f.raw), ("pca", &f.pca)] {
            let per_fold = baseline
                .cross_validate(x.view(), &f.truth, &folds)
                .map_err(|e| eval_error(baseline.name(), e))?;
            let p: Vec<usize> = per_fold.into_iter().flatten().collect();
            predicted.push(((baseline.name().to_owned(), name), p));
        }
    }
    // The RBF-network ensembles on PC features, retrained without each cycle (the reference and PCA stay fitted
    // on all takes, as for the KNN figures).
    let mut styles: Vec<String> = pair.iter().map(|s| (*s).to_owned()).collect();
    styles.sort();
    let names: Vec<&str> = f.truth.iter().map(|&l| pair[l]).collect();
    let params = params.clone().neutral(None);
    let rbf: Vec<usize> = (0..f.coefficients.len())
        .into_par_iter()
        .map(|i| {
            let others = (0..f.coefficients.len()).filter(|&k| k != i);
            let sequences: Vec<Array2<f64>> =
                others.clone().map(|k| f.coefficients[k].clone()).collect();
            let labels: Vec<&str> = others.map(|k| names[k]).collect();
            let ensemble = train_classifier(&params, &styles, &sequences, &labels, f.lambda)?;
            let verdict = ensemble.classify(f.coefficients[i].view())?;
            Ok(usize::from(verdict.label != pair[0]))
        })
        .collect::<Result<_>>()?;
    predicted.push((("rbfnn".to_owned(), "pca"), rbf));
    // Leave-one-out folds test sample i in fold i, so predictions are already in sample order; one fold per
    // sample.
    let n_folds = f.truth.len();
    let result = FoldResult {
        truth: f.truth,
        predicted,
    };
    Ok(rows(pair, &[result], Protocol::LeaveOneCycleOut, n_folds))
}

/// The cycle features of a pair, for comparing the baselines with other implementations on the same inputs.
#[derive(Clone, Debug)]
pub struct PairFeatures {
    /// Raw features: one row per cycle, the warped pose trajectories flattened.
    pub raw: Array2<f64>,
    /// PC features: one row per cycle, the PC coefficient trajectories flattened.
    pub pca: Array2<f64>,
    /// Per cycle: 0 for the pair's first style, 1 for its second.
    pub labels: Vec<usize>,
    /// Per cycle: the take it was cut from (an index into the pair's takes).
    pub groups: Vec<usize>,
}

/// The features of every cycle of `pair`'s takes, with the model (reference, PCA) fitted on all of them: the
/// features of the leave-one-cycle-out protocol, exported so that another implementation can be run on them.
///
/// # Errors
/// As [`leave_one_cycle_out`].
pub fn pair_features(
    params: &StyleModelParams,
    takes: &[LabelledClip],
    pair: [&str; 2],
) -> Result<PairFeatures> {
    let f = fitted_on_all(params, takes, pair)?;
    Ok(PairFeatures {
        raw: f.raw,
        pca: f.pca,
        labels: f.truth,
        groups: f.take,
    })
}

/// Writes each pair's [`pair_features`] as CSV into `dir` (created when missing): `A_B_raw.csv`, `A_B_pca.csv`
/// and `A_B_meta.csv` (`label,group`), the inputs of `crates/motionstyle-eval/peers/sklearn_baselines.py
/// --features ... --meta ...`.
///
/// # Errors
/// As [`pair_features`]; [`crate::ExperimentsError::Io`] or [`crate::ExperimentsError::Csv`] naming the folder
/// or file that cannot be written.
pub fn export_features(
    dir: &std::path::Path,
    params: &StyleModelParams,
    takes: &[LabelledClip],
    pairs: &[[String; 2]],
) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| ExperimentsError::io(dir, e))?;
    for (pair, [raw, pca, meta]) in pairs.iter().zip(feature_paths(dir, pairs)) {
        let f = pair_features(params, takes, [&pair[0], &pair[1]])?;
        crate::csv::write(&raw, f.raw.view(), None)?;
        crate::csv::write(&pca, f.pca.view(), None)?;
        let mut text = String::from("label,group\n");
        for (l, g) in f.labels.iter().zip(&f.groups) {
            text.push_str(&format!("{l},{g}\n"));
        }
        std::fs::write(&meta, text).map_err(|e| ExperimentsError::io(&meta, e))?;
    }
    Ok(())
}

/// The files [`export_features`] writes into `dir`, per pair: raw, pca, meta.
fn feature_paths(dir: &std::path::Path, pairs: &[[String; 2]]) -> Vec<[std::path::PathBuf; 3]> {
    pairs
        .iter()
        .map(|[x, y]| ["raw", "pca", "meta"].map(|part| dir.join(format!("{x}_{y}_{part}.csv"))))
        .collect()
}

/// Every file [`export_features`] writes into `dir` for `pairs` (to check, before, that none is an input).
pub fn feature_files(dir: &std::path::Path, pairs: &[[String; 2]]) -> Vec<std::path::PathBuf> {
    feature_paths(dir, pairs).into_iter().flatten().collect()
}

/// The features of every cycle of `pair`'s takes, the model fitted on all of them.
fn fitted_on_all(
    params: &StyleModelParams,
    takes: &[LabelledClip],
    pair: [&str; 2],
) -> Result<Features> {
    let (takes, labels) = pair_takes(takes, &pair)?;
    let owned: Vec<LabelledClip> = takes.iter().map(|t| (*t).clone()).collect();
    let model = (params.clone().neutral(None)).fit(&owned)?;
    let all: Vec<usize> = (0..takes.len()).collect();
    features(&model, &takes, &labels, &all)
}

fn pair_takes<'a>(
    takes: &'a [LabelledClip],
    pair: &[&str],
) -> Result<(Vec<&'a LabelledClip>, Vec<usize>)> {
    let mut chosen = Vec::new();
    let mut labels = Vec::new();
    for (label, style) in pair.iter().enumerate() {
        let of: Vec<&LabelledClip> = takes.iter().filter(|t| t.style == *style).collect();
        if of.len() < 2 {
            return Err(PipelineError::InvalidParameter {
                name: "pairs",
                reason: format!(
                    "style `{style}` has {} take(s); folds that leave one take out need at least 2",
                    of.len()
                ),
            }
            .into());
        }
        labels.extend(std::iter::repeat_n(label, of.len()));
        chosen.extend(of);
    }
    Ok((chosen, labels))
}

/// Cycle features of the takes `which`, in take order.
struct Features {
    truth: Vec<usize>,
    /// The take (index into the takes) each cycle was cut from.
    take: Vec<usize>,
    raw: Array2<f64>,
    pca: Array2<f64>,
    /// The warped trajectories themselves, for the raw RBF networks.
    warped: Vec<Array2<f64>>,
    coefficients: Vec<Array2<f64>>,
    /// The classification networks' ridge parameter of the model the features come from.
    lambda: f64,
}

fn features(
    model: &StyleModel,
    takes: &[&LabelledClip],
    labels: &[usize],
    which: &[usize],
) -> Result<Features> {
    let per_take: Vec<Vec<ModelSequence>> = which
        .par_iter()
        .map(|&i| {
            let (seqs, _) = model
                .sequences(&takes[i].clip)
                .map_err(|e| e.in_take(&takes[i].name))?;
            Ok(seqs)
        })
        .collect::<Result<_>>()?;
    Ok(features_of(
        per_take,
        labels,
        which,
        model.classify_lambda(),
    ))
}

/// [`features`] from the sequences of the takes `which` (in that order), as a model gave them.
fn features_of(
    per_take: Vec<Vec<ModelSequence>>,
    labels: &[usize],
    which: &[usize],
    lambda: f64,
) -> Features {
    let mut truth = Vec::new();
    let mut take = Vec::new();
    let mut warped = Vec::new();
    let mut coefficients = Vec::new();
    for (&i, seqs) in which.iter().zip(per_take) {
        for q in seqs {
            truth.push(labels[i]);
            take.push(i);
            warped.push(q.warped);
            coefficients.push(q.coefficients);
        }
    }
    Features {
        truth,
        take,
        raw: flat_rows(&warped),
        pca: flat_rows(&coefficients),
        warped,
        coefficients,
        lambda,
    }
}

fn flat_rows(blocks: &[Array2<f64>]) -> Array2<f64> {
    let width = blocks.first().map_or(0, |b| b.len());
    let mut out = Array2::zeros((blocks.len(), width));
    for (mut row, b) in out.rows_mut().into_iter().zip(blocks) {
        row.iter_mut().zip(b.iter()).for_each(|(o, v)| *o = *v);
    }
    out
}

fn run_fold(
    params: &StyleModelParams,
    takes: &[&LabelledClip],
    labels: &[usize],
    (train_idx, test_idx): (&[usize], &[usize]),
    which: &Classifiers,
    extra: Extra<'_>,
) -> Result<FoldResult> {
    let params = if which.spread_grid.is_empty() {
        params.clone()
    } else {
        select_spread_in(params, takes, labels, train_idx, &which.spread_grid)?
    };
    let train_takes: Vec<LabelledClip> = train_idx.iter().map(|&i| takes[i].clone()).collect();
    // The fold's model, and beside it one per extra spread factor (sharing its preparation and features).
    let mut factors = vec![params.classification_spread()];
    factors.extend_from_slice(extra.spreads);
    // The training takes' features come from the fit itself (what `features` would compute, to the bit).
    let (models, train_sequences) = params
        .clone()
        .check()?
        .fit_spread_factors_with_sequences(&train_takes, &factors)?;
    let model = models
        .first()
        .ok_or_else(|| PipelineError::InvalidParameter {
            name: "spread_factor",
            reason: "no model".into(),
        })?;
    let per_take = train_sequences.into_iter().map(|(seqs, _)| seqs).collect();
    let train = features_of(per_take, labels, train_idx, model.classify_lambda());
    let test = features(model, takes, labels, test_idx)?;
    let style_label = label_of(takes, labels, train_idx);
    // Each factor's verdicts, in the order of `factors`.
    let by_factor: Vec<Vec<usize>> = models
        .iter()
        .map(|m| rbf_predict(m, &test, &style_label))
        .collect::<Result<_>>()?;
    let chosen = if extra.chosen_grid.is_empty() {
        None
    } else {
        // The factor the inner folds choose: its model is one of the fold's where it was trained (every
        // factor's model shares the preparation, so the test features are the same), else trained here.
        let chosen = select_spread_in(&params, takes, labels, train_idx, extra.chosen_grid)?;
        let f = chosen.classification_spread();
        let trained = factors.iter().position(|g| g.to_bits() == f.to_bits());
        Some(match trained.and_then(|k| by_factor.get(k)) {
            Some(p) => p.clone(),
            None => {
                let alone = chosen.check()?.fit(&train_takes)?;
                rbf_predict(&alone, &test, &style_label)?
            }
        })
    };
    let mut by_factor = by_factor.into_iter();
    let mut predicted = vec![(
        ("rbfnn".to_owned(), "pca"),
        by_factor.next().unwrap_or_default(),
    )];
    predicted.extend(
        by_factor
            .enumerate()
            .map(|(k, p)| ((spread_key(k), "pca"), p)),
    );
    if let Some(p) = chosen {
        predicted.push(((CHOSEN_KEY.to_owned(), "pca"), p));
    }
    if which.raw_rbfnn {
        predicted.push((
            ("rbfnn".to_owned(), "raw"),
            raw_rbfnn(&params, model, &train, &test, &style_label)?,
        ));
    }
    let baselines: &[Baseline] = if which.baselines {
        &Baseline::ALL
    } else if which.nearest_neighbour {
        &[Baseline::KnnEuclidean]
    } else {
        &[]
    };
    for &baseline in baselines {
        for (name, tr, te) in [
            ("raw", &train.raw, &test.raw),
            ("pca", &train.pca, &test.pca),
        ] {
            let p = baseline
                .fit_predict(tr.view(), &train.truth, te.view())
                .map_err(|e| eval_error(baseline.name(), e))?;
            predicted.push(((baseline.name().to_owned(), name), p));
        }
    }
    Ok(FoldResult {
        truth: test.truth,
        predicted,
    })
}

/// The pair label of a style, from the takes `among` (the model's styles are sorted; the pair's order is the
/// user's).
fn label_of<'a>(
    takes: &'a [&LabelledClip],
    labels: &'a [usize],
    among: &'a [usize],
) -> impl Fn(&str) -> usize + 'a {
    move |style: &str| {
        among
            .iter()
            .find(|&&i| takes[i].style == style)
            .map_or(0, |&i| labels[i])
    }
}

/// The RBF-network ensemble's verdict on each cycle of `test`.
fn rbf_predict(
    model: &StyleModel,
    test: &Features,
    style_label: &dyn Fn(&str) -> usize,
) -> Result<Vec<usize>> {
    test.coefficients
        .iter()
        .map(|c| {
            model
                .classifier()
                .classify(c.view())
                .map(|v| style_label(&v.label))
                .map_err(ExperimentsError::from)
        })
        .collect()
}

/// [`select_spread`] on the takes `train_idx` of `takes` (a fold's training takes).
fn select_spread_in(
    params: &StyleModelParams,
    takes: &[&LabelledClip],
    labels: &[usize],
    train_idx: &[usize],
    grid: &[f64],
) -> Result<StyleModelParams> {
    let inner_takes: Vec<&LabelledClip> = train_idx.iter().map(|&i| takes[i]).collect();
    let inner_labels: Vec<usize> = train_idx.iter().map(|&i| labels[i]).collect();
    select_spread(params, &inner_takes, &inner_labels, grid)
}

/// The spread factor of `grid` with the best average accuracy of the RBF-network ensemble over take-grouped
/// inner folds of `takes` (at most 3), and `params` with it. With fewer than two takes of a style there is no
/// inner fold to choose on, and `params` are kept.
fn select_spread(
    params: &StyleModelParams,
    takes: &[&LabelledClip],
    labels: &[usize],
    grid: &[f64],
) -> Result<StyleModelParams> {
    let classes: std::collections::BTreeSet<usize> = labels.iter().copied().collect();
    if classes
        .iter()
        .any(|c| labels.iter().filter(|&&l| l == *c).count() < 2)
    {
        return Ok(params.clone());
    }
    let tests = merged_folds(labels, 0, 3)?;
    // Per inner fold, one model per spread: they share everything but the networks, and so the features.
    let valid = params.clone().check()?;
    let mut truth = Vec::new();
    let mut predicted: Vec<Vec<usize>> = grid.iter().map(|_| Vec::new()).collect();
    for test in &tests {
        let train: Vec<usize> = (0..takes.len()).filter(|i| !test.contains(i)).collect();
        let owned: Vec<LabelledClip> = train.iter().map(|&i| takes[i].clone()).collect();
        let models = valid.fit_spread_factors(&owned, grid)?;
        let Some(first) = models.first() else {
            return Ok(params.clone());
        };
        let f = features(first, takes, labels, test)?;
        for (model, out) in models.iter().zip(predicted.iter_mut()) {
            out.extend(rbf_predict(model, &f, &label_of(takes, labels, &train))?);
        }
        truth.extend(f.truth);
    }
    let mut best: Option<(f64, f64)> = None;
    for (&spread, predicted) in grid.iter().zip(&predicted) {
        let average = Confusion::from_labels(&truth, predicted)
            .ok()
            .and_then(|c| c.average())
            .unwrap_or(0.0);
        if best.is_none_or(|(_, b)| average > b) {
            best = Some((spread, average));
        }
    }
    Ok(match best {
        Some((spread, _)) => params.clone().spread_factor(spread),
        None => params.clone(),
    })
}

/// The RBF-network ensemble on the warped pose trajectories themselves, standardised over the training cycles.
fn raw_rbfnn(
    params: &StyleModelParams,
    model: &StyleModel,
    train: &Features,
    test: &Features,
    style_label: &dyn Fn(&str) -> usize,
) -> Result<Vec<usize>> {
    let views: Vec<ArrayView2<'_, f64>> = train.warped.iter().map(|w| w.view()).collect();
    let stacked =
        ndarray::concatenate(Axis(0), &views).map_err(|e| PipelineError::InvalidParameter {
            name: "features",
            reason: e.to_string(),
        })?;
    let p = stacked.ncols();
    let mean = stacked
        .mean_axis(Axis(0))
        .unwrap_or_else(|| Array1::zeros(p));
    let std = stacked
        .std_axis(Axis(0), 0.0)
        .mapv(|s| if s > 1e-12 { s } else { 1.0 });
    let standard = |w: &Array2<f64>| (w - &mean) / &std;
    let train_std: Vec<Array2<f64>> = train.warped.iter().map(standard).collect();
    let names: Vec<&str> = train
        .truth
        .iter()
        .map(|&l| {
            model
                .styles()
                .iter()
                .find(|s| style_label(s) == l)
                .map_or("", |s| s.as_str())
        })
        .collect();
    let ensemble = train_classifier(
        params,
        model.styles(),
        &train_std,
        &names,
        model.classify_lambda(),
    )?;
    test.warped
        .iter()
        .map(|w| {
            ensemble
                .classify(standard(w).view())
                .map(|v| style_label(&v.label))
                .map_err(ExperimentsError::from)
        })
        .collect()
}

fn rows(
    pair: [&str; 2],
    results: &[FoldResult],
    protocol: Protocol,
    folds: usize,
) -> Vec<ClassificationRow> {
    let (truth, pooled) = pool_folds(results);
    pooled
        .into_iter()
        .filter_map(|((classifier, features), predicted)| {
            let confusion = Confusion::from_labels(&truth, &predicted).ok()?;
            let accuracy: BTreeMap<String, f64> = confusion
                .per_class()
                .into_iter()
                .filter_map(|(label, acc)| pair.get(label).map(|s| ((*s).to_owned(), acc)))
                .collect();
            Some(ClassificationRow {
                pair: pair.join(":"),
                classifier: classifier.clone(),
                features: (*features).to_owned(),
                average: confusion.average().unwrap_or(f64::NAN),
                accuracy,
                protocol,
                folds,
                cycles: truth.len(),
            })
        })
        .collect()
}

/// A classifier, `(name, features)`, with its predictions.
type Predictions<'a> = (&'a (String, &'static str), Vec<usize>);

/// The folds' truth and every classifier's predictions, each concatenated over the folds in order.
fn pool_folds(results: &[FoldResult]) -> (Vec<usize>, Vec<Predictions<'_>>) {
    let truth = results
        .iter()
        .flat_map(|r| r.truth.iter().copied())
        .collect();
    let pooled = results.first().map_or_else(Vec::new, |first| {
        first
            .predicted
            .iter()
            .enumerate()
            .map(|(k, (key, _))| {
                let predicted = results
                    .iter()
                    .flat_map(|r| r.predicted[k].1.iter().copied())
                    .collect();
                (key, predicted)
            })
            .collect()
    });
    (truth, pooled)
}

fn eval_error(what: &str, source: motionstyle_eval::EvalError) -> ExperimentsError {
    ExperimentsError::Eval {
        what: what.to_owned(),
        source,
    }
}
