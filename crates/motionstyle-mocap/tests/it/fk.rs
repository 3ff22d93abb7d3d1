//! Forward kinematics against hand-computed chains, an independent reference, and real Bandai walks.

use std::path::PathBuf;

use motionstyle_mocap::fk::{ForwardKinematics, PointKind};
use motionstyle_mocap::rotation::EulerOrder;
use motionstyle_mocap::{ChannelKind, Joint, MocapError, Skeleton};
use ndarray::{Array2, array};

use ChannelKind::{XPosition, XRotation, YPosition, YRotation, ZPosition, ZRotation};

fn rotation_kinds(order: EulerOrder) -> Vec<ChannelKind> {
    order
        .axes()
        .iter()
        .map(|&a| [XRotation, YRotation, ZRotation][a])
        .collect()
}

fn joint(name: &str, parent: Option<usize>, offset: [f64; 3], channels: Vec<ChannelKind>) -> Joint {
    Joint {
        name: name.into(),
        parent,
        offset,
        channels,
        end_site: None,
    }
}

/// Root (6 channels, order `order`) → child at (0, 10, 0) with 3 rotation channels → End Site at (3, 0, 0).
fn two_joint_chain(order: EulerOrder) -> Skeleton {
    let mut root_ch = vec![XPosition, YPosition, ZPosition];
    root_ch.extend(rotation_kinds(order));
    let mut child = joint("child", Some(0), [0.0, 10.0, 0.0], rotation_kinds(order));
    child.end_site = Some([3.0, 0.0, 0.0]);
    Skeleton::new(vec![joint("root", None, [7.0, 7.0, 7.0], root_ch), child]).unwrap()
}

fn close3(got: &[f64], want: [f64; 3], what: &str) {
    for a in 0..3 {
        assert!(
            (got[a] - want[a]).abs() < 1e-12,
            "{what}: {got:?} vs {want:?}"
        );
    }
}

#[test]
fn quarter_turn_chains_match_hand_computation_for_all_orders() {
    // Root at (1, 2, 3) turned by 90° about its first axis then 90° about its second; the child does not turn.
    // Child = root + 10·R e_y, End Site = child + 3·R e_x, with R's columns worked out on paper.
    let cases = [
        (EulerOrder::Xyz, [1.0, 2.0, 13.0], [1.0, 5.0, 13.0]),
        (EulerOrder::Xzy, [-9.0, 2.0, 3.0], [-9.0, 2.0, 6.0]),
        (EulerOrder::Yxz, [11.0, 2.0, 3.0], [11.0, 2.0, 0.0]),
        (EulerOrder::Yzx, [1.0, 2.0, 13.0], [1.0, 5.0, 13.0]),
        (EulerOrder::Zxy, [1.0, 2.0, 13.0], [1.0, 5.0, 13.0]),
        (EulerOrder::Zyx, [-9.0, 2.0, 3.0], [-9.0, 2.0, 0.0]),
    ];
    for (order, child, end) in cases {
        let sk = two_joint_chain(order);
        let fk = ForwardKinematics::new(&sk);
        let motion = array![[1.0, 2.0, 3.0, 90.0, 90.0, 0.0, 0.0, 0.0, 0.0]];
        let p = fk.positions(motion.view()).unwrap();
        assert_eq!(p.shape(), &[1, 3, 3]);
        let what = format!("{order:?}");
        // The position channels replace the root's (7, 7, 7) offset.
        close3(
            p.slice(ndarray::s![0, 0, ..]).as_slice().unwrap(),
            [1.0, 2.0, 3.0],
            &what,
        );
        close3(
            p.slice(ndarray::s![0, 1, ..]).as_slice().unwrap(),
            child,
            &what,
        );
        close3(
            p.slice(ndarray::s![0, 2, ..]).as_slice().unwrap(),
            end,
            &what,
        );
    }
}

