//! The evaluation on small synthetic sets: what the fewest takes allow, and what is refused.

use motionstyle_pipeline::evaluation::{
    Classifiers, EvaluationParams, GOAL_GRID, SPREAD_GRID, classify_pair, evaluate,
};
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
    assert!((0.0..=1.0).contains(&rows[0].average), "{:?}", rows[0]);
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
        matches!(e, PipelineError::InvalidParameter { name: "pairs", .. }),
        "{e}"
    );
    for pairs in [vec![], vec![["happy".to_owned(), "happy".to_owned()]]] {
        let params = EvaluationParams::new(pairs, None);
        assert!(evaluate(&params, &takes, &mut |_| {}).is_err());
    }
}

/// With the ablations, the translations are also evaluated with spread and goal chosen inside each training
/// fold (one setting per outer fold, from the grids) and with the nearest-neighbour pairing; the whole report
/// is the same, bit for bit, when run again.
#[test]
fn translation_grid_and_pairing_ablation_are_reported_and_deterministic() {
    let (_, takes) = synthetic(&["neutral", "happy", "sad"], 5);
    let params = EvaluationParams::new(
        vec![["happy".to_owned(), "sad".to_owned()]],
        Some("neutral".to_owned()),
    )
    .leave_one_cycle_out(false);
    let mut report = evaluate(&params, &takes, &mut |_| {}).expect("evaluate");
    assert_eq!(report.translation.len(), 2);
    assert_eq!(report.translation_tuned.len(), 2);
    for (tuned, plain) in report.translation_tuned.iter().zip(&report.translation) {
        assert_eq!(tuned.evaluation.to, plain.to);
        assert_eq!(tuned.spreads.len(), 3, "one setting per outer fold");
        assert_eq!(tuned.goals.len(), 3);
        assert!(tuned.spreads.iter().all(|s| SPREAD_GRID.contains(s)));
        assert!(tuned.goals.iter().all(|g| GOAL_GRID.contains(g)));
        // Where every fold chose the default setting, the tuned figures are the default model's.
        let default = StyleModelParams::new();
        if tuned
            .spreads
            .iter()
            .all(|&s| s == default.translation_spread())
            && tuned.goals.iter().all(|&g| g == default.translation_goal())
        {
            assert_eq!(&tuned.evaluation, plain);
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
            ("pairing", "nearest", "sad")
        ]
    );
    let mut again = evaluate(&params, &takes, &mut |_| {}).expect("evaluate again");
    report.runtime_s = 0.0;
    again.runtime_s = 0.0;
    // As JSON, where a NaN (a variety over one cycle) compares equal to itself.
    let json =
        |r: &motionstyle_pipeline::evaluation::Report| serde_json::to_string(r).expect("json");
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
        md.contains("spread and goal chosen inside the training folds"),
        "{md}"
    );
    assert!(
        md.contains("| neutral → happy | pairing = nearest |"),
        "{md}"
    );
}
