//! The evaluation on small synthetic sets: what the fewest takes allow, and what is refused.

use motionstyle_experiments::ExperimentsError;
use motionstyle_experiments::evaluation::{
    Classifiers, EvaluationParams, classify_pair, classify_pair_spreads, evaluate,
};
use motionstyle_pipeline::translators::{LAMBDA_CHOICES, NEURON_CHOICES, SPREAD_CHOICES};
use motionstyle_pipeline::{LabelledClip, PipelineError, StyleModelParams};

use crate::synthetic;

/// Two takes per style (actors 1 and 2 of the held-out takes).
fn two_takes_per_style() -> Vec<LabelledClip> {
    let (_, test) = synthetic(&["neutral", "happy", "sad"], 5);
    test.into_iter()
        .filter(|t| t.actor.as_deref() != Some("actor3"))
        .collect()
}

#[test]
fn two_takes_per_style_are_enough_even_with_the_spread_grid() {
    let takes = two_takes_per_style();
    let which = Classifiers {
        spread_grid: vec![1.0, 0.5],
        ..Classifiers::default()
    };
    let rows = classify_pair(&StyleModelParams::new(), &takes, ["happy", "sad"], 1, which)
        .expect("two folds, no inner folds to choose on");
    assert_eq!(rows.len(), 1);
    assert_eq!(rows[0].folds, 2);
    // Measured: every one of the 16 held-out cycles right (happy and sad walkers differ clearly). Issue 16: the
    // accuracy was only asserted to lie in [0, 1], which no result can fail.
    assert_eq!(rows[0].cycles, 16, "{:?}", rows[0]);
    assert_eq!(rows[0].average, 1.0, "{:?}", rows[0]);
}

/// Faint synthetic styles, so that ensembles of different spreads err differently.
fn faint_takes() -> Vec<LabelledClip> {
    motionstyle_synth::SynthParams::new()
        .actors(3)
        .takes_per_style(3)
        .styles(&["happy", "sad"])
        .intensity(0.03)
        .take_variation(1.0)
        .seed(4)
        .generate()
        .expect("synthetic walkers")
        .into_iter()
        .map(LabelledClip::from)
        .collect()
}

/// The row of the ensemble whose spread each fold chooses, computed beside the main classification, is the
/// row of a separate cross-validation with that grid, whether the chosen factors are among those the folds
/// train anyway (the parameters' 1 and the extra 0.5 and 2) or not (0.02 and 3, trained on their own).
#[test]
fn the_spread_chosen_in_folds_gives_the_row_of_a_separate_grid_cross_validation() {
    let takes = faint_takes();
    let params = StyleModelParams::new();
    let pair = ["happy", "sad"];
    let plain = Classifiers {
        nearest_neighbour: true,
        ..Classifiers::default()
    };
    let alone_main =
        classify_pair_spreads(&params, &takes, pair, 3, plain.clone(), &[0.5, 2.0], &[])
            .expect("rows")
            .main;
    let mut averages = Vec::new();
    for grid in [vec![1.0, 0.5, 2.0], vec![0.02, 3.0]] {
        let rows =
            classify_pair_spreads(&params, &takes, pair, 3, plain.clone(), &[0.5, 2.0], &grid)
                .expect("rows");
        let chosen = rows.chosen;
        assert_eq!(rows.main, alone_main, "{grid:?}");
        assert_eq!(chosen.len(), 1, "{grid:?}");
        let separate = classify_pair(
            &params,
            &takes,
            pair,
            3,
            Classifiers {
                spread_grid: grid.clone(),
                ..Classifiers::default()
            },
        )
        .expect("rows");
        assert_eq!(chosen, separate, "{grid:?}");
        averages.push(chosen[0].average);
    }
    // The two grids choose differently somewhere: a row copied from the wrong model would show.
    assert_ne!(averages[0], averages[1]);
}

