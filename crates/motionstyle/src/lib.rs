//! Classify and translate the style of human motion.
//!
//! This facade only re-exports the workspace's crates; see each for its part of the method.
#![deny(missing_docs)]
#![doc(test(attr(deny(warnings))))]

pub use motionstyle_decomp as decomp;
pub use motionstyle_mocap as mocap;
pub use motionstyle_pipeline as pipeline;
pub use motionstyle_rbfnn as rbfnn;
pub use motionstyle_warp as warp;
