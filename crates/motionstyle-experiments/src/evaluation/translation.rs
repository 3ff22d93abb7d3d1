//! Measuring translations (METHOD §7, translation): recognition by a three-way judge, distance to real cycles of
//! the target style, variety, foot skating and jerk — for the networks and for three controls.
//!
//! The inputs are held-out takes of the neutral style. Each is translated into the target style by the model
//! ([`TranslationMethod::Networks`]) and by the two baselines ([`TranslationMethod::MeanStyle`], which ignores
//! the input, and [`TranslationMethod::MeanOffset`], the classic linear offset); held-out real takes of the target
//! style are the third control. Every set of outputs gets the same figures ([`Figures`]):
//! - **recognition**: the share of takes a judge (a model trained on real cycles of the target, neutral and
//!   opposite styles, never on translations or on the inputs) classifies as the target, and the confusion counts;
//! - **distance ratio**: the mean distance from each output cycle to its nearest real target cycle of the
//!   training takes, divided by the same for the inputs (below 1: closer to the style than the inputs were);
//! - **variety**: the mean distance of the output cycles to their centroid divided by the same for the inputs (a
//!   translator that emits one template scores 0, one that only shifts its input scores 1);
//! - **foot skating** and **jerk** ([`motionstyle_mocap::analysis`]), means over the takes;
//! - **worst-frame ratio**: the 95th percentile over every frame of the takes of the distance from the frame's
//!   pose to the nearest pose of the real target takes of training, divided by the same percentile for the
//!   inputs (averages over cycles hide broken frames: legs splayed, a body folding);
//! - **floor penetration**: per take the largest depth of a foot below the floor, as a fraction of leg length
//!   ([`motionstyle_mocap::analysis::MotionStats::floor_penetration`]), mean over takes. Translations and the
//!   two baselines are measured against their input's floor, real takes against their own.
//!
//! Cycle distances are taken between cycles warped onto the model's reference, with each pose feature divided by
//! its spread over the neutral training cycles, as root mean squares over frames and features; pose distances
//! (the worst-frame ratio) in the same units, frame by frame, against every [`POSE_STRIDE`]-th frame of the real
//! target takes.

use std::collections::BTreeMap;

use motionstyle_mocap::Clip;
use motionstyle_mocap::analysis::{FloorLevels, MotionStatsParams, floor_levels, motion_stats};
use motionstyle_mocap::contact::ContactParams;
use ndarray::{Array1, Array2};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use motionstyle_pipeline::{
    LabelledClip, PipelineError, Result, StyleModel, TranslationMethod, classify_style,
    translate_with,
};

/// Every how many frames a real target take's poses are kept as the reference of the worst-frame ratio:
/// neighbouring frames of a 30-120 fps take are nearly the same pose, and the search is quadratic.
pub const POSE_STRIDE: usize = 2;

/// The figures of one set of outputs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Figures {
    /// Share of the takes the judge classifies as the target style.
    pub recognized_as_target: f64,
    /// How many takes the judge gave each of its styles.
    pub confusion: BTreeMap<String, usize>,
    /// Mean nearest-real-target-cycle distance of the outputs divided by the inputs'.
    pub distance_ratio: f64,
    /// Spread of the output cycles divided by the spread of the input cycles (NaN, `null` in JSON, when the
    /// inputs are a single cycle).
    pub variety: f64,
    /// Mean horizontal foot speed in contact, length units per second (mean over takes).
    pub foot_skating: f64,
    /// Mean jerk of the joints, length units per second cubed (mean over takes).
    pub jerk: f64,
    /// 95th percentile over frames of the distance to the nearest real target pose, divided by the inputs'.
    pub worst_frame_ratio: f64,
    /// Largest depth of a foot below the floor per take, as a fraction of leg length (mean over takes).
    pub floor_penetration: f64,
    /// Takes measured.
    pub takes: usize,
    /// Cycles measured.
    pub cycles: usize,
}

/// The controls of METHOD §7 d.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Controls {
    /// The style's mean training cycle in place of every input cycle.
    pub mean_target: Figures,
    /// Each input plus the style's mean offset from neutral.
    pub mean_offset: Figures,
    /// Held-out real takes of the target style.
    pub real_target: Figures,
}

