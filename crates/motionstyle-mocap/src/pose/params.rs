//! The parameters of pose preparation and the joint-name patterns.

use serde::{Deserialize, Serialize};

use crate::{MocapError, Result, Skeleton};

/// Joints left out of learning by default: fingers, thumbs, the hands' index (and other finger) joints and toes.
///
/// The patterns cover the usual naming schemes: Bandai Namco (`Toes_L`), CMU and Mixamo (`LeftToeBase`,
/// `LeftHandIndex1`, `LThumb`, `RightHandPinky2`, `mixamorig:LeftToe_End`) and HDM05/ASF (`lfingers`, `ltoes`).
pub const DEFAULT_DROP: &[&str] = &[
    "*finger*",
    "*thumb*",
    "*index*",
    "*toe*",
    "*handmiddle*",
    "*handring*",
    "*pinky*",
];

/// How the rotations of the learned joints become features.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Representation {
    /// The paper's channels: each joint's Euler angles in degrees, in the joint's own order, made continuous in time
    /// and put on one canonical branch.
    #[default]
    Euler,
    /// Per joint with three rotation channels, the rotation vector (axis × angle, in degrees) of the joint's rotation
    /// relative to its mean rotation over the training set: `R = R_mean · exp(v)`. Smooth where Euler angles are
    /// not (near gimbal lock); converted back to each joint's own Euler order on output.
    RotationVector,
}

/// A coordinate axis (used for the vertical).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Axis {
    /// The x axis.
    X,
    /// The y axis (BVH's usual vertical).
    #[default]
    Y,
    /// The z axis.
    Z,
}

impl Axis {
    /// 0 for x, 1 for y, 2 for z.
    pub fn index(self) -> usize {
        match self {
            Self::X => 0,
            Self::Y => 1,
            Self::Z => 2,
        }
    }
}

/// Parameters of pose preparation (METHOD §0): check them with [`PoseEncoderParams::check`], and
/// [`ValidPoseEncoderParams::fit`] turns them into a [`PoseEncoder`](super::PoseEncoder) over a training set (or
/// [`PoseEncoderParams::fit`], both at once).
///
/// Construction cannot fail; the patterns are checked against the skeleton when fitting.
#[derive(Clone, Debug, PartialEq)]
pub struct PoseEncoderParams {
    pub(super) drop: Vec<String>,
    pub(super) drop_is_default: bool,
    pub(super) keep: Vec<String>,
    pub(super) representation: Representation,
    pub(super) normalise_heading: bool,
    pub(super) up: Axis,
    /// Whether `up` was set with [`PoseEncoderParams::up`] rather than left at its default.
    pub(super) up_given: bool,
    pub(super) constant_tolerance: f64,
}

/// [`PoseEncoderParams`] that [`PoseEncoderParams::check`] accepted: fits a [`PoseEncoder`](super::PoseEncoder)
/// with [`ValidPoseEncoderParams::fit`]. It reads as the parameters it wraps (`Deref`).
#[derive(Clone, Debug, PartialEq)]
pub struct ValidPoseEncoderParams(pub(super) PoseEncoderParams);

impl std::ops::Deref for ValidPoseEncoderParams {
    type Target = PoseEncoderParams;

    fn deref(&self) -> &PoseEncoderParams {
        &self.0
    }
}

impl Default for PoseEncoderParams {
    fn default() -> Self {
        Self::new()
    }
}

impl PoseEncoderParams {
    /// The defaults: drop [`DEFAULT_DROP`], keep nothing extra, [`Representation::Euler`], heading normalisation
    /// on, y up, constant tolerance `1e-6`.
    pub fn new() -> Self {
        Self {
            drop: DEFAULT_DROP.iter().map(|s| (*s).to_owned()).collect(),
            drop_is_default: true,
            keep: Vec::new(),
            representation: Representation::Euler,
            normalise_heading: true,
            up: Axis::Y,
            up_given: false,
            constant_tolerance: 1e-6,
        }
    }

    /// Joints to leave out of learning, as case-insensitive name patterns where `*` matches any run of characters
    /// (`*toe*`, `LeftHand*`, `Head`). Replaces the default [`DEFAULT_DROP`]; pass an empty list to learn every
    /// joint. Every pattern given here must match at least one joint of the training skeleton.
    pub fn drop<I, S>(mut self, patterns: I) -> Self
    where
        I: IntoIterator<Item = S>,
        S: Into<String>,
    {
        self.drop = patterns.into_iter().map(Into::into).collect();
        self.drop_is_default = false;
        self
    }

    /// Joints to learn even when a drop pattern matches them (same pattern syntax). Default: none. Every pattern
    /// must match at least one joint.
    pub fn keep<I, S>(mut self, patterns: I) -> Self
    where
        I: IntoIterator<Item = S>,
        S: Into<String>,
    {
        self.keep = patterns.into_iter().map(Into::into).collect();
        self
    }

    /// The rotation features. Default: [`Representation::Euler`].
    pub fn representation(mut self, representation: Representation) -> Self {
        self.representation = representation;
        self
    }

    /// Whether the root displacement and orientation are expressed in the walker's heading frame. Default: `true`.
    pub fn normalise_heading(mut self, on: bool) -> Self {
        self.normalise_heading = on;
        self
    }

    /// The vertical axis, about which headings turn. Default: [`Axis::Y`]; a style model left at the default
    /// detects it from its training takes instead (see `motionstyle_pipeline::StyleModelParams::with_detected_up`).
    pub fn up(mut self, axis: Axis) -> Self {
        self.up = axis;
        self.up_given = true;
        self
    }

