//! Numeric matrices as CSV: rows = frames (or samples), columns = channels, an optional header row of names.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, bail};
use ndarray::{Array2, ArrayView2};

/// A matrix read from CSV, with the header's names when the first row was not numeric.
pub struct CsvMatrix {
    /// Column names from the header row, if there was one.
    pub header: Option<Vec<String>>,
    /// The values: one row per CSV line.
    pub values: Array2<f64>,
}

/// Reads a numeric CSV file. A first line whose fields are not all numbers is taken as a header; blank lines are
/// skipped; every other line must have the same number of fields, all finite numbers.
pub fn read(path: &Path) -> anyhow::Result<CsvMatrix> {
    let text = std::fs::read_to_string(path).with_context(|| format!("{}", path.display()))?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
    let mut header = None;
    let mut data = Vec::new();
    let mut ncols = None;
    let mut nrows = 0usize;
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() {
            continue;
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
                let bad = fields
                    .iter()
                    .find(|f| f.parse::<f64>().is_err())
                    .unwrap_or(&"");
                bail!(
                    "{}:{}: expected a number, found `{bad}`",
                    path.display(),
                    i + 1
                );
            }
        };
        if let Some(pos) = row.iter().position(|v| !v.is_finite()) {
            bail!(
                "{}:{}: field {} is not a finite number",
                path.display(),
                i + 1,
                pos + 1
            );
        }
        match ncols {
            None => ncols = Some(row.len()),
            Some(n) if n != row.len() => {
                bail!(
                    "{}:{}: expected {n} fields, found {}",
                    path.display(),
                    i + 1,
                    row.len()
                )
            }
            _ => {}
        }
        data.extend(row);
        nrows += 1;
    }
    let ncols = ncols.unwrap_or(0);
    if nrows == 0 {
        bail!("{}: no numeric rows", path.display());
    }
    let values = Array2::from_shape_vec((nrows, ncols), data)?;
    Ok(CsvMatrix { header, values })
}

/// Writes a matrix as CSV with shortest round-trip formatting, an optional header row first.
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
