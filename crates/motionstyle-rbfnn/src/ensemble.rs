//! Ensembles of networks (one per trajectory) and the majority vote (METHOD §6).

use std::cmp::Ordering;

use ndarray::ArrayView2;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{RbfError, Result, check_len};
use crate::network::{RbfNetwork, RbfNetworkParams};
use crate::ols::check_problem;

/// One RBF network per trajectory, all trained with the same parameters.
///
/// Members are trained in parallel on the current rayon pool; each member's training is sequential and
/// independent of the others, so the ensemble is bit-for-bit the same whatever the number of threads.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RbfEnsemble {
    members: Vec<RbfNetwork>,
}

impl RbfEnsemble {
    /// Trains member k on `problems[k] = (inputs, targets)` (Q_k × R_k and Q_k × S_k, one sample per row).
    ///
    /// # Errors
    /// Invalid parameters; [`RbfError::Empty`] without problems; the first failing member's error (in member
    /// order, whatever the thread count), wrapped in [`RbfError::Member`].
    pub fn fit(
        params: &RbfNetworkParams,
        problems: &[(ArrayView2<'_, f64>, ArrayView2<'_, f64>)],
    ) -> Result<Self> {
        let params = params.check()?;
        non_empty("problems", problems.len())?;
        let members = train_all(problems, &|k, _| format!("member {k}"), &|&(x, t)| {
            params.fit(x, t)
        })?;
        Ok(Self { members })
    }

    /// Trains member k on the shared `inputs` (Q × R) and `targets[k]` (Q × S_k). The Gaussian design matrix is
    /// computed once for all members.
    ///
    /// # Errors
    /// As [`RbfEnsemble::fit`].
    pub fn fit_shared_inputs(
        params: &RbfNetworkParams,
        inputs: ArrayView2<'_, f64>,
        targets: &[ArrayView2<'_, f64>],
    ) -> Result<Self> {
        let params = params.check()?;
        non_empty("targets", targets.len())?;
        for (k, t) in targets.iter().enumerate() {
            check_problem("inputs", inputs, *t)
                .map_err(|e| member_error(format!("member {k}"), e))?;
        }
        let design = params.design(inputs)?;
        let members = train_all(targets, &|k, _| format!("member {k}"), &|t| {
            params.fit_checked(inputs, *t, &design)
        })?;
        Ok(Self { members })
    }

    /// Wraps already trained networks.
    pub fn from_members(members: Vec<RbfNetwork>) -> Self {
        Self { members }
    }

    /// The networks, in member order.
    pub fn members(&self) -> &[RbfNetwork] {
        &self.members
    }

    /// Number of members.
    pub fn len(&self) -> usize {
        self.members.len()
    }

    /// Whether there are no members.
    pub fn is_empty(&self) -> bool {
        self.members.is_empty()
    }
}

pub(crate) fn non_empty(what: &str, n: usize) -> Result<()> {
    if n == 0 {
        Err(RbfError::Empty { what: what.into() })
    } else {
        Ok(())
    }
}

pub(crate) fn member_error(member: String, e: RbfError) -> RbfError {
    RbfError::Member {
        member,
        source: Box::new(e),
    }
}

/// Trains one member per job (a network each, or anything else made per member) in parallel; the error
/// reported is the first in member order, named by `name(k, job)`, so it does not depend on scheduling.
pub(crate) fn train_all<J: Sync, T: Send>(
    jobs: &[J],
    name: &(dyn Fn(usize, &J) -> String + Sync),
    train: &(dyn Fn(&J) -> Result<T> + Sync),
) -> Result<Vec<T>> {
    let results: Vec<Result<T>> = jobs.par_iter().map(train).collect();
    results
        .into_iter()
        .zip(jobs)
        .enumerate()
        .map(|(k, (r, job))| r.map_err(|e| member_error(name(k, job), e)))
        .collect()
}

/// The outcome of a majority vote.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Vote {
    /// Votes per class, in the order the classes were given.
    pub votes: Vec<usize>,
    /// Each class's distances summed over the voters (added in ascending order, so the sum does not depend on
    /// the voters' order).
    pub summed_distance: Vec<f64>,
    /// Index of the winning class.
    pub winner: usize,
}

