//! Assignments: which sample goes with which candidate, for the best total similarity (the pairing of
//! stylistic with neutral sequences once both are warped onto the reference, METHOD §6).
//!
//! - [`min_cost_assignment`]: rows to distinct columns at the smallest summed cost (the Hungarian method with
//!   potentials, one shortest augmenting path per row; `O(rows² · cols)` time, `O(cols)` memory besides the
//!   costs, which are asked for as needed).
//! - [`balanced_assignment`]: every row to a candidate, each candidate taking `⌊R/C⌋` or `⌈R/C⌉` rows, at the
//!   largest summed similarity; `O(R² · (R + C))` time and `R · C` similarities kept.
//!
//! Both are deterministic: among equal totals, the result depends only on the inputs' order.

use crate::{Result, WarpError};

/// For each of `rows` rows, a distinct column of `0..cols`, minimising the summed `cost(row, column)`.
///
/// # Errors
/// [`WarpError::InvalidParameter`] (`cols`) when there are fewer columns than rows; [`WarpError::NonFinite`]
/// (`what` = `cost`, `frame` = the row, `channel` = the column) when a cost is NaN or infinite. Costs are read
/// once each before solving.
pub fn min_cost_assignment(
    rows: usize,
    cols: usize,
    cost: impl Fn(usize, usize) -> f64,
) -> Result<Vec<usize>> {
    if cols < rows {
        return Err(WarpError::InvalidParameter {
            name: "cols",
            value: format!("{cols} (rows: {rows})"),
            reason: "every row needs a column of its own: at least as many columns as rows",
        });
    }
    let costs = read_finite(rows, cols, "cost", cost)?;
    Ok(hungarian(rows, cols, |r, c| costs[r * cols + c]))
}

/// For each of `rows` rows, one of `candidates` candidates, every candidate taking `⌊rows / candidates⌋` or
/// `⌈rows / candidates⌉` rows, maximising the summed `similarity(row, candidate)`. Empty without candidates.
///
/// # Errors
/// [`WarpError::NonFinite`] (`what` = `similarity`, `frame` = the row, `channel` = the candidate) when a
/// similarity is NaN or infinite.
pub fn balanced_assignment(
    rows: usize,
    candidates: usize,
    similarity: impl Fn(usize, usize) -> f64,
) -> Result<Vec<usize>> {
    if candidates == 0 {
        return Ok(Vec::new());
    }
    let similarity = read_finite(rows, candidates, "similarity", similarity)?;
    // Every candidate takes ⌊R/C⌋ rows, and some one more: column k·C + c is copy k of candidate c. The first
    // ⌊R/C⌋ copies of each must be taken: a bonus larger than any gain of a reshuffle (R times the similarities'
    // span, at most 2·R·max|s|) makes every optimal assignment take them; the last copy may be taken.
    let must = rows / candidates;
    let copies = rows.div_ceil(candidates);
    let span = similarity.iter().fold(1.0_f64, |m, s| m.max(s.abs()));
    let bonus = 2.0 * rows as f64 * span + 1.0;
    let cost = |r: usize, c: usize| {
        let taken = if c / candidates < must { bonus } else { 0.0 };
        -similarity[r * candidates + c % candidates] - taken
    };
    Ok(hungarian(rows, copies * candidates, cost)
        .into_iter()
        .map(|c| c % candidates)
        .collect())
}

/// `f(r, c)` for every row and column, row-major, each checked to be finite.
fn read_finite(
    rows: usize,
    cols: usize,
    what: &str,
    f: impl Fn(usize, usize) -> f64,
) -> Result<Vec<f64>> {
    let mut out = Vec::with_capacity(rows * cols);
    for r in 0..rows {
        for c in 0..cols {
            let v = f(r, c);
            if !v.is_finite() {
                return Err(WarpError::NonFinite {
                    what: what.to_owned(),
                    frame: r,
                    channel: c,
                });
            }
            out.push(v);
        }
    }
    Ok(out)
}

