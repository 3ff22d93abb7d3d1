//! Round trips and invariances on synthetic walks.

use super::*;

#[test]
fn decode_inverts_encode_for_both_representations() {
    let clips = [
        walk(0.0, [0.0; 3], 90, 0.0),
        walk(180.0, [5.0, 0.0, 300.0], 75, 1.0),
    ];
    for representation in [Representation::Euler, Representation::RotationVector] {
        let enc = PoseEncoderParams::new()
            .representation(representation)
            .fit(&[&clips[0], &clips[1]])
            .unwrap();
        for clip in &clips {
            for range in [0..clip.frames(), 10..41, 60..61] {
                let e = enc.encode(clip, range.clone()).unwrap();
                assert_eq!(e.pose.dim(), (range.len(), enc.n_pose_features()));
                let back = enc
                    .decode(e.pose.view(), e.displacement.view(), &e.placement)
                    .unwrap();
                assert_eq!(back.frames(), range.len());
                assert_round_trip(&enc, clip, range, &back);
            }
        }
    }
}

#[test]
fn what_is_learned_and_what_is_written_back() {
    let clip = walk(0.0, [0.0; 3], 60, 0.0);
    let enc = PoseEncoderParams::new().fit(&[&clip]).unwrap();
    assert_eq!(enc.body_joint(), "Hips");
    assert_eq!(enc.translation_joint(), Some("Hips"));
    assert_eq!(enc.dropped_joint_names(), ["Toes_L"]);
    let names = enc.pose_feature_names();
    assert!(
        !names
            .iter()
            .any(|n| n.starts_with("joint_Root") || n.starts_with("Toes_L"))
    );
    assert!(!names.iter().any(|n| n.contains("position")));
    // Hips 3, Spine 3, Chest 3, UpperLeg_L 3, hinge 1, UpperLeg_R 3.
    assert_eq!(enc.n_pose_features(), 16);
    assert_eq!(
        enc.feature_names().len(),
        16 + enc.n_displacement_features()
    );
    let constant = enc.constant_channels();
    for c in (0..6).chain(12..15) {
        assert!(constant.contains(&c), "channel {c}");
    }
    let e = enc.encode(&clip, 5..25).unwrap();
    let back = enc
        .decode(e.pose.view(), e.displacement.view(), &e.placement)
        .unwrap();
    assert!(back.motion().column(12).iter().all(|&v| v == 15.7357));
    assert!(back.motion().column(0).iter().all(|&v| v == 0.0));
    // The dropped toe gets its mean rotation on every frame.
    for c in 25..28 {
        assert!(
            back.motion()
                .column(c)
                .iter()
                .all(|&v| v == enc.write_back_value(c))
        );
    }
    assert!((enc.write_back_value(26) - 20.0).abs() < 2.0);

    let keep = PoseEncoderParams::new()
        .keep(["toes*"])
        .fit(&[&clip])
        .unwrap();
    assert!(keep.dropped_joint_names().is_empty());
    assert_eq!(
        keep.n_pose_features(),
        16 + 2,
        "the toe's z channel is constant"
    );
}

#[test]
fn walks_in_any_direction_encode_alike() {
    let reference = walk(0.0, [0.0; 3], 80, 0.3);
    for representation in [Representation::Euler, Representation::RotationVector] {
        for yaw in [180.0, 90.0, -135.0, 33.0] {
            let turned = walk(yaw, [-40.0, 2.0, 700.0], 80, 0.3);
            let enc = PoseEncoderParams::new()
                .representation(representation)
                .fit(&[&reference, &turned])
                .unwrap();
            let (a, b) = (
                enc.encode(&reference, 7..50).unwrap(),
                enc.encode(&turned, 7..50).unwrap(),
            );
            let dp = (&a.pose - &b.pose)
                .mapv(f64::abs)
                .fold(0.0, |m: f64, &v| m.max(v));
            let dd = (&a.displacement - &b.displacement)
                .mapv(f64::abs)
                .fold(0.0, |m: f64, &v| m.max(v));
            assert!(
                dp < 1e-9 && dd < 1e-9,
                "{representation:?} yaw {yaw}: pose {dp}, displacement {dd}"
            );
            assert!(
                (wrap_deg(b.placement.heading_deg - a.placement.heading_deg - yaw)).abs() < 1e-9
            );
            // Turned to the heading, the walker moves towards +z.
            // 42 frames at 120 units per second and 30 fps; measured 168.096 for every yaw and representation.
            let along = a.displacement[[42, 2]];
            assert!((along - 120.0 * 42.0 / 30.0).abs() < 0.5, "{along}");
        }
    }
}

