use motionstyle_mocap::ChannelKind;
use motionstyle_pipeline::{
    PipelineError, StyleModel, StyleModelParams, WarpMethod, classify_style, translate_blend,
    translate_style,
};

use crate::synthetic;

const STYLES: [&str; 3] = ["neutral", "happy", "sad"];

fn model(method: WarpMethod) -> (StyleModel, Vec<motionstyle_pipeline::LabelledClip>) {
    let (train, test) = synthetic(&STYLES, 11);
    let params = StyleModelParams::new()
        .neutral(Some("neutral".into()))
        .warp(method);
    (params.fit(&train).expect("training"), test)
}

#[test]
fn held_out_walkers_are_classified_by_style() {
    for method in [WarpMethod::Cow, WarpMethod::Dtw, WarpMethod::Linear] {
        let (m, test) = model(method);
        assert_eq!(m.styles(), ["happy", "neutral", "sad"]);
        let mut right = 0;
        for t in &test {
            let c = classify_style(&m, &t.clip).expect("classify");
            assert!(!c.cycles.is_empty());
            let total: f64 = c.votes.values().sum();
            assert!((total - 1.0).abs() < 1e-12, "vote shares sum to {total}");
            right += usize::from(c.style == t.style);
        }
        assert!(
            right * 10 >= test.len() * 9,
            "{method:?}: {right}/{} held-out takes right",
            test.len()
        );
    }
}

#[test]
fn intensity_zero_gives_back_the_input() {
    let (m, test) = model(WarpMethod::Cow);
    let input = &test
        .iter()
        .find(|t| t.style == "neutral")
        .expect("a neutral take")
        .clip;
    let out = translate_style(&m, input, "sad", 0.0).expect("translate");
    assert_eq!(out.frames(), input.frames());
    assert_eq!(out.skeleton(), input.skeleton());
    let worst = (&out.motion() - &input.motion())
        .iter()
        .fold(0.0f64, |a, v| a.max(v.abs()));
    assert!(worst < 1e-8, "intensity 0 changed the input by {worst}");
}

#[test]
fn translations_are_recognised_and_keep_the_skeleton_and_heading() {
    let (m, test) = model(WarpMethod::Cow);
    let neutral: Vec<_> = test.iter().filter(|t| t.style == "neutral").collect();
    let mut right = 0;
    let mut total = 0;
    for t in &neutral {
        for style in ["happy", "sad"] {
            let out = translate_style(&m, &t.clip, style, 1.0).expect("translate");
            assert!(out.skeleton().same_layout(t.clip.skeleton()));
            assert_eq!(out.frame_time(), t.clip.frame_time());
            // The walker still goes the way it went: compare the horizontal travel directions.
            let dir = |c: &motionstyle_mocap::Clip| {
                let x = c.channel("Hips", ChannelKind::XPosition).expect("x");
                let z = c.channel("Hips", ChannelKind::ZPosition).expect("z");
                let n = x.len() - 1;
                (x[n] - x[0], z[n] - z[0])
            };
            let (a, b) = (dir(&t.clip), dir(&out));
            let cos = (a.0 * b.0 + a.1 * b.1) / ((a.0.hypot(a.1)) * (b.0.hypot(b.1)));
            assert!(cos > 0.95, "heading changed: {a:?} -> {b:?}");
            let c = classify_style(&m, &out).expect("classify");
            right += usize::from(c.style == style);
            total += 1;
            // The output reads back through our BVH reader as written (6 decimals).
            let text = motionstyle_mocap::bvh::to_string(&out, &Default::default());
            let back = motionstyle_mocap::bvh::parse(&text, "translated.bvh").expect("re-read");
            assert!(back.skeleton().same_layout(out.skeleton()));
            let worst = (&back.motion() - &out.motion())
                .iter()
                .fold(0.0f64, |w, d| w.max(d.abs()));
            assert!(worst <= 1e-6, "re-read differs by {worst}");
        }
    }
    assert!(
        right * 10 >= total * 8,
        "{right}/{total} translations recognised"
    );
}

