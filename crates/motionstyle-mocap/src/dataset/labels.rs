//! The labels table: a small CSV reader (quoted fields, BOM, CRLF) and the filters that select rows.

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use crate::{MocapError, Result};

/// Columns with a meaning of their own; every other column is kept in [`LabelRow::extra`].
pub const KNOWN_COLUMNS: [&str; 5] = ["file", "style", "actor", "content", "take"];

/// One row of a labels table.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LabelRow {
    /// The motion file, relative to the data set's folder, as written in the table.
    pub file: PathBuf,
    /// The style label.
    pub style: String,
    /// Who performed it, when the table has an `actor` column and the cell is not empty.
    pub actor: Option<String>,
    /// What is performed (`walk`, `run`...), when the table says.
    pub content: Option<String>,
    /// The take's name or number, when the table says.
    pub take: Option<String>,
    /// Every other column, by column name (empty cells included).
    pub extra: BTreeMap<String, String>,
    /// The 1-based line of the table the row starts on.
    pub line: usize,
}

impl LabelRow {
    /// The cell of `column` as text (`""` for an empty or absent cell).
    pub fn get(&self, column: &str) -> &str {
        fn opt(v: &Option<String>) -> &str {
            v.as_deref().unwrap_or("")
        }
        match column {
            "file" => self.file.to_str().unwrap_or(""),
            "style" => &self.style,
            "actor" => opt(&self.actor),
            "content" => opt(&self.content),
            "take" => opt(&self.take),
            other => self.extra.get(other).map_or("", String::as_str),
        }
    }
}

/// A parsed labels table.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Labels {
    /// Where it was read from (`<memory>` for [`Labels::parse`] without a path).
    pub source: String,
    /// The header's column names, in file order.
    pub columns: Vec<String>,
    /// The rows, in file order.
    pub rows: Vec<LabelRow>,
}

fn parse_error(
    source: &str,
    line: usize,
    expected: impl Into<String>,
    found: impl Into<String>,
) -> MocapError {
    MocapError::Parse {
        file: source.to_owned(),
        line,
        expected: expected.into(),
        found: found.into(),
    }
}

/// Splits CSV text into records of fields, each record with the line it starts on. Quoted fields may hold commas,
/// doubled quotes and line breaks; unquoted fields are trimmed; blank lines are skipped.
fn records(text: &str, source: &str) -> Result<Vec<(usize, Vec<String>)>> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut out = Vec::new();
    let mut chars = text.chars().peekable();
    let mut line = 1;
    while chars.peek().is_some() {
        let start = line;
        let mut fields = Vec::new();
        let mut field = String::new();
        let mut quoted = false;
        loop {
            match chars.next() {
                None => break,
                Some('"') if field.trim().is_empty() && !quoted => {
                    quoted = true;
                    field.clear();
                    loop {
                        match chars.next() {
                            None => {
                                return Err(parse_error(
                                    source,
                                    start,
                                    "a closing quote",
                                    "the end of the file",
                                ));
                            }
                            Some('"') if chars.peek() == Some(&'"') => {
                                chars.next();
                                field.push('"');
                            }
                            Some('"') => break,
                            Some(c) => {
                                if c == '\n' {
                                    line += 1;
                                }
                                field.push(c);
                            }
                        }
                    }
                }
                Some(',') => {
                    fields.push(finish(&mut field, &mut quoted));
                }
                Some('\r') if chars.peek() == Some(&'\n') => {}
                Some('\n') => {
                    line += 1;
                    break;
                }
                Some(c) if quoted => {
                    if !c.is_whitespace() {
                        return Err(parse_error(
                            source,
                            line,
                            "a comma after a quoted field",
                            format!("`{c}`"),
                        ));
                    }
                }
                Some(c) => field.push(c),
            }
        }
        fields.push(finish(&mut field, &mut quoted));
        if !(fields.len() == 1 && fields[0].is_empty()) {
            out.push((start, fields));
        }
    }
    Ok(out)
}

fn finish(field: &mut String, quoted: &mut bool) -> String {
    let f = std::mem::take(field);
    let f = if *quoted { f } else { f.trim().to_owned() };
    *quoted = false;
    f
}

