//! Evaluation of the method on labelled takes (METHOD §7): cross-validated classification beside KNN and SVM
//! baselines, and measured translations beside their controls.

pub mod classification;
mod markdown;
mod run;
pub mod translation;

pub use classification::{
    ClassificationRow, Classifiers, LEARNING_DRAWS, MulticlassRow, PairFeatures, PairRows,
    Protocol, classify_multiclass, classify_pair, classify_pair_spreads, export_features,
    feature_files, leave_one_cycle_out, pair_features,
};
pub use run::{
    AblationRow, ChosenSettings, EvaluationParams, LearningCurveClassification, LearningCurveRow,
    Report, SPREAD_GRID, Step, TranslationAblation, VARIETY_RANGE, evaluate,
};
pub use translation::{
    Controls, Figures, TranslationEvaluation, TranslationJudging, evaluate_translation, pool,
};
