//! The whole evaluation of METHOD §7 in one call: classification tables, translation figures, ablations.

use std::collections::BTreeMap;
use std::time::Instant;

use rayon::prelude::*;

use motionstyle_decomp::RmseTable;
use motionstyle_eval::Baseline;
use motionstyle_mocap::pose::Representation;
use serde::{Deserialize, Serialize};

use super::classification::{
    ClassificationRow, Classifiers, LEARNING_DRAWS, MulticlassRow, PairRows, classify_multiclass,
    classify_pair, classify_pair_spreads, leave_one_cycle_out, subsample,
};
use super::translation::{TranslationEvaluation, TranslationJudging, evaluate_translation, pool};
use crate::reports::{encode_set, sf_rmse_table};
use motionstyle_pipeline::parts::merged_folds;
use motionstyle_pipeline::translators::TranslationSetting;
use motionstyle_pipeline::{
    LabelledClip, Pairing, PipelineError, StyleModel, StyleModelParams, WarpMethod,
};

use crate::error::{ExperimentsError, Result};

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
    train_takes: Vec<usize>,
    classes: Vec<String>,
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
            train_takes: Vec::new(),
            classes: Vec::new(),
        }
    }

    /// A learning curve: for each k, every outer fold's training takes subsampled to k per style
    /// ([`LEARNING_DRAWS`] seeded draws per fold), classification and translation measured as with all takes.
    /// The translation judge is trained on all of the fold's training takes whatever k. Default none.
    pub fn train_takes(mut self, ks: Vec<usize>) -> Self {
        self.train_takes = ks;
        self
    }

    /// Styles to classify all at once (N-way, take-grouped folds). Default none.
    pub fn classes(mut self, classes: Vec<String>) -> Self {
        self.classes = classes;
        self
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

    /// Checks each k of [`train_takes`](Self::train_takes) against `takes_per_style` (the takes of each style,
    /// as a data set's labels count them): every fold holds at least one take of each style out, so a style of n
    /// takes trains on at most n − 1, and a larger k would only repeat the all-takes figures under another
    /// label (at the cost of a full set of trainings per k). The styles checked are those of the pairs and the
    /// neutral style; one absent from `takes_per_style` is left to [`evaluate`]'s own checks. [`evaluate`] runs
    /// this check; a caller may run it before reading any motion.
    ///
    /// # Errors
    /// [`ExperimentsError::TooManyTrainTakes`] for the first k too large, naming the style with the fewest takes.
    pub fn check_train_takes(&self, takes_per_style: &BTreeMap<String, usize>) -> Result<()> {
        let fewest = self
            .pairs
            .iter()
            .flatten()
            .chain(&self.neutral)
            .filter_map(|s| takes_per_style.get(s).map(|&n| (n, s)))
            .min();
        if let (Some(&k), Some((takes, style))) = (self.train_takes.iter().max(), fewest)
            && k >= takes
        {
            return Err(ExperimentsError::TooManyTrainTakes {
                k,
                style: style.clone(),
                takes,
            });
        }
        Ok(())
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
    /// The residual networks' settings chosen inside each outer fold's training takes, per target style.
    pub translation_settings: Vec<ChosenSettings>,
    /// The translations with the training takes subsampled to k per style (see
    /// [`EvaluationParams::train_takes`]), pooled over folds and draws.
    pub learning_curve: Vec<LearningCurveRow>,
    /// Classification accuracy with the training takes subsampled to k per style.
    pub learning_curve_classification: Vec<LearningCurveClassification>,
    /// N-way classification of [`EvaluationParams::classes`].
    pub multiclass: Vec<MulticlassRow>,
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
    let mut takes_per_style = BTreeMap::new();
    for t in takes {
        *takes_per_style.entry(t.style.clone()).or_insert(0) += 1;
    }
    params.check_train_takes(&takes_per_style)?;
    let ablations = if params.ablations {
        ablation_settings()
    } else {
        Vec::new()
    };
    let changes: Vec<Change> = ablations
        .iter()
        .map(|(_, _, _, change)| change(&params.model))
        .collect();
    // The ablations that change only the classification spread, or choose it in each training fold, get
    // their rows from the main classification's folds.
    let spreads: Vec<f64> = changes
        .iter()
        .filter_map(|c| match c {
            Change::Spread(f) => Some(*f),
            _ => None,
        })
        .collect();
    let chosen_grid: &[f64] = if changes.iter().any(|c| matches!(c, Change::ChosenSpread)) {
        &SPREAD_GRID
    } else {
        &[]
    };
    if params.train_takes.contains(&0) {
        return Err(invalid(
            "train_takes",
            "a learning curve needs at least 1 take per style".into(),
        ));
    }
    let steps = params.pairs.len()
        * (1 + usize::from(params.leave_one_cycle_out)
            + usize::from(params.neutral.is_some())
            + params.train_takes.len()
            + ablations.len())
        + usize::from(!params.classes.is_empty());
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
        translation_settings: Vec::new(),
        learning_curve: Vec::new(),
        learning_curve_classification: Vec::new(),
        multiclass: Vec::new(),
        translation_ablations: Vec::new(),
        ablations: Vec::new(),
        style_features: None,
        takes: takes_per_style,
        runtime_s: 0.0,
    };
    for [a, b] in &params.pairs {
        let pair = [a.as_str(), b.as_str()];
        step(&format!("classification {a}:{b}"), &mut done);
        let PairRows {
            main,
            by_spread,
            chosen,
        } = classify_pair_spreads(
            &params.model,
            takes,
            pair,
            params.seed,
            all.clone(),
            &spreads,
            chosen_grid,
        )?;
        let mut chosen = Some(chosen);
        let mut by_spread = by_spread.into_iter();
        report.classification.extend(main.iter().cloned());
        if params.leave_one_cycle_out {
            step(&format!("leave-one-cycle-out {a}:{b}"), &mut done);
            report
                .leave_one_cycle_out
                .extend(leave_one_cycle_out(&params.model, takes, pair)?);
        }
        for &k in &params.train_takes {
            step(&format!("learning curve {a}:{b}, {k} takes"), &mut done);
            let rows = classify_pair(
                &params.model,
                takes,
                pair,
                params.seed,
                Classifiers {
                    baselines: true,
                    train_takes: Some(k),
                    ..Classifiers::default()
                },
            )?;
            report
                .learning_curve_classification
                .extend(rows.into_iter().map(|r| LearningCurveClassification {
                    train_takes: k,
                    pair: r.pair,
                    classifier: r.classifier,
                    features: r.features,
                    average: r.average,
                }));
        }
        if let Some(neutral) = &params.neutral {
            step(&format!("translation {neutral} → {a}, {b}"), &mut done);
            let t = translate_pair(params, takes, neutral, pair, params.ablations)?;
            report.translation.extend(t.pooled);
            report.translation_settings.extend(t.settings);
            report.learning_curve.extend(t.curve);
            report.translation_ablations.extend(t.ablations);
        }
        for ((ablation, setting, default, _), change) in ablations.iter().zip(&changes) {
            step(&format!("ablation {ablation}={setting} {a}:{b}"), &mut done);
            let which = Classifiers {
                // 1-NN does not depend on the RBF spread.
                nearest_neighbour: *ablation != "spread",
                ..Classifiers::default()
            };
            let rows = match change {
                Change::Params(changed) => classify_pair(changed, takes, pair, params.seed, which)?,
                // Computed with the main classification, in the ablations' order.
                Change::Spread(_) => by_spread.next().unwrap_or_default(),
                Change::ChosenSpread => chosen.take().unwrap_or_default(),
                // The main classification's parameters, folds and seed: its rows of these classifiers are
                // what the ablation would compute.
                Change::None => main
                    .iter()
                    .filter(|r| {
                        (r.classifier == "rbfnn" && r.features == "pca")
                            || (which.nearest_neighbour
                                && r.classifier == Baseline::KnnEuclidean.name())
                    })
                    .cloned()
                    .collect(),
            };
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
    if !params.classes.is_empty() {
        step(
            &format!("{}-way classification", params.classes.len()),
            &mut done,
        );
        let classes: Vec<&str> = params.classes.iter().map(String::as_str).collect();
        report.multiclass =
            classify_multiclass(&params.model, takes, &classes, params.seed, all.clone())?;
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
    fn(&StyleModelParams) -> Change,
);

/// What an ablation changes in the parameters.
enum Change {
    /// Nothing: the setting is already the parameters', and the main classification's rows serve.
    None,
    /// Only the classification spread factor: computed with the main classification, on its folds.
    Spread(f64),
    /// The main parameters, with the classification spread chosen in each training fold from
    /// [`SPREAD_GRID`]: computed with the main classification, on its folds.
    ChosenSpread,
    /// These parameters instead.
    Params(Box<StyleModelParams>),
}

/// The ablations: each a (what, setting, is-default, change to the parameters).
fn ablation_settings() -> Vec<Variant> {
    vec![
        ("warp", "cow", true, |p| {
            if p.warp_mode() == WarpMethod::Cow {
                Change::None
            } else {
                Change::Params(Box::new(p.clone().warp(WarpMethod::Cow)))
            }
        }),
        ("warp", "linear", false, |p| {
            Change::Params(Box::new(p.clone().warp(WarpMethod::Linear)))
        }),
        ("warp", "dtw", false, |p| {
            Change::Params(Box::new(p.clone().warp(WarpMethod::Dtw)))
        }),
        ("representation", "rotation-vector", false, |p| {
            let pose = p
                .pose_params()
                .clone()
                .representation(Representation::RotationVector);
            Change::Params(Box::new(p.clone().pose(pose)))
        }),
        ("joints", "all", false, |p| {
            let pose = p.pose_params().clone().drop(Vec::<String>::new());
            Change::Params(Box::new(p.clone().pose(pose)))
        }),
        ("spread", "0.5", false, |_| Change::Spread(0.5)),
        ("spread", "2", false, |_| Change::Spread(2.0)),
        // The parameters are the main ones, but the classifiers are not: the spread is chosen per fold.
        ("spread", GRID, false, |_| Change::ChosenSpread),
    ]
}

/// The spread factors the classification ablation chooses from inside each training fold.
pub const SPREAD_GRID: [f64; 3] = [1.0, 0.5, 2.0];
const GRID: &str = "chosen in training folds from 1, 0.5, 2";

/// What [`translate_pair`] gives.
struct PairTranslations {
    /// The default model's figures, per target.
    pooled: Vec<TranslationEvaluation>,
    /// The settings each outer fold's model chose.
    settings: Vec<ChosenSettings>,
    /// The learning curve's figures.
    curve: Vec<LearningCurveRow>,
    /// The translation ablations.
    ablations: Vec<TranslationAblation>,
}

/// One translation fold's figures, per target: the fold model's, the learning curve's (per number of takes) and
/// the translation ablations' (per variant); and each target's chosen setting.
#[derive(Default)]
struct FoldFigures {
    per_target: [Vec<TranslationEvaluation>; 2],
    settings: Vec<(String, Option<TranslationSetting>)>,
    curve: Vec<[Vec<TranslationEvaluation>; 2]>,
    per_variant: Vec<[Vec<TranslationEvaluation>; 2]>,
}

impl FoldFigures {
    /// No figures yet, for a learning curve of `curve` points and `variants` ablations.
    fn empty(curve: usize, variants: usize) -> Self {
        Self {
            curve: (0..curve).map(|_| Default::default()).collect(),
            per_variant: (0..variants).map(|_| Default::default()).collect(),
            ..Self::default()
        }
    }

    /// `other`'s figures appended to these (a later fold's).
    fn absorb(&mut self, other: Self) {
        let lists = self
            .curve
            .iter_mut()
            .chain(&mut self.per_variant)
            .chain(std::iter::once(&mut self.per_target));
        let more = other
            .curve
            .into_iter()
            .chain(other.per_variant)
            .chain(std::iter::once(other.per_target));
        for (all, one) in lists.zip(more) {
            for (a, o) in all.iter_mut().zip(one) {
                a.extend(o);
            }
        }
        self.settings.extend(other.settings);
    }
}

/// Neutral → a and neutral → b, each pooled over take-grouped folds (one model per fold serves both), the
/// learning curve when asked for, and, when `extra`, the translation ablations (the nearest-neighbour pairing;
/// the paper's networks, which learn the stylistic trajectory itself).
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
    let variants: Vec<(&str, &str, StyleModelParams)> = if extra {
        vec![
            (
                "pairing",
                "nearest",
                model_params.clone().pairing(Pairing::Nearest),
            ),
            ("form", "direct", model_params.clone().residual(false)),
        ]
    } else {
        Vec::new()
    };
    let valid_params = model_params.clone().check()?;
    let fold_variants: Vec<StyleModelParams> = std::iter::once(model_params.clone())
        .chain(variants.iter().map(|(_, _, p)| p.clone()))
        .collect();
    let targets = [(a, b), (b, a)];
    // The folds run in parallel, each into its own figures; they are merged in fold order.
    let one_fold = |fold: usize, test_idx: &Vec<usize>| -> Result<FoldFigures> {
        let mut figures = FoldFigures::empty(params.train_takes.len(), variants.len());
        let (test, train) = split(&chosen, test_idx);
        // The ablations' models differ from the fold's model only in their translators: one preparation
        // serves them all.
        let mut models = valid_params
            .fit_translator_variants(&train, &fold_variants)?
            .into_iter();
        let model = models
            .next()
            .ok_or_else(|| invalid("variants", "no model".into()))?;
        // The fold's model is the judge of every model of the fold: what does not depend on the translating
        // model is measured once per target.
        let judging: Vec<TranslationJudging<'_>> = targets
            .iter()
            .map(|&(target, opposite)| {
                TranslationJudging::new(&model, &model, &train, &test, target, opposite)
            })
            .collect::<std::result::Result<_, _>>()?;
        for (j, out) in judging.iter().zip(figures.per_target.iter_mut()) {
            out.push(j.evaluate(&model)?);
        }
        for (style, setting, _) in model.translation_settings() {
            figures.settings.push((style.to_owned(), setting));
        }
        let train_labels: Vec<usize> = train
            .iter()
            .map(|t| styles.iter().position(|s| *s == t.style).unwrap_or(0))
            .collect();
        let all_train: Vec<usize> = (0..train.len()).collect();
        for (ki, &k) in params.train_takes.iter().enumerate() {
            for draw in 0..LEARNING_DRAWS {
                let keep = subsample(&all_train, &train_labels, k, params.seed, fold, draw);
                let sub: Vec<LabelledClip> = keep.iter().map(|&i| train[i].clone()).collect();
                let small = model_params.fit(&sub)?;
                for (j, out) in judging.iter().zip(figures.curve[ki].iter_mut()) {
                    out.push(j.evaluate(&small)?);
                }
            }
        }
        for (m, out) in models.zip(figures.per_variant.iter_mut()) {
            both_targets(&m, &m, &train, &test, targets, out)?;
        }
        Ok(figures)
    };
    let folds: Vec<Result<FoldFigures>> = test_sets
        .par_iter()
        .enumerate()
        .map(|(fold, test_idx)| one_fold(fold, test_idx))
        .collect();
    let mut all = FoldFigures::empty(params.train_takes.len(), variants.len());
    for (fold, figures) in folds.into_iter().enumerate() {
        // The first failing fold in order, whichever thread met it first.
        all.absorb(figures.map_err(|e| e.in_fold(fold))?);
    }
    let FoldFigures {
        per_target,
        settings: chosen_settings,
        curve,
        per_variant,
    } = all;
    let mut settings: Vec<ChosenSettings> = [a, b]
        .iter()
        .map(|s| ChosenSettings {
            style: (*s).to_owned(),
            folds: Vec::new(),
        })
        .collect();
    for (style, setting) in chosen_settings {
        if let Some(c) = settings.iter_mut().find(|c| c.style == style) {
            c.folds.push(setting);
        }
    }
    let pooled = per_target.iter().filter_map(|e| pool(e)).collect();
    let curve = params
        .train_takes
        .iter()
        .zip(&curve)
        .flat_map(|(&k, per)| {
            per.iter().filter_map(move |e| {
                pool(e).map(|evaluation| LearningCurveRow {
                    train_takes: k,
                    evaluation,
                })
            })
        })
        .collect();
    let ablations = variants
        .iter()
        .zip(&per_variant)
        .flat_map(|((ablation, setting, _), per)| {
            per.iter().filter_map(move |e| {
                pool(e).map(|evaluation| TranslationAblation {
                    ablation: (*ablation).to_owned(),
                    setting: (*setting).to_owned(),
                    evaluation,
                })
            })
        })
        .collect();
    Ok(PairTranslations {
        pooled,
        settings,
        curve,
        ablations,
    })
}

/// Evaluates `model`'s translations into both targets (each with the other as the opposite style) on one
/// fold, judged by `judge`, appending to each target's list.
fn both_targets(
    model: &StyleModel,
    judge: &StyleModel,
    train: &[LabelledClip],
    test: &[LabelledClip],
    targets: [(&str, &str); 2],
    out: &mut [Vec<TranslationEvaluation>; 2],
) -> Result<()> {
    for (k, (target, opposite)) in targets.into_iter().enumerate() {
        out[k].push(evaluate_translation(
            model, judge, train, test, target, opposite,
        )?);
    }
    Ok(())
}

/// The variety METHOD §7 (c) calls sane for translations. Below it the outputs collapse towards a template;
/// above it the translator adds much variation of its own to its inputs' (the nearest-neighbour pairing gave
/// 2.5 for youthful on Bandai dataset-2).
pub const VARIETY_RANGE: (f64, f64) = (0.3, 1.5);

/// The residual networks' setting each outer fold's model chose for one target style (`None`: the linear part
/// alone).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChosenSettings {
    /// The target style.
    pub style: String,
    /// Per outer fold.
    pub folds: Vec<Option<TranslationSetting>>,
}

/// One point of the translation learning curve: a `translation` entry with the training takes per style.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LearningCurveRow {
    /// Training takes per style (k).
    pub train_takes: usize,
    /// The figures, pooled over the outer folds and draws (flattened into this object in JSON).
    #[serde(flatten)]
    pub evaluation: TranslationEvaluation,
}

