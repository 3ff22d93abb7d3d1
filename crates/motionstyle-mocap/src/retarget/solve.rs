//! The transfer: a plan for one pair of skeletons, run on any number of clips.

use std::borrow::Cow;

use ndarray::Array2;

use super::lanes::{LANES, Lanes, Real};
use super::map::describe;
use super::trig::{atan2_deg, sin_cos_deg};
use super::{HumanJoint, HumanRest, JointMap};
use crate::fk::JointPlan;
use crate::rotation::{EulerOrder, IDENTITY3, Mat3, wrap_deg};
use crate::{Clip, MocapError, Result, Skeleton};

fn plans(skeleton: &Skeleton) -> Vec<JointPlan> {
    (0..skeleton.len())
        .map(|i| JointPlan::of(skeleton, i))
        .collect()
}

/// A joint's rotation channels, read from a frame: three about distinct axes (the usual case, one copy of the
/// composition per order), or any other list.
#[derive(Clone, Debug)]
enum Channels {
    /// `(order, columns)`: the channels in composition order.
    Euler(EulerOrder, [usize; 3]),
    /// `(axis, column)` of each channel, in listed order.
    Listed(Vec<(usize, usize)>),
}

impl Channels {
    fn of(jp: &JointPlan) -> Self {
        if let [(a, i), (b, j), (c, k)] = jp.rotation[..]
            && let Some(order) = EulerOrder::from_axes([a, b, c])
        {
            return Self::Euler(order, [i, j, k]);
        }
        Self::Listed(jp.rotation.clone())
    }
}

/// What a target joint gets.
#[derive(Clone, Debug)]
enum Role {
    /// Its world rotation is `left · W_source[joint] · right`; its rotation channels (in `order`, at `columns`)
    /// hold the local rotation.
    Mapped {
        source: usize,
        right: Mat3,
        order: EulerOrder,
        columns: [usize; 3],
    },
    /// It keeps its rest: rotation channels zero.
    Rest,
}

/// A retargeting plan from one skeleton to another, both mapped onto the canonical humanoid. Built once
/// ([`Retargeter::new`]), run on any number of clips of the source skeleton ([`Retargeter::run`]).
#[derive(Clone, Debug)]
pub struct Retargeter {
    source: Skeleton,
    target: Skeleton,
    src: Vec<JointPlan>,
    dst: Vec<JointPlan>,
    roles: Vec<Role>,
    /// `A_tᵀ · A_s`: source world axes to target world axes.
    left: Mat3,
    /// Target leg length over source leg length.
    scale: f64,
    /// Source hips position to target hips position (target world): `k · (A_tᵀ · A_s · p) + lift`, `k` the ratio
    /// of leg lengths ([`Retargeter::scale`]) and `lift` the difference of the hip drops along the target's up
    /// axis. The frame loop carries `A_tᵀ · A_s` (`left`) in the source roots' rotations, so the hips arrive in
    /// target axes.
    lift: [f64; 3],
    /// The source joints whose world rotation is used (the followed ones, the hips and their ancestors), parents
    /// first.
    steps: Vec<usize>,
    /// The rotation channels of each source and each target joint.
    src_channels: Vec<Channels>,
    dst_channels: Vec<Channels>,
    /// The source's hips joint and the joints from the root down to it.
    source_path: Vec<usize>,
    /// The target's joints from the root down to its hips, and which of them carries the travel.
    target_path: Vec<usize>,
    carrier: usize,
    mapped: Vec<(HumanJoint, String, String)>,
}

fn path_to(skeleton: &Skeleton, joint: usize) -> Vec<usize> {
    let mut path = vec![joint];
    let mut j = joint;
    while let Some(p) = skeleton.joint(j).parent {
        path.push(p);
        j = p;
    }
    path.reverse();
    path
}

