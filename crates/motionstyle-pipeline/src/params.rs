//! Training parameters, with their defaults and one validation step.

use motionstyle_mocap::Clip;
use motionstyle_mocap::cycles::{CycleParams, Segmentation};
use motionstyle_mocap::pose::{Axis, PoseEncoderParams};
use motionstyle_mocap::retarget::detect_up;
use serde::{Deserialize, Serialize};

use crate::progress::Progress;
use crate::{LabelledClip, PipelineError, Result, StyleModel};

/// How training and test sequences are aligned in time before learning (METHOD §2).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WarpMethod {
    /// Correlation optimised warping (the paper's CoTW), one path for all channels of a sequence.
    #[default]
    Cow,
    /// Dynamic time warping (Sakoe & Chiba), one path for all channels.
    Dtw,
    /// Plain linear resampling to the reference's length (the baseline).
    Linear,
}

impl std::str::FromStr for WarpMethod {
    type Err = PipelineError;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "cow" => Ok(Self::Cow),
            "dtw" => Ok(Self::Dtw),
            "linear" | "resample" => Ok(Self::Linear),
            _ => Err(PipelineError::InvalidParameter {
                name: "warp",
                reason: format!("`{s}` is not one of cow, dtw, linear"),
            }),
        }
    }
}

/// How each stylistic training sequence gets the neutral sequence a translator learns to map to it (METHOD §6,
/// translation mode; [`crate::pairing`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum Pairing {
    /// The most similar neutral sequences under the constraint that every one is used about equally often
    /// ([`crate::pairing::pair_balanced`]), so the translator's inputs cover all neutral walks.
    #[default]
    Balanced,
    /// The most similar neutral sequence for each, independently ([`crate::pairing::pair_with_neutral`],
    /// METHOD §6 as written): a few neutral sequences can take most of the pairs.
    Nearest,
}

impl std::str::FromStr for Pairing {
    type Err = PipelineError;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "balanced" => Ok(Self::Balanced),
            "nearest" => Ok(Self::Nearest),
            _ => Err(PipelineError::InvalidParameter {
                name: "pairing",
                reason: format!("`{s}` is not one of balanced, nearest"),
            }),
        }
    }
}

/// Parameters of [`crate::StyleModel`] training. Build with [`StyleModelParams::new`] and the setters; every
/// setter names its default.
#[derive(Clone, Debug, PartialEq)]
pub struct StyleModelParams {
    pub(crate) segmentation: Segmentation,
    pub(crate) cycles: CycleParams,
    pub(crate) pose: PoseEncoderParams,
    pub(crate) warp: WarpMethod,
    pub(crate) slack: usize,
    pub(crate) segment_fraction: f64,
    pub(crate) components: usize,
    pub(crate) spread_factor: f64,
    pub(crate) goal_fraction: f64,
    pub(crate) translate_goal_fraction: Option<f64>,
    pub(crate) translate_spread_factor: Option<f64>,
    pub(crate) classify_neurons: usize,
    pub(crate) translate_neurons: Option<usize>,
    pub(crate) translate_lambda: Option<f64>,
    pub(crate) classify_lambda: Option<f64>,
    pub(crate) residual: bool,
    pub(crate) auto_settings: bool,
    pub(crate) pairing: Pairing,
    pub(crate) neutral: Option<String>,
    pub(crate) blend_frames: usize,
    pub(crate) foot_planting: bool,
}

/// [`StyleModelParams`] that [`StyleModelParams::check`] accepted, nested parameters included: trains a
/// [`StyleModel`] with [`ValidStyleModelParams::fit`]. It reads as the parameters it wraps (`Deref`).
#[derive(Clone, Debug)]
pub struct ValidStyleModelParams(pub(crate) StyleModelParams);

impl std::ops::Deref for ValidStyleModelParams {
    type Target = StyleModelParams;

    fn deref(&self) -> &StyleModelParams {
        &self.0
    }
}

impl Default for StyleModelParams {
    fn default() -> Self {
        Self::new()
    }
}