/// The ensembles of extra spread factors, trained beside the fold's own model, get the rows a separate
/// cross-validation with that factor gets, also with subsampled training takes; the main rows are
/// `classify_pair`'s.
#[test]
fn extra_spread_factors_give_the_rows_of_separate_cross_validations() {
    let takes = faint_takes();
    let params = StyleModelParams::new();
    for which in [
        Classifiers {
            nearest_neighbour: true,
            ..Classifiers::default()
        },
        Classifiers {
            train_takes: Some(2),
            ..Classifiers::default()
        },
    ] {
        let spreads = [0.5, 2.0, 0.02];
        let rows = classify_pair_spreads(
            &params,
            &takes,
            ["happy", "sad"],
            3,
            which.clone(),
            &spreads,
            &[],
        )
        .expect("classification");
        assert!(rows.chosen.is_empty());
        let (main, extra) = (rows.main, rows.by_spread);
        let alone = classify_pair(&params, &takes, ["happy", "sad"], 3, which.clone());
        assert_eq!(main, alone.expect("classification"), "{which:?}");
        assert_eq!(extra.len(), spreads.len());
        for (rows, &f) in extra.iter().zip(&spreads) {
            let only_rbf = Classifiers {
                nearest_neighbour: false,
                ..which.clone()
            };
            let alone = classify_pair(
                &params.clone().spread_factor(f),
                &takes,
                ["happy", "sad"],
                3,
                only_rbf,
            )
            .expect("classification");
            assert_eq!(rows, &alone, "{which:?}, spread {f}");
        }
        // Rows that differ from spread to spread: a mix-up would show.
        let averages: Vec<f64> = extra.iter().map(|r| r[0].average).collect();
        assert!(averages.windows(2).all(|w| w[0] != w[1]), "{averages:?}");
    }
    let e = classify_pair_spreads(
        &params,
        &takes,
        ["happy", "sad"],
        3,
        Classifiers::default(),
        &[0.0],
        &[],
    )
    .expect_err("a zero spread factor");
    assert!(
        matches!(
            e,
            ExperimentsError::Pipeline(PipelineError::InvalidParameter {
                name: "spread_factor",
                ..
            })
        ),
        "{e:?}"
    );
}

#[test]
fn what_cannot_be_evaluated_is_refused_with_a_reason() {
    let takes = two_takes_per_style();
    let one_each: Vec<LabelledClip> = takes
        .iter()
        .filter(|t| t.actor.as_deref() == Some("actor1"))
        .cloned()
        .collect();
    let e = classify_pair(
        &StyleModelParams::new(),
        &one_each,
        ["happy", "sad"],
        1,
        Classifiers::default(),
    )
    .expect_err("one take per style leaves nothing to train on");
    assert!(
        matches!(
            e,
            ExperimentsError::Pipeline(PipelineError::InvalidParameter { name: "pairs", .. })
        ),
        "{e}"
    );
    for pairs in [vec![], vec![["happy".to_owned(), "happy".to_owned()]]] {
        let params = EvaluationParams::new(pairs, None);
        let e = evaluate(&params, &takes, &mut |_| {})
            .expect_err("no pair, or a style paired with itself");
        assert!(
            matches!(
                e,
                ExperimentsError::Pipeline(PipelineError::InvalidParameter { name: "pairs", .. })
            ),
            "{e}"
        );
    }
}

/// Issue 16 item 3: a failure inside a fold is typed, naming the fold and keeping its cause (it was a string in
/// `InvalidParameter`). One take has lost a joint, so fold 0's model cannot be trained on it (or classify it).
/// One worker thread makes fold 0 the first to fail.
#[test]
fn a_failure_in_a_fold_names_the_fold_and_keeps_its_cause() {
    let mut takes = two_takes_per_style();
    let bad = takes
        .iter()
        .position(|t| t.style == "happy" && t.actor.as_deref() == Some("actor2"))
        .expect("a happy take of actor2");
    let leaf = takes[bad]
        .clip
        .skeleton()
        .joints()
        .last()
        .expect("joints")
        .name
        .clone();
    takes[bad].clip = motionstyle_mocap::edit::drop_joints(&takes[bad].clip, &[leaf.as_str()])
        .expect("drop a leaf joint");
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a pool");
    let e = pool
        .install(|| {
            classify_pair(
                &StyleModelParams::new(),
                &takes,
                ["happy", "sad"],
                1,
                Classifiers::default(),
            )
        })
        .expect_err("a take with another skeleton");
    assert!(e.to_string().starts_with("fold 0"), "{e}");
    match e {
        ExperimentsError::InFold { fold, source } => {
            assert_eq!(fold, 0);
            match *source {
                ExperimentsError::Pipeline(PipelineError::SkeletonMismatch { what }) => {
                    assert!(what.contains(&takes[bad].name), "{what}")
                }
                other => panic!("{other:?}"),
            }
        }
        other => panic!("{other:?}"),
    }
}