impl Labels {
    /// Parses a labels table. `source` names it in errors.
    ///
    /// The header needs `file` and `style` columns; `actor`, `content` and `take` are recognised, any other
    /// column is kept as metadata. A UTF-8 byte-order mark and CRLF line ends are accepted.
    ///
    /// # Errors
    /// [`MocapError::Parse`] with the line: an empty table, a missing `file` or `style` column, a column named
    /// twice or without a name, a row with another number of fields than the header, an empty `file` or `style`
    /// cell, an absolute `file` path, a file listed twice, an unclosed quote.
    pub fn parse(text: &str, source: &str) -> Result<Self> {
        let mut recs = records(text, source)?.into_iter();
        let Some((hline, columns)) = recs.next() else {
            return Err(parse_error(
                source,
                1,
                "a header line with `file` and `style` columns",
                "an empty file",
            ));
        };
        for (i, c) in columns.iter().enumerate() {
            if c.is_empty() {
                return Err(parse_error(
                    source,
                    hline,
                    "a name for every column",
                    format!("column {} unnamed", i + 1),
                ));
            }
            if columns[..i].contains(c) {
                return Err(parse_error(
                    source,
                    hline,
                    "distinct column names",
                    format!("`{c}` twice"),
                ));
            }
        }
        let col = |name: &str| columns.iter().position(|c| c == name);
        let (Some(fcol), Some(scol)) = (col("file"), col("style")) else {
            let missing = if col("file").is_none() {
                "file"
            } else {
                "style"
            };
            return Err(parse_error(
                source,
                hline,
                format!("a `{missing}` column"),
                format!("columns {}", columns.join(", ")),
            ));
        };
        let mut rows: Vec<LabelRow> = Vec::new();
        let mut seen: BTreeMap<String, usize> = BTreeMap::new();
        for (line, fields) in recs {
            if fields.len() != columns.len() {
                return Err(parse_error(
                    source,
                    line,
                    format!("{} fields like the header", columns.len()),
                    format!("{} fields", fields.len()),
                ));
            }
            for (c, name) in [(fcol, "file"), (scol, "style")] {
                if fields[c].is_empty() {
                    return Err(parse_error(
                        source,
                        line,
                        format!("a `{name}` value"),
                        "an empty cell",
                    ));
                }
            }
            let file = &fields[fcol];
            if Path::new(file).is_absolute() {
                return Err(parse_error(
                    source,
                    line,
                    "a path relative to the data folder",
                    format!("`{file}`"),
                ));
            }
            if let Some(first) = seen.insert(file.clone(), line) {
                return Err(parse_error(
                    source,
                    line,
                    "each file listed once",
                    format!("`{file}` again (first on line {first})"),
                ));
            }
            let opt = |name: &str| {
                col(name)
                    .map(|c| fields[c].clone())
                    .filter(|v| !v.is_empty())
            };
            let extra = columns
                .iter()
                .zip(&fields)
                .filter(|(c, _)| !KNOWN_COLUMNS.contains(&c.as_str()))
                .map(|(c, v)| (c.clone(), v.clone()))
                .collect();
            rows.push(LabelRow {
                file: PathBuf::from(file),
                style: fields[scol].clone(),
                actor: opt("actor"),
                content: opt("content"),
                take: opt("take"),
                extra,
                line,
            });
        }
        Ok(Self {
            source: source.to_owned(),
            columns,
            rows,
        })
    }

    /// Reads and parses a labels file (see [`Labels::parse`]).
    ///
    /// # Errors
    /// [`MocapError::Io`] when the file cannot be read, [`MocapError::Parse`] as [`Labels::parse`] (also for text
    /// that is not UTF-8).
    pub fn read(path: &Path) -> Result<Self> {
        let bytes = std::fs::read(path).map_err(|source| MocapError::Io {
            path: path.to_owned(),
            source,
        })?;
        let name = path.display().to_string();
        let text = String::from_utf8(bytes).map_err(|e| {
            parse_error(
                &name,
                1,
                "UTF-8 text",
                format!("a bad byte at offset {}", e.utf8_error().valid_up_to()),
            )
        })?;
        Self::parse(&text, &name)
    }

