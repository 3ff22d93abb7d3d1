//! Nested greedy selection of Gaussian basis functions from a candidate dictionary (orthogonal least
//! squares in the style of Chen, Cowan & Grant 1991, batched over DOFs).
//!
//! At every step each open group of DOFs adds the candidate that removes the most residual energy, i.e.
//! maximises Σₖ (rₖ·φ)² / ‖φ⊥‖², where φ⊥ is the candidate orthogonalised against the group's chosen
//! functions. Because each residual rₖ is already orthogonal to the chosen span, rₖ·φ⊥ = rₖ·φ, so the
//! numerators for all candidates and DOFs come from one product Φᵀ R; the denominators are downdated with
//! one product Φᵀ q per step. Choices only ever append, which is what makes the models nested.

// A dense numeric kernel: the sweep indexes candidates (< c), DOFs (< k), groups (< g) and frames (< m),
// shapes taken from `phi` and `y` at entry; iterators would obscure the algebra (see the crate docs).
#![allow(clippy::indexing_slicing)]

use super::Sharing;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, Par};

/// A candidate whose new direction keeps less than this share of its energy is treated as already in the
/// chosen span: adding it would make the least-squares problem ill-conditioned for no gain.
const NEW_DIRECTION_TOL: f64 = 1e-8;

/// A group whose residual energy falls below this share of its initial energy is modelled to rounding
/// error; adding functions then only fits noise in the last bits (the paper's "α = 0 can be selected").
const MODELLED_TOL: f64 = 1e-26;

/// Chosen candidate indices, in selection order, for each DOF (column of `y`). `phi` is frames × candidates,
/// `y` frames × DOFs. Every DOF gets at most `max` functions; fewer when its residual vanishes or no
/// candidate adds a new direction.
pub(crate) fn select(
    phi: &Mat<f64>,
    y: &Mat<f64>,
    max: usize,
    sharing: Sharing,
) -> Vec<Vec<usize>> {
    let (m, c) = phi.shape();
    let k = y.ncols();
    let groups: Vec<Vec<usize>> = match sharing {
        Sharing::PerDof => (0..k).map(|j| vec![j]).collect(),
        Sharing::Shared => vec![(0..k).collect()],
    };
    let g = groups.len();
    let norms2: Vec<f64> = (0..c).map(|j| phi.col(j).squared_norm_l2()).collect();
    let mut den = Mat::<f64>::from_fn(c, g, |i, _| norms2[i]);
    let mut resid = y.clone();
    let energy0: Vec<f64> = groups
        .iter()
        .map(|gr| gr.iter().map(|&j| y.col(j).squared_norm_l2()).sum())
        .collect();
    let mut open: Vec<bool> = energy0.iter().map(|&e| e > 0.0).collect();
    let mut basis: Vec<Vec<Vec<f64>>> = vec![Vec::new(); g];
    let mut chosen: Vec<Vec<usize>> = vec![Vec::new(); g];
    let mut proj = Mat::<f64>::zeros(c, k);
    let mut new_q = Mat::<f64>::zeros(m, g);
    let mut downdate = Mat::<f64>::zeros(c, g);
    for _ in 0..max {
        if !open.contains(&true) {
            break;
        }
        matmul(
            proj.as_mut(),
            Accum::Replace,
            phi.transpose(),
            resid.as_ref(),
            1.0,
            Par::Seq,
        );
        new_q.fill(0.0);
        let mut added = Vec::new();
        for gi in 0..g {
            if !open[gi] {
                continue;
            }
            let mut best: Option<(usize, f64)> = None;
            for ci in 0..c {
                let d = den[(ci, gi)];
                if d <= NEW_DIRECTION_TOL * norms2[ci] || chosen[gi].contains(&ci) {
                    continue;
                }
                let score = groups[gi]
                    .iter()
                    .map(|&j| proj[(ci, j)] * proj[(ci, j)])
                    .sum::<f64>()
                    / d;
                // strict comparison: the first candidate (smallest width, then earliest centre) wins ties
                if best.is_none_or(|(_, s)| score > s) {
                    best = Some((ci, score));
                }
            }
            let Some((ci, _)) = best.filter(|&(_, s)| s > 0.0) else {
                open[gi] = false;
                continue;
            };
            let Some(q) = orthonormalise(
                phi.col(ci).iter().copied().collect(),
                &basis[gi],
                norms2[ci],
            ) else {
                open[gi] = false;
                continue;
            };
            let mut left = 0.0;
            for &j in &groups[gi] {
                let mut r = resid.col_mut(j);
                let dot: f64 = (0..m).map(|i| q[i] * r[i]).sum();
                for i in 0..m {
                    r[i] -= dot * q[i];
                }
                left += r.squared_norm_l2();
            }
            for (i, &v) in q.iter().enumerate() {
                new_q[(i, gi)] = v;
            }
            basis[gi].push(q);
            chosen[gi].push(ci);
            added.push(gi);
            if left <= MODELLED_TOL * energy0[gi] || chosen[gi].len() == c {
                open[gi] = false;
            }
        }
        if added.is_empty() {
            break;
        }
        matmul(
            downdate.as_mut(),
            Accum::Replace,
            phi.transpose(),
            new_q.as_ref(),
            1.0,
            Par::Seq,
        );
        for &gi in &added {
            for ci in 0..c {
                let d = downdate[(ci, gi)];
                den[(ci, gi)] = (den[(ci, gi)] - d * d).max(0.0);
            }
        }
    }
    (0..k)
        .map(|j| match sharing {
            Sharing::PerDof => chosen[j].clone(),
            Sharing::Shared => chosen[0].clone(),
        })
        .collect()
}

