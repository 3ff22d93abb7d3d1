//! Training the translation networks in residual form (METHOD §6, "Residual form", a deviation from the paper),
//! with their spread, ridge parameter and neuron cap chosen by inner take-grouped folds.
//!
//! # The residual form
//! For a target style, the translation of a warped neutral cycle `n` (standardised per pose feature) is
//! `n + o + f(n)`: `o` is the style's mean offset from neutral (mean stylistic training cycle − mean neutral
//! training cycle, the classic linear method), and `f` is one Gaussian RBF network per DOF that learns only the
//! **residual** `s − (n + o)` of the training pairs. The networks have no output bias and are trained by
//! regularised orthogonal least squares (Chen, Chng & Alkadhimi 1996), so far from every training input, or
//! where the residuals hold nothing the inputs predict, their contribution is zero and the translation is the
//! linear method's. Each DOF's input trajectory is divided by its median pairwise distance over the neutral
//! training cycles, so one relative spread fits every DOF.
//!
//! # Settings chosen where the model is trained
//! The spread, the ridge parameter λ and the neuron cap are chosen from a small grid
//! ([`SPREAD_CHOICES`] × [`LAMBDA_CHOICES`] × [`NEURON_CHOICES`], a dimension fixed where the user gave its
//! value) by take-grouped inner folds over the training takes of the neutral and the target style: in each,
//! pairs are made on the inner training takes only, the offset is their mean, and the networks predict the
//! residuals of pairs made between the held-out takes. The setting with the smallest held-out squared error
//! wins; "no network" (the linear part alone, error = the held-out residuals' own energy) is a candidate, taken
//! first on ties, so the networks are used only where they predicted held-out takes better than the linear
//! method. With fewer than two takes of either style there is no held-out take to learn from, and no network is
//! trained (the linear part alone); with the automatic mode off the user's (or default) setting is trained
//! without a check. The inner folds look at [`crate::parts::SETTING_TAKES_PER_CLASS`] takes of each style at
//! most (evenly spaced in training order), so that the search costs the same at any corpus size; the chosen
//! setting is trained on every take.

use motionstyle_rbfnn::{TranslationEnsemble, median_pairwise_distance};
use ndarray::{Array1, Array2, ArrayView2};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::pairing::pair;
use crate::params::StyleModelParams;
use crate::parts::{SETTING_TAKES_PER_CLASS, capped_per_class, merged_folds};
use crate::{PipelineError, Result};

/// A translator's training pairs: the network inputs and their targets, one matrix per sequence each.
type InputsAndTargets = (Vec<Array2<f64>>, Vec<Array2<f64>>);

/// Spreads the inner folds choose from, in units of each DOF's median pairwise input distance.
pub const SPREAD_CHOICES: [f64; 3] = [0.5, 1.0, 2.0];
/// Ridge parameters λ the inner folds choose from, per training pair (the networks get λ × pairs).
pub const LAMBDA_CHOICES: [f64; 3] = [0.01, 0.1, 1.0];
/// Neuron caps per DOF the inner folds choose from (METHOD §6: 5-10 RBFs suffice, more than 15 over-fit).
pub const NEURON_CHOICES: [usize; 3] = [5, 10, 20];
/// The setting used without the automatic mode, dimension by dimension where the user gave no value.
pub const DEFAULT_SETTING: TranslationSetting = TranslationSetting {
    spread: 1.0,
    lambda: 0.1,
    neurons: motionstyle_rbfnn::DEFAULT_TRANSLATION_NEURONS,
};

/// One setting of a style's residual networks.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TranslationSetting {
    /// Spread, in units of each DOF's median pairwise distance between neutral training trajectories.
    pub spread: f64,
    /// Ridge parameter of regularised OLS per training pair (the networks are trained with λ × pairs).
    pub lambda: f64,
    /// Neuron cap per DOF.
    pub neurons: usize,
}

/// How a style's setting was chosen: every candidate's held-out squared error relative to the linear part's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SettingChoice {
    /// Inner folds run (0 when there were too few takes to hold one out).
    pub inner_folds: usize,
    /// The candidates, in grid order, each with its held-out error divided by the linear part's.
    pub candidates: Vec<(TranslationSetting, f64)>,
}

