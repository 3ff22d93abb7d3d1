//! Synthetic walkers on other skeletons (issue 18 item 5): the same procedural walk, retargeted from the standard
//! skeleton onto rigs with other names, proportions, units, up axes, rest poses and channel orders.

use motionstyle_mocap::retarget::{JointMap, Retargeter};
use motionstyle_mocap::rotation::EulerOrder;
use motionstyle_mocap::{ChannelKind, Clip, Joint, MocapError, Result, Skeleton};

/// The skeleton a synthetic walk is generated on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Rig {
    /// The standard walker ([`crate::skeleton`]): 23 joints, Y up, centimetres, arms hanging, `Z Y X` channels.
    /// The walk is generated on it directly.
    #[default]
    Standard,
    /// A Mixamo-like rig: 22 joints named `mixamorig:Hips`, `mixamorig:Spine2`, `mixamorig:LeftUpLeg`...,
    /// **metres**, **Z up** (facing −Y), a **T-pose**, `X Y Z` channels, three spine joints, legs 7 % longer and
    /// a shorter trunk than the standard walker's.
    Mixamo,
    /// An SMPL-like rig: 24 joints named `Pelvis`, `L_Hip`, `L_Knee`, `Spine3`, `L_Collar`, `L_Shoulder` (the upper
    /// arm), `L_Wrist`, `L_Hand`..., **inches**, Y up (facing +Z), an **A-pose** (arms 45° down), `Z X Y` channels,
    /// legs 7 % shorter and a longer trunk.
    Smpl,
}

impl Rig {
    /// Every rig.
    pub const ALL: [Rig; 3] = [Rig::Standard, Rig::Mixamo, Rig::Smpl];

    /// The rig's name: `standard`, `mixamo`, `smpl`.
    pub fn name(self) -> &'static str {
        match self {
            Rig::Standard => "standard",
            Rig::Mixamo => "mixamo",
            Rig::Smpl => "smpl",
        }
    }
}

/// A joint of a rig, before conversion: name, parent name, offset and End Site in centimetres at scale 1, in a Y-up
/// frame facing +Z with the character's left at +X.
struct Bone {
    name: String,
    parent: Option<String>,
    offset: [f64; 3],
    end: Option<[f64; 3]>,
}

fn bones(rig: Rig) -> Vec<Bone> {
    let mut out = Vec::new();
    let mut add = |name: &str, parent: Option<&str>, offset: [f64; 3], end: Option<[f64; 3]>| {
        out.push(Bone {
            name: name.to_owned(),
            parent: parent.map(str::to_owned),
            offset,
            end,
        });
    };
    let d = std::f64::consts::FRAC_1_SQRT_2;
    match rig {
        Rig::Standard => {}
        Rig::Mixamo => {
            add("Hips", None, [0.0; 3], None);
            add("Spine", Some("Hips"), [0.0, 8.0, 0.0], None);
            add("Spine1", Some("Spine"), [0.0, 11.0, 0.0], None);
            add("Spine2", Some("Spine1"), [0.0, 12.0, 0.0], None);
            add("Neck", Some("Spine2"), [0.0, 16.0, 0.0], None);
            add(
                "Head",
                Some("Neck"),
                [0.0, 10.0, 0.0],
                Some([0.0, 18.0, 0.0]),
            );
            for (side, s) in [("Left", 1.0), ("Right", -1.0)] {
                let n = |part: &str| format!("{side}{part}");
                add(&n("Shoulder"), Some("Spine2"), [4.0 * s, 12.0, 0.0], None);
                add(&n("Arm"), Some(&n("Shoulder")), [12.0 * s, 0.0, 0.0], None);
                add(&n("ForeArm"), Some(&n("Arm")), [27.0 * s, 0.0, 0.0], None);
                add(
                    &n("Hand"),
                    Some(&n("ForeArm")),
                    [24.0 * s, 0.0, 0.0],
                    Some([10.0 * s, 0.0, 0.0]),
                );
            }
            for (side, s) in [("Left", 1.0), ("Right", -1.0)] {
                let n = |part: &str| format!("{side}{part}");
                add(&n("UpLeg"), Some("Hips"), [9.0 * s, -7.0, 0.0], None);
                add(&n("Leg"), Some(&n("UpLeg")), [0.0, -46.0, 0.0], None);
                add(&n("Foot"), Some(&n("Leg")), [0.0, -45.0, 0.0], None);
                add(
                    &n("ToeBase"),
                    Some(&n("Foot")),
                    [0.0, -7.5, 14.0],
                    Some([0.0, 0.0, 6.0]),
                );
            }
        }
        Rig::Smpl => {
            add("Pelvis", None, [0.0; 3], None);
            for (side, s) in [("L", 1.0), ("R", -1.0)] {
                let n = |part: &str| format!("{side}_{part}");
                add(&n("Hip"), Some("Pelvis"), [8.0 * s, -8.0, 0.0], None);
                add(&n("Knee"), Some(&n("Hip")), [0.0, -40.0, 0.0], None);
                add(&n("Ankle"), Some(&n("Knee")), [0.0, -39.0, 0.0], None);
                add(
                    &n("Foot"),
                    Some(&n("Ankle")),
                    [0.0, -6.5, 12.0],
                    Some([0.0, 0.0, 5.0]),
                );
            }
            add("Spine1", Some("Pelvis"), [0.0, 10.0, 0.0], None);
            add("Spine2", Some("Spine1"), [0.0, 13.0, 0.0], None);
            add("Spine3", Some("Spine2"), [0.0, 6.0, 0.0], None);
            add("Neck", Some("Spine3"), [0.0, 19.0, 0.0], None);
            add(
                "Head",
                Some("Neck"),
                [0.0, 9.0, 0.0],
                Some([0.0, 17.0, 0.0]),
            );
            for (side, s) in [("L", 1.0), ("R", -1.0)] {
                let n = |part: &str| format!("{side}_{part}");
                // The A-pose: upper arm, forearm and hand 45° below the horizontal.
                let down = |len: f64| [len * d * s, -len * d, 0.0];
                add(&n("Collar"), Some("Spine3"), [7.0 * s, 13.0, 0.0], None);
                add(
                    &n("Shoulder"),
                    Some(&n("Collar")),
                    [10.0 * s, 0.0, 0.0],
                    None,
                );
                add(&n("Elbow"), Some(&n("Shoulder")), down(26.0), None);
                add(&n("Wrist"), Some(&n("Elbow")), down(24.0), None);
                add(&n("Hand"), Some(&n("Wrist")), down(8.0), Some(down(4.0)));
            }
        }
    }
    out
}

