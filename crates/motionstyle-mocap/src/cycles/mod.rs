//! Gait cycles (METHOD §1; §3 of Etemad & Arya 2013: "segments carefully selected such that they start and end in
//! similar postures").
//!
//! A cycle runs from one strike of the left foot to its next strike (two steps). Strikes come from forward
//! kinematics: a foot is in contact while some part of it (the foot joint, its toes, their End Sites) is both low
//! (near the take's lowest foot height) and still (horizontally, against the take's swing speed); a strike is
//! the first frame of a contact. Positions are smoothed before differencing, and every threshold is relative to
//! the take ([`CycleParams`]). When the feet give no cycle (no usable foot motion), the peaks of the left hip's
//! dominant rotation channel (its flexion) are used instead, spaced by the hip angle's own period.
//!
//! Candidate cycles are then dropped, and the report says which and why ([`DropReason`]): implausible durations,
//! start and stop cycles (the body's mean horizontal speed below a fraction of the median over the take's cycles),
//! and cycles whose length is far from the median (repeated until all kept cycles agree).
//!
//! The left foot is found from its name in the common conventions (Bandai `Foot_L`, CMU/Mixamo `LeftFoot`, ASF
//! `lfoot`, `l_foot`, `LeftAnkle`, ..., ignoring case) unless [`CycleParams::left_foot`] names it. The up axis is Y
//! unless [`CycleParams::up_axis`] says otherwise.
//!
//! ```
//! use motionstyle_mocap::cycles::{CycleParams, Segmentation, segment};
//! use motionstyle_mocap::{ChannelKind, Clip, Joint, MocapError, Skeleton};
//!
//! // A one-joint "skeleton" has no foot: `Whole` needs none, the other modes say what they searched for.
//! let sk = Skeleton::new(vec![Joint { name: "Hips".into(), parent: None, offset: [0.0; 3],
//!     channels: vec![ChannelKind::YPosition], end_site: None }])?;
//! let clip = Clip::new(sk, 1.0 / 30.0, ndarray::Array2::zeros((40, 1)))?;
//! let whole = segment(&clip, Segmentation::Whole, &CycleParams::default())?;
//! assert_eq!((whole.cycles[0].start, whole.cycles[0].end, whole.whole_clip), (0, 40, true));
//! let err = segment(&clip, Segmentation::Auto, &CycleParams::default()).unwrap_err();
//! assert!(matches!(err, MocapError::InvalidParameter { name: "left_foot", .. }), "{err}");
//! assert!(err.to_string().contains("no joint of [Hips] looks like a left foot"), "{err}");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod detect;
pub(crate) mod names;
pub mod online;
mod params;
mod signal;

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

pub use params::{CycleParams, MAX_SECONDS};

pub(crate) use detect::leg_length;

use crate::{Clip, MocapError, Result};

/// How a clip is cut into sequences.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Segmentation {
    /// The complete cycles the clip contains, or the whole clip when it holds none (the report says which).
    #[default]
    Auto,
    /// The complete cycles only; a clip without one gives an empty list (callers skip it with a warning).
    Cycles,
    /// The whole clip is one sequence, as in pre-segmented data sets like the paper's.
    Whole,
}

impl Segmentation {
    /// The name used on the command line and in files: `auto`, `cycles` or `whole`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Auto => "auto",
            Self::Cycles => "cycles",
            Self::Whole => "whole",
        }
    }
}

impl fmt::Display for Segmentation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Segmentation {
    type Err = MocapError;
    /// Parses `auto`, `cycles` or `whole`, ignoring ASCII case.
    fn from_str(s: &str) -> Result<Self> {
        [Self::Auto, Self::Cycles, Self::Whole]
            .into_iter()
            .find(|m| m.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| MocapError::InvalidParameter {
                name: "segmentation",
                reason: format!("expected auto, cycles or whole, got `{s}`"),
            })
    }
}

/// One cycle: frames `start..end` (end exclusive) of its clip.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Cycle {
    /// First frame.
    pub start: usize,
    /// One past the last frame (the next cycle's first frame, for consecutive cycles).
    pub end: usize,
}

impl Cycle {
    /// Number of frames.
    pub fn len(&self) -> usize {
        self.end - self.start
    }

    /// True when the cycle has no frames.
    pub fn is_empty(&self) -> bool {
        self.end <= self.start
    }

    /// The frames as a range, for [`Clip::slice_frames`].
    pub fn range(&self) -> std::ops::Range<usize> {
        self.start..self.end
    }
}

/// Where the cycles came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CycleMethod {
    /// Left-foot strikes from forward kinematics.
    FootStrikes,
    /// Peaks of the left hip's flexion angle (the fallback when the feet give no cycle).
    HipFlexion,
    /// No detection: the whole clip.
    Whole,
}

