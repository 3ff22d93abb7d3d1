//! Ensembles: known answers, member-order independence, thread-count independence, error propagation.

use motionstyle_rbfnn::{
    Classification, ClassificationEnsemble, ClassificationScratch, RbfEnsemble, RbfError,
    RbfNetwork, StyleSequences, TranslationEnsemble,
};
use ndarray::{Array2, array};

const M: usize = 20;

/// C₁ of sequence n: a sine with its own amplitude and phase.
fn c1(n: f64) -> Vec<f64> {
    (0..M)
        .map(|t| (1.0 + 0.1 * n) * (std::f64::consts::TAU * t as f64 / M as f64 + 0.2 * n).sin())
        .collect()
}

/// An m × 4 sequence whose C₂..C₄ follow the style's rule from C₁.
fn sequence(style: usize, n: f64) -> Array2<f64> {
    let c = c1(n);
    Array2::from_shape_fn((M, 4), |(t, k)| {
        let x = c[t];
        match (style, k) {
            (_, 0) => x,
            (0, 1) => 2.0 * x,
            (0, 2) => x * x,
            (0, _) => -x,
            (_, 1) => -x,
            (_, 2) => 0.5 * x,
            (_, _) => x + 1.0,
        }
    })
}

fn styles(order: &[usize; 4]) -> Vec<StyleSequences> {
    let permute = |s: Array2<f64>| Array2::from_shape_fn(s.dim(), |(t, k)| s[[t, order[k]]]);
    (0..2)
        .map(|style| {
            let seqs = (0..8).map(|n| permute(sequence(style, n as f64))).collect();
            StyleSequences::new(["calm", "angry"][style], seqs)
        })
        .collect()
}

#[test]
fn classification_finds_the_generating_style() {
    let ens = ClassificationEnsemble::params(1.0)
        .goal(1e-8)
        .fit(&styles(&[0, 1, 2, 3]))
        .unwrap();
    for style in 0..2 {
        for n in [0.5, 3.5, 6.5] {
            let verdict = ens.classify(sequence(style, n).view()).unwrap();
            assert_eq!(verdict.winner, style, "style {style}, n {n}: {verdict:?}");
            assert_eq!(verdict.votes[style], 3);
            assert_eq!(verdict.label, ["calm", "angry"][style]);
            assert_eq!(verdict.distances.dim(), (3, 2));
        }
    }
}

#[test]
fn vote_does_not_depend_on_member_order() {
    let a = ClassificationEnsemble::params(1.0)
        .goal(1e-8)
        .fit(&styles(&[0, 1, 2, 3]))
        .unwrap();
    let b = ClassificationEnsemble::params(1.0)
        .goal(1e-8)
        .fit(&styles(&[0, 3, 1, 2]))
        .unwrap();
    for style in 0..2 {
        for n in [1.5, 4.25] {
            let s = sequence(style, n);
            let p = Array2::from_shape_fn(s.dim(), |(t, k)| s[[t, [0, 3, 1, 2][k]]]);
            let (va, vb) = (a.classify(s.view()).unwrap(), b.classify(p.view()).unwrap());
            assert_eq!(va.votes, vb.votes);
            assert_eq!(va.winner, vb.winner);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&va.summed_distance), bits(&vb.summed_distance));
        }
    }
}

