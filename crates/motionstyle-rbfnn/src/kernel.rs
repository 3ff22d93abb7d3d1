//! Gaussian units and the small dense kernels (dot products, squared distances) under training and prediction.

use ndarray::{Array2, ArrayView1, ArrayView2};

/// Width `b` of a unit whose output is 0.5 at distance `spread`: `b = √(ln 2) / spread` (MATLAB's `newrb`).
pub fn width_from_spread(spread: f64) -> f64 {
    // newrb writes sqrt(-log(.5)); -ln(0.5) and ln(2) are the same double.
    std::f64::consts::LN_2.sqrt() / spread
}

/// Number of independent accumulators: enough for LLVM to keep two AVX registers busy, and a fixed
/// summation order, so results do not depend on the target's vector width.
const LANES: usize = 8;

/// `Σ aᵢ bᵢ`, summed in a fixed blocked order that the compiler vectorises.
///
/// # Panics
/// If the slices differ in length (an internal contract).
#[inline]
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
#[inline]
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

/// Pairwise reduction of the accumulators, always in the same order.
#[inline]
fn reduce(acc: [f64; LANES]) -> f64 {
    ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]))
}

/// `y ← y + a·x`.
#[inline]
pub(crate) fn axpy(y: &mut [f64], a: f64, x: &[f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += a * xi;
    }
}

/// Squared distance between two possibly strided vectors.
pub(crate) fn sq_dist_view(a: ArrayView1<'_, f64>, b: ArrayView1<'_, f64>) -> f64 {
    match (a.as_slice(), b.as_slice()) {
        (Some(x), Some(y)) => sq_dist(x, y),
        _ => a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum(),
    }
}

/// The Gaussian design matrix of `inputs` (Q × R, rows = samples) against itself: entry `[j, q]` is
/// `exp(−(b·‖x_q − x_j‖)²)`. Returned with one row per candidate centre `j` (the matrix is symmetric, so it is
/// also one row per sample), rows contiguous: the layout the orthogonal least-squares sweep wants.
///
/// Cost: Q²·R/2 operations (the symmetry halves it).
pub fn gaussian_design(inputs: ArrayView2<'_, f64>, width: f64) -> Array2<f64> {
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
    fn blocked_kernels_agree_with_naive_sums() {
        let a: Vec<f64> = (0..37).map(|i| (i as f64 * 0.37).sin()).collect();
        let b: Vec<f64> = (0..37).map(|i| (i as f64 * 0.11).cos()).collect();
        let naive_dot: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
        let naive_d2: f64 = a.iter().zip(&b).map(|(x, y)| (x - y) * (x - y)).sum();
        assert!((dot(&a, &b) - naive_dot).abs() < 1e-13);
        assert!((sq_dist(&a, &b) - naive_d2).abs() < 1e-13);
    }

    #[test]
    fn unit_gives_half_at_spread() {
        let b = width_from_spread(0.7);
        assert!((gaussian(0.49, b) - 0.5).abs() < 1e-15);
        assert_eq!(gaussian(0.0, b), 1.0);
    }
}
