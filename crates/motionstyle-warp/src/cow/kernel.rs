//! COW's forward pass: for every admissible arc, the correlation between a target segment and the sample segment
//! resampled onto it, accumulated by dynamic programming.
//!
//! The interpolation weights of a sample segment depend only on its length (the nominal length plus the slack),
//! not on where it starts. So for each segment and slack the weights are folded once into kernels — `k1` (weights
//! of each sample frame in Σ x̂), `q2`/`q11` (weights of per-frame Σ x² and Σ xᵢxᵢ₊₁, giving Σ x̂²) — and the sums
//! of an arc are weighted sums over the sample frames it covers, with no interpolated segment ever built. All arcs
//! of one segment and slack differ only by their start `p`, so these sums are sliding dot products: they are
//! computed for [`LANES`] consecutive starts at once, the kernel weight broadcast and the sliding window loaded as
//! one vector.
//!
//! Two products are shared by all arcs: per segment, every centred target point against every sample frame
//! (`mt`), so Σ t̂·x̂ of an arc is a weighted sum of `2·(L + 1)` entries; per call, the diagonals of the sample's
//! Gram matrix (`gram`), so the per-channel sums of squares of an arc are a triangular quadratic form in `k1`.

use super::Centering;
use super::segments::Segmentation;
use crate::product::{MR, NR, Tile, blocked};
use crate::simd::{madd, multiversion};

/// Arc starts computed together; also the zero padding past the end of every sliding source.
pub(crate) const LANES: usize = 8;

/// Reusable buffers of the forward pass.
#[derive(Debug, Clone, Default)]
pub(crate) struct Scratch {
    /// The sample, contiguous, rows = frames, shifted by its (per-channel or global) mean.
    pub x: Vec<f64>,
    /// Sliding sources, `src_stride` = n + [`LANES`] values each (zero past the sample's end): per frame Σ_c x,
    /// Σ_c x², Σ_c xᵢ·xᵢ₊₁, then (per-channel centring) the Gram diagonals `x[f]·x[f+δ]`, δ = 0, 1, ….
    pub src: Vec<f64>,
    pub src_stride: usize,
    /// Per-channel mean of the sample.
    pub mean: Vec<f64>,
    /// Centred target segment, rows = points (padded with zero points to a multiple of `MR` for the products).
    pub tc: Vec<f64>,
    /// Weight of each sample frame of an arc in Σ x̂ (`k1`), and of its per-frame Σ x² (`q2`) and Σ xᵢ·xᵢ₊₁ (`q11`)
    /// in Σ x̂².
    pub k1: Vec<f64>,
    pub q2: Vec<f64>,
    pub q11: Vec<f64>,
    /// Products of target points and the frames of one segment's window from `f0`, the start of a panel:
    /// `mt[j·mt_stride + f − f0] = t̂[j]·x[f]`, each row followed by at least [`LANES`] zeros.
    pub mt: Vec<f64>,
    pub mt_stride: usize,
    /// Per panel of `MR` frames, how many Gram diagonals the segments covering it read.
    pub gram_need: Vec<usize>,
    /// Weighted sliding sums of one segment and slack as (weight, offset in the source) terms: Σ t̂·x̂ over `mt`;
    /// Σ x̂² (minus the per-channel mean term) and Σ x̂ over `src`.
    pub num_terms: Vec<(f64, usize)>,
    pub var_terms: Vec<(f64, usize)>,
    pub sum_terms: Vec<(f64, usize)>,
    /// The sample packed in panels of `NR` frames, for the products.
    pub xp: Vec<f64>,
    /// rᵖ of the arcs of one segment and slack, by start.
    pub gain: Vec<f64>,
    /// DP value and back-pointer of each admissible boundary position, boundary after boundary.
    pub value: Vec<f64>,
    pub back: Vec<usize>,
    /// Start of each boundary's positions in `value`.
    pub offset: Vec<usize>,
}

/// What the forward pass needs besides the buffers.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Settings {
    pub slack: usize,
    pub power: i32,
    pub centering: Centering,
    pub channels: usize,
}

multiversion! {
    /// Runs the forward pass over `seg` with the sample prepared in `s` and the target `t` (row-major).
    pub(crate) fn forward(s: &mut Scratch, t: &[f64], seg: &Segmentation, cfg: Settings) = forward_body;
}

