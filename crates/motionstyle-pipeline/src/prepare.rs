//! From labelled takes to aligned sequences: segmentation, pose encoding and time warping (METHOD §0-§2).
//!
//! This is the part of training that classification, translation and the `pca`/`sf-model` reports share.

use std::ops::Range;

use motionstyle_mocap::Clip;
use motionstyle_mocap::cycles::{self, CycleParams, Segmentation};
use motionstyle_warp::{Cow, Dtw, Linear, Warp, Warper};
use ndarray::{Array3, ArrayView2};
use serde::{Deserialize, Serialize};

use crate::params::WarpMethod;
use crate::{PipelineError, Result};

/// A take with its label, the unit of training data.
#[derive(Clone, Debug)]
pub struct LabelledClip {
    /// The motion.
    pub clip: Clip,
    /// Its style label.
    pub style: String,
    /// Where it came from (a file name), for provenance and error messages.
    pub name: String,
    /// The actor, when known: translation pairs stylistic and neutral sequences of the same actor.
    pub actor: Option<String>,
}

/// One sequence (a gait cycle, or a whole take) cut from a labelled take.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct SequenceRef {
    /// Index of the take in the training set.
    pub take: usize,
    /// Frames of the take, end exclusive.
    pub start: usize,
    /// End frame, exclusive.
    pub end: usize,
}

/// Cuts a take into sequences as `mode` says: gait cycles, or the whole take.
///
/// Returns the ranges and whether the whole take was used because it holds no complete cycle (in
/// [`Segmentation::Auto`]).
///
/// # Errors
/// Whatever cycle detection reports (e.g. no foot joint in a skeleton that should have one).
pub fn sequences_of(
    clip: &Clip,
    mode: Segmentation,
    params: &CycleParams,
) -> Result<(Vec<Range<usize>>, bool)> {
    Ok(ranges_of(&cycles::segment(clip, mode, params)?))
}

/// [`sequences_of`] with the take's world positions already computed (frames × points × 3, as
/// [`motionstyle_mocap::fk::ForwardKinematics::positions`] gives them), for a caller that needs them too.
///
/// # Errors
/// As [`sequences_of`]; an error when `positions` is not the take's shape.
pub fn sequences_with_positions(
    clip: &Clip,
    mode: Segmentation,
    params: &CycleParams,
    positions: &Array3<f64>,
) -> Result<(Vec<Range<usize>>, bool)> {
    Ok(ranges_of(&cycles::segment_with_positions(
        clip, mode, params, positions,
    )?))
}

fn ranges_of(report: &cycles::CycleReport) -> (Vec<Range<usize>>, bool) {
    (
        report.cycles.iter().map(|c| c.start..c.end).collect(),
        report.whole_clip,
    )
}

/// The time-warping plan used by a model: the method and, for COW, the segment and slack fitted to the
/// reference length.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WarpPlan {
    /// The method.
    pub method: WarpMethod,
    /// COW segment length in points (both boundaries included).
    pub segment: usize,
    /// COW slack.
    pub slack: usize,
}

impl WarpPlan {
    /// The plan for a reference of `frames` frames: the smallest valid COW segment that is at least
    /// `fraction × frames` long (METHOD §2).
    pub fn new(method: WarpMethod, frames: usize, fraction: f64, slack: usize) -> Self {
        let wanted = (fraction * frames as f64).ceil() as usize;
        Self {
            method,
            segment: wanted.max(Cow::min_segment(slack)),
            slack,
        }
    }

    /// The warp of `sample` onto `target` (frames × channels each). A sequence COW or DTW cannot take (too
    /// short for the segment, say) is linearly resampled instead; the flag says so. Checks the plan on every
    /// call: to warp many sequences, [`WarpPlan::prepare`] once and [`PreparedWarp::warp_into`].
    ///
    /// # Errors
    /// Bad data (NaN, no frame) and warping errors other than length limits.
    pub fn warp(
        &self,
        target: ArrayView2<'_, f64>,
        sample: ArrayView2<'_, f64>,
    ) -> Result<(Warp, bool)> {
        let mut warp = Warp::identity(1);
        let resampled = self.prepare()?.warp_into(target, sample, &mut warp)?;
        Ok((warp, resampled))
    }

    /// The plan checked once, with the warper's buffers, to warp many sequences ([`PreparedWarp::warp_into`]).
    ///
    /// # Errors
    /// A COW segment and slack the warper refuses (a plan read from a damaged file).
    pub fn prepare(&self) -> Result<PreparedWarp> {
        let warper = match self.method {
            WarpMethod::Linear => PlanWarper::Linear,
            WarpMethod::Dtw => PlanWarper::Dtw(Dtw::params().check()?),
            WarpMethod::Cow => PlanWarper::Cow(
                Cow::params(self.segment, self.slack)
                    .split_remainder(true)
                    .check()?,
            ),
        };
        Ok(PreparedWarp {
            plan: *self,
            warper,
        })
    }
}

