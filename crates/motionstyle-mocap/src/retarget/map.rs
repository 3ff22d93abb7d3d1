//! The joint map: which joint of a skeleton plays which canonical role, found by name or read from JSON.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::{Axis, HumanJoint};
use crate::{MocapError, Result, Skeleton};

/// A naming convention whose joints [`JointMap::from_preset`] knows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Preset {
    /// Bandai-Namco's research motion data: `Hips`, `Spine`, `Chest`, `Shoulder_L`, `UpperArm_L`, `UpperLeg_L`,
    /// `Toes_L`... Its BVH zero pose is not a standing pose, so the preset fixes the world axes (+Y up, +Z forward)
    /// rather than reading them off the rest pose.
    Bandai,
    /// The CMU (Acclaim ASF) bone set as [`crate::asf::to_clip`] names it: `root`, `lowerback`, `upperback`,
    /// `thorax`, `lowerneck`, `head`, `lclavicle`, `lhumerus`, `lradius`, `lwrist`, `lfemur`, `ltibia`, `lfoot`,
    /// `ltoes`.
    Cmu,
    /// Mixamo: `Hips`, `Spine`, `Spine1`, `Spine2`, `LeftShoulder`, `LeftArm`, `LeftForeArm`, `LeftUpLeg`,
    /// `LeftLeg`, `LeftToeBase`..., with or without a namespace such as `mixamorig:`.
    Mixamo,
    /// SMPL: `pelvis`, `spine1`-`spine3`, `left_collar`, `left_shoulder` (the upper arm), `left_elbow`,
    /// `left_wrist`, `left_hip`, `left_knee`, `left_ankle`, `left_foot` (the toes), also as `L_Hip`, `L_Knee`...
    Smpl,
    /// The synthetic walkers of `motionstyle-synth`: Mixamo's names without `Spine2` (`Spine1` is the chest).
    Synth,
}

impl Preset {
    /// Every preset, in the order [`JointMap::auto`] prefers them on a tie.
    pub const ALL: [Preset; 5] = [
        Preset::Synth,
        Preset::Mixamo,
        Preset::Bandai,
        Preset::Cmu,
        Preset::Smpl,
    ];

    /// The world axes the preset imposes (`None`: read from the rest pose).
    fn axes(self) -> Option<(Axis, Axis)> {
        match self {
            Preset::Bandai => Some((Axis::PosY, Axis::PosZ)),
            _ => None,
        }
    }

    /// Normalised candidate names (see [`normalise`]) of canonical joint `j`, most specific first.
    fn candidates(self, j: HumanJoint) -> Vec<String> {
        use HumanJoint::*;
        let side = match j {
            LeftShoulder | LeftUpperArm | LeftLowerArm | LeftHand | LeftUpperLeg | LeftLowerLeg
            | LeftFoot | LeftToes => Some(true),
            RightShoulder | RightUpperArm | RightLowerArm | RightHand | RightUpperLeg
            | RightLowerLeg | RightFoot | RightToes => Some(false),
            _ => None,
        };
        // The limb part of the name, per preset, for the left side.
        let limb = |bandai: &str, cmu: &str, mixamo: &str, smpl: &str| -> Vec<String> {
            let left = side.unwrap_or(true);
            let (word, letter) = if left { ("left", "l") } else { ("right", "r") };
            match self {
                Preset::Bandai => vec![format!("{bandai}{letter}")],
                Preset::Cmu => vec![format!("{letter}{cmu}")],
                Preset::Mixamo | Preset::Synth => vec![format!("{word}{mixamo}")],
                Preset::Smpl => vec![format!("{word}{smpl}"), format!("{letter}{smpl}")],
            }
        };
        let trunk =
            |bandai: &[&str], cmu: &[&str], mixamo: &[&str], synth: &[&str], smpl: &[&str]| {
                let list = match self {
                    Preset::Bandai => bandai,
                    Preset::Cmu => cmu,
                    Preset::Mixamo => mixamo,
                    Preset::Synth => synth,
                    Preset::Smpl => smpl,
                };
                list.iter().map(|s| (*s).to_owned()).collect()
            };
        match j {
            Hips => trunk(
                &["hips"],
                &["root"],
                &["hips"],
                &["hips"],
                &["pelvis", "hips"],
            ),
            Spine => trunk(
                &["spine"],
                &["lowerback"],
                &["spine"],
                &["spine"],
                &["spine1"],
            ),
            Chest => trunk(
                &["chest"],
                &["upperback"],
                &["spine1"],
                &["spine1"],
                &["spine2"],
            ),
            UpperChest => trunk(&[], &["thorax"], &["spine2"], &[], &["spine3"]),
            Neck => trunk(&["neck"], &["lowerneck"], &["neck"], &["neck"], &["neck"]),
            Head => trunk(&["head"], &["head"], &["head"], &["head"], &["head"]),
            LeftShoulder | RightShoulder => limb("shoulder", "clavicle", "shoulder", "collar"),
            LeftUpperArm | RightUpperArm => limb("upperarm", "humerus", "arm", "shoulder"),
            LeftLowerArm | RightLowerArm => limb("lowerarm", "radius", "forearm", "elbow"),
            LeftHand | RightHand => limb("hand", "wrist", "hand", "wrist"),
            LeftUpperLeg | RightUpperLeg => limb("upperleg", "femur", "upleg", "hip"),
            LeftLowerLeg | RightLowerLeg => limb("lowerleg", "tibia", "leg", "knee"),
            LeftFoot | RightFoot => limb("foot", "foot", "foot", "ankle"),
            LeftToes | RightToes => limb("toes", "toes", "toebase", "foot"),
        }
    }
}

