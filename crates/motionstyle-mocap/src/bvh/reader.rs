//! The reader: a line-aware scanner walks the hierarchy token by token, then a tight loop turns each motion line
//! into one row without allocating per value.

use std::collections::HashMap;

use ndarray::Array2;

use crate::{ChannelKind, Clip, Joint, MocapError, Result, Skeleton, bounds};

/// Longest excerpt of the input quoted in an error message, in characters.
const MAX_QUOTE: usize = 40;

/// See [`super::parse`].
pub(super) fn parse(text: &str, file: &str) -> Result<Clip> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut sc = Scanner {
        rest: text,
        line: "",
        line_no: 0,
        file,
    };
    let skeleton = hierarchy(&mut sc)?;
    motion(&mut sc, skeleton)
}

fn is_space(c: char) -> bool {
    c.is_ascii_whitespace()
}

/// `text` in backticks, cut to [`MAX_QUOTE`] characters.
fn quote(text: &str) -> String {
    match text.char_indices().nth(MAX_QUOTE) {
        Some((cut, _)) => format!("`{}…`", &text[..cut]),
        None => format!("`{text}`"),
    }
}

/// Position in the input: the unread part of the current line and everything after it.
struct Scanner<'a> {
    /// Text after the current line's `\n`.
    rest: &'a str,
    /// The unread part of the current line.
    line: &'a str,
    /// 1-based number of the current line (0 before the first).
    line_no: usize,
    /// Name of the input, for errors.
    file: &'a str,
}

impl<'a> Scanner<'a> {
    /// Moves to the next line; false at the end of the input.
    fn next_line(&mut self) -> bool {
        if self.rest.is_empty() {
            self.line = "";
            return false;
        }
        let (line, rest) = match self.rest.find('\n') {
            Some(i) => (&self.rest[..i], &self.rest[i + 1..]),
            None => (self.rest, ""),
        };
        self.line = line;
        self.rest = rest;
        self.line_no += 1;
        true
    }

    /// The next token (`{`, `}`, or a run of other non-blank characters) with its line, crossing line ends.
    fn token(&mut self) -> Option<(usize, &'a str)> {
        loop {
            let t = self.line.trim_start_matches(is_space);
            if t.is_empty() {
                if !self.next_line() {
                    return None;
                }
                continue;
            }
            let end = if t.starts_with(['{', '}']) {
                1
            } else {
                t.find(|c: char| is_space(c) || c == '{' || c == '}')
                    .unwrap_or(t.len())
            };
            let (tok, after) = t.split_at(end);
            self.line = after;
            return Some((self.line_no, tok));
        }
    }

    /// The rest of the current line up to a `{` (which stays unread), trimmed: joint names may hold spaces.
    fn name(&mut self) -> &'a str {
        let end = self.line.find('{').unwrap_or(self.line.len());
        let (name, after) = self.line.split_at(end);
        self.line = after;
        name.trim_matches(is_space)
    }

    /// The next line that is not blank, trimmed, with its number.
    fn content_line(&mut self) -> Option<(usize, &'a str)> {
        while self.next_line() {
            let t = self.line.trim_matches(is_space);
            if !t.is_empty() {
                return Some((self.line_no, t));
            }
        }
        None
    }

    fn error(
        &self,
        line: usize,
        expected: impl Into<String>,
        found: impl Into<String>,
    ) -> MocapError {
        MocapError::Parse {
            file: self.file.to_owned(),
            line: line.max(1),
            expected: expected.into(),
            found: found.into(),
        }
    }

    /// The next token, or an error saying that `expected` was wanted before the end of the input.
    fn require(&mut self, expected: &str) -> Result<(usize, &'a str)> {
        self.token()
            .ok_or_else(|| self.error(self.line_no, expected, "end of file"))
    }

    /// The next token as a finite number, with its line.
    fn number(&mut self, what: &str) -> Result<(usize, f64)> {
        let (line, tok) = self.require(what)?;
        match tok.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok((line, v)),
            _ => Err(self.error(line, what, quote(tok))),
        }
    }

    /// The next token, which must be `want` (ignoring ASCII case).
    fn expect(&mut self, want: &str) -> Result<usize> {
        let (line, tok) = self.require(&format!("`{want}`"))?;
        if tok.eq_ignore_ascii_case(want) {
            Ok(line)
        } else {
            Err(self.error(line, format!("`{want}`"), quote(tok)))
        }
    }
}

