//! Local costs `‖aᵢ − bⱼ‖²` written straight into the padded anti-diagonal layout.
//!
//! With many channels the costs come from one matrix product, `‖a‖² + ‖b‖² − 2·a·bᵀ`, in register blocks of
//! 4 target frames × 8 sample frames. That form loses digits when `‖a − b‖²` is small against `‖a‖² + ‖b‖²`, so
//! both sequences are first shifted by their common per-channel mean (costs do not change), and any cell whose
//! cost falls below [`GUARD`] × (‖a‖² + ‖b‖²) is recomputed from the differences. The remaining cells then carry
//! a relative error of at most about `channels · ε / GUARD` (≈ 10⁻¹¹ for 60 channels).

use super::diagonals::Diagonals;
use crate::product::{MR, NR, blocked};

/// Relative size under which a cost is recomputed directly.
pub(crate) const GUARD: f64 = 1e-3;

/// Below this many channels the costs are computed from differences directly.
pub(crate) const PRODUCT_FROM: usize = 8;

/// Buffers for the matrix-product costs.
#[derive(Debug, Clone, Default)]
pub(crate) struct CostScratch {
    /// Target, shifted, rows padded to a multiple of 4.
    pub a: Vec<f64>,
    /// Sample, shifted, transposed (channel-major), columns padded to a multiple of 8.
    pub bt: Vec<f64>,
    /// Sample, shifted, row-major (for recomputed cells).
    pub b: Vec<f64>,
    pub na: Vec<f64>,
    pub nb: Vec<f64>,
}

/// `(x[i] − y[j])²` for every cell of the layout.
pub(crate) fn fill_1d(x: &[f64], y: &[f64], g: &Diagonals, buf: &mut Vec<f64>) {
    buf.clear();
    buf.resize(g.len, f64::INFINITY);
    for d in 0..g.lo.len() {
        let (lo, hi, off) = (g.lo[d], g.hi[d], g.off[d]);
        for i in lo..=hi {
            let e = x[i] - y[d - i];
            buf[off + 1 + i - lo] = e * e;
        }
    }
}

/// `Σ_c (a[i,c] − b[j,c])²` from differences; `a` and `b` row-major with `ch` columns.
pub(crate) fn fill_direct(a: &[f64], b: &[f64], ch: usize, g: &Diagonals, buf: &mut Vec<f64>) {
    buf.clear();
    buf.resize(g.len, f64::INFINITY);
    for d in 0..g.lo.len() {
        let (lo, hi, off) = (g.lo[d], g.hi[d], g.off[d]);
        for i in lo..=hi {
            buf[off + 1 + i - lo] =
                sq_dist(&a[i * ch..(i + 1) * ch], &b[(d - i) * ch..(d - i + 1) * ch]);
        }
    }
}

#[inline(always)]
fn sq_dist(u: &[f64], v: &[f64]) -> f64 {
    u.iter().zip(v).map(|(p, q)| (p - q) * (p - q)).sum()
}

/// Fills `s` from the target `a` (n × ch) and sample `b` (m × ch), both row-major.
pub(crate) fn prepare_product(
    s: &mut CostScratch,
    a: &[f64],
    b: &[f64],
    n: usize,
    m: usize,
    ch: usize,
) {
    let (n_pad, m_pad) = (n.div_ceil(MR) * MR, m.div_ceil(NR) * NR);
    let mut mean = vec![0.0; ch];
    for row in a.chunks_exact(ch).chain(b.chunks_exact(ch)) {
        mean.iter_mut().zip(row).for_each(|(mu, v)| *mu += v);
    }
    mean.iter_mut().for_each(|mu| *mu /= (n + m) as f64);
    s.a.clear();
    s.a.resize(n_pad * ch, 0.0);
    s.b.clear();
    s.b.resize(m * ch, 0.0);
    s.bt.clear();
    s.bt.resize(ch * m_pad, 0.0);
    for (i, row) in a.chunks_exact(ch).enumerate() {
        for c in 0..ch {
            s.a[i * ch + c] = row[c] - mean[c];
        }
    }
    for (j, row) in b.chunks_exact(ch).enumerate() {
        for c in 0..ch {
            let v = row[c] - mean[c];
            s.b[j * ch + c] = v;
            s.bt[c * m_pad + j] = v;
        }
    }
    s.na.clear();
    s.na.extend(
        s.a.chunks_exact(ch)
            .take(n)
            .map(|r| r.iter().map(|v| v * v).sum::<f64>()),
    );
    s.nb.clear();
    s.nb.extend(
        s.b.chunks_exact(ch)
            .map(|r| r.iter().map(|v| v * v).sum::<f64>()),
    );
}

/// Costs by the matrix product, into the layout (`prepare_product` first). `band` limits the blocks computed.
pub(crate) fn fill_product(
    s: &CostScratch,
    ch: usize,
    g: &Diagonals,
    band: Option<usize>,
    buf: &mut Vec<f64>,
) {
    buf.clear();
    buf.resize(g.len, f64::INFINITY);
    #[cfg(target_arch = "x86_64")]
    if crate::simd::has_avx2() {
        // SAFETY: the CPU has AVX2 and FMA (checked just above).
        unsafe { product_fma(s, ch, g, band, buf) };
        return;
    }
    product_body::<false>(s, ch, g, band, buf);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn product_fma(
    s: &CostScratch,
    ch: usize,
    g: &Diagonals,
    band: Option<usize>,
    buf: &mut [f64],
) {
    product_body::<true>(s, ch, g, band, buf);
}

#[inline(always)]
fn product_body<const FMA: bool>(
    s: &CostScratch,
    ch: usize,
    g: &Diagonals,
    band: Option<usize>,
    buf: &mut [f64],
) {
    let (n, m) = (g.n, g.m);
    let m_pad = m.div_ceil(NR) * NR;
    let visit = |i0: usize, j0: usize| match band {
        // Skip blocks entirely outside the band.
        Some(b) => !(j0 > i0 + MR - 1 + b || i0 > j0 + NR - 1 + b),
        None => true,
    };
    let store = |i: usize, j: usize, dot: f64| {
        if band.is_some_and(|b| i.abs_diff(j) > b) {
            return;
        }
        let norms = s.na[i] + s.nb[j];
        let mut cost = norms - 2.0 * dot;
        if cost < GUARD * norms {
            cost = sq_dist(&s.a[i * ch..(i + 1) * ch], &s.b[j * ch..(j + 1) * ch]);
        }
        buf[g.index(i, j)] = cost;
    };
    blocked::<FMA>(&s.a, &s.bt, ch, n, m, m_pad, visit, store);
}
