//! Every bad input gives its typed error.

use super::*;

#[test]
fn bad_inputs_give_typed_errors() {
    let clip = walk(0.0, [0.0; 3], 30, 0.0);
    let params = PoseEncoderParams::new();
    assert!(matches!(
        params.fit(&[]),
        Err(MocapError::InvalidParameter { name: "clips", .. })
    ));
    let other = Clip::new(
        Skeleton::new(vec![joint(
            "Hips",
            None,
            vec![XPosition, YPosition, ZPosition],
        )])
        .unwrap(),
        0.1,
        Array2::zeros((3, 3)),
    )
    .unwrap();
    match params.fit(&[&clip, &clip, &other]) {
        Err(MocapError::InvalidParameter {
            name: "clips",
            reason,
        }) => assert!(reason.contains("clip 2"), "{reason}"),
        r => panic!("{r:?}"),
    }
    match PoseEncoderParams::new()
        .drop(["*finger*", "Tail"])
        .fit(&[&clip])
    {
        Err(MocapError::UnknownJoint(p)) => assert_eq!(p, "*finger*"),
        r => panic!("{r:?}"),
    }
    assert!(
        matches!(PoseEncoderParams::new().keep(["Tail"]).fit(&[&clip]), Err(MocapError::UnknownJoint(p)) if p == "Tail")
    );
    assert!(matches!(
        PoseEncoderParams::new()
            .constant_tolerance(f64::NAN)
            .fit(&[&clip]),
        Err(MocapError::InvalidParameter {
            name: "constant_tolerance",
            ..
        })
    ));

    let enc = params.fit(&[&clip]).unwrap();
    for range in [5..5, 20..31] {
        assert!(matches!(
            enc.encode(&clip, range),
            Err(MocapError::InvalidParameter { name: "frames", .. })
        ));
    }
    assert!(matches!(
        enc.encode(&other, 0..3),
        Err(MocapError::SkeletonMismatch { .. })
    ));
    let mut nan = clip.clone();
    nan.motion_mut()[[4, 20]] = f64::NAN;
    assert!(matches!(
        params.fit(&[&clip, &nan]),
        Err(MocapError::NonFinite {
            frame: 4,
            channel: 20
        })
    ));
    assert!(matches!(
        enc.encode(&nan, 0..10),
        Err(MocapError::NonFinite {
            frame: 4,
            channel: 20
        })
    ));

    let e = enc.encode(&clip, 0..10).unwrap();
    let mut pose = e.pose.clone();
    pose[[2, 3]] = f64::INFINITY;
    let r = enc.decode(pose.view(), e.displacement.view(), &e.placement);
    assert!(matches!(
        r,
        Err(MocapError::NonFinite {
            frame: 2,
            channel: 3
        })
    ));
    let r = enc.decode(
        e.pose.slice(s![.., 1..]),
        e.displacement.view(),
        &e.placement,
    );
    assert!(matches!(r, Err(MocapError::ChannelMismatch { .. })));
    let r = enc.decode(
        e.pose.view(),
        e.displacement.slice(s![1.., ..]),
        &e.placement,
    );
    assert!(matches!(
        r,
        Err(MocapError::InvalidParameter {
            name: "displacement",
            ..
        })
    ));
    let r = enc.decode(
        e.pose.slice(s![0..0, ..]),
        e.displacement.slice(s![0..0, ..]),
        &e.placement,
    );
    assert!(matches!(
        r,
        Err(MocapError::InvalidParameter { name: "pose", .. })
    ));
    let mut bad = e.placement;
    bad.heading_deg = f64::NAN;
    let r = enc.decode(e.pose.view(), e.displacement.view(), &bad);
    assert!(matches!(
        r,
        Err(MocapError::InvalidParameter {
            name: "placement",
            ..
        })
    ));
}
