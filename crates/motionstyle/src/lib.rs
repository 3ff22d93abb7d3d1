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
//! use motionstyle::{LabelledClip, StyleModelParams, classify_style, translate_style};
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
//! let model = StyleModelParams::new().neutral(Some("neutral".into())).fit(&takes)?;
//!
//! let walk = &takes[0].clip; // a neutral take
//! assert_eq!(classify_style(&model, walk)?.style, "neutral");
//! let sad = translate_style(&model, walk, "sad", 1.0)?;
//! assert_eq!(sad.skeleton(), walk.skeleton());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! ## Parameters
//! Every learner of the workspace is set up the same way: `XParams` (builder setters, each stating its
//! default) → `check(self)`, once and typed, nested parameters included → `ValidXParams`, whose `fit` returns the
//! fitted type `X` and can run on any number of data sets without checking again; `XParams::fit` does both
//! steps at once. The pairs: [`StyleModelParams`] → [`StyleModel`],
//! [`PoseEncoderParams`](mocap::pose::PoseEncoderParams) → [`PoseEncoder`](mocap::pose::PoseEncoder),
//! [`PcaParams`](decomp::PcaParams) → [`Pca`](decomp::Pca),
//! [`RbfModelParams`](decomp::RbfModelParams) → [`RbfModel`](decomp::RbfModel),
//! [`RbfNetworkParams`](rbfnn::RbfNetworkParams) → [`RbfNetwork`](rbfnn::RbfNetwork),
//! [`TranslationEnsembleParams`](rbfnn::TranslationEnsembleParams) →
//! [`TranslationEnsemble`](rbfnn::TranslationEnsemble),
//! [`ClassificationEnsembleParams`](rbfnn::ClassificationEnsembleParams) →
//! [`ClassificationEnsemble`](rbfnn::ClassificationEnsemble), [`KnnParams`](eval::KnnParams) →
//! [`Knn`](eval::Knn), [`SvmParams`](eval::SvmParams) → [`Svm`](eval::Svm). The warping plans follow it too:
//! [`CowParams::check`](warp::CowParams::check) returns the plan [`Cow`](warp::Cow) itself, and so does
//! [`DtwParams::check`](warp::DtwParams::check) for [`Dtw`](warp::Dtw).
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
    ClassifySession, ClipClassification, LabelledClip, PipelineError, StreamLatency, StyleModel,
    StyleModelParams, StyleStream, TranslateOptions, TranslateSession, ValidStyleModelParams,
    classify_style, translate_blend, translate_style,
};
