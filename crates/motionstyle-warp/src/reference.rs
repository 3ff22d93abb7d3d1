//! Reference selection (Skov et al. 2006, `ref_select` option 5; paper §5.1, METHOD §2).
//!
//! Each sequence is unfolded frame by frame into one vector (sequences of different lengths are first resampled
//! linearly to the median length); `R[a][b] = Pearson(a, b)²`, `R[a][a] = 1`, `score[a] = Π_b R[a][b]`, summed
//! in logarithms so that large data sets do not underflow; the reference is the argmax, the first on ties. Cost:
//! `k²/2` dot products of length `frames × channels` for `k` sequences.

use ndarray::ArrayView2;

use crate::error::{Result, WarpError, check_matrix};
use crate::map::Warp;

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
    let k = unit.len();
    let mut log_scores = vec![0.0; k];
    for a in 0..k {
        for b in a + 1..k {
            let r: f64 = unit[a].iter().zip(&unit[b]).map(|(x, y)| x * y).sum();
            let r2 = if r.is_finite() { r * r } else { 0.0 };
            log_scores[a] += r2.ln();
            log_scores[b] += r2.ln();
        }
    }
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

    #[test]
    fn empty_set_is_an_error() {
        assert_eq!(select_reference(&[]), Err(WarpError::NoSequences));
    }
}
