//! The whole evaluation of METHOD §7 in one call: classification tables, translation figures, ablations.

use std::time::Instant;

use motionstyle_decomp::RmseTable;
use motionstyle_mocap::pose::Representation;
use serde::{Deserialize, Serialize};

use super::classification::{
    ClassificationRow, Classifiers, classify_pair, leave_one_cycle_out, merged_folds,
};
use super::translation::{TranslationEvaluation, evaluate_translation, pool};
use crate::params::{Pairing, StyleModelParams, WarpMethod};
use crate::prepare::LabelledClip;
use crate::reports::{encode_set, sf_rmse_table};
use crate::{PipelineError, Result, StyleModel};

/// What [`evaluate`] runs.
#[derive(Clone, Debug)]
pub struct EvaluationParams {
    pairs: Vec<[String; 2]>,
    neutral: Option<String>,
    model: StyleModelParams,
    seed: u64,
    translation_folds: usize,
    ablations: bool,
    leave_one_cycle_out: bool,
}

impl EvaluationParams {
    /// Evaluates the binary `pairs` (each `[a, b]`), translating from `neutral` when given. Defaults: the model's
    /// default parameters, seed 2013, 3 translation folds, ablations and the leave-one-cycle-out figures on.
    pub fn new(pairs: Vec<[String; 2]>, neutral: Option<String>) -> Self {
        Self {
            pairs,
            neutral,
            model: StyleModelParams::new(),
            seed: 2013,
            translation_folds: 3,
            ablations: true,
            leave_one_cycle_out: true,
        }
    }

    /// The model parameters every fold trains with. Default [`StyleModelParams::new`].
    pub fn model(mut self, params: StyleModelParams) -> Self {
        self.model = params;
        self
    }

    /// Seed of the take order in folds. Default 2013.
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// Take-grouped folds for the translation figures (fewer when a style has fewer takes). Default 3.
    pub fn translation_folds(mut self, k: usize) -> Self {
        self.translation_folds = k;
        self
    }

    /// Whether the ablations run (warping, representation, joints, spread). Default true.
    pub fn ablations(mut self, on: bool) -> Self {
        self.ablations = on;
        self
    }

    /// Whether the leave-one-cycle-out figures (KNN, and the RBF ensemble on PC features) run. Default true.
    pub fn leave_one_cycle_out(mut self, on: bool) -> Self {
        self.leave_one_cycle_out = on;
        self
    }
}

/// One ablation: the RBF-network ensemble (PC features), and beside it for the warping, representation and
/// joints ablations the 1-NN Euclidean baseline (raw and PC features), with one setting changed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AblationRow {
    /// What was varied: `warp`, `representation`, `joints` or `spread`.
    pub ablation: String,
    /// The setting.
    pub setting: String,
    /// True for the default setting (the row the main table reports).
    pub default: bool,
    /// The cross-validated accuracy.
    pub result: ClassificationRow,
}

/// Everything [`evaluate`] measured.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// Take-grouped cross-validated accuracy of every classifier on every pair.
    pub classification: Vec<ClassificationRow>,
    /// The plain leave-one-cycle-out figures (KNN, and the RBF ensemble on PC features), labelled by their
    /// protocol.
    pub leave_one_cycle_out: Vec<ClassificationRow>,
    /// Neutral → each style of each pair, pooled over take-grouped folds.
    pub translation: Vec<TranslationEvaluation>,
    /// The same with the translation networks' spread and goal chosen from [`SPREAD_GRID`] × [`GOAL_GRID`]
    /// inside each training fold (with the ablations).
    pub translation_tuned: Vec<TunedTranslation>,
    /// The translations with one training setting changed (with the ablations).
    pub translation_ablations: Vec<TranslationAblation>,
    /// Ablations of the RBF-network ensemble.
    pub ablations: Vec<AblationRow>,
    /// RMSE per DOF of Gaussian-RBF models of the style features (stylistic − neutral) for M = 1..8, per style
    /// (the paper's Table 2), when a neutral style was given.
    pub style_features: Option<RmseTable>,
    /// Takes per style used.
    pub takes: std::collections::BTreeMap<String, usize>,
    /// Wall-clock seconds of the whole evaluation.
    pub runtime_s: f64,
}

