//! Pairing each stylistic training sequence with one neutral sequence (METHOD §6).
//!
//! Similarity is measured after both were warped onto the reference, by the **mean of per-channel Pearson
//! correlations**. The Pearson correlation of the flattened sequences would be dominated by the mean posture
//! (large constant offsets between channels), so a handful of neutral sequences would be paired with everything;
//! the per-channel mean compares shapes channel by channel.
//!
//! Even so, taking each stylistic sequence's most similar neutral one ([`pair_with_neutral`], METHOD §6 as
//! written) still concentrates the pairs: on Bandai dataset-2, 104 youthful cycles chose 18 of 101 normal
//! ones, whose mean lies 0.47 standard deviations from the normal cycles' mean. A translator trained on such
//! pairs has seen a corner of the neutral walks and extrapolates for the rest. [`pair_balanced`], the default
//! ([`crate::Pairing`]), maximises the same similarity under the constraint that every neutral sequence is used
//! about equally often (there, all 101, with a mean 0.017 standard deviations from theirs).

use std::collections::BTreeMap;

use motionstyle_warp::assignment::balanced_assignment;
use motionstyle_warp::similarity::Centred;
use ndarray::ArrayView2;

pub use motionstyle_warp::similarity::mean_channel_pearson;

use crate::{Pairing, PipelineError, Result};

/// Stylistic sequence `i`'s group when some neutral sequence shares it (its pairs are then sought among
/// those), else `None` (among all).
fn known_group<'a>(
    stylistic_group: &[Option<&'a str>],
    i: usize,
    neutral_group: &[Option<&str>],
) -> Option<&'a str> {
    let group = stylistic_group.get(i).copied().flatten()?;
    neutral_group.contains(&Some(group)).then_some(group)
}