#[test]
fn child_rotation_moves_only_what_hangs_below_it() {
    // ZXY as in Bandai: root turned 90° about z, child turned 90° about x.
    // Child: (1,2,3) + Rz(90)(0,10,0) = (-9,2,3). End: Rz(90)·Rx(90)·(0,0,5) = Rz(90)(0,−5,0) = (5,0,0).
    let mut sk = two_joint_chain(EulerOrder::Zxy).joints().to_vec();
    sk[1].end_site = Some([0.0, 0.0, 5.0]);
    let sk = Skeleton::new(sk).unwrap();
    let fk = ForwardKinematics::new(&sk);
    let p = fk
        .positions(array![[1.0, 2.0, 3.0, 90.0, 0.0, 0.0, 0.0, 90.0, 0.0]].view())
        .unwrap();
    close3(
        p.slice(ndarray::s![0, 1, ..]).as_slice().unwrap(),
        [-9.0, 2.0, 3.0],
        "child",
    );
    close3(
        p.slice(ndarray::s![0, 2, ..]).as_slice().unwrap(),
        [-4.0, 2.0, 3.0],
        "end",
    );
}

/// Rodrigues rotation of `v` by `deg` about coordinate axis `axis`, independent of the library.
fn rotate_about(axis: usize, deg: f64, v: [f64; 3]) -> [f64; 3] {
    let (s, c) = deg.to_radians().sin_cos();
    let mut k = [0.0; 3];
    k[axis] = 1.0;
    let kv = v[axis];
    let kxv = [
        k[1] * v[2] - k[2] * v[1],
        k[2] * v[0] - k[0] * v[2],
        k[0] * v[1] - k[1] * v[0],
    ];
    [0, 1, 2].map(|i| v[i] * c + kxv[i] * s + k[i] * kv * (1.0 - c))
}

/// Slow reference: a point's world position by walking up the chain and applying each joint's rotations to the
/// vector one by one (last listed channel first).
fn reference_position(sk: &Skeleton, frame: &[f64], joint: usize, local: [f64; 3]) -> [f64; 3] {
    let mut v = local;
    let mut j = Some(joint);
    while let Some(i) = j {
        let jt = sk.joint(i);
        let cols = sk.channel_range(i);
        for (k, kind) in jt.channels.iter().enumerate().rev() {
            if kind.is_rotation() {
                v = rotate_about(kind.axis(), frame[cols.start + k], v);
            }
        }
        let mut t = jt.offset;
        for (k, kind) in jt.channels.iter().enumerate() {
            if kind.is_position() {
                t[kind.axis()] = frame[cols.start + k];
            }
        }
        v = [v[0] + t[0], v[1] + t[1], v[2] + t[2]];
        j = jt.parent;
    }
    v
}

#[test]
fn mixed_chains_match_the_slow_reference() {
    // Every order, a 6-channel non-root joint, joints with one, two and no rotation channels, End Sites.
    let mut joints = vec![joint(
        "root",
        None,
        [0.0, 0.0, 0.0],
        vec![
            XPosition, YPosition, ZPosition, YRotation, XRotation, ZRotation,
        ],
    )];
    for (i, order) in EulerOrder::ALL.into_iter().enumerate() {
        let mut ch = rotation_kinds(order);
        if i == 2 {
            ch.insert(0, ZPosition);
            ch.insert(0, XPosition);
        }
        joints.push(joint(
            &format!("j{i}"),
            Some(i),
            [1.0, 2.0 + i as f64, -0.5],
            ch,
        ));
    }
    joints.push(joint("one", Some(6), [0.0, 3.0, 1.0], vec![ZRotation]));
    joints.push(joint(
        "two",
        Some(7),
        [2.0, 0.0, 1.0],
        vec![XRotation, YRotation],
    ));
    joints.push(joint("none", Some(3), [0.5, 0.5, 0.5], vec![]));
    joints[8].end_site = Some([0.0, 4.0, 0.0]);
    joints[9].end_site = Some([1.0, 1.0, 1.0]);
    joints[4].end_site = Some([-2.0, 0.0, 0.0]);
    let sk = Skeleton::new(joints).unwrap();
    let fk = ForwardKinematics::new(&sk);
    let frames = 7;
    let motion = Array2::from_shape_fn((frames, sk.num_channels()), |(f, c)| {
        // Deterministic, irregular angles over the whole circle.
        let x = ((f * 31 + c * 17) % 97) as f64 / 97.0;
        360.0 * x - 180.0 + 0.37 * c as f64
    });
    let p = fk.positions(motion.view()).unwrap();
    assert_eq!(p.shape(), &[frames, sk.len() + 3, 3]);
    for f in 0..frames {
        let row = motion.row(f).to_vec();
        for (pi, pt) in fk.points().iter().enumerate() {
            let want = match pt.kind {
                PointKind::Joint(j) => reference_position(&sk, &row, j, [0.0; 3]),
                PointKind::EndSite(j) => {
                    reference_position(&sk, &row, j, sk.joint(j).end_site.unwrap())
                }
            };
            for a in 0..3 {
                let got = p[[f, pi, a]];
                assert!(
                    (got - want[a]).abs() < 1e-11,
                    "frame {f} point {} axis {a}",
                    pt.name
                );
            }
        }
    }
    assert_eq!(fk.end_site_of(4), Some(sk.len()));
    assert_eq!(fk.end_site_of(1), None);
    assert_eq!(fk.points()[sk.len()].parent, Some(4));
}

