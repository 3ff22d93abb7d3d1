//! Forward kinematics: world positions of every joint and End Site, frame by frame.
//!
//! For each joint, the local transform is a translation followed by a rotation:
//! - translation: the joint's rest `offset`, except that a position channel **replaces** the offset's component
//!   along its axis. This is how Blender reads BVH and what real files mean: the Bandai files repeat every joint's
//!   offset in its position channels and keep the hips' absolute position there; adding the two would lift the
//!   walker by its hip height.
//! - rotation: the joint's rotation channels composed in the order they are listed, `R = R_first · R_second · …`
//!   (see [`crate::rotation`]); a joint with one or two rotation channels composes those it has.
//!
//! World transforms chain down the hierarchy: `p = p_parent + R_parent · t`, `R = R_parent · R_local`. An End
//! Site is a point at its offset in its joint's frame. Positions are in the file's length unit.
//!
//! The plan ([`ForwardKinematics::new`]) is built once per skeleton and reused for any number of frames.

use ndarray::{Array3, ArrayView1, ArrayView2, ArrayViewMut2};

use crate::retarget::{self as blocks, LANES, Lanes, Mat, Real, about, then_about};
use crate::rotation::{IDENTITY3, Mat3, mat_vec};
use crate::{MocapError, Result, Skeleton};

/// What a point of the forward-kinematics output is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PointKind {
    /// Joint `index` of the skeleton.
    Joint(usize),
    /// The End Site below joint `index`.
    EndSite(usize),
}

/// One output point: its kind, a name, and the point it hangs from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Point {
    /// The joint's name, or `<joint> End Site` for an End Site.
    pub name: String,
    /// Joint or End Site.
    pub kind: PointKind,
    /// The index (into [`ForwardKinematics::points`]) of the parent point; `None` for the root.
    pub parent: Option<usize>,
}

/// How to evaluate one joint of a skeleton: parent, rest offset, position and rotation columns (also the
/// retargeter's plan of a skeleton).
#[derive(Clone, Debug)]
pub(crate) struct JointPlan {
    pub(crate) parent: Option<usize>,
    pub(crate) offset: [f64; 3],
    /// Column of the position channel along each axis, where the joint has one.
    pub(crate) position: [Option<usize>; 3],
    /// (axis, column) of each rotation channel, in listed order.
    pub(crate) rotation: Vec<(usize, usize)>,
}

impl JointPlan {
    /// The plan of joint `i` of `skeleton`.
    pub(crate) fn of(skeleton: &Skeleton, i: usize) -> Self {
        let j = skeleton.joint(i);
        let first = skeleton.channel_range(i).start;
        let mut position = [None; 3];
        let mut rotation = Vec::with_capacity(3);
        for (k, kind) in j.channels.iter().enumerate() {
            if kind.is_position() {
                position[kind.axis()] = Some(first + k);
            } else {
                rotation.push((kind.axis(), first + k));
            }
        }
        Self {
            parent: j.parent,
            offset: j.offset,
            position,
            rotation,
        }
    }
}

/// A forward-kinematics plan for one skeleton.
///
/// Points `0..skeleton.len()` are the joints, in skeleton order (so a joint's point index is its joint index);
/// the End Sites follow, in the order of their joints.
#[derive(Clone, Debug)]
pub struct ForwardKinematics {
    joints: Vec<JointPlan>,
    /// (joint, offset) for each End Site, in point order after the joints.
    end_sites: Vec<(usize, [f64; 3])>,
    points: Vec<Point>,
    num_channels: usize,
}

/// Scratch space for [`ForwardKinematics::positions_into`]: world rotations of the joints.
#[derive(Clone, Debug, Default)]
pub struct FkBuffer {
    rotations: Vec<Mat3>,
    /// World positions of the joints (joint order).
    positions: Vec<[f64; 3]>,
}

impl FkBuffer {
    /// The world rotation of each joint at the last frame computed with this buffer (joint order).
    pub fn rotations(&self) -> &[Mat3] {
        &self.rotations
    }

    /// The world position of each joint at the last frame computed with this buffer (joint order).
    pub(crate) fn joint_positions(&self) -> &[[f64; 3]] {
        &self.positions
    }
}

