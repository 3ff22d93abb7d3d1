//! Gait cycles: modes, joint finding, errors, and the acceptance figure on the Bandai dataset-2 walks.

use std::collections::BTreeMap;
use std::path::PathBuf;

use motionstyle_mocap::cycles::{
    CycleMethod, CycleParams, DropReason, Segmentation, detect_cycles, segment,
};
use motionstyle_mocap::{ChannelKind, Clip, Joint, MocapError, Skeleton, bvh};
use ndarray::Array2;

/// The Bandai Namco data's folder `sub`, or `None` (skipping, or failing under `MOTIONSTYLE_REQUIRE_DATA=1`) when
/// it is absent.
fn bandai(sub: &str) -> Option<PathBuf> {
    motionstyle_testdata::shared("data/bandai-namco", sub).map(|d| d.join(sub))
}

/// True when a take gives at least 3 cycles whose lengths all lie within ±25 % of their median (the issue's
/// acceptance rule, as `checks/mocap` applies it).
fn acceptable(lens: &[usize]) -> bool {
    let mut s = lens.to_vec();
    s.sort_unstable();
    if s.is_empty() {
        return false;
    }
    // The mean of the two middle values (the same value twice for an odd count), as Python's median.
    let m = 0.5 * (s[(s.len() - 1) / 2] + s[s.len() / 2]) as f64;
    s.len() >= 3 && s.iter().all(|&l| (l as f64 - m).abs() <= 0.25 * m)
}

#[test]
fn bandai_dataset2_walks_give_three_steady_cycles() {
    let Some(dir) = bandai("dataset-2") else {
        return;
    };
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.file_name().unwrap().to_string_lossy().contains("walk_"))
        .collect();
    files.sort();
    assert_eq!(files.len(), 175);
    // style -> (takes, acceptable takes, cycles kept, [dropped by duration, slow, length])
    let mut per_style: BTreeMap<String, (usize, usize, usize, [usize; 3])> = BTreeMap::new();
    let mut ok = 0;
    for f in &files {
        let clip = bvh::read_file(f).unwrap();
        let rep = segment(&clip, Segmentation::Cycles, &CycleParams::default()).unwrap();
        let name = f.file_name().unwrap().to_string_lossy().into_owned();
        let style = name.split('_').nth(2).unwrap().to_owned();
        let lens: Vec<usize> = rep.cycles.iter().map(|c| c.len()).collect();
        let good = acceptable(&lens) && rep.method == CycleMethod::FootStrikes;
        if !good {
            eprintln!(
                "{name}: {lens:?} dropped {:?} strikes {:?}",
                rep.dropped_counts(),
                rep.strikes
            );
        }
        // Kept cycles are consecutive strike intervals, in order, inside the clip.
        assert!(rep.cycles.windows(2).all(|w| w[0].end <= w[1].start));
        assert!(
            rep.cycles
                .iter()
                .all(|c| rep.strikes.contains(&c.start) && c.end <= clip.frames())
        );
        ok += good as usize;
        let e = per_style.entry(style).or_default();
        e.0 += 1;
        e.1 += good as usize;
        e.2 += rep.cycles.len();
        for (a, b) in e.3.iter_mut().zip(rep.dropped_counts()) {
            *a += b;
        }
    }
    eprintln!("style       takes  ok  cycles  dropped(duration, slow, length)");
    for (s, (n, g, c, d)) in &per_style {
        eprintln!("{s:<11} {n:>5} {g:>3} {c:>7}  {d:?}");
    }
    eprintln!(
        "total {ok}/{} takes with >= 3 cycles within ±25 % of their median",
        files.len()
    );
    assert!(
        ok as f64 >= 0.95 * files.len() as f64,
        "only {ok}/{} takes",
        files.len()
    );
}

fn synth_takes() -> Vec<motionstyle_synth::SynthTake> {
    motionstyle_synth::SynthParams::new()
        .actors(3)
        .takes_per_style(1)
        .cycles_per_take(4)
        .generate()
        .unwrap()
}

