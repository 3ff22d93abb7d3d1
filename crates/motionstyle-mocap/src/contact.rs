//! Foot contacts, and planting the feet of an edited motion on them (footskate cleanup by the root alone).
//!
//! [`foot_contacts`] marks the frames where each foot is on the floor: low (within a fraction of its own height
//! range above its lowest height) and still (its horizontal speed a small fraction of its swing speed), with
//! one-frame gaps closed and runs shorter than three frames dropped.
//!
//! [`plant_feet`] moves the body so that feet in contact stop sliding: between two frames where a foot is in
//! contact at both, the body's horizontal step is corrected by the opposite of the foot's horizontal step
//! (averaged over the feet in contact), so planted feet stay where they landed and the body's speed follows its
//! legs; its height is corrected so that a foot in contact sits at a target height (the height the foot had in
//! the motion the contacts came from), the correction interpolated across the frames without contact and
//! smoothed. Each foot's pull ramps in and out over a few frames and the horizontal correction is lightly
//! low-passed, trading a little slide for much less jerk where contacts start and end. Only the translation channels of one joint change, never a rotation, so the pose is untouched; this
//! is the root-only part of Kovar, Schreiner & Gleicher's footskate cleanup (SCA 2002), without leg IK.

use serde::{Deserialize, Serialize};

use crate::cycles::names;
use crate::fk::ForwardKinematics;
use crate::rotation::{IDENTITY3, Mat3, mat_vec, transpose};
use crate::{ChannelKind, Clip, MocapError, Result};

/// Parameters of [`foot_contacts`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactParams {
    left_foot: Option<String>,
    right_foot: Option<String>,
    up_axis: usize,
    pub(crate) height_fraction: f64,
    speed_fraction: f64,
}

impl Default for ContactParams {
    fn default() -> Self {
        Self {
            left_foot: None,
            right_foot: None,
            up_axis: 1,
            height_fraction: 0.2,
            speed_fraction: 0.2,
        }
    }
}

impl ContactParams {
    /// The defaults (see each setter).
    pub fn new() -> Self {
        Self::default()
    }

    /// The left foot joint, exactly as named in the file. Default: found from the name, as for gait cycles.
    pub fn left_foot(mut self, name: impl Into<String>) -> Self {
        self.left_foot = Some(name.into());
        self
    }

    /// The right foot joint. Default: found from the name (`Foot_R`, `RightFoot`, `rfoot`, `RightAnkle`, ...).
    pub fn right_foot(mut self, name: impl Into<String>) -> Self {
        self.right_foot = Some(name.into());
        self
    }

    /// The vertical axis of the world frame, 0 = X, 1 = Y, 2 = Z. Default 1.
    pub fn up_axis(mut self, axis: usize) -> Self {
        self.up_axis = axis;
        self
    }

    /// A foot is low while at most this fraction of its height range above its lowest height. Default 0.2.
    pub fn height_fraction(mut self, fraction: f64) -> Self {
        self.height_fraction = fraction;
        self
    }

    /// A foot is still while its horizontal speed is at most this fraction of its swing speed (the 95th
    /// percentile of its speed over the clip). Default 0.2; `f64::INFINITY` leaves speed out (low is enough).
    pub fn speed_fraction(mut self, fraction: f64) -> Self {
        self.speed_fraction = fraction;
        self
    }

    /// The vertical axis.
    pub fn up(&self) -> usize {
        self.up_axis
    }

    /// The left and right foot joints of `skeleton`.
    pub(crate) fn feet(&self, skeleton: &crate::Skeleton) -> Result<[usize; 2]> {
        Ok([
            names::left_foot(skeleton, self.left_foot.as_deref())?,
            names::right_foot(skeleton, self.right_foot.as_deref())?,
        ])
    }

    pub(crate) fn check(&self) -> Result<()> {
        if self.up_axis > 2 {
            return Err(MocapError::InvalidParameter {
                name: "up_axis",
                reason: format!("must be 0, 1 or 2, got {}", self.up_axis),
            });
        }
        if !(self.height_fraction > 0.0 && self.height_fraction < 1.0) {
            return Err(MocapError::InvalidParameter {
                name: "height_fraction",
                reason: format!("must be in (0, 1), got {}", self.height_fraction),
            });
        }
        if self.speed_fraction.is_nan() || self.speed_fraction <= 0.0 {
            return Err(MocapError::InvalidParameter {
                name: "speed_fraction",
                reason: format!("must be positive, got {}", self.speed_fraction),
            });
        }
        Ok(())
    }
}

