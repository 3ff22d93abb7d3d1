//! Cross-validation folds as the paper made them (§7): each fold leaves one sequence (take) of each class out,
//! and all the cycles of a take stay on one side; plus plain leave-one-sample-out, whose folds are built one at a
//! time ([`LeaveOneOut`]) so that its memory stays linear in the sample count.

use std::borrow::Cow;

use crate::check::sorted_unique;
use crate::error::{EvalError, Result};

/// One train/test split: sample indices, each list ascending, disjoint.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Fold {
    train: Vec<usize>,
    test: Vec<usize>,
}

impl Fold {
    /// Indices of the training samples, ascending.
    pub fn train(&self) -> &[usize] {
        &self.train
    }

    /// Indices of the test samples, ascending.
    pub fn test(&self) -> &[usize] {
        &self.test
    }

    /// The fold that tests `test` (any order; duplicates are dropped) and trains on the other samples of
    /// `0..n_samples`, for splits made elsewhere.
    ///
    /// # Errors
    /// [`EvalError::FoldIndexOutOfRange`] (reported as fold 0) for an index ≥ `n_samples`, [`EvalError::Empty`]
    /// when nothing, or everything, is tested; [`EvalError::TooLarge`] when the training list cannot be
    /// allocated (`n_samples` near `usize::MAX`).
    pub fn leave_out(mut test: Vec<usize>, n_samples: usize) -> Result<Fold> {
        if let Some(&index) = test.iter().find(|&&i| i >= n_samples) {
            return Err(EvalError::FoldIndexOutOfRange {
                fold: 0,
                index,
                n_samples,
            });
        }
        test.sort_unstable();
        test.dedup();
        if test.is_empty() {
            return Err(EvalError::Empty {
                what: "test samples of a fold",
            });
        }
        if test.len() == n_samples {
            return Err(EvalError::Empty {
                what: "training samples of a fold",
            });
        }
        Fold::from_test(test, n_samples)
    }

    /// The fold testing `test` (ascending, distinct, each < `n_samples`) and training on the rest.
    ///
    /// # Errors
    /// [`EvalError::TooLarge`] when the training list cannot be allocated (`n_samples` near `usize::MAX`).
    fn from_test(test: Vec<usize>, n_samples: usize) -> Result<Fold> {
        let size = n_samples.saturating_sub(test.len());
        let mut train = Vec::new();
        train
            .try_reserve_exact(size)
            .map_err(|_| EvalError::TooLarge {
                what: "training samples of a fold",
                size,
            })?;
        // A merge against the ascending test list.
        let mut tested = test.iter().peekable();
        for i in 0..n_samples {
            if tested.next_if_eq(&&i).is_none() {
                train.push(i);
            }
        }
        Ok(Fold { train, test })
    }
}

/// What a class with fewer takes than the number of folds does in the later folds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Remainder {
    /// Fold k leaves out take k of each class that has more than k takes; a class with fewer takes stays whole in
    /// training there. Every sample is tested exactly once. The default.
    #[default]
    Once,
    /// Fold k leaves out take k mod n_c of class c, so every fold tests every class and the takes of a smaller
    /// class are tested more than once (their predictions then count once per fold).
    Cycle,
}

/// Parameters of take-grouped folds; build with [`GroupFolds::params`].
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct GroupFoldsParams {
    seed: Option<u64>,
    remainder: Remainder,
}

/// Take-grouped folds: fold k tests the k-th take of each class (in ascending take id, or in a seeded shuffled
/// order), so there are as many folds as the largest class has takes (the paper's 15- and 16-fold).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GroupFolds {
    folds: Vec<Fold>,
    classes: Vec<usize>,
    take_order: Vec<Vec<usize>>,
}

impl GroupFolds {
    /// Parameters: no shuffling (takes in ascending id order) and [`Remainder::Once`].
    pub fn params() -> GroupFoldsParams {
        GroupFoldsParams::default()
    }

    /// The folds, in order.
    pub fn folds(&self) -> &[Fold] {
        &self.folds
    }

    /// The distinct classes, ascending.
    pub fn classes(&self) -> &[usize] {
        &self.classes
    }

    /// The order in which `class`'s takes (group ids) are left out: entry k is tested in fold k (or k, k + n_c,
    /// ... under [`Remainder::Cycle`]). `None` for an unknown class.
    pub fn take_order(&self, class: usize) -> Option<&[usize]> {
        let pos = self.classes.binary_search(&class).ok()?;
        self.take_order.get(pos).map(Vec::as_slice)
    }

