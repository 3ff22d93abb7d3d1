//! Labelled data sets: labels-table problems, filters on the Bandai table, synthetic write → load round trip,
//! sequences with provenance.

use std::collections::BTreeMap;
use std::path::PathBuf;

use motionstyle_mocap::MocapError;
use motionstyle_mocap::cycles::{CycleParams, Segmentation};
use motionstyle_mocap::dataset::{Dataset, DatasetSpec, Filter, Labels, Take, write_synthetic};
use motionstyle_synth::SynthParams;

/// A fresh scratch folder per test, removed when dropped.
struct Scratch(PathBuf);

impl Scratch {
    fn new(name: &str) -> Self {
        let p = std::env::temp_dir().join(format!(
            "motionstyle-it-dataset-{}-{name}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap();
        Self(p)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn demo_takes() -> Vec<motionstyle_synth::SynthTake> {
    SynthParams::new()
        .actors(2)
        .takes_per_style(2)
        .styles(&["neutral", "happy", "old"])
        .generate()
        .unwrap()
}

#[test]
fn labels_problems_give_typed_errors_with_the_line() {
    // (table, expected line, words the message must contain)
    let cases: &[(&str, usize, &[&str])] = &[
        ("", 1, &["header", "empty"]),
        (
            "file,subset\na.bvh,x\n",
            1,
            &["`style` column", "file, subset"],
        ),
        ("style,take\nsad,1\n", 1, &["`file` column"]),
        ("file,style,style\na.bvh,x,y\n", 1, &["`style` twice"]),
        ("file,style,\na.bvh,x,y\n", 1, &["column 3 unnamed"]),
        (
            "file,style\na.bvh,sad\nb.bvh\n",
            3,
            &["2 fields", "1 fields"],
        ),
        (
            "file,style\na.bvh,sad\n\nb.bvh,happy,extra\n",
            4,
            &["3 fields"],
        ),
        ("file,style\na.bvh,\n", 2, &["`style` value", "empty"]),
        ("file,style\n,sad\n", 2, &["`file` value"]),
        (
            "file,style\na.bvh,sad\nb.bvh,sad\na.bvh,happy\n",
            4,
            &["`a.bvh` again", "line 2"],
        ),
        ("file,style\n\"a.bvh,sad\n", 2, &["closing quote"]),
        (
            "file,style\n\"a.bvh\"x,sad\n",
            2,
            &["comma after a quoted field"],
        ),
        ("file,style\n/abs/a.bvh,sad\n", 2, &["relative"]),
    ];
    for (text, line, words) in cases {
        match Labels::parse(text, "labels.csv") {
            Err(e @ MocapError::Parse { .. }) => {
                let MocapError::Parse { file, line: l, .. } = &e else {
                    unreachable!()
                };
                assert_eq!((file.as_str(), *l), ("labels.csv", *line), "{text:?}: {e}");
                let msg = e.to_string();
                for w in *words {
                    assert!(msg.contains(w), "{text:?}: `{msg}` lacks `{w}`");
                }
            }
            other => panic!("{text:?}: expected a parse error, got {other:?}"),
        }
    }
}

#[test]
fn selection_problems_name_the_culprit() {
    let dir = Scratch::new("selection");
    std::fs::write(
        dir.0.join("labels.csv"),
        "file,style,actor\na.bvh,sad,ann\nmissing.bvh,happy,bob\n",
    )
    .unwrap();
    let spec = || DatasetSpec::new(&dir.0);
    let err = |s: DatasetSpec| Dataset::load(&s).unwrap_err();

    let e = err(spec().filter("mood=sad".parse().unwrap()));
    assert!(matches!(
        e,
        MocapError::InvalidParameter { name: "filter", .. }
    ));
    assert!(
        e.to_string().contains("`mood`") && e.to_string().contains("file, style, actor"),
        "{e}"
    );

    let e = err(spec().styles(&["sad", "elated"]));
    assert!(matches!(
        e,
        MocapError::InvalidParameter { name: "styles", .. }
    ));
    assert!(
        e.to_string().contains("`elated`") && e.to_string().contains("happy, sad"),
        "{e}"
    );

    let e = err(spec().filter("actor=carl".parse().unwrap()));
    assert!(
        e.to_string().contains("no take") && e.to_string().contains("actor=carl"),
        "{e}"
    );

    // a.bvh is listed first and does not exist either: the error names the first missing file.
    match err(spec()) {
        MocapError::Io { path, .. } => assert_eq!(path, dir.0.join("a.bvh")),
        e => panic!("expected an I/O error, got {e}"),
    }
    match err(DatasetSpec::new(&dir.0).labels(dir.0.join("nope.csv"))) {
        MocapError::Io { path, .. } => assert!(path.ends_with("nope.csv")),
        e => panic!("expected an I/O error, got {e}"),
    }
    std::fs::write(dir.0.join("a.bvh"), "HIERARCHY\nROOT Hips\n").unwrap();
    let e = err(spec().filter("actor=ann".parse().unwrap()));
    assert!(
        matches!(e, MocapError::Parse { .. }) && e.to_string().contains("a.bvh"),
        "{e}"
    );
}

#[test]
fn bandai_filters_select_the_175_dataset_2_walks() {
    let Some(bandai) = motionstyle_testdata::bandai() else {
        return;
    };
    let filters: Vec<Filter> = ["subset=dataset-2", "content=walk"]
        .iter()
        .map(|f| f.parse().unwrap())
        .collect();
    let spec = DatasetSpec::new(&bandai).filters(filters.clone());
    let rows = spec.select().unwrap();
    assert_eq!(rows.len(), 175);
    let mut counts = BTreeMap::new();
    for r in &rows {
        *counts.entry(r.style.as_str()).or_insert(0) += 1;
        assert_eq!(r.extra["subset"], "dataset-2");
        assert_eq!(r.content.as_deref(), Some("walk"));
        assert!(r.extra.contains_key("frames") && r.take.is_some() && r.actor.is_none());
    }
    let expected = [
        ("active", 32),
        ("elderly", 17),
        ("exhausted", 23),
        ("feminine", 27),
        ("masculine", 25),
        ("normal", 24),
        ("youthful", 27),
    ];
    assert_eq!(counts.into_iter().collect::<Vec<_>>(), expected);

    // A style subset on top, read and cut into cycles: every elderly walk gives cycles with its provenance.
    let data = Dataset::load(&spec.styles(&["elderly"])).unwrap();
    assert_eq!(data.takes().len(), 17);
    let seqs = data
        .sequences(Segmentation::Cycles, &CycleParams::default())
        .unwrap();
    for (i, take) in data.takes().iter().enumerate() {
        assert!(take.path.starts_with(&bandai) && take.path.exists());
        let n = seqs.sequences.iter().filter(|s| s.take == i).count();
        assert!(n >= 3, "{}: {n} cycles", take.path.display());
    }
    assert!(
        seqs.sequences.iter().all(|s| s.style == "elderly"
            && !s.whole
            && s.end <= data.takes()[s.take].clip.frames())
    );
}

#[test]
fn synthetic_sets_round_trip_through_a_folder() {
    let dir = Scratch::new("roundtrip");
    let takes = demo_takes();
    // An unrelated file in the folder must survive.
    std::fs::write(dir.0.join("notes.txt"), "mine").unwrap();
    let written = write_synthetic(&dir.0, &takes).unwrap();
    assert_eq!(written.len(), takes.len() + 1);
    assert!(written.last().unwrap().ends_with("labels.csv"));
    assert_eq!(
        std::fs::read_to_string(dir.0.join("notes.txt")).unwrap(),
        "mine"
    );

    let data = Dataset::load(&DatasetSpec::new(&dir.0)).unwrap();
    assert_eq!(data.takes().len(), takes.len());
    for (t, s) in data.takes().iter().zip(&takes) {
        assert_eq!(t.clip, s.clip, "{}", t.path.display());
        assert_eq!(t.label.style, s.style);
        assert_eq!(t.label.actor.as_deref(), Some(s.actor.as_str()));
        assert_eq!(t.label.take.as_deref(), Some(s.take.as_str()));
    }
    assert_eq!(data, {
        // The in-memory route gives the same clips and labels (paths aside).
        let mem = Dataset::from_synthetic(&takes);
        let fixed: Vec<Take> = mem
            .takes()
            .iter()
            .zip(data.takes())
            .map(|(m, d)| Take {
                path: d.path.clone(),
                label: motionstyle_mocap::dataset::LabelRow {
                    line: d.label.line,
                    ..m.label.clone()
                },
                clip: m.clip.clone(),
            })
            .collect();
        Dataset::from_takes(fixed)
    });
    assert_eq!(data.styles(), ["happy", "neutral", "old"]);

    let sub = Dataset::load(
        &DatasetSpec::new(&dir.0)
            .filter("actor=actor2".parse().unwrap())
            .styles(&["old"]),
    )
    .unwrap();
    assert_eq!(sub.takes().len(), 2);
}

#[test]
fn synthetic_takes_give_their_full_pace_cycles() {
    let takes = demo_takes();
    let data = Dataset::from_synthetic(&takes);
    let seqs = data
        .sequences(Segmentation::Cycles, &CycleParams::default())
        .unwrap();
    assert!(seqs.warnings.is_empty(), "{:?}", seqs.warnings);
    for (i, t) in data.takes().iter().enumerate() {
        let mine: Vec<_> = seqs.sequences.iter().filter(|s| s.take == i).collect();
        // Four full-pace cycles per take; the acceleration and braking cycles may be dropped.
        assert!(
            (3..=6).contains(&mine.len()),
            "{}: {} cycles",
            t.path.display(),
            mine.len()
        );
        for s in &mine {
            assert!(s.start < s.end && s.end <= t.clip.frames() && s.style == t.label.style);
            assert_eq!(data.clip(s).unwrap().frames(), s.len());
        }
    }
    let whole = data
        .sequences(Segmentation::Whole, &CycleParams::default())
        .unwrap();
    assert_eq!(whole.sequences.len(), takes.len());
    assert!(
        whole
            .sequences
            .iter()
            .all(|s| s.whole && s.start == 0 && s.end == data.takes()[s.take].clip.frames())
    );
}

#[test]
fn a_take_without_a_cycle_is_a_warning_in_cycles_mode() {
    let takes = demo_takes();
    let mut data: Vec<Take> = Dataset::from_synthetic(&takes[..2]).takes().to_vec();
    data[1].clip = data[1].clip.slice_frames(0..12).unwrap();
    let data = Dataset::from_takes(data);
    let seqs = data
        .sequences(Segmentation::Cycles, &CycleParams::default())
        .unwrap();
    assert_eq!(seqs.warnings.len(), 1);
    assert!(
        seqs.warnings[0].contains(&data.takes()[1].path.display().to_string()),
        "{:?}",
        seqs.warnings
    );
    assert!(seqs.sequences.iter().all(|s| s.take == 0));
    // Auto mode falls back to the whole short take.
    let auto = data
        .sequences(Segmentation::Auto, &CycleParams::default())
        .unwrap();
    assert!(auto.warnings.is_empty());
    assert!(
        auto.sequences
            .iter()
            .any(|s| s.take == 1 && s.whole && s.len() == 12)
    );
}