/// Contacts of the two feet, frame by frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FootContacts {
    /// Joint indices of the left and right foot.
    pub feet: [usize; 2],
    /// Per foot, per frame: in contact.
    pub contact: [Vec<bool>; 2],
    /// Per foot, per frame: the foot joint's height.
    pub height: [Vec<f64>; 2],
}

impl FootContacts {
    /// Frames covered.
    pub fn frames(&self) -> usize {
        self.contact[0].len()
    }

    /// The contacts at other frames: frame `t` of the result is frame `round(source[t])` of these (clamped), e.g.
    /// after resampling a motion in time.
    pub fn remap(&self, source: &[f64]) -> FootContacts {
        let last = self.frames().saturating_sub(1);
        let at = |x: f64| (x.round().max(0.0) as usize).min(last);
        FootContacts {
            feet: self.feet,
            contact: [0, 1].map(|f| source.iter().map(|&x| self.contact[f][at(x)]).collect()),
            height: [0, 1].map(|f| source.iter().map(|&x| self.height[f][at(x)]).collect()),
        }
    }
}

/// The frames where each foot of `clip` is on the floor (see the module documentation).
///
/// # Errors
/// [`MocapError::TooFewFrames`] for fewer than 3 frames; [`MocapError::InvalidParameter`] for bad parameters
/// or no joint that looks like a left or right foot; [`MocapError::UnknownJoint`] when a named foot is not in the skeleton.
pub fn foot_contacts(clip: &Clip, params: &ContactParams) -> Result<FootContacts> {
    let feet = checked_feet(clip, params)?;
    let pos = ForwardKinematics::without_names(clip.skeleton()).positions(clip.motion())?;
    Ok(contacts_from_positions(
        &pos,
        feet,
        params,
        1.0 / clip.frame_time(),
    ))
}

/// [`foot_contacts`] with the clip's world positions already computed ([`ForwardKinematics::positions`] of its
/// motion: frames × points × 3), for a caller that needs them too (a translation segments its input with the
/// same positions). The result is the same as [`foot_contacts`]'s, to the bit.
///
/// # Errors
/// As [`foot_contacts`]; [`MocapError::InvalidParameter`] (`positions`) when `positions` does not have that shape.
pub fn foot_contacts_with_positions(
    clip: &Clip,
    params: &ContactParams,
    positions: &ndarray::Array3<f64>,
) -> Result<FootContacts> {
    let feet = checked_feet(clip, params)?;
    crate::fk::check_positions(clip, positions)?;
    Ok(contacts_from_positions(
        positions,
        feet,
        params,
        1.0 / clip.frame_time(),
    ))
}

/// The checks of [`foot_contacts`] (parameters, at least 3 frames), and the feet.
fn checked_feet(clip: &Clip, params: &ContactParams) -> Result<[usize; 2]> {
    params.check()?;
    let n = clip.frames();
    if n < 3 {
        return Err(MocapError::TooFewFrames {
            what: "foot contacts",
            need: 3,
            got: n,
        });
    }
    params.feet(clip.skeleton())
}

/// [`foot_contacts`] from world positions already computed (frames × points × 3, as
/// [`ForwardKinematics::positions`] gives them), for callers that need the positions too. `params` must be valid and
/// `pos` must have at least one frame.
pub(crate) fn contacts_from_positions(
    pos: &ndarray::Array3<f64>,
    feet: [usize; 2],
    params: &ContactParams,
    fps: f64,
) -> FootContacts {
    let n = pos.shape()[0];
    let up = params.up_axis;
    let per_foot = |f: usize| {
        let height: Vec<f64> = (0..n).map(|t| pos[[t, feet[f], up]]).collect();
        let speed: Vec<f64> = (0..n)
            .map(|t| {
                let (a, b) = (t.saturating_sub(1), (t + 1).min(n - 1));
                let d2: f64 = (0..3)
                    .filter(|&ax| ax != up)
                    .map(|ax| (pos[[b, feet[f], ax]] - pos[[a, feet[f], ax]]).powi(2))
                    .sum();
                d2.sqrt() * fps / (b - a) as f64
            })
            .collect();
        let still = (params.speed_fraction, speed.as_slice());
        let raw = low_mask(&height, params.height_fraction, Some(still));
        (clean_runs(raw), height)
    };
    let (c0, h0) = per_foot(0);
    let (c1, h1) = per_foot(1);
    FootContacts {
        feet,
        contact: [c0, c1],
        height: [h0, h1],
    }
}

