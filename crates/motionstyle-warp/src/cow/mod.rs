//! Correlation optimised warping (Tomasi, van den Berg & Andersson 2004; paper §5.1, METHOD §2).
//!
//! Cost: with `N` segments, slack `t`, segment length `L`, `c` channels and `n` frames: per segment one product of
//! its `L + 1` target points with the ≈ `L + 2·t·N` sample frames its arcs can reach (`c` multiply-adds each); per
//! arc (about `N²·t·(2t + 1)/2` of them) `O(L)` multiply-adds with `Global` centring and `O(L²/2)` with
//! `PerChannel` (a quadratic form in the sample's Gram diagonals, computed once per call: ≈ `n·L·c`); `O(n·c)` to
//! prepare and apply. Memory `O(n·(c + L) + N²·t)`, reused across calls.

mod kernel;
mod segments;

use ndarray::{Array2, ArrayView2};

use crate::Warper;
use crate::error::{Result, WarpError, check_pair};
use crate::map::Warp;
use segments::{SegmentSpec, Segmentation};

/// How segments are centred before their correlation (METHOD §2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Centering {
    /// One mean over points × channels, as `cow.m` does with several channels.
    Global,
    /// Each channel centred by its own mean over the segment, then one correlation over all channels. The default
    /// for motion: otherwise the offsets between degrees of freedom dominate the correlation.
    #[default]
    PerChannel,
}

/// Parameters of [`Cow`]: build with [`Cow::params`], validate with [`CowParams::check`].
#[derive(Debug, Clone, PartialEq)]
pub struct CowParams {
    segment: usize,
    slack: usize,
    power: i32,
    centering: Centering,
    split_remainder: bool,
    band: Option<usize>,
}

impl CowParams {
    /// Correlation power p ∈ 1..=4: the DP maximises Σ rᵖ (even powers reward anti-correlated segments too).
    /// Default 1.
    pub fn power(mut self, p: i32) -> Self {
        self.power = p;
        self
    }

    /// Segment centring. Default [`Centering::PerChannel`].
    pub fn centering(mut self, c: Centering) -> Self {
        self.centering = c;
        self
    }

    /// Split-remainder mode: each sequence is cut into the same number N of segments of its own length
    /// ⌊(n−1)/N⌋, the remainder going to the last one, so sequences of different lengths can be warped. Default off.
    pub fn split_remainder(mut self, on: bool) -> Self {
        self.split_remainder = on;
        self
    }

    /// Band: no sample boundary may move more than `band` frames from the straight line between the fixed ends.
    /// Default `None` (only the slack limits the warp).
    pub fn band(mut self, band: Option<usize>) -> Self {
        self.band = band;
        self
    }

    /// Segment length in points (both boundaries included).
    pub fn segment(&self) -> usize {
        self.segment
    }

    /// Slack in frames.
    pub fn slack(&self) -> usize {
        self.slack
    }

    /// Validates the parameters and returns the warping plan.
    ///
    /// # Errors
    /// [`WarpError::InvalidParameter`] for a power outside 1..=4 or a segment shorter than 2 points;
    /// [`WarpError::SlackTooLarge`] when `segment − 1 ≤ slack + 2`.
    pub fn check(self) -> Result<Cow> {
        if !(1..=4).contains(&self.power) {
            return Err(WarpError::InvalidParameter {
                name: "power",
                value: self.power.to_string(),
                reason: "the correlation power must be 1, 2, 3 or 4",
            });
        }
        if self.segment < 2 {
            return Err(WarpError::InvalidParameter {
                name: "segment",
                value: self.segment.to_string(),
                reason: "a segment has at least 2 points",
            });
        }
        if self.segment - 1 <= self.slack.saturating_add(2) {
            return Err(WarpError::SlackTooLarge {
                slack: self.slack,
                segment_intervals: self.segment - 1,
            });
        }
        Ok(Cow {
            params: self,
            seg: Segmentation::default(),
            scratch: kernel::Scratch::default(),
            target_rows: Vec::new(),
            alignment: CowAlignment::default(),
        })
    }
}