/// A step of [`evaluate`], for progress reports: its name, and how many of how many steps are done.
pub type Step<'a> = (&'a str, usize, usize);

/// Runs the evaluation on `takes`.
///
/// # Errors
/// [`PipelineError::InvalidParameter`] for no pair, a pair naming one style twice, or a style (or the neutral
/// style) with fewer than two takes; the errors of training, classification and translation.
pub fn evaluate(
    params: &EvaluationParams,
    takes: &[LabelledClip],
    progress: &mut dyn FnMut(Step<'_>),
) -> Result<Report> {
    let start = Instant::now();
    if params.pairs.is_empty() {
        return Err(invalid("pairs", "no pair to evaluate".into()));
    }
    for [a, b] in &params.pairs {
        if a == b {
            return Err(invalid(
                "pairs",
                format!("`{a}:{b}` pairs a style with itself"),
            ));
        }
    }
    let mut takes_per_style = std::collections::BTreeMap::new();
    for t in takes {
        *takes_per_style.entry(t.style.clone()).or_insert(0) += 1;
    }
    let ablations = if params.ablations {
        ablation_settings()
    } else {
        Vec::new()
    };
    let steps = params.pairs.len()
        * (1 + usize::from(params.leave_one_cycle_out)
            + usize::from(params.neutral.is_some())
            + ablations.len());
    let mut done = 0;
    let mut step = |name: &str, done: &mut usize| {
        progress((name, *done, steps));
        *done += 1;
    };
    let all = Classifiers {
        baselines: true,
        raw_rbfnn: true,
        ..Classifiers::default()
    };
    let mut report = Report {
        classification: Vec::new(),
        leave_one_cycle_out: Vec::new(),
        translation: Vec::new(),
        translation_tuned: Vec::new(),
        translation_ablations: Vec::new(),
        ablations: Vec::new(),
        style_features: None,
        takes: takes_per_style,
        runtime_s: 0.0,
    };
    for [a, b] in &params.pairs {
        let pair = [a.as_str(), b.as_str()];
        step(&format!("classification {a}:{b}"), &mut done);
        report.classification.extend(classify_pair(
            &params.model,
            takes,
            pair,
            params.seed,
            all.clone(),
        )?);
        if params.leave_one_cycle_out {
            step(&format!("leave-one-cycle-out {a}:{b}"), &mut done);
            report
                .leave_one_cycle_out
                .extend(leave_one_cycle_out(&params.model, takes, pair)?);
        }
        if let Some(neutral) = &params.neutral {
            step(&format!("translation {neutral} → {a}, {b}"), &mut done);
            let (pooled, tuned, ablations) =
                translate_pair(params, takes, neutral, pair, params.ablations)?;
            report.translation.extend(pooled);
            report.translation_tuned.extend(tuned);
            report.translation_ablations.extend(ablations);
        }
        for (ablation, setting, default, model) in &ablations {
            step(&format!("ablation {ablation}={setting} {a}:{b}"), &mut done);
            let which = Classifiers {
                // 1-NN does not depend on the RBF spread.
                nearest_neighbour: *ablation != "spread",
                spread_grid: if *setting == GRID {
                    SPREAD_GRID.to_vec()
                } else {
                    Vec::new()
                },
                ..Classifiers::default()
            };
            let rows = classify_pair(&model(&params.model), takes, pair, params.seed, which)?;
            report
                .ablations
                .extend(rows.into_iter().map(|result| AblationRow {
                    ablation: (*ablation).to_owned(),
                    setting: (*setting).to_owned(),
                    default: *default,
                    result,
                }));
        }
    }
    if let Some(neutral) = &params.neutral {
        progress(("style features", steps, steps));
        let mut styles: Vec<String> = params.pairs.iter().flatten().cloned().collect();
        styles.sort();
        styles.dedup();
        let chosen: Vec<LabelledClip> = takes
            .iter()
            .filter(|t| &t.style == neutral || styles.contains(&t.style))
            .cloned()
            .collect();
        let set = encode_set(&params.model, &chosen)?;
        report.style_features = Some(sf_rmse_table(&params.model, &set, neutral, &styles, 8)?);
    }
    progress(("done", steps, steps));
    report.runtime_s = start.elapsed().as_secs_f64();
    Ok(report)
}

type Variant = (
    &'static str,
    &'static str,
    bool,
    fn(&StyleModelParams) -> StyleModelParams,
);

/// The ablations: each a (what, setting, is-default, change to the parameters).
fn ablation_settings() -> Vec<Variant> {
    vec![
        ("warp", "cow", true, |p| p.clone().warp(WarpMethod::Cow)),
        ("warp", "linear", false, |p| {
            p.clone().warp(WarpMethod::Linear)
        }),
        ("warp", "dtw", false, |p| p.clone().warp(WarpMethod::Dtw)),
        ("representation", "rotation-vector", false, |p| {
            let pose = p
                .pose_params()
                .clone()
                .representation(Representation::RotationVector);
            p.clone().pose(pose)
        }),
        ("joints", "all", false, |p| {
            let pose = p.pose_params().clone().drop(Vec::<String>::new());
            p.clone().pose(pose)
        }),
        ("spread", "0.5", false, |p| p.clone().spread_factor(0.5)),
        ("spread", "2", false, |p| p.clone().spread_factor(2.0)),
        ("spread", GRID, false, |p| p.clone()),
    ]
}

/// The spread factors the grids choose from inside each training fold: the classification ablation's, and with
/// [`GOAL_GRID`] the translation networks'.
pub const SPREAD_GRID: [f64; 3] = [1.0, 0.5, 2.0];
const GRID: &str = "chosen in training folds from 1, 0.5, 2";

/// What [`translate_pair`] gives: the default model's figures, the figures with the translation networks'
/// spread and goal chosen inside the training folds, and the translation ablations.
type PairTranslations = (
    Vec<TranslationEvaluation>,
    Vec<TunedTranslation>,
    Vec<TranslationAblation>,
);

/// Neutral → a and neutral → b, each pooled over take-grouped folds (one model per fold serves both), and, when
/// `extra`, again with the translation networks' spread and goal chosen inside each training fold and with the
/// nearest-neighbour pairing.
fn translate_pair(
    params: &EvaluationParams,
    takes: &[LabelledClip],
    neutral: &str,
    [a, b]: [&str; 2],
    extra: bool,
) -> Result<PairTranslations> {
    let styles = [neutral, a, b];
    let chosen: Vec<LabelledClip> = takes
        .iter()
        .filter(|t| styles.contains(&t.style.as_str()))
        .cloned()
        .collect();
    let labels: Vec<usize> = chosen
        .iter()
        .map(|t| styles.iter().position(|s| *s == t.style).unwrap_or(0))
        .collect();
    let fewest = (0..3)
        .map(|c| labels.iter().filter(|&&l| l == c).count())
        .min()
        .unwrap_or(0);
    if fewest < 2 {
        return Err(invalid(
            "neutral",
            format!(
                "translating {neutral} → {a}, {b} needs at least 2 takes of each, fewest is {fewest}"
            ),
        ));
    }
    let test_sets = merged_folds(&labels, params.seed, params.translation_folds)?;
    let model_params = params.model.clone().neutral(Some(neutral.to_owned()));
    let nearest_params = model_params.clone().pairing(Pairing::Nearest);
    let targets = [(a, b), (b, a)];
    let mut per_target: [Vec<TranslationEvaluation>; 2] = [Vec::new(), Vec::new()];
    let mut tuned_per_target: [Vec<TranslationEvaluation>; 2] = [Vec::new(), Vec::new()];
    let mut nearest_per_target: [Vec<TranslationEvaluation>; 2] = [Vec::new(), Vec::new()];
    let mut chosen_per_target: [Vec<Setting>; 2] = [Vec::new(), Vec::new()];
    for test_idx in &test_sets {
        let (test, train) = split(&chosen, test_idx);
        let model = StyleModel::fit(&model_params, &train)?;
        both_targets(&model, &train, &test, targets, &mut per_target)?;
        if !extra {
            continue;
        }
        let settings = choose_translation(&model_params, &train, styles, targets)?;
        let default = (
            model_params.translation_spread(),
            model_params.translation_goal(),
        );
        // One model per distinct setting; the default's is the fold's model already.
        let mut refits: Vec<(Setting, StyleModel)> = Vec::new();
        for (k, &(target, opposite)) in targets.iter().enumerate() {
            let setting = settings[k];
            if setting != default && refits.iter().all(|(s, _)| *s != setting) {
                refits.push((
                    setting,
                    StyleModel::fit(&with_setting(&model_params, setting), &train)?,
                ));
            }
            let tuned = refits
                .iter()
                .find(|(s, _)| *s == setting)
                .map_or(&model, |(_, m)| m);
            tuned_per_target[k].push(evaluate_translation(
                tuned, tuned, &train, &test, target, opposite,
            )?);
            chosen_per_target[k].push(setting);
        }
        let nearest = StyleModel::fit(&nearest_params, &train)?;
        both_targets(&nearest, &train, &test, targets, &mut nearest_per_target)?;
    }
    let pooled = per_target.iter().filter_map(|e| pool(e)).collect();
    let tuned = tuned_per_target
        .iter()
        .zip(chosen_per_target)
        .filter_map(|(e, chosen)| {
            pool(e).map(|evaluation| TunedTranslation {
                evaluation,
                spreads: chosen.iter().map(|c| c.0).collect(),
                goals: chosen.iter().map(|c| c.1).collect(),
            })
        })
        .collect();
    let ablations = nearest_per_target
        .iter()
        .filter_map(|e| pool(e))
        .map(|evaluation| TranslationAblation {
            ablation: "pairing".into(),
            setting: "nearest".into(),
            evaluation,
        })
        .collect();
    Ok((pooled, tuned, ablations))
}

/// Evaluates `model`'s translations into both targets (each with the other as the opposite style) on one
/// fold, appending to each target's list.
fn both_targets(
    model: &StyleModel,
    train: &[LabelledClip],
    test: &[LabelledClip],
    targets: [(&str, &str); 2],
    out: &mut [Vec<TranslationEvaluation>; 2],
) -> Result<()> {
    for (k, (target, opposite)) in targets.into_iter().enumerate() {
        out[k].push(evaluate_translation(
            model, model, train, test, target, opposite,
        )?);
    }
    Ok(())
}

/// The translation networks' (spread factor, goal fraction).
type Setting = (f64, f64);

fn with_setting(params: &StyleModelParams, (spread, goal): Setting) -> StyleModelParams {
    params
        .clone()
        .translate_spread_factor(spread)
        .translate_goal_fraction(goal)
}

/// For each of the two targets, the translation networks' spread and goal from [`SPREAD_GRID`] × [`GOAL_GRID`]
/// that do best on inner take-grouped folds of `train` (never the outer fold's test takes): among the settings
/// whose outputs keep a variety in [`VARIETY_RANGE`], the most often recognised, then the smallest distance
/// ratio; the grid's first setting when no inner fold can be made or none keeps its variety in range. One model
/// per setting and inner fold serves both targets; the classifiers, hence the judges, are the same for every
/// setting.
fn choose_translation(
    params: &StyleModelParams,
    train: &[LabelledClip],
    styles: [&str; 3],
    targets: [(&str, &str); 2],
) -> Result<[Setting; 2]> {
    let labels: Vec<usize> = train
        .iter()
        .map(|t| styles.iter().position(|s| *s == t.style).unwrap_or(0))
        .collect();
    let enough = (0..3).all(|c| labels.iter().filter(|&&l| l == c).count() >= 2);
    let first = (SPREAD_GRID[0], GOAL_GRID[0]);
    if !enough {
        return Ok([first; 2]);
    }
    let tests = merged_folds(&labels, 0, 2)?;
    let grid = SPREAD_GRID
        .iter()
        .flat_map(|&s| GOAL_GRID.iter().map(move |&g| (s, g)));
    let mut best: [Option<(Setting, f64, f64)>; 2] = [None, None];
    for setting in grid {
        let candidate = with_setting(params, setting);
        let mut folds: [Vec<TranslationEvaluation>; 2] = [Vec::new(), Vec::new()];
        for test_idx in &tests {
            let (test, inner) = split(train, test_idx);
            let model = StyleModel::fit(&candidate, &inner)?;
            both_targets(&model, &inner, &test, targets, &mut folds)?;
        }
        for (k, folds) in folds.iter().enumerate() {
            let Some(e) = pool(folds) else { continue };
            let f = &e.translation;
            if !(VARIETY_RANGE.0..=VARIETY_RANGE.1).contains(&f.variety) {
                continue;
            }
            let better = best[k].is_none_or(|(_, rec, dist)| {
                f.recognized_as_target > rec
                    || (f.recognized_as_target == rec && f.distance_ratio < dist)
            });
            if better {
                best[k] = Some((setting, f.recognized_as_target, f.distance_ratio));
            }
        }
    }
    Ok(best.map(|b| b.map_or(first, |(setting, _, _)| setting)))
}

/// The translation goals (fractions of the targets' variance) chosen from inside the training folds.
pub const GOAL_GRID: [f64; 3] = [0.01, 0.1, 0.3];

/// The variety a translation setting must keep to be chosen: METHOD §7 (c)'s sane range for translations.
/// Below it the outputs collapse towards a template; above it the translator adds much variation of its own to
/// its inputs' (the nearest-neighbour pairing gave 2.5 for youthful on Bandai dataset-2).
pub const VARIETY_RANGE: (f64, f64) = (0.3, 1.5);

/// One translation ablation: the translations with one training setting changed, pooled like
/// [`Report::translation`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TranslationAblation {
    /// What was varied (`pairing`).
    pub ablation: String,
    /// The setting (`nearest`: METHOD §6's nearest-neighbour pairs in place of the default balanced ones).
    pub setting: String,
    /// The figures.
    pub evaluation: TranslationEvaluation,
}

/// A translation evaluated with the translation networks' spread and goal chosen inside each training fold.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TunedTranslation {
    /// The figures, pooled over the outer folds.
    pub evaluation: TranslationEvaluation,
    /// The spread factor chosen in each outer fold.
    pub spreads: Vec<f64>,
    /// The goal fraction chosen in each outer fold.
    pub goals: Vec<f64>,
}

/// (the takes at `test`, the others).
fn split(takes: &[LabelledClip], test: &[usize]) -> (Vec<LabelledClip>, Vec<LabelledClip>) {
    let (a, b): (Vec<_>, Vec<_>) = takes
        .iter()
        .enumerate()
        .partition(|(i, _)| test.contains(i));
    let owned = |v: Vec<(usize, &LabelledClip)>| v.into_iter().map(|(_, t)| t.clone()).collect();
    (owned(a), owned(b))
}

fn invalid(name: &'static str, reason: String) -> PipelineError {
    PipelineError::InvalidParameter { name, reason }
}
