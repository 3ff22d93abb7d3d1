//! On real Bandai walks (dataset-2), when `../shared/data` is present: held-out normal takes translated into
//! the styles of two binary pairs, measured as METHOD §7 does.

use std::path::PathBuf;

use motionstyle_experiments::evaluation::{VARIETY_RANGE, evaluate_translation};
use motionstyle_mocap::dataset::{Dataset, DatasetSpec};
use motionstyle_pipeline::{LabelledClip, StyleModelParams};

/// The shared Bandai data, or `None` (skipping, or failing under `MOTIONSTYLE_REQUIRE_DATA=1`) when absent.
fn data_dir() -> Option<PathBuf> {
    motionstyle_testdata::bandai()
}

/// Every third take (by its number) is held out: cycles of one take never sit on both sides.
fn held_out(t: &LabelledClip) -> bool {
    let n: u32 = t
        .name
        .rsplit('_')
        .next()
        .and_then(|s| s.strip_suffix(".bvh"))
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    n.is_multiple_of(3)
}

/// Held-out normal takes translated into each style: a three-way judge {target, normal, opposite} trained on real
/// cycles recognises the target, the untranslated inputs come out normal, the outputs' variety stays in METHOD
/// §7's sane range (the nearest-neighbour pairing gave youthful 2.5 here) and they slide their feet no more than
/// twice as much as real takes of the target style (issue 6's acceptance).
#[test]
fn translations_of_held_out_normal_takes_are_recognised() {
    let Some(dir) = data_dir() else { return };
    let mut recognised = 0;
    let mut total = 0;
    for (target, opposite) in [
        ("active", "exhausted"),
        ("exhausted", "active"),
        ("youthful", "elderly"),
        ("elderly", "youthful"),
    ] {
        let spec = DatasetSpec::new(&dir)
            .filter("subset=dataset-2".parse().expect("filter"))
            .filter("content=walk".parse().expect("filter"))
            .styles(&[target, opposite, "normal"]);
        let all = LabelledClip::from_dataset(&Dataset::load(&spec).expect("load"));
        let (test, train): (Vec<_>, Vec<_>) = all.into_iter().partition(held_out);
        let params = StyleModelParams::new().neutral(Some("normal".into()));
        let model = params.fit(&train).expect("train");
        let e = evaluate_translation(&model, &model, &train, &test, target, opposite)
            .expect("evaluate");
        let t = &e.translation;
        eprintln!(
            "normal → {target}: recognised {:.2} {:?}, inputs normal {:.2}, distance ratio {:.2} (mean offset \
             {:.2}), variety {:.2}, foot skating {:.1} (real {target} {:.1}, inputs {:.1})",
            t.recognized_as_target,
            t.confusion,
            e.inputs_recognized_as_neutral,
            t.distance_ratio,
            e.controls.mean_offset.distance_ratio,
            t.variety,
            t.foot_skating,
            e.controls.real_target.foot_skating,
            e.input_foot_skating
        );
        recognised += t.confusion[target];
        total += t.takes;
        assert_eq!(
            e.inputs_recognized_as_neutral, 1.0,
            "{target}: inputs {:?}",
            e.input_confusion
        );
        assert!(
            (VARIETY_RANGE.0..=VARIETY_RANGE.1).contains(&t.variety),
            "{target}: variety {}",
            t.variety
        );
        assert!(
            t.distance_ratio < 1.0,
            "{target}: distance ratio {}",
            t.distance_ratio
        );
        let real = e
            .controls
            .real_target
            .foot_skating
            .max(e.input_foot_skating);
        assert!(
            t.foot_skating <= 2.0 * real,
            "{target}: foot skating {} vs real {real}",
            t.foot_skating
        );
    }
    assert!(
        recognised * 10 >= total * 9,
        "recognised {recognised}/{total}"
    );
}
