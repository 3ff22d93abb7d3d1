//! Reference selection (Skov et al. 2006, `ref_select` option 5; paper §5.1, METHOD §2).
//!
//! Each sequence is unfolded frame by frame into one vector (sequences of different lengths are first resampled
//! linearly to the median length); `R[a][b] = Pearson(a, b)²`, `R[a][a] = 1`, `score[a] = Π_b R[a][b]`, summed
//! in logarithms so that large data sets do not underflow (each sequence's in ascending order, so that its score
//! does not depend on the order of the set); the reference is the argmax, the first on ties. Cost: `k²/2` dot
//! products of length `frames × channels` for `k` sequences, and `k` sorts of `k` terms.

use ndarray::ArrayView2;

use crate::error::{Result, WarpError, check_matrix};
use crate::map::Warp;
use crate::simd::multiversion;

/// The chosen reference and every sequence's score.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceSelection {
    /// Index of the reference among the sequences.
    pub index: usize,
    /// `Π_b R[a][b]` for each sequence (may underflow to 0 for large sets: rank by `log_scores`).
    pub scores: Vec<f64>,
    /// `Σ_b ln R[a][b]` (`−∞` for a sequence uncorrelated with some other one).
    pub log_scores: Vec<f64>,
}

/// Chooses the reference of a data set by global similarity over all channels.
///
/// Every sequence is rows = frames, columns = channels, all with the same channel count.
///
/// # Errors
/// [`WarpError::NoSequences`] for an empty set; empty, one-frame or non-finite sequences; channel counts that
/// differ ([`WarpError::ChannelMismatch`], `target` = the first sequence's).
pub fn select_reference(sequences: &[ArrayView2<'_, f64>]) -> Result<ReferenceSelection> {
    let first = sequences.first().ok_or(WarpError::NoSequences)?;
    for (k, s) in sequences.iter().enumerate() {
        check_matrix(&format!("sequence {k}"), *s, 2)?;
        if s.ncols() != first.ncols() {
            return Err(WarpError::ChannelMismatch {
                target: first.ncols(),
                sample: s.ncols(),
            });
        }
    }
    let mut lengths: Vec<usize> = sequences.iter().map(|s| s.nrows()).collect();
    lengths.sort_unstable();
    let common = lengths[lengths.len() / 2];
    // Centred, unit-norm unfolded vectors: Pearson(a, b) is then their dot product.
    let unit: Vec<Vec<f64>> = sequences
        .iter()
        .map(|s| -> Result<Vec<f64>> {
            let v: Vec<f64> = if s.nrows() == common {
                s.iter().copied().collect()
            } else {
                Warp::linear(common, s.nrows())
                    .apply(*s)?
                    .iter()
                    .copied()
                    .collect()
            };
            Ok(normalise(v))
        })
        .collect::<Result<_>>()?;
    let log_scores = pair_log_scores(&unit);
    let mut index = 0;
    for (a, &l) in log_scores.iter().enumerate() {
        if l > log_scores[index] {
            index = a;
        }
    }
    let scores = log_scores.iter().map(|l| l.exp()).collect();
    Ok(ReferenceSelection {
        index,
        scores,
        log_scores,
    })
}

multiversion! {
    /// `Σ_b ln Pearson(a, b)²` for every unit vector `a` of `unit` (see [`pair_log_scores_body`]).
    fn pair_log_scores(unit: &[Vec<f64>]) -> Vec<f64> = pair_log_scores_body;
}

/// Each dot product in the partial sums of [`crate::simd::dot`] (no fused multiply-adds: the same bits in both
/// copies), `dot(a, b)` and `dot(b, a)` alike; each sequence's terms summed smallest first. A sequence's score is
/// then a function of its similarities alone, not of the order of the set: exact copies of a sequence tie
/// exactly (and the first wins), and a reordered set gives each sequence the same score to the bit.
#[inline(always)]
fn pair_log_scores_body<const FMA: bool>(unit: &[Vec<f64>]) -> Vec<f64> {
    let k = unit.len();
    let mut terms = vec![0.0; k * k];
    for a in 0..k {
        for b in a + 1..k {
            let r = crate::simd::dot(&unit[a], &unit[b]);
            let r2 = if r.is_finite() { r * r } else { 0.0 };
            terms[a * k + b] = r2.ln();
            terms[b * k + a] = r2.ln();
        }
    }
    terms
        .chunks_exact_mut(k.max(1))
        .enumerate()
        .map(|(a, row)| {
            // The sequence's own term (R = 1, ln 1 = 0) is left out, so copies of it see the same terms.
            row.swap(a, k - 1);
            let own = &mut row[..k - 1];
            own.sort_unstable_by(f64::total_cmp);
            own.iter().sum()
        })
        .collect()
}

fn normalise(mut v: Vec<f64>) -> Vec<f64> {
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    v.iter_mut().for_each(|x| *x -= mean);
    let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    // A constant sequence correlates with nothing: NaN here becomes R = 0 above.
    v.iter_mut().for_each(|x| *x /= norm);
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::Array2;

    #[test]
    fn the_most_typical_sequence_wins() {
        let base = Array2::from_shape_fn((20, 2), |(i, c)| ((i as f64) * 0.3 + c as f64).sin());
        let near = &base + &Array2::from_shape_fn((20, 2), |(i, _)| 0.05 * (i as f64 * 1.7).cos());
        let far = Array2::from_shape_fn((20, 2), |(i, c)| ((i as f64) * 0.9 + c as f64).cos());
        let sel = select_reference(&[near.view(), base.view(), far.view(), base.view()]).unwrap();
        assert_eq!(sel.index, 1, "first of the tied, most central sequences");
    }

    /// A reordered set gives every sequence the same score to the bit, so the same sequence wins: here 40
    /// noisy copies of one walk, whose scores differ only in their last digits, in two orders.
    #[test]
    fn the_order_of_the_set_does_not_change_any_score() {
        let base = Array2::from_shape_fn((31, 7), |(i, c)| ((i as f64) * 0.2 + c as f64).sin());
        let set: Vec<Array2<f64>> = (0..40)
            .map(|k| {
                &base
                    + &Array2::from_shape_fn((31, 7), |(i, c)| {
                        1e-3 * ((i * 7 + c) as f64 * (k as f64 + 1.3)).sin()
                    })
            })
            .collect();
        let order: Vec<usize> = (0..40).map(|k| (k * 17 + 5) % 40).collect();
        let views: Vec<_> = set.iter().map(|s| s.view()).collect();
        let shuffled: Vec<_> = order.iter().map(|&k| set[k].view()).collect();
        let (a, b) = (
            select_reference(&views).unwrap(),
            select_reference(&shuffled).unwrap(),
        );
        for (j, &k) in order.iter().enumerate() {
            assert_eq!(
                a.log_scores[k].to_bits(),
                b.log_scores[j].to_bits(),
                "sequence {k}"
            );
        }
        assert_eq!(order[b.index], a.index);
    }

    #[test]
    fn empty_set_is_an_error() {
        assert_eq!(select_reference(&[]), Err(WarpError::NoSequences));
    }
}
