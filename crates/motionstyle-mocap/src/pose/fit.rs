//! Fitting a [`PoseEncoder`] to a training set.

use ndarray::{Array1, ArrayView1};

use super::branch::{MeanRotation, circular_mean};
use super::heading::{
    RootChain, chain_joints, heading_of, local_rotation, position_columns, turn_in_frame,
};
use super::{
    Coding, LearnedJoint, PoseEncoder, PoseEncoderParams, Representation, ValidPoseEncoderParams,
};
use crate::rotation::{IDENTITY3, Quat, euler_to_matrix, mat_mul};
use crate::{Clip, MocapError, Result, Skeleton};

/// Per-column minimum, maximum, sum and first value over every frame of every clip.
struct ColumnStats {
    min: Vec<f64>,
    max: Vec<f64>,
    sum: Vec<f64>,
    first: Vec<f64>,
    count: usize,
}

impl ColumnStats {
    fn new(clips: &[&Clip]) -> Option<Self> {
        let first = clips
            .iter()
            .find(|c| c.frames() > 0)?
            .motion()
            .row(0)
            .to_vec();
        let n = first.len();
        let mut s = Self {
            min: first.clone(),
            max: first.clone(),
            sum: vec![0.0; n],
            first,
            count: 0,
        };
        for clip in clips {
            for row in clip.motion().rows() {
                for (c, &v) in row.iter().enumerate() {
                    s.min[c] = s.min[c].min(v);
                    s.max[c] = s.max[c].max(v);
                    s.sum[c] += v;
                }
                s.count += 1;
            }
        }
        Some(s)
    }

    fn constant(&self, column: usize, tolerance: f64) -> bool {
        self.max[column] - self.min[column] <= tolerance
    }
}

fn invalid_clips(reason: String) -> MocapError {
    MocapError::InvalidParameter {
        name: "clips",
        reason,
    }
}

impl PoseEncoderParams {
    /// Checks the parameters, then fits: [`PoseEncoderParams::check`] and [`ValidPoseEncoderParams::fit`].
    ///
    /// # Errors
    /// As those two.
    pub fn fit(&self, clips: &[&Clip]) -> Result<PoseEncoder> {
        self.clone().check()?.fit(clips)
    }
}