/// A validated COW plan. It keeps its buffers between calls, so warping many sequences allocates nothing once
/// the largest has been seen.
#[derive(Debug, Clone)]
pub struct Cow {
    params: CowParams,
    seg: Segmentation,
    scratch: kernel::Scratch,
    /// A row-major copy of a target that is not row-major already.
    target_rows: Vec<f64>,
    /// The alignment [`Warper::warp_into`] finds its warp through.
    alignment: CowAlignment,
}

/// The result of warping one sample onto a target.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CowAlignment {
    /// Segment boundaries in the target, from 0 to `n_T − 1`.
    pub target_boundaries: Vec<usize>,
    /// The optimal sample boundaries, from 0 to `n_X − 1`: target boundary k is matched to sample boundary k.
    pub sample_boundaries: Vec<usize>,
    /// Σ rᵖ over segments at the optimum.
    pub benefit: f64,
}

impl CowAlignment {
    /// The warp as a value (knots at the boundaries).
    ///
    /// # Errors
    /// [`Warp::from_knots`]'s, for boundaries that do not form a warp. An alignment made by [`Cow::align`] always
    /// does (boundaries strictly increasing, ends fixed); its fields are public, so one built by hand may not.
    pub fn warp(&self) -> Result<Warp> {
        let out = self.target_boundaries.iter().map(|&b| b as f64).collect();
        let inp = self.sample_boundaries.iter().map(|&b| b as f64).collect();
        Warp::from_knots(out, inp)
    }

    /// [`CowAlignment::warp`] into `out`, reusing its knot buffers (see [`Warp::set_knots`]).
    ///
    /// # Errors
    /// As [`CowAlignment::warp`].
    pub fn warp_into(&self, out: &mut Warp) -> Result<()> {
        out.assign(
            self.target_boundaries.iter().map(|&b| b as f64),
            self.sample_boundaries.iter().map(|&b| b as f64),
        )
    }
}

impl Cow {
    /// Starts parameters: segment length in points (both boundaries included) and slack in frames.
    pub fn params(segment: usize, slack: usize) -> CowParams {
        CowParams {
            segment,
            slack,
            power: 1,
            centering: Centering::PerChannel,
            split_remainder: false,
            band: None,
        }
    }

    /// The smallest segment length (points) COW accepts with this slack: segments must have more than slack + 2
    /// intervals.
    pub fn min_segment(slack: usize) -> usize {
        // A slack near usize::MAX has no valid segment; the saturated length is refused by `check`.
        slack.saturating_add(4)
    }

    /// The plan's parameters.
    pub fn settings(&self) -> &CowParams {
        &self.params
    }

    /// Finds the warp of `sample` onto `target` (rows = frames, columns = channels, same channel count).
    ///
    /// # Errors
    /// Empty, one-frame or non-finite input; different channel counts; a segmentation the lengths do not allow
    /// ([`WarpError::SegmentTooLong`], [`WarpError::SlackTooLarge`], [`WarpError::SegmentCountMismatch`],
    /// [`WarpError::BandTooNarrow`]).
    pub fn align(
        &mut self,
        target: ArrayView2<'_, f64>,
        sample: ArrayView2<'_, f64>,
    ) -> Result<CowAlignment> {
        let mut out = CowAlignment::default();
        self.align_into(target, sample, &mut out)?;
        Ok(out)
    }

