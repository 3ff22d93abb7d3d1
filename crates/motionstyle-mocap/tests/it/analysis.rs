//! Motion statistics: floor penetration (issue 13 item 7) on the synthetic walker, on a walk pushed through its
//! own floor, against another clip's floor, without feet, and on real Bandai Namco walks.

use std::path::PathBuf;

use motionstyle_mocap::analysis::{FloorLevels, MotionStatsParams, floor_levels, motion_stats};
use motionstyle_mocap::contact::{ContactParams, foot_contacts, keep_above_floor};
use motionstyle_mocap::{ChannelKind, Clip, Joint, MocapError, Skeleton, bvh};
use motionstyle_synth::SynthParams;
use ndarray::Array2;

use crate::{slid, walker};

/// `clip` with its root moved `dy(t)` up at frame `t` (the root has no parent, so the whole body moves).
fn lifted(clip: &Clip, dy: impl Fn(usize) -> f64) -> Clip {
    let y = clip
        .skeleton()
        .column(0, ChannelKind::YPosition)
        .expect("the root has a Y position channel");
    let mut motion = clip.motion().to_owned();
    for t in 0..clip.frames() {
        motion[[t, y]] += dy(t);
    }
    clip.with_motion(motion).unwrap()
}

fn stats(clip: &Clip, floor: Option<FloorLevels>) -> f64 {
    motion_stats(clip, &MotionStatsParams::new().floor(floor))
        .unwrap()
        .floor_penetration
}

#[test]
fn the_synthetic_walker_hardly_goes_below_its_floor() {
    let clip = walker();
    let floor = floor_levels(&clip, &ContactParams::new()).unwrap();
    let p = stats(&clip, None);
    eprintln!("synthetic walker: floor {floor:?}, penetration {p:e}");
    // Measured 6.1e-16, i.e. roundoff: the walker's IK holds a stance ankle at one height through the stance, so
    // no foot goes below its median planted height.
    assert!((0.0..1e-9).contains(&p), "penetration {p}");
    // Its own floor given explicitly is the default.
    assert_eq!(stats(&clip, Some(floor)), p);
    // So do the walkers of every style, actor and heading.
    let takes = SynthParams::new()
        .actors(2)
        .takes_per_style(2)
        .generate()
        .unwrap();
    let worst = takes
        .iter()
        .map(|t| stats(&t.clip, None))
        .fold(0.0, f64::max);
    eprintln!(
        "{} synthetic takes: worst penetration {worst:e}",
        takes.len()
    );
    assert!(worst < 1e-9, "worst synthetic penetration {worst}");
}

#[test]
fn lowering_the_body_by_five_percent_of_the_leg_gives_five_percent() {
    let clip = walker();
    let params = ContactParams::new();
    let floor = floor_levels(&clip, &params).unwrap();
    let base = stats(&clip, None);
    let depth = 0.05 * floor.leg_length;
    // Five frames in the middle of a stance past the middle of the clip: a foot planted over the whole window.
    let contacts = foot_contacts(&clip, &params).unwrap();
    let planted = |t: usize| (0..2).any(|f| (t..t + 9).all(|u| contacts.contact[f][u]));
    let start = (clip.frames() / 2..clip.frames() - 9)
        .find(|&t| planted(t))
        .expect("a stance in the second half")
        + 2;
    let window = start..start + 5;
    let sunk = lifted(&clip, |t| if window.contains(&t) { -depth } else { 0.0 });
    let p = stats(&sunk, Some(floor));
    eprintln!(
        "lowered by 5 % of the leg over frames {window:?}: penetration {p:.6} (unmodified {base:.6})"
    );
    // Outside the window the depths are the unmodified ones (at most `base`); inside, each is 0.05 more than
    // unmodified. So the figure is at most 0.05 + base, and at least 0.05 if a foot in the window is at or below
    // its floor, as a walker's stance ankle is (it holds one height through the stance, which is the median).
    assert!(p >= 0.05 - 1e-9 && p <= 0.05 + base + 1e-9, "{p}");

    // Lifted back above the floor: no penetration left, every frame lifted by the same height, the deepest
    // depth (5 % of the leg, plus the walker's own rounding-size depths).
    let feet = contacts.feet;
    let fixed = keep_above_floor(&sunk, 0, feet, floor.height, floor.up_axis).unwrap();
    let after = stats(&fixed, Some(floor));
    assert!(after <= 1e-9, "penetration after the lift {after}");
    let y = sunk.skeleton().column(0, ChannelKind::YPosition).unwrap();
    let lifts: Vec<f64> = (0..sunk.frames())
        .map(|t| fixed.motion()[[t, y]] - sunk.motion()[[t, y]])
        .collect();
    assert!(
        lifts.iter().all(|&l| (l - lifts[0]).abs() <= 1e-9),
        "one height"
    );
    assert!(
        (lifts[0] - p * floor.leg_length).abs() <= 1e-9,
        "lift {} vs depth",
        lifts[0]
    );
    // A clip already above its floor comes back as it was.
    let same = keep_above_floor(&clip, 0, feet, floor.height, floor.up_axis).unwrap();
    assert!(stats(&same, Some(floor)) <= base + 1e-12);
}