/// A joint name as the presets compare it: without a namespace (`mixamorig:`, `Character1:`), in lower case,
/// without `_`, `-`, `.` and spaces.
fn normalise(name: &str) -> String {
    let base = name.rsplit(':').next().unwrap_or(name);
    base.chars()
        .filter(|c| !matches!(c, '_' | '-' | '.' | ' '))
        .flat_map(char::to_lowercase)
        .collect()
}

/// Which joint of one skeleton plays each canonical role, and the skeleton's world axes.
///
/// Stored as JSON ([`JointMap::to_json`], [`JointMap::from_json`]):
/// `{"up": "+y", "forward": "+z", "joints": {"hips": "Hips", "left_upper_leg": "LeftUpLeg", ...}}`; `up` and
/// `forward` may be left out, and are then read from the rest pose (the direction from the hips up the spine and
/// the body's forward). `forward` is the world direction a character facing the canonical +Z faces.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointMap {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    up: Option<Axis>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    forward: Option<Axis>,
    joints: BTreeMap<HumanJoint, String>,
    #[serde(skip)]
    preset: Option<Preset>,
}

impl JointMap {
    /// An empty map with axes read from the rest pose; fill it with [`JointMap::insert`].
    pub fn new() -> Self {
        Self::default()
    }

    /// Maps canonical joint `joint` to the skeleton joint named `name` (replacing any earlier name).
    pub fn insert(&mut self, joint: HumanJoint, name: &str) -> &mut Self {
        self.joints.insert(joint, name.to_owned());
        self
    }

    /// Removes canonical joint `joint` from the map, returning its name.
    pub fn remove(&mut self, joint: HumanJoint) -> Option<String> {
        self.joints.remove(&joint)
    }

    /// The skeleton joint name of canonical joint `joint`.
    pub fn get(&self, joint: HumanJoint) -> Option<&str> {
        self.joints.get(&joint).map(String::as_str)
    }