    /// [`Cow::align`] into a reused result (no allocation once the buffers are large enough).
    ///
    /// # Errors
    /// As [`Cow::align`].
    pub fn align_into(
        &mut self,
        target: ArrayView2<'_, f64>,
        sample: ArrayView2<'_, f64>,
        out: &mut CowAlignment,
    ) -> Result<()> {
        let ch = check_pair(target, sample, 2)?;
        let p = &self.params;
        let spec = SegmentSpec {
            segment: p.segment,
            slack: p.slack,
            split_remainder: p.split_remainder,
            band: p.band,
        };
        self.seg.plan(spec, target.nrows(), sample.nrows())?;
        prepare(&mut self.scratch, sample, p.centering);
        if p.centering == Centering::PerChannel {
            kernel::fill_gram(&mut self.scratch, &self.seg, p.slack, ch);
        }
        let cfg = kernel::Settings {
            slack: p.slack,
            power: p.power,
            centering: p.centering,
            channels: ch,
        };
        let t = crate::error::row_major(target, &mut self.target_rows);
        kernel::forward(&mut self.scratch, t, &self.seg, cfg);
        let s = &self.scratch;
        let n_b = self.seg.lo.len();
        let benefit = s.value[s.value.len() - 1];
        if benefit == f64::NEG_INFINITY {
            return Err(WarpError::BandTooNarrow {
                band: p.band.unwrap_or(0),
                target: target.nrows(),
                sample: sample.nrows(),
            });
        }
        out.target_boundaries.clear();
        out.target_boundaries.extend_from_slice(&self.seg.target);
        out.sample_boundaries.clear();
        out.sample_boundaries.resize(n_b, 0);
        let mut pos = sample.nrows() - 1;
        for k in (0..n_b).rev() {
            out.sample_boundaries[k] = pos;
            if k > 0 {
                pos = s.back[s.offset[k] + pos - self.seg.lo[k]];
            }
        }
        out.benefit = benefit;
        Ok(())
    }

    /// Warps `sample` onto `target` and returns the alignment and the warped sample (`n_T` rows).
    ///
    /// # Errors
    /// As [`Cow::align`].
    pub fn align_and_apply(
        &mut self,
        target: ArrayView2<'_, f64>,
        sample: ArrayView2<'_, f64>,
    ) -> Result<(CowAlignment, Array2<f64>)> {
        let a = self.align(target, sample)?;
        let warped = a.warp()?.apply(sample)?;
        Ok((a, warped))
    }
}

impl Warper for Cow {
    fn warp(&mut self, target: ArrayView2<'_, f64>, sample: ArrayView2<'_, f64>) -> Result<Warp> {
        self.align(target, sample)?.warp()
    }

    fn warp_into(
        &mut self,
        target: ArrayView2<'_, f64>,
        sample: ArrayView2<'_, f64>,
        out: &mut Warp,
    ) -> Result<()> {
        let mut alignment = std::mem::take(&mut self.alignment);
        let result = self
            .align_into(target, sample, &mut alignment)
            .and_then(|()| alignment.warp_into(out));
        self.alignment = alignment;
        result
    }
}

/// Copies the sample into a contiguous buffer and fills the per-frame sums. The sample is shifted by its
/// mean (per channel or global, as the centring is invariant to it) so that Σx² − (Σx)²/n keeps its digits.
fn prepare(s: &mut kernel::Scratch, sample: ArrayView2<'_, f64>, centering: Centering) {
    let (n, ch) = sample.dim();
    crate::error::copy_rows(sample, &mut s.x);
    kernel::centre(&mut s.x, ch, centering, &mut s.mean);
    crate::product::pack(&s.x, n, ch, &mut s.xp);
    // Sliding sources: Σ_c x, Σ_c x², Σ_c xᵢ·xᵢ₊₁, each followed by zeros so that the sliding sums read whole
    // windows of starts (the Gram diagonals follow, see `kernel::fill_gram`).
    let gs = n + kernel::LANES;
    s.src_stride = gs;
    s.src.clear();
    s.src.resize(3 * gs, 0.0);
    for f in 0..n {
        let row = &s.x[f * ch..(f + 1) * ch];
        s.src[f] = crate::simd::sum(row);
        s.src[gs + f] = crate::simd::dot(row, row);
        if f + 1 < n {
            s.src[2 * gs + f] = crate::simd::dot(row, &s.x[(f + 1) * ch..(f + 2) * ch]);
        }
    }
    // The tile kernel reads whole fours of frames.
    s.x.resize(
        n.div_ceil(crate::product::MR) * crate::product::MR * ch,
        0.0,
    );
}