#[test]
fn another_clips_floor_is_used_with_its_leg_length() {
    let clip = walker();
    let base = stats(&clip, None);
    // The same walk lifted by `d` everywhere: its floor is `d` higher, its own penetration unchanged, and the
    // original measured against that floor is `d / leg` deeper at every frame.
    let floor = floor_levels(&clip, &ContactParams::new()).unwrap();
    let d = 0.1 * floor.leg_length;
    let high = lifted(&clip, |_| d);
    let high_floor = floor_levels(&high, &ContactParams::new()).unwrap();
    for f in 0..2 {
        assert!((high_floor.height[f] - floor.height[f] - d).abs() < 1e-9);
    }
    assert!((stats(&high, None) - base).abs() < 1e-9);
    let p = stats(&clip, Some(high_floor));
    assert!((p - (base + 0.1)).abs() < 1e-9, "{p} vs {}", base + 0.1);
    // Depths are divided by the given floor's leg length.
    let long_legs = FloorLevels {
        leg_length: 2.0 * high_floor.leg_length,
        ..high_floor
    };
    assert!((stats(&clip, Some(long_legs)) - p / 2.0).abs() < 1e-9);
    // The other figures do not depend on the floor.
    let (a, b) = (
        motion_stats(&clip, &MotionStatsParams::new()).unwrap(),
        motion_stats(&clip, &MotionStatsParams::new().floor(Some(high_floor))).unwrap(),
    );
    assert_eq!(
        (a.foot_skating, a.contact_fraction, a.jerk),
        (b.foot_skating, b.contact_fraction, b.jerk)
    );
}

