//! Property tests (fixed seeds): invariants of training and of the vote.

use motionstyle_rbfnn::{RbfNetwork, majority_vote};
use ndarray::Array2;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

fn runner() -> TestRunner {
    let seed = [7u8; 32];
    TestRunner::new_with_rng(
        Config {
            cases: 48,
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &seed),
    )
}

fn problem() -> impl Strategy<Value = (Array2<f64>, Array2<f64>, f64)> {
    (3usize..30, 1usize..4, 1usize..3, 0.2f64..3.0).prop_flat_map(|(q, r, s, spread)| {
        (
            proptest::collection::vec(-2.0f64..2.0, q * r),
            proptest::collection::vec(-5.0f64..5.0, q * s),
            Just((q, r, s, spread)),
        )
            .prop_map(|(xv, yv, (q, r, s, spread))| {
                (
                    Array2::from_shape_vec((q, r), xv).unwrap(),
                    Array2::from_shape_vec((q, s), yv).unwrap(),
                    spread,
                )
            })
    })
}

#[test]
fn training_invariants() {
    runner()
        .run(&problem(), |(x, y, spread)| {
            let net = RbfNetwork::params(spread)
                .goal(1e-3)
                .fit(x.view(), y.view())
                .unwrap();
            let rep = net.report();
            let q = x.nrows();
            // Distinct training rows, as many as neurons, at most one per sample.
            let mut sel = rep.selected.clone();
            sel.sort_unstable();
            sel.dedup();
            prop_assert_eq!(sel.len(), rep.selected.len());
            prop_assert!(rep.selected.iter().all(|&j| j < q));
            prop_assert_eq!(rep.selected.len(), net.n_neurons());
            prop_assert_eq!(rep.mse_after_each_neuron.len(), net.n_neurons());
            // Nested least squares: the MSE never increases.
            let scale = rep.initial_mse.max(1e-300);
            for w in rep.mse_after_each_neuron.windows(2) {
                prop_assert!(w[1] <= w[0] + 1e-9 * scale);
            }
            // Centres are training inputs.
            for (c, &j) in net.centres().rows().into_iter().zip(&rep.selected) {
                prop_assert_eq!(c, x.row(j));
            }
            // Weights stay bounded even where the output layer is rank-deficient.
            prop_assert!(
                net.weights()
                    .iter()
                    .chain(net.bias().iter())
                    .all(|w| w.is_finite())
            );
            // Bit-exact serde round trip.
            let back: RbfNetwork =
                serde_json::from_str(&serde_json::to_string(&net).unwrap()).unwrap();
            prop_assert_eq!(&back, &net);
            Ok(())
        })
        .unwrap();
}

#[test]
fn vote_is_invariant_under_voter_permutation() {
    let strat = (1usize..12, 2usize..5).prop_flat_map(|(v, k)| {
        (
            proptest::collection::vec(prop_oneof![0.0f64..3.0, Just(1.0)], v * k),
            Just((v, k)),
            proptest::collection::vec(any::<u32>(), v),
        )
    });
    runner()
        .run(&strat, |(d, (v, k), keys)| {
            let dist = Array2::from_shape_vec((v, k), d).unwrap();
            let labels: Vec<String> = (0..k).map(|c| format!("s{}", (c * 7) % k)).collect();
            let mut order: Vec<usize> = (0..v).collect();
            order.sort_by_key(|&i| (keys[i], i));
            let perm = Array2::from_shape_fn((v, k), |(i, c)| dist[[order[i], c]]);
            let a = majority_vote(dist.view(), &labels).unwrap();
            let b = majority_vote(perm.view(), &labels).unwrap();
            prop_assert_eq!(&a.votes, &b.votes);
            prop_assert_eq!(a.winner, b.winner);
            prop_assert_eq!(a.votes.iter().sum::<usize>(), v);
            let bits = |s: &[f64]| s.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            prop_assert_eq!(bits(&a.summed_distance), bits(&b.summed_distance));
            // The winner has the most votes.
            prop_assert!(a.votes.iter().all(|&n| n <= a.votes[a.winner]));
            Ok(())
        })
        .unwrap();
}
