//! Evaluation of the method on labelled takes (METHOD §7): cross-validated classification beside KNN and SVM
//! baselines, and measured translations beside their controls.

pub mod classification;
mod markdown;
mod run;
pub mod translation;

pub use classification::{
    ClassificationRow, Classifiers, PairFeatures, Protocol, classify_pair, leave_one_cycle_out,
    pair_features,
};
pub use run::{
    AblationRow, EvaluationParams, GOAL_GRID, Report, SPREAD_GRID, Step, TranslationAblation,
    TunedTranslation, VARIETY_RANGE, evaluate,
};
pub use translation::{Controls, Figures, TranslationEvaluation, evaluate_translation, pool};
