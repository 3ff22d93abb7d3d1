//! The ASF reader.

use std::collections::{HashMap, HashSet};

use super::lex::{self, Errors, Line};
use super::{AngleUnit, Asf, Bone, Dof, Root, Units};
use crate::{Result, bounds};

pub(super) fn parse_asf(text: &str, file: &str) -> Result<Asf> {
    let (lines, last) = lex::lines(text);
    let err = Errors { file };
    let mut name = None;
    let mut units = None;
    let mut root = None;
    let mut bones = None;
    let mut hierarchy = None;
    let mut pos = 0;
    while let Some(head) = lines.get(pos) {
        let keyword = head.tokens[0];
        if !keyword.starts_with(':') {
            return Err(err.at(
                head.number,
                "a section keyword such as `:bonedata`",
                format!("`{keyword}`"),
            ));
        }
        let end = lines[pos + 1..]
            .iter()
            .position(|l| l.tokens[0].starts_with(':'))
            .map_or(lines.len(), |p| pos + 1 + p);
        let body = &lines[pos + 1..end];
        pos = end;
        let once = |seen: bool| {
            if seen {
                Err(err.at(
                    head.number,
                    format!("one `{keyword}` section"),
                    "a second one",
                ))
            } else {
                Ok(())
            }
        };
        match keyword.to_ascii_lowercase().as_str() {
            ":name" => name = Some(head.rest()),
            ":units" => {
                once(units.is_some())?;
                units = Some(parse_units(body, err)?);
            }
            ":root" => {
                once(root.is_some())?;
                root = Some(parse_root(body, err)?);
            }
            ":bonedata" => {
                once(bones.is_some())?;
                bones = Some(parse_bones(body, err)?);
            }
            ":hierarchy" => {
                once(hierarchy.is_some())?;
                hierarchy = Some((head.number, body));
            }
            // `:version`, `:documentation` and vendor sections (`:skin`...) carry nothing the motion needs.
            _ => {}
        }
    }
    let root = root.ok_or_else(|| err.at(last, "a `:root` section", "end of file"))?;
    let bones = bones.unwrap_or_default();
    let bones = match hierarchy {
        Some((line, body)) => order_bones(bones, line, body, err)?,
        None if bones.is_empty() => Vec::new(),
        None => return Err(err.at(last, "a `:hierarchy` section", "end of file")),
    };
    Ok(Asf {
        name,
        units: units.unwrap_or_default(),
        root,
        bones,
    })
}