    /// Consumes the splitter and returns its folds.
    pub fn into_folds(self) -> Vec<Fold> {
        self.folds
    }
}

impl GroupFoldsParams {
    /// Shuffles each class's take order with this seed (deterministic: the same seed gives the same folds on
    /// every platform). Default: `None`, takes in ascending id order.
    pub fn seed(mut self, seed: Option<u64>) -> Self {
        self.seed = seed;
        self
    }

    /// Sets what a class with fewer takes does in the later folds. Default: [`Remainder::Once`].
    pub fn remainder(mut self, remainder: Remainder) -> Self {
        self.remainder = remainder;
        self
    }

    /// Splits samples with class `labels[i]` and take `groups[i]` into folds.
    ///
    /// # Errors
    /// [`EvalError::Empty`], [`EvalError::ShapeMismatch`] (one group per label), [`EvalError::SingleClass`],
    /// [`EvalError::GroupInTwoClasses`] (a take must carry one style), [`EvalError::TooFewGroups`] (a class needs
    /// a second take to train on while one is left out).
    pub fn split(&self, labels: &[usize], groups: &[usize]) -> Result<GroupFolds> {
        if labels.is_empty() {
            return Err(EvalError::Empty { what: "labels" });
        }
        if groups.len() != labels.len() {
            return Err(EvalError::ShapeMismatch {
                what: "groups (one per label)",
                expected: labels.len(),
                got: groups.len(),
            });
        }
        let classes = sorted_unique(labels);
        if classes.len() < 2 {
            return Err(EvalError::SingleClass {
                what: "cross-validation",
                classes: classes.len(),
            });
        }
        let mut pairs: Vec<(usize, usize)> =
            groups.iter().copied().zip(labels.iter().copied()).collect();
        pairs.sort_unstable();
        pairs.dedup();
        if let Some(e) = pairs.windows(2).find_map(|w| match *w {
            [(group, first), (other, second)] if group == other => {
                Some(EvalError::GroupInTwoClasses {
                    group,
                    first,
                    second,
                })
            }
            _ => None,
        }) {
            return Err(e);
        }
        let mut rng = self.seed.map(SplitMix64::new);
        let mut take_order = Vec::with_capacity(classes.len());
        for &class in &classes {
            let mut takes: Vec<usize> =
                pairs.iter().filter(|p| p.1 == class).map(|p| p.0).collect();
            if takes.len() < 2 {
                return Err(EvalError::TooFewGroups {
                    class,
                    groups: takes.len(),
                });
            }
            if let Some(rng) = rng.as_mut() {
                rng.shuffle(&mut takes);
            }
            take_order.push(takes);
        }
        let n_folds = take_order.iter().map(Vec::len).max().unwrap_or(0);
        let folds = (0..n_folds)
            .map(|k| {
                let left_out: Vec<usize> = take_order
                    .iter()
                    .filter_map(|takes| match self.remainder {
                        Remainder::Once => takes.get(k).copied(),
                        // takes.len() ≥ 2, checked above
                        Remainder::Cycle => takes.get(k % takes.len()).copied(),
                    })
                    .collect();
                let test = groups
                    .iter()
                    .enumerate()
                    .filter(|(_, g)| left_out.contains(g))
                    .map(|(i, _)| i)
                    .collect();
                Fold::from_test(test, groups.len())
            })
            .collect::<Result<_>>()?;
        Ok(GroupFolds {
            folds,
            classes,
            take_order,
        })
    }
}

/// A list of folds that [`Baseline::cross_validate`](crate::Baseline::cross_validate) and
/// [`confusion_over_folds`](crate::confusion_over_folds) go through one fold at a time: stored folds (`[Fold]`,
/// `Vec<Fold>`, [`GroupFolds`]) lend theirs, [`LeaveOneOut`] builds each on demand.
pub trait FoldSet: Sync {
    /// Number of folds.
    fn len(&self) -> usize;

    /// Whether there is no fold.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Fold `k`: borrowed when stored, built when computed.
    ///
    /// # Errors
    /// [`EvalError::NoSuchFold`] for `k` ≥ [`len`](Self::len); [`EvalError::TooLarge`] when a built fold's
    /// training list cannot be allocated.
    fn fold(&self, k: usize) -> Result<Cow<'_, Fold>>;