/// A style's trained residual networks, or none when the inner folds preferred the linear part alone.
pub(crate) struct TrainedResidual {
    pub(crate) ensemble: Option<TranslationEnsemble>,
    pub(crate) setting: Option<TranslationSetting>,
    pub(crate) choice: SettingChoice,
}

/// The standardised, warped training sequences of one fit, with what the translators need to know of each.
pub(crate) struct TranslationData<'a> {
    /// Standardised warped sequences (reference frames × pose features).
    pub(crate) sequences: &'a [Array2<f64>],
    /// The style of each sequence.
    pub(crate) style: Vec<&'a str>,
    /// The take each sequence was cut from.
    pub(crate) take: Vec<usize>,
    /// The actor of each sequence, when known.
    pub(crate) actor: Vec<Option<&'a str>>,
}

impl TranslationData<'_> {
    fn of_style(&self, style: &str, takes: Option<&[usize]>) -> Vec<usize> {
        (0..self.sequences.len())
            .filter(|&i| self.style[i] == style && takes.is_none_or(|t| t.contains(&self.take[i])))
            .collect()
    }

    /// Per DOF, the median pairwise distance between the trajectories of `neutral` (1 where it is 0).
    pub(crate) fn input_scale(&self, neutral: &[usize]) -> Array1<f64> {
        let dofs = self.sequences.first().map_or(0, |s| s.ncols());
        let m = self.sequences.first().map_or(0, |s| s.nrows());
        Array1::from_shape_fn(dofs, |j| {
            let x = Array2::from_shape_fn((neutral.len(), m), |(k, t)| {
                self.sequences[neutral[k]][[t, j]]
            });
            median_pairwise_distance(x.view(), 60).unwrap_or(1.0)
        })
    }

    /// Pairs of `stylistic` with `neutral` sequences by `params`' pairing: the scaled network inputs, the
    /// residual targets, and the offset (mean stylistic − mean neutral sequence) they are residuals of.
    fn residual_pairs(
        &self,
        params: &StyleModelParams,
        stylistic: &[usize],
        neutral: &[usize],
        offset: &Array2<f64>,
        input_scale: &Array1<f64>,
    ) -> Result<InputsAndTargets> {
        let chosen = self.pairs(params, stylistic, neutral)?;
        let mut inputs = Vec::with_capacity(stylistic.len());
        let mut targets = Vec::with_capacity(stylistic.len());
        for (&s, &k) in stylistic.iter().zip(&chosen) {
            let n = &self.sequences[neutral[k]];
            inputs.push(n / input_scale);
            targets.push(&self.sequences[s] - n - offset);
        }
        Ok((inputs, targets))
    }

    /// For each of the `stylistic` sequences, the position in `neutral` of its pair (`params`' pairing, within
    /// an actor where actors are known).
    pub(crate) fn pairs(
        &self,
        params: &StyleModelParams,
        stylistic: &[usize],
        neutral: &[usize],
    ) -> Result<Vec<usize>> {
        let views = |idx: &[usize]| -> Vec<ArrayView2<'_, f64>> {
            idx.iter().map(|&i| self.sequences[i].view()).collect()
        };
        let groups =
            |idx: &[usize]| -> Vec<Option<&str>> { idx.iter().map(|&i| self.actor[i]).collect() };
        pair(
            params.pairing,
            &views(stylistic),
            &groups(stylistic),
            &views(neutral),
            &groups(neutral),
        )
    }

    fn mean_of(&self, idx: &[usize]) -> Array2<f64> {
        let mut sum = Array2::<f64>::zeros(self.sequences[idx[0]].raw_dim());
        for &i in idx {
            sum += &self.sequences[i];
        }
        sum / idx.len() as f64
    }
}

/// The grid's dimensions for `params` (a dimension fixed where the user gave its value): spreads, λs, caps.
struct Grid {
    spreads: Vec<f64>,
    lambdas: Vec<f64>,
    caps: Vec<usize>,
}

