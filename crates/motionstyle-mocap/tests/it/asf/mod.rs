//! ASF/AMC import (issue 8): forward kinematics of the mapped clip against an independent implementation of the
//! ASF semantics, on the CMU walk and on a synthetic skeleton using every feature; typed errors naming the line.

use motionstyle_mocap::asf::{self, AngleUnit, Dof, ImportOptions};
use motionstyle_mocap::{ChannelKind, MocapError};
use ndarray::Array2;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

mod errors;
mod reference;

use reference::worst_difference;

#[test]
fn cmu_walk_maps_onto_a_clip_whose_fk_is_the_asf_fk() {
    let Some(dir) = motionstyle_testdata::cmu() else {
        return;
    };
    let skeleton = asf::read_asf(&dir.join("12.asf")).unwrap();
    assert_eq!(skeleton.bones.len(), 30);
    assert_eq!(skeleton.units.length, 0.45);
    let femur = &skeleton.bones[skeleton.find("lfemur").unwrap()];
    assert_eq!(
        (femur.axis, femur.axis_order),
        ([0.0, 0.0, 20.0], [0, 1, 2])
    );
    assert_eq!(femur.dof, [Dof::Rx, Dof::Ry, Dof::Rz]);
    assert_eq!(femur.limits, [(-160.0, 20.0), (-70.0, 70.0), (-60.0, 70.0)]);
    let amc = asf::read_amc(&dir.join("02_01.amc"), &skeleton).unwrap();
    assert_eq!(
        (amc.frames(), amc.first_frame(), amc.angle()),
        (343, 1, AngleUnit::Degrees)
    );

    let clip = asf::to_clip(&skeleton, &amc, &ImportOptions::default()).unwrap();
    assert_eq!(
        (clip.frames(), clip.skeleton().len(), clip.fps()),
        (343, 31, 120.0)
    );
    let scale = 2.54 / 0.45;
    let worst = worst_difference(&skeleton, &amc, &clip, scale);
    eprintln!("CMU 02_01: largest FK difference from the ASF semantics {worst:.3e} cm");
    assert!(worst < 1e-9, "{worst} cm");

    // With a zero `axis`, the channels are the AMC values themselves (dof rx ry rz → Zrotation Yrotation Xrotation).
    let lowerback = clip.skeleton().find("lowerback").unwrap();
    let kinds = &clip.skeleton().joint(lowerback).channels;
    assert_eq!(
        kinds,
        &[
            ChannelKind::ZRotation,
            ChannelKind::YRotation,
            ChannelKind::XRotation
        ]
    );
    let column = skeleton.root.order.len()
        + skeleton
            .bones
            .iter()
            .take_while(|b| b.name != "lowerback")
            .map(|b| b.dof.len())
            .sum::<usize>();
    let first = clip.skeleton().channel_range(lowerback).start;
    for (ours, theirs) in clip.motion().rows().into_iter().zip(amc.values().rows()) {
        for (k, v) in [theirs[column + 2], theirs[column + 1], theirs[column]]
            .iter()
            .enumerate()
        {
            assert!(
                (ours[first + k] - v).abs() < 1e-9,
                "{} vs {v}",
                ours[first + k]
            );
        }
    }
    // Bones without dofs (the hip joints) get no channels; their children sit at their ends.
    let hip = clip.skeleton().find("lhipjoint").unwrap();
    assert!(clip.skeleton().joint(hip).channels.is_empty());
}