#[test]
fn decoding_elsewhere_moves_and_turns_the_whole_walk() {
    let clip = walk(0.0, [0.0; 3], 60, 0.0);
    let target = walk(90.0, [10.0, 0.0, -20.0], 60, 0.0);
    let enc = PoseEncoderParams::new().fit(&[&clip]).unwrap();
    let e = enc.encode(&clip, 0..60).unwrap();
    let mut placement = enc.encode(&target, 0..60).unwrap().placement;
    placement.frame_time = 0.01;
    let back = enc
        .decode(e.pose.view(), e.displacement.view(), &placement)
        .unwrap();
    assert_eq!(back.frame_time(), 0.01);
    assert_round_trip(&enc, &target, 0..60, &back);
}

#[test]
fn cycles_get_the_numbers_of_their_take() {
    let clip = walk(0.0, [0.0; 3], 120, 0.0);
    let enc = PoseEncoderParams::new().fit(&[&clip]).unwrap();
    let whole = enc.encode(&clip, 0..120).unwrap();
    let cycle = enc.encode(&clip, 40..70).unwrap();
    // The Hips features depend on the range's heading; every other joint's must be the take's rows exactly.
    let first_other = 3;
    let a = whole.pose.slice(s![40..70, first_other..]);
    let b = cycle.pose.slice(s![.., first_other..]);
    assert_eq!(a, b);
    // Continuous in time: the spine passes 90° and the chest ±180° without jumps.
    for w in whole.pose.rows().into_iter().collect::<Vec<_>>().windows(2) {
        let jump = (&w[1] - &w[0])
            .mapv(f64::abs)
            .fold(0.0, |m: f64, &v| m.max(v));
        // Measured: at most 8.3 between frames; a wrap would be about 360.
        assert!(jump < 10.0, "jump {jump}");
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
        let enc = PoseEncoderParams::new()
            .representation(representation)
            .fit(&[&clip, &flipped])
            .unwrap();
        let (a, b) = (
            enc.encode(&clip, 0..50).unwrap(),
            enc.encode(&flipped, 0..50).unwrap(),
        );
        let d = (&a.pose - &b.pose)
            .mapv(f64::abs)
            .fold(0.0, |m: f64, &v| m.max(v));
        assert!(d < 1e-9, "{representation:?}: {d}");
    }
}

#[test]
fn the_encoder_survives_serialisation() {
    let clip = walk(0.0, [0.0; 3], 40, 0.0);
    for representation in [Representation::Euler, Representation::RotationVector] {
        let enc = PoseEncoderParams::new()
            .representation(representation)
            .fit(&[&clip])
            .unwrap();
        let json = serde_json::to_string(&enc).unwrap();
        let back: PoseEncoder = serde_json::from_str(&json).unwrap();
        assert_eq!(back, enc);
        assert_eq!(
            back.encode(&clip, 3..30).unwrap(),
            enc.encode(&clip, 3..30).unwrap()
        );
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
        let enc = PoseEncoderParams::new().representation(representation).fit(&[&a, &b]).unwrap();
        let range = start..start + len;
        let (ea, eb) = (enc.encode(&a, range.clone()).unwrap(), enc.encode(&b, range.clone()).unwrap());
        let dp = (&ea.pose - &eb.pose).mapv(f64::abs).fold(0.0, |m: f64, &v| m.max(v));
        let dd = (&ea.displacement - &eb.displacement).mapv(f64::abs).fold(0.0, |m: f64, &v| m.max(v));
        prop_assert!(dp < 1e-8 && dd < 1e-8, "pose {} displacement {}", dp, dd);
        let back = enc.decode(eb.pose.view(), eb.displacement.view(), &eb.placement).unwrap();
        assert_round_trip(&enc, &b, range, &back);
    }
}