impl Grid {
    fn new(params: &StyleModelParams) -> Self {
        Self {
            spreads: params
                .translate_spread_factor
                .map_or_else(|| SPREAD_CHOICES.to_vec(), |s| vec![s]),
            lambdas: params
                .translate_lambda
                .map_or_else(|| LAMBDA_CHOICES.to_vec(), |l| vec![l]),
            caps: params
                .translate_neurons
                .map_or_else(|| NEURON_CHOICES.to_vec(), |n| vec![n]),
        }
    }

    /// Every setting, spread outermost and cap innermost (the order of
    /// [`motionstyle_rbfnn::TranslationEnsembleParams::fit_grid`]).
    fn settings(&self) -> Vec<TranslationSetting> {
        let mut out = Vec::new();
        for &spread in &self.spreads {
            for &lambda in &self.lambdas {
                for &neurons in &self.caps {
                    out.push(TranslationSetting {
                        spread,
                        lambda,
                        neurons,
                    });
                }
            }
        }
        out
    }

    /// The residual networks of every setting, trained on the same pairs (λ per pair, so × the pairs).
    fn fit(
        &self,
        params: &StyleModelParams,
        inputs: &[Array2<f64>],
        targets: &[Array2<f64>],
    ) -> Result<Vec<TranslationEnsemble>> {
        let q = inputs.len() as f64;
        let lambdas: Vec<f64> = self.lambdas.iter().map(|l| l * q).collect();
        Ok(residual_params(params, targets).fit_grid(
            inputs,
            targets,
            &self.spreads,
            &lambdas,
            &self.caps,
        )?)
    }
}

/// The setting used without the automatic mode.
pub(crate) fn fixed_setting(params: &StyleModelParams) -> TranslationSetting {
    TranslationSetting {
        spread: params
            .translate_spread_factor
            .unwrap_or(DEFAULT_SETTING.spread),
        lambda: params.translate_lambda.unwrap_or(DEFAULT_SETTING.lambda),
        neurons: params.translate_neurons.unwrap_or(DEFAULT_SETTING.neurons),
    }
}

