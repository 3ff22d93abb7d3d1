//! End-to-end tests of the facade's API, as a user of the `motionstyle` crate calls it: train on synthetic
//! walkers, classify held-out takes, translate, save and load the model, and carry the results through the
//! motion file formats.

use motionstyle::mocap::bvh;
use motionstyle::mocap::cycles::Segmentation;
use motionstyle::mocap::gltf;
use motionstyle::synth::SynthParams;
use motionstyle::{
    Clip, LabelledClip, PipelineError, StyleModel, StyleModelParams, classify_style,
    translate_blend, translate_style,
};

const STYLES: [&str; 3] = ["neutral", "sad", "happy"];

/// Synthetic walkers: three actors, three takes of each style; take `003` of every actor and style is held out.
fn takes() -> (Vec<LabelledClip>, Vec<LabelledClip>) {
    let all: Vec<LabelledClip> = SynthParams::new()
        .actors(3)
        .takes_per_style(3)
        .styles(&STYLES)
        .seed(7)
        .generate()
        .expect("synthetic walkers")
        .into_iter()
        .map(LabelledClip::from)
        .collect();
    all.into_iter().partition(|t| !t.name.ends_with("_003"))
}

fn model(train: &[LabelledClip]) -> StyleModel {
    StyleModelParams::new()
        .neutral(Some("neutral".into()))
        .fit(train)
        .expect("train")
}

#[test]
fn held_out_takes_are_classified_by_their_style() {
    let (train, test) = takes();
    let model = model(&train);
    assert_eq!(model.styles(), ["happy", "neutral", "sad"]);
    for t in &test {
        let c = classify_style(&model, &t.clip).expect("classify");
        assert_eq!(c.style, t.style, "{}: {c:?}", t.name);
    }
}

#[test]
fn translations_are_recognised_and_intensity_zero_gives_the_input_back() {
    let (train, test) = takes();
    let model = model(&train);
    for t in test.iter().filter(|t| t.style == "neutral") {
        for target in ["sad", "happy"] {
            let out = translate_style(&model, &t.clip, target, 1.0).expect("translate");
            assert_eq!(out.skeleton(), t.clip.skeleton());
            assert_eq!(out.frame_time(), t.clip.frame_time());
            assert!(out.motion().iter().all(|v| v.is_finite()));
            let c = classify_style(&model, &out).expect("classify the translation");
            assert_eq!(c.style, target, "{} → {target}: {c:?}", t.name);
        }
        let same = translate_style(&model, &t.clip, "sad", 0.0).expect("intensity 0");
        let worst = (&same.motion() - &t.clip.motion())
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(
            worst < 1e-9,
            "{}: intensity 0 moved a channel by {worst}",
            t.name
        );
        // A blend with one weight is the single-style translation.
        let one = translate_style(&model, &t.clip, "sad", 0.7).expect("translate");
        let blend = translate_blend(&model, &t.clip, &[("sad", 0.7)]).expect("blend");
        assert_eq!(one.motion(), blend.motion());
    }
}

