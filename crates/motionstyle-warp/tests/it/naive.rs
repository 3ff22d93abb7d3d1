//! Slow, obviously correct references: COW written as `cow.m` reads (explicit interpolated segments, two-pass
//! centring), a brute-force COW over every boundary choice, and row-by-row DTW over a full matrix.

use motionstyle_warp::Centering;
use ndarray::{Array2, ArrayView2};

pub struct CowRef {
    pub target_boundaries: Vec<usize>,
    pub sample_boundaries: Vec<usize>,
    pub benefit: f64,
}

pub struct CowSpec {
    pub segment: usize,
    pub slack: usize,
    pub power: i32,
    pub centering: Centering,
    pub split: bool,
}

/// Boundaries of both sequences and the admissible range of each sample boundary.
pub fn bounds(
    spec: &CowSpec,
    n_t: usize,
    n_x: usize,
) -> (Vec<usize>, Vec<usize>, Vec<(usize, usize)>) {
    // cow.m: LenSeg = m - 1 intervals, nSeg = floor((n_T - 1) / LenSeg); in split-remainder mode (Options(3))
    // nSeg = floor((n_T - 1) / m) and each sequence's intervals floor((n - 1) / nSeg).
    let (n_seg, lt, lx) = if spec.split {
        let n_seg = (n_t - 1) / spec.segment;
        (n_seg, (n_t - 1) / n_seg, (n_x - 1) / n_seg)
    } else {
        let n_seg = (n_t - 1) / (spec.segment - 1);
        (n_seg, spec.segment - 1, spec.segment - 1)
    };
    let mut bt: Vec<usize> = (0..n_seg).map(|k| k * lt).collect();
    bt.push(n_t - 1);
    let mut bx: Vec<usize> = (0..n_seg).map(|k| k * lx).collect();
    bx.push(n_x - 1);
    let t = spec.slack;
    let range = bx
        .iter()
        .enumerate()
        .map(|(k, &b)| {
            let reach = t * k.min(n_seg - k);
            (b - reach, b + reach)
        })
        .collect();
    (bt, bx, range)
}

/// Pearson correlation of a target segment and a sample segment resampled onto it, as cow.m computes it.
pub fn segment_corr(
    t: ArrayView2<'_, f64>,
    x: ArrayView2<'_, f64>,
    t0: usize,
    t1: usize,
    x0: usize,
    x1: usize,
    centering: Centering,
) -> f64 {
    let c = t1 - t0;
    let a = x1 - x0;
    let ch = t.ncols();
    let mut ts = Array2::<f64>::zeros((c + 1, ch));
    let mut xs = Array2::<f64>::zeros((c + 1, ch));
    for j in 0..=c {
        let (i, w) = if j == c {
            (a - 1, 1.0)
        } else {
            let pos = (j * a) as f64 / c as f64;
            (pos.floor() as usize, pos - pos.floor())
        };
        for k in 0..ch {
            ts[[j, k]] = t[[t0 + j, k]];
            let (l, r) = (x[[x0 + i, k]], x[[x0 + i + 1, k]]);
            xs[[j, k]] = l + w * (r - l);
        }
    }
    centre(&mut ts, centering);
    centre(&mut xs, centering);
    let dot: f64 = ts.iter().zip(xs.iter()).map(|(p, q)| p * q).sum();
    let nt: f64 = ts.iter().map(|v| v * v).sum::<f64>().sqrt();
    let nx: f64 = xs.iter().map(|v| v * v).sum::<f64>().sqrt();
    let r = dot / (nt * nx);
    if r.is_finite() { r } else { 0.0 }
}

fn centre(m: &mut Array2<f64>, centering: Centering) {
    match centering {
        Centering::Global => {
            let mean = m.mean().unwrap();
            m.mapv_inplace(|v| v - mean);
        }
        Centering::PerChannel => {
            for mut col in m.columns_mut() {
                let mean = col.mean().unwrap();
                col.mapv_inplace(|v| v - mean);
            }
        }
    }
}

