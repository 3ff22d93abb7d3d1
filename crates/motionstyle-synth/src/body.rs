//! The synthetic skeleton: 23 joints with CMU/Mixamo-style names, Y up, centimetres, facing +Z, arms hanging.

use motionstyle_mocap::{ChannelKind, Joint, MocapError, Result, Skeleton};

/// Index of each joint in [`skeleton`]'s joint list (and so of its channels' block).
pub(crate) mod idx {
    pub const HIPS: usize = 0;
    pub const SPINE: usize = 1;
    pub const SPINE1: usize = 2;
    pub const NECK: usize = 3;
    pub const HEAD: usize = 4;
    /// First joint of an arm chain: shoulder, arm, forearm, hand, index finger; right = left + 5.
    pub const LEFT_SHOULDER: usize = 5;
    pub const RIGHT_SHOULDER: usize = 10;
    /// First joint of a leg chain: up-leg, leg, foot, toe; right = left + 4.
    pub const LEFT_UP_LEG: usize = 15;
    pub const RIGHT_UP_LEG: usize = 19;
    pub const COUNT: usize = 23;
}

/// Rest lengths of the default body (scale 1), centimetres.
pub(crate) const THIGH: f64 = 43.0;
pub(crate) const SHIN: f64 = 42.0;
/// Height of the ankle joint above the sole.
pub(crate) const ANKLE_HEIGHT: f64 = 7.0;
/// Ankle to the toe base, along the walking direction.
pub(crate) const FOOT_FORWARD: f64 = 13.0;
/// Ankle to the back of the heel.
pub(crate) const HEEL_BACK: f64 = 5.0;
/// Root to each hip joint: sideways, downwards.
pub(crate) const HIP_SIDE: f64 = 9.0;
pub(crate) const HIP_DOWN: f64 = 6.0;

/// The synthetic walkers' skeleton with bone lengths multiplied by `scale`.
///
/// `Hips` has six channels (`Xposition Yposition Zposition Zrotation Yrotation Xrotation`); every other joint has
/// `Zrotation Yrotation Xrotation` (Euler order ZYX, applied as `Rz·Ry·Rx`). Joints: `Hips`, `Spine`, `Spine1`,
/// `Neck`, `Head`, then for each side `{Left,Right}Shoulder`, `Arm`, `ForeArm`, `Hand`, `HandIndex1`, then
/// `{Left,Right}UpLeg`, `Leg`, `Foot`, `ToeBase`; End Sites at the head, the index fingers and the toes. The rest
/// pose stands upright facing +Z with the arms hanging; the character's left is +X.
///
/// # Errors
/// [`MocapError::InvalidParameter`] when `scale` is not a positive finite number.
pub fn skeleton(scale: f64) -> Result<Skeleton> {
    if !(scale.is_finite() && scale > 0.0) {
        return Err(MocapError::InvalidParameter {
            name: "scale",
            reason: format!("must be a positive number, got {scale}"),
        });
    }
    let rot = vec![
        ChannelKind::ZRotation,
        ChannelKind::YRotation,
        ChannelKind::XRotation,
    ];
    let mut joints = Vec::with_capacity(idx::COUNT);
    let mut push = |name: &str, parent: Option<usize>, offset: [f64; 3], end: Option<[f64; 3]>| {
        joints.push(Joint {
            name: name.to_owned(),
            parent,
            offset: offset.map(|v| v * scale),
            channels: rot.clone(),
            end_site: end.map(|e| e.map(|v| v * scale)),
        });
    };
    push("Hips", None, [0.0; 3], None);
    push("Spine", Some(idx::HIPS), [0.0, 9.0, 0.0], None);
    push("Spine1", Some(idx::SPINE), [0.0, 15.0, 0.0], None);
    push("Neck", Some(idx::SPINE1), [0.0, 22.0, 0.0], None);
    push(
        "Head",
        Some(idx::NECK),
        [0.0, 9.0, 0.0],
        Some([0.0, 16.0, 0.0]),
    );
    for (side, s) in [("Left", 1.0), ("Right", -1.0)] {
        let first = joints_len(side, idx::LEFT_SHOULDER, idx::RIGHT_SHOULDER);
        push(
            &format!("{side}Shoulder"),
            Some(idx::SPINE1),
            [3.0 * s, 18.0, 0.0],
            None,
        );
        push(
            &format!("{side}Arm"),
            Some(first),
            [13.0 * s, 0.0, 0.0],
            None,
        );
        push(
            &format!("{side}ForeArm"),
            Some(first + 1),
            [0.0, -28.0, 0.0],
            None,
        );
        push(
            &format!("{side}Hand"),
            Some(first + 2),
            [0.0, -25.0, 0.0],
            None,
        );
        push(
            &format!("{side}HandIndex1"),
            Some(first + 3),
            [0.0, -9.0, 0.0],
            Some([0.0, -4.0, 0.0]),
        );
    }
    for (side, s) in [("Left", 1.0), ("Right", -1.0)] {
        let first = joints_len(side, idx::LEFT_UP_LEG, idx::RIGHT_UP_LEG);
        push(
            &format!("{side}UpLeg"),
            Some(idx::HIPS),
            [HIP_SIDE * s, -HIP_DOWN, 0.0],
            None,
        );
        push(&format!("{side}Leg"), Some(first), [0.0, -THIGH, 0.0], None);
        push(
            &format!("{side}Foot"),
            Some(first + 1),
            [0.0, -SHIN, 0.0],
            None,
        );
        push(
            &format!("{side}ToeBase"),
            Some(first + 2),
            [0.0, -ANKLE_HEIGHT, FOOT_FORWARD],
            Some([0.0, 0.0, 5.0]),
        );
    }
    joints[idx::HIPS].channels = [
        ChannelKind::XPosition,
        ChannelKind::YPosition,
        ChannelKind::ZPosition,
    ]
    .into_iter()
    .chain(rot)
    .collect();
    Skeleton::new(joints)
}

fn joints_len(side: &str, left: usize, right: usize) -> usize {
    if side == "Left" { left } else { right }
}
