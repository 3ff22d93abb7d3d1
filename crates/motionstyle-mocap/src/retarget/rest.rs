//! Normalisation of one skeleton: world axes, leg length and the rest alignment of every mapped joint.

use super::map::describe;
use super::{Axis, COUNT, HumanJoint, JointMap};
use crate::rotation::{IDENTITY3, Mat3, mat_vec, transpose};
use crate::{MocapError, Result, Skeleton};

pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

fn unit(a: [f64; 3]) -> Option<[f64; 3]> {
    let n = norm(a);
    (n > 0.0 && n.is_finite()).then(|| a.map(|v| v / n))
}

/// The orthonormal frame (as matrix columns) of `primary` and the part of `secondary` perpendicular to it, or
/// `None` when they are (nearly) parallel.
fn frame(primary: [f64; 3], secondary: [f64; 3]) -> Option<Mat3> {
    let e1 = unit(primary)?;
    let s = unit(secondary)?;
    if dot(e1, s).abs() > 0.98 {
        return None;
    }
    let e2 = unit(sub(s, e1.map(|v| v * dot(e1, s))))?;
    let e3 = cross(e1, e2);
    Some([0, 1, 2].map(|r| [e1[r], e2[r], e3[r]]))
}

fn mul(a: &Mat3, b: &Mat3) -> Mat3 {
    crate::rotation::mat_mul(a, b)
}

/// One skeleton brought into the common frame: which joint plays each canonical role, the rotation from its world
/// axes to the common frame, its leg length and the rest alignment of each mapped joint (see the module
/// documentation of [`crate::retarget`]).
#[derive(Clone, Debug)]
pub struct HumanRest {
    joint: [Option<usize>; COUNT],
    align: [Mat3; COUNT],
    axes: Mat3,
    up: Axis,
    forward: Axis,
    leg: f64,
    drop: f64,
}