/// The residual networks of one target style, its setting chosen as the module documentation says.
pub(crate) fn train_residual(
    params: &StyleModelParams,
    data: &TranslationData<'_>,
    neutral: &str,
    style: &str,
    input_scale: &Array1<f64>,
) -> Result<TrainedResidual> {
    let all_n = data.of_style(neutral, None);
    let all_s = data.of_style(style, None);
    let offset = data.mean_of(&all_s) - data.mean_of(&all_n);
    let (inputs, targets) = data.residual_pairs(params, &all_s, &all_n, &offset, input_scale)?;
    if !params.auto_settings {
        let setting = fixed_setting(params);
        return Ok(TrainedResidual {
            ensemble: Some(fit_networks(params, &inputs, &targets, setting)?),
            setting: Some(setting),
            choice: SettingChoice {
                inner_folds: 0,
                candidates: Vec::new(),
            },
        });
    }
    let grid = Grid::new(params);
    let candidates = grid.settings();
    // Takes of the two styles, labelled for take-grouped folds.
    let mut takes: Vec<usize> = all_n.iter().chain(&all_s).map(|&i| data.take[i]).collect();
    takes.sort_unstable();
    takes.dedup();
    let labels: Vec<usize> = takes
        .iter()
        .map(|&t| {
            let first = data.take.iter().position(|&x| x == t).unwrap_or(0);
            usize::from(data.style[first] == style)
        })
        .collect();
    // The search looks at a bounded number of takes per style; the chosen setting is trained on all of them.
    let searched = capped_per_class(&labels, SETTING_TAKES_PER_CLASS);
    let (takes, labels): (Vec<usize>, Vec<usize>) =
        searched.iter().map(|&k| (takes[k], labels[k])).unzip();
    let fewest = (0..2)
        .map(|c| labels.iter().filter(|&&l| l == c).count())
        .min()
        .unwrap_or(0);
    if fewest < 2 {
        return Ok(TrainedResidual {
            ensemble: None,
            setting: None,
            choice: SettingChoice {
                inner_folds: 0,
                candidates: Vec::new(),
            },
        });
    }
    let tests = merged_folds(&labels, 0, 3)?;
    // Inner folds in parallel; their errors are summed in fold order, so the result does not depend on threads.
    let per_fold: Vec<Option<(f64, Vec<f64>)>> = tests
        .par_iter()
        .map(|test| {
            let held: Vec<usize> = test.iter().map(|&k| takes[k]).collect();
            let kept: Vec<usize> = takes
                .iter()
                .copied()
                .filter(|t| !held.contains(t))
                .collect();
            let (tr_n, tr_s) = (
                data.of_style(neutral, Some(&kept)),
                data.of_style(style, Some(&kept)),
            );
            let (te_n, te_s) = (
                data.of_style(neutral, Some(&held)),
                data.of_style(style, Some(&held)),
            );
            if tr_n.is_empty() || tr_s.is_empty() || te_n.is_empty() || te_s.is_empty() {
                return Ok(None);
            }
            let offset = data.mean_of(&tr_s) - data.mean_of(&tr_n);
            let (x, y) = data.residual_pairs(params, &tr_s, &tr_n, &offset, input_scale)?;
            let (xh, yh) = data.residual_pairs(params, &te_s, &te_n, &offset, input_scale)?;
            let linear = yh
                .iter()
                .map(|r| r.iter().map(|v| v * v).sum::<f64>())
                .sum::<f64>();
            let mut errors = Vec::with_capacity(candidates.len());
            for nets in grid.fit(params, &x, &y)? {
                let mut e = 0.0;
                for (u, r) in xh.iter().zip(&yh) {
                    let p = nets.predict(u.view())?;
                    e += (r - &p).iter().map(|v| v * v).sum::<f64>();
                }
                errors.push(e);
            }
            Ok(Some((linear, errors)))
        })
        .collect::<Result<_>>()?;
    let mut linear = 0.0;
    let mut errors = vec![0.0; candidates.len()];
    for (l, e) in per_fold.into_iter().flatten() {
        linear += l;
        errors.iter_mut().zip(e).for_each(|(a, b)| *a += b);
    }
    let relative = |e: f64| if linear > 0.0 { e / linear } else { 1.0 };
    let choice = SettingChoice {
        inner_folds: tests.len(),
        candidates: candidates
            .iter()
            .zip(&errors)
            .map(|(s, &e)| (*s, relative(e)))
            .collect(),
    };
    // The linear part alone unless a setting predicted the held-out residuals strictly better.
    let mut best: Option<(usize, f64)> = None;
    for (c, &e) in errors.iter().enumerate() {
        if e < best.map_or(linear, |(_, b)| b) {
            best = Some((c, e));
        }
    }
    Ok(match best {
        Some((c, _)) => TrainedResidual {
            ensemble: Some(fit_networks(params, &inputs, &targets, candidates[c])?),
            setting: Some(candidates[c]),
            choice,
        },
        None => TrainedResidual {
            ensemble: None,
            setting: None,
            choice,
        },
    })
}

/// Residual networks for one setting: no output bias, regularised OLS with λ × pairs.
fn fit_networks(
    params: &StyleModelParams,
    inputs: &[Array2<f64>],
    targets: &[Array2<f64>],
    setting: TranslationSetting,
) -> Result<TranslationEnsemble> {
    let q = inputs.len() as f64;
    let mut one = residual_params(params, targets).fit_grid(
        inputs,
        targets,
        &[setting.spread],
        &[setting.lambda * q],
        &[setting.neurons],
    )?;
    one.pop().ok_or_else(|| PipelineError::InvalidParameter {
        name: "translation grid",
        reason: "one setting gave no ensemble".into(),
    })
}

