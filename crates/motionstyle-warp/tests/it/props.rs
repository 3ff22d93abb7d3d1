//! Invariants, by proptest with a fixed seed.

use motionstyle_warp::{Centering, Cow, Dtw};
use ndarray::Array2;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

use crate::naive;

fn runner(cases: u32) -> TestRunner {
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &[7; 32]))
}

/// A matrix with `n` frames in `frames` and `ch` channels in `channels`.
fn matrix(
    frames: std::ops::Range<usize>,
    channels: std::ops::Range<usize>,
) -> impl Strategy<Value = Array2<f64>> {
    (frames, channels).prop_flat_map(|(n, ch)| {
        prop::collection::vec(-5.0f64..5.0, n * ch)
            .prop_map(move |v| Array2::from_shape_vec((n, ch), v).unwrap())
    })
}

fn pair(
    frames: std::ops::Range<usize>,
    channels: std::ops::Range<usize>,
) -> impl Strategy<Value = (Array2<f64>, Array2<f64>)> {
    (frames.clone(), frames, channels).prop_flat_map(|(n, m, ch)| {
        (
            prop::collection::vec(-5.0f64..5.0, n * ch)
                .prop_map(move |v| Array2::from_shape_vec((n, ch), v).unwrap()),
            prop::collection::vec(-5.0f64..5.0, m * ch)
                .prop_map(move |v| Array2::from_shape_vec((m, ch), v).unwrap()),
        )
    })
}

#[test]
fn dtw_of_a_sequence_with_itself_is_zero() {
    runner(64)
        .run(&matrix(1..60, 1..20), |x| {
            let mut dtw = Dtw::params().check().unwrap();
            prop_assert_eq!(dtw.distance(x.view(), x.view()).unwrap(), 0.0);
            let al = dtw.align(x.view(), x.view()).unwrap();
            prop_assert_eq!(al.path, (0..x.nrows()).map(|i| (i, i)).collect::<Vec<_>>());
            Ok(())
        })
        .unwrap();
}

#[test]
fn dtw_is_symmetric_and_its_path_is_monotone_with_fixed_ends() {
    runner(64)
        .run(&pair(1..50, 1..16), |(a, b)| {
            let mut dtw = Dtw::params().check().unwrap();
            let ab = dtw.align(a.view(), b.view()).unwrap();
            let ba = dtw.distance(b.view(), a.view()).unwrap();
            prop_assert!((ab.distance - ba).abs() <= 1e-12 * ab.distance.max(1.0));
            let p = &ab.path;
            prop_assert_eq!(p[0], (0, 0));
            prop_assert_eq!(*p.last().unwrap(), (a.nrows() - 1, b.nrows() - 1));
            for w in p.windows(2) {
                let (di, dj) = (w[1].0 - w[0].0, w[1].1 - w[0].1);
                prop_assert!(di <= 1 && dj <= 1 && di + dj >= 1);
            }
            // The path's cost is the distance².
            let cost: f64 = p
                .iter()
                .map(|&(i, j)| {
                    a.row(i)
                        .iter()
                        .zip(b.row(j).iter())
                        .map(|(x, y)| (x - y) * (x - y))
                        .sum::<f64>()
                })
                .sum();
            prop_assert!((cost.sqrt() - ab.distance).abs() <= 1e-12 * ab.distance.max(1.0));
            Ok(())
        })
        .unwrap();
}

#[test]
fn full_band_is_full_dtw_and_banded_equals_reference() {
    runner(48)
        .run(&(pair(2..40, 1..12), 0usize..12), |((a, b), band)| {
            let wide = a.nrows().max(b.nrows());
            let full = Dtw::params()
                .check()
                .unwrap()
                .distance(a.view(), b.view())
                .unwrap();
            let banded = Dtw::params()
                .band(Some(wide))
                .check()
                .unwrap()
                .distance(a.view(), b.view())
                .unwrap();
            prop_assert_eq!(full, banded);
            let band = band + a.nrows().abs_diff(b.nrows());
            let got = Dtw::params()
                .band(Some(band))
                .check()
                .unwrap()
                .align(a.view(), b.view())
                .unwrap();
            let (want, _) = naive::dtw(a.view(), b.view(), Some(band));
            prop_assert!((got.distance - want).abs() <= 1e-12 * want.max(1.0));
            prop_assert!(got.distance >= full - 1e-12 * full.max(1.0));
            Ok(())
        })
        .unwrap();
}

#[test]
fn cow_of_a_sequence_onto_itself_is_the_identity() {
    runner(32)
        .run(&(matrix(30..90, 1..10), 1i32..=4), |(x, power)| {
            for centering in [Centering::Global, Centering::PerChannel] {
                let mut cow = Cow::params(10, 2)
                    .power(power)
                    .centering(centering)
                    .check()
                    .unwrap();
                let (fit, warped) = cow.align_and_apply(x.view(), x.view()).unwrap();
                prop_assert_eq!(&fit.sample_boundaries, &fit.target_boundaries);
                prop_assert_eq!(&warped, &x);
            }
            Ok(())
        })
        .unwrap();
}

#[test]
fn cow_dynamic_programming_equals_brute_force_on_tiny_inputs() {
    runner(24)
        .run(&(pair(19..26, 1..4), 1i32..=4), |((t, x), power)| {
            let spec = naive::CowSpec {
                segment: 7,
                slack: 1,
                power,
                centering: Centering::PerChannel,
                split: true,
            };
            let best = naive::cow_brute_force(t.view(), x.view(), &spec);
            let got = Cow::params(7, 1)
                .power(power)
                .split_remainder(true)
                .check()
                .unwrap()
                .align(t.view(), x.view())
                .unwrap();
            prop_assert!(
                (got.benefit - best).abs() <= 1e-12,
                "{} vs {}",
                got.benefit,
                best
            );
            Ok(())
        })
        .unwrap();
}

#[test]
fn per_channel_cow_ignores_a_constant_per_channel() {
    runner(32)
        .run(
            &(
                matrix(40..80, 2..16),
                prop::collection::vec(-100.0f64..100.0, 8),
            ),
            |(both, shift)| {
                // Target and sample: the two halves of the channels.
                let half = both.ncols() / 2;
                let (t, x) = (
                    both.slice(ndarray::s![.., ..half]).to_owned(),
                    both.slice(ndarray::s![.., half..2 * half]).to_owned(),
                );
                let mut cow = Cow::params(9, 2).check().unwrap();
                let plain = cow.align(t.view(), x.view()).unwrap();
                let mut moved = x.clone();
                for (mut col, s) in moved.columns_mut().into_iter().zip(&shift) {
                    col.mapv_inplace(|v| v + s);
                }
                let shifted = cow.align(t.view(), moved.view()).unwrap();
                prop_assert_eq!(plain.sample_boundaries, shifted.sample_boundaries);
                prop_assert!((plain.benefit - shifted.benefit).abs() <= 1e-9);
                Ok(())
            },
        )
        .unwrap();
}
