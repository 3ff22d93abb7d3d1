//! Numeric matrices as CSV: rows = frames (or samples), columns = channels, an optional header row of names.
//!
//! [`parse`] is a pure function of the text (no file system, nothing else of the program), so that a fuzz target
//! can include this file alone; it never panics, whatever the text.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, bail};
use ndarray::{Array2, ArrayView2};

/// The most columns a matrix may have: far more than any motion (channels) or feature matrix, and a bound on
/// what one line can make the reader allocate.
pub const MAX_COLUMNS: usize = 1 << 16;

/// A matrix read from CSV, with the header's names when the first row was not numeric.
#[derive(Debug)]
pub struct CsvMatrix {
    /// Column names from the header row, if there was one.
    pub header: Option<Vec<String>>,
    /// The values: one row per CSV line.
    pub values: Array2<f64>,
}

/// Reads a numeric CSV file (see [`parse`]).
///
/// # Errors
/// When the file cannot be read or is not UTF-8 text (the error names the file), or as [`parse`].
pub fn read(path: &Path) -> anyhow::Result<CsvMatrix> {
    let bytes = std::fs::read(path).with_context(|| format!("{}", path.display()))?;
    let text = String::from_utf8(bytes).map_err(|e| {
        anyhow::anyhow!(
            "{}: not UTF-8 text (invalid byte at offset {})",
            path.display(),
            e.utf8_error().valid_up_to()
        )
    })?;
    parse(&text, &path.display().to_string())
}

/// Parses numeric CSV text; `source` names it in messages (`source:line: ...`).
///
/// A first line whose fields are not all numbers is taken as a header (a leading byte-order mark is dropped);
/// blank lines are skipped; every other line must have the header's number of fields (or the first row's), at
/// most [`MAX_COLUMNS`], each a finite number.
///
/// # Errors
/// A field that is not a number (or is empty), a non-finite number (`NaN`, `inf`, `1e400`), a line with another
/// number of fields, too many columns, or no numeric row at all: each message names the line and the field.
pub fn parse(text: &str, source: &str) -> anyhow::Result<CsvMatrix> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut header: Option<Vec<String>> = None;
    let mut data = Vec::new();
    let mut ncols = None;
    let mut nrows = 0usize;
    for (i, line) in text.lines().enumerate() {
        let line_no = i + 1;
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        let width = line.split(',').count();
        if width > MAX_COLUMNS {
            bail!(
                "{source}:{line_no}: {width} fields, more than the {MAX_COLUMNS} columns allowed"
            );
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let parsed: Result<Vec<f64>, _> = fields.iter().map(|f| f.parse::<f64>()).collect();
        let row = match parsed {
            Ok(row) => row,
            Err(_) if header.is_none() && nrows == 0 => {
                header = Some(fields.iter().map(|f| f.to_string()).collect());
                ncols = Some(fields.len());
                continue;
            }
            Err(_) => {
                let (pos, bad) = fields
                    .iter()
                    .enumerate()
                    .find(|(_, f)| f.parse::<f64>().is_err())
                    .map_or((0, ""), |(j, f)| (j, *f));
                if bad.is_empty() {
                    bail!("{source}:{line_no}: field {} is empty", pos + 1);
                }
                bail!(
                    "{source}:{line_no}: field {}: expected a number, found `{bad}`",
                    pos + 1
                );
            }
        };
        if let Some(pos) = row.iter().position(|v| !v.is_finite()) {
            bail!(
                "{source}:{line_no}: field {} (`{}`) is not a finite number",
                pos + 1,
                fields.get(pos).copied().unwrap_or_default()
            );
        }
        match ncols {
            None => ncols = Some(row.len()),
            Some(n) if n != row.len() => {
                let what = if header.is_some() && nrows == 0 {
                    "as the header has"
                } else {
                    "as the lines above have"
                };
                bail!(
                    "{source}:{line_no}: expected {n} fields, {what}, found {}",
                    row.len()
                )
            }
            _ => {}
        }
        data.extend(row);
        nrows += 1;
    }
    if nrows == 0 {
        if header.is_some() {
            bail!("{source}: a header but no numeric rows");
        }
        bail!("{source}: no numeric rows");
    }
    let ncols = ncols.unwrap_or(0);
    let values = Array2::from_shape_vec((nrows, ncols), data)
        .with_context(|| format!("{source}: {nrows} rows of {ncols} fields"))?;
    Ok(CsvMatrix { header, values })
}

/// Writes a matrix as CSV with shortest round-trip formatting, an optional header row first.
///
/// # Errors
/// When the file cannot be written (the error names it).
pub fn write(
    path: &Path,
    values: ArrayView2<'_, f64>,
    header: Option<&[String]>,
) -> anyhow::Result<()> {
    let mut out = String::new();
    if let Some(h) = header {
        out.push_str(&h.join(","));
        out.push('\n');
    }
    for row in values.rows() {
        for (j, v) in row.iter().enumerate() {
            if j > 0 {
                out.push(',');
            }
            write!(out, "{v:?}")?;
        }
        out.push('\n');
    }
    std::fs::write(path, out).with_context(|| format!("{}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn err(text: &str) -> String {
        format!("{:#}", parse(text, "m.csv").unwrap_err())
    }

    #[test]
    fn header_values_bom_and_blank_lines() {
        let m = parse("\u{feff}a, b\n\n1,2\n 3 , 4e0 \n", "m.csv").unwrap();
        assert_eq!(m.header, Some(vec!["a".to_owned(), "b".to_owned()]));
        assert_eq!(m.values, ndarray::array![[1.0, 2.0], [3.0, 4.0]]);
        assert_eq!(parse("5\n", "m.csv").unwrap().header, None);
    }

    /// Issue 14 (reliability): every malformed text gets its own message, naming the line and field.
    #[test]
    fn malformed_text_is_named() {
        let wide = vec!["1"; MAX_COLUMNS + 1].join(",");
        for (text, expected) in [
            ("", "m.csv: no numeric rows"),
            ("\n \n", "m.csv: no numeric rows"),
            ("a,b\n", "m.csv: a header but no numeric rows"),
            (
                "1,2\n3\n",
                "m.csv:2: expected 2 fields, as the lines above have, found 1",
            ),
            (
                "a,b\n1,2,3\n",
                "m.csv:2: expected 2 fields, as the header has, found 3",
            ),
            (
                "1,2\n3,x\n",
                "m.csv:2: field 2: expected a number, found `x`",
            ),
            ("1,2\n3,\n", "m.csv:2: field 2 is empty"),
            ("1,NaN\n", "m.csv:1: field 2 (`NaN`) is not a finite number"),
            (
                "a\ninf\n",
                "m.csv:2: field 1 (`inf`) is not a finite number",
            ),
            (
                "1e400\n",
                "m.csv:1: field 1 (`1e400`) is not a finite number",
            ),
            (
                wide.as_str(),
                "m.csv:1: 65537 fields, more than the 65536 columns allowed",
            ),
        ] {
            assert_eq!(err(text), expected, "{text:.40}");
        }
    }

    proptest! {
        /// Whatever the text, `parse` returns (never panics), and a matrix it returns has finite values.
        #[test]
        fn parse_never_panics(text in "[0-9a-z,.\\-+eE \\n\\r\u{feff}NaIinf]{0,200}") {
            if let Ok(m) = parse(&text, "p.csv") {
                prop_assert!(m.values.iter().all(|v| v.is_finite()));
                prop_assert!(m.values.nrows() > 0);
            }
        }

        #[test]
        fn parse_never_panics_on_any_string(text in any::<String>()) {
            let _ = parse(&text, "p.csv");
        }
    }
}
