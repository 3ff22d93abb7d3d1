//! Retargeting real takes (issue 18): a Bandai-Namco walk, the CMU ASF/AMC walk and the Mixamo-like synthetic rig,
//! round trips A → B → A and A → B → C → A. Skips with a printed reason when ../shared/data is absent.

use std::path::Path;

use motionstyle_mocap::retarget::{HumanJoint, HumanRest, JointMap, Preset, retarget};
use motionstyle_mocap::{Clip, Skeleton, asf, bvh};
use motionstyle_synth::{Rig, rig_skeleton};

use crate::retarget::{angle_between, joint_positions, local_rotation};

fn bandai_walk() -> Option<Clip> {
    let dir = motionstyle_testdata::bandai()?;
    Some(
        bvh::read_file(&dir.join("dataset-2/dataset-2_walk_normal_001.bvh"))
            .expect("the Bandai take reads"),
    )
}

fn cmu_walk() -> Option<Clip> {
    let dir = motionstyle_testdata::cmu()?;
    Some(
        asf::read_file(
            &dir.join("12.asf"),
            &dir.join("02_01.amc"),
            &asf::ImportOptions::default(),
        )
        .expect("the CMU walk reads"),
    )
}

fn mixamo() -> Skeleton {
    rig_skeleton(Rig::Mixamo, 1.0).expect("the Mixamo-like rig builds")
}

/// Worst errors of a round trip, measured on the original skeleton.
#[derive(Debug)]
struct Errors {
    /// Largest end-effector (head, hands, feet, toes) position error over all frames, in leg lengths.
    end_effector: f64,
    /// Largest local-rotation error of a mapped joint over all frames, in degrees.
    angle: f64,
}

/// `clip` retargeted through `via` in turn and back onto its own skeleton.
fn round_trip(clip: &Clip, via: &[&Skeleton]) -> (Clip, Errors) {
    let home = JointMap::auto(clip.skeleton()).unwrap();
    let mut cur = clip.clone();
    let mut cur_map = home.clone();
    for sk in via {
        let map = JointMap::auto(sk).unwrap();
        cur = retarget(&cur, &cur_map, sk, &map).unwrap();
        cur_map = map;
    }
    let back = retarget(&cur, &cur_map, clip.skeleton(), &home).unwrap();
    assert_eq!(back.skeleton(), clip.skeleton());
    assert_eq!(back.frame_time(), clip.frame_time());
    let leg = HumanRest::new(clip.skeleton(), &home).unwrap().leg_length();
    let (p, q) = (joint_positions(clip), joint_positions(&back));
    let mut end_effector: f64 = 0.0;
    for h in [
        HumanJoint::Head,
        HumanJoint::LeftHand,
        HumanJoint::RightHand,
        HumanJoint::LeftFoot,
        HumanJoint::RightFoot,
        HumanJoint::LeftToes,
        HumanJoint::RightToes,
    ] {
        let Some(name) = home.get(h) else { continue };
        let j = clip.skeleton().require(name).unwrap();
        for f in 0..clip.frames() {
            let d: f64 = (0..3).map(|a| (p[[f, j, a]] - q[[f, j, a]]).powi(2)).sum();
            end_effector = end_effector.max(d.sqrt() / leg);
        }
    }
    let mut angle: f64 = 0.0;
    for (_, name) in home.iter() {
        let j = clip.skeleton().require(name).unwrap();
        for f in 0..clip.frames() {
            angle = angle.max(angle_between(
                &local_rotation(clip, f, j),
                &local_rotation(&back, f, j),
            ));
        }
    }
    (
        back,
        Errors {
            end_effector,
            angle,
        },
    )
}

#[test]
fn presets_find_the_bandai_and_cmu_skeletons() {
    let (Some(bandai), Some(cmu)) = (bandai_walk(), cmu_walk()) else {
        return;
    };
    let b = JointMap::auto(bandai.skeleton()).unwrap();
    assert_eq!(b.preset(), Some(Preset::Bandai));
    assert_eq!(b.len(), 21);
    assert_eq!(b.get(HumanJoint::LeftUpperArm), Some("UpperArm_L"));
    assert_eq!(b.get(HumanJoint::RightToes), Some("Toes_R"));
    let c = JointMap::auto(cmu.skeleton()).unwrap();
    assert_eq!(c.preset(), Some(Preset::Cmu));
    assert_eq!(c.len(), 22);
    assert_eq!(c.get(HumanJoint::UpperChest), Some("thorax"));
    assert_eq!(c.get(HumanJoint::LeftHand), Some("lwrist"));
    let m = JointMap::auto(&mixamo()).unwrap();
    assert_eq!(m.preset(), Some(Preset::Mixamo));
    assert_eq!(m.len(), 22);
    // Leg lengths: the units of each (Bandai and CMU in centimetres, the rig in metres).
    let leg = |sk: &Skeleton, m: &JointMap| HumanRest::new(sk, m).unwrap().leg_length();
    let (lb, lc, lm) = (
        leg(bandai.skeleton(), &b),
        leg(cmu.skeleton(), &c),
        leg(&mixamo(), &m),
    );
    eprintln!("leg lengths: Bandai {lb:.3} cm, CMU {lc:.3} cm, Mixamo-like rig {lm:.4} m");
    assert!((lb - 80.07).abs() < 0.01, "{lb}");
    assert!((lm - 0.91).abs() < 1e-12, "{lm}");
    assert!((lc - 78.61).abs() < 0.01, "{lc}");
}

