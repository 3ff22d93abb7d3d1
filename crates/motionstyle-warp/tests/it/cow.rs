//! COW: the fast kernel against the literal reference, brute force, errors, the true remainder.

use motionstyle_warp::{Centering, Cow, WarpError};
use ndarray::Array2;

use crate::naive::{self, CowSpec};

/// Deterministic random walk (splitmix64 → uniform steps), rows = frames.
pub fn walk(n: usize, ch: usize, seed: u64) -> Array2<f64> {
    let mut state = seed;
    let mut next = move || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let mut x = Array2::zeros((n, ch));
    for c in 0..ch {
        let mut v = 10.0 * next();
        for i in 0..n {
            v += next();
            x[[i, c]] = v;
        }
    }
    x
}

fn fast(t: &Array2<f64>, x: &Array2<f64>, spec: &CowSpec) -> motionstyle_warp::CowAlignment {
    Cow::params(spec.segment, spec.slack)
        .power(spec.power)
        .centering(spec.centering)
        .split_remainder(spec.split)
        .check()
        .unwrap()
        .align(t.view(), x.view())
        .unwrap()
}

#[test]
fn fast_kernel_equals_literal_reference() {
    let mut seed = 1;
    for &(nt, nx, ch, seg, slack, split) in &[
        (60, 60, 1, 10, 2, false),
        (80, 80, 5, 12, 3, false),
        (100, 87, 12, 15, 3, true),
        (120, 120, 20, 20, 4, false),
        (45, 61, 9, 8, 1, true),
    ] {
        for power in 1..=4 {
            for centering in [Centering::Global, Centering::PerChannel] {
                seed += 1;
                let (t, x) = (walk(nt, ch, seed), walk(nx, ch, seed + 1000));
                let spec = CowSpec {
                    segment: seg,
                    slack,
                    power,
                    centering,
                    split,
                };
                let want = naive::cow(t.view(), x.view(), &spec);
                let got = fast(&t, &x, &spec);
                assert_eq!(
                    got.sample_boundaries, want.sample_boundaries,
                    "{nt}x{ch} p{power} {centering:?}"
                );
                assert_eq!(got.target_boundaries, want.target_boundaries);
                let tol = 1e-12 * (got.target_boundaries.len() as f64);
                assert!(
                    (got.benefit - want.benefit).abs() <= tol,
                    "{} vs {}",
                    got.benefit,
                    want.benefit
                );
            }
        }
    }
}

/// The benchmarked size (60 channels × 200 frames, segment 20, slack 3: a longer last segment, boundaries moving
/// ±15 frames), and a 3-slack split-remainder pair of unequal lengths, against the literal port.
#[test]
fn benchmark_size_equals_literal_reference() {
    for &(nt, nx, split) in &[(200, 200, false), (200, 183, true)] {
        for centering in [Centering::Global, Centering::PerChannel] {
            let (t, x) = (walk(nt, 60, 41), walk(nx, 60, 42));
            let spec = CowSpec {
                segment: 20,
                slack: 3,
                power: 1,
                centering,
                split,
            };
            let (want, got) = (naive::cow(t.view(), x.view(), &spec), fast(&t, &x, &spec));
            assert_eq!(
                got.sample_boundaries, want.sample_boundaries,
                "{centering:?}"
            );
            assert!(
                (got.benefit - want.benefit).abs() <= 1e-12 * got.target_boundaries.len() as f64,
                "{} vs {}",
                got.benefit,
                want.benefit
            );
        }
    }
}

#[test]
fn dynamic_programming_equals_brute_force() {
    for seed in 0..6 {
        let (t, x) = (walk(25, 2, seed), walk(25, 2, seed + 50));
        for (power, centering) in [
            (1, Centering::Global),
            (2, Centering::PerChannel),
            (3, Centering::PerChannel),
        ] {
            let spec = CowSpec {
                segment: 7,
                slack: 2,
                power,
                centering,
                split: false,
            };
            let best = naive::cow_brute_force(t.view(), x.view(), &spec);
            let got = fast(&t, &x, &spec);
            assert!(
                (got.benefit - best).abs() <= 1e-12,
                "DP {} vs brute force {best}",
                got.benefit
            );
        }
    }
}