    /// Checks that every filter names a column of this table.
    ///
    /// # Errors
    /// [`MocapError::InvalidParameter`] (`filter`) naming the unknown column and listing the table's columns.
    pub fn check_filters(&self, filters: &[Filter]) -> Result<()> {
        match filters.iter().find(|f| !self.columns.contains(&f.column)) {
            Some(f) => Err(MocapError::InvalidParameter {
                name: "filter",
                reason: format!(
                    "unknown column `{}` in {}; its columns are {}",
                    f.column,
                    self.source,
                    self.columns.join(", ")
                ),
            }),
            None => Ok(()),
        }
    }

    /// The distinct styles, sorted.
    pub fn styles(&self) -> Vec<String> {
        let mut s: Vec<String> = self.rows.iter().map(|r| r.style.clone()).collect();
        s.sort();
        s.dedup();
        s
    }
}

/// Reads a labels file's rows (see [`Labels::parse`] for the format).
///
/// # Errors
/// As [`Labels::read`].
pub fn read_labels(path: &Path) -> Result<Vec<LabelRow>> {
    Ok(Labels::read(path)?.rows)
}

/// A row filter `COLUMN=VALUE`: the row's cell in that column must equal the value exactly.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Filter {
    /// The column.
    pub column: String,
    /// The value its cell must have.
    pub value: String,
}

impl Filter {
    /// True when `row` has `value` in `column`.
    pub fn matches(&self, row: &LabelRow) -> bool {
        row.get(&self.column) == self.value
    }
}

impl FromStr for Filter {
    type Err = MocapError;
    /// Parses `COLUMN=VALUE` (split at the first `=`; the column is trimmed, the value kept as written).
    fn from_str(s: &str) -> Result<Self> {
        match s.split_once('=') {
            Some((c, v)) if !c.trim().is_empty() => Ok(Self {
                column: c.trim().to_owned(),
                value: v.to_owned(),
            }),
            _ => Err(MocapError::InvalidParameter {
                name: "filter",
                reason: format!("expected COLUMN=VALUE, got `{s}`"),
            }),
        }
    }
}

impl fmt::Display for Filter {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}={}", self.column, self.value)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoted_fields_bom_and_crlf() {
        let text = "\u{feff}file,style,note\r\n\"a, b.bvh\",happy,\"said \"\"hi\"\"\"\r\n\r\nc.bvh, sad ,\"two\nlines\"\r\nd.bvh,neutral,\n";
        let l = Labels::parse(text, "t.csv").unwrap();
        assert_eq!(l.columns, ["file", "style", "note"]);
        assert_eq!(l.rows.len(), 3);
        assert_eq!(l.rows[0].file, PathBuf::from("a, b.bvh"));
        assert_eq!(l.rows[0].extra["note"], "said \"hi\"");
        assert_eq!((l.rows[1].style.as_str(), l.rows[1].line), ("sad", 4));
        assert_eq!(l.rows[1].extra["note"], "two\nlines");
        assert_eq!((l.rows[2].line, l.rows[2].get("note")), (6, ""));
    }

    #[test]
    fn filters_parse_and_match() {
        let f: Filter = "subset=dataset-2".parse().unwrap();
        assert_eq!(
            (f.column.as_str(), f.value.as_str()),
            ("subset", "dataset-2")
        );
        assert_eq!(f.to_string(), "subset=dataset-2");
        let f: Filter = "note=a=b".parse().unwrap();
        assert_eq!(f.value, "a=b");
        for bad in ["=x", "novalue"] {
            let e = bad.parse::<Filter>().unwrap_err();
            assert!(
                matches!(&e, MocapError::InvalidParameter { name: "filter", reason } if reason.contains(bad)),
                "{e:?}"
            );
        }
        let l = Labels::parse("file,style,actor\nx.bvh,sad,\n", "m").unwrap();
        assert!("actor=".parse::<Filter>().unwrap().matches(&l.rows[0]));
        assert_eq!(l.rows[0].actor, None);
    }
}
