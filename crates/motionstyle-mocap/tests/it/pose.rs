//! Pose preparation: round trips, heading invariance, canonical branches, typed errors, real Bandai walks.

use std::f64::consts::TAU;
use std::path::Path;

use motionstyle_mocap::ChannelKind::{XPosition, XRotation, YPosition, YRotation, ZPosition, ZRotation};
use motionstyle_mocap::pose::{PoseEncoder, PoseParams, Representation};
use motionstyle_mocap::rotation::{
    EulerOrder, Mat3, axis_matrix, euler_alternative, euler_to_matrix, mat_mul, mat_vec, matrix_to_euler, wrap_deg,
};
use motionstyle_mocap::{Clip, Joint, MocapError, Skeleton};
use ndarray::{Array2, s};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

const HIPS: usize = 6;
const SPINE_ROT: usize = 15;

fn joint(name: &str, parent: Option<usize>, channels: Vec<motionstyle_mocap::ChannelKind>) -> Joint {
    Joint {
        name: name.into(),
        parent,
        offset: [1.0, 10.0, 0.5],
        channels,
        end_site: None,
    }
}

/// A Bandai-like skeleton (static `joint_Root` above `Hips`, 6 channels on the spine) with other orders, a hinge
/// and a toe.
fn skeleton() -> Skeleton {
    let six = || vec![XPosition, YPosition, ZPosition, ZRotation, XRotation, YRotation];
    Skeleton::new(vec![
        joint("joint_Root", None, six()),
        joint("Hips", Some(0), six()),
        joint("Spine", Some(1), six()),
        joint("Chest", Some(2), vec![XRotation, YRotation, ZRotation]),
        joint("UpperLeg_L", Some(1), vec![ZRotation, YRotation, XRotation]),
        joint("LowerLeg_L", Some(4), vec![XRotation]),
        joint("Toes_L", Some(5), vec![YRotation, XRotation, ZRotation]),
        joint("UpperLeg_R", Some(1), vec![ZRotation, XRotation, YRotation]),
    ])
    .unwrap()
}

/// Stores a rotation as a file writer would: principal Euler angles.
fn principal(order: EulerOrder, smooth: [f64; 3]) -> [f64; 3] {
    matrix_to_euler(order, &euler_to_matrix(order, smooth))
}

/// A walk of `frames` frames heading `yaw` degrees about y from +z, starting at `start`. The spine's x angle passes
/// 90° (so the stored principal angles flip branch), the chest's z angle crosses ±180° and the hinge wraps.
fn walk(yaw: f64, start: [f64; 3], frames: usize, phase: f64) -> Clip {
    let turn = axis_matrix(1, yaw);
    let motion = Array2::from_shape_fn((frames, 31), |_| 0.0);
    let mut motion = motion;
    for t in 0..frames {
        let s = t as f64 / 30.0;
        let w = TAU * s + phase;
        let local = [3.0 * w.sin(), 90.0 + 2.0 * (2.0 * w).cos(), 120.0 * s];
        let p = mat_vec(&turn, local);
        let hips = matrix_to_euler(
            EulerOrder::Zxy,
            &mat_mul(&turn, &euler_to_matrix(EulerOrder::Zxy, [5.0 * w.sin(), 3.0 * w.cos(), 4.0 * w.sin()])),
        );
        let spine = principal(EulerOrder::Zxy, [20.0 * w.sin(), 86.0 + 6.0 * (0.7 * w).sin(), -15.0 * w.cos()]);
        let chest = [10.0 * w.sin(), 5.0 * w.cos(), wrap_deg(170.0 + 20.0 * w.sin())];
        let upper_l = [15.0 * w.cos(), 4.0 * w.sin(), 30.0 * w.sin()];
        let lower_l = wrap_deg(150.0 + 40.0 * w.sin());
        let toes = [2.0 * w.sin(), 20.0 + 10.0 * w.cos(), 1.0];
        let upper_r = [-15.0 * w.cos(), 30.0 * (w + 3.0).sin(), -4.0 * w.sin()];
        let mut row = motion.row_mut(t);
        for i in 0..3 {
            row[HIPS + i] = start[i] + p[i];
            row[HIPS + 3 + i] = hips[i];
            row[SPINE_ROT + i] = spine[i];
            row[18 + i] = chest[i];
            row[21 + i] = upper_l[i];
            row[25 + i] = toes[i];
            row[28 + i] = upper_r[i];
        }
        // Constant position channels on the spine, as in Bandai files.
        row[12] = 15.7357;
        row[24] = lower_l;
    }
    Clip::new(skeleton(), 1.0 / 30.0, motion).unwrap()
}