/// The figure of issue 18: a round trip of a real take keeps the end effectors within 1 % of the leg length and
/// the mapped joints' angles within 1°. Measured far below both (rounding only), and bounded near what it is.
#[test]
fn bandai_round_trips_through_cmu_and_the_mixamo_rig() {
    let (Some(bandai), Some(cmu)) = (bandai_walk(), cmu_walk()) else {
        return;
    };
    let rig = mixamo();
    for (label, via) in [
        ("Bandai → CMU → Bandai", vec![cmu.skeleton()]),
        ("Bandai → Mixamo-like → Bandai", vec![&rig]),
        (
            "Bandai → CMU → Mixamo-like → Bandai",
            vec![cmu.skeleton(), &rig],
        ),
    ] {
        let (_, e) = round_trip(&bandai, &via);
        eprintln!("{label}: {e:?}");
        // Bandai's non-root position channels differ from their offsets by up to ~1e-5 cm; the way back writes the
        // offsets (measured: 2.2e-7 leg lengths). The rotations come back to rounding (measured: 1.3e-13°).
        assert!(e.end_effector < 1e-6, "{label}: {e:?}");
        assert!(e.angle < 1e-6, "{label}: {e:?}");
    }
}

/// The CMU skeleton has joints the others lack (an upper neck, a thorax the Bandai one has no counterpart for): what
/// passes through Bandai loses their own motion, and the round trip shows how much.
#[test]
fn cmu_round_trips_keep_what_both_skeletons_map() {
    let Some(cmu) = cmu_walk() else { return };
    let rig = mixamo();
    let (_, e) = round_trip(&cmu, &[&rig]);
    eprintln!("CMU → Mixamo-like → CMU: {e:?}");
    // Measured: 1.74 % of the leg (the head moves with the upper neck's dropped rotation), 12.7° (the head's
    // local rotation absorbs the upper neck's).
    assert!(e.end_effector < 0.02, "{e:?}");
    assert!(e.angle < 13.0, "{e:?}");
    if let Some(bandai) = bandai_walk() {
        let (_, e) = round_trip(&cmu, &[bandai.skeleton()]);
        eprintln!("CMU → Bandai → CMU: {e:?}");
        // Measured: 2.44 % (the thorax and the upper neck follow their parents), 12.7°.
        assert!(e.end_effector < 0.03, "{e:?}");
        assert!(e.angle < 13.0, "{e:?}");
    }
}

/// The retargeted Bandai walk as BVH files, for a look (set `MOTIONSTYLE_RETARGET_DUMP` to a folder); also checks
/// they read back, keep the frame rate, and that the feet stay near the floor and the head above the hips.
#[test]
fn a_bandai_walk_on_the_cmu_skeleton_and_the_mixamo_rig_is_upright() {
    let (Some(bandai), Some(cmu)) = (bandai_walk(), cmu_walk()) else {
        return;
    };
    let from = JointMap::auto(bandai.skeleton()).unwrap();
    let rig = mixamo();
    let lowest_ankle = |clip: &Clip, map: &JointMap, up: usize| {
        let sk = clip.skeleton();
        let p = joint_positions(clip);
        let leg = HumanRest::new(sk, map).unwrap().leg_length();
        let mut low = f64::INFINITY;
        for h in [HumanJoint::LeftFoot, HumanJoint::RightFoot] {
            let j = sk.require(map.get(h).unwrap()).unwrap();
            for f in 0..clip.frames() {
                low = low.min(p[[f, j, up]] / leg);
            }
        }
        low
    };
    let source_low = lowest_ankle(&bandai, &from, 1);
    eprintln!("bandai: lowest ankle at {source_low:.3} leg lengths above the floor");
    for (name, sk, up) in [("cmu", cmu.skeleton(), 1), ("mixamo", &rig, 2)] {
        let map = JointMap::auto(sk).unwrap();
        let out = retarget(&bandai, &from, sk, &map).unwrap();
        assert_eq!(out.frame_time(), bandai.frame_time());
        let text = bvh::to_string(&out, &bvh::WriteOptions::new());
        let back = bvh::parse(&text, name).unwrap();
        assert_eq!(back.skeleton(), out.skeleton());
        if let Ok(dir) = std::env::var("MOTIONSTYLE_RETARGET_DUMP") {
            bvh::write_file(
                &Path::new(&dir).join(format!("bandai-on-{name}.bvh")),
                &out,
                &bvh::WriteOptions::new(),
            )
            .unwrap();
        }
        let p = joint_positions(&out);
        let leg = HumanRest::new(sk, &map).unwrap().leg_length();
        let j = |h: HumanJoint| sk.require(map.get(h).unwrap()).unwrap();
        let (head, hips) = (j(HumanJoint::Head), j(HumanJoint::Hips));
        for f in 0..out.frames() {
            assert!(
                p[[f, head, up]] - p[[f, hips, up]] > 0.5 * leg,
                "{name} frame {f}: head above the hips"
            );
        }
        // The ankles reach as low, in leg lengths, as the source's (measured: Bandai 0.147, on CMU 0.132, on the
        // Mixamo-like rig 0.144).
        let low = lowest_ankle(&out, &map, up);
        eprintln!("{name}: lowest ankle at {low:.3} leg lengths above the floor");
        assert!(
            (low - source_low).abs() < 0.02,
            "{name}: {low} vs {source_low}"
        );
    }
}

