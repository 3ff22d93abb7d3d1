//! The golden vectors of `../shared/golden/` (checked against the original MATLAB algorithms).

use std::path::PathBuf;

use motionstyle_warp::{Centering, Cow, select_reference};
use ndarray::Array2;
use serde_json::Value;

/// The golden vectors' folder `sub`, or `None` (skipping, or failing under `MOTIONSTYLE_REQUIRE_DATA=1`) when
/// it is absent.
fn golden_dir(sub: &str) -> Option<PathBuf> {
    motionstyle_testdata::golden(sub)
}

pub fn matrix(v: &Value) -> Array2<f64> {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).unwrap();
    let (n, c) = (rows.len(), rows[0].len());
    Array2::from_shape_vec((n, c), rows.into_iter().flatten().collect()).unwrap()
}

fn read(path: &std::path::Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

pub fn cow_cases() -> Vec<(String, Value)> {
    let Some(dir) = golden_dir("cow") else {
        return Vec::new();
    };
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                read(&p),
            )
        })
        .collect()
}

pub fn cow_from(p: &Value) -> Cow {
    let centering = match p["centering"].as_str().unwrap() {
        "global" => Centering::Global,
        "per_channel" => Centering::PerChannel,
        other => panic!("unknown centering {other}"),
    };
    Cow::params(
        p["segment_length"].as_u64().unwrap() as usize,
        p["slack"].as_u64().unwrap() as usize,
    )
    .power(p["correlation_power"].as_i64().unwrap() as i32)
    .centering(centering)
    .split_remainder(p["split_remainder"].as_bool().unwrap())
    .check()
    .unwrap()
}

#[test]
fn cow_matches_every_golden_vector() {
    let cases = cow_cases();
    if !cases.is_empty() {
        assert_eq!(cases.len(), 7, "the seven shipped vectors");
    }
    for (name, c) in cases {
        let (t, x) = (matrix(&c["target"]), matrix(&c["sample"]));
        let e = &c["expected"];
        let mut cow = cow_from(&c["params"]);
        let (fit, warped) = cow.align_and_apply(t.view(), x.view()).unwrap();
        let want = |k: &str| -> Vec<usize> { serde_json::from_value(e[k].clone()).unwrap() };
        assert_eq!(
            fit.sample_boundaries,
            want("sample_boundaries"),
            "{name}: sample boundaries"
        );
        assert_eq!(
            fit.target_boundaries,
            want("target_boundaries"),
            "{name}: target boundaries"
        );
        let benefit = e["benefit"].as_f64().unwrap();
        assert!(
            (fit.benefit - benefit).abs() <= 1e-9,
            "{name}: benefit {} vs {benefit}",
            fit.benefit
        );
        let expected = matrix(&e["warped"]);
        assert_eq!(warped.dim(), expected.dim(), "{name}: warped shape");
        let err = warped
            .iter()
            .zip(expected.iter())
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(err <= 1e-9, "{name}: warped values off by {err:e}");
    }
}

#[test]
fn reference_selection_matches_golden() {
    let Some(dir) = golden_dir("reference_selection") else {
        return;
    };
    for entry in std::fs::read_dir(dir).unwrap() {
        let c = read(&entry.unwrap().path());
        let objects = matrix(&c["objects"]);
        let channels = c["channels"].as_array().unwrap().len();
        let frames = objects.ncols() / channels;
        // Each object is unfolded frame-major: row k of `objects` is a frames × channels matrix.
        let seqs: Vec<Array2<f64>> = objects
            .rows()
            .into_iter()
            .map(|r| Array2::from_shape_vec((frames, channels), r.to_vec()).unwrap())
            .collect();
        let views: Vec<_> = seqs.iter().map(|s| s.view()).collect();
        let sel = select_reference(&views).unwrap();
        let e = &c["expected"];
        assert_eq!(sel.index, e["reference_index"].as_u64().unwrap() as usize);
        let scores: Vec<f64> = serde_json::from_value(e["scores"].clone()).unwrap();
        for (got, want) in sel.scores.iter().zip(&scores) {
            assert!(((got - want) / want).abs() <= 1e-9, "score {got} vs {want}");
        }
    }
}