impl HumanRest {
    /// Normalises `skeleton` mapped by `map`.
    ///
    /// # Errors
    /// As [`JointMap::validate`]; [`MocapError::InvalidParameter`] (`skeleton`) when the legs have no length or the
    /// hips no direction towards the head in the rest pose.
    pub fn new(skeleton: &Skeleton, map: &JointMap) -> Result<Self> {
        map.validate(skeleton)?;
        let mut joint = [None; COUNT];
        for (j, name) in map.iter() {
            joint[j.index()] = skeleton.find(name);
        }
        // Rest (zero-pose) positions: every rotation zero, every translation its offset.
        let mut pos = vec![[0.0; 3]; skeleton.len()];
        for (i, j) in skeleton.joints().iter().enumerate() {
            if let Some(p) = j.parent {
                pos[i] = [0, 1, 2].map(|a| pos[p][a] + j.offset[a]);
            }
        }
        let at = |h: HumanJoint| joint[h.index()].map(|i| pos[i]);
        let invalid = |reason: String| MocapError::InvalidParameter {
            name: "skeleton",
            reason: format!("{}: {reason}", describe(skeleton)),
        };
        let mut leg = 0.0;
        for (up, low, foot) in [
            (
                HumanJoint::LeftUpperLeg,
                HumanJoint::LeftLowerLeg,
                HumanJoint::LeftFoot,
            ),
            (
                HumanJoint::RightUpperLeg,
                HumanJoint::RightLowerLeg,
                HumanJoint::RightFoot,
            ),
        ] {
            if let (Some(a), Some(b), Some(c)) = (at(up), at(low), at(foot)) {
                leg += 0.5 * (norm(sub(b, a)) + norm(sub(c, b)));
            }
        }
        if !(leg > 0.0 && leg.is_finite()) {
            return Err(invalid(format!(
                "the legs have length {leg} in the rest pose"
            )));
        }
        let eps = 1e-6 * leg;
        // The tip of a chain's last joint: its End Site, else its first child with an offset.
        let tip = |i: usize| -> Option<[f64; 3]> {
            let j = skeleton.joint(i);
            if let Some(e) = j.end_site.filter(|e| norm(*e) > eps) {
                return Some([0, 1, 2].map(|a| pos[i][a] + e[a]));
            }
            skeleton
                .children(i)
                .find(|&c| norm(skeleton.joint(c).offset) > eps)
                .map(|c| pos[c])
        };
        let primary = |h: HumanJoint| -> Option<[f64; 3]> {
            use HumanJoint::*;
            let i = joint[h.index()]?;
            let chain: &[HumanJoint] = match h {
                Hips => &[Spine, Chest, UpperChest, Neck, Head],
                Spine => &[Chest, UpperChest, Neck, Head],
                Chest => &[UpperChest, Neck, Head],
                UpperChest => &[Neck, Head],
                Neck => &[Head],
                LeftShoulder => &[LeftUpperArm],
                RightShoulder => &[RightUpperArm],
                LeftUpperArm => &[LeftLowerArm],
                RightUpperArm => &[RightLowerArm],
                LeftLowerArm => &[LeftHand],
                RightLowerArm => &[RightHand],
                LeftUpperLeg => &[LeftLowerLeg],
                RightUpperLeg => &[RightLowerLeg],
                LeftLowerLeg => &[LeftFoot],
                RightLowerLeg => &[RightFoot],
                LeftFoot => &[LeftToes],
                RightFoot => &[RightToes],
                Head | LeftHand | RightHand | LeftToes | RightToes => &[],
            };
            let far = chain
                .iter()
                .filter_map(|&c| at(c))
                .find(|p| norm(sub(*p, pos[i])) > eps)
                .or_else(|| tip(i))?;
            let d = sub(far, pos[i]);
            (norm(d) > eps).then_some(d)
        };
        let pair = |l: HumanJoint, r: HumanJoint| -> Option<[f64; 3]> {
            let d = sub(at(l)?, at(r)?);
            (norm(d) > eps).then_some(d)
        };
        let legs_left = pair(HumanJoint::LeftUpperLeg, HumanJoint::RightUpperLeg);
        let arms_left = pair(HumanJoint::LeftUpperArm, HumanJoint::RightUpperArm);
        const X: [f64; 3] = [1.0, 0.0, 0.0];
        const Y: [f64; 3] = [0.0, 1.0, 0.0];
        const Z: [f64; 3] = [0.0, 0.0, 1.0];
        let mut align = [IDENTITY3; COUNT];
        let mut done = [false; COUNT];
        for h in HumanJoint::ALL {
            use HumanJoint::*;
            if joint[h.index()].is_none() {
                continue;
            }
            let canonical_primary = match h {
                Hips | Spine | Chest | UpperChest | Neck | Head => Y,
                LeftShoulder | LeftUpperArm | LeftLowerArm | LeftHand => X,
                RightShoulder | RightUpperArm | RightLowerArm | RightHand => [-1.0, 0.0, 0.0],
                LeftUpperLeg | LeftLowerLeg | RightUpperLeg | RightLowerLeg => [0.0, -1.0, 0.0],
                LeftFoot | LeftToes | RightFoot | RightToes => Z,
            };
            // The canonical parent's alignment, of the nearest mapped one (the hips' is the identity).
            let mut up_chain = h.parent();
            let parent_align = loop {
                match up_chain {
                    Some(p) if done[p.index()] => break align[p.index()],
                    Some(p) => up_chain = p.parent(),
                    None => break IDENTITY3,
                }
            };
            // A direction of the common frame seen in this skeleton's rest frame through an alignment.
            let back = |g: &Mat3, v: [f64; 3]| mat_vec(&transpose(g), v);
            // Secondary directions in the skeleton's rest frame with their canonical counterparts, best first.
            let secondaries: Vec<([f64; 3], [f64; 3])> = match h {
                Hips => [legs_left, arms_left]
                    .into_iter()
                    .flatten()
                    .map(|s| (s, X))
                    .collect(),
                Spine | Chest | UpperChest | Neck | Head => {
                    let mut v: Vec<_> = [arms_left, legs_left]
                        .into_iter()
                        .flatten()
                        .map(|s| (s, X))
                        .collect();
                    v.push((back(&parent_align, X), X));
                    v
                }
                LeftFoot | LeftToes | RightFoot | RightToes => vec![
                    (back(&parent_align, Y), Y),
                    (back(&parent_align, X), X),
                    (back(&parent_align, Z), Z),
                ],
                _ => vec![
                    (back(&parent_align, Z), Z),
                    (back(&parent_align, Y), Y),
                    (back(&parent_align, X), X),
                ],
            };
            let g = primary(h).and_then(|p| {
                secondaries.iter().find_map(|&(s, c)| {
                    let fk = frame(p, s)?;
                    let fc = frame(canonical_primary, c)?;
                    Some(mul(&fc, &transpose(&fk)))
                })
            });
            align[h.index()] = match (g, h) {
                (Some(g), _) => g,
                (None, Hips) => {
                    return Err(invalid(
                        "the hips have no direction towards the spine and no left-right direction in the \
                         rest pose"
                            .into(),
                    ));
                }
                (None, _) => parent_align,
            };
            done[h.index()] = true;
        }
        // World axes: given by the map, else the rest pose's up and forward (through the hips' alignment).
        let hips = align[HumanJoint::Hips.index()];
        let (up, forward) = match (map.up(), map.forward()) {
            (Some(u), Some(f)) => (u, f),
            _ => {
                let u = Axis::nearest(mat_vec(&transpose(&hips), Y));
                let mut f = mat_vec(&transpose(&hips), Z);
                let uv = u.vector();
                f = sub(f, uv.map(|v| v * dot(uv, f)));
                (u, Axis::nearest(f))
            }
        };
        let (uv, fv) = (up.vector(), forward.vector());
        if dot(uv, fv) != 0.0 {
            return Err(invalid(format!(
                "up {up:?} and forward {forward:?} are not perpendicular"
            )));
        }
        // How far below the hips joint the hip joints sit in the canonical T-pose.
        let mut drop = 0.0;
        if let Some(h) = at(HumanJoint::Hips) {
            for side in [HumanJoint::LeftUpperLeg, HumanJoint::RightUpperLeg] {
                if let Some(p) = at(side) {
                    drop -= 0.5 * mat_vec(&hips, sub(p, h))[1];
                }
            }
        }
        let left = cross(uv, fv);
        // Rows: the skeleton's left, up and forward, so that `axes · v` expresses `v` in the common frame.
        let axes = [left, uv, fv];
        Ok(Self {
            joint,
            align,
            axes,
            up,
            forward,
            leg,
            drop,
        })
    }

