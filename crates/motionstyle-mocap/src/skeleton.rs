//! Skeletons, channels and clips: the data model every other module works on.

use std::ops::Range;

use ndarray::{Array2, ArrayView1, ArrayView2, ArrayViewMut2, s};
use serde::{Deserialize, Serialize};

use crate::rotation::EulerOrder;
use crate::{MocapError, Result};

/// What one channel (one column of the motion matrix) animates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum ChannelKind {
    /// Translation along x, in the file's length unit.
    XPosition,
    /// Translation along y.
    YPosition,
    /// Translation along z.
    ZPosition,
    /// Rotation about x, in degrees.
    XRotation,
    /// Rotation about y, in degrees.
    YRotation,
    /// Rotation about z, in degrees.
    ZRotation,
}

impl ChannelKind {
    /// All six kinds, positions first.
    pub const ALL: [ChannelKind; 6] = [
        ChannelKind::XPosition,
        ChannelKind::YPosition,
        ChannelKind::ZPosition,
        ChannelKind::XRotation,
        ChannelKind::YRotation,
        ChannelKind::ZRotation,
    ];

    /// True for the three rotation kinds.
    pub fn is_rotation(self) -> bool {
        matches!(self, Self::XRotation | Self::YRotation | Self::ZRotation)
    }

    /// True for the three position kinds.
    pub fn is_position(self) -> bool {
        !self.is_rotation()
    }

    /// The axis: 0 for x, 1 for y, 2 for z.
    pub fn axis(self) -> usize {
        match self {
            Self::XPosition | Self::XRotation => 0,
            Self::YPosition | Self::YRotation => 1,
            Self::ZPosition | Self::ZRotation => 2,
        }
    }

    /// The name BVH writers use (`Xposition`, `Zrotation`, ...).
    pub fn bvh_name(self) -> &'static str {
        match self {
            Self::XPosition => "Xposition",
            Self::YPosition => "Yposition",
            Self::ZPosition => "Zposition",
            Self::XRotation => "Xrotation",
            Self::YRotation => "Yrotation",
            Self::ZRotation => "Zrotation",
        }
    }

    /// Parses a BVH channel name, ignoring ASCII case (`Xposition`, `XPOSITION`, `xrotation`).
    pub fn from_bvh_name(name: &str) -> Option<Self> {
        Self::ALL
            .into_iter()
            .find(|k| k.bvh_name().eq_ignore_ascii_case(name))
    }
}

/// The address of one column: which joint, which kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Channel {
    /// Index of the joint in [`Skeleton::joints`].
    pub joint: usize,
    /// What the channel animates.
    pub kind: ChannelKind,
}

/// One joint of a skeleton.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Joint {
    /// The name, exactly as in the source file (it may contain spaces or ':').
    pub name: String,
    /// Index of the parent joint; `None` for the root.
    pub parent: Option<usize>,
    /// Rest offset from the parent, in the file's length unit.
    pub offset: [f64; 3],
    /// The joint's channels, in the order the file lists them (and the order of its columns).
    pub channels: Vec<ChannelKind>,
    /// Offset of the `End Site` below this joint, when the file has one.
    pub end_site: Option<[f64; 3]>,
}

impl Joint {
    /// The Euler order given by the order of the joint's rotation channels, or `None` when the joint does not
    /// have exactly one channel for each of x, y and z rotation.
    pub fn rotation_order(&self) -> Option<EulerOrder> {
        let axes: Vec<usize> = self
            .channels
            .iter()
            .filter(|k| k.is_rotation())
            .map(|k| k.axis())
            .collect();
        match axes.as_slice() {
            &[a, b, c] => EulerOrder::from_axes([a, b, c]),
            _ => None,
        }
    }
}