#[test]
fn synthetic_walkers_segment_into_their_full_pace_cycles() {
    // Each take: rest, one cycle of acceleration, 4 cycles at full pace, one of braking.
    for t in &synth_takes() {
        let rep = segment(&t.clip, Segmentation::Cycles, &CycleParams::default()).unwrap();
        let what = format!("{} {} heading {}", t.style, t.actor, t.heading);
        let lens: Vec<usize> = rep.cycles.iter().map(|c| c.len()).collect();
        assert_eq!(rep.method, CycleMethod::FootStrikes, "{what}");
        assert_eq!(lens.len(), 4, "{what}: {lens:?}, dropped {:?}", rep.dropped);
        assert!(acceptable(&lens), "{what}: {lens:?}");
        let (lo, hi) = (lens.iter().min().unwrap(), lens.iter().max().unwrap());
        assert!(hi - lo <= 2, "{what}: {lens:?}");
        // The acceleration cycle is the one dropped, for slowness.
        assert!(
            rep.dropped
                .iter()
                .any(|d| matches!(d.reason, DropReason::Slow { .. })
                    && d.cycle.end <= rep.cycles[0].start),
            "{what}: {:?}",
            rep.dropped
        );
        assert!(!rep.whole_clip);
    }
}

fn rename(clip: &Clip, from: &str, to: &str) -> Clip {
    let mut joints = clip.skeleton().joints().to_vec();
    joints[clip.skeleton().require(from).unwrap()].name = to.into();
    Clip::new(
        Skeleton::new(joints).unwrap(),
        clip.frame_time(),
        clip.motion().to_owned(),
    )
    .unwrap()
}

#[test]
fn left_foot_is_found_in_every_naming_convention() {
    let take = &synth_takes()[0];
    let want = detect_cycles(&take.clip, &CycleParams::default()).unwrap();
    for name in [
        "Foot_L",
        "mixamorig:LeftFoot",
        "lfoot",
        "l_foot",
        "LeftAnkle",
        "L_Ankle",
        "LEFTFOOT",
    ] {
        let clip = rename(&take.clip, "LeftFoot", name);
        assert_eq!(
            detect_cycles(&clip, &CycleParams::default()).unwrap(),
            want,
            "{name}"
        );
    }
    // An explicit name wins over the search, and an unknown one is an error naming it.
    let clip = rename(&take.clip, "LeftFoot", "Pied gauche");
    let err = detect_cycles(&clip, &CycleParams::default()).unwrap_err();
    let msg = err.to_string();
    assert!(
        matches!(
            err,
            MocapError::InvalidParameter {
                name: "left_foot",
                ..
            }
        ),
        "{msg}"
    );
    assert!(
        msg.contains("Foot_L") && msg.contains("LeftFoot") && msg.contains("Pied gauche"),
        "{msg}"
    );
    let by_name = detect_cycles(&clip, &CycleParams::default().left_foot("Pied gauche")).unwrap();
    assert_eq!(by_name, want);
    let err = detect_cycles(&take.clip, &CycleParams::default().left_foot("Nope")).unwrap_err();
    assert!(
        matches!(err, MocapError::UnknownJoint(ref n) if n == "Nope"),
        "{err}"
    );
    // The right foot walks the same cycles, half a cycle away.
    let right = detect_cycles(&take.clip, &CycleParams::default().left_foot("RightFoot")).unwrap();
    let median = |c: &[motionstyle_mocap::cycles::Cycle]| {
        let mut l: Vec<usize> = c.iter().map(|c| c.len()).collect();
        l.sort_unstable();
        l[l.len() / 2]
    };
    assert!(
        right.len() >= 3 && median(&right).abs_diff(median(&want)) <= 1,
        "{right:?} vs {want:?}"
    );
}