impl StyleModelParams {
    /// The defaults (see each setter).
    pub fn new() -> Self {
        Self {
            segmentation: Segmentation::Auto,
            cycles: CycleParams::default(),
            pose: PoseEncoderParams::new(),
            warp: WarpMethod::Cow,
            slack: 2,
            segment_fraction: 1.0 / 8.0,
            components: 10,
            spread_factor: 1.0,
            goal_fraction: 0.01,
            translate_goal_fraction: None,
            translate_spread_factor: None,
            classify_neurons: 20,
            translate_neurons: None,
            translate_lambda: None,
            classify_lambda: None,
            residual: true,
            auto_settings: true,
            pairing: Pairing::Balanced,
            neutral: None,
            blend_frames: 4,
            foot_planting: true,
        }
    }

    /// How takes become sequences: gait cycles, or whole files. Default [`Segmentation::Auto`].
    pub fn segmentation(mut self, mode: Segmentation) -> Self {
        self.segmentation = mode;
        self
    }

    /// Gait-cycle detection settings. Default [`CycleParams::default`].
    pub fn cycles(mut self, params: CycleParams) -> Self {
        self.cycles = params;
        self
    }

    /// Pose preparation: joints left out, Euler or rotation-vector channels, heading. Default
    /// [`PoseEncoderParams::new`].
    pub fn pose(mut self, params: PoseEncoderParams) -> Self {
        self.pose = params;
        self
    }

    /// The pose preparation settings.
    pub fn pose_params(&self) -> &PoseEncoderParams {
        &self.pose
    }

    /// The time-warping method. Default [`WarpMethod::Cow`].
    pub fn warp(mut self, method: WarpMethod) -> Self {
        self.warp = method;
        self
    }

    /// COW slack in frames. Default 2 (METHOD §2: cycles of 26-36 frames at 30 fps leave little room).
    pub fn slack(mut self, slack: usize) -> Self {
        self.slack = slack;
        self
    }

    /// COW segment length as a fraction of the reference's length; the smallest valid segment at least that
    /// long is used. Default 1/8 (the paper's m/8).
    pub fn segment_fraction(mut self, fraction: f64) -> Self {
        self.segment_fraction = fraction;
        self
    }

    /// Principal components r for classification. Default 10 (the paper's first and subsequent 9 PCs); fewer
    /// when the data have fewer pose channels.
    pub fn components(mut self, r: usize) -> Self {
        self.components = r;
        self
    }

    /// RBF spread as a multiple of the median distance between the training inputs of a network. Default 1.
    pub fn spread_factor(mut self, factor: f64) -> Self {
        self.spread_factor = factor;
        self
    }

    /// Training stops once the mean squared error falls below this fraction of the targets' variance (the
    /// paper's termination rate η, made scale-free). Default 0.01.
    pub fn goal_fraction(mut self, fraction: f64) -> Self {
        self.goal_fraction = fraction;
        self
    }

    /// The goal of the translation networks alone, as a fraction of the stylistic targets' variance. Default:
    /// [`StyleModelParams::goal_fraction`]'s value.
    pub fn translate_goal_fraction(mut self, fraction: f64) -> Self {
        self.translate_goal_fraction = Some(fraction);
        self
    }

    /// The goal fraction the translation networks train with.
    pub fn translation_goal(&self) -> f64 {
        self.translate_goal_fraction.unwrap_or(self.goal_fraction)
    }

    /// The spread factor of the translation networks alone. Residual form: in units of each DOF's median
    /// pairwise input distance, default chosen by the inner folds from [`crate::translators::SPREAD_CHOICES`]
    /// (1 without the automatic mode). The paper's form: default [`StyleModelParams::spread_factor`]'s value.
    pub fn translate_spread_factor(mut self, factor: f64) -> Self {
        self.translate_spread_factor = Some(factor);
        self
    }

    /// The spread factor the classification networks train with ([`StyleModelParams::spread_factor`]).
    pub fn classification_spread(&self) -> f64 {
        self.spread_factor
    }

    /// The spread factor the translation networks train with.
    pub fn translation_spread(&self) -> f64 {
        self.translate_spread_factor.unwrap_or(self.spread_factor)
    }

    /// Neuron cap per classification network. Default 20.
    pub fn classify_neurons(mut self, n: usize) -> Self {
        self.classify_neurons = n;
        self
    }

