//! Pose preparation: round trips, heading invariance, canonical branches, typed errors, real Bandai walks.

mod bandai;
mod errors;
mod synthetic;

use std::f64::consts::TAU;

use motionstyle_mocap::ChannelKind::{
    XPosition, XRotation, YPosition, YRotation, ZPosition, ZRotation,
};
use motionstyle_mocap::pose::{PoseEncoder, PoseEncoderParams, Representation};
use motionstyle_mocap::rotation::{
    EulerOrder, Mat3, axis_matrix, euler_alternative, euler_to_matrix, mat_mul, mat_vec,
    matrix_to_euler, wrap_deg,
};
use motionstyle_mocap::{Clip, Joint, MocapError, Skeleton};
use ndarray::{Array2, s};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

const HIPS: usize = 6;
const SPINE_ROT: usize = 15;

fn joint(
    name: &str,
    parent: Option<usize>,
    channels: Vec<motionstyle_mocap::ChannelKind>,
) -> Joint {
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
    let six = || {
        vec![
            XPosition, YPosition, ZPosition, ZRotation, XRotation, YRotation,
        ]
    };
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
            &mat_mul(
                &turn,
                &euler_to_matrix(
                    EulerOrder::Zxy,
                    [5.0 * w.sin(), 3.0 * w.cos(), 4.0 * w.sin()],
                ),
            ),
        );
        let spine = principal(
            EulerOrder::Zxy,
            [
                20.0 * w.sin(),
                86.0 + 6.0 * (0.7 * w).sin(),
                -15.0 * w.cos(),
            ],
        );
        let chest = [
            10.0 * w.sin(),
            5.0 * w.cos(),
            wrap_deg(170.0 + 20.0 * w.sin()),
        ];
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
    (0..9)
        .map(|k| (a[k / 3][k % 3] - b[k / 3][k % 3]).abs())
        .fold(0.0, f64::max)
}

/// Asserts that `back` has the rotations of `orig` over `range` for every joint the encoder learns (compared as
/// rotation matrices, or angles modulo 360° for the hinge), and the same Hips translation.
fn assert_round_trip(enc: &PoseEncoder, orig: &Clip, range: std::ops::Range<usize>, back: &Clip) {
    let sk = orig.skeleton();
    let learned = |name: &str| {
        enc.pose_feature_names()
            .iter()
            .any(|f| f.starts_with(&format!("{name}.")))
    };
    let (om, bm) = (orig.motion(), back.motion());
    for (r, t) in range.enumerate() {
        let (a, b) = (om.row(t), bm.row(r));
        for (j, jt) in sk
            .joints()
            .iter()
            .enumerate()
            .filter(|(_, jt)| learned(&jt.name))
        {
            let cols: Vec<usize> = sk
                .channel_range(j)
                .filter(|&c| jt.channels[c - sk.channel_range(j).start].is_rotation())
                .collect();
            match jt.rotation_order() {
                Some(order) => {
                    let e = |row: ndarray::ArrayView1<'_, f64>| {
                        [row[cols[0]], row[cols[1]], row[cols[2]]]
                    };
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
            assert!(
                (a[c] - b[c]).abs() < 1e-9 * (1.0 + a[c].abs()),
                "translation {c} frame {t}"
            );
        }
    }
}