#[test]
fn sad_translations_are_slower_than_happy_ones() {
    let (m, test) = model(WarpMethod::Cow);
    let input = &test
        .iter()
        .find(|t| t.style == "neutral")
        .expect("a neutral take")
        .clip;
    let happy = translate_style(&m, input, "happy", 1.0).expect("happy");
    let sad = translate_style(&m, input, "sad", 1.0).expect("sad");
    let t = |s: &str| {
        m.timing()
            .iter()
            .find(|x| x.style == s)
            .expect("timing")
            .cycle_seconds
    };
    assert!(
        t("sad") > t("happy"),
        "synthetic sad cycles should last longer"
    );
    assert!(
        sad.frames() > happy.frames(),
        "{} sad frames vs {} happy",
        sad.frames(),
        happy.frames()
    );
}

#[test]
fn a_blend_lies_between_its_styles() {
    let (m, test) = model(WarpMethod::Cow);
    let input = &test
        .iter()
        .find(|t| t.style == "neutral")
        .expect("a neutral take")
        .clip;
    let half = translate_blend(&m, input, &[("happy", 0.5), ("sad", 0.5)]).expect("blend");
    let happy = translate_style(&m, input, "happy", 1.0).expect("happy");
    let sad = translate_style(&m, input, "sad", 1.0).expect("sad");
    let lo = happy.frames().min(sad.frames());
    let hi = happy.frames().max(sad.frames());
    assert!(
        (lo..=hi).contains(&half.frames()),
        "{} not within {lo}..={hi}",
        half.frames()
    );
}

#[test]
fn model_files_round_trip_and_reject_what_they_cannot_use() {
    let (m, test) = model(WarpMethod::Cow);
    let text = m.to_json().expect("json");
    let back = StyleModel::from_json(&text, "mem").expect("read back");
    let a = classify_style(&m, &test[0].clip).expect("classify");
    let b = classify_style(&back, &test[0].clip).expect("classify again");
    assert_eq!(
        a, b,
        "a reloaded model must give the same verdict, bit for bit"
    );

    let newer = text.replacen("\"version\":1", "\"version\":99", 1);
    let e = StyleModel::from_json(&newer, "newer.json").expect_err("newer format");
    assert!(e.to_string().contains("newer"), "{e}");
    let cut = &text[..text.len() / 2];
    assert!(matches!(
        StyleModel::from_json(cut, "cut.json"),
        Err(PipelineError::ModelFile { .. })
    ));
    assert!(matches!(
        StyleModel::from_json("{\"a\":1}", "other.json"),
        Err(PipelineError::ModelFile { .. })
    ));
}

#[test]
fn bad_requests_are_typed_errors() {
    let (m, test) = model(WarpMethod::Cow);
    let clip = &test[0].clip;
    assert!(matches!(
        translate_style(&m, clip, "angry", 1.0),
        Err(PipelineError::UnknownStyle { .. })
    ));
    assert!(matches!(
        translate_style(&m, clip, "neutral", 1.0),
        Err(PipelineError::UnknownStyle { .. })
    ));
    assert!(matches!(
        translate_style(&m, clip, "sad", f64::NAN),
        Err(PipelineError::InvalidParameter { .. })
    ));
    // Another skeleton, without a hand the canonical humanoid needs: it cannot be retargeted, and says what is missing.
    let other = motionstyle_mocap::edit::drop_joints(clip, &["LeftHand"]).expect("drop");
    match classify_style(&m, &other) {
        Err(PipelineError::NotRetargetable {
            source: motionstyle_mocap::MocapError::Unmapped { missing, .. },
            ..
        }) => assert_eq!(missing, ["left_hand"]),
        other => panic!("expected NotRetargetable, got {other:?}"),
    }

    let (train, _) = synthetic(&["neutral"], 3);
    let e = StyleModelParams::new().fit(&train).expect_err("one class");
    assert!(matches!(e, PipelineError::TooFewStyles(_)), "{e}");
    let (train, _) = synthetic(&STYLES, 3);
    let e = StyleModelParams::new()
        .neutral(Some("calm".into()))
        .fit(&train)
        .expect_err("unknown neutral");
    assert!(matches!(e, PipelineError::UnknownStyle { .. }), "{e}");
}