#[test]
fn classification_errors_are_typed() {
    let p = ClassificationEnsemble::params(1.0);
    let mut s = styles(&[0, 1, 2, 3]);
    assert!(matches!(
        p.fit(&s[..1]),
        Err(RbfError::SingleClass { classes: 1 })
    ));
    let mut dup = s.clone();
    dup[1].label = "calm".into();
    assert!(matches!(p.fit(&dup), Err(RbfError::DuplicateLabel { .. })));
    let mut empty = s.clone();
    empty[1].sequences.clear();
    assert!(matches!(p.fit(&empty), Err(RbfError::EmptyClass { ref label }) if label == "angry"));
    let mut short = s.clone();
    short[1].sequences[2] = Array2::zeros((M - 1, 4));
    assert!(matches!(p.fit(&short), Err(RbfError::ShapeMismatch { .. })));
    let one_pc: Vec<StyleSequences> = s
        .iter()
        .map(|st| StyleSequences::new(st.label.clone(), vec![Array2::zeros((M, 1))]))
        .collect();
    assert!(matches!(
        p.fit(&one_pc),
        Err(RbfError::TooFewComponents { components: 1 })
    ));
    s[0].sequences[0][[3, 2]] = f64::INFINITY;
    assert!(matches!(p.fit(&s), Err(RbfError::NonFinite { .. })));
    assert!(matches!(
        ClassificationEnsemble::params(0.0).fit(&styles(&[0, 1, 2, 3])),
        Err(RbfError::InvalidSpread { .. })
    ));
    let ens = p.fit(&styles(&[0, 1, 2, 3])).unwrap();
    assert!(matches!(
        ens.classify(Array2::zeros((M, 3)).view()),
        Err(RbfError::ShapeMismatch { .. })
    ));
}

/// `classify_into` with one verdict and one scratch reused over sequences of both styles gives `classify`'s
/// verdict to the bit; a refused sequence is the same typed error, and the pair stays usable after it.
#[test]
fn classify_into_reuses_its_buffers_for_the_same_verdict() {
    let ens = ClassificationEnsemble::params(1.0)
        .goal(1e-8)
        .fit(&styles(&[0, 1, 2, 3]))
        .unwrap();
    let (mut scratch, mut out) = (ClassificationScratch::default(), Classification::default());
    let bits = |v: &Classification| {
        let d: Vec<u64> = v.distances.iter().map(|x| x.to_bits()).collect();
        let s: Vec<u64> = v.summed_distance.iter().map(|x| x.to_bits()).collect();
        (d, s)
    };
    for (style, n) in [(0, 0.5), (1, 3.5), (1, 6.5), (0, 2.25)] {
        let s = sequence(style, n);
        let want = ens.classify(s.view()).unwrap();
        ens.classify_into(s.view(), &mut scratch, &mut out).unwrap();
        assert_eq!(out, want, "style {style}, n {n}");
        assert_eq!(bits(&out), bits(&want));
        let mut bad = s.clone();
        bad[[4, 2]] = f64::NAN;
        assert!(matches!(
            ens.classify_into(bad.view(), &mut scratch, &mut out),
            Err(RbfError::NonFinite { .. })
        ));
        assert!(matches!(
            ens.classify_into(Array2::zeros((M, 3)).view(), &mut scratch, &mut out),
            Err(RbfError::ShapeMismatch { .. })
        ));
    }
}

/// Neutral pairs: DOF j of sequence n is a phase-shifted sine; the style scales and offsets each DOF.
fn pair(n: f64, dofs: usize) -> (Array2<f64>, Array2<f64>) {
    let neutral = Array2::from_shape_fn((M, dofs), |(t, j)| {
        (1.0 + 0.05 * n)
            * (std::f64::consts::TAU * t as f64 / M as f64 + 0.3 * j as f64 + 0.1 * n).sin()
    });
    let styled = Array2::from_shape_fn((M, dofs), |(t, j)| 1.5 * neutral[[t, j]] + 0.2 * j as f64);
    (neutral, styled)
}

#[test]
fn translation_reproduces_training_pairs_and_moves_new_inputs_towards_the_style() {
    let (neutral, styled): (Vec<_>, Vec<_>) = (0..10).map(|n| pair(n as f64, 3)).unzip();
    let exact = TranslationEnsemble::params(1.0)
        .max_neurons(10)
        .fit(&neutral, &styled)
        .unwrap();
    for (x, y) in neutral.iter().zip(&styled) {
        let out = exact.predict(x.view()).unwrap();
        let err = (&out - y).iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(err < 1e-8, "training pair reproduced to {err:e}");
    }
    let (x, y) = pair(4.5, 3);
    let out = exact.predict(x.view()).unwrap();
    let dist = |a: &Array2<f64>, b: &Array2<f64>| (a - b).mapv(|v| v * v).sum().sqrt();
    assert!(
        dist(&out, &y) < 0.1 * dist(&x, &y),
        "{} vs {}",
        dist(&out, &y),
        dist(&x, &y)
    );
    // The default cap is 10 neurons per DOF.
    let (neutral, styled): (Vec<_>, Vec<_>) = (0..14).map(|n| pair(n as f64, 2)).unzip();
    let capped = TranslationEnsemble::params(1.0)
        .fit(&neutral, &styled)
        .unwrap();
    assert!(
        capped
            .ensemble()
            .members()
            .iter()
            .all(|n| n.n_neurons() == 10)
    );
}

