//! Lines and tokens shared by the ASF and AMC readers.

use crate::MocapError;

/// One non-empty line: its 1-based number and its tokens (comments dropped; `,`, `(` and `)` are blanks, as the
/// Acclaim specification says).
pub(super) struct Line<'a> {
    pub number: usize,
    pub tokens: Vec<&'a str>,
}

impl<'a> Line<'a> {
    /// The tokens after the first, joined by one space.
    pub fn rest(&self) -> String {
        self.tokens[1..].join(" ")
    }
}

/// The non-empty lines of `text`, with the number of the last line (for errors at the end of the file).
pub(super) fn lines(text: &str) -> (Vec<Line<'_>>, usize) {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut out = Vec::new();
    let mut last = 0;
    for (i, raw) in text.lines().enumerate() {
        last = i + 1;
        let code = raw.split('#').next().unwrap_or("");
        let tokens: Vec<&str> = code
            .split(|c: char| c.is_whitespace() || matches!(c, ',' | '(' | ')'))
            .filter(|t| !t.is_empty())
            .collect();
        if !tokens.is_empty() {
            out.push(Line {
                number: i + 1,
                tokens,
            });
        }
    }
    (out, last.max(1))
}

/// Builds parse errors for one file.
#[derive(Clone, Copy)]
pub(super) struct Errors<'a> {
    pub file: &'a str,
}

impl Errors<'_> {
    pub fn at(
        &self,
        line: usize,
        expected: impl Into<String>,
        found: impl Into<String>,
    ) -> MocapError {
        MocapError::Parse {
            file: self.file.to_owned(),
            line,
            expected: expected.into(),
            found: found.into(),
        }
    }

    /// A finite number; `what` names it in the error.
    pub fn number(&self, line: usize, token: &str, what: &str) -> Result<f64, MocapError> {
        match token.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(self.at(
                line,
                format!("a finite number ({what})"),
                format!("`{token}`"),
            )),
        }
    }

    /// A number that may be `inf` or `-inf` (limits), but not NaN.
    pub fn bound(&self, line: usize, token: &str) -> Result<f64, MocapError> {
        match token.parse::<f64>() {
            Ok(v) if !v.is_nan() => Ok(v),
            _ => Err(self.at(
                line,
                "a limit (a number, `inf` or `-inf`)",
                format!("`{token}`"),
            )),
        }
    }

    /// Exactly `N` finite numbers: `tokens` must hold `N` tokens.
    pub fn numbers<const N: usize>(
        &self,
        line: usize,
        tokens: &[&str],
        what: &str,
    ) -> Result<[f64; N], MocapError> {
        if tokens.len() != N {
            return Err(self.at(
                line,
                format!("{N} numbers ({what})"),
                format!("{} value(s)", tokens.len()),
            ));
        }
        let mut out = [0.0; N];
        for (o, t) in out.iter_mut().zip(tokens) {
            *o = self.number(line, t, what)?;
        }
        Ok(out)
    }
}

/// A rotation sequence such as `XYZ` (ASCII case ignored): the axes in the order they are applied.
pub(super) fn axis_order(token: &str) -> Option<[usize; 3]> {
    let mut axes = [0; 3];
    let bytes = token.as_bytes();
    if bytes.len() != 3 {
        return None;
    }
    for (a, b) in axes.iter_mut().zip(bytes) {
        *a = match b.to_ascii_lowercase() {
            b'x' => 0,
            b'y' => 1,
            b'z' => 2,
            _ => return None,
        };
    }
    let distinct = axes[0] != axes[1] && axes[1] != axes[2] && axes[0] != axes[2];
    distinct.then_some(axes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_orders_are_permutations_of_three_axes() {
        assert_eq!(axis_order("XYZ"), Some([0, 1, 2]));
        assert_eq!(axis_order("zXy"), Some([2, 0, 1]));
        for bad in ["XXY", "XY", "XYZW", "ABC", ""] {
            assert_eq!(axis_order(bad), None, "{bad}");
        }
    }

    #[test]
    fn comments_commas_and_parentheses_are_blanks() {
        let (lines, last) = lines("\u{feff}# header\n\n limits (-1.5, 2) # note\r\nend\n");
        assert_eq!(last, 4);
        let got: Vec<(usize, Vec<&str>)> =
            lines.iter().map(|l| (l.number, l.tokens.clone())).collect();
        assert_eq!(got, [(3, vec!["limits", "-1.5", "2"]), (4, vec!["end"])]);
    }
}