    /// The vertical when it was set with [`PoseEncoderParams::up`], `None` when it is the default ([`Axis::Y`]).
    pub fn given_up(&self) -> Option<Axis> {
        self.up_given.then_some(self.up)
    }

    /// A channel whose values over every frame of every training clip stay within this range (max − min, in the
    /// channel's unit) is constant: it is not learned and its value is written back. Default: `1e-6`.
    pub fn constant_tolerance(mut self, tolerance: f64) -> Self {
        self.constant_tolerance = tolerance;
        self
    }

    /// Checks the values that do not depend on a skeleton, once: the tolerance, and that no pattern is empty
    /// (whether a pattern matches a joint is checked when fitting, against the training skeleton).
    ///
    /// # Errors
    /// [`MocapError::InvalidParameter`] (`constant_tolerance`) for a negative or non-finite tolerance; (`drop`,
    /// `keep`) for an empty pattern.
    pub fn check(self) -> Result<ValidPoseEncoderParams> {
        if !(self.constant_tolerance.is_finite() && self.constant_tolerance >= 0.0) {
            return Err(MocapError::InvalidParameter {
                name: "constant_tolerance",
                reason: format!("must be finite and ≥ 0, got {}", self.constant_tolerance),
            });
        }
        for (name, patterns) in [("drop", &self.drop), ("keep", &self.keep)] {
            if patterns.iter().any(String::is_empty) {
                return Err(MocapError::InvalidParameter {
                    name,
                    reason: "empty joint-name pattern".into(),
                });
            }
        }
        Ok(ValidPoseEncoderParams(self))
    }

    /// Which joints of `skeleton` are dropped (`true`) by these patterns.
    ///
    /// # Errors
    /// [`MocapError::UnknownJoint`] naming the first user-given drop or keep pattern that matches no joint (the
    /// default patterns may match nothing), [`MocapError::InvalidParameter`] for an empty pattern or a negative or
    /// non-finite tolerance.
    pub fn dropped_joints(&self, skeleton: &Skeleton) -> Result<Vec<bool>> {
        if !(self.constant_tolerance.is_finite() && self.constant_tolerance >= 0.0) {
            return Err(MocapError::InvalidParameter {
                name: "constant_tolerance",
                reason: format!("must be finite and ≥ 0, got {}", self.constant_tolerance),
            });
        }
        let names: Vec<&str> = skeleton.joints().iter().map(|j| j.name.as_str()).collect();
        let check = |patterns: &[String], must_match: bool, param: &'static str| -> Result<()> {
            for p in patterns {
                if p.is_empty() {
                    return Err(MocapError::InvalidParameter {
                        name: param,
                        reason: "empty joint-name pattern".into(),
                    });
                }
                if must_match && !names.iter().any(|n| matches(p, n)) {
                    return Err(MocapError::UnknownJoint(p.clone()));
                }
            }
            Ok(())
        };
        check(&self.drop, !self.drop_is_default, "drop")?;
        check(&self.keep, true, "keep")?;
        Ok(names
            .iter()
            .map(|n| {
                self.drop.iter().any(|p| matches(p, n)) && !self.keep.iter().any(|p| matches(p, n))
            })
            .collect())
    }
}

/// Case-insensitive glob match where `*` stands for any (possibly empty) run of characters.
pub(super) fn matches(pattern: &str, name: &str) -> bool {
    let p: Vec<char> = pattern.chars().flat_map(char::to_lowercase).collect();
    let n: Vec<char> = name.chars().flat_map(char::to_lowercase).collect();
    // Classic greedy matcher with one backtrack point: linear in practice for these short names.
    let (mut i, mut j) = (0, 0);
    let mut star: Option<(usize, usize)> = None;
    while j < n.len() {
        if i < p.len() && p[i] == '*' {
            star = Some((i, j));
            i += 1;
        } else if i < p.len() && p[i] == n[j] {
            i += 1;
            j += 1;
        } else if let Some((si, sj)) = star {
            i = si + 1;
            j = sj + 1;
            star = Some((si, sj + 1));
        } else {
            return false;
        }
    }
    p[i..].iter().all(|&c| c == '*')
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glob_matches_like_a_shell_ignoring_case() {
        assert!(matches("*toe*", "Toes_L"));
        assert!(matches("*toe*", "LeftToeBase"));
        assert!(matches("*index*", "mixamorig:LeftHandIndex1"));
        assert!(matches("*thumb*", "LThumb"));
        assert!(matches("Head", "head"));
        assert!(!matches("Head", "HeadTop"));
        assert!(matches("Left*Base", "LeftToeBase"));
        assert!(matches("a*b*c", "aXbYbZc"));
        assert!(!matches("a*b*c", "aXbYbZ"));
        assert!(matches("*", ""));
        assert!(!matches("*finger*", "Hand_L"));
    }

    #[test]
    fn default_patterns_leave_the_body_alone() {
        for body in [
            "Hips",
            "Spine",
            "Chest",
            "Neck",
            "Head",
            "Hand_L",
            "LeftHand",
            "LowerLeg_R",
            "Foot_L",
        ] {
            assert!(!DEFAULT_DROP.iter().any(|p| matches(p, body)), "{body}");
        }
        for hand in [
            "LeftHandIndex1",
            "RightHandThumb2",
            "LFingers",
            "Toes_R",
            "RightToe_End",
        ] {
            assert!(DEFAULT_DROP.iter().any(|p| matches(p, hand)), "{hand}");
        }
    }
}
