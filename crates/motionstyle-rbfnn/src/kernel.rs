//! Gaussian units and the small dense kernels (dot products, squared distances) under training and prediction.

// A dense numeric kernel: the dot products, distances and design matrices index slices within the lengths
// they check or take at entry, in the blocked order that fixes their rounding; iterators would obscure the
// algebra (see the crate docs).
#![allow(clippy::indexing_slicing)]

use ndarray::{Array2, ArrayView1, ArrayView2};

use crate::error::{RbfError, Result, check_finite};

/// Width `b` of a unit whose output is 0.5 at distance `spread`: `b = √(ln 2) / spread` (MATLAB's `newrb`).
///
/// # Errors
/// [`RbfError::InvalidSpread`] when `spread` is not finite and > 0, or so small (below about 4.6e-309) that the
/// width overflows to infinity: a unit of infinite width gives `0 · ∞ = NaN` at its own centre (issue 14).
pub fn width_from_spread(spread: f64) -> Result<f64> {
    // newrb writes sqrt(-log(.5)); -ln(0.5) and ln(2) are the same double.
    let width = std::f64::consts::LN_2.sqrt() / spread;
    if spread.is_finite() && spread > 0.0 && width.is_finite() {
        Ok(width)
    } else {
        Err(RbfError::InvalidSpread { spread })
    }
}

/// Checks a Gaussian width `b` given directly: finite and > 0 (a zero width makes every unit 1 everywhere, a
/// negative one is no width, and NaN or ∞ give NaN activations).
fn check_width(width: f64) -> Result<()> {
    if width.is_finite() && width > 0.0 {
        Ok(())
    } else {
        Err(RbfError::InvalidWidth { width })
    }
}

/// Number of independent accumulators: enough for LLVM to keep two AVX registers busy, and a fixed
/// summation order, so results do not depend on the target's vector width.
const LANES: usize = 8;

/// The data's scale, for spreads given relative to it: the median of the Euclidean distances between the rows
/// of `x` (samples × features). At most `cap` rows are used, every ⌈n / cap⌉-th, so the cost stays
/// `O(cap² · features)` however many samples there are. `None` when fewer than two rows are used or the
/// median is 0 (the rows are mostly alike): there is no scale to take.
pub fn median_pairwise_distance(x: ArrayView2<'_, f64>, cap: usize) -> Option<f64> {
    let n = x.nrows();
    let step = n.div_ceil(cap.max(2)).max(1);
    let rows: Vec<usize> = (0..n).step_by(step).collect();
    let mut d = Vec::with_capacity(rows.len() * rows.len() / 2);
    for (a, &i) in rows.iter().enumerate() {
        for &j in &rows[a + 1..] {
            let s: f64 = x
                .row(i)
                .iter()
                .zip(x.row(j))
                .map(|(p, q)| (p - q) * (p - q))
                .sum();
            d.push(s.sqrt());
        }
    }
    if d.is_empty() {
        return None;
    }
    d.sort_by(f64::total_cmp);
    let m = d[d.len() / 2];
    (m > 0.0).then_some(m)
}

/// `Σ aᵢ bᵢ`, summed in a fixed blocked order that the compiler vectorises.
///
/// # Panics
/// If the slices differ in length (an internal contract).
#[inline(always)]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let mut acc = [0.0; LANES];
    let (ac, ar) = a.split_at(a.len() - a.len() % LANES);
    let (bc, br) = b.split_at(ac.len());
    for (x, y) in ac.chunks_exact(LANES).zip(bc.chunks_exact(LANES)) {
        // Fixed-size chunks: no bounds checks, so the lanes map onto vector registers.
        if let (Ok(x), Ok(y)) = (<&[f64; LANES]>::try_from(x), <&[f64; LANES]>::try_from(y)) {
            for k in 0..LANES {
                acc[k] += x[k] * y[k];
            }
        }
    }
    let tail: f64 = ar.iter().zip(br).map(|(x, y)| x * y).sum();
    reduce(acc) + tail
}

/// `Σ (aᵢ − bᵢ)²`, in the same fixed blocked order as [`dot`].
///
/// # Panics
/// If the slices differ in length (an internal contract).
#[inline(always)]
pub(crate) fn sq_dist(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let mut acc = [0.0; LANES];
    let (ac, ar) = a.split_at(a.len() - a.len() % LANES);
    let (bc, br) = b.split_at(ac.len());
    for (x, y) in ac.chunks_exact(LANES).zip(bc.chunks_exact(LANES)) {
        if let (Ok(x), Ok(y)) = (<&[f64; LANES]>::try_from(x), <&[f64; LANES]>::try_from(y)) {
            for k in 0..LANES {
                let d = x[k] - y[k];
                acc[k] += d * d;
            }
        }
    }
    let tail: f64 = ar.iter().zip(br).map(|(x, y)| (x - y) * (x - y)).sum();
    reduce(acc) + tail
}