/// Everything measured for one translation, neutral → target.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TranslationEvaluation {
    /// The neutral style (the inputs').
    pub from: String,
    /// The target style.
    pub to: String,
    /// The opposite style the judge also knows.
    pub opposite: String,
    /// The networks' outputs (flattened into this object in JSON, as the report's schema has it).
    #[serde(flatten)]
    pub translation: Figures,
    /// Share of the untranslated inputs the judge classifies as neutral.
    pub inputs_recognized_as_neutral: f64,
    /// The judge's counts for the untranslated inputs.
    pub input_confusion: BTreeMap<String, usize>,
    /// Foot skating of the untranslated inputs (mean over takes).
    pub input_foot_skating: f64,
    /// Jerk of the untranslated inputs (mean over takes).
    pub input_jerk: f64,
    /// The controls, with the same figures.
    pub controls: Controls,
}

/// Measures the translation of the held-out neutral takes of `test` into `target`.
///
/// `model` translates (trained with a neutral style); `judge` classifies, and must know `target`, the model's
/// neutral style and `opposite` (a model trained on real takes of just those three is what METHOD §7 asks for;
/// `model` itself qualifies when it was trained on those three styles, since its classifier learned from real
/// cycles only). `train` holds the training takes: its takes of the target style are the real cycles distances
/// are measured to. `test` holds the held-out takes: its neutral takes are the inputs, its target takes the
/// real-target control.
///
/// # Errors
/// [`PipelineError::UnknownStyle`] when the model does not translate into `target` or the judge lacks one of the
/// three styles; [`PipelineError::InvalidParameter`] when `test` has no neutral or no target take, or `train`
/// no target take; the errors of translation, classification and motion statistics, naming the take.
pub fn evaluate_translation(
    model: &StyleModel,
    judge: &StyleModel,
    train: &[LabelledClip],
    test: &[LabelledClip],
    target: &str,
    opposite: &str,
) -> Result<TranslationEvaluation> {
    TranslationJudging::new(model, judge, train, test, target, opposite)?.evaluate(model)
}

/// What [`evaluate_translation`] measures without the translating model: the inputs, the real cycles and poses
/// of the target, the inputs' own figures and the real-target control. Made once per judge, fold and target, it
/// serves every model evaluated against them (the learning curve's models trained on fewer takes), with the
/// figures [`evaluate_translation`] gives each.
#[derive(Debug)]
pub struct TranslationJudging<'a> {
    train: &'a [LabelledClip],
    test: &'a [LabelledClip],
    opposite: String,
    /// The neutral style and the up axis these were measured with (the translating model's).
    neutral: String,
    up: usize,
    inputs: Vec<LabelledClip>,
    yardstick: Yardstick<'a>,
    input_figures: Figures,
    real_target: Figures,
}

/// How a set of takes is measured against the target: the judge, the real target cycles and poses of
/// training, the inputs' own distances and spread, and their floors.
#[derive(Debug)]
struct Yardstick<'a> {
    judge: &'a StyleModel,
    target: String,
    space: CycleSpace<'a>,
    reference: Vec<Array1<f64>>,
    base_distance: f64,
    base_spread: f64,
    reference_poses: Vec<Array1<f64>>,
    base_worst: f64,
    stats: MotionStatsParams,
    input_floors: Vec<FloorLevels>,
}

impl<'a> TranslationJudging<'a> {
    /// The measures of [`evaluate_translation`] that do not depend on the translations, for models with
    /// `model`'s neutral style and up axis.
    ///
    /// # Errors
    /// As [`evaluate_translation`].
    pub fn new(
        model: &StyleModel,
        judge: &'a StyleModel,
        train: &'a [LabelledClip],
        test: &'a [LabelledClip],
        target: &str,
        opposite: &str,
    ) -> Result<Self> {
        let neutral = neutral_of(model)?;
        model.translator_standardisation(target)?;
        for s in [target, neutral.as_str(), opposite] {
            if !judge.styles().iter().any(|j| j == s) {
                return Err(PipelineError::UnknownStyle {
                    style: s.to_owned(),
                    known: judge.styles().to_vec(),
                });
            }
        }
        let of_style =
            |set: &[LabelledClip], s: &str, what: &'static str| -> Result<Vec<LabelledClip>> {
                let v: Vec<LabelledClip> = set.iter().filter(|t| t.style == s).cloned().collect();
                if v.is_empty() {
                    return Err(PipelineError::InvalidParameter {
                        name: what,
                        reason: format!("no take of style `{s}`"),
                    });
                }
                Ok(v)
            };
        let inputs = of_style(test, &neutral, "test")?;
        let real_test = of_style(test, target, "test")?;
        let real_train = of_style(train, target, "train")?;