#[test]
fn support_is_one_at_a_centre_a_half_one_spread_away_and_vanishes_far_off() {
    let (neutral, styled): (Vec<_>, Vec<_>) = (0..6).map(|n| pair(n as f64, 3)).unzip();
    let spread = 0.7;
    let t = TranslationEnsemble::params(spread)
        .max_neurons(3)
        .fit(&neutral, &styled)
        .unwrap();
    for (j, net) in t.ensemble().members().iter().enumerate() {
        // Centre 0 of DOF j's network, placed into DOF j of an input; the other DOFs far away.
        let mut x = Array2::from_elem((M, 3), 1e3);
        x.column_mut(j).assign(&net.centres().row(0));
        let s = t.support(x.view()).unwrap();
        assert_eq!(s[j], 1.0);
        for k in (0..3).filter(|&k| k != j) {
            assert_eq!(s[k], 0.0, "DOF {k} of an input far from every centre");
        }
        // One spread from the centre, along the first frame; no other centre nearer (checked by the brute
        // distance over all centres).
        let mut y = net.centres().row(0).to_owned();
        y[0] += spread;
        let nearest = net
            .centres()
            .rows()
            .into_iter()
            .map(|c| (&c - &y).mapv(|v| v * v).sum().sqrt())
            .fold(f64::INFINITY, f64::min);
        let got = net.max_activation(y.view()).unwrap();
        let want = 0.5f64.powf((nearest / spread).powi(2));
        assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        assert!(got >= 0.5 - 1e-12);
    }
    let wrong = Array2::zeros((M, 2));
    assert!(matches!(
        t.support(wrong.view()),
        Err(RbfError::ShapeMismatch { .. })
    ));
}

/// `support_into` through one reused scratch gives `support`'s values to the bit, input after input, also with a
/// transposed (column-major) input; an `out` of the wrong length is a shape error naming it.
#[test]
fn support_into_gives_support_through_a_reused_scratch() {
    let (neutral, styled): (Vec<_>, Vec<_>) = (0..6).map(|n| pair(n as f64, 3)).unzip();
    let t = TranslationEnsemble::params(0.7)
        .max_neurons(3)
        .fit(&neutral, &styled)
        .unwrap();
    let mut scratch = t.scratch();
    let mut out = vec![f64::NAN; 3];
    let probes: Vec<Array2<f64>> = (0..5)
        .map(|k| Array2::from_shape_fn((M, 3), |(f, j)| ((f * 7 + j * 3 + k) as f64 * 0.37).sin()))
        .chain(neutral.iter().cloned())
        .collect();
    for x in &probes {
        let want = t.support(x.view()).unwrap();
        t.support_into(x.view(), &mut out, &mut scratch).unwrap();
        assert_eq!(out, want.to_vec());
        let column_major = x.t().to_owned();
        t.support_into(column_major.t(), &mut out, &mut scratch)
            .unwrap();
        assert_eq!(out, want.to_vec());
    }
    assert!(matches!(
        t.support_into(probes[0].view(), &mut [0.0; 2], &mut scratch),
        Err(RbfError::ShapeMismatch { what, .. }) if what.contains("out")
    ));
}

