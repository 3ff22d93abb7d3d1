//! Fast prediction against the plain definition: each network evaluated on its own, distances as ‖x − c‖²
//! summed directly, the C library's `exp`; whatever the memory layout of inputs and outputs; and after a
//! serde round trip, which rebuilds the prediction layout and gives the same bits.

use motionstyle_rbfnn::{ClassificationEnsemble, RbfNetwork, StyleSequences, TranslationEnsemble};
use ndarray::{Array2, ArrayView1, ShapeBuilder};
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

/// Deterministic values in (−1, 1).
fn wave(i: usize, k: f64) -> f64 {
    (i as f64 * k).sin() * (i as f64 * 0.37 * k).cos()
}

/// `y = b + Σₖ exp(−(width·‖x − cₖ‖)²)·wₖ` with nothing clever, and the scale `|b| + Σₖ |wₖ|` of its terms,
/// per output.
pub(crate) fn reference(net: &RbfNetwork, x: ArrayView1<'_, f64>) -> (Vec<f64>, Vec<f64>) {
    let mut y = net.bias().to_vec();
    let mut scale: Vec<f64> = net.bias().iter().map(|b| b.abs()).collect();
    for (c, w) in net.centres().rows().into_iter().zip(net.weights().rows()) {
        let d2: f64 = x.iter().zip(c).map(|(a, b)| (a - b) * (a - b)).sum();
        let a = (-(net.width() * d2.sqrt()).powi(2)).exp();
        for ((yo, so), wo) in y.iter_mut().zip(&mut scale).zip(w) {
            *yo += a * wo;
            *so += wo.abs();
        }
    }
    (y, scale)
}

/// How far a fast output may be from the reference, for R inputs and M neurons. A squared distance summed
/// in another order moves by ≤ R·ε relative, which moves an activation a = e^{−u} by ≤ u·e^{−u}·R·ε ≤ R·ε/e;
/// the exponential itself is within 2 ulp; the sum over neurons then adds ≤ (M + 1)·ε of its terms' scale.
/// Twice that bound, times the terms' scale.
pub(crate) fn tolerance(r: usize, m: usize, scale: f64) -> f64 {
    2.0 * (r as f64 + m as f64 + 4.0) * f64::EPSILON * scale
}

/// A translation problem whose 7 DOFs (a full group of four and a partial one) need different neuron
/// counts: the goal stops some networks before the cap.
fn translation() -> (TranslationEnsemble, Array2<f64>) {
    let (m, dofs) = (33, 7);
    let seq = |n: usize, gain: f64| {
        Array2::from_shape_fn((m, dofs), |(t, j)| {
            gain * wave(n * 1000 + t * dofs + j, 0.11 + 0.01 * j as f64)
        })
    };
    let neutral: Vec<Array2<f64>> = (0..12).map(|n| seq(n, 1.0)).collect();
    let styled: Vec<Array2<f64>> = (0..12)
        .map(|n| seq(n, 1.0).mapv(|v| 1.4 * v + 0.3 * v * v))
        .collect();
    let ens = TranslationEnsemble::params(2.0)
        .goal(1e-3)
        .max_neurons(11)
        .fit(&neutral, &styled)
        .unwrap();
    (ens, seq(99, 1.1))
}

#[test]
fn translation_matches_the_direct_definition_dof_by_dof() {
    let (ens, probe) = translation();
    let counts: Vec<usize> = ens
        .ensemble()
        .members()
        .iter()
        .map(RbfNetwork::n_neurons)
        .collect();
    assert!(
        counts.iter().any(|&c| c != counts[0]),
        "neuron counts should differ: {counts:?}"
    );
    assert_matches_reference(&ens, &probe);
}

/// Asserts that every output of `ens` on `probe` is within [`tolerance`] of the direct definition.
pub(crate) fn assert_matches_reference(ens: &TranslationEnsemble, probe: &Array2<f64>) {
    let out = ens.predict(probe.view()).unwrap();
    for (j, net) in ens.ensemble().members().iter().enumerate() {
        let (y, scale) = reference(net, probe.column(j));
        for (t, (yt, st)) in y.iter().zip(&scale).enumerate() {
            let d = (out[[t, j]] - yt).abs();
            let tol = tolerance(probe.nrows(), net.n_neurons(), *st);
            assert!(
                d <= tol,
                "DOF {j}, frame {t}: off by {d:e} (tolerance {tol:e})"
            );
        }
    }
}