impl ValidPoseEncoderParams {
    /// Fits the encoding to a training set: which columns are learned, the constant channels and the values written
    /// back for everything not learned, the root chain, each joint's mean rotation and canonical Euler branch.
    ///
    /// The decoded clips use the first clip's skeleton (offsets) and frame time.
    ///
    /// # Errors
    /// [`MocapError::InvalidParameter`] (`clips`) for an empty training set, a set without frames, a clip whose
    /// skeleton layout differs from clip 0 (the message names its index), or rotation channels above the body joint
    /// that vary; (`normalise_heading`) when heading normalisation is on and the body joint has not three rotation
    /// channels; [`MocapError::NonFinite`] for a NaN or infinite value in a clip; the errors of
    /// [`PoseEncoderParams::dropped_joints`].
    pub fn fit(&self, clips: &[&Clip]) -> Result<PoseEncoder> {
        let Some(first_clip) = clips.first() else {
            return Err(invalid_clips("the training set has no clip".into()));
        };
        let skeleton = first_clip.skeleton();
        if let Some(i) = clips
            .iter()
            .position(|c| !c.skeleton().same_layout(skeleton))
        {
            return Err(invalid_clips(format!(
                "clip {i} has a different skeleton layout (joints, parents or channels) from clip 0"
            )));
        }
        // Clips are finite when built, but `motion_mut` can write anything; min/max would hide a NaN.
        for clip in clips {
            if let Some((frame, channel)) = crate::skeleton::first_non_finite(clip.motion()) {
                return Err(MocapError::NonFinite { frame, channel });
            }
        }
        let dropped = self.dropped_joints(skeleton)?;
        let stats = ColumnStats::new(clips)
            .ok_or_else(|| invalid_clips("the training clips have no frame".into()))?;
        let tol = self.constant_tolerance;
        let constant: Vec<bool> = (0..skeleton.num_channels())
            .map(|c| stats.constant(c, tol))
            .collect();
        let chain = root_chain(skeleton, &stats, &constant)?;
        let body = chain.body();
        let heading_on = self.normalise_heading;
        if heading_on && skeleton.joint(body).rotation_order().is_none() {
            return Err(MocapError::InvalidParameter {
                name: "normalise_heading",
                reason: format!(
                    "the body joint `{}` needs three rotation channels to be turned to the heading",
                    skeleton.joint(body).name
                ),
            });
        }
        let up = self.up.index();
        let channel_names = skeleton.channel_names();
        // A mask, not a search of the chain per joint (a long chain would make that quadratic).
        let mut above = vec![false; skeleton.len()];
        for &j in &chain.joints[..chain.joints.len() - 1] {
            above[j] = true;
        }
        let orders: Vec<_> = skeleton
            .joints()
            .iter()
            .map(|j| j.rotation_order())
            .collect();

        // Mean rotations, the body's taken in each clip's heading frame so that walks in opposite directions agree.
        let mut means = vec![MeanRotation::default(); skeleton.len()];
        for clip in clips {
            let m = clip.motion();
            let turn = if heading_on && clip.frames() > 0 {
                let (a, b) = (
                    chain.translation(m.row(0)),
                    chain.translation(m.row(m.nrows() - 1)),
                );
                let scale = a.iter().chain(&b).fold(0.0_f64, |s, v| s.max(v.abs()));
                let h = heading_of([0, 1, 2].map(|i| b[i] - a[i]), up, scale);
                turn_in_frame(&chain.body_parent_rotation(), up, -h)
            } else {
                IDENTITY3
            };
            for row in m.rows() {
                for (j, mean) in means.iter_mut().enumerate() {
                    if let Some(order) = orders[j] {
                        let r = euler_to_matrix(order, rotation_triple(skeleton, j, row));
                        let r = if j == body { mat_mul(&turn, &r) } else { r };
                        mean.add(Quat::from_matrix(&r));
                    }
                }
            }
        }

        let mut write_back = stats.first.clone();
        for (c, wb) in write_back.iter_mut().enumerate() {
            if !constant[c] {
                *wb = stats.sum[c] / stats.count as f64;
            }
        }
        let mut joints = Vec::new();
        let mut pose_names = Vec::new();
        for (j, joint) in skeleton.joints().iter().enumerate() {
            let rot_cols = skeleton.rotation_columns(j);
            if rot_cols.is_empty() {
                continue;
            }
            let is_body = heading_on && j == body;
            let learned: Vec<bool> = rot_cols.iter().map(|&c| is_body || !constant[c]).collect();
            // Circular means serve joints without a full Euler order; full ones write their mean rotation back.
            let reference: Vec<f64> = match orders[j] {
                Some(order) => means[j].mean().to_euler(order).to_vec(),
                None => rot_cols
                    .iter()
                    .map(|&c| {
                        circular_mean(clips.iter().flat_map(|cl| cl.motion().column(c).to_vec()))
                    })
                    .collect(),
            };
            for (&c, &r) in rot_cols.iter().zip(&reference) {
                if !constant[c] {
                    write_back[c] = r;
                }
            }
            let above_body = above[j];
            if dropped[j] || above_body || !learned.iter().any(|&l| l) {
                continue;
            }
            let first_feature = pose_names.len();
            let coding = match (orders[j], self.representation) {
                (Some(order), Representation::Euler) => {
                    let columns = [rot_cols[0], rot_cols[1], rot_cols[2]];
                    let learned = [learned[0], learned[1], learned[2]];
                    for (&c, _) in columns.iter().zip(learned).filter(|(_, l)| *l) {
                        pose_names.push(channel_names[c].clone());
                    }
                    Coding::Euler {
                        order,
                        columns,
                        learned,
                        reference: [reference[0], reference[1], reference[2]],
                        // A constant channel is written back as it was: the branch must not move it.
                        allow_alternative: learned.iter().all(|&l| l),
                    }
                }
                (Some(order), Representation::RotationVector) => {
                    for axis in ["x", "y", "z"] {
                        pose_names.push(format!("{}.rotvec_{axis}", joint.name));
                    }
                    Coding::RotationVector {
                        order,
                        columns: [rot_cols[0], rot_cols[1], rot_cols[2]],
                        mean: means[j].mean(),
                        reference: [reference[0], reference[1], reference[2]],
                    }
                }
                (None, _) => {
                    let (columns, reference): (Vec<usize>, Vec<f64>) = rot_cols
                        .iter()
                        .zip(&reference)
                        .zip(&learned)
                        .filter(|(_, l)| **l)
                        .map(|((&c, &r), _)| (c, r))
                        .unzip();
                    for &c in &columns {
                        pose_names.push(channel_names[c].clone());
                    }
                    Coding::Angles { columns, reference }
                }
            };
            joints.push(LearnedJoint {
                joint: j,
                coding,
                first_feature,
                is_body,
            });
        }
        Ok(PoseEncoder {
            skeleton: skeleton.clone(),
            frame_time: first_clip.frame_time(),
            representation: self.representation,
            normalise_heading: heading_on,
            up: self.up,
            dropped,
            constant,
            write_back,
            chain,
            joints,
            pose_names: pose_names.into(),
            checked: Default::default(),
        })
    }
}