fn parse_units(body: &[Line<'_>], err: Errors<'_>) -> Result<Units> {
    let mut units = Units::default();
    for line in body {
        let (key, values) = (line.tokens[0], &line.tokens[1..]);
        match key.to_ascii_lowercase().as_str() {
            "mass" => units.mass = err.numbers::<1>(line.number, values, "mass")?[0],
            "length" => {
                let [v] = err.numbers::<1>(line.number, values, "length")?;
                if v <= 0.0 {
                    return Err(err.at(line.number, "a positive length unit", v.to_string()));
                }
                units.length = v;
            }
            "angle" => {
                units.angle = match values.first().map(|v| v.to_ascii_lowercase()).as_deref() {
                    Some("deg") => AngleUnit::Degrees,
                    Some("rad") => AngleUnit::Radians,
                    _ => {
                        return Err(err.at(line.number, "`deg` or `rad`", line.rest()));
                    }
                }
            }
            // Other unit lines (e.g. `time`) do not change how the motion is read.
            _ => {}
        }
    }
    Ok(units)
}

fn parse_root(body: &[Line<'_>], err: Errors<'_>) -> Result<Root> {
    let mut root = Root {
        order: Vec::new(),
        axis_order: [0, 1, 2],
        position: [0.0; 3],
        orientation: [0.0; 3],
    };
    for line in body {
        let (key, values) = (line.tokens[0], &line.tokens[1..]);
        match key.to_ascii_lowercase().as_str() {
            "order" => {
                root.order = dofs(line, err, false)?;
            }
            "axis" => root.axis_order = axis_token(line, values.first(), err)?,
            "position" => {
                root.position = err.numbers::<3>(line.number, values, "position")?;
                for (v, axis) in root.position.iter().zip(["x", "y", "z"]) {
                    bounds::length(*v, err.file, Some(line.number), || {
                        format!("root position {axis}")
                    })?;
                }
            }
            "orientation" => {
                root.orientation = err.numbers::<3>(line.number, values, "orientation")?;
            }
            _ => {
                return Err(err.at(
                    line.number,
                    "a root field (order, axis, position, orientation)",
                    format!("`{key}`"),
                ));
            }
        }
    }
    Ok(root)
}

fn axis_token(line: &Line<'_>, token: Option<&&str>, err: Errors<'_>) -> Result<[usize; 3]> {
    token.and_then(|t| lex::axis_order(t)).ok_or_else(|| {
        err.at(
            line.number,
            "a rotation order such as `XYZ`",
            token.map_or("nothing".into(), |t| format!("`{t}`")),
        )
    })
}

/// The dof tokens after the first token of `line`; `l` is allowed for bones only.
fn dofs(line: &Line<'_>, err: Errors<'_>, bone: bool) -> Result<Vec<Dof>> {
    let mut out = Vec::new();
    for t in &line.tokens[1..] {
        let dof = Dof::from_token(t)
            .filter(|d| bone || *d != Dof::L)
            .ok_or_else(|| {
                let expected = if bone {
                    "a dof (rx ry rz tx ty tz l)"
                } else {
                    "a root dof (TX TY TZ RX RY RZ)"
                };
                err.at(line.number, expected, format!("`{t}`"))
            })?;
        if out.contains(&dof) {
            return Err(err.at(line.number, "each dof once", format!("`{t}` twice")));
        }
        out.push(dof);
    }
    Ok(out)
}

/// A bone as read, with the line of its `begin` and of its `limits` for later errors.
struct RawBone {
    bone: Bone,
    begin: usize,
}

fn parse_bones(body: &[Line<'_>], err: Errors<'_>) -> Result<Vec<RawBone>> {
    let mut bones: Vec<RawBone> = Vec::new();
    let mut names: HashSet<String> = HashSet::new();
    let mut i = 0;
    while let Some(line) = body.get(i) {
        if !line.tokens[0].eq_ignore_ascii_case("begin") {
            return Err(err.at(line.number, "`begin`", format!("`{}`", line.tokens[0])));
        }
        let (bone, next) = parse_bone(body, i, err)?;
        if bone.name == "root" || !names.insert(bone.name.clone()) {
            return Err(err.at(
                line.number,
                "a bone name used once (and not `root`)",
                format!("`{}`", bone.name),
            ));
        }
        bones.push(RawBone {
            bone,
            begin: line.number,
        });
        i = next;
    }
    Ok(bones)
}

/// Parses the bone whose `begin` is `body[start]`; returns it and the index after its `end`.
fn parse_bone(body: &[Line<'_>], start: usize, err: Errors<'_>) -> Result<(Bone, usize)> {
    let begin = body[start].number;
    let mut bone = Bone {
        id: None,
        name: String::new(),
        direction: [0.0; 3],
        length: 0.0,
        axis: [0.0; 3],
        axis_order: [0, 1, 2],
        dof: Vec::new(),
        limits: Vec::new(),
        parent: None,
    };
    let (mut named, mut directed, mut measured) = (false, false, false);
    let mut limits_line = begin;
    let mut i = start + 1;
    loop {
        let Some(line) = body.get(i) else {
            return Err(err.at(
                body.last().map_or(begin, |l| l.number),
                "`end` of the bone",
                "end of `:bonedata`",
            ));
        };
        i += 1;
        let (key, values) = (line.tokens[0], &line.tokens[1..]);
        match key.to_ascii_lowercase().as_str() {
            "end" => break,
            "id" => {
                let id = values.first().and_then(|v| v.parse().ok());
                bone.id =
                    Some(id.ok_or_else(|| err.at(line.number, "a whole-number id", line.rest()))?);
            }
            "name" => {
                bone.name = line.rest();
                named = !bone.name.is_empty();
            }
            "direction" => {
                bone.direction = normalised(err.numbers::<3>(line.number, values, "direction")?);
                directed = true;
            }
            "length" => {
                let [v] = err.numbers::<1>(line.number, values, "length")?;
                if v < 0.0 {
                    return Err(err.at(line.number, "a length ≥ 0", v.to_string()));
                }
                bone.length = bounds::length(v, err.file, Some(line.number), || {
                    format!("length of bone `{}`", bone.name)
                })?;
                measured = true;
            }
            "axis" => {
                if values.len() != 4 {
                    return Err(err.at(
                        line.number,
                        "three angles and a rotation order",
                        line.rest(),
                    ));
                }
                bone.axis = err.numbers::<3>(line.number, &values[..3], "axis")?;
                bone.axis_order = axis_token(line, values.get(3), err)?;
            }
            "dof" => bone.dof = dofs(line, err, true)?,
            "limits" => {
                limits_line = line.number;
                bone.limits.clear();
                let mut tokens: Vec<&str> = values.to_vec();
                // Continuation lines hold one `(min max)` pair each and start with a number.
                while let Some(next) = body.get(i) {
                    if next.tokens[0].parse::<f64>().is_err() {
                        break;
                    }
                    tokens.extend(&next.tokens);
                    i += 1;
                }
                if !tokens.len().is_multiple_of(2) {
                    return Err(err.at(
                        limits_line,
                        "(min max) pairs",
                        format!("{} value(s)", tokens.len()),
                    ));
                }
                for pair in tokens.chunks(2) {
                    bone.limits.push((
                        err.bound(limits_line, pair[0])?,
                        err.bound(limits_line, pair[1])?,
                    ));
                }
            }
            // Physical properties, kept by no consumer of the motion.
            "bodymass" | "cofmass" => {}
            _ => {
                return Err(err.at(
                    line.number,
                    "a bone field (id, name, direction, length, axis, dof, limits, end)",
                    format!("`{key}`"),
                ));
            }
        }
    }
    let missing = [
        (named, "name"),
        (directed, "direction"),
        (measured, "length"),
    ]
    .into_iter()
    .find(|(ok, _)| !ok);
    if let Some((_, field)) = missing {
        return Err(err.at(
            begin,
            format!("a `{field}` line in this bone"),
            "`end` without it",
        ));
    }
    if !bone.limits.is_empty() && bone.limits.len() != bone.dof.len() {
        return Err(err.at(
            limits_line,
            format!(
                "{} limit pair(s), one per dof of `{}`",
                bone.dof.len(),
                bone.name
            ),
            bone.limits.len().to_string(),
        ));
    }
    Ok((bone, i))
}

fn normalised(v: [f64; 3]) -> [f64; 3] {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if n > 0.0 { v.map(|c| c / n) } else { v }
}

/// Attaches the bones as `:hierarchy` says and orders them depth-first from the root.
fn order_bones(
    raw: Vec<RawBone>,
    section: usize,
    body: &[Line<'_>],
    err: Errors<'_>,
) -> Result<Vec<Bone>> {
    // One map of names (bone lookups by scanning would make a long hierarchy quadratic).
    let index: HashMap<&str, usize> = raw
        .iter()
        .enumerate()
        .map(|(i, b)| (b.bone.name.as_str(), i))
        .collect();
    let find = |name: &str| index.get(name).copied();
    // children[0] is the root's; children[i + 1] is raw bone i's.
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); raw.len() + 1];
    let mut attached = vec![false; raw.len()];
    for line in body {
        if line.tokens.len() == 1
            && matches!(
                line.tokens[0].to_ascii_lowercase().as_str(),
                "begin" | "end"
            )
        {
            continue;
        }
        let parent = line.tokens[0];
        let slot = match parent {
            "root" => 0,
            _ => find(parent).map(|p| p + 1).ok_or_else(|| {
                err.at(
                    line.number,
                    "`root` or a bone of `:bonedata`",
                    format!("`{parent}`"),
                )
            })?,
        };
        if line.tokens.len() < 2 {
            return Err(err.at(line.number, format!("the children of `{parent}`"), "none"));
        }
        for child in &line.tokens[1..] {
            let c = find(child).ok_or_else(|| {
                err.at(line.number, "a bone of `:bonedata`", format!("`{child}`"))
            })?;
            if attached[c] {
                return Err(err.at(
                    line.number,
                    "each bone attached once",
                    format!("`{child}` again"),
                ));
            }
            attached[c] = true;
            children[slot].push(c);
        }
    }
    // Depth-first, children in listed order; bones in a cycle are never reached.
    let mut order: Vec<(usize, Option<usize>)> = Vec::with_capacity(raw.len());
    let mut stack: Vec<(usize, Option<usize>)> =
        children[0].iter().rev().map(|&c| (c, None)).collect();
    while let Some((b, parent)) = stack.pop() {
        let index = order.len();
        order.push((b, parent));
        stack.extend(children[b + 1].iter().rev().map(|&c| (c, Some(index))));
    }
    let mut reached = vec![false; raw.len()];
    for &(b, _) in &order {
        reached[b] = true;
    }
    if let Some(lost) = reached.iter().position(|r| !r) {
        let found = if attached[lost] {
            "a cycle that does not reach the root"
        } else {
            "no line attaching it"
        };
        return Err(err.at(
            section,
            format!(
                "bone `{}` (line {}) attached under the root",
                raw[lost].bone.name, raw[lost].begin
            ),
            found,
        ));
    }
    let mut slots: Vec<Option<Bone>> = raw.into_iter().map(|r| Some(r.bone)).collect();
    Ok(order
        .into_iter()
        .filter_map(|(b, parent)| {
            let mut bone = slots[b].take()?;
            bone.parent = parent;
            Some(bone)
        })
        .collect())
}
