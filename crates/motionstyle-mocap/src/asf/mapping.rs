//! ASF/AMC → [`Clip`]: one BVH-like joint per bone (see the module docs of [`crate::asf`]).

use ndarray::Array2;

use super::{Asf, Dof, ImportOptions};
use crate::rotation::{
    EulerOrder, IDENTITY3, Mat3, axis_matrix, euler_alternative, mat_mul, mat_vec, matrix_to_euler,
    transpose,
};
use crate::{ChannelKind, Clip, Joint, MocapError, Result, Skeleton, bounds};

/// The `file` of an [`MocapError::OutOfRange`] raised by the unit conversion (the values were in range as read).
const IMPORT: &str = "<ASF/AMC import>";

const POSITIONS: [ChannelKind; 3] = [
    ChannelKind::XPosition,
    ChannelKind::YPosition,
    ChannelKind::ZPosition,
];

/// Rotations about fixed axes, `axes[0]` applied first: `R(axes[n-1]) ··· R(axes[0])`, angles in degrees.
fn fixed_axes(axes: &[usize], angles_deg: &[f64]) -> Mat3 {
    axes.iter()
        .zip(angles_deg)
        .fold(IDENTITY3, |m, (&a, &angle)| {
            mat_mul(&axis_matrix(a, angle), &m)
        })
}

/// The Euler order whose channels reproduce a fixed-axes sequence (missing axes appended in x, y, z order, where
/// their angle is zero): the sequence applies its first axis first, an [`EulerOrder`] its last axis first.
fn channel_order(sequence: &[usize]) -> EulerOrder {
    let mut axes: Vec<usize> = sequence.to_vec();
    axes.extend((0..3).filter(|a| !sequence.contains(a)));
    EulerOrder::from_axes([axes[2], axes[1], axes[0]]).unwrap_or(EulerOrder::Zyx)
}

/// What one AMC part (root or bone) turns into, per frame.
struct Part {
    /// Column of the part's first AMC value.
    start: usize,
    dof: Vec<Dof>,
    /// Rotation sequence of the dofs (axes, first applied first) and their positions among the dofs.
    rotations: Vec<(usize, usize)>,
    /// `Some` when the joint has rotation channels.
    order: Option<EulerOrder>,
    /// `C` (the bone's `axis`) or, for the root, the pre-set orientation `O`.
    frame: Mat3,
    /// Whether the local rotation is `C·M·C⁻¹` (bones) or `O·M` (root).
    conjugate: bool,
}

impl Part {
    fn motion(&self, row: &[f64], to_deg: impl Fn(f64) -> f64) -> Mat3 {
        let axes: Vec<usize> = self.rotations.iter().map(|&(a, _)| a).collect();
        let angles: Vec<f64> = self
            .rotations
            .iter()
            .map(|&(_, k)| to_deg(row[self.start + k]))
            .collect();
        fixed_axes(&axes, &angles)
    }

    fn local(&self, motion: &Mat3) -> Mat3 {
        let m = mat_mul(&self.frame, motion);
        if self.conjugate {
            mat_mul(&m, &transpose(&self.frame))
        } else {
            m
        }
    }
}

