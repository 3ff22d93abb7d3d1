//! Pairing each stylistic training sequence with one neutral sequence (METHOD §6).
//!
//! The pair is the neutral sequence most similar to the stylistic one after both were warped onto the reference,
//! measured by the **mean of per-channel Pearson correlations**. The Pearson correlation of the flattened sequences
//! would be dominated by the mean posture (large constant offsets between channels), so a handful of neutral
//! sequences would be paired with everything; the per-channel mean compares shapes channel by channel.

use ndarray::ArrayView2;

/// Pearson correlation of two equally long slices; 0 when either is constant (no shape to compare).
pub(crate) fn pearson(
    a: impl Iterator<Item = f64> + Clone,
    b: impl Iterator<Item = f64> + Clone,
) -> f64 {
    let (mut n, mut sa, mut sb) = (0.0, 0.0, 0.0);
    for (x, y) in a.clone().zip(b.clone()) {
        n += 1.0;
        sa += x;
        sb += y;
    }
    if n < 2.0 {
        return 0.0;
    }
    let (ma, mb) = (sa / n, sb / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.zip(b) {
        let (dx, dy) = (x - ma, y - mb);
        sab += dx * dy;
        saa += dx * dx;
        sbb += dy * dy;
    }
    let den = (saa * sbb).sqrt();
    if den > 0.0 && den.is_finite() {
        sab / den
    } else {
        0.0
    }
}

/// Mean over channels (columns) of the Pearson correlation between the same channel of `a` and `b`.
///
/// Both matrices are frames × channels of the same shape.
///
/// # Panics
/// If the shapes differ (the caller warps both onto one reference first).
pub fn mean_channel_pearson(a: ArrayView2<'_, f64>, b: ArrayView2<'_, f64>) -> f64 {
    assert_eq!(a.dim(), b.dim(), "mean_channel_pearson needs equal shapes");
    if a.ncols() == 0 {
        return 0.0;
    }
    let total: f64 = a
        .columns()
        .into_iter()
        .zip(b.columns())
        .map(|(ca, cb)| pearson(ca.iter().copied(), cb.iter().copied()))
        .sum();
    total / a.ncols() as f64
}

/// For each stylistic sequence, the index of its most similar neutral sequence.
///
/// `groups` optionally restricts candidates: when `stylistic_group[i]` is `Some(g)` and some neutral sequence has
/// group `Some(g)` (the same actor), only those are considered. Ties go to the lower index, so the result does not
/// depend on anything but the inputs' order.
///
/// # Panics
/// If `neutral` is empty or shapes differ.
pub fn pair_with_neutral(
    stylistic: &[ArrayView2<'_, f64>],
    stylistic_group: &[Option<&str>],
    neutral: &[ArrayView2<'_, f64>],
    neutral_group: &[Option<&str>],
) -> Vec<usize> {
    assert!(
        !neutral.is_empty(),
        "pairing needs at least one neutral sequence"
    );
    stylistic
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let group = stylistic_group.get(i).copied().flatten();
            let same_group =
                group.is_some() && neutral_group.iter().any(|g| g.is_some() && *g == group);
            let mut best = (f64::NEG_INFINITY, usize::MAX);
            for (j, n) in neutral.iter().enumerate() {
                if same_group && neutral_group.get(j).copied().flatten() != group {
                    continue;
                }
                let r = mean_channel_pearson(s.view(), n.view());
                if r > best.0 || best.1 == usize::MAX {
                    best = (r, j);
                }
            }
            best.1
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::{Array2, array};

    #[test]
    fn pearson_of_affine_copy_is_one() {
        let a = [1.0, 3.0, 2.0, 5.0];
        let b: Vec<f64> = a.iter().map(|x| 10.0 - 2.0 * x).collect();
        assert!((pearson(a.iter().copied(), b.iter().copied()) + 1.0).abs() < 1e-12);
        assert_eq!(pearson([1.0, 1.0].into_iter(), [0.0, 2.0].into_iter()), 0.0);
    }

    #[test]
    fn per_channel_mean_ignores_offsets_between_channels() {
        // Channel offsets of 100 would dominate a flattened Pearson; per channel they do not matter.
        let a = array![[0.0, 100.0], [1.0, 101.0], [0.0, 100.0]];
        let b = array![[5.0, -50.0], [6.0, -49.0], [5.0, -50.0]];
        assert!((mean_channel_pearson(a.view(), b.view()) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn pairs_prefer_same_actor_and_break_ties_by_index() {
        let s = array![[0.0], [1.0], [0.0], [-1.0]];
        let n0 = s.clone();
        let n1 = s.clone();
        let n2: Array2<f64> = -&s;
        let st = [s.view()];
        let ns = [n0.view(), n1.view(), n2.view()];
        assert_eq!(
            pair_with_neutral(&st, &[None], &ns, &[None, None, None]),
            vec![0]
        );
        assert_eq!(
            pair_with_neutral(&st, &[Some("b")], &ns, &[Some("a"), Some("b"), Some("b")]),
            vec![1]
        );
        // Only the anti-correlated one shares the actor: it is still chosen.
        assert_eq!(
            pair_with_neutral(&st, &[Some("c")], &ns, &[Some("a"), Some("b"), Some("c")]),
            vec![2]
        );
    }
}