/// A support cut at a level is the support wherever that is below the level and reaches the level elsewhere:
/// over probes from on a centre to far from all of them, and levels from 0.01 to 1.
#[test]
fn support_up_to_a_level_is_the_support_below_it() {
    let (neutral, styled): (Vec<_>, Vec<_>) = (0..6).map(|n| pair(n as f64, 3)).unzip();
    let t = TranslationEnsemble::params(0.7)
        .max_neurons(4)
        .fit(&neutral, &styled)
        .unwrap();
    let mut scratch = t.scratch();
    let mut cut = vec![f64::NAN; 3];
    let (mut below, mut above) = (0, 0);
    for k in 0..40 {
        let scale = k as f64 * 0.02;
        let x = Array2::from_shape_fn((M, 3), |(f, j)| {
            neutral[k % 6][[f, j]] + scale * ((f * 5 + j * 3 + k) as f64 * 0.41).sin()
        });
        let full = t.support(x.view()).unwrap();
        for level in [0.01, 1.0 / 16.0, 0.5, 0.9, 1.0] {
            t.support_up_to_into(x.view(), level, &mut cut, &mut scratch)
                .unwrap();
            for (c, f) in cut.iter().zip(&full) {
                if *f < level {
                    below += 1;
                    assert_eq!(c.to_bits(), f.to_bits(), "level {level}");
                } else {
                    above += 1;
                    assert!(*c >= level && *c <= *f, "level {level}: {c} for {f}");
                }
            }
        }
    }
    assert!(below > 50 && above > 50, "{below} below, {above} above");
}

#[test]
fn translation_errors_are_typed() {
    let (neutral, styled): (Vec<_>, Vec<_>) = (0..4).map(|n| pair(n as f64, 3)).unzip();
    let p = TranslationEnsemble::params(1.0);
    assert!(matches!(
        p.fit(&neutral, &styled[..3]),
        Err(RbfError::ShapeMismatch { .. })
    ));
    assert!(matches!(p.fit(&[], &[]), Err(RbfError::Empty { .. })));
    let mut bad = styled.clone();
    bad[2] = Array2::zeros((M, 2));
    assert!(matches!(
        p.fit(&neutral, &bad),
        Err(RbfError::ShapeMismatch { .. })
    ));
    bad[2] = styled[2].clone();
    bad[2][[0, 0]] = f64::NAN;
    assert!(matches!(
        p.fit(&neutral, &bad),
        Err(RbfError::NonFinite { .. })
    ));
    assert!(matches!(
        TranslationEnsemble::params(-2.0).fit(&neutral, &styled),
        Err(RbfError::InvalidSpread { .. })
    ));
}

#[test]
fn parallel_training_is_bit_identical_to_serial() {
    let (neutral, styled): (Vec<_>, Vec<_>) = (0..12).map(|n| pair(n as f64, 6)).unzip();
    let train = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let t = TranslationEnsemble::params(0.9)
                .fit(&neutral, &styled)
                .unwrap();
            let c = ClassificationEnsemble::params(1.0)
                .fit(&styles(&[0, 1, 2, 3]))
                .unwrap();
            (
                serde_json::to_string(&t).unwrap(),
                serde_json::to_string(&c).unwrap(),
            )
        })
    };
    assert_eq!(train(1), train(4));
}

#[test]
fn first_failing_member_is_reported_whatever_the_threads() {
    let x = array![[0.0], [1.0], [2.0]];
    let y = array![[0.0], [1.0], [0.0]];
    let mut nan = y.clone();
    nan[[1, 0]] = f64::NAN;
    let problems = vec![
        (x.view(), y.view()),
        (x.view(), nan.view()),
        (x.view(), y.view()),
        (x.view(), nan.view()),
    ];
    for threads in [1, 3] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let e = pool
            .install(|| RbfEnsemble::fit(&RbfNetwork::params(1.0), &problems))
            .unwrap_err();
        match e {
            RbfError::Member { member, source } => {
                assert_eq!(member, "member 1");
                assert!(matches!(*source, RbfError::NonFinite { row: 1, .. }));
            }
            other => panic!("unexpected {other}"),
        }
    }
}