    /// Neuron cap per translation network (one per DOF). Default: chosen by the inner folds from
    /// [`crate::translators::NEURON_CHOICES`] in the automatic mode, else 10 (METHOD §6: 5-10 suffice, more
    /// over-fit).
    pub fn translate_neurons(mut self, n: usize) -> Self {
        self.translate_neurons = Some(n);
        self
    }

    /// How translation training pairs are formed (also the pairs of the style features in
    /// `motionstyle_experiments::reports::sf_rmse_table`). Default [`Pairing::Balanced`].
    pub fn pairing(mut self, pairing: Pairing) -> Self {
        self.pairing = pairing;
        self
    }

    /// The neutral style: when set, the model also learns to translate it into every other style, and the
    /// neutral style joins the styles it classifies. Default none (classification only).
    pub fn neutral(mut self, style: Option<String>) -> Self {
        self.neutral = style;
        self
    }

    /// Frames blended on each side of a seam between translated cycles. Default 4.
    pub fn blend_frames(mut self, frames: usize) -> Self {
        self.blend_frames = frames;
        self
    }

    /// The ridge parameter λ of the residual translation networks' regularised OLS, per training pair. Default:
    /// chosen by the inner folds from [`crate::translators::LAMBDA_CHOICES`] in the automatic mode, else 0.1.
    pub fn translate_lambda(mut self, lambda: f64) -> Self {
        self.translate_lambda = Some(lambda);
        self
    }

    /// The ridge parameter λ of the classification networks' regularised OLS, per training sequence. Default:
    /// chosen by inner take-grouped folds from [`crate::CLASSIFY_LAMBDA_CHOICES`] in the automatic mode,
    /// else 0 (plain OLS, the paper's networks).
    pub fn classify_lambda(mut self, lambda: f64) -> Self {
        self.classify_lambda = Some(lambda);
        self
    }

    /// Whether the translation networks learn the residual over the linear method (input + the style's mean
    /// offset) rather than the stylistic trajectory itself (the paper's form). Default true: see
    /// [`crate::translators`] for why.
    pub fn residual(mut self, on: bool) -> Self {
        self.residual = on;
        self
    }

    /// Whether the settings not given explicitly (translation spread, λ and neuron cap; classification λ) are
    /// chosen by inner take-grouped folds over the training takes, deterministically. Default true; off, the
    /// documented defaults are used as they are.
    pub fn auto_settings(mut self, on: bool) -> Self {
        self.auto_settings = on;
        self
    }

    /// Whether translated takes get their feet planted where the input's feet were in contact, by moving the
    /// body (see [`motionstyle_mocap::contact::plant_feet`]): without it, new leg motion over the old body path
    /// slides on the floor. Default true.
    pub fn foot_planting(mut self, on: bool) -> Self {
        self.foot_planting = on;
        self
    }

    /// These parameters with the world's vertical filled in for the training clips `clips`, as
    /// [`StyleModelParams::fit`] does before training: gait cycles ([`CycleParams::up_axis`]) and pose preparation
    /// ([`PoseEncoderParams::up`]) each keep a vertical set explicitly; one left at its default takes the other's
    /// explicit setting, else the axis the bodies of `clips` stand along ([`detect_up`]: the mean direction from the
    /// ankles to the head over every frame), else Y (clips that do not map onto the canonical humanoid, or whose bodies
    /// stand along no axis). The model stores the result in its cycle settings and pose encoder, and classification and
    /// translation use those.
    ///
    /// A downward axis (a world with −Y up) counts as its axis: the settings take no sign.
    pub fn with_detected_up(&self, clips: &[&Clip]) -> StyleModelParams {
        let cycles = self.cycles.given_up_axis();
        let pose = self.pose.given_up().map(Axis::index);
        if cycles.is_some() && pose.is_some() {
            return self.clone();
        }
        let up = cycles
            .or(pose)
            .or_else(|| detect_up(clips).map(|a| a.index()))
            .unwrap_or(Axis::Y.index());
        let mut out = self.clone();
        if cycles.is_none() {
            out.cycles = out.cycles.up_axis(up);
        }
        if pose.is_none() {
            out.pose = out.pose.up(match up {
                0 => Axis::X,
                2 => Axis::Z,
                _ => Axis::Y,
            });
        }
        out
    }

