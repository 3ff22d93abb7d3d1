//! The AMC reader.

use std::collections::HashMap;

use ndarray::Array2;

use super::lex::{self, Errors};
use super::{Amc, AngleUnit, Asf};
use crate::{Result, bounds};

/// A frame being read: its number, the line of that number, and the values of each part (root, then bones).
struct Frame {
    number: i64,
    line: usize,
    parts: Vec<Option<Vec<f64>>>,
}

pub(super) fn parse_amc(text: &str, file: &str, asf: &Asf) -> Result<Amc> {
    let (lines, last) = lex::lines(text);
    let err = Errors { file };
    // Part 0 is the root; part i + 1 is bone i. `counts` is how many values each part takes.
    let counts: Vec<usize> = std::iter::once(asf.root.order.len())
        .chain(asf.bones.iter().map(|b| b.dof.len()))
        .collect();
    let name_of = |part: usize| {
        if part == 0 {
            "root"
        } else {
            asf.bones[part - 1].name.as_str()
        }
    };
    // Bone lines are matched by name through one map (a scan per line would cost bones² per frame).
    let parts: HashMap<&str, usize> = asf
        .bones
        .iter()
        .enumerate()
        .map(|(b, bone)| (bone.name.as_str(), b + 1))
        .chain([("root", 0)])
        .collect();
    let mut angle = asf.units.angle;
    let mut rows: Vec<f64> = Vec::new();
    let mut frames = 0usize;
    let mut first_frame = None;
    let mut current: Option<Frame> = None;

    let finish = |frame: Frame, rows: &mut Vec<f64>| -> Result<()> {
        for (part, values) in frame.parts.into_iter().enumerate() {
            match values {
                Some(v) => rows.extend(v),
                None if counts[part] == 0 => {}
                None => {
                    return Err(err.at(
                        frame.line,
                        format!("values for `{}` in frame {}", name_of(part), frame.number),
                        "a frame without them",
                    ));
                }
            }
        }
        Ok(())
    };

    for line in &lines {
        let head = line.tokens[0];
        if let Some(flag) = head.strip_prefix(':') {
            match flag.to_ascii_uppercase().as_str() {
                "DEGREES" => angle = AngleUnit::Degrees,
                "RADIANS" => angle = AngleUnit::Radians,
                // `:FULLY-SPECIFIED` is what this reader requires anyway: every bone in every frame.
                _ => {}
            }
            continue;
        }
        let frame_number = (line.tokens.len() == 1)
            .then(|| head.parse::<i64>().ok())
            .flatten();
        if let Some(number) = frame_number {
            if let Some(prev) = current.take() {
                if number != prev.number + 1 {
                    return Err(err.at(
                        line.number,
                        format!("frame {}", prev.number + 1),
                        format!("frame {number}"),
                    ));
                }
                finish(prev, &mut rows)?;
                frames += 1;
            }
            first_frame.get_or_insert(number);
            current = Some(Frame {
                number,
                line: line.number,
                parts: vec![None; counts.len()],
            });
            continue;
        }
        let frame = current
            .as_mut()
            .ok_or_else(|| err.at(line.number, "a frame number", format!("`{head}`")))?;
        let part = *parts
            .get(head)
            .ok_or_else(|| err.at(line.number, "a bone of the skeleton", format!("`{head}`")))?;
        let values = &line.tokens[1..];
        if values.len() != counts[part] {
            return Err(err.at(
                line.number,
                format!("{} value(s) for `{head}` (its dofs)", counts[part]),
                values.len().to_string(),
            ));
        }
        if frame.parts[part].is_some() {
            return Err(err.at(
                line.number,
                format!("`{head}` once in frame {}", frame.number),
                "a second line",
            ));
        }
        let parsed = values
            .iter()
            .map(|t| err.number(line.number, t, head))
            .collect::<Result<Vec<f64>>>()?;
        let dofs = match part {
            0 => &asf.root.order,
            b => &asf.bones[b - 1].dof,
        };
        // Translations and length changes are bounded like every length (see `bounds`); angles need only be
        // finite.
        for (v, dof) in parsed.iter().zip(dofs) {
            if dof.rotation_axis().is_none() {
                bounds::length(*v, file, Some(line.number), || {
                    format!("`{head}` {dof:?} in frame {}", frame.number)
                })?;
            }
        }
        frame.parts[part] = Some(parsed);
    }
    let last_frame =
        current.ok_or_else(|| err.at(last, "at least one numbered frame", "end of file"))?;
    finish(last_frame, &mut rows)?;
    frames += 1;
    let values = Array2::from_shape_vec((frames, asf.num_values()), rows)
        .map_err(|e| err.at(last, "one row of values per frame", e.to_string()))?;
    Ok(Amc {
        angle,
        first_frame: first_frame.unwrap_or(1),
        values,
    })
}