#[test]
fn a_skeleton_without_feet_is_a_typed_error() {
    let joint = |name: &str, parent, channels: Vec<ChannelKind>| Joint {
        name: name.into(),
        parent,
        offset: [0.0, 10.0, 0.0],
        channels,
        end_site: None,
    };
    use ChannelKind::*;
    let sk = Skeleton::new(vec![
        joint(
            "Hips",
            None,
            vec![
                XPosition, YPosition, ZPosition, ZRotation, XRotation, YRotation,
            ],
        ),
        joint("Spine", Some(0), vec![ZRotation, XRotation, YRotation]),
    ])
    .unwrap();
    let clip = Clip::new(sk, 1.0 / 30.0, Array2::zeros((10, 9))).unwrap();
    let err = floor_levels(&clip, &ContactParams::new()).unwrap_err();
    assert!(
        matches!(
            err,
            MocapError::InvalidParameter {
                name: "left_foot",
                ..
            }
        ),
        "{err}"
    );
    let err = motion_stats(&clip, &MotionStatsParams::new()).unwrap_err();
    assert!(
        matches!(
            err,
            MocapError::InvalidParameter {
                name: "left_foot",
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn a_floor_along_another_axis_is_refused() {
    let clip = walker();
    let floor = floor_levels(&clip, &ContactParams::new()).unwrap();
    let err = motion_stats(
        &clip,
        &MotionStatsParams::new()
            .feet(ContactParams::new().up_axis(2))
            .floor(Some(floor)),
    )
    .unwrap_err();
    assert!(
        matches!(err, MocapError::InvalidParameter { name: "floor", .. }),
        "{err}"
    );
    let no_legs = FloorLevels {
        leg_length: 0.0,
        ..floor
    };
    let err = motion_stats(&clip, &MotionStatsParams::new().floor(Some(no_legs))).unwrap_err();
    assert!(
        matches!(err, MocapError::InvalidParameter { name: "floor", .. }),
        "{err}"
    );
}

/// The Bandai Namco data folder, or `None` (saying why) when it is absent; with `MOTIONSTYLE_REQUIRE_DATA=1` its
/// absence fails the test instead.
fn bandai() -> Option<PathBuf> {
    motionstyle_testdata::bandai()
}

#[test]
fn bandai_walks_stay_near_their_floor() {
    let Some(dir) = bandai() else { return };
    let names = [
        "dataset-2/dataset-2_walk_normal_001.bvh",
        "dataset-2/dataset-2_walk_active_001.bvh",
        "dataset-2/dataset-2_walk_elderly_001.bvh",
        "dataset-2/dataset-2_walk_exhausted_001.bvh",
        "dataset-2/dataset-2_walk_youthful_001.bvh",
        "dataset-1/dataset-1_walk_happy_001.bvh",
        "dataset-1/dataset-1_walk_sad_001.bvh",
    ];
    let mut worst: f64 = 0.0;
    for name in names {
        let clip = bvh::read_file(&dir.join(name)).unwrap();
        let floor = floor_levels(&clip, &ContactParams::new()).unwrap();
        let p = stats(&clip, None);
        eprintln!(
            "{name}: floor {:.2} / {:.2} cm, leg {:.1} cm, penetration {p:.4} ({p:.1e})",
            floor.height[0], floor.height[1], floor.leg_length
        );
        worst = worst.max(p);
    }
    // Measured: normal 0.0017, active 0.0026, elderly 0.0016, exhausted 0.0002, youthful 0.0083 (an ankle 0.66 cm
    // below its median stance height), happy 6.7e-6 and sad 7.2e-6.
    eprintln!("worst Bandai walk penetration {worst:.4}");
    assert!(worst < 0.012, "worst Bandai walk penetration {worst}");
}

#[test]
fn sliding_the_whole_walker_raises_skating_by_the_slide_speed() {
    let clip = walker();
    let base = motion_stats(&clip, &MotionStatsParams::new()).unwrap();
    // Add a constant horizontal drift to the root: every contact frame slides by exactly that speed more
    // (up to the direction of the foot's own residual motion), and jerk is unchanged (drift is linear).
    let drift = 50.0; // units per second
    let slid = slid(&clip, drift, |_| 0.0);
    let after = motion_stats(&slid, &MotionStatsParams::new()).unwrap();
    assert_eq!(after.contact_fraction, base.contact_fraction);
    // Contact is decided by height alone, so the same frames count; in each, the foot's horizontal velocity v
    // becomes v + drift, whose length lies within |v| of the drift (triangle inequality), and so does the mean.
    // Measured: 2.63 before, 50.47 after.
    let slack = 1e-9 * drift;
    assert!(
        after.foot_skating >= drift - base.foot_skating - slack
            && after.foot_skating <= drift + base.foot_skating + slack,
        "{base:?} {after:?}"
    );
    assert!(
        (after.jerk - base.jerk).abs() <= 1e-6 * base.jerk,
        "{base:?} {after:?}"
    );
}

#[test]
fn a_still_pose_has_no_skating_no_penetration_and_no_jerk() {
    let clip = walker();
    let mut motion = clip.motion().to_owned();
    let first = motion.row(0).to_owned();
    for mut row in motion.rows_mut() {
        row.assign(&first);
    }
    let still = clip.with_motion(motion).unwrap();
    let s = motion_stats(&still, &MotionStatsParams::new()).unwrap();
    assert_eq!(
        (s.foot_skating, s.jerk, s.floor_penetration),
        (0.0, 0.0, 0.0)
    );
}

#[test]
fn feet_never_still_take_their_floor_from_their_low_frames() {
    let clip = walker();
    let params = ContactParams::new();
    let floor = floor_levels(&clip, &params).unwrap();
    // A drift far faster than any step: no frame passes the stillness test, so no foot is ever planted.
    let slid = slid(&clip, 5000.0, |_| 0.0);
    let contacts = foot_contacts(&slid, &params).unwrap();
    assert!(contacts.contact.iter().flatten().all(|&c| !c));
    // Its low frames are mostly stance frames, at the walker's one stance height: the same floor.
    let fallback = floor_levels(&slid, &params).unwrap();
    for f in 0..2 {
        assert!(
            (fallback.height[f] - floor.height[f]).abs() < 1e-9,
            "{fallback:?} {floor:?}"
        );
    }
    assert_eq!(fallback.leg_length, floor.leg_length);
}

#[test]
fn bad_input_is_an_error() {
    let clip = walker();
    let short = clip
        .with_motion(clip.motion().slice(ndarray::s![..3, ..]).to_owned())
        .unwrap();
    let e = motion_stats(&short, &MotionStatsParams::new()).unwrap_err();
    assert!(
        matches!(
            e,
            MocapError::TooFewFrames {
                what: "foot skating and jerk",
                need: 4,
                got: 3
            }
        ),
        "{e:?}"
    );
    let e = motion_stats(&clip, &MotionStatsParams::new().contact_fraction(1.5)).unwrap_err();
    assert!(
        matches!(
            e,
            MocapError::InvalidParameter {
                name: "contact_fraction",
                ..
            }
        ),
        "{e:?}"
    );
    let e = motion_stats(
        &clip,
        &MotionStatsParams::new().feet(ContactParams::new().right_foot("Nope")),
    )
    .unwrap_err();
    assert!(
        matches!(&e, MocapError::UnknownJoint(j) if j == "Nope"),
        "{e:?}"
    );
}
