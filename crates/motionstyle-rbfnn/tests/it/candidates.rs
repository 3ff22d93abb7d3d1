//! The bounded candidate set: below the cap nothing changes, above it the centres come from the evenly spaced
//! candidates and training still fits every sample.

use motionstyle_rbfnn::{DEFAULT_MAX_CANDIDATES, RbfError, RbfNetwork, candidate_samples};
use ndarray::Array2;

/// Q samples of a smooth 1-D → 2-D map, inputs in training order but not sorted.
fn problem(q: usize) -> (Array2<f64>, Array2<f64>) {
    let x = Array2::from_shape_fn((q, 1), |(i, _)| (i as f64 * 0.618_034).fract() * 6.0 - 3.0);
    let y = Array2::from_shape_fn((q, 2), |(i, j)| {
        let a = x[[i, 0]];
        if j == 0 { a.sin() } else { 0.5 * a * a - 1.0 }
    });
    (x, y)
}

#[test]
fn candidate_samples_are_all_below_the_cap_and_evenly_spaced_above() {
    assert_eq!(candidate_samples(5, Some(5)), vec![0, 1, 2, 3, 4]);
    assert_eq!(candidate_samples(5, None), vec![0, 1, 2, 3, 4]);
    assert_eq!(candidate_samples(10, Some(4)), vec![0, 2, 5, 7]);
    assert_eq!(candidate_samples(0, Some(4)), Vec::<usize>::new());
    // Sizes whose product overflows 64 bits still give in-range, increasing indices.
    let big = candidate_samples(usize::MAX, Some(3));
    assert_eq!(big, vec![0, usize::MAX / 3, 2 * (usize::MAX / 3)]);
}

#[test]
fn at_or_below_the_cap_the_network_is_newrbs_to_the_bit() {
    let (x, y) = problem(120);
    let all = RbfNetwork::params(0.8).max_neurons(15).max_candidates(None);
    let reference = all.fit(x.view(), y.view()).unwrap();
    for cap in [120, 121, DEFAULT_MAX_CANDIDATES] {
        let capped = all
            .max_candidates(Some(cap))
            .fit(x.view(), y.view())
            .unwrap();
        assert_eq!(capped, reference, "cap {cap}");
    }
    // The default cap is above 120 samples: the default parameters train the same network.
    let default = RbfNetwork::params(0.8)
        .max_neurons(15)
        .fit(x.view(), y.view())
        .unwrap();
    assert_eq!(default, reference);
}

#[test]
fn above_the_cap_centres_are_candidates_and_the_fit_stays_close() {
    let (x, y) = problem(400);
    let params = RbfNetwork::params(0.8).max_neurons(12);
    let full = params.max_candidates(None).fit(x.view(), y.view()).unwrap();
    let capped = params
        .max_candidates(Some(40))
        .fit(x.view(), y.view())
        .unwrap();
    let candidates = candidate_samples(400, Some(40));
    assert_eq!(capped.n_neurons(), 12);
    for s in &capped.report().selected {
        assert!(candidates.contains(s), "centre {s} is not a candidate");
    }
    // The centres are those samples' inputs.
    for (row, &s) in capped
        .centres()
        .rows()
        .into_iter()
        .zip(&capped.report().selected)
    {
        assert_eq!(row[0], x[[s, 0]]);
    }
    // Every sample counts in the fit: 12 neurons from 40 candidates fit this smooth map almost as well as from
    // all 400 (measured: MSE 7.01e-6 against 6.53e-6, 1.07×).
    let mse = |net: &RbfNetwork| {
        let p = net.predict(x.view()).unwrap();
        (&p - &y).mapv(|v| v * v).mean().unwrap()
    };
    let (m_full, m_cap) = (mse(&full), mse(&capped));
    assert!(
        m_cap <= 1.15 * m_full,
        "capped MSE {m_cap:e}, full {m_full:e}"
    );
}

#[test]
fn a_cap_of_zero_is_refused() {
    let (x, y) = problem(10);
    let err = RbfNetwork::params(0.8)
        .max_candidates(Some(0))
        .fit(x.view(), y.view())
        .unwrap_err();
    assert!(
        matches!(err, RbfError::InvalidMaxCandidates { max_candidates: 0 }),
        "{err:?}"
    );
}
