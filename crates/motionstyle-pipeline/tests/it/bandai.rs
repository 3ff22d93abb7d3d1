//! On real Bandai walks (dataset-2), when `../shared/data` is present: held-out takes of two binary pairs
//! (their translations are measured in `motionstyle-experiments`' tests).

use std::path::PathBuf;

use motionstyle_mocap::dataset::{Dataset, DatasetSpec};
use motionstyle_pipeline::{LabelledClip, StyleModelParams, classify_style};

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

#[test]
fn binary_pairs_classify_held_out_takes() {
    let Some(dir) = data_dir() else { return };
    for pair in [["active", "exhausted"], ["youthful", "elderly"]] {
        let spec = DatasetSpec::new(&dir)
            .filter("subset=dataset-2".parse().expect("filter"))
            .filter("content=walk".parse().expect("filter"))
            .styles(&pair);
        let data = Dataset::load(&spec).expect("load");
        let all = LabelledClip::from_dataset(&data);
        let (test, train): (Vec<_>, Vec<_>) = all.into_iter().partition(held_out);
        let model = StyleModelParams::new().fit(&train).expect("train");
        for style in pair {
            let cases: Vec<&LabelledClip> = test.iter().filter(|t| t.style == style).collect();
            let right = cases
                .iter()
                .filter(|t| classify_style(&model, &t.clip).expect("classify").style == style)
                .count();
            eprintln!("{}: {style} {right}/{}", pair.join("/"), cases.len());
            assert!(
                right * 100 >= cases.len() * 95,
                "{style}: {right}/{} held-out takes",
                cases.len()
            );
        }
    }
}