/// A joint whose `{` has been read and whose `}` has not.
struct Open {
    joint: usize,
    line: usize,
    has_offset: bool,
    has_channels: bool,
}

/// Reads `HIERARCHY` (optional) and the joint tree, up to and including the `MOTION` keyword.
fn hierarchy(sc: &mut Scanner<'_>) -> Result<Skeleton> {
    let (mut line, mut tok) = sc.require("HIERARCHY")?;
    if tok.eq_ignore_ascii_case("HIERARCHY") {
        (line, tok) = sc.require("ROOT")?;
    }
    if !tok.eq_ignore_ascii_case("ROOT") {
        return Err(sc.error(line, "HIERARCHY or ROOT", quote(tok)));
    }
    let mut joints: Vec<Joint> = Vec::new();
    let mut seen: HashMap<String, usize> = HashMap::new();
    // An explicit stack rather than recursion: nesting depth comes from the input and must not overflow ours.
    let mut stack = vec![open_joint(sc, &mut joints, &mut seen, None, line)?];
    while let Some(top) = stack.last_mut() {
        let here = top.joint;
        let name = joints[here].name.clone();
        let Some((line, tok)) = sc.token() else {
            return Err(sc.error(
                sc.line_no,
                format!("`}}` closing joint `{name}` (opened on line {})", top.line),
                "end of file",
            ));
        };
        if tok.eq_ignore_ascii_case("OFFSET") {
            if top.has_offset {
                return Err(sc.error(
                    line,
                    format!("one OFFSET in joint `{name}`"),
                    "a second OFFSET",
                ));
            }
            top.has_offset = true;
            joints[here].offset = offset(sc, &format!("joint `{name}`"))?;
        } else if tok.eq_ignore_ascii_case("CHANNELS") {
            if top.has_channels {
                return Err(sc.error(
                    line,
                    format!("one CHANNELS line in joint `{name}`"),
                    "a second CHANNELS",
                ));
            }
            top.has_channels = true;
            joints[here].channels = channels(sc)?;
        } else if tok.eq_ignore_ascii_case("JOINT") {
            let child = open_joint(sc, &mut joints, &mut seen, Some(here), line)?;
            stack.push(child);
        } else if tok.eq_ignore_ascii_case("End") {
            sc.expect("Site")?;
            if joints[here].end_site.is_some() {
                return Err(sc.error(
                    line,
                    format!("one End Site in joint `{name}`"),
                    "a second End Site",
                ));
            }
            joints[here].end_site = Some(end_site(sc, &name)?);
        } else if tok == "}" {
            if !top.has_offset {
                return Err(sc.error(line, format!("OFFSET in joint `{name}`"), "`}`"));
            }
            stack.pop();
        } else {
            return Err(sc.error(
                line,
                format!("OFFSET, CHANNELS, JOINT, End Site or `}}` in joint `{name}` (opened on line {})", top.line),
                quote(tok),
            ));
        }
    }
    let (line, tok) = sc.require("MOTION")?;
    if !tok.eq_ignore_ascii_case("MOTION") {
        return Err(sc.error(line, "MOTION after the root joint's `}`", quote(tok)));
    }
    let after = sc.line.trim_matches(is_space);
    if !after.is_empty() {
        return Err(sc.error(line, "end of line after MOTION", quote(after)));
    }
    Skeleton::new(joints)
}

