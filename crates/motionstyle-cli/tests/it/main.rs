//! End-to-end tests of the `motionstyle` program.

mod evaluate;
mod hostile;
mod stream;