/// `clip` with the translation channels of `joint` corrected so that the feet in `contacts` stay planted (see
/// the module documentation). `contacts` must cover the clip's frames; its heights are the targets. With
/// `also_low`, a foot is also planted wherever it is, in `clip` itself, within that fraction of its height range
/// above its lowest height (an edited motion's own foot-floor contacts, beside those it inherited), its target
/// height then `contacts`' height at that frame.
///
/// # Errors
/// [`MocapError::InvalidParameter`] when `contacts` covers another number of frames, or when `joint` lacks a
/// position channel along an axis the correction needs (its parent's frame may turn a world axis onto any of
/// its own).
pub fn plant_feet(
    clip: &Clip,
    joint: usize,
    contacts: &FootContacts,
    up_axis: usize,
    also_low: Option<f64>,
) -> Result<Clip> {
    let n = clip.frames();
    if contacts.frames() != n {
        return Err(MocapError::InvalidParameter {
            name: "contacts",
            reason: format!("cover {} frames, the clip has {n}", contacts.frames()),
        });
    }
    let sk = clip.skeleton();
    if joint >= sk.len() {
        return Err(MocapError::InvalidParameter {
            name: "joint",
            reason: format!(
                "index {joint} is outside the skeleton's {} joints",
                sk.len()
            ),
        });
    }
    if let Some(&j) = contacts.feet.iter().find(|&&j| j >= sk.len()) {
        return Err(MocapError::InvalidParameter {
            name: "contacts",
            reason: format!(
                "foot joint {j} is outside the skeleton's {} joints",
                sk.len()
            ),
        });
    }
    let (feet_at, parent_rot) = feet_and_parent_rotation(clip, contacts.feet, joint)?;

    let mut contacts = contacts.clone();
    if let Some(fraction) = also_low {
        for (f, contact) in contacts.contact.iter_mut().enumerate() {
            let height: Vec<f64> = feet_at.iter().map(|p| p[f][up_axis]).collect();
            let low = clean_runs(low_mask(&height, fraction, None));
            contact.iter_mut().zip(low).for_each(|(c, l)| *c |= l);
        }
    }

    // Horizontal: planted feet do not move. Each foot's pull ramps in and out over a few frames around its
    // contacts, so the body does not jerk when a foot lands or lifts.
    let weight = [0, 1].map(|f| {
        let on: Vec<f64> = contacts.contact[f]
            .iter()
            .map(|&c| f64::from(u8::from(c)))
            .collect();
        smooth(&on, RAMP)
    });
    let mut shift = vec![[0.0; 3]; n];
    for t in 1..n {
        shift[t] = shift[t - 1];
        let w = [0, 1].map(|f| weight[f][t].min(weight[f][t - 1]));
        let total = w[0] + w[1];
        if total <= 0.0 {
            continue;
        }
        for ax in (0..3).filter(|&a| a != up_axis) {
            let step: f64 = (0..2)
                .map(|f| w[f] * (feet_at[t][f][ax] - feet_at[t - 1][f][ax]))
                .sum::<f64>()
                / total.max(1.0);
            shift[t][ax] -= step;
        }
    }
    // Vertical: feet in contact at their target height.
    let lift: Vec<Option<f64>> = (0..n)
        .map(|t| {
            let on: Vec<usize> = (0..2).filter(|&f| contacts.contact[f][t]).collect();
            (!on.is_empty()).then(|| {
                on.iter()
                    .map(|&f| contacts.height[f][t] - feet_at[t][f][up_axis])
                    .sum::<f64>()
                    / on.len() as f64
            })
        })
        .collect();
    let lift = smooth(&fill_gaps(&lift), RAMP);
    for (s, l) in shift.iter_mut().zip(&lift) {
        s[up_axis] = *l;
    }
    // The horizontal correction bends where contacts start and end; a light low-pass (two passes of a
    // three-frame mean) rounds those corners, trading a little slide for much less jerk.
    for ax in (0..3).filter(|&a| a != up_axis) {
        let col: Vec<f64> = shift.iter().map(|s| s[ax]).collect();
        for (s, v) in shift.iter_mut().zip(smooth(&smooth(&col, 1), 1)) {
            s[ax] = v;
        }
    }

    shift_joint(clip, joint, &shift, &parent_rot)
}