/// A joint hierarchy with per-joint channel lists.
///
/// Joints are stored in file order: the root first, every parent before its children. Column `c` of a motion
/// matrix belongs to the joint whose [`Skeleton::channel_range`] contains `c`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "Vec<Joint>", into = "Vec<Joint>")]
pub struct Skeleton {
    /// Shared: a clip, an encoder and every clip cut from a take hold the same skeleton, and a clone is a count.
    inner: std::sync::Arc<SkeletonData>,
}

/// What a [`Skeleton`] is (it never changes once built).
#[derive(Debug, PartialEq)]
struct SkeletonData {
    joints: Vec<Joint>,
    first_channel: Vec<usize>,
    num_channels: usize,
    /// Children of every joint, in index order, as one list: joint `j`'s are
    /// `child_list[child_start[j]..child_start[j + 1]]`. Built once, so that walking a tree costs its size rather
    /// than a scan of all joints per joint (issue 14: 100 000-joint chains).
    child_start: Vec<usize>,
    child_list: Vec<usize>,
}

impl Skeleton {
    /// Builds a skeleton from joints in hierarchy order.
    ///
    /// # Errors
    /// [`MocapError::InvalidParameter`] when there is no joint, when joint 0 has a parent, when any other joint's
    /// parent is not an earlier joint, when two joints share a name, or when a joint lists a channel twice.
    pub fn new(joints: Vec<Joint>) -> Result<Self> {
        let invalid = |reason: String| MocapError::InvalidParameter {
            name: "joints",
            reason,
        };
        if joints.is_empty() {
            return Err(invalid("a skeleton needs at least one joint".into()));
        }
        let mut names = std::collections::HashSet::with_capacity(joints.len());
        for (i, j) in joints.iter().enumerate() {
            match (i, j.parent) {
                (0, Some(_)) => {
                    return Err(invalid(format!("root joint `{}` has a parent", j.name)));
                }
                (0, None) => {}
                (_, None) => {
                    return Err(invalid(format!(
                        "joint `{}` has no parent but is not the root",
                        j.name
                    )));
                }
                (_, Some(p)) if p >= i => {
                    return Err(invalid(format!(
                        "joint `{}` (index {i}) has parent index {p}, which does not come before it",
                        j.name
                    )));
                }
                _ => {}
            }
            if !names.insert(j.name.as_str()) {
                return Err(invalid(format!("joint name `{}` is used twice", j.name)));
            }
            for (a, k) in j.channels.iter().enumerate() {
                if j.channels[..a].contains(k) {
                    return Err(invalid(format!(
                        "joint `{}` lists channel {} twice",
                        j.name,
                        k.bvh_name()
                    )));
                }
            }
            if j.offset.iter().any(|v| !v.is_finite()) {
                return Err(invalid(format!(
                    "joint `{}` has a non-finite offset",
                    j.name
                )));
            }
        }
        let mut first_channel = Vec::with_capacity(joints.len());
        let mut n = 0;
        for j in &joints {
            first_channel.push(n);
            n += j.channels.len();
        }
        // Counting sort of the joints by parent: the children of each joint, in index order, in two passes.
        let mut child_start = vec![0; joints.len() + 1];
        for p in joints.iter().filter_map(|j| j.parent) {
            child_start[p + 1] += 1;
        }
        for j in 0..joints.len() {
            child_start[j + 1] += child_start[j];
        }
        let mut next = child_start.clone();
        let mut child_list = vec![0; joints.len().saturating_sub(1)];
        for (i, p) in joints
            .iter()
            .enumerate()
            .filter_map(|(i, j)| Some((i, j.parent?)))
        {
            child_list[next[p]] = i;
            next[p] += 1;
        }
        Ok(Self {
            inner: std::sync::Arc::new(SkeletonData {
                joints,
                first_channel,
                num_channels: n,
                child_start,
                child_list,
            }),
        })
    }

    /// The joints, root first.
    pub fn joints(&self) -> &[Joint] {
        &self.inner.joints
    }

