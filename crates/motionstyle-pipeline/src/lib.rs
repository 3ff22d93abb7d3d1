//! Style classification and translation of human motion, end to end: the composition of the workspace's crates
//! that users call (Etemad & Arya 2013, §5-§6; METHOD §0-§6).
//!
//! Training ([`StyleModelParams::fit`]) cuts labelled takes into gait cycles, encodes their poses in the walker's
//! heading frame, chooses one warping reference by global similarity and warps every cycle onto it (CoTW by
//! default), fits PCA on the warped postures, and trains one RBF-network ensemble per style on the PC coefficient
//! trajectories; with a neutral style it also trains, for every other style, per-DOF networks that learn what the
//! style changes beyond the linear method (input + the style's mean offset; [`translators`], a deviation from
//! the paper for generalisation), their settings chosen by inner take-grouped folds. [`classify_style`] and
//! [`translate_style`] apply a model to new clips; model files are versioned JSON ([`StyleModel::save`],
//! [`StyleModel::load`]), checked as a whole when read. This crate owns no numerical algorithm: it composes
//! `motionstyle-mocap`, `motionstyle-warp`, `motionstyle-decomp` and `motionstyle-rbfnn`.
//!
//! ```
//! use motionstyle_pipeline::{LabelledClip, StyleModel, StyleModelParams, classify_style, translate_style};
//! use motionstyle_synth::SynthParams;
//!
//! // Synthetic walkers (the `motionstyle-synth` crate): two actors, three takes of each style.
//! let takes: Vec<LabelledClip> = SynthParams::new()
//!     .actors(2)
//!     .takes_per_style(3)
//!     .styles(&["neutral", "happy"])
//!     .generate()?
//!     .into_iter()
//!     .map(LabelledClip::from)
//!     .collect();
//! let model = StyleModelParams::new().neutral(Some("neutral".into())).fit(&takes)?;
//! assert_eq!(model.styles(), ["happy", "neutral"]);
//!
//! let walk = &takes.iter().find(|t| t.style == "neutral").expect("a neutral take").clip;
//! let happy = translate_style(&model, walk, "happy", 1.0)?;
//! assert_eq!(classify_style(&model, &happy)?.style, "happy");
//!
//! // A model file reads back to a model that answers alike.
//! let again = StyleModel::from_json(&model.to_json()?, "model.json")?;
//! assert_eq!(classify_style(&again, walk)?, classify_style(&model, walk)?);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)
)]
#![doc(test(attr(deny(warnings))))]

mod across;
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
pub mod stream;
mod translate;
pub mod translators;
mod validate;

pub use classify::{
    ClassifySession, ClipClassification, CycleVerdict, ModelSequence, classify_style,
};
pub use error::{PipelineError, Result};
pub use file::{FORMAT_VERSION, ModelDescription};
pub use model::{
    CLASSIFY_LAMBDA_CHOICES, REFERENCE_POOL, StyleModel, StyleTiming, TakeSequences,
    TrainingSummary,
};
pub use params::{Pairing, StyleModelParams, ValidStyleModelParams, WarpMethod};
pub use prepare::LabelledClip;
pub use progress::{Progress, Stage};
pub use stream::{StreamLatency, StyleStream};
pub use translate::{
    Timing, TranslateOptions, TranslateSession, TranslationMethod, translate_blend,
    translate_style, translate_with, translate_with_options,
};