/// Reads a joint's name and its `{`; `line` is the line of its ROOT/JOINT keyword.
fn open_joint(
    sc: &mut Scanner<'_>,
    joints: &mut Vec<Joint>,
    seen: &mut HashMap<String, usize>,
    parent: Option<usize>,
    line: usize,
) -> Result<Open> {
    let name = sc.name();
    if name.is_empty() {
        return Err(sc.error(line, "a joint name", "none"));
    }
    if let Some(first) = seen.get(name) {
        return Err(sc.error(
            line,
            format!("a new joint name (`{name}` is already used on line {first})"),
            quote(name),
        ));
    }
    seen.insert(name.to_owned(), line);
    let (brace_line, tok) = sc.require("`{`")?;
    if tok != "{" {
        return Err(sc.error(
            brace_line,
            format!("`{{` opening joint `{name}`"),
            quote(tok),
        ));
    }
    joints.push(Joint {
        name: name.to_owned(),
        parent,
        offset: [0.0; 3],
        channels: Vec::new(),
        end_site: None,
    });
    Ok(Open {
        joint: joints.len() - 1,
        line,
        has_offset: false,
        has_channels: false,
    })
}

/// Reads the three numbers after `OFFSET`, each within ±[`bounds::MAX_LENGTH`]; `whose` names the joint or End
/// Site in errors.
fn offset(sc: &mut Scanner<'_>, whose: &str) -> Result<[f64; 3]> {
    const WHAT: [(&str, &str); 3] = [
        ("x", "the OFFSET's x (a finite number)"),
        ("y", "the OFFSET's y (a finite number)"),
        ("z", "the OFFSET's z (a finite number)"),
    ];
    let mut at = [0.0; 3];
    for (v, (axis, what)) in at.iter_mut().zip(WHAT) {
        let (line, value) = sc.number(what)?;
        *v = bounds::length(value, sc.file, Some(line), || {
            format!("OFFSET {axis} of {whose}")
        })?;
    }
    Ok(at)
}

/// Reads the count and the names after `CHANNELS`.
fn channels(sc: &mut Scanner<'_>) -> Result<Vec<ChannelKind>> {
    const COUNT: &str = "a channel count from 0 to 6";
    let (line, tok) = sc.require(COUNT)?;
    let n = match tok.parse::<usize>() {
        Ok(n) if n <= 6 => n,
        _ => return Err(sc.error(line, COUNT, quote(tok))),
    };
    let mut kinds = Vec::with_capacity(n);
    for i in 0..n {
        let what = format!("channel {} of {n} (Xposition ... Zrotation)", i + 1);
        let (line, tok) = sc.require(&what)?;
        let Some(kind) = ChannelKind::from_bvh_name(tok) else {
            return Err(sc.error(line, what, quote(tok)));
        };
        if kinds.contains(&kind) {
            return Err(sc.error(
                line,
                "each channel at most once",
                format!("{} twice", quote(tok)),
            ));
        }
        kinds.push(kind);
    }
    Ok(kinds)
}

/// Reads `{ OFFSET x y z }` after `End Site` of joint `joint`.
fn end_site(sc: &mut Scanner<'_>, joint: &str) -> Result<[f64; 3]> {
    sc.expect("{")?;
    sc.expect("OFFSET")?;
    let at = offset(sc, &format!("the End Site of joint `{joint}`"))?;
    sc.expect("}")?;
    Ok(at)
}

/// Strips `word` from the start of `text`, ignoring ASCII case.
fn strip_word<'t>(text: &'t str, word: &str) -> Option<&'t str> {
    let head = text.get(..word.len())?;
    head.eq_ignore_ascii_case(word).then(|| &text[word.len()..])
}

/// The value after `Frames:` or `Frame Time:` on the next non-blank line (any blanks around the words and colon).
fn header<'a>(sc: &mut Scanner<'a>, words: &[&str]) -> Result<(usize, &'a str)> {
    let label = format!("`{}:`", words.join(" "));
    let Some((line, text)) = sc.content_line() else {
        return Err(sc.error(sc.line_no, label, "end of file"));
    };
    let mut rest = text;
    for word in words {
        rest = match strip_word(rest.trim_start_matches(is_space), word) {
            Some(r) => r,
            None => return Err(sc.error(line, label, quote(text))),
        };
    }
    match rest.trim_start_matches(is_space).strip_prefix(':') {
        Some(value) => Ok((line, value.trim_matches(is_space))),
        None => Err(sc.error(line, label, quote(text))),
    }
}

