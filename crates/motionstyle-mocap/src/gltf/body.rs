//! The stick body: a box along every bone, skinned to the joint that carries it, so that viewers which draw
//! meshes only (most of them) show the animated skeleton.
//!
//! # The shapes
//! - **Bones**: a box from a joint to each child whose translation never changes (a rigid link), and from a
//!   joint to its End Site. A child whose translation is animated (Bandai's hips under a still `joint_Root`, a
//!   moving leg) gets no box: the link between them stretches, and a rigid box drawn along it would stay where the
//!   rest pose put it while the body walks away. Links shorter than [`MIN_LENGTH`] are skipped.
//! - **Ends**: a joint that ends a box but starts none (Bandai's head, hands and toes, whose End Sites have no
//!   length) gets a cap, a wider, short box pointing on along its incoming bone, so that a head or a hand is
//!   drawn; a box to an End Site from a joint that starts no other box (the synthetic walkers' head, fingertips
//!   and toes) is drawn as wide as a cap for the same reason.
//! - **Size**: every box is `2 × HALF_WIDTH × span` thick, where `span` is the longest path along the bones
//!   (hand to opposite foot on a human: 1.97 m on the actor of Bandai's `dataset-2_walk_normal_001`, 2.59 m on a
//!   default synthetic walker, so boxes 4.7 and 6.2 cm thick): the thickness follows the body, not its units or
//!   rest pose.
//!
//! Each box has 24 vertices (four per face, so that each face has its own flat normal) and 12 triangles wound
//! counter-clockwise seen from outside. Every vertex has one joint with weight 1 (`JOINTS_0` = `[j, 0, 0, 0]`,
//! `WEIGHTS_0` = `[1, 0, 0, 0]`): the box moves rigidly with its joint. Positions are in the bind pose, the rest
//! pose in metres, where the inverse bind matrices are taken.

use crate::{MocapError, Result, Skeleton, bounds};

/// Shortest bone drawn, in metres (a micrometre: zero-length End Sites and coincident joints are not bones).
const MIN_LENGTH: f64 = 1e-6;

/// Half the thickness of a bone's box, as a fraction of the body's span.
const HALF_WIDTH: f64 = 0.012;

/// A cap's half thickness and its length, in bone half widths; it starts this far behind its joint.
const CAP_HALF_WIDTH: f64 = 1.5;
const CAP_LENGTH: f64 = 5.0;
const CAP_BEHIND: f64 = 0.5;

/// The body's vertex attributes and triangles, ready for accessors.
#[derive(Debug, Default)]
pub(super) struct Body {
    /// Three per vertex, metres, in the bind pose.
    pub positions: Vec<f32>,
    /// Three per vertex, unit length.
    pub normals: Vec<f32>,
    /// Four per vertex: the carrying joint, then three unused slots.
    pub joints: Vec<u16>,
    /// Four per vertex: `1, 0, 0, 0`.
    pub weights: Vec<f32>,
    /// Three per triangle, counter-clockwise seen from outside.
    pub indices: Vec<u32>,
}

/// A box from `from` to `to` (metres), `half_width` thick each side, carried by `joint`.
#[derive(Clone, Copy, Debug)]
struct Segment {
    joint: usize,
    from: [f64; 3],
    to: [f64; 3],
    half_width: f64,
}

type V3 = [f64; 3];

fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn mul(a: V3, k: f64) -> V3 {
    [a[0] * k, a[1] * k, a[2] * k]
}

fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn norm(a: V3) -> f64 {
    dot(a, a).sqrt()
}

