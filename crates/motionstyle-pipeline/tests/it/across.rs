//! A model trained on one skeleton, used on clips of another (issue 18 item 4): synthetic walkers on the
//! standard rig train it; the same walks on a Mixamo-like and an SMPL-like rig (other names, units, up axis,
//! rest pose and channel order) are classified and translated through the canonical humanoid.

use motionstyle_mocap::cycles::CycleParams;
use motionstyle_mocap::pose::{Axis, PoseEncoderParams};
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
    params.fit(train).expect("training")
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
        // Measured: on either rig, 6/6 translations recognised by the rig's own model and 3/3 inputs judged
        // neutral. Before models read their up axis from their training takes, Mixamo's (Z up) gave 5/6 and 2/3:
        // it looked for foot strikes and headings about Y.
        assert_eq!(
            (recognised, total),
            (6, 6),
            "{rig:?}: translations recognised by the rig's own model"
        );
        assert_eq!(
            (neutral_kept, neutral),
            (3, 3),
            "{rig:?}: inputs judged neutral"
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

#[test]
fn a_model_reads_its_up_axis_from_its_training_takes_unless_it_is_given() {
    let (train, _) = takes(Rig::Mixamo);
    let clips: Vec<_> = train.iter().map(|t| &t.clip).collect();
    let up = |p: &StyleModelParams| (p.cycle_params().given_up_axis(), p.pose_params().given_up());
    // Nothing given: the Mixamo rig stands along Z; the standard walkers along Y.
    let auto = StyleModelParams::new();
    assert_eq!(up(&auto.with_detected_up(&clips)), (Some(2), Some(Axis::Z)));
    let (standard, _) = takes(Rig::Standard);
    let standard: Vec<_> = standard.iter().map(|t| &t.clip).collect();
    assert_eq!(
        up(&auto.with_detected_up(&standard)),
        (Some(1), Some(Axis::Y))
    );
    // One given: kept, and the other follows it; both given: both kept.
    let cycles_y = StyleModelParams::new().cycles(CycleParams::new().up_axis(1));
    assert_eq!(
        up(&cycles_y.with_detected_up(&clips)),
        (Some(1), Some(Axis::Y))
    );
    let pose_x = StyleModelParams::new().pose(PoseEncoderParams::new().up(Axis::X));
    assert_eq!(
        up(&pose_x.with_detected_up(&clips)),
        (Some(0), Some(Axis::X))
    );
    let both = cycles_y.pose(PoseEncoderParams::new().up(Axis::X));
    assert_eq!(up(&both.with_detected_up(&clips)), (Some(1), Some(Axis::X)));
    // The model keeps what it trained with, through its file too.
    let m = auto.fit(&train).expect("training");
    let back = StyleModel::from_json(&m.to_json().expect("JSON"), "m.json").expect("read back");
    for m in [&m, &back] {
        assert_eq!((m.cycle_params().up(), m.encoder().up()), (2, Axis::Z));
    }
}
