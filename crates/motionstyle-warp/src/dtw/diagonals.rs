//! Anti-diagonal dynamic programming for DTW.
//!
//! Cells (i, j) with the same i + j = d do not depend on each other, only on diagonals d − 1 and d − 2, so each
//! diagonal is one vectorisable pass: `D[i] = cost[i] + min(D₋₁[i−1], D₋₁[i], D₋₂[i−1])`. The minimum and the
//! additions are the same operations on the same operands as the row-by-row recurrence, so the values are
//! bit-identical to it. Every stored diagonal has one `+∞` slot on each side, which removes all bounds tests.

use crate::simd::{fmin, multiversion};

/// Cells of each anti-diagonal (i = target frame, j = sample frame), optionally within a Sakoe-Chiba band.
#[derive(Debug, Clone, Default)]
pub(crate) struct Diagonals {
    pub n: usize,
    pub m: usize,
    /// First and last i on diagonal d.
    pub lo: Vec<usize>,
    pub hi: Vec<usize>,
    /// Start of diagonal d in a padded layout (slot 0 is the left pad).
    pub off: Vec<usize>,
    /// `off[d] + 1 − lo[d]`: cell (i, d − i) sits at `base[d] + i`.
    pub base: Vec<usize>,
    /// Length of the padded layout.
    pub len: usize,
}

impl Diagonals {
    /// Fills the geometry for an `n × m` grid; false when the band leaves some diagonal empty (the ends cannot
    /// be joined).
    pub fn plan(&mut self, n: usize, m: usize, band: Option<usize>) -> bool {
        self.n = n;
        self.m = m;
        self.lo.clear();
        self.hi.clear();
        self.off.clear();
        self.base.clear();
        let mut total = 0;
        for d in 0..n + m - 1 {
            let mut lo = d.saturating_sub(m - 1);
            let mut hi = d.min(n - 1);
            if let Some(b) = band {
                // |i − j| ≤ b with j = d − i  ⇔  (d − b)/2 ≤ i ≤ (d + b)/2.
                lo = lo.max((d.saturating_sub(b)).div_ceil(2));
                // A band wider than the matrix (even usize::MAX) is no band: saturate, never wrap.
                hi = hi.min(d.saturating_add(b) / 2);
            }
            if lo > hi {
                return false;
            }
            self.lo.push(lo);
            self.hi.push(hi);
            self.off.push(total);
            // off[d] ≥ 3·d ≥ lo[d]: no underflow.
            self.base.push(total + 1 - lo);
            total += hi - lo + 3;
        }
        self.len = total;
        true
    }

    /// Sizes `buf` for the layout and sets its pads to `+∞` (the cells are left to be written).
    pub fn reset(&self, buf: &mut Vec<f64>) {
        buf.resize(self.len, f64::INFINITY);
        for (d, &off) in self.off.iter().enumerate() {
            buf[off] = f64::INFINITY;
            buf[off + self.hi[d] - self.lo[d] + 2] = f64::INFINITY;
        }
    }

    /// Number of DP cells.
    pub fn cells(&self) -> usize {
        self.lo.iter().zip(&self.hi).map(|(l, h)| h - l + 1).sum()
    }

    /// Position of cell (i, j) in the padded layout.
    #[inline(always)]
    pub fn index(&self, i: usize, j: usize) -> usize {
        self.base[i + j] + i
    }
}

/// One diagonal: `out[k] = cost(k) + min(up[k], left[k], diag[k])`.
#[inline(always)]
fn step(out: &mut [f64], up: &[f64], left: &[f64], diag: &[f64]) {
    // An index loop over slices of one length: no bounds tests, and the vectoriser interleaves it (a zip chain
    // gets one vector per iteration).
    let len = out.len();
    let (up, left, diag) = (&up[..len], &left[..len], &diag[..len]);
    for k in 0..len {
        out[k] += fmin(fmin(up[k], left[k]), diag[k]);
    }
}

multiversion! {
    /// Runs the DP in place over a padded layout that holds the local costs; on return it holds the
    /// accumulated costs. Pads must be `+∞`.
    pub(crate) fn accumulate_in_place(buf: &mut [f64], g: &Diagonals) = accumulate_body;
}

#[inline(always)]
fn accumulate_body<const FMA: bool>(buf: &mut [f64], g: &Diagonals) {
    for d in 1..g.lo.len() {
        let (lo, hi) = (g.lo[d], g.hi[d]);
        let len = hi - lo + 1;
        let (before, cur) = buf.split_at_mut(g.off[d]);
        let out = &mut cur[1..=len];
        let (lo1, o1) = (g.lo[d - 1], g.off[d - 1]);
        // Slot of i − 1 on diagonal d − 1 is o1 + 1 + (i − 1 − lo1) = o1 + i − lo1.
        let up = &before[o1 + lo - lo1..o1 + lo - lo1 + len];
        let left = &before[o1 + lo - lo1 + 1..o1 + lo - lo1 + 1 + len];
        if d >= 2 {
            let (lo2, o2) = (g.lo[d - 2], g.off[d - 2]);
            let diag = &before[o2 + lo - lo2..o2 + lo - lo2 + len];
            step(out, up, left, diag);
        } else {
            // Diagonal 1 has no diagonal predecessor: (−1, −1) is outside the grid.
            for (k, o) in out.iter_mut().enumerate() {
                *o += fmin(up[k], left[k]);
            }
        }
    }
}