impl Retargeter {
    /// Plans the retarget from `from` (mapped by `from_map`) to `to` (mapped by `to_map`).
    ///
    /// # Errors
    /// As [`HumanRest::new`] for either skeleton (errors name which: `source skeleton ...`,
    /// `target skeleton ...` for unmapped joints); [`MocapError::InvalidParameter`] (`to_skeleton`) when a mapped
    /// target joint does not have exactly one rotation channel about each axis, or when no joint from the target's
    /// root to its hips has a position channel to carry the travel.
    pub fn new(
        from: &Skeleton,
        from_map: &JointMap,
        to: &Skeleton,
        to_map: &JointMap,
    ) -> Result<Self> {
        let rename = |which: &str, e: MocapError| match e {
            MocapError::Unmapped { skeleton, missing } => MocapError::Unmapped {
                skeleton: format!("{which} {skeleton}"),
                missing,
            },
            other => other,
        };
        let s = HumanRest::new(from, from_map).map_err(|e| rename("source", e))?;
        let t = HumanRest::new(to, to_map).map_err(|e| rename("target", e))?;
        let invalid = |reason: String| MocapError::InvalidParameter {
            name: "to_skeleton",
            reason: format!("{}: {reason}", describe(to)),
        };
        let left = mat_mul(&transpose(&t.axes()), &s.axes());
        let k = t.leg_length() / s.leg_length();
        let lift = mat_vec(
            &transpose(&t.axes()),
            [0.0, t.hip_drop() - k * s.hip_drop(), 0.0],
        );
        let mut canonical = vec![None; to.len()];
        for h in HumanJoint::ALL {
            if let Some(j) = t.joint(h) {
                canonical[j] = Some(h);
            }
        }
        let mut mapped = Vec::new();
        let mut roles = Vec::with_capacity(to.len());
        for (j, joint) in to.joints().iter().enumerate() {
            let Some(h) = canonical[j] else {
                roles.push(Role::Rest);
                continue;
            };
            // The source plays `h`, or its nearest canonical ancestor (the hips always).
            let mut sh = h;
            let source = loop {
                if let Some(i) = s.joint(sh) {
                    break i;
                }
                match sh.parent() {
                    Some(p) => sh = p,
                    None => return Err(invalid("the source has no hips".into())),
                }
            };
            let order = joint.rotation_order().ok_or_else(|| {
                invalid(format!(
                    "joint `{}` (mapped to `{h}`) needs one rotation channel about each axis, it has {:?}",
                    joint.name, joint.channels
                ))
            })?;
            let first = to.channel_range(j).start;
            let mut columns = [0; 3];
            let mut k = 0;
            for (c, kind) in joint.channels.iter().enumerate() {
                if kind.is_rotation() && k < 3 {
                    columns[k] = first + c;
                    k += 1;
                }
            }
            let right = mat_mul(&transpose(&s.alignment(sh)), &t.alignment(h));
            mapped.push((h, from.joint(source).name.clone(), joint.name.clone()));
            roles.push(Role::Mapped {
                source,
                right,
                order,
                columns,
            });
        }
        let source_hips = s
            .joint(HumanJoint::Hips)
            .ok_or_else(|| invalid("the source has no hips".into()))?;
        let target_hips = t
            .joint(HumanJoint::Hips)
            .ok_or_else(|| invalid("the target has no hips".into()))?;
        let target_path = path_to(to, target_hips);
        let carrier = target_path
            .iter()
            .rev()
            .copied()
            .find(|&j| to.joint(j).channels.iter().any(|k| k.is_position()))
            .ok_or_else(|| {
                invalid(format!(
                    "no joint from the root to the hips `{}` has a position channel to carry the travel",
                    to.joint(target_hips).name
                ))
            })?;
        let source_path = path_to(from, source_hips);
        let mut needed = vec![false; from.len()];
        for &j in roles
            .iter()
            .filter_map(|r| match r {
                Role::Mapped { source, .. } => Some(source),
                Role::Rest => None,
            })
            .chain(&source_path)
        {
            let mut k = Some(j);
            while let Some(i) = k.filter(|&i| !needed[i]) {
                needed[i] = true;
                k = from.joint(i).parent;
            }
        }
        let src = plans(from);
        let dst = plans(to);
        let steps = (0..from.len()).filter(|&i| needed[i]).collect();
        let src_channels = src.iter().map(Channels::of).collect();
        let dst_channels = dst.iter().map(Channels::of).collect();
        Ok(Self {
            source: from.clone(),
            target: to.clone(),
            src,
            dst,
            src_channels,
            dst_channels,
            roles,
            left,
            scale: k,
            lift,
            steps,
            source_path,
            target_path,
            carrier,
            mapped,
        })
    }

    /// The target skeleton.
    pub fn target(&self) -> &Skeleton {
        &self.target
    }

    /// Each target joint that follows a source joint: its canonical role, the source joint's name and the target
    /// joint's name, in target order. A target joint whose role the source lacks follows the source joint of the
    /// nearest canonical ancestor.
    pub fn mapped(&self) -> &[(HumanJoint, String, String)] {
        &self.mapped
    }

    /// The target joint whose position channels carry the travel: the hips, or the nearest ancestor of them with
    /// position channels.
    pub fn carrier(&self) -> usize {
        self.carrier
    }

    /// Target leg length over source leg length: the factor applied to the hips' horizontal travel (the vertical
    /// one too, for the hip joints rather than the hips joint: see [`HumanRest::hip_drop`]).
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// Retargets `clip` (on the source skeleton): the motion on the target skeleton, with the target's names and
    /// channel order and the clip's frame time.
    ///
    /// # Errors
    /// [`MocapError::SkeletonMismatch`] when the clip's skeleton is not the source skeleton (same joints, parents,
    /// channels and offsets).
    pub fn run(&self, clip: &Clip) -> Result<Clip> {
        self.run_impl(clip, None, Isa::Best)
    }

