//! Retargeting (issue 18): joint maps, normalisation and the transfer, on synthetic skeletons built here.

use motionstyle_mocap::fk::ForwardKinematics;
use motionstyle_mocap::retarget::{
    Axis, HumanJoint, HumanRest, JointMap, Preset, Retargeter, retarget,
};
use motionstyle_mocap::rotation::{Mat3, mat_mul};
use motionstyle_mocap::{ChannelKind, Clip, Joint, MocapError, Skeleton};
use ndarray::Array3;

/// World positions of every joint (no End Sites): frames × joints × 3.
pub fn joint_positions(clip: &Clip) -> Array3<f64> {
    let fk = ForwardKinematics::new(clip.skeleton());
    let p = fk.positions(clip.motion()).expect("one column per channel");
    p.slice(ndarray::s![.., ..clip.skeleton().len(), ..])
        .to_owned()
}

/// The local rotation of joint `j` at frame `f`.
pub fn local_rotation(clip: &Clip, f: usize, j: usize) -> Mat3 {
    let sk = clip.skeleton();
    let joint = sk.joint(j);
    let motion = clip.motion();
    let row = motion.row(f);
    let first = sk.channel_range(j).start;
    let mut m = motionstyle_mocap::rotation::IDENTITY3;
    for (k, kind) in joint.channels.iter().enumerate() {
        if kind.is_rotation() {
            m = mat_mul(
                &m,
                &motionstyle_mocap::rotation::axis_matrix(kind.axis(), row[first + k]),
            );
        }
    }
    m
}

/// The angle (degrees) between two rotations, from the Frobenius distance `‖A − B‖ = 2√2·sin(θ/2)`, which unlike
/// the trace keeps its precision for small angles.
pub fn angle_between(a: &Mat3, b: &Mat3) -> f64 {
    let mut d2 = 0.0;
    for r in 0..3 {
        for c in 0..3 {
            d2 += (a[r][c] - b[r][c]).powi(2);
        }
    }
    (2.0 * (d2.sqrt() / 8f64.sqrt()).min(1.0).asin()).to_degrees()
}

/// The synthetic walker's skeleton rebuilt as a Mixamo-style rig: `mixamorig:` names, metres, Z up (forward −Y),
/// a T-pose (arms along ±X) and `X Y Z` rotation channels, with the same bone lengths.
fn tpose_z_up_metres(sk: &Skeleton) -> Skeleton {
    arms_z_up_metres(sk, 0.0)
}

/// As [`tpose_z_up_metres`] with the arms `down` degrees below the horizontal (45: an A-pose).
fn arms_z_up_metres(sk: &Skeleton, down: f64) -> Skeleton {
    let (sin, cos) = down.to_radians().sin_cos();
    // Y-up (x, y, z) → Z-up (x, −z, y), centimetres → metres.
    let convert = |v: [f64; 3]| [v[0] / 100.0, -v[2] / 100.0, v[1] / 100.0];
    let arm_chain = ["Arm", "ForeArm", "Hand", "HandIndex1"];
    let joints = sk
        .joints()
        .iter()
        .map(|j| {
            let side = if j.name.starts_with("Left") {
                1.0
            } else {
                -1.0
            };
            let in_arm = arm_chain
                .iter()
                .any(|a| j.name == format!("Left{a}") || j.name == format!("Right{a}"));
            let t_pose = |v: [f64; 3]| {
                if in_arm {
                    let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                    [side * len * cos, -len * sin, 0.0]
                } else {
                    v
                }
            };
            let end_in_arm = j.name.ends_with("HandIndex1");
            Joint {
                name: format!("mixamorig:{}", j.name),
                parent: j.parent,
                offset: convert(t_pose(j.offset)),
                channels: j
                    .channels
                    .iter()
                    .copied()
                    .filter(|k| k.is_position())
                    .chain([
                        ChannelKind::XRotation,
                        ChannelKind::YRotation,
                        ChannelKind::ZRotation,
                    ])
                    .collect(),
                end_site: j.end_site.map(|e| {
                    if end_in_arm {
                        let len = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
                        convert([side * len * cos, -len * sin, 0.0])
                    } else {
                        convert(e)
                    }
                }),
            }
        })
        .collect();
    Skeleton::new(joints).expect("a valid skeleton")
}

fn walker() -> Clip {
    crate::walker()
}