        // Distances are measured in the judge's space, so that models trained on fewer takes are judged alike.
        let space = CycleSpace::new(judge, target)?;
        let reference = space.cycles(&real_train)?;
        let input_cycles = space.cycles(&inputs)?;
        let base_distance = space.nearest_mean(&input_cycles, &reference);
        let base_spread = spread(&input_cycles);
        let reference_poses = space.poses(&real_train, POSE_STRIDE)?;
        let base_worst = space.worst_frame(&inputs, &reference_poses)?;
        let up = model.encoder().up().index();
        let feet = ContactParams::new().up_axis(up);
        let stats = MotionStatsParams::new().feet(feet.clone());
        let input_floors: Vec<FloorLevels> = inputs
            .par_iter()
            .map(|t| {
                floor_levels(&t.clip, &feet).map_err(|e| PipelineError::from(e).in_take(&t.name))
            })
            .collect::<Result<_>>()?;
        let yardstick = Yardstick {
            judge,
            target: target.to_owned(),
            space,
            reference,
            base_distance,
            base_spread,
            reference_poses,
            base_worst,
            stats,
            input_floors,
        };
        let input_figures = yardstick.measure(&inputs, Some(&input_cycles), false)?;
        let real_target = yardstick.measure(&real_test, None, false)?;
        Ok(Self {
            train,
            test,
            opposite: opposite.to_owned(),
            neutral,
            up,
            inputs,
            yardstick,
            input_figures,
            real_target,
        })
    }

    /// [`evaluate_translation`] of `model` against this judge, fold and target: these measures when `model` has
    /// the neutral style and up axis they were made with, new ones otherwise.
    ///
    /// # Errors
    /// As [`evaluate_translation`].
    pub fn evaluate(&self, model: &StyleModel) -> Result<TranslationEvaluation> {
        let target = self.yardstick.target.as_str();
        model.translator_standardisation(target)?;
        if neutral_of(model)? != self.neutral || model.encoder().up().index() != self.up {
            return Self::new(
                model,
                self.yardstick.judge,
                self.train,
                self.test,
                target,
                &self.opposite,
            )?
            .evaluate(model);
        }
        let translated = |method: TranslationMethod| -> Result<Vec<LabelledClip>> {
            self.inputs
                .par_iter()
                .map(|t| {
                    let clip: Clip = translate_with(model, &t.clip, &[(target, 1.0)], method)
                        .map_err(|e| e.in_take(&t.name))?;
                    Ok(LabelledClip {
                        clip,
                        style: target.to_owned(),
                        name: format!("{} → {target}", t.name),
                        actor: t.actor.clone(),
                    })
                })
                .collect()
        };
        let input = &self.input_figures;
        Ok(TranslationEvaluation {
            from: self.neutral.clone(),
            to: target.to_owned(),
            opposite: self.opposite.clone(),
            translation: self.yardstick.measure(
                &translated(TranslationMethod::Networks)?,
                None,
                true,
            )?,
            inputs_recognized_as_neutral: input.confusion.get(&self.neutral).copied().unwrap_or(0)
                as f64
                / self.inputs.len() as f64,
            input_confusion: input.confusion.clone(),
            input_foot_skating: input.foot_skating,
            input_jerk: input.jerk,
            controls: Controls {
                mean_target: self.yardstick.measure(
                    &translated(TranslationMethod::MeanStyle)?,
                    None,
                    true,
                )?,
                mean_offset: self.yardstick.measure(
                    &translated(TranslationMethod::MeanOffset)?,
                    None,
                    true,
                )?,
                real_target: self.real_target.clone(),
            },
        })
    }
}

impl Yardstick<'_> {
    /// The figures of `takes`: `cycles` their cycles when already computed (the inputs'), else computed here;
    /// against the inputs' floors when `input_floors` (translations of the inputs, in their order), else each
    /// take's own.
    fn measure(
        &self,
        takes: &[LabelledClip],
        cycles: Option<&[Array1<f64>]>,
        input_floors: bool,
    ) -> Result<Figures> {
        let computed;
        let cycles = match cycles {
            Some(c) => c,
            None => {
                computed = self.space.cycles(takes)?;
                &computed[..]
            }
        };
        let verdicts = judge_takes(self.judge, takes)?;
        let motion: Vec<(f64, f64, f64)> = takes
            .par_iter()
            .enumerate()
            .map(|(k, t)| {
                let floor = if input_floors {
                    self.input_floors.get(k).copied()
                } else {
                    None
                };
                motion_stats(&t.clip, &self.stats.clone().floor(floor))
                    .map(|m| (m.foot_skating, m.jerk, m.floor_penetration))
                    .map_err(|e| PipelineError::from(e).in_take(&t.name))
            })
            .collect::<Result<_>>()?;
        let n = takes.len() as f64;
        Ok(Figures {
            recognized_as_target: verdicts.get(&self.target).copied().unwrap_or(0) as f64 / n,
            confusion: verdicts,
            distance_ratio: ratio(
                self.space.nearest_mean(cycles, &self.reference),
                self.base_distance,
            ),
            variety: ratio(spread(cycles), self.base_spread),
            foot_skating: motion.iter().map(|m| m.0).sum::<f64>() / n,
            jerk: motion.iter().map(|m| m.1).sum::<f64>() / n,
            worst_frame_ratio: ratio(
                self.space.worst_frame(takes, &self.reference_poses)?,
                self.base_worst,
            ),
            floor_penetration: motion.iter().map(|m| m.2).sum::<f64>() / n,
            takes: takes.len(),
            cycles: cycles.len(),
        })
    }
}