/// With the ablations, the translations are also evaluated with the nearest-neighbour pairing and in the paper's
/// direct form; the settings each outer fold chose are reported, from the grids; the whole report is the same,
/// bit for bit, when run again.
#[test]
fn translation_settings_and_ablations_are_reported_and_deterministic() {
    let (_, takes) = synthetic(&["neutral", "happy", "sad"], 5);
    let params = EvaluationParams::new(
        vec![["happy".to_owned(), "sad".to_owned()]],
        Some("neutral".to_owned()),
    )
    .leave_one_cycle_out(false)
    .seed(7);
    let mut report = evaluate(&params, &takes, &mut |_| {}).expect("evaluate");
    assert_eq!(report.translation.len(), 2);
    assert_eq!(report.translation_settings.len(), 2);
    for chosen in &report.translation_settings {
        assert_eq!(chosen.folds.len(), 3, "one setting per outer fold");
        for s in chosen.folds.iter().flatten() {
            assert!(SPREAD_CHOICES.contains(&s.spread), "{s:?}");
            assert!(LAMBDA_CHOICES.contains(&s.lambda), "{s:?}");
            assert!(NEURON_CHOICES.contains(&s.neurons), "{s:?}");
        }
    }
    let settings: Vec<(&str, &str, &str)> = report
        .translation_ablations
        .iter()
        .map(|a| {
            (
                a.ablation.as_str(),
                a.setting.as_str(),
                a.evaluation.to.as_str(),
            )
        })
        .collect();
    assert_eq!(
        settings,
        [
            ("pairing", "nearest", "happy"),
            ("pairing", "nearest", "sad"),
            ("form", "direct", "happy"),
            ("form", "direct", "sad")
        ]
    );
    let mut again = evaluate(&params, &takes, &mut |_| {}).expect("evaluate again");
    report.runtime_s = 0.0;
    again.runtime_s = 0.0;
    // As JSON, where a NaN (a variety over one cycle) compares equal to itself.
    let json =
        |r: &motionstyle_experiments::evaluation::Report| serde_json::to_string(r).expect("json");
    assert_eq!(json(&report), json(&again));
    // The warping, representation and joints ablations carry 1-NN beside the RBF ensemble; spread only RBF.
    for a in &report.ablations {
        let knn = a.result.classifier == "knn-euclidean";
        assert!(
            knn || (a.result.classifier == "rbfnn" && a.result.features == "pca"),
            "{a:?}"
        );
        assert!(!(knn && a.ablation == "spread"), "{a:?}");
    }
    // The default warping's rows are the main classification's (not computed again): what a cross-validation
    // with those classifiers gives.
    let cow: Vec<_> = report
        .ablations
        .iter()
        .filter(|a| a.ablation == "warp" && a.setting == "cow")
        .map(|a| a.result.clone())
        .collect();
    let nearest = Classifiers {
        nearest_neighbour: true,
        ..Classifiers::default()
    };
    let alone = classify_pair(
        &StyleModelParams::new(),
        &takes,
        ["happy", "sad"],
        7,
        nearest,
    )
    .expect("classification");
    assert_eq!(cow.len(), 3);
    assert_eq!(cow, alone);
    for ablation in ["warp", "representation", "joints"] {
        assert!(
            report
                .ablations
                .iter()
                .any(|a| a.ablation == ablation && a.result.classifier == "knn-euclidean"),
            "{ablation}"
        );
    }
    let md = report.markdown();
    assert!(
        md.contains("settings chosen inside each outer fold"),
        "{md}"
    );
    assert!(
        md.contains("| neutral → happy | pairing = nearest |"),
        "{md}"
    );
}