fn max_diff(a: &Mat3, b: &Mat3) -> f64 {
    (0..9).map(|k| (a[k / 3][k % 3] - b[k / 3][k % 3]).abs()).fold(0.0, f64::max)
}

/// Asserts that `back` has the rotations of `orig` over `range` for every joint the encoder learns (compared as
/// rotation matrices, or angles modulo 360° for the hinge), and the same Hips translation.
fn assert_round_trip(enc: &PoseEncoder, orig: &Clip, range: std::ops::Range<usize>, back: &Clip) {
    let sk = orig.skeleton();
    let learned = |name: &str| enc.pose_feature_names().iter().any(|f| f.starts_with(&format!("{name}.")));
    let (om, bm) = (orig.motion(), back.motion());
    for (r, t) in range.enumerate() {
        let (a, b) = (om.row(t), bm.row(r));
        for (j, jt) in sk.joints().iter().enumerate().filter(|(_, jt)| learned(&jt.name)) {
            let cols: Vec<usize> = sk
                .channel_range(j)
                .filter(|&c| jt.channels[c - sk.channel_range(j).start].is_rotation())
                .collect();
            match jt.rotation_order() {
                Some(order) => {
                    let e = |row: ndarray::ArrayView1<'_, f64>| [row[cols[0]], row[cols[1]], row[cols[2]]];
                    let d = max_diff(&euler_to_matrix(order, e(a)), &euler_to_matrix(order, e(b)));
                    assert!(d < 1e-9, "{} frame {t}: rotations differ by {d}", jt.name);
                }
                None => {
                    for &c in &cols {
                        assert!(wrap_deg(a[c] - b[c]).abs() < 1e-9, "{} frame {t}", jt.name);
                    }
                }
            }
        }
        for c in HIPS..HIPS + 3 {
            assert!((a[c] - b[c]).abs() < 1e-9 * (1.0 + a[c].abs()), "translation {c} frame {t}");
        }
    }
}

#[test]
fn decode_inverts_encode_for_both_representations() {
    let clips = [walk(0.0, [0.0; 3], 90, 0.0), walk(180.0, [5.0, 0.0, 300.0], 75, 1.0)];
    for representation in [Representation::Euler, Representation::RotationVector] {
        let enc = PoseParams::new().representation(representation).fit(&[&clips[0], &clips[1]]).unwrap();
        for clip in &clips {
            for range in [0..clip.frames(), 10..41, 60..61] {
                let e = enc.encode(clip, range.clone()).unwrap();
                assert_eq!(e.pose.dim(), (range.len(), enc.n_pose_features()));
                let back = enc.decode(e.pose.view(), e.displacement.view(), &e.placement).unwrap();
                assert_eq!(back.frames(), range.len());
                assert_round_trip(&enc, clip, range, &back);
            }
        }
    }
}

#[test]
fn what_is_learned_and_what_is_written_back() {
    let clip = walk(0.0, [0.0; 3], 60, 0.0);
    let enc = PoseParams::new().fit(&[&clip]).unwrap();
    assert_eq!(enc.body_joint(), "Hips");
    assert_eq!(enc.translation_joint(), Some("Hips"));
    assert_eq!(enc.dropped_joint_names(), ["Toes_L"]);
    let names = enc.pose_feature_names();
    assert!(!names.iter().any(|n| n.starts_with("joint_Root") || n.starts_with("Toes_L")));
    assert!(!names.iter().any(|n| n.contains("position")));
    // Hips 3, Spine 3, Chest 3, UpperLeg_L 3, hinge 1, UpperLeg_R 3.
    assert_eq!(enc.n_pose_features(), 16);
    assert_eq!(enc.feature_names().len(), 16 + enc.n_displacement_features());
    let constant = enc.constant_channels();
    for c in (0..6).chain(12..15) {
        assert!(constant.contains(&c), "channel {c}");
    }
    let e = enc.encode(&clip, 5..25).unwrap();
    let back = enc.decode(e.pose.view(), e.displacement.view(), &e.placement).unwrap();
    assert!(back.motion().column(12).iter().all(|&v| v == 15.7357));
    assert!(back.motion().column(0).iter().all(|&v| v == 0.0));
    // The dropped toe gets its mean rotation on every frame.
    for c in 25..28 {
        assert!(back.motion().column(c).iter().all(|&v| v == enc.write_back_value(c)));
    }
    assert!((enc.write_back_value(26) - 20.0).abs() < 2.0);

    let keep = PoseParams::new().keep(["toes*"]).fit(&[&clip]).unwrap();
    assert!(keep.dropped_joint_names().is_empty());
    assert_eq!(keep.n_pose_features(), 16 + 2, "the toe's z channel is constant");
}