/// `Joint.Kind` of column `column` (for errors).
fn channel_name(skeleton: &Skeleton, column: usize) -> String {
    skeleton
        .channels()
        .nth(column)
        .map(|c| format!("{}.{}", skeleton.joint(c.joint).name, c.kind.bvh_name()))
        .unwrap_or_default()
}

/// Reads `Frames:`, `Frame Time:` and exactly that many rows of one value per channel.
fn motion(sc: &mut Scanner<'_>, skeleton: Skeleton) -> Result<Clip> {
    let (frames_line, value) = header(sc, &["Frames"])?;
    let frames: usize = value.parse().map_err(|_| {
        sc.error(
            frames_line,
            "a frame count (a whole number ≥ 0) after `Frames:`",
            quote(value),
        )
    })?;
    let (line, value) = header(sc, &["Frame", "Time"])?;
    let frame_time = match value.parse::<f64>() {
        Ok(t) if t.is_finite() && t > 0.0 => t,
        _ => {
            return Err(sc.error(
                line,
                "a positive number of seconds after `Frame Time:`",
                quote(value),
            ));
        }
    };
    let frame_time = bounds::frame_time(frame_time, sc.file, Some(line), || "Frame Time".into())?;
    let width = skeleton.num_channels();
    // Position columns are bounded (see `bounds`); angles need only be finite.
    let is_position: Vec<bool> = skeleton.channels().map(|c| c.kind.is_position()).collect();
    // Each value takes at least two bytes, so the remaining text bounds what a lying `Frames:` can make us reserve.
    let mut data: Vec<f64> =
        Vec::with_capacity(frames.saturating_mul(width).min(sc.rest.len() / 2 + 1));
    let mut rows = 0;
    let mut last_row_line = line;
    let mut lines = 0;
    while sc.next_line() {
        lines += 1;
        let mut values = sc.line.split_ascii_whitespace();
        let mut n = 0;
        while let Some(tok) = values.next() {
            if n == 0 && rows == frames && width > 0 {
                return Err(sc.error(
                    sc.line_no,
                    format!("end of file after the {frames} frames declared on line {frames_line}"),
                    "another motion row",
                ));
            }
            if n == width {
                let found = n + 1 + values.count();
                return Err(sc.error(
                    sc.line_no,
                    format!("{width} values (one per channel)"),
                    format!("{found} values"),
                ));
            }
            match tok.parse::<f64>() {
                Ok(v) if v.is_finite() => {
                    if is_position[n] {
                        bounds::length(v, sc.file, Some(sc.line_no), || {
                            let channel = channel_name(&skeleton, n);
                            format!("channel {} ({channel}) of frame {}", n + 1, rows + 1)
                        })?;
                    }
                    data.push(v);
                }
                _ => {
                    let what = format!(
                        "a finite number for channel {} of frame {}",
                        n + 1,
                        rows + 1
                    );
                    return Err(sc.error(sc.line_no, what, quote(tok)));
                }
            }
            n += 1;
        }
        if n == 0 {
            continue;
        }
        if n < width {
            return Err(sc.error(
                sc.line_no,
                format!("{width} values (one per channel)"),
                format!("{n} values"),
            ));
        }
        rows += 1;
        last_row_line = sc.line_no;
    }
    if width == 0 {
        // Rows of zero values are blank lines. Asking for one line per frame keeps a declared count backed by the
        // input, so a short file cannot claim a clip of 10^18 frames.
        rows = frames.min(lines);
        last_row_line = line + lines;
    }
    if rows < frames {
        return Err(sc.error(
            last_row_line + 1,
            format!("{frames} frames as declared on line {frames_line}"),
            format!("end of file after {rows} frames"),
        ));
    }
    let motion =
        Array2::from_shape_vec((rows, width), data).map_err(|e| MocapError::InvalidParameter {
            name: "motion",
            reason: e.to_string(),
        })?;
    Clip::new(skeleton, frame_time, motion)
}