/// The stick body of `skeleton` in its rest pose. `world` holds each joint's rest position in metres, `animated`
/// whether its translation is animated, `scale` the metres per file unit (for the End Sites); `file` names the
/// output in errors.
///
/// # Errors
/// [`MocapError::InvalidParameter`] (`body`) when no bone is long enough to draw or the skeleton has more joints
/// than `JOINTS_0` can index (65 536); [`MocapError::OutOfRange`] when a vertex would not fit an `f32`.
pub(super) fn build(
    skeleton: &Skeleton,
    world: &[V3],
    animated: &[bool],
    scale: f64,
    file: &str,
) -> Result<Body> {
    if skeleton.len() > usize::from(u16::MAX) + 1 {
        return Err(MocapError::InvalidParameter {
            name: "body",
            reason: format!("{} joints: JOINTS_0 indexes at most 65536", skeleton.len()),
        });
    }
    // Bones, with the joint they end at (`None` for an End Site), in skeleton order.
    let mut bones: Vec<(Segment, Option<usize>)> = Vec::new();
    for (j, joint) in skeleton.joints().iter().enumerate() {
        if let Some(p) = joint.parent
            && !animated[j]
        {
            bones.push((segment(p, world[p], world[j]), Some(j)));
        }
        if let Some(end) = joint.end_site {
            bones.push((segment(j, world[j], add(world[j], mul(end, scale))), None));
        }
    }
    bones.retain(|(s, _)| norm(sub(s.to, s.from)) >= MIN_LENGTH);
    let span = span(skeleton.len(), &bones);
    if span < MIN_LENGTH {
        return Err(MocapError::InvalidParameter {
            name: "body",
            reason: format!(
                "the skeleton has no bone of {MIN_LENGTH} m or more to draw (its joints coincide, or every \
                 link between them is animated)"
            ),
        });
    }
    let w = HALF_WIDTH * span;
    let mut starts = vec![false; skeleton.len()];
    for (s, _) in &bones {
        starts[s.joint] = true;
    }
    let mut segments: Vec<Segment> = Vec::with_capacity(bones.len() + 8);
    let mut others = vec![0_usize; skeleton.len()];
    for (s, end) in &bones {
        if end.is_some() {
            others[s.joint] += 1;
        }
    }
    for (s, end) in &bones {
        let terminal = end.is_none() && others[s.joint] == 0;
        let half_width = if terminal { CAP_HALF_WIDTH * w } else { w };
        segments.push(Segment { half_width, ..*s });
        if let Some(c) = *end
            && !starts[c]
        {
            let d = mul(sub(s.to, s.from), 1.0 / norm(sub(s.to, s.from)));
            segments.push(Segment {
                joint: c,
                from: sub(s.to, mul(d, CAP_BEHIND * w)),
                to: add(s.to, mul(d, (CAP_LENGTH - CAP_BEHIND) * w)),
                half_width: CAP_HALF_WIDTH * w,
            });
        }
    }
    let mut body = Body::default();
    for s in &segments {
        push_box(&mut body, s, file, || {
            format!(
                "a vertex of the body's box on joint `{}` in metres",
                skeleton.joint(s.joint).name
            )
        })?;
    }
    Ok(body)
}

fn segment(joint: usize, from: V3, to: V3) -> Segment {
    Segment {
        joint,
        from,
        to,
        half_width: 0.0,
    }
}

/// The longest path along the bones (metres): the diameter of the forest they form, End Sites as leaves.
/// Children come after their parents in a skeleton, so one pass from the last joint gives each joint's longest
/// path down.
fn span(joints: usize, bones: &[(Segment, Option<usize>)]) -> f64 {
    let mut down = vec![0.0_f64; joints];
    let mut best = vec![[0.0_f64; 2]; joints];
    for (s, end) in bones.iter().rev() {
        let reach = norm(sub(s.to, s.from)) + end.map_or(0.0, |c| down[c]);
        let top = &mut best[s.joint];
        if reach > top[0] {
            *top = [reach, top[0]];
        } else if reach > top[1] {
            top[1] = reach;
        }
        down[s.joint] = top[0];
    }
    best.iter().map(|b| b[0] + b[1]).fold(0.0, f64::max)
}

/// The unit vectors `u`, `v` across the unit direction `d`, with `u × v = d`. `u` is the world axis least
/// aligned with `d`, made perpendicular to it (the first such axis on a tie, so the output is deterministic).
fn across(d: V3) -> (V3, V3) {
    let mut axis = 0;
    for a in 1..3 {
        if d[a].abs() < d[axis].abs() {
            axis = a;
        }
    }
    let mut r = [0.0; 3];
    r[axis] = 1.0;
    let u = sub(r, mul(d, dot(r, d)));
    let u = mul(u, 1.0 / norm(u));
    (u, cross(d, u))
}

