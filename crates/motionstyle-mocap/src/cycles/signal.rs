//! Small 1-D signal tools for cycle detection: smoothing, percentiles, runs of a mask, period and peaks.

/// Centred moving average over `2·half + 1` samples; the window shrinks at the ends instead of padding
/// ([`crate::signal::moving_average`]).
pub(super) fn smooth(x: &[f64], half: usize) -> Vec<f64> {
    crate::signal::moving_average(x, half)
}

/// Central-difference rate of change per second (one-sided at the ends); `x` holds one point per frame.
pub(super) fn speed(points: &[[f64; 2]], fps: f64) -> Vec<f64> {
    let n = points.len();
    (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            if a == b {
                return 0.0;
            }
            let d = [points[b][0] - points[a][0], points[b][1] - points[a][1]];
            d[0].hypot(d[1]) * fps / (b - a) as f64
        })
        .collect()
}

/// The `q`-quantile (0..=1) with linear interpolation; 0 for an empty slice.
pub(super) fn quantile(x: &[f64], q: f64) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    let mut s = x.to_vec();
    s.sort_by(f64::total_cmp);
    let pos = q.clamp(0.0, 1.0) * (s.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    s[lo] + (s[hi] - s[lo]) * (pos - lo as f64)
}

/// The median of usize values (the lower middle for an even count is not used: the mean of the two middles).
pub(super) fn median_len(x: &[usize]) -> f64 {
    quantile(&x.iter().map(|&v| v as f64).collect::<Vec<_>>(), 0.5)
}

/// Runs `[start, end)` of `true`, after closing gaps shorter than `min_len` and dropping runs shorter than it.
pub(super) fn runs(mask: &[bool], min_len: usize) -> Vec<(usize, usize)> {
    let mut raw = Vec::new();
    let mut start = None;
    for (i, &m) in mask.iter().chain(std::iter::once(&false)).enumerate() {
        match (m, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                raw.push((s, i));
                start = None;
            }
            _ => {}
        }
    }
    let mut merged: Vec<(usize, usize)> = Vec::with_capacity(raw.len());
    for r in raw {
        match merged.last_mut() {
            Some(last) if r.0 - last.1 < min_len => last.1 = r.1,
            _ => merged.push(r),
        }
    }
    merged.retain(|&(a, b)| b - a >= min_len);
    merged
}

/// The period of `x`: the shortest lag in `lo..=hi` that is a local maximum of the normalised autocorrelation
/// and comes within 10 % of its largest value there (multiples of the period correlate as well as the period
/// itself), with that correlation.
pub(super) fn period(x: &[f64], lo: usize, hi: usize) -> Option<(usize, f64)> {
    let n = x.len();
    let mean = x.iter().sum::<f64>() / n.max(1) as f64;
    let c: Vec<f64> = x.iter().map(|v| v - mean).collect();
    let lags: Vec<usize> = (lo.max(1)..=hi.min(n.saturating_sub(2))).collect();
    let r: Vec<f64> = lags
        .iter()
        .map(|&lag| {
            let (a, b) = (&c[..n - lag], &c[lag..]);
            let ab: f64 = a.iter().zip(b).map(|(p, q)| p * q).sum();
            let aa: f64 = a.iter().map(|p| p * p).sum();
            let bb: f64 = b.iter().map(|q| q * q).sum();
            let r = ab / (aa * bb).sqrt();
            if r.is_finite() { r } else { f64::NEG_INFINITY }
        })
        .collect();
    let best = r.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !best.is_finite() {
        return None;
    }
    let is_peak = |i: usize| (i == 0 || r[i] >= r[i - 1]) && (i + 1 == r.len() || r[i] >= r[i + 1]);
    (0..r.len())
        .find(|&i| is_peak(i) && r[i] >= best - 0.1 * best.abs())
        .map(|i| (lags[i], r[i]))
}

/// Local maxima of `x` at least `min_dist` apart, taller ones first, returned in time order; a maximum counts only
/// when it rises above `floor`.
pub(super) fn peaks(x: &[f64], min_dist: usize, floor: f64) -> Vec<usize> {
    let n = x.len();
    let mut cand: Vec<usize> = (1..n.saturating_sub(1))
        .filter(|&i| x[i] > floor && x[i] >= x[i - 1] && x[i] > x[i + 1])
        .collect();
    // Taller first; ties by time so the result does not depend on sort stability.
    cand.sort_by(|&a, &b| x[b].total_cmp(&x[a]).then(a.cmp(&b)));
    let mut kept: Vec<usize> = Vec::new();
    for i in cand {
        if kept.iter().all(|&k| k.abs_diff(i) >= min_dist) {
            kept.push(i);
        }
    }
    kept.sort_unstable();
    kept
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_close_short_gaps_and_drop_short_runs() {
        let m = [
            true, true, false, true, true, true, false, false, false, true, false, true, true, true,
        ];
        // The one-frame gap at 10 closes before the one-frame run at 9 would be dropped.
        assert_eq!(runs(&m, 2), vec![(0, 6), (9, 14)]);
        assert_eq!(runs(&m, 1), vec![(0, 2), (3, 6), (9, 10), (11, 14)]);
    }

    #[test]
    fn period_and_peaks_of_a_sine() {
        let x: Vec<f64> = (0..300)
            .map(|i| (i as f64 * std::f64::consts::TAU / 37.0).sin())
            .collect();
        assert_eq!(period(&x, 10, 80).map(|p| p.0), Some(37));
        let p = peaks(&x, 20, 0.0);
        assert_eq!(p.len(), 8);
        assert!(p.windows(2).all(|w| (36..=38).contains(&(w[1] - w[0]))));
    }

    #[test]
    fn smoothing_keeps_constants_and_quantiles_interpolate() {
        assert_eq!(smooth(&[2.0; 5], 2), vec![2.0; 5]);
        assert_eq!(quantile(&[3.0, 1.0, 2.0, 4.0], 0.5), 2.5);
        assert_eq!(median_len(&[30, 10, 20]), 20.0);
    }
}