#[test]
fn presets_map_the_synthetic_walker_by_name_and_read_its_axes() {
    let clip = walker();
    let map = JointMap::auto(clip.skeleton()).unwrap();
    assert_eq!(map.preset(), Some(Preset::Synth));
    assert_eq!(map.len(), 21, "{map:?}");
    assert_eq!(map.get(HumanJoint::Chest), Some("Spine1"));
    assert_eq!(map.get(HumanJoint::UpperChest), None);
    assert_eq!(map.get(HumanJoint::LeftToes), Some("LeftToeBase"));
    let rest = HumanRest::new(clip.skeleton(), &map).unwrap();
    assert_eq!((rest.up(), rest.forward()), (Axis::PosY, Axis::PosZ));
    // Hip to knee 43 cm plus knee to ankle 42 cm, times the actor's scale.
    let s = clip.skeleton().joint(16).offset[1] / -43.0;
    assert!((rest.leg_length() - 85.0 * s).abs() < 1e-9 * s);

    let rig = tpose_z_up_metres(clip.skeleton());
    let map = JointMap::auto(&rig).unwrap();
    assert_eq!(map.preset(), Some(Preset::Synth));
    assert_eq!(map.get(HumanJoint::Hips), Some("mixamorig:Hips"));
    let rest = HumanRest::new(&rig, &map).unwrap();
    assert_eq!((rest.up(), rest.forward()), (Axis::PosZ, Axis::NegY));
    assert!((rest.leg_length() - 0.85 * s).abs() < 1e-11);
}

#[test]
fn retargeting_onto_the_same_skeleton_gives_the_same_motion() {
    let clip = walker();
    let map = JointMap::auto(clip.skeleton()).unwrap();
    let out = retarget(&clip, &map, clip.skeleton(), &map).unwrap();
    assert_eq!(out.skeleton(), clip.skeleton());
    assert_eq!(out.frame_time(), clip.frame_time());
    // Every mapped joint's rotation, and the root's position, come back; the fingers (unmapped) keep their rest.
    let finger = clip.skeleton().require("LeftHandIndex1").unwrap();
    let mut worst: f64 = 0.0;
    for f in 0..clip.frames() {
        for j in 0..clip.skeleton().len() {
            let d = angle_between(&local_rotation(&clip, f, j), &local_rotation(&out, f, j));
            if j == finger || j == finger + 5 {
                let rest = angle_between(
                    &local_rotation(&out, f, j),
                    &motionstyle_mocap::rotation::IDENTITY3,
                );
                assert!(
                    rest == 0.0 && d > 10.0,
                    "the finger keeps its rest: {rest}° ({d}° from the source)"
                );
            } else {
                worst = worst.max(d);
            }
        }
    }
    assert!(worst < 1e-9, "{worst}°");
    let (a, b) = (clip.motion(), out.motion());
    for c in 0..3 {
        for f in 0..clip.frames() {
            assert!((a[[f, c]] - b[[f, c]]).abs() < 1e-9);
        }
    }
}

/// Same bone lengths, another world, unit, rest pose, channel order and names: every mapped joint lands where the
/// source's does, converted (x, y, z) cm → (x, −z, y) m. An independent check of the whole transfer by FK.
#[test]
fn a_rig_with_the_same_bones_in_another_frame_unit_and_rest_pose_gets_the_same_positions() {
    let clip = walker();
    for down in [0.0, 45.0] {
        same_bones(&clip, &arms_z_up_metres(clip.skeleton(), down));
    }
}

fn same_bones(clip: &Clip, rig: &Skeleton) {
    let rig = rig.clone();
    let from = JointMap::auto(clip.skeleton()).unwrap();
    let to = JointMap::auto(&rig).unwrap();
    let out = retarget(clip, &from, &rig, &to).unwrap();
    assert_eq!(out.skeleton(), &rig);
    let (p, q) = (joint_positions(clip), joint_positions(&out));
    let leg = HumanRest::new(&rig, &to).unwrap().leg_length();
    let mut worst: f64 = 0.0;
    for (_, name) in to.iter() {
        let j = rig.require(name).unwrap();
        for f in 0..clip.frames() {
            let src = [p[[f, j, 0]], p[[f, j, 1]], p[[f, j, 2]]];
            let want = [src[0] / 100.0, -src[2] / 100.0, src[1] / 100.0];
            for a in 0..3 {
                worst = worst.max((q[[f, j, a]] - want[a]).abs() / leg);
            }
        }
    }
    assert!(worst < 1e-12, "worst error {worst} leg lengths");
    // And back: the source motion again.
    let back = retarget(&out, &to, clip.skeleton(), &from).unwrap();
    let r = joint_positions(&back);
    // Every joint comes back: the fingers are unmapped on both sides, and their own rotation moves no joint.
    let err = (&r - &p).mapv(f64::abs).fold(0.0, |m: f64, &v| m.max(v));
    assert!(err < 1e-9, "{err} cm");
}