/// The neutral style of a model that translates.
fn neutral_of(model: &StyleModel) -> Result<String> {
    model
        .neutral()
        .map(str::to_owned)
        .ok_or_else(|| PipelineError::InvalidParameter {
            name: "model",
            reason: "the model was trained without a neutral style, so it does not translate"
                .into(),
        })
}

fn ratio(a: f64, b: f64) -> f64 {
    if b > 0.0 { a / b } else { f64::NAN }
}

/// The judge's verdict on every take, counted per style (every judge style present).
fn judge_takes(judge: &StyleModel, takes: &[LabelledClip]) -> Result<BTreeMap<String, usize>> {
    let verdicts: Vec<String> = takes
        .par_iter()
        .map(|t| {
            classify_style(judge, &t.clip)
                .map(|c| c.style)
                .map_err(|e| e.in_take(&t.name))
        })
        .collect::<Result<_>>()?;
    let mut counts: BTreeMap<String, usize> =
        judge.styles().iter().map(|s| (s.clone(), 0)).collect();
    for v in verdicts {
        *counts.entry(v).or_default() += 1;
    }
    Ok(counts)
}

/// Cycles as flat vectors in the model's reference time base, each feature scaled by its neutral spread.
#[derive(Debug)]
struct CycleSpace<'a> {
    model: &'a StyleModel,
    mean: &'a Array1<f64>,
    scale: &'a Array1<f64>,
}

impl<'a> CycleSpace<'a> {
    fn new(model: &'a StyleModel, target: &str) -> Result<Self> {
        let (mean, scale) = model.translator_standardisation(target)?;
        Ok(Self { model, mean, scale })
    }

    fn cycles(&self, takes: &[LabelledClip]) -> Result<Vec<Array1<f64>>> {
        let per_take: Vec<Vec<Array1<f64>>> = takes
            .par_iter()
            .map(|t| {
                let (seqs, _) = self
                    .model
                    .sequences(&t.clip)
                    .map_err(|e| e.in_take(&t.name))?;
                Ok(seqs.into_iter().map(|q| self.flatten(q.warped)).collect())
            })
            .collect::<Result<_>>()?;
        Ok(per_take.into_iter().flatten().collect())
    }

    fn flatten(&self, warped: Array2<f64>) -> Array1<f64> {
        let standard = (warped - self.mean) / self.scale;
        let n = standard.len() as f64;
        // Scaled so that distances are root mean squares over frames and features.
        Array1::from_iter(standard.iter().map(|v| v / n.sqrt()))
    }

    /// Every `stride`-th frame's pose of every take, each feature scaled as in [`CycleSpace::flatten`]'s
    /// frames (standardised, divided by the square root of the pose features).
    fn poses(&self, takes: &[LabelledClip], stride: usize) -> Result<Vec<Array1<f64>>> {
        let per_take: Vec<Vec<Array1<f64>>> = takes
            .par_iter()
            .map(|t| {
                let e = self
                    .model
                    .encoder()
                    .encode(&t.clip, 0..t.clip.frames())
                    .map_err(|e| PipelineError::from(e).in_take(&t.name))?;
                let standard = (e.pose - self.mean) / self.scale;
                let root = (standard.ncols() as f64).sqrt();
                Ok(standard
                    .rows()
                    .into_iter()
                    .step_by(stride.max(1))
                    .map(|r| r.mapv(|v| v / root))
                    .collect())
            })
            .collect::<Result<_>>()?;
        Ok(per_take.into_iter().flatten().collect())
    }

    /// The 95th percentile over every frame of `takes` of the distance to the nearest pose of `reference`.
    fn worst_frame(&self, takes: &[LabelledClip], reference: &[Array1<f64>]) -> Result<f64> {
        let mut nearest = nearest_distances(&self.poses(takes, 1)?, reference);
        Ok(motionstyle_mocap::signal::quantile(&mut nearest, 0.95))
    }