#[inline(always)]
fn forward_body<const FMA: bool>(s: &mut Scratch, t: &[f64], seg: &Segmentation, cfg: Settings) {
    let ch = cfg.channels;
    let slack = cfg.slack as isize;
    s.offset.clear();
    let mut total = 0;
    for k in 0..seg.lo.len() {
        s.offset.push(total);
        total += seg.hi[k] - seg.lo[k] + 1;
    }
    s.value.clear();
    s.value.resize(total, f64::NEG_INFINITY);
    s.back.clear();
    s.back.resize(total, usize::MAX);
    s.value[0] = 0.0;
    for k in 0..seg.segments() {
        let c = seg.target[k + 1] - seg.target[k];
        let npts = c + 1;
        let norm_t = centre_target(
            s,
            &t[seg.target[k] * ch..(seg.target[k] + npts) * ch],
            ch,
            cfg.centering,
        );
        let lx = (seg.sample[k + 1] - seg.sample[k]) as isize;
        let (lo0, hi0) = (seg.lo[k], seg.hi[k]);
        let (lo1, hi1) = (seg.lo[k + 1], seg.hi[k + 1]);
        // Σ t̂·x̂ of every arc is a weighted sum of point-frame products t̂[j]·x[f]: computed once per segment.
        let f0 = fill_products::<FMA>(s, lo0, hi1, npts, ch);
        let ctx = SegmentCtx {
            w0: f0,
            npts,
            ch,
            centering: cfg.centering,
            norm_t,
            power: cfg.power,
        };
        // Slack ascending, strict improvement: among equal sums the smallest slack wins, as in cow.m.
        for sl in -slack..=slack {
            let a = (lx + sl) as usize;
            let p_first = lo0.max(lo1.saturating_sub(a));
            let p_last = hi0.min(hi1.saturating_sub(a));
            if hi1 < a || p_first > p_last {
                continue;
            }
            build_kernels(s, c, a, &ctx);
            arc_sums::<FMA>(s, p_first, p_last - p_first + 1, &ctx);
            for (l, p) in (p_first..=p_last).enumerate() {
                let from = s.offset[k] + p - lo0;
                let to = s.offset[k + 1] + p + a - lo1;
                let prev = s.value[from];
                if prev == f64::NEG_INFINITY {
                    if s.back[to] == usize::MAX {
                        s.back[to] = p;
                    }
                    continue;
                }
                let v = prev + s.gain[l];
                if v > s.value[to] || s.back[to] == usize::MAX {
                    s.value[to] = v;
                    s.back[to] = p;
                }
            }
        }
    }
}

/// Centres the target points `seg` (rows of `ch` values) into `s.tc` and returns the norm of the centred
/// segment.
#[inline(always)]
fn centre_target(s: &mut Scratch, seg: &[f64], ch: usize, centering: Centering) -> f64 {
    s.tc.clear();
    s.tc.extend_from_slice(seg);
    centre(&mut s.tc, ch, centering, &mut s.mean);
    crate::simd::dot(&s.tc, &s.tc).sqrt()
}

/// Subtracts from `x` (rows of `ch` values) its mean: one over all values (`Global`) or one per channel, `mean`
/// holding the channel means afterwards.
pub(crate) fn centre(x: &mut [f64], ch: usize, centering: Centering, mean: &mut Vec<f64>) {
    match centering {
        Centering::Global => {
            let mu = crate::simd::sum(x) / x.len() as f64;
            x.iter_mut().for_each(|v| *v -= mu);
        }
        Centering::PerChannel => {
            // Row after row: the additions of a column sum, but in one pass over memory and vectorised across
            // channels.
            mean.clear();
            mean.resize(ch, 0.0);
            for row in x.chunks_exact(ch) {
                mean.iter_mut().zip(row).for_each(|(m, v)| *m += v);
            }
            let rows = (x.len() / ch) as f64;
            mean.iter_mut().for_each(|m| *m /= rows);
            for row in x.chunks_exact_mut(ch) {
                row.iter_mut().zip(mean.iter()).for_each(|(v, m)| *v -= m);
            }
        }
    }
}

/// Interpolation of point `j` of `c + 1` target points from a sample segment of `a` intervals: the left sample
/// frame and the weight of the right one, as `cow.m` computes them (the last point as `x[a−1] + 1·(x[a] − x[a−1])`).
#[inline(always)]
pub(crate) fn interp_point(j: usize, c: usize, a: usize) -> (usize, f64) {
    if j == c {
        return (a - 1, 1.0);
    }
    let pos = (j * a) as f64 / c as f64;
    let i = pos.floor();
    (i as usize, pos - i)
}

