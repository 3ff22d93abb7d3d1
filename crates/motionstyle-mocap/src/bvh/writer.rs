//! The writer: the hierarchy in depth-first order, then one line per frame.

use std::fmt::Write as _;

use super::WriteOptions;
use crate::{Clip, MocapError, Result, Skeleton};

/// Joints in depth-first pre-order (children in index order), the order a BVH file must list them in.
fn preorder(skeleton: &Skeleton) -> Vec<usize> {
    let n = skeleton.len();
    let mut children = vec![Vec::new(); n];
    for (i, j) in skeleton.joints().iter().enumerate() {
        if let Some(p) = j.parent {
            children[p].push(i);
        }
    }
    let mut order = Vec::with_capacity(n);
    let mut todo = vec![0];
    while let Some(j) = todo.pop() {
        order.push(j);
        todo.extend(children[j].iter().rev());
    }
    order
}

/// Appends `v` in the shortest form that parses back to the same bits, with an exponent only for magnitudes
/// where plain digits would run long.
pub(super) fn push_shortest(out: &mut String, v: f64) {
    let a = v.abs();
    // Writing into a String cannot fail.
    let _ = if a != 0.0 && !(1e-5..1e16).contains(&a) {
        write!(out, "{v:e}")
    } else {
        write!(out, "{v}")
    };
}

fn push_value(out: &mut String, v: f64, precision: Option<usize>) {
    match precision {
        Some(p) => {
            let _ = write!(out, "{v:.p$}");
        }
        None => push_shortest(out, v),
    }
}

/// Deepest indentation written, in tabs. Real skeletons nest 10 to 30 joints deep and are indented exactly; deeper
/// joints share this indentation, which keeps the output linear in the joint count (a 100 000-joint chain indented
/// in full would take 5·10⁹ tabs) and changes nothing for the reader, which ignores blanks.
pub(super) const MAX_INDENT: usize = 64;

fn indent(out: &mut String, depth: usize) {
    out.extend(std::iter::repeat_n('\t', depth.min(MAX_INDENT)));
}

fn push_offset(out: &mut String, depth: usize, at: [f64; 3]) {
    indent(out, depth);
    out.push_str("OFFSET");
    for v in at {
        out.push(' ');
        push_shortest(out, v);
    }
    out.push('\n');
}

/// Closes joint `j`, written at `depth`: its End Site (if any), then its brace.
fn close(out: &mut String, skeleton: &Skeleton, j: usize, depth: usize) {
    if let Some(site) = skeleton.joint(j).end_site {
        indent(out, depth + 1);
        out.push_str("End Site\n");
        indent(out, depth + 1);
        out.push_str("{\n");
        push_offset(out, depth + 2, site);
        indent(out, depth + 1);
        out.push_str("}\n");
    }
    indent(out, depth);
    out.push_str("}\n");
}

/// See [`super::to_string`].
pub(super) fn write(clip: &Clip, opts: &WriteOptions) -> String {
    let skeleton = clip.skeleton();
    let order = preorder(skeleton);
    let motion = clip.motion();
    let mut out = String::with_capacity(64 * skeleton.len() + 12 * motion.len());
    out.push_str("HIERARCHY\n");
    let mut open: Vec<usize> = Vec::new();
    for &j in &order {
        let joint = skeleton.joint(j);
        while let Some(&top) = open.last() {
            if Some(top) == joint.parent {
                break;
            }
            open.pop();
            close(&mut out, skeleton, top, open.len());
        }
        let depth = open.len();
        indent(&mut out, depth);
        out.push_str(if joint.parent.is_none() {
            "ROOT "
        } else {
            "JOINT "
        });
        out.push_str(&joint.name);
        out.push('\n');
        indent(&mut out, depth);
        out.push_str("{\n");
        push_offset(&mut out, depth + 1, joint.offset);
        indent(&mut out, depth + 1);
        let _ = write!(out, "CHANNELS {}", joint.channels.len());
        for k in &joint.channels {
            out.push(' ');
            out.push_str(k.bvh_name());
        }
        out.push('\n');
        open.push(j);
    }
    while let Some(top) = open.pop() {
        close(&mut out, skeleton, top, open.len());
    }
    out.push_str("MOTION\n");
    let _ = writeln!(out, "Frames: {}", clip.frames());
    out.push_str("Frame Time: ");
    push_shortest(&mut out, clip.frame_time());
    out.push('\n');
    let columns: Vec<usize> = order
        .iter()
        .flat_map(|&j| skeleton.channel_range(j))
        .collect();
    for row in motion.rows() {
        for (i, &c) in columns.iter().enumerate() {
            if i > 0 {
                out.push(' ');
            }
            push_value(&mut out, row[c], opts.precision);
        }
        out.push('\n');
    }
    out
}

/// Checks that every joint name survives a write and a read: non-empty, without `{`, line breaks or blanks at
/// either end (the reader takes a name as the rest of its line, trimmed, up to a `{`).
pub(super) fn check_names(skeleton: &Skeleton) -> Result<()> {
    for j in skeleton.joints() {
        let n = &j.name;
        let bad = n.is_empty()
            || n.contains(['{', '\n', '\r'])
            || n.starts_with(|c: char| c.is_ascii_whitespace())
            || n.ends_with(|c: char| c.is_ascii_whitespace());
        if bad {
            return Err(MocapError::InvalidParameter {
                name: "joint name",
                reason: format!(
                    "{n:?} cannot be written to BVH (empty, or has `{{`, a line break or blanks at an end)"
                ),
            });
        }
    }
    Ok(())
}