#[test]
fn training_is_deterministic() {
    let (a, _) = model(WarpMethod::Cow);
    let (b, _) = model(WarpMethod::Cow);
    assert_eq!(a.to_json().expect("a"), b.to_json().expect("b"));
}

#[test]
fn keeping_the_input_timing_changes_the_pose_only() {
    use motionstyle_pipeline::{Timing, TranslateOptions, translate_with_options};
    let (m, test) = model(WarpMethod::Cow);
    let travel = |c: &motionstyle_mocap::Clip| {
        let x = c.channel("Hips", ChannelKind::XPosition).expect("x");
        let z = c.channel("Hips", ChannelKind::ZPosition).expect("z");
        let n = x.len() - 1;
        (x[n] - x[0]).hypot(z[n] - z[0])
    };
    let mut right = 0;
    let mut total = 0;
    for t in test.iter().filter(|t| t.style == "neutral") {
        for style in ["happy", "sad"] {
            let targets = [(style, 1.0)];
            // The default options are translate_blend's, to the bit.
            let default = translate_with_options(&m, &t.clip, &targets, &TranslateOptions::new())
                .expect("default");
            assert_eq!(
                default.motion(),
                translate_blend(&m, &t.clip, &targets)
                    .expect("blend")
                    .motion()
            );
            let kept = translate_with_options(
                &m,
                &t.clip,
                &targets,
                &TranslateOptions::new().timing(Timing::Input),
            )
            .expect("keep timing");
            assert_eq!(kept.frames(), t.clip.frames(), "{style}");
            assert_eq!(kept.frame_time(), t.clip.frame_time());
            // The body's horizontal path is the input's, frame by frame.
            for axis in [ChannelKind::XPosition, ChannelKind::ZPosition] {
                let (a, b) = (
                    t.clip.channel("Hips", axis).expect("input"),
                    kept.channel("Hips", axis).expect("output"),
                );
                let worst = a
                    .iter()
                    .zip(&b)
                    .fold(0.0f64, |w, (x, y)| w.max((x - y).abs()));
                assert!(worst < 1e-9, "{style} {axis:?}: the path moved by {worst}");
            }
            assert!((travel(&kept) / travel(&t.clip) - 1.0).abs() < 1e-12);
            let c = classify_style(&m, &kept).expect("classify");
            right += usize::from(c.style == style);
            total += 1;
        }
    }
    assert!(
        right * 10 >= total * 8,
        "{right}/{total} translations that keep the timing recognised"
    );
}

/// Every number of a take's sequences, as bits, with their frames and flags.
fn sequence_bits(seqs: &[motionstyle_pipeline::ModelSequence]) -> Vec<u64> {
    let mut out = Vec::new();
    for q in seqs {
        out.extend([
            q.range.start as u64,
            q.range.end as u64,
            u64::from(q.resampled),
        ]);
        out.extend(
            q.warped
                .iter()
                .chain(q.coefficients.iter())
                .map(|v| v.to_bits()),
        );
    }
    out
}

#[test]
fn the_fit_s_training_sequences_are_what_each_model_cuts_from_each_take() {
    let (train, _) = synthetic(&STYLES, 5);
    let factors = [1.0, 0.5];
    for (neutral, segmentation) in [
        (None, motionstyle_mocap::cycles::Segmentation::Auto),
        (
            Some("neutral".to_owned()),
            motionstyle_mocap::cycles::Segmentation::Auto,
        ),
        (None, motionstyle_mocap::cycles::Segmentation::Whole),
    ] {
        let params = StyleModelParams::new()
            .neutral(neutral.clone())
            .segmentation(segmentation)
            .check()
            .expect("parameters");
        let (models, sequences) = params
            .fit_spread_factors_with_sequences(&train, &factors)
            .expect("training");
        let plain = params
            .fit_spread_factors(&train, &factors)
            .expect("training");
        for (a, b) in models.iter().zip(&plain) {
            assert_eq!(a.to_json().expect("json"), b.to_json().expect("json"));
        }
        assert_eq!(sequences.len(), train.len());
        for (t, (seqs, whole)) in train.iter().zip(&sequences) {
            assert!(!seqs.is_empty(), "{}", t.name);
            for model in &models {
                let (want, want_whole) = model.sequences(&t.clip).expect("sequences");
                assert_eq!(*whole, want_whole, "{}", t.name);
                assert_eq!(
                    sequence_bits(seqs),
                    sequence_bits(&want),
                    "{} ({neutral:?}, {segmentation:?})",
                    t.name
                );
            }
        }
        let whole_takes = sequences.iter().filter(|(_, whole)| *whole).count();
        let expected = if segmentation == motionstyle_mocap::cycles::Segmentation::Whole {
            train.len()
        } else {
            0
        };
        assert_eq!(whole_takes, expected, "{segmentation:?}");
    }
}

