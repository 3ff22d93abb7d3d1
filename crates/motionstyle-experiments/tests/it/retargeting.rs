//! Cross-skeleton translation (issue 18, the synthetic figure): a model trained on the walkers of one rig
//! translates the held-out neutral walks of another rig, and a model trained on that rig's own walks judges the
//! outputs (METHOD §7's translation figures through [`evaluate_translation`]): recognised as the target style,
//! inputs judged neutral, and the variety of the outputs.

use motionstyle_experiments::evaluation::evaluate_translation;
use motionstyle_pipeline::{LabelledClip, StyleModel, StyleModelParams};
use motionstyle_synth::{Rig, SynthParams};

const STYLES: [&str; 3] = ["neutral", "happy", "sad"];

/// Training takes (takes 1-2) and held-out takes (take 3) of the synthetic walkers on `rig`.
fn takes(rig: Rig) -> (Vec<LabelledClip>, Vec<LabelledClip>) {
    let all = SynthParams::new()
        .actors(3)
        .takes_per_style(3)
        .styles(&STYLES)
        .seed(11)
        .rig(rig)
        .generate()
        .expect("synthetic walkers");
    let (test, train): (Vec<_>, Vec<_>) = all.into_iter().partition(|t| t.take.ends_with('3'));
    (
        train.into_iter().map(LabelledClip::from).collect(),
        test.into_iter().map(LabelledClip::from).collect(),
    )
}

fn model(train: &[LabelledClip]) -> StyleModel {
    let params = StyleModelParams::new().neutral(Some("neutral".into()));
    params.fit(train).expect("training")
}

#[test]
fn a_model_of_one_rig_translates_another_rigs_walks_into_styles_its_own_judge_recognises() {
    let rigs = [Rig::Standard, Rig::Mixamo, Rig::Smpl];
    let data: Vec<_> = rigs.iter().map(|&r| takes(r)).collect();
    let models: Vec<StyleModel> = data.iter().map(|(train, _)| model(train)).collect();
    // (model's rig, clips' rig, target): measured recognised share, inputs judged neutral, variety.
    // (model's rig, clips' rig, target, measured variety): every translation recognised by the clips' rig's own
    // model, every input judged neutral by it (before the model detected its up axis, the Z-up Mixamo rig's own
    // model judged 5/6 translations and 2/3 inputs right: it looked for feet and headings about Y).
    let measured = [
        (0, 1, "happy", 0.711399),
        (0, 1, "sad", 0.827069),
        (0, 2, "happy", 0.783494),
        (0, 2, "sad", 0.771912),
        (1, 0, "happy", 0.740759),
        (1, 0, "sad", 0.732853),
        (1, 2, "happy", 0.772149),
        (1, 2, "sad", 0.773693),
        (2, 0, "happy", 0.737525),
        (2, 0, "sad", 0.760694),
        (2, 1, "happy", 0.709679),
        (2, 1, "sad", 0.923596),
    ];
    for (a, b, target, variety) in measured {
        let (train_b, test_b) = &data[b];
        let opposite = if target == "happy" { "sad" } else { "happy" };
        let e = evaluate_translation(&models[a], &models[b], train_b, test_b, target, opposite)
            .expect("the evaluation runs");
        let t = &e.translation;
        eprintln!(
            "{:?} model on {:?} walks → {target}: recognised {:.4}, inputs neutral {:.4}, variety {:.6}",
            rigs[a], rigs[b], t.recognized_as_target, e.inputs_recognized_as_neutral, t.variety
        );
        let what = format!("{:?} model on {:?} walks → {target}", rigs[a], rigs[b]);
        assert_eq!(t.recognized_as_target, 1.0, "{what}: {:?}", t.confusion);
        assert_eq!(
            e.inputs_recognized_as_neutral, 1.0,
            "{what}: {:?}",
            e.input_confusion
        );
        // METHOD §7 calls 0.5-1.5 sane; the figure is deterministic, the bound allows rounding across platforms.
        assert!(
            (t.variety - variety).abs() < 5e-4,
            "{what}: variety {}",
            t.variety
        );
    }
}
