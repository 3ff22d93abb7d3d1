//! `motionstyle train`: the model parameters its options ask for, checked, with a bad value told in terms of the
//! option that set it.

use motionstyle_mocap::cycles::Segmentation;
use motionstyle_pipeline::{
    Pairing, PipelineError, StyleModelParams, ValidStyleModelParams, WarpMethod,
};

use crate::{ExperimentsError, Result};

/// The options of `motionstyle train` that set model parameters; `None` leaves a setting to the model's
/// default (or to the inner folds, with [`Self::auto`]).
#[derive(Clone, Debug, Default)]
pub struct TrainSettings {
    /// How takes become sequences.
    pub segmentation: Segmentation,
    /// Time warping, as `--warp` names it (`cow`, `dtw`, `linear`).
    pub warp: String,
    /// Translation pairing, as `--pairing` names it (`balanced`, `nearest`).
    pub pairing: String,
    /// Principal components for classification.
    pub components: usize,
    /// The neutral style, when the model also translates.
    pub neutral: Option<String>,
    /// `--translate-spread`.
    pub translate_spread: Option<f64>,
    /// `--translate-goal`.
    pub translate_goal: Option<f64>,
    /// `--translate-lambda`.
    pub translate_lambda: Option<f64>,
    /// `--translate-neurons`.
    pub translate_neurons: Option<usize>,
    /// `--classify-lambda`.
    pub classify_lambda: Option<f64>,
    /// Choose the settings not given by inner folds (not `--no-auto`).
    pub auto: bool,
    /// Residual translation networks (not `--direct`).
    pub residual: bool,
}

impl TrainSettings {
    /// The model parameters, checked ([`StyleModelParams::check`]).
    ///
    /// # Errors
    /// The pipeline's [`PipelineError::InvalidParameter`] for an unknown warp or pairing; a parameter refused by
    /// the check is [`ExperimentsError::BadOption`] naming the option that set it (`--translate-goal: ...`).
    pub fn params(&self) -> Result<ValidStyleModelParams> {
        let mut params = StyleModelParams::new()
            .segmentation(self.segmentation)
            .warp(self.warp.parse::<WarpMethod>()?)
            .pairing(self.pairing.parse::<Pairing>()?)
            .components(self.components)
            .neutral(self.neutral.clone());
        if let Some(f) = self.translate_spread {
            params = params.translate_spread_factor(f);
        }
        if let Some(f) = self.translate_goal {
            params = params.translate_goal_fraction(f);
        }
        if let Some(l) = self.translate_lambda {
            params = params.translate_lambda(l);
        }
        if let Some(n) = self.translate_neurons {
            params = params.translate_neurons(n);
        }
        if let Some(l) = self.classify_lambda {
            params = params.classify_lambda(l);
        }
        params = params.auto_settings(self.auto).residual(self.residual);
        params.check().map_err(name_the_option)
    }
}

/// A parameter error of [`StyleModelParams::check`] told in terms of the option that set the parameter.
fn name_the_option(e: PipelineError) -> ExperimentsError {
    if let PipelineError::InvalidParameter { name, reason } = &e {
        let option = match *name {
            "components" => Some("--components"),
            "translate_spread_factor" => Some("--translate-spread"),
            "translate_goal_fraction" => Some("--translate-goal"),
            "translate_lambda" => Some("--translate-lambda"),
            "classify_lambda" => Some("--classify-lambda"),
            "neurons" => Some("--translate-neurons"),
            _ => None,
        };
        if let Some(option) = option {
            return ExperimentsError::BadOption {
                option: option.to_owned(),
                reason: reason.clone(),
            };
        }
    }
    e.into()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings() -> TrainSettings {
        TrainSettings {
            warp: "cow".into(),
            pairing: "balanced".into(),
            components: 10,
            auto: true,
            residual: true,
            ..TrainSettings::default()
        }
    }

    #[test]
    fn a_refused_parameter_names_its_option() {
        let s = TrainSettings {
            translate_goal: Some(-1.0),
            ..settings()
        };
        let e = s.params().unwrap_err();
        assert_eq!(
            e.to_string(),
            "--translate-goal: must be zero or positive, got -1"
        );
        let s = TrainSettings {
            warp: "fast".into(),
            ..settings()
        };
        assert_eq!(
            s.params().unwrap_err().to_string(),
            "invalid parameter `warp`: `fast` is not one of cow, dtw, linear"
        );
        assert!(settings().params().is_ok());
    }
}