    /// The first fold and sample index (in fold order, each fold's training then test indices) that is
    /// ≥ `n_samples`, if any: what a fold set meant for fewer samples holds.
    fn first_index_at_least(&self, n_samples: usize) -> Option<(usize, usize)>;
}

impl FoldSet for [Fold] {
    fn len(&self) -> usize {
        <[Fold]>::len(self)
    }

    fn fold(&self, k: usize) -> Result<Cow<'_, Fold>> {
        self.get(k).map(Cow::Borrowed).ok_or(EvalError::NoSuchFold {
            fold: k,
            folds: <[Fold]>::len(self),
        })
    }

    fn first_index_at_least(&self, n_samples: usize) -> Option<(usize, usize)> {
        self.iter().enumerate().find_map(|(k, f)| {
            let mut all = f.train().iter().chain(f.test());
            all.find(|&&i| i >= n_samples).map(|&i| (k, i))
        })
    }
}

impl<const N: usize> FoldSet for [Fold; N] {
    fn len(&self) -> usize {
        N
    }

    fn fold(&self, k: usize) -> Result<Cow<'_, Fold>> {
        self.as_slice().fold(k)
    }

    fn first_index_at_least(&self, n_samples: usize) -> Option<(usize, usize)> {
        self.as_slice().first_index_at_least(n_samples)
    }
}

impl FoldSet for Vec<Fold> {
    fn len(&self) -> usize {
        self.as_slice().len()
    }

    fn fold(&self, k: usize) -> Result<Cow<'_, Fold>> {
        self.as_slice().fold(k)
    }

    fn first_index_at_least(&self, n_samples: usize) -> Option<(usize, usize)> {
        self.as_slice().first_index_at_least(n_samples)
    }
}

impl FoldSet for GroupFolds {
    fn len(&self) -> usize {
        self.folds.len()
    }

    fn fold(&self, k: usize) -> Result<Cow<'_, Fold>> {
        self.folds.as_slice().fold(k)
    }

    fn first_index_at_least(&self, n_samples: usize) -> Option<(usize, usize)> {
        self.folds.as_slice().first_index_at_least(n_samples)
    }
}

/// Plain leave-one-sample-out ("leave-one-cycle-out"): fold i tests sample i alone and trains on all others,
/// cycles of the same take included — an optimistic figure, to be labelled as such beside the grouped one.
///
/// The folds are built one at a time when used ([`FoldSet::fold`], [`LeaveOneOut::iter`]): the n folds would
/// hold n · (n − 1) training indices in all (20 000 samples: 3.2 GB), one of them holds n − 1.
///
/// # Errors
/// [`EvalError::Empty`] for fewer than two samples (nothing would be left to train on).
pub fn leave_one_out(n_samples: usize) -> Result<LeaveOneOut> {
    if n_samples < 2 {
        return Err(EvalError::Empty {
            what: "leave-one-out samples (need at least 2)",
        });
    }
    Ok(LeaveOneOut { n_samples })
}

/// The folds of [`leave_one_out`]: fold i tests sample i and trains on the others, built when asked for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LeaveOneOut {
    n_samples: usize,
}

impl LeaveOneOut {
    /// The number of samples (and of folds), at least 2.
    pub fn n_samples(&self) -> usize {
        self.n_samples
    }

    /// The folds in order, each built as it is reached (one training list alive at a time if each is dropped
    /// before the next).
    pub fn iter(&self) -> impl ExactSizeIterator<Item = Result<Fold>> + '_ {
        (0..self.n_samples).map(|i| Fold::from_test(vec![i], self.n_samples))
    }
}

impl FoldSet for LeaveOneOut {
    fn len(&self) -> usize {
        self.n_samples
    }

    /// # Errors
    /// [`EvalError::NoSuchFold`] for `k` ≥ n; [`EvalError::TooLarge`] when the n − 1 training indices cannot
    /// be allocated (`n_samples` near `usize::MAX`).
    fn fold(&self, k: usize) -> Result<Cow<'_, Fold>> {
        if k >= self.n_samples {
            return Err(EvalError::NoSuchFold {
                fold: k,
                folds: self.n_samples,
            });
        }
        Fold::from_test(vec![k], self.n_samples).map(Cow::Owned)
    }

    /// Fold 0 trains on 1..n, in order: the first index ≥ `n_samples` (if any) is there, without building a
    /// fold.
    fn first_index_at_least(&self, n_samples: usize) -> Option<(usize, usize)> {
        let first = n_samples.max(1);
        (first < self.n_samples).then_some((0, first))
    }
}

