//! Edits of whole clips: dropping joints, changing the frame rate, unwrapping angles in time.
//!
//! All functions take a clip (rows = frames, columns = channels) and return a new one; nothing happens silently
//! (a frame-rate change is always an explicit [`resample`]).
//!
//! ```
//! use motionstyle_mocap::{bvh, edit};
//!
//! let text = "ROOT Hips {\nOFFSET 0 0 0\nCHANNELS 1 Yrotation\nJOINT Head {\nOFFSET 0 1 0\n\
//!             CHANNELS 1 Xrotation\n}\n}\nMOTION\nFrames: 2\nFrame Time: 0.5\n170 1\n-170 3\n";
//! let clip = bvh::parse(text, "two.bvh")?;
//! let body = edit::drop_joints(&clip, &["Head"])?;
//! assert_eq!(body.skeleton().len(), 1);
//! let fast = edit::resample(&body, 4.0)?; // 2 fps → 4 fps, same one-second duration
//! assert_eq!(fast.frames(), 4);
//! assert_eq!(fast.motion()[[1, 0]], 180.0); // 170° → -170° goes the short way, through 180°
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use ndarray::{Array2, ArrayView1, ArrayViewMut1, ArrayViewMut2, Axis};

use crate::rotation::EulerOrder;
use crate::{Clip, Joint, MocapError, Result, Skeleton};

/// Most frames [`resample`] will make: a guard against a mistyped rate, not a limit of the format.
pub const MAX_RESAMPLED_FRAMES: usize = 100_000_000;

/// `delta` shifted by a whole number of turns into [-180°, 180°).
fn wrap_degrees(delta: f64) -> f64 {
    delta - 360.0 * ((delta + 180.0) / 360.0).floor()
}

/// Unwraps angles (degrees) in place, in sequence order.
///
/// The first value is kept; each later one is shifted by a whole number of turns (360°) so that every
/// difference between consecutive outputs lies in [-180°, 180°). A joint turning through ±180° thus keeps
/// increasing (or decreasing) instead of jumping by 360°. Values whose neighbours are already closer than 180°
/// are left bit-for-bit unchanged. Works on any sequence of `&mut f64`, e.g. a column of a motion matrix:
/// see [`unwrap_degrees_column`] and [`unwrap_rotations`].
///
/// ```
/// let mut yaw = [170.0, -175.0, -160.0, 179.0];
/// motionstyle_mocap::edit::unwrap_degrees(&mut yaw);
/// assert_eq!(yaw, [170.0, 185.0, 200.0, 179.0]);
/// ```
pub fn unwrap_degrees(values: &mut [f64]) {
    unwrap_sequence(values.iter_mut());
}

/// [`unwrap_degrees`] on one column (or any 1-D view) of a matrix, in place.
pub fn unwrap_degrees_column(values: ArrayViewMut1<'_, f64>) {
    unwrap_sequence(values);
}

fn unwrap_sequence<'a>(values: impl IntoIterator<Item = &'a mut f64>) {
    let mut prev_in: Option<f64> = None;
    // Whole turns added so far; kept as a count so that unwrapped stretches stay exact.
    let mut turns = 0.0;
    for v in values {
        let raw = *v;
        if let Some(p) = prev_in {
            let delta = raw - p;
            turns -= ((delta + 180.0) / 360.0).floor();
        }
        if turns != 0.0 {
            *v = raw + 360.0 * turns;
        }
        prev_in = Some(raw);
    }
}

/// The clip with every rotation column unwrapped in time ([`unwrap_degrees`]); position columns unchanged.
pub fn unwrap_rotations(clip: &Clip) -> Clip {
    let mut out = clip.clone();
    let rotation: Vec<bool> = clip
        .skeleton()
        .channels()
        .map(|c| c.kind.is_rotation())
        .collect();
    for (col, is_rot) in out.motion_mut().axis_iter_mut(Axis(1)).zip(rotation) {
        if is_rot {
            unwrap_degrees_column(col);
        }
    }
    out
}