    /// Joint `index`.
    ///
    /// # Panics
    /// If `index >= self.len()`.
    pub fn joint(&self, index: usize) -> &Joint {
        &self.inner.joints[index]
    }

    /// Number of joints.
    pub fn len(&self) -> usize {
        self.inner.joints.len()
    }

    /// Always false: a skeleton has at least one joint.
    pub fn is_empty(&self) -> bool {
        self.inner.joints.is_empty()
    }

    /// Index of the joint with this exact name.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.inner.joints.iter().position(|j| j.name == name)
    }

    /// Index of the joint with this exact name, or [`MocapError::UnknownJoint`].
    ///
    /// # Errors
    /// When no joint has that name.
    pub fn require(&self, name: &str) -> Result<usize> {
        self.find(name)
            .ok_or_else(|| MocapError::UnknownJoint(name.to_owned()))
    }

    /// Indices of the children of joint `index`, in order (none for an index past the last joint). Costs the
    /// number of children, not a scan of the skeleton.
    pub fn children(&self, index: usize) -> impl Iterator<Item = usize> + '_ {
        let end = index
            .checked_add(1)
            .and_then(|k| self.inner.child_start.get(k));
        let range = match (self.inner.child_start.get(index), end) {
            (Some(&a), Some(&b)) => a..b,
            _ => 0..0,
        };
        self.inner.child_list[range].iter().copied()
    }

    /// Total number of channels (columns of a motion matrix).
    pub fn num_channels(&self) -> usize {
        self.inner.num_channels
    }

    /// The columns that belong to joint `index`.
    ///
    /// # Panics
    /// If `index >= self.len()`.
    pub fn channel_range(&self, index: usize) -> Range<usize> {
        let start = self.inner.first_channel[index];
        start..start + self.inner.joints[index].channels.len()
    }

    /// The columns of joint `index`'s rotation channels, in listed order.
    ///
    /// # Panics
    /// If `index >= self.len()`.
    pub fn rotation_columns(&self, index: usize) -> Vec<usize> {
        self.channel_range(index)
            .zip(&self.inner.joints[index].channels)
            .filter(|(_, k)| k.is_rotation())
            .map(|(c, _)| c)
            .collect()
    }

    /// The column of channel `kind` of joint `index`, if the joint has it.
    pub fn column(&self, index: usize, kind: ChannelKind) -> Option<usize> {
        let j = self.inner.joints.get(index)?;
        j.channels
            .iter()
            .position(|&k| k == kind)
            .map(|p| self.inner.first_channel[index] + p)
    }

    /// Every channel in column order.
    pub fn channels(&self) -> impl Iterator<Item = Channel> + '_ {
        self.inner.joints.iter().enumerate().flat_map(|(i, j)| {
            j.channels
                .iter()
                .map(move |&kind| Channel { joint: i, kind })
        })
    }

    /// `joint.Kind` names of every column, e.g. `Hips.Zrotation`.
    pub fn channel_names(&self) -> Vec<String> {
        self.channels()
            .map(|c| format!("{}.{}", self.inner.joints[c.joint].name, c.kind.bvh_name()))
            .collect()
    }

    /// True when `other` has the same joints (names, parents) and the same channels in the same order; offsets may
    /// differ (actors of different size share a layout).
    pub fn same_layout(&self, other: &Skeleton) -> bool {
        if std::sync::Arc::ptr_eq(&self.inner, &other.inner) {
            return true;
        }
        self.inner.joints.len() == other.inner.joints.len()
            && self
                .inner
                .joints
                .iter()
                .zip(&other.inner.joints)
                .all(|(a, b)| a.name == b.name && a.parent == b.parent && a.channels == b.channels)
    }
}

impl TryFrom<Vec<Joint>> for Skeleton {
    type Error = MocapError;
    fn try_from(joints: Vec<Joint>) -> Result<Self> {
        Self::new(joints)
    }
}

