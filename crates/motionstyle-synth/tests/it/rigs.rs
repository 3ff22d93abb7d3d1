//! Walkers on other skeletons (issue 18 item 5): the standard walk retargeted onto the Mixamo-like and SMPL-like
//! rigs keeps its timing, stands on the floor in the rig's own units and up axis, and does not slide its feet.

use motionstyle_mocap::fk::ForwardKinematics;
use motionstyle_mocap::retarget::{Axis, HumanJoint, HumanRest, JointMap, Preset};
use motionstyle_mocap::{Clip, MocapError};
use motionstyle_synth::{Actor, Rig, Style, SynthParams, WalkParams, rig_skeleton};

fn walk(rig: Rig) -> Clip {
    WalkParams::new(Actor::random("a", 5), Style::require("happy").unwrap())
        .cycles(3)
        .seed(11)
        .rig(rig)
        .generate()
        .unwrap()
}

#[test]
fn the_standard_rig_is_todays_walker_to_the_bit() {
    let a = WalkParams::new(Actor::random("a", 5), Style::require("happy").unwrap())
        .cycles(3)
        .seed(11)
        .generate()
        .unwrap();
    let b = walk(Rig::Standard);
    assert_eq!(a.skeleton(), b.skeleton());
    assert!(
        a.motion()
            .iter()
            .zip(b.motion().iter())
            .all(|(x, y)| x.to_bits() == y.to_bits())
    );
    let set = SynthParams::new()
        .actors(1)
        .takes_per_style(1)
        .styles(&["sad"]);
    let (p, q) = (
        set.generate().unwrap(),
        set.clone().rig(Rig::Standard).generate().unwrap(),
    );
    assert_eq!(p[0].clip, q[0].clip);
}

#[test]
fn rigs_have_their_own_names_units_axes_and_rest_pose() {
    let standard = walk(Rig::Standard);
    for (rig, joints, root, preset, up, forward) in [
        (
            Rig::Mixamo,
            22,
            "mixamorig:Hips",
            Preset::Mixamo,
            Axis::PosZ,
            Axis::NegY,
        ),
        (
            Rig::Smpl,
            24,
            "Pelvis",
            Preset::Smpl,
            Axis::PosY,
            Axis::PosZ,
        ),
    ] {
        let clip = walk(rig);
        assert_eq!(
            clip.skeleton(),
            &rig_skeleton(rig, Actor::random("a", 5).scale).unwrap()
        );
        assert_eq!(clip.skeleton().len(), joints, "{rig:?}");
        assert_eq!(clip.skeleton().joint(0).name, root);
        assert_eq!(
            (clip.frames(), clip.frame_time()),
            (standard.frames(), standard.frame_time())
        );
        let map = JointMap::auto(clip.skeleton()).unwrap();
        assert_eq!(map.preset(), Some(preset), "{rig:?}");
        let rest = HumanRest::new(clip.skeleton(), &map).unwrap();
        assert_eq!((rest.up(), rest.forward()), (up, forward), "{rig:?}");
        // Determinism: the same parameters give the same bits.
        let again = walk(rig);
        assert!(
            clip.motion()
                .iter()
                .zip(again.motion().iter())
                .all(|(x, y)| x.to_bits() == y.to_bits())
        );
    }
    // Units: 91 cm of leg in metres, 79 cm in inches (scale 1).
    let leg = |rig| {
        let sk = rig_skeleton(rig, 1.0).unwrap();
        HumanRest::new(&sk, &JointMap::auto(&sk).unwrap())
            .unwrap()
            .leg_length()
    };
    assert!((leg(Rig::Mixamo) - 0.91).abs() < 1e-12);
    assert!((leg(Rig::Smpl) - 79.0 / 2.54).abs() < 1e-12);
    match rig_skeleton(Rig::Smpl, 0.0) {
        Err(MocapError::InvalidParameter { name, .. }) => assert_eq!(name, "scale"),
        other => panic!("expected InvalidParameter, got {other:?}"),
    }
}

/// Ankle heights and stance-foot sliding, in leg lengths: the lowest ankle, and the mean horizontal speed of the
/// slower ankle (the planted one), in leg lengths per second.
fn feet(clip: &Clip, up: usize) -> (f64, f64) {
    let sk = clip.skeleton();
    let map = JointMap::auto(sk).unwrap();
    let leg = HumanRest::new(sk, &map).unwrap().leg_length();
    let j = |h| sk.require(map.get(h).unwrap()).unwrap();
    let (l, r) = (j(HumanJoint::LeftFoot), j(HumanJoint::RightFoot));
    let p = ForwardKinematics::new(sk).positions(clip.motion()).unwrap();
    let h: Vec<usize> = (0..3).filter(|&a| a != up).collect();
    let mut lowest = f64::INFINITY;
    let mut slide = 0.0;
    for f in 1..clip.frames() {
        let speed = |k: usize| {
            let d: f64 = h
                .iter()
                .map(|&a| (p[[f, k, a]] - p[[f - 1, k, a]]).powi(2))
                .sum();
            d.sqrt() / clip.frame_time() / leg
        };
        slide += speed(l).min(speed(r));
        lowest = lowest.min(p[[f, l, up]].min(p[[f, r, up]]) / leg);
    }
    (lowest, slide / (clip.frames() - 1) as f64)
}

#[test]
fn the_retargeted_walk_stands_on_the_floor_without_sliding_much_more() {
    let (low0, slide0) = feet(&walk(Rig::Standard), 1);
    eprintln!("standard: lowest ankle {low0:.4} legs, stance slide {slide0:.4} legs/s");
    for (rig, up) in [(Rig::Mixamo, 2), (Rig::Smpl, 1)] {
        let (low, slide) = feet(&walk(rig), up);
        eprintln!("{rig:?}: lowest ankle {low:.4} legs, stance slide {slide:.4} legs/s");
        assert!((low - low0).abs() < 0.02, "{rig:?}: {low} vs {low0}");
        assert!(slide < slide0 + 0.02, "{rig:?}: {slide} vs {slide0}");
    }
}
