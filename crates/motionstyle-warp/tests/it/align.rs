//! Data-set alignment and the `Warper` trait with a user's own algorithm.

use motionstyle_warp::{Cow, Dtw, Linear, Result, Warp, WarpError, Warper, align, align_to};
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

/// `warp_into` gives the warp `warp` gives, for COW, linear resampling, DTW (the trait's default) and a user's
/// warper through `&mut` and `Box`, one `out` reused across pairs of different lengths.
#[test]
fn warp_into_matches_warp() {
    let target = walk(40, 3, 1);
    let mut out = Warp::identity(1);
    let mut cow = Cow::params(8, 2).split_remainder(true).check().unwrap();
    let mut dtw = Dtw::params().check().unwrap();
    for n in [36, 44, 40, 52] {
        let sample = walk(n, 3, 7);
        let (t, s) = (target.view(), sample.view());
        cow.warp_into(t, s, &mut out).unwrap();
        assert_eq!(out, cow.warp(t, s).unwrap(), "COW, {n} frames");
        Linear.warp_into(t, s, &mut out).unwrap();
        assert_eq!(out, Warp::linear(40, n), "linear, {n} frames");
        dtw.warp_into(t, s, &mut out).unwrap();
        assert_eq!(out, dtw.warp(t, s).unwrap(), "DTW, {n} frames");
        let mut boxed: Box<dyn Warper> = Box::new(Shift(1.5));
        boxed.warp_into(t, s, &mut out).unwrap();
        assert_eq!(out, Shift(1.5).warp(t, s).unwrap(), "boxed, {n} frames");
        through(&mut cow, t, s, &mut out);
        assert_eq!(out, cow.warp(t, s).unwrap(), "&mut COW, {n} frames");
    }
}

/// `warp_into` through a generic warper (for `&mut W`, the forwarding impl).
fn through<W: Warper>(mut w: W, t: ArrayView2<'_, f64>, s: ArrayView2<'_, f64>, out: &mut Warp) {
    w.warp_into(t, s, out).unwrap();
}

/// A pair COW cannot take is an error from `warp_into` as from `warp`, and leaves `out` a valid warp.
#[test]
fn warp_into_refuses_what_warp_refuses() {
    let target = walk(40, 3, 1);
    let short = walk(5, 3, 2);
    let mut cow = Cow::params(8, 2).split_remainder(true).check().unwrap();
    let mut out = Warp::linear(40, 30);
    let into = cow.warp_into(target.view(), short.view(), &mut out);
    let plain = cow.warp(target.view(), short.view());
    assert_eq!(into.unwrap_err(), plain.unwrap_err());
    Linear
        .warp_into(target.view(), short.view(), &mut out)
        .unwrap();
    assert_eq!(out.apply(short.view()).unwrap().nrows(), 40);
    let one = Array2::<f64>::zeros((1, 3));
    assert!(matches!(
        Linear.warp_into(target.view(), one.view(), &mut out),
        Err(WarpError::TooShort { .. })
    ));
}

/// `set_knots` accepts what `from_knots` accepts and refuses what it refuses, leaving the one-frame identity.
#[test]
fn set_knots_checks_as_from_knots() {
    let mut w = Warp::linear(10, 10);
    w.set_knots(&[0.0, 4.0, 9.0], &[0.0, 6.0, 12.0]).unwrap();
    assert_eq!(
        w,
        Warp::from_knots(vec![0.0, 4.0, 9.0], vec![0.0, 6.0, 12.0]).unwrap()
    );
    let bad = w.set_knots(&[0.0, 0.0], &[0.0, 1.0]);
    assert_eq!(
        bad.unwrap_err(),
        Warp::from_knots(vec![0.0, 0.0], vec![0.0, 1.0]).unwrap_err()
    );
    assert_eq!(w, Warp::identity(1));
    let invalid = |r: Result<()>, why: &str| {
        assert!(
            matches!(&r, Err(WarpError::InvalidWarp { reason }) if reason.contains(why)),
            "{r:?}"
        );
    };
    invalid(w.set_knots(&[0.0, f64::NAN], &[0.0, 1.0]), "finite");
    invalid(w.set_knots(&[], &[]), "non-empty");
}
