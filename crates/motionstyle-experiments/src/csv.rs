//! Numeric matrices as CSV: rows = frames (or samples), columns = channels, an optional header row of names.
//!
//! [`parse`] is a pure function of the text (no file system, nothing else of this crate: the module needs only
//! std, `thiserror` and `ndarray`), so that a fuzz target can include this file alone; it never panics, whatever
//! the text.

use std::fmt::Write as _;
use std::path::Path;

use ndarray::{Array2, ArrayView2};

/// The most columns a matrix may have: far more than any motion (channels) or feature matrix, and a bound on
/// what one line can make the reader allocate.
pub const MAX_COLUMNS: usize = 1 << 16;

/// What is wrong with a CSV file or text; `file` names it as the caller did (`file:line: ...`).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CsvError {
    /// The file cannot be read or written.
    #[error("{file}")]
    Io {
        /// The file.
        file: String,
        /// Why.
        source: std::io::Error,
    },
    /// The file is not UTF-8 text.
    #[error("{file}: not UTF-8 text (invalid byte at offset {offset})")]
    NotUtf8 {
        /// The file.
        file: String,
        /// Offset of the first invalid byte.
        offset: usize,
    },
    /// A line has more than [`MAX_COLUMNS`] fields.
    #[error("{file}:{line}: {width} fields, more than the {MAX_COLUMNS} columns allowed")]
    TooManyColumns {
        /// The file.
        file: String,
        /// The line (1-based).
        line: usize,
        /// Its number of fields.
        width: usize,
    },
    /// A field is empty.
    #[error("{file}:{line}: field {field} is empty")]
    EmptyField {
        /// The file.
        file: String,
        /// The line (1-based).
        line: usize,
        /// The field (1-based).
        field: usize,
    },
    /// A field is not a number.
    #[error("{file}:{line}: field {field}: expected a number, found `{found}`")]
    NotANumber {
        /// The file.
        file: String,
        /// The line (1-based).
        line: usize,
        /// The field (1-based).
        field: usize,
        /// Its text.
        found: String,
    },
    /// A field is a number but not a finite one (`NaN`, `inf`, `1e400`).
    #[error("{file}:{line}: field {field} (`{found}`) is not a finite number")]
    NotFinite {
        /// The file.
        file: String,
        /// The line (1-based).
        line: usize,
        /// The field (1-based).
        field: usize,
        /// Its text.
        found: String,
    },
    /// A line has another number of fields than the header (or the lines above).
    #[error(
        "{file}:{line}: expected {expected} fields, {}, found {found}",
        if *.after_header { "as the header has" } else { "as the lines above have" }
    )]
    FieldCount {
        /// The file.
        file: String,
        /// The line (1-based).
        line: usize,
        /// The fields of the header or of the first row.
        expected: usize,
        /// The fields of this line.
        found: usize,
        /// Whether this is the first line after the header (which set `expected`).
        after_header: bool,
    },
    /// A header row and nothing else.
    #[error("{file}: a header but no numeric rows")]
    HeaderOnly {
        /// The file.
        file: String,
    },
    /// No line at all (or only blank ones).
    #[error("{file}: no numeric rows")]
    NoRows {
        /// The file.
        file: String,
    },
    /// The values do not fill `rows` × `cols` (cannot happen after the checks above; never a panic).
    #[error("{file}: {rows} rows of {cols} fields")]
    Shape {
        /// The file.
        file: String,
        /// Rows read.
        rows: usize,
        /// Fields per row.
        cols: usize,
    },
}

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
/// [`CsvError::Io`] when the file cannot be read, [`CsvError::NotUtf8`] when it is not UTF-8 text (both name the
/// file), or as [`parse`].
pub fn read(path: &Path) -> Result<CsvMatrix, CsvError> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| CsvError::Io {
        file: file.clone(),
        source,
    })?;
    let text = String::from_utf8(bytes).map_err(|e| CsvError::NotUtf8 {
        file: file.clone(),
        offset: e.utf8_error().valid_up_to(),
    })?;
    parse(&text, &file)
}