/// The world positions of the two feet at one frame.
type FeetAt = [[f64; 3]; 2];

/// The world positions of the two `feet` joints and the world rotation of `joint`'s parent (the identity for a
/// root) at every frame of `clip`, each the full forward-kinematics pass's to the bit, computed for blocks of
/// frames at once.
fn feet_and_parent_rotation(
    clip: &Clip,
    feet: [usize; 2],
    joint: usize,
) -> Result<(Vec<FeetAt>, Vec<Mat3>)> {
    let sk = clip.skeleton();
    let parent = sk.joint(joint).parent;
    let joints: Vec<usize> = feet.into_iter().chain(parent).collect();
    let at = ForwardKinematics::without_names(sk).transforms_of(clip.motion(), &joints)?;
    let per_frame = at.chunks_exact(joints.len());
    let feet_at = per_frame.clone().map(|t| [t[0].1, t[1].1]).collect();
    let parent_rot = match parent {
        Some(_) => per_frame.map(|t| t[2].0).collect(),
        None => vec![IDENTITY3; clip.frames()],
    };
    Ok((feet_at, parent_rot))
}

/// `clip` with each frame's world-space `shift` added to `joint`'s position, through its parent's rotation
/// (`parent_rot`, one per frame) into the joint's own channels.
fn shift_joint(clip: &Clip, joint: usize, shift: &[[f64; 3]], parent_rot: &[Mat3]) -> Result<Clip> {
    let sk = clip.skeleton();
    let n = clip.frames();
    let columns = [
        ChannelKind::XPosition,
        ChannelKind::YPosition,
        ChannelKind::ZPosition,
    ]
    .map(|k| sk.column(joint, k));
    let mut motion = clip.motion().to_owned();
    for t in 0..n {
        let local = mat_vec(&transpose(&parent_rot[t]), shift[t]);
        for (ax, v) in local.iter().enumerate() {
            match columns[ax] {
                Some(c) => motion[[t, c]] += v,
                None if v.abs() > 1e-9 => {
                    return Err(MocapError::InvalidParameter {
                        name: "joint",
                        reason: format!(
                            "`{}` has no {} channel to move the body with",
                            sk.joint(joint).name,
                            ["Xposition", "Yposition", "Zposition"][ax]
                        ),
                    });
                }
                None => {}
            }
        }
    }
    clip.with_motion(motion)
}

