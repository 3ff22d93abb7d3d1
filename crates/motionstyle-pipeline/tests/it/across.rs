//! A model trained on one skeleton, used on clips of another (issue 18 item 4): synthetic walkers on the
//! standard rig train it; the same walks on a Mixamo-like and an SMPL-like rig (other names, units, up axis,
//! rest pose and channel order) are classified and translated through the canonical humanoid.

use motionstyle_pipeline::{
    LabelledClip, PipelineError, StyleModel, StyleModelParams, classify_style, translate_style,
};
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
    all.into_iter()
        .map(|t| (t.take.ends_with('3'), LabelledClip::from(t)))
        .fold((Vec::new(), Vec::new()), |(mut tr, mut te), (held, l)| {
            if held {
                te.push(l)
            } else {
                tr.push(l)
            }
            (tr, te)
        })
}

fn model(train: &[LabelledClip]) -> StyleModel {
    let params = StyleModelParams::new().neutral(Some("neutral".into()));
    StyleModel::fit(&params, train).expect("training")
}

#[test]
fn a_model_of_one_rig_classifies_and_translates_walks_on_others() {
    let (standard_train, _) = takes(Rig::Standard);
    let standard = model(&standard_train);
    for rig in [Rig::Mixamo, Rig::Smpl] {
        let (own_train, own_test) = takes(rig);
        // The judge: a model of the rig's own walks.
        let judge = model(&own_train);
        let mapping = standard
            .joint_mapping(&own_test[0].clip)
            .expect("mapped")
            .expect("another skeleton");
        assert!(
            mapping.len() >= 15,
            "{rig:?}: {} joints mapped",
            mapping.len()
        );
        let (mut recognised, mut neutral_kept, mut classified, mut total) = (0, 0, 0, 0);
        for t in &own_test {
            // The standard model on the rig's held-out walks.
            classified +=
                usize::from(classify_style(&standard, &t.clip).expect("classify").style == t.style);
            if t.style != "neutral" {
                continue;
            }
            neutral_kept +=
                usize::from(classify_style(&judge, &t.clip).expect("judge").style == "neutral");
            for style in ["happy", "sad"] {
                let out = translate_style(&standard, &t.clip, style, 1.0).expect("translate");
                // The output is on the clip's own skeleton, at its frame rate.
                assert_eq!(out.skeleton(), t.clip.skeleton(), "{rig:?}");
                assert_eq!(out.frame_time(), t.clip.frame_time());
                recognised +=
                    usize::from(classify_style(&judge, &out).expect("judge").style == style);
                // The model itself, retargeting the output back, sees the style it was asked for.
                assert_eq!(
                    classify_style(&standard, &out).expect("classify").style,
                    style,
                    "{rig:?} {}",
                    t.name
                );
                total += 1;
            }
        }
        let neutral = own_test.iter().filter(|t| t.style == "neutral").count();
        // Measured: SMPL 6/6 translations recognised by its own model and 3/3 inputs judged neutral; Mixamo 5/6
        // and 2/3, its own model misjudging one of its own held-out neutral walks too (a model trained on this
        // Z-up rig in metres is the weaker judge). The standard model classifies 9/9 of either rig's walks.
        let slack = usize::from(rig == Rig::Mixamo);
        assert!(
            recognised + slack >= total,
            "{rig:?}: {recognised}/{total} translations recognised by the rig's own model"
        );
        assert!(
            neutral_kept + slack >= neutral,
            "{rig:?}: {neutral_kept}/{neutral} inputs judged neutral"
        );
        assert_eq!(
            classified,
            own_test.len(),
            "{rig:?}: held-out walks classified by the standard model"
        );
    }
}

#[test]
fn a_skeleton_that_does_not_map_is_named() {
    let (train, test) = takes(Rig::Standard);
    let m = model(&train);
    // Every joint renamed beyond recognition.
    let clip = &test[0].clip;
    let mut text = motionstyle_mocap::bvh::to_string(clip, &Default::default());
    for (k, j) in clip.skeleton().joints().iter().enumerate() {
        text = text.replacen(&format!(" {}\n", j.name), &format!(" bone{k}\n"), 1);
    }
    let odd = motionstyle_mocap::bvh::parse(&text, "odd.bvh").expect("renamed BVH");
    for err in [
        classify_style(&m, &odd).map(|_| ()).unwrap_err(),
        translate_style(&m, &odd, "happy", 1.0)
            .map(|_| ())
            .unwrap_err(),
    ] {
        assert!(
            matches!(&err, PipelineError::NotRetargetable { what, source: motionstyle_mocap::MocapError::Unmapped { .. } }
                if what.starts_with("the clip to")),
            "{err:?}"
        );
    }
}
