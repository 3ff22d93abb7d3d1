//! `ClassifySession`: `classify_style`'s verdicts to the bit with every buffer reused, and no allocation per
//! cycle in warping, projection and voting (counted by the binary's global allocator).

use motionstyle_mocap::Clip;
use motionstyle_pipeline::prepare::sequences_of;
use motionstyle_pipeline::{
    ClassifySession, ClipClassification, CycleVerdict, PipelineError, StyleModel, StyleModelParams,
    WarpMethod, classify_style,
};
use motionstyle_synth::SynthParams;
use motionstyle_testdata::counting::measure;
use motionstyle_warp::WarpError;
use ndarray::Array2;

use crate::synthetic;

const STYLES: [&str; 3] = ["neutral", "happy", "sad"];

fn model(method: WarpMethod) -> (StyleModel, Vec<motionstyle_pipeline::LabelledClip>) {
    let (train, test) = synthetic(&STYLES, 11);
    let params = StyleModelParams::new().warp(method);
    (params.fit(&train).expect("training"), test)
}

/// A happy walk of `cycles` gait cycles at full pace, by an actor the model has not seen.
fn walk(cycles: usize) -> Clip {
    SynthParams::new()
        .actors(1)
        .takes_per_style(1)
        .cycles_per_take(cycles)
        .styles(&["happy"])
        .seed(29)
        .generate()
        .expect("synthetic walker")
        .remove(0)
        .clip
}

/// One session and one reused verdict over takes of different lengths, in both orders (the verdict's cycles
/// grow and shrink), for each warping method: `classify_style`'s verdicts, equal to the bit.
#[test]
fn a_session_gives_classify_styles_verdicts() {
    let bits = |c: &ClipClassification| -> Vec<u64> {
        c.cycles
            .iter()
            .flat_map(|v| v.summed_distance.values().map(|d| d.to_bits()))
            .collect()
    };
    for method in [WarpMethod::Cow, WarpMethod::Dtw, WarpMethod::Linear] {
        let (m, mut test) = model(method);
        test.push(motionstyle_pipeline::LabelledClip {
            clip: walk(7),
            style: "happy".into(),
            name: "long".into(),
            actor: None,
        });
        let mut session = ClassifySession::new(&m).expect("session");
        let mut out = ClipClassification::default();
        for pass in 0..2 {
            if pass == 1 {
                test.reverse();
            }
            for t in &test {
                let want = classify_style(&m, &t.clip).expect("classify");
                assert_eq!(session.classify(&m, &t.clip).expect("session"), want);
                session
                    .classify_into(&m, &t.clip, &mut out)
                    .expect("classify_into");
                assert_eq!(out, want, "{method:?}, {}", t.name);
                assert_eq!(bits(&out), bits(&want));
            }
        }
    }
}

/// A session made for one model serves another with another plan: it checks the new plan and gives that
/// model's verdicts.
#[test]
fn a_session_follows_the_model_it_is_given() {
    let (cow, test) = model(WarpMethod::Cow);
    let (dtw, _) = model(WarpMethod::Dtw);
    let mut session = ClassifySession::new(&cow).expect("session");
    for t in &test {
        for m in [&dtw, &cow] {
            let want = classify_style(m, &t.clip).expect("classify");
            assert_eq!(session.classify(m, &t.clip).expect("session"), want);
        }
    }
}

/// Bad input is a typed error from the session as from `classify_style`, and the session classifies as before
/// after it.
#[test]
fn a_session_refuses_what_classify_style_refuses() {
    let (m, test) = model(WarpMethod::Cow);
    let clip = &test[0].clip;
    let mut session = ClassifySession::new(&m).expect("session");
    // One frame: no cycle, and too short to warp whole.
    let bad = clip.slice_frames(0..1).expect("cut");
    let (a, b) = (classify_style(&m, &bad), session.classify(&m, &bad));
    assert!(
        matches!(
            a,
            Err(PipelineError::Warp(WarpError::TooShort { frames: 1, .. }))
        ),
        "{a:?}"
    );
    assert_eq!(
        format!("{:?}", a.unwrap_err()),
        format!("{:?}", b.unwrap_err())
    );
    let features = m.encoder().n_pose_features();
    let mut v = CycleVerdict::default();
    for pose in [
        Array2::zeros((30, features + 1)),
        Array2::zeros((1, features)),
        Array2::from_elem((30, features), f64::NAN),
    ] {
        let e = session.classify_sequence_into(&m, pose.view(), &mut v);
        assert!(
            matches!(
                e,
                Err(PipelineError::Warp(_) | PipelineError::Decomp(_) | PipelineError::Rbf(_))
            ),
            "{:?}: {e:?}",
            pose.dim()
        );
    }
    assert_eq!(
        session.classify(&m, clip).expect("session"),
        classify_style(&m, clip).expect("classify")
    );
}

/// After a warm-up, warping, projecting and voting on an encoded cycle allocate nothing; on a whole clip, what
/// the session allocates besides segmentation and pose encoding (which allocate per cycle) is the same for a
/// short and a long take: nothing per extra cycle.
#[test]
fn classifying_a_cycle_allocates_nothing() {
    let (m, _) = model(WarpMethod::Cow);
    let (short, long) = (walk(3), walk(8));
    let mut session = ClassifySession::new(&m).expect("session");
    let (mut out_short, mut out_long) =
        (ClipClassification::default(), ClipClassification::default());
    for _ in 0..2 {
        session
            .classify_into(&m, &long, &mut out_long)
            .expect("long");
        session
            .classify_into(&m, &short, &mut out_short)
            .expect("short");
    }
    let (n_short, n_long) = (out_short.cycles.len(), out_long.cycles.len());
    assert!(n_long >= n_short + 3, "{n_short} and {n_long} cycles");

    let ranges: Vec<_> = out_long.cycles.iter().map(|v| v.start..v.end).collect();
    let encoded = m.encoder().encode_ranges(&long, &ranges).expect("encode");
    let mut verdict = out_long.cycles[0].clone();
    for (e, want) in encoded.iter().zip(&out_long.cycles) {
        let (r, allocations, bytes) =
            measure(|| session.classify_sequence_into(&m, e.pose.view(), &mut verdict));
        r.expect("classify the cycle");
        assert_eq!(
            (allocations, bytes),
            (0, 0),
            "cycle {}..{}",
            want.start,
            want.end
        );
        (verdict.start, verdict.end) = (want.start, want.end);
        assert_eq!(verdict, *want);
    }

    let mut own = |clip: &Clip, out: &mut ClipClassification| {
        let (r, total, _) = measure(|| session.classify_into(&m, clip, out));
        r.expect("classify");
        let (r, lower, _) = measure(|| {
            let (ranges, _) = sequences_of(clip, m.segmentation(), m.cycle_params())?;
            m.encoder()
                .encode_ranges(clip, &ranges)
                .map_err(PipelineError::from)
        });
        r.expect("segment and encode");
        total - lower
    };
    let (a, b) = (own(&short, &mut out_short), own(&long, &mut out_long));
    assert_eq!(
        a, b,
        "the session allocates {a} times for {n_short} cycles, {b} for {n_long}"
    );
}