pub(super) fn to_clip(asf: &Asf, amc: &super::Amc, options: &ImportOptions) -> Result<Clip> {
    let scale = options.scale.unwrap_or(2.54 / asf.units.length);
    for (name, v) in [("scale", scale), ("fps", options.fps)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(MocapError::InvalidParameter {
                name,
                reason: format!("must be a positive finite number, got {v}"),
            });
        }
    }
    let frame_time = 1.0 / options.fps;
    if !(bounds::MIN_FRAME_TIME..=bounds::MAX_FRAME_TIME).contains(&frame_time) {
        return Err(MocapError::InvalidParameter {
            name: "fps",
            reason: format!(
                "{:e} fps is a frame time of {frame_time:e} s, outside [{:e}, {:e}] s",
                options.fps,
                bounds::MIN_FRAME_TIME,
                bounds::MAX_FRAME_TIME
            ),
        });
    }
    if amc.values.ncols() != asf.num_values() {
        return Err(MocapError::ChannelMismatch {
            expected: asf.num_values(),
            got: amc.values.ncols(),
        });
    }
    let deg = |v: f64| asf.units.angle.to_degrees(v);
    let amc_deg = |v: f64| amc.angle.to_degrees(v);

    // Part 0 is the root, part i + 1 bone i; the same indices are the joints'.
    let mut parts = Vec::with_capacity(asf.bones.len() + 1);
    let mut start = 0;
    let root = &asf.root;
    let orientation = fixed_axes(
        &root.axis_order,
        &root.axis_order.map(|a| deg(root.orientation[a])),
    );
    parts.push(part(start, &root.order, orientation, false));
    if parts[0].order.is_none() && orientation != IDENTITY3 {
        parts[0].order = Some(channel_order(&root.axis_order));
    }
    start += root.order.len();
    for bone in &asf.bones {
        // `axis x y z ORDER`: the angles are about x, y and z; ORDER says which turns first.
        let c = fixed_axes(
            &bone.axis_order,
            &bone.axis_order.map(|a| deg(bone.axis[a])),
        );
        parts.push(part(start, &bone.dof, c, true));
        start += bone.dof.len();
    }

    let moves = |dof: &[Dof]| dof.iter().any(|d| d.rotation_axis().is_none());
    let rest_vector = |b: usize| {
        asf.bones[b]
            .direction
            .map(|d| d * asf.bones[b].length * scale)
    };
    let mut joints = Vec::with_capacity(parts.len());
    joints.push(Joint {
        name: "root".into(),
        parent: None,
        offset: root.position.map(|p| p * scale),
        channels: channels(moves(&root.order), parts[0].order),
        end_site: None,
    });
    let mut has_children = vec![false; asf.bones.len()];
    for p in asf.bones.iter().filter_map(|b| b.parent) {
        if let Some(h) = has_children.get_mut(p) {
            *h = true;
        }
    }
    for (b, bone) in asf.bones.iter().enumerate() {
        let translated = bone.parent.is_some_and(|p| moves(&asf.bones[p].dof));
        let has_children = has_children[b];
        joints.push(Joint {
            name: bone.name.clone(),
            parent: Some(bone.parent.map_or(0, |p| p + 1)),
            offset: bone.parent.map_or([0.0; 3], rest_vector),
            channels: channels(translated, parts[b + 1].order),
            end_site: (!has_children).then(|| rest_vector(b)),
        });
    }
    for joint in &joints {
        for v in joint.offset.iter().chain(joint.end_site.iter().flatten()) {
            bounds::length(*v, IMPORT, None, || {
                format!("an offset of joint `{}` (ASF units × {scale})", joint.name)
            })?;
        }
    }
    let skeleton = Skeleton::new(joints)?;

    let mut motion = Array2::zeros((amc.frames(), skeleton.num_channels()));
    let mut previous: Vec<Option<[f64; 3]>> = vec![None; parts.len()];
    for (f, row) in amc.values.rows().into_iter().enumerate() {
        let row = row.as_slice().ok_or_else(|| MocapError::InvalidParameter {
            name: "amc",
            reason: "values are not contiguous".into(),
        })?;
        let mut out = motion.row_mut(f);
        // The root's position: its pre-set position plus its translation dofs.
        if let Some(c) = skeleton.column(0, ChannelKind::XPosition) {
            let mut t = root.position;
            for (k, d) in root.order.iter().enumerate() {
                if let Some(a) = d.translation_axis() {
                    t[a] += row[k];
                }
            }
            for a in 0..3 {
                out[c + a] = t[a] * scale;
            }
        }
        for (j, p) in parts.iter().enumerate() {
            let m = p.motion(row, amc_deg);
            if let Some(order) = p.order {
                let angles = continuous(order, &p.local(&m), previous[j]);
                previous[j] = Some(angles);
                let c = skeleton.channel_range(j).end - 3;
                for a in 0..3 {
                    out[c + a] = angles[a];
                }
            }
            if j > 0 && moves(&p.dof) {
                let bone = &asf.bones[j - 1];
                let translation = child_translation(bone, p, &m, row);
                for child in skeleton.children(j) {
                    let c = skeleton.channel_range(child).start;
                    for a in 0..3 {
                        out[c + a] = translation[a] * scale;
                    }
                }
            }
        }
    }
    for (c, channel) in skeleton.channels().enumerate() {
        if channel.kind.is_position() {
            for (f, v) in motion.column(c).iter().enumerate() {
                bounds::length(*v, IMPORT, None, || {
                    let name = &skeleton.joint(channel.joint).name;
                    let kind = channel.kind.bvh_name();
                    format!(
                        "channel {name}.{kind} of frame {} (ASF units × {scale})",
                        f + 1
                    )
                })?;
            }
        }
    }
    Clip::new(skeleton, frame_time, motion)
}

fn part(start: usize, dof: &[Dof], frame: Mat3, conjugate: bool) -> Part {
    let rotations: Vec<(usize, usize)> = dof
        .iter()
        .enumerate()
        .filter_map(|(k, d)| d.rotation_axis().map(|a| (a, k)))
        .collect();
    let axes: Vec<usize> = rotations.iter().map(|&(a, _)| a).collect();
    Part {
        start,
        dof: dof.to_vec(),
        order: (!rotations.is_empty()).then(|| channel_order(&axes)),
        rotations,
        frame,
        conjugate,
    }
}

