//! The root chain, its translation, and the walker's heading.

use ndarray::ArrayView1;
use serde::{Deserialize, Serialize};

use crate::rotation::{IDENTITY3, Mat3, axis_matrix, mat_mul, mat_vec, transpose};
use crate::{ChannelKind, Skeleton};

/// The joints from the skeleton's root down to the body (pelvis) joint, and the constant rotations above them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(super) struct RootChain {
    /// Joint indices, root first; the last one is the body joint whose orientation is normalised.
    pub joints: Vec<usize>,
    /// World rotation of each chain joint's parent (identity for the root), from the constant rotation channels
    /// of the joints above it.
    pub parent_rotation: Vec<Mat3>,
    /// Per chain joint, the columns of its x, y and z position channels (`None` where it has none).
    pub position_columns: Vec<[Option<usize>; 3]>,
    /// Index into `joints` of the joint whose position channels receive the decoded translation.
    pub translation_joint: Option<usize>,
}

impl RootChain {
    /// The body joint.
    pub fn body(&self) -> usize {
        self.joints[self.joints.len() - 1]
    }

    /// World rotation of the body joint's parent.
    pub fn body_parent_rotation(&self) -> Mat3 {
        self.parent_rotation[self.parent_rotation.len() - 1]
    }

    /// The translation the channels give the body joint on one frame (a row of the motion matrix): the sum over the
    /// chain of each joint's position channels turned by its parent's world rotation. Offsets are left out, so two
    /// actors of different size standing on the same spot give the same value.
    pub fn translation(&self, row: ArrayView1<'_, f64>) -> [f64; 3] {
        let mut t = [0.0; 3];
        for (cols, rot) in self.position_columns.iter().zip(&self.parent_rotation) {
            let p = cols.map(|c| c.map_or(0.0, |c| row[c]));
            let w = mat_vec(rot, p);
            for i in 0..3 {
                t[i] += w[i];
            }
        }
        t
    }

    /// Writes translation `t` into the translation joint's position channels of `row`, the other chain joints'
    /// position channels being already in `row`. Components the joint has no channel for are lost.
    pub fn set_translation(&self, row: &mut [f64], t: [f64; 3]) {
        let Some(k) = self.translation_joint else {
            return;
        };
        let mut rest = [0.0; 3];
        for (i, (cols, rot)) in self
            .position_columns
            .iter()
            .zip(&self.parent_rotation)
            .enumerate()
        {
            if i != k {
                let w = mat_vec(rot, cols.map(|c| c.map_or(0.0, |c| row[c])));
                for a in 0..3 {
                    rest[a] += w[a];
                }
            }
        }
        let own = mat_vec(
            &transpose(&self.parent_rotation[k]),
            [0, 1, 2].map(|a| t[a] - rest[a]),
        );
        for (a, c) in self.position_columns[k].iter().enumerate() {
            if let Some(c) = c {
                row[*c] = own[a];
            }
        }
    }
}

/// The chain from joint 0 down through single-child joints to the first joint with several children (or none).
pub(super) fn chain_joints(skeleton: &Skeleton) -> Vec<usize> {
    let mut chain = vec![0];
    loop {
        let last = chain[chain.len() - 1];
        let mut kids = skeleton.children(last);
        match (kids.next(), kids.next()) {
            (Some(only), None) => chain.push(only),
            _ => return chain,
        }
    }
}

/// The local rotation of joint `joint` on one frame: its rotation channels composed in the order the file lists
/// them (whatever their number).
pub(super) fn local_rotation(skeleton: &Skeleton, joint: usize, row: ArrayView1<'_, f64>) -> Mat3 {
    let range = skeleton.channel_range(joint);
    let mut m = IDENTITY3;
    for (k, c) in skeleton.joint(joint).channels.iter().zip(range) {
        if k.is_rotation() {
            m = mat_mul(&m, &axis_matrix(k.axis(), row[c]));
        }
    }
    m
}

/// The columns of a joint's x, y, z position channels.
pub(super) fn position_columns(skeleton: &Skeleton, joint: usize) -> [Option<usize>; 3] {
    [
        ChannelKind::XPosition,
        ChannelKind::YPosition,
        ChannelKind::ZPosition,
    ]
    .map(|k| skeleton.column(joint, k))
}

/// The two horizontal axes for vertical axis `up`, in the order (forward, lateral) such that a turn about `up`
/// by +90° takes forward to lateral.
pub(super) fn horizontal_axes(up: usize) -> (usize, usize) {
    ((up + 1) % 3, (up + 2) % 3)
}

/// The heading (degrees) of a horizontal travel `d`: the angle about `up` that turns the forward axis onto `d`'s
/// horizontal part; 0 when the walker does not travel (no direction to speak of).
pub(super) fn heading_of(d: [f64; 3], up: usize, scale: f64) -> f64 {
    let (f, l) = horizontal_axes(up);
    let n = d[f].hypot(d[l]);
    // A travel at rounding level of the positions has no meaningful direction.
    if n <= 1e-12 * scale.max(1.0) {
        0.0
    } else {
        d[l].atan2(d[f]).to_degrees()
    }
}

/// `Rᵀ · Y(θ) · R`: the turn about the world vertical by `θ`, seen in a frame rotated by `R`.
pub(super) fn turn_in_frame(r: &Mat3, up: usize, theta_deg: f64) -> Mat3 {
    mat_mul(&transpose(r), &mat_mul(&axis_matrix(up, theta_deg), r))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heading_of_the_forward_axis_is_zero_and_turns_match() {
        // y up: forward is z, a +90° turn about y takes z to x.
        assert_eq!(heading_of([0.0, 0.0, 5.0], 1, 1.0), 0.0);
        assert!((heading_of([3.0, 7.0, 0.0], 1, 1.0) - 90.0).abs() < 1e-12);
        assert!((heading_of([0.0, 0.0, -2.0], 1, 1.0).abs() - 180.0).abs() < 1e-12);
        for up in 0..3 {
            let (f, l) = horizontal_axes(up);
            let mut e = [0.0; 3];
            e[f] = 1.0;
            let turned = mat_vec(&axis_matrix(up, 90.0), e);
            assert!((turned[l] - 1.0).abs() < 1e-15, "up {up}");
            let d = mat_vec(&axis_matrix(up, 33.0), e);
            assert!((heading_of(d, up, 1.0) - 33.0).abs() < 1e-12);
        }
        assert_eq!(heading_of([0.0, 9.0, 0.0], 1, 1.0), 0.0);
    }
}
