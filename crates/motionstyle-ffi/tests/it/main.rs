//! The C ABI driven from Rust: every entry point's results and failures (`api`), and the header checked against
//! the code (`header`), live streams (`stream`).

mod api;
mod header;
mod stream;
