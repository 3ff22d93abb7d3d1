//! The C ABI driven from Rust: every entry point's results and failures (`api`), and the header checked against
//! the code (`header`).

mod api;
mod header;