/// The smallest [`sq_dist`] from `x` to the rows of `centres` (row-major, `x.len()` values each), to the bit,
/// or +∞ for no row; or the first one at most `stop` (a negative `stop` never stops the search early).
///
/// A row's sum is abandoned once its running accumulators, reduced, pass the smallest so far: every term is ≥ 0
/// and rounding is monotone, so the full sum could only be larger. A row that is not abandoned is summed by the
/// same operations as [`sq_dist`], so the minimum keeps its bits.
///
/// # Panics
/// If `x` is empty or `centres` is not a whole number of rows of `x.len()` values (an internal contract).
pub(crate) fn min_sq_dist(x: &[f64], centres: &[f64], stop: f64) -> f64 {
    /// Chunks of [`LANES`] values summed between two checks.
    const CHECK: usize = 2;
    let r = x.len();
    assert!(
        r > 0 && centres.len().is_multiple_of(r),
        "centres: whole rows of x's length"
    );
    let split = r - r % LANES;
    let (xc, xr) = x.split_at(split);
    let mut best = f64::INFINITY;
    'rows: for c in centres.chunks_exact(r) {
        let (cc, cr) = c.split_at(split);
        let mut acc = [0.0; LANES];
        for (n, (a, b)) in xc
            .chunks_exact(LANES)
            .zip(cc.chunks_exact(LANES))
            .enumerate()
        {
            if let (Ok(a), Ok(b)) = (<&[f64; LANES]>::try_from(a), <&[f64; LANES]>::try_from(b)) {
                for k in 0..LANES {
                    let d = a[k] - b[k];
                    acc[k] += d * d;
                }
            }
            if n % CHECK == CHECK - 1 && reduce(acc) > best {
                continue 'rows;
            }
        }
        let tail: f64 = xr.iter().zip(cr).map(|(a, b)| (a - b) * (a - b)).sum();
        let d = reduce(acc) + tail;
        if d <= stop {
            return d;
        }
        if d < best {
            best = d;
        }
    }
    best
}

/// Pairwise reduction of the accumulators, always in the same order.
#[inline(always)]
fn reduce(acc: [f64; LANES]) -> f64 {
    ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]))
}

/// The inner products and updates of an OLS sweep over several candidates at once: [`Portable`] everywhere,
/// [`Avx`] where the CPU has AVX. Both give the bits of [`dot`] and [`axpy`], one slice at a time.
pub(crate) trait Kernels {
    /// [`dot`] of `x` with each of `ys`, each summed exactly as [`dot`] sums it (the same bits). The `N` sums
    /// run side by side: a single dot product waits on its own chain of additions, `N` of them overlap.
    ///
    /// # Panics
    /// If a slice of `ys` differs in length from `x` (an internal contract).
    fn dots<const N: usize>(&self, x: &[f64], ys: [&[f64]; N]) -> [f64; N];

    /// For each `i`, `ys[i] ← ys[i] + a[i]·x` (as [`axpy`]) and then `ys[i]·ys[i]` (as [`dot`]: the same bits),
    /// in one pass over each slice, the `N` slices side by side.
    ///
    /// # Panics
    /// If a slice of `ys` differs in length from `x` (an internal contract).
    fn axpy_norms<const N: usize>(&self, ys: [&mut [f64]; N], a: [f64; N], x: &[f64]) -> [f64; N];
}

/// [`Kernels`] in plain Rust, for any target.
pub(crate) struct Portable;

impl Kernels for Portable {
    #[inline(always)]
    fn dots<const N: usize>(&self, x: &[f64], ys: [&[f64]; N]) -> [f64; N] {
        ys.map(|y| dot(x, y))
    }

    #[inline(always)]
    fn axpy_norms<const N: usize>(&self, ys: [&mut [f64]; N], a: [f64; N], x: &[f64]) -> [f64; N] {
        let mut out = [0.0; N];
        for ((o, y), ai) in out.iter_mut().zip(ys).zip(a) {
            axpy(y, ai, x);
            *o = dot(y, y);
        }
        out
    }
}

/// [`Kernels`] on AVX registers: lanes 0-3 of [`dot`]'s accumulators in one register, 4-7 in another, each
/// multiply and add a separate rounding as in the portable code (no FMA). Only [`Avx::detect`] makes one,
/// so its methods run only where the CPU has AVX.
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
pub(crate) struct Avx(());

// The AVX kernels hold the accumulators in two registers of four.
#[cfg(target_arch = "x86_64")]
const _: () = assert!(LANES == 8);

#[cfg(target_arch = "x86_64")]
impl Avx {
    /// `Some` when the CPU supports AVX.
    pub(crate) fn detect() -> Option<Self> {
        std::arch::is_x86_feature_detected!("avx").then_some(Self(()))
    }
}

