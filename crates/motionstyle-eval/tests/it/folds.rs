//! Invariants of the take-grouped folds (proptest, fixed seed) and of leave-one-out.

use motionstyle_eval::{
    Baseline, EvalError, Fold, FoldSet, GroupFolds, Remainder, confusion_over_folds, leave_one_out,
};
use ndarray::Array2;
use proptest::prelude::*;

use crate::{Noise, runner};

/// Samples of 2-4 classes, each with 2-6 takes of 1-4 cycles, in a shuffled order; returns (labels, groups).
fn dataset() -> impl Strategy<Value = (Vec<usize>, Vec<usize>)> {
    proptest::collection::vec(proptest::collection::vec(1usize..5, 2..7), 2..5).prop_flat_map(
        |classes| {
            let mut labels = Vec::new();
            let mut groups = Vec::new();
            let mut group = 100;
            for (c, takes) in classes.iter().enumerate() {
                for &cycles in takes {
                    labels.extend(std::iter::repeat_n(c * 3, cycles));
                    groups.extend(std::iter::repeat_n(group, cycles));
                    group += 7;
                }
            }
            let n = labels.len();
            (
                Just(labels),
                Just(groups),
                Just(()).prop_perturb(move |_, mut rng| {
                    let mut order: Vec<usize> = (0..n).collect();
                    for i in (1..n).rev() {
                        order.swap(i, rng.random_range(0..=i));
                    }
                    order
                }),
            )
                .prop_map(|(labels, groups, order)| {
                    (
                        order.iter().map(|&i| labels[i]).collect(),
                        order.iter().map(|&i| groups[i]).collect(),
                    )
                })
        },
    )
}

#[test]
fn grouped_folds_never_split_a_take_and_test_every_sample_once() {
    runner(96)
        .run(
            &(dataset(), any::<Option<u64>>()),
            |((labels, groups), seed)| {
                let n = labels.len();
                let split = GroupFolds::params()
                    .seed(seed)
                    .split(&labels, &groups)
                    .unwrap();
                let max_takes = split
                    .classes()
                    .iter()
                    .map(|&c| split.take_order(c).unwrap().len())
                    .max()
                    .unwrap();
                prop_assert_eq!(split.folds().len(), max_takes);
                let mut tested = vec![0usize; n];
                for fold in split.folds() {
                    let mut seen = vec![false; n];
                    for &i in fold.train().iter().chain(fold.test()) {
                        prop_assert!(!seen[i], "sample {} on both sides or twice", i);
                        seen[i] = true;
                    }
                    prop_assert!(seen.iter().all(|&s| s), "a sample is on neither side");
                    for &i in fold.test() {
                        tested[i] += 1;
                        prop_assert!(
                            fold.train().iter().all(|&j| groups[j] != groups[i]),
                            "take {} split",
                            groups[i]
                        );
                    }
                    // At most one take per class is left out, and every class keeps training samples.
                    for &c in split.classes() {
                        let mut takes: Vec<usize> = fold
                            .test()
                            .iter()
                            .filter(|&&i| labels[i] == c)
                            .map(|&i| groups[i])
                            .collect();
                        takes.dedup();
                        prop_assert!(takes.len() <= 1);
                        prop_assert!(fold.train().iter().any(|&i| labels[i] == c));
                    }
                }
                prop_assert!(tested.iter().all(|&t| t == 1), "tested counts {:?}", tested);
                prop_assert_eq!(
                    &GroupFolds::params()
                        .seed(seed)
                        .split(&labels, &groups)
                        .unwrap(),
                    &split
                );
                Ok(())
            },
        )
        .unwrap();
}

#[test]
fn cyclic_remainder_tests_every_class_in_every_fold() {
    runner(64)
        .run(&dataset(), |(labels, groups)| {
            let split = GroupFolds::params()
                .remainder(Remainder::Cycle)
                .split(&labels, &groups)
                .unwrap();
            let mut tested = vec![0usize; labels.len()];
            for fold in split.folds() {
                for &c in split.classes() {
                    prop_assert!(fold.test().iter().any(|&i| labels[i] == c));
                }
                for &i in fold.test() {
                    tested[i] += 1;
                    prop_assert!(fold.train().iter().all(|&j| groups[j] != groups[i]));
                }
            }
            prop_assert!(tested.iter().all(|&t| t >= 1));
            Ok(())
        })
        .unwrap();
}

