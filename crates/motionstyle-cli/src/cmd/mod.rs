//! One module per subcommand, each with its `Args` and `run`.

pub mod convert;
pub mod cycles;
pub mod demo;
pub mod inspect;
pub mod rbf_fit;
pub mod warp;