    /// Mean over `set` of the distance to the nearest cycle of `reference`.
    fn nearest_mean(&self, set: &[Array1<f64>], reference: &[Array1<f64>]) -> f64 {
        if set.is_empty() {
            return f64::NAN;
        }
        nearest_distances(set, reference).iter().sum::<f64>() / set.len() as f64
    }
}

/// For each vector of `set`, its distance to the nearest vector of `reference`.
///
/// Exact, and the bits of the brute-force minimum of [`distance`]: each squared distance is summed in feature
/// order and abandoned once its partial sum exceeds the best so far (the rest only adds to it), and the search
/// starts from the previous vector's nearest (neighbouring frames have neighbouring nearest poses), which
/// changes how much is abandoned, not the minimum. When all vectors have one length, the references are
/// searched [`LANES`] at a time ([`Blocks`]): each lane still sums one reference's terms in feature order.
fn nearest_distances(set: &[Array1<f64>], reference: &[Array1<f64>]) -> Vec<f64> {
    const CHUNK: usize = 64;
    let dims = reference.first().map_or(0, |r| r.len());
    let blocks = reference
        .iter()
        .chain(set)
        .all(|v| v.len() == dims)
        .then(|| Blocks::new(reference, dims));
    set.par_chunks(CHUNK)
        .flat_map_iter(|chunk| {
            let mut hint = 0;
            let blocks = blocks.as_ref();
            chunk.iter().map(move |x| {
                let Some(first) = reference.get(hint) else {
                    return f64::INFINITY;
                };
                let mut best = squared_distance_within(x, first, f64::INFINITY);
                if best.is_nan() {
                    best = f64::INFINITY;
                }
                match (blocks, x.as_slice()) {
                    (Some(b), Some(x)) => b.search(x, &mut best, &mut hint),
                    _ => {
                        for (k, r) in reference.iter().enumerate() {
                            let d = squared_distance_within(x, r, best);
                            if d < best {
                                best = d;
                                hint = k;
                            }
                        }
                    }
                }
                best.sqrt()
            })
        })
        .collect()
}

/// How many references [`Blocks`] compares a vector with at once: independent sums, so that they do not wait on
/// one chain of additions.
const LANES: usize = 8;

/// References of one length in blocks of [`LANES`], feature-major within a block (`[f][l]` is feature `f` of
/// the block's reference `l`); the last block's missing lanes are +∞, never the nearest.
struct Blocks {
    dims: usize,
    data: Vec<[f64; LANES]>,
    /// Whether the CPU supports AVX, detected once for every search.
    #[cfg(target_arch = "x86_64")]
    avx: bool,
}

impl Blocks {
    fn new(reference: &[Array1<f64>], dims: usize) -> Self {
        let mut data = Vec::with_capacity(reference.len().div_ceil(LANES) * dims);
        for block in reference.chunks(LANES) {
            for f in 0..dims {
                let mut lane = [f64::INFINITY; LANES];
                for (v, r) in lane.iter_mut().zip(block) {
                    *v = r[f];
                }
                data.push(lane);
            }
        }
        Self {
            dims,
            data,
            #[cfg(target_arch = "x86_64")]
            avx: std::arch::is_x86_feature_detected!("avx"),
        }
    }

    /// Lowers `best` (a squared distance) to any reference's that is smaller, `hint` to that reference's index.
    /// A block is abandoned once every lane's partial sum exceeds `best` (checked every 8 features, as
    /// [`squared_distance_within`] does); each lane sums its terms in feature order, as [`distance`] does.
    fn search(&self, x: &[f64], best: &mut f64, hint: &mut usize) {
        #[cfg(target_arch = "x86_64")]
        if self.avx {
            // SAFETY: the CPU supports AVX (detected in `Blocks::new`), the only requirement of `search_avx`.
            unsafe { self.search_avx(x, best, hint) };
            return;
        }
        self.search_portable(x, best, hint);
    }