/// The pairs `pairing` asks for: [`pair_balanced`] or [`pair_with_neutral`].
///
/// # Errors
/// As [`pair_with_neutral`].
pub fn pair(
    pairing: Pairing,
    stylistic: &[ArrayView2<'_, f64>],
    stylistic_group: &[Option<&str>],
    neutral: &[ArrayView2<'_, f64>],
    neutral_group: &[Option<&str>],
) -> Result<Vec<usize>> {
    match pairing {
        Pairing::Balanced => pair_balanced(stylistic, stylistic_group, neutral, neutral_group),
        Pairing::Nearest => pair_with_neutral(stylistic, stylistic_group, neutral, neutral_group),
    }
}

/// Both lists centred once, checking that there is a neutral sequence and that every shape is the first neutral
/// sequence's.
fn centred(
    stylistic: &[ArrayView2<'_, f64>],
    neutral: &[ArrayView2<'_, f64>],
) -> Result<(Vec<Centred>, Vec<Centred>)> {
    let Some(shape) = neutral.first().map(|n| n.dim()) else {
        return Err(PipelineError::InvalidParameter {
            name: "neutral",
            reason: "pairing needs at least one neutral sequence".into(),
        });
    };
    let one = |(name, k, v): (&'static str, usize, &ArrayView2<'_, f64>)| {
        if v.dim() == shape {
            Ok(Centred::new(v.view()))
        } else {
            Err(PipelineError::InvalidParameter {
                name,
                reason: format!(
                    "sequence {k} is {:?} (frames, channels), the first neutral one {shape:?}: pairing needs equal shapes",
                    v.dim()
                ),
            })
        }
    };
    let all = |name, list: &[ArrayView2<'_, f64>]| -> Result<Vec<Centred>> {
        list.iter()
            .enumerate()
            .map(|(k, v)| one((name, k, v)))
            .collect()
    };
    Ok((all("stylistic", stylistic)?, all("neutral", neutral)?))
}

/// For each stylistic sequence, the index of its most similar neutral sequence.
///
/// `groups` optionally restricts candidates: when `stylistic_group[i]` is `Some(g)` and some neutral sequence has
/// group `Some(g)` (the same actor), only those are considered. Ties go to the lower index, so the result does not
/// depend on anything but the inputs' order.
///
/// # Errors
/// [`PipelineError::InvalidParameter`] when `neutral` is empty or a sequence's shape is not the first neutral
/// sequence's.
pub fn pair_with_neutral(
    stylistic: &[ArrayView2<'_, f64>],
    stylistic_group: &[Option<&str>],
    neutral: &[ArrayView2<'_, f64>],
    neutral_group: &[Option<&str>],
) -> Result<Vec<usize>> {
    let (stylistic, neutral) = centred(stylistic, neutral)?;
    Ok(stylistic
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let group = known_group(stylistic_group, i, neutral_group);
            let mut best = (f64::NEG_INFINITY, usize::MAX);
            for (j, n) in neutral.iter().enumerate() {
                if group.is_some() && neutral_group.get(j).copied().flatten() != group {
                    continue;
                }
                let r = s.mean_pearson(n);
                if r > best.0 || best.1 == usize::MAX {
                    best = (r, j);
                }
            }
            best.1
        })
        .collect())
}

/// For each stylistic sequence, a neutral sequence, with every neutral sequence used about equally often: the
/// assignment that maximises the summed similarity (mean per-channel Pearson correlation) when each neutral
/// sequence takes `⌊S/N⌋` or `⌈S/N⌉` of the S stylistic ones (at most one when S ≤ N).
///
/// [`pair_with_neutral`] lets a few neutral sequences take most stylistic ones (on Bandai dataset-2, 104
/// youthful cycles chose 18 of 101 normal ones), so a translator trained on those pairs sees a corner of the
/// neutral walks as inputs and extrapolates for the rest. Balanced pairs spread its inputs over every neutral
/// walk. Groups restrict candidates as in [`pair_with_neutral`]: the stylistic sequences of one group are
/// assigned among that group's neutral sequences; those of no known group among all of them. The assignment is
/// exact (the Hungarian method, in `O(S²·N)` for S stylistic and N neutral sequences) and deterministic for
/// groups of up to [`PAIRING_BLOCK`] stylistic sequences; larger groups are cut into interleaved blocks, each
/// exact, so that the cost stays linear (every neutral sequence then takes about `S/N`, within one or two).
///
/// # Errors
/// As [`pair_with_neutral`].
pub fn pair_balanced(
    stylistic: &[ArrayView2<'_, f64>],
    stylistic_group: &[Option<&str>],
    neutral: &[ArrayView2<'_, f64>],
    neutral_group: &[Option<&str>],
) -> Result<Vec<usize>> {
    let (stylistic_c, neutral_c) = centred(stylistic, neutral)?;
    // Stylistic sequences by the neutral candidates they may take: their group's, or all (key None).
    let mut parts: BTreeMap<Option<&str>, Vec<usize>> = BTreeMap::new();
    for i in 0..stylistic.len() {
        parts
            .entry(known_group(stylistic_group, i, neutral_group))
            .or_default()
            .push(i);
    }
    let mut out = vec![0; stylistic.len()];
    for (group, rows) in parts {
        let candidates: Vec<usize> = (0..neutral.len())
            .filter(|&j| group.is_none() || neutral_group.get(j).copied().flatten() == group)
            .collect();
        // Beyond PAIRING_BLOCK stylistic sequences the group is cut into interleaved blocks (position p of
        // each list goes to block p mod K), each assigned exactly on its own.
        let blocks = rows
            .len()
            .div_ceil(PAIRING_BLOCK)
            .clamp(1, candidates.len().max(1));
        for k in 0..blocks {
            let block_rows: Vec<usize> = rows.iter().copied().skip(k).step_by(blocks).collect();
            let block_candidates: Vec<usize> =
                candidates.iter().copied().skip(k).step_by(blocks).collect();
            let pairs = balanced_assignment(block_rows.len(), block_candidates.len(), |r, c| {
                stylistic_c[block_rows[r]].mean_pearson(&neutral_c[block_candidates[c]])
            })?;
            for (i, c) in block_rows.into_iter().zip(pairs) {
                out[i] = block_candidates[c];
            }
        }
    }
    Ok(out)
}

/// At most this many stylistic sequences of one group are assigned together by [`pair_balanced`]: the exact assignment
/// ([`balanced_assignment`]) costs `O(S²·N)`, so a larger group is cut into ⌈S / PAIRING_BLOCK⌉ interleaved blocks
/// (each with the same share of the group's neutral sequences), which keeps the cost linear in the data.
pub const PAIRING_BLOCK: usize = 256;

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::{Array2, array};

    #[test]
    fn no_neutral_sequence_or_unequal_shapes_are_errors() {
        let a = Array2::<f64>::zeros((4, 2));
        let b = Array2::<f64>::zeros((5, 2));
        for f in [pair_with_neutral, pair_balanced] {
            let err = f(&[a.view()], &[None], &[], &[]).unwrap_err();
            assert!(
                matches!(&err, PipelineError::InvalidParameter { name: "neutral", reason }
                    if reason.contains("at least one neutral sequence")),
                "{err:?}"
            );
            let err = f(&[b.view()], &[None], &[a.view()], &[None]).unwrap_err();
            assert!(
                matches!(&err, PipelineError::InvalidParameter { name: "stylistic", reason }
                    if reason.contains("sequence 0 is (5, 2)") && reason.contains("(4, 2)")),
                "{err:?}"
            );
        }
    }

    #[test]
    fn pairs_prefer_same_actor_and_break_ties_by_index() {
        let s = array![[0.0], [1.0], [0.0], [-1.0]];
        let n0 = s.clone();
        let n1 = s.clone();
        let n2: Array2<f64> = -&s;
        let st = [s.view()];
        let ns = [n0.view(), n1.view(), n2.view()];
        assert_eq!(
            pair_with_neutral(&st, &[None], &ns, &[None, None, None]).unwrap(),
            vec![0]
        );
        assert_eq!(
            pair_with_neutral(&st, &[Some("b")], &ns, &[Some("a"), Some("b"), Some("b")]).unwrap(),
            vec![1]
        );
        // Only the anti-correlated one shares the actor: it is still chosen.
        assert_eq!(
            pair_with_neutral(&st, &[Some("c")], &ns, &[Some("a"), Some("b"), Some("c")]).unwrap(),
            vec![2]
        );
    }

    /// One-channel sequences: a sine at phase `p` (similarity between two is the cosine of their phase gap).
    fn wave(p: f64) -> Array2<f64> {
        Array2::from_shape_fn((24, 1), |(t, _)| {
            (t as f64 / 24.0 * std::f64::consts::TAU + p).sin()
        })
    }

    #[test]
    fn balanced_pairs_use_every_neutral_sequence_about_equally() {
        // Seven stylistic sequences all nearest to neutral 0; three neutral ones.
        let stylistic: Vec<Array2<f64>> = (0..7).map(|k| wave(0.05 * k as f64)).collect();
        let neutral: Vec<Array2<f64>> = [0.0, 1.0, 2.0].iter().map(|&p| wave(p)).collect();
        let sv: Vec<_> = stylistic.iter().map(|m| m.view()).collect();
        let nv: Vec<_> = neutral.iter().map(|m| m.view()).collect();
        assert_eq!(
            pair_with_neutral(&sv, &[None; 7], &nv, &[None; 3]).unwrap(),
            vec![0; 7]
        );
        let got = pair_balanced(&sv, &[None; 7], &nv, &[None; 3]).unwrap();
        let uses: Vec<usize> = (0..3)
            .map(|j| got.iter().filter(|&&g| g == j).count())
            .collect();
        assert!(uses.iter().all(|&u| u == 2 || u == 3), "{uses:?}");
        // The sum of similarities is the best any balanced assignment reaches.
        let total: f64 = got
            .iter()
            .enumerate()
            .map(|(i, &j)| mean_channel_pearson(sv[i], nv[j]))
            .sum();
        let cost = |r: usize, c: usize| -mean_channel_pearson(sv[r], nv[c % 3]);
        // Enumerate all 3⁷ maps and keep the balanced ones.
        let mut best = f64::NEG_INFINITY;
        let mut pick = [0usize; 7];
        loop {
            let uses: Vec<usize> = (0..3)
                .map(|j| pick.iter().filter(|&&g| g == j).count())
                .collect();
            if uses.iter().all(|&u| u == 2 || u == 3) {
                let s: f64 = pick.iter().enumerate().map(|(r, &j)| -cost(r, j)).sum();
                best = best.max(s);
            }
            let mut k = 0;
            while k < 7 && pick[k] == 2 {
                pick[k] = 0;
                k += 1;
            }
            if k == 7 {
                break;
            }
            pick[k] += 1;
        }
        assert!((total - best).abs() < 1e-12, "{total} vs {best}");
    }

    #[test]
    fn a_group_beyond_the_block_is_assigned_in_balanced_interleaved_blocks() {
        // 600 stylistic sequences (3 blocks of 200), 70 neutral ones: each block is balanced on its own, so every
        // neutral sequence takes about 600/70 ≈ 8.6, and each only pairs within its block (p mod 3 alike).
        let s = 600;
        let n = 70;
        let stylistic: Vec<Array2<f64>> = (0..s).map(|k| wave(0.013 * k as f64)).collect();
        let neutral: Vec<Array2<f64>> = (0..n).map(|k| wave(0.09 * k as f64)).collect();
        let sv: Vec<_> = stylistic.iter().map(|m| m.view()).collect();
        let nv: Vec<_> = neutral.iter().map(|m| m.view()).collect();
        let got = pair_balanced(&sv, &vec![None; s], &nv, &vec![None; n]).unwrap();
        assert_eq!(got.len(), s);
        for (i, &j) in got.iter().enumerate() {
            assert_eq!(
                i % 3,
                j % 3,
                "stylistic {i} paired outside its block with {j}"
            );
        }
        let uses: Vec<usize> = (0..n)
            .map(|j| got.iter().filter(|&&g| g == j).count())
            .collect();
        // Blocks of 200 stylistic over 24 or 23 neutral: 8 or 9 each.
        assert!(uses.iter().all(|&u| u == 8 || u == 9), "{uses:?}");
        // Deterministic.
        assert_eq!(
            got,
            pair_balanced(&sv, &vec![None; s], &nv, &vec![None; n]).unwrap()
        );
    }

    #[test]
    fn balanced_pairs_stay_within_a_known_actor_and_match_one_to_one_when_they_can() {
        let s = [wave(0.0), wave(0.1), wave(3.0)];
        let n = [wave(0.0), wave(0.05), wave(3.0), wave(0.02)];
        let sv: Vec<_> = s.iter().map(|m| m.view()).collect();
        let nv: Vec<_> = n.iter().map(|m| m.view()).collect();
        // Without groups, three stylistic and four neutral: one each, no neutral twice.
        let free = pair_balanced(&sv, &[None; 3], &nv, &[None; 4]).unwrap();
        let mut distinct = free.clone();
        distinct.sort_unstable();
        distinct.dedup();
        assert_eq!(distinct.len(), 3, "{free:?}");
        assert_eq!(free[2], 2);
        // Actor `a` owns neutral 2 and 3 only: its stylistic sequences pair among those.
        let ng = [Some("b"), Some("b"), Some("a"), Some("a")];
        let got = pair_balanced(&sv, &[Some("a"), Some("a"), None], &nv, &ng).unwrap();
        assert_eq!(got[0], 3);
        assert_eq!(got[1], 2);
        assert_eq!(got[2], 2);
    }
}