/// Rows of `block` (frames × channels of `skeleton`) moved onto the Euler branches that continue `previous` (the
/// frame before them) without a jump, in place; the rotations themselves are unchanged.
///
/// A joint with three rotation channels gets, frame by frame, whichever of its two Euler triples (each angle up
/// to 360°) is nearer the frame before; a joint with one or two rotation channels gets each angle moved by a
/// multiple of 360° to within ±180° of the frame before. For a motion decoded piece by piece (a stream), whose
/// pieces each start on their own branch. To continue many blocks of one skeleton, [`RotationContinuity`] makes
/// the plan once.
///
/// # Panics
/// If `previous` or `block` does not have one value per channel of `skeleton`.
pub fn continue_rotations(
    skeleton: &Skeleton,
    previous: ArrayView1<'_, f64>,
    block: ArrayViewMut2<'_, f64>,
) {
    RotationContinuity::new(skeleton).apply(previous, block);
}

/// [`continue_rotations`] planned once for a skeleton: which channels are three-axis joints' triples (moved
/// between Euler branches) and which are other rotation channels (moved by whole turns). Applying it to a block in
/// standard layout allocates nothing.
#[derive(Clone, Debug)]
pub struct RotationContinuity {
    channels: usize,
    triples: Vec<(EulerOrder, [usize; 3])>,
    singles: Vec<usize>,
}

impl RotationContinuity {
    /// The plan for `skeleton`.
    pub fn new(skeleton: &Skeleton) -> Self {
        let mut triples = Vec::new();
        let mut singles = Vec::new();
        for (j, joint) in skeleton.joints().iter().enumerate() {
            let columns = skeleton.rotation_columns(j);
            match (joint.rotation_order(), columns.as_slice()) {
                (Some(order), &[a, b, c]) => triples.push((order, [a, b, c])),
                (_, columns) => singles.extend_from_slice(columns),
            }
        }
        Self {
            channels: skeleton.num_channels(),
            triples,
            singles,
        }
    }

    /// As [`continue_rotations`] on the planned skeleton.
    ///
    /// # Panics
    /// If `previous` or `block` does not have one value per channel of the skeleton.
    pub fn apply(&self, previous: ArrayView1<'_, f64>, mut block: ArrayViewMut2<'_, f64>) {
        let n = self.channels;
        assert_eq!(previous.len(), n, "previous frame");
        assert_eq!(block.ncols(), n, "block");
        // The frames are walked in order, each continued from the one before.
        let step = |before: &[f64], row: &mut [f64]| {
            for &(order, [a, b, c]) in &self.triples {
                let prev = [before[a], before[b], before[c]];
                let cur = [row[a], row[b], row[c]];
                [row[a], row[b], row[c]] =
                    crate::pose::branch::continue_triple(order, prev, cur, true);
            }
            for &c in &self.singles {
                row[c] = before[c] + crate::rotation::wrap_deg(row[c] - before[c]);
            }
        };
        match (block.as_slice_mut(), previous.as_slice()) {
            // Each frame continues the one before it in place.
            (Some(values), Some(first)) if n > 0 => {
                for r in 0..values.len() / n {
                    let (done, rest) = values.split_at_mut(r * n);
                    let prev = if r == 0 { first } else { &done[(r - 1) * n..] };
                    step(prev, &mut rest[..n]);
                }
            }
            _ => {
                let mut before = previous.to_vec();
                let mut row = vec![0.0; n];
                for mut frame in block.rows_mut() {
                    for (v, &x) in row.iter_mut().zip(&frame) {
                        *v = x;
                    }
                    step(&before, &mut row);
                    for (x, &v) in frame.iter_mut().zip(&row) {
                        *x = v;
                    }
                    std::mem::swap(&mut before, &mut row);
                }
            }
        }
    }
}