/// The way back of a cross-skeleton edit (issue 18 item 4): run over the original clip, the CMU walk keeps the
/// motion of the joints the Mixamo-like rig lacks (the upper neck, the hands' fingers and thumbs), and the round trip
/// is exact again.
#[test]
fn running_back_over_the_original_keeps_the_joints_the_other_skeleton_lacks() {
    use motionstyle_mocap::retarget::Retargeter;
    let Some(cmu) = cmu_walk() else { return };
    let rig = mixamo();
    let (home, there) = (
        JointMap::auto(cmu.skeleton()).unwrap(),
        JointMap::auto(&rig).unwrap(),
    );
    let to = Retargeter::new(cmu.skeleton(), &home, &rig, &there).unwrap();
    let from = Retargeter::new(&rig, &there, cmu.skeleton(), &home).unwrap();
    let on_rig = to.run(&cmu).unwrap();
    let back = from.run_over(&on_rig, &cmu).unwrap();
    let (p, q) = (joint_positions(&cmu), joint_positions(&back));
    let worst = (&p - &q).mapv(f64::abs).fold(0.0, |m: f64, &v| m.max(v));
    let leg = HumanRest::new(cmu.skeleton(), &home).unwrap().leg_length();
    eprintln!(
        "CMU → Mixamo-like → over CMU: every joint within {:e} leg lengths",
        worst / leg
    );
    assert!(worst / leg < 1e-9, "{worst}");
    let angle = (0..cmu.skeleton().len())
        .flat_map(|j| (0..cmu.frames()).map(move |f| (f, j)))
        .map(|(f, j)| angle_between(&local_rotation(&cmu, f, j), &local_rotation(&back, f, j)))
        .fold(0.0, f64::max);
    assert!(angle < 1e-6, "{angle}°");
    // A base on another skeleton, or of another length, is refused.
    match from.run_over(&on_rig, &on_rig) {
        Err(motionstyle_mocap::MocapError::SkeletonMismatch { what, .. }) => {
            assert_eq!(what, "base clip")
        }
        other => panic!("expected SkeletonMismatch, got {other:?}"),
    }
    let short = cmu.slice_frames(0..10).unwrap();
    match from.run_over(&on_rig, &short) {
        Err(motionstyle_mocap::MocapError::InvalidParameter { name, reason }) => {
            assert_eq!(name, "base");
            assert_eq!(
                reason,
                format!("has 10 frames, the clip to retarget {}", cmu.frames())
            );
        }
        other => panic!("expected InvalidParameter, got {other:?}"),
    }
}

/// Every tenth take of both Bandai data sets (walks, runs, dashes... in every style) round trips through the CMU
/// skeleton to rounding: no take hits a case the two test walks miss (a gimbal lock, a wrap of the angles).
#[test]
fn bandai_takes_of_every_kind_round_trip_through_cmu() {
    let (Some(dir), Some(cmu)) = (motionstyle_testdata::bandai(), cmu_walk()) else {
        return;
    };
    let mut files: Vec<_> = ["dataset-1", "dataset-2"]
        .iter()
        .flat_map(|d| {
            std::fs::read_dir(dir.join(d))
                .unwrap()
                .map(|e| e.unwrap().path())
        })
        .filter(|p| p.extension().is_some_and(|e| e == "bvh"))
        .collect();
    files.sort();
    let mut worst = (0.0f64, 0.0f64);
    let mut n = 0;
    for path in files.iter().step_by(10) {
        let clip = bvh::read_file(path).unwrap();
        let (_, e) = round_trip(&clip, &[cmu.skeleton()]);
        // Measured: 2.6e-7 leg lengths (the position channels, see above), 4.8e-13°.
        assert!(
            e.end_effector < 1e-6 && e.angle < 1e-9,
            "{}: {e:?}",
            path.display()
        );
        worst = (worst.0.max(e.end_effector), worst.1.max(e.angle));
        n += 1;
    }
    eprintln!(
        "{n} Bandai takes through CMU and back: worst end effector {:e} legs, angle {:e}°",
        worst.0, worst.1
    );
    assert_eq!(n, 28);
}