    /// As [`Retargeter::run`], but what the retarget does not set comes from `base`, a clip on the target skeleton
    /// with as many frames, instead of the rest pose: the rotations of the unmapped target joints (an upper neck,
    /// the fingers) and the translation channels of every joint but the one that carries the travel. This is the
    /// way back of a cross-skeleton edit: retarget a clip to a model's skeleton, change it there, and run the
    /// change back over the original clip, which keeps the motion of the joints the model's skeleton lacks.
    ///
    /// # Errors
    /// As [`Retargeter::run`]; [`MocapError::SkeletonMismatch`] when `base` is not on the target skeleton and
    /// [`MocapError::InvalidParameter`] (`base`) when its frame count differs from the clip's.
    pub fn run_over(&self, clip: &Clip, base: &Clip) -> Result<Clip> {
        if base.skeleton() != &self.target {
            return Err(MocapError::SkeletonMismatch {
                what: "base clip",
                expected: "the retargeter's target skeleton",
            });
        }
        if base.frames() != clip.frames() {
            return Err(MocapError::InvalidParameter {
                name: "base",
                reason: format!(
                    "has {} frames, the clip to retarget {}",
                    base.frames(),
                    clip.frames()
                ),
            });
        }
        self.run_impl(clip, Some(base), Isa::Best)
    }

