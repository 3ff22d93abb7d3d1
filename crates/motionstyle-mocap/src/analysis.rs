//! Physical plausibility of a motion: foot skating, floor penetration and jerk (METHOD §7 e), from forward
//! kinematics.
//!
//! The figures are meant to be compared between motions of one skeleton (a translation against the real takes it
//! learned from), not read as absolute quality scores:
//! - **Foot skating**: the mean horizontal speed of a foot while it is in contact with the floor. A foot is in
//!   contact in the frames where its height is within a fraction of its own height range above its lowest
//!   height over the clip (low percentiles, so one glitch frame moves neither end). Real walking keeps this
//!   small but not zero (the ankle rolls over the heel and the toes); a translation that slides its feet raises it.
//! - **Floor penetration**: the largest depth of a foot below the floor over the clip, as a fraction of the leg
//!   length. The feet are the joints contact detection uses ([`ContactParams`]: the left and right foot joints).
//!   The floor under each of them ([`FloorLevels`], [`floor_levels`]) is that joint's typical height while it is
//!   planted: the median of its heights along the up axis over the frames where
//!   [`foot_contacts`](crate::contact::foot_contacts) marks it in contact (or, should no frame pass its stillness
//!   test, over the frames that are low by its height rule alone). A joint's own resting height rather than the
//!   ground plane, because joint centres sit some way above the sole and files disagree about where the ground
//!   is; the median, because the ankle moves a little over a stance (heel strike, the roll onto the toes) and
//!   neither end should define the floor. The depth at a frame is how far the joint is below its floor (zero
//!   above it), and the figure is the **maximum** over frames and both feet: the failure it looks for is a few
//!   broken frames (a translated foot pushed through the floor), which a mean over a clip would hide. It is
//!   divided by the leg length (the rest length from ankle to hip, the mean of both legs, as gait-cycle detection
//!   measures it) so that figures compare across skeletons and units. A real walk measured against its own floor
//!   gives a small figure, the ankle's dip below its median stance height. An edited motion is judged against
//!   the floor of the motion it came from ([`MotionStatsParams::floor`]): its own floor would sink with its feet.
//! - **Jerk**: the mean magnitude of the third time derivative of every joint's world position (finite
//!   differences), in length units per second cubed. Noise and popping between frames raise it.
//!
//! ```
//! use motionstyle_mocap::analysis::{MotionStatsParams, floor_levels, motion_stats};
//! use motionstyle_mocap::contact::ContactParams;
//! use motionstyle_synth::SynthParams;
//! use motionstyle_mocap::ChannelKind;
//!
//! let take = &SynthParams::new().actors(1).takes_per_style(1).generate()?[0];
//! let stats = motion_stats(&take.clip, &MotionStatsParams::new())?;
//! // This walker's figures: skating 2.63 units/s (the ankle rolling over the heel), a foot down in 40 % of the
//! // frames, jerk 5.56e3 units/s³.
//! assert!((2.5..2.8).contains(&stats.foot_skating), "{stats:?}");
//! assert!((0.39..0.41).contains(&stats.contact_fraction), "{stats:?}");
//! assert!((5.5e3..5.7e3).contains(&stats.jerk), "{stats:?}");
//!
//! // Lower the whole body by 5 % of the leg length: against the original floor, every frame is 0.05 deeper.
//! let floor = floor_levels(&take.clip, &ContactParams::new())?;
//! let mut motion = take.clip.motion().to_owned();
//! let root_y = take.clip.skeleton().column(0, ChannelKind::YPosition).unwrap();
//! motion.column_mut(root_y).mapv_inplace(|y| y - 0.05 * floor.leg_length);
//! let sunk = take.clip.with_motion(motion)?;
//! let against = motion_stats(&sunk, &MotionStatsParams::new().floor(Some(floor)))?;
//! assert!((against.floor_penetration - (0.05 + stats.floor_penetration)).abs() < 1e-9);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use ndarray::Array3;
use serde::{Deserialize, Serialize};

use crate::contact::{ContactParams, FootContacts, contacts_from_positions, low_mask};
use crate::cycles::leg_length;
use crate::fk::ForwardKinematics;
use crate::{Clip, MocapError, Result, Skeleton};

/// Parameters of [`motion_stats`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MotionStatsParams {
    feet: ContactParams,
    contact_fraction: f64,
    #[serde(default)]
    floor: Option<FloorLevels>,
}

impl Default for MotionStatsParams {
    fn default() -> Self {
        Self {
            feet: ContactParams::new(),
            contact_fraction: 0.1,
            floor: None,
        }
    }
}

impl MotionStatsParams {
    /// The defaults (see each setter).
    pub fn new() -> Self {
        Self::default()
    }

    /// Which joints are the feet and which axis is up; for floor penetration, also how a foot's planted frames
    /// are found (the height and speed rules of [`ContactParams`]; foot skating uses
    /// [`contact_fraction`](Self::contact_fraction) instead). Default [`ContactParams::new`]: feet found from their
    /// names, Y up.
    pub fn feet(mut self, params: ContactParams) -> Self {
        self.feet = params;
        self
    }