/// Why a candidate cycle was dropped.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum DropReason {
    /// Its duration lies outside [`CycleParams::cycle_duration`].
    Duration {
        /// The cycle's duration in seconds.
        seconds: f64,
    },
    /// Start or stop: the body moved too slowly.
    Slow {
        /// Mean horizontal speed over the cycle, file units per second.
        speed: f64,
        /// The median over the take's cycles that it was compared with.
        median: f64,
    },
    /// Its length is far from the take's median cycle length.
    Length {
        /// The median length (frames) of the cycles it was compared with.
        median: f64,
    },
}

/// A candidate cycle that was not kept, and why.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DroppedCycle {
    /// The frames it spans.
    #[serde(flatten)]
    pub cycle: Cycle,
    /// Why it was dropped.
    #[serde(flatten)]
    pub reason: DropReason,
}

/// The outcome of [`segment`]: the kept cycles, and how they were found.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CycleReport {
    /// The kept cycles, in time order.
    pub cycles: Vec<Cycle>,
    /// True when [`Self::cycles`] is the whole clip (mode `Whole`, or `Auto` on a clip without a complete cycle).
    pub whole_clip: bool,
    /// The detected strike frames (left foot, or hip-flexion peaks), in time order; empty for `Whole`.
    pub strikes: Vec<usize>,
    /// How the strikes were found.
    pub method: CycleMethod,
    /// Candidate cycles between consecutive strikes that were not kept, in time order.
    pub dropped: Vec<DroppedCycle>,
}

impl CycleReport {
    /// How many candidates were dropped for durations, for slowness (start/stop) and for their length.
    pub fn dropped_counts(&self) -> [usize; 3] {
        let mut c = [0; 3];
        for d in &self.dropped {
            c[match d.reason {
                DropReason::Duration { .. } => 0,
                DropReason::Slow { .. } => 1,
                DropReason::Length { .. } => 2,
            }] += 1;
        }
        c
    }
}

/// The complete gait cycles of `clip` (mode [`Segmentation::Cycles`]): possibly none.
///
/// `clip`'s motion is frames × channels. See the [module docs](self) for the method.
///
/// # Errors
/// [`MocapError::InvalidParameter`] when `params` are invalid ([`CycleParams::check`]) or when no joint looks
/// like a left foot (the message lists what was searched); [`MocapError::TooFewFrames`] when the clip has no
/// frames;
/// [`MocapError::UnknownJoint`] when [`CycleParams::left_foot`] names a joint the skeleton lacks.
pub fn detect_cycles(clip: &Clip, params: &CycleParams) -> Result<Vec<Cycle>> {
    Ok(segment(clip, Segmentation::Cycles, params)?.cycles)
}

/// Cuts `clip` into sequences according to `mode`.
///
/// # Errors
/// As [`detect_cycles`]; mode `Whole` fails only for a clip without frames or invalid parameters.
pub fn segment(clip: &Clip, mode: Segmentation, params: &CycleParams) -> Result<CycleReport> {
    segment_at(clip, mode, params, None)
}

/// [`segment`] with the clip's world positions already computed ([`crate::fk::ForwardKinematics::positions`] of
/// its motion: frames × points × 3), for a caller that needs them too, such as a translation that plants the
/// feet where the input's were. The result is the same as [`segment`]'s, to the bit.
///
/// # Errors
/// As [`segment`]; [`MocapError::InvalidParameter`] (`positions`) when `positions` does not have that shape.
pub fn segment_with_positions(
    clip: &Clip,
    mode: Segmentation,
    params: &CycleParams,
    positions: &ndarray::Array3<f64>,
) -> Result<CycleReport> {
    crate::fk::check_positions(clip, positions)?;
    segment_at(clip, mode, params, Some(positions))
}

fn segment_at(
    clip: &Clip,
    mode: Segmentation,
    params: &CycleParams,
    positions: Option<&ndarray::Array3<f64>>,
) -> Result<CycleReport> {
    params.check()?;
    if clip.frames() == 0 {
        return Err(MocapError::TooFewFrames {
            what: "segmentation",
            need: 1,
            got: 0,
        });
    }
    let whole = || CycleReport {
        cycles: vec![Cycle {
            start: 0,
            end: clip.frames(),
        }],
        whole_clip: true,
        strikes: Vec::new(),
        method: CycleMethod::Whole,
        dropped: Vec::new(),
    };
    if mode == Segmentation::Whole {
        return Ok(whole());
    }
    let mut report = detect::detect(clip, params, positions)?;
    if report.cycles.is_empty() && mode == Segmentation::Auto {
        let w = whole();
        report.cycles = w.cycles;
        report.whole_clip = true;
    }
    Ok(report)
}