#[test]
fn wrong_channel_count_is_an_error() {
    let sk = two_joint_chain(EulerOrder::Xyz);
    let fk = ForwardKinematics::new(&sk);
    let err = fk.positions(Array2::zeros((3, 8)).view()).unwrap_err();
    assert!(
        matches!(
            err,
            MocapError::ChannelMismatch {
                expected: 9,
                got: 8
            }
        ),
        "{err}"
    );
}

/// The Bandai Namco data folder, or `None` (skipping, or failing under `MOTIONSTYLE_REQUIRE_DATA=1`) when absent.
fn bandai_dir() -> Option<PathBuf> {
    motionstyle_testdata::bandai()
}

#[test]
fn bandai_feet_touch_the_floor() {
    let Some(dir) = bandai_dir() else { return };
    // One take per dataset-2 style, and dataset-1 walks: the floor is Y = 0 (cm, Y up).
    let names = [
        "dataset-2/dataset-2_walk_normal_001.bvh",
        "dataset-2/dataset-2_walk_active_001.bvh",
        "dataset-2/dataset-2_walk_elderly_001.bvh",
        "dataset-2/dataset-2_walk_exhausted_001.bvh",
        "dataset-2/dataset-2_walk_youthful_001.bvh",
        "dataset-2/dataset-2_walk_feminine_001.bvh",
        "dataset-2/dataset-2_walk_masculine_001.bvh",
        "dataset-1/dataset-1_walk_happy_001.bvh",
        "dataset-1/dataset-1_walk_sad_001.bvh",
    ];
    let mut contact = Vec::new();
    for name in names {
        let clip = motionstyle_mocap::bvh::read_file(&dir.join(name)).unwrap();
        let sk = clip.skeleton();
        let fk = ForwardKinematics::new(sk);
        let p = fk.positions(clip.motion()).unwrap();
        for side in ["L", "R"] {
            let foot = sk.require(&format!("Foot_{side}")).unwrap();
            let toes = sk.require(&format!("Toes_{side}")).unwrap();
            // The lowest of ankle and toe at each frame; over a walk its minimum is the contact height.
            let low: Vec<f64> = (0..clip.frames())
                .map(|f| p[[f, foot, 1]].min(p[[f, toes, 1]]))
                .collect();
            let min = low.iter().cloned().fold(f64::INFINITY, f64::min);
            eprintln!("{name} {side}: lowest foot joint {min:.2} cm above the floor");
            // Joint centres sit a few cm above the sole: never below the floor, never far above it.
            assert!(
                (0.0..8.0).contains(&min),
                "{name} {side}: lowest foot joint {min:.2} cm"
            );
            contact.push(min);
            // The foot leaves the floor while swinging, but the head stays far above it.
            let max = low.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            assert!(
                max - min > 5.0,
                "{name} {side}: foot never lifts ({min:.2}..{max:.2})"
            );
        }
        let head = sk.require("Head").unwrap();
        let head_min = (0..clip.frames())
            .map(|f| p[[f, head, 1]])
            .fold(f64::INFINITY, f64::min);
        assert!(head_min > 120.0, "{name}: head at {head_min:.1} cm");
    }
    // Same actors' feet, same floor: the contact height hardly varies between takes and sides.
    let lo = contact.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = contact.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    assert!(
        hi - lo < 2.0,
        "contact heights spread over {lo:.2}..{hi:.2} cm"
    );
}