/// A [`WarpPlan`] checked once and ready to warp sequence after sequence: COW keeps its buffers and writes into
/// the caller's [`Warp`], so a loop over the cycles of many takes allocates nothing once the longest has been seen.
#[derive(Clone, Debug)]
pub struct PreparedWarp {
    plan: WarpPlan,
    warper: PlanWarper,
}

#[derive(Clone, Debug)]
enum PlanWarper {
    Linear,
    Dtw(Dtw),
    Cow(Cow),
}

impl PreparedWarp {
    /// The plan this was prepared from.
    pub fn plan(&self) -> &WarpPlan {
        &self.plan
    }

    /// [`WarpPlan::warp`] into `out` (the same warp and flag, to the bit); returns whether the sequence was
    /// linearly resampled.
    ///
    /// # Errors
    /// As [`WarpPlan::warp`].
    pub fn warp_into(
        &mut self,
        target: ArrayView2<'_, f64>,
        sample: ArrayView2<'_, f64>,
        out: &mut Warp,
    ) -> Result<bool> {
        let result = match &mut self.warper {
            PlanWarper::Linear => Linear.warp_into(target, sample, out),
            PlanWarper::Dtw(dtw) => dtw.warp_into(target, sample, out),
            PlanWarper::Cow(cow) => cow.warp_into(target, sample, out),
        };
        match result {
            Ok(()) => Ok(false),
            Err(e) if e.is_length_limit() => {
                Linear.warp_into(target, sample, out)?;
                Ok(true)
            }
            Err(e) => Err(e.into()),
        }
    }
}

pub(crate) use motionstyle_mocap::signal::quantile;

/// `x` reshaped to `shape` (zeros) unless it has that shape already: the sessions' buffers, reused as they are.
pub(crate) fn resize(x: &mut ndarray::Array2<f64>, shape: (usize, usize)) {
    if x.dim() != shape {
        zeroed(x, shape);
    }
}

/// `x` as a `shape` array of zeros, in its own storage when that is large enough (buffers of pieces whose length
/// changes, allocated once for the longest).
pub(crate) fn zeroed(x: &mut ndarray::Array2<f64>, shape: (usize, usize)) {
    let mut values = std::mem::take(x).into_raw_vec_and_offset().0;
    if values.capacity() < shape.0 * shape.1 {
        // Fresh zeroed memory is cheaper than writing zeros.
        *x = ndarray::Array2::zeros(shape);
        return;
    }
    values.clear();
    values.resize(shape.0 * shape.1, 0.0);
    *x = ndarray::Array2::from_shape_vec(shape, values)
        .unwrap_or_else(|_| ndarray::Array2::zeros(shape));
}

/// Horizontal distance between the first and last rows of a displacement (frames × 3), `up` being the vertical
/// column.
pub(crate) fn horizontal_travel(d: ArrayView2<'_, f64>, up: usize) -> f64 {
    let (first, last) = (d.row(0), d.row(d.nrows() - 1));
    (0..3)
        .filter(|&c| c != up)
        .map(|c| (last[c] - first[c]).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// Checks that every clip has the skeleton layout of the first.
pub(crate) fn check_layouts(takes: &[LabelledClip]) -> Result<()> {
    let Some(first) = takes.first() else {
        return Err(PipelineError::InvalidParameter {
            name: "takes",
            reason: "no training take".into(),
        });
    };
    for t in &takes[1..] {
        if !t.clip.skeleton().same_layout(first.clip.skeleton()) {
            return Err(PipelineError::SkeletonMismatch {
                what: format!("training take `{}` (against `{}`)", t.name, first.name),
            });
        }
    }
    Ok(())
}

impl From<motionstyle_mocap::dataset::SynthTake> for LabelledClip {
    /// A synthetic walker's take, named `style_actor_take` (the name
    /// [`motionstyle_mocap::dataset::write_synthetic`] gives its file, without the extension).
    fn from(t: motionstyle_mocap::dataset::SynthTake) -> Self {
        Self {
            name: format!("{}_{}_{}", t.style, t.actor, t.take),
            style: t.style,
            actor: Some(t.actor),
            clip: t.clip,
        }
    }
}

impl LabelledClip {
    /// The labelled take of a data set (its file path becomes the name).
    pub fn from_take(take: &motionstyle_mocap::dataset::Take) -> Self {
        take.clone().into()
    }

    /// Every take of a data set, in its order.
    pub fn from_dataset(data: &motionstyle_mocap::dataset::Dataset) -> Vec<Self> {
        data.takes().iter().map(Self::from_take).collect()
    }

    /// Every take of a data set, in its order, the data set consumed: the motion is moved, not copied (a large
    /// corpus is then held once while it trains, not twice).
    pub fn from_owned_dataset(data: motionstyle_mocap::dataset::Dataset) -> Vec<Self> {
        data.into_takes().into_iter().map(Self::from).collect()
    }
}

impl From<motionstyle_mocap::dataset::Take> for LabelledClip {
    /// The labelled take of a data set, consumed (its file path becomes the name).
    fn from(take: motionstyle_mocap::dataset::Take) -> Self {
        Self {
            name: take.path.display().to_string(),
            style: take.label.style,
            actor: take.label.actor,
            clip: take.clip,
        }
    }
}