/// Removes each named joint together with its whole subtree, and their columns.
///
/// A joint left without children and without an End Site gets, as its End Site, the offset of its first
/// dropped child, so that viewers still draw its bone with its length. Order and offsets of the kept joints are
/// unchanged; so are their motion values. Naming a joint twice, or a joint inside another dropped subtree, is
/// harmless.
///
/// # Errors
/// [`MocapError::UnknownJoint`] for a name the skeleton does not have, and [`MocapError::InvalidParameter`]
/// when asked to drop the root.
pub fn drop_joints(clip: &Clip, names: &[&str]) -> Result<Clip> {
    let skeleton = clip.skeleton();
    let mut dropped = vec![false; skeleton.len()];
    for name in names {
        let j = skeleton.require(name)?;
        if j == 0 {
            return Err(MocapError::InvalidParameter {
                name: "names",
                reason: format!("`{name}` is the root joint, which cannot be dropped"),
            });
        }
        dropped[j] = true;
    }
    // Parents come before children, so one forward pass spreads a drop down its subtree.
    for j in 1..skeleton.len() {
        if let Some(p) = skeleton.joint(j).parent {
            dropped[j] |= dropped[p];
        }
    }
    let mut new_index = vec![None; skeleton.len()];
    let mut joints: Vec<Joint> = Vec::new();
    let mut columns = Vec::new();
    for (j, joint) in skeleton.joints().iter().enumerate() {
        if dropped[j] {
            continue;
        }
        new_index[j] = Some(joints.len());
        let mut kept = joint.clone();
        kept.parent = joint.parent.and_then(|p| new_index[p]);
        joints.push(kept);
        columns.extend(skeleton.channel_range(j));
    }
    let mut still_has_children = vec![false; joints.len()];
    for p in joints.iter().filter_map(|k| k.parent) {
        still_has_children[p] = true;
    }
    for (j, joint) in skeleton.joints().iter().enumerate() {
        // Only the top of each dropped subtree matters: its parent is the kept joint that lost a child.
        let Some(parent) = joint.parent else { continue };
        let Some(p) = new_index[parent].filter(|_| dropped[j]) else {
            continue;
        };
        if !still_has_children[p] && joints[p].end_site.is_none() {
            joints[p].end_site = Some(joint.offset);
        }
    }
    let motion = clip.motion().select(Axis(1), &columns);
    Clip::new(Skeleton::new(joints)?, clip.frame_time(), motion)
}