/// The interpolation of `c + 1` target points from `a + 1` sample frames folded into the terms of the sliding sums.
#[inline(always)]
fn build_kernels(s: &mut Scratch, c: usize, a: usize, seg: &SegmentCtx) {
    for buf in [&mut s.k1, &mut s.q2, &mut s.q11] {
        buf.clear();
        buf.resize(a + 1, 0.0);
    }
    s.num_terms.clear();
    for j in 0..=c {
        let (i, w) = interp_point(j, c, a);
        let v = 1.0 - w;
        let at = j * s.mt_stride + i;
        s.num_terms.extend([(v, at), (w, at + 1)]);
        s.k1[i] += v;
        s.k1[i + 1] += w;
        s.q2[i] += v * v;
        s.q2[i + 1] += w * w;
        s.q11[i] += 2.0 * v * w;
    }
    let gs = s.src_stride;
    s.var_terms.clear();
    s.var_terms
        .extend(s.q2.iter().enumerate().map(|(i, &q)| (q, gs + i)));
    s.var_terms
        .extend(s.q11.iter().enumerate().map(|(i, &q)| (q, 2 * gs + i)));
    s.sum_terms.clear();
    match seg.centering {
        Centering::Global => {
            s.sum_terms
                .extend(s.k1.iter().enumerate().map(|(i, &k)| (k, i)));
        }
        Centering::PerChannel => {
            // Σ_c (Σ x̂_c)²/npts = Σ_δ Σᵢ (2 − [δ = 0])·k1ᵢ·k1ᵢ₊δ · x[p+i]·x[p+i+δ] / npts, from the Gram
            // diagonals: subtracted within the same sliding sum.
            let inv = 1.0 / seg.npts as f64;
            for d in 0..=a {
                let scale = if d == 0 { -inv } else { -2.0 * inv };
                let diag = (3 + d) * gs;
                s.var_terms.extend(
                    s.k1.iter()
                        .zip(&s.k1[d..])
                        .enumerate()
                        .map(|(i, (&ki, &kd))| (scale * ki * kd, diag + i)),
                );
            }
        }
    }
}

/// `mt[j·mt_stride + f − f0] = t̂[j] · x[f]` for the frames `f0 ..= w1`, `f0` the start of the panel of `w0`: the
/// frames a segment's arcs can touch. Returns `f0`.
#[inline(always)]
fn fill_products<const FMA: bool>(
    s: &mut Scratch,
    w0: usize,
    w1: usize,
    npts: usize,
    ch: usize,
) -> usize {
    let first = w0 / NR;
    let f0 = first * NR;
    let rows = w1 - f0 + 1;
    let stride = rows + LANES;
    s.mt_stride = stride;
    s.mt.clear();
    s.mt.resize(npts * stride, 0.0);
    // Rows of the tile kernel come in fours: pad the centred target with zero points.
    s.tc.resize(npts.div_ceil(MR) * MR * ch, 0.0);
    let mt = &mut s.mt;
    let store = |j0: usize, f: usize, t: &Tile| {
        let (at, width) = (f - f0, NR.min(w1 + 1 - f));
        for (j, row) in (j0..npts).zip(t) {
            // An element loop rather than `copy_from_slice`, which calls `memcpy` for these few values.
            for (d, &v) in mt[j * stride + at..].iter_mut().zip(&row[..width]) {
                *d = v;
            }
        }
    };
    blocked::<FMA>(&s.tc, &s.xp, ch, npts, (first, w1 + 1), |_, _| true, store);
    f0
}

/// What the arcs of one segment share: first frame of `mt`, target points, channels, centring.
#[derive(Clone, Copy)]
struct SegmentCtx {
    w0: usize,
    npts: usize,
    ch: usize,
    centering: Centering,
    /// ‖t̂‖ of the target segment.
    norm_t: f64,
    power: i32,
}