impl From<Skeleton> for Vec<Joint> {
    fn from(s: Skeleton) -> Self {
        std::sync::Arc::try_unwrap(s.inner)
            .map_or_else(|shared| shared.joints.clone(), |d| d.joints)
    }
}

/// The (frame, channel) of the first NaN or infinite value of `motion` (frames × channels), in row order.
///
/// One pass the compiler vectorises, then the offender's place only when there is one: the indexed search alone
/// was 8 % of retargeting a take.
pub(crate) fn first_non_finite(motion: ArrayView2<'_, f64>) -> Option<(usize, usize)> {
    let finite = match motion.as_slice() {
        Some(values) => all_finite(values),
        None => motion.iter().all(|v| v.is_finite()),
    };
    if finite {
        return None;
    }
    motion
        .indexed_iter()
        .find(|(_, v)| !v.is_finite())
        .map(|(at, _)| at)
}

/// Whether every value is finite. `v − v` is +0 for a finite `v` and NaN for an infinite or NaN one, and a NaN
/// stays NaN through sums: eight independent sums of those differences are one subtraction and one addition per
/// value in vector registers, where a test per value (its bits masked and compared, then the flags combined) was
/// about eight instructions.
#[allow(clippy::eq_op)] // `v − v` is the point: it is not 0 for an infinite or NaN `v`.
pub(crate) fn all_finite(values: &[f64]) -> bool {
    const LANES: usize = 8;
    let mut acc = [0.0_f64; LANES];
    let mut chunks = values.chunks_exact(LANES);
    for c in &mut chunks {
        for i in 0..LANES {
            acc[i] += c[i] - c[i];
        }
    }
    let rest = chunks.remainder().iter().fold(0.0, |s, v| s + (v - v));
    // Written as `== 0.0` (not `!is_nan`): the sums are +0 or NaN, never anything else.
    acc.iter().fold(rest, |s, v| s + v) == 0.0
}

/// A motion clip: a skeleton, the time between frames, and the motion matrix (rows = frames, columns = channels).
#[derive(Clone, Debug, PartialEq)]
pub struct Clip {
    skeleton: Skeleton,
    frame_time: f64,
    motion: Array2<f64>,
}

impl Clip {
    /// Builds a clip.
    ///
    /// `motion` has one row per frame and one column per channel of `skeleton`.
    ///
    /// # Errors
    /// [`MocapError::ChannelMismatch`] when the column count differs from the skeleton's channel count,
    /// [`MocapError::InvalidParameter`] when `frame_time` is not a positive finite number, and
    /// [`MocapError::NonFinite`] for the first NaN or infinite value.
    pub fn new(skeleton: Skeleton, frame_time: f64, motion: Array2<f64>) -> Result<Self> {
        if motion.ncols() != skeleton.num_channels() {
            return Err(MocapError::ChannelMismatch {
                expected: skeleton.num_channels(),
                got: motion.ncols(),
            });
        }
        if !(frame_time.is_finite() && frame_time > 0.0) {
            return Err(MocapError::InvalidParameter {
                name: "frame_time",
                reason: format!("must be a positive number of seconds, got {frame_time}"),
            });
        }
        if let Some((frame, channel)) = first_non_finite(motion.view()) {
            return Err(MocapError::NonFinite { frame, channel });
        }
        Ok(Self {
            skeleton,
            frame_time,
            motion,
        })
    }

    /// [`Clip::new`] for values known to be finite (decoded ones, checked as they were written): the other checks
    /// only.
    pub(crate) fn with_finite_values(
        skeleton: Skeleton,
        frame_time: f64,
        motion: Array2<f64>,
    ) -> Result<Self> {
        debug_assert!(first_non_finite(motion.view()).is_none());
        let empty = Self::new(skeleton, frame_time, Array2::zeros((0, motion.ncols())))?;
        Ok(Self { motion, ..empty })
    }

    /// The skeleton.
    pub fn skeleton(&self) -> &Skeleton {
        &self.skeleton
    }