/// A skeleton using what CMU does not: radians, an interleaved root order, a pre-set orientation and position,
/// rotation orders other than XYZ, dofs in odd orders, translation and length dofs, a bone without dofs, a bone
/// with translations only, infinite limits, a non-unit direction, comments and commas.
const SYNTHETIC_ASF: &str = "# synthetic\n:version 1.10\n:name test\n:units\n  mass 2.0\n  length 0.5\n  angle rad\n\
:documentation\n  anything: goes here\n:root\n  order RZ TX RX TY TZ RY\n  axis ZXY\n  position 1 2 3\n\
  orientation 0.1, -0.2, 0.3\n:bonedata\n  begin\n    id 1\n    name pelvis\n    direction 1 1 0\n    length 2\n\
    axis 0.1 0.2 0.3 ZYX\n    dof rz rx ty l\n    limits (-1 1)\n           (-inf inf)\n           (-5 5)\n\
           (0 1)\n  end\n  begin\n    name thigh\n    direction 0 -1 0\n    length 5\n    axis 0.5 -0.3 0.2 YXZ\n\
    dof ry rz rx\n  end\n  begin\n    name shin\n    direction 0.2 -1 0.1\n    length 4\n    axis 0 0 0.3 XYZ\n\
    dof rx\n  end\n  begin\n    name marker\n    direction 0 0 1\n    length 1\n  end\n  begin\n    name arm\n\
    direction -1 0 0\n    length 3\n    axis 0 0 0 XYZ\n    dof tz tx ty\n  end\n  begin\n    name hand\n\
    direction -1 0.5 0\n    length 1\n    axis 0.3 0 0 XZY\n    dof rz ry\n  end\n:hierarchy\n  begin\n\
    root arm pelvis\n    pelvis thigh marker\n    thigh shin\n    arm hand\n  end\n";

fn synthetic_amc(frames: &[Vec<f64>]) -> String {
    let parts: [(&str, usize); 7] = [
        ("root", 6),
        ("arm", 3),
        ("hand", 2),
        ("pelvis", 4),
        ("thigh", 3),
        ("shin", 1),
        ("marker", 0),
    ];
    let mut text = String::from("#!OML:ASF synthetic\n:FULLY-SPECIFIED\n:RADIANS\n");
    for (f, row) in frames.iter().enumerate() {
        text.push_str(&format!("{}\n", f + 1));
        let mut k = 0;
        // Bones in a different order from the ASF's: AMC lines are matched by name.
        for &(name, n) in parts.iter().rev() {
            let start = parts
                .iter()
                .take_while(|p| p.0 != name)
                .map(|p| p.1)
                .sum::<usize>();
            if n > 0 {
                let values: Vec<String> = row[start..start + n]
                    .iter()
                    .map(|v| v.to_string())
                    .collect();
                text.push_str(&format!("{name} {}\n", values.join(" ")));
            }
            k += n;
        }
        assert_eq!(k, row.len());
    }
    text
}

fn proptest_config() -> Config {
    Config {
        cases: 64,
        rng_seed: RngSeed::Fixed(0x5EED_A5F0),
        failure_persistence: None,
        ..Config::default()
    }
}

proptest! {
    #![proptest_config(proptest_config())]

    #[test]
    fn synthetic_skeleton_fk_equals_the_asf_fk(
        frames in prop::collection::vec(prop::collection::vec(-3.5f64..3.5, 19), 1..6),
    ) {
        let skeleton = asf::parse_asf(SYNTHETIC_ASF, "synthetic.asf").unwrap();
        let amc = asf::parse_amc(&synthetic_amc(&frames), "synthetic.amc", &skeleton).unwrap();
        // Values in AMC file order (root, arm, hand, pelvis...) are stored in ASF bone order.
        let names: Vec<&str> = skeleton.bones.iter().map(|b| b.name.as_str()).collect();
        prop_assert_eq!(names, ["arm", "hand", "pelvis", "thigh", "shin", "marker"]);
        let clip = asf::to_clip(&skeleton, &amc, &ImportOptions { fps: 30.0, scale: None }).unwrap();
        let worst = worst_difference(&skeleton, &amc, &clip, 2.54 / 0.5);
        prop_assert!(worst < 1e-9, "{}", worst);
        // Continuity: consecutive frames' Euler angles never differ by more than 180° per channel.
        for w in clip.motion().rows().into_iter().collect::<Vec<_>>().windows(2) {
            for (a, b) in w[0].iter().zip(w[1].iter()) {
                prop_assert!((a - b).abs() <= 180.0 + 1e-9);
            }
        }
    }
}