    /// A foot is in contact while it is at most this fraction of its height range above its lowest height.
    /// Default 0.1.
    pub fn contact_fraction(mut self, fraction: f64) -> Self {
        self.contact_fraction = fraction;
        self
    }

    /// The floor that floor penetration is measured against, e.g. [`floor_levels`] of the motion an edited one
    /// came from; its leg length is then the one depths are divided by. Default `None`: the clip's own floor.
    pub fn floor(mut self, floor: Option<FloorLevels>) -> Self {
        self.floor = floor;
        self
    }

    fn check(&self) -> Result<()> {
        self.feet.check()?;
        if let Some(floor) = &self.floor {
            floor.validate()?;
            if floor.up_axis != self.feet.up() {
                return Err(MocapError::InvalidParameter {
                    name: "floor",
                    reason: format!(
                        "heights are along axis {}, the feet's up axis is {}",
                        floor.up_axis,
                        self.feet.up()
                    ),
                });
            }
        }
        if !(self.contact_fraction > 0.0 && self.contact_fraction < 1.0) {
            return Err(MocapError::InvalidParameter {
                name: "contact_fraction",
                reason: format!("must be in (0, 1), got {}", self.contact_fraction),
            });
        }
        Ok(())
    }
}

/// The floor under the feet of a clip, and the leg length that scales depths below it (see the module
/// documentation). Made by [`floor_levels`]; given to [`MotionStatsParams::floor`] to judge another clip against it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FloorLevels {
    /// Per foot joint, left then right: its floor height along `up_axis`, in length units (the median of its world
    /// heights over its planted frames).
    pub height: [f64; 2],
    /// The vertical axis the heights are along, 0 = X, 1 = Y, 2 = Z.
    pub up_axis: usize,
    /// The rest length from ankle to hip, the mean of both legs, in length units.
    pub leg_length: f64,
}

impl FloorLevels {
    fn validate(&self) -> Result<()> {
        if self.height.iter().any(|h| !h.is_finite()) || self.up_axis > 2 {
            return Err(MocapError::InvalidParameter {
                name: "floor",
                reason: format!(
                    "heights must be finite and the up axis 0, 1 or 2, got {:?} along {}",
                    self.height, self.up_axis
                ),
            });
        }
        if !(self.leg_length.is_finite() && self.leg_length > 0.0) {
            return Err(MocapError::InvalidParameter {
                name: "floor",
                reason: format!("leg length must be positive, got {}", self.leg_length),
            });
        }
        Ok(())
    }
}

/// The floor under the feet of `clip` (see the module documentation): which joints are the feet, which axis is up
/// and how planted frames are found come from `params`.
///
/// # Errors
/// [`MocapError::TooFewFrames`] for a clip of fewer than 3 frames; [`MocapError::InvalidParameter`] for bad
/// parameters, no joint that looks like a left or right foot (the message lists what was searched), or legs of
/// zero rest length; [`MocapError::UnknownJoint`] when a named foot is not in the skeleton.
pub fn floor_levels(clip: &Clip, params: &ContactParams) -> Result<FloorLevels> {
    params.check()?;
    let n = clip.frames();
    if n < 3 {
        return Err(MocapError::TooFewFrames {
            what: "a floor",
            need: 3,
            got: n,
        });
    }
    let sk = clip.skeleton();
    let feet = params.feet(sk)?;
    let pos = ForwardKinematics::without_names(sk).positions(clip.motion())?;
    let contacts = contacts_from_positions(&pos, feet, params, 1.0 / clip.frame_time());
    own_floor(sk, &contacts, params)
}

/// [`floor_levels`] from foot contacts already found on a clip of `skeleton` with the same `params` (one forward
/// kinematics pass fewer for a caller that has them).
///
/// # Errors
/// As [`floor_levels`] for legs of zero rest length or an invalid floor.
pub fn floor_from_contacts(
    skeleton: &Skeleton,
    contacts: &FootContacts,
    params: &ContactParams,
) -> Result<FloorLevels> {
    own_floor(skeleton, contacts, params)
}

fn own_floor(
    sk: &Skeleton,
    contacts: &FootContacts,
    params: &ContactParams,
) -> Result<FloorLevels> {
    let height = [0, 1].map(|f| {
        let h = &contacts.height[f];
        let planted: Vec<f64> = (0..h.len())
            .filter(|&t| contacts.contact[f][t])
            .map(|t| h[t])
            .collect();
        if planted.is_empty() {
            // Never still enough to count as planted (e.g. a foot that always shuffles): its low frames stand in.
            let low = low_mask(h, params.height_fraction, None);
            median((0..h.len()).filter(|&t| low[t]).map(|t| h[t]).collect())
        } else {
            median(planted)
        }
    });
    let floor = FloorLevels {
        height,
        up_axis: params.up(),
        leg_length: 0.5 * (leg_length(sk, contacts.feet[0]) + leg_length(sk, contacts.feet[1])),
    };
    floor.validate()?;
    Ok(floor)
}