/// `clip` with the body (`joint`'s translation) lifted, by one height for the whole clip, just enough that
/// none of the `feet` goes below its `floor` height along `up_axis` (a translated walk judged against its
/// input's floor, [`crate::analysis::FloorLevels`]). One height, not a lift frame by frame: a frame-local lift
/// flattens a foot's height minimum at its strikes and moves the gait cycles found in the result (on Bandai
/// dataset-2 it moved the youthful translations' distance ratio from 0.278 to 0.326), while a constant one
/// leaves every relative height, hence contacts and cycles, as they were. The price: feet that were at the
/// floor hover by the lift. A clip already above its floor is returned unchanged.
///
/// # Errors
/// [`MocapError::InvalidParameter`] for a joint or foot index outside the skeleton, a non-finite floor, or a
/// `joint` without the position channel the lift needs.
pub fn keep_above_floor(
    clip: &Clip,
    joint: usize,
    feet: [usize; 2],
    floor: [f64; 2],
    up_axis: usize,
) -> Result<Clip> {
    let sk = clip.skeleton();
    let n = clip.frames();
    for (name, j) in [("joint", joint), ("feet", feet[0]), ("feet", feet[1])] {
        if j >= sk.len() {
            return Err(MocapError::InvalidParameter {
                name,
                reason: format!("index {j} is outside the skeleton's {} joints", sk.len()),
            });
        }
    }
    if !floor.iter().all(|f| f.is_finite()) || up_axis > 2 {
        return Err(MocapError::InvalidParameter {
            name: "floor",
            reason: format!("heights {floor:?} along axis {up_axis} are not a floor"),
        });
    }
    let (feet_at, parent_rot) = feet_and_parent_rotation(clip, feet, joint)?;
    let depth: Vec<f64> = feet_at
        .iter()
        .map(|at| {
            (0..2)
                .map(|f| floor[f] - at[f][up_axis])
                .fold(0.0, f64::max)
        })
        .collect();
    if depth.iter().all(|&d| d <= 0.0) {
        return Ok(clip.clone());
    }
    let lift = depth.iter().copied().fold(0.0, f64::max);
    let mut one = [0.0; 3];
    one[up_axis] = lift;
    let shift = vec![one; n];

    shift_joint(clip, joint, &shift, &parent_rot)
}

/// Half-width, in frames, of the ramps in and out of a contact.
const RAMP: usize = 2;

/// Frames where `height` is within `fraction` of its range (2nd to 98th percentile) above its low end and, with
/// `still = (fraction, speed)`, the speed is at most that fraction of its 95th percentile.
pub(crate) fn low_mask(height: &[f64], fraction: f64, still: Option<(f64, &[f64])>) -> Vec<bool> {
    let (low, high) = (percentile(height, 0.02), percentile(height, 0.98));
    let limit = still.map(|(f, speed)| (f * percentile(speed, 0.95), speed));
    (0..height.len())
        .map(|t| {
            height[t] <= low + fraction * (high - low)
                && limit.is_none_or(|(max, speed)| speed[t] <= max)
        })
        .collect()
}

fn percentile(x: &[f64], q: f64) -> f64 {
    let mut v = x.to_vec();
    v.sort_by(f64::total_cmp);
    v[(q * (v.len() - 1) as f64).round() as usize]
}

/// Closes one-frame gaps, then drops runs shorter than three frames.
fn clean_runs(mut c: Vec<bool>) -> Vec<bool> {
    let n = c.len();
    for t in 1..n.saturating_sub(1) {
        if !c[t] && c[t - 1] && c[t + 1] {
            c[t] = true;
        }
    }
    let mut t = 0;
    while t < n {
        if !c[t] {
            t += 1;
            continue;
        }
        let start = t;
        while t < n && c[t] {
            t += 1;
        }
        if t - start < 3 {
            c[start..t].iter_mut().for_each(|v| *v = false);
        }
    }
    c
}

/// Missing values linearly interpolated between their known neighbours (held at the ends); all zero when none
/// is known.
fn fill_gaps(x: &[Option<f64>]) -> Vec<f64> {
    let known: Vec<(usize, f64)> = x
        .iter()
        .enumerate()
        .filter_map(|(t, v)| v.map(|v| (t, v)))
        .collect();
    if known.is_empty() {
        return vec![0.0; x.len()];
    }
    let mut out = Vec::with_capacity(x.len());
    let mut k = 0;
    for t in 0..x.len() {
        while k + 1 < known.len() && known[k + 1].0 <= t {
            k += 1;
        }
        let (t0, v0) = known[k];
        let value = if t <= t0 || k + 1 == known.len() {
            v0
        } else {
            let (t1, v1) = known[k + 1];
            v0 + (v1 - v0) * (t - t0) as f64 / (t1 - t0) as f64
        };
        out.push(value);
    }
    out
}

fn smooth(x: &[f64], half: usize) -> Vec<f64> {
    let n = x.len();
    (0..n)
        .map(|t| {
            let (a, b) = (t.saturating_sub(half), (t + half + 1).min(n));
            x[a..b].iter().sum::<f64>() / (b - a) as f64
        })
        .collect()
}