/// Gram-Schmidt of `v` against the orthonormal `basis`, twice (one pass loses orthogonality when `v` is
/// nearly in the span), then normalised; `None` when too little of `v` is left.
fn orthonormalise(mut v: Vec<f64>, basis: &[Vec<f64>], norm2: f64) -> Option<Vec<f64>> {
    for _ in 0..2 {
        for q in basis {
            let dot: f64 = q.iter().zip(&v).map(|(a, b)| a * b).sum();
            for (x, qi) in v.iter_mut().zip(q) {
                *x -= dot * qi;
            }
        }
    }
    let n2: f64 = v.iter().map(|x| x * x).sum();
    if n2 <= NEW_DIRECTION_TOL * norm2 {
        return None;
    }
    let inv = 1.0 / n2.sqrt();
    v.iter_mut().for_each(|x| *x *= inv);
    Some(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_the_generating_candidates_of_a_sparse_signal() {
        // dictionary: unit impulses plus one wide bump; the signal is 3·bump + 2·impulse(5)
        let m = 12;
        let bump: Vec<f64> = (0..m)
            .map(|t| (-((t as f64 - 6.0).powi(2)) / 18.0).exp())
            .collect();
        let phi = Mat::from_fn(m, m + 1, |i, j| {
            if j < m {
                f64::from(u8::from(i == j))
            } else {
                bump[i]
            }
        });
        let y = Mat::from_fn(m, 1, |i, _| 3.0 * bump[i] + if i == 5 { 2.0 } else { 0.0 });
        let chosen = select(&phi, &y, 2, Sharing::PerDof);
        assert_eq!(
            chosen[0][0], m,
            "the bump carries most energy and goes first"
        );
        assert_eq!(chosen[0].len(), 2);
        let all = select(&phi, &y, 40, Sharing::PerDof);
        assert!(
            all[0].len() <= m,
            "never more functions than independent directions: {:?}",
            all[0]
        );
    }

    #[test]
    fn zero_trajectory_gets_no_function() {
        let phi = Mat::from_fn(5, 3, |i, j| (i + j) as f64 + 1.0);
        let y = Mat::<f64>::zeros(5, 2);
        assert!(
            select(&phi, &y, 3, Sharing::Shared)
                .iter()
                .all(Vec::is_empty)
        );
    }
}