#[test]
fn translation_matches_the_direct_definition_for_any_shape() {
    // DOF counts around the lane width, frame counts around the neuron and output blocks, neuron caps that
    // leave partial neuron blocks.
    let shapes = (
        2usize..10,
        1usize..14,
        1usize..10,
        1usize..13,
        0.3f64..4.0,
        0usize..1000,
    );
    let mut runner = TestRunner::new_with_rng(
        Config {
            cases: 64,
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &[11u8; 32]),
    );
    runner
        .run(&shapes, |(pairs, m, dofs, cap, spread, seed)| {
            let seq = |n: usize, gain: f64| {
                Array2::from_shape_fn((m, dofs), |(t, j)| {
                    gain * wave(seed + n * 131 + t * dofs + j, 0.7)
                })
            };
            let neutral: Vec<Array2<f64>> = (0..pairs).map(|n| seq(n, 1.0)).collect();
            let styled: Vec<Array2<f64>> = (0..pairs).map(|n| seq(n + 50, 2.0)).collect();
            let ens = TranslationEnsemble::params(spread)
                .max_neurons(cap)
                .fit(&neutral, &styled)
                .unwrap();
            assert_matches_reference(&ens, &seq(999, 1.5));
            Ok(())
        })
        .unwrap();
}

#[test]
fn translation_gives_the_same_bits_for_any_memory_layout() {
    let (ens, probe) = translation();
    let standard = ens.predict(probe.view()).unwrap();
    let column_major = probe.t().as_standard_layout().into_owned().reversed_axes();
    assert!(!column_major.is_standard_layout());
    let mut scratch = ens.scratch();
    let mut out = Array2::zeros(probe.dim().f());
    ens.predict_into(column_major.view(), out.view_mut(), &mut scratch)
        .unwrap();
    assert_eq!(out, standard);
    // The scratch carries nothing from one call to the next.
    let mut again = Array2::zeros(probe.dim());
    ens.predict_into(probe.view(), again.view_mut(), &mut scratch)
        .unwrap();
    assert_eq!(again, standard);
}

#[test]
fn serde_round_trip_rebuilds_the_prediction_layout() {
    let (ens, probe) = translation();
    let json = serde_json::to_string(&ens).unwrap();
    let back: TranslationEnsemble = serde_json::from_str(&json).unwrap();
    assert_eq!(back, ens);
    assert_eq!(serde_json::to_string(&back).unwrap(), json);
    assert_eq!(
        back.predict(probe.view()).unwrap(),
        ens.predict(probe.view()).unwrap()
    );
    // The file holds the networks and nothing derived from them.
    let value: serde_json::Value = serde_json::from_str(&json).unwrap();
    let mut keys: Vec<&String> = value.as_object().unwrap().keys().collect();
    keys.sort();
    assert_eq!(keys, ["dofs", "ensemble", "frames"]);
}

#[test]
fn classification_distances_match_the_direct_definition() {
    let (m, r) = (25, 5);
    let styles: Vec<StyleSequences> = (0..3)
        .map(|s| {
            let seqs = (0..9)
                .map(|n| {
                    Array2::from_shape_fn((m, r), |(t, k)| {
                        (1.0 + k as f64 * (s as f64 - 1.0)) * wave(n * 97 + t + 5 * k, 0.2)
                    })
                })
                .collect();
            StyleSequences::new(format!("s{s}"), seqs)
        })
        .collect();
    let ens = ClassificationEnsemble::params(1.5)
        .max_neurons(7)
        .fit(&styles)
        .unwrap();
    let seq = Array2::from_shape_fn((m, r), |(t, k)| wave(5000 + t + 3 * k, 0.2));
    let verdict = ens.classify(seq.view()).unwrap();
    let json = serde_json::to_string(&ens).unwrap();
    let back: ClassificationEnsemble = serde_json::from_str(&json).unwrap();
    assert_eq!(serde_json::to_string(&back).unwrap(), json);
    assert_eq!(back.classify(seq.view()).unwrap(), verdict);
    for tau in 0..3 {
        for (i, net) in ens.style(tau).unwrap().members().iter().enumerate() {
            let (y, scale) = reference(net, seq.column(0));
            let d2: f64 = y
                .iter()
                .zip(seq.column(i + 1))
                .map(|(p, a)| (p - a) * (p - a))
                .sum();
            let tol = tolerance(
                m,
                net.n_neurons(),
                scale.iter().cloned().fold(0.0, f64::max),
            );
            let got = verdict.distances[[i, tau]];
            // |‖p − a‖ − ‖q − a‖| ≤ ‖p − q‖ ≤ √m · (largest output error).
            assert!(
                (got - d2.sqrt()).abs() <= (m as f64).sqrt() * tol + 4.0 * f64::EPSILON * got,
                "style {tau}, C{}: {got} vs {}",
                i + 2,
                d2.sqrt()
            );
        }
    }
}
