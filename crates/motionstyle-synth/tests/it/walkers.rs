//! Synthetic walkers: determinism, validity, style differences in the intended direction, planted feet.

use motionstyle_mocap::{ChannelKind, Clip, MocapError};
use motionstyle_synth::{Actor, STYLE_NAMES, Style, SynthParams, SynthTake, WalkParams, skeleton};

type M3 = [[f64; 3]; 3];

fn axis(kind: ChannelKind, deg: f64) -> M3 {
    let (s, c) = deg.to_radians().sin_cos();
    match kind.axis() {
        0 => [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]],
        1 => [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]],
        _ => [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]],
    }
}

fn mul(a: &M3, b: &M3) -> M3 {
    let mut m = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            m[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    m
}

fn apply(a: &M3, v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| (0..3).map(|k| a[i][k] * v[k]).sum())
}

/// Plain reference forward kinematics: world position of every joint at frame `f`, composing each joint's
/// channels in the order the file lists them.
fn world_positions(clip: &Clip, f: usize) -> Vec<[f64; 3]> {
    let sk = clip.skeleton();
    let row = clip.motion().row(f).to_owned();
    let mut pos: Vec<[f64; 3]> = Vec::with_capacity(sk.len());
    let mut rot: Vec<M3> = Vec::with_capacity(sk.len());
    for (j, joint) in sk.joints().iter().enumerate() {
        let mut local = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let mut t = joint.offset;
        for (c, &kind) in sk.channel_range(j).zip(&joint.channels) {
            if kind.is_rotation() {
                local = mul(&local, &axis(kind, row[c]));
            } else {
                t[kind.axis()] += row[c];
            }
        }
        match joint.parent {
            None => {
                pos.push(t);
                rot.push(local);
            }
            Some(p) => {
                let d = apply(&rot[p], t);
                pos.push([0, 1, 2].map(|i| pos[p][i] + d[i]));
                rot.push(mul(&rot[p], &local));
            }
        }
    }
    pos
}

fn small() -> SynthParams {
    SynthParams::new()
        .actors(2)
        .takes_per_style(2)
        .cycles_per_take(3)
}

fn take<'a>(takes: &'a [SynthTake], style: &str) -> impl Iterator<Item = &'a SynthTake> + 'a {
    let style = style.to_owned();
    takes.iter().filter(move |t| t.style == style)
}

/// Peak-to-peak of a channel over the middle half of a clip (full pace, no start or stop).
fn middle_range(clip: &Clip, joint: &str, kind: ChannelKind) -> f64 {
    let c = clip.channel(joint, kind).unwrap();
    let n = c.len();
    let mid = c.slice(ndarray::s![n / 4..3 * n / 4]);
    mid.fold(f64::MIN, |a, &b| a.max(b)) - mid.fold(f64::MAX, |a, &b| a.min(b))
}

fn middle_mean(clip: &Clip, joint: &str, kind: ChannelKind) -> f64 {
    let c = clip.channel(joint, kind).unwrap();
    let n = c.len();
    c.slice(ndarray::s![n / 4..3 * n / 4]).mean().unwrap()
}

/// Horizontal root speed over the middle half, cm/s.
fn middle_speed(clip: &Clip) -> f64 {
    let n = clip.frames();
    let (a, b) = (n / 4, 3 * n / 4);
    let p = |f: usize| world_positions(clip, f)[0];
    let (pa, pb) = (p(a), p(b));
    ((pb[0] - pa[0]).powi(2) + (pb[2] - pa[2]).powi(2)).sqrt()
        / ((b - a) as f64 * clip.frame_time())
}

fn mean_over<'a>(takes: impl Iterator<Item = &'a SynthTake>, f: impl Fn(&Clip) -> f64) -> f64 {
    let v: Vec<f64> = takes.map(|t| f(&t.clip)).collect();
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn same_seed_gives_the_same_bits_and_another_seed_does_not() {
    let a = small().seed(7).generate().unwrap();
    let b = small().seed(7).generate().unwrap();
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.clip.frames(), y.clip.frames());
        assert!(
            x.clip
                .motion()
                .iter()
                .zip(y.clip.motion().iter())
                .all(|(p, q)| p.to_bits() == q.to_bits())
        );
    }
    let c = small().seed(8).generate().unwrap();
    assert_ne!(a[0].clip.motion(), c[0].clip.motion());
}