/// The minimum-cost assignment of `rows` rows to distinct columns of `cols ≥ rows` finite costs: the column of
/// each row.
fn hungarian(rows: usize, cols: usize, cost: impl Fn(usize, usize) -> f64) -> Vec<usize> {
    debug_assert!(rows <= cols);
    // 1-based, with row/column 0 as the virtual start of each augmenting path.
    let mut u = vec![0.0; rows + 1];
    let mut v = vec![0.0; cols + 1];
    let mut owner = vec![0usize; cols + 1];
    let mut way = vec![0usize; cols + 1];
    let mut min_to = vec![f64::INFINITY; cols + 1];
    let mut used = vec![false; cols + 1];
    for i in 1..=rows {
        owner[0] = i;
        let mut j0 = 0;
        min_to.fill(f64::INFINITY);
        used.fill(false);
        loop {
            used[j0] = true;
            let i0 = owner[j0];
            let (mut delta, mut j1) = (f64::INFINITY, 0);
            for j in 1..=cols {
                if used[j] {
                    continue;
                }
                let reduced = cost(i0 - 1, j - 1) - u[i0] - v[j];
                if reduced < min_to[j] {
                    min_to[j] = reduced;
                    way[j] = j0;
                }
                if min_to[j] < delta {
                    delta = min_to[j];
                    j1 = j;
                }
            }
            for j in 0..=cols {
                if used[j] {
                    u[owner[j]] += delta;
                    v[j] -= delta;
                } else {
                    min_to[j] -= delta;
                }
            }
            j0 = j1;
            if owner[j0] == 0 {
                break;
            }
        }
        while j0 != 0 {
            let j1 = way[j0];
            owner[j0] = owner[j1];
            j0 = j1;
        }
    }
    let mut col_of = vec![0; rows];
    for j in 1..=cols {
        if owner[j] != 0 {
            col_of[owner[j] - 1] = j - 1;
        }
    }
    col_of
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The smallest total cost over every injective map of rows to columns, by enumeration.
    fn brute_force(rows: usize, cols: usize, cost: &dyn Fn(usize, usize) -> f64) -> f64 {
        fn go(
            r: usize,
            rows: usize,
            cols: usize,
            used: &mut Vec<bool>,
            cost: &dyn Fn(usize, usize) -> f64,
        ) -> f64 {
            if r == rows {
                return 0.0;
            }
            let mut best = f64::INFINITY;
            for c in 0..cols {
                if !used[c] {
                    used[c] = true;
                    best = best.min(cost(r, c) + go(r + 1, rows, cols, used, cost));
                    used[c] = false;
                }
            }
            best
        }
        go(0, rows, cols, &mut vec![false; cols], cost)
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig {
            cases: 200, rng_seed: proptest::test_runner::RngSeed::Fixed(7), ..Default::default()
        })]
        #[test]
        fn assignment_is_optimal_and_injective(
            rows in 1usize..5,
            extra in 0usize..3,
            values in proptest::collection::vec(-1.0f64..1.0, 35),
        ) {
            let cols = rows + extra;
            let cost = |r: usize, c: usize| values[r * 7 + c];
            let got = min_cost_assignment(rows, cols, cost).unwrap();
            let mut seen = got.clone();
            seen.sort_unstable();
            seen.dedup();
            proptest::prop_assert_eq!(seen.len(), rows);
            proptest::prop_assert!(got.iter().all(|&c| c < cols));
            let total: f64 = got.iter().enumerate().map(|(r, &c)| cost(r, c)).sum();
            let best = brute_force(rows, cols, &cost);
            proptest::prop_assert!((total - best).abs() < 1e-12, "{total} vs {best}");
        }
    }

    #[test]
    fn balanced_takes_each_candidate_about_equally_at_the_best_total() {
        // Seven rows all most similar to candidate 0; three candidates.
        let sim = |r: usize, c: usize| (0.05 * r as f64 - c as f64).cos();
        let got = balanced_assignment(7, 3, sim).unwrap();
        let uses: Vec<usize> = (0..3)
            .map(|c| got.iter().filter(|&&g| g == c).count())
            .collect();
        assert!(uses.iter().all(|&u| u == 2 || u == 3), "{uses:?}");
        let total: f64 = got.iter().enumerate().map(|(r, &c)| sim(r, c)).sum();
        // Enumerate all 3⁷ maps and keep the balanced ones.
        let mut best = f64::NEG_INFINITY;
        for code in 0..3usize.pow(7) {
            let pick: Vec<usize> = (0..7).map(|k| code / 3usize.pow(k) % 3).collect();
            let balanced =
                (0..3).all(|c| (2..=3).contains(&pick.iter().filter(|&&g| g == c).count()));
            if balanced {
                best = best.max(pick.iter().enumerate().map(|(r, &c)| sim(r, c)).sum());
            }
        }
        assert!((total - best).abs() < 1e-12, "{total} vs {best}");
        // Similarities beyond ±1 still force the balance (the bonus follows their span).
        let wide = balanced_assignment(7, 3, |r, c| 50.0 * sim(r, c)).unwrap();
        let uses: Vec<usize> = (0..3)
            .map(|c| wide.iter().filter(|&&g| g == c).count())
            .collect();
        assert!(uses.iter().all(|&u| u == 2 || u == 3), "{uses:?}");
    }

    #[test]
    fn too_few_columns_or_a_non_finite_cost_are_refused_by_name() {
        let err = min_cost_assignment(3, 2, |_, _| 0.0).unwrap_err();
        assert!(
            matches!(&err, WarpError::InvalidParameter { name: "cols", value, .. } if value == "2 (rows: 3)"),
            "{err:?}"
        );
        let err = balanced_assignment(2, 2, |r, c| if (r, c) == (1, 0) { f64::NAN } else { 0.0 })
            .unwrap_err();
        assert_eq!(
            err,
            WarpError::NonFinite {
                what: "similarity".into(),
                frame: 1,
                channel: 0
            }
        );
        assert_eq!(
            balanced_assignment(4, 0, |_, _| 0.0).unwrap(),
            Vec::<usize>::new()
        );
        assert_eq!(
            min_cost_assignment(0, 0, |_, _| 0.0).unwrap(),
            Vec::<usize>::new()
        );
    }
}
