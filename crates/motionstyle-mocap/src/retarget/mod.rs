//! Retargeting: moving a motion from one humanoid skeleton to another (issue 18).
//!
//! Three steps, one submodule each:
//! - **a canonical humanoid** ([`HumanJoint`]) and a [`JointMap`] from a skeleton's joints to it, found by name
//!   with presets ([`Preset`]: Bandai-Namco, CMU ASF, Mixamo with or without `mixamorig:` prefixes, SMPL, the
//!   synthetic walkers) or read from a small JSON file;
//! - **normalisation** ([`HumanRest`]): the skeleton's world axes (up and forward), its length unit (from the leg
//!   length) and its rest pose (T-pose, A-pose or any BVH zero pose) are brought into one common frame, the
//!   canonical T-pose: Y up, facing +Z, the character's left +X, arms along ±X, legs down;
//! - **the transfer** ([`Retargeter`], [`retarget`]): each mapped joint's world rotation is taken relative to its
//!   skeleton's rest orientation in the common frame, and that delta is applied to the target's rest orientation
//!   (the standard "copy world-space rotation deltas relative to the rest pose" retarget). The hips' travel is
//!   scaled by the ratio of leg lengths, for the hip joints rather than the hips joint along the up axis
//!   ([`HumanRest::hip_drop`]), so that a rig whose hips joint sits higher above its thighs still reaches the
//!   floor. Unmapped target joints keep their rest; a canonical joint the target maps
//!   but the source lacks (a third spine joint, say) follows its nearest mapped canonical ancestor.
//!
//! Apart from these, [`detect_up`] reads the world's vertical of a set of takes from their motion (the mean
//! direction from the ankles to the head), for the tools that need it and are not told (style models training on
//! a Z-up rig).
//!
//! # How a rest pose is normalised
//! In the rest pose (all channels zero, translations at their offsets) each mapped joint has a *primary*
//! direction, towards the next mapped joint of its chain (the hips towards the spine, a thigh towards the knee, a
//! foot towards the toes; a joint at the end of a chain towards its End Site or first child), and a *secondary*
//! direction that fixes the twist about it: the body's left (from the right to the left thigh for the hips, from
//! the right to the left upper arm for the spine, neck and head) or, for the limbs, the forward and up of the
//! torso joint they hang from. The rest alignment `G_j` is the rotation that takes these two directions onto the
//! canonical ones (a thigh's primary onto −Y and its forward onto +Z, an arm's onto ±X...). A joint with no
//! usable direction (Bandai's End Sites are all zero) takes its canonical parent's alignment.
//!
//! With `A` the rotation from a skeleton's world axes to the common frame, a source joint of world rotation `W_s`
//! has the delta `D = A_s · W_s · G_sᵀ` from the canonical T-pose, and the target joint's world rotation is
//! `W_t = A_tᵀ · D · G_t`. So every mapped bone points the same way in the common frame on both skeletons, and a
//! round trip A → B → A gives back A's mapped world rotations exactly (up to rounding) when B maps the same
//! canonical joints.
//!
//! # Example
//! The synthetic walker (Y up, centimetres) onto a copy of its skeleton in metres: the motion is the same, the
//! root travel a hundredth.
//! ```
//! use motionstyle_mocap::retarget::{JointMap, Preset, retarget};
//! use motionstyle_mocap::{ChannelKind, Joint, Skeleton};
//!
//! use motionstyle_synth::{Actor, Style, WalkParams};
//!
//! let clip = WalkParams::new(Actor::random("a", 1), Style::require("neutral")?).cycles(1).generate()?;
//! let from = JointMap::auto(clip.skeleton())?;
//! assert_eq!(from.preset(), Some(Preset::Synth));
//! let metres: Vec<Joint> = clip.skeleton().joints().iter().cloned().map(|mut j| {
//!     j.offset = j.offset.map(|v| v / 100.0);
//!     j.end_site = j.end_site.map(|e| e.map(|v| v / 100.0));
//!     j
//! }).collect();
//! let to_skeleton = Skeleton::new(metres)?;
//! let to = JointMap::auto(&to_skeleton)?;
//! let out = retarget(&clip, &from, &to_skeleton, &to)?;
//! assert_eq!(out.frames(), clip.frames());
//! let x = |c: &motionstyle_mocap::Clip| c.channel("Hips", ChannelKind::XPosition).map(|v| v[1]);
//! assert!((x(&out).unwrap_or(f64::NAN) - x(&clip).unwrap_or(f64::NAN) / 100.0).abs() < 1e-9);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod lanes;
mod map;
mod rest;
mod solve;
mod trig;
mod up;