/// Parses numeric CSV text; `source` names it in messages (`source:line: ...`).
///
/// A first line whose fields are not all numbers is taken as a header (a leading byte-order mark is dropped);
/// blank lines are skipped; every other line must have the header's number of fields (or the first row's), at
/// most [`MAX_COLUMNS`], each a finite number.
///
/// # Errors
/// A field that is not a number ([`CsvError::NotANumber`]) or is empty ([`CsvError::EmptyField`]), a non-finite
/// number ([`CsvError::NotFinite`]), a line with another number of fields ([`CsvError::FieldCount`]), too many
/// columns ([`CsvError::TooManyColumns`]), or no numeric row at all ([`CsvError::HeaderOnly`],
/// [`CsvError::NoRows`]): each names the line and the field.
pub fn parse(text: &str, source: &str) -> Result<CsvMatrix, CsvError> {
    let file = || source.to_owned();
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
            return Err(CsvError::TooManyColumns {
                file: file(),
                line: line_no,
                width,
            });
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
                    return Err(CsvError::EmptyField {
                        file: file(),
                        line: line_no,
                        field: pos + 1,
                    });
                }
                return Err(CsvError::NotANumber {
                    file: file(),
                    line: line_no,
                    field: pos + 1,
                    found: bad.to_owned(),
                });
            }
        };
        if let Some(pos) = row.iter().position(|v| !v.is_finite()) {
            return Err(CsvError::NotFinite {
                file: file(),
                line: line_no,
                field: pos + 1,
                found: fields.get(pos).copied().unwrap_or_default().to_owned(),
            });
        }
        match ncols {
            None => ncols = Some(row.len()),
            Some(n) if n != row.len() => {
                return Err(CsvError::FieldCount {
                    file: file(),
                    line: line_no,
                    expected: n,
                    found: row.len(),
                    after_header: header.is_some() && nrows == 0,
                });
            }
            _ => {}
        }
        data.extend(row);
        nrows += 1;
    }
    if nrows == 0 {
        if header.is_some() {
            return Err(CsvError::HeaderOnly { file: file() });
        }
        return Err(CsvError::NoRows { file: file() });
    }
    let ncols = ncols.unwrap_or(0);
    let values = Array2::from_shape_vec((nrows, ncols), data).map_err(|_| CsvError::Shape {
        file: file(),
        rows: nrows,
        cols: ncols,
    })?;
    Ok(CsvMatrix { header, values })
}

/// Writes a matrix as CSV with shortest round-trip formatting, an optional header row first.
///
/// # Errors
/// [`CsvError::Io`] when the file cannot be written (naming it).
pub fn write(
    path: &Path,
    values: ArrayView2<'_, f64>,
    header: Option<&[String]>,
) -> Result<(), CsvError> {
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
            // Writing into a String cannot fail.
            let _ = write!(out, "{v:?}");
        }
        out.push('\n');
    }
    std::fs::write(path, out).map_err(|source| CsvError::Io {
        file: path.display().to_string(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn err(text: &str) -> String {
        parse(text, "m.csv").unwrap_err().to_string()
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

    /// The variants carry the values of the message (issue 16: typed errors).
    #[test]
    fn variants_carry_line_field_and_text() {
        match parse("a,b\n1,2\n3,x\n", "m.csv") {
            Err(CsvError::NotANumber {
                file,
                line,
                field,
                found,
            }) => assert_eq!(
                (file.as_str(), line, field, found.as_str()),
                ("m.csv", 3, 2, "x")
            ),
            other => panic!("{other:?}"),
        }
        match parse("a,b\n1,2,3\n", "m.csv") {
            Err(CsvError::FieldCount {
                line,
                expected,
                found,
                after_header,
                ..
            }) => assert_eq!((line, expected, found, after_header), (2, 2, 3, true)),
            other => panic!("{other:?}"),
        }
        let dir = std::env::temp_dir().join(format!("motionstyle-csv-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let missing = dir.join("missing.csv");
        match read(&missing) {
            Err(CsvError::Io { file, source }) => {
                assert_eq!(file, missing.display().to_string());
                assert_eq!(source.kind(), std::io::ErrorKind::NotFound);
            }
            other => panic!("{other:?}"),
        }
        let bad = dir.join("bad.csv");
        std::fs::write(&bad, b"1,2\n\xff\n").unwrap();
        match read(&bad) {
            Err(CsvError::NotUtf8 { offset, .. }) => assert_eq!(offset, 4),
            other => panic!("{other:?}"),
        }
        let out = dir.join("out.csv");
        write(
            &out,
            ndarray::array![[1.0, 0.1], [-2.5, 3e-20]].view(),
            Some(&["a".into(), "b".into()]),
        )
        .unwrap();
        assert_eq!(
            std::fs::read_to_string(&out).unwrap(),
            "a,b\n1.0,0.1\n-2.5,3e-20\n"
        );
        std::fs::remove_dir_all(&dir).unwrap();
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