#[cfg(target_arch = "x86_64")]
impl Kernels for Avx {
    #[inline(always)]
    fn dots<const N: usize>(&self, x: &[f64], ys: [&[f64]; N]) -> [f64; N] {
        // SAFETY: an `Avx` exists only where the CPU supports AVX, the only requirement of `dots_avx`.
        unsafe { dots_avx(x, ys) }
    }

    #[inline(always)]
    fn axpy_norms<const N: usize>(&self, ys: [&mut [f64]; N], a: [f64; N], x: &[f64]) -> [f64; N] {
        // SAFETY: as in `dots`.
        unsafe { axpy_norms_avx(ys, a, x) }
    }
}

/// [`Avx::dots`].
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn dots_avx<const N: usize>(x: &[f64], ys: [&[f64]; N]) -> [f64; N] {
    use std::arch::x86_64::{
        __m256d, _mm256_add_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_setzero_pd, _mm256_storeu_pd,
    };
    let n = x.len();
    assert!(ys.iter().all(|y| y.len() == n));
    let body = n - n % LANES;
    let mut lo: [__m256d; N] = [_mm256_setzero_pd(); N];
    let mut hi: [__m256d; N] = [_mm256_setzero_pd(); N];
    let mut at = 0;
    while at < body {
        // SAFETY: at + LANES ≤ body ≤ n, the length of `x` and of every slice of `ys`.
        unsafe {
            let x0 = _mm256_loadu_pd(x.as_ptr().add(at));
            let x1 = _mm256_loadu_pd(x.as_ptr().add(at + 4));
            for ((l, h), y) in lo.iter_mut().zip(hi.iter_mut()).zip(&ys) {
                let y = y.as_ptr().add(at);
                *l = _mm256_add_pd(*l, _mm256_mul_pd(x0, _mm256_loadu_pd(y)));
                *h = _mm256_add_pd(*h, _mm256_mul_pd(x1, _mm256_loadu_pd(y.add(4))));
            }
        }
        at += LANES;
    }
    let mut out = [0.0; N];
    for (((o, l), h), y) in out.iter_mut().zip(lo).zip(hi).zip(ys) {
        let mut acc = [0.0; LANES];
        // SAFETY: `acc` holds 8 doubles, two registers' worth.
        unsafe {
            _mm256_storeu_pd(acc.as_mut_ptr(), l);
            _mm256_storeu_pd(acc.as_mut_ptr().add(4), h);
        }
        let tail: f64 = x[body..].iter().zip(&y[body..]).map(|(p, q)| p * q).sum();
        *o = reduce(acc) + tail;
    }
    out
}

/// [`Avx::axpy_norms`].
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn axpy_norms_avx<const N: usize>(ys: [&mut [f64]; N], a: [f64; N], x: &[f64]) -> [f64; N] {
    use std::arch::x86_64::{
        __m256d, _mm256_add_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_set1_pd, _mm256_setzero_pd,
        _mm256_storeu_pd,
    };
    let n = x.len();
    assert!(ys.iter().all(|y| y.len() == n));
    let body = n - n % LANES;
    let mut lo: [__m256d; N] = [_mm256_setzero_pd(); N];
    let mut hi: [__m256d; N] = [_mm256_setzero_pd(); N];
    let scale: [__m256d; N] = a.map(|v| _mm256_set1_pd(v));
    let mut ys = ys;
    let mut at = 0;
    while at < body {
        // SAFETY: at + LANES ≤ body ≤ n, the length of `x` and of every slice of `ys`.
        unsafe {
            let x0 = _mm256_loadu_pd(x.as_ptr().add(at));
            let x1 = _mm256_loadu_pd(x.as_ptr().add(at + 4));
            for (((l, h), y), s) in lo
                .iter_mut()
                .zip(hi.iter_mut())
                .zip(ys.iter_mut())
                .zip(&scale)
            {
                let y = y.as_mut_ptr().add(at);
                // y + a·x, as `axpy` rounds it, then its square added to the lane.
                let v0 = _mm256_add_pd(_mm256_loadu_pd(y), _mm256_mul_pd(*s, x0));
                let v1 = _mm256_add_pd(_mm256_loadu_pd(y.add(4)), _mm256_mul_pd(*s, x1));
                _mm256_storeu_pd(y, v0);
                _mm256_storeu_pd(y.add(4), v1);
                *l = _mm256_add_pd(*l, _mm256_mul_pd(v0, v0));
                *h = _mm256_add_pd(*h, _mm256_mul_pd(v1, v1));
            }
        }
        at += LANES;
    }
    let mut out = [0.0; N];
    for ((((o, l), h), y), ai) in out.iter_mut().zip(lo).zip(hi).zip(ys).zip(a) {
        let mut acc = [0.0; LANES];
        // SAFETY: `acc` holds 8 doubles, two registers' worth.
        unsafe {
            _mm256_storeu_pd(acc.as_mut_ptr(), l);
            _mm256_storeu_pd(acc.as_mut_ptr().add(4), h);
        }
        let tail = &mut y[body..];
        axpy(tail, ai, &x[body..]);
        let t: f64 = tail.iter().map(|v| v * v).sum();
        *o = reduce(acc) + t;
    }
    out
}