/// A full-order joint's rotation channels on one frame, in the order the file lists them.
pub(super) fn rotation_triple(
    skeleton: &Skeleton,
    joint: usize,
    row: ArrayView1<'_, f64>,
) -> [f64; 3] {
    let mut e = [0.0; 3];
    let mut i = 0;
    for (k, c) in skeleton
        .joint(joint)
        .channels
        .iter()
        .zip(skeleton.channel_range(joint))
    {
        if k.is_rotation() && i < 3 {
            e[i] = row[c];
            i += 1;
        }
    }
    e
}

/// The root chain of the training skeleton; the joints above the body joint must not rotate.
fn root_chain(skeleton: &Skeleton, stats: &ColumnStats, constant: &[bool]) -> Result<RootChain> {
    let joints = chain_joints(skeleton);
    let first = Array1::from(stats.first.clone());
    let mut parent_rotation = Vec::with_capacity(joints.len());
    let mut world = IDENTITY3;
    for (i, &j) in joints.iter().enumerate() {
        parent_rotation.push(world);
        if i + 1 == joints.len() {
            break;
        }
        if let Some(c) = skeleton.channel_range(j).find(|&c| {
            skeleton.joint(j).channels[c - skeleton.channel_range(j).start].is_rotation()
                && !constant[c]
        }) {
            return Err(invalid_clips(format!(
                "joint `{}` sits above the body joint `{}` but its channel {} rotates; the encoding turns the body \
                 joint only",
                skeleton.joint(j).name,
                skeleton.joint(joints[joints.len() - 1]).name,
                skeleton.channel_names()[c]
            )));
        }
        world = mat_mul(&world, &local_rotation(skeleton, j, first.view()));
    }
    let position_columns: Vec<[Option<usize>; 3]> = joints
        .iter()
        .map(|&j| position_columns(skeleton, j))
        .collect();
    let varies = |cols: &[Option<usize>; 3]| cols.iter().flatten().any(|&c| !constant[c]);
    let has_any = |cols: &[Option<usize>; 3]| cols.iter().any(Option::is_some);
    // The translation goes back where the data carries it: the deepest chain joint whose position varies.
    let translation_joint = position_columns
        .iter()
        .rposition(varies)
        .or_else(|| position_columns.iter().rposition(has_any));
    Ok(RootChain {
        joints,
        parent_rotation,
        position_columns,
        translation_joint,
    })
}