    /// [`Blocks::search_portable`] compiled for AVX (not FMA): a block's eight lanes in two registers instead of
    /// four, each lane's operations the same, so the same bits.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    fn search_avx(&self, x: &[f64], best: &mut f64, hint: &mut usize) {
        self.search_portable(x, best, hint);
    }

    /// [`Blocks::search`] for any target; always inlined, so that each caller compiles it for its own features.
    #[inline(always)]
    fn search_portable(&self, x: &[f64], best: &mut f64, hint: &mut usize) {
        const CHECK: usize = 8;
        if self.dims == 0 {
            return;
        }
        for (b, block) in self.data.chunks_exact(self.dims).enumerate() {
            let mut s = [0.0; LANES];
            let mut abandoned = false;
            for (f, (&xf, r)) in x.iter().zip(block).enumerate() {
                for (acc, &y) in s.iter_mut().zip(r) {
                    *acc += (xf - y) * (xf - y);
                }
                if (f + 1) % CHECK == 0 && s.iter().all(|&v| v > *best) {
                    abandoned = true;
                    break;
                }
            }
            if !abandoned {
                for (l, &v) in s.iter().enumerate() {
                    if v < *best {
                        *best = v;
                        *hint = b * LANES + l;
                    }
                }
            }
        }
    }
}

/// The squared distance of `a` and `b` summed in feature order (as [`distance`] sums it), or, once a partial
/// sum exceeds `bound`, that partial sum (a value above `bound` that the full sum could only exceed).
fn squared_distance_within(a: &Array1<f64>, b: &Array1<f64>, bound: f64) -> f64 {
    const BLOCK: usize = 8;
    let (mut s, mut n) = (0.0, 0);
    for (x, y) in a.iter().zip(b) {
        s += (x - y) * (x - y);
        n += 1;
        if n == BLOCK {
            if s > bound {
                return s;
            }
            n = 0;
        }
    }
    s
}

fn distance(a: &Array1<f64>, b: &Array1<f64>) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

/// Mean distance of the vectors to their centroid.
fn spread(set: &[Array1<f64>]) -> f64 {
    let Some(first) = set.first() else {
        return f64::NAN;
    };
    let mut centroid = Array1::<f64>::zeros(first.len());
    for x in set {
        centroid += x;
    }
    centroid /= set.len() as f64;
    set.iter().map(|x| distance(x, &centroid)).sum::<f64>() / set.len() as f64
}

/// Pools the evaluations of one translation over several folds: counts add up, the other figures are means
/// weighted by the takes each fold measured. `None` for no evaluation, or for evaluations of different
/// translations.
pub fn pool(evaluations: &[TranslationEvaluation]) -> Option<TranslationEvaluation> {
    let first = evaluations.first()?;
    if evaluations
        .iter()
        .any(|e| e.from != first.from || e.to != first.to || e.opposite != first.opposite)
    {
        return None;
    }
    let inputs: Vec<f64> = evaluations
        .iter()
        .map(|e| e.translation.takes as f64)
        .collect();
    let total: f64 = inputs.iter().sum();
    let weighted = |f: &dyn Fn(&TranslationEvaluation) -> f64| {
        evaluations
            .iter()
            .zip(&inputs)
            .map(|(e, w)| w * f(e))
            .sum::<f64>()
            / total
    };
    let figures =
        |f: &dyn Fn(&TranslationEvaluation) -> &Figures| pool_figures(evaluations.iter().map(f));
    Some(TranslationEvaluation {
        from: first.from.clone(),
        to: first.to.clone(),
        opposite: first.opposite.clone(),
        translation: figures(&|e| &e.translation),
        inputs_recognized_as_neutral: weighted(&|e| e.inputs_recognized_as_neutral),
        input_confusion: sum_counts(evaluations.iter().map(|e| &e.input_confusion)),
        input_foot_skating: weighted(&|e| e.input_foot_skating),
        input_jerk: weighted(&|e| e.input_jerk),
        controls: Controls {
            mean_target: figures(&|e| &e.controls.mean_target),
            mean_offset: figures(&|e| &e.controls.mean_offset),
            real_target: figures(&|e| &e.controls.real_target),
        },
    })
}

fn pool_figures<'a>(all: impl Iterator<Item = &'a Figures>) -> Figures {
    let all: Vec<&Figures> = all.collect();
    let takes: usize = all.iter().map(|f| f.takes).sum();
    // A figure a fold cannot give (variety of a single input cycle) is left out of the mean, not spread into it.
    let mean = |g: &dyn Fn(&Figures) -> f64| {
        let (sum, weight) = all
            .iter()
            .filter(|f| g(f).is_finite())
            .fold((0.0, 0.0), |(s, w), f| {
                (s + f.takes as f64 * g(f), w + f.takes as f64)
            });
        if weight > 0.0 { sum / weight } else { f64::NAN }
    };
    Figures {
        recognized_as_target: mean(&|f| f.recognized_as_target),
        confusion: sum_counts(all.iter().map(|f| &f.confusion)),
        distance_ratio: mean(&|f| f.distance_ratio),
        variety: mean(&|f| f.variety),
        foot_skating: mean(&|f| f.foot_skating),
        jerk: mean(&|f| f.jerk),
        worst_frame_ratio: mean(&|f| f.worst_frame_ratio),
        floor_penetration: mean(&|f| f.floor_penetration),
        takes,
        cycles: all.iter().map(|f| f.cycles).sum(),
    }
}