    /// Seconds between frames.
    pub fn frame_time(&self) -> f64 {
        self.frame_time
    }

    /// Frames per second (`1 / frame_time`).
    pub fn fps(&self) -> f64 {
        1.0 / self.frame_time
    }

    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.motion.nrows()
    }

    /// Duration in seconds (`frames × frame_time`).
    pub fn duration(&self) -> f64 {
        self.frames() as f64 * self.frame_time
    }

    /// The motion matrix: rows = frames, columns = channels.
    pub fn motion(&self) -> ArrayView2<'_, f64> {
        self.motion.view()
    }

    /// Mutable motion matrix. Writing NaN into it is the caller's responsibility.
    pub fn motion_mut(&mut self) -> ArrayViewMut2<'_, f64> {
        self.motion.view_mut()
    }

    /// The values of channel `kind` of joint `name` over all frames.
    pub fn channel(&self, name: &str, kind: ChannelKind) -> Option<ArrayView1<'_, f64>> {
        let j = self.skeleton.find(name)?;
        let c = self.skeleton.column(j, kind)?;
        Some(self.motion.column(c))
    }

    /// The same skeleton and frame time with another motion matrix.
    ///
    /// # Errors
    /// As [`Clip::new`].
    pub fn with_motion(&self, motion: Array2<f64>) -> Result<Clip> {
        Clip::new(self.skeleton.clone(), self.frame_time, motion)
    }

    /// Frames `range` (end exclusive) as a new clip.
    ///
    /// # Errors
    /// [`MocapError::InvalidParameter`] when the range is empty or reaches past the last frame.
    pub fn slice_frames(&self, range: Range<usize>) -> Result<Clip> {
        if range.start >= range.end || range.end > self.frames() {
            return Err(MocapError::InvalidParameter {
                name: "range",
                reason: format!(
                    "frames {}..{} of a {}-frame clip",
                    range.start,
                    range.end,
                    self.frames()
                ),
            });
        }
        Ok(Clip {
            skeleton: self.skeleton.clone(),
            frame_time: self.frame_time,
            motion: self.motion.slice(s![range, ..]).to_owned(),
        })
    }

    /// Splits the clip into its parts.
    pub fn into_parts(self) -> (Skeleton, f64, Array2<f64>) {
        (self.skeleton, self.frame_time, self.motion)
    }
}

#[cfg(test)]
mod tests {
    use ndarray::Array2;

    use super::first_non_finite;

    /// Every offending value is found at its place, whatever the shape (chunks of eight and their remainder) and
    /// the layout; the extremes of the finite numbers pass.
    #[test]
    fn the_first_non_finite_value_is_found_wherever_it_is() {
        for (rows, cols) in [(1, 1), (1, 7), (3, 8), (5, 13), (9, 69)] {
            let mut m = Array2::from_shape_fn((rows, cols), |(r, c)| match (r + c) % 4 {
                0 => f64::MAX,
                1 => -f64::MAX,
                2 => f64::MIN_POSITIVE / 2.0,
                _ => (r * cols + c) as f64 - 40.0,
            });
            assert_eq!(first_non_finite(m.view()), None);
            assert_eq!(first_non_finite(m.t()), None);
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                for at in [(0, 0), (rows - 1, cols - 1), (rows / 2, cols / 2)] {
                    let kept = m[at];
                    m[at] = bad;
                    assert_eq!(first_non_finite(m.view()), Some(at), "{bad} at {at:?}");
                    assert_eq!(
                        first_non_finite(m.t()),
                        Some((at.1, at.0)),
                        "{bad} at {at:?}, transposed"
                    );
                    m[at] = kept;
                }
            }
            // Two offenders: the first in row order is named.
            m[(rows - 1, cols - 1)] = f64::NAN;
            m[(rows / 2, 0)] = f64::INFINITY;
            assert_eq!(first_non_finite(m.view()), Some((rows / 2, 0)));
        }
    }
}
