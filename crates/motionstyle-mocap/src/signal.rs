//! Small numeric helpers on 1-D signals and samples, shared by the crates above so that each exists once: the
//! smoothstep ramp, the centred moving average, and the linearly interpolated quantile.
//!
//! ```
//! use motionstyle_mocap::signal::{moving_average, quantile, smoothstep};
//!
//! assert_eq!(smoothstep(0.5), 0.5);
//! assert_eq!(moving_average(&[0.0, 3.0, 6.0], 1), [1.5, 3.0, 4.5]);
//! assert_eq!(quantile(&mut [4.0, 1.0, 3.0, 2.0], 0.5), 2.5);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

/// The smoothstep ramp 3x² − 2x³ of `x` clamped to [0, 1]: 0 at 0, 1 at 1, flat at both ends.
pub fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// Centred moving average of `x` over `2·half + 1` samples; the window shrinks at the ends instead of padding.
/// `half = 0` (or no sample) gives `x` back unchanged.
pub fn moving_average(x: &[f64], half: usize) -> Vec<f64> {
    if half == 0 || x.is_empty() {
        return x.to_vec();
    }
    let mut prefix = Vec::with_capacity(x.len() + 1);
    prefix.push(0.0);
    for v in x {
        prefix.push(prefix.last().copied().unwrap_or(0.0) + v);
    }
    (0..x.len())
        .map(|i| {
            let (a, b) = (i.saturating_sub(half), (i + half + 1).min(x.len()));
            (prefix[b] - prefix[a]) / (b - a) as f64
        })
        .collect()
}

/// The `q`-quantile of `v` (0 ≤ q ≤ 1, clamped), linearly interpolated between order statistics (NumPy's
/// default); NaN for no value. Reorders `v`: the two order statistics are selected (in linear time), not sorted
/// for, and are the elements a sort by [`f64::total_cmp`] would put there.
pub fn quantile(v: &mut [f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let (at, lo, hi) = quantile_place(v.len(), q);
    let (_, low, above) = v.select_nth_unstable_by(lo, f64::total_cmp);
    let low = *low;
    let high = if hi > lo {
        above.iter().copied().min_by(f64::total_cmp).unwrap_or(low)
    } else {
        low
    };
    low + (at - lo as f64) * (high - low)
}

/// [`quantile`] of values already sorted by [`f64::total_cmp`] (a lookup, the same value to the bit); NaN for no
/// value.
pub fn quantile_sorted(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let (at, lo, hi) = quantile_place(sorted.len(), q);
    let (low, high) = (sorted[lo], sorted[hi]);
    low + (at - lo as f64) * (high - low)
}

/// Where the `q`-quantile of `n > 0` values lies: the fractional rank and the two order statistics around it.
fn quantile_place(n: usize, q: f64) -> (f64, usize, usize) {
    let at = q.clamp(0.0, 1.0) * (n - 1) as f64;
    (at, at.floor() as usize, at.ceil() as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smoothstep_ramps_from_zero_to_one_and_is_clamped() {
        assert_eq!(smoothstep(-1.0), 0.0);
        assert_eq!(smoothstep(0.0), 0.0);
        assert_eq!(smoothstep(0.25), 0.15625);
        assert_eq!(smoothstep(1.0), 1.0);
        assert_eq!(smoothstep(2.0), 1.0);
        // Symmetric about the middle.
        for x in [0.1, 0.2, 0.3, 0.4] {
            assert!((smoothstep(x) + smoothstep(1.0 - x) - 1.0).abs() <= 4.0 * f64::EPSILON);
        }
    }

    /// The selected order statistics are a sort's, to the bit: ties, signed zeros, infinities, every q.
    #[test]
    fn quantiles_by_selection_are_the_sorted_ones() {
        let mut state = crate::test_rng::lcg(11);
        let mut next = move || {
            let state = state();
            ((state >> 33) % 7) as f64 - 3.0 + ((state >> 20) % 3) as f64 * 0.25
        };
        for n in [1_usize, 2, 3, 10, 101] {
            let mut v: Vec<f64> = (0..n).map(|_| next()).collect();
            if n > 3 {
                v[1] = -0.0;
                v[2] = 0.0;
                v[3] = f64::INFINITY;
            }
            let mut sorted = v.clone();
            sorted.sort_by(f64::total_cmp);
            for q in [0.0_f64, 0.05, 0.1, 0.25, 0.5, 0.9, 0.95, 1.0, 1.5, -1.0] {
                let at = q.clamp(0.0, 1.0) * (n - 1) as f64;
                let (lo, hi) = (at.floor() as usize, at.ceil() as usize);
                let expected = sorted[lo] + (at - lo as f64) * (sorted[hi] - sorted[lo]);
                let got = quantile(&mut v.clone(), q);
                assert_eq!(got.to_bits(), expected.to_bits(), "n {n}, q {q}");
                let looked_up = quantile_sorted(&sorted, q);
                assert_eq!(
                    looked_up.to_bits(),
                    expected.to_bits(),
                    "sorted, n {n}, q {q}"
                );
            }
        }
        assert!(quantile(&mut [], 0.5).is_nan());
        assert!(quantile_sorted(&[], 0.5).is_nan());
    }

    /// Against the obvious sum over each window.
    #[test]
    fn moving_average_is_the_mean_over_each_cut_window() {
        let x: Vec<f64> = (0..11)
            .map(|i| ((i * 7) % 5) as f64 - 0.3 * i as f64)
            .collect();
        for half in 0..6 {
            let fast = moving_average(&x, half);
            for (i, f) in fast.iter().enumerate() {
                let w = &x[i.saturating_sub(half)..(i + half + 1).min(x.len())];
                let naive = w.iter().sum::<f64>() / w.len() as f64;
                assert!((f - naive).abs() <= 1e-12, "half {half}, sample {i}");
            }
        }
        assert_eq!(moving_average(&x, 0), x);
        assert!(moving_average(&[], 3).is_empty());
    }

    #[test]
    fn quantiles_interpolate_between_order_statistics() {
        let mut v = [5.0, 1.0, 4.0, 2.0, 3.0];
        assert_eq!(quantile(&mut v, 0.0), 1.0);
        assert_eq!(quantile(&mut v, 0.5), 3.0);
        assert_eq!(quantile(&mut v, 0.95), 4.8);
        assert_eq!(quantile(&mut v, 1.0), 5.0);
        assert_eq!(quantile(&mut v, 7.0), 5.0);
        assert!(quantile(&mut [], 0.5).is_nan());
        assert!(quantile_sorted(&[], 0.5).is_nan());
    }
}
