//! Data-set alignment and the `Warper` trait with a user's own algorithm.

use motionstyle_warp::{Cow, Dtw, Linear, Result, Warp, Warper, align, align_to};
use ndarray::{Array2, ArrayView2};

use crate::cow::walk;

/// A user's warper: shifts the sample by a fixed lag, clamped to the ends.
struct Shift(f64);

impl Warper for Shift {
    fn warp(&mut self, target: ArrayView2<'_, f64>, sample: ArrayView2<'_, f64>) -> Result<Warp> {
        let (n, m) = ((target.nrows() - 1) as f64, (sample.nrows() - 1) as f64);
        Warp::from_knots(
            vec![0.0, n / 2.0, n],
            vec![0.0, (m / 2.0 + self.0).clamp(0.0, m), m],
        )
    }
}

fn data_set() -> Vec<Array2<f64>> {
    let base = walk(60, 5, 42);
    (0..5)
        .map(|k| {
            // Time-stretched copies of one walk: 50..70 frames.
            let len = 50 + 5 * k;
            Warp::linear(len, 60).apply(base.view()).unwrap()
                + walk(len, 5, k as u64).mapv(|v| 0.01 * v)
        })
        .collect()
}

#[test]
fn every_sequence_lands_on_the_reference_time_base() {
    let set = data_set();
    let views: Vec<_> = set.iter().map(|s| s.view()).collect();
    let mut cow = Cow::params(8, 2).split_remainder(true).check().unwrap();
    let out = align(&views, &mut cow).unwrap();
    let r = out.reference.unwrap();
    let frames = set[r].nrows();
    assert!(out.warped.iter().all(|w| w.dim() == (frames, 5)));
    assert_eq!(out.warped[r], set[r], "the reference is left as it is");
    assert!(out.resampled.is_empty());
    // Any warper serves, a user's included.
    for warper in [
        &mut Dtw::params().check().unwrap() as &mut dyn Warper,
        &mut Linear,
        &mut Shift(2.0),
    ] {
        let out = align(&views, warper).unwrap();
        assert!(out.warped.iter().all(|w| w.nrows() == frames));
    }
}

#[test]
fn sequences_cow_cannot_take_are_resampled_and_counted() {
    let mut set = data_set();
    set.push(walk(9, 5, 1)); // too short for a 20-point segment
    let views: Vec<_> = set.iter().map(|s| s.view()).collect();
    let mut cow = Cow::params(20, 2).split_remainder(true).check().unwrap();
    let out = align_to(views[0], &views, &mut cow).unwrap();
    assert_eq!(out.resampled, vec![5]);
    assert_eq!(out.warped[5].nrows(), set[0].nrows());
}