impl ForwardKinematics {
    /// Plans forward kinematics for `skeleton`.
    pub fn new(skeleton: &Skeleton) -> Self {
        let mut fk = Self::without_names(skeleton);
        fk.points = skeleton
            .joints()
            .iter()
            .enumerate()
            .map(|(i, j)| Point {
                name: j.name.clone(),
                kind: PointKind::Joint(i),
                parent: j.parent,
            })
            .chain(fk.end_sites.iter().map(|&(i, _)| Point {
                name: format!("{} End Site", skeleton.joint(i).name),
                kind: PointKind::EndSite(i),
                parent: Some(i),
            }))
            .collect();
        fk
    }

    /// The plan of [`ForwardKinematics::new`] without the points' names: [`ForwardKinematics::points`] is empty,
    /// everything else is the same (the same positions, to the bit). For a caller that only computes positions
    /// and builds plans often (once per clip), it saves a string per joint and End Site.
    pub fn without_names(skeleton: &Skeleton) -> Self {
        let joints = (0..skeleton.len())
            .map(|i| JointPlan::of(skeleton, i))
            .collect();
        let end_sites = skeleton
            .joints()
            .iter()
            .enumerate()
            .filter_map(|(i, j)| j.end_site.map(|off| (i, off)))
            .collect();
        Self {
            joints,
            end_sites,
            points: Vec::new(),
            num_channels: skeleton.num_channels(),
        }
    }