    fn run_impl(&self, clip: &Clip, base: Option<&Clip>, isa: Isa) -> Result<Clip> {
        if clip.skeleton() != &self.source {
            return Err(MocapError::SkeletonMismatch {
                what: "clip to retarget",
                expected: "the retargeter's source skeleton",
            });
        }
        let (frames, width) = (clip.frames(), self.target.num_channels());
        let motion = clip.motion();
        let input: Cow<'_, [f64]> = match motion.as_slice() {
            Some(s) => Cow::Borrowed(s),
            None => Cow::Owned(motion.iter().copied().collect()),
        };
        // Every output frame starts as the base frame, or as the rest: rotations zero, translations the offsets.
        let mut out = match base.map(|b| b.motion()) {
            Some(b) => match b.as_slice() {
                Some(s) => s.to_vec(),
                None => b.iter().copied().collect(),
            },
            None => {
                let mut rest = vec![0.0; width];
                for jp in &self.dst {
                    for (axis, col) in jp.position.iter().enumerate() {
                        if let Some(c) = *col {
                            rest[c] = jp.offset[axis];
                        }
                    }
                }
                let mut all = Vec::with_capacity(frames * width);
                for _ in 0..frames {
                    all.extend_from_slice(&rest);
                }
                all
            }
        };
        let stride = self.source.num_channels();
        if stride > 0 && width > 0 {
            self.blocks(&input, stride, &mut out, width, base.is_some(), isa);
        }
        let motion = Array2::from_shape_vec((frames, width), out).map_err(|e| {
            MocapError::InvalidParameter {
                name: "clip",
                reason: e.to_string(),
            }
        })?;
        Clip::new(self.target.clone(), clip.frame_time(), motion)
    }

    /// Every block of frames of `input` (row-major, `stride` wide) into `out` (row-major, `width` wide), with
    /// [`Retargeter::block`]: compiled a second time for AVX2 on the x86-64 processors that have it, where a
    /// block's four lanes are one register instead of two, and picked at run time. The two copies do the same
    /// IEEE operations in the same order (AVX2 without FMA: nothing is fused), so they give the same bits; `isa`
    /// can force the portable one (the test that compares them).
    fn blocks(
        &self,
        input: &[f64],
        stride: usize,
        out: &mut [f64],
        width: usize,
        keep: bool,
        isa: Isa,
    ) {
        #[cfg(target_arch = "x86_64")]
        if isa == Isa::Best && std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: `blocks_avx2` only needs the processor to have AVX2, which was just detected.
            unsafe { self.blocks_avx2(input, stride, out, width, keep) };
            return;
        }
        self.blocks_inline(input, stride, out, width, keep);
    }

    /// [`Retargeter::blocks_inline`] compiled for AVX2. Measured on the 1 000-frame takes of the retarget bench:
    /// half the instructions of the SSE2 copy (callgrind: 7.3 M against 15.1 M, Bandai → CMU) and half its time.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn blocks_avx2(&self, input: &[f64], stride: usize, out: &mut [f64], width: usize, keep: bool) {
        self.blocks_inline(input, stride, out, width, keep);
    }

    /// The block loop of [`Retargeter::blocks`], inlined into each of its copies so that each compiles it for
    /// its own instruction set. `out` holds as many frames of `width` as `input` of `stride`, both nonzero.
    #[inline(always)]
    fn blocks_inline(
        &self,
        input: &[f64],
        stride: usize,
        out: &mut [f64],
        width: usize,
        keep: bool,
    ) {
        let frames = input.len() / stride;
        let mut scratch = Scratch::new(self.src.len(), self.dst.len());
        for first in (0..frames).step_by(LANES) {
            // The last block repeats its last frame in the lanes past the end, and writes only its own.
            let rows = std::array::from_fn(|l| (first + l).min(frames - 1));
            let block = Block {
                rows,
                live: LANES.min(frames - first),
            };
            self.block(input, stride, out, width, &block, &mut scratch, keep);
        }
    }

    /// One block of frames into `out`, which holds the base frames (with `keep`) or the rest frames, and keeps
    /// what the retarget does not set. Each lane is one frame, computed as on its own.
    #[allow(
        clippy::too_many_arguments,
        reason = "the two row-major buffers with their widths, the block, the work space and the mode"
    )]
    #[inline(always)]
    fn block(
        &self,
        input: &[f64],
        stride: usize,
        out: &mut [f64],
        width: usize,
        block: &Block,
        buf: &mut Scratch,
        keep: bool,
    ) {
        let rows = &block.rows;
        // The block's source frames as slices of one length, so that a column read checks its bounds once for
        // the four.
        let from: [&[f64]; LANES] = rows.map(|r| &input[r * stride..(r + 1) * stride]);
        let left = splat_mat(&self.left);
        // Source: world rotations (premultiplied by `left`, into the target's axes) of the joints used.
        for &i in &self.steps {
            let jp = &self.src[i];
            let local = local_rotation(&self.src_channels[i], |c| gather_rows(&from, c));
            buf.src_rot[i] = match jp.parent {
                None => mat_mul(&left, &local),
                Some(p) => mat_mul(&buf.src_rot[p], &local),
            };
        }
        // The source hips, in target axes.
        let mut hips = [Lanes::splat(0.0); 3];
        for &i in &self.source_path {
            let jp = &self.src[i];
            let t = translation(jp, |c| gather_rows(&from, c));
            hips = match jp.parent {
                None => mat_vec(&left, t),
                Some(p) => add(hips, mat_vec(&buf.src_rot[p], t)),
            };
        }
        // Target: rotations top-down.
        for (j, (jp, role)) in self.dst.iter().zip(&self.roles).enumerate() {
            let parent = jp.parent.map(|p| &buf.dst_rot[p]);
            buf.dst_rot[j] = match role {
                Role::Rest => {
                    let local = if keep {
                        local_rotation(&self.dst_channels[j], |c| gather(out, width, rows, c))
                    } else {
                        identity()
                    };
                    match parent {
                        Some(p) if keep => mat_mul(p, &local),
                        Some(p) => *p,
                        None => local,
                    }
                }
                Role::Mapped {
                    source,
                    right,
                    order,
                    columns,
                } => {
                    let world = mat_mul(&buf.src_rot[*source], &splat_mat(right));
                    let local = match parent {
                        Some(p) => transposed_times(p, &world),
                        None => world,
                    };
                    let principal = euler_of_lanes(*order, &local);
                    if let Some(prev) = buf.prev[j]
                        && keeps_principal(&principal, prev)
                    {
                        // The usual case, a smooth take: every frame keeps its principal triple.
                        let last = block.live - 1;
                        buf.prev[j] = Some(principal.map(|a| a.0[last]));
                        for (a, &c) in principal.iter().zip(columns) {
                            for (l, &row) in rows.iter().enumerate().take(block.live) {
                                out[row * width + c] = a.0[l];
                            }
                        }
                    } else {
                        // The branch choice follows the previous frame: frame by frame.
                        for (l, &row) in rows.iter().enumerate().take(block.live) {
                            let e = principal.map(|a| a.0[l]);
                            let angles = continuous(e, buf.prev[j]);
                            buf.prev[j] = Some(angles);
                            for (k, &c) in columns.iter().enumerate() {
                                out[row * width + c] = angles[k];
                            }
                        }
                    }
                    // The channels give `world` back to rounding (`euler_of`'s residual step), so the children can
                    // take it as their parent's without rebuilding it from the angles.
                    world
                }
            };
        }
        // The travel: the target hips at the scaled source hips, through the carrier's position channels.
        let (k, lift) = (Lanes::splat(self.scale), self.lift.map(Lanes::splat));
        let goal = [
            k * hips[0] + lift[0],
            k * hips[1] + lift[1],
            k * hips[2] + lift[2],
        ];
        let rot_of = |j: usize| self.dst[j].parent.map_or(identity(), |p| buf.dst_rot[p]);
        let mut below = [Lanes::splat(0.0); 3];
        for &j in self.target_path.iter().rev() {
            if j == self.carrier {
                break;
            }
            let t = translation(&self.dst[j], |c| gather(out, width, rows, c));
            below = add(below, mat_vec(&rot_of(j), t));
        }
        let mut above = [Lanes::splat(0.0); 3];
        for &j in &self.target_path {
            if j == self.carrier {
                break;
            }
            let t = translation(&self.dst[j], |c| gather(out, width, rows, c));
            above = add(above, mat_vec(&rot_of(j), t));
        }
        let world = [
            goal[0] - below[0] - above[0],
            goal[1] - below[1] - above[1],
            goal[2] - below[2] - above[2],
        ];
        let local = mat_vec(&transpose(&rot_of(self.carrier)), world);
        for (axis, col) in self.dst[self.carrier].position.iter().enumerate() {
            if let Some(c) = *col {
                for (l, &row) in rows.iter().enumerate().take(block.live) {
                    out[row * width + c] = local[axis].0[l];
                }
            }
        }
    }
}