#[test]
fn a_saved_model_loads_back_and_answers_alike() {
    let (train, test) = takes();
    let model = model(&train);
    let dir = std::env::temp_dir().join(format!("motionstyle-api-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("model.json");
    model.save(&path).expect("save");
    let loaded = StyleModel::load(&path).expect("load");
    for t in &test {
        let a = classify_style(&model, &t.clip).expect("classify");
        let b = classify_style(&loaded, &t.clip).expect("classify with the loaded model");
        assert_eq!(a.style, b.style);
        assert_eq!(a, b, "{}", t.name);
    }
    let input = &test
        .iter()
        .find(|t| t.style == "neutral")
        .expect("a neutral take")
        .clip;
    let a = translate_style(&model, input, "happy", 1.0).expect("translate");
    let b = translate_style(&loaded, input, "happy", 1.0).expect("translate with the loaded model");
    assert_eq!(
        a.motion(),
        b.motion(),
        "a loaded model translates to the same bits"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn translations_survive_bvh_and_gltf() {
    let (train, test) = takes();
    let model = model(&train);
    let input = &test
        .iter()
        .find(|t| t.style == "neutral")
        .expect("a neutral take")
        .clip;
    let out = translate_style(&model, input, "sad", 1.0).expect("translate");

    // BVH with the default (exact) number formatting reads back to the same clip.
    let text = bvh::to_string(&out, &bvh::WriteOptions::new());
    let back: Clip = bvh::parse(&text, "translated.bvh").expect("read the written BVH");
    assert_eq!(back.skeleton(), out.skeleton());
    assert_eq!(back.frame_time(), out.frame_time());
    assert_eq!(back.motion(), out.motion());
    // ... and the read-back clip is still classified as the target.
    assert_eq!(
        classify_style(&model, &back).expect("classify").style,
        "sad"
    );

    // glTF binary: the GLB header (magic, version 2, the file's own length).
    let glb = gltf::to_glb(&[("sad", &out)], &gltf::WriteOptions::new()).expect("GLB");
    assert_eq!(&glb[0..4], b"glTF");
    assert_eq!(u32::from_le_bytes([glb[4], glb[5], glb[6], glb[7]]), 2);
    assert_eq!(
        u32::from_le_bytes([glb[8], glb[9], glb[10], glb[11]]) as usize,
        glb.len()
    );
}

#[test]
fn bad_requests_get_typed_errors() {
    let (train, test) = takes();
    let model = model(&train);
    let input = &test[0].clip;
    match translate_style(&model, input, "elderly", 1.0) {
        Err(PipelineError::UnknownStyle { style, known }) => {
            assert_eq!(style, "elderly");
            assert!(known.iter().any(|k| k == "sad"), "{known:?}");
        }
        other => panic!("expected UnknownStyle, got {other:?}"),
    }
    match translate_style(&model, input, "sad", f64::NAN) {
        Err(PipelineError::InvalidParameter { name, .. }) => assert_eq!(name, "intensity"),
        other => panic!("expected InvalidParameter(intensity), got {other:?}"),
    }
    // A clip on another skeleton: the root renamed, so that no joint plays the hips.
    let text = bvh::to_string(input, &bvh::WriteOptions::new());
    let root = &input.skeleton().joint(0).name;
    let renamed = text.replacen(&format!("ROOT {root}"), "ROOT bone_other", 1);
    let other = bvh::parse(&renamed, "other.bvh").expect("renamed BVH");
    match classify_style(&model, &other) {
        Err(PipelineError::NotRetargetable {
            what,
            source: motionstyle::mocap::MocapError::Unmapped { .. },
        }) => assert_eq!(what, "the clip to classify"),
        other => panic!("expected NotRetargetable (unmapped), got {other:?}"),
    }
    // A body standing still (every frame the first) has no gait cycle for a model that classifies cycles only.
    let cycles_only = StyleModelParams::new()
        .segmentation(Segmentation::Cycles)
        .fit(&train)
        .expect("train on cycles");
    let first = input.motion().row(0).to_owned();
    let mut still = input.motion().to_owned();
    still
        .rows_mut()
        .into_iter()
        .for_each(|mut r| r.assign(&first));
    let still = input.with_motion(still).expect("still clip");
    assert!(matches!(
        classify_style(&cycles_only, &still),
        Err(PipelineError::NoCycle { .. })
    ));
    // The default model (segmentation Auto) answers, and says the answer is of a whole clip, not of cycles.
    let guess = classify_style(&model, &still).expect("a whole-clip verdict");
    assert!(guess.whole_clip);
    assert_eq!(guess.cycles.len(), 1);
    assert_eq!(
        (guess.cycles[0].start, guess.cycles[0].end),
        (0, still.frames())
    );
    // One style only: nothing to tell apart.
    let one: Vec<LabelledClip> = train.iter().filter(|t| t.style == "sad").cloned().collect();
    assert!(matches!(
        StyleModelParams::new().fit(&one),
        Err(PipelineError::TooFewStyles(_))
    ));
}