    /// What each point is, in point order (the kinds of [`ForwardKinematics::points`], also for a plan without
    /// named points).
    pub(crate) fn point_kinds(&self) -> impl Iterator<Item = PointKind> + '_ {
        (0..self.joints.len())
            .map(PointKind::Joint)
            .chain(self.end_sites.iter().map(|&(j, _)| PointKind::EndSite(j)))
    }

    /// The output points: joints first (same indices as the skeleton), then End Sites. Empty for a plan made
    /// [`ForwardKinematics::without_names`].
    pub fn points(&self) -> &[Point] {
        &self.points
    }

    /// Number of output points (joints plus End Sites).
    pub fn num_points(&self) -> usize {
        self.joints.len() + self.end_sites.len()
    }

    /// The point index of the End Site below joint `joint`, if it has one.
    pub fn end_site_of(&self, joint: usize) -> Option<usize> {
        self.end_sites
            .iter()
            .position(|&(j, _)| j == joint)
            .map(|k| self.joints.len() + k)
    }

    /// World positions of every point at every frame.
    ///
    /// `motion`: frames × channels, as [`crate::Clip::motion`]. Returns frames × points × 3.
    ///
    /// # Errors
    /// [`MocapError::ChannelMismatch`] when `motion` does not have one column per channel of the skeleton.
    pub fn positions(&self, motion: ArrayView2<'_, f64>) -> Result<Array3<f64>> {
        let every: Vec<usize> = (0..self.num_points()).collect();
        self.positions_of(motion, &every)
    }

    /// World positions of the points `points` (indices into [`ForwardKinematics::points`]) at every frame:
    /// frames × `points.len()` × 3, each value [`ForwardKinematics::positions_into`]'s to the bit, computing only the
    /// joints those points hang from.
    ///
    /// # Errors
    /// [`MocapError::ChannelMismatch`] when `motion` does not have one column per channel of the skeleton;
    /// [`MocapError::InvalidParameter`] (`points`) for an index that is not a point.
    pub(crate) fn positions_of(
        &self,
        motion: ArrayView2<'_, f64>,
        points: &[usize],
    ) -> Result<Array3<f64>> {
        if motion.ncols() != self.num_channels {
            return Err(MocapError::ChannelMismatch {
                expected: self.num_channels,
                got: motion.ncols(),
            });
        }
        let n = self.joints.len();
        if let Some(&bad) = points.iter().find(|&&p| p >= self.num_points()) {
            return Err(MocapError::InvalidParameter {
                name: "points",
                reason: format!("point {bad} of {}", self.num_points()),
            });
        }
        let hung_from: Vec<usize> = points
            .iter()
            .map(|&p| if p < n { p } else { self.end_sites[p - n].0 })
            .collect();
        let chain = self.chain(&hung_from);
        let mut out = Array3::zeros((motion.nrows(), points.len(), 3));
        let rows = motion.as_standard_layout();
        match (rows.as_slice(), out.as_slice_mut()) {
            (Some(input), Some(output)) if self.num_channels > 0 => {
                self.points_in_blocks(input, &chain, points, output);
            }
            _ => {
                let mut buf = FkBuffer::default();
                for (row, mut slab) in motion.rows().into_iter().zip(out.outer_iter_mut()) {
                    self.chain_transforms(row, &chain, &mut buf);
                    for (&point, mut o) in points.iter().zip(slab.rows_mut()) {
                        let p = self.point_position(point, &buf);
                        o.iter_mut().zip(p).for_each(|(o, v)| *o = v);
                    }
                }
            }
        }
        Ok(out)
    }

    /// The points `points` (frames × `points.len()` × 3) of [`LANES`] frames at a time, computing the joints of
    /// `chain` only (parents first): `input` is frames × channels, row-major. Each lane runs
    /// [`ForwardKinematics::positions_into`]'s operations in the same order (the same generic rotation and product
    /// code, on one value per frame), so every frame gets its values to the bit.
    fn points_in_blocks(
        &self,
        input: &[f64],
        chain: &[usize],
        points: &[usize],
        output: &mut [f64],
    ) {
        let (n, m) = (self.joints.len(), points.len());
        self.in_blocks(input, chain, |first, live, rotations, positions| {
            for (q, &point) in points.iter().enumerate() {
                let p = if point < n {
                    positions[point]
                } else {
                    let (j, off) = self.end_sites[point - n];
                    let d = blocks::mat_vec(&rotations[j], off.map(|v| Lanes([v; LANES])));
                    let p = positions[j];
                    [p[0] + d[0], p[1] + d[1], p[2] + d[2]]
                };
                for l in 0..live {
                    let o = &mut output[((first + l) * m + q) * 3..][..3];
                    for a in 0..3 {
                        o[a] = p[a].0[l];
                    }
                }
            }
        });
    }

    /// The world rotation and position of each of `joints` at every frame of `motion` (frames × `joints.len()`,
    /// frame by frame), each [`ForwardKinematics::chain_transforms`]'s to the bit, computing [`LANES`] frames at a
    /// time (for AVX2 where the processor has it) and only the joints they hang from.
    ///
    /// # Errors
    /// [`MocapError::ChannelMismatch`] when `motion` does not have one column per channel of the skeleton;
    /// [`MocapError::InvalidParameter`] (`joints`) for an index that is not a joint.
    pub(crate) fn transforms_of(
        &self,
        motion: ArrayView2<'_, f64>,
        joints: &[usize],
    ) -> Result<Vec<(Mat3, [f64; 3])>> {
        if motion.ncols() != self.num_channels {
            return Err(MocapError::ChannelMismatch {
                expected: self.num_channels,
                got: motion.ncols(),
            });
        }
        if let Some(&bad) = joints.iter().find(|&&j| j >= self.joints.len()) {
            return Err(MocapError::InvalidParameter {
                name: "joints",
                reason: format!("joint {bad} of {}", self.joints.len()),
            });
        }
        let chain = self.chain(joints);
        let mut out = vec![(IDENTITY3, [0.0; 3]); motion.nrows() * joints.len()];
        let rows = motion.as_standard_layout();
        match rows.as_slice() {
            Some(input) if self.num_channels > 0 => {
                self.transforms_in_blocks(input, &chain, joints, &mut out);
            }
            _ => {
                let mut buf = FkBuffer::default();
                for (row, slot) in motion
                    .rows()
                    .into_iter()
                    .zip(out.chunks_exact_mut(joints.len()))
                {
                    self.chain_transforms(row, &chain, &mut buf);
                    for (o, &j) in slot.iter_mut().zip(joints) {
                        *o = (buf.rotations[j], buf.positions[j]);
                    }
                }
            }
        }
        Ok(out)
    }

    /// [`ForwardKinematics::transforms_of`]'s values, [`LANES`] frames at a time, as
    /// [`ForwardKinematics::points_in_blocks`] computes its points.
    fn transforms_in_blocks(
        &self,
        input: &[f64],
        chain: &[usize],
        joints: &[usize],
        output: &mut [(Mat3, [f64; 3])],
    ) {
        let m = joints.len();
        self.in_blocks(input, chain, |first, live, rotations, positions| {
            for (q, &j) in joints.iter().enumerate() {
                let (r, p) = (&rotations[j], &positions[j]);
                for l in 0..live {
                    let o = &mut output[(first + l) * m + q];
                    o.0 = r.map(|row| row.map(|v| v.0[l]));
                    o.1 = p.map(|v| v.0[l]);
                }
            }
        });
    }

    /// The world transforms of the joints of `chain` (parents first) for [`LANES`] frames of `input` (frames ×
    /// channels, row-major) at a time, each block handed to `sink` with its first frame and how many of its lanes
    /// are frames (the last block repeats its last frame in the others). Compiled for AVX2 where the processor
    /// has it, a block's four lanes then one register instead of two.
    fn in_blocks(
        &self,
        input: &[f64],
        chain: &[usize],
        sink: impl FnMut(usize, usize, &[Mat<Lanes>], &[[Lanes; 3]]),
    ) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: `in_blocks_avx2` only needs the processor to have AVX2, just detected.
            unsafe { self.in_blocks_avx2(input, chain, sink) };
            return;
        }
        self.in_blocks_portable(input, chain, sink);
    }

    /// [`ForwardKinematics::in_blocks_portable`] compiled for AVX2. No FMA: the same IEEE operations in the same
    /// order, so the same bits.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn in_blocks_avx2(
        &self,
        input: &[f64],
        chain: &[usize],
        sink: impl FnMut(usize, usize, &[Mat<Lanes>], &[[Lanes; 3]]),
    ) {
        self.in_blocks_portable(input, chain, sink);
    }

    /// [`ForwardKinematics::in_blocks`] for any target; always inlined, so that each caller compiles it for its
    /// own instruction set.
    #[inline(always)]
    fn in_blocks_portable(
        &self,
        input: &[f64],
        chain: &[usize],
        mut sink: impl FnMut(usize, usize, &[Mat<Lanes>], &[[Lanes; 3]]),
    ) {
        let (stride, n) = (self.num_channels, self.joints.len());
        let frames = input.len() / stride;
        let zero = Lanes([0.0; LANES]);
        let mut rotations: Vec<Mat<Lanes>> = vec![blocks::identity(); n];
        let mut positions: Vec<[Lanes; 3]> = vec![[zero; 3]; n];
        for first in (0..frames).step_by(LANES) {
            let from: [&[f64]; LANES] = std::array::from_fn(|l| {
                let r = (first + l).min(frames - 1);
                &input[r * stride..(r + 1) * stride]
            });
            let value = |c: usize| Lanes(from.map(|f| f[c]));
            for &i in chain {
                let (r, p) = self.joint_transform(i, value, &rotations, &positions);
                rotations[i] = r;
                positions[i] = p;
            }
            sink(first, LANES.min(frames - first), &rotations, &positions);
        }
    }

    /// World positions of every point for one frame, written into `out` (points × 3); `buf` is reused scratch.
    ///
    /// # Panics
    /// If `frame` does not have one value per channel or `out` is not points × 3.
    pub fn positions_into(
        &self,
        frame: ArrayView1<'_, f64>,
        mut out: ArrayViewMut2<'_, f64>,
        buf: &mut FkBuffer,
    ) {
        assert_eq!(frame.len(), self.num_channels, "frame length");
        assert_eq!(out.dim(), (self.num_points(), 3), "output shape");
        self.joint_transforms(frame, buf);
        for (i, mut row) in out.rows_mut().into_iter().enumerate() {
            let p = self.point_position(i, buf);
            for (a, v) in row.iter_mut().enumerate() {
                *v = p[a];
            }
        }
    }

    /// The world position of point `point` (joint or End Site, [`ForwardKinematics::points`]' order) from the
    /// joints' world transforms in `buf`, as [`ForwardKinematics::positions_into`] writes it.
    ///
    /// # Panics
    /// If `point` is not a point of the plan, or `buf` does not hold the transforms it needs.
    #[inline]
    pub(crate) fn point_position(&self, point: usize, buf: &FkBuffer) -> [f64; 3] {
        let n = self.joints.len();
        if point < n {
            return buf.positions[point];
        }
        let (j, off) = self.end_sites[point - n];
        let d = mat_vec(&buf.rotations[j], off);
        let p = buf.positions[j];
        [p[0] + d[0], p[1] + d[1], p[2] + d[2]]
    }

    /// World rotation and position of every joint for one frame, into `buf`.
    pub(crate) fn joint_transforms(&self, frame: ArrayView1<'_, f64>, buf: &mut FkBuffer) {
        buf.rotations.clear();
        buf.positions.clear();
        for i in 0..self.joints.len() {
            let (r, p) = self.joint_transform(i, |c| frame[c], &buf.rotations, &buf.positions);
            buf.rotations.push(r);
            buf.positions.push(p);
        }
    }

    /// The joints of `chain` ([`ForwardKinematics::chain`]) only, for one frame: their world rotations and
    /// positions in `buf` (joint order; the other joints' entries are left as they were). Each is the full
    /// pass's to the bit (the same operations on the same ancestors).
    pub(crate) fn chain_transforms(
        &self,
        frame: ArrayView1<'_, f64>,
        chain: &[usize],
        buf: &mut FkBuffer,
    ) {
        let n = self.joints.len();
        buf.rotations.resize(n, IDENTITY3);
        buf.positions.resize(n, [0.0; 3]);
        for &i in chain {
            let (r, p) = self.joint_transform(i, |c| frame[c], &buf.rotations, &buf.positions);
            buf.rotations[i] = r;
            buf.positions[i] = p;
        }
    }

    /// `joints` and all their ancestors, parents before children: what [`ForwardKinematics::chain_transforms`]
    /// needs to place `joints`.
    pub(crate) fn chain(&self, joints: &[usize]) -> Vec<usize> {
        let mut needed = vec![false; self.joints.len()];
        for &j in joints {
            let mut at = Some(j);
            while let Some(i) = at.filter(|&i| i < needed.len() && !needed[i]) {
                needed[i] = true;
                at = self.joints[i].parent;
            }
        }
        // A parent's index is below its children's (the skeleton's order), so index order is parents first.
        (0..needed.len()).filter(|&i| needed[i]).collect()
    }

    /// World rotation and position of joint `i` from its parent's, already in `rotations` and `positions`, its
    /// channels read by `value`: of one frame (`f64`), or of a block of frames ([`Lanes`], each lane the same
    /// operations in the same order, so the same bits as one frame alone).
    #[inline(always)]
    fn joint_transform<T: Real>(
        &self,
        i: usize,
        value: impl Fn(usize) -> T,
        rotations: &[Mat<T>],
        positions: &[[T; 3]],
    ) -> (Mat<T>, [T; 3]) {
        let jp = &self.joints[i];
        let t = blocks::translation(jp, &value);
        // The first channel's matrix starts the product (multiplying it by the identity would only cost);
        // each next one changes two columns (`then_about`: the products of `mat_mul` with an axis matrix
        // without its exact zeros), with sines and cosines reduced in degrees (`retarget`'s `sin_cos_deg`,
        // within one ulp of the exact values by its tests).
        let local = match jp.rotation.split_first() {
            None => blocks::identity(),
            Some((&(axis, col), rest)) => {
                // A loop, not `Iterator::fold`: the fold was not inlined for blocks of frames, and passed each
                // block's matrix (288 bytes) through `memcpy`, two thirds of a whole-take pass's instructions.
                let mut m = about(axis, value(col));
                for &(a, c) in rest {
                    m = then_about(&m, a, value(c));
                }
                m
            }
        };
        match jp.parent {
            None => (local, t),
            Some(p) => {
                let (pr, pp) = (&rotations[p], positions[p]);
                let d = blocks::mat_vec(pr, t);
                (
                    blocks::mat_mul(pr, &local),
                    [pp[0] + d[0], pp[1] + d[1], pp[2] + d[2]],
                )
            }
        }
    }
}