/// Resamples the clip to `fps` frames per second, keeping its duration.
///
/// The duration `frames × frame_time` is kept: the result has `round(duration × fps)` frames (at least one
/// when the clip has any), new frame `j` samples time `j / fps`, and its frame time is `1 / fps`. Position
/// channels are interpolated linearly between the two nearest original frames; rotation channels too, but along
/// the shorter way round (as if unwrapped in time with [`unwrap_degrees`]), so 170° → -170° passes through 180°,
/// not 0°; their values stay on the branch of the earlier frame. **Last frame:** the original's last frame stands
/// for the whole final frame interval, so new frames that fall after its time repeat it (never extrapolated).
/// Times that fall on an original frame (within 10⁻⁹ of a frame) copy it exactly, so resampling to a rate the
/// clip already has returns the same values.
///
/// # Errors
/// [`MocapError::InvalidParameter`] when `fps` is not a positive finite number or the result would have more
/// than [`MAX_RESAMPLED_FRAMES`] frames.
pub fn resample(clip: &Clip, fps: f64) -> Result<Clip> {
    let invalid = |reason: String| MocapError::InvalidParameter {
        name: "fps",
        reason,
    };
    if !(fps.is_finite() && fps > 0.0) {
        return Err(invalid(format!(
            "must be a positive number of frames per second, got {fps}"
        )));
    }
    let n = clip.frames();
    let wanted = (clip.duration() * fps).round();
    // `fps` is finite and positive, so `wanted` is a number (possibly huge), never NaN.
    if wanted > MAX_RESAMPLED_FRAMES as f64 {
        return Err(invalid(format!(
            "{fps} fps would make {wanted} frames, more than {MAX_RESAMPLED_FRAMES}"
        )));
    }
    let frames = if n == 0 { 0 } else { (wanted as usize).max(1) };
    let frame_time = 1.0 / fps;
    let step = frame_time / clip.frame_time();
    let rotation: Vec<bool> = clip
        .skeleton()
        .channels()
        .map(|c| c.kind.is_rotation())
        .collect();
    let src = clip.motion();
    let mut out = Array2::zeros((frames, src.ncols()));
    for (j, mut row) in out.rows_mut().into_iter().enumerate() {
        let mut at = j as f64 * step;
        if (at - at.round()).abs() < 1e-9 {
            at = at.round();
        }
        let i0 = at.floor() as usize;
        let w = at - at.floor();
        if i0 + 1 >= n || w == 0.0 {
            row.assign(&src.row(i0.min(n - 1)));
            continue;
        }
        let (a, b) = (src.row(i0), src.row(i0 + 1));
        for (c, v) in row.iter_mut().enumerate() {
            let delta = b[c] - a[c];
            let delta = if rotation[c] {
                wrap_degrees(delta)
            } else {
                delta
            };
            *v = a[c] + w * delta;
        }
    }
    Clip::new(clip.skeleton().clone(), frame_time, out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ChannelKind;
    use ndarray::array;

    fn joint(name: &str, parent: Option<usize>, channels: Vec<ChannelKind>) -> Joint {
        Joint {
            name: name.into(),
            parent,
            offset: [0.0, 1.0, 0.0],
            channels,
            end_site: None,
        }
    }

    /// root(Xpos, Yrot) → spine(Zrot) → {arm(Xrot) → hand(Xrot), head(Yrot)}.
    fn clip() -> Clip {
        use ChannelKind::*;
        let mut hand = joint("hand", Some(2), vec![XRotation]);
        hand.end_site = Some([0.0, 0.5, 0.0]);
        let mut arm = joint("arm", Some(1), vec![XRotation]);
        arm.offset = [2.0, 0.0, 0.0];
        let sk = Skeleton::new(vec![
            joint("root", None, vec![XPosition, YRotation]),
            joint("spine", Some(0), vec![ZRotation]),
            arm,
            hand,
            joint("head", Some(1), vec![YRotation]),
        ])
        .unwrap();
        let m = array![
            [0.0, 170.0, 1.0, 2.0, 3.0, 4.0],
            [10.0, -170.0, 11.0, 12.0, 13.0, 14.0]
        ];
        Clip::new(sk, 0.5, m).unwrap()
    }

    #[test]
    fn unwrap_keeps_steps_below_half_a_turn() {
        let mut v = [179.0, -179.0, -90.0, 90.0, -179.0, 540.0];
        unwrap_degrees(&mut v);
        assert_eq!(v, [179.0, 181.0, 270.0, 90.0, 181.0, 180.0]);
        for w in v.windows(2) {
            assert!((-180.0..180.0).contains(&(w[1] - w[0])), "{w:?}");
        }
        let mut smooth = [0.1, 0.2, 1.0 / 3.0, -179.9];
        let before = smooth;
        unwrap_degrees(&mut smooth[..3]);
        assert_eq!(smooth, before);
        unwrap_degrees(&mut []);
    }

    #[test]
    fn unwrap_rotations_leaves_positions_alone() {
        let mut c = clip();
        c.motion_mut()[[1, 0]] = -1000.0;
        let u = unwrap_rotations(&c);
        assert_eq!(u.motion()[[1, 0]], -1000.0);
        assert_eq!(u.motion()[[1, 1]], 190.0);
    }

    #[test]
    fn dropping_a_joint_drops_its_subtree_and_columns() {
        let c = clip();
        let d = drop_joints(&c, &["arm"]).unwrap();
        let names: Vec<&str> = d
            .skeleton()
            .joints()
            .iter()
            .map(|j| j.name.as_str())
            .collect();
        assert_eq!(names, ["root", "spine", "head"]);
        assert_eq!(d.skeleton().joint(2).parent, Some(1));
        assert_eq!(
            d.motion(),
            array![[0.0, 170.0, 1.0, 4.0], [10.0, -170.0, 11.0, 14.0]]
        );
        // spine keeps head, so it gets no End Site.
        assert_eq!(d.skeleton().joint(1).end_site, None);
        let both = drop_joints(&c, &["arm", "head", "hand"]).unwrap();
        assert_eq!(both.skeleton().len(), 2);
        assert_eq!(both.skeleton().joint(1).end_site, Some([2.0, 0.0, 0.0]));
        assert_eq!(drop_joints(&c, &[]).unwrap(), c);
    }

    #[test]
    fn dropping_unknown_or_root_joints_fails() {
        assert!(
            matches!(drop_joints(&clip(), &["tail"]), Err(MocapError::UnknownJoint(n)) if n == "tail")
        );
        assert!(matches!(
            drop_joints(&clip(), &["root"]),
            Err(MocapError::InvalidParameter { name: "names", .. })
        ));
    }

    #[test]
    fn resampling_interpolates_the_short_way_and_keeps_duration() {
        let c = clip();
        let r = resample(&c, 4.0).unwrap();
        assert_eq!((r.frames(), r.frame_time()), (4, 0.25));
        assert_eq!(r.duration(), c.duration());
        assert_eq!(r.motion().row(0), c.motion().row(0));
        assert_eq!(r.motion()[[1, 0]], 5.0);
        assert_eq!(r.motion()[[1, 1]], 180.0);
        assert_eq!(r.motion()[[1, 2]], 6.0);
        assert_eq!(r.motion().row(2), c.motion().row(1));
        // After the last original frame: held, not extrapolated.
        assert_eq!(r.motion().row(3), c.motion().row(1));
    }

    #[test]
    fn resampling_to_the_same_rate_is_the_identity() {
        let c = clip();
        assert_eq!(resample(&c, 2.0).unwrap(), c);
        let slow = resample(&c, 1.0).unwrap();
        assert_eq!(slow.frames(), 1);
        assert_eq!(slow.motion().row(0), c.motion().row(0));
    }

    #[test]
    fn resampling_refuses_bad_rates() {
        for fps in [0.0, -1.0, f64::NAN, f64::INFINITY, 1e300] {
            assert!(
                matches!(
                    resample(&clip(), fps),
                    Err(MocapError::InvalidParameter { name: "fps", .. })
                ),
                "{fps}"
            );
        }
        let empty = clip().with_motion(Array2::zeros((0, 6))).unwrap();
        assert_eq!(resample(&empty, 10.0).unwrap().frames(), 0);
    }

    /// A block decoded on other branches continues the frame before it: a three-axis joint by Euler branch and
    /// whole turns as a continuous track would, a one-axis joint by whole turns; the same bits whatever the
    /// block's memory layout.
    #[test]
    fn continued_rotations_follow_the_frame_before_in_any_layout() {
        use crate::rotation::EulerOrder;
        use ChannelKind::*;
        use ndarray::ShapeBuilder;
        let sk = Skeleton::new(vec![
            joint(
                "root",
                None,
                vec![XPosition, ZRotation, XRotation, YRotation],
            ),
            joint("arm", Some(0), vec![XRotation]),
        ])
        .unwrap();
        let previous = array![5.0, 170.0, 10.0, -20.0, 179.0];
        // Frame 0: the alternative of (172, 12, -18) and the arm one turn off; frame 1 wraps past ±180°.
        let alt = crate::rotation::euler_alternative(EulerOrder::Zxy, [172.0, 12.0, -18.0]);
        let block = array![
            [6.0, alt[0], alt[1], alt[2], 181.0 - 360.0],
            [7.0, -176.0, 14.0, -16.0, -178.0],
        ];
        let mut expected = vec![
            [170.0, 10.0, -20.0],
            [alt[0], alt[1], alt[2]],
            [-176.0, 14.0, -16.0],
        ];
        crate::pose::branch::make_continuous(EulerOrder::Zxy, &mut expected, true);
        let mut rows = block.clone();
        continue_rotations(&sk, previous.view(), rows.view_mut());
        for r in 0..2 {
            assert_eq!(rows[[r, 0]], block[[r, 0]], "positions are left alone");
            for i in 0..3 {
                assert_eq!(rows[[r, 1 + i]].to_bits(), expected[r + 1][i].to_bits());
            }
        }
        assert!((rows[[0, 1]] - 172.0).abs() < 1e-9 && (rows[[1, 1]] - 184.0).abs() < 1e-9);
        assert_eq!(rows.column(4).to_vec(), vec![181.0, 182.0]);
        let mut columns = Array2::zeros(block.raw_dim().f());
        columns.assign(&block);
        continue_rotations(&sk, previous.view(), columns.view_mut());
        assert_eq!(columns, rows);
    }
}
