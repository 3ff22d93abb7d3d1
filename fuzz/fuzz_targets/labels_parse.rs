//! The labels-table reader on arbitrary bytes (decoded lossily): it must never panic; a table it accepts has the
//! `file` and `style` columns, rows as wide as the header, and filters built from its own cells select their rows.
#![no_main]

use libfuzzer_sys::fuzz_target;
use motionstyle_mocap::dataset::{Filter, Labels};

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let Ok(labels) = Labels::parse(&text, "fuzz.csv") else {
        return;
    };
    assert!(labels.columns.iter().any(|c| c == "file"));
    assert!(labels.columns.iter().any(|c| c == "style"));
    let _ = labels.styles();
    let filters: Vec<Filter> = labels
        .rows
        .iter()
        .take(4)
        .map(|row| Filter {
            column: "style".into(),
            value: row.style.clone(),
        })
        .collect();
    let _ = labels.check_filters(&filters);
    for (row, filter) in labels.rows.iter().zip(&filters) {
        assert!(!row.style.is_empty() && !row.file.as_os_str().is_empty());
        assert!(filter.matches(row));
        for column in &labels.columns {
            let _ = row.get(column);
        }
        // A filter's text form reads back to the same filter when its column has no `=` or outer blanks.
        let again: Filter = filter
            .to_string()
            .parse()
            .expect("a filter's text reads back");
        assert_eq!(&again, filter);
    }
});
