//! Physical plausibility of a motion: foot skating and jerk (METHOD §7 e), from forward kinematics.
//!
//! Both figures are meant to be compared between motions of one skeleton (a translation against the real takes it
//! learned from), not read as absolute quality scores:
//! - **Foot skating**: the mean horizontal speed of a foot while it is in contact with the floor. A foot is in
//!   contact in the frames where its height is within a fraction of its own height range above its lowest
//!   height over the clip (low percentiles, so one glitch frame moves neither end). Real walking keeps this
//!   small but not zero (the ankle rolls over the heel and the toes); a translation that slides its feet raises it.
//! - **Jerk**: the mean magnitude of the third time derivative of every joint's world position (finite
//!   differences), in length units per second cubed. Noise and popping between frames raise it.
//!
//! ```
//! use motionstyle_mocap::analysis::{MotionStatsParams, motion_stats};
//! use motionstyle_mocap::synth::SynthParams;
//!
//! let take = &SynthParams::new().actors(1).takes_per_style(1).generate()?[0];
//! let stats = motion_stats(&take.clip, &MotionStatsParams::new())?;
//! assert!(stats.foot_skating >= 0.0 && stats.jerk > 0.0);
//! assert!(stats.contact_fraction > 0.1 && stats.contact_fraction < 0.9);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use ndarray::Array3;
use serde::{Deserialize, Serialize};

use crate::contact::{ContactParams, low_mask};
use crate::fk::ForwardKinematics;
use crate::{Clip, MocapError, Result};

/// Parameters of [`motion_stats`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MotionStatsParams {
    feet: ContactParams,
    contact_fraction: f64,
}

impl Default for MotionStatsParams {
    fn default() -> Self {
        Self {
            feet: ContactParams::new(),
            contact_fraction: 0.1,
        }
    }
}

impl MotionStatsParams {
    /// The defaults (see each setter).
    pub fn new() -> Self {
        Self::default()
    }

    /// Which joints are the feet and which axis is up (only those settings of [`ContactParams`] are used).
    /// Default [`ContactParams::new`]: feet found from their names, Y up.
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

    fn validate(&self) -> Result<()> {
        self.feet.validate()?;
        if !(self.contact_fraction > 0.0 && self.contact_fraction < 1.0) {
            return Err(MocapError::InvalidParameter {
                name: "contact_fraction",
                reason: format!("must be in (0, 1), got {}", self.contact_fraction),
            });
        }
        Ok(())
    }
}

/// Foot skating and jerk of one clip.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MotionStats {
    /// Mean horizontal speed of the feet over their contact frames, length units per second.
    pub foot_skating: f64,
    /// Fraction of (foot, frame) pairs in contact.
    pub contact_fraction: f64,
    /// Mean magnitude of the third derivative of joint positions, length units per second cubed.
    pub jerk: f64,
}

/// Foot skating and jerk of `clip` (see the module documentation).
///
/// # Errors
/// [`MocapError::InvalidParameter`] for bad parameters, a clip of fewer than 4 frames, or no
/// joint that looks like a left or right foot (the message lists what was searched);
/// [`MocapError::UnknownJoint`] when a named foot is not in the skeleton.
pub fn motion_stats(clip: &Clip, params: &MotionStatsParams) -> Result<MotionStats> {
    params.validate()?;
    let n = clip.frames();
    if n < 4 {
        return Err(MocapError::InvalidParameter {
            name: "clip",
            reason: format!("foot skating and jerk need at least 4 frames, got {n}"),
        });
    }
    let sk = clip.skeleton();
    let feet = params.feet.feet(sk)?;
    let pos = ForwardKinematics::new(sk).positions(clip.motion())?;
    let fps = 1.0 / clip.frame_time();
    let (foot_skating, contact_fraction) = skating(&pos, feet, params, fps);
    Ok(MotionStats {
        foot_skating,
        contact_fraction,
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
    use crate::synth::{test_slid, test_walker as walker};

    #[test]
    fn sliding_the_whole_walker_raises_skating_by_the_slide_speed() {
        let clip = walker();
        let base = motion_stats(&clip, &MotionStatsParams::new()).unwrap();
        // Add a constant horizontal drift to the root: every contact frame slides by exactly that speed more
        // (up to the direction of the foot's own residual motion), and jerk is unchanged (drift is linear).
        let drift = 50.0; // units per second
        let slid = test_slid(&clip, drift, |_| 0.0);
        let after = motion_stats(&slid, &MotionStatsParams::new()).unwrap();
        assert!(
            after.foot_skating > base.foot_skating + 0.5 * drift,
            "{base:?} {after:?}"
        );
        assert_eq!(after.contact_fraction, base.contact_fraction);
        assert!(
            (after.jerk - base.jerk).abs() <= 1e-6 * base.jerk,
            "{base:?} {after:?}"
        );
    }

    #[test]
    fn a_still_pose_has_no_skating_and_no_jerk() {
        let clip = walker();
        let mut motion = clip.motion().to_owned();
        let first = motion.row(0).to_owned();
        for mut row in motion.rows_mut() {
            row.assign(&first);
        }
        let still = clip.with_motion(motion).unwrap();
        let s = motion_stats(&still, &MotionStatsParams::new()).unwrap();
        assert_eq!((s.foot_skating, s.jerk), (0.0, 0.0));
    }

    #[test]
    fn bad_input_is_an_error() {
        let clip = walker();
        let short = clip
            .with_motion(clip.motion().slice(ndarray::s![..3, ..]).to_owned())
            .unwrap();
        assert!(motion_stats(&short, &MotionStatsParams::new()).is_err());
        assert!(motion_stats(&clip, &MotionStatsParams::new().contact_fraction(1.5)).is_err());
        assert!(
            motion_stats(
                &clip,
                &MotionStatsParams::new().feet(ContactParams::new().right_foot("Nope"))
            )
            .is_err()
        );
    }
}