/// Majority vote over `distances` (V voters × K classes: entry `[v, k]` is how far voter v finds class k).
/// Each voter votes for its nearest class; the class with most votes wins. Ties, for a voter or for the
/// winner, break by the smallest summed distance, then by the smaller label (`Ord`); a NaN distance counts as
/// +∞. The result does not depend on the order of the voters.
///
/// NaN is mapped to +∞ before distances are compared with `total_cmp`, which then orders them as `<` does
/// (but for −0 before +0).
///
/// # Errors
/// [`RbfError::Empty`] without classes or without voters (nobody to name a winner); [`RbfError::ShapeMismatch`]
/// if `labels` does not name K classes.
pub fn majority_vote<L: Ord>(distances: ArrayView2<'_, f64>, labels: &[L]) -> Result<Vote> {
    let (mut votes, mut summed_distance) = (Vec::new(), Vec::new());
    let winner = majority_vote_into(
        distances,
        labels,
        &mut Vec::new(),
        &mut votes,
        &mut summed_distance,
    )?;
    Ok(Vote {
        votes,
        summed_distance,
        winner,
    })
}

/// [`majority_vote`] into reused buffers (`sorted` is scratch): the votes and summed distances, and the winner
/// returned.
pub(crate) fn majority_vote_into<L: Ord>(
    distances: ArrayView2<'_, f64>,
    labels: &[L],
    sorted: &mut Vec<f64>,
    votes: &mut Vec<usize>,
    summed_distance: &mut Vec<f64>,
) -> Result<usize> {
    let k = distances.ncols();
    non_empty("classes", k)?;
    non_empty("voters", distances.nrows())?;
    check_len("labels: length (classes)", k, labels.len())?;
    let clean = |d: f64| if d.is_nan() { f64::INFINITY } else { d };
    summed_distance.clear();
    for col in distances.columns() {
        sorted.clear();
        sorted.extend(col.iter().map(|&d| clean(d)));
        sorted.sort_by(f64::total_cmp);
        summed_distance.push(sorted.iter().sum());
    }
    // Ascending order of (distance, summed distance, label): the first is the nearest.
    let nearer = |(da, sa, la): (f64, &f64, &L), (db, sb, lb): (f64, &f64, &L)| -> Ordering {
        da.total_cmp(&db).then(sa.total_cmp(sb)).then(la.cmp(lb))
    };
    votes.clear();
    votes.resize(k, 0);
    for row in distances.rows() {
        let best = row
            .iter()
            .zip(summed_distance.iter())
            .zip(labels)
            .map(|((&d, s), l)| (clean(d), s, l))
            .enumerate()
            .min_by(|(_, a), (_, b)| nearer(*a, *b))
            .and_then(|(best, _)| votes.get_mut(best));
        if let Some(v) = best {
            *v += 1;
        }
    }
    Ok(votes
        .iter()
        .zip(summed_distance.iter())
        .zip(labels)
        .enumerate()
        .min_by(|(_, ((va, sa), la)), (_, ((vb, sb), lb))| {
            vb.cmp(va).then(sa.total_cmp(sb)).then(la.cmp(lb))
        })
        .map_or(0, |(winner, _)| winner))
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::array;

    #[test]
    fn nearest_class_gets_each_vote() {
        let d = array![[1.0, 2.0, 3.0], [5.0, 0.5, 9.0], [0.1, 0.2, 0.3]];
        let v = majority_vote(d.view(), &["a", "b", "c"]).unwrap();
        assert_eq!(v.votes, vec![2, 1, 0]);
        assert_eq!(v.winner, 0);
    }

    #[test]
    fn vote_tie_breaks_by_summed_distance_then_label() {
        // One vote each; class 1 has the smaller summed distance.
        let d = array![[1.0, 2.0], [3.0, 0.5]];
        assert_eq!(majority_vote(d.view(), &["x", "y"]).unwrap().winner, 1);
        // Everything equal: the smaller label wins, wherever it sits.
        let e = array![[1.0, 1.0], [1.0, 1.0]];
        let v = majority_vote(e.view(), &["zeta", "alpha"]).unwrap();
        assert_eq!((v.votes.clone(), v.winner), (vec![0, 2], 1));
    }

    #[test]
    fn nan_distance_never_wins_a_vote() {
        let d = array![[f64::NAN, 7.0]];
        assert_eq!(majority_vote(d.view(), &[0, 1]).unwrap().votes, vec![0, 1]);
    }

    #[test]
    fn label_count_must_match() {
        let d = array![[1.0, 2.0]];
        assert!(matches!(
            majority_vote(d.view(), &["only"]),
            Err(RbfError::ShapeMismatch { .. })
        ));
    }
}