#[test]
fn walks_in_any_direction_encode_alike() {
    let reference = walk(0.0, [0.0; 3], 80, 0.3);
    for representation in [Representation::Euler, Representation::RotationVector] {
        for yaw in [180.0, 90.0, -135.0, 33.0] {
            let turned = walk(yaw, [-40.0, 2.0, 700.0], 80, 0.3);
            let enc = PoseParams::new().representation(representation).fit(&[&reference, &turned]).unwrap();
            let (a, b) = (enc.encode(&reference, 7..50).unwrap(), enc.encode(&turned, 7..50).unwrap());
            let dp = (&a.pose - &b.pose).mapv(f64::abs).fold(0.0, |m: f64, &v| m.max(v));
            let dd = (&a.displacement - &b.displacement).mapv(f64::abs).fold(0.0, |m: f64, &v| m.max(v));
            assert!(dp < 1e-9 && dd < 1e-9, "{representation:?} yaw {yaw}: pose {dp}, displacement {dd}");
            assert!((wrap_deg(b.placement.heading_deg - a.placement.heading_deg - yaw)).abs() < 1e-9);
            // Turned to the heading, the walker moves towards +z.
            assert!(a.displacement[[42, 2]] > 0.9 * 120.0 * 42.0 / 30.0);
        }
    }
}

#[test]
fn decoding_elsewhere_moves_and_turns_the_whole_walk() {
    let clip = walk(0.0, [0.0; 3], 60, 0.0);
    let target = walk(90.0, [10.0, 0.0, -20.0], 60, 0.0);
    let enc = PoseParams::new().fit(&[&clip]).unwrap();
    let e = enc.encode(&clip, 0..60).unwrap();
    let mut placement = enc.encode(&target, 0..60).unwrap().placement;
    placement.frame_time = 0.01;
    let back = enc.decode(e.pose.view(), e.displacement.view(), &placement).unwrap();
    assert_eq!(back.frame_time(), 0.01);
    assert_round_trip(&enc, &target, 0..60, &back);
}

#[test]
fn cycles_get_the_numbers_of_their_take() {
    let clip = walk(0.0, [0.0; 3], 120, 0.0);
    let enc = PoseParams::new().fit(&[&clip]).unwrap();
    let whole = enc.encode(&clip, 0..120).unwrap();
    let cycle = enc.encode(&clip, 40..70).unwrap();
    // The Hips features depend on the range's heading; every other joint's must be the take's rows exactly.
    let first_other = 3;
    let a = whole.pose.slice(s![40..70, first_other..]);
    let b = cycle.pose.slice(s![.., first_other..]);
    assert_eq!(a, b);
    // Continuous in time: the spine passes 90° and the chest ±180° without jumps.
    for w in whole.pose.rows().into_iter().collect::<Vec<_>>().windows(2) {
        let jump = (&w[1] - &w[0]).mapv(f64::abs).fold(0.0, |m: f64, &v| m.max(v));
        assert!(jump < 20.0, "jump {jump}");
    }
}

#[test]
fn a_clip_stored_on_the_other_branch_encodes_the_same() {
    let clip = walk(0.0, [0.0; 3], 50, 0.0);
    let mut flipped = clip.clone();
    {
        let mut m = flipped.motion_mut();
        for t in (0..50).filter(|t| t % 3 == 0) {
            for base in [SPINE_ROT, 21, 28] {
                let e = [m[[t, base]], m[[t, base + 1]], m[[t, base + 2]]];
                let alt = euler_alternative(EulerOrder::Zxy, e);
                for i in 0..3 {
                    m[[t, base + i]] = alt[i] + 360.0;
                }
            }
        }
    }
    for representation in [Representation::Euler, Representation::RotationVector] {
        let enc = PoseParams::new().representation(representation).fit(&[&clip, &flipped]).unwrap();
        let (a, b) = (enc.encode(&clip, 0..50).unwrap(), enc.encode(&flipped, 0..50).unwrap());
        let d = (&a.pose - &b.pose).mapv(f64::abs).fold(0.0, |m: f64, &v| m.max(v));
        assert!(d < 1e-9, "{representation:?}: {d}");
    }
}

