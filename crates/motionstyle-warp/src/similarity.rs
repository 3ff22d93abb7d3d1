//! Similarity of sequences warped onto one reference: the mean over channels of per-channel Pearson
//! correlations, which compares shapes channel by channel where the Pearson correlation of the flattened
//! sequences would be dominated by the constant offsets between channels (the mean posture). The pipeline pairs
//! stylistic with neutral sequences by it (METHOD §6).
//!
//! ```
//! use motionstyle_warp::similarity::{Centred, mean_channel_pearson};
//! use ndarray::array;
//!
//! // Offsets between channels do not matter, only each channel's shape.
//! let a = array![[0.0, 100.0], [1.0, 101.0], [0.0, 100.0]];
//! let b = array![[5.0, -50.0], [6.0, -49.0], [5.0, -50.0]];
//! assert!((mean_channel_pearson(a.view(), b.view()) - 1.0).abs() < 1e-12);
//! // Centring once per sequence gives the same bits.
//! let fast = Centred::new(a.view()).mean_pearson(&Centred::new(b.view()));
//! assert_eq!(fast.to_bits(), mean_channel_pearson(a.view(), b.view()).to_bits());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use ndarray::ArrayView2;

/// Pearson correlation of two equally long series; 0 when either is constant (no shape to compare) or has fewer
/// than two values.
pub fn pearson(a: impl Iterator<Item = f64> + Clone, b: impl Iterator<Item = f64> + Clone) -> f64 {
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

/// A sequence's channels centred by their means, channel by channel, with each channel's sum of squares: what
/// [`mean_channel_pearson`] computes of each sequence, computed once for all the pairs it takes part in. The
/// arithmetic is [`pearson`]'s, in the same order, so [`Centred::mean_pearson`] gives the same bits.
pub struct Centred {
    frames: usize,
    /// Channel-major: channel c's deviations at `c·frames..(c + 1)·frames`.
    deviations: Vec<f64>,
    squares: Vec<f64>,
}

impl Centred {
    /// Centres every channel (column) of `a` (frames × channels).
    pub fn new(a: ArrayView2<'_, f64>) -> Self {
        let (frames, channels) = a.dim();
        let mut deviations = Vec::with_capacity(frames * channels);
        let mut squares = Vec::with_capacity(channels);
        for col in a.columns() {
            let (mut n, mut sum) = (0.0, 0.0);
            for &x in col {
                n += 1.0;
                sum += x;
            }
            let mean = sum / n;
            let mut ss = 0.0;
            for &x in col {
                let d = x - mean;
                ss += d * d;
                deviations.push(d);
            }
            squares.push(ss);
        }
        Self {
            frames,
            deviations,
            squares,
        }
    }

    /// [`mean_channel_pearson`] of the two sequences, to the bit.
    ///
    /// # Panics
    /// If `other` has fewer frames or channels than `self` (both should come from sequences of one shape).
    pub fn mean_pearson(&self, other: &Centred) -> f64 {
        let channels = self.squares.len();
        if channels == 0 {
            return 0.0;
        }
        let m = self.frames;
        let mut total = 0.0;
        for c in 0..channels {
            if m < 2 {
                continue;
            }
            let (a, b) = (
                &self.deviations[c * m..(c + 1) * m],
                &other.deviations[c * m..(c + 1) * m],
            );
            let sab: f64 = a.iter().zip(b).fold(0.0, |s, (x, y)| s + x * y);
            let den = (self.squares[c] * other.squares[c]).sqrt();
            total += if den > 0.0 && den.is_finite() {
                sab / den
            } else {
                0.0
            };
        }
        total / channels as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::array;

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

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig {
            cases: 64, rng_seed: proptest::test_runner::RngSeed::Fixed(11), ..Default::default()
        })]
        /// The centred-once similarity is `mean_channel_pearson` to the bit (constant channels included).
        #[test]
        fn centred_pearson_is_mean_channel_pearson_to_the_bit(
            a in proptest::collection::vec(-5.0f64..5.0, 24),
            b in proptest::collection::vec(-5.0f64..5.0, 24),
            constant in 0usize..4,
        ) {
            let mut a = ndarray::Array2::from_shape_vec((6, 4), a).unwrap();
            let b = ndarray::Array2::from_shape_vec((6, 4), b).unwrap();
            a.column_mut(constant).fill(1.5);
            let want = mean_channel_pearson(a.view(), b.view());
            let got = Centred::new(a.view()).mean_pearson(&Centred::new(b.view()));
            proptest::prop_assert_eq!(got.to_bits(), want.to_bits());
        }
    }
}