#[test]
fn adding_a_style_leaves_the_other_styles_unchanged() {
    let a = small().styles(&["neutral", "sad"]).generate().unwrap();
    let b = small()
        .styles(&["happy", "neutral", "sad"])
        .generate()
        .unwrap();
    for t in &a {
        let u = b
            .iter()
            .find(|u| u.style == t.style && u.actor == t.actor && u.take == t.take)
            .unwrap();
        assert_eq!(t.clip, u.clip);
    }
}

#[test]
fn every_take_is_a_valid_labelled_walk() {
    let takes = SynthParams::new().generate().unwrap();
    assert_eq!(takes.len(), 5 * 3 * 3);
    let sk = skeleton(1.0).unwrap();
    for name in [
        "Hips",
        "Spine1",
        "Head",
        "LeftHandIndex1",
        "RightHandIndex1",
        "LeftToeBase",
        "RightUpLeg",
    ] {
        assert!(sk.find(name).is_some(), "{name}");
    }
    assert_eq!(sk.num_channels(), 6 + 22 * 3);
    for t in &takes {
        let c = &t.clip;
        assert!(c.skeleton().same_layout(&sk));
        assert!((c.fps() - 30.0).abs() < 1e-9);
        // 1 + 4 + 1 cycles of 0.8-1.5 s.
        assert!((120..400).contains(&c.frames()), "{} frames", c.frames());
        assert!(c.motion().iter().all(|v| v.is_finite()));
        assert!(STYLE_NAMES.contains(&t.style.as_str()));
        assert!(t.actor.starts_with("actor") && t.take.len() == 3);
    }
    let headings: Vec<f64> = takes.iter().map(|t| t.heading).collect();
    assert!(headings.contains(&180.0) && headings.contains(&90.0));
}

#[test]
fn walkers_go_where_their_heading_points() {
    let actor = Actor::random("x", 1);
    for (heading, dir) in [(180.0, [0.0, -1.0]), (90.0, [1.0, 0.0]), (0.0, [0.0, 1.0])] {
        let clip = WalkParams::new(actor.clone(), Style::preset("neutral").unwrap())
            .heading(heading)
            .generate()
            .unwrap();
        let (a, b) = (
            world_positions(&clip, 0)[0],
            world_positions(&clip, clip.frames() - 1)[0],
        );
        let (dx, dz) = (b[0] - a[0], b[2] - a[2]);
        let along = dx * dir[0] + dz * dir[1];
        let across = dx * dir[1] - dz * dir[0];
        assert!(
            along > 500.0 && across.abs() < 0.05 * along,
            "heading {heading}: {dx} {dz}"
        );
        // The head is above the hips and faces the walking direction: the toe is ahead of the ankle.
        let p = world_positions(&clip, clip.frames() / 2);
        let (foot, toe) = (
            p[clip.skeleton().find("LeftFoot").unwrap()],
            p[clip.skeleton().find("LeftToeBase").unwrap()],
        );
        assert!((toe[0] - foot[0]) * dir[0] + (toe[2] - foot[2]) * dir[1] > 5.0);
        assert!(p[clip.skeleton().find("Head").unwrap()][1] > p[0][1] + 40.0);
    }
}

#[test]
fn styles_differ_in_the_intended_direction() {
    let takes = small()
        .styles(&[
            "neutral",
            "happy",
            "sad",
            "young",
            "old",
            "energetic",
            "tired",
        ])
        .generate()
        .unwrap();
    let swing = |s: &str| {
        mean_over(take(&takes, s), |c| {
            middle_range(c, "LeftArm", ChannelKind::XRotation)
        })
    };
    let speed = |s: &str| mean_over(take(&takes, s), middle_speed);
    let lean = |s: &str| {
        mean_over(take(&takes, s), |c| {
            middle_mean(c, "Spine1", ChannelKind::XRotation)
        })
    };
    let head = |s: &str| {
        mean_over(take(&takes, s), |c| {
            middle_mean(c, "Head", ChannelKind::XRotation)
        })
    };
    let frames = |s: &str| mean_over(take(&takes, s), |c| c.frames() as f64);
    assert!(swing("happy") > swing("neutral") + 10.0 && swing("neutral") > swing("sad") + 10.0);
    assert!(swing("energetic") > swing("tired") + 20.0);
    assert!(speed("happy") > 1.1 * speed("neutral") && speed("neutral") > 1.2 * speed("sad"));
    assert!(speed("young") > 1.3 * speed("old") && speed("energetic") > 1.5 * speed("tired"));
    assert!(lean("old") > lean("neutral") + 5.0 && lean("sad") > lean("happy") + 3.0);
    assert!(head("sad") > head("happy") + 10.0);
    // Same number of cycles, so slower tempo means more frames.
    assert!(frames("sad") > 1.1 * frames("happy") && frames("old") > frames("young"));
}