/// Checks that `pos` could be [`ForwardKinematics::positions`] of `clip`'s motion (frames × points × 3), for the
/// functions that take positions a caller computed once.
pub(crate) fn check_positions(clip: &crate::Clip, pos: &Array3<f64>) -> Result<()> {
    let points = ForwardKinematics::without_names(clip.skeleton()).num_points();
    let want = [clip.frames(), points, 3];
    if pos.shape() != want {
        return Err(MocapError::InvalidParameter {
            name: "positions",
            reason: format!(
                "{:?} values, the clip's world positions are {want:?} (frames × points × 3)",
                pos.shape()
            ),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ChannelKind, Joint};
    use ndarray::{Array1, array};

    #[test]
    fn position_channels_replace_the_offset_per_axis() {
        let sk = Skeleton::new(vec![Joint {
            name: "root".into(),
            parent: None,
            offset: [1.0, 2.0, 3.0],
            channels: vec![ChannelKind::YPosition],
            end_site: Some([0.0, 0.0, 1.0]),
        }])
        .unwrap();
        let fk = ForwardKinematics::new(&sk);
        let p = fk.positions(array![[10.0]].view()).unwrap();
        assert_eq!(p.shape(), &[1, 2, 3]);
        assert_eq!(p.as_slice().unwrap(), &[1.0, 10.0, 3.0, 1.0, 10.0, 4.0]);
        assert_eq!(fk.end_site_of(0), Some(1));
        assert_eq!(fk.points()[1].name, "root End Site");
        // Without names: no points listed, the same kinds, count, End Site lookup and positions.
        let bare = ForwardKinematics::without_names(&sk);
        assert!(bare.points().is_empty());
        assert_eq!(bare.num_points(), 2);
        assert_eq!(
            bare.point_kinds().collect::<Vec<_>>(),
            fk.points().iter().map(|p| p.kind).collect::<Vec<_>>()
        );
        assert_eq!(bare.end_site_of(0), Some(1));
        assert_eq!(bare.positions(array![[10.0]].view()).unwrap(), p);
    }

    /// The bits of a joint's world rotation and position, rotation first.
    fn transform_bits(t: &(Mat3, [f64; 3])) -> Vec<u64> {
        t.0.iter()
            .flatten()
            .chain(&t.1)
            .map(|v| v.to_bits())
            .collect()
    }

    /// Every frame's positions from the blocks of [`ForwardKinematics::positions`] are those of
    /// [`ForwardKinematics::positions_into`] alone, to the bit: for 1 to 9 frames (full and partial blocks), a
    /// skeleton with three, two, one and no rotation channels, position channels, End Sites, and angles up to
    /// huge ones (the whole-turn reduction); and on a Bandai take when the shared data is there.
    #[test]
    fn blocks_of_frames_give_each_frame_s_positions_to_the_bit() {
        use ChannelKind::*;
        let joint = |name: &str, parent: Option<usize>, channels: Vec<ChannelKind>| Joint {
            name: name.into(),
            parent,
            offset: [0.3, -4.0 + name.len() as f64, 0.7],
            channels,
            end_site: name.len().is_multiple_of(2).then_some([0.1, -1.0, 0.2]),
        };
        let sk = Skeleton::new(vec![
            joint(
                "root",
                None,
                vec![
                    XPosition, YPosition, ZPosition, ZRotation, XRotation, YRotation,
                ],
            ),
            joint("ab", Some(0), vec![XRotation, ZRotation]),
            joint("abc", Some(1), vec![YRotation]),
            joint("c", Some(0), vec![]),
            joint(
                "de",
                Some(3),
                vec![YRotation, XRotation, ZRotation, YPosition],
            ),
        ])
        .unwrap();
        let fk = ForwardKinematics::new(&sk);
        let per_frame = |fk: &ForwardKinematics, m: ndarray::ArrayView2<'_, f64>| {
            let mut out = Array3::zeros((m.nrows(), fk.num_points(), 3));
            let mut buf = FkBuffer::default();
            for (row, mut slab) in m.rows().into_iter().zip(out.outer_iter_mut()) {
                fk.positions_into(row, slab.view_mut(), &mut buf);
            }
            out
        };
        let bits = |a: &Array3<f64>| a.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        let channels = sk.num_channels();
        for frames in 1..=9 {
            let m = ndarray::Array2::from_shape_fn((frames, channels), |(f, c)| {
                let v = ((f * 31 + c * 17) % 23) as f64 * 17.3 - 190.0;
                if (f + c) % 7 == 0 { v * 1e13 } else { v }
            });
            assert_eq!(
                bits(&fk.positions(m.view()).unwrap()),
                bits(&per_frame(&fk, m.view())),
                "{frames} frames"
            );
            let beyond = fk.positions_of(m.view(), &[fk.num_points()]).unwrap_err();
            assert!(
                matches!(beyond, MocapError::InvalidParameter { name: "points", .. }),
                "{beyond}"
            );
            // Some points alone (an End Site, a leaf, a joint twice), from their chain only: the same values.
            let some = [fk.num_points() - 1, 2, 4, 2];
            let all = per_frame(&fk, m.view());
            let picked = ndarray::stack(
                ndarray::Axis(1),
                &some.map(|p| all.index_axis(ndarray::Axis(1), p)),
            )
            .unwrap();
            assert_eq!(
                bits(&fk.positions_of(m.view(), &some).unwrap()),
                bits(&picked),
                "{frames} frames, points {some:?}"
            );
            // A strided view takes the frame-by-frame path, with the same values.
            let t = m.t().to_owned();
            assert_eq!(
                bits(&fk.positions(t.t()).unwrap()),
                bits(&per_frame(&fk, m.view()))
            );
            assert_eq!(bits(&fk.positions_of(t.t(), &some).unwrap()), bits(&picked));
            // Rotations and positions of some joints, in blocks and frame by frame (strided): each frame's own.
            let joints = [4, 1, 2, 1];
            let chain = fk.chain(&joints);
            let mut buf = FkBuffer::default();
            let alone: Vec<u64> = m
                .rows()
                .into_iter()
                .flat_map(|row| {
                    fk.chain_transforms(row, &chain, &mut buf);
                    joints
                        .iter()
                        .flat_map(|&j| transform_bits(&(buf.rotations[j], buf.positions[j])))
                        .collect::<Vec<_>>()
                })
                .collect();
            for motion in [m.view(), t.t()] {
                let blocked = fk.transforms_of(motion, &joints).unwrap();
                assert_eq!(blocked.len(), frames * joints.len());
                let blocked: Vec<u64> = blocked.iter().flat_map(transform_bits).collect();
                assert_eq!(blocked, alone, "{frames} frames, joints {joints:?}");
            }
            let beyond = fk.transforms_of(m.view(), &[sk.len()]).unwrap_err();
            assert!(
                matches!(beyond, MocapError::InvalidParameter { name: "joints", .. }),
                "{beyond}"
            );
        }
        if let Some(dir) = motionstyle_testdata::bandai() {
            let take = crate::bvh::read_file(&dir.join("dataset-2/dataset-2_walk_normal_001.bvh"))
                .unwrap();
            let fk = ForwardKinematics::new(take.skeleton());
            assert_eq!(
                bits(&fk.positions(take.motion()).unwrap()),
                bits(&per_frame(&fk, take.motion()))
            );
        }
    }

    /// Root → a → b and root → c → d: the chain of `b` is root, a, b, and its transforms are the full pass's
    /// to the bit, while `c` and `d` are not computed.
    #[test]
    fn a_chain_is_a_joint_s_ancestors_and_gives_the_full_pass_s_values() {
        let joint = |name: &str, parent: Option<usize>, offset: [f64; 3]| Joint {
            name: name.into(),
            parent,
            offset,
            channels: vec![
                ChannelKind::ZRotation,
                ChannelKind::XRotation,
                ChannelKind::YRotation,
            ],
            end_site: None,
        };
        let mut root = joint("root", None, [0.0; 3]);
        root.channels
            .splice(0..0, [ChannelKind::XPosition, ChannelKind::YPosition]);
        let sk = Skeleton::new(vec![
            root,
            joint("a", Some(0), [0.0, -4.0, 1.0]),
            joint("b", Some(1), [0.3, -4.0, 0.0]),
            joint("c", Some(0), [1.0, -4.0, 0.0]),
            joint("d", Some(3), [0.0, -3.5, 0.2]),
        ])
        .unwrap();
        let fk = ForwardKinematics::new(&sk);
        assert_eq!(fk.chain(&[2]), vec![0, 1, 2]);
        assert_eq!(fk.chain(&[4, 2, 0]), vec![0, 1, 2, 3, 4]);
        let frame = Array1::from_shape_fn(sk.num_channels(), |c| 7.3 * c as f64 - 20.0);
        let mut full = FkBuffer::default();
        fk.joint_transforms(frame.view(), &mut full);
        let mut part = FkBuffer::default();
        fk.chain_transforms(frame.view(), &fk.chain(&[2]), &mut part);
        for j in 0..3 {
            assert_eq!(part.rotations()[j], full.rotations()[j], "joint {j}");
            assert_eq!(
                part.joint_positions()[j],
                full.joint_positions()[j],
                "joint {j}"
            );
        }
        assert_eq!(part.joint_positions()[4], [0.0; 3]);
    }
}