fn channels(positions: bool, order: Option<EulerOrder>) -> Vec<ChannelKind> {
    let rotations = [
        ChannelKind::XRotation,
        ChannelKind::YRotation,
        ChannelKind::ZRotation,
    ];
    let mut out = if positions {
        POSITIONS.to_vec()
    } else {
        Vec::new()
    };
    if let Some(o) = order {
        out.extend(o.axes().map(|a| rotations[a]));
    }
    out
}

/// Where bone `bone`'s children start, in its rotated frame: `C·Mᵀ·t + (length + l)·direction` (ASF units).
fn child_translation(bone: &super::Bone, p: &Part, m: &Mat3, row: &[f64]) -> [f64; 3] {
    let mut t = [0.0; 3];
    let mut l = 0.0;
    for (k, d) in p.dof.iter().enumerate() {
        match (d.translation_axis(), d) {
            (Some(a), _) => t[a] = row[p.start + k],
            (None, Dof::L) => l = row[p.start + k],
            _ => {}
        }
    }
    let shifted = mat_vec(&p.frame, mat_vec(&transpose(m), t));
    [0, 1, 2].map(|a| shifted[a] + (bone.length + l) * bone.direction[a])
}

/// The Euler angles of `m` nearest `previous`: of the two solutions and their 360° shifts, the closest.
fn continuous(order: EulerOrder, m: &Mat3, previous: Option<[f64; 3]>) -> [f64; 3] {
    let principal = matrix_to_euler(order, m);
    let Some(prev) = previous else {
        return principal;
    };
    let near = |e: [f64; 3]| -> [f64; 3] {
        [0, 1, 2].map(|a| e[a] + 360.0 * ((prev[a] - e[a]) / 360.0).round())
    };
    let distance = |e: &[f64; 3]| (0..3).map(|a| (e[a] - prev[a]).powi(2)).sum::<f64>();
    let a = near(principal);
    let b = near(euler_alternative(order, principal));
    if distance(&b) < distance(&a) { b } else { a }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rotation::euler_to_matrix;

    fn close(a: &Mat3, b: &Mat3) -> bool {
        (0..3).all(|i| (0..3).all(|j| (a[i][j] - b[i][j]).abs() < 1e-12))
    }

    #[test]
    fn fixed_axes_first_listed_turns_first() {
        // `XYZ` with (a, b, c) about fixed axes is Rz(c)·Ry(b)·Rx(a): BVH channels `Z Y X`.
        let m = fixed_axes(&[0, 1, 2], &[10.0, -20.0, 30.0]);
        assert!(close(
            &m,
            &euler_to_matrix(EulerOrder::Zyx, [30.0, -20.0, 10.0])
        ));
        let m = fixed_axes(&[2, 0], &[15.0, 40.0]);
        assert!(close(
            &m,
            &mat_mul(&axis_matrix(0, 40.0), &axis_matrix(2, 15.0))
        ));
    }

    #[test]
    fn channel_orders_reproduce_partial_dof_sequences() {
        assert_eq!(channel_order(&[0, 1, 2]), EulerOrder::Zyx);
        assert_eq!(channel_order(&[0, 2]), EulerOrder::Yzx);
        assert_eq!(channel_order(&[1]), EulerOrder::Zxy);
        assert_eq!(channel_order(&[2, 1, 0]), EulerOrder::Xyz);
        // The missing axis has angle zero, so the partial sequence is exact in the chosen order.
        let m = fixed_axes(&[0, 2], &[25.0, -60.0]);
        let e = matrix_to_euler(EulerOrder::Yzx, &m);
        assert!(e[0].abs() < 1e-12 && (e[1] + 60.0).abs() < 1e-12 && (e[2] - 25.0).abs() < 1e-12);
    }

    #[test]
    fn euler_angles_follow_the_previous_frame_across_the_wrap() {
        let m = euler_to_matrix(EulerOrder::Zyx, [-10.0, 20.0, 30.0]);
        let e = continuous(EulerOrder::Zyx, &m, Some([349.0, 21.0, 29.0]));
        assert!(
            (e[0] - 350.0).abs() < 1e-9 && (e[1] - 20.0).abs() < 1e-9 && (e[2] - 30.0).abs() < 1e-9
        );
        // Near the other solution, the other solution is taken.
        let other = euler_alternative(EulerOrder::Zyx, [-10.0, 20.0, 30.0]);
        let e = continuous(EulerOrder::Zyx, &m, Some(other));
        assert!(
            (0..3).all(|a| (e[a] - other[a]).abs() < 1e-9),
            "{e:?} vs {other:?}"
        );
    }
}