/// Appends the 24 vertices and 12 triangles of `s`'s box.
fn push_box(body: &mut Body, s: &Segment, file: &str, what: impl Fn() -> String) -> Result<()> {
    let axis = sub(s.to, s.from);
    let length = norm(axis);
    let d = mul(axis, 1.0 / length);
    let (u, v) = across(d);
    let centre = mul(add(s.from, s.to), 0.5);
    let (hu, hv, hd) = (
        mul(u, s.half_width),
        mul(v, s.half_width),
        mul(d, length / 2.0),
    );
    // Each face: its outward normal `n`, two half edges with e1 × e2 along n (so that the corners below run
    // counter-clockwise seen from outside) and the offset of its centre from the box's. (u, v, d) is
    // right-handed: u × v = d, v × d = u, d × u = v. The first face is the far end, the second the near end.
    let minus = |a: V3| mul(a, -1.0);
    let faces = [
        (d, hu, hv, hd),
        (minus(d), hv, hu, minus(hd)),
        (u, hv, hd, hu),
        (minus(u), hd, hv, minus(hu)),
        (v, hd, hu, hv),
        (minus(v), hu, hd, minus(hv)),
    ];
    let joint = u16::try_from(s.joint).map_err(|_| MocapError::InvalidParameter {
        name: "body",
        reason: format!("joint {} is beyond what JOINTS_0 indexes", s.joint),
    })?;
    for (n, e1, e2, out) in faces {
        let c = add(centre, out);
        let base =
            u32::try_from(body.positions.len() / 3).map_err(|_| MocapError::InvalidParameter {
                name: "body",
                reason: "more vertices than a 32-bit index reaches".into(),
            })?;
        for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            for x in add(c, add(mul(e1, a), mul(e2, b))) {
                body.positions.push(bounds::to_f32(x, file, &what)?);
            }
            // Unit vectors: every component in [-1, 1].
            body.normals.extend(n.map(|x| x as f32));
            body.joints.extend([joint, 0, 0, 0]);
            body.weights.extend([1.0, 0.0, 0.0, 0.0]);
        }
        body.indices
            .extend([base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ChannelKind, Joint};

    fn joint(name: &str, parent: Option<usize>, offset: V3, end_site: Option<V3>) -> Joint {
        Joint {
            name: name.into(),
            parent,
            offset,
            channels: vec![ChannelKind::ZRotation],
            end_site,
        }
    }

    /// Root, a 1 m spine going up, an arm of 0.5 m along x ending in a zero End Site (a cap), and a leg down
    /// 0.8 m with a 0.2 m End Site.
    fn skeleton() -> (Skeleton, Vec<V3>) {
        let s = Skeleton::new(vec![
            joint("root", None, [0.0; 3], None),
            joint("spine", Some(0), [0.0, 1.0, 0.0], None),
            joint("hand", Some(1), [0.5, 0.0, 0.0], Some([0.0; 3])),
            joint("foot", Some(0), [0.0, -0.8, 0.0], Some([0.0, 0.0, 0.2])),
        ])
        .unwrap();
        let world = vec![[0.0; 3], [0.0, 1.0, 0.0], [0.5, 1.0, 0.0], [0.0, -0.8, 0.0]];
        (s, world)
    }

    #[test]
    fn every_face_winds_counter_clockwise_around_its_outward_normal() {
        let (s, world) = skeleton();
        let body = build(&s, &world, &[false; 4], 1.0, "t").unwrap();
        let p = |i: u32| -> V3 {
            let k = 3 * i as usize;
            [0, 1, 2].map(|a| f64::from(body.positions[k + a]))
        };
        let n = |i: u32| -> V3 {
            let k = 3 * i as usize;
            [0, 1, 2].map(|a| f64::from(body.normals[k + a]))
        };
        // Four bones (spine, arm, leg, foot's End Site) and one cap (the hand): five boxes.
        assert_eq!(body.positions.len(), 5 * 24 * 3);
        assert_eq!(body.indices.len(), 5 * 36);
        for (b, tris) in body.indices.chunks(36).enumerate() {
            let verts: Vec<V3> = (0..24).map(|k| p(24 * b as u32 + k)).collect();
            let centre = mul(verts.iter().fold([0.0; 3], |a, v| add(a, *v)), 1.0 / 24.0);
            for t in tris.chunks(3) {
                let normal = cross(sub(p(t[1]), p(t[0])), sub(p(t[2]), p(t[0])));
                let area = norm(normal);
                assert!(area > 1e-6, "degenerate triangle {t:?}");
                // Along the vertex normal, and pointing away from the box's centre.
                assert!(
                    (dot(normal, n(t[0])) / area - 1.0).abs() < 1e-6,
                    "box {b}: winding {t:?}"
                );
                assert!(
                    dot(n(t[0]), sub(p(t[0]), centre)) > 0.0,
                    "box {b}: normal inward"
                );
            }
        }
        for k in 0..body.normals.len() / 3 {
            let l = norm([0, 1, 2].map(|a| f64::from(body.normals[3 * k + a])));
            assert!((l - 1.0).abs() < 1e-6, "normal {k} has length {l}");
        }
    }

    #[test]
    fn boxes_span_their_bones_and_are_carried_by_the_parent_joint() {
        let (s, world) = skeleton();
        let body = build(&s, &world, &[false; 4], 1.0, "t").unwrap();
        // Longest path: hand → spine → root → foot → End Site: 0.5 + 1 + 0.8 + 0.2.
        let w = HALF_WIDTH * 2.5;
        let boxes: Vec<(u16, V3, V3)> = (0..5)
            .map(|b| {
                let verts = &body.positions[72 * b..72 * (b + 1)];
                let lo = [0, 1, 2].map(|a| {
                    verts
                        .iter()
                        .skip(a)
                        .step_by(3)
                        .fold(f64::MAX, |m, v| m.min(f64::from(*v)))
                });
                let hi = [0, 1, 2].map(|a| {
                    verts
                        .iter()
                        .skip(a)
                        .step_by(3)
                        .fold(f64::MIN, |m, v| m.max(f64::from(*v)))
                });
                (body.joints[96 * b], lo, hi)
            })
            .collect();
        let close = |a: V3, b: V3| (0..3).all(|k| (a[k] - b[k]).abs() < 1e-6);
        // Skeleton order: the spine (carried by the root), the arm (spine) and its cap (hand), the leg (root),
        // the foot's End Site (foot).
        assert_eq!(
            boxes.iter().map(|b| b.0).collect::<Vec<_>>(),
            [0, 1, 2, 0, 3]
        );
        assert!(
            close(boxes[0].1, [-w, 0.0, -w]) && close(boxes[0].2, [w, 1.0, w]),
            "{boxes:?}"
        );
        assert!(close(boxes[1].1, [0.0, 1.0 - w, -w]) && close(boxes[1].2, [0.5, 1.0 + w, w]));
        let c = CAP_HALF_WIDTH * w;
        assert!(
            close(boxes[2].1, [0.5 - CAP_BEHIND * w, 1.0 - c, -c])
                && close(
                    boxes[2].2,
                    [0.5 + (CAP_LENGTH - CAP_BEHIND) * w, 1.0 + c, c]
                ),
            "{boxes:?}"
        );
        assert!(close(boxes[3].1, [-w, -0.8, -w]) && close(boxes[3].2, [w, 0.0, w]));
        // The foot starts no other box: its End Site is as wide as a cap.
        assert!(
            close(boxes[4].1, [-c, -0.8 - c, 0.0]) && close(boxes[4].2, [c, -0.8 + c, 0.2]),
            "{boxes:?}"
        );
        for (k, j) in body.joints.chunks(4).enumerate() {
            assert_eq!(&j[1..], &[0, 0, 0]);
            assert_eq!(&body.weights[4 * k..4 * k + 4], &[1.0, 0.0, 0.0, 0.0]);
        }
    }

    #[test]
    fn animated_links_and_zero_lengths_get_no_box_and_no_bone_is_an_error() {
        let (s, world) = skeleton();
        // The spine's translation animated: no spine box; the arm and the hand's cap stay.
        let body = build(&s, &world, &[false, true, false, false], 1.0, "t").unwrap();
        assert_eq!(body.indices.len(), 4 * 36);
        assert_eq!(body.joints[0], 1);
        let point = Skeleton::new(vec![
            joint("a", None, [0.0; 3], None),
            joint("b", Some(0), [0.0; 3], Some([0.0; 3])),
        ])
        .unwrap();
        match build(&point, &[[0.0; 3]; 2], &[false; 2], 1.0, "t") {
            Err(MocapError::InvalidParameter { name, reason }) => {
                assert_eq!(name, "body");
                assert!(reason.contains("no bone"), "{reason}");
            }
            other => panic!("wanted InvalidParameter(body), got {other:?}"),
        }
    }

    #[test]
    fn the_span_is_the_longest_path_not_the_sum_of_bones() {
        let (s, world) = skeleton();
        let bones: Vec<(Segment, Option<usize>)> = vec![
            (segment(0, world[0], world[1]), Some(1)),
            (segment(1, world[1], world[2]), Some(2)),
            (segment(0, world[0], world[3]), Some(3)),
            (segment(3, world[3], [0.0, -0.8, 0.2]), None),
        ];
        assert!((span(s.len(), &bones) - 2.5).abs() < 1e-12);
        // A branch through the spine only: 1.5 down one side, nothing on the other.
        assert!((span(s.len(), &bones[..2]) - 1.5).abs() < 1e-12);
    }
}