pub(crate) use lanes::{LANES, Lanes, Real};
pub use map::{JointMap, Preset};
pub use rest::HumanRest;
pub(crate) use solve::{Mat, about, identity, mat_mul, mat_vec, then_about, translation};
pub use solve::{Retargeter, retarget};
pub use up::{MIN_UP_SHARE, detect_up};

use serde::{Deserialize, Serialize};

/// A joint of the canonical humanoid. The snake_case name ([`HumanJoint::name`]) is the key of joint-map files.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HumanJoint {
    /// The pelvis: the root of the canonical hierarchy.
    Hips,
    /// The lowest spine joint.
    Spine,
    /// The middle spine joint (optional).
    Chest,
    /// The spine joint the neck and clavicles hang from (optional).
    UpperChest,
    /// The neck (optional).
    Neck,
    /// The head.
    Head,
    /// The left clavicle (optional).
    LeftShoulder,
    /// The left upper arm, at the shoulder.
    LeftUpperArm,
    /// The left forearm, at the elbow.
    LeftLowerArm,
    /// The left hand, at the wrist.
    LeftHand,
    /// The right clavicle (optional).
    RightShoulder,
    /// The right upper arm, at the shoulder.
    RightUpperArm,
    /// The right forearm, at the elbow.
    RightLowerArm,
    /// The right hand, at the wrist.
    RightHand,
    /// The left thigh, at the hip.
    LeftUpperLeg,
    /// The left shin, at the knee.
    LeftLowerLeg,
    /// The left foot, at the ankle.
    LeftFoot,
    /// The left toes, at the ball of the foot (optional).
    LeftToes,
    /// The right thigh, at the hip.
    RightUpperLeg,
    /// The right shin, at the knee.
    RightLowerLeg,
    /// The right foot, at the ankle.
    RightFoot,
    /// The right toes, at the ball of the foot (optional).
    RightToes,
}

/// Number of canonical joints.
pub(crate) const COUNT: usize = 22;

impl HumanJoint {
    /// Every canonical joint, each after its canonical parent.
    pub const ALL: [HumanJoint; COUNT] = {
        use HumanJoint::*;
        [
            Hips,
            Spine,
            Chest,
            UpperChest,
            Neck,
            Head,
            LeftShoulder,
            LeftUpperArm,
            LeftLowerArm,
            LeftHand,
            RightShoulder,
            RightUpperArm,
            RightLowerArm,
            RightHand,
            LeftUpperLeg,
            LeftLowerLeg,
            LeftFoot,
            LeftToes,
            RightUpperLeg,
            RightLowerLeg,
            RightFoot,
            RightToes,
        ]
    };

    /// Position in [`HumanJoint::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// The snake_case name used in joint-map files: `hips`, `left_upper_leg`, ...
    pub fn name(self) -> &'static str {
        use HumanJoint::*;
        match self {
            Hips => "hips",
            Spine => "spine",
            Chest => "chest",
            UpperChest => "upper_chest",
            Neck => "neck",
            Head => "head",
            LeftShoulder => "left_shoulder",
            LeftUpperArm => "left_upper_arm",
            LeftLowerArm => "left_lower_arm",
            LeftHand => "left_hand",
            RightShoulder => "right_shoulder",
            RightUpperArm => "right_upper_arm",
            RightLowerArm => "right_lower_arm",
            RightHand => "right_hand",
            LeftUpperLeg => "left_upper_leg",
            LeftLowerLeg => "left_lower_leg",
            LeftFoot => "left_foot",
            LeftToes => "left_toes",
            RightUpperLeg => "right_upper_leg",
            RightLowerLeg => "right_lower_leg",
            RightFoot => "right_foot",
            RightToes => "right_toes",
        }
    }

    /// The canonical parent (`None` for the hips). Shoulders hang from the upper chest.
    pub fn parent(self) -> Option<HumanJoint> {
        use HumanJoint::*;
        Some(match self {
            Hips => return None,
            Spine | LeftUpperLeg | RightUpperLeg => Hips,
            Chest => Spine,
            UpperChest => Chest,
            Neck | LeftShoulder | RightShoulder => UpperChest,
            Head => Neck,
            LeftUpperArm => LeftShoulder,
            LeftLowerArm => LeftUpperArm,
            LeftHand => LeftLowerArm,
            RightUpperArm => RightShoulder,
            RightLowerArm => RightUpperArm,
            RightHand => RightLowerArm,
            LeftLowerLeg => LeftUpperLeg,
            LeftFoot => LeftLowerLeg,
            LeftToes => LeftFoot,
            RightLowerLeg => RightUpperLeg,
            RightFoot => RightLowerLeg,
            RightToes => RightFoot,
        })
    }

    /// True for the joints every map must have: hips, spine, head, and each side's upper and lower arm, hand,
    /// upper and lower leg and foot. Chest, upper chest, neck, shoulders and toes are optional.
    pub fn is_required(self) -> bool {
        use HumanJoint::*;
        !matches!(
            self,
            Chest | UpperChest | Neck | LeftShoulder | RightShoulder | LeftToes | RightToes
        )
    }
}

