//! The command line's numeric CSV reader (`motionstyle-experiments/src/csv.rs`, a pure `parse(text, source)` that
//! needs only std, thiserror and ndarray, included here as a module) on arbitrary bytes decoded lossily: it must never
//! panic, and a matrix it accepts has at least one row, only finite values and a header as wide as the rows.
#![no_main]

use libfuzzer_sys::fuzz_target;

// `read` and `write` of the file are not fuzzed (they touch the file system).
#[allow(dead_code)]
#[path = "../../crates/motionstyle-experiments/src/csv.rs"]
mod csv;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let Ok(matrix) = csv::parse(&text, "fuzz.csv") else {
        return;
    };
    assert!(matrix.values.nrows() > 0);
    assert!(matrix.values.ncols() <= csv::MAX_COLUMNS);
    assert!(matrix.values.iter().all(|v| v.is_finite()));
    if let Some(header) = &matrix.header {
        assert_eq!(header.len(), matrix.values.ncols());
    }
});