#[test]
fn modes_decide_what_a_clip_without_a_cycle_gives() {
    let take = &synth_takes()[0];
    let p = CycleParams::default();
    let whole = segment(&take.clip, Segmentation::Whole, &p).unwrap();
    assert_eq!(whole.cycles.len(), 1);
    assert_eq!(whole.cycles[0].range(), 0..take.clip.frames());
    assert!(whole.whole_clip && whole.strikes.is_empty() && whole.method == CycleMethod::Whole);
    // A piece shorter than a cycle.
    let short = take.clip.slice_frames(60..80).unwrap();
    let auto = segment(&short, Segmentation::Auto, &p).unwrap();
    assert!(auto.whole_clip);
    assert_eq!(auto.cycles[0].range(), 0..20);
    let cyc = segment(&short, Segmentation::Cycles, &p).unwrap();
    assert!(cyc.cycles.is_empty() && !cyc.whole_clip);
    // A clip with cycles: Auto is Cycles.
    let a = segment(&take.clip, Segmentation::Auto, &p).unwrap();
    assert_eq!(a, segment(&take.clip, Segmentation::Cycles, &p).unwrap());
    assert!(!a.whole_clip);
    // Modes by name.
    for m in [
        Segmentation::Auto,
        Segmentation::Cycles,
        Segmentation::Whole,
    ] {
        assert_eq!(m.to_string().parse::<Segmentation>().unwrap(), m);
    }
    assert_eq!(
        "Whole".parse::<Segmentation>().unwrap(),
        Segmentation::Whole
    );
    let e = "sometimes".parse::<Segmentation>().unwrap_err();
    assert!(
        matches!(&e, MocapError::InvalidParameter { name: "segmentation", reason } if reason.contains("sometimes")),
        "{e:?}"
    );
    assert_eq!(Segmentation::default(), Segmentation::Auto);
}

#[test]
fn bad_parameters_and_empty_clips_are_errors() {
    let take = &synth_takes()[0];
    let cases = [
        (CycleParams::default().up_axis(3), "up_axis"),
        (CycleParams::default().smoothing(f64::NAN), "smoothing"),
        (
            CycleParams::default().height_fraction(1.5),
            "height_fraction",
        ),
        (
            CycleParams::default().length_tolerance(0.0),
            "length_tolerance",
        ),
        (
            CycleParams::default().cycle_duration(2.0, 1.0),
            "cycle_duration",
        ),
        (CycleParams::default().left_foot(""), "left_foot"),
    ];
    for (p, want) in cases {
        let err = segment(&take.clip, Segmentation::Whole, &p).unwrap_err();
        assert!(
            matches!(err, MocapError::InvalidParameter { name, .. } if name == want),
            "{err}"
        );
    }
    let empty = take
        .clip
        .with_motion(Array2::zeros((0, take.clip.skeleton().num_channels())))
        .unwrap();
    let e = segment(&empty, Segmentation::Whole, &CycleParams::default()).unwrap_err();
    assert!(
        matches!(
            e,
            MocapError::TooFewFrames {
                what: "segmentation",
                need: 1,
                got: 0
            }
        ),
        "{e:?}"
    );
}

#[test]
fn hip_flexion_stands_in_when_the_feet_say_nothing() {
    // A leg whose knee and foot sit on the hip joint: the foot never leaves its height, so only the hip's
    // flexion (a 32-frame sine, with a smaller abduction wobble) can give cycles.
    use ChannelKind::*;
    let j =
        |name: &str, parent: Option<usize>, offset: [f64; 3], channels: Vec<ChannelKind>| Joint {
            name: name.into(),
            parent,
            offset,
            channels,
            end_site: None,
        };
    let sk = Skeleton::new(vec![
        j(
            "Hips",
            None,
            [0.0, 90.0, 0.0],
            vec![XPosition, YPosition, ZPosition],
        ),
        j(
            "LeftUpLeg",
            Some(0),
            [9.0, -6.0, 0.0],
            vec![ZRotation, XRotation, YRotation],
        ),
        j("LeftLeg", Some(1), [0.0; 3], vec![]),
        j("LeftFoot", Some(2), [0.0; 3], vec![]),
    ])
    .unwrap();
    let frames = 200;
    let motion = Array2::from_shape_fn((frames, 6), |(f, c)| {
        let ph = f as f64 * std::f64::consts::TAU / 32.0;
        match c {
            1 => 90.0,
            3 => 4.0 * (2.0 * ph).sin(),
            4 => 30.0 * ph.sin(),
            _ => 0.0,
        }
    });
    let clip = Clip::new(sk, 1.0 / 30.0, motion).unwrap();
    let rep = segment(&clip, Segmentation::Cycles, &CycleParams::default()).unwrap();
    assert_eq!(rep.method, CycleMethod::HipFlexion);
    // Peaks of 30·sin at frames 8, 40, 72, ...
    assert_eq!(rep.strikes, (0..6).map(|k| 8 + 32 * k).collect::<Vec<_>>());
    assert!(rep.cycles.iter().all(|c| c.len() == 32), "{:?}", rep.cycles);
    assert_eq!(rep.cycles.len(), 5);
}