/// Which copy of the frame loop runs ([`Retargeter::blocks`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Isa {
    /// The fastest one the processor has.
    Best,
    /// The one built for the target's baseline instruction set.
    #[cfg_attr(not(test), allow(dead_code, reason = "chosen by the tests only"))]
    Portable,
}

/// The frames of a block: the row of each lane, and how many lanes are frames of their own (the others repeat
/// the last).
struct Block {
    rows: [usize; LANES],
    live: usize,
}

/// Column `c` of each of a block's frames.
#[inline(always)]
fn gather_rows(frames: &[&[f64]; LANES], c: usize) -> Lanes {
    Lanes(frames.map(|f| f[c]))
}

/// Column `c` of each block row of a row-major buffer `stride` wide.
#[inline(always)]
fn gather(buffer: &[f64], stride: usize, rows: &[usize; LANES], c: usize) -> Lanes {
    let mut v = [0.0; LANES];
    for (v, &r) in v.iter_mut().zip(rows) {
        *v = buffer[r * stride + c];
    }
    Lanes(v)
}

/// A 3×3 matrix of [`Real`]s: one frame's ([`Mat3`]) or a block's.
pub(crate) type Mat<T> = [[T; 3]; 3];

/// `m` in every lane.
#[inline(always)]
fn splat_mat<T: Real>(m: &Mat3) -> Mat<T> {
    let mut out = [[T::splat(0.0); 3]; 3];
    for (o, r) in out.iter_mut().zip(m) {
        for (o, &v) in o.iter_mut().zip(r) {
            *o = T::splat(v);
        }
    }
    out
}

#[inline(always)]
pub(crate) fn identity<T: Real>() -> Mat<T> {
    splat_mat(&IDENTITY3)
}

/// `a · b`, as [`crate::rotation::mat_mul`].
#[inline(always)]
pub(crate) fn mat_mul<T: Real>(a: &Mat<T>, b: &Mat<T>) -> Mat<T> {
    let mut m = [[T::splat(0.0); 3]; 3];
    for (i, row) in m.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
    m
}

/// `m · v`, as [`crate::rotation::mat_vec`].
#[inline(always)]
pub(crate) fn mat_vec<T: Real>(m: &Mat<T>, v: [T; 3]) -> [T; 3] {
    [
        m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
        m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
        m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
    ]
}

#[inline(always)]
fn transpose<T: Real>(m: &Mat<T>) -> Mat<T> {
    [
        [m[0][0], m[1][0], m[2][0]],
        [m[0][1], m[1][1], m[2][1]],
        [m[0][2], m[1][2], m[2][2]],
    ]
}

/// The local rotation of a joint's rotation channels, each read by `value` from its column, composed in listed
/// order.
#[inline(always)]
fn local_rotation<T: Real>(channels: &Channels, value: impl Fn(usize) -> T) -> Mat<T> {
    let listed = match channels {
        Channels::Euler(order, [i, j, k]) => {
            let angles = [value(*i), value(*j), value(*k)];
            // One copy per order, its indices constants.
            return match order {
                EulerOrder::Xyz => euler_matrix::<T, 0, 1, 2>(angles),
                EulerOrder::Xzy => euler_matrix::<T, 0, 2, 1>(angles),
                EulerOrder::Yxz => euler_matrix::<T, 1, 0, 2>(angles),
                EulerOrder::Yzx => euler_matrix::<T, 1, 2, 0>(angles),
                EulerOrder::Zxy => euler_matrix::<T, 2, 0, 1>(angles),
                EulerOrder::Zyx => euler_matrix::<T, 2, 1, 0>(angles),
            };
        }
        Channels::Listed(listed) => listed,
    };
    match listed.split_first() {
        None => identity(),
        Some((&(a, c), rest)) => rest
            .iter()
            .fold(about(a, value(c)), |m, &(a, c)| then_about(&m, a, value(c))),
    }
}

/// `R_A(α) · R_B(β) · R_C(γ)` (degrees), as [`crate::rotation::euler_to_matrix`] to rounding.
#[inline(always)]
fn euler_matrix<T: Real, const A: usize, const B: usize, const C: usize>(angles: [T; 3]) -> Mat<T> {
    let m = about(A, angles[0]);
    let m = then_about(&m, B, angles[1]);
    then_about(&m, C, angles[2])
}

/// `aᵀ · b`.
#[inline(always)]
fn transposed_times<T: Real>(a: &Mat<T>, b: &Mat<T>) -> Mat<T> {
    let mut m = [[T::splat(0.0); 3]; 3];
    for (i, row) in m.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = a[0][i] * b[0][j] + a[1][i] * b[1][j] + a[2][i] * b[2][j];
        }
    }
    m
}

/// Per-block work space.
struct Scratch {
    src_rot: Vec<Mat<Lanes>>,
    dst_rot: Vec<Mat<Lanes>>,
    prev: Vec<Option<[f64; 3]>>,
}

impl Scratch {
    fn new(source: usize, target: usize) -> Self {
        Self {
            src_rot: vec![identity(); source],
            dst_rot: vec![identity(); target],
            prev: vec![None; target],
        }
    }
}