#[test]
fn missing_joints_are_listed_by_their_canonical_names() {
    let clip = walker();
    // Drop the right leg (joints 19-22).
    let joints: Vec<Joint> = clip.skeleton().joints()[..19].to_vec();
    let sk = Skeleton::new(joints).unwrap();
    match JointMap::auto(&sk) {
        Err(MocapError::Unmapped { skeleton, missing }) => {
            assert_eq!(
                missing,
                ["right_upper_leg", "right_lower_leg", "right_foot"]
            );
            assert!(skeleton.contains("`Hips`"), "{skeleton}");
        }
        other => panic!("expected Unmapped, got {other:?}"),
    }
    // A map that names a joint the skeleton lacks.
    let mut map = JointMap::auto(clip.skeleton()).unwrap();
    map.insert(HumanJoint::Head, "Kopf");
    match map.validate(clip.skeleton()) {
        Err(MocapError::UnknownJoint(name)) => assert_eq!(name, "Kopf"),
        other => panic!("expected UnknownJoint, got {other:?}"),
    }
    // One joint in two roles.
    map.insert(HumanJoint::Head, "Neck");
    match map.validate(clip.skeleton()) {
        Err(MocapError::InvalidParameter { name, reason }) => {
            assert_eq!(name, "joint_map");
            assert_eq!(reason, "joint `Neck` is mapped to both `neck` and `head`");
        }
        other => panic!("expected InvalidParameter, got {other:?}"),
    }
    // The target side of a retarget is named as such.
    match Retargeter::new(
        clip.skeleton(),
        &JointMap::auto(clip.skeleton()).unwrap(),
        &sk,
        &JointMap::new(),
    ) {
        Err(MocapError::Unmapped { skeleton, missing }) => {
            assert!(
                skeleton.starts_with("target skeleton with root `Hips`"),
                "{skeleton}"
            );
            assert_eq!(missing.len(), 15, "{missing:?}");
        }
        other => panic!("expected Unmapped, got {other:?}"),
    }
}