/// SplitMix64 (Steele, Lea & Flood 2014): a tiny, well-mixed generator whose stream is fixed by its seed, so
/// shuffled folds are reproducible without a dependency.
struct SplitMix64(u64);

impl SplitMix64 {
    fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }

    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform integer in 0..n (n ≥ 1) by rejection, so that no residue class is favoured.
    fn below(&mut self, n: u64) -> u64 {
        let zone = u64::MAX - u64::MAX % n;
        loop {
            let v = self.next();
            if v < zone {
                return v % n;
            }
        }
    }

    /// Fisher-Yates.
    fn shuffle<T>(&mut self, items: &mut [T]) {
        for i in (1..items.len()).rev() {
            let j = self.below(i as u64 + 1) as usize;
            items.swap(i, j);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fold_k_leaves_take_k_of_each_class_out() {
        // Class 0: takes 10, 11, 12; class 1: takes 20, 21.
        let labels = [0, 0, 0, 0, 1, 1, 1];
        let groups = [10, 10, 11, 12, 20, 21, 21];
        let f = GroupFolds::params().split(&labels, &groups).unwrap();
        let tests: Vec<&[usize]> = f.folds().iter().map(Fold::test).collect();
        assert_eq!(tests, vec![&[0, 1, 4][..], &[2, 5, 6][..], &[3][..]]);
        assert_eq!(f.folds()[2].train(), &[0, 1, 2, 4, 5, 6]);
        let cyc = GroupFolds::params()
            .remainder(Remainder::Cycle)
            .split(&labels, &groups)
            .unwrap();
        assert_eq!(cyc.folds()[2].test(), &[3, 4]);
    }

    #[test]
    fn shuffling_is_seeded() {
        let labels: Vec<usize> = (0..40).map(|i| i % 2).collect();
        let groups: Vec<usize> = (0..40).collect();
        let a = GroupFolds::params()
            .seed(Some(3))
            .split(&labels, &groups)
            .unwrap();
        let b = GroupFolds::params()
            .seed(Some(3))
            .split(&labels, &groups)
            .unwrap();
        let c = GroupFolds::params()
            .seed(Some(4))
            .split(&labels, &groups)
            .unwrap();
        assert_eq!(a, b);
        assert_ne!(a.take_order(0), c.take_order(0));
        let mut sorted = a.take_order(0).unwrap().to_vec();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..40).step_by(2).collect::<Vec<_>>());
    }

    #[test]
    fn bad_groupings_are_typed_errors() {
        assert_eq!(
            GroupFolds::params().split(&[0, 0], &[1, 2]).unwrap_err(),
            EvalError::SingleClass {
                what: "cross-validation",
                classes: 1
            }
        );
        assert_eq!(
            GroupFolds::params()
                .split(&[0, 1, 1], &[1, 1, 2])
                .unwrap_err(),
            EvalError::GroupInTwoClasses {
                group: 1,
                first: 0,
                second: 1
            }
        );
        assert_eq!(
            GroupFolds::params()
                .split(&[0, 0, 1], &[1, 2, 3])
                .unwrap_err(),
            EvalError::TooFewGroups {
                class: 1,
                groups: 1
            }
        );
        assert!(matches!(
            GroupFolds::params().split(&[0, 1], &[1]),
            Err(EvalError::ShapeMismatch { .. })
        ));
        assert_eq!(
            leave_one_out(1).unwrap_err(),
            EvalError::Empty {
                what: "leave-one-out samples (need at least 2)"
            }
        );
        let f = Fold::leave_out(vec![3, 1, 3], 5).unwrap();
        assert_eq!((f.train(), f.test()), (&[0, 2, 4][..], &[1, 3][..]));
        assert!(matches!(
            Fold::leave_out(vec![5], 5),
            Err(EvalError::FoldIndexOutOfRange { index: 5, .. })
        ));
        assert!(matches!(
            Fold::leave_out(vec![0, 1], 2),
            Err(EvalError::Empty { .. })
        ));
        assert_eq!(leave_one_out(3).unwrap().fold(1).unwrap().train(), &[0, 2]);
    }
}
