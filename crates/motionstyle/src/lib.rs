//! Classify and translate the style of human motion, in pure Rust.
//!
//! An implementation of Etemad & Arya, "Classification and translation of style and affect in human motion
//! using RBF neural networks" (Neurocomputing 2013). This facade only re-exports the workspace's crates:
//! [`mocap`] (clips, BVH, ASF/AMC, glTF, pose preparation, gait cycles), [`warp`] (COW, DTW), [`decomp`]
//! (PCA, Gaussian-RBF trajectory models), [`rbfnn`] (RBF networks by orthogonal least squares, ensembles),
//! [`pipeline`] (training, [`classify_style`], [`translate_style`]), [`eval`] (folds, confusion matrices, KNN and
//! SVM baselines) and [`experiments`] (the evaluation of METHOD §7, data-set reports, the demo job, the report
//! page).
//!
//! [`synth`] makes the seeded synthetic walkers that the examples, tests and benches train and test on.
//!
//! ```
//! use motionstyle::synth::SynthParams;
//! use motionstyle::{LabelledClip, StyleModel, StyleModelParams, classify_style, translate_style};
//!
//! // Synthetic walkers: two actors, two takes per style.
//! let takes: Vec<LabelledClip> = SynthParams::new()
//!     .actors(2)
//!     .takes_per_style(2)
//!     .styles(&["neutral", "sad"])
//!     .generate()?
//!     .into_iter()
//!     .map(LabelledClip::from)
//!     .collect();
//! let model = StyleModel::fit(&StyleModelParams::new().neutral(Some("neutral".into())), &takes)?;
//!
//! let walk = &takes[0].clip; // a neutral take
//! assert_eq!(classify_style(&model, walk)?.style, "neutral");
//! let sad = translate_style(&model, walk, "sad", 1.0)?;
//! assert_eq!(sad.skeleton(), walk.skeleton());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)
)]
#![doc(test(attr(deny(warnings))))]

pub use motionstyle_decomp as decomp;
pub use motionstyle_eval as eval;
pub use motionstyle_experiments as experiments;
pub use motionstyle_mocap as mocap;
pub use motionstyle_pipeline as pipeline;
pub use motionstyle_rbfnn as rbfnn;
pub use motionstyle_synth as synth;
pub use motionstyle_warp as warp;

pub use motionstyle_mocap::{Clip, Skeleton};
pub use motionstyle_pipeline::{
    ClassifySession, ClipClassification, LabelledClip, PipelineError, StyleModel, StyleModelParams,
    StyleStream, classify_style, translate_blend, translate_style,
};
