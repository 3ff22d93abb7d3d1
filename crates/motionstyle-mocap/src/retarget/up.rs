//! The world's vertical of a set of takes, read from how their bodies stand while they move.

use super::{Axis, HumanJoint, JointMap};
use crate::Clip;
use crate::fk::ForwardKinematics;

/// The least share of the mean body direction that must lie along its nearest axis for that axis to be the
/// vertical: bodies standing within about 60° of it on average. Below it (takes lying or rolling about) there is
/// no vertical to read.
pub const MIN_UP_SHARE: f64 = 0.5;

/// The signed coordinate axis the bodies of `clips` stand along: the axis nearest the mean, over every frame of
/// every clip, of the unit direction from the midpoint of the two ankles to the head in world coordinates (the
/// canonical [`HumanJoint::LeftFoot`], [`HumanJoint::RightFoot`] and [`HumanJoint::Head`], found by name with
/// [`JointMap::auto`]).
///
/// The posed motion is read rather than the rest pose ([`super::HumanRest::up`]) because the vertical is a
/// property of the capture, set by gravity: a rig may carry its world conversion in the root's rotation channels
/// (a skeleton built Y-up whose every frame turns it Z-up), and then its rest pose stands along another axis than
/// its motion. Walking, running, dancing and standing keep the head above the feet on average, whatever the rest
/// pose or the units.
///
/// `None` when no clip maps onto the canonical humanoid, the clips have no frames, or the mean direction has less
/// than [`MIN_UP_SHARE`] of its length along any axis.
///
/// # Example
/// ```
/// use motionstyle_mocap::retarget::{Axis, detect_up};
/// use motionstyle_synth::{Actor, Style, WalkParams};
///
/// let walk = WalkParams::new(Actor::random("a", 1), Style::require("neutral")?).cycles(1).generate()?;
/// assert_eq!(detect_up(&[&walk]), Some(Axis::PosY));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn detect_up(clips: &[&Clip]) -> Option<Axis> {
    let mut sum = [0.0; 3];
    let mut frames = 0usize;
    for clip in clips {
        let sk = clip.skeleton();
        let Ok(map) = JointMap::auto(sk) else {
            continue;
        };
        let find = |h: HumanJoint| map.get(h).and_then(|n| sk.find(n));
        let (Some(head), Some(left), Some(right)) = (
            find(HumanJoint::Head),
            find(HumanJoint::LeftFoot),
            find(HumanJoint::RightFoot),
        ) else {
            continue;
        };
        let Ok(pos) = ForwardKinematics::new(sk).positions(clip.motion()) else {
            continue;
        };
        for f in 0..pos.shape()[0] {
            let d = [0, 1, 2]
                .map(|a| pos[[f, head, a]] - 0.5 * (pos[[f, left, a]] + pos[[f, right, a]]));
            let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            if n > 0.0 && n.is_finite() {
                for a in 0..3 {
                    sum[a] += d[a] / n;
                }
                frames += 1;
            }
        }
    }
    if frames == 0 {
        return None;
    }
    let mean = sum.map(|v| v / frames as f64);
    let axis = Axis::nearest(mean);
    let share = axis
        .vector()
        .iter()
        .zip(mean)
        .map(|(u, m)| u * m)
        .sum::<f64>();
    (share >= MIN_UP_SHARE).then_some(axis)
}