/// `y ← y + a·x`.
#[inline(always)]
pub(crate) fn axpy(y: &mut [f64], a: f64, x: &[f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += a * xi;
    }
}

/// Neurons whose activations are computed before any is added to the outputs: the distances and
/// exponentials of a group are independent, so they overlap in the pipeline instead of forming one long
/// dependency chain per neuron; 32 doubles stay on the stack.
const GROUP: usize = 32;

/// Outputs accumulated in registers at a time: the running sums of a block never go through memory while
/// the neurons are added, and 16 doubles fill half of the vector registers even without AVX.
const BLOCK: usize = 16;

/// The hidden and output layers of one network on one sample: `y ← bias + Σₖ gaussian(‖x − cₖ‖²)·wₖ`, with
/// `centres` M × R and `weights` M × S row-major, `x` of length R and `y` of length S.
///
/// Each output is summed in neuron order k = 0..M, as repeated [`axpy`] would, so the result is bit for bit
/// that of the plain neuron-by-neuron loop; only the order of independent operations changes.
///
/// On x86-64 CPUs with AVX2 the same code runs compiled for AVX2 (twice the vector width). It has no fused
/// multiply-adds and the same operation order, so both versions give the same bits.
///
/// # Panics
/// If `x` or `y` is empty or the lengths disagree (an internal contract).
pub(crate) fn rbf_forward(
    x: &[f64],
    centres: &[f64],
    weights: &[f64],
    bias: &[f64],
    width: f64,
    y: &mut [f64],
) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2 (checked just above), the only requirement of `rbf_forward_avx2`.
        unsafe { rbf_forward_avx2(x, centres, weights, bias, width, y) };
        return;
    }
    rbf_forward_portable(x, centres, weights, bias, width, y);
}

/// [`rbf_forward_portable`] compiled for AVX2 (but not FMA, which would change the rounding).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn rbf_forward_avx2(
    x: &[f64],
    centres: &[f64],
    weights: &[f64],
    bias: &[f64],
    width: f64,
    y: &mut [f64],
) {
    rbf_forward_portable(x, centres, weights, bias, width, y);
}

/// [`rbf_forward`] for any target; always inlined, so that each caller compiles it for its own features.
#[inline(always)]
pub(crate) fn rbf_forward_portable(
    x: &[f64],
    centres: &[f64],
    weights: &[f64],
    bias: &[f64],
    width: f64,
    y: &mut [f64],
) {
    let (r, s) = (x.len(), y.len());
    assert!(r > 0 && s > 0);
    assert_eq!(centres.len() / r, weights.len() / s);
    y.copy_from_slice(bias);
    let mut a = [0.0; GROUP];
    for (cg, wg) in centres.chunks(GROUP * r).zip(weights.chunks(GROUP * s)) {
        let n = cg.len() / r;
        sq_dists(x, cg, &mut a[..n]);
        gaussian_in_place(&mut a[..n], width);
        accumulate(y, &a[..n], wg);
    }
}

/// `out[k] = ‖x − cₖ‖²` for the rows cₖ of `centres` (len(out) × len(x), row-major).
///
/// Each distance is summed in two groups of four lanes, which map onto two AVX (four SSE) registers without
/// shuffles; the centres are independent, so their sums overlap in the pipeline.
///
/// # Panics
/// If `centres` is not len(out) × len(x) (an internal contract).
#[inline(always)]
pub(crate) fn sq_dists(x: &[f64], centres: &[f64], out: &mut [f64]) {
    let r = x.len();
    assert_eq!(centres.len(), out.len() * r);
    for (c, o) in centres.chunks_exact(r.max(1)).zip(out) {
        *o = sq_dist4(x, c);
    }
}

/// `‖x − c‖²` summed in two groups of four lanes (elements 8i..8i+3 and 8i+4..8i+7), reduced as
/// `((a₀ + a₂) + (a₁ + a₃)) + ((b₀ + b₂) + (b₁ + b₃))`, plus the tail.
#[inline(always)]
fn sq_dist4(x: &[f64], c: &[f64]) -> f64 {
    const W: usize = 4;
    let full = x.len() - x.len() % (2 * W);
    let (mut a, mut b) = ([0.0; W], [0.0; W]);
    for (xb, cb) in x[..full]
        .chunks_exact(2 * W)
        .zip(c[..full].chunks_exact(2 * W))
    {
        if let (Ok(xb), Ok(cb)) = (<&[f64; 2 * W]>::try_from(xb), <&[f64; 2 * W]>::try_from(cb)) {
            for l in 0..W {
                let d = xb[l] - cb[l];
                a[l] += d * d;
                let e = xb[W + l] - cb[W + l];
                b[l] += e * e;
            }
        }
    }
    // Left to itself the vectoriser packs the lanes by the pairs of this final sum, into half-width
    // registers; hiding the accumulators from it keeps each group in one full-width register.
    let (a, b) = std::hint::black_box((a, b));
    let tail: f64 = x[full..]
        .iter()
        .zip(&c[full..])
        .map(|(p, q)| (p - q) * (p - q))
        .sum();
    (((a[0] + a[2]) + (a[1] + a[3])) + ((b[0] + b[2]) + (b[1] + b[3]))) + tail
}