#[test]
fn stance_feet_are_still_and_on_the_floor() {
    let takes = small()
        .styles(&["neutral", "happy", "old", "tired"])
        .generate()
        .unwrap();
    for t in &takes {
        let clip = &t.clip;
        let sk = clip.skeleton();
        let dt = clip.frame_time();
        let all: Vec<Vec<[f64; 3]>> = (0..clip.frames())
            .map(|f| world_positions(clip, f))
            .collect();
        for name in ["LeftFoot", "RightFoot"] {
            let foot = sk.find(name).unwrap();
            let toe = sk.find(&name.replace("Foot", "ToeBase")).unwrap();
            // The ankle's height above the sole: the toe base sits that far below it.
            let floor_ankle = sk.joint(toe).offset[1].abs();
            let mut planted = 0;
            for f in 1..clip.frames() {
                let (a, b) = (all[f - 1][foot], all[f][foot]);
                // No part of the foot sinks into the floor.
                assert!(
                    all[f][toe][1] > -0.3,
                    "{} {}: toe at {}",
                    t.style,
                    t.actor,
                    all[f][toe][1]
                );
                assert!(b[1] > floor_ankle - 0.3, "{}: ankle at {}", t.style, b[1]);
                if a[1].max(b[1]) < floor_ankle + 0.01 {
                    // Flat on the floor: the ankle must not slide.
                    let v = ((b[0] - a[0]).powi(2) + (b[2] - a[2]).powi(2)).sqrt() / dt;
                    assert!(
                        v < 0.5,
                        "{} {} {name} frame {f}: sliding at {v} cm/s",
                        t.style,
                        t.actor
                    );
                    planted += 1;
                }
            }
            // A quarter of every cycle flat on the ground.
            assert!(
                planted as f64 > 0.2 * clip.frames() as f64,
                "{name}: {planted} of {}",
                clip.frames()
            );
        }
    }
}

#[test]
fn bad_parameters_are_named() {
    let e = SynthParams::new()
        .styles(&["neutral", "grumpy"])
        .generate()
        .unwrap_err()
        .to_string();
    assert!(e.contains("grumpy") && e.contains("happy"), "{e}");
    for (p, name) in [
        (SynthParams::new().actors(0), "actors"),
        (SynthParams::new().takes_per_style(0), "takes_per_style"),
        (SynthParams::new().cycles_per_take(0), "cycles"),
        (SynthParams::new().fps(0.0), "fps"),
        (SynthParams::new().intensity(f64::NAN), "intensity"),
        (SynthParams::new().headings(&[]), "headings"),
        (SynthParams::new().styles(&["sad", "sad"]), "styles"),
    ] {
        let e = p.generate().unwrap_err().to_string();
        assert!(e.contains(name), "{name}: {e}");
    }
    let e = skeleton(-1.0).unwrap_err();
    assert!(
        matches!(&e, MocapError::InvalidParameter { name: "scale", reason } if reason.contains("-1")),
        "{e:?}"
    );
}

/// Issue 14, category 3 (absurd but finite input): a walk may not start so far out that its take would not read
/// back; the bound is named with the value.
#[test]
fn a_start_beyond_ten_kilometres_is_refused_and_one_within_reads_back() {
    let walk = |origin| {
        WalkParams::new(Actor::random("far", 1), Style::require("neutral").unwrap())
            .cycles(1)
            .origin(origin)
            .generate()
    };
    for origin in [[1e308, 0.0], [0.0, -2e6]] {
        match walk(origin) {
            Err(MocapError::InvalidParameter {
                name: "origin",
                reason,
            }) => {
                assert!(reason.contains("±1e6 cm"), "{origin:?}: {reason}");
            }
            other => panic!("{origin:?}: wanted InvalidParameter(origin), got {other:?}"),
        }
    }
    let clip = walk([1e6, -1e6]).unwrap();
    let text =
        motionstyle_mocap::bvh::to_string(&clip, &motionstyle_mocap::bvh::WriteOptions::new());
    assert_eq!(
        motionstyle_mocap::bvh::parse(&text, "far.bvh").unwrap(),
        clip
    );
}