#[test]
fn encoding_ranges_together_is_encoding_each_alone_to_the_bit() {
    let clips = [
        walk(0.0, [0.0; 3], 90, 0.0),
        walk(135.0, [5.0, 0.0, 300.0], 75, 1.0),
    ];
    for representation in [Representation::Euler, Representation::RotationVector] {
        let enc = PoseEncoderParams::new()
            .representation(representation)
            .fit(&[&clips[0], &clips[1]])
            .unwrap();
        for clip in &clips {
            let ranges = [10..41, 0..clip.frames(), 60..61, 5..70];
            let together = enc.encode_ranges(clip, &ranges).unwrap();
            assert_eq!(together.len(), ranges.len());
            let bits = |a: &ndarray::Array2<f64>| a.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            for (range, t) in ranges.iter().zip(&together) {
                let alone = enc.encode(clip, range.clone()).unwrap();
                assert_eq!(
                    bits(&t.pose),
                    bits(&alone.pose),
                    "{representation:?} {range:?}"
                );
                assert_eq!(bits(&t.displacement), bits(&alone.displacement));
                assert_eq!(t.placement, alone.placement);
            }
            // The whole clip and the ranges in one call, as a translation asks for them.
            let (whole, parts) = enc.encode_whole_and_ranges(clip, &ranges).unwrap();
            let alone = enc.encode(clip, 0..clip.frames()).unwrap();
            assert_eq!(bits(&whole.pose), bits(&alone.pose), "{representation:?}");
            assert_eq!(bits(&whole.displacement), bits(&alone.displacement));
            assert_eq!(whole.placement, alone.placement);
            for (p, t) in parts.iter().zip(&together) {
                assert_eq!(bits(&p.pose), bits(&t.pose));
            }
        }
    }
    // One range at fault fails the call and is named.
    let enc = PoseEncoderParams::new().fit(&[&clips[0]]).unwrap();
    let err = enc.encode_ranges(&clips[0], &[0..10, 80..91]).unwrap_err();
    assert!(
        matches!(&err, MocapError::InvalidParameter { name: "frames", reason } if reason.contains("80..91")),
        "{err:?}"
    );
}

/// `encode_into` and `decode_into` with buffers kept from call to call give `encode` and `decode` to the bit, for
/// clips of changing lengths (cycles cut from a take, as a stream encodes them), and allocate nothing once their
/// buffers have held the longest.
#[test]
fn encoding_and_decoding_into_kept_buffers_is_the_same_and_allocates_nothing() {
    use motionstyle_mocap::pose::{CodecScratch, Encoded};
    let take = walk(30.0, [5.0, 0.0, 300.0], 90, 0.5);
    let bits = |a: &Array2<f64>| a.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    for representation in [Representation::Euler, Representation::RotationVector] {
        let enc = PoseEncoderParams::new()
            .representation(representation)
            .fit(&[&take])
            .unwrap();
        let (mut scratch, mut encoded, mut motion) = (
            CodecScratch::default(),
            Encoded::default(),
            Array2::zeros((0, 0)),
        );
        // The longest first, then shorter and longer pieces (all within it), twice.
        let pieces = [0..90, 3..36, 36..70, 70..74, 10..88, 50..51];
        for pass in 0..2 {
            for range in pieces.iter().cloned() {
                let clip = take.slice_frames(range.clone()).unwrap();
                let want = enc.encode(&clip, 0..clip.frames()).unwrap();
                let want_back = enc
                    .decode(want.pose.view(), want.displacement.view(), &want.placement)
                    .unwrap();
                let ((), allocations, _) = crate::counting::measure(|| {
                    enc.encode_into(&clip, 0..clip.frames(), &mut scratch, &mut encoded)
                        .unwrap();
                    enc.decode_into(
                        encoded.pose.view(),
                        encoded.displacement.view(),
                        &encoded.placement,
                        &mut scratch,
                        &mut motion,
                    )
                    .unwrap();
                });
                let what = format!("{representation:?}, pass {pass}, {range:?}");
                assert_eq!(bits(&encoded.pose), bits(&want.pose), "{what}");
                assert_eq!(
                    bits(&encoded.displacement),
                    bits(&want.displacement),
                    "{what}"
                );
                assert_eq!(encoded.placement, want.placement, "{what}");
                assert_eq!(
                    bits(&motion),
                    bits(&want_back.motion().to_owned()),
                    "{what}"
                );
                if pass == 1 || range != (0..90) {
                    assert_eq!(allocations, 0, "{what}");
                }
            }
        }
    }
}
