//! `TranslateSession`: the translations of `translate_with_options` to the bit with every buffer reused, and no
//! allocation per cycle in warping, the networks, their guards and the smoothing (counted by the binary's global
//! allocator).

use motionstyle_mocap::Clip;
use motionstyle_pipeline::prepare::sequences_of;
use motionstyle_pipeline::{
    LabelledClip, PipelineError, StyleModel, StyleModelParams, TranslateOptions, TranslateSession,
    TranslationMethod, WarpMethod, translate_with_options,
};
use motionstyle_testdata::counting::measure;
use motionstyle_warp::WarpError;
use ndarray::Array2;

use crate::synthetic;

const STYLES: [&str; 3] = ["neutral", "happy", "sad"];
const METHODS: [TranslationMethod; 3] = [
    TranslationMethod::Networks,
    TranslationMethod::MeanStyle,
    TranslationMethod::MeanOffset,
];

fn model(method: WarpMethod) -> (StyleModel, Vec<LabelledClip>) {
    let (train, test) = synthetic(&STYLES, 11);
    let params = StyleModelParams::new()
        .neutral(Some("neutral".into()))
        .warp(method);
    (params.fit(&train).expect("training"), test)
}

fn bits(clip: &Clip) -> Vec<u64> {
    clip.motion().iter().map(|v| v.to_bits()).collect()
}

/// The encoded poses of `clip`'s cycles, as the model cuts and encodes them.
fn cycles(m: &StyleModel, clip: &Clip) -> Vec<Array2<f64>> {
    let (ranges, _) = sequences_of(clip, m.segmentation(), m.cycle_params()).expect("segment");
    m.encoder()
        .encode_ranges(clip, &ranges)
        .expect("encode")
        .into_iter()
        .map(|e| e.pose)
        .collect()
}

/// One session over the test takes in both orders, for each warping method, each translation method and a blend:
/// the translations of `translate_with_options`, to the bit.
#[test]
fn a_session_gives_translate_with_options_translations() {
    for warp in [WarpMethod::Cow, WarpMethod::Dtw, WarpMethod::Linear] {
        let (m, mut test) = model(warp);
        let mut session = TranslateSession::new(&m).expect("session");
        for pass in 0..2 {
            if pass == 1 {
                test.reverse();
            }
            for t in &test {
                for method in METHODS {
                    let options = TranslateOptions::new().method(method);
                    for targets in [&[("happy", 1.0)][..], &[("happy", 0.5), ("sad", 0.7)]] {
                        let want = translate_with_options(&m, &t.clip, targets, &options)
                            .expect("translate");
                        let got = session
                            .translate(&m, &t.clip, targets, &options)
                            .expect("session");
                        assert_eq!(
                            bits(&got),
                            bits(&want),
                            "{warp:?}, {method:?}, {targets:?}, {}",
                            t.name
                        );
                    }
                }
            }
        }
    }
}

/// After a warm-up on the longest cycle, each cycle's change allocates nothing, and a cycle's change does not
/// depend on the cycles the session saw before it.
#[test]
fn a_cycle_s_change_allocates_nothing() {
    let (m, test) = model(WarpMethod::Cow);
    let poses: Vec<Array2<f64>> = test
        .iter()
        .filter(|t| t.style == "neutral")
        .flat_map(|t| cycles(&m, &t.clip))
        .collect();
    assert!(poses.len() >= 6, "{} cycles", poses.len());
    let mut session = TranslateSession::new(&m).expect("session");
    let mut out = Array2::zeros((0, 0));
    let mut first = Vec::new();
    for method in METHODS {
        for style in ["happy", "sad"] {
            let longest = poses.iter().max_by_key(|p| p.nrows()).expect("a cycle");
            session
                .cycle_change_into(&m, longest.view(), style, method, &mut out)
                .expect("warm-up");
            for (k, pose) in poses.iter().enumerate() {
                // `out` keeps its shape between cycles of one length; another length reshapes it (outside
                // the count, as a caller keeping one buffer per length would).
                if out.nrows() != pose.nrows() {
                    out = Array2::zeros((pose.nrows(), pose.ncols()));
                }
                let (r, allocations, bytes) =
                    measure(|| session.cycle_change_into(&m, pose.view(), style, method, &mut out));
                r.expect("the cycle's change");
                assert_eq!(
                    (allocations, bytes),
                    (0, 0),
                    "{method:?} {style}, cycle {k} ({} frames)",
                    pose.nrows()
                );
                assert_eq!(out.dim(), pose.dim());
                if method == TranslationMethod::Networks && style == "happy" {
                    first.push(out.clone());
                }
            }
        }
    }
    // The same changes again, the cycles in reverse order and after the other styles and methods.
    for (pose, want) in poses.iter().zip(&first).rev() {
        session
            .cycle_change_into(
                &m,
                pose.view(),
                "happy",
                TranslationMethod::Networks,
                &mut out,
            )
            .expect("again");
        assert_eq!(out, *want);
        assert!(
            out.iter().any(|v| *v != 0.0),
            "the networks change the cycle"
        );
    }
}

/// Bad input is a typed error naming what is wrong, and the session translates as before after it.
#[test]
fn a_session_refuses_what_translation_refuses() {
    let (m, test) = model(WarpMethod::Cow);
    let features = m.encoder().n_pose_features();
    let mut session = TranslateSession::new(&m).expect("session");
    let mut out = Array2::zeros((0, 0));
    let pose = Array2::zeros((30, features));
    let e = session.cycle_change_into(
        &m,
        pose.view(),
        "angry",
        TranslationMethod::Networks,
        &mut out,
    );
    assert!(
        matches!(&e, Err(PipelineError::UnknownStyle { style, .. }) if style == "angry"),
        "{e:?}"
    );
    let e = session.cycle_change_into(
        &m,
        Array2::zeros((1, features)).view(),
        "happy",
        TranslationMethod::Networks,
        &mut out,
    );
    assert!(
        matches!(
            e,
            Err(PipelineError::Warp(WarpError::TooShort { frames: 1, .. }))
        ),
        "{e:?}"
    );
    let nan = Array2::from_elem((30, features), f64::NAN);
    let e = session.cycle_change_into(
        &m,
        nan.view(),
        "happy",
        TranslationMethod::Networks,
        &mut out,
    );
    assert!(matches!(e, Err(PipelineError::Warp(_))), "{e:?}");
    let clip = &test[0].clip;
    let options = TranslateOptions::new();
    assert_eq!(
        bits(
            &session
                .translate(&m, clip, &[("sad", 1.0)], &options)
                .expect("session")
        ),
        bits(&translate_with_options(&m, clip, &[("sad", 1.0)], &options).expect("translate"))
    );
}