multiversion! {
    /// 1-D distance without a path: three rolling diagonals, costs `(x[i] − y[j])²` computed on the fly from
    /// `y_rev` (y reversed, so that j = d − i runs forward). `bufs` holds 3 buffers of at least n + 2 values.
    /// Returns the accumulated cost at (n − 1, m − 1).
    pub(crate) fn rolling_1d(x: &[f64], y_rev: &[f64], g: &Diagonals, bufs: &mut [Vec<f64>; 3]) -> f64 = rolling_body;
}

#[inline(always)]
fn rolling_body<const FMA: bool>(
    x: &[f64],
    y_rev: &[f64],
    g: &Diagonals,
    bufs: &mut [Vec<f64>; 3],
) -> f64 {
    let m = g.m;
    for b in bufs.iter_mut() {
        b.fill(f64::INFINITY);
    }
    let d0 = x[0] - y_rev[m - 1];
    bufs[0][1] = d0 * d0;
    for d in 1..g.lo.len() {
        let (lo, hi) = (g.lo[d], g.hi[d]);
        let len = hi - lo + 1;
        let lo1 = g.lo[d - 1];
        let [b0, b1, b2] = bufs;
        // Rotation by index: diagonal d lives in bufs[d % 3].
        let (cur, prev, prev2) = match d % 3 {
            0 => (b0, &*b2, &*b1),
            1 => (b1, &*b0, &*b2),
            _ => (b2, &*b1, &*b0),
        };
        let up = &prev[lo - lo1..lo - lo1 + len];
        let left = &prev[lo - lo1 + 1..lo - lo1 + 1 + len];
        let xs = &x[lo..=hi];
        // j = d − i ⇒ y[j] = y_rev[m − 1 − d + i].
        let ys = &y_rev[m - 1 + lo - d..m - 1 + lo - d + len];
        let out = &mut cur[1..=len];
        if d >= 2 {
            let lo2 = g.lo[d - 2];
            let diag = &prev2[lo - lo2..lo - lo2 + len];
            // Index loop, as in `step`.
            let (diag, xs, ys) = (&diag[..len], &xs[..len], &ys[..len]);
            for k in 0..len {
                let e = xs[k] - ys[k];
                out[k] = e * e + fmin(fmin(up[k], left[k]), diag[k]);
            }
        } else {
            for (((o, &u), &l), (&a, &b)) in out.iter_mut().zip(up).zip(left).zip(xs.iter().zip(ys))
            {
                let e = a - b;
                *o = e * e + fmin(u, l);
            }
        }
        cur[0] = f64::INFINITY;
        cur[len + 1] = f64::INFINITY;
    }
    let last = g.lo.len() - 1;
    bufs[last % 3][1]
}

/// Walks back from (n − 1, m − 1) over accumulated costs in the padded layout: at each cell the predecessor with
/// the smallest value, preferring the diagonal step, then (i − 1, j), then (i, j − 1), as dtaidistance does.
pub(crate) fn backtrack(buf: &[f64], g: &Diagonals, path: &mut Vec<(usize, usize)>) {
    path.clear();
    let (mut i, mut j) = (g.n - 1, g.m - 1);
    path.push((i, j));
    let value = |i: usize, j: usize| -> f64 {
        let d = i + j;
        if i < g.lo[d] || i > g.hi[d] {
            f64::INFINITY
        } else {
            buf[g.index(i, j)]
        }
    };
    while i > 0 || j > 0 {
        if i == 0 {
            j -= 1;
        } else if j == 0 {
            i -= 1;
        } else {
            let (dg, up, left) = (value(i - 1, j - 1), value(i - 1, j), value(i, j - 1));
            if dg <= up && dg <= left {
                i -= 1;
                j -= 1;
            } else if up <= left {
                i -= 1;
            } else {
                j -= 1;
            }
        }
        path.push((i, j));
    }
    path.reverse();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn band_geometry() {
        let mut g = Diagonals::default();
        assert!(g.plan(5, 5, Some(1)));
        assert_eq!(g.cells(), 5 + 4 + 4);
        assert!(!g.plan(5, 9, Some(2)));
        assert!(g.plan(4, 7, None));
        assert_eq!(g.cells(), 28);
    }
}
