//! COW's forward pass: for every admissible arc, the correlation between a target segment and the sample segment
//! resampled onto it, accumulated by dynamic programming.
//!
//! The interpolation weights of a sample segment depend only on its length (the nominal length plus the slack),
//! not on where it starts. So for each segment and slack the weights are folded once into kernels — `k1` (weights
//! of each sample frame in Σ x̂), `kt` (the centred target folded onto sample frames, giving Σ t̂·x̂ directly),
//! `q2`/`q11` (weights of per-frame Σ x² and Σ xᵢxᵢ₊₁, giving Σ x̂²) — and every arc is one pass over the sample
//! frames it covers: a sliding dot product, with no interpolated segment ever built.

use super::Centering;
use super::segments::Segmentation;
use crate::simd::multiversion;

/// Reusable buffers of the forward pass.
#[derive(Debug, Clone, Default)]
pub(crate) struct Scratch {
    /// The sample, contiguous, rows = frames, shifted by its (per-channel or global) mean.
    pub x: Vec<f64>,
    /// Per frame: Σ_c x, Σ_c x², Σ_c xᵢ·xᵢ₊₁.
    pub p1: Vec<f64>,
    pub p2: Vec<f64>,
    pub p11: Vec<f64>,
    /// The target, contiguous.
    pub t: Vec<f64>,
    /// Centred target segment, rows = points.
    pub tc: Vec<f64>,
    pub k1: Vec<f64>,
    pub q2: Vec<f64>,
    pub q11: Vec<f64>,
    pub kt: Vec<f64>,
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
    /// Runs the forward pass over `seg` with the sample and target already in `s.x` / `s.t`.
    pub(crate) fn forward(s: &mut Scratch, seg: &Segmentation, cfg: Settings) = forward_body;
}

#[inline(always)]
fn forward_body(s: &mut Scratch, seg: &Segmentation, cfg: Settings) {
    let ch = cfg.channels;
    let t = cfg.slack as isize;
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
        let norm_t = centre_target(s, seg.target[k], npts, ch, cfg.centering);
        let lx = (seg.sample[k + 1] - seg.sample[k]) as isize;
        let (lo0, hi0) = (seg.lo[k], seg.hi[k]);
        let (lo1, hi1) = (seg.lo[k + 1], seg.hi[k + 1]);
        // Slack ascending, strict improvement: among equal sums the smallest slack wins, as in cow.m.
        for sl in -t..=t {
            let a = (lx + sl) as usize;
            let p_first = lo0.max(lo1.saturating_sub(a));
            let p_last = hi0.min(hi1.saturating_sub(a));
            if hi1 < a || p_first > p_last {
                continue;
            }
            build_kernels(s, c, a, ch);
            for p in p_first..=p_last {
                let end = p + a;
                if end < lo1 {
                    continue;
                }
                let from = s.offset[k] + p - lo0;
                let to = s.offset[k + 1] + end - lo1;
                let prev = s.value[from];
                if prev == f64::NEG_INFINITY {
                    if s.back[to] == usize::MAX {
                        s.back[to] = p;
                    }
                    continue;
                }
                let r = correlation(s, p, a, npts, ch, norm_t, cfg.centering);
                let v = prev + r.powi(cfg.power);
                if v > s.value[to] || s.back[to] == usize::MAX {
                    s.value[to] = v;
                    s.back[to] = p;
                }
            }
        }
    }
}