impl std::fmt::Display for HumanJoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A signed coordinate axis of a skeleton's world, written `+x`, `-z`, ... in joint-map files.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Axis {
    /// `+x`.
    #[serde(rename = "+x")]
    PosX,
    /// `-x`.
    #[serde(rename = "-x")]
    NegX,
    /// `+y`.
    #[serde(rename = "+y")]
    PosY,
    /// `-y`.
    #[serde(rename = "-y")]
    NegY,
    /// `+z`.
    #[serde(rename = "+z")]
    PosZ,
    /// `-z`.
    #[serde(rename = "-z")]
    NegZ,
}

impl Axis {
    /// The unsigned coordinate index: 0 for ±x, 1 for ±y, 2 for ±z.
    pub fn index(self) -> usize {
        match self {
            Axis::PosX | Axis::NegX => 0,
            Axis::PosY | Axis::NegY => 1,
            Axis::PosZ | Axis::NegZ => 2,
        }
    }

    /// The unit vector.
    pub fn vector(self) -> [f64; 3] {
        match self {
            Axis::PosX => [1.0, 0.0, 0.0],
            Axis::NegX => [-1.0, 0.0, 0.0],
            Axis::PosY => [0.0, 1.0, 0.0],
            Axis::NegY => [0.0, -1.0, 0.0],
            Axis::PosZ => [0.0, 0.0, 1.0],
            Axis::NegZ => [0.0, 0.0, -1.0],
        }
    }

    /// The signed axis nearest direction `v` (largest component in magnitude; x before y before z on ties).
    pub fn nearest(v: [f64; 3]) -> Axis {
        let mut best = 0;
        for a in 1..3 {
            if v[a].abs() > v[best].abs() {
                best = a;
            }
        }
        match (best, v[best] < 0.0) {
            (0, false) => Axis::PosX,
            (0, true) => Axis::NegX,
            (1, false) => Axis::PosY,
            (1, true) => Axis::NegY,
            (_, false) => Axis::PosZ,
            (_, true) => Axis::NegZ,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_canonical_joint_comes_after_its_parent_and_has_its_index() {
        for (i, j) in HumanJoint::ALL.iter().enumerate() {
            assert_eq!(j.index(), i);
            if let Some(p) = j.parent() {
                assert!(p.index() < i, "{j} before its parent {p}");
            }
        }
        let required = HumanJoint::ALL.iter().filter(|j| j.is_required()).count();
        assert_eq!(required, 15);
    }

    #[test]
    fn the_nearest_axis_takes_the_largest_component_with_its_sign() {
        assert_eq!(Axis::nearest([0.1, -0.9, 0.3]), Axis::NegY);
        assert_eq!(Axis::nearest([0.0, 0.2, 0.7]), Axis::PosZ);
        assert_eq!(Axis::nearest([-0.5, 0.5, 0.0]), Axis::NegX);
        for a in [
            Axis::PosX,
            Axis::NegX,
            Axis::PosY,
            Axis::NegY,
            Axis::PosZ,
            Axis::NegZ,
        ] {
            assert_eq!(Axis::nearest(a.vector()), a);
        }
    }
}