/// COW by dynamic programming, literally.
pub fn cow(t: ArrayView2<'_, f64>, x: ArrayView2<'_, f64>, spec: &CowSpec) -> CowRef {
    let (bt, bx, range) = bounds(spec, t.nrows(), x.nrows());
    let n_seg = bt.len() - 1;
    let s = spec.slack as isize;
    let mut value = vec![vec![f64::NEG_INFINITY; x.nrows()]; n_seg + 1];
    let mut back = vec![vec![usize::MAX; x.nrows()]; n_seg + 1];
    value[0][0] = 0.0;
    for k in 0..n_seg {
        let lx = (bx[k + 1] - bx[k]) as isize;
        for end in range[k + 1].0..=range[k + 1].1 {
            for sl in -s..=s {
                let a = (lx + sl) as usize;
                if a > end {
                    continue;
                }
                let p = end - a;
                if p < range[k].0 || p > range[k].1 || value[k][p] == f64::NEG_INFINITY {
                    continue;
                }
                let r = segment_corr(t, x, bt[k], bt[k + 1], p, end, spec.centering);
                let v = value[k][p] + r.powi(spec.power);
                if v > value[k + 1][end] {
                    value[k + 1][end] = v;
                    back[k + 1][end] = p;
                }
            }
        }
    }
    let mut sb = vec![x.nrows() - 1; n_seg + 1];
    for k in (1..=n_seg).rev() {
        sb[k - 1] = back[k][sb[k]];
    }
    CowRef {
        benefit: value[n_seg][x.nrows() - 1],
        target_boundaries: bt,
        sample_boundaries: sb,
    }
}

/// Boundaries, nominal sample boundaries, ranges, target, sample, settings.
type Ctx<'a> = (
    &'a [usize],
    &'a [usize],
    &'a [(usize, usize)],
    ArrayView2<'a, f64>,
    ArrayView2<'a, f64>,
    &'a CowSpec,
);

/// The best Σ rᵖ over every admissible choice of sample boundaries, by enumeration.
pub fn cow_brute_force(t: ArrayView2<'_, f64>, x: ArrayView2<'_, f64>, spec: &CowSpec) -> f64 {
    let (bt, bx, range) = bounds(spec, t.nrows(), x.nrows());
    let n_seg = bt.len() - 1;
    let mut best = f64::NEG_INFINITY;
    let mut chosen = vec![0usize; n_seg + 1];
    chosen[n_seg] = x.nrows() - 1;
    fn rec(k: usize, chosen: &mut Vec<usize>, best: &mut f64, ctx: Ctx<'_>) {
        let (bt, bx, range, t, x, spec) = ctx;
        let n_seg = bt.len() - 1;
        if k == n_seg {
            let ok = (0..n_seg).all(|q| {
                let len = chosen[q + 1] as isize - chosen[q] as isize;
                let nominal = (bx[q + 1] - bx[q]) as isize;
                (len - nominal).abs() <= spec.slack as isize
            });
            if ok {
                let total: f64 = (0..n_seg)
                    .map(|q| {
                        segment_corr(
                            t,
                            x,
                            bt[q],
                            bt[q + 1],
                            chosen[q],
                            chosen[q + 1],
                            spec.centering,
                        )
                        .powi(spec.power)
                    })
                    .sum();
                if total > *best {
                    *best = total;
                }
            }
            return;
        }
        for p in range[k].0..=range[k].1 {
            chosen[k] = p;
            rec(k + 1, chosen, best, ctx);
        }
    }
    rec(1, &mut chosen, &mut best, (&bt, &bx, &range, t, x, spec));
    best
}

/// Row-by-row DTW over the full matrix: distance and path (diagonal preferred on ties, then (i−1, j)).
pub fn dtw(
    a: ArrayView2<'_, f64>,
    b: ArrayView2<'_, f64>,
    band: Option<usize>,
) -> (f64, Vec<(usize, usize)>) {
    let (n, m) = (a.nrows(), b.nrows());
    let inf = f64::INFINITY;
    let mut d = Array2::from_elem((n + 1, m + 1), inf);
    d[[0, 0]] = 0.0;
    for i in 1..=n {
        for j in 1..=m {
            if band.is_some_and(|w| i.abs_diff(j) > w) {
                continue;
            }
            let c: f64 = a
                .row(i - 1)
                .iter()
                .zip(b.row(j - 1).iter())
                .map(|(p, q)| (p - q) * (p - q))
                .sum();
            let best = d[[i - 1, j]].min(d[[i, j - 1]]).min(d[[i - 1, j - 1]]);
            d[[i, j]] = c + best;
        }
    }
    let (mut i, mut j) = (n, m);
    let mut path = vec![(n - 1, m - 1)];
    while i > 1 || j > 1 {
        if i == 1 {
            j -= 1;
        } else if j == 1 {
            i -= 1;
        } else {
            let (g, u, l) = (d[[i - 1, j - 1]], d[[i - 1, j]], d[[i, j - 1]]);
            if g <= u && g <= l {
                i -= 1;
                j -= 1;
            } else if u <= l {
                i -= 1;
            } else {
                j -= 1;
            }
        }
        path.push((i - 1, j - 1));
    }
    path.reverse();
    (d[[n, m]].sqrt(), path)
}