#[test]
fn a_joint_map_round_trips_through_json_and_bad_json_names_its_line() {
    let clip = walker();
    let map = JointMap::auto(clip.skeleton())
        .unwrap()
        .with_axes(Axis::PosY, Axis::PosZ);
    let text = map.to_json();
    assert!(text.contains("\"up\": \"+y\""), "{text}");
    assert!(text.contains("\"left_upper_leg\": \"LeftUpLeg\""), "{text}");
    let back = JointMap::from_json(&text, "map.json").unwrap();
    assert_eq!(
        back.iter().collect::<Vec<_>>(),
        map.iter().collect::<Vec<_>>()
    );
    assert_eq!(
        (back.up(), back.forward()),
        (Some(Axis::PosY), Some(Axis::PosZ))
    );

    let dir = std::env::temp_dir().join(format!("motionstyle-retarget-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("walker.json");
    map.save(&path).unwrap();
    let loaded = JointMap::load(&path).unwrap();
    assert_eq!(
        loaded.iter().collect::<Vec<_>>(),
        map.iter().collect::<Vec<_>>()
    );
    std::fs::remove_dir_all(&dir).unwrap();

    let bad = "{\n  \"joints\": {\n    \"hips\": \"Hips\",\n    \"left_thumb\": \"X\"\n  }\n}";
    match JointMap::from_json(bad, "bad.json") {
        Err(MocapError::Parse {
            file, line, found, ..
        }) => {
            assert_eq!((file.as_str(), line), ("bad.json", 4));
            assert!(found.contains("left_thumb"), "{found}");
        }
        other => panic!("expected Parse, got {other:?}"),
    }
    match JointMap::from_json("{\"up\": \"y\", \"joints\": {}}", "axes.json") {
        Err(MocapError::Parse { line, found, .. }) => {
            assert_eq!(line, 1);
            assert!(found.contains("unknown variant `y`"), "{found}");
        }
        other => panic!("expected Parse, got {other:?}"),
    }
    // Axes must come in perpendicular pairs.
    let m = map.clone().with_axes(Axis::PosY, Axis::NegY);
    match m.validate(clip.skeleton()) {
        Err(MocapError::InvalidParameter { name, reason }) => {
            assert_eq!(name, "joint_map");
            assert!(reason.contains("perpendicular"), "{reason}");
        }
        other => panic!("expected InvalidParameter, got {other:?}"),
    }
}

#[test]
fn targets_that_cannot_hold_the_motion_are_refused_by_joint() {
    let clip = walker();
    let map = JointMap::auto(clip.skeleton()).unwrap();
    let mut joints = clip.skeleton().joints().to_vec();
    // A knee with one rotation channel.
    joints[16].channels = vec![ChannelKind::XRotation];
    let knee = Skeleton::new(joints).unwrap();
    match Retargeter::new(clip.skeleton(), &map, &knee, &map) {
        Err(MocapError::InvalidParameter { name, reason }) => {
            assert_eq!(name, "to_skeleton");
            assert!(reason.contains("joint `LeftLeg` (mapped to `left_lower_leg`) needs one rotation channel about each axis"), "{reason}");
        }
        other => panic!("expected InvalidParameter, got {other:?}"),
    }
    // No position channel from the root to the hips: the travel has nowhere to go.
    let mut joints = clip.skeleton().joints().to_vec();
    joints[0].channels.retain(|k| k.is_rotation());
    let fixed = Skeleton::new(joints).unwrap();
    match Retargeter::new(clip.skeleton(), &map, &fixed, &map) {
        Err(MocapError::InvalidParameter { name, reason }) => {
            assert_eq!(name, "to_skeleton");
            assert!(
                reason.contains("no joint from the root to the hips `Hips` has a position channel"),
                "{reason}"
            );
        }
        other => panic!("expected InvalidParameter, got {other:?}"),
    }
    // A clip of another skeleton than the plan's source.
    let plan = Retargeter::new(clip.skeleton(), &map, clip.skeleton(), &map).unwrap();
    let other = motionstyle_synth::WalkParams::new(
        motionstyle_synth::Actor::random("tall", 99),
        motionstyle_synth::Style::require("neutral").unwrap(),
    )
    .cycles(1)
    .generate()
    .unwrap();
    match plan.run(&other) {
        Err(MocapError::SkeletonMismatch { what, .. }) => assert_eq!(what, "clip to retarget"),
        other => panic!("expected SkeletonMismatch, got {other:?}"),
    }
}

/// SMPL's names come in two spellings (`left_hip` in the SMPL-X tools, `L_Hip` in BVH exports) and Mixamo's with any
/// namespace: both map, and SMPL's off-by-one names (`left_shoulder` is the upper arm, `left_foot` the toes) land
/// on the right joints.
#[test]
fn smpl_and_namespaced_mixamo_names_map_by_preset() {
    let smpl = [
        ("pelvis", None),
        ("left_hip", Some(0)),
        ("left_knee", Some(1)),
        ("left_ankle", Some(2)),
        ("left_foot", Some(3)),
        ("right_hip", Some(0)),
        ("right_knee", Some(5)),
        ("right_ankle", Some(6)),
        ("right_foot", Some(7)),
        ("spine1", Some(0)),
        ("spine2", Some(9)),
        ("spine3", Some(10)),
        ("neck", Some(11)),
        ("head", Some(12)),
        ("left_collar", Some(11)),
        ("left_shoulder", Some(14)),
        ("left_elbow", Some(15)),
        ("left_wrist", Some(16)),
        ("right_collar", Some(11)),
        ("right_shoulder", Some(18)),
        ("right_elbow", Some(19)),
        ("right_wrist", Some(20)),
    ];
    let joints: Vec<Joint> = smpl
        .iter()
        .map(|&(name, parent)| Joint {
            name: name.to_owned(),
            parent,
            offset: [0.0, -1.0, 0.0],
            channels: vec![
                ChannelKind::ZRotation,
                ChannelKind::XRotation,
                ChannelKind::YRotation,
            ],
            end_site: None,
        })
        .collect();
    let sk = Skeleton::new(joints).unwrap();
    let map = JointMap::auto(&sk).unwrap();
    assert_eq!(map.preset(), Some(Preset::Smpl));
    assert_eq!(map.len(), 22);
    assert_eq!(map.get(HumanJoint::LeftUpperArm), Some("left_shoulder"));
    assert_eq!(map.get(HumanJoint::LeftShoulder), Some("left_collar"));
    assert_eq!(map.get(HumanJoint::RightToes), Some("right_foot"));
    assert_eq!(map.get(HumanJoint::RightFoot), Some("right_ankle"));
    assert_eq!(map.get(HumanJoint::Spine), Some("spine1"));

    let clip = walker();
    let named: Vec<Joint> = clip
        .skeleton()
        .joints()
        .iter()
        .cloned()
        .map(|mut j| {
            j.name = format!("Character1:{}", j.name);
            j
        })
        .collect();
    let sk = Skeleton::new(named).unwrap();
    let map = JointMap::from_preset(Preset::Mixamo, &sk).unwrap();
    assert_eq!(
        map.get(HumanJoint::LeftUpperLeg),
        Some("Character1:LeftUpLeg")
    );
    assert_eq!(map.get(HumanJoint::UpperChest), None);
    match JointMap::from_preset(Preset::Bandai, &sk) {
        Err(MocapError::Unmapped { missing, .. }) => assert_eq!(missing.len(), 12, "{missing:?}"),
        other => panic!("expected Unmapped, got {other:?}"),
    }
}

/// `clip` turned Z-up by its root joint: every frame's root rotation and position premultiplied by a quarter turn
/// about X (Y to Z), the skeleton and its rest pose unchanged.
fn turned_z_up_by_the_root(clip: &Clip) -> Clip {
    use motionstyle_mocap::rotation::{EulerOrder, axis_matrix, euler_to_matrix, matrix_to_euler};
    let quarter = axis_matrix(0, 90.0);
    let sk = clip.skeleton();
    let root = sk.channel_range(0);
    let kinds = &sk.joint(0).channels;
    let col = |k: ChannelKind| root.start + kinds.iter().position(|c| *c == k).unwrap();
    let (pos, rot) = (
        [
            ChannelKind::XPosition,
            ChannelKind::YPosition,
            ChannelKind::ZPosition,
        ]
        .map(col),
        [
            ChannelKind::ZRotation,
            ChannelKind::YRotation,
            ChannelKind::XRotation,
        ]
        .map(col),
    );
    let mut motion = clip.motion().to_owned();
    for mut row in motion.rows_mut() {
        let p = pos.map(|c| row[c]);
        let p = motionstyle_mocap::rotation::mat_vec(&quarter, p);
        let r = euler_to_matrix(EulerOrder::Zyx, rot.map(|c| row[c]));
        let e = matrix_to_euler(EulerOrder::Zyx, &mat_mul(&quarter, &r));
        for a in 0..3 {
            row[pos[a]] = p[a];
            row[rot[a]] = e[a];
        }
    }
    clip.with_motion(motion).unwrap()
}

#[test]
fn the_vertical_is_read_from_how_the_body_stands_in_motion() {
    use motionstyle_mocap::retarget::detect_up;
    let clip = walker();
    assert_eq!(detect_up(&[&clip]), Some(Axis::PosY));
    // A Z-up rig in metres, the walk retargeted onto it.
    let rig = tpose_z_up_metres(clip.skeleton());
    let (from, to) = (
        JointMap::auto(clip.skeleton()).unwrap(),
        JointMap::auto(&rig).unwrap(),
    );
    let z_up = retarget(&clip, &from, &rig, &to).unwrap();
    assert_eq!(detect_up(&[&z_up]), Some(Axis::PosZ));
    assert_eq!(detect_up(&[&clip, &z_up, &z_up]), Some(Axis::PosZ));
    // The rest pose stands along Y, the motion along Z: the motion wins.
    let turned = turned_z_up_by_the_root(&clip);
    let rest = HumanRest::new(turned.skeleton(), &from).unwrap();
    assert_eq!(rest.up(), Axis::PosY);
    assert_eq!(detect_up(&[&turned]), Some(Axis::PosZ));
    // Upside down: the axis and its sign.
    let mut flipped = clip.motion().to_owned();
    let sk = clip.skeleton();
    let z_rot = sk.channel_range(0).start
        + sk.joint(0)
            .channels
            .iter()
            .position(|c| *c == ChannelKind::ZRotation)
            .unwrap();
    flipped.column_mut(z_rot).mapv_inplace(|v| v + 180.0);
    assert_eq!(
        detect_up(&[&clip.with_motion(flipped).unwrap()]),
        Some(Axis::NegY)
    );
    // Nothing to read: no clip, no frame, names that map to no humanoid.
    assert_eq!(detect_up(&[]), None);
    let empty = clip
        .with_motion(ndarray::Array2::zeros((0, sk.num_channels())))
        .unwrap();
    assert_eq!(detect_up(&[&empty]), None);
    let renamed: Vec<Joint> = sk
        .joints()
        .iter()
        .enumerate()
        .map(|(k, j)| Joint {
            name: format!("bone{k}"),
            ..j.clone()
        })
        .collect();
    let odd = Clip::new(
        Skeleton::new(renamed).unwrap(),
        clip.frame_time(),
        clip.motion().to_owned(),
    )
    .unwrap();
    assert_eq!(detect_up(&[&odd]), None);
}