#[test]
fn synthetic_skeleton_keeps_units_limits_and_root_settings() {
    let skeleton = asf::parse_asf(SYNTHETIC_ASF, "synthetic.asf").unwrap();
    assert_eq!(
        (
            skeleton.units.mass,
            skeleton.units.length,
            skeleton.units.angle
        ),
        (2.0, 0.5, AngleUnit::Radians)
    );
    assert_eq!(skeleton.name.as_deref(), Some("test"));
    assert_eq!(
        skeleton.root.order,
        [Dof::Rz, Dof::Tx, Dof::Rx, Dof::Ty, Dof::Tz, Dof::Ry]
    );
    assert_eq!(skeleton.root.axis_order, [2, 0, 1]);
    assert_eq!(
        (skeleton.root.position, skeleton.root.orientation),
        ([1.0, 2.0, 3.0], [0.1, -0.2, 0.3])
    );
    let pelvis = &skeleton.bones[skeleton.find("pelvis").unwrap()];
    assert_eq!(
        pelvis.limits,
        [
            (-1.0, 1.0),
            (f64::NEG_INFINITY, f64::INFINITY),
            (-5.0, 5.0),
            (0.0, 1.0)
        ]
    );
    assert_eq!(pelvis.id, Some(1));
    let h = std::f64::consts::FRAC_1_SQRT_2;
    assert!((pelvis.direction[0] - h).abs() < 1e-15 && (pelvis.direction[1] - h).abs() < 1e-15);
    assert_eq!(skeleton.num_values(), 19);
    // Children of a bone with translation or length dofs carry position channels; the others do not.
    let amc = asf::parse_amc(&synthetic_amc(&[vec![0.0; 19]]), "rest.amc", &skeleton).unwrap();
    let clip = asf::to_clip(&skeleton, &amc, &ImportOptions::default()).unwrap();
    let has_positions = |name: &str| {
        let j = clip.skeleton().find(name).unwrap();
        clip.skeleton()
            .joint(j)
            .channels
            .contains(&ChannelKind::XPosition)
    };
    assert!(
        has_positions("root")
            && has_positions("thigh")
            && has_positions("marker")
            && has_positions("hand")
    );
    assert!(!has_positions("pelvis") && !has_positions("arm") && !has_positions("shin"));
    let marker = clip.skeleton().find("marker").unwrap();
    assert!(
        clip.skeleton()
            .joint(marker)
            .channels
            .iter()
            .all(|k| k.is_position())
    );
}

#[test]
fn import_options_are_validated() {
    let skeleton = asf::parse_asf(SYNTHETIC_ASF, "synthetic.asf").unwrap();
    let amc = asf::parse_amc(&synthetic_amc(&[vec![0.1; 19]]), "one.amc", &skeleton).unwrap();
    for options in [
        ImportOptions {
            fps: 0.0,
            scale: None,
        },
        ImportOptions {
            fps: f64::NAN,
            scale: None,
        },
        ImportOptions {
            fps: 120.0,
            scale: Some(-1.0),
        },
    ] {
        let err = asf::to_clip(&skeleton, &amc, &options).unwrap_err();
        assert!(matches!(err, MocapError::InvalidParameter { .. }), "{err}");
    }
    let other = asf::parse_asf(":root\n order TX\n", "tiny.asf").unwrap();
    let err = asf::to_clip(&other, &amc, &ImportOptions::default()).unwrap_err();
    assert!(
        matches!(
            err,
            MocapError::ChannelMismatch {
                expected: 1,
                got: 19
            }
        ),
        "{err}"
    );
    let tiny = asf::parse_amc("1\nroot 2.5\n2\nroot 3\n", "tiny.amc", &other).unwrap();
    let clip = asf::to_clip(
        &other,
        &tiny,
        &ImportOptions {
            fps: 60.0,
            scale: Some(1.0),
        },
    )
    .unwrap();
    assert_eq!(
        clip.motion(),
        Array2::from_shape_vec((2, 3), vec![2.5, 0.0, 0.0, 3.0, 0.0, 0.0]).unwrap()
    );
}