fn sum_counts<'a>(
    maps: impl Iterator<Item = &'a BTreeMap<String, usize>>,
) -> BTreeMap<String, usize> {
    let mut out = BTreeMap::new();
    for m in maps {
        for (k, v) in m {
            *out.entry(k.clone()).or_insert(0) += v;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use motionstyle_pipeline::StyleModelParams;

    /// One judging serves models trained on fewer takes with [`evaluate_translation`]'s figures, and a model of
    /// another neutral style (other inputs) gets measures of its own, again [`evaluate_translation`]'s.
    #[test]
    fn a_judging_made_once_gives_each_model_the_figures_of_evaluate_translation() {
        let (test, train): (Vec<_>, Vec<_>) = motionstyle_synth::SynthParams::new()
            .styles(&["neutral", "happy", "sad"])
            .actors(2)
            .takes_per_style(3)
            .generate()
            .expect("synthetic walkers")
            .into_iter()
            .partition(|t| t.take.ends_with('3'));
        let test: Vec<LabelledClip> = test.into_iter().map(LabelledClip::from).collect();
        let train: Vec<LabelledClip> = train.into_iter().map(LabelledClip::from).collect();
        let params = |neutral: &str| StyleModelParams::new().neutral(Some(neutral.into()));
        let model = params("neutral").fit(&train).expect("training");
        let mut seen = BTreeMap::<String, usize>::new();
        let fewer: Vec<LabelledClip> = train
            .iter()
            .filter(|t| {
                let n = seen.entry(t.style.clone()).or_default();
                *n += 1;
                *n <= 2
            })
            .cloned()
            .collect();
        assert!(fewer.len() < train.len());
        let small = params("neutral").fit(&fewer).expect("training");
        let other = params("sad").fit(&train).expect("training");
        let judging = TranslationJudging::new(&model, &model, &train, &test, "happy", "sad")
            .expect("the judging");
        for m in [&model, &small, &other] {
            let once = judging.evaluate(m).expect("the evaluation");
            let alone = evaluate_translation(m, &model, &train, &test, "happy", "sad")
                .expect("the evaluation");
            assert_eq!(once, alone);
        }
        assert_eq!(
            judging.evaluate(&other).expect("the evaluation").from,
            "sad"
        );
    }

    /// The pruned search gives the brute-force minimum's bits: vectors whose length is not a multiple of the
    /// pruning block, a walk-like set (each vector near the last), exact ties, and no reference at all.
    #[test]
    fn nearest_distances_are_the_brute_force_minimum_to_the_bit() {
        let mut state = 7_u64;
        let mut next = move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1_u64 << 53) as f64 - 0.5
        };
        let dims = 37;
        let mut walk = Array1::from_shape_fn(dims, |_| next());
        let set: Vec<Array1<f64>> = (0..300)
            .map(|_| {
                walk += &Array1::from_shape_fn(dims, |_| 0.1 * next());
                walk.clone()
            })
            .collect();
        let mut reference: Vec<Array1<f64>> = (0..200)
            .map(|_| Array1::from_shape_fn(dims, |_| 2.0 * next()))
            .collect();
        reference.extend(set.iter().step_by(7).cloned());
        reference.push(reference[3].clone());
        let brute: Vec<f64> = set
            .iter()
            .map(|x| {
                reference
                    .iter()
                    .map(|r| distance(x, r))
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        let fast = nearest_distances(&set, &reference);
        assert_eq!(fast.len(), brute.len());
        for (k, (a, b)) in fast.iter().zip(&brute).enumerate() {
            assert_eq!(a.to_bits(), b.to_bits(), "vector {k}: {a} against {b}");
        }
        assert!(fast.iter().step_by(7).all(|&d| d == 0.0));
        assert!(nearest_distances(&set, &[]).iter().all(|d| d.is_infinite()));
        // The portable search (the one of CPUs without AVX) finds the same minima as the dispatched one.
        let blocks = Blocks::new(&reference, dims);
        for (k, (x, want)) in set.iter().zip(&brute).enumerate() {
            let (mut best, mut hint) = (f64::INFINITY, 0);
            blocks.search_portable(x.as_slice().expect("contiguous"), &mut best, &mut hint);
            assert_eq!(best.sqrt().to_bits(), want.to_bits(), "vector {k}");
        }
    }
}

/// Where a translation's worst frames are: a diagnostic, not a check (`cargo test --release -p
/// motionstyle-experiments where_worst_frames_are -- --ignored --nocapture`). On Bandai dataset-2 walks, with
/// every third take held out, it prints for the held-out normal takes, their translations into elderly and
/// youthful (networks and the two baselines) and the held-out real takes of those styles the 95th percentile
/// of the nearest-real-target-pose distance over all frames, over frames inside gait cycles and over frames
/// outside them (the inputs against real normal poses instead), in [`CycleSpace`]'s units.
#[cfg(test)]
mod worst_frames {
    use super::*;
    use motionstyle_mocap::dataset::{Dataset, DatasetSpec};
    use motionstyle_mocap::signal::quantile;
    use motionstyle_pipeline::StyleModelParams;

    fn p95(v: &mut [f64]) -> f64 {
        if v.is_empty() {
            f64::NAN
        } else {
            quantile(v, 0.95)
        }
    }

    #[test]
    #[ignore = "a diagnostic on the shared Bandai data; run it by name"]
    fn where_worst_frames_are() {
        let Some(dir) = motionstyle_testdata::bandai() else {
            return;
        };
        for (target, opposite) in [("elderly", "youthful"), ("youthful", "elderly")] {
            let spec = DatasetSpec::new(&dir)
                .filter("subset=dataset-2".parse().expect("filter"))
                .filter("content=walk".parse().expect("filter"))
                .styles(&[target, opposite, "normal"]);
            let all = LabelledClip::from_dataset(&Dataset::load(&spec).expect("load"));
            let held = |t: &LabelledClip| {
                let n: u32 = t
                    .name
                    .rsplit('_')
                    .next()
                    .and_then(|s| s.strip_suffix(".bvh"))
                    .and_then(|s| s.parse().ok())
                    .unwrap_or(0);
                n.is_multiple_of(3)
            };
            let (test, train): (Vec<_>, Vec<_>) = all.into_iter().partition(held);
            let params = StyleModelParams::new().neutral(Some("normal".into()));
            let model = params.fit(&train).expect("train");
            let space = CycleSpace::new(&model, target).expect("cycle space");
            let of = |set: &[LabelledClip], s: &str| -> Vec<LabelledClip> {
                set.iter().filter(|t| t.style == s).cloned().collect()
            };
            let target_poses = space
                .poses(&of(&train, target), POSE_STRIDE)
                .expect("poses");
            let normal_poses = space
                .poses(&of(&train, "normal"), POSE_STRIDE)
                .expect("poses");
            let inputs = of(&test, "normal");
            let report = |label: &str, takes: &[LabelledClip], reference: &[Array1<f64>]| {
                let (mut all, mut inside, mut outside) = (Vec::new(), Vec::new(), Vec::new());
                for t in takes {
                    let poses = space.poses(std::slice::from_ref(t), 1).expect("poses");
                    let d = nearest_distances(&poses, reference);
                    let (seqs, _) = model.sequences(&t.clip).expect("sequences");
                    for (f, v) in d.into_iter().enumerate() {
                        all.push(v);
                        if seqs.iter().any(|q| q.range.contains(&f)) {
                            inside.push(v);
                        } else {
                            outside.push(v);
                        }
                    }
                }
                eprintln!(
                    "{target} {label}: 95th percentile all {:.3}, inside cycles {:.3}, outside {:.3} \
                     ({:.0} % of frames outside)",
                    p95(&mut all),
                    p95(&mut inside),
                    p95(&mut outside),
                    100.0 * outside.len() as f64 / all.len().max(1) as f64
                );
            };
            let translated = |m: TranslationMethod| -> Vec<LabelledClip> {
                inputs
                    .iter()
                    .map(|t| LabelledClip {
                        clip: translate_with(&model, &t.clip, &[(target, 1.0)], m)
                            .expect("translate"),
                        style: target.into(),
                        name: t.name.clone(),
                        actor: t.actor.clone(),
                    })
                    .collect()
            };
            report("inputs (against real normal poses)", &inputs, &normal_poses);
            report("real held-out takes", &of(&test, target), &target_poses);
            report(
                "networks",
                &translated(TranslationMethod::Networks),
                &target_poses,
            );
            report(
                "mean target cycle",
                &translated(TranslationMethod::MeanStyle),
                &target_poses,
            );
            report(
                "input + mean offset",
                &translated(TranslationMethod::MeanOffset),
                &target_poses,
            );
        }
    }
}