/// Issue 13: the learning curve (k takes per style, every draw judged by the fold's full model) and N-way
/// classification with its confusion matrix.
#[test]
fn learning_curve_and_multiclass_are_reported() {
    let (train, test) = synthetic(&["neutral", "happy", "sad"], 5);
    let takes: Vec<LabelledClip> = train.into_iter().chain(test).collect();
    let params = EvaluationParams::new(
        vec![["happy".to_owned(), "sad".to_owned()]],
        Some("neutral".to_owned()),
    )
    .leave_one_cycle_out(false)
    .ablations(false)
    .train_takes(vec![2])
    .classes(vec!["neutral".into(), "happy".into(), "sad".into()]);
    let report = evaluate(&params, &takes, &mut |_| {}).expect("evaluate");
    let curve: Vec<(usize, &str)> = report
        .learning_curve
        .iter()
        .map(|r| (r.train_takes, r.evaluation.to.as_str()))
        .collect();
    assert_eq!(curve, [(2, "happy"), (2, "sad")]);
    for (r, all) in report.learning_curve.iter().zip(&report.translation) {
        // The same held-out inputs, judged by the same fold models, once per draw.
        let draws = motionstyle_experiments::evaluation::LEARNING_DRAWS;
        assert_eq!(
            r.evaluation.translation.takes,
            draws * all.translation.takes
        );
        assert_eq!(
            r.evaluation.input_confusion.values().sum::<usize>(),
            draws * all.translation.takes
        );
    }
    assert!(
        report
            .learning_curve_classification
            .iter()
            .any(|r| r.train_takes == 2 && r.classifier == "rbfnn" && r.features == "pca")
    );
    let rbf = report
        .multiclass
        .iter()
        .find(|r| r.classifier == "rbfnn" && r.features == "pca")
        .expect("PCA + RBFNN multiclass row");
    assert_eq!(rbf.classes, ["neutral", "happy", "sad"]);
    let counted: usize = rbf.confusion.values().flat_map(|row| row.values()).sum();
    assert_eq!(counted, rbf.cycles);
    for (style, row) in &rbf.confusion {
        let total: usize = row.values().sum();
        let right = row[style] as f64 / total as f64;
        assert!((right - rbf.accuracy[style]).abs() < 1e-12, "{style}");
    }
    let md = report.markdown();
    assert!(md.contains("### Learning curve"), "{md}");
    assert!(md.contains("## 3-way classification"), "{md}");
}

/// Issue 14 leftover: a learning curve's k is bounded by the takes the folds leave of the style with the fewest
/// (each fold holds one take of each style out), checked from the counts alone, and again by `evaluate`.
#[test]
fn a_learning_curve_larger_than_the_folds_allow_is_refused() {
    use std::collections::BTreeMap;
    let params = EvaluationParams::new(
        vec![["happy".to_owned(), "sad".to_owned()]],
        Some("neutral".to_owned()),
    );
    let counts = BTreeMap::from([
        ("happy".to_owned(), 5),
        ("sad".to_owned(), 4),
        ("neutral".to_owned(), 6),
        // Not a style of the pairs or the neutral one: not a bound.
        ("tired".to_owned(), 2),
    ]);
    params
        .clone()
        .train_takes(vec![1, 3])
        .check_train_takes(&counts)
        .expect("3 < sad's 4 takes");
    match params
        .clone()
        .train_takes(vec![2, 4])
        .check_train_takes(&counts)
    {
        Err(e @ ExperimentsError::TooManyTrainTakes { .. }) => {
            assert_eq!(
                e.to_string(),
                "4 training takes per style: more than the 3 the folds leave of `sad` (4 takes, one held out \
                 per fold)"
            );
            let ExperimentsError::TooManyTrainTakes { k, style, takes } = e else {
                unreachable!()
            };
            assert_eq!((k, style.as_str(), takes), (4, "sad", 4));
        }
        other => panic!("{other:?}"),
    }
    // evaluate refuses it too, before any training: two takes per style leave one.
    let takes = two_takes_per_style();
    let e = evaluate(&params.train_takes(vec![usize::MAX]), &takes, &mut |_| {})
        .expect_err("k = usize::MAX");
    match e {
        ExperimentsError::TooManyTrainTakes { k, takes, .. } => {
            assert_eq!((k, takes), (usize::MAX, 2))
        }
        other => panic!("{other:?}"),
    }
}