/// Replaces each squared distance `d²` by `exp(−(b·d)²)`, with [`exp_neg`] instead of the C library's `exp`:
/// the loop vectorises, and it makes no call into code of another instruction encoding (see [`exp_neg`]).
#[inline(always)]
pub(crate) fn gaussian_in_place(d2: &mut [f64], width: f64) {
    for v in d2 {
        let n = v.sqrt() * width;
        *v = exp_neg(-(n * n));
    }
}

/// Below this argument [`exp_neg`] returns 0: e^−708 ≈ 3·10⁻³⁰⁸ is the last value kept clear of the
/// subnormal range, whose products are slow on x86 and far below anything an output can resolve.
pub(crate) const EXP_NEG_FLOOR: f64 = -708.0;

/// `eˣ` for `x ≤ 0`, within 2 ulp of the correctly rounded value, and exactly 0 for `x <` [`EXP_NEG_FLOOR`];
/// NaN stays NaN.
///
/// Why not `f64::exp`: the C library's `exp` is AVX-encoded on this class of machine, and once any code in
/// the process (a SIMD linear-algebra kernel, say) leaves the upper vector state dirty, every call from SSE
/// code pays a state transition: prediction measured about 300 ns per call instead of 6. This version is
/// plain arithmetic, the same bits on every platform, and vectorises.
///
/// Method: x = k·ln 2 + r with |r| ≤ ln 2 / 2 (k by the 1.5·2⁵² rounding trick, ln 2 in two parts so that
/// r is exact), eʳ by its Taylor polynomial of degree 13 (truncation below 10⁻¹⁷ relative), times 2ᵏ built
/// from its exponent bits.
#[inline(always)]
pub(crate) fn exp_neg(x: f64) -> f64 {
    const SHIFT: f64 = 6_755_399_441_055_744.0; // 1.5·2⁵²: adding it rounds to an integer, in the low bits
    // ln 2 split as fdlibm does: the high part has 21 trailing zero bits, so k·LN2_HI is exact for |k| < 2²¹.
    const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
    const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
    // 1/j! for j = 13 down to 2.
    const INV_FACT: [f64; 12] = [
        1.0 / 6_227_020_800.0,
        1.0 / 479_001_600.0,
        1.0 / 39_916_800.0,
        1.0 / 3_628_800.0,
        1.0 / 362_880.0,
        1.0 / 40_320.0,
        1.0 / 5_040.0,
        1.0 / 720.0,
        1.0 / 120.0,
        1.0 / 24.0,
        1.0 / 6.0,
        0.5,
    ];
    let xc = if x >= EXP_NEG_FLOOR { x } else { EXP_NEG_FLOOR };
    let t = xc * std::f64::consts::LOG2_E + SHIFT;
    let k = t - SHIFT;
    let r = (xc - k * LN2_HI) - k * LN2_LO;
    let mut p = INV_FACT[0];
    for c in &INV_FACT[1..] {
        p = p * r + c;
    }
    let p = (p * r + 1.0) * r + 1.0;
    // The low 12 bits of t's mantissa hold k (two's complement); shifted into the exponent field and offset
    // by the bias they give 2ᵏ, for k in [−1021, 0].
    let scale = f64::from_bits((t.to_bits() << 52).wrapping_add(1023 << 52));
    let y = p * scale;
    if x >= EXP_NEG_FLOOR {
        y
    } else if x < EXP_NEG_FLOOR {
        0.0
    } else {
        x
    }
}

/// `y ← y + Σₖ aₖ·wₖ` for the rows wₖ of `weights` (len(a) × len(y), row-major), each output summed in
/// order k = 0, 1, …, as repeated [`axpy`] would.
///
/// # Panics
/// If `weights` is not len(a) × len(y) (an internal contract).
#[inline(always)]
pub(crate) fn accumulate(y: &mut [f64], a: &[f64], weights: &[f64]) {
    let s = y.len();
    assert_eq!(weights.len(), a.len() * s);
    let wide = s - s % BLOCK;
    let narrow = s - s % 4;
    accumulate_blocks::<BLOCK>(y, 0, wide, a, weights);
    accumulate_blocks::<4>(y, wide, narrow, a, weights);
    for (k, &ak) in a.iter().enumerate() {
        axpy(&mut y[narrow..], ak, &weights[k * s + narrow..(k + 1) * s]);
    }
}