/// What every residual network shares: no output bias, and the goal as a fraction of the residuals' mean
/// square.
fn residual_params(
    params: &StyleModelParams,
    targets: &[Array2<f64>],
) -> motionstyle_rbfnn::TranslationEnsembleParams {
    let energy = targets
        .iter()
        .map(|r| r.iter().map(|v| v * v).sum::<f64>())
        .sum::<f64>()
        / targets.iter().map(|r| r.len()).sum::<usize>().max(1) as f64;
    TranslationEnsemble::params(1.0)
        .bias(false)
        .goal(params.translation_goal() * energy)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 6 takes per style of 4 cycles each, 12 frames × 3 DOFs: neutral cycles differ in phase `a` (every take
    /// spans the range, so held-out cycles lie between training ones), so the
    /// pairing (by correlation) finds each stylistic cycle's own neutral one; stylistic cycles are
    /// `neutral + 0.5 + g(a)` plus seeded noise.
    fn data(g: fn(f64) -> f64, noise: f64) -> (Vec<Array2<f64>>, Vec<&'static str>, Vec<usize>) {
        let mut seqs = Vec::new();
        let mut style = Vec::new();
        let mut take = Vec::new();
        let mut state = 7u64;
        let mut rand = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        for t in 0..6 {
            for c in 0..4 {
                let a = 0.13 * (c * 6 + t) as f64;
                let n =
                    Array2::from_shape_fn((12, 3), |(f, j)| (f as f64 * 0.5 + j as f64 + a).sin());
                let mut s = &n + 0.5;
                s.mapv_inplace(|v| v + g(a) + noise * rand());
                seqs.push(n);
                style.push("neutral");
                take.push(t);
                seqs.push(s);
                style.push("styled");
                take.push(6 + t);
            }
        }
        (seqs, style, take)
    }

    fn train(g: fn(f64) -> f64, noise: f64) -> TrainedResidual {
        let (seqs, style, take) = data(g, noise);
        let actor = take.iter().map(|_| None).collect();
        let d = TranslationData {
            sequences: &seqs,
            style,
            take,
            actor,
        };
        let neutral = d.of_style("neutral", None);
        let scale = d.input_scale(&neutral);
        train_residual(&StyleModelParams::new(), &d, "neutral", "styled", &scale).expect("train")
    }

    /// Residuals that are noise, unrelated to the input: no network beats the linear part on held-out takes.
    #[test]
    fn noise_residuals_give_the_linear_part_alone() {
        let r = train(|_| 0.0, 0.4);
        assert_eq!(r.choice.inner_folds, 3);
        assert!(r.ensemble.is_none(), "{:?}", r.setting);
        assert!(
            r.choice.candidates.iter().all(|(_, e)| *e >= 1.0),
            "{:?}",
            r.choice.candidates
        );
    }

    /// Residuals that depend on the input (a quadratic of the cycle's phase): networks are chosen and predict
    /// held-out residuals better than the linear part (measured: 0.64 of its squared error).
    #[test]
    fn input_dependent_residuals_are_learned() {
        let r = train(|a| (a - 1.5) * (a - 1.5), 0.01);
        assert!(r.ensemble.is_some());
        let best = r
            .choice
            .candidates
            .iter()
            .map(|(_, e)| *e)
            .fold(f64::INFINITY, f64::min);
        assert!(best < 0.7, "held-out error relative to linear {best}");
    }

    /// With one take of a style nothing can be held out: the linear part alone, no inner fold.
    #[test]
    fn one_take_per_style_gives_the_linear_part() {
        let (seqs, style, take) = data(|a| a, 0.0);
        let keep: Vec<usize> = (0..seqs.len()).filter(|&i| take[i] % 6 == 0).collect();
        let seqs: Vec<Array2<f64>> = keep.iter().map(|&i| seqs[i].clone()).collect();
        let d = TranslationData {
            sequences: &seqs,
            style: keep.iter().map(|&i| style[i]).collect(),
            take: keep.iter().map(|&i| take[i]).collect(),
            actor: keep.iter().map(|_| None).collect(),
        };
        let neutral = d.of_style("neutral", None);
        let scale = d.input_scale(&neutral);
        let r = train_residual(&StyleModelParams::new(), &d, "neutral", "styled", &scale)
            .expect("train");
        assert!(r.ensemble.is_none());
        assert_eq!(r.choice.inner_folds, 0);
    }
}