#[test]
fn bad_inputs_give_typed_errors() {
    let clip = walk(0.0, [0.0; 3], 30, 0.0);
    let params = PoseParams::new();
    assert!(matches!(params.fit(&[]), Err(MocapError::InvalidParameter { name: "clips", .. })));
    let other = Clip::new(
        Skeleton::new(vec![joint("Hips", None, vec![XPosition, YPosition, ZPosition])]).unwrap(),
        0.1,
        Array2::zeros((3, 3)),
    )
    .unwrap();
    match params.fit(&[&clip, &clip, &other]) {
        Err(MocapError::InvalidParameter { name: "clips", reason }) => assert!(reason.contains("clip 2"), "{reason}"),
        r => panic!("{r:?}"),
    }
    match PoseParams::new().drop(["*finger*", "Tail"]).fit(&[&clip]) {
        Err(MocapError::UnknownJoint(p)) => assert_eq!(p, "*finger*"),
        r => panic!("{r:?}"),
    }
    assert!(matches!(PoseParams::new().keep(["Tail"]).fit(&[&clip]), Err(MocapError::UnknownJoint(p)) if p == "Tail"));
    assert!(matches!(
        PoseParams::new().constant_tolerance(f64::NAN).fit(&[&clip]),
        Err(MocapError::InvalidParameter { name: "constant_tolerance", .. })
    ));

    let enc = params.fit(&[&clip]).unwrap();
    for range in [5..5, 20..31] {
        assert!(matches!(enc.encode(&clip, range), Err(MocapError::InvalidParameter { name: "frames", .. })));
    }
    assert!(matches!(enc.encode(&other, 0..3), Err(MocapError::InvalidParameter { name: "clip", .. })));
    let mut nan = clip.clone();
    nan.motion_mut()[[4, 20]] = f64::NAN;
    assert!(matches!(enc.encode(&nan, 0..10), Err(MocapError::NonFinite { frame: 4, channel: 20 })));

    let e = enc.encode(&clip, 0..10).unwrap();
    let mut pose = e.pose.clone();
    pose[[2, 3]] = f64::INFINITY;
    let r = enc.decode(pose.view(), e.displacement.view(), &e.placement);
    assert!(matches!(r, Err(MocapError::NonFinite { frame: 2, channel: 3 })));
    let r = enc.decode(e.pose.slice(s![.., 1..]), e.displacement.view(), &e.placement);
    assert!(matches!(r, Err(MocapError::ChannelMismatch { .. })));
    let r = enc.decode(e.pose.view(), e.displacement.slice(s![1.., ..]), &e.placement);
    assert!(matches!(r, Err(MocapError::InvalidParameter { name: "displacement", .. })));
    let r = enc.decode(e.pose.slice(s![0..0, ..]), e.displacement.slice(s![0..0, ..]), &e.placement);
    assert!(matches!(r, Err(MocapError::InvalidParameter { name: "pose", .. })));
    let mut bad = e.placement;
    bad.heading_deg = f64::NAN;
    let r = enc.decode(e.pose.view(), e.displacement.view(), &bad);
    assert!(matches!(r, Err(MocapError::InvalidParameter { name: "placement", .. })));
}

#[test]
fn the_encoder_survives_serialisation() {
    let clip = walk(0.0, [0.0; 3], 40, 0.0);
    for representation in [Representation::Euler, Representation::RotationVector] {
        let enc = PoseParams::new().representation(representation).fit(&[&clip]).unwrap();
        let json = serde_json::to_string(&enc).unwrap();
        let back: PoseEncoder = serde_json::from_str(&json).unwrap();
        assert_eq!(back, enc);
        assert_eq!(back.encode(&clip, 3..30).unwrap(), enc.encode(&clip, 3..30).unwrap());
    }
}