/// [`accumulate`] on outputs `from..to` (a multiple of `B`), `B` running sums at a time in registers.
#[inline(always)]
fn accumulate_blocks<const B: usize>(
    y: &mut [f64],
    from: usize,
    to: usize,
    a: &[f64],
    weights: &[f64],
) {
    let s = y.len();
    if s == 0 || to > s {
        return;
    }
    for t0 in (from..to).step_by(B) {
        if let Ok(yb) = <&mut [f64; B]>::try_from(&mut y[t0..t0 + B]) {
            let mut acc = *yb;
            for (row, &ak) in weights.chunks_exact(s).zip(a) {
                if let Ok(w) = <&[f64; B]>::try_from(&row[t0..t0 + B]) {
                    for i in 0..B {
                        acc[i] += ak * w[i];
                    }
                }
            }
            *yb = acc;
        }
    }
}

/// Squared distance between two possibly strided vectors.
pub(crate) fn sq_dist_view(a: ArrayView1<'_, f64>, b: ArrayView1<'_, f64>) -> f64 {
    match (a.as_slice(), b.as_slice()) {
        (Some(x), Some(y)) => sq_dist(x, y),
        _ => a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum(),
    }
}

/// The Gaussian design of the training samples `candidates` (rows of `inputs`, Q × R) against every sample:
/// entry `[j, q]` is `exp(−(b·‖x_q − x_{c_j}‖)²)`, one contiguous row per candidate. With every sample a
/// candidate, in order, it is [`gaussian_design`] (computed by it).
///
/// Cost: C·Q·R operations for C candidates.
pub(crate) fn gaussian_design_rows(
    inputs: ArrayView2<'_, f64>,
    candidates: &[usize],
    width: f64,
) -> Array2<f64> {
    let q = inputs.nrows();
    if candidates.len() == q && candidates.iter().enumerate().all(|(i, &c)| i == c) {
        return gaussian_design_checked(inputs, width);
    }
    // Contiguous rows for the distance kernel (borrowed when they already are).
    let x = inputs.as_standard_layout();
    let mut g = Array2::<f64>::zeros((candidates.len(), q));
    for (mut row, &c) in g.rows_mut().into_iter().zip(candidates) {
        let centre = x.row(c);
        for (v, xq) in row.iter_mut().zip(x.rows()) {
            *v = gaussian(sq_dist_view(xq, centre), width);
        }
    }
    g
}

/// The Gaussian design matrix of `inputs` (Q × R, rows = samples) against itself: entry `[j, q]` is
/// `exp(−(b·‖x_q − x_j‖)²)`. Returned with one row per candidate centre `j` (the matrix is symmetric, so it is
/// also one row per sample), rows contiguous: the layout the orthogonal least-squares sweep wants.
///
/// Cost: Q²·R/2 operations (the symmetry halves it).
///
/// # Errors
/// [`RbfError::InvalidWidth`] when `width` is not finite and > 0, and [`RbfError::NonFinite`] naming the first
/// NaN or infinite cell of `inputs` (either would fill the matrix with NaN).
pub fn gaussian_design(inputs: ArrayView2<'_, f64>, width: f64) -> Result<Array2<f64>> {
    check_width(width)?;
    check_finite("inputs", inputs)?;
    Ok(gaussian_design_checked(inputs, width))
}

/// [`gaussian_design`] on a checked width and finite inputs.
fn gaussian_design_checked(inputs: ArrayView2<'_, f64>, width: f64) -> Array2<f64> {
    let q = inputs.nrows();
    let owned;
    let x = if inputs.is_standard_layout() {
        inputs
    } else {
        owned = inputs.as_standard_layout().into_owned();
        owned.view()
    };
    let mut g = Array2::<f64>::zeros((q, q));
    for i in 0..q {
        g[[i, i]] = 1.0;
        let xi = x.row(i);
        for j in 0..i {
            let d2 = sq_dist_view(xi, x.row(j));
            let v = gaussian(d2, width);
            g[[i, j]] = v;
            g[[j, i]] = v;
        }
    }
    g
}