/// The median of a non-empty sample (the mean of the two middle values for an even count).
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    0.5 * (v[(n - 1) / 2] + v[n / 2])
}

/// The largest depth of a foot below `floor` over all frames, over the leg length; zero when no foot goes below.
fn penetration(pos: &Array3<f64>, feet: [usize; 2], floor: &FloorLevels) -> f64 {
    let mut deepest = 0.0_f64;
    for (f, &foot) in feet.iter().enumerate() {
        for t in 0..pos.shape()[0] {
            deepest = deepest.max(floor.height[f] - pos[[t, foot, floor.up_axis]]);
        }
    }
    deepest / floor.leg_length
}

/// Foot skating, floor penetration and jerk of one clip.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MotionStats {
    /// Mean horizontal speed of the feet over their contact frames, length units per second.
    pub foot_skating: f64,
    /// Fraction of (foot, frame) pairs in contact.
    pub contact_fraction: f64,
    /// The largest depth of a foot below the floor over the clip, as a fraction of the leg length; 0 when no
    /// foot goes below it.
    pub floor_penetration: f64,
    /// Mean magnitude of the third derivative of joint positions, length units per second cubed.
    pub jerk: f64,
}

/// Foot skating, floor penetration and jerk of `clip` (see the module documentation).
///
/// # Errors
/// [`MocapError::TooFewFrames`] for a clip of fewer than 4 frames; [`MocapError::InvalidParameter`] for bad
/// parameters (a given floor with non-finite heights, a leg length that is not positive, or another up axis than
/// the feet's), no joint that looks like a left or right foot (the message lists what was searched), or, without a given floor, legs of zero rest length;
/// [`MocapError::UnknownJoint`] when a named foot is not in the skeleton.
pub fn motion_stats(clip: &Clip, params: &MotionStatsParams) -> Result<MotionStats> {
    params.check()?;
    let n = clip.frames();
    if n < 4 {
        return Err(MocapError::TooFewFrames {
            what: "foot skating and jerk",
            need: 4,
            got: n,
        });
    }
    let sk = clip.skeleton();
    let feet = params.feet.feet(sk)?;
    let pos = ForwardKinematics::without_names(sk).positions(clip.motion())?;
    let fps = 1.0 / clip.frame_time();
    let (foot_skating, contact_fraction) = skating(&pos, feet, params, fps);
    let floor = match params.floor {
        Some(floor) => floor,
        None => own_floor(
            sk,
            &contacts_from_positions(&pos, feet, &params.feet, fps),
            &params.feet,
        )?,
    };
    Ok(MotionStats {
        foot_skating,
        contact_fraction,
        floor_penetration: penetration(&pos, feet, &floor),
        jerk: jerk(&pos, sk.len(), fps),
    })
}

fn skating(
    pos: &Array3<f64>,
    feet: [usize; 2],
    params: &MotionStatsParams,
    fps: f64,
) -> (f64, f64) {
    let up = params.feet.up();
    let horizontal: Vec<usize> = (0..3).filter(|&a| a != up).collect();
    let n = pos.shape()[0];
    let (mut slide, mut contacts) = (0.0, 0usize);
    for &foot in &feet {
        let heights: Vec<f64> = (0..n).map(|t| pos[[t, foot, up]]).collect();
        let in_contact = low_mask(&heights, params.contact_fraction, None);
        // A step between two frames counts when the foot is in contact at both ends.
        for t in 1..n {
            if in_contact[t - 1] && in_contact[t] {
                let d2: f64 = horizontal
                    .iter()
                    .map(|&a| (pos[[t, foot, a]] - pos[[t - 1, foot, a]]).powi(2))
                    .sum();
                slide += d2.sqrt() * fps;
                contacts += 1;
            }
        }
    }
    let pairs = 2 * (n - 1);
    let speed = if contacts == 0 {
        0.0
    } else {
        slide / contacts as f64
    };
    (speed, contacts as f64 / pairs as f64)
}

fn jerk(pos: &Array3<f64>, joints: usize, fps: f64) -> f64 {
    let n = pos.shape()[0];
    let mut sum = 0.0;
    for t in 0..n - 3 {
        for j in 0..joints {
            let d2: f64 = (0..3)
                .map(|a| {
                    // Grouped as two differences, so a still point gives exactly zero.
                    let d = (pos[[t + 3, j, a]] - pos[[t, j, a]])
                        - 3.0 * (pos[[t + 2, j, a]] - pos[[t + 1, j, a]]);
                    d * d
                })
                .sum();
            sum += d2.sqrt();
        }
    }
    sum / ((n - 3) * joints) as f64 * fps.powi(3)
}

#[cfg(test)]
mod tests {
    use super::*;

    // The tests on the synthetic walker are in tests/it/analysis.rs: the walkers' crate depends on this one.

    #[test]
    fn median_of_odd_and_even_samples() {
        assert_eq!(median(vec![3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(vec![4.0, 1.0, 3.0, 2.0]), 2.5);
        assert_eq!(median(vec![-1.0]), -1.0);
    }
}