/// For the `len` arcs starting at `p_first ..` (the kernels of their length built): rᵖ into `s.gain`, r the
/// Pearson correlation of the target segment and the resampled sample segment (Σ t̂·x̂ over ‖t̂‖ and the root of
/// the centred sum of squares), 0 where it is not finite (a constant segment).
#[inline(always)]
fn arc_sums<const FMA: bool>(s: &mut Scratch, p_first: usize, len: usize, seg: &SegmentCtx) {
    let blocks = len.div_ceil(LANES);
    s.gain.clear();
    s.gain.resize(blocks * LANES, 0.0);
    let inv = 1.0 / (seg.npts * seg.ch) as f64;
    for (gain, b) in s.gain.chunks_exact_mut(LANES).zip(0..) {
        let p0 = p_first + b * LANES;
        let num = sliding::<FMA>(&s.mt, p0 - seg.w0, &s.num_terms);
        let mut var = sliding::<FMA>(&s.src, p0, &s.var_terms);
        if seg.centering == Centering::Global {
            let sum = sliding::<FMA>(&s.src, p0, &s.sum_terms);
            for (v, &u) in var.iter_mut().zip(&sum) {
                *v -= u * u * inv;
            }
        }
        // Eight correlations at once: vector square roots and divisions.
        for ((g, &u), &v) in gain.iter_mut().zip(&num).zip(&var) {
            let r = u / (seg.norm_t * v.sqrt());
            *g = if r.is_finite() { r } else { 0.0 };
        }
        if seg.power != 1 {
            gain.iter_mut().for_each(|g| *g = g.powi(seg.power));
        }
    }
}

/// `Σ_t weight_t · src[at + offset_t + l]` for the [`LANES`] starts `l`, in four interleaved sets of accumulators
/// so that consecutive multiply-adds do not wait on each other.
#[inline(always)]
fn sliding<const FMA: bool>(src: &[f64], at: usize, terms: &[(f64, usize)]) -> [f64; LANES] {
    let mut acc = [[0.0; LANES]; 4];
    let (quads, rest) = terms.as_chunks::<4>();
    for quad in quads {
        for (set, &(weight, offset)) in acc.iter_mut().zip(quad) {
            for (s, &v) in set.iter_mut().zip(window(src, at + offset)) {
                *s = madd::<FMA>(weight, v, *s);
            }
        }
    }
    for &(weight, offset) in rest {
        for (s, &v) in acc[0].iter_mut().zip(window(src, at + offset)) {
            *s = madd::<FMA>(weight, v, *s);
        }
    }
    let mut out = [0.0; LANES];
    for (l, o) in out.iter_mut().enumerate() {
        *o = (acc[0][l] + acc[1][l]) + (acc[2][l] + acc[3][l]);
    }
    out
}

/// `LANES` consecutive values of a zero-padded sliding source.
#[inline(always)]
fn window(src: &[f64], at: usize) -> &[f64; LANES] {
    // The sources are padded with LANES zeros past every start the kernel reads, so the slice is in range and
    // exactly one chunk long.
    &src[at..at + LANES].as_chunks::<LANES>().0[0]
}

multiversion! {
    /// Appends to `s.src` the diagonals of the sample's Gram matrix, `x[f]·x[f+δ]`, as far as the segments of
    /// `seg` with slack `slack` read them (`s.x` and `s.xp` prepared).
    pub(crate) fn fill_gram(s: &mut Scratch, seg: &Segmentation, slack: usize, ch: usize) = gram_body;
}

#[inline(always)]
fn gram_body<const FMA: bool>(s: &mut Scratch, seg: &Segmentation, slack: usize, ch: usize) {
    let gs = s.src_stride;
    let n = gs - LANES;
    // The arcs of segment k start in lo[k] ..= hi[k] and read diagonals δ ≤ its longest arc, lx + slack.
    s.gram_need.clear();
    s.gram_need.resize(n.div_ceil(MR), 0);
    let mut widest = 0;
    for k in 0..seg.segments() {
        let need = seg.sample[k + 1] - seg.sample[k] + slack + 1;
        widest = widest.max(need);
        for w in &mut s.gram_need[seg.lo[k] / MR..=seg.hi[k + 1] / MR] {
            *w = (*w).max(need);
        }
    }
    s.src.resize((3 + widest) * gs, 0.0);
    let (gram, need) = (&mut s.src[3 * gs..], &s.gram_need);
    // Tiles wholly outside the band 0 ≤ f' − f < need are skipped.
    let visit = |i0: usize, j0: usize| j0 + NR > i0 && j0 < i0 + MR - 1 + need[i0 / MR];
    let store = |i0: usize, j0: usize, t: &Tile| {
        for (f, row) in (i0..n).zip(t) {
            for (g, &d) in (j0..n).zip(row) {
                if g >= f && g - f < widest {
                    gram[(g - f) * gs + f] = d;
                }
            }
        }
    };
    blocked::<FMA>(&s.x, &s.xp, ch, n, (0, n), visit, store);
}