    /// Every mapped canonical joint with its skeleton joint name, in canonical order.
    pub fn iter(&self) -> impl Iterator<Item = (HumanJoint, &str)> + '_ {
        self.joints.iter().map(|(j, n)| (*j, n.as_str()))
    }

    /// Number of mapped canonical joints.
    pub fn len(&self) -> usize {
        self.joints.len()
    }

    /// True when nothing is mapped.
    pub fn is_empty(&self) -> bool {
        self.joints.is_empty()
    }

    /// The world's up axis, if set (otherwise read from the rest pose).
    pub fn up(&self) -> Option<Axis> {
        self.up
    }

    /// The world's forward axis, if set (otherwise read from the rest pose).
    pub fn forward(&self) -> Option<Axis> {
        self.forward
    }

    /// Sets the world axes: `up` is the skeleton's vertical, `forward` the direction that corresponds to the
    /// canonical +Z (e.g. `+z` for Y-up BVH, `-y` for Blender's Z-up). Checked by [`JointMap::validate`].
    pub fn with_axes(mut self, up: Axis, forward: Axis) -> Self {
        self.up = Some(up);
        self.forward = Some(forward);
        self
    }

    /// The preset this map was found with, if any (not stored in JSON).
    pub fn preset(&self) -> Option<Preset> {
        self.preset
    }

    /// The map of `preset` on `skeleton`: for each canonical joint, the first joint whose normalised name (without
    /// namespace, case, `_`, `-`, `.`, spaces) is one of the preset's.
    ///
    /// # Errors
    /// [`MocapError::Unmapped`] listing every required canonical joint ([`HumanJoint::is_required`]) the skeleton
    /// has no joint for.
    pub fn from_preset(preset: Preset, skeleton: &Skeleton) -> Result<Self> {
        let map = Self::match_preset(preset, skeleton);
        map.check_required(skeleton)?;
        Ok(map)
    }

    fn match_preset(preset: Preset, skeleton: &Skeleton) -> Self {
        let names: Vec<String> = skeleton
            .joints()
            .iter()
            .map(|j| normalise(&j.name))
            .collect();
        let mut map = Self {
            preset: Some(preset),
            ..Self::default()
        };
        if let Some((up, forward)) = preset.axes() {
            map.up = Some(up);
            map.forward = Some(forward);
        }
        for joint in HumanJoint::ALL {
            let found = preset
                .candidates(joint)
                .iter()
                .find_map(|c| names.iter().position(|n| n == c));
            if let Some(i) = found {
                map.joints.insert(joint, skeleton.joint(i).name.clone());
            }
        }
        map
    }

    /// The map by name: every preset is tried and the one that maps the most canonical joints wins (on a tie the
    /// first of [`Preset::ALL`]).
    ///
    /// # Errors
    /// [`MocapError::Unmapped`] listing the required canonical joints the best preset could not find.
    pub fn auto(skeleton: &Skeleton) -> Result<Self> {
        let mut best: Option<JointMap> = None;
        for p in Preset::ALL {
            let m = Self::match_preset(p, skeleton);
            let required = |m: &JointMap| {
                HumanJoint::ALL
                    .iter()
                    .filter(|j| j.is_required() && m.joints.contains_key(j))
                    .count()
            };
            let better = match &best {
                None => true,
                Some(b) => (required(&m), m.len()) > (required(b), b.len()),
            };
            if better {
                best = Some(m);
            }
        }
        let map = best.unwrap_or_default();
        map.check_required(skeleton)?;
        Ok(map)
    }

    fn check_required(&self, skeleton: &Skeleton) -> Result<()> {
        let missing: Vec<String> = HumanJoint::ALL
            .iter()
            .filter(|j| j.is_required() && !self.joints.contains_key(j))
            .map(|j| j.name().to_owned())
            .collect();
        if missing.is_empty() {
            Ok(())
        } else {
            Err(MocapError::Unmapped {
                skeleton: describe(skeleton),
                missing,
            })
        }
    }

    /// Checks the map against `skeleton`: every required canonical joint is mapped, every name is a joint of the
    /// skeleton, no joint plays two roles, and the axes (when set) are both given and perpendicular.
    ///
    /// # Errors
    /// [`MocapError::Unmapped`] for missing required joints, [`MocapError::UnknownJoint`] for a name the skeleton
    /// lacks, [`MocapError::InvalidParameter`] (`joint_map`) for a joint mapped twice or bad axes.
    pub fn validate(&self, skeleton: &Skeleton) -> Result<()> {
        self.check_required(skeleton)?;
        let mut seen: BTreeMap<&str, HumanJoint> = BTreeMap::new();
        for (j, name) in self.iter() {
            skeleton.require(name)?;
            if let Some(first) = seen.insert(name, j) {
                return Err(MocapError::InvalidParameter {
                    name: "joint_map",
                    reason: format!("joint `{name}` is mapped to both `{first}` and `{j}`"),
                });
            }
        }
        match (self.up, self.forward) {
            (None, None) => Ok(()),
            (Some(u), Some(f)) if crate::retarget::rest::dot(u.vector(), f.vector()) == 0.0 => {
                Ok(())
            }
            (u, f) => Err(MocapError::InvalidParameter {
                name: "joint_map",
                reason: format!(
                    "up {u:?} and forward {f:?} must both be given and be perpendicular axes"
                ),
            }),
        }
    }

    /// The map as pretty-printed JSON (canonical joints in canonical order).
    pub fn to_json(&self) -> String {
        // A map of strings and plain enums always serialises.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// Reads a map from JSON text; `file` names it in errors.
    ///
    /// # Errors
    /// [`MocapError::Parse`] with the line of the problem: not JSON, an unknown key or canonical joint name, an
    /// axis other than `+x`...`-z`.
    pub fn from_json(text: &str, file: &str) -> Result<Self> {
        serde_json::from_str(text).map_err(|e| MocapError::Parse {
            file: file.to_owned(),
            line: e.line(),
            expected: "a joint map: {\"up\": \"+y\", \"forward\": \"+z\", \"joints\": {\"hips\": \"Hips\", ...}}"
                .to_owned(),
            found: e.to_string(),
        })
    }

    /// Reads a map from a JSON file.
    ///
    /// # Errors
    /// [`MocapError::Io`] when the file cannot be read, otherwise as [`JointMap::from_json`].
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|source| MocapError::Io {
            path: path.to_owned(),
            source,
        })?;
        Self::from_json(&text, &path.display().to_string())
    }

    /// Writes the map as JSON.
    ///
    /// # Errors
    /// [`MocapError::Io`] when the file cannot be written.
    pub fn save(&self, path: &Path) -> Result<()> {
        std::fs::write(path, self.to_json() + "\n").map_err(|source| MocapError::Io {
            path: path.to_owned(),
            source,
        })
    }
}

/// How errors name a skeleton: by its root joint.
pub(crate) fn describe(skeleton: &Skeleton) -> String {
    format!(
        "skeleton with root `{}` ({} joints)",
        skeleton.joint(0).name,
        skeleton.len()
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_lose_namespace_case_and_separators() {
        assert_eq!(normalise("mixamorig:LeftUpLeg"), "leftupleg");
        assert_eq!(normalise("UpperArm_L"), "upperarml");
        assert_eq!(normalise("L_Hip"), "lhip");
        assert_eq!(normalise("left hand.001"), "lefthand001");
    }
}