#[inline(always)]
fn add<T: Real>(a: [T; 3], b: [T; 3]) -> [T; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// A joint's local translation: its offset, with position channels (read by `value`) replacing their components.
#[inline(always)]
pub(crate) fn translation<T: Real>(jp: &JointPlan, value: impl Fn(usize) -> T) -> [T; 3] {
    let o = jp.offset;
    let mut t = [T::splat(o[0]), T::splat(o[1]), T::splat(o[2])];
    for (axis, col) in jp.position.iter().enumerate() {
        if let Some(c) = *col {
            t[axis] = value(c);
        }
    }
    t
}

/// `R_axis(angle)`, as [`crate::rotation::axis_matrix`].
#[inline(always)]
pub(crate) fn about<T: Real>(axis: usize, angle_deg: T) -> Mat<T> {
    let (s, c) = sin_cos_deg(angle_deg);
    let (p, q) = ((axis + 1) % 3, (axis + 2) % 3);
    let mut m = splat_mat(&[[0.0; 3]; 3]);
    m[axis][axis] = T::splat(1.0);
    m[p][p] = c;
    m[q][q] = c;
    m[q][p] = s;
    m[p][q] = -s;
    m
}

/// `m · R_axis(angle)`: only the two columns about the axis change (12 products instead of a full 27).
#[inline(always)]
pub(crate) fn then_about<T: Real>(m: &Mat<T>, axis: usize, angle_deg: T) -> Mat<T> {
    let (s, c) = sin_cos_deg(angle_deg);
    then_about_sc(m, axis, s, c)
}

/// `m · R_axis` for the rotation of sine `s` and cosine `c`.
#[inline(always)]
fn then_about_sc<T: Real>(m: &Mat<T>, axis: usize, s: T, c: T) -> Mat<T> {
    let (p, q) = ((axis + 1) % 3, (axis + 2) % 3);
    let mut out = *m;
    for r in 0..3 {
        out[r][p] = c * m[r][p] + s * m[r][q];
        out[r][q] = c * m[r][q] - s * m[r][p];
    }
    out
}

/// The principal Euler triple of `m` in `order`, as [`crate::rotation::matrix_to_euler`] defines it (middle angle in [-90°, 90°],
/// the last angle from the residual after the first, so that the triple reproduces `m` to rounding near the
/// lock), without its trigonometric rebuilding of the residual: the first angle's sine and cosine are the
/// normalised matrix entries themselves. At the lock it follows its convention (the third angle 0).
fn euler_of(order: EulerOrder, m: &Mat3) -> [f64; 3] {
    // One copy per order, its indices constants.
    match order {
        EulerOrder::Xyz => euler_of_axes::<0, 1, 2>(m),
        EulerOrder::Xzy => euler_of_axes::<0, 2, 1>(m),
        EulerOrder::Yxz => euler_of_axes::<1, 0, 2>(m),
        EulerOrder::Yzx => euler_of_axes::<1, 2, 0>(m),
        EulerOrder::Zxy => euler_of_axes::<2, 0, 1>(m),
        EulerOrder::Zyx => euler_of_axes::<2, 1, 0>(m),
    }
}

/// [`euler_of`] of each lane's matrix: the unlocked formula on the whole block, then the lanes at the lock
/// again on their own.
#[inline(always)]
fn euler_of_lanes(order: EulerOrder, m: &Mat<Lanes>) -> [Lanes; 3] {
    let (mut angles, locked) = match order {
        EulerOrder::Xyz => euler_unlocked::<Lanes, 0, 1, 2>(m),
        EulerOrder::Xzy => euler_unlocked::<Lanes, 0, 2, 1>(m),
        EulerOrder::Yxz => euler_unlocked::<Lanes, 1, 0, 2>(m),
        EulerOrder::Yzx => euler_unlocked::<Lanes, 1, 2, 0>(m),
        EulerOrder::Zxy => euler_unlocked::<Lanes, 2, 0, 1>(m),
        EulerOrder::Zyx => euler_unlocked::<Lanes, 2, 1, 0>(m),
    };
    // One test for the block first: the lock is rare, and the lane-by-lane test with its branches is not.
    let (cos_b, r) = (locked.0.0, locked.1.0);
    if !(0..LANES).fold(false, |any, l| any | is_locked(cos_b[l], r[l])) {
        return angles;
    }
    for l in 0..LANES {
        if is_locked(cos_b[l], r[l]) {
            let e = euler_of(order, &m.map(|row| row.map(|v| v.0[l])));
            for (a, v) in angles.iter_mut().zip(e) {
                a.0[l] = v;
            }
        }
    }
    angles
}

/// Whether the decomposition is at the lock, from `cos β` and the norm of the first angle's (sine, cosine).
#[inline(always)]
fn is_locked(cos_b: f64, r: f64) -> bool {
    cos_b <= 1e-12 || r <= 1e-12
}

/// [`euler_of`] for the order of axes `A B C`.
#[inline(always)]
fn euler_of_axes<const A: usize, const B: usize, const C: usize>(m: &Mat3) -> [f64; 3] {
    let (angles, (cos_b, r)) = euler_unlocked::<f64, A, B, C>(m);
    if is_locked(cos_b, r) {
        // Locked: as `matrix_to_euler`, everything in the first angle (γ = 0), from m · R_b(β)ᵀ = R_a(α).
        let beta = angles[1];
        let (sb, cb) = sin_cos_deg(beta);
        let q = then_about_sc(m, B, -sb, cb);
        let (p1, p2) = ((A + 1) % 3, (A + 2) % 3);
        let alpha = atan2_deg(q[p2][p1] - q[p1][p2], q[p1][p1] + q[p2][p2]);
        return [wrap_deg(alpha), beta, 0.0];
    }
    angles
}

/// The triple of [`euler_of_axes`] away from the lock (at it, the middle angle is right and the others are
/// not), with `cos β` and the norm of the first angle's (sine, cosine), which tell the lock.
#[inline(always)]
fn euler_unlocked<T: Real, const A: usize, const B: usize, const C: usize>(
    m: &Mat<T>,
) -> ([T; 3], (T, T)) {
    // +1 for the cyclic orders, as in `rotation`.
    let s = T::splat(if (A + 1) % 3 == B { 1.0 } else { -1.0 });
    let cos_b = (m[A][A] * m[A][A] + m[A][B] * m[A][B]).sqrt();
    let (y, x) = (-s * m[B][C], m[C][C]);
    let r = (x * x + y * y).sqrt();
    let beta = atan2_deg(s * m[A][C], cos_b);
    let alpha = atan2_deg(y, x);
    let (sa, ca) = (y / r, x / r);
    // Row b of R_a(α)ᵀ·m, which is row b of R_c(γ): cos γ at b, ±sin γ at a.
    let nba = ca * m[B][A] + s * sa * m[C][A];
    let nbb = ca * m[B][B] + s * sa * m[C][B];
    let sin_g = if (C + 1) % 3 == B { -nba } else { nba };
    ([alpha, beta, atan2_deg(sin_g, nbb)], (cos_b, r))
}

/// `v` shifted by whole turns to within 180° of `prev`.
#[inline]
fn near1(v: f64, prev: f64) -> f64 {
    let d = prev - v;
    if d.abs() <= 180.0 {
        v
    } else {
        v + 360.0 * (d / 360.0).round()
    }
}

/// `e` shifted by whole turns, per angle, to within 180° of `prev`.
#[inline]
fn near(e: [f64; 3], prev: [f64; 3]) -> [f64; 3] {
    [
        near1(e[0], prev[0]),
        near1(e[1], prev[1]),
        near1(e[2], prev[2]),
    ]
}

/// The Euler angles nearest `previous` of the matrix whose principal triple ([`euler_of`]) is `principal`: of
/// the two solutions and their 360° shifts, the closest.
fn continuous(principal: [f64; 3], previous: Option<[f64; 3]>) -> [f64; 3] {
    let Some(prev) = previous else {
        return principal;
    };
    let distance = |e: &[f64; 3]| {
        let d = [e[0] - prev[0], e[1] - prev[1], e[2] - prev[2]];
        d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
    };
    let a = near(principal, prev);
    // Within 45° of the previous outer angles and 90° of its middle one, the other solution (180° away in the
    // outer angles, so at least 135° from them) cannot be nearer: 45² + 90² + 45² < 2 · 135².
    if (a[0] - prev[0]).abs() <= 45.0
        && (a[2] - prev[2]).abs() <= 45.0
        && (a[1] - prev[1]).abs() <= 90.0
    {
        return a;
    }
    let [x, y, z] = principal;
    let b = near([x + 180.0, 180.0 - y, z + 180.0], prev);
    if distance(&b) < distance(&a) { b } else { a }
}

/// Whether [`continuous`] keeps each lane's principal triple, the lanes taken in order after `prev`: true when
/// each is within 45° of the outer angles and 90° of the middle one of the lane before (`prev` before the first),
/// which then kept its own; then the frame-by-frame choice would give the principal triples to the bit (its
/// whole-turn shift leaves an angle within 180° as it is, and the other solution cannot be nearer). False, for
/// the frame-by-frame choice, when any lane is farther or not a number.
#[inline(always)]
fn keeps_principal(principal: &[Lanes; 3], prev: [f64; 3]) -> bool {
    let mut keeps = true;
    for ((angle, before), limit) in principal.iter().zip(prev).zip([45.0, 90.0, 45.0]) {
        let a = angle.0;
        let before: [f64; LANES] = std::array::from_fn(|l| if l == 0 { before } else { a[l - 1] });
        // Without early exits, so that the lanes compare packed.
        keeps &= a
            .iter()
            .zip(before)
            .fold(true, |ok, (&v, b)| ok & ((v - b).abs() <= limit));
    }
    keeps
}

/// Retargets `clip` (mapped by `from_map`) onto `to_skeleton` (mapped by `to_map`): the motion on the target
/// skeleton, with its joint names and channel order, and the clip's frame time. A plan built once and run on
/// many clips is [`Retargeter`].
///
/// # Errors
/// As [`Retargeter::new`] and [`Retargeter::run`].
pub fn retarget(
    clip: &Clip,
    from_map: &JointMap,
    to_skeleton: &Skeleton,
    to_map: &JointMap,
) -> Result<Clip> {
    Retargeter::new(clip.skeleton(), from_map, to_skeleton, to_map)?.run(clip)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rotation::{euler_to_matrix, matrix_to_euler};

    /// The bits of every value of a clip's motion.
    fn bits(clip: &Clip) -> Vec<u64> {
        clip.motion().iter().map(|v| v.to_bits()).collect()
    }

    /// The AVX2 copy of the frame loop (where the processor has it) and the portable one give the same bits,
    /// with and without a base clip, on a real take, its frames turned by many whole turns and near the lock
    /// (the frame-by-frame branch choice, the lock and the reduction of large angles).
    #[test]
    fn every_copy_of_the_frame_loop_gives_the_same_bits() {
        let Some((take, cmu)) = crate::bench_inputs::bandai_and_cmu_walks() else {
            return;
        };
        let to = cmu.skeleton();
        let (from_map, to_map) = (
            JointMap::auto(take.skeleton()).expect("the source maps"),
            JointMap::auto(to).expect("the target maps"),
        );
        let plan =
            Retargeter::new(take.skeleton(), &from_map, to, &to_map).expect("the plan builds");
        let mut turned = take.motion().to_owned();
        let rotations: Vec<usize> = take
            .skeleton()
            .joints()
            .iter()
            .enumerate()
            .flat_map(|(j, joint)| {
                let first = take.skeleton().channel_range(j).start;
                joint
                    .channels
                    .iter()
                    .enumerate()
                    .filter(|(_, k)| k.is_rotation())
                    .map(move |(c, _)| first + c)
            })
            .collect();
        for (f, mut row) in turned.rows_mut().into_iter().enumerate() {
            for (i, &c) in rotations.iter().enumerate() {
                row[c] = match (f + i) % 5 {
                    0 => row[c] + 360.0 * 3e12,
                    1 => 90.0 - 1e-13 * (f % 3) as f64,
                    _ => row[c] + 7.0 * (f * i % 11) as f64,
                };
            }
        }
        let turned = take.with_motion(turned).expect("same skeleton");
        for clip in [&take, &turned] {
            let best = plan
                .run_impl(clip, None, Isa::Best)
                .expect("the take retargets");
            let portable = plan
                .run_impl(clip, None, Isa::Portable)
                .expect("the take retargets");
            assert_eq!(bits(&best), bits(&portable));
            let over = |isa| {
                plan.run_impl(clip, Some(&best), isa)
                    .expect("the take retargets over a base")
            };
            assert_eq!(bits(&over(Isa::Best)), bits(&over(Isa::Portable)));
        }
    }

    #[test]
    fn the_fast_decomposition_matches_the_library_one() {
        let mut worst: f64 = 0.0;
        for order in EulerOrder::ALL {
            for k in 0..2000 {
                let f = k as f64;
                let e = [
                    (f * 37.3) % 360.0 - 180.0,
                    (f * 11.9) % 178.0 - 89.0,
                    (f * 53.1) % 360.0 - 180.0,
                ];
                let m = euler_to_matrix(order, e);
                let (ours, lib) = (euler_of(order, &m), matrix_to_euler(order, &m));
                for a in 0..3 {
                    let d = crate::rotation::wrap_deg(ours[a] - lib[a]).abs();
                    worst = worst.max(d);
                }
                let back = euler_to_matrix(order, ours);
                for r in 0..3 {
                    for c in 0..3 {
                        assert!((back[r][c] - m[r][c]).abs() < 1e-12, "{order:?} {e:?}");
                    }
                }
            }
        }
        assert!(worst < 1e-9, "{worst}°");
        // At the lock: the library's convention (γ = 0), and the matrix back.
        for order in EulerOrder::ALL {
            for b in [90.0, -90.0] {
                let m = euler_to_matrix(order, [30.0, b, -50.0]);
                let (ours, lib) = (euler_of(order, &m), matrix_to_euler(order, &m));
                for a in 0..3 {
                    let d = crate::rotation::wrap_deg(ours[a] - lib[a]).abs();
                    assert!(d < 1e-9, "{order:?} {b}: {ours:?} {lib:?}");
                }
                let back = euler_to_matrix(order, ours);
                for r in 0..3 {
                    for c in 0..3 {
                        assert!((back[r][c] - m[r][c]).abs() < 1e-13, "{order:?} {b}");
                    }
                }
            }
        }
        // Next to the lock the triple still gives the matrix back.
        for order in EulerOrder::ALL {
            let m = euler_to_matrix(order, [30.0, 90.0 - 1e-7, -50.0]);
            let back = euler_to_matrix(order, euler_of(order, &m));
            for r in 0..3 {
                for c in 0..3 {
                    assert!((back[r][c] - m[r][c]).abs() < 1e-13, "{order:?}");
                }
            }
        }
    }
}