/// One point of the classification learning curve.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LearningCurveClassification {
    /// Training takes per style (k).
    pub train_takes: usize,
    /// The pair, `a:b`.
    pub pair: String,
    /// `rbfnn`, or a baseline's name.
    pub classifier: String,
    /// `raw` or `pca`.
    pub features: String,
    /// Mean of the per-style accuracies, over folds and draws.
    pub average: f64,
}

/// One translation ablation: the translations with one training setting changed, pooled like
/// [`Report::translation`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TranslationAblation {
    /// What was varied (`pairing`, `form`).
    pub ablation: String,
    /// The setting (`nearest`: METHOD §6's nearest-neighbour pairs in place of the default balanced ones;
    /// `direct`: the paper's networks, which learn the stylistic trajectory itself, with a free bias).
    pub setting: String,
    /// The figures.
    pub evaluation: TranslationEvaluation,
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

fn invalid(name: &'static str, reason: String) -> ExperimentsError {
    PipelineError::InvalidParameter { name, reason }.into()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Issue 16 item 3, translation folds: a neutral take that has lost a joint fails the first translation fold
    /// (they run in order), named with its cause.
    #[test]
    fn a_failure_in_a_translation_fold_names_the_fold() {
        let mut takes: Vec<LabelledClip> = motionstyle_synth::SynthParams::new()
            .styles(&["neutral", "happy", "sad"])
            .actors(2)
            .takes_per_style(1)
            .seed(5)
            .generate()
            .unwrap()
            .into_iter()
            .map(LabelledClip::from)
            .collect();
        let bad = takes.iter().position(|t| t.style == "neutral").unwrap();
        let leaf = takes[bad]
            .clip
            .skeleton()
            .joints()
            .last()
            .unwrap()
            .name
            .clone();
        takes[bad].clip =
            motionstyle_mocap::edit::drop_joints(&takes[bad].clip, &[leaf.as_str()]).unwrap();
        let params = EvaluationParams::new(
            vec![["happy".to_owned(), "sad".to_owned()]],
            Some("neutral".to_owned()),
        );
        let Err(e) = translate_pair(&params, &takes, "neutral", ["happy", "sad"], false) else {
            panic!("a neutral take with another skeleton was translated");
        };
        assert!(e.to_string().starts_with("fold 0"), "{e}");
        match e {
            ExperimentsError::InFold { fold, source } => {
                assert_eq!(fold, 0);
                // The take is encoded against the fold's training skeleton.
                match *source {
                    ExperimentsError::Pipeline(PipelineError::InTake { take, source }) => {
                        assert_eq!(take, takes[bad].name);
                        assert!(
                            matches!(
                                *source,
                                PipelineError::Mocap(
                                    motionstyle_mocap::MocapError::SkeletonMismatch { .. }
                                )
                            ),
                            "{source:?}"
                        );
                    }
                    other => panic!("{other:?}"),
                }
            }
            other => panic!("{other:?}"),
        }
    }
}