#[test]
fn cmu_walk_on_a_drifting_floor_gives_foot_strike_cycles() {
    // CMU 02_01 (120 fps, 2.9 s): the stance foot's height rises by ~5 cm over the take, so stances only show
    // against the local floor. Its two left-foot cycles last about 1.1 s.
    let Some(c) = motionstyle_testdata::cmu() else {
        return;
    };
    let clip = motionstyle_mocap::asf::read_file(
        &c.join("12.asf"),
        &c.join("02_01.amc"),
        &motionstyle_mocap::asf::ImportOptions::default(),
    )
    .unwrap();
    let rep = segment(&clip, Segmentation::Cycles, &CycleParams::default()).unwrap();
    assert_eq!(rep.method, CycleMethod::FootStrikes, "{rep:?}");
    assert!(!rep.cycles.is_empty(), "{rep:?}");
    for c in &rep.cycles {
        let s = c.len() as f64 / clip.fps();
        assert!((0.95..1.3).contains(&s), "{c:?}: {s:.2} s");
    }
}

#[test]
fn a_single_looping_cycle_is_kept_whole() {
    // Bandai dataset-1 walk_normal_002 is one 31-frame loop: no strike-to-strike cycle fits inside it, and the hip
    // angle's period cannot be trusted on less than two periods, so `Auto` keeps the whole clip.
    let Some(dir) = bandai("dataset-1") else {
        return;
    };
    let clip = bvh::read_file(&dir.join("dataset-1_walk_normal_002.bvh")).unwrap();
    let rep = segment(&clip, Segmentation::Auto, &CycleParams::default()).unwrap();
    assert!(rep.whole_clip, "{rep:?}");
    assert_eq!(rep.cycles[0].range(), 0..clip.frames());
}

#[test]
fn positions_computed_once_give_the_same_segmentation_and_contacts() {
    use motionstyle_mocap::contact::{ContactParams, foot_contacts, foot_contacts_with_positions};
    use motionstyle_mocap::cycles::segment_with_positions;
    use motionstyle_mocap::fk::ForwardKinematics;
    for t in synth_takes().iter().take(3) {
        let pos = ForwardKinematics::new(t.clip.skeleton())
            .positions(t.clip.motion())
            .unwrap();
        let params = CycleParams::default();
        for mode in [
            Segmentation::Cycles,
            Segmentation::Auto,
            Segmentation::Whole,
        ] {
            assert_eq!(
                segment_with_positions(&t.clip, mode, &params, &pos).unwrap(),
                segment(&t.clip, mode, &params).unwrap(),
                "{mode:?}"
            );
        }
        let cp = ContactParams::new();
        assert_eq!(
            foot_contacts_with_positions(&t.clip, &cp, &pos).unwrap(),
            foot_contacts(&t.clip, &cp).unwrap()
        );
        // Positions of another clip's length are refused, naming them.
        let short = pos.slice(ndarray::s![1.., .., ..]).to_owned();
        for err in [
            segment_with_positions(&t.clip, Segmentation::Cycles, &params, &short).unwrap_err(),
            foot_contacts_with_positions(&t.clip, &cp, &short).unwrap_err(),
        ] {
            assert!(
                matches!(&err, MocapError::InvalidParameter { name: "positions", reason }
                    if reason.contains("frames × points × 3")),
                "{err:?}"
            );
        }
    }
}