#[test]
fn leave_one_out_tests_each_sample_alone() {
    let folds = leave_one_out(5).unwrap();
    assert_eq!(folds.len(), 5);
    assert_eq!(folds.iter().len(), 5);
    for (i, f) in folds.iter().enumerate() {
        let f = f.unwrap();
        assert_eq!(f.test(), &[i]);
        assert_eq!(f.train().len(), 4);
        assert!(!f.train().contains(&i));
        assert_eq!(folds.fold(i).unwrap().into_owned(), f);
    }
    assert_eq!(
        folds.fold(5).unwrap_err(),
        EvalError::NoSuchFold { fold: 5, folds: 5 }
    );
}

/// The folds `leave_one_out` returned before issue 14 (all n built at once, n·(n − 1) training indices): the
/// slow reference the computed folds must equal.
fn leave_one_out_materialised(n: usize) -> Vec<Fold> {
    (0..n)
        .map(|i| Fold::leave_out(vec![i], n).unwrap())
        .collect()
}

/// Issue 14: leave-one-out built n² indices up front; its folds are now built one at a time. Same folds, same
/// predictions and the same confusion table to the bit, for every baseline, as the materialised list; and the
/// same out-of-range report when the folds are for more samples than `x` has.
#[test]
fn computed_leave_one_out_gives_the_materialised_results() {
    let mut noise = Noise::new(5);
    let n = 23;
    let labels: Vec<usize> = (0..n).map(|i| i % 3).collect();
    let x = Array2::from_shape_fn((n, 4), |(i, j)| labels[i] as f64 * 0.4 * (j as f64 - 1.5))
        + noise.matrix(n, 4);
    let computed = leave_one_out(n).unwrap();
    let stored = leave_one_out_materialised(n);
    let built: Vec<Fold> = computed.iter().collect::<Result<_, _>>().unwrap();
    assert_eq!(built, stored);
    for baseline in Baseline::ALL {
        let a = baseline
            .cross_validate(x.view(), &labels, &computed)
            .unwrap();
        let b = baseline.cross_validate(x.view(), &labels, &stored).unwrap();
        assert_eq!(a, b, "{}", baseline.name());
        let ta = confusion_over_folds(&labels, &computed, &a).unwrap();
        let tb = confusion_over_folds(&labels, &stored, &b).unwrap();
        assert_eq!(ta, tb, "{}", baseline.name());
        assert_eq!(
            ta.average().unwrap().to_bits(),
            tb.average().unwrap().to_bits()
        );
    }
    // Folds for 23 samples against the first 20, 1 and 0 rows of x.
    for rows in [20, 1, 0] {
        let x = x.slice(ndarray::s![..rows, ..]);
        let a = Baseline::KnnEuclidean.cross_validate(x, &labels[..rows], &computed);
        let b = Baseline::KnnEuclidean.cross_validate(x, &labels[..rows], &stored);
        assert_eq!(a, b, "{rows} rows");
        assert_eq!(
            a.unwrap_err(),
            EvalError::FoldIndexOutOfRange {
                fold: 0,
                index: rows.max(1),
                n_samples: rows,
            }
        );
    }
}

/// Cycles of a take share a take-specific offset: leave-one-cycle-out sees the take in training and is fooled
/// into near-perfect accuracy, grouped folds are not; the two figures must be reported apart.
#[test]
fn grouped_folds_do_not_leak_a_take_into_its_own_training_set() {
    let mut noise = Noise::new(21);
    let (takes, cycles, dim) = (8, 4, 10);
    let take_offsets = noise.matrix(2 * takes, dim);
    let n = 2 * takes * cycles;
    let labels: Vec<usize> = (0..n).map(|i| i / (takes * cycles)).collect();
    let groups: Vec<usize> = (0..n).map(|i| i / cycles).collect();
    // No class signal at all: only take identity and a little cycle noise.
    let x = Array2::from_shape_fn((n, dim), |(i, j)| {
        3.0 * take_offsets[[groups[i], j]] + 0.1 * noise.uniform()
    });
    let score = |folds: &dyn FoldSet| {
        let p = Baseline::KnnEuclidean
            .cross_validate(x.view(), &labels, folds)
            .unwrap();
        confusion_over_folds(&labels, folds, &p)
            .unwrap()
            .average()
            .unwrap()
    };
    let grouped = GroupFolds::params()
        .split(&labels, &groups)
        .unwrap()
        .into_folds();
    assert_eq!(score(&leave_one_out(n).unwrap()), 1.0);
    assert!(
        score(&grouped) < 0.8,
        "grouped accuracy {}",
        score(&grouped)
    );
}