/// Centres target points `start .. start + npts` into `s.tc` and returns the norm of the centred segment.
#[inline(always)]
fn centre_target(s: &mut Scratch, start: usize, npts: usize, ch: usize, centering: Centering) -> f64 {
    s.tc.clear();
    s.tc.extend_from_slice(&s.t[start * ch..(start + npts) * ch]);
    match centering {
        Centering::Global => {
            let mean = s.tc.iter().sum::<f64>() / s.tc.len() as f64;
            s.tc.iter_mut().for_each(|v| *v -= mean);
        }
        Centering::PerChannel => {
            for c in 0..ch {
                let mean = (0..npts).map(|j| s.tc[j * ch + c]).sum::<f64>() / npts as f64;
                (0..npts).for_each(|j| s.tc[j * ch + c] -= mean);
            }
        }
    }
    s.tc.iter().map(|v| v * v).sum::<f64>().sqrt()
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

#[inline(always)]
fn build_kernels(s: &mut Scratch, c: usize, a: usize, ch: usize) {
    for buf in [&mut s.k1, &mut s.q2, &mut s.q11] {
        buf.clear();
        buf.resize(a + 1, 0.0);
    }
    s.kt.clear();
    s.kt.resize((a + 1) * ch, 0.0);
    for j in 0..=c {
        let (i, w) = interp_point(j, c, a);
        let v = 1.0 - w;
        s.k1[i] += v;
        s.k1[i + 1] += w;
        s.q2[i] += v * v;
        s.q2[i + 1] += w * w;
        s.q11[i] += 2.0 * v * w;
        let tj = &s.tc[j * ch..(j + 1) * ch];
        let (left, right) = s.kt[i * ch..(i + 2) * ch].split_at_mut(ch);
        for ((l, r), &tv) in left.iter_mut().zip(right.iter_mut()).zip(tj) {
            *l += v * tv;
            *r += w * tv;
        }
    }
}

const BLOCK: usize = 8;

/// Pearson correlation of the (centred) target segment with the sample segment of `a` intervals starting at `p`,
/// resampled to `npts` points; 0 when it is not finite (a constant segment).
#[inline(always)]
fn correlation(
    s: &Scratch,
    p: usize,
    a: usize,
    npts: usize,
    ch: usize,
    norm_t: f64,
    centering: Centering,
) -> f64 {
    let x = &s.x[p * ch..(p + a + 1) * ch];
    let mut sxx = 0.0;
    for i in 0..=a {
        sxx += s.q2[i] * s.p2[p + i] + s.q11[i] * s.p11[p + i];
    }
    let (dot, var) = match centering {
        Centering::Global => {
            let mut sum = 0.0;
            for i in 0..=a {
                sum += s.k1[i] * s.p1[p + i];
            }
            let dot = dot_blocks(x, &s.kt, ch, a);
            (dot, sxx - sum * sum / (npts * ch) as f64)
        }
        Centering::PerChannel => {
            let (dot, uu) = dot_and_sums_blocks(x, &s.kt, &s.k1, ch, a);
            (dot, sxx - uu / npts as f64)
        }
    };
    let r = dot / (norm_t * var.sqrt());
    if r.is_finite() { r } else { 0.0 }
}

/// Σ kt·x over `a + 1` frames, channels in register blocks.
#[inline(always)]
fn dot_blocks(x: &[f64], kt: &[f64], ch: usize, a: usize) -> f64 {
    let mut total = 0.0;
    let mut c0 = 0;
    while c0 + BLOCK <= ch {
        let mut acc = [0.0; BLOCK];
        for i in 0..=a {
            let row: &[f64; BLOCK] = x[i * ch + c0..i * ch + c0 + BLOCK].try_into().unwrap_or(&[0.0; BLOCK]);
            let kr: &[f64; BLOCK] = kt[i * ch + c0..i * ch + c0 + BLOCK].try_into().unwrap_or(&[0.0; BLOCK]);
            for l in 0..BLOCK {
                acc[l] += kr[l] * row[l];
            }
        }
        total += acc.iter().sum::<f64>();
        c0 += BLOCK;
    }
    for c in c0..ch {
        let mut acc = 0.0;
        for i in 0..=a {
            acc += kt[i * ch + c] * x[i * ch + c];
        }
        total += acc;
    }
    total
}

/// Σ kt·x and Σ_c (Σ_i k1ᵢ·xᵢ_c)² over `a + 1` frames, channels in register blocks.
#[inline(always)]
fn dot_and_sums_blocks(x: &[f64], kt: &[f64], k1: &[f64], ch: usize, a: usize) -> (f64, f64) {
    let (mut dot, mut uu) = (0.0, 0.0);
    let mut c0 = 0;
    while c0 + BLOCK <= ch {
        let mut acc = [0.0; BLOCK];
        let mut u = [0.0; BLOCK];
        for i in 0..=a {
            let row: &[f64; BLOCK] = x[i * ch + c0..i * ch + c0 + BLOCK].try_into().unwrap_or(&[0.0; BLOCK]);
            let kr: &[f64; BLOCK] = kt[i * ch + c0..i * ch + c0 + BLOCK].try_into().unwrap_or(&[0.0; BLOCK]);
            let w = k1[i];
            for l in 0..BLOCK {
                acc[l] += kr[l] * row[l];
                u[l] += w * row[l];
            }
        }
        dot += acc.iter().sum::<f64>();
        uu += u.iter().map(|v| v * v).sum::<f64>();
        c0 += BLOCK;
    }
    for c in c0..ch {
        let (mut acc, mut u) = (0.0, 0.0);
        for i in 0..=a {
            acc += kt[i * ch + c] * x[i * ch + c];
            u += k1[i] * x[i * ch + c];
        }
        dot += acc;
        uu += u * u;
    }
    (dot, uu)
}
