//! DTW: the anti-diagonal kernels against the row-by-row reference, bands, errors, the warp.

use motionstyle_warp::{Dtw, WarpError};

use crate::cow::walk;
use crate::naive;

#[test]
fn fast_equals_reference_1d_exactly() {
    for &(n, m, band) in &[
        (1, 1, None),
        (1, 7, None),
        (7, 1, None),
        (50, 50, None),
        (64, 37, None),
        (80, 80, Some(5)),
        (90, 70, Some(25)),
        // Long enough for the strips of 512 sample frames, with a last strip of 1 frame and of 276.
        (1500, 1025, None),
        (1, 1300, None),
        (700, 1300, None),
    ] {
        let (a, b) = (walk(n, 1, n as u64), walk(m, 1, 7 + m as u64));
        let mut dtw = Dtw::params().band(band).check().unwrap();
        let (want, path) = naive::dtw(a.view(), b.view(), band);
        // Same operations on the same operands: the same bits.
        assert_eq!(
            dtw.distance(a.view(), b.view()).unwrap(),
            want,
            "{n}x{m} {band:?}"
        );
        let got = dtw.align(a.view(), b.view()).unwrap();
        assert_eq!(got.distance, want);
        assert_eq!(got.path, path);
    }
}

#[test]
fn fast_equals_reference_multichannel() {
    for &(n, m, ch, band) in &[
        (40, 40, 3, None),
        (30, 45, 7, Some(20)),
        (50, 50, 8, None),
        (64, 60, 60, None),
        (70, 70, 33, Some(6)),
    ] {
        let (a, b) = (walk(n, ch, 3 + ch as u64), walk(m, ch, 99 + n as u64));
        let mut dtw = Dtw::params().band(band).check().unwrap();
        let (want, path) = naive::dtw(a.view(), b.view(), band);
        let got = dtw.align(a.view(), b.view()).unwrap();
        assert!(
            ((got.distance - want) / want).abs() <= 1e-12,
            "{n}x{m}x{ch}: {} vs {want}",
            got.distance
        );
        assert_eq!(got.path, path, "{n}x{m}x{ch}");
        assert_eq!(dtw.distance(a.view(), b.view()).unwrap(), got.distance);
    }
}

/// A plan reused across shapes (its buffers only partly rewritten) gives the bits of a fresh plan.
#[test]
fn reused_plan_equals_a_fresh_one() {
    for band in [None, Some(9)] {
        let mut reused = Dtw::params().band(band).check().unwrap();
        for &(n, m, ch) in &[
            (70, 66, 12),
            (40, 43, 12),
            (70, 66, 1),
            (33, 30, 60),
            (80, 80, 5),
        ] {
            let (a, b) = (walk(n, ch, 11 + n as u64), walk(m, ch, 23 + m as u64));
            let mut fresh = Dtw::params().band(band).check().unwrap();
            let want = fresh.align(a.view(), b.view()).unwrap();
            assert_eq!(
                reused.align(a.view(), b.view()).unwrap(),
                want,
                "{n}x{m}x{ch} {band:?}"
            );
            assert_eq!(reused.distance(a.view(), b.view()).unwrap(), want.distance);
            // Column-major inputs are copied to rows first: the same bits.
            let (at, bt) = (a.t().to_owned(), b.t().to_owned());
            assert_eq!(reused.align(at.t(), bt.t()).unwrap(), want);
        }
    }
}

/// The product form of the costs must not lose the 1e-9 accuracy when the sequences are close and far from 0.
#[test]
fn product_costs_keep_their_digits_near_equal_sequences() {
    let a = walk(60, 40, 5).mapv(|v| v + 1e4);
    let b = &a + &walk(60, 40, 6).mapv(|v| 1e-3 * v);
    let mut dtw = Dtw::params().check().unwrap();
    let (want, _) = naive::dtw(a.view(), b.view(), None);
    let got = dtw.distance(a.view(), b.view()).unwrap();
    assert!(((got - want) / want).abs() <= 1e-9, "{got} vs {want}");
    assert_eq!(dtw.distance(a.view(), a.view()).unwrap(), 0.0);
}

#[test]
fn errors() {
    let mut banded = Dtw::params().band(Some(3)).check().unwrap();
    let e = banded
        .distance(walk(20, 2, 1).view(), walk(30, 2, 2).view())
        .unwrap_err();
    assert!(matches!(
        e,
        WarpError::BandTooNarrow {
            band: 3,
            target: 20,
            sample: 30
        }
    ));
    let mut dtw = Dtw::params().check().unwrap();
    assert!(matches!(
        dtw.distance_1d(&[], &[1.0]),
        Err(WarpError::Empty { .. })
    ));
    assert!(matches!(
        dtw.distance_1d(&[f64::INFINITY], &[1.0]),
        Err(WarpError::NonFinite { .. })
    ));
    assert!(matches!(
        dtw.distance(walk(5, 2, 1).view(), walk(5, 3, 1).view()),
        Err(WarpError::ChannelMismatch {
            target: 2,
            sample: 3
        })
    ));
}

#[test]
fn warp_follows_the_path_and_applies_to_other_channels() {
    let a = walk(40, 4, 1);
    // The sample: the target with frames 10..20 held for two frames each (slowed down).
    let rows: Vec<usize> = (0..10)
        .chain((10..20).flat_map(|i| [i, i]))
        .chain(20..40)
        .collect();
    let b = a.select(ndarray::Axis(0), &rows);
    let mut dtw = Dtw::params().check().unwrap();
    let al = dtw.align(a.view(), b.view()).unwrap();
    assert_eq!(al.distance, 0.0);
    let warp = al.warp().unwrap();
    assert_eq!((warp.output_len(), warp.input_len()), (40, 50));
    // Another "channel" of the sample, e.g. its root displacement, follows the same warp.
    let other = b.column(0).to_owned().insert_axis(ndarray::Axis(1));
    let moved = warp.apply(other.view()).unwrap();
    assert_eq!(moved.nrows(), 40);
    // Outside the held frames the warp reads the sample exactly where the target is.
    for i in (0..10).chain(20..40) {
        assert_eq!(moved[[i, 0]], a[[i, 0]], "frame {i}");
    }
    let inv = warp.inverse();
    assert_eq!((inv.output_len(), inv.input_len()), (50, 40));
}

#[test]
fn a_band_wider_than_the_grid_even_usize_max_is_no_band() {
    // Issue 14, item 4: `d + band` used to wrap for a band near usize::MAX.
    let t = walk(60, 1, 3);
    let x = walk(45, 1, 7);
    let free = Dtw::params()
        .check()
        .unwrap()
        .distance(t.view(), x.view())
        .unwrap();
    for band in [60, 1000, usize::MAX - 1, usize::MAX] {
        let banded = Dtw::params()
            .band(Some(band))
            .check()
            .unwrap()
            .distance(t.view(), x.view())
            .unwrap();
        assert_eq!(banded.to_bits(), free.to_bits(), "band {band}");
    }
}
