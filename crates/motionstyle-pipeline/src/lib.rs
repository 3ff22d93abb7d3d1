//! Style classification and translation of human motion, end to end: the composition of the workspace's crates
//! that users call (Etemad & Arya 2013, §5-§6; METHOD §0-§6).
//!
//! Training ([`StyleModel::fit`]) cuts labelled takes into gait cycles, encodes their poses in the walker's
//! heading frame, chooses one warping reference by global similarity and warps every cycle onto it (CoTW by
//! default), fits PCA on the warped postures, and trains one RBF-network ensemble per style on the PC coefficient
//! trajectories; with a neutral style it also trains, for every other style, per-DOF networks that learn what the
//! style changes beyond the linear method (input + the style's mean offset; [`translators`], a deviation from
//! the paper for generalisation), their settings chosen by inner take-grouped folds. [`classify_style`] and [`translate_style`] apply a model to new clips; model files are
//! versioned JSON ([`StyleModel::save`], [`StyleModel::load`]). This crate owns no numerical algorithm: it composes
//! `motionstyle-mocap`, `motionstyle-warp`, `motionstyle-decomp` and `motionstyle-rbfnn`.
#![deny(missing_docs)]
#![doc(test(attr(deny(warnings))))]

mod classify;
mod error;
mod file;
mod model;
pub mod pairing;
mod params;
pub mod parts;
pub mod prepare;
mod progress;
pub mod stitch;
mod translate;
pub mod translators;
mod validate;

pub use classify::{ClipClassification, CycleVerdict, ModelSequence, classify_style};
pub use error::{PipelineError, Result};
pub use file::{FORMAT_VERSION, ModelDescription};
pub use model::{CLASSIFY_LAMBDA_CHOICES, StyleModel, StyleTiming, TrainingSummary};
pub use params::{Pairing, StyleModelParams, WarpMethod};
pub use prepare::LabelledClip;
pub use progress::{Progress, Stage};
pub use translate::{TranslationMethod, translate_blend, translate_style, translate_with};
