//! The transfer: a plan for one pair of skeletons, run on any number of clips.

use ndarray::{Array2, ArrayView1, ArrayViewMut1};

use super::map::describe;
use super::{HumanJoint, HumanRest, JointMap};
use crate::fk::JointPlan;
use crate::rotation::{
    EulerOrder, IDENTITY3, Mat3, axis_matrix, mat_mul, mat_vec, matrix_to_euler, transpose,
};
use crate::{Clip, MocapError, Result, Skeleton};

fn plans(skeleton: &Skeleton) -> Vec<JointPlan> {
    (0..skeleton.len())
        .map(|i| JointPlan::of(skeleton, i))
        .collect()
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
    /// Source hips position (source world) to target hips position (target world): `A_tᵀ · k · A_s · p + lift`,
    /// `k` the ratio of leg lengths and `lift` the difference of the hip drops along the target's up axis.
    travel: Mat3,
    lift: [f64; 3],
    /// The source's hips joint and the joints from the root down to it.
    source_path: Vec<usize>,
    /// The target's joints from the root down to its hips, and which of them carries the travel.
    target_path: Vec<usize>,
    carrier: usize,
    mapped: Vec<(HumanJoint, String, String)>,
    /// The source joints whose world rotation is used: the followed ones, the hips and their ancestors.
    needed: Vec<bool>,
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
        let travel = left.map(|r| r.map(|v| v * k));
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
        Ok(Self {
            source: from.clone(),
            target: to.clone(),
            src: plans(from),
            dst: plans(to),
            roles,
            left,
            scale: k,
            travel,
            lift,
            source_path,
            needed,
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
        self.run_impl(clip, None)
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
        self.run_impl(clip, Some(base))
    }

    fn run_impl(&self, clip: &Clip, base: Option<&Clip>) -> Result<Clip> {
        if clip.skeleton() != &self.source {
            return Err(MocapError::SkeletonMismatch {
                what: "clip to retarget",
                expected: "the retargeter's source skeleton",
            });
        }
        let mut motion = match base {
            Some(b) => b.motion().to_owned(),
            None => Array2::zeros((clip.frames(), self.target.num_channels())),
        };
        let mut scratch = Scratch::new(self.src.len(), self.dst.len());
        for (row, out) in clip.motion().rows().into_iter().zip(motion.rows_mut()) {
            self.frame(row, out, &mut scratch, base.is_some());
        }
        Clip::new(self.target.clone(), clip.frame_time(), motion)
    }

    /// One frame into `out`; with `keep`, `out` holds the base frame and keeps what the retarget does not set.
    fn frame(
        &self,
        row: ArrayView1<'_, f64>,
        mut out: ArrayViewMut1<'_, f64>,
        buf: &mut Scratch,
        keep: bool,
    ) {
        // Source: world rotations of every joint, world positions down to the hips.
        for (i, jp) in self.src.iter().enumerate() {
            if !self.needed[i] {
                continue;
            }
            let local = match jp.rotation.split_first() {
                None => IDENTITY3,
                Some((&(a, c), rest)) => rest.iter().fold(axis_matrix(a, row[c]), |m, &(a, c)| {
                    then_about(&m, a, row[c])
                }),
            };
            buf.src_rot[i] = match jp.parent {
                None => local,
                Some(p) => mat_mul(&buf.src_rot[p], &local),
            };
        }
        let mut hips = [0.0; 3];
        for &i in &self.source_path {
            let jp = &self.src[i];
            let t = translation(jp, |c| row[c]);
            hips = match jp.parent {
                None => t,
                Some(p) => add(hips, mat_vec(&buf.src_rot[p], t)),
            };
        }
        // Target: rotations top-down, rest translations.
        for (j, (jp, role)) in self.dst.iter().zip(&self.roles).enumerate() {
            let parent = jp.parent.map_or(IDENTITY3, |p| buf.dst_rot[p]);
            if !keep {
                for (axis, col) in jp.position.iter().enumerate() {
                    if let Some(c) = *col {
                        out[c] = jp.offset[axis];
                    }
                }
            }
            match role {
                Role::Rest if keep => {
                    let local = match jp.rotation.split_first() {
                        None => IDENTITY3,
                        Some((&(a, c), rest)) => {
                            rest.iter().fold(axis_matrix(a, out[c]), |m, &(a, c)| {
                                then_about(&m, a, out[c])
                            })
                        }
                    };
                    buf.dst_rot[j] = mat_mul(&parent, &local);
                }
                Role::Rest => {
                    for &(_, c) in &jp.rotation {
                        out[c] = 0.0;
                    }
                    buf.dst_rot[j] = parent;
                }
                Role::Mapped {
                    source,
                    right,
                    order,
                    columns,
                } => {
                    let world = mat_mul(&mat_mul(&self.left, &buf.src_rot[*source]), right);
                    let local = mat_mul(&transpose(&parent), &world);
                    let angles = continuous(*order, &local, buf.prev[j]);
                    buf.prev[j] = Some(angles);
                    for (k, &c) in columns.iter().enumerate() {
                        out[c] = angles[k];
                    }
                    // The channels give `world` back to rounding (`matrix_to_euler`'s residual step), so the children
                    // can take it as their parent's without rebuilding it from the angles.
                    buf.dst_rot[j] = world;
                }
            }
        }
        // The travel: the target hips at the scaled source hips, through the carrier's position channels.
        let goal = add(mat_vec(&self.travel, hips), self.lift);
        let rot_of = |j: usize| self.dst[j].parent.map_or(IDENTITY3, |p| buf.dst_rot[p]);
        let mut below = [0.0; 3];
        for &j in self.target_path.iter().rev() {
            if j == self.carrier {
                break;
            }
            below = add(
                below,
                mat_vec(&rot_of(j), translation(&self.dst[j], |c| out[c])),
            );
        }
        let mut above = [0.0; 3];
        for &j in &self.target_path {
            if j == self.carrier {
                break;
            }
            let jp = &self.dst[j];
            above = add(above, mat_vec(&rot_of(j), translation(jp, |c| out[c])));
        }
        let world = [0, 1, 2].map(|a| goal[a] - below[a] - above[a]);
        let local = mat_vec(&transpose(&rot_of(self.carrier)), world);
        for (axis, col) in self.dst[self.carrier].position.iter().enumerate() {
            if let Some(c) = *col {
                out[c] = local[axis];
            }
        }
    }
}

/// Per-frame work space.
struct Scratch {
    src_rot: Vec<Mat3>,
    dst_rot: Vec<Mat3>,
    prev: Vec<Option<[f64; 3]>>,
}

impl Scratch {
    fn new(source: usize, target: usize) -> Self {
        Self {
            src_rot: vec![IDENTITY3; source],
            dst_rot: vec![IDENTITY3; target],
            prev: vec![None; target],
        }
    }
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// A joint's local translation: its offset, with position channels replacing their components.
fn translation(jp: &JointPlan, value: impl Fn(usize) -> f64) -> [f64; 3] {
    let mut t = jp.offset;
    for (axis, col) in jp.position.iter().enumerate() {
        if let Some(c) = *col {
            t[axis] = value(c);
        }
    }
    t
}

/// `m · R_axis(angle)`: only the two columns about the axis change (12 products instead of a full 27).
fn then_about(m: &Mat3, axis: usize, angle_deg: f64) -> Mat3 {
    let (s, c) = angle_deg.to_radians().sin_cos();
    let (p, q) = ((axis + 1) % 3, (axis + 2) % 3);
    let mut out = *m;
    for r in 0..3 {
        out[r][p] = c * m[r][p] + s * m[r][q];
        out[r][q] = c * m[r][q] - s * m[r][p];
    }
    out
}

/// The principal Euler triple of `m` in `order`, as [`matrix_to_euler`] defines it (middle angle in [-90°, 90°],
/// the last angle from the residual after the first, so that the triple reproduces `m` to rounding near the
/// lock), without its trigonometric rebuilding of the residual: the first angle's sine and cosine are the
/// normalised matrix entries themselves. At the lock it defers to [`matrix_to_euler`].
fn euler_of(order: EulerOrder, m: &Mat3) -> [f64; 3] {
    let [a, b, c] = order.axes();
    // +1 for the cyclic orders, as in `rotation`.
    let s = if (a + 1) % 3 == b { 1.0 } else { -1.0 };
    let cos_b = (m[a][a] * m[a][a] + m[a][b] * m[a][b]).sqrt();
    let (y, x) = (-s * m[b][c], m[c][c]);
    let r = (x * x + y * y).sqrt();
    if cos_b <= 1e-12 || r <= 1e-12 {
        return matrix_to_euler(order, m);
    }
    let beta = (s * m[a][c]).atan2(cos_b);
    let alpha = y.atan2(x);
    let (sa, ca) = (y / r, x / r);
    // Row b of R_a(α)ᵀ·m, which is row b of R_c(γ): cos γ at b, ±sin γ at a.
    let sigma = if (a + 1) % 3 == b { 1.0 } else { -1.0 };
    let nba = ca * m[b][a] + sigma * sa * m[c][a];
    let nbb = ca * m[b][b] + sigma * sa * m[c][b];
    let sin_g = if (c + 1) % 3 == b { -nba } else { nba };
    [
        alpha.to_degrees(),
        beta.to_degrees(),
        sin_g.atan2(nbb).to_degrees(),
    ]
}

/// `e` shifted by whole turns, per angle, to within 180° of `prev`.
fn near(e: [f64; 3], prev: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|a| {
        let d = prev[a] - e[a];
        if d.abs() <= 180.0 {
            e[a]
        } else {
            e[a] + 360.0 * (d / 360.0).round()
        }
    })
}

/// The Euler angles of `m` nearest `previous`: of the two solutions and their 360° shifts, the closest.
fn continuous(order: EulerOrder, m: &Mat3, previous: Option<[f64; 3]>) -> [f64; 3] {
    let principal = euler_of(order, m);
    let Some(prev) = previous else {
        return principal;
    };
    let distance = |e: &[f64; 3]| (0..3).map(|a| (e[a] - prev[a]).powi(2)).sum::<f64>();
    let a = near(principal, prev);
    let [x, y, z] = principal;
    let b = near([x + 180.0, 180.0 - y, z + 180.0], prev);
    if distance(&b) < distance(&a) { b } else { a }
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
    use crate::rotation::euler_to_matrix;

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