/// A change of unit and axes of a rest vector.
type Convert = fn([f64; 3]) -> [f64; 3];

/// The skeleton of `rig` with bone lengths multiplied by `scale` (for [`Rig::Standard`], [`crate::skeleton`]).
///
/// The root has `Xposition Yposition Zposition` then three rotations; every other joint three rotations, in the
/// rig's order.
///
/// # Errors
/// [`MocapError::InvalidParameter`] when `scale` is not a positive finite number.
pub fn rig_skeleton(rig: Rig, scale: f64) -> Result<Skeleton> {
    if rig == Rig::Standard {
        return crate::skeleton(scale);
    }
    if !(scale.is_finite() && scale > 0.0) {
        return Err(MocapError::InvalidParameter {
            name: "scale",
            reason: format!("must be a positive number, got {scale}"),
        });
    }
    let (prefix, order, convert): (&str, EulerOrder, Convert) = match rig {
        // Centimetres → metres; Y up, +Z forward → Z up, −Y forward: (x, y, z) → (x, −z, y).
        Rig::Mixamo => ("mixamorig:", EulerOrder::Xyz, |v| {
            [v[0] / 100.0, -v[2] / 100.0, v[1] / 100.0]
        }),
        // Centimetres → inches.
        Rig::Smpl | Rig::Standard => ("", EulerOrder::Zxy, |v| v.map(|c| c / 2.54)),
    };
    let rotation: Vec<ChannelKind> = order
        .axes()
        .iter()
        .map(|&a| {
            [
                ChannelKind::XRotation,
                ChannelKind::YRotation,
                ChannelKind::ZRotation,
            ][a]
        })
        .collect();
    let list = bones(rig);
    let mut joints: Vec<Joint> = Vec::with_capacity(list.len());
    for b in &list {
        let parent = match &b.parent {
            None => None,
            Some(p) => Some(list.iter().position(|q| &q.name == p).ok_or_else(|| {
                MocapError::InvalidParameter {
                    name: "rig",
                    reason: format!("bone `{}` names an unknown parent `{p}`", b.name),
                }
            })?),
        };
        let mut channels = Vec::with_capacity(6);
        if parent.is_none() {
            channels.extend([
                ChannelKind::XPosition,
                ChannelKind::YPosition,
                ChannelKind::ZPosition,
            ]);
        }
        channels.extend(rotation.iter().copied());
        joints.push(Joint {
            name: format!("{prefix}{}", b.name),
            parent,
            offset: convert(b.offset.map(|v| v * scale)),
            channels,
            end_site: b.end.map(|e| convert(e.map(|v| v * scale))),
        });
    }
    Skeleton::new(joints)
}

/// `clip` (a walk on the standard skeleton of scale `scale`) on `rig`.
pub(crate) fn onto(clip: Clip, rig: Rig, scale: f64) -> Result<Clip> {
    if rig == Rig::Standard {
        return Ok(clip);
    }
    let to = rig_skeleton(rig, scale)?;
    let from_map = JointMap::auto(clip.skeleton())?;
    let to_map = JointMap::auto(&to)?;
    Retargeter::new(clip.skeleton(), &from_map, &to, &to_map)?.run(&clip)
}
