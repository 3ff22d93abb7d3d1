//! One module per subcommand, each with its `Args` and `run`.

pub mod classify;
pub mod convert;
pub mod cycles;
pub mod data;
pub mod demo;
pub mod evaluate;
pub mod inspect;
pub mod pca;
pub mod rbf_fit;
pub mod retarget;
pub mod sf_model;
pub mod stream;
pub mod train;
pub mod translate;
pub mod warp;