    /// The skeleton joint playing canonical role `h`.
    pub fn joint(&self, h: HumanJoint) -> Option<usize> {
        self.joint[h.index()]
    }

    /// The rest alignment of canonical joint `h`: the rotation taking directions of the joint's rest frame to
    /// the canonical T-pose (identity for an unmapped joint).
    pub fn alignment(&self, h: HumanJoint) -> Mat3 {
        self.align[h.index()]
    }

    /// The rotation from the skeleton's world axes to the common frame (Y up, Z forward, X left).
    pub fn axes(&self) -> Mat3 {
        self.axes
    }

    /// The world's up axis (given by the map or read from the rest pose).
    pub fn up(&self) -> Axis {
        self.up
    }

    /// The world's forward axis (given by the map or read from the rest pose).
    pub fn forward(&self) -> Axis {
        self.forward
    }

    /// Leg length in the skeleton's units: hip to knee plus knee to ankle in the rest pose, the mean of both legs.
    pub fn leg_length(&self) -> f64 {
        self.leg
    }

    /// How far the hip joints (the upper legs) sit below the hips joint in the canonical T-pose, in the skeleton's
    /// units (the mean of both sides; negative when they sit above it). The vertical travel keeps the hip joints,
    /// not the hips joint, at the same height in leg lengths.
    pub fn hip_drop(&self) -> f64 {
        self.drop
    }
}