fn config() -> Config {
    Config {
        cases: 48,
        rng_seed: RngSeed::Fixed(0x5EED_0507),
        ..Config::default()
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn heading_and_start_never_change_the_features(
        yaw in -180.0f64..180.0, x in -500.0f64..500.0, z in -500.0f64..500.0, phase in 0.0f64..6.0,
        start in 0usize..30, len in 2usize..30, rotvec in any::<bool>(),
    ) {
        let representation = if rotvec { Representation::RotationVector } else { Representation::Euler };
        let (a, b) = (walk(0.0, [0.0; 3], 60, phase), walk(yaw, [x, 0.0, z], 60, phase));
        let enc = PoseParams::new().representation(representation).fit(&[&a, &b]).unwrap();
        let range = start..start + len;
        let (ea, eb) = (enc.encode(&a, range.clone()).unwrap(), enc.encode(&b, range.clone()).unwrap());
        let dp = (&ea.pose - &eb.pose).mapv(f64::abs).fold(0.0, |m: f64, &v| m.max(v));
        let dd = (&ea.displacement - &eb.displacement).mapv(f64::abs).fold(0.0, |m: f64, &v| m.max(v));
        prop_assert!(dp < 1e-8 && dd < 1e-8, "pose {} displacement {}", dp, dd);
        let back = enc.decode(eb.pose.view(), eb.displacement.view(), &eb.placement).unwrap();
        assert_round_trip(&enc, &b, range, &back);
    }
}

fn bandai(file: &str) -> Option<Clip> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/bandai-namco/dataset-2");
    let path = Path::new(dir).join(file);
    if !path.exists() {
        eprintln!("skipping: {} is absent", path.display());
        return None;
    }
    Some(motionstyle_mocap::bvh::read_file(&path).unwrap())
}

#[test]
fn bandai_walks_towards_plus_and_minus_z_encode_alike() {
    // walk_normal_001 walks towards +z, walk_normal_002 towards −z.
    let (Some(plus), Some(minus)) = (bandai("dataset-2_walk_normal_001.bvh"), bandai("dataset-2_walk_normal_002.bvh"))
    else {
        return;
    };
    for representation in [Representation::Euler, Representation::RotationVector] {
        let enc = PoseParams::new().representation(representation).fit(&[&plus, &minus]).unwrap();
        assert_eq!(enc.body_joint(), "Hips");
        assert_eq!(enc.translation_joint(), Some("Hips"));
        assert_eq!(enc.dropped_joint_names(), ["Toes_L", "Toes_R"]);
        let (ep, em) = (enc.encode(&plus, 0..plus.frames()).unwrap(), enc.encode(&minus, 0..minus.frames()).unwrap());
        let (hp, hm) = (ep.placement.heading_deg, em.placement.heading_deg);
        assert!(wrap_deg(hp).abs() < 10.0 && (wrap_deg(hm).abs() - 180.0).abs() < 10.0, "headings {hp} {hm}");
        // The body's orientation features: same mean posture in both walks (within a few degrees of swing).
        for f in 0..3 {
            let (mp, mm) = (ep.pose.column(f).mean().unwrap(), em.pose.column(f).mean().unwrap());
            assert!((mp - mm).abs() < 8.0, "{representation:?} {}: {mp} vs {mm}", enc.pose_feature_names()[f]);
        }
        for e in [&ep, &em] {
            let last = e.displacement.row(e.displacement.nrows() - 1);
            assert!(last[2] > 800.0 && last[0].abs() < 50.0, "{last}");
        }
        for (clip, e) in [(&plus, &ep), (&minus, &em)] {
            let back = enc.decode(e.pose.view(), e.displacement.view(), &e.placement).unwrap();
            assert_round_trip(&enc, clip, 0..clip.frames(), &back);
            // Every position channel but Hips' is constant in these files: all of them come back.
            let positions = clip.skeleton().channels().enumerate().filter(|(_, ch)| ch.kind.is_position());
            for (c, _) in positions {
                for t in 0..clip.frames() {
                    let (a, b) = (clip.motion()[[t, c]], back.motion()[[t, c]]);
                    assert!((a - b).abs() < 1e-9 * (1.0 + a.abs()), "channel {c} frame {t}: {a} vs {b}");
                }
            }
        }
    }
}