/// `exp(−(b·d)²)` from the squared distance `d²`, computed as MATLAB's `radbas(dist·b)` does.
#[inline]
pub(crate) fn gaussian(d2: f64, width: f64) -> f64 {
    let n = d2.sqrt() * width;
    (-(n * n)).exp()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_median_distance_is_over_evenly_spaced_rows_and_none_without_a_scale() {
        let x = ndarray::array![[0.0, 0.0], [3.0, 4.0], [6.0, 8.0], [0.0, 1.0]];
        // Distances 5, 10, 1, 5, √18, √85; sorted [1, √18, 5, 5, √85, 10], the upper median (index 3) is 5.
        assert_eq!(median_pairwise_distance(x.view(), 10), Some(5.0));
        // A cap of 2 keeps rows 0 and 2: one distance.
        assert_eq!(median_pairwise_distance(x.view(), 2), Some(10.0));
        assert_eq!(
            median_pairwise_distance(x.slice(ndarray::s![..1, ..]), 10),
            None
        );
        assert_eq!(
            median_pairwise_distance(Array2::zeros((5, 3)).view(), 10),
            None
        );
    }

    #[test]
    fn blocked_kernels_agree_with_naive_sums() {
        let a: Vec<f64> = (0..37).map(|i| (i as f64 * 0.37).sin()).collect();
        let b: Vec<f64> = (0..37).map(|i| (i as f64 * 0.11).cos()).collect();
        let naive_dot: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
        let naive_d2: f64 = a.iter().zip(&b).map(|(x, y)| (x - y) * (x - y)).sum();
        assert!((dot(&a, &b) - naive_dot).abs() < 1e-13);
        assert!((sq_dist(&a, &b) - naive_d2).abs() < 1e-13);
        // The pruned nearest row gives the full search's minimum to the bit, whichever row holds it.
        let rows: Vec<f64> = (0..9 * 37).map(|i| (i as f64 * 0.19).cos() * 1.5).collect();
        for nearest in 0..9 {
            let mut rows = rows.clone();
            rows[nearest * 37..(nearest + 1) * 37].copy_from_slice(&b);
            rows[nearest * 37] += 0.25;
            let full = rows
                .chunks_exact(37)
                .map(|c| sq_dist(&a, c))
                .fold(f64::INFINITY, f64::min);
            assert_eq!(min_sq_dist(&a, &rows, -1.0).to_bits(), full.to_bits());
        }
        // Near ties: the nearest row has most of its distance in its first values, so its running sum comes
        // close to the best so far before it ends below it.
        let mut tied = Vec::new();
        for (at, offset) in [(36, 1.0), (0, 0.9), (20, 0.95), (3, 0.91)] {
            let mut row = a.clone();
            row[at] += offset;
            tied.extend(row);
        }
        assert_eq!(min_sq_dist(&a, &tied, -1.0), 0.9 * 0.9);
        // With a stop, the first row within it ends the search: row 0 (about 1.0) before the nearest.
        let first = sq_dist(&a, &tied[..37]);
        assert_eq!(min_sq_dist(&a, &tied, first), first);
        assert_eq!(min_sq_dist(&a, &tied, first * 0.999), 0.9 * 0.9);
        assert_eq!(min_sq_dist(&a, &[], -1.0), f64::INFINITY);
        // Six centres with a tail of one element each.
        let centres: Vec<f64> = (0..6 * 37).map(|i| (i as f64 * 0.23).sin()).collect();
        let mut d2 = [0.0; 6];
        sq_dists(&a, &centres, &mut d2);
        for (d, c) in d2.iter().zip(centres.chunks_exact(37)) {
            let naive: f64 = a.iter().zip(c).map(|(x, y)| (x - y) * (x - y)).sum();
            assert!((d - naive).abs() < 1e-13);
        }
    }

    /// Distance in units in the last place between two positive doubles.
    fn ulps(a: f64, b: f64) -> u64 {
        a.to_bits().abs_diff(b.to_bits())
    }

    #[test]
    fn exp_neg_is_within_two_ulp_of_the_library_exp() {
        let mut worst = 0;
        // A dense sweep of [−708, 0] plus the neighbourhood of 0 and of the reduction's half-way points.
        let sweep = (0..=2_000_000).map(|i| -708.0 * i as f64 / 2e6);
        let small = (0..2000).map(|i| -(i as f64) * 1e-12);
        let halves = (1..1000).flat_map(|k| {
            let h = -(k as f64 + 0.5) * std::f64::consts::LN_2;
            [h, h.next_up(), h.next_down()]
        });
        for x in sweep.chain(small).chain(halves) {
            worst = worst.max(ulps(exp_neg(x), x.exp()));
        }
        assert!(worst <= 2, "worst error {worst} ulp");
    }

    #[test]
    fn exp_neg_edges() {
        assert_eq!(exp_neg(0.0), 1.0);
        assert_eq!(exp_neg(-0.0), 1.0);
        assert!(exp_neg(EXP_NEG_FLOOR) > 0.0 && exp_neg(EXP_NEG_FLOOR).is_normal());
        assert_eq!(exp_neg(EXP_NEG_FLOOR.next_down()), 0.0);
        assert_eq!(exp_neg(-1e300), 0.0);
        assert_eq!(exp_neg(f64::NEG_INFINITY), 0.0);
        assert!(exp_neg(f64::NAN).is_nan());
    }

    #[test]
    fn forward_pass_matches_the_neuron_by_neuron_loop() {
        // 37 neurons (a full group and a partial one), 21 outputs (a full block and a tail).
        let (m, r, s) = (37, 5, 21);
        let f = |i: usize, k: f64| ((i as f64) * k).sin();
        let centres: Vec<f64> = (0..m * r).map(|i| f(i, 0.37)).collect();
        let weights: Vec<f64> = (0..m * s).map(|i| f(i, 0.73)).collect();
        let bias: Vec<f64> = (0..s).map(|i| f(i, 1.3)).collect();
        let x: Vec<f64> = (0..r).map(|i| f(i, 0.91)).collect();
        let width = width_from_spread(1.1).unwrap();
        let mut reference = bias.clone();
        for (c, w) in centres.chunks_exact(r).zip(weights.chunks_exact(s)) {
            let d2: f64 = x.iter().zip(c).map(|(a, b)| (a - b) * (a - b)).sum();
            let a = (-(d2.sqrt() * width).powi(2)).exp();
            reference.iter_mut().zip(w).for_each(|(y, w)| *y += a * w);
        }
        let mut y = vec![0.0; s];
        rbf_forward(&x, &centres, &weights, &bias, width, &mut y);
        let mut portable = vec![0.0; s];
        rbf_forward_portable(&x, &centres, &weights, &bias, width, &mut portable);
        assert_eq!(y, portable, "the AVX2 build must give the same bits");
        let scale: f64 = bias.iter().map(|b| b.abs()).sum::<f64>() + m as f64;
        for (a, b) in y.iter().zip(&reference) {
            assert!((a - b).abs() <= 8.0 * f64::EPSILON * scale, "{a} vs {b}");
        }
    }

    #[test]
    fn unit_gives_half_at_spread() {
        let b = width_from_spread(0.7).unwrap();
        assert!((gaussian(0.49, b) - 0.5).abs() < 1e-15);
        assert_eq!(gaussian(0.0, b), 1.0);
    }

    /// Values over many magnitudes, so that adding them in another order changes the bits.
    fn wild(seed: u64, n: usize) -> Vec<f64> {
        let mut x = seed;
        (0..n)
            .map(|_| {
                x = x
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let u = (x >> 11) as f64 / (1u64 << 53) as f64;
                (u - 0.4) * 10f64.powi((x % 9) as i32 - 4)
            })
            .collect()
    }

    #[test]
    fn the_avx_kernels_give_the_bits_of_dot_and_axpy() {
        let Some(avx) = Avx::detect() else {
            eprintln!("skipped: this CPU has no AVX, so only the portable kernels run here");
            return;
        };
        let mut order_matters = false;
        for n in 0..=37 {
            let x = wild(n as u64, n);
            let ys: Vec<Vec<f64>> = (0..4).map(|k| wild(100 + 7 * k + n as u64, n)).collect();
            let views = [&ys[0][..], &ys[1][..], &ys[2][..], &ys[3][..]];
            let want: Vec<u64> = views.iter().map(|y| dot(&x, y).to_bits()).collect();
            let got = avx.dots(&x, views).map(f64::to_bits);
            assert_eq!(&got[..], &want[..], "dots, n = {n}");
            assert_eq!(
                avx.dots(&x, [views[2]])[0].to_bits(),
                want[2],
                "one dot, n = {n}"
            );
            assert_eq!(Portable.dots(&x, views).map(f64::to_bits), got);
            // A plain running sum is another order: the data must tell them apart somewhere.
            let plain: f64 = x.iter().zip(views[0]).map(|(a, b)| a * b).sum();
            order_matters |= plain.to_bits() != want[0];

            let a = [0.3, -1.7e-3, 2.5e2, -0.0];
            let mut plain_ys = ys.clone();
            let mut want_norms = [0u64; 4];
            for ((y, &ak), w) in plain_ys.iter_mut().zip(&a).zip(&mut want_norms) {
                axpy(y, ak, &x);
                *w = dot(y, y).to_bits();
            }
            let mut avx_ys = ys.clone();
            let [y0, y1, y2, y3] = &mut avx_ys[..] else {
                unreachable!()
            };
            let norms = avx.axpy_norms([&mut y0[..], &mut y1[..], &mut y2[..], &mut y3[..]], a, &x);
            assert_eq!(norms.map(f64::to_bits), want_norms, "norms, n = {n}");
            for (got, want) in avx_ys.iter().zip(&plain_ys) {
                let got: Vec<u64> = got.iter().map(|v| v.to_bits()).collect();
                let want: Vec<u64> = want.iter().map(|v| v.to_bits()).collect();
                assert_eq!(got, want, "updated slices, n = {n}");
            }
        }
        assert!(
            order_matters,
            "the test data never distinguished summation orders"
        );
    }
}