    /// Checks every value once, the nested cycle and pose parameters included: the result trains without
    /// checking them again.
    ///
    /// # Errors
    /// [`PipelineError::InvalidParameter`] naming the first bad parameter; [`PipelineError::Mocap`] with the
    /// cycle or pose parameters' own error ([`CycleParams::check`], [`PoseEncoderParams::check`]).
    pub fn check(self) -> Result<ValidStyleModelParams> {
        let bad = |name: &'static str, reason: String| {
            Err(PipelineError::InvalidParameter { name, reason })
        };
        if !(self.segment_fraction > 0.0 && self.segment_fraction <= 1.0) {
            return bad(
                "segment_fraction",
                format!("must be in (0, 1], got {}", self.segment_fraction),
            );
        }
        if self.components < 2 {
            return bad(
                "components",
                format!(
                    "classification needs at least 2 components, got {}",
                    self.components
                ),
            );
        }
        if !(self.spread_factor.is_finite() && self.spread_factor > 0.0) {
            return bad(
                "spread_factor",
                format!("must be positive, got {}", self.spread_factor),
            );
        }
        if let Some(f) = self.translate_spread_factor
            && !(f.is_finite() && f > 0.0)
        {
            return bad(
                "translate_spread_factor",
                format!("must be positive, got {f}"),
            );
        }
        if !(self.goal_fraction.is_finite() && self.goal_fraction >= 0.0) {
            return bad(
                "goal_fraction",
                format!("must be zero or positive, got {}", self.goal_fraction),
            );
        }
        if let Some(f) = self.translate_goal_fraction
            && !(f.is_finite() && f >= 0.0)
        {
            return bad(
                "translate_goal_fraction",
                format!("must be zero or positive, got {f}"),
            );
        }
        for (name, l) in [
            ("translate_lambda", self.translate_lambda),
            ("classify_lambda", self.classify_lambda),
        ] {
            if let Some(l) = l
                && !(l.is_finite() && l >= 0.0)
            {
                return bad(name, format!("must be zero or positive, got {l}"));
            }
        }
        if self.classify_neurons == 0 || self.translate_neurons == Some(0) {
            return bad("neurons", "neuron caps must be at least 1".into());
        }
        self.cycles.check()?;
        self.pose.clone().check()?;
        Ok(ValidStyleModelParams(self))
    }

    /// Checks the parameters, then trains: [`StyleModelParams::check`] and [`ValidStyleModelParams::fit`].
    ///
    /// # Errors
    /// As those two.
    pub fn fit(&self, takes: &[LabelledClip]) -> Result<StyleModel> {
        self.clone().check()?.fit(takes)
    }

    /// Checks the parameters, then trains telling `progress` how far it got: [`StyleModelParams::check`] and
    /// [`ValidStyleModelParams::fit_with_progress`].
    ///
    /// # Errors
    /// As those two.
    pub fn fit_with_progress(
        &self,
        takes: &[LabelledClip],
        progress: &mut dyn FnMut(Progress),
    ) -> Result<StyleModel> {
        self.clone().check()?.fit_with_progress(takes, progress)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use motionstyle_mocap::MocapError;

    #[test]
    fn check_covers_the_nested_cycle_and_pose_parameters_and_names_them() {
        let nested = [
            (
                "up_axis",
                StyleModelParams::new().cycles(CycleParams::new().up_axis(3)),
            ),
            (
                "constant_tolerance",
                StyleModelParams::new().pose(PoseEncoderParams::new().constant_tolerance(f64::NAN)),
            ),
            (
                "keep",
                StyleModelParams::new().pose(PoseEncoderParams::new().keep([""])),
            ),
        ];
        for (want, params) in nested {
            let err = params.check().unwrap_err();
            assert!(
                matches!(&err, PipelineError::Mocap(MocapError::InvalidParameter { name, .. }) if *name == want),
                "{want}: {err:?}"
            );
        }
        let err = StyleModelParams::new().components(1).check().unwrap_err();
        assert!(
            matches!(
                &err,
                PipelineError::InvalidParameter {
                    name: "components",
                    ..
                }
            ),
            "{err:?}"
        );
        // Accepted parameters come back unchanged behind the checked type.
        let params = StyleModelParams::new().components(4).slack(3);
        let valid = params.clone().check().unwrap();
        assert_eq!(valid.components, 4);
        assert_eq!(format!("{:?}", *valid), format!("{params:?}"));
    }
}