/// `fit_spread_factors`: each factor's model is the separate fit with that factor, to the bit (as model files),
/// with translators shared (residual form) and fitted per factor (the paper's form, whose networks take the
/// factor); the factors' classifiers differ; a bad factor is refused by name.
#[test]
fn each_spread_factor_s_model_is_the_separate_fit() {
    let (train, _) = synthetic(&STYLES, 5);
    let factors = [1.0, 0.5, 2.0];
    for residual in [true, false] {
        let params = StyleModelParams::new()
            .neutral(Some("neutral".into()))
            .residual(residual);
        let models = params
            .clone()
            .check()
            .expect("parameters")
            .fit_spread_factors(&train, &factors)
            .expect("training");
        assert_eq!(models.len(), factors.len());
        let mut files = Vec::new();
        for (model, &f) in models.iter().zip(&factors) {
            let alone = params
                .clone()
                .spread_factor(f)
                .fit(&train)
                .expect("training");
            let file = model.to_json().expect("json");
            assert_eq!(
                file,
                alone.to_json().expect("json"),
                "residual {residual}, factor {f}"
            );
            files.push(file);
        }
        assert!(
            files[0] != files[1] && files[1] != files[2],
            "residual {residual}"
        );
    }
    let e = StyleModelParams::new()
        .check()
        .expect("parameters")
        .fit_spread_factors(&train, &[1.0, -2.0])
        .expect_err("a negative factor");
    assert!(
        matches!(
            e,
            PipelineError::InvalidParameter {
                name: "spread_factor",
                ..
            }
        ),
        "{e:?}"
    );
}

/// `fit_translator_variants`: each variant's model is that variant's own fit, to the bit (as model files), for
/// the pairing, the paper's form and a translation λ with a neuron cap; the variants' models differ; a variant
/// that changes more than its translators is refused by name.
#[test]
fn each_translator_variant_s_model_is_the_variant_s_own_fit() {
    let (train, _) = synthetic(&STYLES, 5);
    let shared = StyleModelParams::new().neutral(Some("neutral".into()));
    let variants = [
        shared.clone(),
        shared
            .clone()
            .pairing(motionstyle_pipeline::Pairing::Nearest),
        shared.clone().residual(false),
        shared.clone().translate_lambda(0.01).translate_neurons(4),
    ];
    let valid = shared.clone().check().expect("parameters");
    let models = valid
        .fit_translator_variants(&train, &variants)
        .expect("training");
    assert_eq!(models.len(), variants.len());
    let mut files = Vec::new();
    for (k, (model, v)) in models.iter().zip(&variants).enumerate() {
        let file = model.to_json().expect("json");
        let alone = v.fit(&train).expect("training");
        assert_eq!(file, alone.to_json().expect("json"), "variant {k}");
        files.push(file);
    }
    for (k, f) in files.iter().enumerate() {
        assert!(
            files[k + 1..].iter().all(|g| g != f),
            "variant {k}'s model repeats a later one"
        );
    }
    assert!(
        valid
            .fit_translator_variants(&train, &[])
            .expect("no variants")
            .is_empty()
    );
    let e = valid
        .fit_translator_variants(&train, &[shared.clone().components(3)])
        .expect_err("a variant with other components");
    assert!(
        matches!(
            e,
            PipelineError::InvalidParameter {
                name: "variants",
                ..
            }
        ),
        "{e:?}"
    );
}