/// Issue 3: split-remainder mode uses the true remainder (n_T = 31, n_X = 34, segment 4): the sample's last
/// boundary is its last frame, and the warped output covers the whole sample. Issue 14 item 8: ⌊30/4⌋ = 7
/// segments, as cow.m counts them in this mode.
#[test]
fn split_remainder_uses_the_true_remainder() {
    let (t, x) = (walk(31, 2, 3), walk(34, 2, 4));
    let mut cow = Cow::params(4, 0).split_remainder(true).check().unwrap();
    let (fit, warped) = cow.align_and_apply(t.view(), x.view()).unwrap();
    assert_eq!(fit.target_boundaries.len(), 8);
    assert_eq!(*fit.sample_boundaries.last().unwrap(), 33);
    assert_eq!(
        fit.sample_boundaries[6], 24,
        "the last segment takes 4 + 5 intervals"
    );
    assert_eq!(warped.nrows(), 31);
    assert_eq!(warped.row(30), x.row(33));
}

#[test]
fn typed_errors_for_bad_input() {
    let x = walk(50, 3, 9);
    let mut cow = Cow::params(10, 2).check().unwrap();
    let e = |r: Result<_, WarpError>| r.err().unwrap();
    assert!(matches!(
        Cow::params(5, 2).check().err(),
        Some(WarpError::SlackTooLarge { .. })
    ));
    assert!(matches!(
        Cow::params(10, 2).power(5).check().err(),
        Some(WarpError::InvalidParameter { name: "power", .. })
    ));
    assert!(matches!(
        e(cow.align(x.view(), walk(80, 3, 1).view())),
        WarpError::SegmentCountMismatch { .. }
    ));
    let mut nan = x.clone();
    nan[[4, 1]] = f64::NAN;
    assert!(matches!(
        e(cow.align(x.view(), nan.view())),
        WarpError::NonFinite {
            frame: 4,
            channel: 1,
            ..
        }
    ));
    assert!(matches!(
        e(cow.align(x.view(), Array2::zeros((0, 3)).view())),
        WarpError::Empty { .. }
    ));
    assert!(matches!(
        e(cow.align(x.view(), Array2::zeros((1, 3)).view())),
        WarpError::TooShort { .. }
    ));
    assert!(matches!(
        e(cow.align(x.view(), walk(50, 2, 1).view())),
        WarpError::ChannelMismatch { .. }
    ));
    assert!(matches!(
        e(cow.align(walk(8, 3, 1).view(), x.view())),
        WarpError::SegmentTooLong { .. }
    ));
    let mut split = Cow::params(10, 4).split_remainder(true).check().unwrap();
    // ⌊29/10⌋ = 2 segments over 14 frames of sample: 6 intervals each, not more than slack + 2.
    assert!(matches!(
        e(split.align(walk(30, 3, 1).view(), walk(14, 3, 2).view())),
        WarpError::SlackTooLarge { .. }
    ));
}

#[test]
fn band_limits_the_boundaries() {
    let (t, x) = (walk(100, 3, 11), walk(100, 3, 12));
    let mut free = Cow::params(10, 3).check().unwrap();
    let mut banded = Cow::params(10, 3).band(Some(2)).check().unwrap();
    let f = free.align(t.view(), x.view()).unwrap();
    let b = banded.align(t.view(), x.view()).unwrap();
    for (&s, &tb) in b.sample_boundaries.iter().zip(&b.target_boundaries) {
        assert!(s.abs_diff(tb) <= 2, "boundary {s} vs {tb}");
    }
    assert!(b.benefit <= f.benefit + 1e-12);
}

#[test]
fn reused_plan_gives_the_same_bits() {
    let mut cow = Cow::params(12, 3).check().unwrap();
    let (t, x) = (walk(90, 6, 1), walk(90, 6, 2));
    let first = cow.align(t.view(), x.view()).unwrap();
    let _ = cow
        .align(walk(150, 6, 3).view(), walk(150, 6, 4).view())
        .unwrap();
    let mut again = Default::default();
    cow.align_into(t.view(), x.view(), &mut again).unwrap();
    assert_eq!(first, again);
    // Column-major inputs are read through a row-major copy: the same bits.
    let (tt, xt) = (t.t().to_owned(), x.t().to_owned());
    assert_eq!(cow.align(tt.t(), xt.t()).unwrap(), first);
}

#[test]
fn a_slack_near_usize_max_is_refused_not_overflowed() {
    // Issue 14, item 4: `slack + 2` and `slack + 4` used to overflow.
    for slack in [usize::MAX - 2, usize::MAX] {
        assert_eq!(Cow::min_segment(slack), usize::MAX);
        assert!(matches!(
            Cow::params(10, slack).check().map(|_| ()).unwrap_err(),
            WarpError::SlackTooLarge { slack: s, segment_intervals: 9 } if s == slack
        ));
    }
}
